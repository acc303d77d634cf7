// An axis of a link points along a world direction; rotation about it is left free.
#pragma once

#include "kinstack/tasks/frame_point.hpp"
#include "kinstack/tasks/task.hpp"

namespace kinstack {
namespace tasks {

/// Equality task, 2 rows: the axis c = R_world_frame * axis of `frame` (default the tip) points
/// along the world `direction` d. With (u1, u2) an orthonormal basis of the plane normal to c,
/// J = [u1^T; u2^T] J_w(frame) and error = [u1; u2] . e, where e = theta (c x d)/|c x d| is the
/// rotation vector taking c to d (theta = angle(c, d) [rad]; a half turn about u1 when c = -d).
/// xdot = feedforward + K error [rad/s]. The result does not depend on the choice of basis;
/// one gain for both rows is the meaningful choice.
class AxisAlignment : public EqualityTask {
 public:
  AxisAlignment(const Eigen::Vector3d& axis, const Eigen::Vector3d& direction, double gain = 1.0,
                FrameRef frame = FrameRef::tip());
  const Eigen::Vector3d& axis() const { return axis_; }
  const Eigen::Vector3d& direction() const { return direction_; }
  void setDirection(const Eigen::Vector3d& direction);
  /// Angle between the axis and the direction after the last update [rad].
  double angle() const { return angle_; }
  void update(const RobotModel& model, const KinematicsData& data) override;

 private:
  void onBindEquality(const RobotModel& model) override;
  FramePoint at_;
  Eigen::Vector3d axis_, direction_;
  double angle_ = 0.0;

 private:
  std::shared_ptr<Task> copy() const override { return std::make_shared<AxisAlignment>(*this); }
};

}  // namespace tasks
}  // namespace kinstack
