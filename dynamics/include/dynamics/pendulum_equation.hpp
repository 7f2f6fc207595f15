#pragma once
// Eq. (1) of the paper (with the damping of Eq. 5) as the one-degree-of-freedom problem that
// Newmark's method integrates: theta'' + c theta' + k theta = f(theta, F_N). The RANS coupling
// advances theta with it, the loads F_N coming from the flow.

#include "dynamics/equations_of_motion.hpp"
#include "dynamics/newmark.hpp"

namespace dynamics {

struct PendulumEquation {
  Formulation formulation = Formulation::consistent;
  double stiffness_per_s2 = 0.0;         ///< k = g m_a / (L (m_a + m_c))
  double damping_per_s = 0.0;            ///< c from StructuralDamping
  double rotational_inertia_kg_m = 0.0;  ///< L (m_a + m_c), divides F_N

  /// Right-hand side f: F_N / (L (m_a + m_c)), plus k (theta - sin theta) in the consistent
  /// formulation, whose gravity term is k sin(theta) rather than the linear k theta.
  double generalized_force(double theta_rad, double normal_force_n) const;
};

PendulumEquation pendulum_equation(Formulation formulation, const MassProperties& masses,
                                   double riser_length_m, double gravity_m_s2,
                                   const StructuralDamping& damping);

/// A one-DOF Newmark integrator with M = 1, C = c, K = k of the equation.
Newmark make_pendulum_newmark(const PendulumEquation& equation, NewmarkOptions options = {});

}  // namespace dynamics
