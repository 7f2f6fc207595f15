// `pararom bench coupled`: wall time per physical step of the coupled RANS/Newmark solver
// against the fixed-mesh dual-time solver on the medium canopy mesh, and the overhead.

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/commands.hpp"
#include "coupling/body_flow.hpp"
#include "coupling/free_pitch.hpp"
#include "dynamics/motion_profile.hpp"
#include "rans/canopy_mesh.hpp"
#include "rans/steady_solver.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace app {

int run_bench_coupled(int steps, int repeats, int threads_wanted, const std::string& inner,
                      std::ostream& out) {
#ifdef _OPENMP
  if (threads_wanted > 0) omp_set_num_threads(threads_wanted);
  const int threads = omp_get_max_threads();
#else
  const int threads = 1;
#endif
  const auto file = std::filesystem::temp_directory_path() / "pararom-bench-coupled.msh";
  const rans::Mesh built = rans::generate_canopy_mesh(rans::CanopyMeshOptions{}, file);
  std::error_code ignored;
  std::filesystem::remove(file, ignored);
  rans::FreestreamConditions conditions;
  conditions.mach = 0.3;
  conditions.model = rans::FlowModel::spalart_allmaras;
  conditions.reynolds = 2e6;
  // The start: 300 pseudo-time iterations from the free stream (enough for a realistic state).
  rans::FlowState start;
  {
    rans::Discretisation disc(built, conditions, {});
    start = disc.uniform_state();
    rans::SteadyOptions options;
    options.max_iterations = 300;
    options.residual_drop_orders = 15.0;
    rans::solve_steady(disc, start, options);
  }
  // Dual time as in the canopy cases, every step running all 10 sub-iterations so that the
  // variants do the same flow work.
  rans::DualTimeOptions dual;
  dual.time_step = 0.1 / conditions.mach;  // dt U / D = 0.1
  dual.sub_iterations = 10;
  dual.sub_iteration_drop_orders = 100.0;
  const auto solver = rans::inner_solver_from_string(inner);
  if (!solver) {
    throw std::invalid_argument("--inner: expected defect-correction or newton-krylov, not '" +
                                inner + "'");
  }
  dual.inner = *solver;
  if (dual.inner == rans::InnerSolver::newton_krylov) {
    // The settings under which Newton-Krylov converges the canopy's steps (docs/flow-solver.md).
    dual.cfl = 1e4;
    dual.limiter_updates = 2;
  }
  fmt::print(out,
             "pararom bench coupled: RANS SA, M 0.3, Re_D 2e6, medium canopy mesh, {} cells, {} "
             "thread(s); {} steps of dt U/D = 0.1 with 10 sub-iterations per variant and repeat "
             "({}, pseudo-time CFL {:g})\n",
             built.cell_count(), threads, steps, rans::to_string(dual.inner), dual.cfl);
  // "ALE at rest" runs the moving-mesh machinery (grid fluxes, geometry updates every step) with
  // the body held still: the same flow work as the fixed mesh, so the difference is the ALE
  // bookkeeping alone; the moving variants also change the flow and with it the Krylov counts.
  enum Variant { fixed, at_rest, coupled_at_rest, forced, coupled, variants };
  const char* names[] = {"fixed mesh (no motion)", "ALE, body at rest (moved every step)",
                         "strong coupling, at rest (every sub-it.)", "forced pitch (ALE)",
                         "free pitch, strong coupling (ALE + Newmark)"};
  std::vector<double> seconds[variants];
  std::vector<double> krylov(variants, 0.0), drops(variants, 0.0);
  const auto record = [&](int v, const rans::StepReport& report) {
    krylov[v] += report.linear_iterations;
    drops[v] += report.drop();
  };
  dynamics::MotionProfile motion;
  motion.amplitude_rad = 5.0 * M_PI / 180.0;
  motion.reduced_frequency = 0.15;
  for (int r = 0; r < repeats; ++r) {
    for (int v = 0; v < variants; ++v) {  // alternating, so drifts of the machine cancel
      rans::Mesh mesh = built;
      rans::Discretisation disc(mesh, conditions, {});
      double elapsed = 0.0;
      if (v == fixed) {
        rans::DualTimeIntegrator integrator(disc, dual);
        integrator.start(start);
        const auto t0 = std::chrono::steady_clock::now();
        for (int i = 0; i < steps; ++i) record(v, integrator.step());
        elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      } else {
        coupling::BodyFrame frame;
        frame.pivot_x = -0.53;
        coupling::BodyFlow flow(mesh, disc, dual, frame);
        flow.start(start, {});
        if (v == forced || v == at_rest) {
          const double amplitude = v == forced ? 1.0 : 0.0;
          const auto t0 = std::chrono::steady_clock::now();
          for (int i = 1; i <= steps; ++i) {
            record(v, flow.step_to({amplitude * motion.at(0.1 * i).theta}));
          }
          elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        } else {
          // At rest: no aerodynamic forcing and no initial rate, so theta stays 0 while the
          // mesh is still moved before every sub-iteration.
          const bool rest = v == coupled_at_rest;
          coupling::FreePitch pitch(flow, coupling::equation5(0.0, 0.0225, rest ? 0.0 : 1.0),
                                    coupling::Coupling::strong, 0.1);
          pitch.start(0.0, rest ? 0.0 : 0.15 * motion.amplitude_rad);
          const auto t0 = std::chrono::steady_clock::now();
          for (int i = 0; i < steps; ++i) record(v, pitch.step().flow);
          elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        }
      }
      seconds[v].push_back(elapsed / steps);
    }
  }
  std::vector<double> median(variants);
  for (int v = 0; v < variants; ++v) {
    std::vector<double> s = seconds[v];
    std::sort(s.begin(), s.end());
    median[v] = s[s.size() / 2];
  }
  for (int v = 0; v < variants; ++v) {
    std::vector<double> ratios;
    for (int r = 0; r < repeats; ++r) ratios.push_back(seconds[v][r] / seconds[fixed][r]);
    std::sort(ratios.begin(), ratios.end());
    fmt::print(out,
               "  {:<44} {:.3f} s per step (median of {}), {:.2f} us per cell per sub-iteration, "
               "{:.1f} GMRES iterations per sub-iteration, R* {:.2f} decades per step (mean); "
               "{:+.1f} % over the fixed mesh (median of the per-repeat ratios)\n",
               names[v], median[v], repeats, median[v] * 1e6 / (built.cell_count() * 10.0),
               krylov[v] / (10.0 * steps * repeats), drops[v] / (steps * repeats),
               (ratios[ratios.size() / 2] - 1.0) * 100.0);
  }
  return 0;
}

}  // namespace app
