#pragma once
// Pointwise gas physics of the flow solver: the perfect gas in nondimensional variables
// (freestream density 1, freestream sound speed 1, so freestream pressure 1/gamma).

#include <array>
#include <cmath>

namespace rans {

inline constexpr int kFlowVariables = 4;  // rho, rho u, rho v, rho E
using Conserved = std::array<double, kFlowVariables>;

struct Primitive {
  double rho = 1.0;
  double u = 0.0;
  double v = 0.0;
  double p = 1.0;
};

struct PerfectGas {
  double gamma = 1.4;

  Primitive primitive(const Conserved& q) const {
    const double u = q[1] / q[0], v = q[2] / q[0];
    return {q[0], u, v, (gamma - 1.0) * (q[3] - 0.5 * q[0] * (u * u + v * v))};
  }
  Conserved conserved(const Primitive& w) const {
    return {w.rho, w.rho * w.u, w.rho * w.v,
            w.p / (gamma - 1.0) + 0.5 * w.rho * (w.u * w.u + w.v * w.v)};
  }
  double sound_speed(const Primitive& w) const { return std::sqrt(gamma * w.p / w.rho); }
  /// Total enthalpy H = (rho E + p) / rho.
  double total_enthalpy(const Primitive& w) const {
    return gamma / (gamma - 1.0) * w.p / w.rho + 0.5 * (w.u * w.u + w.v * w.v);
  }
  /// The freestream at Mach `mach` and angle of attack `alpha_rad` (nondimensional).
  Primitive freestream(double mach, double alpha_rad) const {
    return {1.0, mach * std::cos(alpha_rad), mach * std::sin(alpha_rad), 1.0 / gamma};
  }
};

}  // namespace rans
