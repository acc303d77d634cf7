// A run's goals in turn on its goal task (a Position or Pose task): the first set at once, the
// next once the position error has stayed below a tolerance for a hold time. The simulator's loop
// (ClosedLoop) and the ROS 2 node (kinstack.ros2, through Python) both switch goals with it.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "kinstack/tasks/pose.hpp"
#include "kinstack/tasks/position.hpp"

namespace kinstack {
namespace sim {

/// A sequence of goals for a Position or Pose task: the first is set when the sequence is
/// bound, the next one once the position error has stayed below `tolerance` [m] for `hold` [s].
/// A position-only goal of a Pose task keeps the task's orientation target.
struct GoalSequence {
  std::shared_ptr<tasks::Task> task;
  std::vector<Eigen::Matrix4d> goals;  ///< homogeneous transforms, world frame
  std::vector<bool> position_only;     ///< one flag per goal
  double tolerance = 0.01;
  double hold = 0.5;
};

class GoalSwitch {
 public:
  /// No goal task: nothing to switch.
  GoalSwitch() = default;
  /// Binds `goals` and sets the first goal on the task. Throws InvalidArgument for goals on a
  /// task that is neither a Position nor a Pose task, ShapeError for a flag count other than the
  /// goal count.
  explicit GoalSwitch(GoalSequence goals);

  /// After a control step whose goal task's position error is `goal_error` [m], `dt` [s] long:
  /// the time within tolerance and, once it reaches the hold time, the next goal (the last one
  /// stays).
  void advance(double goal_error, double dt);
  /// The goal task's position error now [m] (the norm of the first three rows of its error;
  /// NaN without a goal task).
  double error() const;
  /// Goal i on the task.
  void set(std::size_t i);

  bool active() const { return goals_.task != nullptr; }
  /// The goal the task holds now (0 before any switch).
  long index() const { return index_; }
  /// How long [s] the error has been within tolerance.
  double hold() const { return hold_; }
  const GoalSequence& goals() const { return goals_; }

 private:
  GoalSequence goals_;
  std::shared_ptr<tasks::Position> position_;
  std::shared_ptr<tasks::Pose> pose_;
  long index_ = 0;
  double hold_ = 0.0;
};

}  // namespace sim
}  // namespace kinstack
