#include "rans/mesh_motion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace rans {

MeshMotion::MeshMotion(const Mesh& mesh, BreathingOptions breathing)
    : x0_(mesh.node_x()),
      y0_(mesh.node_y()),
      weight_(mesh.node_count(), 0.0),
      breathing_(std::move(breathing)) {
  if (breathing_.patch.empty()) return;
  if (!(breathing_.inner_radius >= 0.0 && breathing_.outer_radius > breathing_.inner_radius)) {
    throw std::invalid_argument("breathing needs 0 <= inner_radius < outer_radius");
  }
  int patch = -1;
  for (size_t p = 0; p < mesh.patches().size(); ++p) {
    if (mesh.patches()[p].name == breathing_.patch) patch = static_cast<int>(p);
  }
  if (patch < 0) {
    throw std::invalid_argument("the breathing patch '" + breathing_.patch +
                                "' is not a patch of the mesh");
  }
  std::vector<int> faces;
  for (int f = mesh.interior_face_count(); f < mesh.face_count(); ++f) {
    if (mesh.face_patch()[f] == patch) faces.push_back(f);
  }
  const double r0 = breathing_.inner_radius, r1 = breathing_.outer_radius;
  const int n = mesh.node_count();
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    double d = std::numeric_limits<double>::infinity();
    for (int f : faces) {
      const auto [a, b] = mesh.face_nodes()[f];
      d = std::min(d, segment_distance(x0_[i], y0_[i], x0_[a], y0_[a], x0_[b], y0_[b]));
    }
    const double s = std::clamp((d - r0) / (r1 - r0), 0.0, 1.0);
    weight_[i] = 1.0 - s * s * (3.0 - 2.0 * s);  // smoothstep: 1 near the wall, 0 beyond r1
  }
}

void MeshMotion::positions(const BodyPose& pose, std::vector<double>& x,
                           std::vector<double>& y) const {
  const size_t n = x0_.size();
  x.resize(n);
  y.resize(n);
  const double c = std::cos(pose.angle_rad), s = std::sin(pose.angle_rad);
  const double growth = pose.scale - 1.0;
  const double axial_growth = std::pow(pose.scale, breathing_.axial_exponent) - 1.0;
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < n; ++i) {
    double px = x0_[i], py = y0_[i];
    if (weight_[i] > 0.0 && growth != 0.0) {
      px += weight_[i] * axial_growth * (x0_[i] - breathing_.centre_x);
      py += weight_[i] * growth * (y0_[i] - breathing_.centre_y);
    }
    const double rx = px - pose.pivot_x, ry = py - pose.pivot_y;
    x[i] = pose.pivot_x + c * rx - s * ry + pose.shift_x;
    y[i] = pose.pivot_y + s * rx + c * ry + pose.shift_y;
  }
}

}  // namespace rans
