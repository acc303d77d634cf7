// A camera keeps a world point within a cone around its optical axis.
#pragma once

#include "kinstack/tasks/frame_point.hpp"
#include "kinstack/tasks/scalar_set_task.hpp"

namespace kinstack {
namespace tasks {

/// phi = angle between the optical axis c = R_world_frame * axis of a camera on `frame` and the
/// line of sight r = target - p (p the frame origin) [rad], kept at most `max_angle` (the
/// half-angle of the view cone). One row: with r^ = r / |r|, u = (c x r^) / sin(phi) and
/// w = r^ x u, dphi/dt = -u^T w_frame + w^T v_p / |r|, so J = -u^T J_w + w^T J_v / |r|,
/// xdot = -rate [rad/s]. On at phi >= activation, off at phi <= deactivation
/// (deactivation < activation < max_angle) [rad]. The target can move (setTarget).
class FieldOfView : public ScalarSetTask {
 public:
  FieldOfView(FrameRef frame, const Eigen::Vector3d& axis, const Eigen::Vector3d& target, double max_angle,
              double activation, double deactivation, double rate = 1.0);
  const Eigen::Vector3d& axis() const { return axis_; }
  const Eigen::Vector3d& target() const { return target_; }
  /// The camera's frame (index in model.frames()) once bound, -1 before.
  int frameIndex() const { return at_.index(); }
  void setTarget(const Eigen::Vector3d& target);
  void update(const RobotModel& model, const KinematicsData& data) override;
  double measure(const RobotModel& model, const KinematicsData& data) const override;

 private:
  void onBind(const RobotModel& model) override;
  FramePoint at_;
  Eigen::Vector3d axis_, target_;

 private:
  std::shared_ptr<Task> copy() const override { return std::make_shared<FieldOfView>(*this); }
};

}  // namespace tasks
}  // namespace kinstack
