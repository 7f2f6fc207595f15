
#include "rans/discretisation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "rans/spalart_allmaras.hpp"

namespace rans {
namespace {

double square(double x) { return x * x; }

double component(const Primitive& w, int k) {
  switch (k) {
    case 0:
      return w.rho;
    case 1:
      return w.u;
    case 2:
      return w.v;
    default:
      return w.p;
  }
}

// Venkatakrishnan's limiter function for an extrapolated change `d2` against the allowed
// change `d1` (Venkatakrishnan, AIAA 93-0880, Eq. 5), smooth with parameter eps2.
double venkatakrishnan(double d1, double d2, double eps2) {
  const double num = (d1 * d1 + eps2) + 2.0 * d2 * d1;
  const double den = d1 * d1 + 2.0 * d2 * d2 + d1 * d2 + eps2;
  return num / den;
}

// Where the ghost value of a boundary face lives, from the centroid of its cell: a far-field
// value is the state at the face itself; a wall or symmetry ghost mirrors the cell across it.
std::array<double, 2> ghost_offset(const Mesh& m, int f) {
  const int c = m.face_left()[f];
  const double dx = m.face_x()[f] - m.cell_x()[c], dy = m.face_y()[f] - m.cell_y()[c];
  if (m.patches()[m.face_patch()[f]].kind == PatchKind::farfield) return {dx, dy};
  const double d = 2.0 * (dx * m.face_nx()[f] + dy * m.face_ny()[f]);
  return {d * m.face_nx()[f], d * m.face_ny()[f]};
}

// The boundary faces on no-slip wall patches, in face order.
std::vector<int> wall_face_list(const Mesh& m) {
  std::vector<int> walls;
  for (int f = m.interior_face_count(); f < m.face_count(); ++f) {
    if (m.patches()[m.face_patch()[f]].kind == PatchKind::wall) walls.push_back(f);
  }
  return walls;
}

// Exact distance of every cell centroid to the nearest wall face (a search over all wall faces;
// their number grows like the square root of the cell count in 2D).
std::vector<double> wall_distances(const Mesh& m) {
  const std::vector<int> walls = wall_face_list(m);
  std::vector<double> d(m.cell_count(), std::numeric_limits<double>::infinity());
  const int n = m.cell_count();
#pragma omp parallel for schedule(static)
  for (int c = 0; c < n; ++c) {
    double best = std::numeric_limits<double>::infinity();
    for (int f : walls) {
      const auto [a, b] = m.face_nodes()[f];
      best = std::min(best, segment_distance(m.cell_x()[c], m.cell_y()[c], m.node_x()[a],
                                             m.node_y()[a], m.node_x()[b], m.node_y()[b]));
    }
    d[c] = best;
  }
  return d;
}

}  // namespace

std::optional<std::string> FreestreamConditions::validate() const {
  if (!(mach > 0.0) || !std::isfinite(mach)) return "mach must be > 0";
  if (!std::isfinite(alpha_rad)) return "angle of attack must be finite";
  if (!(gas.gamma > 1.0)) return "gamma must be > 1";
  if (model != FlowModel::euler) {
    if (!(reynolds > 0.0) || !std::isfinite(reynolds)) return "reynolds must be > 0";
    if (!(prandtl > 0.0)) return "prandtl must be > 0";
    if (!(temperature_k > 0.0)) return "temperature_k must be > 0";
    if (!(sutherland_k >= 0.0)) return "sutherland_k must be >= 0";
  }
  if (model == FlowModel::spalart_allmaras &&
      !(turbulence_ratio >= 0.0 && std::isfinite(turbulence_ratio))) {
    return "turbulence_ratio must be >= 0";
  }
  return std::nullopt;
}

std::optional<std::string> SpatialOptions::validate() const {
  if (!(limiter_k > 0.0)) return "limiter_k must be > 0";
  if (!(entropy_fix >= 0.0 && entropy_fix < 1.0)) return "entropy_fix must be in [0, 1)";
  return std::nullopt;
}

Discretisation::Discretisation(const Mesh& mesh, FreestreamConditions freestream,
                               SpatialOptions options)
    : mesh_(mesh), freestream_(freestream), options_(options) {
  if (auto p = freestream_.validate()) throw std::invalid_argument(*p);
  if (auto p = options_.validate()) throw std::invalid_argument(*p);
  freestream_state_ = freestream_.gas.freestream(freestream_.mach, freestream_.alpha_rad);
  viscous_.gamma = freestream_.gas.gamma;
  viscous_.viscosity_scale = viscous() ? freestream_.mach / freestream_.reynolds : 0.0;
  viscous_.prandtl = freestream_.prandtl;
  viscous_.sutherland_ratio = freestream_.sutherland_k / freestream_.temperature_k;
  const int n = mesh.cell_count();
  if (turbulent()) {
    // nu_inf = mu(T_inf) / rho_inf = the viscosity scale.
    freestream_nu_tilde_ = freestream_.turbulence_ratio * viscous_.viscosity_scale;
    wall_distance_ = wall_distances(mesh);  // infinite without walls: no destruction
    turbulence_residual_ = BlockVector::Zero(n);
  }
  build_gradient_stencil();
  for (int k = 0; k < 4; ++k) {
    grad_x_[k].assign(n, 0.0);
    grad_y_[k].assign(n, 0.0);
    limiter_[k].assign(n, 1.0);
  }
  compute_least_squares_geometry();
  std::vector<std::pair<int, int>> pairs(mesh.interior_face_count());
  for (int f = 0; f < mesh.interior_face_count(); ++f) {
    pairs[f] = std::minmax(mesh.face_left()[f], mesh.face_right()[f]);
  }
  std::sort(pairs.begin(), pairs.end());
  faces_share_cells_ = std::adjacent_find(pairs.begin(), pairs.end()) != pairs.end();
  // The wall faces, their cells and those cells' gradient stencils, for evaluate_wall_faces().
  wall_faces_ = wall_face_list(mesh);
  std::vector<char> role(n, 0);  // 2: a wall cell, 1: its neighbour
  for (const int f : wall_faces_) {
    const int c = mesh.face_left()[f];
    if (role[c] != 2) wall_cells_.push_back(c);
    role[c] = 2;
  }
  for (const int c : wall_cells_) {
    for (int k = mesh.cell_face_offsets()[c]; k < mesh.cell_face_offsets()[c + 1]; ++k) {
      const int f = mesh.cell_faces()[k];
      const int nb = mesh.face_left()[f] == c ? mesh.face_right()[f] : mesh.face_left()[f];
      if (nb >= 0 && role[nb] == 0) role[nb] = 1;
    }
    for (int k = stencil_start_[c]; k < stencil_start_[c + 1]; ++k) {
      if (role[stencil_cells_[k]] == 0) role[stencil_cells_[k]] = 1;
    }
  }
  for (int c = 0; c < n; ++c) {
    if (role[c] != 0) wall_stencil_.push_back(c);
  }
}

void Discretisation::build_gradient_stencil() {
  const Mesh& mesh = mesh_;
  const int n = mesh.cell_count();
  stencil_start_.assign(n + 1, 0);
  stencil_cells_.clear();
  if (options_.gradient_stencil == GradientStencil::faces) return;
  const auto& node_offsets = mesh.cell_node_offsets();
  const auto& nodes = mesh.cell_nodes();
  const int n_nodes = static_cast<int>(mesh.node_x().size());
  std::vector<int> node_start(n_nodes + 1, 0);
  for (int c = 0; c < n; ++c) {
    for (int k = node_offsets[c]; k < node_offsets[c + 1]; ++k) ++node_start[nodes[k] + 1];
  }
  for (int v = 0; v < n_nodes; ++v) node_start[v + 1] += node_start[v];
  std::vector<int> node_cells(node_start[n_nodes]);
  std::vector<int> next(node_start.begin(), node_start.end() - 1);
  for (int c = 0; c < n; ++c) {
    for (int k = node_offsets[c]; k < node_offsets[c + 1]; ++k) node_cells[next[nodes[k]]++] = c;
  }
  // The cells sharing a node with triangle c, less c and its face neighbours (the gradient's
  // face loop adds those), in ascending order. Quadrilaterals keep their face neighbours: on
  // smooth quads that stencil is the more accurate (the manufactured SA solution on skewed quads
  // converges at 1.85 with it, 1.60 with the node neighbours).
  std::vector<int> found;
  for (int c = 0; c < n; ++c) {
    stencil_start_[c + 1] = static_cast<int>(stencil_cells_.size());
    if (node_offsets[c + 1] - node_offsets[c] != 3) continue;
    found.clear();
    for (int k = node_offsets[c]; k < node_offsets[c + 1]; ++k) {
      const int v = nodes[k];
      found.insert(found.end(), node_cells.begin() + node_start[v],
                   node_cells.begin() + node_start[v + 1]);
    }
    std::sort(found.begin(), found.end());
    found.erase(std::unique(found.begin(), found.end()), found.end());
    for (const int cell : found) {
      bool listed = cell == c;
      for (int k = mesh.cell_face_offsets()[c]; !listed && k < mesh.cell_face_offsets()[c + 1];
           ++k) {
        const int f = mesh.cell_faces()[k];
        listed = mesh.face_left()[f] == cell || mesh.face_right()[f] == cell;
      }
      if (!listed) stencil_cells_.push_back(cell);
    }
    stencil_start_[c + 1] = static_cast<int>(stencil_cells_.size());
  }
  stencil_cells_.shrink_to_fit();
}

void Discretisation::compute_least_squares_geometry() {
  const Mesh& mesh = mesh_;
  const int n = mesh.cell_count();
  const auto& offsets = mesh.cell_face_offsets();
  const auto& faces = mesh.cell_faces();
  lsq_inverse_.resize(n);
  // Least-squares normal matrices from face neighbours and, on the boundary, the ghost point
  // mirrored across the face; gathered per cell (faces in ascending order, as a face loop would
  // add them), in parallel: a moving mesh redoes this at every motion.
#pragma omp parallel for schedule(static)
  for (int c = 0; c < n; ++c) {
    double xx = 0.0, xy = 0.0, yy = 0.0;
    for (int k = offsets[c]; k < offsets[c + 1]; ++k) {
      const int f = faces[k];
      const int l = mesh.face_left()[f], r = mesh.face_right()[f];
      double dx, dy;
      if (r >= 0) {
        dx = mesh.cell_x()[r] - mesh.cell_x()[l];
        dy = mesh.cell_y()[r] - mesh.cell_y()[l];
        if (c == r) {
          dx = -dx;
          dy = -dy;
        }
      } else {
        const auto d = ghost_offset(mesh, f);
        dx = d[0];
        dy = d[1];
      }
      const double w = 1.0 / (dx * dx + dy * dy);  // inverse-distance-squared weights
      xx += w * dx * dx;
      xy += w * dx * dy;
      yy += w * dy * dy;
    }
    for_each_stencil_cell(c, [&](int, double dx, double dy, double w) {
      xx += w * dx * dx;
      xy += w * dx * dy;
      yy += w * dy * dy;
    });
    const double det = xx * yy - xy * xy;
    lsq_inverse_[c] = {yy / det, -xy / det, xx / det};
  }
}

void Discretisation::update_geometry(bool wall_distance) {
  compute_least_squares_geometry();
  if (wall_distance && turbulent()) wall_distance_ = wall_distances(mesh_);
  limiter_valid_ = nu_limiter_valid_ = false;
}

void Discretisation::set_grid_motion(const std::vector<double>& face_volume_rate,
                                     const std::vector<double>& boundary_velocity) {
  const int n_faces = mesh_.face_count();
  const int n_boundary = n_faces - mesh_.interior_face_count();
  if (static_cast<int>(face_volume_rate.size()) != n_faces ||
      static_cast<int>(boundary_velocity.size()) != 2 * n_boundary) {
    throw std::invalid_argument(
        "grid motion needs a volume rate per face and a velocity per "
        "boundary face");
  }
  grid_speed_.resize(n_faces);
#pragma omp parallel for schedule(static)
  for (int f = 0; f < n_faces; ++f) grid_speed_[f] = face_volume_rate[f] / mesh_.face_length()[f];
  boundary_grid_velocity_.assign(boundary_velocity.begin(), boundary_velocity.end());
}

void Discretisation::clear_grid_motion() {
  grid_speed_.clear();
  boundary_grid_velocity_.clear();
}

FlowState Discretisation::uniform_state() const {
  FlowState s;
  const Conserved q = freestream_.gas.conserved(freestream_state_);
  for (int k = 0; k < 4; ++k) s.q[k].assign(mesh_.cell_count(), q[k]);
  if (turbulent()) s.turbulence.assign(mesh_.cell_count(), freestream_nu_tilde_);
  return s;
}

FlowState Discretisation::ramped_state(double length) const {
  FlowState s = uniform_state();
  if (!(length > 0.0)) return s;
  const std::vector<double> distance = turbulent() ? wall_distance_ : wall_distances(mesh_);
  for (int c = 0; c < mesh_.cell_count(); ++c) {
    if (!std::isfinite(distance[c])) continue;
    Primitive w = freestream_state_;
    const double scale = 1.0 - std::exp(-distance[c] / length);
    w.u *= scale;
    w.v *= scale;
    const Conserved q = freestream_.gas.conserved(w);
    for (int k = 0; k < 4; ++k) s.q[k][c] = q[k];
  }
  return s;
}

void Discretisation::set_wall_distance(std::vector<double> distance) {
  if (static_cast<int>(distance.size()) != mesh_.cell_count()) {
    throw std::invalid_argument("wall distance needs one value per cell");
  }
  wall_distance_ = std::move(distance);
}

std::array<double, 2> Discretisation::face_offset(int f) const {
  const int l = mesh_.face_left()[f], r = mesh_.face_right()[f];
  if (r >= 0) return {mesh_.cell_x()[r] - mesh_.cell_x()[l], mesh_.cell_y()[r] - mesh_.cell_y()[l]};
  return ghost_offset(mesh_, f);
}

double Discretisation::ghost_nu_tilde(int face, double value) const {
  switch (mesh_.patches()[mesh_.face_patch()[face]].kind) {
    case PatchKind::farfield:
      return farfield_turbulence_ ? farfield_turbulence_(mesh_.face_x()[face], mesh_.face_y()[face])
                                  : freestream_nu_tilde_;
    case PatchKind::wall:
      return -value;
    case PatchKind::symmetry:
      return value;
  }
  return value;
}

std::vector<double> Discretisation::eddy_viscosity(const FlowState& state) const {
  std::vector<double> mu_t(mesh_.cell_count(), 0.0);
  if (!turbulent()) return mu_t;
  for (int c = 0; c < mesh_.cell_count(); ++c) {
    const Primitive w = freestream_.gas.primitive(state.at(c));
    const double mu = viscous_.viscosity(freestream_.gas.gamma * w.p / w.rho);
    mu_t[c] = SpalartAllmaras::eddy_viscosity(w.rho, state.turbulence[c] / w.rho, mu);
  }
  return mu_t;
}

BlockMatrix Discretisation::make_matrix() const {
  std::vector<std::vector<int>> neighbours(mesh_.cell_count());
  for (int f = 0; f < mesh_.interior_face_count(); ++f) {
    neighbours[mesh_.face_left()[f]].push_back(mesh_.face_right()[f]);
    neighbours[mesh_.face_right()[f]].push_back(mesh_.face_left()[f]);
  }
  return BlockMatrix(neighbours);
}

Primitive Discretisation::ghost(int face, const Primitive& w) const {
  const int patch = mesh_.face_patch()[face];
  if (mesh_.patches()[patch].kind == PatchKind::farfield) {
    return farfield_state_ ? farfield_state_(mesh_.face_x()[face], mesh_.face_y()[face])
                           : freestream_state_;
  }
  const double nx = mesh_.face_nx()[face], ny = mesh_.face_ny()[face];
  const double grid_normal = grid_speed(face);
  if (viscous() && mesh_.patches()[patch].kind == PatchKind::wall) {
    // No-slip adiabatic wall: the face velocity is the wall's, the face temperature gradient 0.
    // On a moving mesh the wall moves with the grid, its normal speed that of the face's swept
    // area so that no mass crosses it.
    std::array<double, 2> wall{0.0, 0.0};
    if (wall_velocity_) {
      wall = wall_velocity_(patch, mesh_.face_x()[face], mesh_.face_y()[face]);
    } else if (!boundary_grid_velocity_.empty()) {
      const size_t b = 2 * static_cast<size_t>(face - mesh_.interior_face_count());
      wall = {boundary_grid_velocity_[b], boundary_grid_velocity_[b + 1]};
      const double correction = grid_normal - (wall[0] * nx + wall[1] * ny);
      wall[0] += correction * nx;
      wall[1] += correction * ny;
    }
    return {w.rho, 2.0 * wall[0] - w.u, 2.0 * wall[1] - w.v, w.p};
  }
  // Slip wall and symmetry: mirror the normal velocity relative to the (moving) face.
  const double un = w.u * nx + w.v * ny - grid_normal;
  return {w.rho, w.u - 2.0 * un * nx, w.v - 2.0 * un * ny, w.p};
}

void Discretisation::compute_gradients(const std::vector<Primitive>& w) {
  const int n = mesh_.cell_count();
  // A cell-parallel gather, so no two threads write the same cell.
#pragma omp parallel for schedule(static)
  for (int c = 0; c < n; ++c) gradient_of(c, w);
}

void Discretisation::gradient_of(int c, const std::vector<Primitive>& w) {
  // Weighted least squares over the face neighbours (and boundary ghosts) of the cell, then the
  // rest of the stencil.
  const auto& offsets = mesh_.cell_face_offsets();
  const auto& faces = mesh_.cell_faces();
  double bx[4] = {0, 0, 0, 0}, by[4] = {0, 0, 0, 0};
  for (int k = offsets[c]; k < offsets[c + 1]; ++k) {
    const int f = faces[k];
    const int l = mesh_.face_left()[f], r = mesh_.face_right()[f];
    double dx, dy;
    Primitive other;
    if (r >= 0) {
      const int nb = l == c ? r : l;
      dx = mesh_.cell_x()[nb] - mesh_.cell_x()[c];
      dy = mesh_.cell_y()[nb] - mesh_.cell_y()[c];
      other = w[nb];
    } else {
      const auto d = ghost_offset(mesh_, f);
      dx = d[0];
      dy = d[1];
      other = ghost(f, w[c]);
    }
    const double weight = 1.0 / (dx * dx + dy * dy);
    for (int v = 0; v < 4; ++v) {
      const double dq = component(other, v) - component(w[c], v);
      bx[v] += weight * dx * dq;
      by[v] += weight * dy * dq;
    }
  }
  for_each_stencil_cell(c, [&](int nb, double dx, double dy, double weight) {
    for (int v = 0; v < 4; ++v) {
      const double dq = component(w[nb], v) - component(w[c], v);
      bx[v] += weight * dx * dq;
      by[v] += weight * dy * dq;
    }
  });
  const auto& m = lsq_inverse_[c];
  for (int v = 0; v < 4; ++v) {
    grad_x_[v][c] = m[0] * bx[v] + m[1] * by[v];
    grad_y_[v][c] = m[1] * bx[v] + m[2] * by[v];
  }
}

void Discretisation::compute_limiter(const std::vector<Primitive>& w) {
  const int n = mesh_.cell_count();
#pragma omp parallel for schedule(static)
  for (int c = 0; c < n; ++c) limiter_of(c, w);
}

void Discretisation::limiter_of(int c, const std::vector<Primitive>& w) {
  const auto& offsets = mesh_.cell_face_offsets();
  const auto& faces = mesh_.cell_faces();
  const double k3 = options_.limiter_k * options_.limiter_k * options_.limiter_k;
  double lo[4], hi[4], phi[4] = {1.0, 1.0, 1.0, 1.0};
  for (int v = 0; v < 4; ++v) lo[v] = hi[v] = component(w[c], v);
  for (int k = offsets[c]; k < offsets[c + 1]; ++k) {
    const int f = faces[k];
    const int l = mesh_.face_left()[f], r = mesh_.face_right()[f];
    const Primitive other = r >= 0 ? w[l == c ? r : l] : ghost(f, w[c]);
    for (int v = 0; v < 4; ++v) {
      lo[v] = std::min(lo[v], component(other, v));
      hi[v] = std::max(hi[v], component(other, v));
    }
  }
  // Venkatakrishnan's threshold (K h)^3 is in units of the variable squared, set for values of
  // order one (the free stream): for density and pressure it scales with the cell's value
  // relative to the free stream, or it leaves the reconstruction unlimited where they are
  // small (the low-pressure wake of the Mach 2 canopy blew up in one cell).
  const double eps2 = k3 * mesh_.cell_area()[c] * std::sqrt(mesh_.cell_area()[c]);
  const double rho_ratio = w[c].rho / freestream_state_.rho, p_ratio = w[c].p / freestream_state_.p;
  const double eps2_of[4] = {eps2 * std::min(1.0, rho_ratio * rho_ratio), eps2, eps2,
                             eps2 * std::min(1.0, p_ratio * p_ratio)};
  for (int k = offsets[c]; k < offsets[c + 1]; ++k) {
    const int f = faces[k];
    const double dx = mesh_.face_x()[f] - mesh_.cell_x()[c];
    const double dy = mesh_.face_y()[f] - mesh_.cell_y()[c];
    for (int v = 0; v < 4; ++v) {
      const double d2 = grad_x_[v][c] * dx + grad_y_[v][c] * dy;
      const double wc = component(w[c], v);
      double p = 1.0;
      if (d2 > 1e-300) {
        p = venkatakrishnan(hi[v] - wc, d2, eps2_of[v]);
      } else if (d2 < -1e-300) {
        p = venkatakrishnan(lo[v] - wc, d2, eps2_of[v]);
      }
      phi[v] = std::min(phi[v], std::min(p, 1.0));
    }
  }
  for (int v = 0; v < 4; ++v) limiter_[v][c] = phi[v];
}

Conserved Discretisation::viscous_face_flux(int f) const {
  const int l = mesh_.face_left()[f], r = mesh_.face_right()[f];
  const double gamma = freestream_.gas.gamma;
  const Primitive& wl = primitive_[l];
  const Primitive wr = r >= 0 ? primitive_[r] : ghost(f, wl);
  // Centre-to-centre direction (to the mirrored or face ghost point on the boundary).
  double dx, dy;
  if (r >= 0) {
    dx = mesh_.cell_x()[r] - mesh_.cell_x()[l];
    dy = mesh_.cell_y()[r] - mesh_.cell_y()[l];
  } else {
    const auto d = ghost_offset(mesh_, f);
    dx = d[0];
    dy = d[1];
  }
  const double dist = std::sqrt(dx * dx + dy * dy), tx = dx / dist, ty = dy / dist;
  // Face gradient: the mean of the cell gradients with its component along the centre line
  // replaced by the difference quotient (Weiss et al., AIAA J. 37 (1999); keeps the stencil
  // compact and damps odd-even modes). On the boundary the cell's own gradient is used.
  auto temperature = [gamma](const Primitive& w) { return gamma * w.p / w.rho; };
  auto cell_grad = [&](int c, int k) -> std::array<double, 2> {
    if (k < 3) return {grad_x_[k][c], grad_y_[k][c]};
    // T = gamma p / rho: grad T = gamma (grad p / rho - p grad rho / rho^2).
    const Primitive& w = primitive_[c];
    return {gamma * (grad_x_[3][c] / w.rho - w.p * grad_x_[0][c] / (w.rho * w.rho)),
            gamma * (grad_y_[3][c] / w.rho - w.p * grad_y_[0][c] / (w.rho * w.rho))};
  };
  auto face_grad = [&](int k, double value_l, double value_r) -> std::array<double, 2> {
    std::array<double, 2> g = cell_grad(l, k);
    if (r >= 0) {
      const auto gr = cell_grad(r, k);
      g = {0.5 * (g[0] + gr[0]), 0.5 * (g[1] + gr[1])};
    }
    const double correction = (value_r - value_l) / dist - (g[0] * tx + g[1] * ty);
    return {g[0] + correction * tx, g[1] + correction * ty};
  };
  const auto gu = face_grad(1, wl.u, wr.u);
  const auto gv = face_grad(2, wl.v, wr.v);
  const auto gt = face_grad(3, temperature(wl), temperature(wr));
  const double u = 0.5 * (wl.u + wr.u), v = 0.5 * (wl.v + wr.v);
  const double t_face = 0.5 * (temperature(wl) + temperature(wr));
  const double mu = viscous_.viscosity(t_face);
  double mu_t = 0.0;
  if (turbulent()) {
    // Eddy viscosity from the face's nu~ (zero on a no-slip wall, whose ghost is -nu~).
    const double nu_l = nu_tilde_[l], nu_r = r >= 0 ? nu_tilde_[r] : ghost_nu_tilde(f, nu_l);
    mu_t = SpalartAllmaras::eddy_viscosity(0.5 * (wl.rho + wr.rho), 0.5 * (nu_l + nu_r), mu);
  }
  return viscous_.flux(u, v, gu, gv, gt, mu + mu_t,
                       viscous_.conductivity(mu, mu_t, SpalartAllmaras::turbulent_prandtl),
                       mesh_.face_nx()[f], mesh_.face_ny()[f]);
}

Primitive Discretisation::reconstructed(int c, int f) const {
  Primitive w = primitive_[c];
  if (!options_.second_order) return w;
  const double dx = mesh_.face_x()[f] - mesh_.cell_x()[c];
  const double dy = mesh_.face_y()[f] - mesh_.cell_y()[c];
  double* parts[4] = {&w.rho, &w.u, &w.v, &w.p};
  for (int k = 0; k < 4; ++k) {
    *parts[k] += limiter_[k][c] * (grad_x_[k][c] * dx + grad_y_[k][c] * dy);
  }
  // Venkatakrishnan's limiter may overshoot slightly: near vacuum (the lee of a body in a
  // supersonic start) that can make a face state unphysical; such a face takes the cell value.
  return w.rho > 0.0 && w.p > 0.0 ? w : primitive_[c];
}

void Discretisation::evaluate_wall_faces(const FlowState& state) {
  const int n = mesh_.cell_count();
  const int n_interior = mesh_.interior_face_count();
  if (static_cast<int>(primitive_.size()) != n ||
      static_cast<int>(boundary_pressure_.size()) != mesh_.face_count() - n_interior) {
    BlockVector r;  // no evaluation yet to update: a whole one
    residual(state, r, false);
    return;
  }
  const PerfectGas& gas = freestream_.gas;
  for (const int c : wall_stencil_) primitive_[c] = gas.primitive(state.at(c));
  if (turbulent()) {
    for (const int c : wall_cells_) nu_tilde_[c] = state.turbulence[c] / primitive_[c].rho;
  }
  if (options_.second_order || viscous()) {
    for (const int c : wall_cells_) gradient_of(c, primitive_);
  }
  if (options_.second_order && !(limiter_frozen_ && limiter_valid_)) {
    for (const int c : wall_cells_) limiter_of(c, primitive_);
  }
  for (const int f : wall_faces_) {
    const int b = f - n_interior;
    boundary_pressure_[b] = reconstructed(mesh_.face_left()[f], f).p;
    if (viscous()) {
      const Conserved fv = viscous_face_flux(f);
      boundary_viscous_[2 * static_cast<size_t>(b)] = fv[1];
      boundary_viscous_[2 * static_cast<size_t>(b) + 1] = fv[2];
    }
  }
}

void Discretisation::residual(const FlowState& state, BlockVector& r, bool turbulence) {
  const int n = mesh_.cell_count();
  const PerfectGas& gas = freestream_.gas;
  primitive_.resize(n);
#pragma omp parallel for schedule(static)
  for (int c = 0; c < n; ++c) primitive_[c] = gas.primitive(state.at(c));
  if (turbulent()) {
    if (static_cast<int>(state.turbulence.size()) != n) {
      throw std::invalid_argument("the turbulence model needs rho nu~ in every cell");
    }
    nu_tilde_.resize(n);
    for (int c = 0; c < n; ++c) nu_tilde_[c] = state.turbulence[c] / primitive_[c].rho;
  }
  if (options_.second_order || viscous()) compute_gradients(primitive_);
  if (options_.second_order) {
    if (!(limiter_frozen_ && limiter_valid_)) {
      compute_limiter(primitive_);
      limiter_valid_ = true;
    }
  }
  // Face fluxes in parallel over faces, then a cell-parallel gather: no write conflicts.
  const int n_faces = mesh_.face_count();
  const int n_interior = mesh_.interior_face_count();
  face_flux_.resize(4 * static_cast<size_t>(n_faces));
  boundary_pressure_.resize(n_faces - n_interior);
  boundary_viscous_.assign(2 * static_cast<size_t>(n_faces - n_interior), 0.0);
#pragma omp parallel for schedule(static)
  for (int f = 0; f < n_faces; ++f) {
    const int l = mesh_.face_left()[f], rc = mesh_.face_right()[f];
    const double nx = mesh_.face_nx()[f], ny = mesh_.face_ny()[f], len = mesh_.face_length()[f];
    const Primitive wl = reconstructed(l, f);
    if (rc < 0) boundary_pressure_[f - n_interior] = wl.p;
    const Primitive wr = rc >= 0 ? reconstructed(rc, f) : ghost(f, wl);
    Conserved flux = upwind_flux(gas, wl, wr, nx, ny, grid_speed(f), options_.entropy_fix);
    if (viscous()) {
      const Conserved fv = viscous_face_flux(f);
      for (int k = 0; k < 4; ++k) flux[k] -= fv[k];
      if (rc < 0) {
        boundary_viscous_[2 * static_cast<size_t>(f - n_interior)] = fv[1];
        boundary_viscous_[2 * static_cast<size_t>(f - n_interior) + 1] = fv[2];
      }
    }
    for (int k = 0; k < 4; ++k) face_flux_[4 * static_cast<size_t>(f) + k] = flux[k] * len;
  }
  r.resize(4 * n);
  const auto& offsets = mesh_.cell_face_offsets();
  const auto& faces = mesh_.cell_faces();
#pragma omp parallel for schedule(static)
  for (int c = 0; c < n; ++c) {
    double sum[4] = {0, 0, 0, 0};
    for (int k = offsets[c]; k < offsets[c + 1]; ++k) {
      const int f = faces[k];
      const double sign = mesh_.face_left()[f] == c ? 1.0 : -1.0;
      for (int v = 0; v < 4; ++v) sum[v] += sign * face_flux_[4 * static_cast<size_t>(f) + v];
    }
    for (int v = 0; v < 4; ++v) r(4 * c + v) = sum[v];
  }
  if (source_.size() == r.size()) r -= source_;
  if (turbulent() && turbulence) turbulence_residual_evaluate();
}

double Discretisation::viscous_spectral_radius(int f, const Primitive& wl, const Primitive& wr,
                                               double rho_nu_l, double rho_nu_r) const {
  if (!viscous()) return 0.0;
  const int l = mesh_.face_left()[f], r = mesh_.face_right()[f];
  double dist;
  if (r >= 0) {
    dist = std::sqrt(square(mesh_.cell_x()[r] - mesh_.cell_x()[l]) +
                     square(mesh_.cell_y()[r] - mesh_.cell_y()[l]));
  } else {
    const auto d = ghost_offset(mesh_, f);
    dist = std::sqrt(d[0] * d[0] + d[1] * d[1]);
  }
  const double gamma = freestream_.gas.gamma;
  const double t = 0.5 * gamma * (wl.p / wl.rho + wr.p / wr.rho);
  const double rho = 0.5 * (wl.rho + wr.rho);
  const double mu = viscous_.viscosity(t);
  const double mu_t =
      turbulent() ? SpalartAllmaras::eddy_viscosity(rho, 0.5 * (rho_nu_l + rho_nu_r) / rho, mu)
                  : 0.0;
  const double diffusivity =
      std::max(4.0 / 3.0 * (mu + mu_t),
               gamma * (mu / viscous_.prandtl + mu_t / SpalartAllmaras::turbulent_prandtl)) /
      rho;
  return diffusivity / dist;
}

double Discretisation::rho_nu(const FlowState& state, int f, int c, const Primitive& w) const {
  if (!turbulent()) return 0.0;
  if (c >= 0) return state.turbulence[c];
  const int l = mesh_.face_left()[f];
  return ghost_nu_tilde(f, state.turbulence[l] / state.q[0][l]) * w.rho;
}

double Discretisation::face_wave_speed(int f, const Primitive& wl, const Primitive& wr,
                                       double lambda_v) const {
  const PerfectGas& gas = freestream_.gas;
  const double nx = mesh_.face_nx()[f], ny = mesh_.face_ny()[f], gs = grid_speed(f);
  const double lambda =
      std::max(spectral_radius(gas, wl, nx, ny, gs), spectral_radius(gas, wr, nx, ny, gs)) +
      2.0 * lambda_v;
  return lambda * mesh_.face_length()[f];
}

void Discretisation::wave_speed_sums(const FlowState& state, std::vector<double>& sums) const {
  const PerfectGas& gas = freestream_.gas;
  const int n = mesh_.cell_count();
  const auto& offsets = mesh_.cell_face_offsets();
  const auto& faces = mesh_.cell_faces();
  sums.resize(n);
#pragma omp parallel for schedule(static)
  for (int c = 0; c < n; ++c) {
    double sum = 0.0;
    for (int k = offsets[c]; k < offsets[c + 1]; ++k) {
      const int f = faces[k];
      const int l = mesh_.face_left()[f], r = mesh_.face_right()[f];
      const Primitive wl = gas.primitive(state.at(l));
      const Primitive wr = r >= 0 ? gas.primitive(state.at(r)) : ghost(f, wl);
      sum += face_wave_speed(
          f, wl, wr,
          viscous_spectral_radius(f, wl, wr, rho_nu(state, f, l, wl), rho_nu(state, f, r, wr)));
    }
    sums[c] = sum;
  }
}

void Discretisation::jacobian(const FlowState& state, BlockMatrix& matrix,
                              std::vector<double>* wave_sums) const {
  const PerfectGas& gas = freestream_.gas;
  const int n = mesh_.cell_count();
  const auto& offsets = mesh_.cell_face_offsets();
  const auto& faces = mesh_.cell_faces();
  // Flux ~ (F_L + F_R)/2 - lambda (Q_R - Q_L)/2: dF/dQ_L = (A_L + lambda)/2,
  // dF/dQ_R = (A_R - lambda)/2; viscous terms as a scalar diffusion with the viscous spectral
  // radius (thin-layer style).
  // The face's blocks; returns its viscous spectral radius.
  const auto face_blocks = [&](int f, const Primitive& wl, const Primitive& wr, Block& dl,
                               Block& dr) {
    const int l = mesh_.face_left()[f], r = mesh_.face_right()[f];
    const double nx = mesh_.face_nx()[f], ny = mesh_.face_ny()[f];
    const double lambda_v =
        viscous_spectral_radius(f, wl, wr, rho_nu(state, f, l, wl), rho_nu(state, f, r, wr));
    const double gs = grid_speed(f);
    dl = 0.5 * flux_jacobian(gas, wl, nx, ny, gs);
    dr = 0.5 * flux_jacobian(gas, wr, nx, ny, gs);
    if (options_.roe_jacobian) {
      const Matrix4 dissipation =
          roe_dissipation_matrix(gas, wl, wr, nx, ny, gs, options_.entropy_fix);
      dl.noalias() += 0.5 * dissipation;
      dr.noalias() -= 0.5 * dissipation;
    } else {
      const double lambda =
          std::max(spectral_radius(gas, wl, nx, ny, gs), spectral_radius(gas, wr, nx, ny, gs));
      dl.diagonal().array() += 0.5 * lambda;
      dr.diagonal().array() -= 0.5 * lambda;
    }
    dl.diagonal().array() += lambda_v;
    dr.diagonal().array() -= lambda_v;
    return lambda_v;
  };
  if (wave_sums != nullptr) {
    face_wave_speed_.resize(mesh_.interior_face_count());
    wave_sums->resize(n);
  }
  // Each interior face's blocks once: dR_l/dQ_r = len dF/dQ_R in row l and dR_r/dQ_l =
  // -len dF/dQ_L in row r, blocks that belong to this face alone (unless two faces join the
  // same cells: they then add into one block, on one thread). Assembled in double, stored in
  // single precision.
  matrix.set_zero();
#pragma omp parallel for schedule(static) if (!faces_share_cells_)
  for (int f = 0; f < mesh_.interior_face_count(); ++f) {
    const int l = mesh_.face_left()[f], r = mesh_.face_right()[f];
    const Primitive wl = gas.primitive(state.at(l)), wr = gas.primitive(state.at(r));
    Block dl, dr;
    const double lambda_v = face_blocks(f, wl, wr, dl, dr);
    if (wave_sums != nullptr) face_wave_speed_[f] = face_wave_speed(f, wl, wr, lambda_v);
    const double len = mesh_.face_length()[f];
    matrix.block(matrix.find(l, r)) += (len * dr).cast<float>();
    matrix.block(matrix.find(r, l)) -= (len * dl).cast<float>();
  }
  // The diagonal: by conservation each interior face adds to dR_c/dQ_c minus the block it put in
  // the neighbour's row at column c; the boundary faces add their own.
#pragma omp parallel for schedule(static)
  for (int c = 0; c < n; ++c) {
    Block diagonal = Block::Zero();
    for (int p = matrix.row_start()[c]; p < matrix.row_start()[c + 1]; ++p) {
      const int j = matrix.columns()[p];
      if (j != c) diagonal -= matrix.block(matrix.find(j, c)).cast<double>();
    }
    double wave_sum = 0.0;  // in wave_speed_sums()'s order of the faces
    for (int k = offsets[c]; k < offsets[c + 1]; ++k) {
      const int f = faces[k];
      if (mesh_.face_right()[f] >= 0) {
        if (wave_sums != nullptr) wave_sum += face_wave_speed_[f];
        continue;
      }
      const double nx = mesh_.face_nx()[f], ny = mesh_.face_ny()[f], len = mesh_.face_length()[f];
      const Primitive wl = gas.primitive(state.at(c));
      const Primitive wr = ghost(f, wl);
      Block dl, dr;
      const double lambda_v = face_blocks(f, wl, wr, dl, dr);
      if (wave_sums != nullptr) wave_sum += face_wave_speed(f, wl, wr, lambda_v);
      if (mesh_.patches()[mesh_.face_patch()[f]].kind == PatchKind::farfield) {
        diagonal += len * dl;  // the ghost is fixed
      } else {
        // Mirror ghost: Q_g = M Q_L with M reflecting the momentum (slip) or reversing it
        // (no-slip, about the wall velocity; its dependence on Q_L is the same).
        Block mirror = Block::Identity();
        if (viscous() && mesh_.patches()[mesh_.face_patch()[f]].kind == PatchKind::wall) {
          mirror(1, 1) = -1.0;
          mirror(2, 2) = -1.0;
        } else {
          mirror(1, 1) = 1.0 - 2.0 * nx * nx;
          mirror(1, 2) = -2.0 * nx * ny;
          mirror(2, 1) = -2.0 * nx * ny;
          mirror(2, 2) = 1.0 - 2.0 * ny * ny;
        }
        diagonal += len * (dl + dr * mirror);
      }
    }
    matrix.block(matrix.diagonal(c)) = diagonal.cast<float>();
    if (wave_sums != nullptr) (*wave_sums)[c] = wave_sum;
  }
}

void Discretisation::turbulence_residual_evaluate() {
  using SA = SpalartAllmaras;
  const int n = mesh_.cell_count();
  const int n_faces = mesh_.face_count();
  const double gamma = freestream_.gas.gamma;
  const auto& offsets = mesh_.cell_face_offsets();
  const auto& faces = mesh_.cell_faces();
  auto laminar_mu = [&](const Primitive& w) { return viscous_.viscosity(gamma * w.p / w.rho); };
  nu_grad_x_.resize(n);
  nu_grad_y_.resize(n);
  nu_limiter_.resize(n);
  // Least-squares gradient of nu~ with the same weights and ghosts as the mean flow.
#pragma omp parallel for schedule(static)
  for (int c = 0; c < n; ++c) {
    double bx = 0.0, by = 0.0;
    for (int k = offsets[c]; k < offsets[c + 1]; ++k) {
      const int f = faces[k];
      const int l = mesh_.face_left()[f], r = mesh_.face_right()[f];
      auto d = face_offset(f);
      double other;
      if (r >= 0) {
        if (l != c) d = {-d[0], -d[1]};
        other = nu_tilde_[l == c ? r : l];
      } else {
        other = ghost_nu_tilde(f, nu_tilde_[c]);
      }
      const double weight = 1.0 / (d[0] * d[0] + d[1] * d[1]);
      bx += weight * d[0] * (other - nu_tilde_[c]);
      by += weight * d[1] * (other - nu_tilde_[c]);
    }
    for_each_stencil_cell(c, [&](int nb, double dx, double dy, double weight) {
      bx += weight * dx * (nu_tilde_[nb] - nu_tilde_[c]);
      by += weight * dy * (nu_tilde_[nb] - nu_tilde_[c]);
    });
    const auto& m = lsq_inverse_[c];
    nu_grad_x_[c] = m[0] * bx + m[1] * by;
    nu_grad_y_[c] = m[1] * bx + m[2] * by;
  }
  if (options_.second_order && !(limiter_frozen_ && limiter_valid_ && nu_limiter_valid_)) {
    const double k3 = options_.limiter_k * options_.limiter_k * options_.limiter_k;
#pragma omp parallel for schedule(static)
    for (int c = 0; c < n; ++c) {
      double lo = nu_tilde_[c], hi = nu_tilde_[c], phi = 1.0;
      for (int k = offsets[c]; k < offsets[c + 1]; ++k) {
        const int f = faces[k];
        const int l = mesh_.face_left()[f], r = mesh_.face_right()[f];
        const double other = r >= 0 ? nu_tilde_[l == c ? r : l] : ghost_nu_tilde(f, nu_tilde_[c]);
        lo = std::min(lo, other);
        hi = std::max(hi, other);
      }
      const double eps2 = k3 * mesh_.cell_area()[c] * std::sqrt(mesh_.cell_area()[c]);
      for (int k = offsets[c]; k < offsets[c + 1]; ++k) {
        const int f = faces[k];
        const double d2 = nu_grad_x_[c] * (mesh_.face_x()[f] - mesh_.cell_x()[c]) +
                          nu_grad_y_[c] * (mesh_.face_y()[f] - mesh_.cell_y()[c]);
        double p = 1.0;
        if (d2 > 1e-300) {
          p = venkatakrishnan(hi - nu_tilde_[c], d2, eps2);
        } else if (d2 < -1e-300) {
          p = venkatakrishnan(lo - nu_tilde_[c], d2, eps2);
        }
        phi = std::min(phi, std::min(p, 1.0));
      }
      nu_limiter_[c] = phi;
    }
    nu_limiter_valid_ = true;
  } else if (!options_.second_order) {
    std::fill(nu_limiter_.begin(), nu_limiter_.end(), 0.0);
  }
  // Face fluxes: upwind convection of the reconstructed nu~ with the mean flow's mass flux, and
  // diffusion (1/sigma) rho (nu + nu~ fn) grad nu~ . n with the face gradient of the viscous
  // terms (centre-line correction).
  turbulence_flux_.resize(n_faces);
  turbulence_diffusion_.resize(n_faces);
#pragma omp parallel for schedule(static)
  for (int f = 0; f < n_faces; ++f) {
    const int l = mesh_.face_left()[f], r = mesh_.face_right()[f];
    auto reconstruct = [&](int c) {
      return nu_tilde_[c] +
             nu_limiter_[c] * (nu_grad_x_[c] * (mesh_.face_x()[f] - mesh_.cell_x()[c]) +
                               nu_grad_y_[c] * (mesh_.face_y()[f] - mesh_.cell_y()[c]));
    };
    const double face_l = reconstruct(l);
    const double face_r = r >= 0 ? reconstruct(r) : ghost_nu_tilde(f, face_l);
    const double mass = face_flux_[4 * static_cast<size_t>(f)];  // already times the length
    const double convection = mass >= 0.0 ? mass * face_l : mass * face_r;
    const Primitive& wl = primitive_[l];
    const Primitive wr = r >= 0 ? primitive_[r] : ghost(f, wl);
    const double nu_l = nu_tilde_[l], nu_r = r >= 0 ? nu_tilde_[r] : ghost_nu_tilde(f, nu_l);
    const auto d = face_offset(f);
    const double dist = std::sqrt(d[0] * d[0] + d[1] * d[1]), tx = d[0] / dist, ty = d[1] / dist;
    double gx = nu_grad_x_[l], gy = nu_grad_y_[l];
    if (r >= 0) {
      gx = 0.5 * (gx + nu_grad_x_[r]);
      gy = 0.5 * (gy + nu_grad_y_[r]);
    }
    const double correction = (nu_r - nu_l) / dist - (gx * tx + gy * ty);
    gx += correction * tx;
    gy += correction * ty;
    const double rho_f = 0.5 * (wl.rho + wr.rho);
    const double mu_f = viscous_.viscosity(0.5 * gamma * (wl.p / wl.rho + wr.p / wr.rho));
    const double coefficient =
        rho_f * SA::diffusivity(0.5 * (nu_l + nu_r), mu_f / rho_f) / SA::sigma;
    const double len = mesh_.face_length()[f];
    turbulence_flux_[f] =
        convection - coefficient * (gx * mesh_.face_nx()[f] + gy * mesh_.face_ny()[f]) * len;
    turbulence_diffusion_[f] = std::max(coefficient, 0.0) * len / dist;
  }
  // Gather, with the cell sources: rho (P - D) + (cb2/sigma) rho |grad nu~|^2
  // - (1/sigma)(nu + nu~ fn) grad rho . grad nu~ (the compressible form of the diffusion).
  turbulence_residual_.resize(n);
  source_derivative_.resize(n);
#pragma omp parallel for schedule(static)
  for (int c = 0; c < n; ++c) {
    double sum = 0.0;
    for (int k = offsets[c]; k < offsets[c + 1]; ++k) {
      const int f = faces[k];
      sum += (mesh_.face_left()[f] == c ? 1.0 : -1.0) * turbulence_flux_[f];
    }
    const Primitive& w = primitive_[c];
    const double nu = laminar_mu(w) / w.rho;
    const double vorticity = std::abs(grad_x_[2][c] - grad_y_[1][c]);
    const auto src = SA::source(w.rho, nu_tilde_[c], nu, vorticity, wall_distance_[c]);
    const double gx = nu_grad_x_[c], gy = nu_grad_y_[c];
    const double volume_source =
        src.value + SA::cb2 / SA::sigma * w.rho * (gx * gx + gy * gy) -
        SA::diffusivity(nu_tilde_[c], nu) / SA::sigma * (grad_x_[0][c] * gx + grad_y_[0][c] * gy);
    turbulence_residual_(c) = sum - mesh_.cell_area()[c] * volume_source;
    // The implicit operator takes d(P - D)/d nu~ by a central difference of the whole source
    // (fv2, ft2, fw and S~ vary quickly where chi ~ 1; freezing them there makes the update
    // overshoot into a two-cycle), falling back on the frozen-coefficient estimate.
    const double eps = 1e-6 * std::max(std::abs(nu_tilde_[c]), nu);
    const double plus =
        SA::source(w.rho, nu_tilde_[c] + eps, nu, vorticity, wall_distance_[c]).value;
    const double minus =
        SA::source(w.rho, nu_tilde_[c] - eps, nu, vorticity, wall_distance_[c]).value;
    const double derivative = (plus - minus) / (2.0 * eps * w.rho);
    source_derivative_[c] = std::isfinite(derivative) ? derivative : src.derivative;
  }
  if (turbulence_source_.size() == turbulence_residual_.size()) {
    turbulence_residual_ -= turbulence_source_;
  }
}

ScalarMatrix Discretisation::make_scalar_matrix() const {
  std::vector<std::vector<int>> neighbours(mesh_.cell_count());
  for (int f = 0; f < mesh_.interior_face_count(); ++f) {
    neighbours[mesh_.face_left()[f]].push_back(mesh_.face_right()[f]);
    neighbours[mesh_.face_right()[f]].push_back(mesh_.face_left()[f]);
  }
  return ScalarMatrix(neighbours);
}

void Discretisation::turbulence_jacobian(ScalarMatrix& matrix) const {
  const int n = mesh_.cell_count();
  const auto& offsets = mesh_.cell_face_offsets();
  const auto& faces = mesh_.cell_faces();
#pragma omp parallel for schedule(static)
  for (int c = 0; c < n; ++c) {
    for (int p = matrix.row_start()[c]; p < matrix.row_start()[c + 1]; ++p) matrix.value(p) = 0.0;
    double diagonal = 0.0;
    const double rho_c = primitive_[c].rho;
    for (int k = offsets[c]; k < offsets[c + 1]; ++k) {
      const int f = faces[k];
      const int l = mesh_.face_left()[f], r = mesh_.face_right()[f];
      const double outward = (l == c ? 1.0 : -1.0) * face_flux_[4 * static_cast<size_t>(f)];
      const double a = turbulence_diffusion_[f];
      // d/d(rho nu~) = (1/rho) d/d nu~.
      if (r >= 0) {
        const int nb = l == c ? r : l;
        diagonal += (std::max(outward, 0.0) + a) / rho_c;
        matrix.value(matrix.find(c, nb)) += (std::min(outward, 0.0) - a) / primitive_[nb].rho;
        continue;
      }
      switch (mesh_.patches()[mesh_.face_patch()[f]].kind) {
        case PatchKind::farfield:  // fixed ghost
          diagonal += (std::max(outward, 0.0) + a) / rho_c;
          break;
        case PatchKind::wall:  // ghost -nu~
          diagonal += (std::max(outward, 0.0) - std::min(outward, 0.0) + 2.0 * a) / rho_c;
          break;
        case PatchKind::symmetry:  // ghost nu~
          diagonal += outward / rho_c;
          break;
      }
    }
    diagonal += mesh_.cell_area()[c] * std::max(0.0, -source_derivative_[c]);
    matrix.value(matrix.diagonal(c)) += diagonal;
  }
}

}  // namespace rans
