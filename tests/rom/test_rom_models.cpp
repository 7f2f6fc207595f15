// The ROM building blocks against closed forms: the monotone interpolant, the lag-state
// realisation of Duhamel's integral, the frequency response of a linear indicial model, the
// closed-loop integrator, the metrics.
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <numbers>
#include <random>

#include "rom/arx.hpp"
#include "rom/frequency_domain.hpp"
#include "rom/indicial.hpp"
#include "rom/indicial_fit.hpp"
#include "rom/metrics.hpp"
#include "rom/quasi_steady.hpp"
#include "rom/simulation.hpp"

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A linear quasi-steady table c_n = c_n_alpha alpha, c_a = c_a0 (two points suffice: PCHIP of
// two points is the line).
rom::QuasiSteadyTable linear_table(double c_n_alpha, double c_a0, double mach = 0.3) {
  return rom::QuasiSteadyTable({{"a", mach, -0.5, c_a0, -0.5 * c_n_alpha, 0.0},
                                {"b", mach, 0.5, c_a0, 0.5 * c_n_alpha, 0.0}},
                               {.mirror_one_sided = false});
}

}  // namespace

TEST_CASE("The monotone interpolant keeps lines exact, adds no overshoot and converges on sin") {
  const rom::MonotoneCurve line({0.0, 1.0, 3.0, 4.0}, {1.0, 3.0, 7.0, 9.0});
  for (double x : {-1.0, 0.3, 2.2, 3.9, 5.0}) CHECK(line.value(x) == Approx(1.0 + 2.0 * x));
  // A step-like monotone data set: the interpolant stays inside [0, 1] and monotone.
  const rom::MonotoneCurve step({0, 1, 2, 3, 4}, {0, 0, 0.1, 1, 1});
  double previous = -1.0;
  for (int i = 0; i <= 400; ++i) {
    const double v = step.value(i * 0.01);
    CHECK(v >= -1e-15);
    CHECK(v <= 1.0 + 1e-15);
    CHECK(v >= previous - 1e-15);
    previous = v;
  }
  // sin on 2-degree breakpoints: PCHIP is third order in h away from extrema (Fritsch & Carlson
  // 1980); the error at h = 2 deg is below 1e-5 of the function's unit range.
  std::vector<double> x, y;
  for (int i = -10; i <= 10; ++i) {
    x.push_back(2.0 * i * kDeg);
    y.push_back(std::sin(x.back()));
  }
  const rom::MonotoneCurve curve(x, y);
  double worst = 0.0;
  for (int i = -190; i <= 190; ++i) {
    const double a = 0.1 * i * kDeg;
    worst = std::max(worst, std::abs(curve.value(a) - std::sin(a)));
  }
  CHECK(worst < 1e-5);
}

TEST_CASE("A table's one-search value and slope are its value and slope, in and between slices") {
  // The fitter's per-sample evaluation (rom::QuasiSteadyTable::evaluate) must be the same
  // numbers as at() and slope(): inside, outside (held slope) and across Mach. To the last bits
  // only: with fused multiply-adds (x86-64-v3) the compiler may fuse a product and a sum in one
  // inlined copy of the formulas and not in another, which changes the last bit or two.
  const auto same = [](double value) { return Approx(value).epsilon(1e-14).margin(1e-15); };
  std::vector<rom::SteadyPoint> points;
  for (double mach : {0.3, 0.6}) {
    for (int i = 0; i <= 10; ++i) {
      const double a = 2.0 * i * kDeg;
      points.push_back(
          {"p", mach, a, 1.2 + mach * a * a, (0.4 + mach) * std::sin(a), -0.1 * a * a * a});
    }
  }
  const rom::QuasiSteadyTable table(points, {});
  for (double mach : {0.2, 0.3, 0.45, 0.6, 0.9}) {
    for (double a_deg : {-25.0, -13.3, -0.5, 0.0, 3.7, 19.99, 20.0, 31.0}) {
      const double a = a_deg * kDeg;
      const auto v = table.at(a, mach), d = table.slope(a, mach);
      const auto n = table.evaluate(rom::Coefficient::c_n, a, mach);
      const auto x = table.evaluate(rom::Coefficient::c_a, a, mach);
      const auto m = table.evaluate(rom::Coefficient::c_m, a, mach);
      CHECK(n.value == same(v.c_n));
      CHECK(n.slope == same(d.c_n));
      CHECK(x.value == same(v.c_a));
      CHECK(x.slope == same(d.c_a));
      CHECK(m.value == same(v.c_m));
      CHECK(m.slope == same(d.c_m));
    }
  }
}

TEST_CASE("The lag states realise Duhamel's convolution of the indicial function") {
  // R. T. Jones' approximation of Wagner's function (NACA Report 681, 1940).
  const rom::ExponentialSum phi{{0.165, 0.335}, {0.0455, 0.3}};
  const auto u = [](double s) { return 0.05 * std::sin(0.3 * s) + 0.002 * s; };
  const auto du = [](double s) { return 0.015 * std::cos(0.3 * s) + 0.002; };
  std::vector<double> s, samples;
  for (int k = 0; k <= 3000; ++k) {
    s.push_back(0.01 * k);
    samples.push_back(u(s.back()));
  }
  const auto effective = rom::effective_input(phi, s, samples);
  // u_e(s) = u(0) phi(s) + int_0^s phi(s - sigma) u'(sigma) d sigma by the trapezoidal rule on a
  // grid 20 times finer (quadrature error ~1e-9).
  for (double at : {5.0, 12.5, 30.0}) {
    const int n = static_cast<int>(at / 0.0005);
    const double h = at / n;
    double integral = 0.0;
    for (int j = 0; j <= n; ++j) {
      const double sigma = j * h;
      integral += (j == 0 || j == n ? 0.5 : 1.0) * phi.value(at - sigma) * du(sigma) * h;
    }
    const double direct = u(0.0) * phi.value(at) + integral;
    const auto k = static_cast<std::size_t>(std::lround(at / 0.01));
    // First-order hold of a smooth input: error O(h^2 u'') ~ 1e-6 here.
    CHECK(effective[k] == Approx(direct).margin(2e-6));
  }

  // The same model flown through the AeroModel interface (its states integrated by RK4) equals
  // the exact discrete realisation.
  const rom::IndicialModel model(linear_table(0.5, 1.7),
                                 {{0.3, phi, 0.2, -0.3, {{0.4}, {1.5}}, {{0.5}, {0.2}}}});
  std::vector<double> rate(s.size()), acceleration(s.size());
  for (std::size_t k = 0; k < s.size(); ++k) {
    rate[k] = du(s[k]);
    acceleration[k] = -0.0045 * std::sin(0.3 * s[k]);
  }
  const auto exact = model.predict(s, samples, rate, 0.3, acceleration);
  const auto flown = rom::open_loop(model, s, samples, rate, 0.3, acceleration);
  double worst = 0.0;
  for (std::size_t k = 0; k < s.size(); ++k)
    worst = std::max(worst, std::abs(exact.c_n[k] - flown.c_n[k]));
  CHECK(worst < 1e-9);
}

TEST_CASE("A linear indicial model's first harmonics give its closed-form A1 and A2") {
  // c_n = C alpha_e + C_q q with alpha_e = H(ik) alpha, H = (1 - sum a) + sum a b / (b + i k):
  // in phase C Re H, out of phase C Im H + C_q k, so A1 = out / k, A2 = k^2 + in (Eq. 5).
  const double c = 0.45, cq = 0.35, k = 0.2;
  const rom::ExponentialSum phi{{0.165, 0.335}, {0.0455, 0.3}};
  const rom::IndicialModel model(linear_table(c, 1.7), {{0.3, phi, cq, 0.0, {}, {}}});
  std::complex<double> h = 1.0 - 0.165 - 0.335;
  for (int i = 0; i < 2; ++i) h += phi.a[i] * phi.b[i] / (phi.b[i] + std::complex<double>(0, k));
  std::vector<double> s, theta, rate;
  for (int j = 0; j * 0.05 <= 12.0 * 2 * std::numbers::pi / k; ++j) {
    s.push_back(j * 0.05);
    theta.push_back(2.0 * kDeg * std::sin(k * s.back()));
    rate.push_back(2.0 * kDeg * k * std::cos(k * s.back()));
  }
  const auto loads = model.predict(s, theta, rate, 0.3);
  rom::RunSignals run;
  run.id = "sine";
  run.kind = "forced";
  run.motion_kind = "sinusoid";
  run.reduced_frequency = k;
  run.s = s;
  run.theta = run.alpha = theta;
  run.rate = rate;
  run.c_n = loads.c_n;
  run.c_a = loads.c_a;
  run.c_m = loads.c_m;
  // The slowest lag (b = 0.0455) decays as exp(-0.0455 s): 8 cycles (s ~ 250) leave 1e-5.
  const auto points = rom::harmonic_points({run}, 8.0);
  REQUIRE(points.size() == 1);
  CHECK(points[0].in_phase_per_rad == Approx(c * h.real()).margin(2e-4));
  CHECK(points[0].out_of_phase_per_rad == Approx(c * h.imag() + cq * k).margin(2e-4));
  CHECK(points[0].a1 == Approx((c * h.imag() + cq * k) / k).margin(1e-3));
  CHECK(points[0].a2 == Approx(k * k + c * h.real()).margin(2e-4));
}

TEST_CASE(
    "Sines of several amplitudes at one frequency enter the frequency-domain model as "
    "their mean") {
  const auto point = [](double k, double amplitude_deg, double in, double out) {
    rom::HarmonicPoint p;
    p.mach = 0.3;
    p.reduced_frequency = k;
    p.amplitude_rad = amplitude_deg * kDeg;
    p.in_phase_per_rad = in;
    p.out_of_phase_per_rad = out;
    return p;
  };
  const auto low = point(0.2, 5.0, 1.0, -0.4);
  const auto small = point(1.1, 5.0, -1.0, 5.0), large = point(1.1, 10.0, 2.0, 2.0);
  // Either order of the two sines at k 1.1 gives the same model: the mean, and between k 0.2
  // and 1.1 the line to it (before, the interpolation took whichever came first in the sort).
  for (const auto& order : {std::vector{low, small, large}, std::vector{large, low, small}}) {
    const rom::FrequencyDomainModel model(order, 0.0, {});
    CHECK(model.points().size() == 3);  // the report still lists every run
    const auto at_sines = model.at(1.1, 0.3);
    CHECK(at_sines.in_phase_per_rad == Approx(0.5));
    CHECK(at_sines.out_of_phase_per_rad == Approx(3.5));
    CHECK(at_sines.amplitude_rad == Approx(7.5 * kDeg));
    const auto between = model.at(0.65, 0.3);  // halfway in k
    CHECK(between.in_phase_per_rad == Approx(0.75));
    CHECK(between.out_of_phase_per_rad == Approx(1.55));
    CHECK(model.at(2.0, 0.3).out_of_phase_per_rad == Approx(3.5));  // held above
  }
}

TEST_CASE("The closed-loop Eq. 5 integrator gives the damped oscillator's closed form") {
  // Quasi-steady c_n = C alpha at a small amplitude: theta'' + A1 theta' + (A2 - C) theta = 0
  // (cos theta = 1 - 5e-9 at 1e-4 rad).
  const double c = 0.45, a1 = 0.1, a2 = 0.6;
  const rom::QuasiSteadyModel model(linear_table(c, 1.7));
  std::vector<double> s;
  for (int j = 0; j <= 1000; ++j) s.push_back(0.1 * j);
  const double theta0 = 1e-4;
  const auto r = rom::free_equation5(model, {a1, a2, 1.0, theta0, 0.0}, s, 0.3);
  REQUIRE(r.theta.size() == s.size());
  const double zeta_w = a1 / 2.0, wd = std::sqrt(a2 - c - zeta_w * zeta_w);
  double worst = 0.0;
  for (std::size_t j = 0; j < s.size(); ++j) {
    const double exact = theta0 * std::exp(-zeta_w * s[j]) *
                         (std::cos(wd * s[j]) + zeta_w / wd * std::sin(wd * s[j]));
    worst = std::max(worst, std::abs(r.theta[j] - exact));
  }
  CHECK(worst < 1e-9 * 1e4 * theta0);  // 1e-9 relative

  // An apparent-mass load C_Nqdot theta'' (no lags) moves to the left side as added inertia:
  // (1 - C_Nqdot) theta'' + A1 theta' + (A2 - C) theta = 0.
  const double apparent = -0.5, inertia = 1.0 - apparent;
  const rom::IndicialModel massive(linear_table(c, 1.7), {{0.3, {}, 0.0, apparent, {}, {}}});
  const auto m = rom::free_equation5(massive, {a1, a2, 1.0, theta0, 0.0}, s, 0.3);
  REQUIRE(m.theta.size() == s.size());
  const double zw = a1 / (2.0 * inertia), w = std::sqrt((a2 - c) / inertia - zw * zw);
  worst = 0.0;
  for (std::size_t j = 0; j < s.size(); ++j) {
    const double exact =
        theta0 * std::exp(-zw * s[j]) * (std::cos(w * s[j]) + zw / w * std::sin(w * s[j]));
    worst = std::max(worst, std::abs(m.theta[j] - exact));
  }
  CHECK(worst < 1e-9 * 1e4 * theta0);
}

TEST_CASE("The metrics measure known errors exactly") {
  std::vector<double> s, ref, offset, shifted;
  const double k = 0.25;
  for (int j = 0; j <= 4000; ++j) {
    s.push_back(0.05 * j);
    ref.push_back(std::sin(k * s.back()));
    offset.push_back(ref.back() + 0.02);
    shifted.push_back(1.1 * std::sin(k * s.back() + 10.0 * kDeg));
  }
  const auto e = rom::signal_error(ref, offset);
  CHECK(e.nrmse_percent == Approx(100.0 * 0.02 / 2.0).epsilon(1e-3));
  CHECK(e.max_error_percent == Approx(1.0).epsilon(1e-3));
  const auto h = rom::harmonic_error(s, ref, shifted, k, 0.0, 8 * std::numbers::pi / k);
  CHECK(h.amplitude_error_percent == Approx(10.0).margin(1e-6));
  CHECK(h.phase_error_deg == Approx(10.0).margin(1e-6));
  // Free responses of known damping ratios 0.02 and 0.05 at the same frequency.
  std::vector<double> a, b;
  for (double x : s) {
    a.push_back(std::exp(-0.02 * 0.5 * x) * std::cos(0.5 * x));
    b.push_back(std::exp(-0.05 * 0.5 * x) * std::cos(0.5 * x));
  }
  const auto c = rom::compare_free_responses(s, a, b, 0.0, 0.02);
  CHECK(c.message.empty());
  CHECK(c.period_error_percent == Approx(0.0).margin(0.2));
  CHECK(c.damping_ratio_reference == Approx(0.02).margin(5e-4));
  CHECK(c.damping_ratio_error == Approx(0.03).margin(1e-3));
  CHECK(c.verdict_reference == "stable");
  CHECK(c.verdicts_agree);
  // The reference settling about +0.3 (a steady side force), the prediction about 0, the same
  // damping: each is analysed about its own equilibrium, the offset reported apart.
  std::vector<double> settled = a;
  for (double& v : settled) v += 0.3;
  const auto e0 = rom::compare_free_responses(s, settled, a, std::nullopt, 0.02);
  CHECK(e0.message.empty());
  CHECK(e0.equilibrium_reference == Approx(0.3).margin(1e-3));
  CHECK(e0.equilibrium_prediction == Approx(0.0).margin(1e-3));
  CHECK(e0.damping_ratio_error == Approx(0.0).margin(1e-3));
  CHECK(e0.verdicts_agree);
  CHECK(rom::stability_verdict(1.01, 0.02) == "neutral");
  CHECK(rom::stability_verdict(1.05, 0.02) == "unstable");
}

TEST_CASE("The ARX fit recovers a known discrete system and its continuous realisation flies it") {
  // y[k] = 1.6 y[k-1] - 0.64 y[k-2] + b . alpha + g0 q[k] + c0 (a double pole at 0.8 per step).
  rom::RunSignals run;
  run.id = "chirp";
  run.kind = "forced";
  run.role = "train";
  run.motion_kind = "chirp";
  run.mach = 0.3;
  const double h = 0.1;
  for (int k = 0; k <= 3000; ++k) {
    const double s = k * h;
    const double phase = 0.05 * s + 0.5 * (0.5 - 0.05) / 300.0 * s * s;  // k 0.05 -> 0.5
    const double k_now = 0.05 + (0.5 - 0.05) / 300.0 * s;
    run.s.push_back(s);
    run.alpha.push_back(4.0 * kDeg * std::sin(phase));
    run.rate.push_back(4.0 * kDeg * k_now * std::cos(phase));
  }
  run.theta = run.alpha;
  const double a1 = 1.6, a2 = -0.64, b[3] = {0.02, 0.01, 0.005}, g[3] = {0.01, 0.0, 0.0};
  const double c0 = 0.001;
  run.c_n.assign(run.s.size(), 0.0);
  for (std::size_t k = 2; k < run.s.size(); ++k) {
    run.c_n[k] = a1 * run.c_n[k - 1] + a2 * run.c_n[k - 2] + c0;
    for (int j = 0; j <= 2; ++j) {
      run.c_n[k] += b[j] * run.alpha[k - j] + g[j] * run.rate[k - j];
    }
  }
  run.c_a.assign(run.s.size(), 1.7);
  run.c_m.assign(run.s.size(), 0.0);
  const auto fit = rom::fit_arx({run}, {.max_order = 4, .sample_step = 0.0});
  // Noise-free data of order 2: orders 2 and up fit exactly; the criterion keeps order 2 or a
  // higher one with the same simulation (its extra poles cancel); the coefficients of order 2 are
  // exact to round-off.
  REQUIRE(fit.order >= 2);
  if (fit.order == 2) {
    CHECK(fit.a[0] == Approx(a1).margin(1e-8));
    CHECK(fit.a[1] == Approx(a2).margin(1e-8));
    CHECK(fit.b_alpha[0] == Approx(b[0]).margin(1e-8));
    CHECK(fit.b_rate[0] == Approx(g[0]).margin(1e-8));
    CHECK(fit.bias == Approx(c0).margin(1e-9));
  }
  const auto discrete = rom::simulate_arx(fit, run);
  double worst_discrete = 0.0;
  for (std::size_t k = 0; k < discrete.size(); ++k) {
    worst_discrete = std::max(worst_discrete, std::abs(discrete[k] - run.c_n[k]));
  }
  CHECK(worst_discrete < 1e-8);
  // The continuous (Tustin) realisation, flown by RK4 from the equilibrium of the first input,
  // follows the discrete system to O((omega h)^2): within 1 % of the signal's range after the
  // start transient (the discrete run starts from rest, not from equilibrium).
  const rom::ArxModel model(fit, linear_table(0.45, 1.7));
  const auto flown = rom::open_loop(model, run.s, run.alpha, run.rate, 0.3);
  std::vector<double> ref(run.c_n.begin() + 200, run.c_n.end()),
      got(flown.c_n.begin() + 200, flown.c_n.end());
  CHECK(rom::signal_error(ref, got).max_error_percent < 1.0);
}

TEST_CASE(
    "Indicial parameters drawn from their covariance have its mean and variance, and obey "
    "the model's constraints") {
  using Catch::Matchers::WithinAbs;
  using Catch::Matchers::WithinRel;
  rom::IndicialFit fit;
  rom::MachFit m;
  m.mach = 0.3;
  m.parameters.mach = 0.3;
  m.parameters.normal = {{0.2}, {0.1}};
  m.parameters.rate_derivative = 0.3;
  m.parameters.acceleration_derivative = -0.5;
  m.parameters.axial = {{0.5}, {0.2}};
  m.normal.parameter_names = {"a1", "b1", "C_Nq", "C_Nqdot"};
  m.normal.parameters = {0.2, 0.1, 0.3, -0.5};
  // a1 and b1 correlated (rho = 0.5); b1's sd 0.01 keeps it positive; C_Nqdot's sd 0.05.
  m.normal.covariance = {4e-4, 1e-4, 0, 0,  //
                         1e-4, 1e-4, 0, 0,  //
                         0,    0,    0, 0,  //
                         0,    0,    0, 2.5e-3};
  m.axial.parameter_names = {"a1", "b1"};
  m.axial.parameters = {0.5, 0.2};  // no covariance: kept as fitted
  fit.per_mach.push_back(m);
  std::mt19937_64 engine(5);
  std::normal_distribution<double> gauss;
  const int n = 40000;
  double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0, sd = 0, sdd = 0;
  for (int i = 0; i < n; ++i) {
    const auto p = rom::sample_indicial_parameters(fit, [&] { return gauss(engine); });
    REQUIRE(p.size() == 1);
    const double a = p[0].normal.a[0], b = p[0].normal.b[0], d = p[0].acceleration_derivative;
    REQUIRE(b > 0.0);
    REQUIRE(p[0].rate_derivative == 0.3);  // zero variance
    REQUIRE(p[0].axial.a[0] == 0.5);
    sa += a;
    sb += b;
    sd += d;
    saa += a * a;
    sbb += b * b;
    sab += a * b;
    sdd += d * d;
  }
  const double ma = sa / n, mb = sb / n, md = sd / n;
  // Standard errors: sd / sqrt(n) = 1e-4 (a1), 5e-5 (b1); variances to about 1.5 % (sqrt(2/n)).
  CHECK_THAT(ma, WithinAbs(0.2, 5e-4));
  CHECK_THAT(mb, WithinAbs(0.1, 2.5e-4));
  CHECK_THAT(md, WithinAbs(-0.5, 1e-3));
  CHECK_THAT(saa / n - ma * ma, WithinRel(4e-4, 0.05));
  CHECK_THAT(sbb / n - mb * mb, WithinRel(1e-4, 0.05));
  CHECK_THAT(sab / n - ma * mb, WithinRel(1e-4, 0.08));
  CHECK_THAT(sdd / n - md * md, WithinRel(2.5e-3, 0.05));
}

TEST_CASE("Between training Mach numbers the indicial model blends outputs, not unrelated lags") {
  // Two Mach numbers whose single lags are unrelated (time constants 10 and 0.1): halfway the
  // step response is the mean of the two, 1 - 0.25 exp(-0.1 s) - 0.25 exp(-10 s), where a blend
  // of the parameters would make one lag of b 5.05 that neither Mach number has.
  const rom::QuasiSteadyTable table({{"a", 0.3, -0.5, 1.7, -0.5, 0.0},
                                     {"b", 0.3, 0.5, 1.7, 0.5, 0.0},
                                     {"c", 0.7, -0.5, 1.7, -0.5, 0.0},
                                     {"d", 0.7, 0.5, 1.7, 0.5, 0.0}},
                                    {.mirror_one_sided = false});
  rom::IndicialParameters slow{0.3, {{0.5}, {0.1}}, 0.2, -0.3, {}, {{0.5}, {0.2}}};
  rom::IndicialParameters fast{0.7, {{0.5}, {10.0}}, 0.4, -0.1, {}, {{0.5}, {0.2}}};
  const rom::IndicialModel model(table, {slow, fast});
  CHECK(model.internal_state_count() == 4);  // each Mach number's own lags
  const auto b = model.bracket(0.5);
  CHECK(b.lo == 0);
  CHECK(b.hi == 1);
  CHECK(b.w == Approx(0.5));
  CHECK(model.bracket(0.2).w == 0.0);
  CHECK(model.bracket(0.9).lo == 1);
  CHECK(model.c_n_per_acceleration(0.5) == Approx(-0.2));
  // A 0.01 rad step of alpha at s = 0 (c_n = alpha on the table): c_n / 0.01 is phi.
  std::vector<double> s, alpha, rate;
  for (int k = 0; k <= 4000; ++k) {
    s.push_back(0.01 * k);
    alpha.push_back(k == 0 ? 0.0 : 0.01);
    rate.push_back(0.0);
  }
  const auto c = model.predict(s, alpha, rate, 0.5);
  for (const std::size_t k : {50u, 200u, 1000u, 4000u}) {
    const double expected = 1.0 - 0.25 * std::exp(-0.1 * s[k]) - 0.25 * std::exp(-10.0 * s[k]);
    // The lag states see the step as a ramp over the first sample (first-order hold), which
    // delays each lag by h / 2: a b h / 2 exp(-b s), 1.25e-4 for b 0.1 and 1.25e-2 exp(-10 s)
    // for b 10, 2.1e-4 together at s 0.5.
    CHECK(c.c_n[k] / 0.01 == Approx(expected).margin(3e-4));
    CHECK(model.normal_step_response(s[k], 0.5) == Approx(expected).margin(1e-12));
  }
  // Flown through the AeroModel interface the same: outputs blended, each Mach's states its own.
  const auto flown = rom::open_loop(model, s, alpha, rate, 0.5, {});
  double worst = 0.0;
  for (std::size_t k = 0; k < s.size(); ++k)
    worst = std::max(worst, std::abs(c.c_n[k] - flown.c_n[k]));
  CHECK(worst < 1e-6);
}
