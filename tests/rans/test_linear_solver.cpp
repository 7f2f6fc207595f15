#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <random>

#include "rans/block_sparse.hpp"
#include "support/box_mesh.hpp"

namespace {

// A block matrix with the face graph of a mesh, diagonally dominant, random entries.
rans::BlockMatrix random_matrix(const rans::Mesh& mesh, double dominance) {
  std::vector<std::vector<int>> neighbours(mesh.cell_count());
  for (int f = 0; f < mesh.interior_face_count(); ++f) {
    neighbours[mesh.face_left()[f]].push_back(mesh.face_right()[f]);
    neighbours[mesh.face_right()[f]].push_back(mesh.face_left()[f]);
  }
  rans::BlockMatrix a(neighbours);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < a.rows(); ++i) {
    for (int p = a.row_start()[i]; p < a.row_start()[i + 1]; ++p) {
      for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) a.block(p)(r, c) = static_cast<float>(u(rng));
      }
    }
    a.block(a.diagonal(i)).diagonal().array() += static_cast<float>(dominance);
  }
  return a;
}

Eigen::MatrixXd dense(const rans::BlockMatrix& a) {
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(4 * a.rows(), 4 * a.rows());
  for (int i = 0; i < a.rows(); ++i) {
    for (int p = a.row_start()[i]; p < a.row_start()[i + 1]; ++p) {
      d.block<4, 4>(4 * i, 4 * a.columns()[p]) = a.block(p).cast<double>();
    }
  }
  return d;
}

}  // namespace

TEST_CASE("Block ILU(0) is exact on a block-tridiagonal matrix (no fill-in)") {
  const auto mesh = support::box_mesh(12, 1);  // a row of cells: tridiagonal face graph
  const auto a = random_matrix(mesh, 6.0);
  rans::BlockIlu0 ilu;
  REQUIRE(ilu.factorise(a, 1));  // one partition: the plain ILU(0)
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(4 * a.rows(), -1.0, 2.0);
  Eigen::VectorXd x(b.size());
  ilu.solve(b, x);
  const Eigen::VectorXd exact = dense(a).fullPivLu().solve(b);
  // The factors are stored in single precision (unit round-off 6e-8): exact to that, times a
  // small condition number; a wrong elimination would be off by order one.
  CHECK((x - exact).norm() / exact.norm() < 1e-5);
}

TEST_CASE("ILU-preconditioned GMRES solves a mesh-shaped block system to its tolerance") {
  const auto mesh = support::box_mesh(10, 8, true, 0.2);
  const auto a = random_matrix(mesh, 8.0);
  const int partitions = GENERATE(1, 2, 3);  // plain ILU(0) and block-Jacobi ILU(0)
  rans::BlockIlu0 ilu;
  REQUIRE(ilu.factorise(a, partitions));
  const Eigen::VectorXd b = Eigen::VectorXd::Random(4 * a.rows());
  Eigen::VectorXd x;
  rans::GmresOptions options;
  options.relative_tolerance = 1e-10;
  options.single_precision_basis = false;  // orthogonality to 1e-7 could not reach 1e-10
  options.max_iterations = 200;
  options.restart = 20;  // forces restarts
  const auto summary = rans::gmres(
      [&](rans::ConstVectorRef v, rans::VectorRef y) { a.multiply(v, y); },
      [&](rans::ConstVectorRef v, rans::VectorRef y) { ilu.solve(v, y); }, b, x, options);
  CHECK(summary.converged);
  const Eigen::VectorXd exact = dense(a).fullPivLu().solve(b);
  // Relative error bounded by the condition number times the tolerance.
  CHECK((x - exact).norm() / exact.norm() < 1e-8);
  CHECK(summary.iterations < 200);
}

TEST_CASE("GMRES with a single-precision Krylov basis solves to the solvers' tolerances") {
  // The default basis is stored in float: orthogonality to about 1e-7, so tolerances down to
  // 1e-5 (the nonlinear solvers use 1e-2) must be met with the true residual, not only the
  // recurrence's estimate.
  const auto mesh = support::box_mesh(10, 8, true, 0.2);
  const auto a = random_matrix(mesh, 8.0);
  rans::BlockIlu0 ilu;
  REQUIRE(ilu.factorise(a, 2));
  const Eigen::VectorXd b = Eigen::VectorXd::Random(4 * a.rows());
  Eigen::VectorXd x;
  rans::GmresOptions options;
  REQUIRE(options.single_precision_basis);
  options.relative_tolerance = 1e-5;
  options.max_iterations = 200;
  options.restart = 10;
  const auto summary = rans::gmres(
      [&](rans::ConstVectorRef v, rans::VectorRef y) { a.multiply(v, y); },
      [&](rans::ConstVectorRef v, rans::VectorRef y) { ilu.solve(v, y); }, b, x, options);
  CHECK(summary.converged);
  Eigen::VectorXd ax(b.size());
  a.multiply(x, ax);
  CHECK((b - ax).norm() / b.norm() < 1.5e-5);
}
