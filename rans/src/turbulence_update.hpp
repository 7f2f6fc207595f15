#pragma once
// The segregated implicit update of the turbulence model shared by the steady and the dual-time
// solvers: (diagonal + dR_t/d(rho nu~)) d = -R_t by scalar ILU(0)-preconditioned GMRES, the mean
// flow frozen. Private to rans.

#include <cmath>
#include <functional>

#include "rans/discretisation.hpp"

namespace rans {

class TurbulenceUpdate {
 public:
  explicit TurbulenceUpdate(const Discretisation& disc) : matrix_(disc.make_scalar_matrix()) {}

  /// The update of rho nu~ for residual `residual` (R_t, or R_t* in dual time) with
  /// `diagonal(c)` (area / dtau, plus the physical-time term) added to the Jacobian of the last
  /// residual evaluation. False when the operator is singular.
  /// `krylov` is the mean-flow solve's: its workspace serves both, one after the other; so does
  /// the elimination order of its ILU, `mean_flow`.
  bool solve(const Discretisation& disc, const std::function<double(int)>& diagonal,
             const BlockVector& residual, BlockVector& delta, Gmres& krylov,
             const GmresOptions& options, const BlockIlu0& mean_flow) {
    disc.turbulence_jacobian(matrix_);
    const int n = matrix_.rows();
#pragma omp parallel for schedule(static)
    for (int c = 0; c < n; ++c) matrix_.value(matrix_.diagonal(c)) += diagonal(c);
    if (!ilu_.factorise(matrix_, 0, &mean_flow.ordering())) return false;
    rhs_ = -residual;
    last_ = krylov.solve([&](ConstVectorRef x, VectorRef y) { matrix_.multiply(x, y); },
                         [&](ConstVectorRef x, VectorRef y) { ilu_.solve(x, y); }, rhs_, delta,
                         options);
    return true;
  }
  const GmresSummary& last() const { return last_; }

 private:
  ScalarMatrix matrix_;
  ScalarIlu0 ilu_;
  BlockVector rhs_;
  GmresSummary last_;
};

}  // namespace rans
