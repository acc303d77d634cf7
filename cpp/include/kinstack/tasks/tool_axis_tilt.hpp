// The angle between an axis of a link and a world direction, kept below a bound.
#pragma once

#include "kinstack/tasks/frame_point.hpp"
#include "kinstack/tasks/scalar_set_task.hpp"

namespace kinstack {
namespace tasks {

/// theta = angle between c = R_world_frame * axis and the world `direction` [rad], kept at most
/// `max_angle` (a gripper that must keep pointing roughly down). One row: with
/// u = (c x d) / |c x d|, dtheta/dt = -u^T w_frame, so J = -u^T J_w(frame), xdot = -rate
/// [rad/s]. On at theta >= activation, off at theta <= deactivation
/// (deactivation < activation < max_angle) [rad]. Rotation about the axis is left free.
class ToolAxisTilt : public ScalarSetTask {
 public:
  ToolAxisTilt(double max_angle, double activation, double deactivation, double rate = 1.0,
               FrameRef frame = FrameRef::tip(), const Eigen::Vector3d& axis = Eigen::Vector3d::UnitZ(),
               const Eigen::Vector3d& direction = -Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d& axis() const { return axis_; }
  const Eigen::Vector3d& direction() const { return direction_; }
  void setDirection(const Eigen::Vector3d& direction);
  void update(const RobotModel& model, const KinematicsData& data) override;
  double measure(const RobotModel& model, const KinematicsData& data) const override;

 protected:
  ToolAxisTilt(std::string name, double max_angle, double activation, double deactivation, double rate, FrameRef frame,
               const Eigen::Vector3d& axis, const Eigen::Vector3d& direction);
  void onBind(const RobotModel& model) override;
  FramePoint at_;
  Eigen::Vector3d axis_, direction_;

 private:
  std::shared_ptr<Task> copy() const override { return std::make_shared<ToolAxisTilt>(*this); }
};

}  // namespace tasks
}  // namespace kinstack
