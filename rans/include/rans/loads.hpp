#pragma once
// Integrated surface loads of a flow solution: pressure forces and moments on each wall patch and
// on all walls, as coefficients on the freestream dynamic pressure and a reference length (2D:
// per unit span, on q L), and the surface pressure coefficient.

#include <string>
#include <vector>

#include "rans/discretisation.hpp"

namespace rans {

struct LoadReference {
  double length = 1.0;                    ///< L of the coefficients, in mesh units
  double moment_x = 0.0, moment_y = 0.0;  ///< moment reference point
};

struct LoadCoefficients {
  double c_x = 0.0, c_y = 0.0;  ///< along the mesh axes (body axes of the solver)
  double c_d = 0.0, c_l = 0.0;  ///< along and across the freestream
  double c_m = 0.0;             ///< about the reference point, positive counter-clockwise
};

struct PatchLoads {
  std::string patch;  ///< a wall patch name, or "all_walls"
  LoadCoefficients coefficients;
};

/// Loads on each wall patch and then on all walls together, from the surface pressures of the
/// last residual evaluation (reconstructed to the wall faces).
std::vector<PatchLoads> wall_loads(const Discretisation& discretisation,
                                   const LoadReference& reference);

/// Surface pressure coefficient c_p = (p - p_inf) / q_inf at each wall face, with its position.
struct SurfacePoint {
  std::string patch;
  double x = 0.0, y = 0.0, c_p = 0.0;
};
std::vector<SurfacePoint> surface_pressure(const Discretisation& discretisation);

}  // namespace rans
