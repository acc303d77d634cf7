// The kinematic base models of kinstack::sim, one class per model of python/kinstack/bases.py
// (the Python classes build these and hand them to the closed loop): fixed base, Girona500 AUV
// (velocity loop set-points), multirotor, mecanum, unicycle and differential drive, car-like,
// and a thruster vehicle (allocation and saturation).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "kinstack/sim/base_plant.hpp"

namespace kinstack {
namespace sim {

/// bases.FixedBase.
class FixedPlant final : public BasePlant {
 public:
  FixedPlant() : BasePlant({}, 0) {}
  void command(const double*, const Vector6d&, Eigen::Ref<Eigen::VectorXd>) override {}
  void twist(const Eigen::VectorXd&, const Vector6d&, Eigen::Vector3d& v, Eigen::Vector3d& w) override {
    v.setZero();
    w.setZero();
  }
};

/// bases.Girona500: set-points (u, v, w, yaw_rate) of the vehicle's velocity loop.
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

/// bases.Multirotor: velocity loop as a first-order lag, tilt from the horizontal acceleration.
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

/// bases.Mecanum: wheel speeds through the (4 x 3) inverse map, the twist through its
/// pseudo-inverse, both given by the Python object.
class MecanumPlant final : public BasePlant {
 public:
  MecanumPlant(const Eigen::Matrix<double, 4, 3>& inverse, const Eigen::Matrix<double, 3, 4>& forward, double max_wheel_speed)
      : BasePlant({2, 3, 4}, 4), inverse_(inverse), forward_(forward), limits_(Eigen::VectorXd::Constant(4, max_wheel_speed)) {}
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

 private:
  Eigen::Matrix<double, 4, 3> inverse_;
  Eigen::Matrix<double, 3, 4> forward_;
  Eigen::VectorXd limits_;
};

/// bases.Unicycle (forward speed, turn rate) and bases.DifferentialDrive (rim speeds v1, v2:
/// track > 0).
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

/// bases.CarLike: the steering angle follows its command at a bounded rate.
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

 private:
  Params p_;
  double steering_ = 0.0;
};

/// bases.ThrusterVehicle: tau = D nu through the allocation the Python object holds (its
/// healthy thrusters), saturated; the twist from the generalised force of the healthy thrusters.
class ThrusterPlant final : public BasePlant {
 public:
  ThrusterPlant(std::vector<int> slots, const Eigen::MatrixXd& B, const Eigen::MatrixXd& allocation,
                const Eigen::VectorXd& damping, const Eigen::VectorXd& healthy, double max_thrust)
      : BasePlant(std::move(slots), static_cast<int>(B.cols())),
        B_(B),
        allocation_(allocation),
        damping_(damping),
        healthy_(healthy),
        limits_(Eigen::VectorXd::Constant(B.cols(), max_thrust)),
        nu_(B.rows()),
        tau_(B.rows()),
        masked_(B.cols()) {}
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
  /// bases.ThrusterVehicle.allocate: thruster commands for the generalised force tau
  /// (controlled rows), saturated.
  void allocate(const Eigen::VectorXd& tau, Eigen::VectorXd& u) const {
    fixed_order::matvecInto(allocation_, tau, u);
    scaleToLimits(u, limits_);
  }
  /// bases.ThrusterVehicle.generalized_force: B (u * healthy), the controlled rows.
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
  Eigen::MatrixXd B_, allocation_;
  Eigen::VectorXd damping_, healthy_, limits_, nu_, tau_, masked_;
};

}  // namespace sim
}  // namespace kinstack
