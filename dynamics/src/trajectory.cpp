#include "dynamics/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "cvode_solver.hpp"
#include "dynamics/flexibility.hpp"

namespace dynamics {
namespace {

constexpr int kMotionStates = 6;  // theta, theta', x, z, x', z'

bool finite_positive(double v) { return v > 0.0 && std::isfinite(v); }

void reserve(TrajectoryHistory& h, size_t n) {
  for (auto* v :
       {&h.time_s, &h.theta_rad, &h.theta_rate_rad_s, &h.theta_accel_rad_s2, &h.x_m, &h.z_m,
        &h.x_rate_m_s, &h.z_rate_m_s, &h.altitude_m, &h.speed_m_s, &h.mach, &h.dynamic_pressure_pa,
        &h.angle_of_attack_rad, &h.c_a, &h.c_n, &h.c_m, &h.diameter_m, &h.added_mass_kg}) {
    v->reserve(n);
  }
}

}  // namespace

std::optional<std::string> DescentModel::validate() const {
  if (auto p = system.validate()) return "system: " + *p;
  if (auto p = damping.validate()) return "damping: " + *p;
  if (auto p = atmosphere.validate()) return "atmosphere: " + *p;
  return std::nullopt;
}

std::optional<std::string> InitialConditions::validate() const {
  if (!std::isfinite(altitude_m)) return "altitude_m must be finite";
  if (!(speed_m_s >= 0.0) || !std::isfinite(speed_m_s)) return "speed_m_s must be >= 0";
  if (!std::isfinite(flight_path_angle_rad)) return "flight_path_angle must be finite";
  if (!std::isfinite(theta_rad) || std::abs(theta_rad) >= 1.5707963267948966) {
    return "theta must be finite and below 90 deg in magnitude";
  }
  if (!std::isfinite(theta_rate_rad_s)) return "theta_rate must be finite";
  return std::nullopt;
}

std::optional<std::string> TrajectoryOptions::validate() const {
  if (!finite_positive(end_time_s)) return "end_time_s must be > 0";
  if (end_altitude_m && !std::isfinite(*end_altitude_m)) return "end_altitude_m must be finite";
  if (!finite_positive(theta_limit_rad)) return "theta_limit must be > 0";
  if (!std::isfinite(output_interval_s)) return "output_interval_s must be finite";
  if (!(relative_tolerance > 0.0 && relative_tolerance < 1e-1)) {
    return "relative_tolerance must be in (0, 0.1)";
  }
  for (double a : {angle_tolerance_rad, rate_tolerance_rad_s, position_tolerance_m,
                   velocity_tolerance_m_s, internal_state_tolerance}) {
    if (!finite_positive(a)) return "absolute tolerances must be > 0";
  }
  if (max_steps < 1) return "max_steps must be >= 1";
  return std::nullopt;
}

std::string to_string(Termination termination) {
  switch (termination) {
    case Termination::end_time:
      return "end_time";
    case Termination::end_altitude:
      return "end_altitude";
    case Termination::theta_limit:
      return "theta_limit";
    case Termination::failed:
      return "failed";
  }
  return "failed";
}

/// Everything the right-hand side needs, and the diagnostics it can report at one instant.
class TrajectorySimulator::Impl {
 public:
  Impl(const DescentModel& model, const AeroModel& aero, TrajectoryOptions options)
      : model_(model),
        aero_(aero),
        options_(options),
        atmosphere_(model.atmosphere),
        internal_count_(aero.internal_state_count()),
        solver_(
            kMotionStates + internal_count_,
            options.method == IntegrationMethod::bdf ? cvode::Method::bdf : cvode::Method::adams,
            &Impl::rhs_callback, &Impl::roots_callback,
            // The end altitude and the theta limit, each falling through zero; theta's extrema
            // (its rate through zero, either way).
            {-1, -1, 0}, this, options.compiled_vector_kernels) {}

  TrajectoryResult run(const InitialConditions& initial);

 private:
  struct Diagnostics {
    AtmosphereState air;
    MassProperties masses;
    AeroInput input;
    AeroCoefficients coefficients;
    double diameter_m = 0.0;
    double altitude_m = 0.0;
  };

  /// dy/dt at (t, y); returns false (with message_) on a non-finite result.
  bool derivatives(double t, std::span<const double> y, std::span<double> dydt, Diagnostics* d);
  AeroInput aero_input(double t, std::span<const double> y, const AtmosphereState& air,
                       const MassProperties& masses) const;
  void record(double t, std::span<const double> y, TrajectoryHistory& h);

  static int rhs_callback(sunrealtype t, N_Vector y, N_Vector ydot, void* data) {
    auto* self = static_cast<Impl*>(data);
    const std::span<const double> ys(N_VGetArrayPointer(y), static_cast<size_t>(N_VGetLength(y)));
    const std::span<double> yd(N_VGetArrayPointer(ydot), static_cast<size_t>(N_VGetLength(ydot)));
    return self->derivatives(t, ys, yd, nullptr) ? 0 : -1;
  }

  static int roots_callback(sunrealtype, N_Vector y, sunrealtype* g, void* data) {
    const auto* self = static_cast<Impl*>(data);
    const double* ys = N_VGetArrayPointer(y);
    const double altitude = self->initial_altitude_m_ - ys[2];
    g[0] = self->options_.end_altitude_m ? altitude - *self->options_.end_altitude_m : 1.0;
    g[1] = self->options_.theta_limit_rad - std::abs(ys[0]);
    g[2] = ys[1];
    return 0;
  }

  const DescentModel& model_;
  const AeroModel& aero_;
  TrajectoryOptions options_;
  Atmosphere atmosphere_;
  int internal_count_;
  cvode::Solver solver_;
  double initial_altitude_m_ = 0.0;
  std::string message_;
  std::vector<double> record_buffer_;
};

AeroInput TrajectorySimulator::Impl::aero_input(double t, std::span<const double> y,
                                                const AtmosphereState& air,
                                                const MassProperties& masses) const {
  AeroInput in;
  in.time_s = t;
  in.theta_rad = y[0];
  in.theta_rate_rad_s = y[1];
  const double vx = y[4], vz = y[5];
  in.speed_m_s = std::hypot(vx, vz);
  const double path_angle = in.speed_m_s > 0.0 ? std::atan2(vz, vx) : 0.0;
  in.angle_of_attack_rad = y[0] - path_angle;
  in.mach = in.speed_m_s / air.speed_of_sound_m_s;
  in.dynamic_pressure_pa = 0.5 * air.density_kg_m3 * in.speed_m_s * in.speed_m_s;
  in.diameter_m = model_.system.canopy_diameter_m;
  in.canopy_arm_m = canopy_arm_m(masses, model_.system.riser_length_m);
  return in;
}

bool TrajectorySimulator::Impl::derivatives(double t, std::span<const double> y,
                                            std::span<double> dydt, Diagnostics* d) {
  const double altitude = initial_altitude_m_ - y[2];
  const AtmosphereState air = atmosphere_.at(altitude);
  const MassProperties masses = mass_properties(model_.system, air.density_kg_m3);
  const AeroInput input = aero_input(t, y, air, masses);
  const auto internal = y.subspan(kMotionStates);
  const auto internal_rate = dydt.subspan(kMotionStates);
  const AeroCoefficients c = aero_.evaluate(input, internal, internal_rate);
  // The coefficients are on the dynamic pressure of the point whose flow the model takes (the
  // canopy's own for the analytic model). Quasi-static breathing (Eq. 4) scales the reference
  // area; c_a plays the paper's c_d.
  const double q = aero_.flow_for(input).dynamic_pressure_pa;
  const double diameter = model_.flexible ? breathing_shape(model_.system, q, c.c_a).diameter_m
                                          : model_.system.canopy_diameter_m;
  const double q_s = q * ParachuteSystem::reference_area_m2(diameter);
  const AxisLoads loads{q_s * c.c_a, q_s * c.c_n};
  const double k =
      pendulum_stiffness_per_s2(masses, model_.system.riser_length_m, air.gravity_m_s2);
  const MotionState s{y[0], y[1], y[2], y[3], y[4], y[5]};
  const Accelerations acc =
      accelerations(model_.formulation, masses, model_.system.riser_length_m, air.gravity_m_s2, s,
                    loads, model_.damping.coefficient_per_s(k));
  dydt[0] = y[1];
  dydt[1] = acc.theta_rad_s2;
  dydt[2] = y[4];
  dydt[3] = y[5];
  dydt[4] = acc.x_m_s2;
  dydt[5] = acc.z_m_s2;
  for (double v : dydt) {
    if (!std::isfinite(v)) {
      message_ = "non-finite equations of motion at t = " + std::to_string(t) +
                 " s (theta = " + std::to_string(y[0]) +
                 " rad, altitude = " + std::to_string(altitude) + " m)";
      return false;
    }
  }
  if (d != nullptr) *d = {air, masses, input, c, diameter, altitude};
  return true;
}

void TrajectorySimulator::Impl::record(double t, std::span<const double> y, TrajectoryHistory& h) {
  std::vector<double>& dydt = record_buffer_;
  dydt.resize(y.size());
  Diagnostics d;
  if (!derivatives(t, y, dydt, &d)) return;
  h.time_s.push_back(t);
  h.theta_rad.push_back(y[0]);
  h.theta_rate_rad_s.push_back(y[1]);
  h.theta_accel_rad_s2.push_back(dydt[1]);
  h.x_m.push_back(y[2]);
  h.z_m.push_back(y[3]);
  h.x_rate_m_s.push_back(y[4]);
  h.z_rate_m_s.push_back(y[5]);
  h.altitude_m.push_back(d.altitude_m);
  h.speed_m_s.push_back(d.input.speed_m_s);
  h.mach.push_back(d.input.mach);
  h.dynamic_pressure_pa.push_back(d.input.dynamic_pressure_pa);
  h.angle_of_attack_rad.push_back(d.input.angle_of_attack_rad);
  h.c_a.push_back(d.coefficients.c_a);
  h.c_n.push_back(d.coefficients.c_n);
  h.c_m.push_back(d.coefficients.c_m);
  h.diameter_m.push_back(d.diameter_m);
  h.added_mass_kg.push_back(d.masses.added_kg);
}

TrajectoryResult TrajectorySimulator::Impl::run(const InitialConditions& initial) {
  TrajectoryResult result;
  if (const auto problem = initial.validate()) {
    result.message = "initial conditions: " + *problem;
    return result;
  }
  initial_altitude_m_ = initial.altitude_m;
  message_.clear();
  const size_t n = static_cast<size_t>(kMotionStates + internal_count_);
  std::vector<double> y0(n, 0.0);
  y0[0] = initial.theta_rad;
  y0[1] = initial.theta_rate_rad_s;
  y0[4] = initial.speed_m_s * std::cos(initial.flight_path_angle_rad);
  y0[5] = initial.speed_m_s * std::sin(initial.flight_path_angle_rad);
  if (internal_count_ > 0) {
    const AtmosphereState air = atmosphere_.at(initial.altitude_m);
    const MassProperties masses = mass_properties(model_.system, air.density_kg_m3);
    aero_.initial_internal_states(aero_input(0.0, y0, air, masses),
                                  std::span<double>(y0).subspan(kMotionStates));
  }
  std::vector<double> atol(n, options_.internal_state_tolerance);
  atol[0] = options_.angle_tolerance_rad;
  atol[1] = options_.rate_tolerance_rad_s;
  atol[2] = atol[3] = options_.position_tolerance_m;
  atol[4] = atol[5] = options_.velocity_tolerance_m_s;
  solver_.start(0.0, y0, options_.relative_tolerance, atol, options_.max_steps);

  const bool sampled = options_.output_interval_s > 0.0;
  reserve(result.history,
          sampled ? static_cast<size_t>(options_.end_time_s / options_.output_interval_s) + 2 : 2);
  record(0.0, y0, result.history);
  double max_theta = std::abs(y0[0]);
  result.termination = Termination::end_time;
  for (long k = 1;;) {
    const double t_out =
        sampled ? std::min(static_cast<double>(k) * options_.output_interval_s, options_.end_time_s)
                : options_.end_time_s;
    const cvode::AdvanceResult r = solver_.advance(t_out);
    const auto y = solver_.state();
    max_theta = std::max(max_theta, std::abs(y[0]));
    if (r == cvode::AdvanceResult::failed) {
      result.termination = Termination::failed;
      result.message = message_.empty() ? solver_.failure() : message_;
      break;
    }
    if (r == cvode::AdvanceResult::root) {
      const auto found = solver_.roots_found();
      if (found[0] == 0 && found[1] == 0) {
        // An extremum of theta, located by CVODE between its steps (the interpolant's root):
        // kept, and the march goes on to the same output time. The outputs alone would miss
        // the largest |theta| between them, and with no outputs (Monte Carlo) see only the ends.
        if (result.extremum_time_s.size() < TrajectoryResult::kMaxExtrema) {
          result.extremum_time_s.push_back(solver_.time());
          result.extremum_theta_rad.push_back(y[0]);
        }
        continue;
      }
    }
    if (sampled || r == cvode::AdvanceResult::root || t_out >= options_.end_time_s) {
      record(solver_.time(), y, result.history);
    }
    if (r == cvode::AdvanceResult::root) {
      const auto found = solver_.roots_found();
      result.termination = found[1] != 0 ? Termination::theta_limit : Termination::end_altitude;
      break;
    }
    if (t_out >= options_.end_time_s) break;
    ++k;
  }
  const auto y = solver_.state();
  result.final_time_s = solver_.time();
  result.final_state = {y[0], y[1], y[2], y[3], y[4], y[5]};
  result.final_internal_states.assign(y.begin() + kMotionStates, y.end());
  result.max_abs_theta_rad = max_theta;
  result.steps = solver_.steps();
  result.rhs_evaluations = solver_.rhs_evaluations();
  result.error_test_failures = solver_.error_test_failures();
  return result;
}

TrajectorySimulator::TrajectorySimulator(const DescentModel& model, const AeroModel& aero,
                                         TrajectoryOptions options) {
  if (const auto problem = model.validate()) throw std::invalid_argument(*problem);
  if (const auto problem = options.validate()) throw std::invalid_argument(*problem);
  impl_ = std::make_unique<Impl>(model, aero, options);
}

TrajectorySimulator::~TrajectorySimulator() = default;

TrajectoryResult TrajectorySimulator::run(const InitialConditions& initial) {
  return impl_->run(initial);
}

}  // namespace dynamics
