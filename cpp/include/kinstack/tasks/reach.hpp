// The vehicle stays within the arm's reach of a work point.
#pragma once

#include "kinstack/tasks/scalar_set_task.hpp"

namespace kinstack {
namespace tasks {

/// rho = horizontal distance from the vehicle body origin to the world point `target` [m], kept
/// at most `max_distance`. One row: with h the unit horizontal direction from the body to the
/// target, drho/dt = -h^T v_body, so J = -h^T J_v(body origin) (linear base columns only),
/// xdot = -rate [m/s]. On at rho >= activation, off at rho <= deactivation
/// (deactivation < activation < max_distance) [m]. Needs a controlled x or y base axis.
class Reach : public ScalarSetTask {
 public:
  Reach(const Eigen::Vector3d& target, double max_distance, double activation, double deactivation, double rate = 1.0);
  const Eigen::Vector3d& target() const { return target_; }
  void setTarget(const Eigen::Vector3d& target);
  void update(const RobotModel& model, const KinematicsData& data) override;
  double measure(const RobotModel& model, const KinematicsData& data) const override;

 private:
  void onBind(const RobotModel& model) override;
  Eigen::Vector3d target_;

 private:
  std::shared_ptr<Task> copy() const override { return std::make_shared<Reach>(*this); }
};

}  // namespace tasks
}  // namespace kinstack
