#pragma once
// An O-mesh of quadrilaterals around an ellipse of chord 1 centred at the origin, from elliptic
// coordinates x = a cosh(mu) cos(nu), y = a sinh(mu) sin(nu): orthogonal, clustered at the
// ends, its far field an ellipse about `farfield` chords out. Wall "wall", far field "farfield".

#include <cmath>

#include "rans/mesh.hpp"

namespace support {

inline rans::Mesh ellipse_mesh(int n_around = 80, int n_out = 28, double thickness_ratio = 0.2,
                               double farfield = 10.0) {
  const double mu0 = std::atanh(thickness_ratio);
  const double a = 0.5 / std::cosh(mu0);
  const double mu1 = std::acosh(farfield / a);
  rans::MeshDescription d;
  for (int j = 0; j <= n_out; ++j) {
    const double mu = mu0 + (mu1 - mu0) * j / n_out;
    for (int i = 0; i < n_around; ++i) {
      const double nu = 2.0 * M_PI * i / n_around;
      d.node_x.push_back(a * std::cosh(mu) * std::cos(nu));
      d.node_y.push_back(a * std::sinh(mu) * std::sin(nu));
    }
  }
  auto id = [&](int i, int j) { return j * n_around + (i % n_around); };
  for (int j = 0; j < n_out; ++j) {
    for (int i = 0; i < n_around; ++i) {
      d.cells.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  d.patches = {{"wall", rans::PatchKind::wall}, {"farfield", rans::PatchKind::farfield}};
  for (int i = 0; i < n_around; ++i) {
    d.boundary_edges.push_back({id(i, 0), id(i + 1, 0)});
    d.boundary_patch.push_back(0);
    d.boundary_edges.push_back({id(i, n_out), id(i + 1, n_out)});
    d.boundary_patch.push_back(1);
  }
  return rans::Mesh::build(d);
}

}  // namespace support
