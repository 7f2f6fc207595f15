#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "rans/flux.hpp"

using Catch::Matchers::WithinAbs;
using rans::Primitive;

namespace {

struct Sample {
  Primitive w;
  double nx, ny;
};

std::vector<Sample> samples(int count, double max_speed) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Sample> out;
  for (int i = 0; i < count; ++i) {
    const double angle = 2.0 * M_PI * unit(rng);
    out.push_back({{0.2 + 2.0 * unit(rng), max_speed * (2.0 * unit(rng) - 1.0),
                    max_speed * (2.0 * unit(rng) - 1.0), 0.1 + 2.0 * unit(rng)},
                   std::cos(angle),
                   std::sin(angle)});
  }
  return out;
}

double max_difference(const rans::Conserved& a, const rans::Conserved& b) {
  double d = 0.0;
  for (int k = 0; k < 4; ++k) d = std::max(d, std::abs(a[k] - b[k]));
  return d;
}

}  // namespace

TEST_CASE("Roe's flux is consistent: equal states give the physical flux") {
  const rans::PerfectGas gas;
  for (const auto& s : samples(200, 3.0)) {
    const auto roe = rans::roe_flux(gas, s.w, s.w, s.nx, s.ny);
    CHECK(max_difference(roe, rans::euler_flux(gas, s.w, s.nx, s.ny)) < 1e-13);
  }
}

TEST_CASE("Roe's flux is conservative: swapping sides and normal reverses it") {
  const rans::PerfectGas gas;
  const auto left = samples(200, 3.0), right = samples(200, 3.0);
  for (size_t i = 0; i < left.size(); ++i) {
    const auto a = rans::roe_flux(gas, left[i].w, right[i].w, left[i].nx, left[i].ny);
    auto b = rans::roe_flux(gas, right[i].w, left[i].w, -left[i].nx, -left[i].ny);
    for (auto& v : b) v = -v;
    CHECK(max_difference(a, b) < 1e-12);
  }
}

TEST_CASE("Roe's flux is fully upwind when the flow is supersonic through the face") {
  const rans::PerfectGas gas;
  const Primitive left{1.0, 2.5, 0.3, 1.0 / 1.4}, right{1.3, 2.2, -0.1, 0.9};
  const auto roe = rans::roe_flux(gas, left, right, 1.0, 0.0);
  CHECK(max_difference(roe, rans::euler_flux(gas, left, 1.0, 0.0)) < 1e-13);
}

TEST_CASE("Roe's flux resolves a stationary contact exactly") {
  // Density jump, equal pressure, zero normal velocity: no mass flux, pressure flux only.
  const rans::PerfectGas gas;
  const auto f = rans::roe_flux(gas, {1.0, 0.0, 0.4, 1.0}, {0.3, 0.0, 0.4, 1.0}, 1.0, 0.0);
  CHECK_THAT(f[0], WithinAbs(0.0, 1e-14));
  CHECK_THAT(f[1], WithinAbs(1.0, 1e-14));
}

TEST_CASE("The flux Jacobian matches finite differences and A Q = F (homogeneity)") {
  const rans::PerfectGas gas;
  for (const auto& s : samples(50, 2.0)) {
    for (double grid_speed : {0.0, 0.37}) {
      const rans::Matrix4 a = rans::flux_jacobian(gas, s.w, s.nx, s.ny, grid_speed);
      const rans::Conserved q = gas.conserved(s.w);
      for (int j = 0; j < 4; ++j) {
        const double h = 1e-6 * std::max(1.0, std::abs(q[j]));
        rans::Conserved qp = q, qm = q;
        qp[j] += h;
        qm[j] -= h;
        const auto fp = rans::euler_flux(gas, gas.primitive(qp), s.nx, s.ny, grid_speed);
        const auto fm = rans::euler_flux(gas, gas.primitive(qm), s.nx, s.ny, grid_speed);
        for (int i = 0; i < 4; ++i) CHECK_THAT(a(i, j), WithinAbs((fp[i] - fm[i]) / (2 * h), 1e-6));
      }
      const Eigen::Vector4d aq = a * Eigen::Vector4d(q[0], q[1], q[2], q[3]);
      const auto f = rans::euler_flux(gas, s.w, s.nx, s.ny, grid_speed);
      for (int i = 0; i < 4; ++i) CHECK_THAT(aq(i), WithinAbs(f[i], 1e-12));
    }
  }
}

TEST_CASE("A face moving with the flow carries no mass (ALE grid speed)") {
  const rans::PerfectGas gas;
  const Primitive w{1.2, 0.5, 0.2, 0.8};
  const double nx = 0.6, ny = 0.8, un = w.u * nx + w.v * ny;
  const auto f = rans::roe_flux(gas, w, w, nx, ny, un);
  CHECK_THAT(f[0], WithinAbs(0.0, 1e-15));
  CHECK_THAT(f[1], WithinAbs(w.p * nx, 1e-14));
  CHECK_THAT(f[3], WithinAbs(w.p * un, 1e-14));
}

TEST_CASE("The Roe dissipation matrix reproduces Roe's flux exactly (Roe's property)") {
  // roe_flux = (F_L + F_R)/2 - |A_Roe| (Q_R - Q_L)/2 for any pair of states, with and without the
  // entropy fix acting, and on a moving face.
  const rans::PerfectGas gas;
  const rans::Primitive pairs[][2] = {{{1.0, 0.3, -0.1, 0.71}, {0.8, 0.5, 0.2, 0.6}},
                                      {{1.2, 1.9, 0.1, 0.9}, {1.0, 2.1, -0.3, 0.7}},
                                      {{1.0, 0.99, 0.0, 1.0 / 1.4}, {0.95, 1.02, 0.01, 0.69}}};
  for (const auto& pair : pairs) {
    for (double speed : {0.0, 0.17}) {
      const double nx = 0.6, ny = -0.8;
      const auto f = rans::roe_flux(gas, pair[0], pair[1], nx, ny, speed, 0.1);
      const auto fl = rans::euler_flux(gas, pair[0], nx, ny, speed);
      const auto fr = rans::euler_flux(gas, pair[1], nx, ny, speed);
      const auto ql = gas.conserved(pair[0]), qr = gas.conserved(pair[1]);
      const rans::Matrix4 m =
          rans::roe_dissipation_matrix(gas, pair[0], pair[1], nx, ny, speed, 0.1);
      for (int k = 0; k < 4; ++k) {
        double d = 0.0;
        for (int j = 0; j < 4; ++j) d += m(k, j) * (qr[j] - ql[j]);
        CHECK_THAT(f[k], Catch::Matchers::WithinAbs(0.5 * (fl[k] + fr[k]) - 0.5 * d, 1e-13));
      }
    }
  }
}

TEST_CASE("The HLLE flux is consistent, conservative and upwind at supersonic faces") {
  const rans::PerfectGas gas;
  const auto left = samples(200, 3.0), right = samples(200, 3.0);
  for (size_t i = 0; i < left.size(); ++i) {
    const auto& s = left[i];
    CHECK(max_difference(rans::hlle_flux(gas, s.w, s.w, s.nx, s.ny),
                         rans::euler_flux(gas, s.w, s.nx, s.ny)) < 1e-13);
    const auto a = rans::hlle_flux(gas, s.w, right[i].w, s.nx, s.ny);
    auto b = rans::hlle_flux(gas, right[i].w, s.w, -s.nx, -s.ny);
    for (auto& v : b) v = -v;
    CHECK(max_difference(a, b) < 1e-12);
  }
  const Primitive fast{1.0, 2.5, 0.3, 1.0 / 1.4}, other{1.3, 2.2, -0.1, 0.9};
  CHECK(max_difference(rans::hlle_flux(gas, fast, other, 1.0, 0.0),
                       rans::euler_flux(gas, fast, 1.0, 0.0)) < 1e-13);
}

TEST_CASE("Roe's flux with the HLLE fallback keeps the 1-2-3 expansion positive") {
  // Einfeldt et al., J. Comput. Phys. 92 (1991): two halves of a gas at rest pressure 0.4 moving
  // apart at speed 2 (gamma 1.4). Roe's linearisation has a negative-density intermediate state
  // there and a first-order explicit step with Roe's flux makes the density negative at the
  // centre; with the fallback (HLLE, positively conservative) density and pressure stay positive.
  const rans::PerfectGas gas;
  const Primitive left{1.0, -2.0, 0.0, 0.4}, right{1.0, 2.0, 0.0, 0.4};
  CHECK(max_difference(rans::upwind_flux(gas, left, right, 1.0, 0.0),
                       rans::hlle_flux(gas, left, right, 1.0, 0.0)) < 1e-15);
  // A mild jump keeps Roe's flux.
  const Primitive mild_left{1.1, -0.1, 0.0, 0.45}, mild_right{1.0, 0.1, 0.2, 0.4};
  CHECK(max_difference(rans::upwind_flux(gas, mild_left, mild_right, 1.0, 0.0),
                       rans::roe_flux(gas, mild_left, mild_right, 1.0, 0.0)) < 1e-15);

  // 1D first-order explicit march on 100 cells of [0, 1], CFL 0.5, to t = 0.15.
  auto lowest = [&](auto flux) {
    constexpr int n = 100;
    const double dx = 1.0 / n;
    std::vector<rans::Conserved> q(n);
    for (int i = 0; i < n; ++i) q[i] = gas.conserved(i < n / 2 ? left : right);
    double t = 0.0, low = 1.0;
    while (t < 0.15 && low > 0.0) {
      double speed = 0.0;
      for (const auto& c : q) {
        const Primitive w = gas.primitive(c);
        speed = std::max(speed, std::abs(w.u) + gas.sound_speed(w));
      }
      const double dt = 0.5 * dx / speed;
      std::vector<rans::Conserved> f(n + 1);
      for (int i = 0; i <= n; ++i) {
        const Primitive wl = gas.primitive(q[std::max(i - 1, 0)]);
        const Primitive wr = gas.primitive(q[std::min(i, n - 1)]);
        f[i] = flux(wl, wr);
      }
      for (int i = 0; i < n; ++i) {
        for (int k = 0; k < 4; ++k) q[i][k] -= dt / dx * (f[i + 1][k] - f[i][k]);
        low = std::min({low, q[i][0], gas.primitive(q[i]).p});
      }
      t += dt;
    }
    return low;
  };
  const double with_fallback = lowest([&](const Primitive& a, const Primitive& b) {
    return rans::upwind_flux(gas, a, b, 1.0, 0.0);
  });
  const double roe_only = lowest(
      [&](const Primitive& a, const Primitive& b) { return rans::roe_flux(gas, a, b, 1.0, 0.0); });
  CHECK(with_fallback > 0.0);
  CHECK(roe_only <= 0.0);
}
