#include "dynamics/equations_of_motion.hpp"

#include <cmath>

namespace dynamics {

std::string to_string(Formulation formulation) {
  return formulation == Formulation::paper ? "paper" : "consistent";
}

std::optional<std::string> StructuralDamping::validate() const {
  if (!std::isfinite(a1_per_s)) return "a1_per_s must be finite";
  if (!(rayleigh_beta_s >= 0.0) || !std::isfinite(rayleigh_beta_s)) {
    return "rayleigh_beta_s must be >= 0";
  }
  if (!(damping_ratio >= 0.0) || !std::isfinite(damping_ratio)) return "damping_ratio must be >= 0";
  return std::nullopt;
}

double StructuralDamping::coefficient_per_s(double stiffness_per_s2) const {
  return a1_per_s + rayleigh_beta_s * stiffness_per_s2 +
         2.0 * damping_ratio * std::sqrt(std::max(stiffness_per_s2, 0.0));
}

double pendulum_stiffness_per_s2(const MassProperties& m, double riser_length_m,
                                 double gravity_m_s2) {
  // Eq. (1): g / (L (1 + m_c / m_a)) = g m_a / (L (m_a + m_c)).
  return gravity_m_s2 * m.added_kg / (riser_length_m * (m.added_kg + m.canopy_kg));
}

double canopy_arm_m(const MassProperties& m, double riser_length_m) {
  return m.payload_kg / m.total_kg() * riser_length_m;
}

Accelerations accelerations(Formulation formulation, const MassProperties& m, double riser_length_m,
                            double gravity_m_s2, const MotionState& s, const AxisLoads& loads,
                            double damping_per_s) {
  const double k = pendulum_stiffness_per_s2(m, riser_length_m, gravity_m_s2);
  const double rotational_inertia = riser_length_m * (m.added_kg + m.canopy_kg);
  const double cos_t = std::cos(s.theta_rad);
  const double sin_t = std::sin(s.theta_rad);
  // Loads on the system in the x, z frame (F_A along -e, F_N along -n; e = (cos, sin)).
  const double force_x = -loads.axial_n * cos_t + loads.normal_n * sin_t;
  const double force_z = -loads.axial_n * sin_t - loads.normal_n * cos_t;
  Accelerations acc;
  if (formulation == Formulation::paper) {
    // Eqs. (1)-(3) as printed: linear gravity term, weight m_t g on inertia m_s.
    acc.theta_rad_s2 =
        -k * s.theta_rad + loads.normal_n / rotational_inertia - damping_per_s * s.theta_rate_rad_s;
    acc.x_m_s2 = (m.total_kg() * gravity_m_s2 + force_x) / m.structural_kg();
    acc.z_m_s2 = force_z / m.structural_kg();
  } else {
    acc.theta_rad_s2 =
        -k * sin_t + loads.normal_n / rotational_inertia - damping_per_s * s.theta_rate_rad_s;
    acc.x_m_s2 = (m.structural_kg() * gravity_m_s2 + force_x) / m.total_kg();
    acc.z_m_s2 = force_z / m.total_kg();
  }
  return acc;
}

}  // namespace dynamics
