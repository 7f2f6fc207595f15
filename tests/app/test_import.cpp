// `pararom import`: a synthetic campaign written out as another solver's CSV files and imported
// again gives the same training signals and the same fit; bad files get one-line errors that
// name the file, the line and the column, and an existing dataset is never replaced.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "app/case_file.hpp"
#include "app/commands.hpp"
#include "datasets/dataset_file.hpp"
#include "rom/indicial_fit.hpp"
#include "rom/synthetic.hpp"
#include "rom/training_data.hpp"
#include "rom/validation.hpp"
#include "support/scratch_directory.hpp"

using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

void write(const fs::path& file, const std::string& text) {
  std::ofstream out(file);
  out << text;
}

std::string read(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

double number(const datasets::RunRecord& r, const std::string& key, double fallback = 0.0) {
  const auto it = r.numbers.find(key);
  return it == r.numbers.end() ? fallback : it->second;
}

// Every run of `dataset` as a [[run]] table, its history in a CSV beside the TOML.
std::string export_campaign(const datasets::Dataset& dataset, const fs::path& folder) {
  std::ostringstream toml;
  toml.precision(17);
  toml << "[case]\nsource = \"pararom synthetic, written out as CSV\"\nreference_length_m = 1.0\n";
  for (const auto& r : dataset.runs) {
    const double u_over_d = number(r, "time_step_convective") / number(r, "time_step_s", 1.0);
    toml << "\n[[run]]\nid = \"" << r.id << "\"\nrole = \"" << r.role << "\"\nkind = \"" << r.kind
         << "\"\nmach = " << number(r, "mach") << "\nspeed_m_s = " << u_over_d << "\n";
    if (r.kind == "steady") {
      toml << "theta_deg = " << number(r, "theta0_rad") / kDeg << "\nc_n = " << number(r, "c_n")
           << "\nc_a = " << number(r, "c_a") << "\nc_m = " << number(r, "c_m") << "\n";
      continue;
    }
    if (r.kind == "forced") {
      const std::string motion = r.texts.at("motion_kind");
      toml << "motion = \"" << motion << "\"\namplitude_deg = " << number(r, "amplitude_rad") / kDeg
           << "\nstart_time = " << number(r, "start_time_convective") << "\n";
      if (motion == "sinusoid" || motion == "chirp") {
        toml << "reduced_frequency = " << number(r, "reduced_frequency") << "\n";
      }
      if (motion == "chirp") toml << "final_reduced_frequency = 0.5\n";
    } else {
      toml << "a1 = " << number(r, "a1") << "\na2 = " << number(r, "a2")
           << "\na3 = " << number(r, "a3") << "\n";
    }
    toml << "csv = \"" << r.id << ".csv\"\n";
    std::ofstream csv(folder / (r.id + ".csv"));
    csv.precision(17);
    csv << "# " << r.id
        << " from pararom synthetic\nt, theta, theta_dot, theta_ddot, c_n, c_a, c_m\n";
    const auto col = [&](const char* name) { return r.find(name)->values; };
    const auto t = col("t"), theta = col("theta"), rate = col("theta_dot"),
               acceleration = col("theta_ddot"), c_n = col("c_n"), c_a = col("c_a"),
               c_m = col("c_m");
    for (std::size_t k = 0; k < t.size(); ++k) {
      csv << t[k] << ", " << theta[k] << ", " << rate[k] << ", " << acceleration[k] << ", "
          << c_n[k] << ", " << c_a[k] << ", " << c_m[k] << "\n";
    }
  }
  return toml.str();
}

rom::IndicialFit quick_fit(const rom::SplitDataset& data) {
  rom::IndicialFitOptions o;
  o.try_rate_lag = false;
  o.max_normal_terms = 2;
  o.max_axial_terms = 1;
  o.motions = {"step", "sinusoid"};
  return rom::fit_indicial(data.train, rom::QuasiSteadyTable(data.steady_train, {}), o);
}

}  // namespace

TEST_CASE("A campaign written out as CSV files and imported again fits and validates the same") {
  const support::ScratchDirectory scratch("import-roundtrip");
  rom::SyntheticOptions options;
  options.noise_correlation = 0.9;
  rom::write_synthetic_dataset(scratch / "original.h5", options, datasets::make_provenance({}));
  const auto original = datasets::read_file(scratch / "original.h5");
  write(scratch / "campaign.toml", export_campaign(original, scratch.path()));
  std::ostringstream out;
  REQUIRE(app::run_import(scratch / "campaign.toml", scratch / "imported.h5", "test", out) == 0);
  CHECK_THAT(out.str(), Contains("import: 21 runs (17 train, 4 held out)"));
  const auto imported = datasets::read_file(scratch / "imported.h5");
  REQUIRE(imported.runs.size() == original.runs.size());

  const auto a = rom::split_dataset(original), b = rom::split_dataset(imported);
  REQUIRE(a.train.size() == b.train.size());
  REQUIRE(a.heldout.size() == b.heldout.size());
  REQUIRE(a.steady_train.size() == b.steady_train.size());
  for (std::size_t i = 0; i < a.train.size(); ++i) {
    const auto &x = a.train[i], &y = b.train[i];
    INFO(x.id);
    REQUIRE(x.id == y.id);
    CHECK(x.mach == y.mach);
    CHECK(x.motion_kind == y.motion_kind);
    if (x.motion_kind == "sinusoid" || x.motion_kind == "chirp") {
      CHECK(x.reduced_frequency == Approx(y.reduced_frequency));
    }
    REQUIRE(x.s.size() == y.s.size());
    for (std::size_t k = 0; k < x.s.size(); k += 97) {
      CHECK(y.s[k] == Approx(x.s[k]).margin(1e-9));
      CHECK(y.theta[k] == x.theta[k]);
      CHECK(y.rate[k] == Approx(x.rate[k]).margin(1e-12));
      CHECK(y.c_n[k] == x.c_n[k]);
    }
  }
  for (std::size_t i = 0; i < a.heldout.size(); ++i) {
    CHECK(a.heldout[i].equation == b.heldout[i].equation);
    CHECK(a.heldout[i].a2 == b.heldout[i].a2);
  }
  // The same fit from both (to the optimiser's tolerance), and the imported one validates.
  const auto fa = quick_fit(a), fb = quick_fit(b);
  const auto& pa = fa.per_mach.at(0).normal.parameters;
  const auto& pb = fb.per_mach.at(0).normal.parameters;
  REQUIRE(pa.size() == pb.size());
  for (std::size_t i = 0; i < pa.size(); ++i) CHECK(pb[i] == Approx(pa[i]).epsilon(1e-5));
  rom::ModelSet models;
  models.quasi_steady = rom::QuasiSteadyTable(b.steady_train, {});
  models.indicial = fb;
  const auto report = rom::validate_models(models, imported, {});
  CHECK(report.unchecked_required.empty());
  int compared = 0;
  for (const auto& c : report.comparisons) compared += c.model == "indicial";
  CHECK(compared == 4);  // the steady point, the 8-degree sine, the 3211 and the free run
}

TEST_CASE("An import of bad files fails with one line naming the file and writes nothing") {
  const support::ScratchDirectory scratch("import-bad");
  const std::string head =
      "[case]\nreference_length_m = 2.0\n\n[[run]]\nid = \"sine\"\nrole = \"train\"\n"
      "kind = \"forced\"\nmotion = \"sinusoid\"\nreduced_frequency = 0.2\nmach = 0.3\n"
      "speed_m_s = 100\ncsv = \"sine.csv\"\n";
  write(scratch / "campaign.toml", head);
  const auto error_of = [&](const std::string& csv) -> std::string {
    write(scratch / "sine.csv", csv);
    std::ostringstream out;
    try {
      app::run_import(scratch / "campaign.toml", scratch / "out.h5", "test", out);
    } catch (const app::CaseError& e) {
      const std::string message = e.what();
      CHECK(message.find('\n') == std::string::npos);
      CHECK_FALSE(fs::exists(scratch / "out.h5"));
      return message;
    }
    FAIL("imported: " << csv);
    return {};
  };
  CHECK_THAT(error_of("t, theta, c_n, c_x\n0, 0, 0, 0\n"),
             Contains("sine.csv:1: unknown column 'c_x'"));
  CHECK_THAT(error_of("t, theta, c_n, c_a\n0, 0, 0, 1.7\n0.1, 0.01, abc, 1.7\n"),
             Contains("sine.csv:3: column 'c_n': 'abc' is not a finite number"));
  CHECK_THAT(error_of("t, theta, c_n, c_a\n0, 0, 0, 1.7\n0.1, 0.01, 0.1\n"),
             Contains("sine.csv:3: 3 values, the header names 4"));
  CHECK_THAT(error_of("t, theta, c_n, c_a\n0, 0, 0, 1.7\n0.1, 0, 0, 1.7\n0.1, 0, 0, 1.7\n"),
             Contains("run sine: time does not increase at sample 3"));
  CHECK_THAT(error_of("t, theta, theta_deg, c_n, c_a\n0, 0, 0, 0, 1.7\n"),
             Contains("one column of theta (rad) or theta_deg"));
  CHECK_THAT(error_of("t, theta, c_n, c_a\n0, 0, 0, nan\n"),
             Contains("sine.csv:2: column 'c_a': 'nan' is not a finite number"));
  // TOML: a missing Mach number, a Mach number out of its range, a forced run without a motion.
  const std::string csv =
      "t, theta_deg, c_n, c_a\n0, 0, 0, 1.7\n0.1, 1, 0.01, 1.7\n0.2, 2, 0.02, 1.7\n";
  write(scratch / "sine.csv", csv);
  const auto toml_error = [&](const std::string& from, const std::string& to) -> std::string {
    std::string text = head;
    text.replace(text.find(from), from.size(), to);
    write(scratch / "campaign.toml", text);
    std::ostringstream out;
    try {
      app::run_import(scratch / "campaign.toml", scratch / "out.h5", "test", out);
    } catch (const app::CaseError& e) {
      return e.what();
    }
    return "imported";
  };
  CHECK_THAT(toml_error("mach = 0.3\n", ""), Contains("mach is required"));
  CHECK_THAT(toml_error("mach = 0.3\n", "mach = 1e12\n"),
             Contains("mach = 1000000000000: must be a number > 0 and <= 30"));
  CHECK_THAT(toml_error("motion = \"sinusoid\"\n", ""), Contains("motion is required"));
  CHECK_THAT(toml_error("kind = \"forced\"\n", "kind = \"forced\"\nspeed = 3\n"),
             Contains("unknown key 'speed'"));
  // A good import; then the same output again is refused and the dataset stays byte for byte.
  write(scratch / "campaign.toml", head);
  std::ostringstream out;
  REQUIRE(app::run_import(scratch / "campaign.toml", scratch / "out.h5", "test", out) == 0);
  const std::string before = read(scratch / "out.h5");
  CHECK_THROWS_WITH(app::run_import(scratch / "campaign.toml", scratch / "out.h5", "test", out),
                    Contains("exists already"));
  CHECK(read(scratch / "out.h5") == before);
  for (const auto& entry : fs::directory_iterator(scratch.path())) {
    CHECK(entry.path().string().find(".import-") == std::string::npos);  // no partial file left
  }
}
