#pragma once
// The trajectory simulator: the 3-DOF equations of motion, the atmosphere, canopy breathing and
// an AeroModel (with its internal states) integrated by SUNDIALS CVODE, with events by root
// finding (end altitude, |theta| limit). One simulator is reused for many trajectories.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dynamics/aero_model.hpp"
#include "dynamics/atmosphere.hpp"
#include "dynamics/equations_of_motion.hpp"
#include "dynamics/parachute_system.hpp"

namespace dynamics {

/// Everything physical about a descent except the aerodynamic model.
struct DescentModel {
  ParachuteSystem system;
  Formulation formulation = Formulation::consistent;
  StructuralDamping damping;
  AtmosphereOptions atmosphere;
  bool flexible = false;  ///< quasi-static breathing by Eq. (4)
  std::optional<std::string> validate() const;
};

struct InitialConditions {
  double altitude_m = 0.0;
  double speed_m_s = 0.0;
  double flight_path_angle_rad = 0.0;  ///< direction of the velocity from the x axis (0 = down)
  double theta_rad = 0.0;
  double theta_rate_rad_s = 0.0;
  std::optional<std::string> validate() const;
};

enum class IntegrationMethod { adams, bdf };

struct TrajectoryOptions {
  double end_time_s = 60.0;
  std::optional<double> end_altitude_m = 0.0;   ///< event when the altitude falls through it
  double theta_limit_rad = 1.5707963267948966;  ///< event when |theta| rises through it
  double output_interval_s = 0.05;  ///< history sampling; <= 0 records only start and end
  double relative_tolerance = 1e-8;
  // Absolute tolerances per kind of state.
  double angle_tolerance_rad = 1e-9;
  double rate_tolerance_rad_s = 1e-9;
  double position_tolerance_m = 1e-6;
  double velocity_tolerance_m_s = 1e-7;
  double internal_state_tolerance = 1e-9;
  /// Adams (non-stiff, fixed-point iteration) suits the pendulum; BDF (dense Newton) suits stiff
  /// aerodynamic lag states.
  IntegrationMethod method = IntegrationMethod::adams;
  long max_steps = 200000;
  /// CVODE's vector arithmetic in the project's compiled kernels (Debian's SUNDIALS library is
  /// built without optimisation); false takes SUNDIALS' own serial kernels, the same arithmetic,
  /// for the benchmarks' comparison.
  bool compiled_vector_kernels = true;
  std::optional<std::string> validate() const;
};

enum class Termination { end_time, end_altitude, theta_limit, failed };

/// "end_time", "end_altitude", "theta_limit", "failed".
std::string to_string(Termination termination);

/// Sampled history of a trajectory (SI units, radians).
struct TrajectoryHistory {
  std::vector<double> time_s, theta_rad, theta_rate_rad_s, theta_accel_rad_s2, x_m, z_m, x_rate_m_s,
      z_rate_m_s, altitude_m, speed_m_s, mach, dynamic_pressure_pa, angle_of_attack_rad, c_a, c_n,
      c_m, diameter_m, added_mass_kg;
};

struct TrajectoryResult {
  Termination termination = Termination::failed;
  std::string message;  ///< why it failed, empty otherwise
  double final_time_s = 0.0;
  MotionState final_state;
  std::vector<double> final_internal_states;  ///< the aero model's states at the end
  /// Largest |theta| over the descent: over the start, the end and every extremum between.
  double max_abs_theta_rad = 0.0;
  /// Each extremum of theta (its rate through zero), in order, where CVODE's root finding put it
  /// between its steps; at most kMaxExtrema of them.
  std::vector<double> extremum_time_s, extremum_theta_rad;
  static constexpr size_t kMaxExtrema = 100000;
  long steps = 0;
  long rhs_evaluations = 0;
  long error_test_failures = 0;  ///< steps CVODE rejected by its local error test
  TrajectoryHistory history;
};

class TrajectorySimulator {
 public:
  /// The model and aero model must outlive the simulator; both are validated here
  /// (std::invalid_argument on bad options).
  TrajectorySimulator(const DescentModel& model, const AeroModel& aero, TrajectoryOptions options);
  ~TrajectorySimulator();
  TrajectorySimulator(const TrajectorySimulator&) = delete;
  TrajectorySimulator& operator=(const TrajectorySimulator&) = delete;

  /// Flies one descent; numerical failures come back in the result, never as exceptions.
  TrajectoryResult run(const InitialConditions& initial);

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dynamics
