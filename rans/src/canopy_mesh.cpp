#include "rans/canopy_mesh.hpp"

#include <gmsh.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>
#include <unordered_map>
#include <utility>
#include <vector>

#include "rans/gmsh_io.hpp"

namespace rans {

std::optional<std::string> CanopyMeshOptions::validate() const {
  if (!(spill_hole_ratio > 0.0 && spill_hole_ratio < 0.5))
    return "spill_hole_ratio must be in (0, 0.5)";
  if (!(fabric_thickness_ratio > 0.0 && fabric_thickness_ratio < 0.05)) {
    return "fabric_thickness_ratio must be in (0, 0.05)";
  }
  if (wake_refinement && !(wake_length > 0.5 && wake_length < 0.5 * farfield_radius)) {
    return "wake_length must be between 0.5 D and half the far-field radius";
  }
  if (wall_refinement && !wake_refinement) return "wall_refinement needs wake_refinement";
  if (!(farfield_radius >= 15.0)) return "farfield_radius must be >= 15 (diameters)";
  if (!(target_y_plus > 0.0)) return "target_y_plus must be > 0";
  if (!(reynolds > 0.0)) return "reynolds must be > 0";
  if (!(boundary_layer_growth > 1.0 && boundary_layer_growth < 2.0 && layer_growth() < 2.0)) {
    return "boundary_layer_growth must be in (1, 2)" +
           std::string(wall_refinement ? " (after the level's scaling)" : "");
  }
  if (capsule) {
    if (!(capsule_diameter_ratio > 0.05 && capsule_diameter_ratio <= 1.0)) {
      return "capsule_diameter_ratio must be in (0.05, 1]";
    }
    // Its apex must stay clear of the canopy's rim plane and its nose inside the far field.
    if (!(capsule_distance > 0.6 * capsule_diameter_ratio + 0.05 &&
          capsule_distance < 0.5 * farfield_radius)) {
      return "capsule_distance must leave the capsule clear of the canopy and inside the far field";
    }
  }
  return std::nullopt;
}

double CanopyMeshOptions::first_cell_height() const {
  const double cf = 0.026 * std::pow(reynolds, -1.0 / 7.0);
  const double scale = wall_refinement ? surface_spacing() / 0.02 : 1.0;
  return scale * target_y_plus / (reynolds * std::sqrt(0.5 * cf));
}

double CanopyMeshOptions::layer_growth() const {
  return wall_refinement ? std::pow(boundary_layer_growth, surface_spacing() / 0.02)
                         : boundary_layer_growth;
}

double CanopyMeshOptions::surface_spacing() const {
  const double medium = 0.02;
  switch (level) {
    case RefinementLevel::coarse:
      return medium * std::sqrt(2.0);
    case RefinementLevel::medium:
      return medium;
    case RefinementLevel::fine:
      return medium / std::sqrt(2.0);
    case RefinementLevel::extra_fine:
      return medium / 2.0;
  }
  return medium;
}

namespace {

namespace geo = gmsh::model::geo;

// One half of the cup's cross-section (sign = +1 upper, -1 lower): the fabric between the rim
// (angle 90 deg from the +x axis) and the spill-hole edge, as a closed loop of the outer arc, a
// rounded end, the inner arc and a rounded end. Returns the loop's curves.
std::vector<int> fabric_half(double sign, double radius, double thickness, double hole_angle,
                             double h) {
  const int centre = geo::addPoint(0, 0, 0, h);
  const double ro = radius + 0.5 * thickness, ri = radius - 0.5 * thickness;
  const double rim = 0.5 * std::numbers::pi;
  auto at = [&](double r, double angle) {
    return geo::addPoint(r * std::cos(angle), sign * r * std::sin(angle), 0, h);
  };
  const int outer_rim = at(ro, rim), inner_rim = at(ri, rim);
  const int outer_hole = at(ro, hole_angle), inner_hole = at(ri, hole_angle);
  // Rounded ends: half circles of radius t/2 about the mid-surface end points, each split in two
  // quarter arcs (gmsh arcs must be shorter than pi).
  const int rim_centre = at(radius, rim), hole_centre = at(radius, hole_angle);
  const int rim_tip = geo::addPoint(-0.5 * thickness, sign * radius, 0, h);
  const int hole_tip = geo::addPoint(
      radius * std::cos(hole_angle) + 0.5 * thickness * std::sin(hole_angle),
      sign * (radius * std::sin(hole_angle) - 0.5 * thickness * std::cos(hole_angle)), 0, h);
  std::vector<int> curves = {
      geo::addCircleArc(outer_hole, centre, outer_rim),
      geo::addCircleArc(outer_rim, rim_centre, rim_tip),
      geo::addCircleArc(rim_tip, rim_centre, inner_rim),
      geo::addCircleArc(inner_rim, centre, inner_hole),
      geo::addCircleArc(inner_hole, hole_centre, hole_tip),
      geo::addCircleArc(hole_tip, hole_centre, outer_hole),
  };
  return curves;
}

// The capsule's cross-section, shoulder plane at x = xs, diameter d: the heat shield (a sphere of
// radius 1.2 d) facing the flow, the conical back shell at 33 deg to the axis up to a flat apex of
// diameter 0.3 d. Each half is one B-spline whose control polygon is that outline, so the shoulder
// and apex corners come out rounded (the largest half-width is about 0.46 d) and the boundary
// layer needs no fans: gmsh 4.8's boundary-layer field crashed on the sharp corners, and on
// control points packed closer to the shoulder at the medium and fine levels. Returns the two
// curves (upper, lower), nose to apex.
std::vector<int> capsule_section(double xs, double d, double h) {
  const double shield = 1.2 * d, half = 0.5 * d;
  const double shoulder_angle = std::asin(half / shield);
  const double depth = shield - std::sqrt(shield * shield - half * half);
  const double apex_half = 0.15 * d;
  const double cone = (half - apex_half) / std::tan(33.0 * std::numbers::pi / 180.0);
  const double xn = xs - depth;  // nose
  std::vector<int> curves;
  const int nose = geo::addPoint(xn, 0, 0, h);
  const int apex = geo::addPoint(xs + cone, 0, 0, h);
  for (double sign : {1.0, -1.0}) {
    std::vector<int> points = {nose};
    for (double f : {1.0 / 6, 2.0 / 6, 3.0 / 6, 4.0 / 6, 5.0 / 6, 1.0}) {
      const double a = shoulder_angle * f;
      points.push_back(
          geo::addPoint(xn + shield * (1.0 - std::cos(a)), sign * shield * std::sin(a), 0, h));
    }
    for (double t : {1.0 / 3, 2.0 / 3, 1.0}) {
      points.push_back(geo::addPoint(xs + t * cone, sign * (half - t * (half - apex_half)), 0, h));
    }
    points.push_back(geo::addPoint(xs + cone, sign * 0.5 * apex_half, 0, h));
    points.push_back(apex);
    curves.push_back(geo::addBSpline(points));
  }
  return curves;
}

// The far-field circle about (0.25, 0) with its four arcs; returns the arcs and their loop.
std::pair<std::vector<int>, int> far_field(double radius, double h_far) {
  const int c = geo::addPoint(0.25, 0, 0, h_far);
  std::vector<int> points, curves;
  for (int k = 0; k < 4; ++k) {
    const double a = 0.5 * std::numbers::pi * k;
    points.push_back(geo::addPoint(0.25 + radius * std::cos(a), radius * std::sin(a), 0, h_far));
  }
  for (int k = 0; k < 4; ++k)
    curves.push_back(geo::addCircleArc(points[k], c, points[(k + 1) % 4]));
  return {curves, geo::addCurveLoop(curves)};
}

// The triangles' sizes: the surface spacing h up to 0.05 D from the walls, graded to h_far at
// the far field, and the optional wake box; set as the background mesh. distance_field measures
// from the walls less `offset` (the second pass measures from the boundary layer's outer edge,
// `offset` = its thickness, off the walls).
void set_triangle_sizes(const CanopyMeshOptions& o, int distance_field, double offset, double h,
                        double h_far) {
  namespace field = gmsh::model::mesh::field;
  const int grading = field::add("Threshold");
  field::setNumber(grading, "InField", distance_field);
  field::setNumber(grading, "SizeMin", h);
  field::setNumber(grading, "SizeMax", h_far);
  field::setNumber(grading, "DistMin", std::max(0.0, 0.05 - offset));
  field::setNumber(grading, "DistMax", o.farfield_radius - offset);
  if (!o.wake_refinement) {
    field::setAsBackgroundMesh(grading);
    return;
  }
  const int wake = field::add("Box");
  field::setNumber(wake, "VIn", 2.5 * h);
  field::setNumber(wake, "VOut", h_far);
  // With a capsule the box reaches 0.5 D ahead of its shoulder plane: the capsule, its wake and
  // the gap to the canopy get the wake's cells. (Without, the coarse level's graded triangles
  // ahead of the canopy, 0.08-0.12 D, were coarser than the unrefined family's, and the flow
  // about the pair diverged in its steady start.)
  field::setNumber(wake, "XMin", o.capsule ? -(o.capsule_distance + 0.5) : -0.1);
  field::setNumber(wake, "XMax", o.wake_length);
  field::setNumber(wake, "YMin", -0.75);
  field::setNumber(wake, "YMax", 0.75);
  field::setNumber(wake, "ZMin", -1.0);
  field::setNumber(wake, "ZMax", 1.0);
  field::setNumber(wake, "Thickness", 1.0);  // blends to VOut over 1 D outside the box
  const int smallest = field::add("Min");
  field::setNumbers(smallest, "FieldsList",
                    {static_cast<double>(grading), static_cast<double>(wake)});
  field::setAsBackgroundMesh(smallest);
}

// The boundary-layer quadrilaterals of the first pass in a canonical numbering: nodes sorted by
// (x, y), each quad starting at its smallest node, quads and wall edges sorted, and the closed
// loops of the layer's outer edge (node indices), each from its smallest node.
struct BoundaryLayer {
  std::vector<std::array<double, 2>> nodes;
  std::vector<std::array<int, 4>> quads;
  std::vector<std::vector<std::array<int, 2>>> walls;  ///< line elements of each wall patch
  std::vector<std::vector<int>> outer_loops;
};

// Extracts the quadrilaterals of `surface` and the wall edges of each group of `wall_groups`
// from the current model's mesh. Throws when the layer leaves a wall edge uncovered or its
// outer edge is not a set of simple closed loops.
BoundaryLayer extract_boundary_layer(int surface,
                                     const std::vector<std::vector<int>>& wall_groups) {
  std::vector<std::size_t> tags, quad_nodes, element_tags;
  std::vector<int> types;
  std::vector<std::vector<std::size_t>> curve_tags, curve_nodes;
  std::vector<double> coords, parametric;
  gmsh::model::mesh::getNodes(tags, coords, parametric, -1, -1, true, false);
  std::unordered_map<std::size_t, std::array<double, 2>> position;
  for (size_t i = 0; i < tags.size(); ++i) position[tags[i]] = {coords[3 * i], coords[3 * i + 1]};
  gmsh::model::mesh::getElementsByType(3, element_tags, quad_nodes, surface);
  std::vector<std::vector<std::size_t>> wall_nodes;
  for (const auto& group : wall_groups) {
    wall_nodes.emplace_back();
    for (int curve : group) {
      // getElementsByType(1, ..., curve) returns no lines in gmsh 4.8: by entity instead.
      gmsh::model::mesh::getElements(types, curve_tags, curve_nodes, 1, curve);
      for (size_t i = 0; i < types.size(); ++i) {
        if (types[i] == 1)
          wall_nodes.back().insert(wall_nodes.back().end(), curve_nodes[i].begin(),
                                   curve_nodes[i].end());
      }
    }
  }

  // Canonical node numbering: the layer's nodes (quads' and walls') sorted by position.
  std::vector<std::size_t> used(quad_nodes);
  for (const auto& w : wall_nodes) used.insert(used.end(), w.begin(), w.end());
  std::sort(used.begin(), used.end());
  used.erase(std::unique(used.begin(), used.end()), used.end());
  std::sort(used.begin(), used.end(),
            [&](std::size_t a, std::size_t b) { return position.at(a) < position.at(b); });
  std::unordered_map<std::size_t, int> index;
  BoundaryLayer layer;
  for (std::size_t t : used) {
    index[t] = static_cast<int>(layer.nodes.size());
    layer.nodes.push_back(position.at(t));
  }
  for (size_t q = 0; q + 3 < quad_nodes.size(); q += 4) {
    std::array<int, 4> quad{};
    for (int k = 0; k < 4; ++k) quad[k] = index.at(quad_nodes[q + k]);
    std::rotate(quad.begin(), std::min_element(quad.begin(), quad.end()), quad.end());
    layer.quads.push_back(quad);
  }
  std::sort(layer.quads.begin(), layer.quads.end());
  for (const auto& w : wall_nodes) {
    layer.walls.emplace_back();
    for (size_t e = 0; e + 1 < w.size(); e += 2)
      layer.walls.back().push_back({index.at(w[e]), index.at(w[e + 1])});
    std::sort(layer.walls.back().begin(), layer.walls.back().end());
  }

  // The layer's boundary: quad edges used once; every wall edge among them, the rest the loops.
  auto key = [](int a, int b) { return std::make_pair(std::min(a, b), std::max(a, b)); };
  std::map<std::pair<int, int>, int> uses;
  for (const auto& q : layer.quads) {
    for (int k = 0; k < 4; ++k) ++uses[key(q[k], q[(k + 1) % 4])];
  }
  for (const auto& w : layer.walls) {
    for (const auto& e : w) {
      auto it = uses.find(key(e[0], e[1]));
      if (it == uses.end() || it->second != 1) {
        throw MeshError("the boundary layer leaves a wall edge near (" +
                        std::to_string(layer.nodes[e[0]][0]) + ", " +
                        std::to_string(layer.nodes[e[0]][1]) + ") uncovered");
      }
      it->second = 0;
    }
  }
  std::vector<std::vector<int>> next(layer.nodes.size());
  for (const auto& [edge, count] : uses) {
    if (count != 1) continue;
    next[edge.first].push_back(edge.second);
    next[edge.second].push_back(edge.first);
  }
  std::vector<char> visited(layer.nodes.size(), 0);
  for (int start = 0; start < static_cast<int>(layer.nodes.size()); ++start) {
    if (next[start].empty() || visited[start]) continue;
    std::vector<int> loop;
    int previous = -1, node = start;
    do {
      if (next[node].size() != 2) {
        throw MeshError("the boundary layer's outer edge is not a simple loop near (" +
                        std::to_string(layer.nodes[node][0]) + ", " +
                        std::to_string(layer.nodes[node][1]) + ")");
      }
      visited[node] = 1;
      loop.push_back(node);
      // From the start towards its smaller neighbour, then onwards.
      const int to = previous < 0 ? std::min(next[node][0], next[node][1])
                                  : (next[node][0] == previous ? next[node][1] : next[node][0]);
      previous = node;
      node = to;
    } while (node != start);
    layer.outer_loops.push_back(std::move(loop));
  }
  return layer;
}

}  // namespace

// Two passes, because gmsh 4.8's boundary-layer field gives triangles that depend on the
// process's heap layout (the same options gave 9 981, 10 169 or 10 197 cells in one process):
// its quadrilaterals do not. The first pass meshes the whole domain with the boundary-layer field
// and keeps only the quadrilaterals, in a canonical numbering; the second meshes the triangles
// outside them, bounded by the layer's outer edge as straight segments of one element each, and
// the two are written as one mesh.
Mesh generate_canopy_mesh(const CanopyMeshOptions& o, const std::filesystem::path& file) {
  if (auto p = o.validate()) throw std::invalid_argument("canopy mesh: " + *p);
  namespace field = gmsh::model::mesh::field;
  try {
    GmshSession session;
    const double radius = 0.5;  // D = 1
    const double h = o.surface_spacing();
    // With the wake refinement the far-field size scales with the level too (medium: unchanged).
    const double h_far = o.farfield_radius * 0.15 * (o.wake_refinement ? h / 0.02 : 1.0);
    gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 0);
    gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 0);
    gmsh::option::setNumber("Mesh.Algorithm", 6);

    // First pass: the boundary layer.
    gmsh::model::add("boundary-layer");
    // Spill hole: the gap of width s D about the axis ends where y = +-s D / 2.
    const double hole_angle = std::asin(o.spill_hole_ratio);
    const auto upper = fabric_half(+1.0, radius, o.fabric_thickness_ratio, hole_angle, h);
    const auto lower = fabric_half(-1.0, radius, o.fabric_thickness_ratio, hole_angle, h);
    std::vector<int> loops = {far_field(o.farfield_radius, h_far).second, geo::addCurveLoop(upper),
                              geo::addCurveLoop(lower)};
    std::vector<std::vector<int>> wall_groups = {upper};
    wall_groups[0].insert(wall_groups[0].end(), lower.begin(), lower.end());
    if (o.capsule) {
      // The capsule's surface spacing follows its size (about 60 faces around it at medium).
      const double d = o.capsule_diameter_ratio;
      const auto capsule = capsule_section(-o.capsule_distance, d, std::min(h, d * h / 0.35));
      loops.push_back(geo::addCurveLoop({capsule[0], -capsule[1]}));
      wall_groups.push_back(capsule);
    }
    const int bl_surface = geo::addPlaneSurface(loops);
    geo::synchronize();
    std::vector<double> wall_curves;
    for (const auto& group : wall_groups)
      wall_curves.insert(wall_curves.end(), group.begin(), group.end());
    // Boundary layer of quadrilaterals on the walls, growing geometrically to about the surface
    // spacing.
    const int bl = field::add("BoundaryLayer");
    field::setNumbers(bl, "CurvesList", wall_curves);
    field::setNumber(bl, "hwall_n", o.first_cell_height());
    field::setNumber(bl, "ratio", o.layer_growth());
    const double layer_thickness = 2.0 * h;
    field::setNumber(bl, "thickness", layer_thickness);
    field::setNumber(bl, "hfar", h);
    field::setNumber(bl, "Quads", 1);
    field::setAsBoundaryLayer(bl);
    const int wall_distance = field::add("Distance");
    field::setNumbers(wall_distance, "CurvesList", wall_curves);
    field::setNumber(wall_distance, "NumPointsPerCurve", 200);
    set_triangle_sizes(o, wall_distance, 0.0, h, h_far);
    gmsh::model::mesh::generate(2);
    const auto layer = extract_boundary_layer(bl_surface, wall_groups);

    // Second pass: the triangles outside the layer.
    gmsh::clear();
    gmsh::model::add("canopy");
    const auto [far_curves, far_loop] = far_field(o.farfield_radius, h_far);
    loops = {far_loop};
    std::vector<int> edge_points(layer.nodes.size(), -1), edge_segments;
    for (const auto& loop : layer.outer_loops) {
      for (int n : loop) edge_points[n] = geo::addPoint(layer.nodes[n][0], layer.nodes[n][1], 0, h);
      std::vector<int> segments;
      for (size_t k = 0; k < loop.size(); ++k)
        segments.push_back(
            geo::addLine(edge_points[loop[k]], edge_points[loop[(k + 1) % loop.size()]]));
      loops.push_back(geo::addCurveLoop(segments));
      edge_segments.insert(edge_segments.end(), segments.begin(), segments.end());
    }
    const int surface = geo::addPlaneSurface(loops);
    geo::synchronize();
    for (int segment : edge_segments) gmsh::model::mesh::setTransfiniteCurve(segment, 2);
    std::vector<double> edge_point_list;
    for (int p : edge_points) {
      if (p > 0) edge_point_list.push_back(p);
    }
    const int edge_distance = field::add("Distance");
    field::setNumbers(edge_distance, "PointsList", edge_point_list);
    set_triangle_sizes(o, edge_distance, layer_thickness, h, h_far);
    gmsh::model::mesh::generate(2);

    // The layer joins the triangles' mesh: its outer-edge nodes are the second pass's points.
    std::vector<std::size_t> tags, point_tags, element_tags;
    std::vector<double> coords, parametric;
    gmsh::model::mesh::getNodes(tags, coords, parametric, -1, -1, true, false);
    std::size_t next_tag = tags.empty() ? 1 : *std::max_element(tags.begin(), tags.end()) + 1;
    std::vector<std::size_t> node_tag(layer.nodes.size(), 0), new_tags;
    std::vector<double> new_coords;
    for (size_t n = 0; n < layer.nodes.size(); ++n) {
      if (edge_points[n] > 0) {
        gmsh::model::mesh::getNodes(point_tags, coords, parametric, 0, edge_points[n]);
        node_tag[n] = point_tags.at(0);
      } else {
        node_tag[n] = next_tag++;
        new_tags.push_back(node_tag[n]);
        new_coords.insert(new_coords.end(), {layer.nodes[n][0], layer.nodes[n][1], 0.0});
      }
    }
    const int layer_surface = gmsh::model::addDiscreteEntity(2);
    gmsh::model::mesh::addNodes(2, layer_surface, new_tags, new_coords);
    std::vector<std::size_t> quad_tags;
    for (const auto& q : layer.quads) {
      for (int n : q) quad_tags.push_back(node_tag[n]);
    }
    gmsh::model::mesh::addElementsByType(layer_surface, 3, {}, quad_tags);
    const char* wall_names[] = {"wall_canopy", "wall_capsule"};
    for (size_t w = 0; w < layer.walls.size(); ++w) {
      const int curve = gmsh::model::addDiscreteEntity(1);
      std::vector<std::size_t> line_tags;
      for (const auto& e : layer.walls[w])
        line_tags.insert(line_tags.end(), {node_tag[e[0]], node_tag[e[1]]});
      gmsh::model::mesh::addElementsByType(curve, 1, {}, line_tags);
      gmsh::model::setPhysicalName(1, gmsh::model::addPhysicalGroup(1, {curve}), wall_names[w]);
    }
    gmsh::model::setPhysicalName(1, gmsh::model::addPhysicalGroup(1, far_curves), "farfield");
    gmsh::model::setPhysicalName(2, gmsh::model::addPhysicalGroup(2, {layer_surface, surface}),
                                 "fluid");
    gmsh::option::setNumber("Mesh.MshFileVersion", 4.1);
    gmsh::write(file.string());
  } catch (const std::string& gmsh_error) {  // the gmsh API throws its messages as strings
    throw MeshError(file.string() + ": gmsh failed to generate the canopy mesh: " + gmsh_error);
  } catch (const MeshError& e) {
    throw MeshError(file.string() + ": canopy mesh: " + e.what());
  }
  return read_gmsh(file);
}

}  // namespace rans
