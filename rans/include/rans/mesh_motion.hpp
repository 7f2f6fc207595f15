#pragma once
// Node positions of a moving mesh: rigid rotation of the whole mesh about a pivot and
// translation (the pendulum's motion), and canopy breathing, the shape of one wall scaled about
// its centre with the displacement blended smoothly into the volume mesh. The time integrator
// (unsteady_solver.hpp) turns successive positions into grid fluxes; nothing here knows about
// flow.

#include <string>
#include <vector>

#include "rans/mesh.hpp"

namespace rans {

/// Where the body is: its breathing scale, then the rotation about the pivot (counter-clockwise
/// in the mesh plane) and the translation; all relative to the mesh as built.
struct BodyPose {
  double angle_rad = 0.0;
  double pivot_x = 0.0, pivot_y = 0.0;  ///< in the mesh as built
  double shift_x = 0.0, shift_y = 0.0;
  double scale = 1.0;  ///< D / D_0 of the breathing wall (1: its built shape)
};

struct BreathingOptions {
  /// The patch that breathes ("wall_canopy"); empty: no breathing.
  std::string patch;
  /// The point about which it scales (the canopy's rim centre).
  double centre_x = 0.0, centre_y = 0.0;
  /// The displacement is the wall's own (scaling) within inner_radius of the wall and falls
  /// smoothly (a C1 cubic in the distance) to zero at outer_radius; the mesh beyond, with the
  /// far field and any other body, only moves rigidly.
  double inner_radius = 0.05, outer_radius = 1.0;
  /// The axial (mesh x, the body's axis as built) scale is scale^axial_exponent, the lateral one
  /// scale: -2 keeps the canopy's volume (D^2 h) when D grows (the paper's Section II, as in
  /// dynamics::breathing_shape); 1 scales it isotropically.
  double axial_exponent = -2.0;
};

class MeshMotion {
 public:
  /// Keeps the mesh's present node positions as the reference; throws std::invalid_argument when
  /// the breathing patch is not one of the mesh's, or the radii are not 0 <= inner < outer.
  explicit MeshMotion(const Mesh& mesh, BreathingOptions breathing = {});

  /// Node positions of the pose.
  void positions(const BodyPose& pose, std::vector<double>& x, std::vector<double>& y) const;
  /// Weight of the breathing displacement at each node (1 on the wall, 0 far from it).
  const std::vector<double>& breathing_weight() const { return weight_; }

 private:
  std::vector<double> x0_, y0_, weight_;
  BreathingOptions breathing_;
};

}  // namespace rans
