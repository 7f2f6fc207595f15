#pragma once
// The flow around a moving body: the RANS dual-time integrator on a mesh that pitches about the
// system's pivot, translates and (optionally) breathes, with the loads referred to the body's
// axes. Forced runs prescribe the pose of each step; free runs let a structural model choose it
// inside the sub-iterations (strong coupling) or once per step (loose coupling).
//
// Frames: the mesh's x runs downstream along the free stream; theta turns the body
// counter-clockwise in the mesh plane about the pivot. C_A is along the body's axis (the riser,
// pointing downstream at theta = 0: drag-like), C_N across it, positive in the sense of
// increasing theta, C_m about the pivot, positive counter-clockwise; all per unit span on q D
// (2D planar), q the free stream's.

#include <functional>

#include "rans/discretisation.hpp"
#include "rans/loads.hpp"
#include "rans/mesh_motion.hpp"
#include "rans/unsteady_solver.hpp"

namespace coupling {

struct BodyFrame {
  double pivot_x = 0.0, pivot_y = 0.0;  ///< the system's centre of mass, in the mesh as built
  double reference_length = 1.0;        ///< D, in mesh units
  rans::BreathingOptions breathing;     ///< canopy breathing (Eq. 4); empty patch: rigid body
};

/// Where the body is (mesh units, radians) at one instant.
struct BodyPose {
  double theta_rad = 0.0;
  double shift_x = 0.0, shift_y = 0.0;
  double scale = 1.0;  ///< D / D_0 of the breathing canopy
};

struct BodyLoads {
  double c_a = 0.0, c_n = 0.0, c_m = 0.0;  ///< body axes, about the pivot
  double c_d = 0.0, c_l = 0.0;             ///< free-stream axes
  double c_x = 0.0, c_y = 0.0;             ///< mesh axes (x downstream)
};

class BodyFlow {
 public:
  /// `mesh` is the discretisation's mesh; it moves.
  BodyFlow(rans::Mesh& mesh, rans::Discretisation& discretisation, rans::DualTimeOptions options,
           BodyFrame frame);

  /// Starts at solver time t0 from `state`, the mesh moved to `pose` (no motion before t0).
  void start(const rans::FlowState& state, const BodyPose& pose, double t0 = 0.0);
  /// Restarts from a checkpoint: two flow levels, the pose of the current one and the node
  /// positions of the previous one.
  void restart(const rans::FlowState& state, const rans::FlowState& previous, const BodyPose& pose,
               const std::vector<double>& previous_x, const std::vector<double>& previous_y,
               double t, int steps);

  /// One step to a prescribed pose at t + dt.
  rans::StepReport step_to(const BodyPose& pose);
  /// One coupled step. The first sub-iteration runs at `predictor`; before each later one,
  /// `structure` gets the loads of the latest flow iterate and returns the new pose (strong
  /// coupling). Without `structure` the predictor holds for the whole step (loose coupling).
  using Structure = std::function<BodyPose(const BodyLoads& loads, int sub_iteration)>;
  rans::StepReport step_coupled(const BodyPose& predictor, const Structure& structure);

  /// Loads of the current state (one residual evaluation).
  BodyLoads loads();
  /// Loads of the discretisation's last residual evaluation, at the pose it was made at.
  BodyLoads last_loads() const;

  const BodyPose& pose() const { return pose_; }
  const rans::DualTimeIntegrator& integrator() const { return integrator_; }
  const rans::Discretisation& discretisation() const { return disc_; }
  const rans::Mesh& mesh() const { return mesh_; }

 private:
  /// Moves the mesh to the pose; `reshaped`: the walls changed shape (breathing), so the wall
  /// distance is recomputed.
  void move_to(const BodyPose& pose, bool reshaped);

  rans::Mesh& mesh_;
  rans::Discretisation& disc_;
  rans::DualTimeIntegrator integrator_;
  BodyFrame frame_;
  rans::MeshMotion motion_;
  BodyPose pose_;
  std::vector<double> x_, y_;
  rans::BlockVector residual_;
};

}  // namespace coupling
