// Position of the base body frame in the world (3 rows).
#pragma once

#include "kinstack/tasks/task.hpp"

namespace kinstack {
namespace tasks {

/// sigma = eta[0:3] [m]; d sigma/dt = R_world_body [v_x, v_y, v_z], so J has
/// the columns R e_k for the controlled linear axes and zeros elsewhere (RPY
/// rates turn the system about the body origin, which does not move it).
/// Components the base cannot move (e.g. z for a planar base) are met in the
/// least-squares sense: they are left alone, not forced.
class BasePosition : public EqualityTask {
 public:
  explicit BasePosition(const Eigen::Vector3d& target, double gain = 1.0);
  void setTarget(const Eigen::Vector3d& target);
  const Eigen::Vector3d& target() const { return target_; }
  void update(const RobotModel& model, const KinematicsData& data) override;

 protected:
  void onBindEquality(const RobotModel& model) override;

 private:
  Eigen::Vector3d target_;

 private:
  std::shared_ptr<Task> copy() const override { return std::make_shared<BasePosition>(*this); }
};

}  // namespace tasks
}  // namespace kinstack
