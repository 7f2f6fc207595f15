#include <catch2/catch.hpp>
#include <cmath>

#include "rans/unsteady_solver.hpp"
#include "support/analysis.hpp"
#include "support/box_mesh.hpp"

using Catch::Matchers::WithinAbs;

namespace {

// An entropy wave: a density blob carried by a uniform flow at constant pressure. Its exact
// motion is a translation; here each run is compared with a run at a much smaller step, so the
// common spatial error cancels and the difference is the time-integration error.
rans::FlowState blob(const rans::Discretisation& disc) {
  rans::FlowState s = disc.uniform_state();
  const rans::Mesh& m = disc.mesh();
  const rans::Primitive inf = disc.freestream();
  for (int c = 0; c < m.cell_count(); ++c) {
    const double dx = m.cell_x()[c] - 0.35, dy = m.cell_y()[c] - 0.5;
    rans::Primitive w = inf;
    w.rho = 1.0 + 0.3 * std::exp(-(dx * dx + dy * dy) / (2.0 * 0.08 * 0.08));
    s.set(c, disc.gas().conserved(w));
  }
  return s;
}

std::vector<double> run(const rans::Mesh& mesh, int steps, double t_end) {
  rans::SpatialOptions spatial;
  spatial.limiter_k = 1e3;
  rans::Discretisation disc(mesh, {0.5, 0.0, {}}, spatial);
  rans::DualTimeOptions options;
  options.time_step = t_end / steps;
  options.sub_iterations = 40;
  options.sub_iteration_drop_orders = 8.0;
  options.cfl = 1e3;
  options.linear.relative_tolerance = 1e-6;
  rans::DualTimeIntegrator integrator(disc, options);
  integrator.start(blob(disc));
  for (int i = 0; i < steps; ++i) {
    const auto report = integrator.step();
    REQUIRE(report.admissible);
  }
  CHECK_THAT(integrator.time(), WithinAbs(t_end, 1e-12));
  return integrator.state().q[0];
}

}  // namespace

TEST_CASE("Dual-time BDF2 is second order in time (self-convergence on an entropy wave)") {
  const auto mesh = support::box_mesh(32, 32);
  const double t_end = 0.4;
  const auto reference = run(mesh, 320, t_end);
  const std::vector<int> steps = {10, 20, 40};
  std::vector<double> dts, errors;
  for (int n : steps) {
    const auto rho = run(mesh, n, t_end);
    double sum = 0.0;
    for (size_t c = 0; c < rho.size(); ++c)
      sum += (rho[c] - reference[c]) * (rho[c] - reference[c]);
    dts.push_back(t_end / n);
    errors.push_back(std::sqrt(sum / static_cast<double>(rho.size())));
  }
  INFO("errors " << errors[0] << " " << errors[1] << " " << errors[2]);
  // BDF2 (after one backward-Euler step) has global error O(dt^2).
  CHECK(support::observed_order(dts, errors) >= 1.8);
}

TEST_CASE("Dual time keeps a uniform flow uniform") {
  const auto mesh = support::box_mesh(12, 10, true, 0.3);
  rans::Discretisation disc(mesh, {0.8, 0.1, {}}, {});
  rans::DualTimeIntegrator integrator(disc, {});
  integrator.start(disc.uniform_state());
  for (int i = 0; i < 50; ++i) REQUIRE(integrator.step().admissible);
  const auto expected = disc.uniform_state();
  double worst = 0.0;
  for (int k = 0; k < 4; ++k) {
    for (int c = 0; c < mesh.cell_count(); ++c) {
      worst = std::max(worst, std::abs(integrator.state().q[k][c] - expected.q[k][c]));
    }
  }
  CHECK(worst < 1e-12);
}
