// The interface of a base model in the simulator (kinstack::sim): actuator commands from the base
// part of zeta, the body twist those commands achieve, and the internal state between steps.
// Frames and units as in the README's Conventions: eta = [x, y, z, roll, pitch, yaw] (world
// position [m], R = Rz(yaw) Ry(pitch) Rx(roll)), body twist v [m/s], w [rad/s] in body axes.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "kinstack/fixed_order.hpp"
#include "kinstack/rotation.hpp"

namespace kinstack {
namespace sim {

/// Scales u uniformly so that |u_i| <= limits_i (keeps the direction of u).
inline void scaleToLimits(Eigen::Ref<Eigen::VectorXd> u, const Eigen::VectorXd& limits) {
  double ratio = 0.0;
  for (Eigen::Index i = 0; i < u.size(); ++i) ratio = std::max(ratio, std::abs(u[i]) / limits[i]);
  if (ratio > 1.0) u /= ratio;
}


/// What the controller's base axes address: 0..2 the roll, pitch, yaw rates, 3..5 body x, y, z.
inline int axisSlot(const std::string& axis) {
  static const char* const kNames[6] = {"roll", "pitch", "yaw", "x", "y", "z"};
  for (int i = 0; i < 6; ++i) {
    if (axis == kNames[i]) return i;
  }
  return -1;
}

/// A base model: commands from the base part of zeta, the body twist those commands achieve,
/// and the internal state that moves between plant steps.
class BasePlant {
 public:
  virtual ~BasePlant() = default;
  /// Actuator commands `u` (size nActuators()) for the base quasi-velocities (axes order).
  virtual void command(const double* zeta_base, const Vector6d& eta, Eigen::Ref<Eigen::VectorXd> u) = 0;
  /// The body twist (v [m/s], w [rad/s], body axes) under commands u at pose eta.
  virtual void twist(const Eigen::VectorXd& u, const Vector6d& eta, Eigen::Vector3d& v, Eigen::Vector3d& w) = 0;
  /// Advances the internal state by dt [s].
  virtual void step(const Eigen::VectorXd& u, double dt) {
    (void)u;
    (void)dt;
  }
  /// Back to the state the model was built with (the car's steering straight, every thruster
  /// healthy, a dynamics model at rest at time 0), as at the start of a run.
  virtual void reset() {}
  /// The internal state as a flat vector (empty for the stateless models), and its inverse.
  virtual Eigen::VectorXd state() const { return {}; }
  virtual void setState(const Eigen::VectorXd& s) { (void)s; }
  int nActuators() const { return n_actuators_; }
  /// The body twist the controller asks for (v [m/s], w [rad/s], body axes): the rates of the
  /// controlled RPY angles as body rates, the controlled body velocities, the rest zero.
  void commandedTwist(const double* zeta_base, const Vector6d& eta, Eigen::Vector3d& v, Eigen::Vector3d& w) const {
    desiredBodyTwist(zeta_base, eta, v, w);
  }
  int nBase() const { return static_cast<int>(slots_.size()); }
  /// The base axes as slots (0..2 roll, pitch, yaw rates; 3..5 body x, y, z).
  const std::vector<int>& slots() const { return slots_; }

 protected:
  BasePlant(std::vector<int> slots, int n_actuators) : slots_(std::move(slots)), n_actuators_(n_actuators) {}
  /// The body twist the controller asks for: the rates of the controlled RPY angles as body
  /// rates, the controlled body velocities; the other components zero.
  void desiredBodyTwist(const double* zeta_base, const Vector6d& eta, Eigen::Vector3d& v, Eigen::Vector3d& w) const {
    double rates[3] = {0.0, 0.0, 0.0};
    v.setZero();
    for (std::size_t i = 0; i < slots_.size(); ++i) {
      if (slots_[i] < 3) {
        rates[slots_[i]] = zeta_base[i];
      } else {
        v[slots_[i] - 3] = zeta_base[i];
      }
    }
    w = rpyRatesToBodyRates(eta[3], eta[4], rates[0], rates[1], rates[2]);
  }
  std::vector<int> slots_;
  int n_actuators_;
};

}  // namespace sim
}  // namespace kinstack
