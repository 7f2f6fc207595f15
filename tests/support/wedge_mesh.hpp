#pragma once
// A structured mesh over a compression corner: flat symmetry floor up to x_corner, then a wall
// ramp at `angle_rad`, far field on the inflow, top and outflow. Cell (i, j) is described as
// cell j nx + i (structured_to_mesh maps it to the built mesh).

#include <cmath>

#include "rans/mesh.hpp"

namespace support {

struct WedgeGeometry {
  double x_corner = 0.5;
  double length = 1.5;
  double height = 1.2;
  double angle_rad = 10.0 * M_PI / 180.0;
  int nx = 90;
  int ny = 60;
  double floor(double x) const {
    return x <= x_corner ? 0.0 : (x - x_corner) * std::tan(angle_rad);
  }
};

/// Index in `mesh` of structured cell (i, j).
inline std::vector<int> structured_to_mesh(const rans::Mesh& mesh) {
  std::vector<int> index(mesh.cell_count());
  for (int c = 0; c < mesh.cell_count(); ++c) index[mesh.cell_source()[c]] = c;
  return index;
}

inline rans::Mesh wedge_mesh(const WedgeGeometry& g) {
  rans::MeshDescription d;
  d.source = "wedge";
  auto id = [&](int i, int j) { return j * (g.nx + 1) + i; };
  for (int j = 0; j <= g.ny; ++j) {
    for (int i = 0; i <= g.nx; ++i) {
      const double x = g.length * i / g.nx;
      const double y0 = g.floor(x);
      d.node_x.push_back(x);
      d.node_y.push_back(y0 + (g.height - y0) * j / g.ny);
    }
  }
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i)
      d.cells.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  }
  d.patches = {{"farfield", rans::PatchKind::farfield},
               {"symmetry", rans::PatchKind::symmetry},
               {"wall", rans::PatchKind::wall}};
  for (int i = 0; i < g.nx; ++i) {
    const double x_mid = g.length * (i + 0.5) / g.nx;
    d.boundary_edges.push_back({id(i, 0), id(i + 1, 0)});
    d.boundary_patch.push_back(x_mid < g.x_corner ? 1 : 2);
    d.boundary_edges.push_back({id(i, g.ny), id(i + 1, g.ny)});
    d.boundary_patch.push_back(0);
  }
  for (int j = 0; j < g.ny; ++j) {
    d.boundary_edges.push_back({id(0, j), id(0, j + 1)});
    d.boundary_patch.push_back(0);
    d.boundary_edges.push_back({id(g.nx, j), id(g.nx, j + 1)});
    d.boundary_patch.push_back(0);
  }
  return rans::Mesh::build(d);
}

}  // namespace support
