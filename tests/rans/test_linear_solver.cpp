#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <random>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "rans/block_sparse.hpp"
#include "rans/coarse_correction.hpp"
#include "support/box_mesh.hpp"

namespace {

// The off-diagonal columns of each row of a matrix on the mesh's face graph.
std::vector<std::vector<int>> face_graph(const rans::Mesh& mesh) {
  std::vector<std::vector<int>> neighbours(mesh.cell_count());
  for (int f = 0; f < mesh.interior_face_count(); ++f) {
    neighbours[mesh.face_left()[f]].push_back(mesh.face_right()[f]);
    neighbours[mesh.face_right()[f]].push_back(mesh.face_left()[f]);
  }
  return neighbours;
}

// A block matrix with the given graph (off-diagonal columns of each row), diagonally dominant,
// random entries.
rans::BlockMatrix random_matrix(const std::vector<std::vector<int>>& graph, double dominance,
                                unsigned seed = 3) {
  rans::BlockMatrix a(graph);
  std::mt19937 rng(seed);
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

// The same on the face graph of a mesh.
rans::BlockMatrix random_matrix(const rans::Mesh& mesh, double dominance) {
  return random_matrix(face_graph(mesh), dominance);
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

// An upwind convection-diffusion operator on the mesh (velocity (1, 0.4), diffusivity nu, the
// boundary faces as Dirichlet and outflow faces), plus shift * area on the diagonal (the
// pseudo-time term: small for large time steps), each coefficient times one fixed 4x4 coupling
// I + 0.2 C: a system with the mesh-wide coupling that makes ILU(0) alone slow.
rans::BlockMatrix convection_diffusion(const rans::Mesh& mesh, double nu, double shift) {
  rans::BlockMatrix a(face_graph(mesh));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix4d coupling = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) coupling(r, c) += 0.2 * u(rng);
  }
  auto add = [&](int i, int j, double value) {
    a.block(a.find(i, j)) += (value * coupling).cast<float>();
  };
  for (int f = 0; f < mesh.face_count(); ++f) {
    const int l = mesh.face_left()[f];
    const double flux = (1.0 * mesh.face_nx()[f] + 0.4 * mesh.face_ny()[f]) * mesh.face_length()[f];
    if (f < mesh.interior_face_count()) {
      const int r = mesh.face_right()[f];
      const double d =
          std::hypot(mesh.cell_x()[r] - mesh.cell_x()[l], mesh.cell_y()[r] - mesh.cell_y()[l]);
      const double diffusion = nu * mesh.face_length()[f] / d;
      add(l, l, diffusion + std::max(flux, 0.0));
      add(l, r, -diffusion + std::min(flux, 0.0));
      add(r, r, diffusion + std::max(-flux, 0.0));
      add(r, l, -diffusion + std::min(-flux, 0.0));
    } else {
      const double d =
          std::hypot(mesh.face_x()[f] - mesh.cell_x()[l], mesh.face_y()[f] - mesh.cell_y()[l]);
      add(l, l, nu * mesh.face_length()[f] / d + std::max(flux, 0.0));
    }
  }
  for (int i = 0; i < a.rows(); ++i) add(i, i, shift * mesh.cell_area()[i]);
  return a;
}

}  // namespace

TEST_CASE("Block ILU(0) is exact on a block-tridiagonal matrix (no fill-in)") {
  const auto mesh = support::box_mesh(12, 1);  // a row of cells: tridiagonal face graph
  const auto a = random_matrix(mesh, 6.0);
  // One partition: the plain ILU(0). Two: the separator row goes last and each half is
  // eliminated towards it, which makes no fill-in on a chain either, so the factors stay exact (a
  // block-Jacobi split, which drops the couplings between the partitions, would not be).
  const int partitions = GENERATE(1, 2);
  rans::BlockIlu0 ilu;
  REQUIRE(ilu.factorise(a, partitions));
  CHECK(ilu.ordering().start.size() == static_cast<size_t>(partitions) + 2);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(4 * a.rows(), -1.0, 2.0);
  Eigen::VectorXd x(b.size());
  ilu.solve(b, x);
  const Eigen::VectorXd exact = dense(a).fullPivLu().solve(b);
  // The factors are stored in single precision (unit round-off 6e-8): exact to that, times a
  // small condition number; a wrong elimination would be off by order one.
  CHECK((x - exact).norm() / exact.norm() < 1e-5);
}

// A wheel: a hub row coupled to a ring of six, every spoke in two triangles of the graph.
std::vector<std::vector<int>> wheel_graph() {
  std::vector<std::vector<int>> neighbours(7);
  for (int r = 1; r <= 6; ++r) {
    neighbours[0].push_back(r);
    neighbours[r] = {0, r == 1 ? 6 : r - 1, r == 6 ? 1 : r + 1};
  }
  return neighbours;
}

// The preconditioner's own matrix M, from M^-1 applied to every unit vector.
Eigen::MatrixXd preconditioner_matrix(const rans::BlockIlu0& ilu, int rows) {
  Eigen::MatrixXd inverse(4 * rows, 4 * rows);
  Eigen::VectorXd e = Eigen::VectorXd::Zero(4 * rows), column(4 * rows);
  for (int k = 0; k < 4 * rows; ++k) {
    e(k) = 1.0;
    ilu.solve(e, column);
    inverse.col(k) = column;
    e(k) = 0.0;
  }
  return inverse.inverse();
}

// The largest difference between M's and A's blocks on A's pattern: the diagonal ones, and the
// off-diagonal ones, relative to A's largest entry.
std::pair<double, double> pattern_mismatch(const Eigen::MatrixXd& m, const rans::BlockMatrix& a) {
  const Eigen::MatrixXd d = dense(a);
  const double scale = d.cwiseAbs().maxCoeff();
  double diagonal = 0.0, off_diagonal = 0.0;
  for (int i = 0; i < a.rows(); ++i) {
    for (int p = a.row_start()[i]; p < a.row_start()[i + 1]; ++p) {
      const int j = a.columns()[p];
      const double diff =
          (m.block<4, 4>(4 * i, 4 * j) - d.block<4, 4>(4 * i, 4 * j)).cwiseAbs().maxCoeff() / scale;
      (i == j ? diagonal : off_diagonal) = std::max(i == j ? diagonal : off_diagonal, diff);
    }
  }
  return {diagonal, off_diagonal};
}

TEST_CASE("Block ILU(0) keeps its pivots alone where the pattern has no triangles") {
  // ILU(0) is defined by L U = A on A's pattern (Saad, Iterative Methods, section 10.3). On a
  // graph without triangles the only entries it changes are the pivots, so the off-diagonal
  // factors are A's own (the D-ILU form, section 10.3.1) and only the pivots need storing.
  const int partitions = GENERATE(1, 2);
  INFO("partitions " << partitions);
  {  // a triangulated box: its face graph has no triangles (no vertex has three cells only)
    const auto mesh = support::box_mesh(6, 5, true, 0.2);
    const auto a = random_matrix(mesh, 8.0);
    rans::BlockIlu0 automatic, factors;
    REQUIRE(automatic.factorise(a, partitions));
    REQUIRE(factors.factorise(a, partitions, rans::IluForm::factors));
    CHECK(automatic.ordering().triangle_fill == 0);
    CHECK(automatic.pivots_only());
    CHECK_FALSE(factors.pivots_only());
    for (const auto* ilu : {&automatic, &factors}) {
      const auto [diagonal, off_diagonal] =
          pattern_mismatch(preconditioner_matrix(*ilu, a.rows()), a);
      // Single-precision factors: equal to about 1e-6 of A's entries.
      CHECK(diagonal < 1e-5);
      CHECK(off_diagonal < 1e-5);
    }
  }
  {  // a wheel (triangles)
    const rans::BlockMatrix a = random_matrix(wheel_graph(), 6.0, 11);
    rans::BlockIlu0 automatic, pivots;
    REQUIRE(automatic.factorise(a, partitions));
    REQUIRE(pivots.factorise(a, partitions, rans::IluForm::pivots));
    CHECK(automatic.ordering().triangle_fill > 0);
    CHECK_FALSE(automatic.pivots_only());  // the triangles' fill needs the factors
    const auto exact = pattern_mismatch(preconditioner_matrix(automatic, a.rows()), a);
    CHECK(exact.first < 1e-5);
    CHECK(exact.second < 1e-5);
    // The pivots alone still give A's diagonal (the D-ILU's D is chosen so) but drop the fill
    // on the triangles' edges: off by order 0.1 there.
    const auto dilu = pattern_mismatch(preconditioner_matrix(pivots, a.rows()), a);
    CHECK(dilu.first < 1e-5);
    CHECK(dilu.second > 1e-3);
  }
}

TEST_CASE("The scalar ILU(0) equals A on its pattern, with pivots alone or full factors") {
  // L U = A on A's pattern defines ILU(0): checked through the preconditioner's own matrix, on a
  // triangulated box (no triangles in the graph: the pivots alone are kept) and on a wheel
  // (triangles: full factors).
  const int partitions = GENERATE(1, 2);
  const auto wheel = wheel_graph();
  const auto box = face_graph(support::box_mesh(6, 5, true, 0.2));
  for (const std::vector<std::vector<int>>* graph : {&box, &wheel}) {
    rans::ScalarMatrix a(*graph);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int i = 0; i < a.rows(); ++i) {
      for (int p = a.row_start()[i]; p < a.row_start()[i + 1]; ++p) a.value(p) = u(rng);
      a.value(a.diagonal(i)) += 6.0;
    }
    rans::ScalarIlu0 ilu;
    REQUIRE(ilu.factorise(a, partitions));
    const int n = a.rows();
    Eigen::MatrixXd inverse(n, n);
    Eigen::VectorXd e = Eigen::VectorXd::Zero(n), column(n);
    for (int k = 0; k < n; ++k) {
      e(k) = 1.0;
      ilu.solve(e, column);
      inverse.col(k) = column;
      e(k) = 0.0;
    }
    const Eigen::MatrixXd m = inverse.inverse();
    double worst = 0.0;
    for (int i = 0; i < n; ++i) {
      for (int p = a.row_start()[i]; p < a.row_start()[i + 1]; ++p) {
        worst = std::max(worst, std::abs(m(i, a.columns()[p]) - a.value(p)));
      }
    }
    INFO((graph == &box ? "box" : "wheel") << ", partitions " << partitions);
    CHECK(worst < 1e-12);  // double precision throughout
  }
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
  options.classical_gram_schmidt = GENERATE(false, true);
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
  REQUIRE(options.classical_gram_schmidt);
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

TEST_CASE("The partitioned ILU(0) is the ILU(0) of the matrix in its elimination order") {
  // Reference: the block IKJ elimination restricted to the pattern, on the dense matrix permuted
  // into the ordering's elimination order (Saad, Iterative Methods, Algorithm 10.3), in double.
  const auto mesh = support::box_mesh(9, 7, true, 0.2);
  const auto a = random_matrix(mesh, 8.0);
  const int partitions = GENERATE(2, 3);
  rans::BlockIlu0 ilu;
  REQUIRE(ilu.factorise(a, partitions));
  const auto& order = ilu.ordering().rows;
  const int n = a.rows();
  REQUIRE(static_cast<int>(order.size()) == n);
  const int interiors = ilu.ordering().start[partitions];
  INFO("separator rows: " << n - interiors);
  CHECK(n - interiors > 0);
  CHECK(n - interiors < n / 3);
  const Eigen::MatrixXd d = dense(a);
  Eigen::MatrixXd lu(4 * n, 4 * n);
  std::vector<std::vector<char>> in_pattern(n, std::vector<char>(n, 0));
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      lu.block<4, 4>(4 * r, 4 * c) = d.block<4, 4>(4 * order[r], 4 * order[c]);
      in_pattern[r][c] = a.find(order[r], order[c]) >= 0;
    }
  }
  for (int i = 1; i < n; ++i) {
    for (int k = 0; k < i; ++k) {
      if (!in_pattern[i][k]) continue;
      const Eigen::Matrix4d l =
          lu.block<4, 4>(4 * i, 4 * k) * lu.block<4, 4>(4 * k, 4 * k).inverse();
      lu.block<4, 4>(4 * i, 4 * k) = l;
      for (int j = k + 1; j < n; ++j) {
        if (in_pattern[i][j]) lu.block<4, 4>(4 * i, 4 * j) -= l * lu.block<4, 4>(4 * k, 4 * j);
      }
    }
  }
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(4 * n, -1.0, 2.0);
  Eigen::VectorXd y(4 * n);  // b in elimination order, then the two triangular solves
  for (int r = 0; r < n; ++r) y.segment<4>(4 * r) = b.segment<4>(4 * order[r]);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < i; ++k) {
      if (in_pattern[i][k])
        y.segment<4>(4 * i) -= lu.block<4, 4>(4 * i, 4 * k) * y.segment<4>(4 * k);
    }
  }
  for (int i = n - 1; i >= 0; --i) {
    for (int j = i + 1; j < n; ++j) {
      if (in_pattern[i][j])
        y.segment<4>(4 * i) -= lu.block<4, 4>(4 * i, 4 * j) * y.segment<4>(4 * j);
    }
    y.segment<4>(4 * i) = lu.block<4, 4>(4 * i, 4 * i).inverse() * y.segment<4>(4 * i);
  }
  Eigen::VectorXd expected(4 * n), x(4 * n);
  for (int r = 0; r < n; ++r) expected.segment<4>(4 * order[r]) = y.segment<4>(4 * r);
  ilu.solve(b, x);
  // Single-precision factors: agreement to about 1e-6; a dropped coupling is off by order 0.1.
  CHECK((x - expected).norm() / expected.norm() < 1e-5);
  // And it is not the plain ILU(0) (the order differs), which it would be with one partition.
  rans::BlockIlu0 plain;
  REQUIRE(plain.factorise(a, 1));
  Eigen::VectorXd x1(4 * n);
  plain.solve(b, x1);
  CHECK((x1 - expected).norm() / expected.norm() > 1e-4);
}

TEST_CASE("The turbulence model's scalar ILU(0) may share the mean flow's elimination order") {
  const auto mesh = support::box_mesh(9, 7, true, 0.2);
  const auto blocks = random_matrix(mesh, 8.0);
  rans::BlockIlu0 block_ilu;
  REQUIRE(block_ilu.factorise(blocks, 2));
  rans::ScalarMatrix a(face_graph(mesh));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < a.rows(); ++i) {
    for (int p = a.row_start()[i]; p < a.row_start()[i + 1]; ++p) a.value(p) = u(rng);
    a.value(a.diagonal(i)) += 8.0;
  }
  const Eigen::VectorXd b = Eigen::VectorXd::Random(a.rows());
  rans::ScalarIlu0 own, shared;
  REQUIRE(own.factorise(a, 2));
  REQUIRE(shared.factorise(a, 2, &block_ilu.ordering()));
  Eigen::VectorXd x_own(b.size()), x_shared(b.size());
  own.solve(b, x_own);
  shared.solve(b, x_shared);
  // The same order, so the same factors and the same solve to the last bit.
  CHECK((x_own - x_shared).cwiseAbs().maxCoeff() == 0.0);
  // An order built for another partition count is not used (the factors build their own).
  rans::ScalarIlu0 other;
  REQUIRE(other.factorise(a, 3, &block_ilu.ordering()));
  Eigen::VectorXd x_other(b.size());
  other.solve(b, x_other);
  Eigen::VectorXd ax(b.size());
  a.multiply(x_other, ax);
  CHECK((ax - b).norm() / b.norm() < 0.5);  // an ILU(0) of a diagonally dominant matrix
}

TEST_CASE("The multilevel preconditioner's coarse operators are the Galerkin sums R A P") {
  // Piecewise-constant prolongation P (each row takes its aggregate's value) and R = P^T: the
  // coarse operator applied to v must equal the fine operator applied to P v, summed over each
  // aggregate. Stored in single precision: agreement to about 1e-6 relative. With the fine rows
  // in parts, each part's levels are those of the rows it holds (its own and its halo's): its
  // first level is R A_pp P with A_pp the blocks between those rows (P v zero elsewhere).
  const auto mesh = support::box_mesh(30, 24, true, 0.2);
  const auto a = random_matrix(mesh, 8.0);
  rans::BlockIlu0 ilu;
  REQUIRE(ilu.factorise(a));
  const int partitions = GENERATE(1, 3);
  const int overlap = GENERATE(0, 2);
  rans::CoarseCorrectionOptions options;
  options.levels = 3;
  options.partitions = partitions;
  options.overlap = overlap;
  rans::CoarseCorrection two_level(options);
  REQUIRE(two_level.factorise(a));
  const std::vector<int> start = two_level.part_start();
  REQUIRE(static_cast<int>(start.size()) == partitions + 1);
  CHECK(start.front() == 0);
  CHECK(start.back() == a.rows());
  const std::vector<int> rows = two_level.level_rows();
  REQUIRE(rows.size() == 3);
  std::vector<int> summed(3, 0);  // level_rows() adds the parts' levels
  const int all_blocks = a.row_start()[a.rows()];
  for (int part = 0; part < partitions; ++part) {
    // The parts hold about as many blocks each (within a row's worth and the rounding).
    const int blocks = a.row_start()[start[part + 1]] - a.row_start()[start[part]];
    CHECK(std::abs(blocks - all_blocks / partitions) <= 6);
    // The part's rows: its own, then the halo (none without overlap, and none with one part),
    // each row once and none of the own rows in the halo.
    const std::vector<int> held = two_level.part_rows(part);
    const int own = start[part + 1] - start[part];
    REQUIRE(static_cast<int>(held.size()) >= own);
    for (int j = 0; j < own; ++j) CHECK(held[j] == start[part] + j);
    std::vector<int> halo(held.begin() + own, held.end());
    CHECK(std::is_sorted(halo.begin(), halo.end()));
    CHECK(std::adjacent_find(halo.begin(), halo.end()) == halo.end());
    CHECK(std::none_of(halo.begin(), halo.end(),
                       [&](int i) { return i >= start[part] && i < start[part + 1]; }));
    CHECK((halo.empty() == (overlap == 0 || partitions == 1)));
    const rans::BlockMatrix* above = &a;
    int above_rows = static_cast<int>(held.size());
    for (int l = 0; l < 3; ++l) {
      const rans::BlockMatrix& coarse = two_level.level_matrix(l, part);
      const std::vector<int>& owner = two_level.aggregate(l, part);
      const int count = coarse.rows();
      INFO("part " << part << " of " << partitions << ", overlap " << overlap << ", level " << l
                   << ": " << count << " rows from " << above_rows);
      REQUIRE(static_cast<int>(owner.size()) == above_rows);
      // Every aggregate holds a row; greedy aggregation of a 2D face graph coarsens by > 3.
      std::vector<int> members(count, 0);
      bool in_range = true;
      for (int o : owner) {
        in_range = in_range && o >= 0 && o < count;
        if (in_range) ++members[o];
      }
      REQUIRE(in_range);
      CHECK(*std::min_element(members.begin(), members.end()) >= 1);
      CHECK(above_rows > 3 * count);
      // The level above's row of each of its rows: on the fine level, the part's own numbering.
      auto row_above = [&](int i) { return l == 0 ? held[i] : i; };
      const Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(4 * count, -1.0, 3.0).array().sin();
      Eigen::VectorXd pv = Eigen::VectorXd::Zero(4 * above->rows()), apv(4 * above->rows()),
                      expected = Eigen::VectorXd::Zero(v.size()), actual(v.size());
      for (int i = 0; i < above_rows; ++i) {
        pv.segment<4>(4 * row_above(i)) = v.segment<4>(4 * owner[i]);
      }
      above->multiply(pv, apv);
      for (int i = 0; i < above_rows; ++i) {
        expected.segment<4>(4 * owner[i]) += apv.segment<4>(4 * row_above(i));
      }
      coarse.multiply(v, actual);
      CHECK((actual - expected).norm() / expected.norm() < 1e-5);
      summed[l] += count;
      above = &coarse;
      above_rows = count;
    }
  }
  CHECK(summed == rows);
}

TEST_CASE("A singular coarse operator names the fine row with the largest block of its aggregate") {
  // A path of six rows: greedy aggregation makes {0, 1} and {2, 3, 4, 5}, then one aggregate of
  // those two (the coarsest, solved by LU), so the first coarse level is factorised by its ILU.
  // Rows 0 and 1 hold [[1, 1], [1, -3]] (times the 4x4 identity) with no coupling to the rest:
  // the fine ILU's pivots are 1 and -4 (or -3 and 4/3), while their aggregate's Galerkin block,
  // the sum 1 + 1 + 1 - 3, is zero. Of the two, row 1 has the largest diagonal block.
  std::vector<std::vector<int>> neighbours = {{1}, {0, 2}, {1, 3}, {2, 4}, {3, 5}, {4}};
  rans::BlockMatrix a(neighbours);
  a.set_zero();
  const rans::Block identity = rans::Block::Identity();
  auto set = [&](int i, int j, double value) {
    a.block(a.find(i, j)) = (value * identity).cast<float>();
  };
  set(0, 0, 1.0);
  set(0, 1, 1.0);
  set(1, 0, 1.0);
  set(1, 1, -3.0);
  for (int i = 2; i < 6; ++i) set(i, i, 4.0);
  for (int i = 2; i < 5; ++i) {
    set(i, i + 1, -1.0);
    set(i + 1, i, -1.0);
  }
  rans::BlockIlu0 ilu;
  REQUIRE(ilu.factorise(a));
  rans::CoarseCorrectionOptions options;
  options.levels = 3;
  options.partitions = 1;  // the aggregates above: one part, whatever the thread count
  rans::CoarseCorrection multilevel(options);
  CHECK_FALSE(multilevel.factorise(a));
  REQUIRE(multilevel.level_rows() == std::vector<int>{2, 1});
  CHECK(multilevel.singular_row() == 1);
  // A regular matrix of the same pattern clears it.
  set(1, 1, 3.0);
  CHECK(multilevel.factorise(a));
  CHECK(multilevel.singular_row() == -1);
}

TEST_CASE("The multilevel preconditioner is linear and cuts GMRES's iterations") {
  // On a convection-diffusion system (a small pseudo-time shift: large time steps) the ILU(0)
  // alone leaves the mesh-wide error to the Krylov solver; the coarse levels carry it. GMRES needs
  // the preconditioner to be a fixed linear operator: M^-1 (2 x + y) = 2 M^-1 x + M^-1 y to
  // round-off (double arithmetic on single-precision factors).
  const auto mesh = support::box_mesh(60, 48, false, 0.2);
  // Measured 2026-12-21, ILU against multilevel iterations: nu 0.1, one part 69 and 28; two
  // parts 75 and 35 without overlap, 31 with two layers; three parts 81 and 39, 33. nu 1: 75 and
  // 24; 97 and 37, 33; 105 and 43, 38. (Before the parts, one set of coarse levels for every
  // thread, two threads took 28 and 26: the parts trade about a fifth more Krylov iterations on
  // this diffusive system for coarse cycles that need no synchronisation.)
  const double nu = GENERATE(0.1, 1.0);
  // The fine rows in one part, or in two or three, each with its own coarse levels (what two or
  // three threads get), and the ILU partitioned as many times.
  const int partitions = GENERATE(1, 2, 3);
  const int overlap = GENERATE(0, 2);
  INFO("nu " << nu << ", " << partitions << " part(s), overlap " << overlap);
  const auto a = convection_diffusion(mesh, nu, 1e-3);
  rans::BlockIlu0 ilu;
  REQUIRE(ilu.factorise(a, partitions));
  rans::CoarseCorrectionOptions coarse_options;
  coarse_options.partitions = partitions;
  coarse_options.overlap = overlap;
  rans::CoarseCorrection two_level(coarse_options);
  REQUIRE(two_level.factorise(a));
  const Eigen::Index n = 4 * a.rows();
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(n, 0.0, 40.0).array().sin();
  const Eigen::VectorXd y = Eigen::VectorXd::LinSpaced(n, 1.0, 7.0).array().cos();
  Eigen::VectorXd mx(n), my(n), mxy(n);
  two_level.apply(a, ilu, x, mx);
  two_level.apply(a, ilu, y, my);
  two_level.apply(a, ilu, 2.0 * x + y, mxy);
  CHECK((mxy - 2.0 * mx - my).norm() / mxy.norm() < 1e-12);
  // In place (GMRES applies it so) gives the same.
  Eigen::VectorXd in_place = x;
  two_level.apply(a, ilu, in_place, in_place);
  CHECK((in_place - mx).norm() == 0.0);
#ifdef _OPENMP
  // The parts' cycles are the same arithmetic on any number of threads: one thread and three
  // give the same bits.
  const int threads = omp_get_max_threads();
  Eigen::VectorXd one_thread(n), three_threads(n);
  omp_set_num_threads(1);
  two_level.apply(a, ilu, x, one_thread);
  omp_set_num_threads(3);
  two_level.apply(a, ilu, x, three_threads);
  omp_set_num_threads(threads);
  CHECK((one_thread - three_threads).cwiseAbs().maxCoeff() == 0.0);
#endif

  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -2.0, 5.0).array().sin() + 0.5;
  rans::GmresOptions options;
  options.relative_tolerance = 1e-8;
  options.single_precision_basis = false;
  options.max_iterations = 1000;
  auto solve = [&](const rans::Gmres::Operator& m, Eigen::VectorXd& solution) {
    return rans::gmres([&](rans::ConstVectorRef v, rans::VectorRef w) { a.multiply(v, w); }, m, b,
                       solution, options);
  };
  Eigen::VectorXd x_ilu, x_multilevel;
  const auto with_ilu =
      solve([&](rans::ConstVectorRef v, rans::VectorRef w) { ilu.solve(v, w); }, x_ilu);
  const auto with_multilevel =
      solve([&](rans::ConstVectorRef v, rans::VectorRef w) { two_level.apply(a, ilu, v, w); },
            x_multilevel);
  INFO("GMRES iterations: ILU " << with_ilu.iterations << ", multilevel "
                                << with_multilevel.iterations);
  CHECK(with_ilu.converged);
  CHECK(with_multilevel.converged);
  Eigen::VectorXd ax(n);
  a.multiply(x_multilevel, ax);
  CHECK((b - ax).norm() / b.norm() < 1e-8);
  CHECK(with_multilevel.iterations * 2 < with_ilu.iterations);
  if (partitions > 1 && overlap > 0) {
    // The halo carries coupling across the parts' boundaries: fewer iterations than without.
    coarse_options.overlap = 0;
    rans::CoarseCorrection no_overlap(coarse_options);
    REQUIRE(no_overlap.factorise(a));
    Eigen::VectorXd x_no_overlap;
    const auto without =
        solve([&](rans::ConstVectorRef v, rans::VectorRef w) { no_overlap.apply(a, ilu, v, w); },
              x_no_overlap);
    INFO("without the halo: " << without.iterations);
    CHECK(without.converged);
    CHECK(with_multilevel.iterations < without.iterations);
  }
}
