#pragma once
// Newmark-beta integration of M q'' + C q' + K q = f(t, q, q') for a few degrees of freedom:
// the paper's integrator for Eq. (1). The force may depend on the new state (aerodynamic loads
// that move with the body); each step iterates on it, and predict()/accept() expose one such
// iteration to a driver that computes the force itself (the RANS coupling's sub-iterations).

#include <Eigen/Core>
#include <Eigen/LU>
#include <functional>
#include <optional>
#include <string>

namespace dynamics {

struct NewmarkOptions {
  double beta = 0.25;       ///< average acceleration: unconditionally stable, no numerical damping
  double gamma = 0.5;       ///< > 0.5 adds numerical damping
  int max_iterations = 50;  ///< on a state-dependent force, per step
  double force_tolerance = 1e-12;  ///< relative change of the force that ends the iteration
  /// Empty when valid, otherwise the name of the bad field and why.
  std::optional<std::string> validate() const;
};

struct NewmarkState {
  double time_s = 0.0;
  Eigen::VectorXd q, v, a;  ///< displacement, velocity, acceleration
};

struct StepSummary {
  bool converged = false;
  int iterations = 0;
  double residual_norm = 0.0;  ///< last relative change of the force
};

class Newmark {
 public:
  using Force =
      std::function<Eigen::VectorXd(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v)>;

  /// M must be invertible; all three square and of one size.
  Newmark(Eigen::MatrixXd mass, Eigen::MatrixXd damping, Eigen::MatrixXd stiffness,
          NewmarkOptions options = {});

  /// Starts at (t0, q0, v0) with the acceleration that satisfies the equation for force f0.
  void initialize(double t0, const Eigen::VectorXd& q0, const Eigen::VectorXd& v0,
                  const Eigen::VectorXd& f0);
  /// The state at t + dt if the force there were f_next (the current state is unchanged).
  NewmarkState predict(double dt, const Eigen::VectorXd& f_next) const;
  /// Makes a predicted state the current one (also: restores a checkpoint's state exactly).
  void accept(const NewmarkState& next) { state_ = next; }
  /// One step with f evaluated at the new state, iterated to force_tolerance.
  StepSummary step(double dt, const Force& force);

  const NewmarkState& state() const { return state_; }
  const NewmarkOptions& options() const { return options_; }

 private:
  const Eigen::PartialPivLU<Eigen::MatrixXd>& effective_mass(double dt) const;

  Eigen::MatrixXd mass_, damping_, stiffness_;
  NewmarkOptions options_;
  NewmarkState state_;
  mutable double factored_dt_ = -1.0;
  mutable Eigen::PartialPivLU<Eigen::MatrixXd> factored_;
};

}  // namespace dynamics
