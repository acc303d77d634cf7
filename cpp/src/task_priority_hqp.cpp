// TaskPriority with SolverKind::Hqp: the stack as a hierarchical QP (see SolverKind and
// HierarchicalSolver). Level 0 is the bounds on zeta; task i is level i + 1, an equality task's
// rows J zeta = xdot, a set task's its damper rows.
#include <algorithm>
#include <cmath>
#include <limits>

#include "kinstack/checks.hpp"
#include "kinstack/errors.hpp"
#include "kinstack/task_priority.hpp"

namespace kinstack {

namespace {
// A level's slack below this counts as met (the solver's rounding, in the rows' units).
constexpr double kUnmetSlack = 1e-9;
}  // namespace

void TaskPriority::setUpHierarchical() {
  const ControllerOptions& o = options_;
  if (o.damping != 0.0) {
    throw InvalidArgument("solver 'hqp' solves each level exactly (damping belongs to the recursion); received damping " +
                          std::to_string(o.damping));
  }
  if (o.switching == Switching::Continuous) {
    throw InvalidArgument("solver 'hqp' has no activations to ramp: switching='continuous' belongs to the recursion");
  }
  if (o.saturation == Saturation::Priority) {
    throw InvalidArgument("solver 'hqp' never scales the command to fit max_velocity (the bounds are hard): "
                          "saturation='priority' belongs to the recursion");
  }
  const Eigen::Index n = model_->dof();
  max_acceleration_ = perDofBounds("max_acceleration", o.max_acceleration, n);
  const auto& ma = o.max_acceleration;
  if (ma.size() != 0 && !(std::isfinite(o.dt) && o.dt > 0.0)) {
    throw InvalidArgument("max_acceleration needs the control period dt > 0 [s], received " + std::to_string(o.dt));
  }
  std::vector<int> rows;
  for (std::size_t i = 0; i < tasks_.size(); ++i) {
    const tasks::Task& t = *tasks_[i];
    const std::string who = "task " + std::to_string(i) + " ('" + t.name() + "')";
    if (t.kind() == tasks::Task::Kind::Equality) {
      rows.push_back(t.dim());
      hqp_levels_.push_back(HqpLevel{&t.jacobian(), &t.desiredVelocity(), &t.desiredVelocity()});
      continue;
    }
    if (t.inequalityDim() == 0) {
      throw InvalidArgument(who + " is a set task without inequality rows (a set task written in Python); solver 'hqp' "
                                  "needs the task's damper rows: use solver='recursive' for it");
    }
    if (!(t.damperBand() > 0.0)) {
      throw InvalidArgument(who + ": its activation threshold lies on its limit, which leaves the velocity damper of "
                                  "solver 'hqp' no band (xi = rate / band); give an activation distance > 0");
    }
    rows.push_back(t.inequalityDim());
    hqp_levels_.push_back(HqpLevel{&t.inequalityJacobian(), &t.inequalityLower(), &t.inequalityUpper()});
  }
  HqpOptions ho;
  ho.tolerance = o.tolerance;
  ho.max_iterations = o.max_iterations;
  hqp_ = std::make_unique<HierarchicalSolver>(static_cast<int>(n), rows, ho);
  box_lower_ = Eigen::VectorXd::Zero(n);
  box_upper_ = Eigen::VectorXd::Zero(n);
}

void TaskPriority::setHierarchicalBounds(bool arm_only, const Eigen::VectorXd* base_motion) {
  // |zeta| <= max_velocity, and |zeta - zeta_prev| <= max_acceleration dt around the last command;
  // where the two cannot both hold, max_velocity wins at the bound nearest to the window.
  acceleration_overridden_ = false;
  const Eigen::Index n = zeta_.size();
  const double dt = options_.dt;
  for (Eigen::Index j = 0; j < n; ++j) {
    double lo = -max_velocity_[j], hi = max_velocity_[j];
    if (std::isfinite(max_acceleration_[j])) {
      const double reach = max_acceleration_[j] * dt;
      const double wlo = zeta_[j] - reach, whi = zeta_[j] + reach;
      if (wlo > hi || whi < lo) {
        acceleration_overridden_ = true;
        lo = hi = wlo > hi ? hi : lo;
      } else {
        lo = std::max(lo, wlo);
        hi = std::min(hi, whi);
      }
    }
    box_lower_[j] = lo;
    box_upper_[j] = hi;
  }
  // The multi-rate updates: the base held (arm only), or moving at the given rates (two-pass).
  const int nb = model_->nBase();
  if (arm_only) {
    for (int j = 0; j < nb; ++j) {
      const double v = base_motion != nullptr ? std::min(std::max((*base_motion)[j], box_lower_[j]), box_upper_[j]) : 0.0;
      box_lower_[j] = box_upper_[j] = v;
    }
  }
}

void TaskPriority::setPreviousCommand(const Eigen::Ref<const Eigen::VectorXd>& zeta) {
  checks::vectorSize("previous command", zeta.size(), model_->dof());
  checks::finite("previous command", zeta);
  zeta_ = zeta;
}

void TaskPriority::runHierarchical(bool arm_only, const Eigen::VectorXd* base_motion) {
  setHierarchicalBounds(arm_only, base_motion);
  // Remedies (a) and (b) slow the whole command down by scale s in (0, 1]: the QP runs on the
  // bounds divided by s, so that s zeta keeps max_velocity and max_acceleration exactly (and every
  // damper whose bound allows standing still, s J zeta >= s lower >= lower).
  scale_ = remedyScale();
  if (scale_ != 1.0) {
    box_lower_ /= scale_;
    box_upper_ /= scale_;
  }
  status_ = hqp_->solve(box_lower_, box_upper_, hqp_levels_.data(), zeta_);
  if (isFailure(status_)) {
    zeta_.setZero();
    return;
  }
  if (status_ != Status::IterationLimit) status_ = hierarchicalStatus();
  if (base_motion != nullptr) zeta_.head(model_->nBase()).setZero();  // the base's part is the caller's
  saturated_level_ = -1;
  saturated_fraction_ = 1.0;
  if (scale_ != 1.0) zeta_ *= scale_;
}

Status TaskPriority::hierarchicalStatus() const {
  // As the recursion says it: Ok when every level is met; when one is not (slack > 0), Saturated
  // if bounds on zeta are held (they took part in stopping it), else RankDeficient (the levels
  // above took what it needed).
  bool unmet = false;
  for (int k = 1; k <= hqp_->numLevels(); ++k) unmet = unmet || hqp_->slackNorm(k) > kUnmetSlack;
  if (!unmet) return Status::Ok;
  return hqp_->activeInequalities(0) > 0 ? Status::Saturated : Status::RankDeficient;
}

void TaskPriority::fillHierarchicalReport() const {
  first_deficient_ = -1;
  const bool failed = isFailure(status_);
  const double unscale = scale_ > 0.0 ? 1.0 / scale_ : 1.0;
  for (std::size_t i = 0; i < tasks_.size(); ++i) {
    const tasks::Task& t = *tasks_[i];
    LevelReport& r = report_[i];
    const int level = static_cast<int>(i) + 1;
    const bool set = t.kind() == tasks::Task::Kind::Set;
    r.activation = activations_[static_cast<Eigen::Index>(i)];
    r.rank = failed ? 0 : hqp_->rank(level);
    r.method = failed ? LevelMethod::Skipped : hqp_->method(level);
    r.min_singular_value = 0.0;
    r.saturation = LevelSaturation::None;
    r.slack = failed ? 0.0 : hqp_->slackNorm(level);
    r.active_inequalities = failed ? 0 : hqp_->activeInequalities(level);
    r.active = !failed && (!set || r.active_inequalities > 0);
    r.achieved.noalias() = t.jacobian() * zeta_;
    r.achieved *= unscale;
    if (set) {
      r.requested.setZero();
      r.residual = r.slack;
    } else {
      r.requested = t.desiredVelocity();
      r.residual = (r.requested - r.achieved).norm();
    }
    if (failed) {
      r.achieved.setZero();
      r.requested.setZero();
      r.residual = 0.0;
    }
    const int rows = set ? r.active_inequalities : r.rows;  // a set task: the damper rows it holds
    r.deficient = r.active && r.method != LevelMethod::Skipped && r.rank < std::min(rows, model_->dof());
    if (first_deficient_ < 0 && r.deficient) first_deficient_ = level - 1;
  }
}

}  // namespace kinstack
