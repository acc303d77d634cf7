// Pose of the tip in the world (6 rows: position, then orientation).
#pragma once

#include <Eigen/Geometry>

#include "kinstack/tasks/frame_point.hpp"
#include "kinstack/tasks/task.hpp"

namespace kinstack {
namespace tasks {

/// J = J_world_tip; error = [target position - p_tip [m]; rotation vector of
/// R_target R_tip^T [rad]], world axes; xdot = feedforward + K error.
class Pose : public EqualityTask {
 public:
  /// `frame`, `point`: as for Position; the orientation is the frame's.
  explicit Pose(const Eigen::Isometry3d& target, double gain = 1.0, FrameRef frame = FrameRef::tip(),
                const Eigen::Vector3d& point = Eigen::Vector3d::Zero());
  const FramePoint& framePoint() const { return at_; }
  /// New target T_world_tip; throws unless it is a finite rigid transform.
  void setTarget(const Eigen::Isometry3d& target);
  const Eigen::Isometry3d& target() const { return target_; }
  void update(const RobotModel& model, const KinematicsData& data) override;
  bool goalPosition(Eigen::Vector3d& target) const override {
    target = target_.translation();
    return true;
  }

 private:
  void onBindEquality(const RobotModel& model) override;
  Eigen::Isometry3d target_;
  FramePoint at_;

 private:
  std::shared_ptr<Task> copy() const override { return std::make_shared<Pose>(*this); }
};

}  // namespace tasks
}  // namespace kinstack
