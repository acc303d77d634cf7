// One control cycle of a controller node on serialized messages: the task-priority update at the
// measured state, then the commands written in place as the bytes a ROS 2 publisher sends (the
// joint rates as a std_msgs/Float64MultiArray for ros2_control's forward_command_controller; the
// base's part as a geometry_msgs/Twist in the topic's base frame, or as the thrusts of the base
// model's allocation). Python's node (kinstack.ros2) runs it; a C++ node (rclcpp's
// GenericPublisher / serialized messages) can too. After construction nothing allocates.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "kinstack/ros2/cdr.hpp"
#include "kinstack/sim/base_plant.hpp"
#include "kinstack/task_priority.hpp"

namespace kinstack {
namespace ros2 {

/// What the base command is: none (a fixed base), the body twist zeta asks for (the base model's
/// commandedTwist, rotated into the topic's base frame), or the base model's actuator commands.
enum class BaseCommand { None, Twist, Actuators };

class CommandCycle {
 public:
  /// `controller` runs the update; `base` is the base model's plant (commandedTwist for Twist,
  /// command for Actuators; null for None); `joints` are, in the command's order, the indices of
  /// the robot's joints (its joint_names order); `to_topic` rotates body-frame vectors into the
  /// topic's base frame (identity, or the FRD -> FLU flip of a z-down world). Throws
  /// InvalidArgument naming the mismatch (a joint index outside the robot, a base plant whose
  /// axes are not the controller's, a missing plant).
  CommandCycle(std::shared_ptr<TaskPriority> controller, std::shared_ptr<sim::BasePlant> base, BaseCommand kind,
               std::vector<int> joints, const Eigen::Matrix3d& to_topic);

  /// The update at (eta, q) and both commands written: true; false when zeta is not finite (the
  /// commands are then zero). Throws as TaskPriority::update (the caller publishes zero).
  bool step(const Eigen::Ref<const Eigen::VectorXd>& eta, const Eigen::Ref<const Eigen::VectorXd>& q);
  /// Both commands zero (a fault, the shutdown).
  void zero();

  const cdr::Float64Message& jointCommand() const { return joint_command_; }
  /// The base command (a Twist, or a Float64MultiArray of the actuators; empty for None).
  const cdr::Float64Message& baseCommand() const { return base_command_; }
  BaseCommand kind() const { return kind_; }
  /// zeta of the last step.
  const Eigen::VectorXd& zeta() const { return controller_->zeta(); }
  const TaskPriority& controller() const { return *controller_; }

 private:
  std::shared_ptr<TaskPriority> controller_;
  std::shared_ptr<sim::BasePlant> base_;
  BaseCommand kind_;
  std::vector<int> joints_;
  Eigen::Matrix3d to_topic_;
  int n_base_;
  cdr::Float64Message joint_command_;
  cdr::Float64Message base_command_;
  Eigen::VectorXd actuators_;  // the base model's commands (Actuators)
};

}  // namespace ros2
}  // namespace kinstack
