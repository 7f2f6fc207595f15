#include "dynamics/newmark.hpp"

#include <cmath>
#include <stdexcept>

namespace dynamics {

std::optional<std::string> NewmarkOptions::validate() const {
  if (!(gamma >= 0.5)) return "gamma must be >= 0.5 (below it the scheme is unstable)";
  // beta >= (gamma + 1/2)^2 / 4 is unconditionally stable; smaller beta is conditionally stable.
  if (!(beta >= 0.0 && beta <= 0.5)) return "beta must be in [0, 0.5]";
  if (max_iterations < 1) return "max_iterations must be >= 1";
  if (!(force_tolerance > 0.0)) return "force_tolerance must be > 0";
  return std::nullopt;
}

Newmark::Newmark(Eigen::MatrixXd mass, Eigen::MatrixXd damping, Eigen::MatrixXd stiffness,
                 NewmarkOptions options)
    : mass_(std::move(mass)),
      damping_(std::move(damping)),
      stiffness_(std::move(stiffness)),
      options_(options) {
  if (const auto problem = options_.validate()) throw std::invalid_argument(*problem);
  const auto n = mass_.rows();
  if (mass_.cols() != n || damping_.rows() != n || damping_.cols() != n || stiffness_.rows() != n ||
      stiffness_.cols() != n) {
    throw std::invalid_argument("Newmark: M, C and K must be square and of one size");
  }
}

void Newmark::initialize(double t0, const Eigen::VectorXd& q0, const Eigen::VectorXd& v0,
                         const Eigen::VectorXd& f0) {
  state_.time_s = t0;
  state_.q = q0;
  state_.v = v0;
  state_.a = mass_.partialPivLu().solve(f0 - damping_ * v0 - stiffness_ * q0);
}

const Eigen::PartialPivLU<Eigen::MatrixXd>& Newmark::effective_mass(double dt) const {
  if (dt != factored_dt_) {
    const double b = options_.beta, g = options_.gamma;
    factored_.compute(mass_ + g * dt * damping_ + b * dt * dt * stiffness_);
    factored_dt_ = dt;
  }
  return factored_;
}

NewmarkState Newmark::predict(double dt, const Eigen::VectorXd& f_next) const {
  const double b = options_.beta, g = options_.gamma;
  const NewmarkState& s = state_;
  // Predictors: the parts of q_{n+1} and v_{n+1} that do not depend on a_{n+1}.
  const Eigen::VectorXd q_star = s.q + dt * s.v + (0.5 - b) * dt * dt * s.a;
  const Eigen::VectorXd v_star = s.v + (1.0 - g) * dt * s.a;
  // (M + gamma dt C + beta dt^2 K) a_{n+1} = f_{n+1} - C v* - K q*.
  NewmarkState next;
  next.time_s = s.time_s + dt;
  next.a = effective_mass(dt).solve(f_next - damping_ * v_star - stiffness_ * q_star);
  next.q = q_star + b * dt * dt * next.a;
  next.v = v_star + g * dt * next.a;
  return next;
}

StepSummary Newmark::step(double dt, const Force& force) {
  StepSummary summary;
  // Start from the force at the explicit predictor; iterate force -> state -> force.
  const double b = options_.beta;
  const NewmarkState& s = state_;
  Eigen::VectorXd f =
      force(s.time_s + dt, s.q + dt * s.v + (0.5 - b) * dt * dt * s.a, s.v + dt * s.a);
  NewmarkState next;
  for (int it = 1; it <= options_.max_iterations; ++it) {
    next = predict(dt, f);
    const Eigen::VectorXd f_new = force(next.time_s, next.q, next.v);
    const double scale = std::max(f_new.norm(), 1e-300);
    summary.residual_norm = (f_new - f).norm() / scale;
    summary.iterations = it;
    f = f_new;
    if (summary.residual_norm <= options_.force_tolerance || f_new.norm() == 0.0) {
      summary.converged = true;
      break;
    }
  }
  next = predict(dt, f);
  accept(next);
  return summary;
}

}  // namespace dynamics
