#pragma once
// Flying any AeroModel through its interface in nondimensional time (speed 1, length 1, so that
// t = s): open loop on a prescribed motion, and closed loop on the paper's Eq. (5),
//   theta'' + A1 theta' + A2 theta = A3 c_n cos(theta),
// the structural equation of the coupled free RANS runs. Classical RK4 on the sample grid with
// sub-steps of at most `max_step`; the inputs are linear between the samples.

#include <functional>
#include <vector>

#include "dynamics/aero_model.hpp"

namespace rom {

struct SimulatedLoads {
  std::vector<double> theta, rate, acceleration, c_a, c_n, c_m;  ///< rate, acceleration in s
};

/// The loads on the prescribed alpha(s), q(s) = d theta / ds and q'(s) (theta = alpha; an empty
/// q' is zero).
SimulatedLoads open_loop(const dynamics::AeroModel& model, const std::vector<double>& s,
                         const std::vector<double>& alpha, const std::vector<double>& rate,
                         double mach, const std::vector<double>& acceleration = {},
                         double max_step = 0.02);

struct Equation5 {
  double a1 = 0.0, a2 = 0.0, a3 = 1.0;
  double theta0_rad = 0.0, rate0 = 0.0;  ///< at s[0]; the lag states start in equilibrium
};

/// The structural equation of a free run in s, linear in c_n:
///   theta'' = -damping theta' - stiffness theta + offset(theta) + gain(theta) c_n.
/// Eq. (5): damping A1, stiffness A2, gain A3 cos theta. The pendulum (Eq. 1): damping c tau,
/// stiffness k tau^2, gain tau^2 q S / (L (m_a + m_c)), offset tau^2 k (theta - sin theta) in
/// the consistent formulation (tau = D / U in seconds).
struct StructuralEquation {
  double damping = 0.0, stiffness = 0.0;
  std::function<double(double)> offset;  ///< empty: 0
  std::function<double(double)> gain;    ///< empty: 1
  double theta0_rad = 0.0, rate0 = 0.0;
  static StructuralEquation from(const Equation5& eq);
};

/// The free response sampled at s; stops early (shorter vectors) if theta leaves |theta| < pi.
/// An apparent-mass load C q' (AeroModel::c_n_per_acceleration) is moved to the left side:
/// theta'' (1 - A3 C cos theta) = -A1 theta' - A2 theta + A3 c_n,rest cos theta.
SimulatedLoads free_equation5(const dynamics::AeroModel& model, const Equation5& equation,
                              const std::vector<double>& s, double mach, double max_step = 0.02);

/// The same for any structural equation (the apparent-mass load moved to the left side).
SimulatedLoads free_response(const dynamics::AeroModel& model, const StructuralEquation& equation,
                             const std::vector<double>& s, double mach, double max_step = 0.02);

}  // namespace rom
