#include "kinstack/task_priority.hpp"

#include <limits>

#include "kinstack/checks.hpp"
#include "kinstack/errors.hpp"

namespace kinstack {

std::vector<int> TaskPriority::bindAll(const RobotModel& model, const std::vector<TaskPtr>& tasks) {
  if (tasks.empty()) throw InvalidArgument("the task stack is empty; give at least one task");
  std::vector<int> dims;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    if (!tasks[i]) throw InvalidArgument("task " + std::to_string(i) + " of the stack is null");
    tasks[i]->bind(model);
    dims.push_back(tasks[i]->dim());
  }
  return dims;
}

TaskPriority::TaskPriority(RobotModelPtr model, std::vector<TaskPtr> tasks, ControllerOptions options)
    : model_(model ? std::move(model) : throw InvalidArgument("the robot model is null")),
      tasks_(std::move(tasks)),
      options_(std::move(options)),
      data_(*model_),
      solver_(model_->dof(), bindAll(*model_, tasks_), SolverOptions{options_.damping, options_.tolerance}),
      terms_(tasks_.size()),
      zeta_(Eigen::VectorXd::Zero(model_->dof())),
      activations_(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(tasks_.size()))),
      max_velocity_(Eigen::VectorXd::Constant(model_->dof(), std::numeric_limits<double>::infinity())) {
  const auto& mv = options_.max_velocity;
  if (mv.size() == 1) {
    max_velocity_.setConstant(mv[0]);
  } else if (mv.size() == model_->dof()) {
    max_velocity_ = mv;
  } else if (mv.size() != 0) {
    throw ShapeError("max_velocity: expected one value or one per DOF (" + std::to_string(model_->dof()) +
                     "), received " + std::to_string(mv.size()));
  }
  if ((max_velocity_.array().isNaN()).any() || (max_velocity_.array() <= 0).any()) {
    throw InvalidArgument("max_velocity: every bound must be > 0 (inf for none)");
  }
  for (std::size_t i = 0; i < tasks_.size(); ++i) {
    terms_[i].J = &tasks_[i]->jacobian();
    terms_[i].xdot = &tasks_[i]->desiredVelocity();
  }
}

void TaskPriority::runCycle() {
  for (std::size_t i = 0; i < tasks_.size(); ++i) {
    tasks_[i]->update(*model_, data_);
    terms_[i].activation = tasks_[i]->activation();
    activations_[static_cast<Eigen::Index>(i)] = terms_[i].activation;
  }
  status_ = solver_.solve(terms_.data(), zeta_);
  scale_ = 1.0;
  if (!isFailure(status_)) {
    for (Eigen::Index k = 0; k < zeta_.size(); ++k) {
      const double a = std::abs(zeta_[k]);
      if (a > max_velocity_[k]) scale_ = std::min(scale_, max_velocity_[k] / a);
    }
    if (scale_ < 1.0) {
      zeta_ *= scale_;
      status_ = status_ == Status::RankDeficient ? Status::RankDeficientAndSaturated : Status::Saturated;
    }
  }
}

const Eigen::VectorXd& TaskPriority::update(const Eigen::Ref<const Eigen::VectorXd>& eta,
                                            const Eigen::Ref<const Eigen::VectorXd>& q) {
  computeKinematics(*model_, data_, eta, q);
  runCycle();
  if (status_ == Status::InvalidInput) {
    // Only a task can cause this once the state is valid: find which.
    for (const auto& t : tasks_) {
      if (!t->jacobian().allFinite() || !t->desiredVelocity().allFinite()) {
        throw NonFiniteError("task '" + t->name() + "' produced a non-finite Jacobian or desired velocity");
      }
    }
  }
  return zeta_;
}

Status TaskPriority::update(const Eigen::Ref<const Eigen::VectorXd>& eta, const Eigen::Ref<const Eigen::VectorXd>& q,
                            Eigen::Ref<Eigen::VectorXd> zeta_out) noexcept {
  if (zeta_out.size() != model_->dof()) return Status::InvalidInput;
  if (eta.size() != 6 || q.size() != model_->nJoints() || !eta.allFinite() || !q.allFinite()) {
    zeta_out.setZero();
    zeta_.setZero();
    return status_ = Status::InvalidInput;
  }
  try {
    computeKinematicsUnchecked(*model_, data_, eta, q);
    runCycle();
  } catch (...) {
    zeta_.setZero();
    status_ = Status::InvalidInput;
  }
  zeta_out = zeta_;
  return status_;
}

void TaskPriority::reset() {
  for (auto& t : tasks_) t->reset();
  zeta_.setZero();
  activations_.setZero();
  scale_ = 1.0;
  status_ = Status::Ok;
}

void TaskPriority::setDamping(double damping) {
  solver_.setOptions(SolverOptions{damping, options_.tolerance});
  options_.damping = damping;
}

}  // namespace kinstack
