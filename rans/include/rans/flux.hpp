#pragma once
// Convective fluxes through a face of unit normal (nx, ny): the physical Euler flux, Roe's
// approximate Riemann solver with Harten's entropy fix, and the flux Jacobian for the implicit
// operator. `grid_speed` is the normal speed of a moving face (ALE); 0 on a fixed mesh.

#include <Eigen/Core>

#include "rans/gas.hpp"

namespace rans {

using Matrix4 = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;

/// F(w) . n - grid_speed * Q(w).
Conserved euler_flux(const PerfectGas& gas, const Primitive& w, double nx, double ny,
                     double grid_speed = 0.0);

/// Roe's flux: (F_L + F_R) / 2 - |A_Roe| (Q_R - Q_L) / 2, with Harten's fix on the acoustic
/// eigenvalues below `entropy_fix` times the Roe-averaged sound speed.
Conserved roe_flux(const PerfectGas& gas, const Primitive& left, const Primitive& right, double nx,
                   double ny, double grid_speed = 0.0, double entropy_fix = 0.1);

/// The HLLE flux (Harten, Lax, van Leer; signal speeds of Einfeldt, SIAM J. Numer. Anal. 25,
/// 1988): positively conservative, so that a first-order explicit step under the CFL condition
/// keeps density and pressure positive, but smearing contacts and shear layers.
Conserved hlle_flux(const PerfectGas& gas, const Primitive& left, const Primitive& right, double nx,
                    double ny, double grid_speed = 0.0);

/// Roe's flux where its intermediate states (left + first wave, right - last wave) have positive
/// density and pressure, HLLE's where they do not: Roe's accuracy in boundary layers and shocks,
/// HLLE's positivity in the strong expansions where Roe's linearisation makes no physical state
/// (Einfeldt, Munz, Roe, Sjogreen, J. Comput. Phys. 92, 1991).
Conserved upwind_flux(const PerfectGas& gas, const Primitive& left, const Primitive& right,
                      double nx, double ny, double grid_speed = 0.0, double entropy_fix = 0.1);

/// d(F . n - grid_speed Q) / dQ at w (Blazek, Computational Fluid Dynamics, appendix A.9).
Matrix4 flux_jacobian(const PerfectGas& gas, const Primitive& w, double nx, double ny,
                      double grid_speed = 0.0);

/// |A_Roe|: the absolute value of the flux Jacobian at the Roe average of the two states, with
/// the same entropy fix as roe_flux, so that roe_flux = (F_L + F_R)/2 - |A_Roe| (Q_R - Q_L)/2
/// exactly. For the implicit operator: dF/dQ_L ~ (A_L + |A_Roe|)/2, dF/dQ_R ~ (A_R - |A_Roe|)/2.
Matrix4 roe_dissipation_matrix(const PerfectGas& gas, const Primitive& left, const Primitive& right,
                               double nx, double ny, double grid_speed = 0.0,
                               double entropy_fix = 0.1);

/// |u . n - grid_speed| + a: the largest wave speed through the face.
double spectral_radius(const PerfectGas& gas, const Primitive& w, double nx, double ny,
                       double grid_speed = 0.0);

}  // namespace rans
