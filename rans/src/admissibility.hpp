#pragma once
// The admissibility check and the residual norm shared by the steady and the dual-time solvers.
// Private to rans.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "rans/discretisation.hpp"

namespace rans {

/// The first cell whose state is not admissible (non-finite, rho <= 0 or p <= 0), or -1. The
/// turbulence variable may be negative (SA-neg) but must be finite.
inline int first_inadmissible(const FlowState& s, const PerfectGas& gas) {
  const int n = s.cell_count();
  int first = n;  // the lowest bad cell, whichever thread finds it
#pragma omp parallel for schedule(static) reduction(min : first)
  for (int c = 0; c < n; ++c) {
    const Conserved q = s.at(c);
    bool finite = true;
    for (double v : q) finite = finite && std::isfinite(v);
    if (!s.turbulence.empty()) finite = finite && std::isfinite(s.turbulence[c]);
    if (!finite || !(q[0] > 0.0) || !(gas.primitive(q).p > 0.0)) first = std::min(first, c);
  }
  return first < n ? first : -1;
}

/// What is wrong with cell c's state, for messages: "rho = ..., p = ..." or which variable is
/// not finite.
inline std::string inadmissible_state(const FlowState& s, int c, const PerfectGas& gas) {
  const Conserved q = s.at(c);
  for (double v : q) {
    if (!std::isfinite(v)) return "a non-finite flow variable";
  }
  if (!s.turbulence.empty() && !std::isfinite(s.turbulence[c])) {
    return "a non-finite turbulence variable";
  }
  char text[96];
  std::snprintf(text, sizeof text, "rho = %.3g, p = %.3g", q[0], gas.primitive(q).p);
  return text;
}

/// The factor (<= 1) that bounds cell c's relative change of density and linearised pressure
/// under the update dq by `max_relative_change`.
inline double relaxation_scale(const Conserved& q, const BlockVector& dq, int c,
                               const PerfectGas& gas, double max_relative_change) {
  const double rho = q[0], u = q[1] / rho, v = q[2] / rho;
  const double p = (gas.gamma - 1.0) * (q[3] - 0.5 * rho * (u * u + v * v));
  const double d_rho = dq(4 * c);
  const double d_p = (gas.gamma - 1.0) * (dq(4 * c + 3) - u * dq(4 * c + 1) - v * dq(4 * c + 2) +
                                          0.5 * (u * u + v * v) * d_rho);
  const double change = std::max(std::abs(d_rho) / rho, std::abs(d_p) / p);
  return change > max_relative_change ? max_relative_change / change : 1.0;
}

/// Adds the flow update dq (4 per cell) to `state`, scaled in each cell so that neither the
/// density nor the (linearised) pressure changes by more than `max_relative_change` of its value:
/// an implicit step at a large CFL can otherwise empty a cell of internal energy without making
/// its pressure negative (seen in the Mach 2 canopy start: p -> 1e-6 p_inf at Mach 1600). Steps
/// near convergence are far below the bound and go through unscaled.
inline void add_relaxed_update(FlowState& state, const BlockVector& dq, const PerfectGas& gas,
                               double max_relative_change) {
  const int n = state.cell_count();
#pragma omp parallel for schedule(static)
  for (int c = 0; c < n; ++c) {
    const Conserved q = state.at(c);
    const double scale = relaxation_scale(q, dq, c, gas, max_relative_change);
    for (int k = 0; k < kFlowVariables; ++k) state.q[k][c] += scale * dq(4 * c + k);
  }
}

/// add_relaxed_update, and in a cell whose new state would still not be admissible (the
/// pressure bound is linearised, and the kinetic energy is not linear in the update) the cell's
/// update halved until it is, at most `halvings` times. Returns the cells so cut; a cell that
/// stays inadmissible after them is left for first_inadmissible() to report. Used by the dual-time
/// sub-iterations, whose answer the converged residual decides, not the path to it.
inline int add_admissible_update(FlowState& state, const BlockVector& dq, const PerfectGas& gas,
                                 double max_relative_change, int halvings = 20) {
  int cut = 0;
  for (int c = 0; c < state.cell_count(); ++c) {
    const Conserved q = state.at(c);
    double scale = relaxation_scale(q, dq, c, gas, max_relative_change);
    for (int h = 0; h <= halvings; ++h, scale *= 0.5) {
      Conserved trial;
      for (int k = 0; k < kFlowVariables; ++k) trial[k] = q[k] + scale * dq(4 * c + k);
      const double r = trial[0];
      const double e = trial[3] - 0.5 * (trial[1] * trial[1] + trial[2] * trial[2]) / r;
      const bool ok = std::isfinite(e) && r > 0.0 && e > 0.0;
      if (ok || h == halvings) {
        for (int k = 0; k < kFlowVariables; ++k) state.q[k][c] = trial[k];
        if (h > 0 && ok) ++cut;
        break;
      }
    }
  }
  return cut;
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
