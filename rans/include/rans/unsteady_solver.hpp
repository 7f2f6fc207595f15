#pragma once
// Time-accurate integration by dual time stepping: BDF2 in physical time (backward Euler on the
// first step), each physical step converged by implicit pseudo-time sub-iterations on
//   R*(Q) = area (3 Q - 4 Q^n + Q^(n-1)) / (2 dt) + R(Q) = 0,
// each solving (area / dtau + 3 area / (2 dt) + dR/dQ) dQ = -R*(Q) with block-ILU(0) GMRES.
// Sees only the discretisation's residual and Jacobian.
//
// On a moving mesh (ALE) the cell areas change from level to level and the time term is
// (3 A^(n+1) Q - 4 A^n Q^n + A^(n-1) Q^(n-1)) / (2 dt); each face's grid flux is built from the
// areas it swept over the last two steps with the same weights, so that a uniform flow stays
// uniform to round-off (the discrete geometric conservation law; e.g. Nkonga & Guillard,
// CMAME 113, 1994, and Geuzaine, Grandmont, Farhat, J. Comput. Phys. 191, 2003).

#include <cmath>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rans/block_sparse.hpp"
#include "rans/discretisation.hpp"
#include "rans/upstream_check.hpp"

namespace rans {

/// How a sub-iteration solves for its update.
///  - defect_correction: the first-order Jacobian on the second-order residual (cheap
///    sub-iterations; on small cells, where the pseudo-time term dominates the physical one, each
///    converges about as slowly as a steady iteration);
///  - newton_krylov: Jacobian-free Newton-Krylov: GMRES on the Jacobian of the full second-order
///    residual by finite-difference products (Knoll & Keyes, J. Comput. Phys. 193, 2004), the
///    limiter frozen at the sub-iteration's state, preconditioned by the ILU(0) of the first-order
///    operator. Each Krylov iteration costs one residual evaluation; the step converges in far
///    fewer sub-iterations.
enum class InnerSolver { defect_correction, newton_krylov };

std::string to_string(InnerSolver solver);
std::optional<InnerSolver> inner_solver_from_string(const std::string& name);

struct DualTimeOptions {
  double time_step = 0.01;                 ///< physical step, nondimensional (on mesh unit / a_inf)
  int sub_iterations = 10;                 ///< Newton sub-iterations per step (the paper's 10)
  double sub_iteration_drop_orders = 3.0;  ///< a step may end early once R* fell this far
  double cfl = 100.0;                      ///< pseudo-time CFL of the sub-iterations
  /// Per-cell bound on the relative density and pressure change of one sub-iteration.
  double max_relative_change = 0.5;
  /// The first this many sub-iterations of a step recompute the limiter; the later ones hold it
  /// (0: every sub-iteration). A limiter recomputed at every iterate switches between faces and
  /// holds R* near its first value; one held from a sub-iterate close to the new level lets the
  /// step converge, at the cost of evaluating the limiter that far from it.
  int limiter_updates = 0;
  /// The fraction of each sub-iteration's turbulence-model update that is applied (1: all of it).
  /// The model is updated beside the mean flow from the same residual evaluation, each with the
  /// other frozen; where the two feed back on each other strongly (a separating shear layer:
  /// the capsule's shoulder in cases/canopy-capsule-m03-rom) the pair can oscillate from
  /// sub-iteration to sub-iteration instead of converging. Relaxing the model's update damps
  /// that. A converged step is the same with any value; only the path to it changes.
  double turbulence_relaxation = 1.0;
  GmresOptions linear;
  InnerSolver inner = InnerSolver::defect_correction;
  /// The Krylov solve of a Newton-Krylov sub-iteration (its products cost a residual each).
  GmresOptions newton_linear{30, 30, 1e-2, true};
  /// A step whose state has a cell more than this distance ahead of every wall (along the free
  /// stream) at a density 20 % off the far field's there fails, as SteadyOptions's check
  /// (0: no check). Subsonic free streams only: a supersonic descent slows in the mesh frame and
  /// its bow shock moves upstream.
  double upstream_check_distance = 0.0;
  std::optional<std::string> validate() const;
};

/// How one physical step converged.
struct StepReport {
  int step = 0;
  double time = 0.0;
  int sub_iterations = 0;
  double initial_residual = 0.0;  ///< RMS of R* / area at the first sub-iteration
  double final_residual = 0.0;
  bool admissible = true;     ///< false when a sub-iteration produced rho <= 0 or p <= 0
  int linear_iterations = 0;  ///< mean-flow GMRES iterations over the step's sub-iterations
  /// Cell updates of the step's sub-iterations shortened further to keep rho > 0 and p > 0 (each
  /// halved until admissible; the bounded relative change alone did not keep them so).
  int cut_cells = 0;
  /// Newton-Krylov sub-iterations whose Jacobian-vector products were not finite and that took
  /// the defect-correction update instead.
  int newton_fallbacks = 0;
  std::vector<double> residuals;             ///< RMS of R* / area at each sub-iteration's start
  std::vector<double> turbulence_residuals;  ///< the same of the turbulence model's R*
  std::string message;
  /// Decades R* fell over the step (log10 of the first over the last), 0 when not measured.
  double drop() const { return decades(residuals); }
  double turbulence_drop() const { return decades(turbulence_residuals); }

 private:
  static double decades(const std::vector<double>& r) {
    return r.size() > 1 && r.back() > 0.0 && r.front() > 0.0 ? std::log10(r.front() / r.back())
                                                             : 0.0;
  }
};

class TurbulenceUpdate;  // private to rans (src/turbulence_update.hpp)

class DualTimeIntegrator {
 public:
  DualTimeIntegrator(Discretisation& discretisation, DualTimeOptions options);

  /// Starts from `state` at time t0 (the next step is backward Euler). On a moving mesh the
  /// mesh's present node positions are the start's (levels n and n-1).
  void start(const FlowState& state, double t0 = 0.0);
  /// Called before each sub-iteration after the first with its number (2, 3, ...), after the
  /// wall faces have been evaluated at the latest iterate on the present mesh
  /// (Discretisation::evaluate_wall_faces): a strongly coupled driver updates the body's motion
  /// from those loads and moves the mesh with move_mesh().
  using SubIterationHook = std::function<void(int sub_iteration)>;
  /// Advances the current state by one physical step.
  StepReport step(const SubIterationHook& hook = {});

  /// Makes the discretisation's mesh a moving one (ALE); `mesh` must be the mesh the
  /// discretisation was built on. Call before start().
  void enable_moving_mesh(Mesh& mesh);
  /// The node positions of the level being solved for (t + dt), before step() or from its hook;
  /// `deforming`: the walls change shape, so the wall distance is recomputed too. Throws
  /// MeshError when a cell would be inverted.
  void move_mesh(const std::vector<double>& x, const std::vector<double>& y,
                 bool deforming = false);
  bool moving_mesh() const { return mesh_ != nullptr; }
  /// Node positions of level n-1 (the step before the current one), for checkpoints.
  const std::vector<double>& previous_node_x() const { return x_previous_; }
  const std::vector<double>& previous_node_y() const { return y_previous_; }
  /// The state of level n-1, for checkpoints.
  const FlowState& previous_state() const { return previous_; }
  /// Restores the two levels of a checkpoint: `state` at time t (the mesh at its present
  /// positions) after `steps` steps, `previous` (with its node positions on a moving mesh) one
  /// step earlier.
  void restart(const FlowState& state, const FlowState& previous, double t, int steps,
               const std::vector<double>& previous_x = {},
               const std::vector<double>& previous_y = {});

  const FlowState& state() const { return current_; }
  double time() const { return time_; }
  int steps() const { return steps_; }

 private:
  Discretisation& disc_;
  DualTimeOptions options_;
  FlowState current_, previous_, trial_;
  double time_ = 0.0;
  int steps_ = 0;
  BlockMatrix matrix_;
  BlockIlu0 ilu_;
  Gmres krylov_;
  BlockVector residual_, dq_, turbulence_residual_, d_turbulence_;
  BlockVector base_residual_, perturbed_residual_;  ///< Newton-Krylov's R(Q) and R(Q + eps v)
  /// The Jacobian-free product y = (diagonal + dR/dQ) x at `iterate` (Newton-Krylov), with
  /// `q_rms` the iterate's RMS (computed once per solve) setting the difference step.
  void newton_product(const FlowState& iterate, double a0, double q_rms, ConstVectorRef x,
                      VectorRef y);
  std::vector<double> wave_sums_;
  std::shared_ptr<TurbulenceUpdate> turbulence_;  ///< segregated model update (SA only)
  UpstreamCheck upstream_;                        ///< the free stream ahead of the walls
  /// Builds the grid fluxes from the node positions of levels n-1, n and n+1 (the mesh's).
  void update_grid_motion(double a0, double a2);
  // Moving mesh: node positions and cell areas of levels n and n-1.
  Mesh* mesh_ = nullptr;
  std::vector<double> x_current_, y_current_, x_previous_, y_previous_;
  std::vector<double> area_current_, area_previous_;
  std::vector<double> volume_rate_, boundary_velocity_;
  bool grid_motion_stale_ = true;
};

}  // namespace rans
