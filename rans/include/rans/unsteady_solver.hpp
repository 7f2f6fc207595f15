#pragma once
// Time-accurate integration by dual time stepping: BDF2 in physical time (backward Euler on the
// first step), each physical step converged by implicit pseudo-time sub-iterations on
//   R*(Q) = area (3 Q - 4 Q^n + Q^(n-1)) / (2 dt) + R(Q) = 0,
// each solving (area / dtau + 3 area / (2 dt) + dR/dQ) dQ = -R*(Q) with block-ILU(0) GMRES.
// Sees only the discretisation's residual and Jacobian.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rans/block_sparse.hpp"
#include "rans/discretisation.hpp"

namespace rans {

struct DualTimeOptions {
  double time_step = 0.01;                 ///< physical step, nondimensional (on mesh unit / a_inf)
  int sub_iterations = 10;                 ///< Newton sub-iterations per step (the paper's 10)
  double sub_iteration_drop_orders = 3.0;  ///< a step may end early once R* fell this far
  double cfl = 100.0;                      ///< pseudo-time CFL of the sub-iterations
  /// Per-cell bound on the relative density and pressure change of one sub-iteration.
  double max_relative_change = 0.5;
  GmresOptions linear;
  std::optional<std::string> validate() const;
};

/// How one physical step converged.
struct StepReport {
  int step = 0;
  double time = 0.0;
  int sub_iterations = 0;
  double initial_residual = 0.0;  ///< RMS of R* / area at the first sub-iteration
  double final_residual = 0.0;
  bool admissible = true;  ///< false when a sub-iteration produced rho <= 0 or p <= 0
  std::string message;
};

class TurbulenceUpdate;  // private to rans (src/turbulence_update.hpp)

class DualTimeIntegrator {
 public:
  DualTimeIntegrator(Discretisation& discretisation, DualTimeOptions options);

  /// Starts from `state` at time t0 (the next step is backward Euler).
  void start(const FlowState& state, double t0 = 0.0);
  /// Advances the current state by one physical step.
  StepReport step();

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
  std::vector<double> wave_sums_;
  std::shared_ptr<TurbulenceUpdate> turbulence_;  ///< segregated model update (SA only)
};

}  // namespace rans
