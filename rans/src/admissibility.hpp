#pragma once
// The admissibility check and the residual norm shared by the steady and the dual-time solvers.
// Private to rans.

#include <cmath>
#include <string>

#include "rans/discretisation.hpp"

namespace rans {

/// The first cell whose state is not admissible (non-finite, rho <= 0 or p <= 0), or -1. The
/// turbulence variable may be negative (SA-neg) but must be finite.
inline int first_inadmissible(const FlowState& s, const PerfectGas& gas) {
  for (int c = 0; c < s.cell_count(); ++c) {
    const Conserved q = s.at(c);
    bool finite = true;
    for (double v : q) finite = finite && std::isfinite(v);
    if (!s.turbulence.empty()) finite = finite && std::isfinite(s.turbulence[c]);
    if (!finite || !(q[0] > 0.0) || !(gas.primitive(q).p > 0.0)) return c;
  }
  return -1;
}

/// Adds the flow update dq (4 per cell) to `state`, scaled in each cell so that neither the
/// density nor the (linearised) pressure changes by more than `max_relative_change` of its value:
/// an implicit step at a large CFL can otherwise empty a cell of internal energy without making
/// its pressure negative (seen in the Mach 2 canopy start: p -> 1e-6 p_inf at Mach 1600). Steps
/// near convergence are far below the bound and go through unscaled.
inline void add_relaxed_update(FlowState& state, const BlockVector& dq, const PerfectGas& gas,
                               double max_relative_change) {
  for (int c = 0; c < state.cell_count(); ++c) {
    const Conserved q = state.at(c);
    const double rho = q[0], u = q[1] / rho, v = q[2] / rho;
    const double p = (gas.gamma - 1.0) * (q[3] - 0.5 * rho * (u * u + v * v));
    const double d_rho = dq(4 * c);
    const double d_p = (gas.gamma - 1.0) * (dq(4 * c + 3) - u * dq(4 * c + 1) - v * dq(4 * c + 2) +
                                            0.5 * (u * u + v * v) * d_rho);
    const double change = std::max(std::abs(d_rho) / rho, std::abs(d_p) / p);
    const double scale = change > max_relative_change ? max_relative_change / change : 1.0;
    for (int k = 0; k < kFlowVariables; ++k) state.q[k][c] += scale * dq(4 * c + k);
  }
}

/// "cell 12 (x = 0.1, y = 0.2)" for messages; empty for c < 0.
inline std::string cell_position(const Mesh& mesh, int c) {
  if (c < 0) return {};
  return "cell " + std::to_string(c) + " (x = " + std::to_string(mesh.cell_x()[c]) +
         ", y = " + std::to_string(mesh.cell_y()[c]) + ")";
}

/// The first cell with a non-finite entry among its `stride` residuals, or -1.
inline int first_non_finite(const BlockVector& r, int stride) {
  for (int i = 0; i < r.size(); ++i) {
    if (!std::isfinite(r(i))) return i / stride;
  }
  return -1;
}

/// RMS over cells of r(stride c) / area: the density residual (stride 4) or the turbulence
/// model's (stride 1).
inline double residual_rms(const BlockVector& r, const Mesh& mesh, int stride) {
  double sum = 0.0;
  for (int c = 0; c < mesh.cell_count(); ++c) {
    const double v = r(stride * c) / mesh.cell_area()[c];
    sum += v * v;
  }
  return std::sqrt(sum / mesh.cell_count());
}

}  // namespace rans
