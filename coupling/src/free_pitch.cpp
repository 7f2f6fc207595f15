#include "coupling/free_pitch.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace coupling {
namespace {

Eigen::MatrixXd diagonal(double theta, int size) {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(size, size);
  m(0, 0) = theta;
  return m;
}

}  // namespace

PitchEquation equation5(double a1, double a2, double a3) {
  PitchEquation e;
  e.damping = a1;
  e.stiffness = a2;
  e.forcing = [a3](double theta, const BodyLoads& loads) {
    return a3 * loads.c_n * std::cos(theta);
  };
  return e;
}

FreePitch::FreePitch(BodyFlow& flow, PitchEquation equation, Coupling coupling, double ds,
                     TranslationEquation translation, Relaxation relaxation)
    : flow_(flow),
      equation_(std::move(equation)),
      coupling_(coupling),
      relaxation_(relaxation),
      ds_(ds),
      translation_(translation),
      // theta alone, or theta and the mass centre's X, Y (no damping or stiffness on those).
      newmark_(Eigen::MatrixXd::Identity(translation.enabled ? 3 : 1, translation.enabled ? 3 : 1),
               diagonal(equation_.damping, translation.enabled ? 3 : 1),
               diagonal(equation_.stiffness, translation.enabled ? 3 : 1)) {
  if (!(ds > 0.0)) throw std::invalid_argument("free pitch: ds must be > 0");
  if (!equation_.forcing) throw std::invalid_argument("free pitch: the forcing is missing");
}

Eigen::VectorXd FreePitch::force(double theta, const BodyLoads& loads) const {
  Eigen::VectorXd f(translation_.enabled ? 3 : 1);
  f(0) = equation_.forcing(theta, loads);
  if (translation_.enabled) {
    f(1) = translation_.gravity + translation_.force_per_coefficient * loads.c_x;
    f(2) = translation_.force_per_coefficient * loads.c_y;
  }
  return f;
}

BodyPose FreePitch::pose_of(const dynamics::NewmarkState& n, const BodyLoads& loads) const {
  BodyPose p = base_pose_;
  p.theta_rad = n.q(0);
  if (translation_.enabled) {
    p.shift_x = base_pose_.shift_x + n.q(1);
    p.shift_y = base_pose_.shift_y + n.q(2);
  }
  if (equation_.breathing) p.scale = equation_.breathing(loads);
  return p;
}

PitchState FreePitch::pitch_state(const dynamics::NewmarkState& n) const {
  PitchState p;
  p.s = n.time_s;
  p.theta_rad = n.q(0);
  p.rate = n.v(0);
  p.acceleration = n.a(0);
  if (translation_.enabled) {
    p.x = n.q(1);
    p.y = n.q(2);
    p.x_rate = n.v(1);
    p.y_rate = n.v(2);
    p.x_acceleration = n.a(1);
    p.y_acceleration = n.a(2);
  }
  return p;
}

void FreePitch::start(double theta_rad, double rate, double s0) {
  base_pose_ = flow_.pose();
  loads_ = flow_.loads();
  const int n = translation_.enabled ? 3 : 1;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n), v = Eigen::VectorXd::Zero(n);
  q(0) = theta_rad;
  v(0) = rate;
  newmark_.initialize(s0, q, v, force(theta_rad, loads_));
  state_ = pitch_state(newmark_.state());
}

void FreePitch::restore(const PitchState& state, const BodyLoads& loads) {
  // The pose the flow was restored at holds the shift; the structure's X, Y are on top of the
  // start's shift, which is zero for runs started by pararom generate.
  base_pose_ = flow_.pose();
  if (translation_.enabled) {
    base_pose_.shift_x -= state.x;
    base_pose_.shift_y -= state.y;
  }
  loads_ = loads;
  const int n = translation_.enabled ? 3 : 1;
  dynamics::NewmarkState s;
  s.time_s = state.s;
  s.q = Eigen::VectorXd::Zero(n);
  s.v = Eigen::VectorXd::Zero(n);
  s.a = Eigen::VectorXd::Zero(n);
  s.q(0) = state.theta_rad;
  s.v(0) = state.rate;
  s.a(0) = state.acceleration;
  if (translation_.enabled) {
    s.q(1) = state.x;
    s.q(2) = state.y;
    s.v(1) = state.x_rate;
    s.v(2) = state.y_rate;
    s.a(1) = state.x_acceleration;
    s.a(2) = state.y_acceleration;
  }
  newmark_.accept(s);
  state_ = state;
}

dynamics::NewmarkState FreePitch::predict(const BodyLoads& loads, double theta_guess) const {
  // The force at the new level from the given loads; its theta dependence (cos theta) taken at
  // the guess, which the sub-iterations refine.
  return newmark_.predict(ds_, force(theta_guess, loads));
}

FreeStep FreePitch::step() {
  FreeStep out;
  // First sub-iteration at the explicit predictor: the loads of the last step.
  dynamics::NewmarkState next = predict(loads_, state_.theta_rad + ds_ * state_.rate);
  if (coupling_ == Coupling::strong) {
    double omega = relaxation_ == Relaxation::aitken ? kAitkenStart : 1.0;
    Eigen::VectorXd last_update;  // the unrelaxed update of the exchange before
    out.flow = flow_.step_coupled(pose_of(next, loads_), [&](const BodyLoads& loads, int) {
      const dynamics::NewmarkState target = predict(loads, next.q(0));
      if (relaxation_ == Relaxation::none) {
        next = target;
      } else {
        const Eigen::VectorXd update = target.q - next.q;
        if (last_update.size() == update.size()) {
          // omega_k = -omega_(k-1) r_(k-1).(r_k - r_(k-1)) / |r_k - r_(k-1)|^2: the secant of
          // the updates, exact in one exchange for a linear fixed point; kept in (0, 1] (the
          // flow's own sub-iterations make the early updates noisy).
          const Eigen::VectorXd change = update - last_update;
          const double d = change.squaredNorm();
          if (d > 0.0) omega = std::clamp(-omega * last_update.dot(change) / d, 0.02, 1.0);
        }
        last_update = update;
        // Newmark's q, v, a at the new level are affine in its force: a blend of two Newmark
        // states is one, with the blended force.
        next.q += omega * update;
        next.v += omega * (target.v - next.v);
        next.a += omega * (target.a - next.a);
      }
      return pose_of(next, loads_);  // theta from this sub-iteration, breathing from the last step
    });
    out.relaxation = omega;
  } else {
    out.flow = flow_.step_coupled(pose_of(next, loads_), {});
  }
  if (!out.flow.admissible) return out;
  loads_ = flow_.loads();
  const dynamics::NewmarkState check = predict(loads_, next.q(0));
  out.coupling_change_rad = coupling_ == Coupling::strong ? std::abs(check.q(0) - next.q(0)) : 0.0;
  // The structure keeps the state the flow was solved with (its mesh is level n+1's).
  newmark_.accept(next);
  state_ = pitch_state(next);
  out.structure = state_;
  out.loads = loads_;
  return out;
}

}  // namespace coupling
