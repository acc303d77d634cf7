// Posture: all arm joint positions at once (n_joints rows).
#pragma once

#include "kinstack/tasks/task.hpp"

namespace kinstack {
namespace tasks {

/// The arm's posture: sigma = q; J = [0 | I]; error = target - q [rad or m]. (In the lecture's
/// terms a configuration is the whole state (eta, q); this task holds the arm joints only.)
class Posture : public EqualityTask {
 public:
  explicit Posture(const Eigen::VectorXd& target, double gain = 1.0);
  /// New target, size n_joints (checked once bound).
  void setTarget(const Eigen::VectorXd& target);
  const Eigen::VectorXd& target() const { return target_; }
  void update(const RobotModel& model, const KinematicsData& data) override;

 protected:
  void onBindEquality(const RobotModel& model) override;
  void initJacobian(const RobotModel& model) override;

 private:
  Eigen::VectorXd target_;

 private:
  std::shared_ptr<Task> copy() const override { return std::make_shared<Posture>(*this); }
};

}  // namespace tasks
}  // namespace kinstack
