#include "kinstack/ros2/command_cycle.hpp"

#include <cmath>
#include <string>

#include "kinstack/errors.hpp"

namespace kinstack {
namespace ros2 {

namespace {

int plantSlot(BaseAxis axis) { return sim::axisSlot(baseAxisName(axis)); }

void checkBase(const RobotModel& model, const sim::BasePlant* base, BaseCommand kind) {
  if (kind == BaseCommand::None) {
    if (model.nBase() != 0) {
      throw InvalidArgument("CommandCycle: the robot has " + std::to_string(model.nBase()) +
                            " base axes; a base command (twist or actuators) is needed");
    }
    return;
  }
  if (base == nullptr) throw InvalidArgument("CommandCycle: a base command needs the base model's plant, received none");
  if (base->nBase() != model.nBase()) {
    throw InvalidArgument("CommandCycle: the base model has " + std::to_string(base->nBase()) + " axes, the robot " +
                          std::to_string(model.nBase()));
  }
  for (int i = 0; i < model.nBase(); ++i) {
    if (base->slots()[static_cast<std::size_t>(i)] != plantSlot(model.baseAxes()[static_cast<std::size_t>(i)])) {
      throw InvalidArgument(std::string("CommandCycle: the base model's axis ") + std::to_string(i) +
                            " is not the robot's " + baseAxisName(model.baseAxes()[static_cast<std::size_t>(i)]));
    }
  }
}

}  // namespace

CommandCycle::CommandCycle(std::shared_ptr<TaskPriority> controller, std::shared_ptr<sim::BasePlant> base,
                           BaseCommand kind, std::vector<int> joints, const Eigen::Matrix3d& to_topic)
    : controller_(std::move(controller)),
      base_(std::move(base)),
      kind_(kind),
      joints_(std::move(joints)),
      to_topic_(to_topic),
      n_base_(0),
      joint_command_(cdr::Float64Message::float64MultiArray(static_cast<int>(joints_.size()))),
      base_command_(cdr::Float64Message::float64MultiArray(0)) {
  if (!controller_) throw InvalidArgument("CommandCycle: the controller is null");
  // The body-to-topic axes are a rotation (REP 103 or the identity): a NaN or a scaling would
  // publish a wrong twist on every cycle.
  if (!to_topic_.allFinite() || (to_topic_.transpose() * to_topic_ - Eigen::Matrix3d::Identity()).norm() > 1e-9 ||
      to_topic_.determinant() < 0.0) {
    throw InvalidArgument("CommandCycle: to_topic must be a rotation matrix (finite, orthonormal, determinant 1)");
  }
  const RobotModel& model = controller_->model();
  n_base_ = model.nBase();
  for (int j : joints_) {
    if (j < 0 || j >= model.nJoints()) {
      throw InvalidArgument("CommandCycle: joint index " + std::to_string(j) + " is outside the robot's " +
                            std::to_string(model.nJoints()) + " joints");
    }
  }
  checkBase(model, base_.get(), kind_);
  if (kind_ == BaseCommand::Twist) base_command_ = cdr::Float64Message::twist();
  if (kind_ == BaseCommand::Actuators) {
    base_command_ = cdr::Float64Message::float64MultiArray(base_->nActuators());
    actuators_ = Eigen::VectorXd::Zero(base_->nActuators());
  }
}

bool CommandCycle::step(const Eigen::Ref<const Eigen::VectorXd>& eta, const Eigen::Ref<const Eigen::VectorXd>& q) {
  const Eigen::VectorXd& zeta = controller_->update(eta, q);
  if (!zeta.allFinite()) {
    zero();
    return false;
  }
  for (std::size_t k = 0; k < joints_.size(); ++k) joint_command_.set(static_cast<int>(k), zeta[n_base_ + joints_[k]]);
  if (kind_ == BaseCommand::None) return true;
  const Vector6d pose = eta.head<6>();
  if (kind_ == BaseCommand::Twist) {
    Eigen::Vector3d v, w;
    base_->commandedTwist(zeta.data(), pose, v, w);
    const Eigen::Vector3d vt = to_topic_ * v, wt = to_topic_ * w;
    for (int i = 0; i < 3; ++i) {
      base_command_.set(i, vt[i]);
      base_command_.set(3 + i, wt[i]);
    }
  } else {
    base_->command(zeta.data(), pose, actuators_);
    if (!actuators_.allFinite()) {
      zero();
      return false;
    }
    for (Eigen::Index i = 0; i < actuators_.size(); ++i) base_command_.set(static_cast<int>(i), actuators_[i]);
  }
  return true;
}

void CommandCycle::zero() {
  joint_command_.setZero();
  base_command_.setZero();
}

}  // namespace ros2
}  // namespace kinstack
