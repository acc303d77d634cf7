// Position of the tip in the world (3 rows).
#pragma once

#include "kinstack/tasks/task.hpp"

namespace kinstack {
namespace tasks {

/// sigma = p_tip [m], world axes; J = the linear rows of J_world_tip;
/// error = target - p_tip [m]; xdot = feedforward [m/s] + K error.
class Position : public EqualityTask {
 public:
  explicit Position(const Eigen::Vector3d& target, double gain = 1.0);
  /// New target [m] (world frame); throws NonFiniteError for NaN/inf.
  void setTarget(const Eigen::Vector3d& target);
  const Eigen::Vector3d& target() const { return target_; }
  void update(const RobotModel& model, const KinematicsData& data) override;
  bool goalPosition(Eigen::Vector3d& target) const override {
    target = target_;
    return true;
  }

 private:
  Eigen::Vector3d target_;
};

}  // namespace tasks
}  // namespace kinstack
