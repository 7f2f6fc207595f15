#include "rans/canopy_mesh.hpp"

#include <gmsh.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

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
  if (!(farfield_radius >= 15.0)) return "farfield_radius must be >= 15 (diameters)";
  if (!(target_y_plus > 0.0)) return "target_y_plus must be > 0";
  if (!(reynolds > 0.0)) return "reynolds must be > 0";
  if (!(boundary_layer_growth > 1.0 && boundary_layer_growth < 2.0)) {
    return "boundary_layer_growth must be in (1, 2)";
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
  return target_y_plus / (reynolds * std::sqrt(0.5 * cf));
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

}  // namespace

Mesh generate_canopy_mesh(const CanopyMeshOptions& o, const std::filesystem::path& file) {
  if (auto p = o.validate()) throw std::invalid_argument("canopy mesh: " + *p);
  try {
    GmshSession session;
    gmsh::model::add("canopy");
    const double radius = 0.5;  // D = 1
    const double h = o.surface_spacing();
    // With the wake refinement the far-field size scales with the level too (medium: unchanged).
    const double h_far = o.farfield_radius * 0.15 * (o.wake_refinement ? h / 0.02 : 1.0);
    // Spill hole: the gap of width s D about the axis ends where y = +-s D / 2.
    const double hole_angle = std::asin(o.spill_hole_ratio);
    const auto upper = fabric_half(+1.0, radius, o.fabric_thickness_ratio, hole_angle, h);
    const auto lower = fabric_half(-1.0, radius, o.fabric_thickness_ratio, hole_angle, h);
    const int c = geo::addPoint(0.25, 0, 0, h_far);
    std::vector<int> far_points, far_curves;
    for (int k = 0; k < 4; ++k) {
      const double a = 0.5 * std::numbers::pi * k;
      far_points.push_back(geo::addPoint(0.25 + o.farfield_radius * std::cos(a),
                                         o.farfield_radius * std::sin(a), 0, h_far));
    }
    for (int k = 0; k < 4; ++k)
      far_curves.push_back(geo::addCircleArc(far_points[k], c, far_points[(k + 1) % 4]));
    const int far_loop = geo::addCurveLoop(far_curves);
    const int upper_loop = geo::addCurveLoop(upper);
    const int lower_loop = geo::addCurveLoop(lower);
    std::vector<int> loops = {far_loop, upper_loop, lower_loop};
    std::vector<int> capsule;
    if (o.capsule) {
      // The capsule's surface spacing follows its size (about 60 faces around it at medium).
      const double d = o.capsule_diameter_ratio;
      capsule = capsule_section(-o.capsule_distance, d, std::min(h, d * h / 0.35));
      loops.push_back(geo::addCurveLoop({capsule[0], -capsule[1]}));
    }
    const int surface = geo::addPlaneSurface(loops);
    geo::synchronize();

    std::vector<int> walls = upper;
    walls.insert(walls.end(), lower.begin(), lower.end());
    gmsh::model::setPhysicalName(1, gmsh::model::addPhysicalGroup(1, walls), "wall_canopy");
    if (o.capsule) {
      gmsh::model::setPhysicalName(1, gmsh::model::addPhysicalGroup(1, capsule), "wall_capsule");
      walls.insert(walls.end(), capsule.begin(), capsule.end());
    }
    gmsh::model::setPhysicalName(1, gmsh::model::addPhysicalGroup(1, far_curves), "farfield");
    gmsh::model::setPhysicalName(2, gmsh::model::addPhysicalGroup(2, {surface}), "fluid");

    // Boundary layer of quadrilaterals on the fabric, growing geometrically to about the surface
    // spacing; outside, triangles graded from the surface spacing to the far field.
    namespace field = gmsh::model::mesh::field;
    const int bl = field::add("BoundaryLayer");
    std::vector<double> wall_curves(walls.begin(), walls.end());
    field::setNumbers(bl, "CurvesList", wall_curves);
    field::setNumber(bl, "hwall_n", o.first_cell_height());
    field::setNumber(bl, "ratio", o.boundary_layer_growth);
    field::setNumber(bl, "thickness", 2.0 * h);
    field::setNumber(bl, "hfar", h);
    field::setNumber(bl, "Quads", 1);
    field::setAsBoundaryLayer(bl);
    const int distance = field::add("Distance");
    field::setNumbers(distance, "CurvesList", wall_curves);
    field::setNumber(distance, "NumPointsPerCurve", 200);
    const int grading = field::add("Threshold");
    field::setNumber(grading, "InField", distance);
    field::setNumber(grading, "SizeMin", h);
    field::setNumber(grading, "SizeMax", h_far);
    field::setNumber(grading, "DistMin", 0.05);
    field::setNumber(grading, "DistMax", o.farfield_radius);
    if (o.wake_refinement) {
      const int wake = field::add("Box");
      field::setNumber(wake, "VIn", 2.5 * h);
      field::setNumber(wake, "VOut", h_far);
      field::setNumber(wake, "XMin", -0.1);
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
    } else {
      field::setAsBackgroundMesh(grading);
    }
    gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 0);
    gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 0);
    gmsh::option::setNumber("Mesh.Algorithm", 6);
    gmsh::model::mesh::generate(2);
    gmsh::option::setNumber("Mesh.MshFileVersion", 4.1);
    gmsh::write(file.string());
  } catch (const std::string& gmsh_error) {  // the gmsh API throws its messages as strings
    throw MeshError(file.string() + ": gmsh failed to generate the canopy mesh: " + gmsh_error);
  }
  return read_gmsh(file);
}

}  // namespace rans
