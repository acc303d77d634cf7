// The kinematic base models of kinstack::sim (lecture 4, section 2.1), written once: the Python
// classes of kinstack.bases hold their parameters and call these. Fixed base, Girona500 AUV
// (velocity loop set-points), multirotor, mecanum, unicycle and differential drive, car-like,
// and a redundant thruster vehicle (weighted allocation, saturation, failures).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "kinstack/errors.hpp"
#include "kinstack/sim/base_plant.hpp"
#include "kinstack/sim/pseudo_inverse.hpp"

namespace kinstack {
namespace sim {

/// No base motion (a fixed-base arm).
class FixedPlant final : public BasePlant {
 public:
  FixedPlant() : BasePlant({}, 0) {}
  void command(const double*, const Vector6d&, Eigen::Ref<Eigen::VectorXd>) override {}
  void twist(const Eigen::VectorXd&, const Vector6d&, Eigen::Vector3d& v, Eigen::Vector3d& w) override {
    v.setZero();
    w.setZero();
  }
};

/// Holonomic AUV, 4 controlled DOF (yaw, x, y, z): the set-points (u, v, w [m/s], yaw_rate
/// [rad/s]) of the vehicle's velocity loop, scaled uniformly to max_linear and max_yaw_rate.
/// Roll and pitch keep their trim; the heading rate maps to the body rates E(roll, pitch) [0, 0, r].
class Girona500Plant final : public BasePlant {
 public:
  Girona500Plant(double max_linear, double max_yaw_rate) : BasePlant({2, 3, 4, 5}, 4), limits_(4) {
    limits_ << max_linear, max_linear, max_linear, max_yaw_rate;
  }
  void command(const double* z, const Vector6d&, Eigen::Ref<Eigen::VectorXd> u) override {
    u << z[1], z[2], z[3], z[0];
    scaleToLimits(u, limits_);
  }
  void twist(const Eigen::VectorXd& u, const Vector6d& eta, Eigen::Vector3d& v, Eigen::Vector3d& w) override {
    v = u.head<3>();
    w = rpyRatesToBodyRates(eta[3], eta[4], 0.0, 0.0, u[3]);
  }

 private:
  Eigen::VectorXd limits_;
};

/// Velocity-controlled multirotor (world z up), 4 controlled DOF: the heading-frame velocity and
/// the yaw rate. The velocity follows its set-point as a first-order lag; the horizontal
/// acceleration a asks for pitch = atan(a_x / g), roll = -atan(a_y / g) (at most max_tilt), which
/// the attitude follows with attitude_time_constant.
class MultirotorPlant final : public BasePlant {
 public:
  struct Params {
    double max_speed, max_vertical_speed, max_yaw_rate, max_tilt, velocity_time_constant, attitude_time_constant,
        gravity;
  };
  explicit MultirotorPlant(const Params& p) : BasePlant({2, 3, 4, 5}, 4), p_(p) {}
  void command(const double* z, const Vector6d& eta, Eigen::Ref<Eigen::VectorXd> u) override {
    Eigen::Vector3d v, w;
    desiredBodyTwist(z, eta, v, w);
    const Eigen::Matrix3d M = fixed_order::matmul(heading(eta[5]).transpose(), rotationFromRpy(eta[3], eta[4], eta[5]));
    const Eigen::Vector3d vh = fixed_order::matvec(M, v);
    u << vh[0], vh[1], vh[2], z[0];
    const double horizontal = std::hypot(u[0], u[1]);
    double scale = 1.0;
    scale = std::min(scale, horizontal > 0 ? p_.max_speed / horizontal : 1.0);
    scale = std::min(scale, u[2] != 0.0 ? p_.max_vertical_speed / std::abs(u[2]) : 1.0);
    scale = std::min(scale, u[3] != 0.0 ? p_.max_yaw_rate / std::abs(u[3]) : 1.0);
    u *= scale;
  }
  void twist(const Eigen::VectorXd& u, const Vector6d& eta, Eigen::Vector3d& v, Eigen::Vector3d& w) override {
    eta_ = eta;  // the simulator calls twist, then step
    double roll = 0.0, pitch = 0.0;
    Eigen::Vector3d v_set;
    targets(u, eta, v_set, roll, pitch);
    v = fixed_order::matvec(Eigen::Matrix3d(rotationFromRpy(eta[3], eta[4], eta[5]).transpose()), velocity_);
    w = rpyRatesToBodyRates(eta[3], eta[4], (roll - eta[3]) / p_.attitude_time_constant,
                            (pitch - eta[4]) / p_.attitude_time_constant, u[3]);
  }
  void step(const Eigen::VectorXd& u, double dt) override {
    double roll = 0.0, pitch = 0.0;
    Eigen::Vector3d v_set;
    targets(u, eta_, v_set, roll, pitch);
    velocity_ = velocity_ + (v_set - velocity_) * std::min(1.0, dt / p_.velocity_time_constant);
  }
  /// [velocity (world, 3); the eta of the last twist (6)].
  Eigen::VectorXd state() const override {
    Eigen::VectorXd s(9);
    s << velocity_, eta_;
    return s;
  }
  void setState(const Eigen::VectorXd& s) override {
    velocity_ = s.head<3>();
    eta_ = s.tail<6>();
  }
  void reset() override {
    velocity_.setZero();
    eta_.setZero();
  }
  /// The velocity, world axes [m/s].
  const Eigen::Vector3d& velocity() const { return velocity_; }

 private:
  static Eigen::Matrix3d heading(double yaw) {
    const double c = std::cos(yaw), s = std::sin(yaw);
    Eigen::Matrix3d H;
    H << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
    return H;
  }
  void targets(const Eigen::VectorXd& u, const Vector6d& eta, Eigen::Vector3d& v_set, double& roll, double& pitch) const {
    const Eigen::Matrix3d H = heading(eta[5]);
    v_set = fixed_order::matvec(H, u.head<3>());
    const Eigen::Vector3d accel = fixed_order::matvec(Eigen::Matrix3d(H.transpose()), Eigen::Vector3d((v_set - velocity_) / p_.velocity_time_constant));
    pitch = std::min(std::max(std::atan2(accel[0], p_.gravity), -p_.max_tilt), p_.max_tilt);
    roll = std::min(std::max(-std::atan2(accel[1], p_.gravity), -p_.max_tilt), p_.max_tilt);
  }
  Params p_;
  Eigen::Vector3d velocity_ = Eigen::Vector3d::Zero();
  Vector6d eta_ = Vector6d::Zero();
};

/// Holonomic mecanum base with four Swedish wheels (FL, FR, RL, RR), 3 DOF (yaw, x, y): wheel
/// speeds [rad/s] w_i = (v_x -+ v_y -+ (lx + ly) w_z) / r (45-degree rollers), the body twist from
/// them through the pseudo-inverse of that map.
class MecanumPlant final : public BasePlant {
 public:
  /// wheel_radius r, half_length lx, half_width ly [m]; max_wheel_speed [rad/s]. Throws
  /// InvalidArgument when the wheel map is degenerate (a tiny radius).
  MecanumPlant(double wheel_radius, double half_length, double half_width, double max_wheel_speed)
      : BasePlant({2, 3, 4}, 4), limits_(Eigen::VectorXd::Constant(4, max_wheel_speed)) {
    const double k = half_length + half_width;
    inverse_ << 1, -1, -k, 1, 1, k, 1, 1, -k, 1, -1, k;
    inverse_ /= wheel_radius;
    if (!inverse_.allFinite() || inverse_.cwiseAbs().maxCoeff() > 1e12) {
      throw InvalidArgument("mecanum geometry (wheel_radius " + std::to_string(wheel_radius) + ", half_length " +
                            std::to_string(half_length) + ", half_width " + std::to_string(half_width) +
                            ") gives a degenerate wheel matrix");
    }
    forward_ = pseudoInverse(inverse_);
  }
  void command(const double* z, const Vector6d& eta, Eigen::Ref<Eigen::VectorXd> u) override {
    Eigen::Vector3d v, w;
    desiredBodyTwist(z, eta, v, w);
    u = fixed_order::matvec(inverse_, Eigen::Vector3d(v[0], v[1], w[2]));
    scaleToLimits(u, limits_);
  }
  void twist(const Eigen::VectorXd& u, const Vector6d&, Eigen::Vector3d& v, Eigen::Vector3d& w) override {
    const Eigen::Vector3d t = fixed_order::matvec(forward_, u);
    v << t[0], t[1], 0.0;
    w << 0.0, 0.0, t[2];
  }
  /// Wheel speeds from (v_x, v_y, w_z): 4 x 3. Its pseudo-inverse, the twist from wheel speeds: 3 x 4.
  const Eigen::Matrix<double, 4, 3>& inverseMap() const { return inverse_; }
  const Eigen::Matrix<double, 3, 4>& forwardMap() const { return forward_; }

 private:
  Eigen::Matrix<double, 4, 3> inverse_;
  Eigen::Matrix<double, 3, 4> forward_;
  Eigen::VectorXd limits_;
};

/// Non-holonomic unicycle, 2 DOF (yaw, x): actuators forward speed v [m/s] and turn rate w
/// [rad/s]; or, with track L > 0, a differential drive: rim speeds v1 (left), v2 (right) [m/s],
/// v = (v1 + v2) / 2, w = (v2 - v1) / L.
class UnicyclePlant final : public BasePlant {
 public:
  /// Unicycle: limits (max_speed, max_turn_rate), track 0. Differential drive: track > 0,
  /// limits (max_wheel_speed, max_wheel_speed).
  UnicyclePlant(double limit0, double limit1, double track) : BasePlant({2, 3}, 2), limits_(2), track_(track) {
    limits_ << limit0, limit1;
  }
  void command(const double* z, const Vector6d& eta, Eigen::Ref<Eigen::VectorXd> u) override {
    Eigen::Vector3d v, w;
    desiredBodyTwist(z, eta, v, w);
    if (track_ > 0) {
      u << v[0] - w[2] * track_ / 2, v[0] + w[2] * track_ / 2;
    } else {
      u << v[0], w[2];
    }
    scaleToLimits(u, limits_);
  }
  void twist(const Eigen::VectorXd& u, const Vector6d&, Eigen::Vector3d& v, Eigen::Vector3d& w) override {
    if (track_ > 0) {
      v << (u[0] + u[1]) / 2, 0.0, 0.0;
      w << 0.0, 0.0, (u[1] - u[0]) / track_;
    } else {
      v << u[0], 0.0, 0.0;
      w << 0.0, 0.0, u[1];
    }
  }

 private:
  Eigen::VectorXd limits_;
  double track_;
};

/// Car-like, rear-wheel drive, 2 DOF (yaw, x): actuators speed v [m/s] and steering angle alpha
/// [rad]; theta_dot = v tan(alpha) / L. The yaw-rate command becomes alpha = atan(L psi_dot / v)
/// (held below min_speed), limited to max_steering and reached at max_steering_rate.
class CarLikePlant final : public BasePlant {
 public:
  struct Params {
    double wheelbase, max_speed, max_steering, max_steering_rate, min_speed;
  };
  explicit CarLikePlant(const Params& p) : BasePlant({2, 3}, 2), p_(p) {}
  void command(const double* z, const Vector6d& eta, Eigen::Ref<Eigen::VectorXd> u) override {
    Eigen::Vector3d v, w;
    desiredBodyTwist(z, eta, v, w);
    const double speed = std::min(std::max(v[0], -p_.max_speed), p_.max_speed);
    const double alpha = std::abs(speed) > p_.min_speed ? std::atan(p_.wheelbase * w[2] / speed) : steering_;
    u << speed, std::min(std::max(alpha, -p_.max_steering), p_.max_steering);
  }
  void step(const Eigen::VectorXd& u, double dt) override {
    const double change = std::min(std::max(u[1] - steering_, -p_.max_steering_rate * dt), p_.max_steering_rate * dt);
    steering_ += change;
  }
  void twist(const Eigen::VectorXd& u, const Vector6d&, Eigen::Vector3d& v, Eigen::Vector3d& w) override {
    v << u[0], 0.0, 0.0;
    w << 0.0, 0.0, u[0] * std::tan(steering_) / p_.wheelbase;
  }
  /// [steering angle [rad]].
  Eigen::VectorXd state() const override { return Eigen::VectorXd::Constant(1, steering_); }
  void setState(const Eigen::VectorXd& s) override { steering_ = s[0]; }
  void reset() override { steering_ = 0.0; }
  /// The steering angle [rad].
  double steering() const { return steering_; }

 private:
  Params p_;
  double steering_ = 0.0;
};

/// Redundant vehicle: more thrusters than controlled DOF. Thruster i at body position p_i [m],
/// pushing along d_i, gives the column [d_i; p_i x d_i] of the 6 x n configuration matrix (forces
/// [N], torques [N m] per unit command); the controlled DOF select its rows B. Each DOF is a
/// linear damper, tau = D nu, and the allocation is the weighted pseudo-inverse
/// u = W^-1 B^T (B W^-1 B^T)^+ tau over the healthy thrusters, scaled uniformly to max_thrust.
/// fail(i) removes thruster i and redoes the allocation over the others.
class ThrusterPlant final : public BasePlant {
 public:
  /// slots: the controlled axes (0..2 roll, pitch, yaw; 3..5 x, y, z); positions and directions
  /// (3 x n, body frame; directions need not be unit); damping (one per axis, > 0); weights (one
  /// per thruster, > 0). Throws InvalidArgument when B cannot actuate every controlled DOF.
  ThrusterPlant(std::vector<int> slots, const Eigen::Matrix3Xd& positions, const Eigen::Matrix3Xd& directions,
                const Eigen::VectorXd& damping, const Eigen::VectorXd& weights, double max_thrust)
      : BasePlant(std::move(slots), static_cast<int>(positions.cols())),
        B_full_(6, positions.cols()),
        damping_(damping),
        weights_(weights),
        healthy_(Eigen::VectorXd::Ones(positions.cols())),
        limits_(Eigen::VectorXd::Constant(positions.cols(), max_thrust)),
        nu_(static_cast<Eigen::Index>(slots_.size())),
        tau_(static_cast<Eigen::Index>(slots_.size())),
        masked_(positions.cols()) {
    const Eigen::Index n = positions.cols();
    if (directions.cols() != n || weights.size() != n || damping.size() != static_cast<Eigen::Index>(slots_.size())) {
      throw InvalidArgument("thrusters: one position, direction and weight per thruster, one damping per axis");
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector3d d = directions.col(i) / fixed_order::norm(directions.col(i));
      const Eigen::Vector3d p = positions.col(i);
      B_full_.col(i) << d, p[1] * d[2] - p[2] * d[1], p[2] * d[0] - p[0] * d[2], p[0] * d[1] - p[1] * d[0];
    }
    B_.resize(static_cast<Eigen::Index>(slots_.size()), n);
    for (std::size_t r = 0; r < slots_.size(); ++r) {  // B_full rows: x, y, z, roll, pitch, yaw
      const int s = slots_[r];
      B_.row(static_cast<Eigen::Index>(r)) = B_full_.row(s < 3 ? 3 + s : s - 3);
    }
    updateAllocation();
    if (numericalRank(B_) < B_.rows()) {
      throw InvalidArgument("the thrusters cannot actuate every controlled DOF (B has too low a rank)");
    }
  }
  /// Thruster i stops producing thrust; the allocation is redone over the others.
  void fail(Eigen::Index i) {
    if (i < 0 || i >= healthy_.size()) {
      throw InvalidArgument("thruster index " + std::to_string(i) + " out of range (0 to " +
                            std::to_string(healthy_.size() - 1) + ")");
    }
    healthy_[i] = 0.0;
    updateAllocation();
  }
  void reset() override {
    healthy_.setOnes();
    updateAllocation();
  }
  /// [healthy (1 or 0, one per thruster)].
  Eigen::VectorXd state() const override { return healthy_; }
  void setState(const Eigen::VectorXd& s) override {
    healthy_ = s;
    updateAllocation();
  }
  /// The 6 x n configuration matrix, its controlled rows B, the allocation (n x axes), the
  /// health of each thruster (1 or 0).
  const Eigen::MatrixXd& fullConfiguration() const { return B_full_; }
  const Eigen::MatrixXd& configuration() const { return B_; }
  const Eigen::MatrixXd& allocation() const { return allocation_; }
  const Eigen::VectorXd& healthy() const { return healthy_; }
  const Eigen::VectorXd& damping() const { return damping_; }
  void command(const double* z, const Vector6d& eta, Eigen::Ref<Eigen::VectorXd> u) override {
    Eigen::Vector3d v, w;
    desiredBodyTwist(z, eta, v, w);
    for (std::size_t i = 0; i < slots_.size(); ++i) {
      const int s = slots_[i];
      nu_[static_cast<Eigen::Index>(i)] = s < 3 ? w[s] : v[s - 3];
    }
    tau_ = damping_.cwiseProduct(nu_);
    fixed_order::matvecInto(allocation_, tau_, u);
    scaleToLimits(u, limits_);
  }
  /// Thruster commands for the generalised force tau (controlled rows), saturated.
  void allocate(const Eigen::VectorXd& tau, Eigen::Ref<Eigen::VectorXd> u) const {
    fixed_order::matvecInto(allocation_, tau, u);
    scaleToLimits(u, limits_);
  }
  /// The generalised force of the healthy thrusters, B (u * healthy), controlled rows.
  void generalizedForce(const Eigen::VectorXd& u, Eigen::VectorXd& tau) {
    masked_ = u.cwiseProduct(healthy_);
    fixed_order::matvecInto(B_, masked_, tau);
  }
  void twist(const Eigen::VectorXd& u, const Vector6d&, Eigen::Vector3d& v, Eigen::Vector3d& w) override {
    generalizedForce(u, nu_);
    nu_.array() /= damping_.array();
    v.setZero();
    w.setZero();
    for (std::size_t i = 0; i < slots_.size(); ++i) {
      const int s = slots_[i];
      (s < 3 ? w[s] : v[s - 3]) = nu_[static_cast<Eigen::Index>(i)];
    }
  }

 private:
  // W^-1 B^T (B W^-1 B^T)^+ with W^-1 = diag(healthy_i / w_i), in the fixed order.
  void updateAllocation() {
    Eigen::MatrixXd Winv = Eigen::MatrixXd::Zero(B_.cols(), B_.cols());
    for (Eigen::Index i = 0; i < B_.cols(); ++i) Winv(i, i) = healthy_[i] != 0.0 ? 1.0 / weights_[i] : 0.0;
    const Eigen::MatrixXd Bt = B_.transpose();
    allocation_ = fixed_order::matmul(fixed_order::matmul(Winv, Bt), pseudoInverse(fixed_order::matmul(fixed_order::matmul(B_, Winv), Bt)));
  }
  Eigen::MatrixXd B_full_, B_, allocation_;
  Eigen::VectorXd damping_, weights_, healthy_, limits_, nu_, tau_, masked_;
};

}  // namespace sim
}  // namespace kinstack
