// Position of the tip in the world (3 rows).
#pragma once

#include "kinstack/tasks/frame_point.hpp"
#include "kinstack/tasks/task.hpp"

namespace kinstack {
namespace tasks {

/// sigma = p [m], world axes: the position of `point` (in `frame`'s coordinates, default its
/// origin) of `frame` (default the tip); J = the linear rows of its twist Jacobian (J_world_tip
/// for the tip); error = target - p [m]; xdot = feedforward [m/s] + K error.
class Position : public EqualityTask {
 public:
  explicit Position(const Eigen::Vector3d& target, double gain = 1.0, FrameRef frame = FrameRef::tip(),
                    const Eigen::Vector3d& point = Eigen::Vector3d::Zero());
  const FramePoint& framePoint() const { return at_; }
  /// New target [m] (world frame); throws NonFiniteError for NaN/inf.
  void setTarget(const Eigen::Vector3d& target);
  const Eigen::Vector3d& target() const { return target_; }
  void update(const RobotModel& model, const KinematicsData& data) override;
  bool goalPosition(Eigen::Vector3d& target) const override {
    target = target_;
    return true;
  }

 private:
  void onBindEquality(const RobotModel& model) override;
  Eigen::Vector3d target_;
  FramePoint at_;

 private:
  std::shared_ptr<Task> copy() const override { return std::make_shared<Position>(*this); }
};

}  // namespace tasks
}  // namespace kinstack
