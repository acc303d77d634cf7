#include "kinstack/sim/engine_stepper.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <utility>

#include "kinstack/errors.hpp"
#include "kinstack/sim/kinematic_bases.hpp"

namespace kinstack {
namespace sim {

namespace {

// The rotation of a unit quaternion (w, x, y, z).
Eigen::Matrix3d rotationOf(const double* q) {
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
}

// A rotor loop's parameters and its rotors' ctrl indices, checked once at construction.
void checkRotorLoop(const VehicleForces& f, const EngineState& s) {
  const RotorLoop& r = f.rotors;
  if (r.ctrl.size() != 4 || s.ctrl == nullptr) throw InvalidArgument("EngineStepper: the rotor loop needs four rotors and ctrl");
  for (const int i : r.ctrl) {
    if (i < 0 || i >= s.n_actuators) throw InvalidArgument("EngineStepper: a rotor's ctrl index is outside the engine's");
  }
  const bool positive = (r.kp.array() > 0).all() && (r.kd.array() > 0).all() && r.max_thrust > 0 && r.mass > 0 && r.gravity > 0 && r.velocity_time_constant > 0 &&
                        r.integral_time > 0 && r.attitude_integral_time > 0 && r.yaw_gain >= 0;
  if (!r.mixer.allFinite() || !positive || !(r.max_tilt > 0 && r.max_tilt < 1.5)) {
    throw InvalidArgument("EngineStepper: the rotor loop's mixer, limits, mass, gravity and gains must be finite and positive");
  }
}

}  // namespace

EngineStepper::EngineStepper(EngineStepFunction step, const void* model, void* data, EngineState state,
                             VehicleForces forces, std::vector<ContactWatch> contacts, const Vector6d& fixed_eta)
    : step_(step),
      model_(model),
      data_(data),
      s_(std::move(state)),
      f_(std::move(forces)),
      contacts_(std::move(contacts)),
      fixed_eta_(fixed_eta),
      yaw_(fixed_eta[5]) {
  if (step_ == nullptr || model_ == nullptr || data_ == nullptr || s_.qpos == nullptr || s_.qvel == nullptr) {
    throw InvalidArgument("EngineStepper: the engine's step, model, data, qpos and qvel must be given");
  }
  if ((f_.water || f_.rotors.enabled) && (s_.base_qpos < 0 || s_.planar || s_.vehicle_wrench == nullptr)) {
    throw InvalidArgument("EngineStepper: forces on the vehicle need a free base and its wrench");
  }
  if (f_.rotors.enabled) checkRotorLoop(f_, s_);
  if (!contacts_.empty() && s_.sensordata == nullptr) throw InvalidArgument("EngineStepper: contact sensors need sensordata");
  if (s_.n_actuators < 0 || (s_.n_actuators > 0 && s_.actuator_force == nullptr)) {
    throw InvalidArgument("EngineStepper: actuator forces need their array");
  }
  peak_ = Eigen::VectorXd::Zero(s_.n_actuators);
}

void EngineStepper::run(double dt, Eigen::Ref<StateRows> states) {
  const Eigen::Index nj = static_cast<Eigen::Index>(s_.joint_qpos.size());
  if (states.cols() != 6 + nj) throw ShapeError("EngineStepper.run: states need 6 + n_joints columns");
  for (Eigen::Index k = 0; k < states.rows(); ++k) {
    if (f_.water) applyForces();
    if (f_.rotors.enabled) flyRotors(dt);
    const auto started = std::chrono::steady_clock::now();
    step_(model_, data_);
    engine_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    time_ += dt;
    ++steps_;
    if (s_.warned != nullptr && *s_.warned != 0.0) {
      throw InvalidArgument("EngineStepper: the engine warned at its step " + std::to_string(steps_) +
                            " (a diverged step); its state is no longer the run's");
    }
    watchContacts();
    for (int i = 0; i < s_.n_actuators; ++i) peak_[i] = std::fmax(peak_[i], std::abs(s_.actuator_force[i]));
    states.row(k).head<6>() = eta().transpose();
    for (Eigen::Index j = 0; j < nj; ++j) states(k, 6 + j) = s_.qpos[s_.joint_qpos[static_cast<std::size_t>(j)]];
    if (!states.row(k).allFinite()) {
      throw InvalidArgument("EngineStepper: the engine's state became non-finite at its step " + std::to_string(steps_));
    }
  }
}

Vector6d EngineStepper::eta() {
  if (s_.base_qpos < 0) return fixed_eta_;
  const double* p = s_.qpos + s_.base_qpos;
  if (s_.planar) {
    Vector6d eta = fixed_eta_;
    eta[0] = p[0];
    eta[1] = p[1];
    eta[5] = p[2];  // (a hinge's angle: continuous already)
    return eta;
  }
  const Eigen::Vector3d rpy = rpyFromRotation(rotationOf(p + 3));
  yaw_ += std::remainder(rpy[2] - yaw_, 2.0 * M_PI);
  Vector6d eta;
  eta << p[0], p[1], p[2], rpy[0], rpy[1], yaw_;
  return eta;
}

// The multirotor's flight controller (see RotorLoop): velocity loop, tilt and collective
// thrust, attitude PD and yaw-rate loop, then the mixer; what flies the vehicle is MuJoCo's
// rotor forces, so saturation and the arm's reaction act as on a real one.
void EngineStepper::flyRotors(double dt) {
  const RotorLoop& r = f_.rotors;
  const double* p = s_.qpos + s_.base_qpos;
  const Eigen::Matrix3d R = rotationOf(p + 3);
  const Eigen::Vector3d rpy = rpyFromRotation(R);
  const double c = std::cos(rpy[2]), s = std::sin(rpy[2]);
  const Eigen::Map<const Eigen::Vector3d> v(s_.qvel + s_.base_qvel);  // world axes
  const Eigen::Map<const Eigen::Vector3d> w(s_.qvel + s_.base_qvel + 3);  // body axes
  // The PI velocity loop in the heading frame (yaw only): the acceleration it asks for. The
  // integral is bounded to what the largest tilt (and a tenth of g vertically) can give.
  const Eigen::Vector3d e(setpoints_[0] - (c * v[0] + s * v[1]), setpoints_[1] - (-s * v[0] + c * v[1]), setpoints_[2] - v[2]);
  velocity_integral_ += e * dt;
  const double bound_h = r.integral_time * r.velocity_time_constant * r.gravity * std::tan(r.max_tilt);
  const double bound_v = r.integral_time * r.velocity_time_constant * 0.1 * r.gravity;
  for (int i = 0; i < 3; ++i) velocity_integral_[i] = std::clamp(velocity_integral_[i], -(i < 2 ? bound_h : bound_v), i < 2 ? bound_h : bound_v);
  const Eigen::Vector3d a = (e + velocity_integral_ / r.integral_time) / r.velocity_time_constant;
  const double ax = a[0], ay = a[1], az = a[2];
  // The horizontal part by tilting the thrust (as the kinematic model's targets), the vertical
  // part by the collective thrust, which the present tilt projects.
  const double pitch = std::clamp(std::atan2(ax, r.gravity), -r.max_tilt, r.max_tilt);
  const double roll = std::clamp(-std::atan2(ay, r.gravity), -r.max_tilt, r.max_tilt);
  const double up = std::max(R(2, 2), 0.2);  // body z's vertical component (the thrust's share that lifts)
  Eigen::Vector4d wrench;
  wrench[0] = std::max(0.0, r.mass * (r.gravity + az) / up);
  const Eigen::Vector2d tilt_error(rpy[0] - roll, rpy[1] - pitch);
  attitude_integral_ += tilt_error * dt;
  const double bound = r.attitude_integral_time * r.max_tilt;
  for (int i = 0; i < 2; ++i) attitude_integral_[i] = std::clamp(attitude_integral_[i], -bound, bound);
  wrench[1] = -r.kp[0] * (tilt_error[0] + attitude_integral_[0] / r.attitude_integral_time) - r.kd[0] * w[0];
  wrench[2] = -r.kp[1] * (tilt_error[1] + attitude_integral_[1] / r.attitude_integral_time) - r.kd[1] * w[1];
  wrench[3] = r.yaw_gain * (setpoints_[3] - w[2]);
  const Eigen::Vector4d thrusts = r.mixer * wrench;
  for (int i = 0; i < 4; ++i) s_.ctrl[r.ctrl[static_cast<std::size_t>(i)]] = std::clamp(thrusts[i], 0.0, r.max_thrust);
}

void EngineStepper::bodyTwist(Vector6d& nu) const {
  if (s_.base_qpos < 0 || s_.planar || s_.base_qvel < 0) {
    nu.setZero();
    return;
  }
  const Eigen::Matrix3d R = rotationOf(s_.qpos + s_.base_qpos + 3);
  nu.head<3>() = R.transpose() * Eigen::Map<const Eigen::Vector3d>(s_.qvel + s_.base_qvel);  // world -> body axes
  nu.tail<3>() = Eigen::Map<const Eigen::Vector3d>(s_.qvel + s_.base_qvel + 3);           // body axes already
}

// The water's damping (on the velocity of the centre of mass relative to the current, body axes)
// and the attitude loop, as the vehicle's applied wrench (world axes, at its centre of mass).
void EngineStepper::applyForces() {
  const Eigen::Matrix3d R = rotationOf(s_.qpos + s_.base_qpos + 3);
  const Eigen::Map<const Eigen::Vector3d> v_origin(s_.qvel + s_.base_qvel);  // world axes
  const Eigen::Map<const Eigen::Vector3d> w(s_.qvel + s_.base_qvel + 3);     // body axes
  Vector6d nu;
  nu.head<3>() = R.transpose() * v_origin + w.cross(f_.center_of_mass);
  nu.tail<3>() = w;
  Vector6d tau = Vector6d::Zero();
  if (f_.water) {
    if (f_.current) nu.head<3>() -= R.transpose() * f_.current->velocity(time_);
    tau = -(f_.linear + f_.quadratic.cwiseProduct(nu.cwiseAbs())).cwiseProduct(nu);
  }
  Eigen::Map<Vector6d> wrench(s_.vehicle_wrench);
  wrench.head<3>() = R * tau.head<3>();
  wrench.tail<3>() = R * tau.tail<3>();
}

void EngineStepper::watchContacts() {
  for (ContactWatch& c : contacts_) {
    if (s_.sensordata[c.found] <= 0.0) continue;
    if (c.first_step < 0) c.first_step = steps_;
    ++c.steps;
    c.max_penetration = std::fmax(c.max_penetration, -s_.sensordata[c.dist]);
  }
}

EnginePlant::EnginePlant(std::shared_ptr<EngineStepper> stepper, std::shared_ptr<BasePlant> base, Actuators actuators,
                         double* ctrl, int n_ctrl)
    : stepper_(std::move(stepper)), base_(std::move(base)), a_(std::move(actuators)), ctrl_(ctrl) {
  if (!stepper_ || ctrl_ == nullptr || n_ctrl < 0) throw InvalidArgument("EnginePlant: the stepper and ctrl must be given");
  for (const auto* ids : {&a_.arm, &a_.base}) {
    for (const int i : *ids) {
      if (i < 0 || i >= n_ctrl) throw InvalidArgument("EnginePlant: an actuator index is outside the engine's");
    }
  }
  for (const int k : a_.base_dof) {
    if (k < 0 || k > 5) throw InvalidArgument("EnginePlant: base_dof entries are body DOF 0..5");
  }
  const bool any_base = a_.drive != BaseDrive::None;
  if (any_base != static_cast<bool>(base_)) throw InvalidArgument("EnginePlant: a base drive needs a base model, and only then");
  if (a_.drive == BaseDrive::Thrusters && static_cast<int>(a_.base.size()) != base_->nActuators()) {
    throw InvalidArgument("EnginePlant: one engine actuator per thruster");
  }
  if (a_.drive == BaseDrive::BaseTwist && a_.base_dof.size() != a_.base.size()) {
    throw InvalidArgument("EnginePlant: one body DOF per autopilot actuator");
  }
  if (a_.drive == BaseDrive::Linear &&
      (a_.map.rows() != static_cast<Eigen::Index>(a_.base.size()) || a_.map.cols() != base_->nActuators())) {
    throw ShapeError("EnginePlant: the map has one row per base actuator and one column per command");
  }
  if ((a_.drive == BaseDrive::Rotors) != stepper_->flownByRotors() ||
      (a_.drive == BaseDrive::Rotors && base_->nActuators() != 4)) {
    throw InvalidArgument("EnginePlant: the rotors drive needs a stepper with a rotor loop and four set-points, and only it");
  }
  thrusters_ = dynamic_cast<const ThrusterPlant*>(base_.get());
  if (!a_.velocity_gain.allFinite() || (a_.velocity_gain.array() < 0.0).any()) {
    throw InvalidArgument("EnginePlant: velocity_gain must be six finite values >= 0");
  }
  velocity_loop_ = (a_.velocity_gain.array() > 0.0).any();
  if (velocity_loop_ && (a_.drive != BaseDrive::Thrusters || thrusters_ == nullptr)) {
    throw InvalidArgument("EnginePlant: a velocity loop (velocity_gain) needs a thruster vehicle (drive thrusters)");
  }
  tau_ = Eigen::VectorXd::Zero(base_ ? base_->nBase() : 0);
}

// The thruster vehicle's velocity loop: the damping's feed-forward D nu_cmd, as the open-loop
// allocation gives, plus K (nu_cmd - nu) on the engine's measured twist, for each controlled row.
void EnginePlant::velocityLoop(const double* zeta_base, const Vector6d& eta, Eigen::Ref<Eigen::VectorXd> u) {
  base_->commandedTwist(zeta_base, eta, v_, w_);
  twist_ << v_, w_;
  stepper_->bodyTwist(measured_);
  const std::vector<int>& slots = base_->slots();
  for (std::size_t i = 0; i < slots.size(); ++i) {
    const int k = slots[i] < 3 ? 3 + slots[i] : slots[i] - 3;  // slot (roll, pitch, yaw, x, y, z) -> body DOF [v; w]
    const auto r = static_cast<Eigen::Index>(i);
    tau_[r] = thrusters_->damping()[r] * twist_[k] + a_.velocity_gain[k] * (twist_[k] - measured_[k]);
  }
  thrusters_->allocate(tau_, u);
}

void EnginePlant::command(const Eigen::VectorXd& zeta, const Vector6d& eta, const Eigen::VectorXd& q,
                          Eigen::Ref<Eigen::VectorXd> u) {
  (void)q;
  const int nb = base_ ? base_->nBase() : 0;
  if (zeta.size() != nb + static_cast<Eigen::Index>(a_.arm.size())) {
    throw ShapeError("EnginePlant.command: zeta has " + std::to_string(zeta.size()) + " entries, the plant " +
                     std::to_string(nb) + " base axes and " + std::to_string(a_.arm.size()) + " joints");
  }
  if (u.size() != nActuators()) throw ShapeError("EnginePlant.command: u must have nActuators() entries");
  for (std::size_t j = 0; j < a_.arm.size(); ++j) ctrl_[a_.arm[j]] = zeta[nb + static_cast<Eigen::Index>(j)];
  if (!base_) return;
  if (velocity_loop_) {
    velocityLoop(zeta.data(), eta, u);
  } else {
    base_->command(zeta.data(), eta, u);
  }
  switch (a_.drive) {
    case BaseDrive::Thrusters:
      for (std::size_t i = 0; i < a_.base.size(); ++i) {
        const auto k = static_cast<Eigen::Index>(i);
        ctrl_[a_.base[i]] = thrusters_ != nullptr ? u[k] * thrusters_->healthy()[k] : u[k];
      }
      break;
    case BaseDrive::BaseTwist:
      base_->twist(u, eta, v_, w_);
      twist_ << v_, w_;
      for (std::size_t i = 0; i < a_.base.size(); ++i) ctrl_[a_.base[i]] = twist_[a_.base_dof[i]];
      break;
    case BaseDrive::Rotors:
      stepper_->setRotorSetpoints(Eigen::Vector4d(u[0], u[1], u[2], u[3]));
      break;
    case BaseDrive::Linear:
      for (std::size_t i = 0; i < a_.base.size(); ++i) {
        ctrl_[a_.base[i]] = a_.map.row(static_cast<Eigen::Index>(i)).dot(u);
      }
      break;
    case BaseDrive::None:
      break;
  }
}

void EnginePlant::advance(const Eigen::VectorXd& u, double dt, Eigen::Ref<StateRows> states) {
  // The commands are held in the engine's ctrl since command(); the base model's own state (a
  // car's steering, which its next command starts from) moves as in the kinematic plant.
  if (base_) {
    for (Eigen::Index s = 0; s < states.rows(); ++s) base_->step(u, dt);
  }
  stepper_->run(dt, states);
}

}  // namespace sim
}  // namespace kinstack
