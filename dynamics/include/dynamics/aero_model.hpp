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
  double canopy_arm_m = 0.0;  ///< reference point to canopy, for the canopy's own flow
};

/// The flow at one point of the system: its incidence to the riser axis, speed, Mach number and
/// dynamic pressure.
struct PointFlow {
  double angle_of_attack_rad = 0.0;
  double speed_m_s = 0.0;
  double mach = 0.0;
  double dynamic_pressure_pa = 0.0;
};

/// The flow at the reference point, as the input carries it.
PointFlow reference_flow(const AeroInput& input);

/// The flow the canopy sees. The canopy sits canopy_arm_m up the riser from the reference point,
/// so v_C = v_G - arm theta' n with n the riser's normal; in the riser's axes
///   tan alpha_C = tan alpha_G + arm theta' / (V cos alpha_G),
///   |v_C|^2 = V^2 + 2 V arm theta' sin alpha_G + (arm theta')^2,
/// and the canopy's Mach number and dynamic pressure scale with |v_C| / V and its square (same
/// air). At V = 0 the reference point's flow is returned.
PointFlow canopy_flow(const AeroInput& input);

/// The point whose flow a model's coefficients are referred to (and whose dynamic pressure
/// turns them into loads).
enum class FlowPoint {
  /// The system's reference point: models fitted to runs that rotate about it (the ROMs of RANS
  /// campaigns, whose pivot is the system's mass centre), whose rate terms already carry the
  /// flow the rotation induces at the canopy.
  reference,
  /// The canopy: quasi-steady loads of the flow the canopy itself sees.
  canopy,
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
  /// Whose flow the coefficients refer to; the caller dimensionalises them with that point's
  /// dynamic pressure.
  virtual FlowPoint flow_point() const { return FlowPoint::reference; }
  /// The flow of `flow_point()` for an input.
  PointFlow flow_for(const AeroInput& input) const {
    return flow_point() == FlowPoint::canopy ? canopy_flow(input) : reference_flow(input);
  }
};

}  // namespace dynamics
