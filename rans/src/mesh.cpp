#include "rans/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <unordered_map>

namespace rans {
namespace {

std::uint64_t edge_key(int a, int b) {
  const auto lo = static_cast<std::uint64_t>(std::min(a, b));
  const auto hi = static_cast<std::uint64_t>(std::max(a, b));
  return (hi << 32) | lo;
}

int corner_count(const std::array<int, 4>& cell) { return cell[3] < 0 ? 3 : 4; }

std::string where(const MeshDescription& d) { return d.source.empty() ? "mesh" : d.source; }

std::string cell_name(const MeshDescription& d, size_t c) {
  return c < d.cell_tags.size() ? "element " + std::to_string(d.cell_tags[c])
                                : "cell " + std::to_string(c);
}

// Reverse Cuthill-McKee order of a graph (Saad, Iterative Methods, section 3.3): a small
// bandwidth makes ILU(0) a much better preconditioner than gmsh's element order.
std::vector<int> reverse_cuthill_mckee(const std::vector<std::vector<int>>& adjacency) {
  const int n = static_cast<int>(adjacency.size());
  std::vector<int> order;
  order.reserve(n);
  std::vector<char> seen(n, 0);
  auto degree = [&](int c) { return adjacency[c].size(); };
  for (int seed_search = 0; static_cast<int>(order.size()) < n; ++seed_search) {
    // Start each connected piece at an unseen node of smallest degree.
    int seed = -1;
    for (int c = 0; c < n; ++c) {
      if (!seen[c] && (seed < 0 || degree(c) < degree(seed))) seed = c;
    }
    size_t head = order.size();
    order.push_back(seed);
    seen[seed] = 1;
    while (head < order.size()) {
      const int c = order[head++];
      std::vector<int> next;
      for (int nb : adjacency[c]) {
        if (!seen[nb]) {
          seen[nb] = 1;
          next.push_back(nb);
        }
      }
      std::sort(next.begin(), next.end(), [&](int a, int b) { return degree(a) < degree(b); });
      order.insert(order.end(), next.begin(), next.end());
    }
  }
  std::reverse(order.begin(), order.end());
  return order;
}

struct Coupling {
  int neighbour;
  double weight;  ///< face length over centroid distance: how strongly diffusion couples the two
};

// Lines of strongly coupled cells through stretched (boundary-layer) cells, in the spirit of
// Mavriplis' line construction (AIAA J. 37, 1999): from the most anisotropic free cell, walk
// across its strongest faces while the step is among the two strongest faces of both cells and
// both are stretched. Cells that are not stretched stay lines of one cell.
std::vector<std::vector<int>> implicit_lines(const std::vector<std::vector<Coupling>>& coupling) {
  const int n = static_cast<int>(coupling.size());
  constexpr double kStretched = 4.0;  // strongest over weakest coupling of a cell
  std::vector<double> anisotropy(n, 1.0);
  for (int c = 0; c < n; ++c) {
    double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
    for (const Coupling& k : coupling[c]) {
      lo = std::min(lo, k.weight);
      hi = std::max(hi, k.weight);
    }
    if (coupling[c].size() > 1) anisotropy[c] = hi / lo;
  }
  // Is the face to `other` among the two strongest of cell c?
  auto among_two_strongest = [&](int c, int other) {
    double w = 0.0;
    for (const Coupling& k : coupling[c]) {
      if (k.neighbour == other) w = k.weight;
    }
    int stronger = 0;
    for (const Coupling& k : coupling[c]) stronger += k.weight > w ? 1 : 0;
    return stronger < 2;
  };
  std::vector<int> by_anisotropy(n);
  for (int c = 0; c < n; ++c) by_anisotropy[c] = c;
  std::stable_sort(by_anisotropy.begin(), by_anisotropy.end(),
                   [&](int a, int b) { return anisotropy[a] > anisotropy[b]; });
  std::vector<char> taken(n, 0);
  std::vector<std::vector<int>> lines;
  // The next cell of a line from `end` (arrived from `previous`), or -1.
  auto step = [&](int end, int previous) {
    int best = -1;
    double best_weight = 0.0;
    for (const Coupling& k : coupling[end]) {
      if (k.neighbour != previous && k.weight > best_weight) {
        best = k.neighbour;
        best_weight = k.weight;
      }
    }
    if (best < 0 || taken[best] || anisotropy[best] < kStretched) return -1;
    if (!among_two_strongest(end, best) || !among_two_strongest(best, end)) return -1;
    return best;
  };
  for (int seed : by_anisotropy) {
    if (taken[seed]) continue;
    std::vector<int> line{seed};
    taken[seed] = 1;
    if (anisotropy[seed] >= kStretched) {
      for (int direction = 0; direction < 2; ++direction) {
        int previous = direction == 0 ? -1 : (line.size() > 1 ? line[1] : -1);
        int end = seed;
        for (int next = step(end, previous); next >= 0; next = step(end, previous)) {
          taken[next] = 1;
          if (direction == 0) {
            line.push_back(next);
          } else {
            line.insert(line.begin(), next);
          }
          previous = end;
          end = next;
        }
      }
    }
    lines.push_back(std::move(line));
  }
  return lines;
}

// Cell order for the solver: reverse Cuthill-McKee over the lines (each line one node), the cells
// of a line consecutive. ILU(0) then solves along each line almost exactly, the way a
// line-implicit method does, which is what high-aspect-ratio boundary-layer cells need.
std::vector<int> line_ordering(const std::vector<std::vector<Coupling>>& coupling) {
  const std::vector<std::vector<int>> lines = implicit_lines(coupling);
  std::vector<int> line_of(coupling.size());
  for (size_t l = 0; l < lines.size(); ++l) {
    for (int c : lines[l]) line_of[c] = static_cast<int>(l);
  }
  std::vector<std::vector<int>> adjacency(lines.size());
  for (size_t l = 0; l < lines.size(); ++l) {
    for (int c : lines[l]) {
      for (const Coupling& k : coupling[c]) {
        const int other = line_of[k.neighbour];
        if (other != static_cast<int>(l)) adjacency[l].push_back(other);
      }
    }
    std::sort(adjacency[l].begin(), adjacency[l].end());
    adjacency[l].erase(std::unique(adjacency[l].begin(), adjacency[l].end()), adjacency[l].end());
  }
  std::vector<int> order;
  order.reserve(coupling.size());
  for (int l : reverse_cuthill_mckee(adjacency)) {
    order.insert(order.end(), lines[l].begin(), lines[l].end());
  }
  return order;
}

}  // namespace

std::string to_string(PatchKind kind) {
  switch (kind) {
    case PatchKind::wall:
      return "wall";
    case PatchKind::farfield:
      return "farfield";
    case PatchKind::symmetry:
      return "symmetry";
  }
  return "wall";
}

std::optional<PatchKind> patch_kind_from_name(const std::string& name) {
  const std::string stem = name.substr(0, name.find('_'));
  if (stem == "wall") return PatchKind::wall;
  if (stem == "farfield") return PatchKind::farfield;
  if (stem == "symmetry") return PatchKind::symmetry;
  return std::nullopt;
}

size_t Mesh::memory_bytes() const {
  auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  size_t total = 0;
  for (const auto* v : {&node_x_, &node_y_, &cell_area_, &cell_x_, &cell_y_, &face_nx_, &face_ny_,
                        &face_length_, &face_x_, &face_y_}) {
    total += bytes(*v);
  }
  for (const auto* v : {&cell_node_offsets_, &cell_nodes_, &cell_source_, &face_left_, &face_right_,
                        &face_patch_, &cell_face_offsets_, &cell_faces_}) {
    total += bytes(*v);
  }
  return total + bytes(face_nodes_);
}

std::optional<int> Mesh::find_patch(PatchKind kind) const {
  for (size_t i = 0; i < patches_.size(); ++i) {
    if (patches_[i].kind == kind) return static_cast<int>(i);
  }
  return std::nullopt;
}

Mesh Mesh::build(const MeshDescription& d) {
  const int n_nodes = static_cast<int>(d.node_x.size());
  if (d.node_y.size() != d.node_x.size()) throw MeshError(where(d) + ": node arrays differ");
  if (d.cells.empty()) throw MeshError(where(d) + ": the mesh has no 2D cells");
  Mesh m;
  m.node_x_ = d.node_x;
  m.node_y_ = d.node_y;
  m.patches_ = d.patches;

  // Orientation: every cell must turn the same way; a cell that turns the other way is inverted.
  const size_t n_cells = d.cells.size();
  std::vector<double> signed_area(n_cells);
  double extent = 0.0;
  for (int i = 0; i < n_nodes; ++i) {
    extent = std::max({extent, std::abs(d.node_x[i]), std::abs(d.node_y[i])});
  }
  size_t positive = 0;
  for (size_t c = 0; c < n_cells; ++c) {
    const auto& cell = d.cells[c];
    const int n = corner_count(cell);
    double area = 0.0;
    for (int k = 0; k < n; ++k) {
      const int a = cell[k], b = cell[(k + 1) % n];
      if (a < 0 || a >= n_nodes || b < 0 || b >= n_nodes) {
        throw MeshError(where(d) + ": " + cell_name(d, c) + " refers to a missing node");
      }
      area += d.node_x[a] * d.node_y[b] - d.node_x[b] * d.node_y[a];
    }
    signed_area[c] = 0.5 * area;
    // Degenerate: zero area at round-off relative to the mesh extent.
    if (!(std::abs(signed_area[c]) > 1e-14 * std::max(extent * extent, 1e-300))) {
      throw MeshError(where(d) + ": " + cell_name(d, c) + " has zero area (degenerate cell)");
    }
    if (signed_area[c] > 0.0) ++positive;
  }
  const bool counter_clockwise = 2 * positive >= n_cells;
  for (size_t c = 0; c < n_cells; ++c) {
    if ((signed_area[c] > 0.0) != counter_clockwise) {
      throw MeshError(where(d) + ": " + cell_name(d, c) +
                      " is inverted (it turns the other way from the rest of the mesh)");
    }
  }

  // Cells, counter-clockwise.
  m.cell_node_offsets_.push_back(0);
  for (size_t c = 0; c < n_cells; ++c) {
    auto cell = d.cells[c];
    const int n = corner_count(cell);
    if (!counter_clockwise) std::reverse(cell.begin(), cell.begin() + n);
    double area = 0.0, cx = 0.0, cy = 0.0;
    for (int k = 0; k < n; ++k) {
      const int a = cell[k], b = cell[(k + 1) % n];
      const double cross = d.node_x[a] * d.node_y[b] - d.node_x[b] * d.node_y[a];
      area += cross;
      cx += (d.node_x[a] + d.node_x[b]) * cross;
      cy += (d.node_y[a] + d.node_y[b]) * cross;
      m.cell_nodes_.push_back(a);
    }
    area *= 0.5;
    m.cell_area_.push_back(area);
    m.cell_x_.push_back(cx / (6.0 * area));
    m.cell_y_.push_back(cy / (6.0 * area));
    m.cell_node_offsets_.push_back(static_cast<int>(m.cell_nodes_.size()));
  }

  // Faces from cell edges: the first cell met is on the left (its edge a -> b runs
  // counter-clockwise around it, so its outward normal is (dy, -dx)).
  struct RawFace {
    int a, b, left, right;
  };
  std::vector<RawFace> raw;
  std::unordered_map<std::uint64_t, int> by_edge;
  by_edge.reserve(n_cells * 3);
  for (int c = 0; c < static_cast<int>(n_cells); ++c) {
    const int begin = m.cell_node_offsets_[c], end = m.cell_node_offsets_[c + 1];
    for (int k = begin; k < end; ++k) {
      const int a = m.cell_nodes_[k], b = m.cell_nodes_[k + 1 < end ? k + 1 : begin];
      const auto [it, inserted] = by_edge.emplace(edge_key(a, b), static_cast<int>(raw.size()));
      if (inserted) {
        raw.push_back({a, b, c, -1});
      } else if (raw[it->second].right < 0 && raw[it->second].a == b) {
        raw[it->second].right = c;
      } else {
        throw MeshError(where(d) + ": the edge between nodes " + std::to_string(a) + " and " +
                        std::to_string(b) +
                        " is shared by more than two cells or by cells that overlap");
      }
    }
  }

  // Renumber the cells: lines through stretched cells, reverse Cuthill-McKee over the lines.
  {
    std::vector<std::vector<Coupling>> coupling(n_cells);
    for (const RawFace& f : raw) {
      if (f.right >= 0) {
        const double length =
            std::hypot(d.node_x[f.b] - d.node_x[f.a], d.node_y[f.b] - d.node_y[f.a]);
        const double distance = std::hypot(m.cell_x_[f.right] - m.cell_x_[f.left],
                                           m.cell_y_[f.right] - m.cell_y_[f.left]);
        const double weight = length / std::max(distance, 1e-300);
        coupling[f.left].push_back({f.right, weight});
        coupling[f.right].push_back({f.left, weight});
      }
    }
    const std::vector<int> order = line_ordering(coupling);  // new -> old
    std::vector<int> new_of_old(n_cells);
    for (size_t k = 0; k < n_cells; ++k) new_of_old[order[k]] = static_cast<int>(k);
    std::vector<double> area(n_cells), cx(n_cells), cy(n_cells);
    std::vector<int> offsets{0}, nodes;
    for (size_t k = 0; k < n_cells; ++k) {
      const int old = order[k];
      area[k] = m.cell_area_[old];
      cx[k] = m.cell_x_[old];
      cy[k] = m.cell_y_[old];
      nodes.insert(nodes.end(), m.cell_nodes_.begin() + m.cell_node_offsets_[old],
                   m.cell_nodes_.begin() + m.cell_node_offsets_[old + 1]);
      offsets.push_back(static_cast<int>(nodes.size()));
    }
    m.cell_area_ = std::move(area);
    m.cell_x_ = std::move(cx);
    m.cell_y_ = std::move(cy);
    m.cell_node_offsets_ = std::move(offsets);
    m.cell_nodes_ = std::move(nodes);
    m.cell_source_ = order;
    for (RawFace& f : raw) {
      f.left = new_of_old[f.left];
      if (f.right >= 0) f.right = new_of_old[f.right];
    }
    // Faces in the order of their lower cell, for locality of the face loops.
    std::stable_sort(raw.begin(), raw.end(), [](const RawFace& a, const RawFace& b) {
      const int ka = a.right >= 0 ? std::min(a.left, a.right) : a.left;
      const int kb = b.right >= 0 ? std::min(b.left, b.right) : b.left;
      return ka < kb;
    });
  }

  // Boundary edges carry their patch.
  std::unordered_map<std::uint64_t, int> patch_of_edge;
  for (size_t e = 0; e < d.boundary_edges.size(); ++e) {
    patch_of_edge[edge_key(d.boundary_edges[e][0], d.boundary_edges[e][1])] = d.boundary_patch[e];
  }
  std::vector<int> interior, boundary;
  std::vector<int> raw_patch(raw.size(), -1);
  for (int f = 0; f < static_cast<int>(raw.size()); ++f) {
    if (raw[f].right >= 0) {
      interior.push_back(f);
      continue;
    }
    const auto it = patch_of_edge.find(edge_key(raw[f].a, raw[f].b));
    if (it == patch_of_edge.end()) {
      throw MeshError(where(d) + ": the boundary edge from (" + std::to_string(d.node_x[raw[f].a]) +
                      ", " + std::to_string(d.node_y[raw[f].a]) + ") to (" +
                      std::to_string(d.node_x[raw[f].b]) + ", " +
                      std::to_string(d.node_y[raw[f].b]) +
                      ") belongs to no physical curve (name every boundary curve wall, farfield "
                      "or symmetry)");
    }
    raw_patch[f] = it->second;
    boundary.push_back(f);
  }
  std::stable_sort(boundary.begin(), boundary.end(),
                   [&](int x, int y) { return raw_patch[x] < raw_patch[y]; });
  m.interior_faces_ = static_cast<int>(interior.size());
  interior.insert(interior.end(), boundary.begin(), boundary.end());
  for (int f : interior) {
    const RawFace& r = raw[f];
    const double dx = d.node_x[r.b] - d.node_x[r.a], dy = d.node_y[r.b] - d.node_y[r.a];
    const double length = std::hypot(dx, dy);
    m.face_left_.push_back(r.left);
    m.face_right_.push_back(r.right);
    m.face_patch_.push_back(raw_patch[f]);
    m.face_nodes_.push_back({r.a, r.b});
    m.face_length_.push_back(length);
    m.face_nx_.push_back(dy / length);
    m.face_ny_.push_back(-dx / length);
    m.face_x_.push_back(0.5 * (d.node_x[r.a] + d.node_x[r.b]));
    m.face_y_.push_back(0.5 * (d.node_y[r.a] + d.node_y[r.b]));
  }
  std::vector<int> count(n_cells + 1, 0);
  for (int f = 0; f < m.face_count(); ++f) {
    ++count[m.face_left_[f] + 1];
    if (m.face_right_[f] >= 0) ++count[m.face_right_[f] + 1];
  }
  for (size_t c = 0; c < n_cells; ++c) count[c + 1] += count[c];
  m.cell_face_offsets_ = count;
  m.cell_faces_.assign(count.back(), -1);
  for (int f = 0; f < m.face_count(); ++f) {
    m.cell_faces_[count[m.face_left_[f]]++] = f;
    if (m.face_right_[f] >= 0) m.cell_faces_[count[m.face_right_[f]]++] = f;
  }
  m.compute_geometry();  // in each cell's local coordinates, as after a motion
  return m;
}

int Mesh::compute_geometry() {
  const int n = cell_count();
  int inverted = n;
#pragma omp parallel for schedule(static) reduction(min : inverted)
  for (int c = 0; c < n; ++c) {
    // Shoelace and centroid about the cell's first node: the round-off then scales with the
    // cell's size, not with its distance from the origin (the geometric conservation law of a
    // moving mesh is checked against these areas).
    const int begin = cell_node_offsets_[c], end = cell_node_offsets_[c + 1];
    const double x0 = node_x_[cell_nodes_[begin]], y0 = node_y_[cell_nodes_[begin]];
    double area = 0.0, cx = 0.0, cy = 0.0;
    for (int k = begin + 1; k + 1 < end; ++k) {
      const double ax = node_x_[cell_nodes_[k]] - x0, ay = node_y_[cell_nodes_[k]] - y0;
      const double bx = node_x_[cell_nodes_[k + 1]] - x0, by = node_y_[cell_nodes_[k + 1]] - y0;
      const double cross = ax * by - bx * ay;
      area += cross;
      cx += (ax + bx) * cross;
      cy += (ay + by) * cross;
    }
    area *= 0.5;
    if (!(area > 0.0)) inverted = std::min(inverted, c);
    cell_area_[c] = area;
    cell_x_[c] = x0 + cx / (6.0 * area);
    cell_y_[c] = y0 + cy / (6.0 * area);
  }
  const int n_faces = face_count();
#pragma omp parallel for schedule(static)
  for (int f = 0; f < n_faces; ++f) {
    const auto [a, b] = face_nodes_[f];
    const double dx = node_x_[b] - node_x_[a], dy = node_y_[b] - node_y_[a];
    const double length = std::hypot(dx, dy);
    face_length_[f] = length;
    face_nx_[f] = dy / length;
    face_ny_[f] = -dx / length;
    face_x_[f] = 0.5 * (node_x_[a] + node_x_[b]);
    face_y_[f] = 0.5 * (node_y_[a] + node_y_[b]);
  }
  return inverted < n ? inverted : -1;
}

void Mesh::move_nodes(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != node_x_.size() || y.size() != node_y_.size()) {
    throw std::invalid_argument("move_nodes needs one position per node");
  }
  node_x_ = x;
  node_y_ = y;
  if (const int c = compute_geometry(); c >= 0) {
    throw MeshError("the mesh motion inverts the cell at (" + std::to_string(cell_x_[c]) + ", " +
                    std::to_string(cell_y_[c]) + ")");
  }
}

double segment_distance(double px, double py, double ax, double ay, double bx, double by) {
  const double ex = bx - ax, ey = by - ay;
  const double len2 = ex * ex + ey * ey;
  const double t =
      len2 > 0.0 ? std::clamp(((px - ax) * ex + (py - ay) * ey) / len2, 0.0, 1.0) : 0.0;
  return std::hypot(px - ax - t * ex, py - ay - t * ey);
}

double swept_area(double ax0, double ay0, double bx0, double by0, double ax1, double ay1,
                  double bx1, double by1) {
  // The quadrilateral a0, a1, b1, b0 has the area (b1 - a0) x (b0 - a1) / 2 (half the cross
  // product of its diagonals); positive when the face moves out of its left cell.
  return 0.5 * ((bx1 - ax0) * (by0 - ay1) - (by1 - ay0) * (bx0 - ax1));
}

MeshStatistics Mesh::statistics() const {
  MeshStatistics s;
  s.cells = cell_count();
  s.faces = face_count();
  s.boundary_faces = face_count() - interior_face_count();
  s.nodes = node_count();
  s.min_area = INFINITY;
  s.min_angle_deg = 180.0;
  for (int c = 0; c < cell_count(); ++c) {
    const int begin = cell_node_offsets_[c], end = cell_node_offsets_[c + 1];
    const int n = end - begin;
    (n == 3 ? s.triangles : s.quadrilaterals)++;
    s.total_area += cell_area_[c];
    s.min_area = std::min(s.min_area, cell_area_[c]);
    s.max_area = std::max(s.max_area, cell_area_[c]);
    double shortest = INFINITY, longest = 0.0;
    for (int k = 0; k < n; ++k) {
      const int prev = cell_nodes_[begin + (k + n - 1) % n];
      const int here = cell_nodes_[begin + k];
      const int next = cell_nodes_[begin + (k + 1) % n];
      const double ax = node_x_[prev] - node_x_[here], ay = node_y_[prev] - node_y_[here];
      const double bx = node_x_[next] - node_x_[here], by = node_y_[next] - node_y_[here];
      const double edge = std::hypot(bx, by);
      shortest = std::min(shortest, edge);
      longest = std::max(longest, edge);
      const double angle = std::atan2(std::abs(ax * by - ay * bx), ax * bx + ay * by);
      s.min_angle_deg = std::min(s.min_angle_deg, angle * 180.0 / std::numbers::pi);
    }
    s.max_aspect_ratio = std::max(s.max_aspect_ratio, longest / shortest);
  }
  return s;
}

}  // namespace rans
