#include "rans/unsteady_solver.hpp"

#include "admissibility.hpp"
#include "turbulence_update.hpp"

#include <cmath>
#include <stdexcept>

namespace rans {

std::optional<std::string> DualTimeOptions::validate() const {
  if (!(time_step > 0.0) || !std::isfinite(time_step)) return "time_step must be > 0";
  if (sub_iterations < 1) return "sub_iterations must be >= 1";
  if (!(sub_iteration_drop_orders > 0.0)) return "sub_iteration_drop_orders must be > 0";
  if (!(cfl > 0.0)) return "cfl must be > 0";
  if (!(max_relative_change > 0.0)) return "max_relative_change must be > 0";
  return std::nullopt;
}

DualTimeIntegrator::DualTimeIntegrator(Discretisation& discretisation, DualTimeOptions options)
    : disc_(discretisation), options_(options), matrix_(discretisation.make_matrix()) {
  if (auto p = options_.validate()) throw std::invalid_argument(*p);
  if (disc_.turbulent()) turbulence_ = std::make_shared<TurbulenceUpdate>(disc_);
}

void DualTimeIntegrator::start(const FlowState& state, double t0) {
  current_ = state;
  previous_ = state;
  time_ = t0;
  steps_ = 0;
}

StepReport DualTimeIntegrator::step() {
  const Mesh& mesh = disc_.mesh();
  const int n = mesh.cell_count();
  const double dt = options_.time_step;
  // BDF2 weights a0 Q^(n+1) + a1 Q^n + a2 Q^(n-1); backward Euler on the first step.
  const bool first = steps_ == 0;
  const double a0 = first ? 1.0 : 1.5, a1 = first ? -1.0 : -2.0, a2 = first ? 0.0 : 0.5;
  StepReport report;
  report.step = steps_ + 1;
  report.time = time_ + dt;
  FlowState iterate = current_;
  for (int sub = 1; sub <= options_.sub_iterations; ++sub) {
    disc_.residual(iterate, residual_);
    double sum = 0.0;
    for (int c = 0; c < n; ++c) {
      const double area = mesh.cell_area()[c];
      for (int k = 0; k < kFlowVariables; ++k) {
        residual_(4 * c + k) +=
            area * (a0 * iterate.q[k][c] + a1 * current_.q[k][c] + a2 * previous_.q[k][c]) / dt;
      }
      const double v = residual_(4 * c) / area;
      sum += v * v;
    }
    const double rms = std::sqrt(sum / n);
    if (turbulence_) {
      turbulence_residual_ = disc_.turbulence_residual();
      for (int c = 0; c < n; ++c) {
        turbulence_residual_(c) += mesh.cell_area()[c] *
                                   (a0 * iterate.turbulence[c] + a1 * current_.turbulence[c] +
                                    a2 * previous_.turbulence[c]) /
                                   dt;
      }
    }
    if (sub == 1) report.initial_residual = rms;
    report.final_residual = rms;
    report.sub_iterations = sub - 1;
    if (!std::isfinite(rms)) {
      report.admissible = false;
      const int c = first_non_finite(residual_, 4);
      report.message = "non-finite residual in step " + std::to_string(report.step) +
                       (c >= 0 ? " in " + cell_position(mesh, c) : std::string());
      return report;
    }
    if (rms == 0.0 || (sub > 1 && std::log10(report.initial_residual / rms) >=
                                      options_.sub_iteration_drop_orders)) {
      break;
    }
    disc_.jacobian(iterate, matrix_);
    disc_.wave_speed_sums(iterate, wave_sums_);
    for (int c = 0; c < n; ++c) {
      const double diagonal = wave_sums_[c] / options_.cfl + a0 * mesh.cell_area()[c] / dt;
      matrix_.block(matrix_.diagonal(c)).diagonal().array() += static_cast<float>(diagonal);
    }
    if (!ilu_.factorise(matrix_)) {
      report.admissible = false;
      report.message = "singular implicit operator in step " + std::to_string(report.step);
      return report;
    }
    residual_ *= -1.0;  // the right-hand side
    krylov_.solve([&](ConstVectorRef x, VectorRef y) { matrix_.multiply(x, y); },
                  [&](ConstVectorRef x, VectorRef y) { ilu_.solve(x, y); }, residual_, dq_,
                  options_.linear);
    add_relaxed_update(iterate, dq_, disc_.gas(), options_.max_relative_change);
    if (turbulence_) {
      const bool solved = turbulence_->solve(
          disc_,
          [&](int c) { return wave_sums_[c] / options_.cfl + a0 * mesh.cell_area()[c] / dt; },
          turbulence_residual_, d_turbulence_, krylov_, options_.linear);
      if (!solved) {
        report.admissible = false;
        report.message = "singular turbulence operator in step " + std::to_string(report.step);
        return report;
      }
      for (int c = 0; c < n; ++c) iterate.turbulence[c] += d_turbulence_(c);
    }
    if (const int c = first_inadmissible(iterate, disc_.gas()); c >= 0) {
      report.admissible = false;
      report.message = "step " + std::to_string(report.step) + ", sub-iteration " +
                       std::to_string(sub) + ": " + cell_position(mesh, c) +
                       " would get a non-positive density or pressure";
      return report;  // the integrator keeps the last completed step
    }
    report.sub_iterations = sub;
  }
  previous_ = std::move(current_);
  current_ = std::move(iterate);
  time_ += dt;
  ++steps_;
  return report;
}

}  // namespace rans
