#include "coupling/body_flow.hpp"

#include <cmath>
#include <string>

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

void BodyFlow::move_to(const BodyPose& pose, bool reshaped) {
  if (!std::isfinite(pose.theta_rad) || !std::isfinite(pose.shift_x) ||
      !std::isfinite(pose.shift_y) || !std::isfinite(pose.scale)) {
    // A structure update that is no longer finite (the coupled iteration diverged): say so,
    // rather than report the mesh cell that the non-finite positions would invert.
    throw rans::MeshError("the body's pose is not finite (theta " + std::to_string(pose.theta_rad) +
                          " rad, shift " + std::to_string(pose.shift_x) + ", " +
                          std::to_string(pose.shift_y) + ", scale " + std::to_string(pose.scale) +
                          "): the structure's update diverged");
  }
  rans::BodyPose p;
  p.angle_rad = pose.theta_rad;
  p.pivot_x = frame_.pivot_x;
  p.pivot_y = frame_.pivot_y;
  p.shift_x = pose.shift_x;
  p.shift_y = pose.shift_y;
  p.scale = pose.scale;
  motion_.positions(p, x_, y_);
  integrator_.move_mesh(x_, y_, reshaped);
  pose_ = pose;
}

void BodyFlow::start(const rans::FlowState& state, const BodyPose& pose, double t0) {
  move_to(pose, pose.scale != 1.0);  // the walls differ from the mesh as built
  integrator_.start(state, t0);
}

void BodyFlow::restart(const rans::FlowState& state, const rans::FlowState& previous,
                       const BodyPose& pose, const std::vector<double>& previous_x,
                       const std::vector<double>& previous_y, double t, int steps) {
  move_to(pose, pose.scale != 1.0);
  integrator_.restart(state, previous, t, steps, previous_x, previous_y);
}

rans::StepReport BodyFlow::step_to(const BodyPose& pose) {
  move_to(pose, pose.scale != pose_.scale);
  return integrator_.step();
}

rans::StepReport BodyFlow::step_coupled(const BodyPose& predictor, const Structure& structure) {
  move_to(predictor, predictor.scale != pose_.scale);
  if (!structure) return integrator_.step();
  return integrator_.step([&](int sub) {
    const BodyPose next = structure(last_loads(), sub);
    move_to(next, next.scale != pose_.scale);
  });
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
