// The wake-oscillator model (rom/wake_oscillator.hpp): its van der Pol cycle against the
// Lindstedt-Poincare closed form, the spectral peak it is fitted from, and the fit recovering a
// known wake from a synthetic campaign with shedding and lock-in.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "rom/model_file.hpp"
#include "rom/simulation.hpp"
#include "rom/synthetic.hpp"
#include "rom/validation.hpp"
#include "support/scratch_directory.hpp"

namespace {

constexpr double kPi = std::numbers::pi;

// The synthetic campaign's fit takes 1.5 minutes under the sanitizers: there it is left to the
// Release suite, and the CLI check cli.montecarlo runs the same fit (pararom fit of `synthetic
// --stable --wake`) under them.
#ifdef PARAROM_SANITIZE_BUILD
constexpr bool kFullFits = false;
#else
constexpr bool kFullFits = true;
#endif

// A forced part with no load at all (a flat quasi-steady table, no lags).
rom::IndicialModel no_forced_load() {
  std::vector<rom::SteadyPoint> points;
  for (int i = -4; i <= 4; ++i) points.push_back({"flat", 0.3, 0.1 * i, 0.0, 0.0, 0.0});
  rom::IndicialParameters p;
  p.mach = 0.3;
  return rom::IndicialModel(rom::QuasiSteadyTable(points, {.mirror_one_sided = false}), {p});
}

// Upward zero crossings of x(s), linearly interpolated.
std::vector<double> crossings(const std::vector<double>& s, const std::vector<double>& x) {
  std::vector<double> out;
  for (std::size_t k = 1; k < x.size(); ++k) {
    if (x[k - 1] < 0.0 && x[k] >= 0.0)
      out.push_back(s[k] - (s[k] - s[k - 1]) * x[k] / (x[k] - x[k - 1]));
  }
  return out;
}

}  // namespace

TEST_CASE(
    "The uncoupled wake oscillator is van der Pol's cycle: amplitude 2, frequency w (1 - "
    "eps^2/16)") {
  // Lindstedt-Poincare for y'' + eps (y^2 - 1) y' + y = 0: the cycle's frequency is
  // 1 - eps^2/16 + 17 eps^4/3072 + O(eps^6) and its amplitude 2 + O(eps^2) (e.g. Nayfeh and Mook,
  // Nonlinear Oscillations, 1979, section 3.3). At eps 0.1 the eps^4 term is 5.5e-7.
  for (const double eps : {0.05, 0.1}) {
    const double w = 1.3, amplitude = 0.4;
    rom::WakeParameters p{0.3, w, amplitude, eps, 0.0, 0.0};
    const rom::WakeOscillatorModel model(no_forced_load(), {p}, {0.5, 0.0});  // off its cycle
    std::vector<double> s, zero;
    for (int k = 0; k <= 40000; ++k) s.push_back(0.05 * k);  // 2 000 D/U, 400 cycles
    zero.assign(s.size(), 0.0);
    const auto loads = rom::open_loop(model, s, zero, zero, 0.3, {}, 0.01);
    // The last 100 cycles, after the growth from y = 0.5 (about 1 / (eps w) per e-fold).
    const auto up = crossings(s, loads.c_n);
    REQUIRE(up.size() > 150);
    const double period = (up.back() - up[up.size() - 101]) / 100.0;
    const double expected = w * (1.0 - eps * eps / 16.0 + 17.0 * std::pow(eps, 4) / 3072.0);
    INFO("eps " << eps << ": frequency " << 2.0 * kPi / period << ", expected " << expected);
    CHECK(2.0 * kPi / period == Approx(expected).epsilon(2e-6));
    double peak = 0.0;
    for (std::size_t k = s.size() * 3 / 4; k < s.size(); ++k) peak = std::max(peak, loads.c_n[k]);
    // c_n = (C / 2) y: its crest is C within O(eps^2).
    CHECK(peak == Approx(amplitude).epsilon(eps * eps));
  }
}

TEST_CASE("The spectral peak finds a tone in noise and none in white or red noise") {
  std::mt19937_64 engine(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double ds = 0.1;
  std::vector<double> tone, white, red(600, 0.0);
  for (int k = 0; k < 600; ++k) {
    tone.push_back(0.6 * std::sin(1.27 * k * ds + 0.4) + 0.2 * normal(engine));
    white.push_back(normal(engine));
    if (k > 0) red[k] = 0.95 * red[k - 1] + normal(engine);
  }
  const auto t = rom::spectral_peak(tone, ds, 0.2);
  INFO("tone: " << t.frequency << ", band " << t.band_fraction << ", side " << t.side_ratio);
  CHECK(t.prominent());
  // The zero padding and the parabola place it within a tenth of a bin, 2 pi / (600 ds) / 10.
  CHECK(t.frequency == Approx(1.27).margin(0.011));
  const auto w = rom::spectral_peak(white, ds, 0.2);
  const auto r = rom::spectral_peak(red, ds, 0.2);
  INFO("white: band " << w.band_fraction << ", side " << w.side_ratio << "; red: band "
                      << r.band_fraction << ", side " << r.side_ratio);
  CHECK_FALSE(w.prominent());
  CHECK_FALSE(r.prominent());
}

TEST_CASE("The wake fit recovers a known wake's shedding and coupling from a synthetic campaign") {
  // The truth: St 0.19 (w 1.2), C 0.3, eps 0.3, the rate coupled with G_q 4; every run's wake
  // starts at a phase of its own, and the training holds lock-in sines of 5 and 10 deg at k 1.1.
  if (!kFullFits) return;
  rom::SyntheticOptions options;
  options.wake = {0.3, 1.2, 0.3, 0.3, 4.0, 0.0};
  const support::ScratchDirectory scratch("rom-wake");
  const auto file = scratch / "wake.h5";
  rom::write_synthetic_dataset(file, options, datasets::make_provenance({}));
  const auto dataset = datasets::read_file(file);
  const auto set = rom::fit_models(dataset, file.string(), {});
  for (const auto& n : set.notes) UNSCOPED_INFO(n);
  REQUIRE(set.wake);
  const auto& w = set.wake->per_mach.at(0);
  const auto& p = w.parameters;
  for (const auto& r : w.runs) {
    UNSCOPED_INFO(r.run_id << " k " << r.reduced_frequency << (r.lock_in ? " lock-in" : "")
                           << ": RANS " << r.in_phase << "/" << r.out_of_phase << " model "
                           << r.model_in_phase << "/" << r.model_out_of_phase << " forced "
                           << r.forced_in_phase << "/" << r.forced_out_of_phase << "; rms "
                           << r.fluctuation_rms << " model " << r.model_fluctuation_rms);
  }
  INFO("w " << p.frequency << " C " << p.amplitude << " eps " << p.epsilon << " " << w.coupling
            << " G_q " << p.rate_coupling << " G_a " << p.acceleration_coupling << " shedding "
            << w.shedding_frequency << " rms " << w.fluctuation_rms);
  // The lock-in sines are the ones left out of the forced part.
  CHECK(set.wake->lock_in_runs ==
        std::vector<std::string>{"m30-lock-in-10deg", "m30-lock-in-5deg"});
  // The shedding's frequency is the truth cycle's, 1.2 (1 - 0.3^2/16) = 1.1933, within 1 %
  // (the spectral peak of 5 runs of 80-190 D/U); its amplitude C within 5 %.
  CHECK(w.shedding_frequency == Approx(1.2 * (1.0 - 0.09 / 16.0)).epsilon(0.01));
  CHECK(p.amplitude == Approx(0.3).epsilon(0.05));
  // The coupling: the rate's, its gain within 15 %. eps sets how fast the wake locks on, which
  // the harmonics of four-cycle sines show only roughly: within a factor of 2.
  CHECK(w.coupling == "rate");
  CHECK(p.acceleration_coupling == 0.0);
  CHECK(p.rate_coupling == Approx(4.0).epsilon(0.15));
  CHECK(p.epsilon > 0.15);
  CHECK(p.epsilon < 0.6);
  // At lock-in the model's harmonic is RANS's within 0.15 per rad, where the forced part alone
  // misses it by more than 1 per rad: the wake carries the lock-in.
  int lock_in = 0;
  for (const auto& r : w.runs) {
    if (!r.lock_in) continue;
    ++lock_in;
    CHECK(std::hypot(r.model_in_phase - r.in_phase, r.model_out_of_phase - r.out_of_phase) < 0.15);
    CHECK(std::hypot(r.forced_in_phase - r.in_phase, r.forced_out_of_phase - r.out_of_phase) > 1.0);
  }
  CHECK(lock_in == 2);

  // Against the held-out runs: the wake is deterministic here, so a model that starts it from
  // the run's first samples follows it, where the indicial model cannot.
  const auto report = rom::validate_models(set, dataset, {});
  const auto metric = [&](const std::string& model, const std::string& run,
                          const std::string& name) {
    for (const auto& c : report.comparisons) {
      if (c.model != model || c.run_id != run) continue;
      for (const auto& m : c.metrics) {
        if (m.name == name) return m.value;
      }
    }
    FAIL("no " << name << " for " << model << " on " << run);
    return std::numeric_limits<double>::quiet_NaN();
  };
  const double wake_sine = metric("wake-oscillator", "m30-sine-k30-8deg", "c_n NRMSE %");
  const double indicial_sine = metric("indicial", "m30-sine-k30-8deg", "c_n NRMSE %");
  INFO("held-out sine c_n NRMSE: wake " << wake_sine << " %, indicial " << indicial_sine << " %");
  CHECK(wake_sine < 10.0);
  CHECK(wake_sine < indicial_sine / 3.0);
  CHECK(metric("wake-oscillator", "m30-3211", "c_n NRMSE %") < 2.0);
  CHECK(std::abs(metric("wake-oscillator", "m30-sine-k30-8deg", "c_n fluctuation rms error %")) <
        5.0);
  CHECK(std::abs(metric("wake-oscillator", "m30-sine-k30-8deg",
                        "c_n fluctuation frequency error %")) < 2.0);
  // A steady point is compared with the wake's mean (no wake load), not with its crest.
  CHECK(std::abs(metric("wake-oscillator", "m30-steady-7", "c_n error")) < 0.01);

  // The model file keeps the wake model.
  const auto model_path = scratch / "wake-model.h5";
  rom::write_model_file(model_path, set);
  const auto back = rom::read_model_file(model_path);
  REQUIRE(back.wake);
  CHECK(back.wake->per_mach.at(0).parameters.rate_coupling == p.rate_coupling);
  CHECK(back.wake->per_mach.at(0).runs.size() == w.runs.size());
  CHECK(back.wake->lock_in_runs == set.wake->lock_in_runs);
  const auto models = set.models(), models_back = back.models();
  REQUIRE(models.size() == 5);
  REQUIRE(models_back.size() == 5);
  CHECK(models.back()->name() == "wake-oscillator");
  dynamics::AeroInput in;
  in.angle_of_attack_rad = 0.1;
  in.theta_rate_rad_s = 0.5;
  in.theta_accel_rad_s2 = 2.0;
  in.speed_m_s = 100.0;
  in.diameter_m = 1.0;
  in.mach = 0.3;
  std::vector<double> x(models.back()->internal_state_count(), 0.05), dx(x.size()), dy(x.size());
  const auto c1 = models.back()->evaluate(in, x, dx);
  const auto c2 = models_back.back()->evaluate(in, x, dy);
  CHECK(c1.c_n == c2.c_n);
  CHECK(dx == dy);
}

TEST_CASE("No wake model is fitted to the sub-percent ripple a fit leaves on noise-free data") {
  // Noise-free synthetic runs without a wake: what the indicial model leaves is ripple of 1e-5
  // of c_n's range, on which a wake of C 0.0002 was fitted ("shedding St 0.0318").
  rom::SyntheticOptions options;
  options.noise = 0.0;
  const support::ScratchDirectory scratch("rom-ripple");
  rom::write_synthetic_dataset(scratch / "ripple.h5", options, datasets::make_provenance({}));
  const auto data = rom::split_dataset(datasets::read_file(scratch / "ripple.h5"));
  const rom::QuasiSteadyTable table(data.steady_train, {});
  rom::IndicialFitOptions indicial;
  indicial.try_rate_lag = false;
  indicial.max_normal_terms = 2;
  indicial.max_axial_terms = 1;
  indicial.max_damping_terms = 0;
  const auto fit = rom::fit_indicial(data.train, table, indicial);
  std::vector<rom::IndicialParameters> p;
  for (const auto& m : fit.per_mach) p.push_back(m.parameters);
  const rom::IndicialModel reference(table, p);
  CHECK_THROWS_WITH(rom::fit_wake_oscillator(data.train, table, reference, indicial, {}),
                    Catch::Contains("no shedding") &&
                        Catch::Contains("with an rms of at least 1 % of the run's c_n range"));
  rom::WakeFitOptions bad;
  bad.least_fluctuation = 1.5;
  CHECK(bad.validate().value_or("") == "the wake fit's least_fluctuation must be >= 0 and < 1");
}
