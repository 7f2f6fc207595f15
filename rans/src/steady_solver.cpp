#include "rans/steady_solver.hpp"

#include "admissibility.hpp"
#include "rans/upstream_check.hpp"
#include "turbulence_update.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

namespace rans {
namespace {

using Clock = std::chrono::steady_clock;

/// Adds the seconds since `start` to `total` and restarts `start`.
void lap(Clock::time_point& start, double& total) {
  const auto now = Clock::now();
  total += std::chrono::duration<double>(now - start).count();
  start = now;
}

}  // namespace

std::optional<std::string> SteadyOptions::validate() const {
  if (!(cfl_start > 0.0)) return "cfl_start must be > 0";
  if (!(cfl_max >= cfl_start)) return "cfl_max must be >= cfl_start";
  if (!(cfl_growth >= 1.0)) return "cfl_growth must be >= 1";
  if (!(cfl_cut_on_growth == 0.0 || cfl_cut_on_growth > 1.0)) {
    return "cfl_cut_on_growth must be 0 (off) or > 1";
  }
  if (max_iterations < 1) return "max_iterations must be >= 1";
  if (!(residual_drop_orders > 0.0)) return "residual_drop_orders must be > 0";
  if (linear.restart < 1 || linear.max_iterations < 1) return "linear iterations must be >= 1";
  if (!(max_relative_change > 0.0)) return "max_relative_change must be > 0";
  if (max_cfl_reductions < 0) return "max_cfl_reductions must be >= 0";
  if (freeze_limiter_on_stall < 0) return "freeze_limiter_on_stall must be >= 0";
  if (first_order_iterations < 0) return "first_order_iterations must be >= 0";
  if (!(upstream_check_distance >= 0.0)) return "upstream_check_distance must be >= 0";
  if (coarse_correction && (coarse.levels < 1 || coarse.coarse_cycles < 1)) {
    return "the multilevel preconditioner needs coarse levels >= 1 and cycles >= 1";
  }
  return std::nullopt;
}

std::string to_string(SolveStatus status) {
  switch (status) {
    case SolveStatus::converged:
      return "converged";
    case SolveStatus::max_iterations:
      return "max_iterations";
    case SolveStatus::diverged:
      return "diverged";
  }
  return "diverged";
}

SteadySummary solve_steady(Discretisation& disc, FlowState& state, const SteadyOptions& options,
                           const std::function<void(const IterationReport&)>& progress) {
  if (auto p = options.validate()) throw std::invalid_argument(*p);
  SteadySummary summary;
  const Mesh& mesh = disc.mesh();
  const int n = mesh.cell_count();
  BlockMatrix matrix = disc.make_matrix();
  BlockIlu0 ilu;
  CoarseCorrection two_level(options.coarse);
  Gmres krylov;
  const bool turbulent = disc.turbulent();
  std::optional<TurbulenceUpdate> turbulence;
  if (turbulent) turbulence.emplace(disc);
  double turbulence_peak = 0.0;
  FlowState trial;
  BlockVector r, dq, dt;
  std::vector<double> wave_sums;
  double cfl = options.cfl_start;
  const UpstreamCheck upstream(disc, options.upstream_check_distance);
  double peak_rms = 0.0;
  double lowest_rms = std::numeric_limits<double>::infinity();
  int lowest_at = 0;
  double previous_rms = 0.0, previous_turbulence_rms = 0.0;  // 0: no previous iteration
  disc.freeze_limiter(false);
  const bool second_order = disc.second_order();
  // The discretisation leaves with the order it came with, whenever the march stops.
  struct RestoreOrder {
    Discretisation& disc;
    bool second_order;
    ~RestoreOrder() {
      if (disc.second_order() != second_order) disc.set_second_order(second_order);
    }
  } restore{disc, second_order};
  if (options.first_order_iterations > 0) disc.set_second_order(false);

  SolverTiming& timing = summary.timing;
  for (int it = 1; it <= options.max_iterations; ++it) {
    if (second_order && it == options.first_order_iterations + 1 && !disc.second_order()) {
      // The second-order residual is a new problem: its drop counts from here.
      disc.set_second_order(true);
      peak_rms = 0.0;
      turbulence_peak = 0.0;
      lowest_rms = std::numeric_limits<double>::infinity();
      previous_rms = previous_turbulence_rms = 0.0;
    }
    auto clock = Clock::now();
    disc.residual(state, r);
    lap(clock, timing.residual_s);
    const double rms = residual_rms(r, mesh, 4);
    if (!std::isfinite(rms)) {
      summary.status = SolveStatus::diverged;
      const int c = first_non_finite(r, 4);
      summary.message = "non-finite residual at iteration " + std::to_string(it) +
                        (c >= 0 ? " in " + cell_position(mesh, c) : std::string());
      break;
    }
    // Orders count from the largest residual so far: a start from uniform flow has a small
    // first residual that grows as the boundaries make themselves felt.
    peak_rms = std::max(peak_rms, rms);
    summary.iterations = it;
    summary.orders_dropped = rms > 0.0 ? std::log10(peak_rms / rms) : 0.0;
    const bool exact = r.squaredNorm() == 0.0;  // a steady state to the last bit
    double turbulence_rms = 0.0;
    if (turbulent) {
      turbulence_rms = residual_rms(disc.turbulence_residual(), mesh, 1);
      if (!std::isfinite(turbulence_rms)) {
        summary.status = SolveStatus::diverged;
        const int c = first_non_finite(disc.turbulence_residual(), 1);
        summary.message = "non-finite turbulence residual at iteration " + std::to_string(it) +
                          (c >= 0 ? " in " + cell_position(mesh, c) : std::string());
        break;
      }
      turbulence_peak = std::max(turbulence_peak, turbulence_rms);
      // The model's residual starts near zero in a uniform flow: its drop counts from its peak.
      if (turbulence_rms > 0.0) {
        summary.orders_dropped =
            std::min(summary.orders_dropped, std::log10(turbulence_peak / turbulence_rms));
      }
    }
    if (exact || summary.orders_dropped >= options.residual_drop_orders) {
      summary.status = SolveStatus::converged;
      summary.history.push_back({it, rms, cfl, 0, 0.0, turbulence_rms});
      if (progress) progress(summary.history.back());
      break;
    }
    if (rms < lowest_rms) {
      lowest_rms = rms;
      lowest_at = it;
    }
    const bool stalled = options.freeze_limiter_on_stall > 0 && summary.orders_dropped >= 1.0 &&
                         it - lowest_at >= options.freeze_limiter_on_stall;
    if ((options.freeze_limiter_after_orders > 0.0 &&
         summary.orders_dropped >= options.freeze_limiter_after_orders) ||
        stalled) {
      if (!disc.limiter_frozen()) summary.limiter_frozen_at = it;
      disc.freeze_limiter(true);
    }

    // A residual that grows fast at this CFL: halve it before the growth compounds.
    if (options.cfl_cut_on_growth > 0.0 &&
        ((previous_rms > 0.0 && rms > options.cfl_cut_on_growth * previous_rms) ||
         (previous_turbulence_rms > 0.0 &&
          turbulence_rms > options.cfl_cut_on_growth * previous_turbulence_rms))) {
      cfl = std::max(0.5 * cfl, std::min(cfl, options.cfl_start));
    }
    previous_rms = rms;
    previous_turbulence_rms = turbulence_rms;
    r *= -1.0;  // the right-hand side from here on
    disc.jacobian(state, matrix, &wave_sums);
    lap(clock, timing.jacobian_s);
    // Update with the largest CFL (up to the ramp) that keeps every cell admissible.
    GmresSummary linear;
    double cfl_in_matrix = 0.0;  // the pseudo-time term currently on the diagonal
    for (int attempt = 0;; ++attempt) {
      BlockMatrix& lhs = matrix;
#pragma omp parallel for schedule(static)
      for (int c = 0; c < n; ++c) {
        // area / dtau with dtau = CFL area / sum(lambda length).
        const double add =
            wave_sums[c] / cfl - (cfl_in_matrix > 0.0 ? wave_sums[c] / cfl_in_matrix : 0.0);
        lhs.block(lhs.diagonal(c)).diagonal().array() += static_cast<float>(add);
      }
      cfl_in_matrix = cfl;
      const bool factorised = ilu.factorise(lhs);
      const bool coarse_factorised =
          factorised && (!options.coarse_correction || two_level.factorise(lhs));
      lap(clock, timing.factorise_s);
      if (!factorised) {
        summary.status = SolveStatus::diverged;
        summary.message = "diverged at iteration " + std::to_string(it) + ": " +
                          cell_position(mesh, ilu.singular_row()) +
                          " has a singular implicit operator (pivot block of the ILU)";
        return summary;
      }
      if (!coarse_factorised) {
        summary.status = SolveStatus::diverged;
        const int cell = two_level.singular_row();
        summary.message = "diverged at iteration " + std::to_string(it) +
                          ": a coarse operator of the multilevel preconditioner is singular" +
                          (cell >= 0 ? ", in the aggregate of " + cell_position(mesh, cell) +
                                           " (its implicit operator's largest block there)"
                                     : std::string()) +
                          "; a state blowing up far from the walls points at the gradient stencil "
                          "(gradient_stencil = \"vertices\"), one near them at the preconditioner "
                          "(preconditioner = \"ilu\")";
        return summary;
      }
      linear = krylov.solve([&](ConstVectorRef x, VectorRef y) { lhs.multiply(x, y); },
                            [&](ConstVectorRef x, VectorRef y) {
                              if (options.coarse_correction) {
                                two_level.apply(lhs, ilu, x, y);
                              } else {
                                ilu.solve(x, y);
                              }
                            },
                            r, dq, options.linear);
      lap(clock, timing.krylov_s);
      timing.linear_iterations += linear.iterations;
      trial = state;
      add_relaxed_update(trial, dq, disc.gas(), options.max_relative_change);
      if (turbulent) {
        const bool solved = turbulence->solve(
            disc, [&](int c) { return wave_sums[c] / cfl; }, disc.turbulence_residual(), dt, krylov,
            options.linear, ilu);
        if (!solved) {
          summary.status = SolveStatus::diverged;
          summary.message = "singular turbulence operator at iteration " + std::to_string(it);
          return summary;
        }
#pragma omp parallel for schedule(static)
        for (int c = 0; c < n; ++c) trial.turbulence[c] += dt(c);
      }
      const int bad = first_inadmissible(trial, disc.gas());
      lap(clock, timing.update_s);
      if (bad < 0) break;
      cfl *= 0.1;
      // Cut after cut across iterations, the CFL can sink until the updates do nothing: a run
      // that cannot take a step of a thousandth of its starting CFL has diverged too.
      if (attempt >= options.max_cfl_reductions || cfl < 1e-3 * options.cfl_start) {
        summary.status = SolveStatus::diverged;
        summary.message = "diverged at iteration " + std::to_string(it) + ": " +
                          cell_position(mesh, bad) +
                          " would get a non-positive density or pressure" +
                          (cfl < 1e-3 * options.cfl_start ? " even at CFL " + std::to_string(cfl)
                                                          : std::string());
        return summary;
      }
    }
    if (options.coarse_correction && summary.coarse_rows.empty()) {
      summary.coarse_rows = two_level.level_rows();
    }
    if (const auto departure = upstream.first_departure(trial, disc); departure.cell >= 0) {
      // The state keeps the previous iteration's values, where the mode was smaller.
      summary.status = SolveStatus::diverged;
      summary.message = "diverged at iteration " + std::to_string(it) + ": " +
                        cell_position(mesh, departure.cell) + ", ahead of the walls, " +
                        departure.what;
      return summary;
    }
    std::swap(state, trial);
    summary.history.push_back(
        {it, rms, cfl, linear.iterations, linear.relative_residual, turbulence_rms});
    if (progress) progress(summary.history.back());
    cfl = std::min(cfl * options.cfl_growth, options.cfl_max);
  }
  return summary;
}

}  // namespace rans
