// The recovery study of cases/synthetic-recovery (hidden: not in the test suite; run it with
// `pararom_tests "[.recovery-study]"`): 20 synthetic campaigns of the harder kind, each fitted
// with every family by `rom::fit_models` and validated against its held-out runs. It prints the
// figures the case's README reports and checks them against the study's targets.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>
#include <vector>

#include "rom/metrics.hpp"
#include "rom/model_file.hpp"
#include "rom/synthetic.hpp"
#include "rom/validation.hpp"
#include "support/scratch_directory.hpp"

namespace {

// The truth's parameters by the fit's names at one Mach number.
double truth_of(const rom::IndicialParameters& t, const std::string& name, bool normal) {
  const auto& sum = normal ? t.normal : t.axial;
  const auto index = [&] { return static_cast<std::size_t>(std::stoi(name.substr(1)) - 1); };
  if (name == "C_Nq") return t.rate_derivative;
  if (name == "C_Nqdot") return t.acceleration_derivative;
  if (name == "C_Nq2") return t.rate_derivative_alpha2;
  if (name == "C_Nq4") return t.rate_derivative_alpha4;
  if (name[0] == 'a' && index() < sum.a.size()) return sum.a[index()];
  if (name[0] == 'b' && index() < sum.b.size()) return sum.b[index()];
  return 0.0;  // a term the truth does not have (a rate lag, a third exponential)
}

}  // namespace

TEST_CASE("Recovery study over 20 synthetic campaigns of the harder kind", "[.recovery-study]") {
  const int seeds = std::getenv("STUDY_SEEDS") ? std::atoi(std::getenv("STUDY_SEEDS")) : 20;
  int determined = 0, within_5 = 0, intervals = 0, covered = 0, structures_right = 0;
  int damping_right = 0;
  int heldout = 0, heldout_within = 0;
  for (int seed = 1; seed <= seeds; ++seed) {
    rom::SyntheticOptions o;
    o.seed = static_cast<std::uint64_t>(seed);
    o.machs = {0.3, 0.43, 0.6};
    o.heldout_machs = {0.5};
    o.mach_drift = 1.0;  // b scaled by 1 + (M - 0.3): 1.3 at M 0.6
    o.noise_correlation = 0.95;
    o.rate_derivative_alpha2 = -3.0;
    const support::ScratchDirectory scratch("recovery-" + std::to_string(seed));
    const auto file = scratch / "campaign.h5";
    rom::write_synthetic_dataset(file, o, datasets::make_provenance({}));
    const auto dataset = datasets::read_file(file);
    const auto set = rom::fit_models(dataset, file.string(), {});
    REQUIRE(set.indicial);
    bool lags_right = true, damping_kept = true;
    for (const auto& m : set.indicial->per_mach) {
      const auto truth = rom::synthetic_truth(o, m.mach);
      lags_right = lags_right && m.parameters.normal.terms() == 2 && m.parameters.rate.terms() == 0;
      damping_kept = damping_kept && m.parameters.rate_derivative_alpha2 != 0.0 &&
                     m.parameters.rate_derivative_alpha4 == 0.0;
      for (const bool normal : {true, false}) {
        const auto& f = normal ? m.normal : m.axial;
        for (std::size_t i = 0; i < f.parameters.size(); ++i) {
          const double t = truth_of(truth, f.parameter_names[i], normal);
          const double sd = f.standard_deviation(i);
          ++intervals;
          if (std::getenv("STUDY_VERBOSE")) {
            std::printf("  M %.2f %s %-8s %10.5g +- %-9.2g truth %10.5g%s\n", m.mach,
                        normal ? "c_n" : "c_a", f.parameter_names[i].c_str(), f.parameters[i], sd,
                        t, f.is_determined(i) ? "" : " (not determined)");
          }
          if (std::isfinite(sd) && std::abs(f.parameters[i] - t) <= 1.96 * sd) ++covered;
          if (!f.is_determined(i)) continue;
          ++determined;
          if (std::abs(f.parameters[i] - t) <= 0.05 * std::abs(t)) ++within_5;
        }
      }
    }
    structures_right += lags_right;
    damping_right += damping_kept;
    // The held-out runs: the indicial model's c_n NRMSE against the noise floor (the truth's own
    // NRMSE on the same run, open loop: what the noise alone leaves).
    const auto report = rom::validate_models(set, dataset, {});
    const auto split = rom::split_dataset(dataset);
    for (const auto& r : split.heldout) {
      if (r.kind != "forced") continue;
      const rom::IndicialModel truth(rom::synthetic_quasi_steady(o),
                                     {rom::synthetic_truth(o, r.mach)});
      const auto exact = truth.predict(r.s, r.alpha, r.rate, r.mach, r.acceleration);
      const double floor = rom::signal_error(r.c_n, exact.c_n).nrmse_percent;
      for (const auto& c : report.comparisons) {
        if (c.model != "indicial" || c.run_id != r.id) continue;
        for (const auto& metric : c.metrics) {
          if (metric.name != "c_n NRMSE %") continue;
          ++heldout;
          const bool ok = metric.value <= 1.5 * floor + 1.0;
          heldout_within += ok;
          std::printf("seed %2d %-20s c_n NRMSE %6.3f %% (noise floor %6.3f %%)%s\n", seed,
                      r.id.c_str(), metric.value, floor, ok ? "" : "  <- above 1.5 floor + 1");
        }
      }
    }
  }
  std::printf("lag structure (2 exponentials, no rate lag) chosen in %d of %d campaigns\n",
              structures_right, seeds);
  std::printf("C_Nq(alpha) in alpha^2 kept at every Mach number in %d of %d\n", damping_right,
              seeds);
  std::printf("determined parameters within 5 %% of the truth: %d of %d (%.1f %%)\n", within_5,
              determined, 100.0 * within_5 / std::max(determined, 1));
  std::printf("95 %% intervals covering the truth: %d of %d (%.1f %%)\n", covered, intervals,
              100.0 * covered / std::max(intervals, 1));
  std::printf("held-out forced runs within 1.5 x noise floor + 1 %%: %d of %d\n", heldout_within,
              heldout);
  CHECK(static_cast<double>(covered) / intervals >= 0.85);
  CHECK(static_cast<double>(covered) / intervals <= 0.99);
  CHECK(heldout_within == heldout);
  CHECK(static_cast<double>(within_5) / determined >= 0.9);
}
