#pragma once
// The compression-ramp mesh of the oblique-shock tests, with the map from structured (i, j)
// (index j nx + i) to the solver's renumbered cells.

#include <vector>

#include "rans/structured_meshes.hpp"

namespace support {

using WedgeGeometry = rans::RampGeometry;

inline rans::Mesh wedge_mesh(const WedgeGeometry& g) { return rans::compression_ramp_mesh(g); }

/// Index in `mesh` of structured cell j nx + i.
inline std::vector<int> structured_to_mesh(const rans::Mesh& mesh) {
  std::vector<int> index(mesh.cell_count());
  for (int c = 0; c < mesh.cell_count(); ++c) index[mesh.cell_source()[c]] = c;
  return index;
}

}  // namespace support
