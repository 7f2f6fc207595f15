#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "dynamics/harmonic_analysis.hpp"
#include "dynamics/motion_profile.hpp"
#include "dynamics/newmark.hpp"

using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using dynamics::MotionKind;

namespace {

constexpr double kDeg = M_PI / 180.0;

dynamics::MotionProfile profile(MotionKind kind) {
  dynamics::MotionProfile p;
  p.kind = kind;
  p.mean_rad = 2.0 * kDeg;
  p.amplitude_rad = 5.0 * kDeg;
  p.reduced_frequency = 0.2;
  p.final_reduced_frequency = 0.8;
  p.duration = 20.0;
  p.rise_time = 1.5;
  p.rate = 0.02;
  p.unit_time = 3.0;
  p.start_time = 1.0;
  return p;
}

}  // namespace

TEST_CASE("Forced motions give theta with its rate and acceleration") {
  // Each profile's rate and acceleration against central differences of theta and rate
  // (h = 1e-4: truncation ~1e-8 of the values here).
  for (auto kind : {MotionKind::sinusoid, MotionKind::step, MotionKind::ramp, MotionKind::chirp,
                    MotionKind::multistep_3211}) {
    const auto p = profile(kind);
    REQUIRE_FALSE(p.validate());
    const double h = 1e-4;
    double worst_rate = 0.0, worst_acc = 0.0;
    for (double s = 0.0; s < 40.0; s += 0.173) {
      const auto v = p.at(s), plus = p.at(s + h), minus = p.at(s - h);
      worst_rate = std::max(worst_rate, std::abs((plus.theta - minus.theta) / (2 * h) - v.rate));
      worst_acc =
          std::max(worst_acc, std::abs((plus.rate - minus.rate) / (2 * h) - v.acceleration));
    }
    INFO(dynamics::to_string(kind)
         << ": rate error " << worst_rate << ", acceleration error " << worst_acc);
    CHECK(worst_rate < 1e-6);
    CHECK(worst_acc < 1e-5);
    CHECK(p.at(0.5).theta == p.mean_rad);  // at rest before the start
    CHECK(dynamics::motion_kind_from_string(dynamics::to_string(kind)) == kind);
  }
  // Shapes: the step ends at mean + amplitude; the ramp's rate is `rate` after the rise and its
  // angle rate (s - start - rise/2); the 3211's levels are +1, -1, +1, -1, 0 steps.
  const auto step = profile(MotionKind::step);
  CHECK_THAT(step.at(10.0).theta, WithinAbs(7.0 * kDeg, 1e-15));
  const auto ramp = profile(MotionKind::ramp);
  CHECK_THAT(ramp.at(10.0).rate, WithinAbs(0.02, 1e-15));
  CHECK_THAT(ramp.at(10.0).theta, WithinAbs(2.0 * kDeg + 0.02 * (9.0 - 0.75), 1e-14));
  const auto m = profile(MotionKind::multistep_3211);
  const double u = m.unit_time;
  const double levels[] = {1, -1, 1, -1, 0};
  const double middles[] = {1.5 * u, 4 * u, 5.5 * u, 6.5 * u, 9 * u};
  for (int i = 0; i < 5; ++i) {
    CHECK_THAT(m.at(1.0 + middles[i]).theta, WithinAbs(m.mean_rad + levels[i] * 5.0 * kDeg, 1e-14));
  }
  auto bad = profile(MotionKind::multistep_3211);
  bad.unit_time = 1.0;
  CHECK(bad.validate());
}

TEST_CASE("The first harmonic of a forced response gives its phase lead and Eq. (5)'s A1, A2") {
  // Synthetic response: c_n = c0 + a (theta - mean) + b theta'/k + a shedding-like tone at 3.3 k
  // + noise; the harmonic's in- and out-of-phase parts are a and b per radian, the lead
  // atan2(b, a), and A2 = k^2 + a, A1 = b / k (the neutral solution of Eq. 5).
  const double k = 0.25, amp = 4.0 * kDeg, a = -3.0, b = 0.4, c0 = 0.05;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<double> s, theta, c_n;
  for (double t = 0.0; t <= 8 * 2 * M_PI / k; t += 0.1) {
    s.push_back(t + 3.0);  // the motion starts at s0 = 3
    theta.push_back(1.0 * kDeg + amp * std::sin(k * t));
    c_n.push_back(c0 + a * amp * std::sin(k * t) + b * amp * std::cos(k * t) +
                  0.02 * std::sin(3.3 * k * t + 0.4) + noise(rng));
  }
  const auto r = dynamics::analyse_forced_sinusoid(s, theta, c_n, k, 3.0, 2.0);
  CHECK(r.cycles == 5);  // the samples end just short of 8 periods: 2 transient + 5 whole
  CHECK_THAT(r.theta_amplitude_rad, WithinRel(amp, 1e-6));
  // Noise 0.01 over ~2800 samples: the per-radian parts to ~0.05 (a few standard errors).
  CHECK_THAT(r.in_phase_per_rad, WithinAbs(a, 0.05));
  CHECK_THAT(r.out_of_phase_per_rad, WithinAbs(b, 0.05));
  CHECK_THAT(r.phase_lead_deg, WithinAbs(std::atan2(b, a) * 180.0 / M_PI, 1.0));
  CHECK_THAT(r.restoring_phase_lead_deg, WithinAbs(std::atan2(-b, -a) * 180.0 / M_PI, 1.0));
  CHECK_THAT(r.a2, WithinAbs(k * k + a, 0.05));
  CHECK_THAT(r.a1, WithinAbs(b / k, 0.2));
  // Each of the 5 cycles on its own: the same A1 to within the tone's and noise's share, and the
  // window's A1 near their mean (exactly the mean for a whole number of steps per period; here
  // 251.3 steps per period).
  REQUIRE(r.cycle_a1.size() == 5);
  double mean = 0.0;
  for (const double v : r.cycle_a1) {
    CHECK_THAT(v, WithinAbs(b / k, 0.4));
    mean += v / 5.0;
  }
  CHECK_THAT(r.a1, WithinAbs(mean, 0.02));
  CHECK(r.cycle_a1_min() <= r.a1);
  CHECK(r.cycle_a1_max() >= r.a1);
  CHECK_THROWS_AS(dynamics::analyse_forced_sinusoid(s, theta, c_n, k, 3.0, 7.5),
                  std::invalid_argument);
}

TEST_CASE("Eq. (5) with A1, A2 from a forced sine is neutral: A1 - 10 % diverges, + 10 % decays") {
  // The paper's Section III check on a linear aerodynamic model c_n = a theta + b' theta'
  // (stiffness a < 0, negative damping b' > 0): the forced sine at k gives A1, A2; a free run of
  // theta'' + A1 theta' + A2 theta = c_n then keeps its amplitude (here within 0.5 % over 10
  // cycles), and loses or gains it when A1 is changed by 10 %.
  const double k = 0.3, a = -2.0, b_rate = 0.15;
  std::vector<double> s, theta, c_n;
  const double amp = 3.0 * kDeg;
  for (double t = 0.0; t <= 5 * 2 * M_PI / k; t += 0.05) {
    s.push_back(t);
    theta.push_back(amp * std::sin(k * t));
    c_n.push_back(a * amp * std::sin(k * t) + b_rate * amp * k * std::cos(k * t));
  }
  const auto r = dynamics::analyse_forced_sinusoid(s, theta, c_n, k, 0.0, 1.0);
  CHECK_THAT(r.a1, WithinAbs(b_rate, 1e-6));
  CHECK_THAT(r.a2, WithinAbs(k * k + a, 1e-6));
  // A periodic response: every cycle gives the same A1.
  CHECK_THAT(r.cycle_a1_max() - r.cycle_a1_min(), WithinAbs(0.0, 1e-6));
  auto amplitude_ratio = [&](double a1) {
    // theta'' + (a1 - b') theta' + (A2 - a) theta = 0 by Newmark, 10 periods, small step.
    Eigen::MatrixXd m(1, 1), c(1, 1), kk(1, 1);
    m << 1.0;
    c << a1 - b_rate;
    kk << r.a2 - a;
    dynamics::Newmark newmark(m, c, kk);
    newmark.initialize(0.0, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, amp * k),
                       Eigen::VectorXd::Zero(1));
    const double period = 2 * M_PI / k, dt = period / 400;
    double first = 0.0, last = 0.0;
    for (int i = 1; i <= 4000; ++i) {
      newmark.step(dt, [](double, const Eigen::VectorXd&, const Eigen::VectorXd&) {
        return Eigen::VectorXd::Zero(1);
      });
      const double th = std::abs(newmark.state().q(0));
      if (i <= 400) first = std::max(first, th);
      if (i > 3600) last = std::max(last, th);
    }
    return last / first;
  };
  CHECK_THAT(amplitude_ratio(r.a1), WithinAbs(1.0, 0.005));
  CHECK(amplitude_ratio(0.9 * r.a1) > 1.2);
  CHECK(amplitude_ratio(1.1 * r.a1) < 0.8);
}

TEST_CASE("A free response's period and peak growth come from its zero crossings") {
  // theta = exp(-zeta w s) sin(w_d s) with zeta = 0.05, w = 0.4: period 2 pi / w_d and a
  // growth per cycle of exp(-2 pi zeta w / w_d), recovered within 0.5 % (sampling at 1/200
  // of a period shifts the peaks slightly).
  const double zeta = 0.05, w = 0.4, wd = w * std::sqrt(1 - zeta * zeta);
  std::vector<double> s, theta;
  for (double t = 0.0; t < 6 * 2 * M_PI / wd; t += 2 * M_PI / wd / 200) {
    s.push_back(t);
    theta.push_back(0.01 + 0.05 * std::exp(-zeta * w * t) * std::sin(wd * t));
  }
  const auto r = dynamics::analyse_free_response(s, theta, 0.01, 0.1);
  CHECK_THAT(r.period, WithinRel(2 * M_PI / wd, 1e-3));
  CHECK_THAT(r.growth_per_cycle, WithinRel(std::exp(-2 * M_PI * zeta * w / wd), 5e-3));
  CHECK_THAT(r.damping_ratio, WithinRel(zeta * w / wd, 2e-2));
  CHECK(r.half_cycles >= 10);
  CHECK_THROWS_AS(dynamics::analyse_free_response({0, 1, 2}, {1, 1, 1}), std::invalid_argument);
}

TEST_CASE("A free response about an unknown offset: the equilibrium from its extrema") {
  // theta = m + A exp(-zeta w s) cos(w_d s): successive extrema are pi / w_d apart and
  // e_k - m = -rho (e_(k-1) - m) with rho = exp(-pi zeta w / w_d) exactly, so the line through
  // them gives m (to the sampling of the peaks, 1/400 of a period here: 1e-5 of A) and the
  // damping ratio zeta w / w_d. About 0 the same signal's peaks alternate in size (m is 30 % of
  // A) and its damping ratio is wrong by more than 0.02.
  const double zeta = 0.05, w = 0.4, wd = w * std::sqrt(1 - zeta * zeta), m = 0.03, a = 0.1;
  std::vector<double> s, theta;
  for (double t = 0.0; t < 4 * 2 * M_PI / wd; t += 2 * M_PI / wd / 400) {
    s.push_back(t);
    theta.push_back(m + a * std::exp(-zeta * w * t) * std::cos(wd * t));
  }
  const auto r = dynamics::analyse_free_response_about_equilibrium(s, theta);
  CHECK_THAT(r.equilibrium, WithinAbs(m, 1e-5));
  CHECK_THAT(r.damping_ratio, WithinAbs(zeta * w / wd, 1e-3));
  CHECK_THAT(r.period, WithinRel(2 * M_PI / wd, 2e-3));
  const auto about_zero = dynamics::analyse_free_response(s, theta);
  CHECK(std::abs(about_zero.damping_ratio - zeta * w / wd) > 0.02);
  // Without an offset the estimate stays at 0 and the result is that of the plain analysis.
  for (auto& v : theta) v -= m;
  const auto centred = dynamics::analyse_free_response_about_equilibrium(s, theta);
  CHECK_THAT(centred.equilibrium, WithinAbs(0.0, 1e-5));
  CHECK_THAT(centred.damping_ratio, WithinAbs(zeta * w / wd, 1e-3));
}

TEST_CASE("A free response that crosses 0 only at its start: the equilibrium from its mean") {
  // The same decaying oscillation with an offset m of 80 % of A: it passes 0 once, on its first
  // swing (its next peak is m + 0.73 A < 0), so the analysis about 0 has too few crossings; the
  // record's mean starts the estimate instead and the line through the extrema gives m to the
  // sampling of the peaks (1/400 of a period), the damping ratio to 1e-3.
  const double zeta = 0.05, w = 0.4, wd = w * std::sqrt(1 - zeta * zeta), m = -0.08, a = 0.1;
  std::vector<double> s, theta;
  for (double t = 0.0; t < 4 * 2 * M_PI / wd; t += 2 * M_PI / wd / 400) {
    s.push_back(t);
    theta.push_back(m + a * std::exp(-zeta * w * t) * std::cos(wd * t));
  }
  CHECK_THROWS_AS(dynamics::analyse_free_response(s, theta), std::invalid_argument);
  const auto r = dynamics::analyse_free_response_about_equilibrium(s, theta);
  CHECK_THAT(r.equilibrium, WithinAbs(m, 1e-5));
  CHECK_THAT(r.damping_ratio, WithinAbs(zeta * w / wd, 1e-3));
  CHECK_THAT(r.period, WithinRel(2 * M_PI / wd, 2e-3));
  CHECK(r.half_cycles >= 6);
  // A record that never oscillates still says so.
  CHECK_THROWS_AS(dynamics::analyse_free_response_about_equilibrium({0, 1, 2, 3}, {0, 1, 2, 3}),
                  std::invalid_argument);
}
