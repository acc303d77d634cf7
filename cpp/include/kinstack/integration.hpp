// Integrating a command: the state (eta, q) after dt [s] under the quasi-velocities zeta.
#pragma once

#include <Eigen/Core>

#include "kinstack/robot_model.hpp"
#include "kinstack/rotation.hpp"

namespace kinstack {

/// Roll, pitch, yaw [rad] of R = Rz(yaw) Ry(pitch) Rx(roll) (rpyFromRotation, gimbal lock
/// included: roll 0 there), with yaw moved by whole turns to the one within pi of `yaw_hint`, so
/// that a yaw followed over many turns stays continuous.
Eigen::Vector3d rpyFromRotation(const Eigen::Matrix3d& R, double yaw_hint);

/// exp([phi]) of a rotation vector phi [rad] (Rodrigues' formula, fixed operation order).
Eigen::Matrix3d expSo3(const Eigen::Vector3d& phi);

/// The base pose after dt [s] under a constant body twist (v [m/s], w [rad/s], body axes), exactly:
/// R' = R exp([w] dt), p' = p + R V(w dt) v dt with V = I + (1 - cos a)/a^2 K + (a - sin a)/a^3 K^2.
/// eta = [x, y, z, roll, pitch, yaw] is updated in place; yaw stays continuous. The one SE(3) update
/// of kinstack: integrate(), the simulator (kinstack::sim) and kinstack.geometry.integrate_pose
/// all call it; its products are summed in a fixed order (fixed_order.hpp), the same bits on
/// every machine.
void integratePose(Vector6d& eta, const Eigen::Vector3d& v, const Eigen::Vector3d& w, double dt);

/// The state after `dt` [s] of constant zeta (the simulator's integration, the analogue of
/// Pink's Configuration.integrate_inplace). The base quasi-velocities (rates of the controlled
/// RPY angles, body-frame linear velocities; uncontrolled ones zero) become a body twist at the
/// current roll and pitch, integrated exactly with the SE(3) exponential: R' = R exp([w] dt),
/// p' = p + R V(w dt) v dt. Yaw stays continuous (no jump at +-pi); joints: q' = q + qdot dt.
/// Throws ShapeError / NonFiniteError for bad sizes or values, InvalidArgument for dt < 0.
void integrate(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& eta,
               const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& zeta, double dt,
               Eigen::Ref<Eigen::VectorXd> eta_out, Eigen::Ref<Eigen::VectorXd> q_out);

}  // namespace kinstack
