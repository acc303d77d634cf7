// Multi-rate control (lecture 4, section 3.2): the whole system (base
// included) is solved at a low rate, the arm alone at a high rate with the
// base treated as fixed at its latest measured pose. The base command is held
// between full updates; the arm command is refreshed at every tick, so the arm
// compensates the base's disturbances with fast corrections.
#pragma once

#include <memory>

#include "kinstack/task_priority.hpp"

namespace kinstack {

/// What an arm-only tick solves.
enum class ArmTick {
  /// The lecture's: the arm for a fixed base; the held base command is added on top.
  LockedBase,
  /// Two-pass (the underwater multi-rate literature): the arm with the held base command as a
  /// known motion (TaskPriority::updateArmWithKnownBase), so that the command as a
  /// whole meets the tasks.
  KnownBaseMotion,
};

class MultiRateScheduler {
 public:
  /// full_rate and arm_rate [Hz], arm_rate an integer multiple of full_rate
  /// (e.g. 10 and 200). Throws InvalidArgument otherwise.
  MultiRateScheduler(std::shared_ptr<TaskPriority> controller, double full_rate, double arm_rate,
                     ArmTick arm_tick = ArmTick::LockedBase);
  ArmTick armTick() const { return arm_tick_; }

  /// One tick, to be called at arm_rate with the state measured at that rate.
  /// Every (arm_rate / full_rate)-th tick, starting with the first, runs the full
  /// update; the others run updateArmOnly. Returns the command: the base part
  /// of the last full update, the arm part of this tick. Throws on bad input.
  const Eigen::VectorXd& step(const Eigen::Ref<const Eigen::VectorXd>& eta, const Eigen::Ref<const Eigen::VectorXd>& q);
  /// Firmware variant: never throws; zero command and a negative Status on failure.
  Status step(const Eigen::Ref<const Eigen::VectorXd>& eta, const Eigen::Ref<const Eigen::VectorXd>& q,
              Eigen::Ref<Eigen::VectorXd> zeta_out) noexcept;

  long fullUpdates() const { return full_updates_; }
  long armUpdates() const { return arm_updates_; }
  bool lastWasFull() const { return last_full_; }
  int ticksPerFullUpdate() const { return ratio_; }
  const Eigen::VectorXd& command() const { return command_; }
  TaskPriority& controller() { return *controller_; }
  /// Restarts the tick count (the next step is a full update) and resets the controller.
  void reset();

 private:
  void compose(const Eigen::VectorXd& zeta, bool full);

  std::shared_ptr<TaskPriority> controller_;
  int ratio_;
  ArmTick arm_tick_;
  long tick_ = 0, full_updates_ = 0, arm_updates_ = 0;
  bool last_full_ = false;
  Eigen::VectorXd command_, held_base_;
};

}  // namespace kinstack
