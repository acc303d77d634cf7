// A plant that simulates the whole robot, base and arm, and measures its state: a physics engine
// (kinstack.mujoco's MuJoCo plant), a hardware-in-the-loop rig. Where a BasePlant gives the body
// twist that the loop integrates, a RobotPlant integrates itself and returns what it measured.
// Frames and units as in the README's Conventions: eta = [x, y, z, roll, pitch, yaw] (world
// position [m], R = Rz(yaw) Ry(pitch) Rx(roll)), q the joints [rad or m].
#pragma once

#include <Eigen/Core>

#include "kinstack/rotation.hpp"

namespace kinstack {
namespace sim {

/// Row-major matrix of measured states: one row [eta (6), q (nJoints)] per plant step.
using StateRows = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

class RobotPlant {
 public:
  virtual ~RobotPlant() = default;
  /// The number of actuator commands command() writes.
  virtual int nActuators() const = 0;
  /// Actuator commands `u` (size nActuators()) for the controller's zeta (size dof) at the
  /// measured state (eta, q).
  virtual void command(const Eigen::VectorXd& zeta, const Vector6d& eta, const Eigen::VectorXd& q,
                       Eigen::Ref<Eigen::VectorXd> u) = 0;
  /// `states.rows()` plant steps of dt [s] each under the commands u (held); row s of `states`
  /// (6 + nJoints columns, sized by the caller) receives the state measured after step s.
  virtual void advance(const Eigen::VectorXd& u, double dt, Eigen::Ref<StateRows> states) = 0;
};

}  // namespace sim
}  // namespace kinstack
