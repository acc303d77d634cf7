#include "kinstack/sim/closed_loop.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "kinstack/errors.hpp"
#include "kinstack/integration.hpp"

namespace kinstack {
namespace sim {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <typename T, typename Vec>
void putRow(T* series, long k, const Vec& v) {
  if (series == nullptr) return;
  T* row = series + k * static_cast<long>(v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) row[i] = static_cast<T>(v[i]);
}

template <typename T>
void putAt(T* series, long index, T value) {
  if (series != nullptr) series[index] = value;
}

}  // namespace

ClosedLoop::ClosedLoop(std::shared_ptr<TaskPriority> controller, const Vector6d& eta0, const Eigen::VectorXd& q0,
                       long steps, double control_rate, int substeps, GoalSequence goals,
                       std::shared_ptr<MultiRateScheduler> scheduler)
    : c_(std::move(controller)),
      scheduler_(std::move(scheduler)),
      goals_(std::move(goals)),
      steps_(steps),
      control_rate_(control_rate),
      substeps_(substeps),
      eta_(eta0) {
  if (!c_) throw InvalidArgument("ClosedLoop: controller is None");
  if (scheduler_ && &scheduler_->controller() != c_.get()) {
    throw InvalidArgument("ClosedLoop: the scheduler runs another controller");
  }
  if (!(control_rate > 0) || substeps < 1) throw InvalidArgument("ClosedLoop: control_rate > 0 and substeps >= 1");
  if (steps < 0) throw InvalidArgument("ClosedLoop: steps must be >= 0");
  const RobotModel& model = c_->model();
  const int nj = model.nJoints();
  if (q0.size() != nj) {
    throw ShapeError("ClosedLoop: q0 has " + std::to_string(q0.size()) + " entries, the robot " + std::to_string(nj) +
                     " joints");
  }
  q_ = q0;
  lower_.resize(nj);
  upper_.resize(nj);
  for (int i = 0; i < nj; ++i) {
    lower_[i] = model.joint(i).lower;
    upper_[i] = model.joint(i).upper;
  }
  for (const auto& task : c_->tasks()) {
    const tasks::Task* t = task.get();
    equality_.push_back(dynamic_cast<const tasks::EqualityTask*>(t) != nullptr);
    scalar_.push_back(dynamic_cast<const tasks::ScalarSetTask*>(t));
    if (const auto* o = dynamic_cast<const tasks::Obstacle*>(t)) obstacles_.push_back(o);
    any_set_ = any_set_ || t->kind() == tasks::Task::Kind::Set;
  }
  columns_ = {nj, model.dof(), static_cast<int>(c_->tasks().size()), static_cast<int>(obstacles_.size())};
  zeta_.resize(columns_.dof);
  qdot_.resize(nj);
  margin_.resize(nj);
  task_margin_.resize(columns_.tasks);
  sub_margin_.resize(columns_.tasks);
  clr_.resize(columns_.obstacles);
}

void ClosedLoop::checkRange(long k0, long k1) const {
  if (k0 < 0 || k1 > steps_ || k0 > k1) throw InvalidArgument("ClosedLoop.run: steps out of range");
}

void ClosedLoop::run(BasePlant& plant, long k0, long k1, double* actuators) {
  checkRange(k0, k1);
  if (plant.nBase() != c_->model().nBase()) {
    throw InvalidArgument("ClosedLoop.run: the base model has " + std::to_string(plant.nBase()) + " axes, the robot " +
                          std::to_string(c_->model().nBase()));
  }
  u_.resize(plant.nActuators());
  const double dt = 1.0 / (control_rate_ * substeps_);
  for (long k = k0; k < k1; ++k) {
    controlStep();
    plant.command(zeta_.data(), eta_, u_);
    recordStep(k, actuators);
    plantSteps(plant, dt);
    finishRow(k);
  }
}

void ClosedLoop::run(RobotPlant& plant, long k0, long k1, double* actuators) {
  checkRange(k0, k1);
  if (plant.nActuators() < 0) throw InvalidArgument("ClosedLoop.run: the plant has a negative actuator count");
  u_.resize(plant.nActuators());
  states_.resize(substeps_, 6 + columns_.joints);
  const double dt = 1.0 / (control_rate_ * substeps_);
  for (long k = k0; k < k1; ++k) {
    controlStep();
    plant.command(zeta_, eta_, q_, u_);
    recordStep(k, actuators);
    plant.advance(u_, dt, states_);
    for (int s = 0; s < substeps_; ++s) {
      eta_ = states_.row(s).head<6>().transpose();
      q_ = states_.row(s).tail(columns_.joints).transpose();
      lowerMargins();
    }
    finishRow(k);
  }
}

// The controller's update of the state at the step's start (or the step that replaces it).
void ClosedLoop::controlStep() {
  if (step_) {
    step_->compute(eta_, q_, zeta_);
  } else {
    zeta_ = scheduler_ ? scheduler_->step(eta_, q_) : c_->update(eta_, q_);
  }
}

// The step's row (the state at its start, the update, the plant's command) and the goal switching.
void ClosedLoop::recordStep(long k, double* actuators) {
  const double goal_err = goals_.error();
  writeRow(k, static_cast<double>(k) / control_rate_, goal_err, actuators);
  goals_.advance(goal_err, 1.0 / control_rate_);
}

// The worst margins and clearances over the step's plant steps, once they have run.
void ClosedLoop::finishRow(long k) {
  putRow(series_.clearances, k, clr_);
  putRow(series_.limit_margins, k, margin_);
  if (series_.task_margins == nullptr) return;
  for (int i = 0; i < columns_.tasks; ++i) series_.task_margins[k * columns_.tasks + i] = any_set_ ? task_margin_[i] : kNaN;
}

// The row of step k, from the state at its start and the controller's update of it; also the
// start of the worst margins and clearances, which plantSteps() lowers.
void ClosedLoop::writeRow(long k, double t, double goal_err, double* actuators) {
  const long nt = columns_.tasks;
  const Eigen::Vector3d tip = c_->data().T_world_tip.translation();
  putAt(series_.t, k, t);
  putRow(series_.eta, k, eta_);
  putRow(series_.q, k, q_);
  putRow(series_.zeta, k, zeta_);
  putRow(actuators, k, u_);
  const auto& tasks = c_->tasks();
  for (long i = 0; i < nt; ++i) {
    putAt(series_.task_errors, k * nt + i,
          equality_[i] ? fixed_order::norm(tasks[static_cast<std::size_t>(i)]->error()) : kNaN);
  }
  putRow(series_.activations, k, c_->activations());
  putRow(series_.tip, k, tip);
  for (std::size_t j = 0; j < obstacles_.size(); ++j) {
    clr_[static_cast<Eigen::Index>(j)] =
        fixed_order::norm(Eigen::Vector3d(tip - obstacles_[j]->center())) - obstacles_[j]->radius();
  }
  margin_ = (q_ - lower_).cwiseMin(upper_ - q_);
  if (any_set_) c_->margins(eta_, q_, task_margin_);
  for (long i = 0; i < nt; ++i) putAt(series_.task_values, k * nt + i, scalar_[i] ? scalar_[i]->value() : kNaN);
  putAt(series_.goal_error, k, goal_err);
  putAt<std::int64_t>(series_.goal_index, k, goals_.index());
  const auto& levels = c_->report();
  for (long i = 0; i < nt; ++i) {
    const LevelReport& r = levels[static_cast<std::size_t>(i)];
    putAt<std::int64_t>(series_.task_ranks, k * nt + i, r.rank);
    putAt(series_.task_residuals, k * nt + i, r.residual);
    putAt(series_.task_min_singular_values, k * nt + i, r.min_singular_value);
    putAt(series_.task_dropped, k * nt + i, r.saturation == LevelSaturation::Dropped);
    putAt(series_.task_deficient, k * nt + i, r.deficient);
  }
}

// The plant between two control steps: zeta held, `substeps_` steps of dt.
void ClosedLoop::plantSteps(BasePlant& plant, double dt) {
  qdot_ = zeta_.tail(columns_.joints);
  for (int s = 0; s < substeps_; ++s) {
    plant.twist(u_, eta_, v_, w_);
    plant.step(u_, dt);
    integratePose(eta_, v_, w_, dt);
    q_ = q_ + qdot_ * dt;
    lowerMargins();
  }
}

// The worst joint margins, task margins and tip clearances, lowered by the state (eta_, q_) of a
// plant step.
void ClosedLoop::lowerMargins() {
  margin_ = margin_.cwiseMin((q_ - lower_).cwiseMin(upper_ - q_));
  if (any_set_) {
    c_->margins(eta_, q_, sub_margin_);
    for (int i = 0; i < columns_.tasks; ++i) task_margin_[i] = std::fmin(task_margin_[i], sub_margin_[i]);
  }
  if (obstacles_.empty()) return;
  // margins() computed the kinematics of this state (there always is a set task here)
  const Eigen::Vector3d p = c_->marginsData().T_world_tip.translation();
  for (std::size_t j = 0; j < obstacles_.size(); ++j) {
    const auto jj = static_cast<Eigen::Index>(j);
    clr_[jj] = std::min(clr_[jj], fixed_order::norm(Eigen::Vector3d(p - obstacles_[j]->center())) - obstacles_[j]->radius());
  }
}

}  // namespace sim
}  // namespace kinstack
