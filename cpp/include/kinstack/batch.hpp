// Batch: n independent copies of one priority stack on one shared RobotModel, updated in one call
// over a pool of threads: many robots per call (learning-scale rollouts, campaigns).
//
// Each copy is a TaskPriority of its own with its own clones of the tasks (Task::clone), so a
// row of the result is the one controller's update for that row's state, bit for bit, whatever
// the number of threads: the rows share nothing but the immutable model.
#pragma once

#include <Eigen/Core>
#include <array>
#include <atomic>
#include <memory>
#include <vector>

#include "kinstack/robot_model.hpp"
#include "kinstack/status.hpp"
#include "kinstack/task_priority.hpp"

namespace kinstack {

/// One row per copy, row-major: numpy's C order for an (n, k) array, so row i is copy i's
/// contiguous vector.
using BatchArray = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

class WorkerPool;

class Batch {
 public:
  using TaskPtr = TaskPriority::TaskPtr;

  /// `n` >= 1 copies of the stack `tasks` (each task cloned per copy; the given tasks are left
  /// unbound and untouched), every copy with `options`; `threads` >= 1 workers, or 0 for the
  /// machine's cores (std::thread::hardware_concurrency). Throws InvalidArgument as TaskPriority
  /// does, naming the task, and for n < 1, threads < 0 or a task that cannot be cloned. All the
  /// memory of the copies and of the pool is allocated here.
  Batch(RobotModelPtr model, const std::vector<TaskPtr>& tasks, int n, const ControllerOptions& options = {},
        int threads = 0);
  ~Batch();  // stops and joins the workers
  Batch(const Batch&) = delete;
  Batch& operator=(const Batch&) = delete;

  int size() const { return static_cast<int>(copies_.size()); }
  int threads() const;
  int dof() const { return model_->dof(); }
  int nTasks() const { return static_cast<int>(tasks_.size()); }
  const RobotModel& model() const { return *model_; }
  /// The tasks as given (the templates the copies were cloned from; not bound).
  const std::vector<TaskPtr>& tasks() const { return tasks_; }

  /// One control cycle of every copy: row i of `zeta` (n x dof) is copy i's
  /// TaskPriority::update (the noexcept one) for row i of `eta` (n x 6) and `q` (n x n_joints).
  /// A row that fails (NaN in its state, ...) gets a zero command and a negative status, the
  /// others are unaffected. Throws ShapeError, naming the argument, for arrays of the wrong shape
  /// (before any copy runs), InvalidArgument when another thread's call on this batch is under
  /// way; otherwise never throws, and never allocates.
  void update(const Eigen::Ref<const BatchArray>& eta, const Eigen::Ref<const BatchArray>& q,
              Eigen::Ref<BatchArray> zeta);

  /// The robot's integration (kinstack::integrate) of every row over `dt` [s]: the state after
  /// dt of constant zeta, over the pool. Throws ShapeError for wrong shapes, InvalidArgument for
  /// dt < 0 or not finite. A row with a non-finite entry in its eta, q or zeta is copied through
  /// unchanged (its update has already failed, see status()); returns the number of such rows.
  /// The outputs may be the inputs. Never allocates.
  int integrate(const Eigen::Ref<const BatchArray>& eta, const Eigen::Ref<const BatchArray>& q,
                 const Eigen::Ref<const BatchArray>& zeta, double dt, Eigen::Ref<BatchArray> eta_out,
                 Eigen::Ref<BatchArray> q_out);

  /// The shape of one copy's target of task `task` for setTargets: {3, 0} a point (Position,
  /// BasePosition, FieldOfView, Reach [m]; Obstacle: its centre [m]), {4, 4} a homogeneous matrix
  /// (Pose), {3, 3} a rotation (Orientation), {n_joints, 0} a posture, {1, 0} a number
  /// (JointPosition [rad or m], BaseHeading [rad]); {0, 0} for a task without a target.
  std::array<int, 2> targetShape(int task) const;
  /// Sets the target of task `task` (stack index) for every copy, row i for copy i, each row
  /// the target of targetShape(task) in row-major order (a 4x4 pose: 16 entries). Every row is
  /// checked (finite; a rotation; [0 0 0 1] below a pose) before any copy changes, so an error
  /// (ShapeError / NonFiniteError / InvalidArgument naming the row) leaves every target as it was.
  void setTargets(int task, const Eigen::Ref<const BatchArray>& values);

  /// Status of each copy's last update (Status::Ok before the first).
  const std::vector<Status>& status() const { return status_; }
  /// Activation of every task of every copy in the last update, (n x tasks) into `out`.
  void activations(Eigen::Ref<BatchArray> out) const;
  /// Task `task`'s error in every copy after the last update, (n x dim) into `out`: sigma_d -
  /// sigma for an equality task (a pose: position [m] then orientation [rad], world frame), the
  /// signed distance to the border of its safe set for a set task (Task::error). What a rollout
  /// reads to see which copies have reached their goal.
  void errors(int task, Eigen::Ref<BatchArray> out) const;
  /// Clears every copy (hysteresis, last command), or the copy `i` alone.
  void reset();
  void reset(int i);

  /// Copy i's controller, for what the batch does not forward (report(), remedies, weights).
  TaskPriority& controller(int i);
  const TaskPriority& controller(int i) const;

 private:
  static void updateRows(void* self, int begin, int end);
  static void integrateRows(void* self, int begin, int end);
  const tasks::Task& taskOf(int task) const;  // the template of stack index `task`, or InvalidArgument
  void checkRows(const char* what, const Eigen::Ref<const BatchArray>& a, Eigen::Index cols) const;

  RobotModelPtr model_;
  std::vector<TaskPtr> tasks_;
  std::vector<std::unique_ptr<TaskPriority>> copies_;
  std::vector<Status> status_;
  std::unique_ptr<WorkerPool> pool_;
  // The arrays of the call in progress, read by the workers.
  struct Call {
    const double* eta = nullptr;
    const double* q = nullptr;
    const double* zeta_in = nullptr;
    double* zeta = nullptr;
    double* eta_out = nullptr;
    double* q_out = nullptr;
    Eigen::Index eta_stride = 0, q_stride = 0, zeta_in_stride = 0, zeta_stride = 0, eta_out_stride = 0, q_out_stride = 0;
    double dt = 0.0;
  } call_;
  std::atomic<int> refused_{0};  // integrate(): rows copied through
  std::atomic<bool> busy_{false};  // a call under way (one call at a time: the rows' workspaces serve one)
};

}  // namespace kinstack
