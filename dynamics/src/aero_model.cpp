#include "dynamics/aero_model.hpp"

#include <cmath>

namespace dynamics {

PointFlow reference_flow(const AeroInput& input) {
  return {input.angle_of_attack_rad, input.speed_m_s, input.mach, input.dynamic_pressure_pa};
}

PointFlow canopy_flow(const AeroInput& input) {
  const double v = input.speed_m_s;
  if (!(v > 0.0)) return reference_flow(input);
  // The reference point's velocity in the riser's axes: V cos(alpha_G) along the riser, and
  // across it the part the rotation adds to at the canopy (arm theta').
  const double along = v * std::cos(input.angle_of_attack_rad);
  const double across =
      v * std::sin(input.angle_of_attack_rad) + input.canopy_arm_m * input.theta_rate_rad_s;
  const double speed = std::hypot(along, across);
  const double ratio = speed / v;
  return {std::atan2(across, along), speed, input.mach * ratio,
          input.dynamic_pressure_pa * ratio * ratio};
}

}  // namespace dynamics
