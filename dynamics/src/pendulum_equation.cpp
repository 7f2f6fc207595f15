#include "dynamics/pendulum_equation.hpp"

#include <cmath>

namespace dynamics {

double PendulumEquation::generalized_force(double theta_rad, double normal_force_n) const {
  double f = normal_force_n / rotational_inertia_kg_m;
  if (formulation == Formulation::consistent) {
    f += stiffness_per_s2 * (theta_rad - std::sin(theta_rad));
  }
  return f;
}

PendulumEquation pendulum_equation(Formulation formulation, const MassProperties& masses,
                                   double riser_length_m, double gravity_m_s2,
                                   const StructuralDamping& damping) {
  PendulumEquation e;
  e.formulation = formulation;
  e.stiffness_per_s2 = pendulum_stiffness_per_s2(masses, riser_length_m, gravity_m_s2);
  e.damping_per_s = damping.coefficient_per_s(e.stiffness_per_s2);
  e.rotational_inertia_kg_m = riser_length_m * (masses.added_kg + masses.canopy_kg);
  return e;
}

Newmark make_pendulum_newmark(const PendulumEquation& e, NewmarkOptions options) {
  return Newmark(Eigen::MatrixXd::Constant(1, 1, 1.0),
                 Eigen::MatrixXd::Constant(1, 1, e.damping_per_s),
                 Eigen::MatrixXd::Constant(1, 1, e.stiffness_per_s2), options);
}

}  // namespace dynamics
