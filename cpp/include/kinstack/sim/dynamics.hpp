// The slow, inaccurate base dynamics of kinstack::sim (lecture 4, section 3.1), written once (the
// classes of kinstack.dynamics call these): a water current, a first-order lag of the velocity
// loop, and mass-damping dynamics under a PI velocity controller over a thruster vehicle. Each
// wraps a kinematic base model.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <vector>

#include "kinstack/errors.hpp"
#include "kinstack/sim/kinematic_bases.hpp"

namespace kinstack {
namespace sim {

/// A water current (or a wind): c(t) = steady + amplitude / n sum_k sin(2 pi t / T_k + phase_(axis, k)),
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
    return fixed_order::matvec(Rt, velocity(t));
  }
};

/// A base model in a water current: the vehicle achieves its model's twist relative to the water,
/// which carries it, v_body = v_model + R^T c(t) (w_body unchanged).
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
  void reset() override {
    inner_->reset();
    t_ = 0.0;
  }
  /// The time [s] the current has run.
  double time() const { return t_; }

 private:
  std::shared_ptr<BasePlant> inner_;
  WaterCurrent current_;
  double t_ = 0.0;
};

/// The velocity feedback noise of the dynamics models for a stretch of plant steps, one row per
/// step, drawn by the caller (kinstack.dynamics draws them with numpy's generator of the model's
/// seed, so that a run is reproducible from Python).
class NoiseRows {
 public:
  void set(const Eigen::MatrixXd& rows) {
    rows_ = rows;
    next_ = 0;
  }
  const double* next(Eigen::Index width) {
    if (next_ >= rows_.rows() || rows_.cols() != width) {
      throw InvalidArgument("dynamics plant: no noise drawn for this plant step (set them with setNoise before each stretch of steps)");
    }
    return rows_.data() + (next_++) * rows_.cols();
  }

 private:
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows_;
  Eigen::Index next_ = 0;
};

/// What the dynamics models share: the body twist relative to the water nu (6: v, w), to which
/// the water's adds; the measured velocity's bias and noise.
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
  /// The body twist relative to the water [v; w], the eta of the last twist() and the time [s].
  const Vector6d& velocity() const { return nu_; }
  const Vector6d& lastPose() const { return eta_; }
  double time() const { return t_; }
  void reset() override {
    nu_.setZero();
    eta_.setZero();
    t_ = 0.0;
  }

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

/// A first-order velocity loop: nu follows the kinematic model's twist as a first-order lag per DOF,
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
  void reset() override {
    DynamicsPlant::reset();
    inner_->reset();
  }

 private:
  std::shared_ptr<BasePlant> inner_;
  Vector6d tau_;
};

/// Rigid-body dynamics of a thruster vehicle: m nu_dot = B u - d nu per controlled DOF, u the allocation of a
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
  void reset() override {
    DynamicsPlant::reset();
    vehicle_->reset();
    integral_.setZero();
    nu_cmd_.setZero();
    u_.setZero();
  }
  /// The PI loop's integral, the commanded velocity (controlled DOF) and the thrusts it last set.
  const Eigen::VectorXd& integral() const { return integral_; }
  const Eigen::VectorXd& commandedVelocity() const { return nu_cmd_; }
  const Eigen::VectorXd& thrusts() const { return u_; }

 private:
  std::shared_ptr<ThrusterPlant> vehicle_;
  std::vector<int> index_;
  Eigen::VectorXd mass_, d_;
  double kp_, ki_;
  Eigen::VectorXd integral_, nu_cmd_, u_, u_kin_, nu_i_, measured_, err_, tau_des_, tau_;
};

}  // namespace sim
}  // namespace kinstack
