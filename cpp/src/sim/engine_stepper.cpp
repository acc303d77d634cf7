#include "kinstack/sim/engine_stepper.hpp"

#include <cmath>
#include <utility>

#include "kinstack/errors.hpp"

namespace kinstack {
namespace sim {

namespace {

// The rotation of a unit quaternion (w, x, y, z).
Eigen::Matrix3d rotationOf(const double* q) {
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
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
  if ((f_.water || f_.attitude_hold) && (s_.base_qpos < 0 || s_.vehicle_wrench == nullptr)) {
    throw InvalidArgument("EngineStepper: forces on the vehicle need a free base and its wrench");
  }
  if (!contacts_.empty() && s_.sensordata == nullptr) throw InvalidArgument("EngineStepper: contact sensors need sensordata");
}

void EngineStepper::run(double dt, Eigen::Ref<StateRows> states) {
  const Eigen::Index nj = static_cast<Eigen::Index>(s_.joint_qpos.size());
  if (states.cols() != 6 + nj) throw ShapeError("EngineStepper.run: states need 6 + n_joints columns");
  for (Eigen::Index k = 0; k < states.rows(); ++k) {
    if (f_.water || f_.attitude_hold) applyForces();
    step_(model_, data_);
    time_ += dt;
    ++steps_;
    watchContacts();
    states.row(k).head<6>() = eta().transpose();
    for (Eigen::Index j = 0; j < nj; ++j) states(k, 6 + j) = s_.qpos[s_.joint_qpos[static_cast<std::size_t>(j)]];
  }
}

Vector6d EngineStepper::eta() {
  if (s_.base_qpos < 0) return fixed_eta_;
  const double* p = s_.qpos + s_.base_qpos;
  const Eigen::Vector3d rpy = rpyFromRotation(rotationOf(p + 3));
  yaw_ += std::remainder(rpy[2] - yaw_, 2.0 * M_PI);
  Vector6d eta;
  eta << p[0], p[1], p[2], rpy[0], rpy[1], yaw_;
  return eta;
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
  if (f_.attitude_hold) {
    const Eigen::Vector3d rpy = rpyFromRotation(R);
    tau[3] -= f_.kp[0] * rpy[0] + f_.kd[0] * w[0];
    tau[4] -= f_.kp[1] * rpy[1] + f_.kd[1] * w[1];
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

}  // namespace sim
}  // namespace kinstack
