// The set tasks: JointLimit and Obstacle.
#include <limits>

#include "kinstack/checks.hpp"
#include "kinstack/errors.hpp"
#include "kinstack/tasks/joint_limit.hpp"
#include "kinstack/tasks/obstacle.hpp"

namespace kinstack {
namespace tasks {

namespace {
void requireRate(const std::string& task, double rate) {
  if (!std::isfinite(rate) || rate <= 0) {
    throw InvalidArgument(task + ": rate must be finite and > 0, received " + std::to_string(rate));
  }
}
}  // namespace

// --- JointLimit ---
JointLimit::JointLimit(JointRef joint, double activation, double deactivation, std::optional<double> lower,
                       std::optional<double> upper, double rate)
    : Task("joint_limit[" + joint.label() + "]", 1, Kind::Set),
      joint_(std::move(joint)),
      alpha_(activation),
      delta_(deactivation),
      lower_(lower),
      upper_(upper),
      rate_(rate) {
  requireRate(name(), rate);
  for (const auto& [what, v] : {std::pair<const char*, std::optional<double>>{"lower limit", lower},
                                std::pair<const char*, std::optional<double>>{"upper limit", upper}}) {
    if (v && !std::isfinite(*v)) {
      throw NonFiniteError(name() + ": " + what + " must be finite [rad or m] (or omitted to use the robot's), received " +
                           std::to_string(*v));
    }
  }
  for (const auto& [what, v] : {std::pair<const char*, double>{"activation threshold", activation},
                                std::pair<const char*, double>{"deactivation threshold", deactivation}}) {
    if (!std::isfinite(v)) throw NonFiniteError(name() + ": " + what + " must be finite, received " + std::to_string(v));
  }
  // Checks the thresholds now, against a dummy interval wide enough, so that a
  // bad stack fails where it is written; the limits are checked at bind time.
  IntervalHysteresis(0.0, 4.0 * std::max(std::abs(deactivation), 1.0) + 1.0, activation, deactivation);
  band_ = activation;
}

void JointLimit::setRate(double rate) {
  requireRate(name(), rate);
  rate_ = rate;
}

void JointLimit::onBind(const RobotModel& model) {
  index_ = joint_.resolve(model);
  const JointModel& j = model.joint(index_);
  const double lo = lower_.value_or(j.lower), hi = upper_.value_or(j.upper);
  if (!std::isfinite(lo) || !std::isfinite(hi)) {
    throw InvalidArgument(name() + ": joint '" + j.name +
                          "' has no finite limits in the robot model (continuous joint); pass lower and upper");
  }
  try {
    hysteresis_.emplace(lo, hi, alpha_, delta_);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(name() + ": " + e.what());
  }
}

void JointLimit::initJacobian(const RobotModel& model) {
  J_(0, model.nBase() + index_) = 1.0;
  C_(0, model.nBase() + index_) = 1.0;
}

void JointLimit::update(const RobotModel&, const KinematicsData& data) {
  const double q = data.q[index_];
  xdot_[0] = rate_;
  activation_ = hysteresis_->update(q);
  hold_direction_ = 0.0;
  if (hold_ && activation_ != 0.0 && q >= hysteresis_->lower() && q <= hysteresis_->upper()) {
    // Armed inside the limits: hold (the controller decides whether the joint must stop).
    hold_direction_ = activation_;
    activation_ = 0.0;
    xdot_[0] = 0.0;
  } else if (continuous_ && !hold_) {
    // Ramp across [limit - delta, limit - alpha]: 0 at delta from a limit, +-1 at alpha.
    const double band = delta_ - alpha_;
    activation_ = smoothStep((q - (hysteresis_->upper() - delta_)) / band) > 0.0
                      ? -smoothStep((q - (hysteresis_->upper() - delta_)) / band)
                      : smoothStep(((hysteresis_->lower() + delta_) - q) / band);
  }
  error_[0] = std::min(q - hysteresis_->lower(), hysteresis_->upper() - q);
  if (dampers_) setDamper(0, q, hysteresis_->lower(), hysteresis_->upper(), rate_);
}

double JointLimit::margin(const RobotModel&, const KinematicsData& data) const {
  const double q = data.q[index_];
  return std::min(q - hysteresis_->lower(), hysteresis_->upper() - q);
}

// --- Obstacle ---
Obstacle::Obstacle(const Eigen::Vector3d& center, double radius, double activation, double deactivation, double rate,
                   bool one_row)
    : Task("obstacle", one_row ? 1 : 3, Kind::Set),
      radius_(radius),
      rate_(rate),
      one_row_(one_row),
      hysteresis_(activation, deactivation) {
  setCenter(center);
  if (!std::isfinite(radius) || radius < 0) {
    throw InvalidArgument("obstacle radius must be finite and >= 0 [m], received " + std::to_string(radius));
  }
  if (!(activation > radius)) {
    throw InvalidArgument("obstacle activation distance (" + std::to_string(activation) +
                          ") must be greater than the radius (" + std::to_string(radius) + ")");
  }
  requireRate("obstacle", rate);
  error_ = Eigen::VectorXd::Zero(1);
  band_ = activation - radius;
}

void Obstacle::setCenter(const Eigen::Vector3d& center) {
  checks::finite("obstacle center", center);
  center_ = center;
}

void Obstacle::setRate(double rate) {
  requireRate(name(), rate);
  rate_ = rate;
}

double Obstacle::margin(const RobotModel&, const KinematicsData& data) const {
  const Eigen::Vector3d r = data.T_world_tip.translation() - center_;
  return (r.cwiseAbs().maxCoeff() > 1e150 ? r.stableNorm() : r.norm()) - radius_;
}

void Obstacle::update(const RobotModel&, const KinematicsData& data) {
  const Eigen::Vector3d r = data.T_world_tip.translation() - center_;
  // Overflow-safe where it matters (|r| beyond 1e150 m squares to inf), plain norm otherwise.
  distance_ = r.cwiseAbs().maxCoeff() > 1e150 ? r.stableNorm() : r.norm();
  // At the very centre the direction is undefined; any unit vector will do
  // (world z), rather than a NaN.
  const Eigen::Vector3d n = distance_ > 1e-12 ? Eigen::Vector3d(r / distance_) : Eigen::Vector3d::UnitZ();
  if (one_row_) {
    J_.noalias() = n.transpose() * data.J_world_tip.topRows<3>();
    xdot_[0] = rate_;
  } else {
    J_ = data.J_world_tip.topRows<3>();
    xdot_ = rate_ * n;
  }
  activation_ = hysteresis_.update(distance_);
  if (continuous_) {
    // Ramp across [activation, deactivation]: 1 at the activation distance, 0 at deactivation.
    const double on = hysteresis_.activationThreshold(), off = hysteresis_.deactivationThreshold();
    activation_ = smoothStep((off - distance_) / (off - on));
  }
  error_[0] = distance_ - radius_;
  if (!dampers_) return;
  if (one_row_) {
    C_ = J_;
  } else {
    C_.noalias() = n.transpose() * J_;  // J_ = J_v here
  }
  setDamper(0, distance_, radius_, std::numeric_limits<double>::infinity(), rate_);
}

}  // namespace tasks
}  // namespace kinstack
