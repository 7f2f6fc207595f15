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
  /// Runs with translation: the speed relative to the air over the initial speed, V / U0.
  std::vector<double> speed_ratio;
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

/// The translation of the system's mass centre in free runs with `translation` (pararom
/// generate's coupling::TranslationEquation): in the frame that moves with the initial velocity,
/// mesh units of D and s = t U0 / D, the free stream along +x,
///   X'' = gravity + force_per_coefficient c_x,   Y'' = force_per_coefficient c_y,
/// c_x, c_y the loads in mesh axes on the initial dynamic pressure q0. The air then comes at the
/// body with U0 (1 - X', -Y'): speed ratio v = |(1 - X', -Y')|, incidence alpha = theta -
/// atan2(-Y', 1 - X'), Mach M0 v (the temperature held), q = q0 v^2; the pitch equation's c_n term
/// is on q0 too (gain v^2 c_n with the model's c_n on q).
struct AirRatios {
  double density = 1.0, sound_speed = 1.0;  ///< over the release's
};

/// With an atmosphere (runs whose far field followed the altitude), the air's density and sound
/// speed change along the descent: the model then sees Mach M0 v / (a / a0) and all loads are on
/// q0 (rho / rho0) v^2.
struct TranslationEquation {
  double force_per_coefficient = 0.0;
  double gravity = 0.0;
  /// The air at a distance descended since the release, in D (s - X in the moving frame); empty:
  /// the release's air throughout.
  std::function<AirRatios(double)> air;
};

/// A free response with translation (the structural equation's gain on q0), sampled at s; the
/// model is flown at the current speed and Mach. Stops early like free_response.
SimulatedLoads free_response(const dynamics::AeroModel& model, const StructuralEquation& equation,
                             const TranslationEquation& translation, const std::vector<double>& s,
                             double mach0, double max_step = 0.02);

/// The free response sampled at s; stops early (shorter vectors) if theta leaves |theta| < pi.
/// An apparent-mass load C q' (AeroModel::c_n_per_acceleration) is moved to the left side:
/// theta'' (1 - A3 C cos theta) = -A1 theta' - A2 theta + A3 c_n,rest cos theta.
SimulatedLoads free_equation5(const dynamics::AeroModel& model, const Equation5& equation,
                              const std::vector<double>& s, double mach, double max_step = 0.02);

/// The same for any structural equation (the apparent-mass load moved to the left side).
SimulatedLoads free_response(const dynamics::AeroModel& model, const StructuralEquation& equation,
                             const std::vector<double>& s, double mach, double max_step = 0.02);

}  // namespace rom
