#pragma once
// A small flat-plate mesh and one cell of its inflow region, for the tests of the checks of the
// free stream ahead of the walls (rans/upstream_check.hpp).

#include "rans/structured_meshes.hpp"

namespace support {

/// rans::flat_plate_mesh with 8 + 16 cells along and 12 across (the plate from x = 0 to 2, the
/// inflow at x = -1/3).
inline rans::Mesh small_flat_plate_mesh() {
  rans::FlatPlateGeometry g;
  g.nx_front = 8;
  g.nx_plate = 16;
  g.ny = 12;
  return rans::flat_plate_mesh(g);
}

/// A cell more than 0.25 ahead of the plate's leading edge, 0.3 to 0.6 above it (-1: none).
inline int inflow_cell(const rans::Mesh& mesh) {
  int found = -1;
  for (int c = 0; c < mesh.cell_count(); ++c) {
    if (mesh.cell_x()[c] < -0.25 && mesh.cell_y()[c] > 0.3 && mesh.cell_y()[c] < 0.6) found = c;
  }
  return found;
}

}  // namespace support
