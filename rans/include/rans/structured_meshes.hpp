#pragma once
// Structured meshes built without gmsh, for verification and benchmarks: a compression ramp
// (oblique-shock validation) of quadrilaterals.

#include <vector>

#include "rans/mesh.hpp"

namespace rans {

/// Flat symmetry floor up to x_corner, then a wall ramp at angle_rad up to `length`; far field
/// on the inflow (x = 0), the top (y = height) and the outflow (x = length). Described cell
/// (i, j) is j nx + i; Mesh::cell_source() maps the solver's cells back to it.
struct RampGeometry {
  double x_corner = 0.5;
  double length = 1.5;
  double height = 1.2;
  double angle_rad = 0.17453292519943295;  // 10 deg
  int nx = 90;
  int ny = 60;
  double floor(double x) const;
};

Mesh compression_ramp_mesh(const RampGeometry& geometry);

}  // namespace rans
