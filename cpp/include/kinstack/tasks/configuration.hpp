// All arm joint positions (n_joints rows).
#pragma once

#include "kinstack/tasks/task.hpp"

namespace kinstack {
namespace tasks {

/// sigma = q; J = [0 | I]; error = target - q [rad or m].
class Configuration : public EqualityTask {
 public:
  explicit Configuration(const Eigen::VectorXd& target, double gain = 1.0);
  /// New target, size n_joints (checked once bound).
  void setTarget(const Eigen::VectorXd& target);
  const Eigen::VectorXd& target() const { return target_; }
  void update(const RobotModel& model, const KinematicsData& data) override;

 protected:
  void onBindEquality(const RobotModel& model) override;
  void initJacobian(const RobotModel& model) override;

 private:
  Eigen::VectorXd target_;
};

}  // namespace tasks
}  // namespace kinstack
