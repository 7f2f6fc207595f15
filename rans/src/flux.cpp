#include "rans/flux.hpp"

#include <algorithm>
#include <cmath>

namespace rans {
namespace {

/// Roe's average of two states; a2 is the squared sound speed, not positive for some strong
/// expansions (where Roe's linearisation has no physical state).
struct RoeAverage {
  double rho, u, v, h, q2, a2;
  double a() const { return std::sqrt(std::max(a2, 1e-300)); }
};

RoeAverage roe_average(const PerfectGas& gas, const Primitive& l, const Primitive& r) {
  const double sl = std::sqrt(l.rho), sr = std::sqrt(r.rho);
  const double wl = sl / (sl + sr), wr = 1.0 - wl;
  RoeAverage m;
  m.rho = sl * sr;
  m.u = wl * l.u + wr * r.u;
  m.v = wl * l.v + wr * r.v;
  m.h = wl * gas.total_enthalpy(l) + wr * gas.total_enthalpy(r);
  m.q2 = m.u * m.u + m.v * m.v;
  m.a2 = (gas.gamma - 1.0) * (m.h - 0.5 * m.q2);
  return m;
}

/// Harten's entropy fix: |lambda|, smoothed to a parabola below delta.
double harten(double lambda, double delta) {
  const double m = std::abs(lambda);
  return m >= delta ? m : 0.5 * (lambda * lambda + delta * delta) / delta;
}

}  // namespace

Conserved euler_flux(const PerfectGas& gas, const Primitive& w, double nx, double ny,
                     double grid_speed) {
  const double un = w.u * nx + w.v * ny;
  const double rel = un - grid_speed;
  const double rho_e = w.p / (gas.gamma - 1.0) + 0.5 * w.rho * (w.u * w.u + w.v * w.v);
  return {w.rho * rel, w.rho * w.u * rel + w.p * nx, w.rho * w.v * rel + w.p * ny,
          rho_e * rel + w.p * un};
}

namespace {

// Roe's flux, and whether its intermediate states (left state plus the first wave, right state
// minus the last) have positive density and pressure: one Roe average and one set of wave
// strengths serve both.
Conserved roe_flux_checked(const PerfectGas& gas, const Primitive& l, const Primitive& r, double nx,
                           double ny, double grid_speed, double entropy_fix, bool& physical) {
  // Roe averages.
  const RoeAverage m = roe_average(gas, l, r);
  const double rho = m.rho, u = m.u, v = m.v, h = m.h, q2 = m.q2, a = m.a();
  const double un = u * nx + v * ny, ut = -u * ny + v * nx;

  // Wave strengths (acoustic -, entropy, shear, acoustic +).
  const double dp = r.p - l.p, drho = r.rho - l.rho;
  const double dun = (r.u - l.u) * nx + (r.v - l.v) * ny;
  const double dut = -(r.u - l.u) * ny + (r.v - l.v) * nx;
  const double a1 = (dp - rho * a * dun) / (2.0 * a * a);
  const double a2 = drho - dp / (a * a);
  const double a3 = rho * dut;
  const double a4 = (dp + rho * a * dun) / (2.0 * a * a);

  physical = m.a2 > 0.0;
  if (physical) {
    const Conserved ql = gas.conserved(l), qr = gas.conserved(r);
    const Conserved k_first{1.0, u - a * nx, v - a * ny, h - a * un};
    const Conserved k_last{1.0, u + a * nx, v + a * ny, h + a * un};
    Conserved star_left, star_right;
    for (int k = 0; k < kFlowVariables; ++k) {
      star_left[k] = ql[k] + a1 * k_first[k];
      star_right[k] = qr[k] - a4 * k_last[k];
    }
    for (const Conserved& q : {star_left, star_right}) {
      physical = physical && q[0] > 0.0 && gas.primitive(q).p > 0.0;
    }
  }

  // Eigenvalues relative to the moving face; Harten's fix keeps the acoustic ones away from 0
  // (no expansion shocks at sonic points).
  const double rel = un - grid_speed;
  const double delta = entropy_fix * a;
  const double l1 = harten(rel - a, delta), l2 = std::abs(rel), l4 = harten(rel + a, delta);

  const Conserved fl = euler_flux(gas, l, nx, ny, grid_speed);
  const Conserved fr = euler_flux(gas, r, nx, ny, grid_speed);
  Conserved f;
  const double k1 = l1 * a1, k2 = l2 * a2, k3 = l2 * a3, k4 = l4 * a4;
  f[0] = 0.5 * (fl[0] + fr[0]) - 0.5 * (k1 + k2 + k4);
  f[1] = 0.5 * (fl[1] + fr[1]) - 0.5 * (k1 * (u - a * nx) + k2 * u - k3 * ny + k4 * (u + a * nx));
  f[2] = 0.5 * (fl[2] + fr[2]) - 0.5 * (k1 * (v - a * ny) + k2 * v + k3 * nx + k4 * (v + a * ny));
  f[3] = 0.5 * (fl[3] + fr[3]) -
         0.5 * (k1 * (h - a * un) + k2 * 0.5 * q2 + k3 * ut + k4 * (h + a * un));
  return f;
}

}  // namespace

Conserved roe_flux(const PerfectGas& gas, const Primitive& l, const Primitive& r, double nx,
                   double ny, double grid_speed, double entropy_fix) {
  bool physical = true;
  return roe_flux_checked(gas, l, r, nx, ny, grid_speed, entropy_fix, physical);
}

Conserved hlle_flux(const PerfectGas& gas, const Primitive& l, const Primitive& r, double nx,
                    double ny, double grid_speed) {
  const RoeAverage m = roe_average(gas, l, r);
  const double a = m.a();
  const double un = m.u * nx + m.v * ny - grid_speed;
  const double unl = l.u * nx + l.v * ny - grid_speed, unr = r.u * nx + r.v * ny - grid_speed;
  // Einfeldt's speeds: the slowest and fastest of the two sides' and the Roe average's waves,
  // and never on the wrong side of the face.
  const double s_left = std::min({unl - gas.sound_speed(l), un - a, 0.0});
  const double s_right = std::max({unr + gas.sound_speed(r), un + a, 0.0});
  const Conserved fl = euler_flux(gas, l, nx, ny, grid_speed);
  const Conserved fr = euler_flux(gas, r, nx, ny, grid_speed);
  const Conserved ql = gas.conserved(l), qr = gas.conserved(r);
  Conserved f;
  const double inverse = 1.0 / std::max(s_right - s_left, 1e-300);
  for (int k = 0; k < kFlowVariables; ++k) {
    f[k] = (s_right * fl[k] - s_left * fr[k] + s_left * s_right * (qr[k] - ql[k])) * inverse;
  }
  return f;
}

Conserved upwind_flux(const PerfectGas& gas, const Primitive& l, const Primitive& r, double nx,
                      double ny, double grid_speed, double entropy_fix) {
  bool physical = true;
  const Conserved roe = roe_flux_checked(gas, l, r, nx, ny, grid_speed, entropy_fix, physical);
  return physical ? roe : hlle_flux(gas, l, r, nx, ny, grid_speed);
}

Matrix4 flux_jacobian(const PerfectGas& gas, const Primitive& w, double nx, double ny,
                      double grid_speed) {
  const double g = gas.gamma, u = w.u, v = w.v;
  const double theta = u * nx + v * ny;
  const double phi2 = 0.5 * (g - 1.0) * (u * u + v * v);
  const double h = gas.total_enthalpy(w);
  Matrix4 a;
  // One matrix row per line.
  // clang-format off
  a << 0.0, nx, ny, 0.0,
       phi2 * nx - u * theta, theta - (g - 2.0) * u * nx, u * ny - (g - 1.0) * v * nx, (g - 1.0) * nx,
       phi2 * ny - v * theta, v * nx - (g - 1.0) * u * ny, theta - (g - 2.0) * v * ny, (g - 1.0) * ny,
       theta * (phi2 - h), h * nx - (g - 1.0) * u * theta, h * ny - (g - 1.0) * v * theta, g * theta;
  // clang-format on
  a.diagonal().array() -= grid_speed;
  return a;
}

Matrix4 roe_dissipation_matrix(const PerfectGas& gas, const Primitive& l, const Primitive& r,
                               double nx, double ny, double grid_speed, double entropy_fix) {
  const RoeAverage avg = roe_average(gas, l, r);
  const double u = avg.u, v = avg.v, h = avg.h, q2 = avg.q2, a = avg.a();
  const double un = u * nx + v * ny;
  const double rel = un - grid_speed;
  const double delta = entropy_fix * a;
  const double l_minus = harten(rel - a, delta), l_zero = std::abs(rel),
               l_plus = harten(rel + a, delta);
  const double mean = 0.5 * (l_plus + l_minus) - l_zero, half = 0.5 * (l_plus - l_minus);
  // |A| dQ = |u_n| dQ + d1 [1, u, v, H] + d2 [0, nx, ny, u_n] with
  // d1 = mean dp / a^2 + half rho du_n / a, d2 = half dp / a + mean rho du_n, where dp and
  // rho du_n are linear in dQ at the Roe average (Roe's property makes this exact).
  const Eigen::RowVector4d dp = (gas.gamma - 1.0) * Eigen::RowVector4d(0.5 * q2, -u, -v, 1.0);
  const Eigen::RowVector4d dun(-un, nx, ny, 0.0);
  const Eigen::Vector4d r1(1.0, u, v, h), r2(0.0, nx, ny, un);
  Matrix4 m = l_zero * Matrix4::Identity();
  m.noalias() += r1 * (mean / (a * a) * dp + half / a * dun);
  m.noalias() += r2 * (half / a * dp + mean * dun);
  return m;
}

double spectral_radius(const PerfectGas& gas, const Primitive& w, double nx, double ny,
                       double grid_speed) {
  return std::abs(w.u * nx + w.v * ny - grid_speed) + gas.sound_speed(w);
}

}  // namespace rans
