#include "rans/coarse_correction.hpp"

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cassert>
#include <cstdint>
#include <stdexcept>

#include "openmp_team.hpp"

namespace rans {
namespace {

using Graph = std::vector<std::vector<int>>;

// Greedy aggregation (the first phases of Vanek, Mandel and Brezina's smoothed aggregation,
// Computing 56, 1996, without the smoothing): a node whose neighbours are all free becomes an
// aggregate with them; the nodes left join an aggregated neighbour, or become one of their own.
std::vector<int> greedy_aggregates(const Graph& graph, int& count) {
  const int n = static_cast<int>(graph.size());
  std::vector<int> owner(n, -1);
  count = 0;
  for (int i = 0; i < n; ++i) {
    if (owner[i] >= 0) continue;
    const bool free =
        std::all_of(graph[i].begin(), graph[i].end(), [&](int j) { return owner[j] < 0; });
    if (!free) continue;
    owner[i] = count;
    for (int j : graph[i]) owner[j] = count;
    ++count;
  }
  for (int i = 0; i < n; ++i) {
    if (owner[i] >= 0) continue;
    for (int j : graph[i]) {
      if (owner[j] >= 0) {
        owner[i] = owner[j];
        break;
      }
    }
    if (owner[i] < 0) owner[i] = count++;  // no neighbour at all
  }
  return owner;
}

// The graph of the aggregates: two are neighbours when a node of one neighbours a node of the
// other.
Graph aggregate_graph(const Graph& graph, const std::vector<int>& owner, int count) {
  Graph coarse(count);
  for (size_t i = 0; i < graph.size(); ++i) {
    for (int j : graph[i]) {
      if (owner[j] != owner[i]) coarse[owner[i]].push_back(owner[j]);
    }
  }
  for (auto& row : coarse) {
    std::sort(row.begin(), row.end());
    row.erase(std::unique(row.begin(), row.end()), row.end());
  }
  return coarse;
}

Graph off_diagonal_graph(const SparsePattern& p) {
  const int n = static_cast<int>(p.row_start.size()) - 1;
  Graph graph(n);
  for (int i = 0; i < n; ++i) {
    for (int k = p.row_start[i]; k < p.row_start[i + 1]; ++k) {
      if (p.columns[k] != i) graph[i].push_back(p.columns[k]);
    }
  }
  return graph;
}

}  // namespace

struct CoarseCorrection::Impl {
  /// One coarse level: its rows are the aggregates of the level above.
  struct Level {
    std::vector<int> aggregate;  ///< row of the level above -> row of this one
    BlockMatrix a;
    BlockIlu0 ilu;  ///< all levels but the coarsest
    /// The rows of the level above in each aggregate (CSR), for the Galerkin sums and the
    /// restriction row by row.
    std::vector<int> member_start, members;
    Eigen::VectorXd rhs, solution;               ///< this level's b and x in the cycle
    Eigen::VectorXd correction_rhs, correction;  ///< the repeated cycles' b - A x and update
  };
  /// The fine pattern the levels were built for: its size and a hash of its columns (a copy
  /// would cost 24 bytes per cell).
  size_t fine_rows = 0, fine_entries = 0;
  std::uint64_t fine_hash = 0;
  std::vector<Level> levels;
  int coarse_cycles = 1;
  Eigen::VectorXd fine_rhs;     ///< a copy of b, only for apply() in place
  std::vector<double> partial;  ///< each thread's R (b - A x) on the next level

  static std::uint64_t hash(const SparsePattern& p) {
    std::uint64_t h = 1469598103934665603ull;  // FNV-1a over the row starts and columns
    auto add = [&h](int v) {
      h ^= static_cast<std::uint32_t>(v);
      h *= 1099511628211ull;
    };
    for (const int v : p.row_start) add(v);
    for (const int v : p.columns) add(v);
    return h;
  }
  /// The coarsest level's operator as a sparse matrix, and where each of its blocks' entries
  /// (row-major) lies in the matrix's values.
  Eigen::SparseMatrix<double> coarsest;
  std::vector<int> value_index;
  Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> lu;

  /// The fine row under row `row` of coarse level `l`: down the levels, the member whose
  /// diagonal block is the largest (a blown-up state's blocks dominate their aggregates').
  int fine_row_of(const BlockMatrix& fine, int l, int row) const {
    if (row < 0) return -1;
    for (; l >= 0; --l) {
      const Level& level = levels[l];
      const BlockMatrix& above = l == 0 ? fine : levels[l - 1].a;
      int best = -1;
      double largest = -1.0;
      for (int e = level.member_start[row]; e < level.member_start[row + 1]; ++e) {
        const int i = level.members[e];
        const double size = above.block(above.diagonal(i)).cwiseAbs().maxCoeff();
        if (!(size <= largest)) {  // NaN counts as largest
          largest = size;
          best = i;
        }
      }
      row = best;
    }
    return row;
  }

  bool built_for(const SparsePattern& p) const {
    return !levels.empty() && p.row_start.size() == fine_rows && p.columns.size() == fine_entries &&
           hash(p) == fine_hash;
  }

  void build(const SparsePattern& fine, int level_count, int cycles) {
    coarse_cycles = cycles;
    fine_rows = fine.row_start.size();
    fine_entries = fine.columns.size();
    fine_hash = hash(fine);
    levels.clear();
    levels.reserve(level_count);
    Graph graph = off_diagonal_graph(fine);
    const SparsePattern* above = &fine;
    for (int l = 0; l < level_count; ++l) {
      int count = 0;
      std::vector<int> owner = greedy_aggregates(graph, count);
      Graph coarse_graph = aggregate_graph(graph, owner, count);
      Level level;
      level.a = BlockMatrix(coarse_graph);
      const int rows = static_cast<int>(above->row_start.size()) - 1;
      level.member_start.assign(count + 1, 0);
      for (int i = 0; i < rows; ++i) ++level.member_start[owner[i] + 1];
      for (int a = 0; a < count; ++a) level.member_start[a + 1] += level.member_start[a];
      level.members.resize(rows);
      std::vector<int> next(level.member_start.begin(), level.member_start.end() - 1);
      for (int i = 0; i < rows; ++i) level.members[next[owner[i]]++] = i;
      level.aggregate = std::move(owner);
      levels.push_back(std::move(level));
      above = &levels.back().a.pattern();
      graph = std::move(coarse_graph);
      if (count <= 1) break;  // nothing left to coarsen
    }
    // The coarsest operator's sparse matrix, with every entry of its blocks.
    const BlockMatrix& c = levels.back().a;
    const int n = c.rows();
    std::vector<Eigen::Triplet<double>> triplets;
    triplets.reserve(c.columns().size() * 16);
    for (int i = 0; i < n; ++i) {
      for (int k = c.row_start()[i]; k < c.row_start()[i + 1]; ++k) {
        for (int r = 0; r < 4; ++r) {
          for (int s = 0; s < 4; ++s) triplets.emplace_back(4 * i + r, 4 * c.columns()[k] + s, 1.0);
        }
      }
    }
    coarsest.resize(4 * n, 4 * n);
    coarsest.setFromTriplets(triplets.begin(), triplets.end());
    coarsest.makeCompressed();
    value_index.resize(c.columns().size() * 16);
    for (int i = 0; i < n; ++i) {
      for (int k = c.row_start()[i]; k < c.row_start()[i + 1]; ++k) {
        for (int r = 0; r < 4; ++r) {
          for (int s = 0; s < 4; ++s) {
            value_index[16 * k + 4 * r + s] = static_cast<int>(
                &coarsest.coeffRef(4 * i + r, 4 * c.columns()[k] + s) - coarsest.valuePtr());
          }
        }
      }
    }
    lu.analyzePattern(coarsest);
  }

  // x = M_l^-1 b on coarse level l (0: the first below the fine one), from its rhs to its
  // solution.
  void cycle(size_t l) {
    Level& level = levels[l];
    if (l + 1 == levels.size()) {
      level.solution = lu.solve(level.rhs);
      return;
    }
    level.solution.resize(level.rhs.size());
    smooth_and_correct(level.a, level.ilu, level.rhs, level.solution, l + 1);
    // The first coarse level's solve is what decides the Krylov count; the deeper levels once.
    const int cycles = l == 0 ? coarse_cycles : 1;
    for (int repeat = 1; repeat < cycles; ++repeat) {
      // Another cycle on the residual: x += M^-1 (b - A x).
      const int rows = level.a.rows();
      level.correction_rhs.resize(4 * rows);
      level.correction.resize(4 * rows);
#pragma omp parallel for schedule(static)
      for (int i = 0; i < rows; ++i) {
        level.correction_rhs.segment<4>(4 * i) =
            level.rhs.segment<4>(4 * i) - level.a.row_product(i, level.solution);
      }
      smooth_and_correct(level.a, level.ilu, level.correction_rhs, level.correction, l + 1);
      level.solution += level.correction;
    }
  }

  // The two-grid step of level `a` (the fine one or a coarse one) whose next level is `next`:
  // x = (LU)^-1 b, then x += P M_next^-1 R (b - A x). x must not be b. The residual is not
  // stored: each row's is added to its aggregate's sum as it is computed.
  void smooth_and_correct(const BlockMatrix& a, const BlockIlu0& ilu, ConstVectorRef b, VectorRef x,
                          size_t next) {
    const int rows = a.rows();
    ilu.solve(b, x);
    Level& coarse = levels[next];
    const int coarse_rows = coarse.a.rows();
    coarse.rhs.resize(4 * coarse_rows);
    const int threads = team::max_threads();
    partial.resize(static_cast<size_t>(threads) * 4 * coarse_rows);
#pragma omp parallel num_threads(threads)
    {
      const int thread = team::thread(), team_size = team::size();
      // Each thread's rows in order (the matrix streams), their residuals summed into the
      // thread's own copy of R r ...
      Eigen::Map<Eigen::VectorXd> own(
          partial.data() + static_cast<size_t>(thread) * 4 * coarse_rows, 4 * coarse_rows);
      own.setZero();
      const int lo = static_cast<int>(static_cast<long>(rows) * thread / team_size);
      const int hi = static_cast<int>(static_cast<long>(rows) * (thread + 1) / team_size);
      for (int i = lo; i < hi; ++i) {
        own.segment<4>(4 * coarse.aggregate[i]) += b.segment<4>(4 * i) - a.row_product(i, x);
      }
#pragma omp barrier
      // ... and the copies added in thread order: the same sums whichever thread finishes first.
#pragma omp for schedule(static)
      for (int c = 0; c < coarse_rows; ++c) {
        Eigen::Vector4d sum = Eigen::Vector4d::Zero();
        for (int t = 0; t < team_size; ++t) {
          sum += Eigen::Map<const Eigen::Vector4d>(partial.data() +
                                                   (static_cast<size_t>(t) * coarse_rows + c) * 4);
        }
        coarse.rhs.segment<4>(4 * c) = sum;
      }
    }
    cycle(next);
#pragma omp parallel for schedule(static)
    for (int i = 0; i < rows; ++i) {
      x.segment<4>(4 * i) += coarse.solution.segment<4>(4 * coarse.aggregate[i]);
    }
  }
};

CoarseCorrection::CoarseCorrection(CoarseCorrectionOptions options)
    : options_(options), impl_(std::make_unique<Impl>()) {}
CoarseCorrection::~CoarseCorrection() = default;
CoarseCorrection::CoarseCorrection(const CoarseCorrection& other)
    : options_(other.options_), impl_(std::make_unique<Impl>()) {}
CoarseCorrection& CoarseCorrection::operator=(const CoarseCorrection& other) {
  if (this != &other) {
    options_ = other.options_;
    impl_ = std::make_unique<Impl>();
  }
  return *this;
}
CoarseCorrection::CoarseCorrection(CoarseCorrection&&) noexcept = default;
CoarseCorrection& CoarseCorrection::operator=(CoarseCorrection&&) noexcept = default;

std::vector<int> CoarseCorrection::level_rows() const {
  std::vector<int> rows;
  for (const auto& level : impl_->levels) rows.push_back(level.a.rows());
  return rows;
}

const BlockMatrix& CoarseCorrection::level_matrix(int l) const { return impl_->levels.at(l).a; }

const std::vector<int>& CoarseCorrection::aggregate(int l) const {
  return impl_->levels.at(l).aggregate;
}

bool CoarseCorrection::factorise(const BlockMatrix& a) {
  Impl& m = *impl_;
  singular_row_ = -1;
  if (options_.levels < 1 || options_.coarse_cycles < 1) {
    throw std::invalid_argument("the coarse correction needs levels >= 1 and cycles >= 1");
  }
  if (!m.built_for(a.pattern())) m.build(a.pattern(), options_.levels, options_.coarse_cycles);
  const BlockMatrix* above = &a;
  for (auto& level : m.levels) {
    // Each coarse row's blocks summed in double over its members' rows, then stored.
    const int coarse_rows = level.a.rows();
#pragma omp parallel
    {
      std::vector<Block> sums;
#pragma omp for schedule(static)
      for (int row = 0; row < coarse_rows; ++row) {
        const int first = level.a.row_start()[row];
        sums.assign(level.a.row_start()[row + 1] - first, Block::Zero());
        const int* columns = level.a.columns().data() + first;
        [[maybe_unused]] const int length = static_cast<int>(sums.size());
        for (int e = level.member_start[row]; e < level.member_start[row + 1]; ++e) {
          const int i = level.members[e];
          for (int k = above->row_start()[i]; k < above->row_start()[i + 1]; ++k) {
            // The block of aggregate (row, owner of the column) in this coarse row: a short
            // search, where a stored map would cost 20 bytes per cell.
            const int target = level.aggregate[above->columns()[k]];
            int t = 0;
            while (columns[t] != target) ++t;
            assert(t < length);
            sums[t] += above->block(k).cast<double>();
          }
        }
        for (int k = 0; k < static_cast<int>(sums.size()); ++k) {
          level.a.block(first + k) = sums[k].cast<float>();
        }
      }
    }
    const bool coarsest = &level == &m.levels.back();
    if (!coarsest && !level.ilu.factorise(level.a)) {
      singular_row_ =
          m.fine_row_of(a, static_cast<int>(&level - m.levels.data()), level.ilu.singular_row());
      return false;
    }
    above = &level.a;
  }
  double* values = m.coarsest.valuePtr();
  const BlockMatrix& c = m.levels.back().a;
  const int blocks = static_cast<int>(c.columns().size());
  for (int k = 0; k < blocks; ++k) {
    for (int r = 0; r < 4; ++r) {
      for (int s = 0; s < 4; ++s) values[m.value_index[16 * k + 4 * r + s]] = c.block(k)(r, s);
    }
  }
  m.lu.factorize(m.coarsest);
  return m.lu.info() == Eigen::Success;
}

void CoarseCorrection::apply(const BlockMatrix& a, const BlockIlu0& ilu, ConstVectorRef b,
                             VectorRef x) {
  Impl& m = *impl_;
  if (b.data() == x.data()) {  // in place: b is read after x is first written
    m.fine_rhs = b;
    m.smooth_and_correct(a, ilu, m.fine_rhs, x, 0);
  } else {
    m.smooth_and_correct(a, ilu, b, x, 0);
  }
}

}  // namespace rans
