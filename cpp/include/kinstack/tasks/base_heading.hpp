// Heading (yaw) of the base (1 row).
#pragma once

#include "kinstack/tasks/task.hpp"

namespace kinstack {
namespace tasks {

/// sigma = yaw [rad]; J = e_yaw^T (the yaw-rate column); error = target - yaw
/// wrapped to (-pi, pi]. Needs a controlled yaw axis.
class BaseHeading : public EqualityTask {
 public:
  explicit BaseHeading(double target, double gain = 1.0);
  void setTarget(double target);
  double target() const { return target_; }
  void update(const RobotModel& model, const KinematicsData& data) override;

 protected:
  void onBindEquality(const RobotModel& model) override;
  void initJacobian(const RobotModel& model) override;

 private:
  double target_;
  int column_ = -1;

 private:
  std::shared_ptr<Task> copy() const override { return std::make_shared<BaseHeading>(*this); }
};

}  // namespace tasks
}  // namespace kinstack
