#pragma once
// Cell-centred finite-volume discretisation of the Euler equations on a 2D mesh: Roe fluxes on
// reconstructed face states (least-squares gradients of the primitive variables, Venkatakrishnan
// limiter, optionally frozen), weak characteristic far field and slip walls by ghost states. It
// provides the residual R(Q) = sum of outward face fluxes and the first-order Jacobian dR/dQ;
// time integration lives elsewhere (steady_solver.hpp).

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "rans/block_sparse.hpp"
#include "rans/flux.hpp"
#include "rans/mesh.hpp"
#include "rans/viscous.hpp"

namespace rans {

/// The conserved variables, one array per variable (structure of arrays).
struct FlowState {
  std::array<std::vector<double>, kFlowVariables> q;
  int cell_count() const { return static_cast<int>(q[0].size()); }
  Conserved at(int c) const { return {q[0][c], q[1][c], q[2][c], q[3][c]}; }
  void set(int c, const Conserved& value) {
    for (int k = 0; k < kFlowVariables; ++k) q[k][c] = value[k];
  }
};

enum class FlowModel { euler, laminar };

struct FreestreamConditions {
  double mach = 0.3;
  double alpha_rad = 0.0;
  PerfectGas gas;
  FlowModel model = FlowModel::euler;
  /// Reynolds number on U_inf and one mesh unit (laminar model).
  double reynolds = 1e6;
  double prandtl = 0.72;
  double temperature_k = 288.15;  ///< freestream temperature, for Sutherland's law
  double sutherland_k = 110.4;    ///< Sutherland's constant (air)
  std::optional<std::string> validate() const;
};

struct SpatialOptions {
  bool second_order = true;
  /// K of Venkatakrishnan's limiter: larger limits less (smooth regions), smaller is more robust.
  double limiter_k = 5.0;
  double entropy_fix = 0.1;
  std::optional<std::string> validate() const;
};

class Discretisation {
 public:
  Discretisation(const Mesh& mesh, FreestreamConditions freestream, SpatialOptions options);

  const Mesh& mesh() const { return mesh_; }
  const PerfectGas& gas() const { return freestream_.gas; }
  const Primitive& freestream() const { return freestream_state_; }
  FlowState uniform_state() const;

  /// R(Q), 4 entries per cell (cell-major); dQ/dt = -R / area.
  void residual(const FlowState& state, BlockVector& r);
  /// Sum over a cell's faces of spectral radius times length, for local time steps.
  void wave_speed_sums(const FlowState& state, std::vector<double>& sums) const;
  /// First-order Jacobian dR/dQ (Rusanov-type splitting of the Roe flux), in `matrix`, whose
  /// pattern must come from make_matrix().
  void jacobian(const FlowState& state, BlockMatrix& matrix) const;
  BlockMatrix make_matrix() const;

  /// A state imposed on the far field instead of the uniform freestream, as a function of the
  /// face midpoint (inflow profiles; manufactured solutions).
  using BoundaryState = std::function<Primitive(double x, double y)>;
  void set_farfield_state(BoundaryState state) { farfield_state_ = std::move(state); }
  /// Velocity of the wall patches (nondimensional, on a_inf) as a function of the patch and the
  /// face midpoint; no-slip walls move with it (moving grids; rotating bodies). Zero when unset.
  using WallVelocity = std::function<std::array<double, 2>(int patch, double x, double y)>;
  void set_wall_velocity(WallVelocity velocity) { wall_velocity_ = std::move(velocity); }
  bool viscous() const { return freestream_.model != FlowModel::euler; }
  const ViscousModel& viscous_model() const { return viscous_; }

  /// A volume source subtracted from the residual, 4 per cell (manufactured solutions).
  void set_source(BlockVector source) { source_ = std::move(source); }

  /// Pressure reconstructed to each boundary face (index f - interior_face_count()) by the last
  /// residual evaluation: the surface pressure for loads.
  const std::vector<double>& boundary_face_pressure() const { return boundary_pressure_; }

  /// Keeps the limiter values of the last residual evaluation (limiter freezing).
  void freeze_limiter(bool frozen) { limiter_frozen_ = frozen; }
  bool limiter_frozen() const { return limiter_frozen_; }

 private:
  /// Ghost state behind a boundary face for interior state w.
  Primitive ghost(int face, const Primitive& w) const;
  void compute_gradients(const std::vector<Primitive>& w);
  void compute_limiter(const std::vector<Primitive>& w);
  /// Viscous flux through face f from the primitives and gradients of the last residual call.
  Conserved viscous_face_flux(int f) const;
  /// nu_eff / distance across face f: the viscous wave speed for time steps and the Jacobian.
  double viscous_spectral_radius(int f, const Primitive& wl, const Primitive& wr) const;

  const Mesh& mesh_;
  FreestreamConditions freestream_;
  SpatialOptions options_;
  Primitive freestream_state_;
  // Least-squares geometry per cell: inverse of the 2x2 normal matrix (xx, xy, yy).
  std::vector<std::array<double, 3>> lsq_inverse_;
  std::array<std::vector<double>, 4> grad_x_, grad_y_, limiter_;
  BoundaryState farfield_state_;
  WallVelocity wall_velocity_;
  ViscousModel viscous_;
  BlockVector source_;
  bool limiter_frozen_ = false;
  bool limiter_valid_ = false;
  std::vector<Primitive> primitive_;
  std::vector<double> boundary_pressure_;
  std::vector<double> face_flux_;  ///< flux times length, 4 per face
};

}  // namespace rans
