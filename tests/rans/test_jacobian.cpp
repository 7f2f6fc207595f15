#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "rans/discretisation.hpp"
#include "support/box_mesh.hpp"

namespace {

// |a - b| / |b| over the rows of the cells with no boundary face.
double interior_difference(const rans::Mesh& mesh, const Eigen::VectorXd& a,
                           const Eigen::VectorXd& b) {
  std::vector<char> boundary(mesh.cell_count(), 0);
  for (int f = mesh.interior_face_count(); f < mesh.face_count(); ++f) {
    boundary[mesh.face_left()[f]] = 1;
  }
  double difference = 0.0, norm = 0.0;
  for (int c = 0; c < mesh.cell_count(); ++c) {
    if (boundary[c]) continue;
    difference += (a.segment<4>(4 * c) - b.segment<4>(4 * c)).squaredNorm();
    norm += b.segment<4>(4 * c).squaredNorm();
  }
  return std::sqrt(difference / norm);
}

}  // namespace

// The implicit operator of the steady and dual-time solvers is the Jacobian of the first-order
// Roe residual with Roe's dissipation matrix frozen. For the Roe flux
// F = (F_L + F_R)/2 - |A~|(Q_R - Q_L)/2 the dropped term, d|A~|/dQ (Q_R - Q_L)/2, is of the size
// of the jumps between cells: on the uniform state J v must equal the central difference of R(Q)
// along v to the single precision of the stored blocks, and on a state that varies by 1e-3 to
// about that, relative. A block on the wrong side of a face, a wrong sign or a lost diagonal
// contribution is wrong by order one. Checked on the rows of the cells away from the boundary:
// the boundary faces' blocks linearise the Roe flux against a mirror ghost, where the residual
// takes the wall's pressure flux (an approximation of the operator, not of the solution).
TEST_CASE("The implicit operator is the first-order Jacobian of the residual") {
  const bool triangles = GENERATE(false, true);
  const rans::Mesh mesh = support::box_mesh(8, 7, triangles, 0.25);
  rans::FreestreamConditions conditions;
  conditions.model = rans::FlowModel::euler;
  conditions.mach = 0.5;
  conditions.alpha_rad = 0.3;
  rans::SpatialOptions spatial;
  spatial.second_order = false;
  rans::Discretisation disc(mesh, conditions, spatial);
  const int n = mesh.cell_count();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd v(4 * n);
  for (int i = 0; i < 4 * n; ++i) v(i) = u(rng);

  // J v and the central difference of the residual along v, on `state`.
  auto compare = [&](const rans::FlowState& state) {
    rans::BlockMatrix matrix = disc.make_matrix();
    disc.jacobian(state, matrix);
    Eigen::VectorXd jv(4 * n);
    matrix.multiply(v, jv);
    const double eps = 1e-6;
    auto residual_along = [&](double sign) {
      rans::FlowState s = state;
      for (int c = 0; c < n; ++c) {
        for (int k = 0; k < 4; ++k) s.q[k][c] += sign * eps * v(4 * c + k);
      }
      Eigen::VectorXd r;
      disc.residual(s, r);
      return r;
    };
    const Eigen::VectorXd fd = (residual_along(1.0) - residual_along(-1.0)) / (2.0 * eps);
    return interior_difference(mesh, jv, fd);
  };
  rans::FlowState state = disc.uniform_state();
  const double uniform = compare(state);
  INFO("uniform state: relative difference " << uniform);
  CHECK(uniform < 1e-6);
  for (int c = 0; c < n; ++c) {
    const double x = mesh.cell_x()[c], y = mesh.cell_y()[c];
    for (int k = 0; k < 4; ++k) state.q[k][c] *= 1.0 + 1e-3 * std::sin(3.0 * x + 2.0 * y + k);
  }
  const double varying = compare(state);
  INFO("state varying by 1e-3: relative difference " << varying);
  CHECK(varying < 1e-3);
}

// The steady and dual-time solvers take the local time steps' wave-speed sums from the Jacobian's
// own face loop: they must be wave_speed_sums()'s numbers to the last bit (the same faces in the
// same order), viscous and turbulent, with wall and far-field faces.
namespace {

// Turbulent flow at M 0.5, Re 1e4, 0.3 rad incidence in a box walled on every side.
rans::FreestreamConditions sa_box_conditions() {
  rans::FreestreamConditions conditions;
  conditions.model = rans::FlowModel::spalart_allmaras;
  conditions.mach = 0.5;
  conditions.reynolds = 1e4;
  conditions.alpha_rad = 0.3;
  return conditions;
}

// The uniform state varied smoothly in every cell: by `amplitude` in Q, 10 x that in rho nu~.
rans::FlowState varied_state(const rans::Discretisation& disc, const rans::Mesh& mesh,
                             double amplitude) {
  rans::FlowState state = disc.uniform_state();
  for (int c = 0; c < mesh.cell_count(); ++c) {
    const double x = mesh.cell_x()[c], y = mesh.cell_y()[c];
    for (int k = 0; k < 4; ++k) state.q[k][c] *= 1.0 + amplitude * std::sin(3.0 * x + 2.0 * y + k);
    state.turbulence[c] *= 1.0 + 10.0 * amplitude * std::cos(x - y);
  }
  return state;
}

}  // namespace

TEST_CASE("The Jacobian's wave-speed sums are wave_speed_sums()'s") {
  const bool triangles = GENERATE(false, true);
  const rans::Mesh mesh = support::box_mesh(8, 7, triangles, 0.25, 0.0, 1.0, 0.0, 1.0, "wall");
  rans::Discretisation disc(mesh, sa_box_conditions(), rans::SpatialOptions{});
  const rans::FlowState state = varied_state(disc, mesh, 0.05);
  rans::BlockMatrix matrix = disc.make_matrix();
  std::vector<double> fused, separate;
  disc.jacobian(state, matrix, &fused);
  disc.wave_speed_sums(state, separate);
  REQUIRE(fused.size() == separate.size());
  int differing = 0;
  for (size_t c = 0; c < fused.size(); ++c) differing += fused[c] != separate[c];
  CHECK(differing == 0);
  CHECK(separate[0] > 0.0);
}

// A strongly coupled exchange reads the walls' loads of the latest iterate from
// evaluate_wall_faces(), which touches the wall cells alone: its wall-face pressures and viscous
// fluxes must be those of a whole residual() of the same state to the last bit, with the limiter
// live and frozen, after a residual of another state.
TEST_CASE("The wall faces evaluated alone are those of the whole residual") {
  const bool triangles = GENERATE(false, true);
  const bool frozen = GENERATE(false, true);
  const rans::Mesh mesh = support::box_mesh(8, 7, triangles, 0.25, 0.0, 1.0, 0.0, 1.0, "wall");
  rans::Discretisation disc(mesh, sa_box_conditions(), rans::SpatialOptions{});
  const rans::FlowState first = varied_state(disc, mesh, 0.05);
  const rans::FlowState second = varied_state(disc, mesh, 0.03);
  rans::BlockVector r;
  disc.residual(second, r);  // the limiter of `second`, frozen or not
  disc.freeze_limiter(frozen);
  disc.residual(second, r);
  const std::vector<double> pressure = disc.boundary_face_pressure();
  const std::vector<double> viscous = disc.boundary_face_viscous_flux();
  disc.residual(first, r);
  disc.evaluate_wall_faces(second);
  int walls = 0, differing = 0;
  for (int f = mesh.interior_face_count(); f < mesh.face_count(); ++f) {
    if (mesh.patches()[mesh.face_patch()[f]].kind != rans::PatchKind::wall) continue;
    const size_t b = static_cast<size_t>(f - mesh.interior_face_count());
    ++walls;
    differing += disc.boundary_face_pressure()[b] != pressure[b];
    differing += disc.boundary_face_viscous_flux()[2 * b] != viscous[2 * b];
    differing += disc.boundary_face_viscous_flux()[2 * b + 1] != viscous[2 * b + 1];
  }
  CHECK(walls > 0);
  CHECK(differing == 0);
  CHECK(viscous[0] != 0.0);
}
