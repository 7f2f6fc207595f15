#include "rans/coarse_correction.hpp"

#include <Eigen/LU>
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

}  // namespace

struct CoarseCorrection::Impl {
  /// One coarse level: its rows are the aggregates of the level above.
  struct Level {
    std::vector<int> aggregate;  ///< row of the level above -> row of this one
    BlockMatrix a;
    BlockIlu0 ilu;  ///< all levels but the coarsest, in one partition
    /// The rows of the level above in each aggregate (CSR), for the Galerkin sums and the
    /// restriction row by row.
    std::vector<int> member_start, members;
    Eigen::VectorXd rhs, solution;               ///< this level's b and x in the cycle
    Eigen::VectorXd correction_rhs, correction;  ///< the repeated cycles' b - A x and update
  };
  /// The coarse levels of one part of the fine rows: its own rows [first, last) and a halo of
  /// `overlap` layers of the neighbouring parts' rows around them. Its aggregates and coarse
  /// operators hold only the blocks between these rows, so that each part's cycle runs on its own
  /// thread without waiting for the others; each part corrects only its own rows (restricted
  /// additive Schwarz on the coarse levels, the halo carrying the coupling across the parts'
  /// boundaries). Level 0 counts the part's fine rows locally: its own rows from `first`, then
  /// the halo's.
  struct Part {
    int first = 0, last = 0;
    std::vector<int> halo;  ///< sorted fine rows
    std::vector<Level> levels;
    /// The coarsest level's operator as a dense matrix, overwritten by its LU with partial
    /// pivoting (L unit lower, U upper; rows permuted by `pivots`). A few dozen rows: Eigen's
    /// SparseLU took a workspace of about 20 times its entries at each factorisation, on every
    /// part's thread at once, and solved more slowly.
    Eigen::MatrixXd coarsest;
    Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> pivots;

    int own() const { return last - first; }
    int local_rows() const { return own() + static_cast<int>(halo.size()); }
    int global(int j) const { return j < own() ? first + j : halo[j - own()]; }
    /// The local row of fine row g, -1 when the part does not hold it.
    int local(int g) const {
      if (g >= first && g < last) return g - first;
      const auto it = std::lower_bound(halo.begin(), halo.end(), g);
      return it != halo.end() && *it == g ? own() + static_cast<int>(it - halo.begin()) : -1;
    }
  };
  /// The fine pattern the levels were built for: its size and a hash of its columns (a copy
  /// would cost 24 bytes per cell).
  size_t fine_rows = 0, fine_entries = 0;
  std::uint64_t fine_hash = 0;
  int built_overlap = -1;  ///< the halo's layers they were built with
  std::vector<Part> parts;
  int coarse_cycles = 1;
  Eigen::VectorXd fine_rhs;  ///< a copy of b, only for apply() in place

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

  /// The fine row under row `row` of coarse level `l` of `part`: down the levels, the member
  /// whose diagonal block is the largest (a blown-up state's blocks dominate their aggregates').
  static int fine_row_of(const BlockMatrix& fine, const Part& part, int l, int row) {
    if (row < 0) return -1;
    for (; l >= 0; --l) {
      const Level& level = part.levels[l];
      const BlockMatrix& above = l == 0 ? fine : part.levels[l - 1].a;
      int best = -1;
      double largest = -1.0;
      for (int e = level.member_start[row]; e < level.member_start[row + 1]; ++e) {
        const int i = level.members[e];
        const int above_row = l == 0 ? part.global(i) : i;
        const double size = above.block(above.diagonal(above_row)).cwiseAbs().maxCoeff();
        if (!(size <= largest)) {  // NaN counts as largest
          largest = size;
          best = i;
        }
      }
      row = best;
    }
    return part.global(row);
  }

  bool built_for(const SparsePattern& p, int part_count, int overlap) const {
    return !parts.empty() && static_cast<int>(parts.size()) == part_count &&
           built_overlap == overlap && p.row_start.size() == fine_rows &&
           p.columns.size() == fine_entries && hash(p) == fine_hash;
  }

  void build(const SparsePattern& fine, int level_count, int cycles, int part_count, int overlap) {
    coarse_cycles = cycles;
    fine_rows = fine.row_start.size();
    fine_entries = fine.columns.size();
    fine_hash = hash(fine);
    built_overlap = overlap;
    // About as many blocks in each part (a quadrilateral's row has one more than a triangle's,
    // and the mesh numbers them in runs).
    const std::vector<int> start = split_by_weight(fine.row_start, part_count);
    parts.clear();
    parts.resize(start.size() - 1);
    for (size_t p = 0; p < parts.size(); ++p) {
      parts[p].first = start[p];
      parts[p].last = start[p + 1];
      build_part(fine, level_count, overlap, parts[p]);
    }
  }

  static void build_part(const SparsePattern& fine, int level_count, int overlap, Part& part) {
    // The halo: `overlap` layers of neighbours outside the part's own rows.
    const int n = static_cast<int>(fine.row_start.size()) - 1;
    std::vector<int> layer, held;
    for (int i = part.first; i < part.last; ++i) layer.push_back(i);
    std::vector<char> in(n, 0);
    for (int i = part.first; i < part.last; ++i) in[i] = 1;
    for (int depth = 0; depth < overlap; ++depth) {
      std::vector<int> next;
      for (const int i : layer) {
        for (int k = fine.row_start[i]; k < fine.row_start[i + 1]; ++k) {
          const int c = fine.columns[k];
          if (!in[c]) {
            in[c] = 1;
            next.push_back(c);
          }
        }
      }
      held.insert(held.end(), next.begin(), next.end());
      layer = std::move(next);
    }
    std::sort(held.begin(), held.end());
    part.halo = std::move(held);
    // The part's graph: the rows it holds and the columns among them, locally numbered.
    Graph graph(part.local_rows());
    for (int j = 0; j < part.local_rows(); ++j) {
      const int i = part.global(j);
      for (int k = fine.row_start[i]; k < fine.row_start[i + 1]; ++k) {
        const int c = fine.columns[k];
        if (c == i || !in[c]) continue;
        graph[j].push_back(part.local(c));
      }
    }
    part.levels.clear();
    part.levels.reserve(level_count);
    for (int l = 0; l < level_count; ++l) {
      int count = 0;
      std::vector<int> owner = greedy_aggregates(graph, count);
      Graph coarse_graph = aggregate_graph(graph, owner, count);
      Level level;
      level.a = BlockMatrix(coarse_graph);
      const int rows = static_cast<int>(graph.size());
      level.member_start.assign(count + 1, 0);
      for (int i = 0; i < rows; ++i) ++level.member_start[owner[i] + 1];
      for (int a = 0; a < count; ++a) level.member_start[a + 1] += level.member_start[a];
      level.members.resize(rows);
      std::vector<int> next(level.member_start.begin(), level.member_start.end() - 1);
      for (int i = 0; i < rows; ++i) level.members[next[owner[i]]++] = i;
      level.aggregate = std::move(owner);
      part.levels.push_back(std::move(level));
      graph = std::move(coarse_graph);
      if (count <= 1) break;  // nothing left to coarsen
    }
    const int rows = part.levels.back().a.rows();
    part.coarsest.setZero(4 * rows, 4 * rows);
  }

  // Assembles and factorises one part's levels, on the calling thread; the singular fine row
  // (or -1 for the coarsest LU) when it fails, else -2.
  static int factorise_part(const BlockMatrix& fine, Part& part) {
    const BlockMatrix* above = nullptr;  // the level above; the fine matrix, locally, at first
    for (auto& level : part.levels) {
      // Each coarse row's blocks summed in double over its members' rows (their columns that
      // the part holds), then stored.
      const int coarse_rows = level.a.rows();
      std::vector<Block> sums;
      for (int row = 0; row < coarse_rows; ++row) {
        const int begin = level.a.row_start()[row];
        sums.assign(level.a.row_start()[row + 1] - begin, Block::Zero());
        const int* columns = level.a.columns().data() + begin;
        [[maybe_unused]] const int length = static_cast<int>(sums.size());
        // The block of aggregate (row, owner of local column j) in this coarse row: a short
        // search, where a stored map would cost 20 bytes per cell.
        auto add = [&](int j, const StoredBlock& block) {
          const int target = level.aggregate[j];
          int t = 0;
          while (columns[t] != target) ++t;
          assert(t < length);
          sums[t] += block.cast<double>();
        };
        for (int e = level.member_start[row]; e < level.member_start[row + 1]; ++e) {
          const int member = level.members[e];
          if (above == nullptr) {
            const int i = part.global(member);
            for (int k = fine.row_start()[i]; k < fine.row_start()[i + 1]; ++k) {
              const int j = part.local(fine.columns()[k]);
              if (j >= 0) add(j, fine.block(k));
            }
          } else {
            for (int k = above->row_start()[member]; k < above->row_start()[member + 1]; ++k) {
              add(above->columns()[k], above->block(k));
            }
          }
        }
        for (int k = 0; k < static_cast<int>(sums.size()); ++k) {
          level.a.block(begin + k) = sums[k].cast<float>();
        }
      }
      const bool coarsest = &level == &part.levels.back();
      if (!coarsest && !level.ilu.factorise(level.a, 1)) {
        return fine_row_of(fine, part, static_cast<int>(&level - part.levels.data()),
                           level.ilu.singular_row());
      }
      above = &level.a;
    }
    const BlockMatrix& c = part.levels.back().a;
    part.coarsest.setZero();
    for (int i = 0; i < c.rows(); ++i) {
      for (int k = c.row_start()[i]; k < c.row_start()[i + 1]; ++k) {
        part.coarsest.block<4, 4>(4 * i, 4 * c.columns()[k]) = c.block(k).cast<double>();
      }
    }
    Eigen::PartialPivLU<Eigen::Ref<Eigen::MatrixXd>> lu(part.coarsest);  // in place
    part.pivots = lu.permutationP();
    // Singular as the ILU's pivots are: a zero or non-finite pivot, or a condition number (its
    // estimate, in the 1-norm) beyond 1e15.
    const auto diagonal = part.coarsest.diagonal();
    const bool regular =
        diagonal.allFinite() && (diagonal.array() != 0.0).all() && lu.rcond() >= 1e-15;
    return regular ? -2 : -1;
  }

  // x = M_l^-1 b on coarse level l of `part` (0: the first below the fine one), from its rhs to
  // its solution, on the calling thread.
  void cycle(Part& part, size_t l) const {
    Level& level = part.levels[l];
    if (l + 1 == part.levels.size()) {
      level.solution = part.pivots * level.rhs;
      part.coarsest.triangularView<Eigen::UnitLower>().solveInPlace(level.solution);
      part.coarsest.triangularView<Eigen::Upper>().solveInPlace(level.solution);
      return;
    }
    level.solution.resize(level.rhs.size());
    two_grid(part, l, level.rhs, level.solution);
    // The first coarse level's solve is what decides the Krylov count; the deeper levels once.
    const int cycles = l == 0 ? coarse_cycles : 1;
    const int rows = level.a.rows();
    for (int repeat = 1; repeat < cycles; ++repeat) {
      // Another cycle on the residual: x += M^-1 (b - A x).
      level.correction_rhs.resize(4 * rows);
      level.correction.resize(4 * rows);
      for (int i = 0; i < rows; ++i) {
        level.correction_rhs.segment<4>(4 * i) =
            level.rhs.segment<4>(4 * i) - level.a.row_product(i, level.solution);
      }
      two_grid(part, l, level.correction_rhs, level.correction);
      level.solution += level.correction;
    }
  }

  // The two-grid step of coarse level l (not the coarsest): x = (LU)^-1 b, then
  // x += P M_{l+1}^-1 R (b - A x). x must not be b. The residual is not stored: each row's is
  // added to its aggregate's sum as it is computed.
  void two_grid(Part& part, size_t l, const Eigen::VectorXd& b, Eigen::VectorXd& x) const {
    const Level& level = part.levels[l];
    Level& coarse = part.levels[l + 1];
    level.ilu.solve(b, x);
    const int rows = level.a.rows();
    coarse.rhs.setZero(4 * coarse.a.rows());
    for (int i = 0; i < rows; ++i) {
      coarse.rhs.segment<4>(4 * coarse.aggregate[i]) +=
          b.segment<4>(4 * i) - level.a.row_product(i, x);
    }
    cycle(part, l + 1);
    for (int i = 0; i < rows; ++i) {
      x.segment<4>(4 * i) += coarse.solution.segment<4>(4 * coarse.aggregate[i]);
    }
  }

  // The fine level's two-grid step: x = (LU)^-1 b, then each part's x += P M_0^-1 R (b - A x)
  // on its own rows, from the residual in the rows it holds. The parts run side by side and
  // meet once, before the prolongation: each part's residual reads x in its neighbours' rows.
  void smooth_and_correct(const BlockMatrix& a, const BlockIlu0& ilu, ConstVectorRef b,
                          VectorRef x) {
    ilu.solve(b, x);
    const int count = static_cast<int>(parts.size());
#pragma omp parallel if (count > 1)
    {
#pragma omp for schedule(static, 1)
      for (int p = 0; p < count; ++p) {
        Part& part = parts[p];
        Level& first = part.levels.front();
        first.rhs.setZero(4 * first.a.rows());
        for (int j = 0; j < part.local_rows(); ++j) {
          const int i = part.global(j);
          first.rhs.segment<4>(4 * first.aggregate[j]) += b.segment<4>(4 * i) - a.row_product(i, x);
        }
        cycle(part, 0);
      }  // implicit barrier: every residual is taken before x changes
#pragma omp for schedule(static, 1)
      for (int p = 0; p < count; ++p) {
        const Part& part = parts[p];
        const Level& first = part.levels.front();
        for (int j = 0; j < part.own(); ++j) {
          x.segment<4>(4 * (part.first + j)) += first.solution.segment<4>(4 * first.aggregate[j]);
        }
      }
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
  for (const auto& part : impl_->parts) {
    if (rows.size() < part.levels.size()) rows.resize(part.levels.size(), 0);
    for (size_t l = 0; l < part.levels.size(); ++l) rows[l] += part.levels[l].a.rows();
  }
  return rows;
}

std::vector<int> CoarseCorrection::part_start() const {
  std::vector<int> start;
  for (const auto& part : impl_->parts) start.push_back(part.first);
  if (!impl_->parts.empty()) start.push_back(impl_->parts.back().last);
  return start;
}

std::vector<int> CoarseCorrection::part_rows(int part) const {
  const auto& p = impl_->parts.at(part);
  std::vector<int> rows;
  for (int j = 0; j < p.local_rows(); ++j) rows.push_back(p.global(j));
  return rows;
}

const BlockMatrix& CoarseCorrection::level_matrix(int l, int part) const {
  return impl_->parts.at(part).levels.at(l).a;
}

const std::vector<int>& CoarseCorrection::aggregate(int l, int part) const {
  return impl_->parts.at(part).levels.at(l).aggregate;
}

bool CoarseCorrection::factorise(const BlockMatrix& a) {
  Impl& m = *impl_;
  singular_row_ = -1;
  if (options_.levels < 1 || options_.coarse_cycles < 1) {
    throw std::invalid_argument("the coarse correction needs levels >= 1 and cycles >= 1");
  }
  const int parts = std::max(
      1, std::min(options_.partitions > 0 ? options_.partitions : team::max_threads(), a.rows()));
  if (!m.built_for(a.pattern(), parts, options_.overlap)) {
    m.build(a.pattern(), options_.levels, options_.coarse_cycles, parts, options_.overlap);
  }
  std::vector<int> result(m.parts.size(), -2);
  const int count = static_cast<int>(m.parts.size());
#pragma omp parallel for schedule(static, 1) if (count > 1)
  for (int p = 0; p < count; ++p) result[p] = Impl::factorise_part(a, m.parts[p]);
  // The first part that failed, whichever thread finished first.
  for (const int r : result) {
    if (r != -2) {
      singular_row_ = r;
      return false;
    }
  }
  return true;
}

void CoarseCorrection::apply(const BlockMatrix& a, const BlockIlu0& ilu, ConstVectorRef b,
                             VectorRef x) {
  Impl& m = *impl_;
  if (b.data() == x.data()) {  // in place: b is read after x is first written
    m.fine_rhs = b;
    m.smooth_and_correct(a, ilu, m.fine_rhs, x);
  } else {
    m.smooth_and_correct(a, ilu, b, x);
  }
}

}  // namespace rans
