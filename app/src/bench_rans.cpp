// `pararom bench rans`: cost of the implicit flow solver per cell and nonlinear iteration.

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <ostream>
#include <string>
#include <vector>

#include "app/commands.hpp"
#include "rans/steady_solver.hpp"
#include "rans/structured_meshes.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace app {
namespace {

/// A field of /proc/self/status in kB (VmRSS, VmHWM), or 0 where there is none.
double status_kb(const std::string& key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key + ":", 0) == 0) return std::stod(line.substr(key.size() + 1));
  }
  return 0.0;
}

}  // namespace

int run_bench_rans(const BenchRansOptions& o, std::ostream& out) {
#ifdef _OPENMP
  if (o.threads > 0) omp_set_num_threads(o.threads);
  const int threads = omp_get_max_threads();
#else
  const int threads = 1;
#endif
  const double rss_before_kb = status_kb("VmRSS");
  rans::RampGeometry geometry;
  geometry.nx = o.nx;
  geometry.ny = o.ny;
  const rans::Mesh mesh = rans::compression_ramp_mesh(geometry);
  rans::FreestreamConditions conditions;
  conditions.mach = 2.0;
  if (o.laminar) {
    conditions.model = rans::FlowModel::laminar;
    conditions.reynolds = 1e5;
  }
  fmt::print(out,
             "pararom bench rans: {} flow, M 2 over a 10 deg ramp, {} quadrilaterals, {} "
             "thread(s); second order, block-ILU(0) GMRES to {:g} (at most {} per iteration)\n",
             o.laminar ? "laminar" : "Euler", mesh.cell_count(), threads, o.linear_tolerance, 60);

  std::vector<double> per_cell_us;
  rans::SteadySummary summary;
  for (int repeat = 0; repeat < o.repeats; ++repeat) {
    rans::Discretisation disc(mesh, conditions, {});
    rans::FlowState state = disc.uniform_state();
    rans::SteadyOptions options;
    options.max_iterations = o.iterations;
    options.residual_drop_orders = 15.0;
    options.linear.relative_tolerance = o.linear_tolerance;
    const auto start = std::chrono::steady_clock::now();
    summary = rans::solve_steady(disc, state, options);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    per_cell_us.push_back(seconds * 1e6 /
                          (static_cast<double>(mesh.cell_count()) * summary.iterations));
  }
  std::sort(per_cell_us.begin(), per_cell_us.end());
  const double peak_kb = status_kb("VmHWM");
  const auto& t = summary.timing;
  const double scale = 1e6 / (static_cast<double>(mesh.cell_count()) * summary.iterations);
  fmt::print(
      out,
      "  {:.3f} us per cell per nonlinear iteration (median of {}; min {:.3f}, max {:.3f})\n"
      "    residual {:.3f}  jacobian {:.3f}  ILU factorisation {:.3f}  GMRES {:.3f}  update "
      "{:.3f} (us per cell per iteration, last repeat)\n"
      "    {:.1f} GMRES iterations per nonlinear iteration; residual fell {:.2f} orders in {} "
      "iterations\n"
      "  peak memory {:.0f} bytes per cell (resident high-water mark above the start)\n",
      per_cell_us[per_cell_us.size() / 2], o.repeats, per_cell_us.front(), per_cell_us.back(),
      t.residual_s * scale, t.jacobian_s * scale, t.factorise_s * scale, t.krylov_s * scale,
      t.update_s * scale, static_cast<double>(t.linear_iterations) / summary.iterations,
      summary.orders_dropped, summary.iterations,
      (peak_kb - rss_before_kb) * 1024.0 / mesh.cell_count());

  // Convergence: iterations and time to a 3-order drop from the uniform start.
  rans::Discretisation disc(mesh, conditions, {});
  rans::FlowState state = disc.uniform_state();
  rans::SteadyOptions options;
  options.max_iterations = 2000;
  options.residual_drop_orders = 3.0;
  options.linear.relative_tolerance = o.linear_tolerance;
  const auto start = std::chrono::steady_clock::now();
  const auto drop = rans::solve_steady(disc, state, options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  fmt::print(out, "  3-order residual drop: {} after {} iterations, {:.2f} s\n",
             rans::to_string(drop.status), drop.iterations, seconds);
  return 0;
}

}  // namespace app
