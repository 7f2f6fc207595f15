#include "coupling/free_pitch.hpp"

#include <cmath>
#include <stdexcept>

namespace coupling {
namespace {

Eigen::VectorXd one(double v) { return Eigen::VectorXd::Constant(1, v); }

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

FreePitch::FreePitch(BodyFlow& flow, PitchEquation equation, Coupling coupling, double ds)
    : flow_(flow),
      equation_(std::move(equation)),
      coupling_(coupling),
      ds_(ds),
      newmark_(one(1.0), one(equation_.damping), one(equation_.stiffness)) {
  if (!(ds > 0.0)) throw std::invalid_argument("free pitch: ds must be > 0");
  if (!equation_.forcing) throw std::invalid_argument("free pitch: the forcing is missing");
}

BodyPose FreePitch::pose_of(double theta, const BodyLoads& loads) const {
  BodyPose p = base_pose_;
  p.theta_rad = theta;
  if (equation_.breathing) p.scale = equation_.breathing(loads);
  return p;
}

void FreePitch::start(double theta_rad, double rate, double s0) {
  base_pose_ = flow_.pose();
  loads_ = flow_.loads();
  newmark_.initialize(s0, one(theta_rad), one(rate), one(equation_.forcing(theta_rad, loads_)));
  const auto& n = newmark_.state();
  state_ = {s0, n.q(0), n.v(0), n.a(0)};
}

void FreePitch::restore(const PitchState& state, const BodyLoads& loads) {
  base_pose_ = flow_.pose();
  loads_ = loads;
  dynamics::NewmarkState n;
  n.time_s = state.s;
  n.q = one(state.theta_rad);
  n.v = one(state.rate);
  n.a = one(state.acceleration);
  newmark_.accept(n);
  state_ = state;
}

dynamics::NewmarkState FreePitch::predict(const BodyLoads& loads, double theta_guess) const {
  // The force at the new level from the given loads; its theta dependence (cos theta) taken at
  // the guess, which the sub-iterations refine.
  return newmark_.predict(ds_, one(equation_.forcing(theta_guess, loads)));
}

FreeStep FreePitch::step() {
  FreeStep out;
  // First sub-iteration at the explicit predictor: the loads of the last step.
  dynamics::NewmarkState next = predict(loads_, state_.theta_rad + ds_ * state_.rate);
  double used = next.q(0);
  if (coupling_ == Coupling::strong) {
    out.flow = flow_.step_coupled(pose_of(used, loads_), [&](const BodyLoads& loads, int) {
      next = predict(loads, used);
      used = next.q(0);
      return pose_of(used, loads);
    });
  } else {
    out.flow = flow_.step_coupled(pose_of(used, loads_), {});
  }
  if (!out.flow.admissible) return out;
  loads_ = flow_.loads();
  const dynamics::NewmarkState check = predict(loads_, used);
  out.coupling_change_rad = coupling_ == Coupling::strong ? std::abs(check.q(0) - used) : 0.0;
  // The structure keeps the state the flow was solved with (its mesh is level n+1's).
  newmark_.accept(next);
  state_ = {next.time_s, next.q(0), next.v(0), next.a(0)};
  out.structure = state_;
  out.loads = loads_;
  return out;
}

}  // namespace coupling
