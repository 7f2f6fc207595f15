#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

#include "rans/steady_solver.hpp"
#include "rans/structured_meshes.hpp"
#include "rans/unsteady_solver.hpp"
#include "support/analysis.hpp"
#include "support/box_mesh.hpp"
#include "support/inflow_cell.hpp"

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

struct Variant {
  rans::InnerSolver inner = rans::InnerSolver::defect_correction;
  double limiter_k = 1e3;  ///< 1e3: the limiter is inactive on this smooth wave; 5 makes it act
  int limiter_updates = 0;
};

std::vector<double> run(const rans::Mesh& mesh, int steps, double t_end, Variant variant = {}) {
  rans::SpatialOptions spatial;
  spatial.limiter_k = variant.limiter_k;
  rans::Discretisation disc(mesh, {0.5, 0.0, {}}, spatial);
  rans::DualTimeOptions options;
  options.time_step = t_end / steps;
  options.sub_iterations = 40;
  options.sub_iteration_drop_orders = 8.0;
  options.cfl = 1e3;
  options.linear.relative_tolerance = 1e-6;
  options.inner = variant.inner;
  options.limiter_updates = variant.limiter_updates;
  options.newton_linear.relative_tolerance = 1e-6;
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
  // The limiter held after two sub-iterations is evaluated at an iterate within O(dt^2) of the
  // new level (after one Newton update), so the step stays second order where the limiter acts.
  const auto variant = GENERATE(Variant{}, Variant{rans::InnerSolver::newton_krylov},
                                Variant{rans::InnerSolver::newton_krylov, 5.0, 2});
  INFO(rans::to_string(variant.inner)
       << ", limiter K " << variant.limiter_k << ", held after " << variant.limiter_updates);
  const auto mesh = support::box_mesh(32, 32);
  const double t_end = 0.4;
#ifdef PARAROM_SANITIZE_BUILD
  // Memory safety at half the cost (170 s there otherwise): two step sizes and a reference at
  // 8 times the finer one. Measured in Release 2026-12-20, 10 -> 20 steps gives order 1.79-1.87.
  const int reference_steps = 160;
  const std::vector<int> steps = {10, 20};
  const double required_order = 1.6;
#else
  const int reference_steps = 320;
  const std::vector<int> steps = {10, 20, 40};
  const double required_order = 1.8;
#endif
  // One reference per spatial discretisation.
  static const auto reference_smooth = run(mesh, reference_steps, t_end);
  static const auto reference_limited =
      run(mesh, reference_steps, t_end, {rans::InnerSolver::defect_correction, 5.0, 0});
  const auto& reference = variant.limiter_k < 100.0 ? reference_limited : reference_smooth;
  std::vector<double> dts, errors;
  for (int n : steps) {
    const auto rho = run(mesh, n, t_end, variant);
    double sum = 0.0;
    for (size_t c = 0; c < rho.size(); ++c)
      sum += (rho[c] - reference[c]) * (rho[c] - reference[c]);
    dts.push_back(t_end / n);
    errors.push_back(std::sqrt(sum / static_cast<double>(rho.size())));
  }
  INFO("errors " << support::listed(errors) << ", order " << support::observed_order(dts, errors));
  // BDF2 (after one backward-Euler step) has global error O(dt^2).
  CHECK(support::observed_order(dts, errors) >= required_order);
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

namespace {

// The TMR flat plate (coarse, stretched to y+ ~ 1 at the wall) part-way to its steady state, and
// one dual-time step of dt U / L = 0.05 from there: in the wall cells the pseudo-time term is
// hundreds of times the physical one, the regime where the sub-iterations of the canopy's runs
// converge slowly.
struct PlateStep {
  rans::Mesh mesh;
  rans::Discretisation disc;
  rans::FlowState start;
  static rans::FreestreamConditions conditions() {
    rans::FreestreamConditions c;
    c.mach = 0.2;
    c.model = rans::FlowModel::spalart_allmaras;
    c.reynolds = 5e6;
    c.temperature_k = 300.0;
    return c;
  }
  static rans::FlatPlateGeometry geometry() {
    rans::FlatPlateGeometry g;
    g.nx_front = 4;
    g.nx_plate = 24;
    g.ny = 24;
    return g;
  }
  PlateStep() : mesh(rans::flat_plate_mesh(geometry())), disc(mesh, conditions(), {}) {
    start = disc.uniform_state();
    rans::SteadyOptions o;
    o.cfl_start = 10.0;
    o.cfl_max = 1e3;
    o.max_iterations = 150;
    REQUIRE(rans::solve_steady(disc, start, o).status != rans::SolveStatus::diverged);
  }
  /// Decades R* fell over one step of `options`, and the state reached.
  std::pair<double, rans::FlowState> step(rans::DualTimeOptions options) {
    options.time_step = 0.05 / 0.2;
    options.sub_iteration_drop_orders = 100.0;
    rans::DualTimeIntegrator integrator(disc, options);
    integrator.start(start);
    const auto report = integrator.step();
    REQUIRE(report.admissible);
    REQUIRE(report.residuals.size() == static_cast<size_t>(options.sub_iterations));
    REQUIRE(report.turbulence_residuals.size() == report.residuals.size());
    return {std::log10(report.initial_residual / report.final_residual), integrator.state()};
  }
};

}  // namespace

TEST_CASE("Newton-Krylov sub-iterations converge a step that defect correction does not") {
  PlateStep plate;
  rans::DualTimeOptions dc;
  dc.sub_iterations = 10;
  dc.cfl = 1e4;
  dc.limiter_updates = 2;
  rans::DualTimeOptions nk = dc;
  nk.inner = rans::InnerSolver::newton_krylov;
  const double dc_drop = plate.step(dc).first;
  const double nk_drop = plate.step(nk).first;
  INFO("R* fell " << dc_drop << " decades by defect correction, " << nk_drop
                  << " by Newton-Krylov in 10 sub-iterations");
  // Measured on this mesh: 1.05 and 3.96 decades. The Jacobian-free products are those of the
  // full second-order residual, so Newton converges where the first-order operator lags.
  CHECK(nk_drop >= 3.0);
  CHECK(nk_drop >= dc_drop + 2.0);
}

TEST_CASE("Newton-Krylov and defect correction solve the same discrete step") {
  // Both converged 8 decades per step on the entropy wave: the same states to round-off of the
  // sub-iterations' tolerance.
  const auto mesh = support::box_mesh(24, 24);
  const auto dc = run(mesh, 6, 0.3);
  const auto nk = run(mesh, 6, 0.3, {rans::InnerSolver::newton_krylov});
  double worst = 0.0;
  for (size_t c = 0; c < dc.size(); ++c) worst = std::max(worst, std::abs(dc[c] - nk[c]));
  INFO("largest density difference " << worst);
  CHECK(worst < 1e-7);
}

TEST_CASE("Holding the limiter after the first sub-iterations lets a step converge") {
  PlateStep plate;
  rans::DualTimeOptions every;
  every.sub_iterations = 10;
  every.cfl = 1e4;
  every.inner = rans::InnerSolver::newton_krylov;
  rans::DualTimeOptions held = every;
  held.limiter_updates = 2;
  const double every_drop = plate.step(every).first;
  const double held_drop = plate.step(held).first;
  INFO("limiter every sub-iteration: " << every_drop << " decades; held after 2: " << held_drop);
  // Measured: 2.74 and 3.96 decades.
  CHECK(held_drop >= every_drop + 0.8);
  // A limiter the caller froze stays frozen, and the step gives it back frozen.
  plate.disc.freeze_limiter(true);
  plate.step(held);
  CHECK(plate.disc.limiter_frozen());
  plate.disc.freeze_limiter(false);
  plate.step(held);
  CHECK_FALSE(plate.disc.limiter_frozen());
}

TEST_CASE("A relaxed turbulence update moves the model by its fraction and keeps the step") {
  PlateStep plate;
  rans::DualTimeOptions whole;
  whole.inner = rans::InnerSolver::newton_krylov;
  whole.cfl = 1e4;
  whole.limiter_updates = 2;
  whole.sub_iterations = 1;
  rans::DualTimeOptions relaxed = whole;
  relaxed.turbulence_relaxation = 0.5;
  // One sub-iteration: both updates come from the start's residual, so the relaxed one moves
  // the model half as far (measured: within 2e-10 of the update), and the mean flow the same.
  const auto one_whole = plate.step(whole).second;
  const auto one_relaxed = plate.step(relaxed).second;
  double moved = 0.0, misfit = 0.0, mean_flow = 0.0;
  for (size_t c = 0; c < one_whole.turbulence.size(); ++c) {
    const double d = one_whole.turbulence[c] - plate.start.turbulence[c];
    moved = std::max(moved, std::abs(d));
    misfit =
        std::max(misfit, std::abs(one_relaxed.turbulence[c] - plate.start.turbulence[c] - 0.5 * d));
    mean_flow = std::max(mean_flow, std::abs(one_relaxed.q[0][c] - one_whole.q[0][c]));
  }
  INFO("model moved up to " << moved << ", the relaxed update off half of it by " << misfit);
  REQUIRE(moved > 0.0);
  CHECK(misfit <= 1e-6 * moved);
  CHECK(mean_flow == 0.0);
  // Converged: the same step with either (the relaxation changes the path, not the fixed point).
  // The model's R* falls slowest (measured: 2 decades in 30 sub-iterations with the whole update,
  // 3.5 relaxed), so 80: the states then differ by 1.2e-6 of the model's step (30: 2.2e-4).
  whole.sub_iterations = relaxed.sub_iterations = 80;
  const auto [whole_drop, converged_whole] = plate.step(whole);
  const auto [relaxed_drop, converged_relaxed] = plate.step(relaxed);
  double step = 0.0, difference = 0.0;
  for (size_t c = 0; c < converged_whole.turbulence.size(); ++c) {
    step = std::max(step, std::abs(converged_whole.turbulence[c] - plate.start.turbulence[c]));
    difference = std::max(
        difference, std::abs(converged_relaxed.turbulence[c] - converged_whole.turbulence[c]));
  }
  INFO("R* fell " << whole_drop << " and " << relaxed_drop << " decades; the model's step " << step
                  << ", the two converged states differ by " << difference);
  CHECK(difference <= 1e-5 * step);
}

TEST_CASE("Dual-time options and the inner solver's names are checked") {
  rans::DualTimeOptions o;
  o.limiter_updates = -1;
  CHECK(o.validate());
  o.limiter_updates = 0;
  o.turbulence_relaxation = 0.0;
  CHECK(o.validate());
  o.turbulence_relaxation = 1.5;
  CHECK(o.validate());
  o.turbulence_relaxation = 1.0;
  o.newton_linear.max_iterations = 0;
  CHECK(o.validate());
  CHECK(rans::inner_solver_from_string("newton-krylov") == rans::InnerSolver::newton_krylov);
  CHECK(rans::inner_solver_from_string(rans::to_string(rans::InnerSolver::defect_correction)) ==
        rans::InnerSolver::defect_correction);
  CHECK_FALSE(rans::inner_solver_from_string("newton"));
}

#include "../../rans/src/admissibility.hpp"

TEST_CASE("A sub-iteration's update is shortened in a cell until rho and p stay positive") {
  // Two cells at rho 1, u 0.5, p 1 (gamma 1.4). Cell 0 gets a small update, taken whole; cell 1
  // a momentum jump of 3 whose linearised pressure change, -(gamma - 1) u d(rho u) = -0.6, is
  // scaled to the bound 0.5 (scale 5/6), which still leaves a negative internal energy
  // (E - (rho u)^2 / (2 rho) = 2.625 - 9 / 2): halved once (scale 5/12) it is positive.
  rans::PerfectGas gas;
  rans::FlowState s;
  for (auto& v : s.q) v.resize(2);
  for (int c = 0; c < 2; ++c) s.set(c, gas.conserved({1.0, 0.5, 0.0, 1.0}));
  rans::BlockVector dq = rans::BlockVector::Zero(8);
  dq(0) = 0.01;
  dq(3) = 0.02;
  dq(4 + 1) = 3.0;
  rans::FlowState relaxed = s;
  rans::add_relaxed_update(relaxed, dq, gas, 0.5);
  CHECK(rans::first_inadmissible(relaxed, gas) == 1);  // the bound alone does not keep it
  const int cut = rans::add_admissible_update(s, dq, gas, 0.5);
  CHECK(cut == 1);
  CHECK(rans::first_inadmissible(s, gas) == -1);
  CHECK(s.q[0][0] == Approx(1.01).epsilon(1e-15));
  CHECK(s.q[3][0] == Approx(2.625 + 0.02).epsilon(1e-15));
  CHECK(s.q[1][1] == Approx(0.5 + 3.0 * 5.0 / 12.0).epsilon(1e-15));
  CHECK(s.q[0][1] == 1.0);
}

TEST_CASE("On a moving mesh the cells checked ahead of the walls are those ahead of them now") {
  // The flat plate's mesh turned by 180 deg about the plate's middle before the start (a rigid
  // motion, as a swinging body's mesh): the inflow cell, 40 % denser than the far field, now
  // lies behind the plate, where the check must not look; the cells now ahead are uniform.
  rans::Mesh mesh = support::small_flat_plate_mesh();
  rans::Discretisation disc(mesh, {0.5, 0.0, {}}, {});
  const int planted = support::inflow_cell(mesh);
  REQUIRE(planted >= 0);
  rans::DualTimeOptions o;
  o.time_step = 0.01;
  o.sub_iterations = 2;
  o.upstream_check_distance = 0.2;
  rans::DualTimeIntegrator integrator(disc, o);  // the region selected at the mesh's first place
  integrator.enable_moving_mesh(mesh);
  double x_min = 1e300, x_max = -1e300;
  for (int f = mesh.interior_face_count(); f < mesh.face_count(); ++f) {
    if (mesh.patches()[mesh.face_patch()[f]].kind != rans::PatchKind::wall) continue;
    x_min = std::min(x_min, mesh.face_x()[f]);
    x_max = std::max(x_max, mesh.face_x()[f]);
  }
  const double xc = 0.5 * (x_min + x_max);
  std::vector<double> x = mesh.node_x(), y = mesh.node_y();
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = 2.0 * xc - x[i];
    y[i] = -y[i];
  }
  mesh.move_nodes(x, y);
  REQUIRE(mesh.cell_x()[planted] > x_max);  // behind the plate now
  rans::FlowState start = disc.uniform_state();
  rans::Primitive w = disc.freestream();
  w.rho = 1.4;
  start.set(planted, disc.gas().conserved(w));
  integrator.start(start);
  integrator.move_mesh(x, y);  // held there
  const rans::StepReport report = integrator.step();
  INFO(report.message);
  CHECK(report.admissible);
}

TEST_CASE("A step with a density change far ahead of the walls fails, against the far field") {
  // DualTimeOptions::upstream_check_distance (as the steady solver's check): one cell of the
  // flat plate's inflow region, 0.25 plate lengths ahead of the wall, 40 % denser than the far
  // field; a far field imposed at another density (a descent's atmosphere) is the reference.
  const rans::Mesh mesh = support::small_flat_plate_mesh();
  rans::Discretisation disc(mesh, {0.5, 0.0, {}}, {});
  const int planted = support::inflow_cell(mesh);
  REQUIRE(planted >= 0);
  auto state_at = [&](double far_rho, double cell_rho) {
    rans::Primitive w = disc.freestream();
    w.rho = far_rho;
    rans::FlowState s = disc.uniform_state();
    for (int c = 0; c < mesh.cell_count(); ++c) s.set(c, disc.gas().conserved(w));
    w.rho = cell_rho;
    s.set(planted, disc.gas().conserved(w));
    return s;
  };
  rans::DualTimeOptions o;
  o.time_step = 0.01;
  o.sub_iterations = 2;
  o.upstream_check_distance = 0.2;
  {
    rans::DualTimeIntegrator integrator(disc, o);
    const rans::FlowState start = state_at(1.0, 1.4);
    integrator.start(start);
    const rans::StepReport report = integrator.step();
    INFO(report.message);
    CHECK_FALSE(report.admissible);
    CHECK(report.message.find("step 1: cell " + std::to_string(planted)) == 0);
    CHECK(report.message.find("has density 1.") != std::string::npos);
    CHECK(integrator.steps() == 0);  // the last completed step stays
    CHECK(integrator.state().q[0][planted] == start.q[0][planted]);
  }
  // The same cell at the imposed far field's density passes, and without the check anything.
  rans::Primitive far = disc.freestream();
  far.rho = 1.4;
  disc.set_farfield_state([far](double, double) { return far; });
  for (const double distance : {0.2, 0.0}) {
    o.upstream_check_distance = distance;
    rans::DualTimeIntegrator integrator(disc, o);
    integrator.start(state_at(1.4, distance > 0.0 ? 1.4 : 2.0));
    const rans::StepReport report = integrator.step();
    INFO("distance " << distance << ": " << report.message);
    CHECK(report.admissible);
  }
  // Nor in a supersonic free stream (a descent's bow shock moves upstream as it slows).
  rans::Discretisation supersonic(mesh, {2.0, 0.0, {}}, {});
  o.upstream_check_distance = 0.2;
  rans::DualTimeIntegrator integrator(supersonic, o);
  rans::FlowState start = supersonic.uniform_state();
  rans::Primitive w = supersonic.freestream();
  w.rho *= 1.4;
  start.set(planted, supersonic.gas().conserved(w));
  integrator.start(start);
  const rans::StepReport report = integrator.step();
  INFO(report.message);
  CHECK(report.admissible);
}
