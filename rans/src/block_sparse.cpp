#include "rans/block_sparse.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <type_traits>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "openmp_team.hpp"

namespace rans {

namespace {

/// Contiguous row ranges, one per partition (one per OpenMP thread when partitions <= 0).
std::vector<int> partition_rows(int n, int partitions) {
#ifdef _OPENMP
  if (partitions <= 0) partitions = omp_get_max_threads();
#else
  partitions = 1;
#endif
  partitions = std::max(1, std::min(partitions, n));
  std::vector<int> start(partitions + 1);
  for (int p = 0; p <= partitions; ++p) {
    start[p] = static_cast<int>(static_cast<long long>(n) * p / partitions);
  }
  return start;
}

}  // namespace

template <typename Sum>
std::vector<int> split_by_weight(const std::vector<Sum>& before, int parts) {
  const int n = static_cast<int>(before.size()) - 1;
  parts = std::max(1, std::min(parts, n));
  std::vector<int> start(parts + 1, n);
  start[0] = 0;
  for (int p = 1; p < parts; ++p) {
    const long long wanted = static_cast<long long>(before[n]) * p / parts;
    const int at =
        static_cast<int>(std::lower_bound(before.begin(), before.end(), wanted) - before.begin());
    start[p] = std::clamp(at, start[p - 1] + 1, n - (parts - p));
  }
  return start;
}

template std::vector<int> split_by_weight(const std::vector<int>&, int);
template std::vector<int> split_by_weight(const std::vector<long long>&, int);

SparsePattern::SparsePattern(const std::vector<std::vector<int>>& neighbours) {
  const int n = static_cast<int>(neighbours.size());
  row_start.assign(1, 0);
  for (int i = 0; i < n; ++i) {
    std::vector<int> cols = neighbours[i];
    cols.push_back(i);
    std::sort(cols.begin(), cols.end());
    cols.erase(std::unique(cols.begin(), cols.end()), cols.end());
    for (int c : cols) {
      if (c == i) diagonal.push_back(static_cast<int>(columns.size()));
      columns.push_back(c);
    }
    row_start.push_back(static_cast<int>(columns.size()));
  }
}

BlockMatrix::BlockMatrix(const std::vector<std::vector<int>>& neighbours)
    : pattern_(neighbours), blocks_(pattern_.columns.size(), StoredBlock::Zero()) {}

void BlockMatrix::set_zero() {
  const int n = static_cast<int>(blocks_.size());
#pragma omp parallel for schedule(static)
  for (int k = 0; k < n; ++k) blocks_[k].setZero();
}

void BlockMatrix::multiply(ConstVectorRef x, VectorRef y) const {
  const int n = rows();
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) y.segment<4>(4 * i) = row_product(i, x);
}

bool IluOrdering::built_for(const SparsePattern& p, int parts) const {
  const int n = static_cast<int>(p.row_start.size()) - 1;
  if (rows.empty() || partitions != static_cast<int>(partition_rows(n, parts).size()) - 1 ||
      row_start != p.row_start) {
    return false;
  }
  // The same row lengths; each entry's source in the pattern is in its row and has its column
  // (the columns of a row being distinct, the same columns in each row).
  for (int i = 0; i < n; ++i) {
    for (int e = row_start[i]; e < row_start[i + 1]; ++e) {
      const int q = source[e];
      if (q < row_start[i] || q >= row_start[i + 1] || p.columns[q] != columns[e]) return false;
    }
  }
  return true;
}

int IluOrdering::find(int i, int j) const {
  for (int e = row_start[i]; e < row_start[i + 1]; ++e) {
    if (columns[e] == j) return e;
  }
  return -1;
}

void IluOrdering::build(const SparsePattern& p, int parts) {
  const int n = static_cast<int>(p.row_start.size()) - 1;
  std::vector<int> range_start = partition_rows(n, parts);
  partitions = static_cast<int>(range_start.size()) - 1;
  const int ranges = partitions;
  std::vector<int> range(n), rank(n);
  std::vector<char> separator(n, 0);
  auto classify = [&] {
    for (int r = 0; r < ranges; ++r) {
      for (int i = range_start[r]; i < range_start[r + 1]; ++i) range[i] = r;
    }
    for (int i = 0; i < n; ++i) {
      separator[i] = 0;
      for (int q = p.row_start[i]; q < p.row_start[i + 1]; ++q) {
        if (range[p.columns[q]] < range[i]) separator[i] = 1;
      }
    }
  };
  classify();
  if (ranges > 1) {
    // Balance the interiors' blocks (the work of a sweep: a quadrilateral's row has one more
    // than a triangle's, and the mesh numbers them in runs): each range loses its separator
    // rows, so boundary r moves to where the interior rows before it hold r / P of all interior
    // blocks (the separators of the first split taken as they are).
    std::vector<long long> interior_before(n + 1, 0);
    for (int i = 0; i < n; ++i) {
      interior_before[i + 1] =
          interior_before[i] + (separator[i] ? 0 : p.row_start[i + 1] - p.row_start[i]);
    }
    range_start = split_by_weight(interior_before, ranges);
    classify();
  }
  rows.clear();
  start.assign(1, 0);
  // The first range's interior in the rows' order, the later ones' in reverse: each range's
  // separator rows come first in it, and a range eliminated towards its separator makes no
  // fill-in there on a chain of rows (the last range's only neighbour is the separator before
  // it; a middle range of P > 2 has separators at both ends).
  for (int r = 0; r < ranges; ++r) {
    const size_t first = rows.size();
    for (int i = range_start[r]; i < range_start[r + 1]; ++i) {
      if (!separator[i]) rows.push_back(i);
    }
    if (r > 0) std::reverse(rows.begin() + static_cast<std::ptrdiff_t>(first), rows.end());
    start.push_back(static_cast<int>(rows.size()));
  }
  for (int i = 0; i < n; ++i) {
    if (separator[i]) rows.push_back(i);
  }
  start.push_back(n);
  for (int k = 0; k < n; ++k) rank[rows[k]] = k;
  row_start = p.row_start;
  columns.resize(p.columns.size());
  source.resize(p.columns.size());
  lower_count.assign(n, 0);
  for (int i = 0; i < n; ++i) {
    std::vector<int> lower, upper;
    for (int q = p.row_start[i]; q < p.row_start[i + 1]; ++q) {
      if (q == p.diagonal[i]) continue;
      (rank[p.columns[q]] < rank[i] ? lower : upper).push_back(q);
    }
    std::sort(lower.begin(), lower.end(),
              [&](int a, int b) { return rank[p.columns[a]] < rank[p.columns[b]]; });
    int out = p.row_start[i];
    for (int q : lower) {
      source[out] = q;
      columns[out++] = p.columns[q];
    }
    source[out] = p.diagonal[i];
    columns[out++] = i;
    for (int q : upper) {
      source[out] = q;
      columns[out++] = p.columns[q];
    }
    lower_count[i] = static_cast<int>(lower.size());
  }
  triangle_fill = 0;
  for (int i = 0; i < n; ++i) {
    for (int e = row_start[i]; e < row_start[i] + lower_count[i]; ++e) {
      const int k = columns[e];
      for (int f = row_start[k] + lower_count[k] + 1; f < row_start[k + 1]; ++f) {
        if (columns[f] != i && find(i, columns[f]) >= 0) ++triangle_fill;
      }
    }
  }
}

namespace {

// Calls row(i) for every row in elimination order: the interiors in parallel, then the
// separator; returns false when a call did.
template <typename Row>
bool eliminate_rows(const IluOrdering& o, Row&& row) {
  bool ok = true;
  const int parts = o.partitions;
#pragma omp parallel for schedule(static, 1) reduction(&& : ok) if (parts > 1)
  for (int part = 0; part < parts; ++part) {
    for (int k = o.start[part]; k < o.start[part + 1] && ok; ++k) ok = row(o.rows[k]);
  }
  for (int k = o.start[parts]; k < o.start[parts + 1] && ok; ++k) ok = row(o.rows[k]);
  return ok;
}

// The triangular solves: forward in elimination order (interiors in parallel, then the
// separator), backward in reverse (the separator, then the interiors in parallel).
template <typename Forward, typename Backward>
void triangular_solves(const IluOrdering& o, Forward&& forward, Backward&& backward) {
  const int parts = o.partitions;
#pragma omp parallel for schedule(static, 1) if (parts > 1)
  for (int part = 0; part < parts; ++part) {
    for (int k = o.start[part]; k < o.start[part + 1]; ++k) forward(o.rows[k]);
  }
  for (int k = o.start[parts]; k < o.start[parts + 1]; ++k) forward(o.rows[k]);
  for (int k = o.start[parts + 1] - 1; k >= o.start[parts]; --k) backward(o.rows[k]);
#pragma omp parallel for schedule(static, 1) if (parts > 1)
  for (int part = 0; part < parts; ++part) {
    for (int k = o.start[part + 1] - 1; k >= o.start[part]; --k) backward(o.rows[k]);
  }
}

// The inverse of a pivot block by Eigen's closed form for 4x4 matrices (cofactors; a full
// pivoting LU and its inverse were 9 % of a nonlinear iteration). Singular when the inverse is
// not finite or the condition number (infinity norm) exceeds 1e15, about where the full pivoting
// LU's own test, a pivot below 4 machine epsilons of the largest, declared it singular.
bool invert_pivot(const Block& pivot, Block& inverse) {
  inverse = pivot.inverse();
  if (!inverse.allFinite()) return false;
  const double norm = pivot.cwiseAbs().rowwise().sum().maxCoeff();
  const double inverse_norm = inverse.cwiseAbs().rowwise().sum().maxCoeff();
  return norm * inverse_norm <= 1e15;
}

}  // namespace

bool BlockIlu0::factorise(const BlockMatrix& a, int partitions, IluForm form) {
  const SparsePattern& pattern = a.pattern();
  if (!ordering_.built_for(pattern, partitions)) ordering_.build(pattern, partitions);
  singular_row_ = -1;
  if (form == IluForm::pivots || (form == IluForm::automatic && ordering_.triangle_fill == 0)) {
    return factorise_pivots(a);
  }
  matrix_ = nullptr;
  const auto& o = ordering_;
  const auto& start = o.row_start;
  const auto& cols = o.columns;
  lu_.resize(cols.size());
  inverse_diagonal_.resize(a.rows());
  // IKJ variant restricted to the pattern of A, one row at a time in double precision, stored in
  // single: each lower entry (in elimination order) eliminated with its row's upper entries.
  return eliminate_rows(o, [&](int i) {
    const int first = start[i], diagonal = first + o.lower_count[i];
    thread_local std::vector<Block> row;
    row.resize(start[i + 1] - first);
    for (int e = first; e < start[i + 1]; ++e) {
      row[e - first] = a.block(o.source[e]).cast<double>();
    }
    for (int e = first; e < diagonal; ++e) {
      const int k = cols[e];
      const Block l_ik = row[e - first] * inverse_diagonal_[k].cast<double>();
      row[e - first] = l_ik;
      for (int f = start[k] + o.lower_count[k] + 1; f < start[k + 1]; ++f) {
        const int ij = o.find(i, cols[f]);
        if (ij >= 0) row[ij - first].noalias() -= l_ik * lu_[f].cast<double>();
      }
    }
    for (int e = first; e < start[i + 1]; ++e) lu_[e] = row[e - first].cast<float>();
    Block inverse;
    if (!invert_pivot(row[diagonal - first], inverse)) {
#pragma omp critical(rans_ilu_singular_row)
      singular_row_ = i;
      return false;
    }
    inverse_diagonal_[i] = inverse.cast<float>();
    return true;
  });
}

bool BlockIlu0::factorise_pivots(const BlockMatrix& a) {
  const auto& o = ordering_;
  const auto& start = o.row_start;
  const auto& cols = o.columns;
  matrix_ = &a;
  lu_.clear();
  lu_.shrink_to_fit();
  inverse_diagonal_.resize(a.rows());
  // D_i = A_ii - sum over the lower neighbours k of A_ik D_k^-1 A_ki, in double precision.
  return eliminate_rows(o, [&](int i) {
    const int first = start[i], diagonal = first + o.lower_count[i];
    Block pivot = a.block(o.source[diagonal]).cast<double>();
    for (int e = first; e < diagonal; ++e) {
      const int k = cols[e];
      const Block scaled =
          inverse_diagonal_[k].cast<double>() * a.block(o.source[o.find(k, i)]).cast<double>();
      pivot.noalias() -= a.block(o.source[e]).cast<double>() * scaled;
    }
    Block inverse;
    if (!invert_pivot(pivot, inverse)) {
#pragma omp critical(rans_ilu_singular_row)
      singular_row_ = i;
      return false;
    }
    inverse_diagonal_[i] = inverse.cast<float>();
    return true;
  });
}

void BlockIlu0::solve(ConstVectorRef b, VectorRef x) const {
  const auto& o = ordering_;
  const auto& start = o.row_start;
  const auto& cols = o.columns;
  // The forward sweep visits every row once and reads b_i before it writes x_i: b may be x.
  if (matrix_ != nullptr) {
    // (D + L_A) z = b, then (D + U_A) x = D z: x_i = z_i - D_i^-1 (U_A x)_i.
    const BlockMatrix& a = *matrix_;
    triangular_solves(
        o,
        [&](int i) {
          Eigen::Vector4d s = b.segment<4>(4 * i);
          for (int e = start[i]; e < start[i] + o.lower_count[i]; ++e) {
            subtract_product(a.block(o.source[e]), x.data() + 4 * cols[e], s);
          }
          x.segment<4>(4 * i) = product(inverse_diagonal_[i], s);
        },
        [&](int i) {
          Eigen::Vector4d s = Eigen::Vector4d::Zero();
          for (int e = start[i] + o.lower_count[i] + 1; e < start[i + 1]; ++e) {
            add_product(a.block(o.source[e]), x.data() + 4 * cols[e], s);
          }
          x.segment<4>(4 * i) -= product(inverse_diagonal_[i], s);
        });
    return;
  }
  triangular_solves(
      o,
      [&](int i) {  // unit lower triangle
        Eigen::Vector4d s = b.segment<4>(4 * i);
        for (int e = start[i]; e < start[i] + o.lower_count[i]; ++e) {
          subtract_product(lu_[e], x.data() + 4 * cols[e], s);
        }
        x.segment<4>(4 * i) = s;
      },
      [&](int i) {  // upper triangle
        Eigen::Vector4d s = x.segment<4>(4 * i);
        for (int e = start[i] + o.lower_count[i] + 1; e < start[i + 1]; ++e) {
          subtract_product(lu_[e], x.data() + 4 * cols[e], s);
        }
        x.segment<4>(4 * i) = product(inverse_diagonal_[i], s);
      });
}

ScalarMatrix::ScalarMatrix(const std::vector<std::vector<int>>& neighbours)
    : pattern_(neighbours), values_(pattern_.columns.size(), 0.0) {}

void ScalarMatrix::set_zero() { std::fill(values_.begin(), values_.end(), 0.0); }

void ScalarMatrix::multiply(ConstVectorRef x, VectorRef y) const {
  const int n = rows();
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    double sum = 0.0;
    for (int k = pattern_.row_start[i]; k < pattern_.row_start[i + 1]; ++k) {
      sum += values_[k] * x(pattern_.columns[k]);
    }
    y(i) = sum;
  }
}

bool ScalarIlu0::factorise(const ScalarMatrix& a, int partitions, const IluOrdering* shared) {
  const SparsePattern& pattern = a.pattern();
  if (shared != nullptr && shared->built_for(pattern, partitions)) {
    shared_ = shared;
    own_ = IluOrdering{};
  } else {
    shared_ = nullptr;
    if (!own_.built_for(pattern, partitions)) own_.build(pattern, partitions);
  }
  const auto& o = ordering();
  const auto& start = o.row_start;
  const auto& cols = o.columns;
  inverse_diagonal_.resize(a.rows());
  if (o.triangle_fill == 0) {
    // As BlockIlu0's pivots form: ILU(0) changes only the pivots on a graph without triangles.
    matrix_ = &a;
    lu_.clear();
    lu_.shrink_to_fit();
    return eliminate_rows(o, [&](int i) {
      const int diagonal = start[i] + o.lower_count[i];
      double pivot = a.value(o.source[diagonal]);
      for (int e = start[i]; e < diagonal; ++e) {
        const int k = cols[e];
        pivot -= a.value(o.source[e]) * inverse_diagonal_[k] * a.value(o.source[o.find(k, i)]);
      }
      if (pivot == 0.0 || !std::isfinite(pivot)) return false;
      inverse_diagonal_[i] = 1.0 / pivot;
      return true;
    });
  }
  matrix_ = nullptr;
  lu_.resize(cols.size());
  return eliminate_rows(o, [&](int i) {
    const int diagonal = start[i] + o.lower_count[i];
    for (int e = start[i]; e < start[i + 1]; ++e) lu_[e] = a.value(o.source[e]);
    for (int e = start[i]; e < diagonal; ++e) {
      const int k = cols[e];
      lu_[e] *= inverse_diagonal_[k];
      for (int f = start[k] + o.lower_count[k] + 1; f < start[k + 1]; ++f) {
        const int ij = o.find(i, cols[f]);
        if (ij >= 0) lu_[ij] -= lu_[e] * lu_[f];
      }
    }
    const double pivot = lu_[diagonal];
    if (pivot == 0.0 || !std::isfinite(pivot)) return false;
    inverse_diagonal_[i] = 1.0 / pivot;
    return true;
  });
}

void ScalarIlu0::solve(ConstVectorRef b, VectorRef x) const {
  const auto& o = ordering();
  const auto& start = o.row_start;
  const auto& cols = o.columns;
  // As BlockIlu0::solve: the forward sweep reads b_i before it writes x_i.
  if (matrix_ != nullptr) {
    const ScalarMatrix& a = *matrix_;
    triangular_solves(
        o,
        [&](int i) {
          double s = b(i);
          for (int e = start[i]; e < start[i] + o.lower_count[i]; ++e) {
            s -= a.value(o.source[e]) * x(cols[e]);
          }
          x(i) = inverse_diagonal_[i] * s;
        },
        [&](int i) {
          double s = 0.0;
          for (int e = start[i] + o.lower_count[i] + 1; e < start[i + 1]; ++e) {
            s += a.value(o.source[e]) * x(cols[e]);
          }
          x(i) -= inverse_diagonal_[i] * s;
        });
    return;
  }
  triangular_solves(
      o,
      [&](int i) {
        double s = b(i);
        for (int e = start[i]; e < start[i] + o.lower_count[i]; ++e) s -= lu_[e] * x(cols[e]);
        x(i) = s;
      },
      [&](int i) {
        double s = x(i);
        for (int e = start[i] + o.lower_count[i] + 1; e < start[i + 1]; ++e) {
          s -= lu_[e] * x(cols[e]);
        }
        x(i) = inverse_diagonal_[i] * s;
      });
}

namespace {

// Vector kernels of GMRES, parallel over entries; the basis may be stored in single precision,
// the arithmetic is double.
// sum_i a[i] b[i] over [lo, hi) with eight partial sums: a single running sum is one long chain
// of dependent additions that the compiler may not reorder (no -ffast-math), and Gram-Schmidt is
// mostly dot products. Eight, as a loop over an array, so that the compiler keeps them in two
// 4-wide registers with AVX (four written out became two 2-wide ones).
template <typename A, typename B>
double range_dot(const A* a, const B* b, Eigen::Index lo, Eigen::Index hi) {
  constexpr int width = 8;
  double sums[width] = {};
  Eigen::Index i = lo;
  for (; i + width <= hi; i += width) {
    for (int j = 0; j < width; ++j) {
      sums[j] += static_cast<double>(a[i + j]) * static_cast<double>(b[i + j]);
    }
  }
  for (; i < hi; ++i) sums[0] += static_cast<double>(a[i]) * static_cast<double>(b[i]);
  return ((sums[0] + sums[4]) + (sums[1] + sums[5])) + ((sums[2] + sums[6]) + (sums[3] + sums[7]));
}

template <typename A, typename B>
double parallel_dot(const A* a, const B* b, Eigen::Index n) {
  double sum = 0.0;
#pragma omp parallel reduction(+ : sum)
  {
    const Eigen::Index threads = team::size(), thread = team::thread();
    sum += range_dot(a, b, n * thread / threads, n * (thread + 1) / threads);
  }
  return sum;
}

template <typename X>
void parallel_axpy(double alpha, const X* x, double* y, Eigen::Index n) {
#pragma omp parallel for schedule(static)
  for (Eigen::Index i = 0; i < n; ++i) y[i] += alpha * static_cast<double>(x[i]);
}

template <typename Y>
void parallel_scale(double alpha, const double* x, Y* y, Eigen::Index n) {
#pragma omp parallel for schedule(static)
  for (Eigen::Index i = 0; i < n; ++i) y[i] = static_cast<Y>(alpha * x[i]);
}

// Classical Gram-Schmidt of w against the basis columns v_0..v_{count-1} (column i at
// v + i n): h_i = v_i . w for all i in one pass over the basis, then w -= sum_i h_i v_i with
// |w|^2 in a second. Each thread sums its own rows; the partial sums are added in thread order
// afterwards, so the result does not depend on which thread finishes first.
template <typename Scalar>
double classical_gram_schmidt(const Scalar* v, Eigen::Index n, int count, double* w, double* h) {
  constexpr Eigen::Index chunk = 1024;  // rows of w kept in the L1 cache while the basis streams
  const int threads = team::max_threads();
  thread_local std::vector<double> partial;
  partial.assign(static_cast<size_t>(threads) * (count + 1), 0.0);
  double* const all = partial.data();  // the calling thread's buffer, shared with the team
#pragma omp parallel num_threads(threads)
  {
    const int thread = team::thread(), team_size = team::size();
    double* sums = all + static_cast<size_t>(thread) * (count + 1);
    const Eigen::Index lo = n * thread / team_size, hi = n * (thread + 1) / team_size;
    for (Eigen::Index c = lo; c < hi; c += chunk) {
      const Eigen::Index end = std::min(hi, c + chunk);
      for (int i = 0; i < count; ++i) {
        sums[i] += range_dot(v + static_cast<Eigen::Index>(i) * n, w, c, end);
      }
    }
#pragma omp barrier
#pragma omp single
    for (int i = 0; i < count; ++i) {
      double s = 0.0;
      for (int t = 0; t < team_size; ++t) s += all[static_cast<size_t>(t) * (count + 1) + i];
      h[i] = s;
    }  // implicit barrier: every thread sees h
    double norm2 = 0.0;
    for (Eigen::Index c = lo; c < hi; c += chunk) {
      const Eigen::Index end = std::min(hi, c + chunk);
      for (int i = 0; i < count; ++i) {
        const Scalar* vi = v + static_cast<Eigen::Index>(i) * n;
        const double hi_coefficient = h[i];
        for (Eigen::Index r = c; r < end; ++r) w[r] -= hi_coefficient * static_cast<double>(vi[r]);
      }
      norm2 += range_dot(w, w, c, end);
    }
    sums[count] = norm2;
  }
  double norm2 = 0.0;
  for (int t = 0; t < threads; ++t) norm2 += all[static_cast<size_t>(t) * (count + 1) + count];
  return norm2;
}

}  // namespace

GmresSummary Gmres::solve(const Operator& apply_a, const Operator& apply_m_inverse,
                          const BlockVector& b, BlockVector& x, const GmresOptions& options) {
  return options.single_precision_basis
             ? solve_with_basis<float>(apply_a, apply_m_inverse, b, x, options)
             : solve_with_basis<double>(apply_a, apply_m_inverse, b, x, options);
}

template <typename Scalar>
GmresSummary Gmres::solve_with_basis(const Operator& apply_a, const Operator& apply_m_inverse,
                                     const BlockVector& b, BlockVector& x,
                                     const GmresOptions& options) {
  GmresSummary summary;
  const Eigen::Index n = b.size();
  x = BlockVector::Zero(n);
  const double b_norm = b.norm();
  if (b_norm == 0.0) {
    summary.converged = true;
    summary.relative_residual = 0.0;
    return summary;
  }
  const int m = options.restart;
  const size_t rows = static_cast<size_t>(n);
  std::vector<Scalar>& storage = basis<Scalar>();
  if (storage.size() < rows * (m + 1)) storage.resize(rows * (m + 1));
  if (work_.size() < 3 * rows) work_.resize(3 * rows);
  h_.resize(m + 1, m);
  cs_.resize(m);
  sn_.resize(m);
  g_.resize(m + 1);
  h_.setZero();
  using Basis = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  Eigen::Map<Basis> v(storage.data(), n, m + 1);
  Eigen::Map<Eigen::VectorXd> r(work_.data(), n), w(work_.data() + rows, n),
      tmp(work_.data() + 2 * rows, n);
  auto& h = h_;
  auto& cs = cs_;
  auto& sn = sn_;
  auto& g = g_;
  while (summary.iterations < options.max_iterations) {
    if (summary.iterations == 0) {  // x is still 0: r = b without the product
      r = b;
    } else {
      apply_a(x, tmp);
      r = b - tmp;
    }
    double beta = r.norm();
    summary.relative_residual = beta / b_norm;
    if (summary.relative_residual <= options.relative_tolerance) break;
    parallel_scale(1.0 / beta, r.data(), v.col(0).data(), n);
    g.setZero();
    g(0) = beta;
    int j = 0;
    for (; j < m && summary.iterations < options.max_iterations; ++j) {
      ++summary.iterations;
      if constexpr (std::is_same_v<Scalar, double>) {
        apply_m_inverse(v.col(j), tmp);
      } else {
        // w holds the double copy of v_j until A M^-1 v_j overwrites it: one n-vector less, and
        // the preconditioner is not applied in place (which would cost it a copy of b).
        w = v.col(j).template cast<double>();
        apply_m_inverse(w, tmp);
      }
      apply_a(tmp, w);
      if (options.classical_gram_schmidt) {
        h(j + 1, j) =
            std::sqrt(classical_gram_schmidt(v.data(), n, j + 1, w.data(), h.col(j).data()));
      } else {
        for (int i = 0; i <= j; ++i) {  // modified Gram-Schmidt
          h(i, j) = parallel_dot(w.data(), v.col(i).data(), n);
          parallel_axpy(-h(i, j), v.col(i).data(), w.data(), n);
        }
        h(j + 1, j) = std::sqrt(parallel_dot(w.data(), w.data(), n));
      }
      if (h(j + 1, j) > 0.0) parallel_scale(1.0 / h(j + 1, j), w.data(), v.col(j + 1).data(), n);
      for (int i = 0; i < j; ++i) {  // apply the previous Givens rotations
        const double t = cs(i) * h(i, j) + sn(i) * h(i + 1, j);
        h(i + 1, j) = -sn(i) * h(i, j) + cs(i) * h(i + 1, j);
        h(i, j) = t;
      }
      const double d = std::hypot(h(j, j), h(j + 1, j));
      cs(j) = h(j, j) / d;
      sn(j) = h(j + 1, j) / d;
      h(j, j) = d;
      h(j + 1, j) = 0.0;
      g(j + 1) = -sn(j) * g(j);
      g(j) = cs(j) * g(j);
      summary.relative_residual = std::abs(g(j + 1)) / b_norm;
      if (summary.relative_residual <= options.relative_tolerance) {
        ++j;
        break;
      }
    }
    // x += Z y with H y = g (upper triangular).
    Eigen::VectorXd y = g.head(j);  // at most `restart` entries
    for (int i = j - 1; i >= 0; --i) {
      for (int k = i + 1; k < j; ++k) y(i) -= h(i, k) * y(k);
      y(i) /= h(i, i);
    }
    // x += M^-1 V y: the preconditioner is fixed, so M^-1 is applied once to the combination
    // instead of storing every M^-1 v_j (saves a Krylov basis of memory).
#pragma omp parallel for schedule(static)
    for (Eigen::Index row = 0; row < n; ++row) {
      double sum = 0.0;
      for (int k = 0; k < j; ++k) sum += static_cast<double>(v(row, k)) * y(k);
      w(row) = sum;
    }
    apply_m_inverse(w, tmp);
    x += tmp;
    if (summary.relative_residual <= options.relative_tolerance) break;
  }
  summary.converged = summary.relative_residual <= options.relative_tolerance;
  return summary;
}

GmresSummary gmres(const Gmres::Operator& apply_a, const Gmres::Operator& apply_m_inverse,
                   const BlockVector& b, BlockVector& x, const GmresOptions& options) {
  Gmres solver;
  return solver.solve(apply_a, apply_m_inverse, b, x, options);
}

}  // namespace rans
