// Task: one level of the priority stack (lecture 4, section 1.1).
//
// A task has a Jacobian J (dim x dof, columns in zeta order), a desired task
// velocity xdot (dim) and an activation a. Equality tasks always have a = 1
// and xdot = sigma_dot_d + K sigma_tilde (feed-forward plus gain times error);
// set tasks switch a between 0 and +-1 with hysteresis. Tasks never touch the
// solver: the controller calls update() with the kinematics of the current
// state, then hands (J, xdot, a) to the RecursiveSolver.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "kinstack/kinematics_data.hpp"
#include "kinstack/robot_model.hpp"
#include "kinstack/tasks/frame_ref.hpp"

namespace kinstack {
namespace tasks {

class Task {
 public:
  enum class Kind { Equality, Set };

  virtual ~Task() = default;
  Task& operator=(const Task&) = delete;

  /// A new task with this one's configuration (name, target, gains, thresholds, rates; the
  /// shapes of a Clearance or Altitude are shared, not copied: moving one moves it for every
  /// copy), unbound and with its hysteresis cleared: one more copy of the
  /// task for another controller (kinstack::Batch makes one per robot). Throws InvalidArgument
  /// for a task that cannot be copied (one written in Python: its state lives in Python).
  std::shared_ptr<Task> clone() const;

  /// Human-readable name, for logs and plots (e.g. "position", "joint_limit[arm_joint2]").
  const std::string& name() const { return name_; }
  void setName(std::string name) { name_ = std::move(name); }
  Kind kind() const { return kind_; }
  /// Number of rows (m_i); 0 until bound when it depends on the robot.
  int dim() const { return dim_; }

  /// Prepares the task for `model` on behalf of `owner` (the controller that binds it):
  /// resolves joint names, checks that the task fits and sizes every buffer (the only place a
  /// task allocates). Throws InvalidArgument naming the problem. A task serves one controller
  /// at a time, since its hysteresis, resolved joints and J are that controller's state:
  /// binding it for another owner while it is bound throws, before anything changes.
  void bind(const RobotModel& model, const void* owner = nullptr);
  /// Frees the task for another controller (a controller releases its tasks when destroyed).
  void release(const void* owner) noexcept {
    if (owner_ == owner) owner_ = nullptr;
  }
  bool isBound() const { return bound_dof_ >= 0; }

  /// Refreshes J, xdot, the activation and the error from `data`, which holds
  /// the kinematics of the current state. Never allocates.
  virtual void update(const RobotModel& model, const KinematicsData& data) = 0;
  /// Set tasks: the signed margin to the border of the safe set at the state of `data` (>= 0
  /// inside; the error() update() would give), computed without changing the task (no
  /// hysteresis step, no J): what a monitor evaluates between control steps. NaN for tasks
  /// without a safe set. Never allocates.
  virtual double margin(const RobotModel& model, const KinematicsData& data) const {
    (void)model;
    (void)data;
    return std::numeric_limits<double>::quiet_NaN();
  }
  /// Clears internal state (hysteresis). Targets and gains are kept.
  virtual void reset() {}

  /// Set tasks: compute a continuous activation (a smooth ramp across the band
  /// between the activation and deactivation thresholds) instead of the
  /// lecture's discrete one. Ignored by equality tasks.
  void setContinuousActivation(bool on) { continuous_ = on; }
  bool continuousActivation() const { return continuous_; }

  /// Position and Pose tasks: their target position [m] (world); false for
  /// the others. Used by the goal-distance remedies of the controller.
  virtual bool goalPosition(Eigen::Vector3d& target) const {
    (void)target;
    return false;
  }

  /// The link frames (indices in model.frames()) whose poses update() reads from
  /// data.T_world_frame, declared when bound; the controller marks them in its workspace so
  /// that the kinematics computes them in the same pass as the tip.
  const std::vector<int>& usedFrames() const { return used_frames_; }

  const Eigen::MatrixXd& jacobian() const { return J_; }
  const Eigen::VectorXd& desiredVelocity() const { return xdot_; }
  double activation() const { return activation_; }
  /// Set tasks that hold their boundary (JointLimit with setHold(true)): +1 when, armed in its
  /// band, the task forbids sigma to decrease, -1 to increase, 0 otherwise. Such a task returns
  /// activation 0 and xdot = 0 while armed; the controller switches it on (a = holdDirection(),
  /// so that J zeta = 0) only when the command without it would cross the boundary (its tangent
  /// cone), and otherwise leaves it off: the joint stops at the band instead of being pushed back
  /// and forth between the thresholds, and leaves it as soon as the tasks below move it away.
  double holdDirection() const { return hold_direction_; }
  /// Set tasks in the hierarchical QP (ControllerOptions::solver = SolverKind::Hqp): the rows
  /// lower <= C zeta <= upper that keep the task's value sigma inside its set, refreshed by
  /// update() whatever the activation. Each is a velocity damper on the set's edge: for a set
  /// sigma >= edge, J_sigma zeta >= xi (edge - sigma), for sigma <= edge, J_sigma zeta <=
  /// xi (edge - sigma), with xi = rate / band [1/s] (the task's rate and band: see each task).
  /// The speed towards an edge is then at most `rate` at the band's distance and falls to zero at
  /// the edge; in discrete time, with xi dt <= 1, a linear sigma never crosses it. Outside the set
  /// the row asks for the way back at that rate. Empty (0 rows) for equality tasks, whose level
  /// is J zeta = xdot, and for set tasks written in Python.
  int inequalityDim() const { return static_cast<int>(C_.rows()); }
  const Eigen::MatrixXd& inequalityJacobian() const { return C_; }
  const Eigen::VectorXd& inequalityLower() const { return c_lower_; }
  const Eigen::VectorXd& inequalityUpper() const { return c_upper_; }
  /// The damper's band [units of sigma] (NaN for tasks without dampers); the hierarchical QP
  /// needs it > 0.
  double damperBand() const { return band_; }
  /// Whether update() refreshes the damper rows: set by the controller that binds the task (on
  /// with solver "hqp"), so that the recursion does not pay for rows it never reads.
  void enableDampers(bool on) { dampers_ = on; }
  bool dampersEnabled() const { return dampers_; }

  /// Task error sigma_tilde = sigma_d - sigma for equality tasks; for set tasks
  /// the signed distance to the border of the safe set (>= 0 inside).
  const Eigen::VectorXd& error() const { return error_; }

 protected:
  Task(std::string name, int dim, Kind kind) : name_(std::move(name)), kind_(kind), dim_(dim) {}
  /// The configuration and buffers, not the binding: the copy is bound by nobody (see clone()).
  Task(const Task& other);
  /// Task-specific checks and set-up; may change dim (e.g. one row per joint).
  virtual void onBind(const RobotModel& model) { (void)model; }
  /// Called once J_ (zero, dim x dof) exists: tasks whose Jacobian does not depend on the
  /// state (joint and base-axis selections) write it here, not in every update().
  virtual void initJacobian(const RobotModel& model) { (void)model; }
  void setDim(int dim) { dim_ = dim; }
  /// Rows of the hierarchical QP's dampers (sized at bind; 0 for none).
  virtual int inequalityRows() const { return 0; }
  /// Row `row` of the dampers: bounds from sigma, the set's edges (+-inf for none), band and
  /// rate; the caller writes J_sigma into C_.row(row).
  void setDamper(int row, double sigma, double lower_edge, double upper_edge, double rate) {
    const double xi = rate / band_;
    c_lower_[row] = std::isfinite(lower_edge) ? xi * (lower_edge - sigma) : -std::numeric_limits<double>::infinity();
    c_upper_[row] = std::isfinite(upper_edge) ? xi * (upper_edge - sigma) : std::numeric_limits<double>::infinity();
  }
  /// Resolves `frame` for `model` and declares it used (call from onBind); returns its index.
  int useFrame(const RobotModel& model, const FrameRef& frame);

  Eigen::MatrixXd J_;
  Eigen::VectorXd xdot_;
  Eigen::VectorXd error_;
  double activation_ = 1.0;
  Eigen::MatrixXd C_;                 // the dampers' rows (hierarchical QP)
  Eigen::VectorXd c_lower_, c_upper_;
  double band_ = std::numeric_limits<double>::quiet_NaN();
  bool dampers_ = false;
  bool continuous_ = false;
  double hold_direction_ = 0.0;

 private:
  /// clone()'s copy of the concrete task (each built-in task returns make_shared<Self>(*this));
  /// null, the default, for a task that cannot be copied.
  virtual std::shared_ptr<Task> copy() const { return nullptr; }

  std::string name_;
  Kind kind_;
  int dim_;
  int bound_dof_ = -1;
  const RobotModel* bound_model_ = nullptr;
  const void* owner_ = nullptr;
  std::vector<int> used_frames_;
};

/// smoothstep: 0 for x <= 0, 1 for x >= 1, 3x^2 - 2x^3 between (C1).
inline double smoothStep(double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  return x * x * (3.0 - 2.0 * x);
}

/// Base of the equality tasks: xdot = feedforward + K .* error, with a gain K
/// >= 0 [1/s] per row (a scalar is broadcast). With a controller period dt,
/// K dt < 2 keeps the discrete loop stable; K dt <= 1 avoids overshoot.
class EqualityTask : public Task {
 public:
  /// Scalar gain [1/s], >= 0 and finite (InvalidArgument otherwise).
  void setGain(double gain);
  /// One gain per row; size dim() once bound.
  void setGain(const Eigen::VectorXd& gain);
  /// Gains per row (after binding; before, the scalar broadcast if any).
  const Eigen::VectorXd& gain() const { return gain_; }
  /// Feed-forward task velocity sigma_dot_d (size dim); zero by default.
  void setFeedforward(const Eigen::VectorXd& feedforward);
  const Eigen::VectorXd& feedforward() const { return feedforward_; }

 protected:
  EqualityTask(std::string name, int dim, double gain);
  void onBind(const RobotModel& model) override;
  /// Subclass hook for their own checks and sizing.
  virtual void onBindEquality(const RobotModel& model) { (void)model; }
  /// xdot = feedforward + gain .* error (call at the end of update()).
  void composeDesiredVelocity() {
    xdot_ = feedforward_;
    xdot_ += gain_.cwiseProduct(error_);
  }

 private:
  double scalar_gain_;
  bool per_row_gain_ = false;
  Eigen::VectorXd gain_;
  Eigen::VectorXd feedforward_;
};

}  // namespace tasks
}  // namespace kinstack
