#pragma once
// Cell-centred finite-volume discretisation of the Euler, laminar Navier-Stokes and RANS
// (Spalart-Allmaras, SA-neg) equations on a 2D mesh: Roe fluxes on reconstructed face states
// (least-squares gradients of the primitive variables, Venkatakrishnan limiter, optionally
// frozen), weak characteristic far field, slip or no-slip walls and symmetry by ghost states. It
// provides the residual R(Q) = sum of outward face fluxes and the first-order Jacobian dR/dQ of
// the mean flow, and the turbulence model's residual and scalar Jacobian (solved segregated);
// time integration lives elsewhere (steady_solver.hpp, unsteady_solver.hpp).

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
  /// rho nu~ per cell with the Spalart-Allmaras model; empty otherwise.
  std::vector<double> turbulence;
  int cell_count() const { return static_cast<int>(q[0].size()); }
  Conserved at(int c) const { return {q[0][c], q[1][c], q[2][c], q[3][c]}; }
  void set(int c, const Conserved& value) {
    for (int k = 0; k < kFlowVariables; ++k) q[k][c] = value[k];
  }
};

enum class FlowModel { euler, laminar, spalart_allmaras };

struct FreestreamConditions {
  double mach = 0.3;
  double alpha_rad = 0.0;
  PerfectGas gas;
  FlowModel model = FlowModel::euler;
  /// Reynolds number on U_inf and one mesh unit (laminar and RANS).
  double reynolds = 1e6;
  /// Freestream nu~ / nu of the Spalart-Allmaras model (3: NASA TMR's recommended value).
  double turbulence_ratio = 3.0;
  double prandtl = 0.72;
  double temperature_k = 288.15;  ///< freestream temperature, for Sutherland's law
  double sutherland_k = 110.4;    ///< Sutherland's constant (air)
  std::optional<std::string> validate() const;
};

/// The cells of a cell's least-squares gradient.
enum class GradientStencil {
  /// Its face neighbours (and the ghosts of its boundary faces): the compact stencil. On
  /// irregular triangles the second-order upwind scheme built on it can be unstable: its
  /// steady operator has eigenvalues of negative real part there (Haider, Croisille and
  /// Courbet, Numer. Math. 113, 2009), a mode that grows in pseudo-time (docs/flow-solver.md).
  faces,
  /// For a triangle every cell that shares a node with it (and the ghosts), the stencil Diskin
  /// and Thomas (AIAA J. 49, 2011) found accurate and stable for cell-centred schemes on
  /// triangles; a quadrilateral keeps its face neighbours.
  vertices,
};

struct SpatialOptions {
  bool second_order = true;
  GradientStencil gradient_stencil = GradientStencil::faces;
  /// K of Venkatakrishnan's limiter: larger limits less (smooth regions), smaller is more robust.
  double limiter_k = 5.0;
  double entropy_fix = 0.1;
  /// Implicit operator's convective part: Roe's dissipation matrix |A_Roe| (true) or the
  /// spectral radius (a Rusanov-type split; cheaper, more dissipative, slower to converge).
  bool roe_jacobian = true;
  std::optional<std::string> validate() const;
};

class Discretisation {
 public:
  Discretisation(const Mesh& mesh, FreestreamConditions freestream, SpatialOptions options);

  const Mesh& mesh() const { return mesh_; }
  const PerfectGas& gas() const { return freestream_.gas; }
  const Primitive& freestream() const { return freestream_state_; }
  FlowState uniform_state() const;
  /// Free-stream density and pressure, the velocity U_inf (1 - exp(-d / length)) with d the
  /// distance to the nearest wall: the walls start in gas at rest and the free stream moves past
  /// them further out. A gentler start than the impulsive uniform one, which opens a near vacuum
  /// in the lee of a cup at Mach 2. length <= 0 or no walls: the uniform state.
  FlowState ramped_state(double length) const;

  /// R(Q), 4 entries per cell (cell-major); dQ/dt = -R / area. `turbulence` false skips the
  /// turbulence model's residual (the mean flow still sees the state's eddy viscosity) and keeps
  /// that of the last full evaluation: Jacobian-free products of the mean flow.
  void residual(const FlowState& state, BlockVector& r, bool turbulence = true);
  /// Sum over a cell's faces of spectral radius times length, for local time steps.
  void wave_speed_sums(const FlowState& state, std::vector<double>& sums) const;
  /// First-order Jacobian dR/dQ (Roe's dissipation matrix, or a Rusanov-type split of the Roe
  /// flux), in `matrix`, whose pattern must come from make_matrix(); with `wave_sums`, also what
  /// wave_speed_sums() gives (the same numbers), from the face states the Jacobian evaluates.
  void jacobian(const FlowState& state, BlockMatrix& matrix,
                std::vector<double>* wave_sums = nullptr) const;
  BlockMatrix make_matrix() const;

  /// A state imposed on the far field instead of the uniform freestream, as a function of the
  /// face midpoint (inflow profiles; manufactured solutions).
  using BoundaryState = std::function<Primitive(double x, double y)>;
  void set_farfield_state(BoundaryState state) { farfield_state_ = std::move(state); }
  /// The far-field state at a point: the imposed one, or the free stream.
  Primitive farfield_at(double x, double y) const {
    return farfield_state_ ? farfield_state_(x, y) : freestream_state_;
  }
  /// Velocity of the wall patches (nondimensional, on a_inf) as a function of the patch and the
  /// face midpoint; no-slip walls move with it (moving grids; rotating bodies). Zero when unset.
  using WallVelocity = std::function<std::array<double, 2>(int patch, double x, double y)>;
  void set_wall_velocity(WallVelocity velocity) { wall_velocity_ = std::move(velocity); }
  bool viscous() const { return freestream_.model != FlowModel::euler; }
  bool turbulent() const { return freestream_.model == FlowModel::spalart_allmaras; }
  /// rho nu~ of the free stream (rho_inf = 1).
  double freestream_turbulence() const { return freestream_nu_tilde_; }
  /// nu~ imposed on the far field instead of the freestream value (manufactured solutions).
  using BoundaryScalar = std::function<double(double x, double y)>;
  void set_farfield_turbulence(BoundaryScalar nu_tilde) {
    farfield_turbulence_ = std::move(nu_tilde);
  }
  /// Distance of each cell centroid to the nearest wall face (computed at construction for the
  /// turbulence model); replaceable for manufactured solutions.
  const std::vector<double>& wall_distance() const { return wall_distance_; }
  void set_wall_distance(std::vector<double> distance);
  /// The turbulence model's residual of the last residual() call (one per cell; empty without
  /// the model), with the same sign convention: d(rho nu~)/dt = -R_t / area.
  const BlockVector& turbulence_residual() const { return turbulence_residual_; }
  /// A source subtracted from the turbulence residual (manufactured solutions).
  void set_turbulence_source(BlockVector source) { turbulence_source_ = std::move(source); }
  /// First-order Jacobian of the turbulence residual with respect to rho nu~ at the state of the
  /// last residual() call, mean flow frozen (upwind convection with that call's mass fluxes,
  /// diffusion, the destruction-dominated part of the source); pattern from make_scalar_matrix().
  void turbulence_jacobian(ScalarMatrix& matrix) const;
  ScalarMatrix make_scalar_matrix() const;
  /// mu_t per cell of a state (zero without the turbulence model), for output.
  std::vector<double> eddy_viscosity(const FlowState& state) const;
  const ViscousModel& viscous_model() const { return viscous_; }

  /// A volume source subtracted from the residual, 4 per cell (manufactured solutions).
  void set_source(BlockVector source) { source_ = std::move(source); }

  /// Pressure reconstructed to each boundary face (index f - interior_face_count()) by the last
  /// residual evaluation: the surface pressure for loads.
  const std::vector<double>& boundary_face_pressure() const { return boundary_pressure_; }
  /// Viscous momentum flux tau . n through each boundary face (2 per face, index
  /// f - interior_face_count(); n out of the fluid) of the last residual evaluation: the force
  /// per unit length of the viscous stress on a wall is minus it. Zero for inviscid flow.
  const std::vector<double>& boundary_face_viscous_flux() const { return boundary_viscous_; }
  /// Updates what the two above hold on the wall faces to `state`, as residual(state) would
  /// (the same numbers), from the wall cells and their neighbours alone: the loads of a state
  /// for a coupled exchange between sub-iterations at a small part of a residual's cost. The
  /// other faces, and the other cells' primitives and gradients, keep the last residual's.
  void evaluate_wall_faces(const FlowState& state);

  /// Moving grids (ALE). After the mesh's nodes moved (Mesh::move_nodes): recomputes what the
  /// discretisation derived from the geometry (least-squares weights; the wall distance too when
  /// asked, for deforming walls; it does not change under rigid motion).
  void update_geometry(bool wall_distance = false);
  /// The grid's motion over the current time step: for each face the area it sweeps per unit
  /// time (normal speed times length, positive out of its left cell), which the time integrator
  /// makes consistent with the cells' change of area (the geometric conservation law), and the
  /// velocity of each boundary face (2 per face, index f - interior_face_count()), which moving
  /// no-slip walls take (their normal part replaced by the swept-area speed). The fluxes see the
  /// flow relative to the moving faces.
  void set_grid_motion(const std::vector<double>& face_volume_rate,
                       const std::vector<double>& boundary_velocity);
  void clear_grid_motion();
  bool moving_grid() const { return !grid_speed_.empty(); }
  /// Normal speed of face f (0 on a fixed mesh).
  double grid_speed(int f) const { return grid_speed_.empty() ? 0.0 : grid_speed_[f]; }

  /// Keeps the limiter values of the last residual evaluation (limiter freezing).
  void freeze_limiter(bool frozen) { limiter_frozen_ = frozen; }
  /// Switches the reconstruction between first and second order (a first-order start).
  void set_second_order(bool second_order) {
    options_.second_order = second_order;
    limiter_valid_ = nu_limiter_valid_ = false;
  }
  bool second_order() const { return options_.second_order; }
  bool limiter_frozen() const { return limiter_frozen_; }

 private:
  void build_gradient_stencil();
  /// Calls f(cell, dx, dy, weight) for each cell of c's gradient stencil beyond its face
  /// neighbours: the centre-to-centre offset and the inverse-distance-squared weight.
  template <class F>
  void for_each_stencil_cell(int c, F&& f) const {
    for (int k = stencil_start_[c]; k < stencil_start_[c + 1]; ++k) {
      const int nb = stencil_cells_[k];
      const double dx = mesh_.cell_x()[nb] - mesh_.cell_x()[c];
      const double dy = mesh_.cell_y()[nb] - mesh_.cell_y()[c];
      f(nb, dx, dy, 1.0 / (dx * dx + dy * dy));
    }
  }
  void compute_least_squares_geometry();
  /// Ghost state behind a boundary face for interior state w.
  Primitive ghost(int face, const Primitive& w) const;
  void compute_gradients(const std::vector<Primitive>& w);
  void compute_limiter(const std::vector<Primitive>& w);
  void gradient_of(int cell, const std::vector<Primitive>& w);
  void limiter_of(int cell, const std::vector<Primitive>& w);
  /// The primitive state of cell c reconstructed to its face f (second order, limited).
  Primitive reconstructed(int c, int f) const;
  /// Viscous flux through face f from the primitives and gradients of the last residual call.
  Conserved viscous_face_flux(int f) const;
  /// nu_eff / distance across face f: the viscous wave speed for time steps and the Jacobian,
  /// with the eddy viscosity from the cells' rho nu~ (0 without the model).
  /// A face's term of wave_speed_sums(): (max convective spectral radius + 2 lambda_v) length.
  double face_wave_speed(int f, const Primitive& wl, const Primitive& wr, double lambda_v) const;
  double viscous_spectral_radius(int f, const Primitive& wl, const Primitive& wr,
                                 double rho_nu_l = 0.0, double rho_nu_r = 0.0) const;
  /// Ghost nu~ behind a boundary face for the interior value: the far-field value, minus it at a
  /// no-slip wall (nu~ = 0 on the wall), itself on symmetry and slip walls.
  double ghost_nu_tilde(int face, double value) const;
  /// rho nu~ of cell c, or (c < 0) of the ghost behind boundary face f with ghost primitive w.
  double rho_nu(const FlowState& state, int f, int c, const Primitive& w) const;
  /// Centre-to-centre vector of face f (to the ghost point on the boundary).
  std::array<double, 2> face_offset(int f) const;
  /// The turbulence model's residual from primitive_ and the face mass fluxes.
  void turbulence_residual_evaluate();

  const Mesh& mesh_;
  FreestreamConditions freestream_;
  SpatialOptions options_;
  Primitive freestream_state_;
  // Least-squares geometry per cell: inverse of the 2x2 normal matrix (xx, xy, yy).
  std::vector<std::array<double, 3>> lsq_inverse_;
  /// The gradient stencil's cells beyond the face neighbours (CSR; empty for the face stencil).
  std::vector<int> stencil_start_, stencil_cells_;
  std::array<std::vector<double>, 4> grad_x_, grad_y_, limiter_;
  BoundaryState farfield_state_;
  WallVelocity wall_velocity_;
  std::vector<double> grid_speed_, boundary_grid_velocity_;  ///< empty on a fixed mesh
  ViscousModel viscous_;
  BlockVector source_;
  // Turbulence model: freestream rho nu~, far-field override, wall distance, nu~ per cell with its
  // gradient and limiter, residual and the pieces of its Jacobian kept from the residual call.
  double freestream_nu_tilde_ = 0.0;
  BoundaryScalar farfield_turbulence_;
  std::vector<double> wall_distance_, nu_tilde_, nu_grad_x_, nu_grad_y_, nu_limiter_;
  std::vector<double> turbulence_diffusion_;  ///< D_f length / distance per face
  std::vector<double> turbulence_flux_;       ///< convection minus diffusion times length
  std::vector<double> source_derivative_;     ///< d(P - D)/d nu~ per cell
  BlockVector turbulence_residual_, turbulence_source_;
  bool limiter_frozen_ = false;
  bool limiter_valid_ = false;
  bool nu_limiter_valid_ = false;
  std::vector<Primitive> primitive_;
  std::vector<double> boundary_pressure_, boundary_viscous_;
  /// Wall faces, their cells, and those with their gradient stencils (evaluate_wall_faces(); fixed
  /// by the topology, built with the discretisation).
  std::vector<int> wall_faces_, wall_cells_, wall_stencil_;
  std::vector<double> face_flux_;  ///< flux times length, 4 per face
  /// Each interior face's wave speed times length, while jacobian() sums them per cell.
  mutable std::vector<double> face_wave_speed_;
  /// Whether two interior faces join the same two cells (their Jacobian blocks then add into
  /// one block, and the face loop that writes them runs on one thread).
  bool faces_share_cells_ = false;
};

}  // namespace rans
