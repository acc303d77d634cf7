// Orientation of the tip in the world (3 rows).
#pragma once

#include "kinstack/tasks/frame_point.hpp"
#include "kinstack/tasks/task.hpp"

namespace kinstack {
namespace tasks {

/// J = the angular rows of J_world_tip; error = rotation vector of
/// R_target R_tip^T [rad], world axes (see orientationError in rotation.hpp);
/// xdot = feedforward [rad/s] + K error.
class Orientation : public EqualityTask {
 public:
  /// `frame`: the link frame whose orientation is controlled (default the tip).
  explicit Orientation(const Eigen::Matrix3d& target, double gain = 1.0, FrameRef frame = FrameRef::tip());
  const FramePoint& framePoint() const { return at_; }
  /// New target rotation R_world_tip; throws unless it is a proper rotation.
  void setTarget(const Eigen::Matrix3d& target);
  const Eigen::Matrix3d& target() const { return target_; }
  void update(const RobotModel& model, const KinematicsData& data) override;

 private:
  void onBindEquality(const RobotModel& model) override;
  Eigen::Matrix3d target_;
  FramePoint at_;

 private:
  std::shared_ptr<Task> copy() const override { return std::make_shared<Orientation>(*this); }
};

/// Throws InvalidArgument (NonFiniteError) unless R is a finite rotation matrix.
void checkRotation(const char* what, const Eigen::Matrix3d& R);

}  // namespace tasks
}  // namespace kinstack
