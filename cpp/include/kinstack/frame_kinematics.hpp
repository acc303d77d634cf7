// Kinematics of any link frame, and of any point rigidly attached to one.
//
// All functions read a KinematicsData filled by computeKinematics for the current state, and
// write into caller-owned buffers: none allocates. Jacobians have dof() columns in zeta order
// (base rates, then joint rates); their rows are world axes: [v; w] for a twist, v for a
// point. Joints after a frame's parent joint do not move it, so their columns are zero, and a
// frame fixed to the vehicle body has only base columns.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "kinstack/kinematics_data.hpp"
#include "kinstack/robot_model.hpp"

namespace kinstack {

/// A row of a column-major matrix (a task's J.row(i)) or a row vector.
using RowRef = Eigen::Ref<Eigen::RowVectorXd, 0, Eigen::InnerStride<>>;

/// T_world_frame of link frame `frame` (0 <= frame < model.nFrames(), unchecked), from the
/// joint frames of `data` (whether or not the frame was marked needed).
Eigen::Isometry3d framePose(const RobotModel& model, const KinematicsData& data, int frame) noexcept;

/// J (6 x dof): the twist [v; w], in world axes, of the point `point_world` [m] (world
/// coordinates) moving rigidly with `frame`. `J` must have 6 rows and dof() columns.
void frameJacobian(const RobotModel& model, const KinematicsData& data, int frame,
                   const Eigen::Vector3d& point_world, Eigen::Ref<Eigen::MatrixXd> J) noexcept;

/// row += scale * direction^T J_v: the velocity along `direction` (world axes) of the point
/// `point_world` moving with `frame`, as a row of dof() entries. The building block of
/// distance-like tasks (one row, no 3 x dof intermediate).
void addPointVelocityRow(const RobotModel& model, const KinematicsData& data, int frame,
                         const Eigen::Vector3d& point_world, const Eigen::Vector3d& direction, double scale,
                         RowRef row) noexcept;

/// row += scale * direction^T J_w: the angular velocity of `frame` about `direction` (world).
void addAngularVelocityRow(const RobotModel& model, const KinematicsData& data, int frame,
                           const Eigen::Vector3d& direction, double scale, RowRef row) noexcept;

}  // namespace kinstack
