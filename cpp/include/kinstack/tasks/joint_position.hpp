// Position of one arm joint (1 row).
#pragma once

#include "kinstack/tasks/joint_ref.hpp"
#include "kinstack/tasks/task.hpp"

namespace kinstack {
namespace tasks {

/// sigma = q_j [rad or m]; J = e_(n_base + j)^T; error = target - q_j.
class JointPosition : public EqualityTask {
 public:
  JointPosition(JointRef joint, double target, double gain = 1.0);
  void setTarget(double target);
  double target() const { return target_; }
  /// Index of the joint in q (valid once bound).
  int jointIndex() const { return index_; }
  void update(const RobotModel& model, const KinematicsData& data) override;

 protected:
  void onBindEquality(const RobotModel& model) override;
  void initJacobian(const RobotModel& model) override;

 private:
  JointRef joint_;
  double target_;
  int index_ = -1;

 private:
  std::shared_ptr<Task> copy() const override { return std::make_shared<JointPosition>(*this); }
};

}  // namespace tasks
}  // namespace kinstack
