#pragma once
// The flow ahead of the bodies must stay the free stream: a check that flags a numerical mode
// growing there (the compact gradient stencil's on irregular free-stream triangles,
// docs/flow-solver.md "Gradient stencil") long before it makes a state inadmissible, while the
// loads still look plausible. Used by the steady and the dual-time solvers
// (SteadyOptions/DualTimeOptions::upstream_check_distance).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "rans/discretisation.hpp"

namespace rans {

/// Distance of a bow shock ahead of a blunt body of half-height `half_height` across the stream
/// at free-stream Mach `mach` (0 when subsonic): Billig's correlation for cylinder-nosed bodies,
/// 0.386 R exp(4.67 / M^2) (F. S. Billig, J. Spacecraft Rockets 4, 1967, 822-823). It grows
/// without bound as M falls to 1: 4.9 diameters at M 1.2, 0.62 at M 2.
inline double bow_shock_standoff(double mach, double half_height) {
  if (!(mach > 1.0)) return 0.0;
  return 0.386 * half_height * std::exp(4.67 / (mach * mach));
}

/// The free stream's Mach number.
inline double freestream_mach(const Discretisation& disc) {
  const Primitive& w = disc.freestream();
  return std::hypot(w.u, w.v) / std::sqrt(disc.gas().gamma * w.p / w.rho);
}

class UpstreamCheck {
 public:
  UpstreamCheck() = default;  ///< checks no cell
  /// Largest relative density change that the cells ahead may show. The starts of healthy runs
  /// came to 1.2-1.9 % there (canopy, canopy + capsule at M 0.3, the Euler cylinder; exactly 0
  /// ahead of the M 2 canopy's bow shock), the capsule mesh's growing mode to 24 % ten iterations
  /// after 11 % (docs/flow-solver.md, "Failure"). nu~ is not checked: a healthy start's swung
  /// there by e^26 for some 60 iterations and came back.
  static constexpr double kDensityChange = 0.2;

  /// The cells whose centroids lie more than `distance` ahead of every wall face (along the free
  /// stream's direction), at the mesh's present position (the dual-time steps on a moving mesh
  /// select them again at each step). In a supersonic free stream the bow shock's standoff
  /// (bow_shock_standoff, with the walls' half-extent across the stream) is added: the shock
  /// may stand farther ahead than `distance` (M < 1.35 for a cylinder at 3 diameters). None
  /// without walls, without a free-stream velocity or for distance <= 0.
  UpstreamCheck(const Discretisation& disc, double distance) {
    const Mesh& mesh = disc.mesh();
    const Primitive& w = disc.freestream();
    const double speed = std::hypot(w.u, w.v);
    if (!(distance > 0.0) || !(speed > 0.0)) return;
    const double ex = w.u / speed, ey = w.v / speed;
    const double inf = std::numeric_limits<double>::infinity();
    double first_wall = inf, low = inf, high = -inf;
    for (int f = mesh.interior_face_count(); f < mesh.face_count(); ++f) {
      if (mesh.patches()[mesh.face_patch()[f]].kind != PatchKind::wall) continue;
      const double x = mesh.face_x()[f], y = mesh.face_y()[f];
      first_wall = std::min(first_wall, x * ex + y * ey);
      const double across = y * ex - x * ey;
      low = std::min(low, across);
      high = std::max(high, across);
    }
    if (!std::isfinite(first_wall)) return;
    distance_ = distance + bow_shock_standoff(freestream_mach(disc), 0.5 * (high - low));
    for (int c = 0; c < mesh.cell_count(); ++c) {
      if (mesh.cell_x()[c] * ex + mesh.cell_y()[c] * ey < first_wall - distance_) {
        cells_.push_back(c);
      }
    }
  }

  /// The cells checked, and how far ahead of the walls they begin (with the bow shock's
  /// standoff).
  const std::vector<int>& cells() const { return cells_; }
  double distance() const { return distance_; }

  /// The first checked cell whose density has left the far field's there (the free stream, or
  /// the imposed far-field state: a descent's atmosphere) by more than kDensityChange, and the
  /// end of the message that reports it ("has density 1.49 of the far field's (...)"); cell -1
  /// when none has.
  struct Departure {
    int cell = -1;
    std::string what;
  };
  Departure first_departure(const FlowState& s, const Discretisation& disc) const {
    const Mesh& mesh = disc.mesh();
    for (const int c : cells_) {
      const double density = s.q[0][c] / disc.farfield_at(mesh.cell_x()[c], mesh.cell_y()[c]).rho;
      if (!(std::abs(density - 1.0) <= kDensityChange)) {
        char text[48];
        std::snprintf(text, sizeof text, "has density %.3g of the far field's", density);
        // Either is possible: docs/flow-solver.md, "Failure".
        return {c, std::string(text) +
                       " (a numerical mode growing there, or the disturbance of a violent "
                       "motion: docs/flow-solver.md, \"Failure\")"};
      }
    }
    return {};
  }

 private:
  std::vector<int> cells_;
  double distance_ = 0.0;
};

}  // namespace rans
