// The frame and point a frame task acts on (default: the tip's origin), resolved when bound.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "kinstack/frame_kinematics.hpp"
#include "kinstack/kinematics_data.hpp"
#include "kinstack/tasks/frame_ref.hpp"

namespace kinstack {
namespace tasks {

class FramePoint {
 public:
  FramePoint(FrameRef frame, const Eigen::Vector3d& point);
  const FrameRef& frame() const { return frame_; }
  /// The point in the frame's coordinates [m].
  const Eigen::Vector3d& point() const { return point_; }
  /// Index of the frame once bound (-1 before).
  int index() const { return index_; }
  /// Records the resolved frame index and sizes the Jacobian buffer.
  void bind(const RobotModel& model, int index);
  /// T_world_frame (from data.T_world_frame, which the controller computed).
  const Eigen::Isometry3d& pose(const KinematicsData& data) const;
  /// World position of the point [m].
  Eigen::Vector3d position(const KinematicsData& data) const;
  /// The 6 x dof twist Jacobian of the point: J_world_tip itself for the tip's origin, else
  /// computed into an internal buffer.
  const Matrix6Xd& jacobian(const RobotModel& model, const KinematicsData& data);

 private:
  FrameRef frame_;
  Eigen::Vector3d point_;
  int index_ = -1;
  bool tip_origin_ = true;
  Matrix6Xd J_;
};

}  // namespace tasks
}  // namespace kinstack
