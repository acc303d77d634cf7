// The simulator's base models in C++ (kinstack.sim's fast path): each mirrors the class of the
// same name in python/kinstack/bases.py operation for operation, so that a run gives the numbers
// the Python classes give (to rounding). See bases.py for the models, their frames and units.
//
// A plant is built from its Python object's parameters and state at the start of a stretch of
// simulation and gives its state back at the end (kinstack.sim does both), so that the Python
// object stays the one truth between stretches (an event such as ThrusterVehicle.fail works on
// it as usual).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "kinstack/errors.hpp"
#include "kinstack/rotation.hpp"

namespace kinstack {
namespace bindings {
namespace plants {

/// Body angular velocity [p, q, r] from RPY rates for R = Rz(yaw) Ry(pitch) Rx(roll)
/// (bases.rpy_rates_to_body_rates).
inline Eigen::Vector3d rpyRatesToBodyRates(double roll, double pitch, double dr, double dp, double dy) {
  const double sr = std::sin(roll), cr = std::cos(roll), sp = std::sin(pitch), cp = std::cos(pitch);
  return {dr - sp * dy, cr * dp + sr * cp * dy, -sr * dp + cr * cp * dy};
}

/// Scales u uniformly so that |u_i| <= limits_i (bases._scale_to_limits).
inline void scaleToLimits(Eigen::Ref<Eigen::VectorXd> u, const Eigen::VectorXd& limits) {
  double ratio = 0.0;
  for (Eigen::Index i = 0; i < u.size(); ++i) ratio = std::max(ratio, std::abs(u[i]) / limits[i]);
  if (ratio > 1.0) u /= ratio;
}

/// The fixed-order products of kinstack/fixed_order.py: y_i = A(i,0) x_0 + A(i,1) x_1 + ...,
/// added left to right one column at a time (numpy's BLAS orders its sums by CPU; these give
/// the Python reference's numbers to the last bit). Built without -ffast-math or FMA
/// contraction, as the bindings are.
template <typename MatA, typename VecX>
Eigen::Matrix<double, MatA::RowsAtCompileTime, 1> matvec(const MatA& A, const VecX& x) {
  Eigen::Matrix<double, MatA::RowsAtCompileTime, 1> y(A.rows());
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    double s = A(i, 0) * x[0];
    for (Eigen::Index j = 1; j < A.cols(); ++j) s = s + A(i, j) * x[j];
    y[i] = s;
  }
  return y;
}
/// matvec into `y` (sized already), for the dynamic sizes: allocates nothing.
template <typename MatA, typename VecX, typename VecY>
void matvecInto(const MatA& A, const VecX& x, VecY&& y) {
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    double s = A(i, 0) * x[0];
    for (Eigen::Index j = 1; j < A.cols(); ++j) s = s + A(i, j) * x[j];
    y[i] = s;
  }
}
/// A B in the same order (matvec on each column of B), for 3 x 3 matrices.
inline Eigen::Matrix3d matmul(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  Eigen::Matrix3d C;
  for (int k = 0; k < 3; ++k) C.col(k) = matvec(A, B.col(k));
  return C;
}
/// sqrt(x0^2 + x1^2 + ...), added left to right (fixed_order.norm).
template <typename Vec>
double norm(const Vec& x) {
  double total = 0.0;
  for (Eigen::Index i = 0; i < x.size(); ++i) total += x[i] * x[i];
  return std::sqrt(total);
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
  /// The internal state as a flat vector (empty for the stateless models), and its inverse.
  virtual Eigen::VectorXd state() const { return {}; }
  virtual void setState(const Eigen::VectorXd& s) { (void)s; }
  int nActuators() const { return n_actuators_; }
  int nBase() const { return static_cast<int>(slots_.size()); }
  /// The base axes as slots (0..2 roll, pitch, yaw rates; 3..5 body x, y, z).
  const std::vector<int>& slots() const { return slots_; }

 protected:
  BasePlant(std::vector<int> slots, int n_actuators) : slots_(std::move(slots)), n_actuators_(n_actuators) {}
  /// bases.desired_body_twist: the body twist the controller asks for.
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
    const Eigen::Matrix3d M = matmul(heading(eta[5]).transpose(), rotationFromRpy(eta[3], eta[4], eta[5]));
    const Eigen::Vector3d vh = matvec(M, v);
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
    v = matvec(Eigen::Matrix3d(rotationFromRpy(eta[3], eta[4], eta[5]).transpose()), velocity_);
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
    v_set = matvec(H, u.head<3>());
    const Eigen::Vector3d accel = matvec(Eigen::Matrix3d(H.transpose()), Eigen::Vector3d((v_set - velocity_) / p_.velocity_time_constant));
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
    u = matvec(inverse_, Eigen::Vector3d(v[0], v[1], w[2]));
    scaleToLimits(u, limits_);
  }
  void twist(const Eigen::VectorXd& u, const Vector6d&, Eigen::Vector3d& v, Eigen::Vector3d& w) override {
    const Eigen::Vector3d t = matvec(forward_, u);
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
    matvecInto(allocation_, tau_, u);
    scaleToLimits(u, limits_);
  }
  /// bases.ThrusterVehicle.allocate: thruster commands for the generalised force tau
  /// (controlled rows), saturated.
  void allocate(const Eigen::VectorXd& tau, Eigen::VectorXd& u) const {
    matvecInto(allocation_, tau, u);
    scaleToLimits(u, limits_);
  }
  /// bases.ThrusterVehicle.generalized_force: B (u * healthy), the controlled rows.
  void generalizedForce(const Eigen::VectorXd& u, Eigen::VectorXd& tau) {
    masked_ = u.cwiseProduct(healthy_);
    matvecInto(B_, masked_, tau);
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

/// dynamics.Current: c(t) = steady + amplitude / n sum_k sin(2 pi t / T_k + phase_(axis, k)),
/// world axes [m/s].
struct WaterCurrent {
  Eigen::Vector3d steady = Eigen::Vector3d::Zero();
  double amplitude = 0.0;
  Eigen::VectorXd periods;
  Eigen::MatrixXd phases;  // 3 x n
  Eigen::Vector3d velocity(double t) const {
    Eigen::Vector3d out = steady;
    if (amplitude > 0) {
      const auto n = static_cast<double>(periods.size());
      for (int axis = 0; axis < 3; ++axis) {
        double total = 0.0;
        for (Eigen::Index k = 0; k < periods.size(); ++k) total += std::sin(2 * M_PI / periods[k] * t + phases(axis, k));
        out[axis] += amplitude / n * total;
      }
    }
    return out;
  }
  /// The water velocity in body axes at pose eta: R^T c(t).
  Eigen::Vector3d inBody(const Vector6d& eta, double t) const {
    const Eigen::Matrix3d Rt = rotationFromRpy(eta[3], eta[4], eta[5]).transpose();
    return matvec(Rt, velocity(t));
  }
};

/// dynamics.InCurrent: a base model in a water current, v_body = v_model + R^T c(t).
class InCurrentPlant final : public BasePlant {
 public:
  InCurrentPlant(std::shared_ptr<BasePlant> inner, WaterCurrent current)
      : BasePlant(inner->slots(), inner->nActuators()), inner_(std::move(inner)), current_(std::move(current)) {}
  void command(const double* z, const Vector6d& eta, Eigen::Ref<Eigen::VectorXd> u) override { inner_->command(z, eta, u); }
  void twist(const Eigen::VectorXd& u, const Vector6d& eta, Eigen::Vector3d& v, Eigen::Vector3d& w) override {
    inner_->twist(u, eta, v, w);
    v = v + current_.inBody(eta, t_);
  }
  void step(const Eigen::VectorXd& u, double dt) override {
    inner_->step(u, dt);
    t_ += dt;
  }
  /// [time [s]; the wrapped model's state].
  Eigen::VectorXd state() const override {
    const Eigen::VectorXd inner = inner_->state();
    Eigen::VectorXd s(1 + inner.size());
    s << t_, inner;
    return s;
  }
  void setState(const Eigen::VectorXd& s) override {
    t_ = s[0];
    inner_->setState(s.tail(s.size() - 1));
  }

 private:
  std::shared_ptr<BasePlant> inner_;
  WaterCurrent current_;
  double t_ = 0.0;
};

/// The velocity feedback noise of the dynamics models, drawn in Python (numpy's generator, so that
/// the draws are the reference's) for a stretch of plant steps: one row per step.
class NoiseRows {
 public:
  void set(const Eigen::MatrixXd& rows) {
    rows_ = rows;
    next_ = 0;
  }
  const double* next(Eigen::Index width) {
    if (next_ >= rows_.rows() || rows_.cols() != width) {
      throw InvalidArgument("dynamics plant: no noise drawn for this plant step (a bug in kinstack.sim)");
    }
    return rows_.data() + (next_++) * rows_.cols();
  }

 private:
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows_;
  Eigen::Index next_ = 0;
};

/// dynamics._Wrapped: the body twist relative to the water nu (6: v, w) plus the water's; the
/// state common to the dynamics models.
class DynamicsPlant : public BasePlant {
 public:
  void twist(const Eigen::VectorXd&, const Vector6d& eta, Eigen::Vector3d& v, Eigen::Vector3d& w) override {
    eta_ = eta;  // the simulator calls twist, then step
    v = nu_.head<3>() + (has_current_ ? current_.inBody(eta, t_) : Eigen::Vector3d::Zero().eval());
    w = nu_.tail<3>();
  }
  /// Noise rows for the coming plant steps (noise > 0 only).
  void setNoise(const Eigen::MatrixXd& rows) { noise_.set(rows); }
  double noise() const { return noise_sigma_; }

 protected:
  DynamicsPlant(const BasePlant& inner, double noise, const Vector6d& bias, bool has_current, WaterCurrent current)
      : BasePlant(inner.slots(), inner.nActuators()),
        noise_sigma_(noise),
        bias_(bias),
        has_current_(has_current),
        current_(std::move(current)) {}
  double noise_sigma_;
  Vector6d bias_;
  bool has_current_;
  WaterCurrent current_;
  NoiseRows noise_;
  Vector6d nu_ = Vector6d::Zero();
  Vector6d eta_ = Vector6d::Zero();
  double t_ = 0.0;
};

/// dynamics.FirstOrderLag: nu follows the kinematic model's twist as a first-order lag per DOF,
/// regulating a measured velocity with a bias and noise.
class FirstOrderLagPlant final : public DynamicsPlant {
 public:
  FirstOrderLagPlant(std::shared_ptr<BasePlant> inner, const Vector6d& tau, double noise, const Vector6d& bias,
                     bool has_current, WaterCurrent current)
      : DynamicsPlant(*inner, noise, bias, has_current, std::move(current)), inner_(std::move(inner)), tau_(tau) {}
  void command(const double* z, const Vector6d& eta, Eigen::Ref<Eigen::VectorXd> u) override { inner_->command(z, eta, u); }
  void step(const Eigen::VectorXd& u, double dt) override {
    Eigen::Vector3d vc, wc;
    inner_->twist(u, eta_, vc, wc);
    Vector6d target, measured;
    target << vc, wc;
    measured = nu_ + bias_;
    if (noise_sigma_ > 0) {
      const double* n = noise_.next(6);
      for (int i = 0; i < 6; ++i) measured[i] = measured[i] + n[i];
    } else {
      measured = measured.array() + 0.0;
    }
    Vector6d alpha;
    for (int i = 0; i < 6; ++i) alpha[i] = 1.0 - std::exp(-dt / tau_[i]);  // exact for a held set-point
    nu_ = nu_ + alpha.cwiseProduct(target - measured);
    inner_->step(u, dt);
    t_ += dt;
  }
  /// [nu (6); t; eta of the last twist (6); the wrapped model's state].
  Eigen::VectorXd state() const override {
    const Eigen::VectorXd inner = inner_->state();
    Eigen::VectorXd s(13 + inner.size());
    s << nu_, t_, eta_, inner;
    return s;
  }
  void setState(const Eigen::VectorXd& s) override {
    nu_ = s.head<6>();
    t_ = s[6];
    eta_ = s.segment<6>(7);
    inner_->setState(s.tail(s.size() - 13));
  }

 private:
  std::shared_ptr<BasePlant> inner_;
  Vector6d tau_;
};

/// dynamics.MassDampingThrusters: m nu_dot = B u - d nu per controlled DOF, u the allocation of a
/// PI velocity controller's generalised force.
class MassDampingPlant final : public DynamicsPlant {
 public:
  MassDampingPlant(std::shared_ptr<ThrusterPlant> vehicle, std::vector<int> index, const Eigen::VectorXd& mass,
                   const Eigen::VectorXd& damping, double kp, double ki, double noise, const Vector6d& bias, bool has_current,
                   WaterCurrent current)
      : DynamicsPlant(*vehicle, noise, bias, has_current, std::move(current)),
        vehicle_(std::move(vehicle)),
        index_(std::move(index)),
        mass_(mass),
        d_(damping),
        kp_(kp),
        ki_(ki),
        integral_(Eigen::VectorXd::Zero(mass.size())),
        nu_cmd_(Eigen::VectorXd::Zero(mass.size())),
        u_(Eigen::VectorXd::Zero(vehicle_->nActuators())),
        u_kin_(Eigen::VectorXd::Zero(vehicle_->nActuators())),
        nu_i_(mass.size()),
        measured_(mass.size()),
        err_(mass.size()),
        tau_des_(mass.size()),
        tau_(mass.size()) {}
  void command(const double* z, const Vector6d& eta, Eigen::Ref<Eigen::VectorXd> u) override {
    Eigen::Vector3d v, w;
    vehicle_->command(z, eta, u_kin_);
    vehicle_->twist(u_kin_, eta, v, w);
    Vector6d vw;
    vw << v, w;
    for (std::size_t i = 0; i < index_.size(); ++i) nu_cmd_[static_cast<Eigen::Index>(i)] = vw[index_[i]];
    u = u_;
  }
  void step(const Eigen::VectorXd&, double dt) override {
    const auto n = static_cast<Eigen::Index>(index_.size());
    for (Eigen::Index i = 0; i < n; ++i) {
      nu_i_[i] = nu_[index_[static_cast<std::size_t>(i)]];
      measured_[i] = nu_i_[i] + bias_[index_[static_cast<std::size_t>(i)]];
    }
    if (noise_sigma_ > 0) {
      const double* r = noise_.next(n);
      for (Eigen::Index i = 0; i < n; ++i) measured_[i] = measured_[i] + r[i];
    } else {
      measured_ = measured_.array() + 0.0;
    }
    err_ = nu_cmd_ - measured_;
    integral_ += err_ * dt;
    tau_des_ = d_.cwiseProduct(nu_cmd_) + mass_.cwiseProduct(kp_ * err_ + ki_ * integral_);
    vehicle_->allocate(tau_des_, u_);
    vehicle_->generalizedForce(u_, tau_);
    nu_i_ = nu_i_ + (dt * (tau_ - d_.cwiseProduct(nu_i_))).cwiseQuotient(mass_);
    for (Eigen::Index i = 0; i < n; ++i) nu_[index_[static_cast<std::size_t>(i)]] = nu_i_[i];
    t_ += dt;
  }
  /// [nu (6); t; eta (6); integral (n); nu_cmd (n); u (actuators)].
  Eigen::VectorXd state() const override {
    Eigen::VectorXd s(13 + 2 * integral_.size() + u_.size());
    s << nu_, t_, eta_, integral_, nu_cmd_, u_;
    return s;
  }
  void setState(const Eigen::VectorXd& s) override {
    const Eigen::Index n = integral_.size();
    nu_ = s.head<6>();
    t_ = s[6];
    eta_ = s.segment<6>(7);
    integral_ = s.segment(13, n);
    nu_cmd_ = s.segment(13 + n, n);
    u_ = s.segment(13 + 2 * n, u_.size());
  }

 private:
  std::shared_ptr<ThrusterPlant> vehicle_;
  std::vector<int> index_;
  Eigen::VectorXd mass_, d_;
  double kp_, ki_;
  Eigen::VectorXd integral_, nu_cmd_, u_, u_kin_, nu_i_, measured_, err_, tau_des_, tau_;
};

}  // namespace plants
}  // namespace bindings
}  // namespace kinstack
