#include "kinstack/tasks/task.hpp"

#include <limits>

#include "kinstack/checks.hpp"
#include "kinstack/errors.hpp"

namespace kinstack {
namespace tasks {

Task::Task(const Task& other)
    : J_(other.J_),
      xdot_(other.xdot_),
      error_(other.error_),
      activation_(other.activation_),
      C_(other.C_),
      c_lower_(other.c_lower_),
      c_upper_(other.c_upper_),
      band_(other.band_),
      dampers_(other.dampers_),
      continuous_(other.continuous_),
      hold_direction_(other.hold_direction_),
      name_(other.name_),
      kind_(other.kind_),
      dim_(other.dim_) {}

std::shared_ptr<Task> Task::clone() const {
  std::shared_ptr<Task> t = copy();
  if (!t) {
    throw InvalidArgument("task '" + name_ + "' cannot be copied (a task written in Python keeps its state in Python): "
                          "give each controller a task object of its own");
  }
  t->reset();
  t->hold_direction_ = 0.0;
  return t;
}

void Task::bind(const RobotModel& model, const void* owner) {
  if (owner_ != nullptr && owner_ != owner) {
    throw InvalidArgument("task '" + name_ + "' is already used by another controller; a task holds that controller's "
                          "state (hysteresis, resolved joints, Jacobian): create one task object per controller");
  }
  if (owner == nullptr && bound_model_ != nullptr && bound_model_ != &model && bound_dof_ != model.dof()) {
    throw InvalidArgument("task '" + name_ + "' is already used with a robot of " + std::to_string(bound_dof_) +
                          " DOF; create a separate task for a robot of " + std::to_string(model.dof()) + " DOF");
  }
  used_frames_.clear();
  onBind(model);
  if (dim_ < 1) throw InvalidArgument("task '" + name_ + "' has no rows for this robot");
  J_ = Eigen::MatrixXd::Zero(dim_, model.dof());
  C_ = Eigen::MatrixXd::Zero(inequalityRows(), model.dof());
  initJacobian(model);
  xdot_ = Eigen::VectorXd::Zero(dim_);
  if (error_.size() == 0) error_ = Eigen::VectorXd::Zero(dim_);
  c_lower_ = Eigen::VectorXd::Constant(inequalityRows(), -std::numeric_limits<double>::infinity());
  c_upper_ = Eigen::VectorXd::Constant(inequalityRows(), std::numeric_limits<double>::infinity());
  bound_dof_ = model.dof();
  bound_model_ = &model;
  owner_ = owner;
}

int Task::useFrame(const RobotModel& model, const FrameRef& frame) {
  int index = 0;
  try {
    index = frame.resolve(model);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument("task '" + name_ + "': " + e.what());
  }
  used_frames_.push_back(index);
  return index;
}

EqualityTask::EqualityTask(std::string name, int dim, double gain) : Task(std::move(name), dim, Kind::Equality) {
  setGain(gain);
  if (dim > 0) feedforward_ = Eigen::VectorXd::Zero(dim);
}

void EqualityTask::setGain(double gain) {
  if (!std::isfinite(gain) || gain < 0) {
    throw InvalidArgument("task '" + name() + "': gain must be finite and >= 0 [1/s], received " + std::to_string(gain));
  }
  scalar_gain_ = gain;
  per_row_gain_ = false;
  if (dim() > 0) gain_ = Eigen::VectorXd::Constant(dim(), gain);
}

void EqualityTask::setGain(const Eigen::VectorXd& gain) {
  checks::finite(("task '" + name() + "': gain").c_str(), gain);
  if (dim() > 0) checks::vectorSize(("task '" + name() + "': gain").c_str(), gain.size(), dim());
  if ((gain.array() < 0).any()) throw InvalidArgument("task '" + name() + "': every gain must be >= 0 [1/s]");
  gain_ = gain;
  per_row_gain_ = true;
}

void EqualityTask::setFeedforward(const Eigen::VectorXd& feedforward) {
  const std::string what = "task '" + name() + "': feedforward";
  if (dim() > 0) checks::vectorSize(what.c_str(), feedforward.size(), dim());
  checks::finite(what.c_str(), feedforward);
  feedforward_ = feedforward;
}

void EqualityTask::onBind(const RobotModel& model) {
  onBindEquality(model);
  const std::string prefix = "task '" + name() + "': ";
  if (per_row_gain_) {
    checks::vectorSize((prefix + "gain").c_str(), gain_.size(), dim());
  } else {
    gain_ = Eigen::VectorXd::Constant(dim(), scalar_gain_);
  }
  if (feedforward_.size() == 0) feedforward_ = Eigen::VectorXd::Zero(dim());
  checks::vectorSize((prefix + "feedforward").c_str(), feedforward_.size(), dim());
}

}  // namespace tasks
}  // namespace kinstack
