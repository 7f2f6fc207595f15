// What `fit` and `validate` say about data and models they cannot use in full: a sinusoid too
// short for a harmonic, a required model that is missing, a run without its Mach number, a
// parameter the data leave open, a motion's excursion, an ARX model away from its Mach number.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "rom/frequency_domain.hpp"
#include "rom/indicial_fit.hpp"
#include "rom/model_file.hpp"
#include "rom/synthetic.hpp"
#include "rom/training_data.hpp"
#include "rom/validation.hpp"
#include "support/scratch_directory.hpp"

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A forced sinusoid of `cycles` periods at k, sampled at 0.1, with c_n = 0.4 theta.
rom::RunSignals sinusoid(const std::string& id, double k, double cycles) {
  rom::RunSignals r;
  r.id = id;
  r.kind = "forced";
  r.role = "train";
  r.motion_kind = "sinusoid";
  r.mach = 0.3;
  r.reduced_frequency = k;
  r.amplitude_rad = 5.0 * kDeg;
  const int n = static_cast<int>(cycles * 2.0 * std::numbers::pi / k / 0.1);
  for (int i = 0; i <= n; ++i) {
    const double s = 0.1 * i;
    r.s.push_back(s);
    r.theta.push_back(r.amplitude_rad * std::sin(k * s));
    r.rate.push_back(r.amplitude_rad * k * std::cos(k * s));
    r.c_n.push_back(0.4 * r.theta.back());
    r.c_a.push_back(1.7);
    r.c_m.push_back(0.0);
  }
  r.alpha = r.theta;
  return r;
}

datasets::Dataset synthetic_dataset(const std::string& name) {
  const support::ScratchDirectory scratch("rom-checks-" + name);
  const auto file = scratch / (name + ".h5");
  rom::write_synthetic_dataset(file, {}, datasets::make_provenance({}));
  return datasets::read_file(file);
}

}  // namespace

TEST_CASE("A sinusoid shorter than the harmonic analysis needs is named in a note, not an abort") {
  const std::vector<rom::RunSignals> runs = {sinusoid("sine-long", 0.2, 4.0),
                                             sinusoid("sine-short", 0.1, 1.5)};
  std::vector<std::string> notes;
  const auto points = rom::harmonic_points(runs, 1.0, &notes);
  REQUIRE(points.size() == 1);
  CHECK(points[0].run_id == "sine-long");
  CHECK(points[0].in_phase_per_rad == Approx(0.4).epsilon(1e-3));
  REQUIRE(notes.size() == 1);
  CHECK_THAT(notes[0],
             Catch::Contains("run sine-short") &&
                 Catch::Contains("less than one whole cycle after the 1-cycle transient") &&
                 Catch::Contains("the time-history fits use it"));
  // Asked for harmonics without a place for notes, the short run is still an error that names it.
  CHECK_THROWS_WITH(rom::harmonic_points(runs, 1.0), Catch::Contains("run sine-short"));
}

TEST_CASE("A required model that is not in the model file fails the verdict and is named") {
  const auto dataset = synthetic_dataset("required");
  const auto split = rom::split_dataset(dataset);
  rom::ModelSet models;  // quasi-steady only, as a fit without forced runs leaves it
  models.quasi_steady = rom::QuasiSteadyTable(split.steady_train, {});
  models.notes.push_back("indicial: not fitted (needs steady and forced training runs)");
  rom::ValidationThresholds thresholds;  // indicial required
  const auto report = rom::validate_models(models, dataset, thresholds);
  CHECK_FALSE(report.comparisons.empty());
  CHECK_FALSE(report.all_required_pass);
  REQUIRE(report.unchecked_required.size() == 1);
  CHECK_THAT(report.unchecked_required[0],
             Catch::StartsWith("indicial: not in the model file") &&
                 Catch::Contains("needs steady and forced training runs"));
  CHECK_THAT(rom::verdict(report), Catch::Contains("required model(s) not checked: indicial"));
  CHECK_THAT(rom::verdict(report), !Catch::Contains("passes"));
  // Requiring the model that is there and passes gives the passing verdict.
  thresholds.required_models = {"quasi-steady"};
  const auto own = rom::validate_models(models, dataset, thresholds);
  CHECK(own.unchecked_required.empty());
  CHECK(rom::verdict(own) ==
        (own.all_required_pass
             ? "every required model passes"
             : std::to_string(own.required_failures) + " comparison(s) of required models fail"));
}

TEST_CASE("A forced or free run without its own Mach number is an error, not the case's Mach") {
  auto dataset = synthetic_dataset("mach");
  for (const std::string kind : {"forced", "free"}) {
    auto damaged = dataset;
    const auto run = std::find_if(damaged.runs.begin(), damaged.runs.end(),
                                  [&](const auto& r) { return r.kind == kind; });
    REQUIRE(run != damaged.runs.end());
    REQUIRE(run->numbers.erase("mach") == 1);
    REQUIRE(damaged.case_attributes.numbers.count("mach") == 1);  // what used to stand in
    CHECK_THROWS_WITH(
        rom::split_dataset(damaged),
        Catch::Contains("run " + run->id + ": a " + kind + " run without its Mach number"));
  }
}

TEST_CASE("A parameter whose interval holds zero or that the data leave open is not determined") {
  rom::CoefficientFit f;
  f.parameter_names = {"a1", "b1", "C_Nq", "C_Nqdot"};
  f.parameters = {0.3, 0.05, 0.35, 0.01};
  // b1 as a rank-deficient fit leaves it: its start value with a standard deviation of 7e13.
  const std::vector<double> sd = {0.01, 7e13, 0.02, 0.2};
  f.covariance.assign(16, 0.0);
  for (int i = 0; i < 4; ++i) f.covariance[i * 5] = sd[i] * sd[i];
  CHECK(f.is_determined(0));
  CHECK_FALSE(f.is_determined(1));
  CHECK(f.is_determined(2));
  CHECK_FALSE(f.is_determined(3));  // 0.01 +- 0.39: the data cannot tell it from 0
  CHECK(f.standard_deviation(2) == Approx(0.02));
  f.undetermined = {"C_Nq"};  // in the normal matrix's null space
  CHECK_FALSE(f.is_determined(2));
  f.covariance.clear();  // no covariance: nothing is known about any of them
  CHECK_FALSE(f.is_determined(0));
  rom::IndicialFit fit;
  fit.per_mach.resize(1);
  fit.per_mach[0].mach = 0.3;
  fit.per_mach[0].normal = f;
  CHECK(rom::undetermined_parameters(fit) == "c_n at M 0.3: a1, b1, C_Nq, C_Nqdot");
}

TEST_CASE("A motion's excursion is measured about its own centre") {
  // A +-3 deg 3211 that starts on its upper level: 3 deg, not 6 from its first sample.
  std::vector<double> input;
  for (const auto& [level, length] : {std::pair{3.0, 3}, {-3.0, 2}, {3.0, 1}, {-3.0, 1}}) {
    for (int i = 0; i < 10 * length; ++i) input.push_back(level * kDeg);
  }
  CHECK(rom::excursion_about_centre(input) == Approx(3.0 * kDeg));
  // A sine of 5 deg about 10 deg.
  std::vector<double> sine;
  for (int i = 0; i <= 400; ++i) sine.push_back((10.0 + 5.0 * std::sin(0.05 * i)) * kDeg);
  CHECK(rom::excursion_about_centre(sine) == Approx(5.0 * kDeg).epsilon(1e-4));
  CHECK(rom::excursion_about_centre({}) == 0.0);
}

TEST_CASE("An ARX model is not applied away from the Mach number it was fitted at") {
  const auto dataset = synthetic_dataset("arx-mach");
  const auto split = rom::split_dataset(dataset);
  rom::ModelSet models;
  models.quasi_steady = rom::QuasiSteadyTable(split.steady_train, {});
  models.arx = rom::fit_arx(split.train, {});
  rom::ValidationThresholds thresholds;
  thresholds.required_models = {};
  const auto at_own = rom::validate_models(models, dataset, thresholds);
  CHECK(std::any_of(at_own.comparisons.begin(), at_own.comparisons.end(),
                    [](const auto& c) { return c.model == "arx"; }));
  models.arx->mach = 0.5;  // as if fitted at another Mach number
  const auto away = rom::validate_models(models, dataset, thresholds);
  CHECK(std::none_of(away.comparisons.begin(), away.comparisons.end(),
                     [](const auto& c) { return c.model == "arx"; }));
  CHECK(std::any_of(away.skipped.begin(), away.skipped.end(), [](const std::string& s) {
    return s.find("arx not applied (fitted at M 0.500 only, the run is at M 0.300)") !=
           std::string::npos;
  }));
  // Every model required (an empty list): the model that was never compared has not passed.
  CHECK_FALSE(away.all_required_pass);
  CHECK(std::find(away.unchecked_required.begin(), away.unchecked_required.end(),
                  "arx: no held-out run it could be compared on") != away.unchecked_required.end());
}

TEST_CASE("An ARX model without a quasi-steady curve is not judged on a c_a it does not model") {
  const auto dataset = synthetic_dataset("arx-axial");
  const auto split = rom::split_dataset(dataset);
  rom::ModelSet models;  // as a campaign without steady runs leaves it: no quasi-steady curve
  models.arx = rom::fit_arx(split.train, {});
  rom::ValidationThresholds thresholds;
  thresholds.required_models = {"arx"};
  const auto report = rom::validate_models(models, dataset, thresholds);
  int forced = 0;
  for (const auto& c : report.comparisons) {
    if (c.run_kind != "forced") continue;
    ++forced;
    CHECK(std::none_of(c.metrics.begin(), c.metrics.end(),
                       [](const auto& m) { return m.name.rfind("c_a", 0) == 0; }));
    CHECK(std::find(c.warnings.begin(), c.warnings.end(),
                    "c_a not modelled (no steady training runs for its curve)") !=
          c.warnings.end());
  }
  CHECK(forced == 2);  // the held-out sine and 3211
}
