#include "kinstack/task_priority.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>

#include "kinstack/checks.hpp"
#include "kinstack/errors.hpp"

namespace kinstack {

Eigen::VectorXd TaskPriority::perDofBounds(const char* what, const Eigen::VectorXd& given, Eigen::Index dof) {
  // Empty: none (+inf); one value: every DOF; else one per DOF. Each > 0 (inf for none).
  Eigen::VectorXd bounds = Eigen::VectorXd::Constant(dof, std::numeric_limits<double>::infinity());
  if (given.size() == 1) {
    bounds.setConstant(given[0]);
  } else if (given.size() == dof) {
    bounds = given;
  } else if (given.size() != 0) {
    throw ShapeError(std::string(what) + ": expected one value or one per DOF (" + std::to_string(dof) + "), received " +
                     std::to_string(given.size()));
  }
  if (bounds.array().isNaN().any() || (bounds.array() <= 0).any()) {
    throw InvalidArgument(std::string(what) + ": every bound must be > 0 (inf for none)");
  }
  return bounds;
}

std::vector<int> TaskPriority::bindAll(const RobotModel& model, const std::vector<TaskPtr>& tasks, const void* owner) {
  if (tasks.empty()) throw InvalidArgument("the task stack is empty; give at least one task");
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    if (!tasks[i]) throw InvalidArgument("task " + std::to_string(i) + " of the stack is null");
    for (std::size_t j = 0; j < i; ++j) {
      if (tasks[j] == tasks[i]) {
        throw InvalidArgument("task '" + tasks[i]->name() + "' appears twice in the stack (levels " + std::to_string(j) +
                              " and " + std::to_string(i) + "); each level needs its own task object");
      }
    }
  }
  std::vector<int> dims;
  std::size_t bound = 0;
  try {
    for (; bound < tasks.size(); ++bound) {
      tasks[bound]->bind(model, owner);
      dims.push_back(tasks[bound]->dim());
    }
  } catch (...) {
    for (std::size_t i = 0; i < bound; ++i) tasks[i]->release(owner);  // free those bound here again
    throw;
  }
  return dims;
}



std::unique_ptr<TaskPriority> TaskPriority::create(RobotModelPtr model, std::vector<TaskPtr> tasks,
                                                   const ControllerOptions& options, Status& status,
                                                   std::string* message) noexcept {
  status = Status::InvalidInput;
  const auto fail = [&](const char* what) noexcept {
    if (message == nullptr) return;
    try {
      *message = what;
    } catch (...) {  // no memory for the message either: leave it as it was
    }
  };
  try {
    std::unique_ptr<TaskPriority> ctrl(new TaskPriority(std::move(model), std::move(tasks), options));
    status = Status::Ok;
    return ctrl;
  } catch (const std::exception& e) {
    fail(e.what());
  } catch (...) {
    fail("unknown exception while building the controller");
  }
  return nullptr;
}

TaskPriority::TaskPriority(RobotModelPtr model, std::vector<TaskPtr> tasks, ControllerOptions options)
    : model_(model ? std::move(model) : throw InvalidArgument("the robot model is null")),
      tasks_(std::move(tasks)),
      binding_(*model_, tasks_, this),
      options_(std::move(options)),
      data_(*model_),
      monitor_data_(*model_),
      solver_(model_->dof(), binding_.dims,
              SolverOptions{options_.damping, options_.tolerance}),
      terms_(tasks_.size()),
      report_(tasks_.size()),
      zeta_(Eigen::VectorXd::Zero(model_->dof())),
      activations_(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(tasks_.size()))),
      max_velocity_(Eigen::VectorXd::Constant(model_->dof(), std::numeric_limits<double>::infinity())),
      weights_static_(Eigen::VectorXd::Ones(model_->dof())),
      weights_effective_(Eigen::VectorXd::Ones(model_->dof())),
      column_scales_(Eigen::VectorXd::Ones(model_->dof())),
      sat_fit_(Eigen::VectorXd::Zero(model_->dof())),
      sat_over_(Eigen::VectorXd::Zero(model_->dof())),
      sat_activation_(tasks_.size(), 0.0) {
  max_velocity_ = perDofBounds("max_velocity", options_.max_velocity, model_->dof());
  for (std::size_t i = 0; i < tasks_.size(); ++i) {
    for (const int f : tasks_[i]->usedFrames()) {
      if (f == model_->tipFrame()) continue;  // the tip is always there, as T_world_tip
      data_.requireFrame(f);
      monitor_data_.requireFrame(f);
    }
    tasks_[i]->enableDampers(options_.solver == SolverKind::Hqp);  // the rows only the hierarchical QP reads
    terms_[i].J = &tasks_[i]->jacobian();
    shifted_.push_back(Eigen::VectorXd::Zero(tasks_[i]->dim()));
    terms_[i].xdot = &tasks_[i]->desiredVelocity();
    dims_.push_back(tasks_[i]->dim());
    report_[i].rows = dims_.back();
    report_[i].requested = Eigen::VectorXd::Zero(dims_.back());
    report_[i].achieved = Eigen::VectorXd::Zero(dims_.back());
  }
  base_motion_ = Eigen::VectorXd::Zero(model_->nBase());
  setSwitching(options_.switching);
  if (options_.solver == SolverKind::Hqp) setUpHierarchical();
}

void TaskPriority::setSwitching(Switching switching) {
  if (hqp_ && switching == Switching::Continuous) {
    throw InvalidArgument("solver 'hqp' has no activations to ramp: switching='continuous' belongs to the recursion");
  }
  options_.switching = switching;
  for (auto& t : tasks_) t->setContinuousActivation(switching == Switching::Continuous);
}

bool TaskPriority::refreshTasks() {
  const bool continuous = options_.switching == Switching::Continuous;
  invalid_task_ = -1;
  holding_ = 0;
  for (std::size_t i = 0; i < tasks_.size(); ++i) {
    tasks::Task& t = *tasks_[i];
    t.update(*model_, data_);
    const double a = t.activation();
    // Activations: finite; a set task's within [-1, 1] (the lecture's -1, 0, +1, or the ramp).
    if (invalid_task_ < 0 && (!std::isfinite(a) || (t.kind() == tasks::Task::Kind::Set && std::abs(a) > 1.0))) {
      invalid_task_ = static_cast<int>(i);
    }
    TaskTerm& term = terms_[i];
    term.regularized = continuous && t.kind() == tasks::Task::Kind::Set && t.holdDirection() == 0.0;
    holding_ += t.holdDirection() != 0.0;
    if (term.regularized) {
      term.weight = std::abs(a);
      term.activation = a < 0 ? -1.0 : 1.0;
    } else {
      term.weight = 1.0;
      term.activation = a;
    }
    activations_[static_cast<Eigen::Index>(i)] = a;
  }
  return invalid_task_ < 0;
}

void TaskPriority::shiftDesiredVelocities(const Eigen::VectorXd* base_motion) {
  // Two-pass arm-only update: the recursion from zeta_0 = [base motion; 0]. Its residual at every
  // level, a_i xdot_i - J_i (zeta_0 + ...), is the task's with xdot_i shifted by J_i zeta_0 / a_i.
  // Without a base motion the terms point at the tasks' own xdot again (after a two-pass call).
  const int nb = model_->nBase();
  for (std::size_t i = 0; i < tasks_.size(); ++i) {
    TaskTerm& term = terms_[i];
    term.xdot = &tasks_[i]->desiredVelocity();
    if (base_motion == nullptr || nb == 0 || term.activation == 0.0) continue;
    Eigen::VectorXd& shifted = shifted_[i];
    shifted = tasks_[i]->desiredVelocity();
    shifted.noalias() -= (1.0 / term.activation) * (tasks_[i]->jacobian().leftCols(nb) * *base_motion);
    term.xdot = &shifted;
  }
  xdot_shifted_ = base_motion != nullptr;
}

double TaskPriority::goalDistance(int task) const {
  // The position error of the goal task's own point (the tip, or the frame point it controls).
  return tasks_[static_cast<std::size_t>(task)]->error().head<3>().norm();
}

void TaskPriority::runCycle(bool arm_only, const Eigen::VectorXd* base_motion) {
  has_updated_ = true;
  if (!refreshTasks()) {
    zeta_.setZero();
    status_ = Status::InvalidInput;
    return;
  }
  if (hqp_) {
    runHierarchical(arm_only, base_motion);
    return;
  }
  if (base_motion != nullptr || xdot_shifted_) shiftDesiredVelocities(base_motion);
  // Column scales D = W^-1/2 of the weighted pseudo-inverse; zero freezes a DOF.
  const int nb = model_->nBase();
  bool weighted = static_weights_;
  weights_effective_ = weights_static_;
  if (reach_enabled_ && nb > 0) {
    Eigen::Vector3d target;
    tasks_[static_cast<std::size_t>(reach_.goal_task)]->goalPosition(target);
    const Eigen::Vector3d root = model_->nJoints() > 0 ? data_.joint_origin_world[0] : data_.T_world_body.translation();
    const double d = (target - root).norm();
    const double blend = tasks::smoothStep((reach_.outer - d) / (reach_.outer - reach_.inner));
    weights_effective_.head(nb) *= 1.0 + (reach_.base_weight - 1.0) * blend;
    weighted = true;
  }
  if (weighted || arm_only) {
    // D = (W / min W)^-1/2: a uniform factor on the weights changes nothing (the tolerance then
    // applies to J D with the cheapest DOF unscaled), and no weight can underflow or overflow.
    column_scales_ = (weights_effective_ / weights_effective_.minCoeff()).cwiseInverse().cwiseSqrt();
    if (arm_only) column_scales_.head(nb).setZero();
    solver_.setColumnScalesUnchecked(column_scales_);
  } else {
    solver_.clearColumnScales();
  }
  status_ = solver_.solve(terms_.data(), zeta_);
  if (isFailure(status_)) return;
  if (holding_ > 0) holdBoundaries();
  if (isFailure(status_)) return;
  applyScaling();
}

void TaskPriority::holdBoundaries() {
  // Tasks armed to hold a boundary (Task::holdDirection): switched on, with xdot = 0, only where
  // the command without them would cross it, then solved again; a task switched on can make
  // another one's command cross, so this repeats, at most once per holding task (never off again
  // within a cycle, so the loop ends).
  for (int pass = 0; pass < holding_; ++pass) {
    bool added = false;
    for (std::size_t i = 0; i < tasks_.size(); ++i) {
      const tasks::Task& t = *tasks_[i];
      const double hold = t.holdDirection();
      if (hold == 0.0 || terms_[i].activation != 0.0) continue;
      const double rate = t.jacobian().row(0).dot(zeta_);  // d sigma / dt under the command
      if (hold * rate < 0.0) {
        terms_[i].activation = hold;  // a xdot = 0: J zeta = 0 at this priority
        activations_[static_cast<Eigen::Index>(i)] = hold;
        added = true;
      }
    }
    if (!added) return;
    status_ = solver_.solve(terms_.data(), zeta_);
    if (isFailure(status_)) return;
  }
}

void TaskPriority::fillReport() const {
  // From the last update's state: the tasks' J, xdot and activations, the solver's per-level
  // figures and the recursion's command zeta / scale (before the uniform velocity scaling).
  if (hqp_) {
    fillHierarchicalReport();
    return;
  }
  first_deficient_ = -1;
  const Eigen::Index n = zeta_.size();
  const double* z = zeta_.data();
  const double unscale = scale_ > 0.0 ? 1.0 / scale_ : 1.0;
  const bool failed = isFailure(status_);
  for (std::size_t i = 0; i < tasks_.size(); ++i) {
    const TaskTerm& t = terms_[i];
    LevelReport& r = report_[i];
    const int level = static_cast<int>(i);
    r.activation = activations_[level];
    r.active = !failed && t.activation != 0.0 && !(t.regularized && t.weight <= 0.0);
    r.rank = solver_.rank(level);
    r.min_singular_value = solver_.minSingularValue(level);
    r.method = solver_.method(level);
    r.saturation = saturated_level_ < 0 || level < saturated_level_ || !r.active ? LevelSaturation::None
                   : level == saturated_level_                                 ? LevelSaturation::Scaled
                                                                              : LevelSaturation::Dropped;
    r.deficient = r.active && r.saturation != LevelSaturation::Dropped && r.method != LevelMethod::Skipped &&
                  r.rank < std::min(r.rows, model_->dof());
    if (!r.active) {  // nothing asked, nothing computed (an inactive custom task may have any J)
      r.requested.setZero();
      r.achieved.setZero();
      r.residual = 0.0;
      continue;
    }
    // achieved = J zeta, requested = a xdot (plain loops: these are a few rows of n columns)
    const double a = t.regularized ? t.weight * t.activation : t.activation;
    const double* J = t.J->data();
    const double* xdot = t.xdot->data();
    double residual2 = 0.0;
    for (int row = 0; row < r.rows; ++row) {
      double sum = 0.0;
      for (Eigen::Index c = 0; c < n; ++c) sum += J[c * r.rows + row] * z[c];
      sum *= unscale;
      r.achieved[row] = sum;
      r.requested[row] = a * xdot[row];
      residual2 += (r.requested[row] - sum) * (r.requested[row] - sum);
    }
    r.residual = std::sqrt(residual2);
    if (first_deficient_ < 0 && r.deficient) first_deficient_ = level;
  }
}

void TaskPriority::throwFailure() const {
  // Only the throwing paths come here, after a failed cycle with a valid state: name the task.
  const Eigen::Index dof = model_->dof();
  for (std::size_t i = 0; i < tasks_.size(); ++i) {
    const tasks::Task& t = *tasks_[i];
    const std::string who = "task " + std::to_string(i) + " ('" + t.name() + "')";
    if (t.jacobian().rows() != dims_[i] || t.jacobian().cols() != dof) {
      throw ShapeError(who + ": Jacobian of shape (" + std::to_string(t.jacobian().rows()) + ", " +
                       std::to_string(t.jacobian().cols()) + "), expected (" + std::to_string(dims_[i]) + ", " +
                       std::to_string(dof) + "); a task's dimension is fixed when the controller binds it");
    }
    if (t.desiredVelocity().size() != dims_[i]) {
      throw ShapeError(who + ": desired velocity of shape (" + std::to_string(t.desiredVelocity().size()) +
                       ",), expected (" + std::to_string(dims_[i]) + ",)");
    }
    if (!std::isfinite(t.activation())) {
      throw NonFiniteError(who + " returned a non-finite activation (" + std::to_string(t.activation()) + ")");
    }
    if (static_cast<int>(i) == invalid_task_) {
      char value[32];
      std::snprintf(value, sizeof value, "%.17g", t.activation());
      throw InvalidArgument(who + " is a set task and returned activation " + value +
                            "; a set task's activation lies in [-1, 1]");
    }
    if (hqp_ && t.kind() == tasks::Task::Kind::Set &&
        (!t.inequalityJacobian().allFinite() || t.inequalityLower().array().isNaN().any() ||
         t.inequalityUpper().array().isNaN().any())) {
      throw NonFiniteError(who + " produced a non-finite damper row (solver 'hqp' reads it whatever the activation)");
    }
    // The J and xdot the solver reads: an active task's (the recursion), every equality task's (hqp).
    const bool read = hqp_ ? t.kind() == tasks::Task::Kind::Equality : t.activation() != 0.0;
    if (read && (!t.jacobian().allFinite() || !t.desiredVelocity().allFinite())) {
      throw NonFiniteError(who + " produced a non-finite " +
                           (t.jacobian().allFinite() ? std::string("desired velocity") : std::string("Jacobian")));
    }
  }
  if (status_ == Status::NonFiniteResult && hqp_) {
    throw NonFiniteError("the hierarchical QP's command overflowed (is not finite); scale the tasks or bound their "
                         "desired velocities");
  }
  if (status_ == Status::NonFiniteResult) {
    const int level = std::max(solver_.firstNonFiniteLevel(), 0);
    const tasks::Task& t = *tasks_[static_cast<std::size_t>(level)];
    char norms[96];
    std::snprintf(norms, sizeof norms, "|xdot| = %.3g, |J| = %.3g", t.desiredVelocity().norm(), t.jacobian().norm());
    throw NonFiniteError("the command overflowed (is not finite) at task " + std::to_string(level) + " ('" + t.name() +
                         "'), " + norms + "; scale the task or bound its desired velocity");
  }
  throw Error(std::string("update failed: ") + statusString(status_));
}

double TaskPriority::remedyScale() const {
  double scale = velocity_scale_;
  if (slowdown_enabled_) {
    const double d = goalDistance(slowdown_.goal_task);
    scale *= slowdown_.min_scale + (1.0 - slowdown_.min_scale) * std::min(1.0, d / slowdown_.distance);
  }
  return scale;
}

void TaskPriority::applyScaling() {
  scale_ = remedyScale();
  saturated_level_ = -1;
  saturated_fraction_ = 1.0;
  if (options_.saturation == Saturation::Priority && !withinBounds(zeta_, scale_)) {
    if (!saturateByPriority(scale_)) return;
    if (scale_ != 1.0) zeta_ *= scale_;
    status_ = status_ == Status::RankDeficient ? Status::RankDeficientAndSaturated : Status::Saturated;
    return;
  }
  double bound_scale = 1.0;
  for (Eigen::Index k = 0; k < zeta_.size(); ++k) {
    const double a = std::abs(zeta_[k]) * scale_;
    if (a > max_velocity_[k]) bound_scale = std::min(bound_scale, max_velocity_[k] / a);
  }
  scale_ *= bound_scale;
  if (scale_ != 1.0) zeta_ *= scale_;
  if (bound_scale < 1.0) {
    status_ = status_ == Status::RankDeficient ? Status::RankDeficientAndSaturated : Status::Saturated;
  }
}

bool TaskPriority::withinBounds(const Eigen::VectorXd& zeta, double scale) const {
  for (Eigen::Index k = 0; k < zeta.size(); ++k) {
    if (std::abs(zeta[k]) * scale > max_velocity_[k]) return false;
  }
  return true;
}

bool TaskPriority::saturateByPriority(double scale) {
  // The recursion's command with levels 1..i is zeta_i = zeta_(i-1) + (an increment in the null
  // space of levels 1..i-1). Drop the lowest active level until the command fits (zeta_0 = 0
  // always does), then put back the largest fraction s of the dropped level's increment that
  // keeps every |zeta_k| within its bound: levels above keep their solution exactly.
  const Status full_status = status_;
  for (std::size_t i = 0; i < terms_.size(); ++i) sat_activation_[i] = terms_[i].activation;
  sat_over_ = zeta_;
  int cut = -1;
  for (int i = static_cast<int>(terms_.size()) - 1; i >= 0; --i) {
    if (terms_[static_cast<std::size_t>(i)].activation == 0.0) continue;
    terms_[static_cast<std::size_t>(i)].activation = 0.0;
    cut = i;
    bool any_left = false;
    for (int j = 0; j < i; ++j) any_left = any_left || terms_[static_cast<std::size_t>(j)].activation != 0.0;
    if (any_left) {
      status_ = solver_.solve(terms_.data(), sat_fit_);
      if (isFailure(status_)) break;
    } else {
      sat_fit_.setZero();
    }
    if (withinBounds(sat_fit_, scale)) break;
    sat_over_ = sat_fit_;
  }
  if (!isFailure(status_)) {
    // The largest s in [0, 1] with |fit + s d| * scale <= bound for every DOF (s = 0 fits).
    double s = 1.0;
    for (Eigen::Index k = 0; k < sat_fit_.size(); ++k) {
      const double d = sat_over_[k] - sat_fit_[k];
      const double bound = max_velocity_[k] / scale;
      if (d > 0.0) s = std::min(s, (bound - sat_fit_[k]) / d);
      if (d < 0.0) s = std::min(s, (-bound - sat_fit_[k]) / d);
    }
    s = std::max(0.0, s);
    zeta_ = sat_fit_ + s * (sat_over_ - sat_fit_);
    saturated_level_ = cut;
    saturated_fraction_ = s;
  }
  // The report describes the stack down to the cut level (solved once more with it, so that
  // its rank and singular values are the ones its increment came from); the levels below it
  // show as skipped, which they were.
  for (std::size_t i = 0; i < terms_.size(); ++i) {
    if (static_cast<int>(i) > cut) terms_[i].activation = 0.0;
    else terms_[i].activation = sat_activation_[i];
  }
  if (!isFailure(status_) && cut >= 0) {
    const Status again = solver_.solve(terms_.data(), sat_over_);
    if (isFailure(again)) status_ = again;
  }
  for (std::size_t i = 0; i < terms_.size(); ++i) terms_[i].activation = sat_activation_[i];
  if (isFailure(status_)) return false;
  status_ = full_status;
  return true;
}

const Eigen::VectorXd& TaskPriority::update(const Eigen::Ref<const Eigen::VectorXd>& eta,
                                            const Eigen::Ref<const Eigen::VectorXd>& q) {
  computeKinematics(*model_, data_, eta, q);
  runCycle(false);
  if (isFailure(status_)) throwFailure();
  return zeta_;
}

const Eigen::VectorXd& TaskPriority::updateArmOnly(const Eigen::Ref<const Eigen::VectorXd>& eta,
                                                   const Eigen::Ref<const Eigen::VectorXd>& q) {
  computeKinematics(*model_, data_, eta, q);
  runCycle(true);
  if (isFailure(status_)) throwFailure();
  return zeta_;
}

const Eigen::VectorXd& TaskPriority::updateArmWithKnownBase(const Eigen::Ref<const Eigen::VectorXd>& eta,
                                                            const Eigen::Ref<const Eigen::VectorXd>& q,
                                                            const Eigen::Ref<const Eigen::VectorXd>& base_velocity) {
  checks::vectorSize("base_velocity", base_velocity.size(), model_->nBase());
  checks::finite("base_velocity", base_velocity);
  computeKinematics(*model_, data_, eta, q);
  base_motion_ = base_velocity;  // sized once: nBase() entries
  runCycle(true, &base_motion_);
  if (isFailure(status_)) throwFailure();
  return zeta_;
}

namespace {
bool validState(const RobotModel& m, const Eigen::Ref<const Eigen::VectorXd>& eta,
                const Eigen::Ref<const Eigen::VectorXd>& q) {
  return eta.size() == 6 && q.size() == m.nJoints() && eta.allFinite() && q.allFinite();
}
}  // namespace

Status TaskPriority::guardedCycle(const Eigen::Ref<const Eigen::VectorXd>& eta,
                                  const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::VectorXd> zeta_out,
                                  bool arm_only) noexcept {
  if (zeta_out.size() != model_->dof()) return Status::InvalidInput;
  if (!validState(*model_, eta, q)) {
    zeta_out.setZero();
    zeta_.setZero();
    return status_ = Status::InvalidInput;
  }
  try {
    computeKinematicsUnchecked(*model_, data_, eta, q);
    runCycle(arm_only);
  } catch (...) {  // a custom task may throw; the firmware path still commands zero
    zeta_.setZero();
    status_ = Status::InvalidInput;
  }
  zeta_out = zeta_;
  return status_;
}

Status TaskPriority::update(const Eigen::Ref<const Eigen::VectorXd>& eta, const Eigen::Ref<const Eigen::VectorXd>& q,
                            Eigen::Ref<Eigen::VectorXd> zeta_out) noexcept {
  return guardedCycle(eta, q, zeta_out, false);
}

Status TaskPriority::updateArmOnly(const Eigen::Ref<const Eigen::VectorXd>& eta,
                                   const Eigen::Ref<const Eigen::VectorXd>& q,
                                   Eigen::Ref<Eigen::VectorXd> zeta_out) noexcept {
  return guardedCycle(eta, q, zeta_out, true);
}

void TaskPriority::margins(const Eigen::Ref<const Eigen::VectorXd>& eta, const Eigen::Ref<const Eigen::VectorXd>& q,
                           Eigen::Ref<Eigen::VectorXd> out) const {
  checks::vectorSize("margins out", out.size(), static_cast<Eigen::Index>(tasks_.size()));
  computeKinematics(*model_, monitor_data_, eta, q);
  for (std::size_t i = 0; i < tasks_.size(); ++i) {
    out[static_cast<Eigen::Index>(i)] = tasks_[i]->margin(*model_, monitor_data_);
  }
}

void TaskPriority::reset() {
  for (auto& t : tasks_) t->reset();
  if (hqp_) hqp_->resetWorkingSet();
  zeta_.setZero();
  activations_.setZero();
  scale_ = 1.0;
  status_ = Status::Ok;
  has_updated_ = false;
}

void TaskPriority::setDamping(double damping) {
  if (hqp_ && damping != 0.0) {
    throw InvalidArgument("solver 'hqp' solves each level exactly (damping belongs to the recursion)");
  }
  solver_.setOptions(SolverOptions{damping, options_.tolerance});
  options_.damping = damping;
}

void TaskPriority::setVelocityScale(double scale) {
  if (!std::isfinite(scale) || scale <= 0 || scale > 1) {
    throw InvalidArgument("velocity scale must be in (0, 1], received " + std::to_string(scale));
  }
  velocity_scale_ = scale;
}

int TaskPriority::checkGoalTask(int index, const char* what) const {
  if (index < 0 || index >= static_cast<int>(tasks_.size())) {
    throw InvalidArgument(std::string(what) + ": goal task index " + std::to_string(index) + " is out of range (0 to " +
                          std::to_string(tasks_.size() - 1) + ")");
  }
  Eigen::Vector3d target;
  if (!tasks_[static_cast<std::size_t>(index)]->goalPosition(target)) {
    throw InvalidArgument(std::string(what) + ": task " + std::to_string(index) + " ('" +
                          tasks_[static_cast<std::size_t>(index)]->name() + "') is not a Position or Pose task");
  }
  return index;
}

void TaskPriority::setSlowdown(const DistanceSlowdown& s) {
  checkGoalTask(s.goal_task, "slowdown");
  if (!std::isfinite(s.distance) || s.distance <= 0) throw InvalidArgument("slowdown: distance must be > 0 [m]");
  if (!std::isfinite(s.min_scale) || s.min_scale <= 0 || s.min_scale > 1) {
    throw InvalidArgument("slowdown: min_scale must be in (0, 1]");
  }
  slowdown_ = s;
  slowdown_enabled_ = true;
}

void TaskPriority::setReachWeighting(const ReachWeighting& r) {
  if (hqp_) {
    throw InvalidArgument("reach weighting is a weighted pseudo-inverse of the recursion; solver 'hqp' (minimum-norm "
                          "last level, unweighted) does not support it");
  }
  checkGoalTask(r.goal_task, "reach weighting");
  if (!std::isfinite(r.inner) || !std::isfinite(r.outer) || r.inner < 0 || !(r.outer > r.inner)) {
    throw InvalidArgument("reach weighting: need 0 <= inner < outer [m], received inner " + std::to_string(r.inner) +
                          ", outer " + std::to_string(r.outer));
  }
  if (!std::isfinite(r.base_weight) || r.base_weight < 1) {
    throw InvalidArgument("reach weighting: base_weight must be finite and >= 1");
  }
  if (model_->nBase() == 0) throw InvalidArgument("reach weighting needs a mobile base; the robot's base is fixed");
  reach_ = r;
  reach_enabled_ = true;
}

void TaskPriority::setWeights(const Eigen::VectorXd& weights) {
  if (hqp_) {
    throw InvalidArgument("weights are a weighted pseudo-inverse of the recursion; solver 'hqp' (minimum-norm last "
                          "level, unweighted) does not support them");
  }
  checks::vectorSize("weights", weights.size(), model_->dof());
  if (!weights.allFinite() || (weights.array() <= 0).any()) throw InvalidArgument("weights must be finite and > 0");
  if (weights.maxCoeff() / weights.minCoeff() > 1e12 || !std::isfinite(weights.maxCoeff() / weights.minCoeff())) {
    throw InvalidArgument("weights: the largest is more than 1e12 times the smallest; the weighted pseudo-inverse "
                          "would lose every digit of the cheap DOF");
  }
  weights_static_ = weights;
  static_weights_ = true;
}

void TaskPriority::clearWeights() {
  weights_static_.setOnes();
  static_weights_ = false;
}

}  // namespace kinstack
