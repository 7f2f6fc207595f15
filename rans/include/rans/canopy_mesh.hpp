#pragma once
// The gmsh generator of the paper's configuration in 2D planar cross-section: a hemispherical
// canopy of base diameter D (concave side facing the flow, which runs along +x) with a central
// spill hole as a gap, fabric of finite thickness with rounded edges, boundary-layer
// quadrilaterals on the fabric, triangles outside, and a circular far field. Lengths are in
// units of D.

#include <filesystem>
#include <optional>
#include <string>

#include "rans/mesh.hpp"

namespace rans {

/// Spacing ratio sqrt 2 from one level to the next; extra_fine is a fourth level for
/// grid-convergence studies whose three usual levels are not in the asymptotic range.
enum class RefinementLevel { coarse, medium, fine, extra_fine };

struct CanopyMeshOptions {
  double spill_hole_ratio = 0.05;        ///< gap width / D
  double fabric_thickness_ratio = 0.01;  ///< t / D (thin, finite, rounded edges)
  double farfield_radius = 20.0;         ///< in D (>= 15 D)
  RefinementLevel level = RefinementLevel::medium;
  /// Target y+ of the first cell and the Reynolds number on D that set its height
  /// (flat-plate estimate Cf = 0.026 Re^(-1/7), White, Fluid Mechanics, Eq. 6.70).
  double target_y_plus = 1.0;
  double reynolds = 2e6;
  double boundary_layer_growth = 1.2;
  /// Optional Apollo-like capsule section upstream (patch wall_capsule): spherical heat shield
  /// (radius 1.2 d) facing the flow, 33 deg conical back shell, flat apex of diameter 0.3 d.
  bool capsule = false;
  double capsule_diameter_ratio = 0.35;  ///< d / D
  /// From the canopy's rim plane (x = 0) upstream to the capsule's shoulder plane, in D (the
  /// paper's system: L = 8.4 m for D = 4.4 m between the mass centres, about 1.9 D).
  double capsule_distance = 1.9;
  /// Grid-convergence family: the triangles' far-field size and a refined wake box (from the rim
  /// plane, or from 0.5 D ahead of the capsule's shoulder plane with a capsule, to `wake_length`
  /// D downstream, |y| <= 0.75 D, cells 2.5 times the surface spacing)
  /// all scale with the level, so that each level has about twice the cells of the one before.
  /// Off by default (the medium mesh of `pararom bench rans` and the tests stay as they were).
  bool wake_refinement = false;
  double wake_length = 5.0;
  /// With wake_refinement, the boundary layer follows the level too: the first cell height is
  /// scaled by s = surface_spacing() / 0.02 and the growth ratio r becomes r^s, so that the
  /// layer's spacings are those of the medium level at 1/s times as many cells (medium:
  /// unchanged; coarse y+ 1.41 and r 1.29, fine 0.71 and 1.14, extra-fine 0.5 and 1.10 for the
  /// defaults). Off: every level has the same first cell and growth.
  bool wall_refinement = false;
  std::optional<std::string> validate() const;

  /// Height of the first cell off the wall, in D.
  double first_cell_height() const;
  /// The boundary layer's growth ratio from one cell to the next.
  double layer_growth() const;
  /// Surface spacing along the fabric at this level, in D (medium 0.02, ratio sqrt 2 per level).
  double surface_spacing() const;
};

/// Generates the mesh with gmsh and writes it (MSH 4.1) to `file`; returns the mesh as read back.
/// Physical curves: wall_canopy, wall_capsule (with the capsule), farfield.
Mesh generate_canopy_mesh(const CanopyMeshOptions& options, const std::filesystem::path& file);

}  // namespace rans
