// TaskPriority: the controller. It owns the priority stack (first task =
// highest priority) and a kinematics workspace for one shared RobotModel;
// update(eta, q) refreshes every task from the current state, as the lecture
// requires, runs the RecursiveSolver and returns zeta.
//
// Practical extensions (lecture 4, section 3), each switchable at run time:
//  - velocity scale: slows the whole system down (remedy a);
//  - DistanceSlowdown: slows it down by the distance to the goal (remedy b);
//  - ReachWeighting: makes the base DOF expensive, smoothly, as the goal comes
//    within the arm's reach, so that the arm does the fine work (remedy c);
//  - updateArmOnly: the multi-rate controller's fast update, with the base
//    treated as fixed at its latest measured pose (section 3.2);
//  - continuous task switching (section 1.1's warning about jumps).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "kinstack/hierarchical_solver.hpp"
#include "kinstack/kinematics.hpp"
#include "kinstack/recursive_solver.hpp"
#include "kinstack/robot_model.hpp"
#include "kinstack/status.hpp"
#include "kinstack/tasks/task.hpp"

namespace kinstack {

enum class Switching {
  /// The lecture's activation functions: set tasks switch between 0 and +-1.
  Discrete,
  /// Activations ramp smoothly across the band between the activation and
  /// deactivation thresholds, and a set task in transition is solved as a
  /// blend of the stack with it on and off (see TaskTerm), so zeta does not jump.
  Continuous,
};

/// What max_velocity does to a command that would exceed a bound.
enum class Saturation {
  /// The whole zeta scaled down uniformly: keeps its direction, so every task gets the same
  /// fraction of its desired velocity; a low level that asks for too much (near a singularity)
  /// slows every level with it, the set tasks' push included.
  Uniform,
  /// Priority-preserving: the levels above the first one whose command would exceed a bound
  /// keep their solution exactly; that level's increment (which lies in their null space) is
  /// scaled to fit, and the levels below it are dropped for the cycle. Costs, in a saturated
  /// cycle only, one solve per dropped level and one to restore the report.
  Priority,
};

/// Which solver runs the stack (one stack of tasks, two schemes).
enum class SolverKind {
  /// The lecture's extended recursive algorithm: set tasks switched on as equalities by their
  /// activation, max_velocity met by scaling the command (RecursiveSolver). The default.
  Recursive,
  /// The hierarchical QP (HierarchicalSolver): level 0, hard, |zeta_j| <= max_velocity_j (and
  /// |zeta - zeta_prev| <= max_acceleration dt); each task one level in stack order, an equality
  /// task J zeta = xdot, a set task its damper rows (Task::inequalityJacobian); levels solved
  /// lexicographically, zeta the minimum-norm vector among the optima. Never infeasible, never
  /// scaled to fit a bound. Activations, hold, continuous switching and saturation modes belong to
  /// the recursion and are not used. Status: Ok when every level is met; when one is not, Saturated
  /// if bounds on zeta are held, else RankDeficient (the levels above took what it needed);
  /// IterationLimit (see HierarchicalSolver).
  Hqp,
};

/// "recursive" or "hqp", for logs and reports.
inline const char* solverKindName(SolverKind s) { return s == SolverKind::Hqp ? "hqp" : "recursive"; }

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
  Switching switching = Switching::Discrete;
  /// How max_velocity saturates (see Saturation).
  Saturation saturation = Saturation::Uniform;
  /// The solver (see SolverKind).
  SolverKind solver = SolverKind::Recursive;
  /// SolverKind::Hqp only: bound on |zeta_i - zeta_prev_i| / dt ([rad/s^2] or [m/s^2]), hard like
  /// max_velocity: empty for none, one value for all DOF, or one per DOF; needs dt > 0. Where the
  /// previous command is so far outside max_velocity that both cannot hold, max_velocity wins (the
  /// DOF goes to the bound nearest to its acceleration window; accelerationOverridden() says so).
  Eigen::VectorXd max_acceleration;
  /// The control period [s] for max_acceleration.
  double dt = 0.0;
  /// SolverKind::Hqp only: active-set iterations per update before Status::IterationLimit.
  int max_iterations = 200;
};

/// Remedy (b): zeta is scaled by min_scale + (1 - min_scale) min(1, d / distance)
/// where d is the position error of the goal task [m].
struct DistanceSlowdown {
  int goal_task = -1;      ///< index of a Position or Pose task in the stack
  double distance = 1.0;   ///< [m], full speed beyond it
  double min_scale = 0.2;  ///< scale at the goal, in (0, 1]
};

/// Remedy (c): the base DOF get the weight w_b of a weighted pseudo-inverse
/// (minimum ||W^1/2 zeta||): w_b = base_weight when the goal is within `inner`
/// [m] of the arm's first joint, 1 beyond `outer` [m], a smooth (C1) blend
/// between. The arm joints keep weight 1.
struct ReachWeighting {
  int goal_task = -1;
  double inner = 0.5;
  double outer = 0.8;
  double base_weight = 100.0;  ///< >= 1
};

/// What one level of the stack asked for and got in the last update: the conflict report.
/// Computed on request from the last update (buffers sized at construction; nothing
/// allocates; after a failed update every level reads inactive). The achieved
/// velocity is J_i zeta with the command of the recursion before the uniform velocity scaling
/// (max_velocity, velocity scale, slowdown), which scales every level alike (velocityScale()).
enum class LevelSaturation { None, Scaled, Dropped };

struct LevelReport {
  bool active = false;              ///< taken into account (a != 0; in continuous mode weight > 0)
  double activation = 0.0;          ///< a_i as the task returned it
  int rows = 0;                     ///< m_i
  int rank = 0;                     ///< rank of J_i P_(i-1) (0 when skipped)
  double min_singular_value = 0.0;  ///< smallest kept singular value of J_i P_(i-1) (see RecursiveSolver)
  Eigen::VectorXd requested;        ///< a_i xdot_i (m_i) [task units / s]
  Eigen::VectorXd achieved;         ///< J_i zeta (m_i); zero for inactive levels
  double residual = 0.0;            ///< |requested - achieved| (0 for inactive levels)
  LevelMethod method = LevelMethod::Skipped;  ///< solver path of the level
  /// Saturation::Priority in this update: Scaled for the level whose increment was scaled to fit
  /// the velocity bounds, Dropped for the active levels below it (left out for the cycle: their
  /// rank 0 is the cut, not a conflict); None otherwise.
  LevelSaturation saturation = LevelSaturation::None;
  /// SolverKind::Hqp: the violation |w| of the level's rows (equality rows: |J zeta - xdot|; a set
  /// task's damper rows: how far J_sigma zeta is outside its bounds), and how many of the level's
  /// inequality rows the solution holds at a bound. A set task is `active` when it holds one; its
  /// `requested` is zero and its `residual` is the slack. 0 with the recursion.
  double slack = 0.0;
  int active_inequalities = 0;
  /// The level lost rank to the levels above: active, solved (not skipped, not dropped by
  /// Saturation::Priority) and rank < min(rows, dof), its rows being, for a set task of
  /// SolverKind::Hqp, the damper rows it holds. The one rule the log, the recorder and the
  /// diagnostics read.
  bool deficient = false;
};

class TaskPriority {
 public:
  using TaskPtr = std::shared_ptr<tasks::Task>;

  /// Binds every task to the model (sizing all buffers). Throws
  /// InvalidArgument for an empty stack, a null task, a task that does not fit
  /// the model, a task used twice or already used by another controller, or
  /// invalid options; a construction that throws leaves every task as it was.
  TaskPriority(RobotModelPtr model, std::vector<TaskPtr> tasks, ControllerOptions options = {});
  /// Firmware factory: the constructor's checks without exceptions, for call sites built without
  /// exception handling. Returns the controller with `status` = Status::Ok, or a null pointer
  /// with `status` = Status::InvalidInput (any reason the constructor would throw for, or memory
  /// exhausted) and, when `message` is given, the reason the constructor would have given.
  /// Everything the controller needs is allocated here, once; update() allocates nothing.
  static std::unique_ptr<TaskPriority> create(RobotModelPtr model, std::vector<TaskPtr> tasks,
                                              const ControllerOptions& options, Status& status,
                                              std::string* message = nullptr) noexcept;
  /// Releases the tasks (which may then serve another controller).
  ~TaskPriority() = default;
  TaskPriority(const TaskPriority&) = delete;
  TaskPriority& operator=(const TaskPriority&) = delete;

  /// One control cycle: kinematics, every task's J / xdot / activation, the
  /// recursion, the remedies, the velocity bound. Never allocates for the built-in
  /// tasks. Every failure throws, naming what was wrong: ShapeError / NonFiniteError
  /// for a bad state; for a task, ShapeError (its J or xdot changed shape),
  /// NonFiniteError (a non-finite J, xdot or activation), InvalidArgument (a set task's
  /// activation outside [-1, 1]); NonFiniteError naming the level at which the
  /// command overflowed. (The noexcept overload reports the same as a Status.)
  const Eigen::VectorXd& update(const Eigen::Ref<const Eigen::VectorXd>& eta, const Eigen::Ref<const Eigen::VectorXd>& q);

  /// Firmware variant: never throws. On any failure (bad input, an exception
  /// from a task, a non-finite result) zeta_out is set to zero and a negative
  /// Status is returned. zeta_out must have size dof.
  Status update(const Eigen::Ref<const Eigen::VectorXd>& eta, const Eigen::Ref<const Eigen::VectorXd>& q,
                Eigen::Ref<Eigen::VectorXd> zeta_out) noexcept;

  /// Multi-rate fast update (section 3.2): the same tasks, refreshed at the
  /// measured (eta, q), solved over the arm joints only; the base is treated as
  /// fixed, so the base entries of zeta are exactly zero. Allocates nothing; throws
  /// like update().
  const Eigen::VectorXd& updateArmOnly(const Eigen::Ref<const Eigen::VectorXd>& eta,
                                       const Eigen::Ref<const Eigen::VectorXd>& q);
  Status updateArmOnly(const Eigen::Ref<const Eigen::VectorXd>& eta, const Eigen::Ref<const Eigen::VectorXd>& q,
                       Eigen::Ref<Eigen::VectorXd> zeta_out) noexcept;

  /// The two-pass variant of the underwater multi-rate literature: the arm is solved with the
  /// base's velocity `base_velocity` (nBase() quasi-velocities: the held command, or the measured
  /// one) taken as a known motion, i.e. the recursion starts from zeta_0 = [base_velocity; 0]
  /// instead of zero, over the arm joints only. Every level then asks the arm for what the base
  /// motion does not already give (a_i xdot_i - J_i zeta_0), so [base_velocity; arm part] meets
  /// the tasks as a full update would, where the lecture's variant adds the held base command on
  /// top of an arm solution for a fixed base. The base entries of the result are zero (the base
  /// part is the caller's); allocates nothing; throws like update().
  const Eigen::VectorXd& updateArmWithKnownBase(const Eigen::Ref<const Eigen::VectorXd>& eta,
                                                const Eigen::Ref<const Eigen::VectorXd>& q,
                                                const Eigen::Ref<const Eigen::VectorXd>& base_velocity);

  /// zeta of the last update (zero before the first).
  const Eigen::VectorXd& zeta() const { return zeta_; }
  Status status() const { return status_; }
  /// Whether an update ran since construction or the last reset() (before one, report() and
  /// activations() describe no cycle).
  bool hasUpdated() const { return has_updated_; }
  /// Uniform factor (<= 1) applied by max_velocity, the velocity scale and the
  /// slowdown in the last update.
  double velocityScale() const { return scale_; }
  /// Activation of each task in the last update.
  const Eigen::VectorXd& activations() const { return activations_; }
  /// The margin of every task (Task::margin: the signed distance to the border of each set
  /// task's safe set, NaN for equality tasks) at the state (eta, q), written into `out` (one
  /// entry per task). Evaluated in a workspace of its own: the tasks, the last command and the
  /// controller's kinematics are untouched, so a simulator can check safety between control
  /// steps. Throws ShapeError / NonFiniteError for a bad state or `out`. Never allocates.
  void margins(const Eigen::Ref<const Eigen::VectorXd>& eta, const Eigen::Ref<const Eigen::VectorXd>& q,
               Eigen::Ref<Eigen::VectorXd> out) const;
  /// The kinematics of the state last passed to margins() (a simulator that checks margins
  /// between control steps reads the tip's pose there instead of computing it again).
  const KinematicsData& marginsData() const { return monitor_data_; }
  /// The conflict report of the last update, one entry per task in stack order (formed on
  /// request, so the loop does not pay for it; not for concurrent calls on one controller).
  const std::vector<LevelReport>& report() const {
    fillReport();
    return report_;
  }
  /// The first active level that was rank deficient in the last update, -1 if none.
  int firstRankDeficientLevel() const {
    fillReport();
    return first_deficient_;
  }
  /// Clears the hysteresis state of every task and the last command.
  void reset();

  const std::vector<TaskPtr>& tasks() const { return tasks_; }
  const RobotModel& model() const { return *model_; }
  const RobotModelPtr& modelPtr() const { return model_; }
  const KinematicsData& data() const { return data_; }
  const RecursiveSolver& solver() const { return solver_; }
  /// SolverKind::Hqp: the hierarchical QP (level k + 1 is task k; level 0 the bounds on zeta);
  /// null with the recursion.
  const HierarchicalSolver* hierarchicalSolver() const { return hqp_.get(); }
  /// SolverKind::Hqp with max_acceleration: whether, in the last update, max_velocity won over
  /// the acceleration bound for some DOF (the previous command was too far outside it).
  bool accelerationOverridden() const { return acceleration_overridden_; }
  /// The command the next update's acceleration bound starts from (zeta() until the next update):
  /// the measured velocity when the controller takes over a moving robot. ShapeError /
  /// NonFiniteError for a wrong size or a non-finite entry.
  void setPreviousCommand(const Eigen::Ref<const Eigen::VectorXd>& zeta);
  /// The orthonormal directions the levels of the last update used, and P = I - Q Q^T (both in
  /// the solver's coordinates): RecursiveSolver's, formed on request (not const: the last
  /// level's directions are formed only when asked for).
  Eigen::Block<const Eigen::MatrixXd, Eigen::Dynamic, Eigen::Dynamic, true> usedDirections() {
    return solver_.usedDirections();
  }
  const Eigen::MatrixXd& nullSpaceProjector() { return solver_.nullSpaceProjector(); }
  const ControllerOptions& options() const { return options_; }
  void setDamping(double damping);
  void setSwitching(Switching switching);
  void setSaturation(Saturation saturation) { options_.saturation = saturation; }
  /// Saturation::Priority: the level whose increment was scaled in the last update (-1 when
  /// none was), and the fraction of it kept, in [0, 1].
  int saturatedLevel() const { return saturated_level_; }
  double saturatedLevelFraction() const { return saturated_fraction_; }

  /// Remedy (a): a constant factor in (0, 1] on zeta.
  void setVelocityScale(double scale);
  double velocityScaleSetting() const { return velocity_scale_; }
  /// Remedy (b); throws InvalidArgument for a bad goal task or parameters.
  void setSlowdown(const DistanceSlowdown& slowdown);
  void clearSlowdown() { slowdown_enabled_ = false; }
  /// Remedy (c); throws InvalidArgument for a bad goal task or parameters.
  void setReachWeighting(const ReachWeighting& weighting);
  void clearReachWeighting() { reach_enabled_ = false; }
  /// Static weights per DOF (> 0, at most 1e12 apart), combined with the reach weighting; only
  /// their ratios matter (they are normalised by the smallest).
  void setWeights(const Eigen::VectorXd& weights);
  void clearWeights();
  /// The weights W of the last update (1 where none apply).
  const Eigen::VectorXd& effectiveWeights() const { return weights_effective_; }

 private:
  void runCycle(bool arm_only, const Eigen::VectorXd* base_motion = nullptr);
  // SolverKind::Hqp: the bounds on zeta of this cycle (level 0), then the hierarchical QP.
  void runHierarchical(bool arm_only, const Eigen::VectorXd* base_motion);
  void setHierarchicalBounds(bool arm_only, const Eigen::VectorXd* base_motion);
  void setUpHierarchical();
  void fillHierarchicalReport() const;
  Status hierarchicalStatus() const;  // Ok, Saturated, RankDeficient from the levels' slack and the bounds held
  void shiftDesiredVelocities(const Eigen::VectorXd* base_motion);
  void fillReport() const;
  [[noreturn]] void throwFailure() const;
  Status guardedCycle(const Eigen::Ref<const Eigen::VectorXd>& eta, const Eigen::Ref<const Eigen::VectorXd>& q,
                      Eigen::Ref<Eigen::VectorXd> zeta_out, bool arm_only) noexcept;
  bool refreshTasks();
  void applyScaling();
  double remedyScale() const;  // remedies (a) and (b): the velocity scale times the slowdown's factor
  // Saturation::Priority: zeta (before the uniform factor `scale`) cut at the first level whose
  // command exceeds a bound; returns false if a solve failed (status_ says why).
  bool saturateByPriority(double scale);
  bool withinBounds(const Eigen::VectorXd& zeta, double scale) const;
  double goalDistance(int task) const;
  int checkGoalTask(int index, const char* what) const;
  // Switches on the holding tasks whose boundary the command would cross, and solves again.
  void holdBoundaries();
  // max_velocity / max_acceleration as one bound per DOF (ShapeError / InvalidArgument naming `what`).
  static Eigen::VectorXd perDofBounds(const char* what, const Eigen::VectorXd& given, Eigen::Index dof);
  static std::vector<int> bindAll(const RobotModel& model, const std::vector<TaskPtr>& tasks, const void* owner);

  // Binds the tasks for this controller and releases them when the controller goes (also when
  // a later member or the constructor's body throws).
  struct TaskBinding {
    TaskBinding(const RobotModel& model, const std::vector<TaskPtr>& tasks, const void* owner)
        : tasks(&tasks), owner(owner), dims(bindAll(model, tasks, owner)) {}
    ~TaskBinding() {
      for (const auto& t : *tasks) {
        if (t) t->release(owner);
      }
    }
    TaskBinding(const TaskBinding&) = delete;
    TaskBinding& operator=(const TaskBinding&) = delete;
    const std::vector<TaskPtr>* tasks;
    const void* owner;
    std::vector<int> dims;
  };

  RobotModelPtr model_;
  std::vector<TaskPtr> tasks_;
  TaskBinding binding_;
  ControllerOptions options_;
  KinematicsData data_;
  mutable KinematicsData monitor_data_;  // margins(): the kinematics of the state it is asked about
  RecursiveSolver solver_;
  std::vector<TaskTerm> terms_;
  // SolverKind::Hqp: the solver, each task's level (its J / xdot, or its damper rows), the bounds.
  std::unique_ptr<HierarchicalSolver> hqp_;
  std::vector<HqpLevel> hqp_levels_;
  Eigen::VectorXd box_lower_, box_upper_, max_acceleration_;
  bool acceleration_overridden_ = false;
  std::vector<Eigen::VectorXd> shifted_;  // two-pass arm-only updates: a_i xdot_i - J_i zeta_0, over a_i
  Eigen::VectorXd base_motion_;
  bool xdot_shifted_ = false;  // the terms point at shifted_ (the last cycle was two-pass)
  std::vector<int> dims_;  // rows of each level, fixed at bind time
  mutable std::vector<LevelReport> report_;  // formed by report(), from the last update
  mutable int first_deficient_ = -1;
  int invalid_task_ = -1;  // the task whose activation was invalid in the last update
  int holding_ = 0;        // tasks armed to hold their boundary in the last update (holdBoundaries)
  Eigen::VectorXd zeta_;
  Eigen::VectorXd activations_;
  Eigen::VectorXd max_velocity_;  // one per DOF, +inf when unbounded
  double scale_ = 1.0;
  int saturated_level_ = -1;
  double saturated_fraction_ = 1.0;
  Status status_ = Status::Ok;
  bool has_updated_ = false;

  double velocity_scale_ = 1.0;
  bool slowdown_enabled_ = false;
  DistanceSlowdown slowdown_;
  bool reach_enabled_ = false;
  ReachWeighting reach_;
  bool static_weights_ = false;
  Eigen::VectorXd weights_static_, weights_effective_, column_scales_;
  Eigen::VectorXd sat_fit_, sat_over_;  // Saturation::Priority: the commands with and without the cut level
  std::vector<double> sat_activation_;  // the activations the cut stack overrides, restored after
};

}  // namespace kinstack
