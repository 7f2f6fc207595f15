#include "coupling/body_flow.hpp"

#include <cmath>

namespace coupling {

BodyFlow::BodyFlow(rans::Mesh& mesh, rans::Discretisation& discretisation,
                   rans::DualTimeOptions options, BodyFrame frame)
    : mesh_(mesh),
      disc_(discretisation),
      integrator_(discretisation, options),
      frame_(std::move(frame)),
      motion_(mesh, frame_.breathing) {
  integrator_.enable_moving_mesh(mesh);
}

double BodyFlow::time_unit() const {
  // U = M a_inf in solver units (a_inf = 1): t = s D / U.
  const rans::Primitive& w = disc_.freestream();
  return frame_.reference_length / std::hypot(w.u, w.v);
}

void BodyFlow::move_to(const BodyPose& pose) {
  rans::BodyPose p;
  p.angle_rad = pose.theta_rad;
  p.pivot_x = frame_.pivot_x;
  p.pivot_y = frame_.pivot_y;
  p.shift_x = pose.shift_x;
  p.shift_y = pose.shift_y;
  p.scale = pose.scale;
  motion_.positions(p, x_, y_);
  integrator_.move_mesh(x_, y_, pose.scale != pose_.scale);
  pose_ = pose;
}

void BodyFlow::start(const rans::FlowState& state, const BodyPose& pose, double t0) {
  pose_.scale = pose.scale == 1.0 ? 1.0 : -1.0;  // forces the wall distance when it breathes
  move_to(pose);
  integrator_.start(state, t0);
}

void BodyFlow::restart(const rans::FlowState& state, const rans::FlowState& previous,
                       const BodyPose& pose, const std::vector<double>& previous_x,
                       const std::vector<double>& previous_y, double t, int steps) {
  pose_.scale = pose.scale == 1.0 ? 1.0 : -1.0;
  move_to(pose);
  integrator_.restart(state, previous, t, steps, previous_x, previous_y);
}

rans::StepReport BodyFlow::step_to(const BodyPose& pose) {
  move_to(pose);
  return integrator_.step();
}

rans::StepReport BodyFlow::step_coupled(const BodyPose& predictor, const Structure& structure) {
  move_to(predictor);
  if (!structure) return integrator_.step();
  return integrator_.step([&](int sub) { move_to(structure(last_loads(), sub)); });
}

BodyLoads BodyFlow::last_loads() const {
  rans::LoadReference ref;
  ref.length = frame_.reference_length;
  // The pivot where the body is now: rotation about it leaves it in place; the shift moves it.
  ref.moment_x = frame_.pivot_x + pose_.shift_x;
  ref.moment_y = frame_.pivot_y + pose_.shift_y;
  ref.axis_rad = pose_.theta_rad;
  const auto all = rans::wall_loads(disc_, ref).back().coefficients;
  return {all.c_a, all.c_n, all.c_m, all.c_d, all.c_l, all.c_x, all.c_y};
}

BodyLoads BodyFlow::loads() {
  disc_.residual(integrator_.state(), residual_);
  return last_loads();
}

}  // namespace coupling
