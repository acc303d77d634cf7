// The plant steps of a physics engine (MuJoCo, through kinstack.mujoco), run in C++ so that what
// kinstack adds per step stays small beside the engine's own step: before each step, the forces
// the engine does not model (the water's damping on a vehicle, a multirotor's flight controller);
// after it, the state in kinstack's conventions and the engine's contact sensors. The engine is
// reached through a C function `step(model, data)` and raw pointers into its data, so that
// kinstack::sim does not depend on it.
// Frames and units as in the README's Conventions: eta = [x, y, z, roll, pitch, yaw] (world
// position [m], R = Rz(yaw) Ry(pitch) Rx(roll)); body axes are the vehicle's link axes.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "kinstack/rotation.hpp"
#include "kinstack/sim/base_plant.hpp"
#include "kinstack/sim/dynamics.hpp"
#include "kinstack/sim/robot_plant.hpp"

namespace kinstack {
namespace sim {

/// A physics engine's step over its model and data (MuJoCo's mj_step).
using EngineStepFunction = void (*)(const void* model, void* data);

/// Where the engine keeps what the stepper reads and writes (pointers into its data, valid while
/// the engine's data lives; addresses as in the engine's generalised coordinates).
struct EngineState {
  const double* qpos = nullptr;
  const double* qvel = nullptr;
  double* vehicle_wrench = nullptr;  ///< 6: force, torque applied to the vehicle (world axes, at its centre of mass)
  const double* sensordata = nullptr;
  int base_qpos = -1;  ///< the free joint's qpos address (position, quaternion w x y z), -1 for a fixed base
  bool planar = false;  ///< the base on planar joints instead: qpos[base_qpos + 0, 1, 2] = x, y, yaw (z, roll, pitch as fixed_eta)
  int base_qvel = -1;  ///< its qvel address (linear world velocity of the body origin, angular body velocity)
  std::vector<int> joint_qpos;  ///< qpos address of each of the controller's joints
  const double* warned = nullptr;  ///< non-zero once the engine warned (its warning handler sets it): the run stops
  const double* actuator_force = nullptr;  ///< the engine's actuator forces, n_actuators of them (or null)
  int n_actuators = 0;
  double* ctrl = nullptr;  ///< the engine's controls, n_actuators of them (the rotor loop writes its rotors'; or null)
};

/// A multirotor's own flight controller, run before every engine step: its set-points (forward,
/// left, up speed in the heading frame [m/s], yaw rate [rad/s]) become an acceleration
/// (a PI velocity loop: the integral takes up what the arm's weight and the attitude loop's
/// offset would otherwise leave as a steady drift), a tilt and a collective thrust (the horizontal acceleration by tilting the
/// thrust, within max_tilt), body torques (roll and pitch PID on the tilt, a yaw-rate loop), and
/// four rotor thrusts through the mixer, each within [0, max_thrust]. A z-up world and body.
struct RotorLoop {
  bool enabled = false;
  std::vector<int> ctrl;  ///< the engine's ctrl index of each rotor's actuator (a force along body z)
  Eigen::Matrix4d mixer = Eigen::Matrix4d::Zero();  ///< rotor thrusts [N] from [thrust [N]; torques [N m], body axes]
  double max_thrust = 0.0;              ///< [N] per rotor
  double mass = 0.0;                    ///< [kg] the whole robot's
  double gravity = 9.81;                ///< [m/s^2]
  double velocity_time_constant = 0.4;  ///< [s] a = (e + integral(e) / integral_time) / velocity_time_constant
  double integral_time = 1.6;           ///< [s] the velocity loop's integral time
  double max_tilt = 0.35;               ///< [rad]
  double yaw_gain = 0.0;                ///< [N m s/rad] torque per yaw-rate error
  /// the roll and pitch PID's proportional [N m/rad] and derivative [N m s/rad] gains
  Eigen::Vector2d kp = Eigen::Vector2d::Zero(), kd = Eigen::Vector2d::Zero();
  /// [s] the roll and pitch loop's integral time (a PID: the integral takes up the arm's weight's
  /// torque about the vehicle's origin, which a PD would leave as a steady tilt)
  double attitude_integral_time = 0.2;
};

/// The forces on the vehicle that the engine does not model.
struct VehicleForces {
  bool water = false;                         ///< Fossen damping on the velocity relative to the water
  Vector6d linear = Vector6d::Zero();         ///< body [v; w]: [N s/m] x3, [N m s/rad] x3
  Vector6d quadratic = Vector6d::Zero();      ///< [N s^2/m^2] x3, [N m s^2/rad^2] x3
  Eigen::Vector3d center_of_mass = Eigen::Vector3d::Zero();  ///< in body axes [m]
  std::shared_ptr<const WaterCurrent> current;  ///< world axes; null: still water
  RotorLoop rotors;                           ///< a multirotor flown by its rotors
};

/// One contact sensor of the engine (its "found" and "dist" values in sensordata) and what it saw.
struct ContactWatch {
  int found = 0;  ///< sensordata index of the number of contacts found
  int dist = 0;   ///< sensordata index of the least distance (negative: penetration)
  long first_step = -1;  ///< the first plant step in contact (-1: never)
  long steps = 0;        ///< plant steps in contact
  double max_penetration = 0.0;  ///< [m]
};

class EngineStepper {
 public:
  EngineStepper(EngineStepFunction step, const void* model, void* data, EngineState state, VehicleForces forces,
                std::vector<ContactWatch> contacts, const Vector6d& fixed_eta);

  /// `states.rows()` engine steps of dt [s]; row s receives [eta, q] after step s.
  void run(double dt, Eigen::Ref<StateRows> states);
  /// The measured eta now (the yaw continuous across +-pi, from the previous measurement).
  Vector6d eta();
  /// The vehicle's measured body twist [v; w] (of its origin, body axes); zero for a fixed or
  /// planar base.
  void bodyTwist(Vector6d& nu) const;
  const std::vector<ContactWatch>& contacts() const { return contacts_; }
  /// The largest |force| of each engine actuator over every step so far.
  const Eigen::VectorXd& peakForce() const { return peak_; }
  double time() const { return time_; }
  long steps() const { return steps_; }
  /// The wall time [s] spent inside the engine's step function so far (what the engine itself
  /// costs, against which what kinstack adds is measured).
  double engineSeconds() const { return engine_seconds_; }
  /// Where the yaw unwrapping starts (the initial eta's yaw).
  void setYaw(double yaw) { yaw_ = yaw; }
  /// The rotor loop's set-points: forward, left, up [m/s] (heading frame), yaw rate [rad/s].
  void setRotorSetpoints(const Eigen::Vector4d& u) { setpoints_ = u; }
  bool flownByRotors() const { return f_.rotors.enabled; }

 private:
  void applyForces();
  void flyRotors(double dt);
  void watchContacts();

  EngineStepFunction step_;
  const void* model_;
  void* data_;
  EngineState s_;
  VehicleForces f_;
  std::vector<ContactWatch> contacts_;
  Eigen::VectorXd peak_;
  Vector6d fixed_eta_;
  Eigen::Vector4d setpoints_ = Eigen::Vector4d::Zero();
  Eigen::Vector3d velocity_integral_ = Eigen::Vector3d::Zero();  // of the rotor loop's velocity error (heading frame) [m]
  Eigen::Vector2d attitude_integral_ = Eigen::Vector2d::Zero();  // of its roll and pitch errors [rad s]
  double yaw_;
  double time_ = 0.0;
  long steps_ = 0;
  double engine_seconds_ = 0.0;
};

class ThrusterPlant;

/// How the base model's commands reach the engine's base actuators.
enum class BaseDrive {
  None,        ///< a fixed base: no base actuators
  Thrusters,   ///< ctrl = the commands (thrusts [N]); a failed thruster of a ThrusterPlant gives nothing
  BaseTwist,   ///< an autopilot tracks the body twist the base model gives for its commands
  Rotors,      ///< the commands are the set-points of the stepper's rotor loop (a multirotor flown by its rotors)
  Linear,      ///< ctrl = map u (wheel speeds [rad/s] from a wheeled base's commands)
};

/// The whole robot in a physics engine as the closed loop's plant, in C++ end to end: per
/// control step the base model's command (its allocation) and the joint rates become the
/// engine's controls; per plant step the EngineStepper. The engine's ctrl array is a raw pointer
/// into its data, as EngineStepper's.
class EnginePlant final : public RobotPlant {
 public:
  struct Actuators {
    std::vector<int> arm;        ///< ctrl index of each joint's velocity servo (controller order)
    std::vector<int> base;       ///< ctrl index of each base actuator
    std::vector<int> base_dof;   ///< BaseTwist: the body DOF (0..5, [v; w]) each base actuator tracks
    Eigen::MatrixXd map;         ///< Linear: base actuators x commands
    BaseDrive drive = BaseDrive::None;
    /// Thrusters: the vehicle's velocity loop on the engine's measured body twist, per body DOF
    /// [v; w] ([N s/m] x3, [N m s/rad] x3): thrusts = allocation(D nu_cmd + K (nu_cmd - nu)).
    /// Zero (the default): the allocation of D nu_cmd alone, open loop.
    Vector6d velocity_gain = Vector6d::Zero();
  };
  EnginePlant(std::shared_ptr<EngineStepper> stepper, std::shared_ptr<BasePlant> base, Actuators actuators, double* ctrl,
              int n_ctrl);
  int nActuators() const override { return base_ ? base_->nActuators() : 0; }
  void command(const Eigen::VectorXd& zeta, const Vector6d& eta, const Eigen::VectorXd& q,
               Eigen::Ref<Eigen::VectorXd> u) override;
  void advance(const Eigen::VectorXd& u, double dt, Eigen::Ref<StateRows> states) override;

 private:
  void velocityLoop(const double* zeta_base, const Vector6d& eta, Eigen::Ref<Eigen::VectorXd> u);

  std::shared_ptr<EngineStepper> stepper_;
  std::shared_ptr<BasePlant> base_;
  const ThrusterPlant* thrusters_ = nullptr;
  Actuators a_;
  double* ctrl_;
  Vector6d twist_ = Vector6d::Zero();
  Vector6d measured_ = Vector6d::Zero();
  Eigen::Vector3d v_, w_;
  Eigen::VectorXd tau_;  // the controlled rows' generalised force of the velocity loop
  bool velocity_loop_ = false;
};

}  // namespace sim
}  // namespace kinstack
