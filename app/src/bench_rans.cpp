// `pararom bench rans`: cost of the implicit flow solver per cell and nonlinear iteration.

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <malloc.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <string>
#include <vector>

#include "app/commands.hpp"
#include "rans/canopy_mesh.hpp"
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

rans::Mesh ramp_mesh(const BenchRansOptions& o) {
  rans::RampGeometry geometry;
  geometry.nx = o.nx;
  geometry.ny = o.ny;
  return rans::compression_ramp_mesh(geometry);
}

// The medium canopy mesh of `pararom mesh` (defaults: Re_D 2e6, y+ 1), written to a scratch file.
rans::Mesh canopy_mesh() {
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / "pararom-bench-canopy.msh";
  rans::Mesh mesh = rans::generate_canopy_mesh(rans::CanopyMeshOptions{}, file);
  std::error_code ignored;
  std::filesystem::remove(file, ignored);
  return mesh;
}

// What this machine gives a perfectly parallel loop on `threads` threads against one: a
// compute-bound one (a division per element, no memory traffic) and a memory stream (a triad over
// three 64 MB arrays). The solver's speed-up is bounded by these, not by 2.0, on a shared VM.
// And the one-thread stream's bandwidth: this shared VM's speed drifts by 1.5x over hours, and
// the solver is mostly memory-bound, so rounds are comparable only with it.
struct MachineScaling {
  double compute = 0.0, stream = 0.0, stream_gb_s = 0.0;
};

MachineScaling machine_scaling(int threads) {
  const auto seconds = [](auto&& work) {
    double best = 1e30;
    for (int repeat = 0; repeat < 3; ++repeat) {
      const auto start = std::chrono::steady_clock::now();
      work();
      best = std::min(
          best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    return best;
  };
  const long n = 8'000'000;
  std::vector<double> a(n, 1.0), b(n, 2.0), c(n, 3.0);
  volatile double sink = 0.0;
  const auto compute = [&](int t) {
    double s = 0.0;
#pragma omp parallel for num_threads(t) reduction(+ : s)
    for (long i = 0; i < 50'000'000; ++i) s += 1.0 / (1.0 + static_cast<double>(i % 1000));
    sink = sink + s;
  };
  const auto stream = [&](int t) {
    for (int sweep = 0; sweep < 10; ++sweep) {
#pragma omp parallel for num_threads(t)
      for (long i = 0; i < n; ++i) a[i] = b[i] + 1.0001 * c[i];
    }
  };
  MachineScaling s;
  const double one_stream = seconds([&] { stream(1); });
  s.stream_gb_s = 10.0 * 3.0 * static_cast<double>(n) * sizeof(double) / one_stream / 1e9;
  if (threads > 1) {
    s.compute = seconds([&] { compute(1); }) / seconds([&] { compute(threads); });
    s.stream = one_stream / seconds([&] { stream(threads); });
  }
  return s;
}

// The linear solver, preconditioner and CFL ceiling of the command line.
void set_solver_options(const BenchRansOptions& o, rans::SteadyOptions& options) {
  options.linear.relative_tolerance = o.linear_tolerance;
  options.linear.max_iterations = o.linear_iterations;
  options.linear.restart = o.restart;
  options.cfl_max = o.cfl_max;
  options.cfl_cut_on_growth = o.cfl_cut_on_growth;
  options.coarse_correction = o.coarse_levels > 0;
  options.coarse.levels = o.coarse_levels;
  options.coarse.coarse_cycles = o.coarse_cycles;
}

}  // namespace

int run_bench_rans(const BenchRansOptions& o, std::ostream& out) {
#ifdef _OPENMP
  if (o.threads > 0) omp_set_num_threads(o.threads);
  const int threads = omp_get_max_threads();
#else
  const int threads = 1;
#endif
  const bool canopy = o.flow == "canopy";
  rans::Mesh mesh = canopy ? canopy_mesh() : ramp_mesh(o);
  // The memory per cell counts the mesh and the solver, not gmsh's transient peak while meshing:
  // reset the high-water mark (Linux: "5" to clear_refs) once the mesh is built.
  // The solver's memory is what the high-water mark rises above the resident size once the mesh
  // is built and the memory gmsh freed is handed back (malloc_trim), plus the mesh's own arrays.
  malloc_trim(0);
  std::ofstream("/proc/self/clear_refs") << "5";
  const double rss_mesh_kb = status_kb("VmRSS");
  rans::FreestreamConditions conditions;
  conditions.mach = 2.0;
  if (o.laminar) {
    conditions.model = rans::FlowModel::laminar;
    conditions.reynolds = 1e5;
  }
  if (canopy) {
    conditions.mach = 0.3;
    conditions.model = rans::FlowModel::spalart_allmaras;
    conditions.reynolds = 2e6;  // on D = 1 mesh unit
  }
  rans::SpatialOptions spatial;
  spatial.roe_jacobian = !o.rusanov;
  if (o.vertex_gradients) spatial.gradient_stencil = rans::GradientStencil::vertices;
  const rans::MeshStatistics stats = mesh.statistics();
  fmt::print(out,
             "pararom bench rans: {}, {} cells ({} triangles, {} quadrilaterals), {} thread(s); "
             "second order ({} gradients), {} implicit operator, {} GMRES to {:g} (at most {} per "
             "iteration, restart {})\n",
             canopy
                 ? "RANS SA, M 0.3, Re_D 2e6, medium canopy mesh"
                 : fmt::format("{} flow, M 2 over a 10 deg ramp", o.laminar ? "laminar" : "Euler"),
             mesh.cell_count(), stats.triangles, stats.quadrilaterals, threads,
             o.vertex_gradients ? "node-neighbour" : "face-neighbour",
             o.rusanov ? "Rusanov-type" : "Roe-matrix",
             o.coarse_levels > 0
                 ? fmt::format("multilevel-preconditioned (block ILU(0) and {} coarse levels, {} "
                               "cycle{} on the first)",
                               o.coarse_levels, o.coarse_cycles, o.coarse_cycles > 1 ? "s" : "")
                 : std::string("block-ILU(0)-preconditioned"),
             o.linear_tolerance, o.linear_iterations, o.restart);

  std::vector<double> per_cell_us;
  rans::SteadySummary summary;
  for (int repeat = 0; repeat < o.repeats; ++repeat) {
    rans::Discretisation disc(mesh, conditions, spatial);
    rans::FlowState state = disc.uniform_state();
    rans::SteadyOptions options;
    options.max_iterations = o.iterations;
    // Shock flows: freeze the limiter once the residual stalls (as the wedge test does).
    options.freeze_limiter_on_stall = canopy ? 0 : 10;
    options.residual_drop_orders = 15.0;
    set_solver_options(o, options);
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
      "  peak memory {:.0f} bytes per cell: the solver's {:.0f} (resident high-water mark above "
      "the size once the mesh was built) and the mesh's arrays {:.0f}\n",
      per_cell_us[per_cell_us.size() / 2], o.repeats, per_cell_us.front(), per_cell_us.back(),
      t.residual_s * scale, t.jacobian_s * scale, t.factorise_s * scale, t.krylov_s * scale,
      t.update_s * scale, static_cast<double>(t.linear_iterations) / summary.iterations,
      summary.orders_dropped, summary.iterations,
      ((peak_kb - rss_mesh_kb) * 1024.0 + static_cast<double>(mesh.memory_bytes())) /
          mesh.cell_count(),
      (peak_kb - rss_mesh_kb) * 1024.0 / mesh.cell_count(),
      static_cast<double>(mesh.memory_bytes()) / mesh.cell_count());

  if (!summary.coarse_rows.empty()) {
    std::string rows;
    for (int r : summary.coarse_rows) rows += (rows.empty() ? "" : " / ") + std::to_string(r);
    fmt::print(out, "  coarse levels of the preconditioner: {} rows\n", rows);
  }
  const MachineScaling m = machine_scaling(threads);
  fmt::print(out, "  this machine now: one thread streams {:.1f} GB/s (a triad)", m.stream_gb_s);
  if (threads > 1) {
    fmt::print(out,
               "; on {} threads a compute-bound loop is {:.2f}x, a memory stream {:.2f}x as "
               "fast as on one",
               threads, m.compute, m.stream);
  }
  fmt::print(out, "\n");
  if (o.skip_convergence) return 0;
  // Convergence: iterations and time to a 3-order drop from the uniform start.
  rans::Discretisation disc(mesh, conditions, spatial);
  rans::FlowState state = disc.uniform_state();
  rans::SteadyOptions options;
  options.max_iterations = canopy ? 1000 : 2000;
  options.freeze_limiter_on_stall = canopy ? 0 : 10;
  options.residual_drop_orders = 3.0;
  set_solver_options(o, options);
  const auto start = std::chrono::steady_clock::now();
  const auto history = [&](const rans::IterationReport& r) {
    if (o.history_every > 0 && r.iteration % o.history_every == 0) {
      fmt::print(out,
                 "    iteration {:5d}  density residual {:.3e}  turbulence residual {:.3e}  CFL "
                 "{:8.1f}  GMRES {:2d} to {:.2e}\n",
                 r.iteration, r.residual_rms, r.turbulence_residual_rms, r.cfl, r.linear_iterations,
                 r.linear_residual);
    }
  };
  const auto drop = rans::solve_steady(disc, state, options, history);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // The cost per iteration over the whole drop too: the Krylov counts of the first iterations
  // above depend on the path (on two threads, whose ILU is ordered by partition, they differ
  // from one thread's), and the drop's runs end at the same residual.
  fmt::print(
      out,
      "  3-order residual drop: {} after {} iterations, {:.2f} s ({:.3f} us per cell per "
      "iteration, {:.1f} GMRES iterations per iteration)\n",
      rans::to_string(drop.status), drop.iterations, seconds,
      seconds * 1e6 / (static_cast<double>(mesh.cell_count()) * std::max(drop.iterations, 1)),
      static_cast<double>(drop.timing.linear_iterations) / std::max(drop.iterations, 1));
  return 0;
}

}  // namespace app
