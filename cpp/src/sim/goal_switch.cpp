#include "kinstack/sim/goal_switch.hpp"

#include <algorithm>
#include <limits>

#include "kinstack/errors.hpp"
#include "kinstack/fixed_order.hpp"

namespace kinstack {
namespace sim {

GoalSwitch::GoalSwitch(GoalSequence goals) : goals_(std::move(goals)) {
  if (!goals_.task) return;
  position_ = std::dynamic_pointer_cast<tasks::Position>(goals_.task);
  pose_ = std::dynamic_pointer_cast<tasks::Pose>(goals_.task);
  if (!goals_.goals.empty() && !position_ && !pose_) {
    throw InvalidArgument("ClosedLoop: a goal task with goals must be a Position or Pose task");
  }
  if (goals_.goals.size() != goals_.position_only.size()) {
    throw ShapeError("ClosedLoop: one goal_position_only flag per goal");
  }
  if (!goals_.goals.empty()) set(0);
}

void GoalSwitch::advance(double goal_error, double dt) {
  if (!goals_.task || index_ + 1 >= static_cast<long>(goals_.goals.size())) return;
  hold_ = goal_error < goals_.tolerance ? hold_ + dt : 0.0;
  if (hold_ >= goals_.hold) {
    ++index_;
    set(static_cast<std::size_t>(index_));
    hold_ = 0.0;
  }
}

double GoalSwitch::error() const {
  if (!goals_.task) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::VectorXd& e = goals_.task->error();
  return fixed_order::norm(e.head(std::min<Eigen::Index>(3, e.size())));
}

// (kinstack.sim's goals: a position goal keeps a pose's orientation.)
void GoalSwitch::set(std::size_t i) {
  const Eigen::Matrix4d& M = goals_.goals[i];
  if (pose_) {
    Eigen::Isometry3d T = pose_->target();
    if (goals_.position_only[i]) {
      T.translation() = M.block<3, 1>(0, 3);
    } else {
      T.matrix() = M;
    }
    pose_->setTarget(T);
  } else {
    position_->setTarget(M.block<3, 1>(0, 3));
  }
}

}  // namespace sim
}  // namespace kinstack
