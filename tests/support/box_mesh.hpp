#pragma once
// Structured test meshes built directly (no gmsh): a rectangle of quads or triangles with its
// four sides as named patches.

#include <cmath>
#include <string>

#include "rans/mesh.hpp"

namespace support {

/// nx x ny cells on [x0, x1] x [y0, y1]; `triangles` splits each quad; `skew` moves interior
/// nodes by a smooth displacement so that the cells are not all alike. Sides: bottom, right,
/// top, left get the given patch names.
inline rans::Mesh box_mesh(int nx, int ny, bool triangles = false, double skew = 0.0,
                           double x0 = 0.0, double x1 = 1.0, double y0 = 0.0, double y1 = 1.0,
                           const std::string& bottom = "farfield",
                           const std::string& right = "farfield",
                           const std::string& top = "farfield",
                           const std::string& left = "farfield") {
  rans::MeshDescription d;
  auto id = [&](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      const double s = static_cast<double>(i) / nx, t = static_cast<double>(j) / ny;
      const double bump = skew * std::sin(M_PI * s) * std::sin(M_PI * t);
      d.node_x.push_back(x0 + (x1 - x0) * (s + 0.3 * bump));
      d.node_y.push_back(y0 + (y1 - y0) * (t + 0.2 * bump * std::cos(M_PI * s)));
    }
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      if (triangles) {
        d.cells.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), -1});
        d.cells.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1), -1});
      } else {
        d.cells.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
      }
    }
  }
  const std::string names[4] = {bottom, right, top, left};
  for (int k = 0; k < 4; ++k) {
    bool known = false;
    for (size_t p = 0; p < d.patches.size(); ++p) known = known || d.patches[p].name == names[k];
    if (!known) d.patches.push_back({names[k], *rans::patch_kind_from_name(names[k])});
  }
  auto patch = [&](int side) {
    for (size_t p = 0; p < d.patches.size(); ++p) {
      if (d.patches[p].name == names[side]) return static_cast<int>(p);
    }
    return -1;
  };
  for (int i = 0; i < nx; ++i) {
    d.boundary_edges.push_back({id(i, 0), id(i + 1, 0)});
    d.boundary_patch.push_back(patch(0));
    d.boundary_edges.push_back({id(i, ny), id(i + 1, ny)});
    d.boundary_patch.push_back(patch(2));
  }
  for (int j = 0; j < ny; ++j) {
    d.boundary_edges.push_back({id(nx, j), id(nx, j + 1)});
    d.boundary_patch.push_back(patch(1));
    d.boundary_edges.push_back({id(0, j), id(0, j + 1)});
    d.boundary_patch.push_back(patch(3));
  }
  return rans::Mesh::build(d);
}

}  // namespace support
