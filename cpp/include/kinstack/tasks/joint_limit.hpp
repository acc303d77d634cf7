// Joint-limit set task (lecture 4, section 1.2; 1 row).
#pragma once

#include <limits>
#include <optional>

#include "kinstack/activation.hpp"
#include "kinstack/tasks/joint_ref.hpp"
#include "kinstack/tasks/task.hpp"

namespace kinstack {
namespace tasks {

/// Keeps q_j inside [lower, upper]. sigma = q_j, J = e_(n_base + j)^T,
/// xdot = rate [rad/s or m/s] (the lecture's xdot = 1), activation from
/// IntervalHysteresis: a = -1 near the upper limit (moves the joint down at
/// `rate`), +1 near the lower limit, 0 inside. Place it above the goal tasks.
///
/// activation (alpha) and deactivation (delta > alpha) are distances from the
/// limit [rad or m]. Limits default to the robot's (a continuous joint needs
/// explicit ones).
///
/// With setHold(true) the task holds the boundary instead of pushing back: armed by the same
/// hysteresis, it stops the joint (xdot = 0) only when the command without it would move the
/// joint further towards the limit, and releases it as soon as the tasks below move it away
/// (see Task::holdDirection). A lower task that pushes against the limit then finds the joint
/// at rest at the activation threshold, where the lecture's push-back makes the discrete mode
/// cycle between the thresholds. Beyond the limit itself it pushes back at `rate` as usual.
/// Continuous switching does not apply to a holding task (it is on or off).
///
/// Hierarchical QP (solver "hqp"): one damper row, (rate / activation) (lower - q) <= qdot_j <=
/// (rate / activation) (upper - q): edges `lower` and `upper`, band `activation`; the joint may
/// approach a limit at `rate` from the activation distance, and ever more slowly closer. Needs
/// activation > 0.
class JointLimit : public Task {
 public:
  JointLimit(JointRef joint, double activation, double deactivation, std::optional<double> lower = std::nullopt,
             std::optional<double> upper = std::nullopt, double rate = 1.0);
  int jointIndex() const { return index_; }
  double rate() const { return rate_; }
  void setRate(double rate);
  bool hold() const { return hold_; }
  void setHold(bool hold) { hold_ = hold; }
  /// The activation state machine (valid once bound).
  const IntervalHysteresis& hysteresis() const { return *hysteresis_; }
  double lower() const { return hysteresis_->lower(); }
  double upper() const { return hysteresis_->upper(); }
  void update(const RobotModel& model, const KinematicsData& data) override;
  /// min(q - lower, upper - q) [rad or m].
  double margin(const RobotModel& model, const KinematicsData& data) const override;
  void reset() override {
    if (hysteresis_) hysteresis_->reset();
  }

 protected:
  void onBind(const RobotModel& model) override;
  void initJacobian(const RobotModel& model) override;
  int inequalityRows() const override { return 1; }

 private:
  JointRef joint_;
  double alpha_, delta_;
  std::optional<double> lower_, upper_;
  double rate_;
  bool hold_ = false;
  int index_ = -1;
  std::optional<IntervalHysteresis> hysteresis_;

 private:
  std::shared_ptr<Task> copy() const override { return std::make_shared<JointLimit>(*this); }
};

}  // namespace tasks
}  // namespace kinstack
