#include "rans/structured_meshes.hpp"

#include <cmath>

namespace rans {

double RampGeometry::floor(double x) const {
  return x <= x_corner ? 0.0 : (x - x_corner) * std::tan(angle_rad);
}

Mesh compression_ramp_mesh(const RampGeometry& g) {
  MeshDescription d;
  d.source = "compression ramp";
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
    for (int i = 0; i < g.nx; ++i) {
      d.cells.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  d.patches = {{"farfield", PatchKind::farfield},
               {"symmetry", PatchKind::symmetry},
               {"wall", PatchKind::wall}};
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
  return Mesh::build(d);
}

}  // namespace rans
