#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <numbers>

#include "dynamics/flexibility.hpp"
#include "support/descent_fixtures.hpp"

using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using dynamics::Formulation;

namespace {

dynamics::TrajectoryOptions precise(double end_time_s) {
  dynamics::TrajectoryOptions options;
  options.end_time_s = end_time_s;
  options.end_altitude_m.reset();
  options.output_interval_s = 0.1;
  options.relative_tolerance = 1e-11;
  options.velocity_tolerance_m_s = 1e-10;
  options.position_tolerance_m = 1e-9;
  return options;
}

/// A test double with one internal state s' = -s / tau (s(0) = 1) and constant c_a.
class DecayingLagModel final : public dynamics::AeroModel {
 public:
  explicit DecayingLagModel(double tau_s) : tau_s_(tau_s) {}
  std::string name() const override { return "decaying-lag"; }
  int internal_state_count() const override { return 1; }
  void initial_internal_states(const dynamics::AeroInput&, std::span<double> s) const override {
    s[0] = 1.0;
  }
  dynamics::AeroCoefficients evaluate(const dynamics::AeroInput&, std::span<const double> s,
                                      std::span<double> rate) const override {
    rate[0] = -s[0] / tau_s_;
    return {0.5, 0.0, 0.0};
  }

 private:
  double tau_s_;
};

/// A model that breaks: non-finite loads after 1 s.
class BrokenModel final : public dynamics::AeroModel {
 public:
  std::string name() const override { return "broken"; }
  int internal_state_count() const override { return 0; }
  void initial_internal_states(const dynamics::AeroInput&, std::span<double>) const override {}
  dynamics::AeroCoefficients evaluate(const dynamics::AeroInput& in, std::span<const double>,
                                      std::span<double>) const override {
    return {in.time_s > 1.0 ? std::numeric_limits<double>::quiet_NaN() : 0.5, 0.0, 0.0};
  }
};

}  // namespace

TEST_CASE("A constant-drag vertical descent follows the closed-form tanh velocity history") {
  const double rho = 1.0, g = 9.81, c_a = 0.8, v0 = 5.0;
  for (const auto formulation : {Formulation::paper, Formulation::consistent}) {
    const auto model = support::constant_air_descent(formulation, rho, g);
    const dynamics::AnalyticQuasiSteadyModel aero(support::simple_aero(c_a, 0.0));
    dynamics::TrajectorySimulator simulator(model, aero, precise(60.0));
    dynamics::InitialConditions initial;
    initial.altitude_m = 10000.0;
    initial.speed_m_s = v0;
    const auto result = simulator.run(initial);
    REQUIRE(result.termination == dynamics::Termination::end_time);

    // m x'' = W - k x'^2 with k = rho c_a S / 2; paper: m = m_s, W = m_t g (Eq. 2 as printed);
    // consistent: m = m_t, W = m_s g. v(t) = v_t tanh(W t / (m v_t) + atanh(v0 / v_t)) with the
    // terminal speed v_t = sqrt(W / k) = sqrt(2 m g / (rho C_D S)) (reference/verification.md).
    const auto m = dynamics::mass_properties(model.system, rho);
    const double inertia = formulation == Formulation::paper ? m.structural_kg() : m.total_kg();
    const double weight =
        (formulation == Formulation::paper ? m.total_kg() : m.structural_kg()) * g;
    const double k = 0.5 * rho * c_a * dynamics::ParachuteSystem::reference_area_m2(4.4);
    const double v_t = std::sqrt(weight / k);
    const auto& h = result.history;
    double worst = 0.0;
    for (size_t i = 0; i < h.time_s.size(); ++i) {
      const double exact =
          v_t * std::tanh(weight * h.time_s[i] / (inertia * v_t) + std::atanh(v0 / v_t));
      worst = std::max(worst, std::abs(h.x_rate_m_s[i] - exact) / exact);
    }
    CHECK(worst < 1e-7);
    CHECK_THAT(h.x_rate_m_s.back(), WithinRel(v_t, 1e-7));
    CHECK_THAT(h.z_m.back(), WithinAbs(0.0, 1e-12));
    CHECK(h.theta_rad.back() == 0.0);
  }
}

TEST_CASE("The end-altitude event stops the descent on the ground") {
  const auto model = support::constant_air_descent(Formulation::consistent, 1.0, 9.81);
  const dynamics::AnalyticQuasiSteadyModel aero(support::simple_aero(0.8, 0.0));
  auto options = precise(600.0);
  options.end_altitude_m = 0.0;
  dynamics::TrajectorySimulator simulator(model, aero, options);
  dynamics::InitialConditions initial;
  initial.altitude_m = 100.0;
  initial.speed_m_s = 10.0;
  const auto result = simulator.run(initial);
  CHECK(result.termination == dynamics::Termination::end_altitude);
  CHECK_THAT(result.history.altitude_m.back(), WithinAbs(0.0, 1e-6));
  CHECK(result.final_time_s < 600.0);
}

TEST_CASE("The theta-limit event stops a statically unstable canopy at the limit") {
  const auto model = support::constant_air_descent(Formulation::consistent, 1.0, 9.81);
  const dynamics::AnalyticQuasiSteadyModel aero(support::simple_aero(0.8, +2.0));  // unstable
  auto options = precise(120.0);
  options.theta_limit_rad = 30.0 * std::numbers::pi / 180.0;
  dynamics::TrajectorySimulator simulator(model, aero, options);
  dynamics::InitialConditions initial;
  initial.altitude_m = 10000.0;
  initial.speed_m_s = 12.0;
  initial.theta_rad = 0.01;
  const auto result = simulator.run(initial);
  REQUIRE(result.termination == dynamics::Termination::theta_limit);
  CHECK_THAT(std::abs(result.final_state.theta_rad), WithinAbs(options.theta_limit_rad, 1e-7));
}

TEST_CASE("The integrator carries an aero model's internal states with the motion") {
  const auto model = support::constant_air_descent(Formulation::consistent, 1.0, 9.81);
  const DecayingLagModel aero(2.0);
  dynamics::TrajectorySimulator simulator(model, aero, precise(5.0));
  dynamics::InitialConditions initial;
  initial.altitude_m = 1000.0;
  initial.speed_m_s = 10.0;
  const auto result = simulator.run(initial);
  REQUIRE(result.final_internal_states.size() == 1);
  // s(t) = exp(-t / tau).
  CHECK_THAT(result.final_internal_states[0], WithinRel(std::exp(-5.0 / 2.0), 1e-8));
}

TEST_CASE("A non-finite load ends the trajectory as failed with a reason, without throwing") {
  const auto model = support::constant_air_descent(Formulation::consistent, 1.0, 9.81);
  const BrokenModel aero;
  dynamics::TrajectorySimulator simulator(model, aero, precise(5.0));
  dynamics::InitialConditions initial;
  initial.altitude_m = 1000.0;
  initial.speed_m_s = 10.0;
  const auto result = simulator.run(initial);
  CHECK(result.termination == dynamics::Termination::failed);
  CHECK_THAT(result.message, Catch::Matchers::Contains("non-finite"));
  CHECK(result.final_time_s <= 1.0 + 1e-9);
}

TEST_CASE("A flexible canopy breathes by Eq. (4) at the local dynamic pressure") {
  auto model = support::constant_air_descent(Formulation::consistent, 0.0137, 3.71);
  model.flexible = true;
  const dynamics::AnalyticQuasiSteadyModel aero(support::simple_aero(0.6, 0.0));
  dynamics::TrajectorySimulator simulator(model, aero, precise(2.0));
  dynamics::InitialConditions initial;
  initial.altitude_m = 1000.0;
  initial.speed_m_s = 103.6;
  const auto result = simulator.run(initial);
  const auto& h = result.history;
  for (size_t i = 0; i < h.time_s.size(); ++i) {
    const auto shape = dynamics::breathing_shape(model.system, h.dynamic_pressure_pa[i], 0.6);
    CHECK_THAT(h.diameter_m[i], WithinRel(shape.diameter_m, 1e-14));
  }
  // At the paper's M 0.43 point (q = 73.5 Pa), Delta D / D is about 0.43 % (facts.md item 5).
  CHECK_THAT(h.diameter_m.front() / 4.4 - 1.0, WithinRel(0.0043, 0.02));
}

TEST_CASE("The simulator rejects invalid options before integrating") {
  const auto model = support::constant_air_descent(Formulation::consistent, 1.0, 9.81);
  const dynamics::AnalyticQuasiSteadyModel aero(support::simple_aero(0.8, 0.0));
  auto options = precise(5.0);
  options.relative_tolerance = -1.0;
  CHECK_THROWS_AS(dynamics::TrajectorySimulator(model, aero, options), std::invalid_argument);
  auto bad_model = model;
  bad_model.system.canopy_mass_kg = 0.0;
  CHECK_THROWS_AS(dynamics::TrajectorySimulator(bad_model, aero, precise(5.0)),
                  std::invalid_argument);
}

TEST_CASE("The largest |theta| and theta's extrema are found between outputs, and with none") {
  // An undamped gravity pendulum (c_n = 0, constant air) released at theta = 0 with a rate
  // w0 = 0.01 rad/s swings to w0 / sqrt(k) (k the gravity stiffness; linear to 1e-5 at this
  // amplitude) a quarter period later, between the start and the end. Without outputs
  // (output_interval_s = 0, as in Monte-Carlo studies) the largest |theta| is still that
  // amplitude, found by the integrator's root finding on theta's rate; it agrees with the
  // maximum over a dense history (outputs every 1 ms, which misses the peak by up to
  // (omega dt)^2 / 8 = 1.4e-7 relative) to 1e-6.
  const double g = 9.81;
  const auto model = support::constant_air_descent(Formulation::consistent, 1.0, g);
  const dynamics::AnalyticQuasiSteadyModel aero(support::simple_aero(0.8, 0.0));
  dynamics::InitialConditions initial;
  initial.altitude_m = 10000.0;
  initial.speed_m_s = 10.0;
  initial.theta_rate_rad_s = 0.01;
  auto none = precise(20.0);
  none.output_interval_s = 0.0;
  auto dense = precise(20.0);
  dense.output_interval_s = 1e-3;
  const auto a = dynamics::TrajectorySimulator(model, aero, none).run(initial);
  const auto b = dynamics::TrajectorySimulator(model, aero, dense).run(initial);
  REQUIRE(a.termination == dynamics::Termination::end_time);
  const auto m = dynamics::mass_properties(model.system, 1.0);
  const double k = dynamics::pendulum_stiffness_per_s2(m, model.system.riser_length_m, g);
  const double amplitude = initial.theta_rate_rad_s / std::sqrt(k);
  CHECK_THAT(a.max_abs_theta_rad, WithinRel(amplitude, 1e-4));
  double dense_max = 0.0;
  for (double t : b.history.theta_rad) dense_max = std::max(dense_max, std::abs(t));
  CHECK_THAT(a.max_abs_theta_rad, WithinRel(dense_max, 1e-6));
  // (The ends alone, theta 0 and 0.93 of the amplitude at 20 s, would miss it by 7 %.)
  // The extrema: every half period pi / sqrt(k), alternating in sign, each of the amplitude.
  REQUIRE(a.extremum_time_s.size() >= 3);
  const double half_period = std::acos(-1.0) / std::sqrt(k);
  for (size_t i = 0; i < a.extremum_time_s.size(); ++i) {
    CHECK_THAT(a.extremum_time_s[i], WithinRel((static_cast<double>(i) + 0.5) * half_period, 1e-4));
    CHECK_THAT(std::abs(a.extremum_theta_rad[i]), WithinRel(amplitude, 1e-4));
    if (i > 0) CHECK(a.extremum_theta_rad[i] * a.extremum_theta_rad[i - 1] < 0.0);
  }
  // Both runs follow the same path: the end states agree to 1e-6 of the amplitude (the
  // tolerances are 1e-11 relative, 1e-9 rad absolute).
  CHECK_THAT(a.final_state.theta_rad, WithinAbs(b.final_state.theta_rad, 1e-6 * amplitude));
}
