// TaskPriority: the controller. It owns the priority stack (first task =
// highest priority) and a kinematics workspace for one shared RobotModel;
// update(eta, q) refreshes every task from the current state, as the lecture
// requires, runs the RecursiveSolver and returns zeta.
#pragma once

#include <memory>
#include <vector>

#include "kinstack/kinematics.hpp"
#include "kinstack/recursive_solver.hpp"
#include "kinstack/robot_model.hpp"
#include "kinstack/status.hpp"
#include "kinstack/tasks/task.hpp"

namespace kinstack {

struct ControllerOptions {
  /// Damping lambda >= 0 of the velocity update (see RecursiveSolver).
  double damping = 0.0;
  /// Singular values <= tolerance count as zero.
  double tolerance = 1e-6;
  /// Bound on |zeta_i| ([rad/s] or [m/s]): empty for none, one value for all
  /// DOF, or one per DOF. When any component would exceed its bound the whole
  /// zeta is scaled down uniformly, which keeps its direction and therefore
  /// the priorities.
  Eigen::VectorXd max_velocity;
};

class TaskPriority {
 public:
  using TaskPtr = std::shared_ptr<tasks::Task>;

  /// Binds every task to the model (sizing all buffers). Throws
  /// InvalidArgument for an empty stack, a null task, a task that does not fit
  /// the model, or invalid options.
  TaskPriority(RobotModelPtr model, std::vector<TaskPtr> tasks, ControllerOptions options = {});

  /// One control cycle: kinematics, every task's J / xdot / activation, the
  /// recursion, the velocity bound. Throws ShapeError / NonFiniteError for a
  /// bad state; never allocates for the built-in tasks.
  const Eigen::VectorXd& update(const Eigen::Ref<const Eigen::VectorXd>& eta, const Eigen::Ref<const Eigen::VectorXd>& q);

  /// Firmware variant: never throws. On any failure (bad input, an exception
  /// from a task, a non-finite result) zeta_out is set to zero and a negative
  /// Status is returned. zeta_out must have size dof.
  Status update(const Eigen::Ref<const Eigen::VectorXd>& eta, const Eigen::Ref<const Eigen::VectorXd>& q,
                Eigen::Ref<Eigen::VectorXd> zeta_out) noexcept;

  /// zeta of the last update (zero before the first).
  const Eigen::VectorXd& zeta() const { return zeta_; }
  Status status() const { return status_; }
  /// Uniform factor (<= 1) applied by max_velocity in the last update.
  double velocityScale() const { return scale_; }
  /// Activation of each task in the last update.
  const Eigen::VectorXd& activations() const { return activations_; }
  /// Clears the hysteresis state of every task and the last command.
  void reset();

  const std::vector<TaskPtr>& tasks() const { return tasks_; }
  const RobotModel& model() const { return *model_; }
  const RobotModelPtr& modelPtr() const { return model_; }
  const KinematicsData& data() const { return data_; }
  const RecursiveSolver& solver() const { return solver_; }
  const ControllerOptions& options() const { return options_; }
  void setDamping(double damping);

 private:
  void runCycle();
  static std::vector<int> bindAll(const RobotModel& model, const std::vector<TaskPtr>& tasks);

  RobotModelPtr model_;
  std::vector<TaskPtr> tasks_;
  ControllerOptions options_;
  KinematicsData data_;
  RecursiveSolver solver_;
  std::vector<TaskTerm> terms_;
  Eigen::VectorXd zeta_;
  Eigen::VectorXd activations_;
  Eigen::VectorXd max_velocity_;  // one per DOF, +inf when unbounded
  double scale_ = 1.0;
  Status status_ = Status::Ok;
};

}  // namespace kinstack
