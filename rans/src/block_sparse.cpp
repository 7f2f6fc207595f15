#include "rans/block_sparse.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <type_traits>
#ifdef _OPENMP
#include <omp.h>
#endif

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

int SparsePattern::find(int i, int j) const {
  const auto begin = columns.begin() + row_start[i], end = columns.begin() + row_start[i + 1];
  const auto it = std::lower_bound(begin, end, j);
  return it != end && *it == j ? static_cast<int>(it - columns.begin()) : -1;
}

BlockMatrix::BlockMatrix(const std::vector<std::vector<int>>& neighbours)
    : pattern_(neighbours), blocks_(pattern_.columns.size(), StoredBlock::Zero()) {}

void BlockMatrix::set_zero() {
  for (auto& b : blocks_) b.setZero();
}

void BlockMatrix::multiply(ConstVectorRef x, VectorRef y) const {
  const int n = rows();
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    Eigen::Vector4d sum = Eigen::Vector4d::Zero();
    for (int k = pattern_.row_start[i]; k < pattern_.row_start[i + 1]; ++k) {
      sum.noalias() += blocks_[k].cast<double>() * x.segment<4>(4 * pattern_.columns[k]);
    }
    y.segment<4>(4 * i) = sum;
  }
}

bool BlockIlu0::factorise(const BlockMatrix& a, int partitions) {
  pattern_ = &a.pattern();
  const SparsePattern& pattern = *pattern_;
  const int n = a.rows();
  partition_start_ = partition_rows(n, partitions);
  partitions = static_cast<int>(partition_start_.size()) - 1;
  const auto& start = pattern.row_start;
  const auto& cols = pattern.columns;
  const auto& diagonal = pattern.diagonal;
  lu_.resize(cols.size());
  inverse_diagonal_.resize(n);
  bool ok = true;
  // IKJ variant restricted to the pattern of A and to each partition's own rows and columns, one
  // row at a time in double precision, stored in single.
#pragma omp parallel for schedule(static, 1) reduction(&& : ok)
  for (int part = 0; part < partitions; ++part) {
    const int lo = partition_start_[part], hi = partition_start_[part + 1];
    std::vector<Block> row;
    for (int i = lo; i < hi && ok; ++i) {
      const int first = start[i];
      row.resize(start[i + 1] - first);
      for (int p = first; p < start[i + 1]; ++p) row[p - first] = a.block(p).cast<double>();
      for (int p = first; p < diagonal[i]; ++p) {
        const int k = cols[p];
        if (k < lo) continue;
        const Block l_ik = row[p - first] * inverse_diagonal_[k].cast<double>();
        row[p - first] = l_ik;
        for (int q = diagonal[k] + 1; q < start[k + 1]; ++q) {
          const int j = cols[q];
          if (j >= hi) continue;
          const int ij = pattern.find(i, j);
          if (ij >= 0) row[ij - first].noalias() -= l_ik * lu_[q].cast<double>();
        }
      }
      const Eigen::FullPivLU<Block> pivot(row[diagonal[i] - first]);
      if (!pivot.isInvertible()) {
        ok = false;
      } else {
        inverse_diagonal_[i] = pivot.inverse().cast<float>();
      }
      for (int p = first; p < start[i + 1]; ++p) lu_[p] = row[p - first].cast<float>();
    }
  }
  return ok;
}

void BlockIlu0::solve(ConstVectorRef b, VectorRef x) const {
  const auto& start = pattern_->row_start;
  const auto& cols = pattern_->columns;
  const auto& diagonal = pattern_->diagonal;
  const int partitions = static_cast<int>(partition_start_.size()) - 1;
  x = b;
#pragma omp parallel for schedule(static, 1)
  for (int part = 0; part < partitions; ++part) {
    const int lo = partition_start_[part], hi = partition_start_[part + 1];
    for (int i = lo; i < hi; ++i) {  // forward: unit lower triangle
      Eigen::Vector4d s = x.segment<4>(4 * i);
      for (int p = start[i]; p < diagonal[i]; ++p) {
        if (cols[p] >= lo) s.noalias() -= lu_[p].cast<double>() * x.segment<4>(4 * cols[p]);
      }
      x.segment<4>(4 * i) = s;
    }
    for (int i = hi - 1; i >= lo; --i) {  // backward: upper triangle
      Eigen::Vector4d s = x.segment<4>(4 * i);
      for (int p = diagonal[i] + 1; p < start[i + 1]; ++p) {
        if (cols[p] < hi) s.noalias() -= lu_[p].cast<double>() * x.segment<4>(4 * cols[p]);
      }
      x.segment<4>(4 * i) = inverse_diagonal_[i].cast<double>() * s;
    }
  }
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

bool ScalarIlu0::factorise(const ScalarMatrix& a, int partitions) {
  pattern_ = &a.pattern();
  const SparsePattern& pattern = *pattern_;
  const int n = a.rows();
  lu_.resize(pattern.columns.size());
  for (size_t p = 0; p < lu_.size(); ++p) lu_[p] = a.value(static_cast<int>(p));
  partition_start_ = partition_rows(n, partitions);
  const int parts = static_cast<int>(partition_start_.size()) - 1;
  const auto& start = pattern.row_start;
  const auto& cols = pattern.columns;
  inverse_diagonal_.resize(n);
  bool ok = true;
#pragma omp parallel for schedule(static, 1) reduction(&& : ok)
  for (int part = 0; part < parts; ++part) {
    const int lo = partition_start_[part], hi = partition_start_[part + 1];
    for (int i = lo; i < hi && ok; ++i) {
      for (int p = start[i]; p < pattern.diagonal[i]; ++p) {
        const int k = cols[p];
        if (k < lo) continue;
        lu_[p] *= inverse_diagonal_[k];
        for (int q = pattern.diagonal[k] + 1; q < start[k + 1]; ++q) {
          const int j = cols[q];
          if (j >= hi) continue;
          const int ij = pattern.find(i, j);
          if (ij >= 0) lu_[ij] -= lu_[p] * lu_[q];
        }
      }
      const double pivot = lu_[pattern.diagonal[i]];
      if (pivot == 0.0 || !std::isfinite(pivot)) {
        ok = false;
      } else {
        inverse_diagonal_[i] = 1.0 / pivot;
      }
    }
  }
  return ok;
}

void ScalarIlu0::solve(ConstVectorRef b, VectorRef x) const {
  const auto& start = pattern_->row_start;
  const auto& cols = pattern_->columns;
  const auto& diagonal = pattern_->diagonal;
  const int parts = static_cast<int>(partition_start_.size()) - 1;
  x = b;
#pragma omp parallel for schedule(static, 1)
  for (int part = 0; part < parts; ++part) {
    const int lo = partition_start_[part], hi = partition_start_[part + 1];
    for (int i = lo; i < hi; ++i) {
      double s = x(i);
      for (int p = start[i]; p < diagonal[i]; ++p) {
        if (cols[p] >= lo) s -= lu_[p] * x(cols[p]);
      }
      x(i) = s;
    }
    for (int i = hi - 1; i >= lo; --i) {
      double s = x(i);
      for (int p = diagonal[i] + 1; p < start[i + 1]; ++p) {
        if (cols[p] < hi) s -= lu_[p] * x(cols[p]);
      }
      x(i) = inverse_diagonal_[i] * s;
    }
  }
}

namespace {

// Vector kernels of GMRES, parallel over entries; the basis may be stored in single precision,
// the arithmetic is double.
template <typename A, typename B>
double parallel_dot(const A* a, const B* b, Eigen::Index n) {
  double sum = 0.0;
  // Four partial sums per thread: a single running sum is one long chain of dependent additions
  // that the compiler may not reorder (no -ffast-math), and Gram-Schmidt is mostly dot products.
#pragma omp parallel reduction(+ : sum)
  {
#ifdef _OPENMP
    const Eigen::Index threads = omp_get_num_threads(), thread = omp_get_thread_num();
#else
    const Eigen::Index threads = 1, thread = 0;
#endif
    const Eigen::Index lo = n * thread / threads, hi = n * (thread + 1) / threads;
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    Eigen::Index i = lo;
    for (; i + 4 <= hi; i += 4) {
      s0 += static_cast<double>(a[i]) * static_cast<double>(b[i]);
      s1 += static_cast<double>(a[i + 1]) * static_cast<double>(b[i + 1]);
      s2 += static_cast<double>(a[i + 2]) * static_cast<double>(b[i + 2]);
      s3 += static_cast<double>(a[i + 3]) * static_cast<double>(b[i + 3]);
    }
    for (; i < hi; ++i) s0 += static_cast<double>(a[i]) * static_cast<double>(b[i]);
    sum += (s0 + s1) + (s2 + s3);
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
  if (work_.size() < 4 * rows) work_.resize(4 * rows);
  h_.resize(m + 1, m);
  cs_.resize(m);
  sn_.resize(m);
  g_.resize(m + 1);
  h_.setZero();
  using Basis = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  Eigen::Map<Basis> v(storage.data(), n, m + 1);
  Eigen::Map<Eigen::VectorXd> r(work_.data(), n), w(work_.data() + rows, n),
      tmp(work_.data() + 2 * rows, n), column(work_.data() + 3 * rows, n);
  auto& h = h_;
  auto& cs = cs_;
  auto& sn = sn_;
  auto& g = g_;
  while (summary.iterations < options.max_iterations) {
    apply_a(x, tmp);
    r = b - tmp;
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
        column = v.col(j).template cast<double>();
        apply_m_inverse(column, tmp);
      }
      apply_a(tmp, w);
      for (int i = 0; i <= j; ++i) {  // modified Gram-Schmidt
        h(i, j) = parallel_dot(w.data(), v.col(i).data(), n);
        parallel_axpy(-h(i, j), v.col(i).data(), w.data(), n);
      }
      h(j + 1, j) = std::sqrt(parallel_dot(w.data(), w.data(), n));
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
