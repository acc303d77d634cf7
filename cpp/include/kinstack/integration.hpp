// Integrating a command: the state (eta, q) after dt [s] under the quasi-velocities zeta.
#pragma once

#include <Eigen/Core>

#include "kinstack/robot_model.hpp"
#include "kinstack/rotation.hpp"

namespace kinstack {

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
