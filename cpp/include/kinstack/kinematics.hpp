// Forward kinematics and the tip Jacobian of a vehicle-manipulator system.
#pragma once

#include <Eigen/Core>

#include "kinstack/kinematics_data.hpp"
#include "kinstack/robot_model.hpp"

namespace kinstack {

/// Computes data.T_world_body, data.T_world_tip, the world joint origins and
/// axes, and data.J_world_tip for the state (eta, q).
///
/// \param[in] eta  base pose [x, y, z, roll, pitch, yaw] ([m], [rad]), size 6
/// \param[in] q    arm joint positions ([rad] or [m]), size model.nJoints()
/// Throws ShapeError for wrong sizes (and a data built for another model),
/// NonFiniteError for NaN or infinity. Allocates nothing.
void computeKinematics(const RobotModel& model, KinematicsData& data, const Eigen::Ref<const Eigen::VectorXd>& eta,
                       const Eigen::Ref<const Eigen::VectorXd>& q);

/// As computeKinematics without the input checks (for callers that checked).
void computeKinematicsUnchecked(const RobotModel& model, KinematicsData& data,
                                const Eigen::Ref<const Eigen::VectorXd>& eta,
                                const Eigen::Ref<const Eigen::VectorXd>& q) noexcept;

/// Throws ShapeError / NonFiniteError unless (eta, q) is a valid state for
/// `model` and `data` was built for `model`.
void checkState(const RobotModel& model, const KinematicsData& data, const Eigen::Ref<const Eigen::VectorXd>& eta,
                const Eigen::Ref<const Eigen::VectorXd>& q);

}  // namespace kinstack
