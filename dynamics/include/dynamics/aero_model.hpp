#pragma once
// The interface through which the dynamics asks for aerodynamic loads: an analytic quasi-steady
// model here, the ROM families of the rom module later. A model may carry internal states
// (aerodynamic lags) that the trajectory integrator advances with the motion.

#include <span>
#include <string>

namespace dynamics {

/// What a model may use: the motion, and the flight condition at the reference point.
struct AeroInput {
  double time_s = 0.0;
  double theta_rad = 0.0;
  double theta_rate_rad_s = 0.0;
  /// theta'' where the caller knows it (a prescribed motion); a closed-loop integrator passes 0
  /// and adds c_n_per_acceleration() x theta'' to its equation (the load is linear in it).
  double theta_accel_rad_s2 = 0.0;
  /// theta minus the direction of the reference point's velocity: the incidence of the riser
  /// axis to the relative flow, without the rotation's contribution (equals theta in a forced
  /// RANS motion in a fixed freestream).
  double angle_of_attack_rad = 0.0;
  double mach = 0.0;
  double dynamic_pressure_pa = 0.0;
  double speed_m_s = 0.0;
  double diameter_m = 0.0;    ///< reference length D (current canopy diameter)
  double canopy_arm_m = 0.0;  ///< reference point to canopy, for rotation-induced incidence
};

/// Load coefficients on q S (S = pi D^2 / 4): c_a along the riser, c_n across it (signs as F_A,
/// F_N in equations_of_motion.hpp), c_m about the reference point on q S D.
struct AeroCoefficients {
  double c_a = 0.0;
  double c_n = 0.0;
  double c_m = 0.0;
};

class AeroModel {
 public:
  virtual ~AeroModel() = default;
  /// Short name for reports.
  virtual std::string name() const = 0;
  /// Number of internal states the integrator must carry.
  virtual int internal_state_count() const = 0;
  /// Internal states in equilibrium with `input` (the start of a trajectory).
  virtual void initial_internal_states(const AeroInput& input, std::span<double> states) const = 0;
  /// Coefficients for the input and internal states, and the states' time derivatives.
  virtual AeroCoefficients evaluate(const AeroInput& input, std::span<const double> states,
                                    std::span<double> state_rates) const = 0;
  /// d c_n / d(d2 theta / ds2), s = t U / D: the apparent-mass load of an accelerating body
  /// (0 for models without one).
  virtual double c_n_per_acceleration(double /*mach*/) const { return 0.0; }
};

}  // namespace dynamics
