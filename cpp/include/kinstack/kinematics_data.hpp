// KinematicsData: the workspace that goes with one RobotModel.
//
// Built once from a model, it owns every buffer the kinematics writes, so that
// computeKinematics() in a control loop allocates nothing. One model can serve
// several workspaces (one per controller or thread).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "kinstack/rotation.hpp"
#include "kinstack/robot_model.hpp"

namespace kinstack {

struct KinematicsData {
  explicit KinematicsData(const RobotModel& model);

  /// Pose of the body frame in the world, from eta.
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
  /// Pose of the tip link in the world.
  Eigen::Isometry3d T_world_tip = Eigen::Isometry3d::Identity();
  /// Geometric Jacobian of the tip, 6 x dof: rows [v; w], the linear velocity
  /// of the tip origin [m/s] and the angular velocity [rad/s], both in world
  /// axes, produced by zeta (columns in quasi-velocity order).
  Matrix6Xd J_world_tip;
  /// Joint origins and unit axes in the world, one per arm joint.
  std::vector<Eigen::Vector3d> joint_origin_world;
  std::vector<Eigen::Vector3d> joint_axis_world;
  /// Pose of each joint's moved frame in the world (after M_i(q_i)), re-expressed with the
  /// joint axis along its z (the aligned frame of RobotModel::alignedJoints); frames carried by
  /// the joint hang from it.
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> T_world_joint;
  /// Poses of the link frames (RobotModel::frames) in the world (the tip's: T_world_tip, copied
  /// here only when marked), computed in the same pass as
  /// the tip for the frames marked in frame_needed (a controller marks those its tasks use;
  /// requireFrame marks one); the others are left as they were.
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> T_world_frame;
  std::vector<char> frame_needed;
  /// T_world_frame of frame k as the kinematics left it: the tip's is T_world_tip (always
  /// computed), the others' T_world_frame[k] (computed when marked needed).
  const Eigen::Isometry3d& worldPose(int frame) const {
    return frame == tip_frame ? T_world_tip : T_world_frame[static_cast<std::size_t>(frame)];
  }
  int tip_frame = -1;
  /// Whether computeKinematics fills T_world_joint and the needed frames: off until a frame is
  /// required, so that a controller of tip tasks only pays nothing for them.
  bool frames_enabled = false;
  void requireFrame(int frame) {
    frame_needed.at(static_cast<std::size_t>(frame)) = 1;
    frames_enabled = true;
  }
  void requireAllFrames() {
    frame_needed.assign(frame_needed.size(), 1);
    frames_enabled = true;
  }
  /// cos and sin of each joint position (revolute joints), computed before the chain so that
  /// the chain itself makes no calls (a call would spill the rotation held in registers).
  Eigen::VectorXd cos_q, sin_q;
  /// The state last passed to computeKinematics.
  Vector6d eta = Vector6d::Zero();
  Eigen::VectorXd q;
  /// Size of the model the workspace was built for (a consistency check).
  int dof = 0;
  int n_joints = 0;
};

}  // namespace kinstack
