// The closed loop of the simulator (kinstack::sim): per control step, the controller's update (or
// the multi-rate scheduler's step), the base model's command, one row of every time series, the
// goal switching, then `substeps` plant steps (the base model's twist and step, the exact SE(3)
// pose update, the joints, the worst joint margins, task margins and obstacle clearances).
//
// The series are buffers that the caller owns (numpy arrays in kinstack.sim, plain vectors in a
// C++ program); the loop allocates nothing per step. Events (a thruster failure, a new goal from
// outside) happen between calls of run().
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "kinstack/multirate.hpp"
#include "kinstack/sim/base_plant.hpp"
#include "kinstack/sim/goal_switch.hpp"
#include "kinstack/sim/robot_plant.hpp"
#include "kinstack/task_priority.hpp"
#include "kinstack/tasks/obstacle.hpp"
#include "kinstack/tasks/pose.hpp"
#include "kinstack/tasks/position.hpp"
#include "kinstack/tasks/scalar_set_task.hpp"

namespace kinstack {
namespace sim {

/// The column counts of the series (each has `steps` rows, row-major).
struct SeriesColumns {
  int joints = 0;     ///< q, limit_margins
  int dof = 0;        ///< zeta
  int tasks = 0;      ///< task_errors, activations, task_* (one column per task of the stack)
  int obstacles = 0;  ///< clearances (one column per Obstacle task)
};

/// The time series one closed loop writes, one row per control step. Each is a caller-owned
/// row-major buffer of `steps` rows and the columns of SeriesColumns (t, goal_error and
/// goal_index: one column; eta: 6; tip: 3); a null pointer leaves that series unwritten.
struct Series {
  double* t = nullptr;                         ///< time [s]
  double* eta = nullptr;                       ///< base pose at the step's start
  double* q = nullptr;                         ///< joint positions [rad or m]
  double* zeta = nullptr;                      ///< the command (base quasi-velocities, joint rates)
  double* task_errors = nullptr;               ///< |error| of each equality task (NaN for set tasks)
  double* activations = nullptr;               ///< each task's activation
  double* tip = nullptr;                       ///< tip position, world [m]
  double* clearances = nullptr;                ///< worst tip clearance over the step, per obstacle [m]
  double* limit_margins = nullptr;             ///< worst joint-limit margin over the step
  double* goal_error = nullptr;                ///< |position error| of the goal task [m] (NaN without one)
  std::int64_t* goal_index = nullptr;          ///< the goal being tracked
  std::int64_t* task_ranks = nullptr;          ///< each level's rank
  double* task_residuals = nullptr;            ///< each level's residual
  double* task_min_singular_values = nullptr;  ///< each level's smallest kept singular value
  bool* task_deficient = nullptr;              ///< active, kept, and of lower rank than its rows
  bool* task_dropped = nullptr;                ///< dropped by saturation = "priority"
  double* task_margins = nullptr;              ///< worst margin of each set task over the step
  double* task_values = nullptr;               ///< each scalar set task's value
};

/// What runs at each control step in place of the controller's update (a Python callable, a
/// supervisor): zeta (size dof, resized by nobody: it has that size) for the measured (eta, q).
/// It must run the controller's update of that state, whose data (tip pose, conflict report,
/// task errors) the loop records.
class ControlStep {
 public:
  virtual ~ControlStep() = default;
  virtual void compute(const Vector6d& eta, const Eigen::VectorXd& q, Eigen::VectorXd& zeta) = 0;
};

class ClosedLoop {
 public:
  /// A loop of `steps` control steps at `control_rate` [Hz], each with `substeps` plant steps,
  /// from (eta0, q0). With a scheduler (which must run `controller`), its step replaces the
  /// controller's update. Throws InvalidArgument or ShapeError for inconsistent arguments.
  ClosedLoop(std::shared_ptr<TaskPriority> controller, const Vector6d& eta0, const Eigen::VectorXd& q0, long steps,
             double control_rate, int substeps, GoalSequence goals = {},
             std::shared_ptr<MultiRateScheduler> scheduler = nullptr);

  /// The columns each series must have for this loop.
  const SeriesColumns& columns() const { return columns_; }
  long steps() const { return steps_; }
  /// A step that replaces the controller's update (and the scheduler's), or null for none.
  void setControlStep(std::shared_ptr<ControlStep> step) { step_ = std::move(step); }
  /// The buffers run() writes into (sized by steps() and columns(); they must outlive the runs).
  void setSeries(const Series& series) { series_ = series; }

  /// Control steps [k0, k1) with base model `plant`; `actuators` (steps() rows of
  /// plant.nActuators() columns, or null) receives the plant's commands.
  void run(BasePlant& plant, long k0, long k1, double* actuators = nullptr);
  /// The same steps with a plant that simulates the whole robot (a physics engine): the loop
  /// takes the state it measures after each plant step instead of integrating a twist.
  void run(RobotPlant& plant, long k0, long k1, double* actuators = nullptr);

  /// The controller the loop runs.
  const TaskPriority& controller() const { return *c_; }
  const Vector6d& eta() const { return eta_; }
  const Eigen::VectorXd& q() const { return q_; }
  long goalIndex() const { return goals_.index(); }
  /// How long [s] the goal error has been within tolerance.
  double hold() const { return goals_.hold(); }

 private:
  void checkRange(long k0, long k1) const;
  void controlStep();
  void recordStep(long k, double* actuators);
  void finishRow(long k);
  void writeRow(long k, double t, double goal_err, double* actuators);
  void plantSteps(BasePlant& plant, double dt);
  void lowerMargins();

  std::shared_ptr<TaskPriority> c_;
  std::shared_ptr<MultiRateScheduler> scheduler_;
  std::shared_ptr<ControlStep> step_;
  GoalSwitch goals_;
  long steps_;
  double control_rate_;
  int substeps_;
  SeriesColumns columns_;
  Series series_;
  std::vector<bool> equality_;
  std::vector<const tasks::ScalarSetTask*> scalar_;
  std::vector<const tasks::Obstacle*> obstacles_;
  bool any_set_ = false;
  Vector6d eta_;
  Eigen::VectorXd q_, lower_, upper_, zeta_, qdot_, u_, margin_, task_margin_, sub_margin_, clr_;
  StateRows states_;
  Eigen::Vector3d v_, w_;
};

}  // namespace sim
}  // namespace kinstack
