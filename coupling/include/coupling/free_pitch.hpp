#pragma once
// Free pitching of a body in the flow: theta'' + c theta' + k theta = f(theta, loads) in the
// flow's nondimensional time s = t U / D, advanced by Newmark's method (average acceleration)
// and coupled with the RANS dual-time steps. Strong coupling (the paper's): inside each step,
// before each Newton sub-iteration after the first, the loads of the latest flow iterate give
// the structure's new state and the mesh moves with it, so that flow and structure converge
// together; loose coupling: the structure is advanced once per step with the loads of the step
// before.
//
// The paper's Eq. (5) is f = A3 c_n cos(theta) with c = A1, k = A2; its Eq. (1), dimensional,
// becomes this form with the time scale D / U (app/ and the case files build it).

#include <functional>
#include <memory>

#include "coupling/body_flow.hpp"
#include "dynamics/newmark.hpp"

namespace coupling {

struct PitchEquation {
  double damping = 0.0;    ///< c, per unit s
  double stiffness = 0.0;  ///< k, per unit s^2
  /// f(theta, loads), per unit s^2.
  std::function<double(double theta_rad, const BodyLoads& loads)> forcing;
  /// Canopy breathing: D / D_0 from the loads (Eq. 4: 1 + q c_d D (1 - nu) / (4 E t)), from the
  /// loads of the step before (as in forced runs): quasi-static breathing answered inside the
  /// sub-iterations makes the canopy's own volume change a load that feeds back at once, which
  /// diverged in three steps on the coarse canopy (c_a 1.8 -> 7.4). Empty: a rigid canopy. Needs
  /// a breathing patch in the flow's BodyFrame.
  std::function<double(const BodyLoads& loads)> breathing;
};

/// Translation of the system's mass centre (the paper's Eqs. 2-3, or their consistent form) in
/// the mesh's frame, which moves with the system's initial velocity (the free stream comes in
/// along +x at the initial speed):
///   X'' = gravity + force_per_coefficient c_x,   Y'' = force_per_coefficient c_y
/// in mesh units per unit s^2, c_x, c_y the walls' force coefficients in mesh axes on the initial
/// dynamic pressure. As the system slows, the mesh falls back (X grows) and the flow sees a lower
/// speed: the Mach number and dynamic pressure follow the trajectory through the ALE fluxes.
struct TranslationEquation {
  bool enabled = false;
  double force_per_coefficient = 0.0;  ///< L_ref D q0 S / (U0^2 m_inertia)
  double gravity = 0.0;                ///< -L_ref D g m_weight / (U0^2 m_inertia) (along -x)
};

/// The paper's Eq. (5): A1 theta' + A2 theta on the left, A3 c_n cos(theta) on the right.
PitchEquation equation5(double a1, double a2, double a3 = 1.0);

enum class Coupling { strong, loose };

/// How a strongly coupled step moves the structure between sub-iterations. `none`: to the state
/// that the latest loads give (block Gauss-Seidel), which diverges when the flow's apparent mass
/// outweighs the structure's inertia (a light body in a dense fluid: the classic added-mass
/// instability of partitioned coupling). `aitken`: a fraction omega of that update, omega from
/// Aitken's delta-squared rule on the successive updates (Kuettler & Wall, Comput. Mech. 43,
/// 2008), restarted at kAitkenStart every step, so that a step depends on its start alone.
enum class Relaxation { aitken, none };
inline constexpr double kAitkenStart = 0.5;

struct PitchState {
  double s = 0.0;
  double theta_rad = 0.0, rate = 0.0, acceleration = 0.0;  ///< d/ds
  /// With translation: the mass centre's displacement in the mesh frame (mesh units) and its
  /// first two derivatives in s.
  double x = 0.0, y = 0.0, x_rate = 0.0, y_rate = 0.0, x_acceleration = 0.0, y_acceleration = 0.0;
};

struct FreeStep {
  rans::StepReport flow;
  PitchState structure;
  BodyLoads loads;  ///< of the step's converged flow, at its pose
  /// |theta from the final loads - theta the flow was last solved at|: how far the step's
  /// flow-structure iteration is from its fixed point (0 for loose coupling by construction;
  /// then the lag is the coupling error).
  double coupling_change_rad = 0.0;
  /// The relaxation factor of the step's last structure update (1 without relaxation).
  double relaxation = 1.0;
};

class FreePitch {
 public:
  /// `ds`: the step in s (the flow's time step must be ds D / U in solver units).
  FreePitch(BodyFlow& flow, PitchEquation equation, Coupling coupling, double ds,
            TranslationEquation translation = {}, Relaxation relaxation = Relaxation::aitken);

  /// Starts from the flow's current state and pose with the given theta and rate (the pose's
  /// shift and scale are kept); the initial acceleration uses the loads of that state.
  void start(double theta_rad, double rate, double s0 = 0.0);
  /// Restores the structure's state of a checkpoint (the flow is restored through BodyFlow).
  void restore(const PitchState& state, const BodyLoads& loads);
  FreeStep step();

  const PitchState& state() const { return state_; }
  const BodyLoads& loads() const { return loads_; }

 private:
  BodyPose pose_of(const dynamics::NewmarkState& state, const BodyLoads& loads) const;
  Eigen::VectorXd force(double theta, const BodyLoads& loads) const;
  dynamics::NewmarkState predict(const BodyLoads& loads, double theta_guess) const;
  PitchState pitch_state(const dynamics::NewmarkState& n) const;

  BodyFlow& flow_;
  PitchEquation equation_;
  Coupling coupling_;
  Relaxation relaxation_;
  double ds_;
  TranslationEquation translation_;
  dynamics::Newmark newmark_;
  PitchState state_;
  BodyLoads loads_;
  BodyPose base_pose_;
};

}  // namespace coupling
