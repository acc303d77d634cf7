// Python binding of the tasks (module kinstack._core.tasks).
#include <optional>

#include "bindings.hpp"

namespace kinstack {
namespace bindings {

namespace {
using namespace kinstack::tasks;

/// A task written in Python: a subclass of kinstack.tasks.Task implements
/// compute(state) -> (J, xdot, a) or (J, xdot, a, error).
class PyTask : public Task, public py::trampoline_self_life_support {
 public:
  PyTask(int dim, const std::string& name, const std::string& kind)
      : Task(name, dim, kind == "set" ? Kind::Set : Kind::Equality) {
    if (kind != "set" && kind != "equality") {
      throw InvalidArgument("task kind must be \"equality\" or \"set\", received \"" + kind + "\"");
    }
    if (dim < 1) throw InvalidArgument("a task needs at least one row, received dim = " + std::to_string(dim));
  }

  void update(const RobotModel& model, const KinematicsData& data) override {
    py::gil_scoped_acquire gil;
    py::function compute = py::get_override(static_cast<const Task*>(this), "compute");
    if (!compute) throw InvalidArgument("custom task '" + name() + "' does not implement compute(state)");
    // A copy: the state may outlive the cycle (a task may keep it), the controller's workspace not.
    py::object result = compute(py::cast(data, py::return_value_policy::copy));
    if (!py::isinstance<py::tuple>(result) || (py::len(result) != 3 && py::len(result) != 4)) {
      throw InvalidArgument("custom task '" + name() + "': compute() must return (J, xdot, a) or (J, xdot, a, error)");
    }
    py::tuple t = result.cast<py::tuple>();
    const std::string prefix = "custom task '" + name() + "': ";
    J_ = matrixX(t[0], (prefix + "J").c_str(), dim(), model.dof());
    xdot_ = vectorX(t[1], (prefix + "xdot").c_str(), dim());
    activation_ = activationValue(t[2], (prefix + "compute() activation").c_str());
    error_ = t.size() == 4 ? vectorX(t[3], (prefix + "error").c_str(), -1) : xdot_;
  }
};


}  // namespace

void bindTasks(py::module_& root) {
  py::module_ m = root.def_submodule("tasks", "Tasks of the priority stack: equality tasks and set tasks.");

  py::classh<KinematicsData>(root, "KinematicsData", R"doc(
The kinematics of the current state, handed to custom tasks (a copy, so it may be kept after
compute() returns).

Attributes are copies: ``eta`` (6,), ``q`` (n_joints,), ``T_world_body`` and ``T_world_tip``
(4, 4), ``J_world_tip`` (6, dof) with rows [v; w] in world axes.
)doc")
      .def_property_readonly("eta", [](const KinematicsData& d) { return Eigen::VectorXd(d.eta); })
      .def_property_readonly("q", [](const KinematicsData& d) { return d.q; })
      .def_property_readonly("T_world_body", [](const KinematicsData& d) { return Eigen::Matrix4d(d.T_world_body.matrix()); })
      .def_property_readonly("T_world_tip", [](const KinematicsData& d) { return Eigen::Matrix4d(d.T_world_tip.matrix()); })
      .def_property_readonly("J_world_tip", [](const KinematicsData& d) { return Eigen::MatrixXd(d.J_world_tip); });

  py::classh<Task, PyTask>(m, "Task", R"doc(
Base of every task. Subclass it in Python to prototype a task::

    class Altitude(kinstack.tasks.Task):
        def __init__(self, z, gain=1.0):
            super().__init__(dim=1, name="altitude")
            self.z, self.gain = z, gain
        def compute(self, state):
            J = state.J_world_tip[2:3]             # (1, dof)
            err = self.z - state.T_world_tip[2, 3]
            return J, np.array([self.gain * err]), 1.0

``compute(state)`` gets a :class:`kinstack.KinematicsData` and returns ``(J, xdot, a)`` or
``(J, xdot, a, error)`` with ``J`` of shape ``(dim, dof)``, ``xdot`` ``(dim,)`` and the
activation ``a`` (0 skips the task).
)doc")
      .def(py::init<int, const std::string&, const std::string&>(), py::arg("dim"), py::arg("name") = "custom",
           py::arg("kind") = "equality")
      .def_property("name", &Task::name, &Task::setName, "Name used in logs and plots.")
      .def_property_readonly("dim", &Task::dim, "Number of rows (0 until bound if it depends on the robot).")
      .def_property_readonly("kind", [](const Task& t) { return t.kind() == Task::Kind::Set ? "set" : "equality"; })
      .def_property_readonly("jacobian", [](const Task& t) { return t.jacobian(); }, "J after the last update, (dim, dof).")
      .def_property_readonly("desired_velocity", [](const Task& t) { return t.desiredVelocity(); }, "xdot after the last update.")
      .def_property_readonly(
          "inequality_jacobian", [](const Task& t) { return t.inequalityJacobian(); },
          "Set tasks, ``solver='hqp'``: ``C`` of the damper rows ``lower <= C zeta <= upper`` after the last update, "
          "(rows, dof); empty for equality tasks.")
      .def_property_readonly("inequality_lower", [](const Task& t) { return t.inequalityLower(); },
                             "The damper rows' lower bounds, ``(rate / band) (lower edge - sigma)`` (-inf for none).")
      .def_property_readonly("inequality_upper", [](const Task& t) { return t.inequalityUpper(); },
                             "The damper rows' upper bounds, ``(rate / band) (upper edge - sigma)`` (+inf for none).")
      .def_property_readonly("damper_band", &Task::damperBand,
                             "The damper's band [units of sigma]: the activation distance from the edge (NaN without dampers).")
      .def_property_readonly("activation", &Task::activation, "Activation after the last update.")
      .def_property_readonly("error", [](const Task& t) { return t.error(); },
                             "Equality tasks: sigma_d - sigma. Set tasks: distance to the border of the safe set.")
      .def("reset", &Task::reset, "Clear internal (hysteresis) state.");

  py::classh<EqualityTask, Task>(m, "EqualityTask", "Base of the equality tasks: xdot = feedforward + K * error.")
      .def_property(
          "gain", [](const EqualityTask& t) { return t.gain(); },
          [](EqualityTask& t, const py::object& g) {
            if (py::isinstance<py::float_>(g) || py::isinstance<py::int_>(g)) {
              t.setGain(g.cast<double>());
            } else {
              t.setGain(vectorX(g, "gain", t.dim() > 0 ? t.dim() : -1));
            }
          },
          "Gain K [1/s] per row, >= 0 (a number sets every row).")
      .def_property(
          "feedforward", [](const EqualityTask& t) { return t.feedforward(); },
          [](EqualityTask& t, const py::object& v) { t.setFeedforward(vectorX(v, "feedforward", t.dim() > 0 ? t.dim() : -1)); },
          "Feed-forward task velocity sigma_dot_d (dim,).");

  py::classh<Position, EqualityTask>(m, "Position", R"doc(
Tip position in the world, 3 rows.

``sigma = p_tip`` [m] (world axes), ``J`` = linear rows of ``J_world_tip``,
``xdot = feedforward + gain * (target - p_tip)``.

Args:
    target: (3,) desired position [m], world frame.
    gain: K [1/s], >= 0.
    frame: the link whose point is controlled (a name or an index in ``Robot.frame_names``);
        default the tip.
    point: (3,) the controlled point in that frame's coordinates [m]; default its origin.
)doc")
      .def(py::init([](const py::object& target, double gain, const py::object& frame, const py::object& point) {
             return std::make_shared<Position>(vector3(target, "Position target"), gain, frameRef(frame, "Position"),
                                               point.is_none() ? Eigen::Vector3d::Zero() : vector3(point, "Position point"));
           }),
           py::arg("target"), py::arg("gain") = 1.0, py::arg("frame") = py::none(), py::arg("point") = py::none())
      .def_property_readonly("frame", [](const Position& t) { return t.framePoint().frame().label(); })
      .def_property_readonly("point", [](const Position& t) { return Eigen::Vector3d(t.framePoint().point()); })
      .def_property("target", [](const Position& t) { return Eigen::Vector3d(t.target()); },
                    [](Position& t, const py::object& v) { t.setTarget(vector3(v, "Position target")); }, "(3,) [m], world frame.");

  py::classh<Orientation, EqualityTask>(m, "Orientation", R"doc(
Tip orientation, 3 rows: ``J`` = angular rows of ``J_world_tip``; the error is the rotation vector
of ``R_target @ R_tip.T`` [rad] in world axes.

Args:
    target: (3, 3) desired rotation ``R_world_frame``.
    gain: K [1/s], >= 0.
    frame: the link whose orientation is controlled; default the tip.
)doc")
      .def(py::init([](const py::object& target, double gain, const py::object& frame) {
             return std::make_shared<Orientation>(Eigen::Matrix3d(matrixX(target, "Orientation target", 3, 3)), gain,
                                                  frameRef(frame, "Orientation"));
           }),
           py::arg("target"), py::arg("gain") = 1.0, py::arg("frame") = py::none())
      .def_property_readonly("frame", [](const Orientation& t) { return t.framePoint().frame().label(); })
      .def_property("target", [](const Orientation& t) { return Eigen::Matrix3d(t.target()); },
                    [](Orientation& t, const py::object& v) { t.setTarget(Eigen::Matrix3d(matrixX(v, "Orientation target", 3, 3))); });

  auto toIsometry = [](const py::object& obj) {
    const Eigen::Matrix4d M = matrixX(obj, "Pose target", 4, 4);
    checks::finite("Pose target", M);
    if (!M.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1), 1e-12)) {
      throw InvalidArgument("Pose target: the last row of a homogeneous transform must be [0, 0, 0, 1]");
    }
    Eigen::Isometry3d T;
    T.matrix() = M;
    return T;
  };
  py::classh<Pose, EqualityTask>(m, "Pose", R"doc(
Tip pose, 6 rows ``[position; orientation]``: ``J = J_world_tip``; error =
``[target_p - p_tip [m]; rotation vector of R_target R_tip^T [rad]]`` in world axes.

Args:
    target: (4, 4) desired ``T_world_frame`` (its translation: the point's position).
    gain: K [1/s], >= 0 (a (6,) array sets one gain per row via ``task.gain``).
    frame, point: the controlled link and point, as for :class:`Position`; default the tip's origin.
)doc")
      .def(py::init([toIsometry](const py::object& target, double gain, const py::object& frame, const py::object& point) {
             return std::make_shared<Pose>(toIsometry(target), gain, frameRef(frame, "Pose"),
                                           point.is_none() ? Eigen::Vector3d::Zero() : vector3(point, "Pose point"));
           }),
           py::arg("target"), py::arg("gain") = 1.0, py::arg("frame") = py::none(), py::arg("point") = py::none())
      .def_property_readonly("frame", [](const Pose& t) { return t.framePoint().frame().label(); })
      .def_property_readonly("point", [](const Pose& t) { return Eigen::Vector3d(t.framePoint().point()); })
      .def_property("target", [](const Pose& t) { return Eigen::Matrix4d(t.target().matrix()); },
                    [toIsometry](Pose& t, const py::object& v) { t.setTarget(toIsometry(v)); });

  auto jointRef = [](const py::object& joint) -> JointRef {
    if (py::isinstance<py::str>(joint)) return JointRef(joint.cast<std::string>());
    long long value = 0;
    if (indexValue(joint, value)) {  // int, numpy integers
      if (value < 0 || value > 1000000) {
        throw InvalidArgument("joint index must be between 0 and the number of joints - 1, received " +
                              std::string(py::str(joint)));
      }
      return JointRef(static_cast<int>(value));
    }
    throw InvalidArgument("joint must be an index (int) or a URDF joint name (str), received " + std::string(py::repr(joint)));
  };
  py::classh<JointPosition, EqualityTask>(m, "JointPosition", R"doc(
One arm joint, 1 row: ``sigma = q_j``, ``J = e_(n_base + j)``.

Args:
    joint: index in q or URDF joint name (checked when the controller is built).
    target: desired position [rad or m].
    gain: K [1/s], >= 0.
)doc")
      .def(py::init([jointRef](const py::object& joint, double target, double gain) {
             return std::make_shared<JointPosition>(jointRef(joint), target, gain);
           }),
           py::arg("joint"), py::arg("target"), py::arg("gain") = 1.0)
      .def_property("target", &JointPosition::target, &JointPosition::setTarget)
      .def_property_readonly("joint_index", &JointPosition::jointIndex, "Index in q (-1 until bound).");

  py::classh<Posture, EqualityTask>(m, "Posture", R"doc(
The arm's posture: all arm joints, n_joints rows: ``sigma = q``, ``J = [0 | I]``, error
``target - q``.

Args:
    target: (n_joints,) desired joint positions [rad or m].
    gain: K [1/s], >= 0.
)doc")
      .def(py::init([](const py::object& target, double gain) {
             return std::make_shared<Posture>(vectorX(target, "Posture target", -1), gain);
           }),
           py::arg("target"), py::arg("gain") = 1.0)
      .def_property("target", [](const Posture& t) { return t.target(); },
                    [](Posture& t, const py::object& v) { t.setTarget(vectorX(v, "Posture target", t.dim())); });

  py::classh<BasePosition, EqualityTask>(m, "BasePosition", R"doc(
Base position in the world, 3 rows: ``sigma = eta[:3]`` [m]; only the controlled linear axes
have non-zero columns (``R_world_body[:, k]``); uncontrollable components are left alone.

Args:
    target: (3,) desired base position [m], world frame.
    gain: K [1/s], >= 0.
)doc")
      .def(py::init([](const py::object& target, double gain) {
             return std::make_shared<BasePosition>(vector3(target, "BasePosition target"), gain);
           }),
           py::arg("target"), py::arg("gain") = 1.0)
      .def_property("target", [](const BasePosition& t) { return Eigen::Vector3d(t.target()); },
                    [](BasePosition& t, const py::object& v) { t.setTarget(vector3(v, "BasePosition target")); });

  py::classh<BaseHeading, EqualityTask>(m, "BaseHeading", R"doc(
Base yaw, 1 row: ``sigma = eta[5]``, ``J = e_yaw``; the error is wrapped to (-pi, pi].

Args:
    target: desired yaw [rad].
    gain: K [1/s], >= 0.
)doc")
      .def(py::init<double, double>(), py::arg("target"), py::arg("gain") = 1.0)
      .def_property("target", &BaseHeading::target, &BaseHeading::setTarget);

  py::classh<JointLimit, Task>(m, "JointLimit", R"doc(
Joint-limit set task (lecture 4, section 1.2), 1 row: ``J = e_(n_base + j)``, ``xdot = rate``.

The activation follows the lecture's hysteresis: ``a = -1`` once ``q >= upper - activation``,
``a = +1`` once ``q <= lower + activation``, back to 0 only when ``q <= upper - deactivation``
(resp. ``q >= lower + deactivation``). Put joint limits at the top of the stack.

Args:
    joint: index in q or URDF joint name.
    activation: alpha [rad or m], distance from the limit at which the task switches on, >= 0.
    deactivation: delta [rad or m] > alpha, distance at which it switches off (no chatter).
    lower, upper: limits [rad or m]; default: the robot's (required for continuous joints).
    rate: desired joint speed away from the limit [rad/s or m/s], > 0 (the lecture's 1).
    hold: hold the boundary instead of pushing back: armed by the same hysteresis, the task
        stops the joint (``xdot = 0``) only when the command without it would move the joint
        further towards the limit, and lets it go as soon as the tasks below move it away. A
        lower task pushing against the limit then finds the joint at rest at the activation
        threshold, where the push-back makes the discrete mode cycle between the thresholds
        (README, "Smooth task switching"). Beyond the limit it pushes back at ``rate``. Costs
        one more solve per holding task whose boundary the command would cross. Not blended by
        continuous switching (it is on or off).
)doc")
      .def(py::init([jointRef](const py::object& joint, double activation, double deactivation, std::optional<double> lower,
                               std::optional<double> upper, double rate, bool hold) {
             auto task = std::make_shared<JointLimit>(jointRef(joint), activation, deactivation, lower, upper, rate);
             task->setHold(hold);
             return task;
           }),
           py::arg("joint"), py::arg("activation"), py::arg("deactivation"), py::arg("lower") = py::none(),
           py::arg("upper") = py::none(), py::arg("rate") = 1.0, py::arg("hold") = false)
      .def_property("rate", &JointLimit::rate, &JointLimit::setRate)
      .def_property("hold", &JointLimit::hold, &JointLimit::setHold, "Holds the boundary instead of pushing back (see above).")
      .def_property_readonly("hold_direction", &Task::holdDirection,
                             "+1 (-1) while armed to keep q from decreasing (increasing), 0 otherwise.")
      .def_property_readonly("joint_index", &JointLimit::jointIndex)
      .def_property_readonly("lower", [](const JointLimit& t) { return t.isBound() ? t.lower() : std::nan(""); })
      .def_property_readonly("upper", [](const JointLimit& t) { return t.isBound() ? t.upper() : std::nan(""); })
      .def_property_readonly("activation_threshold", [](const JointLimit& t) { return t.isBound() ? t.hysteresis().activationThreshold() : std::nan(""); },
                             "alpha [rad or m] (NaN until bound).")
      .def_property_readonly("deactivation_threshold", [](const JointLimit& t) { return t.isBound() ? t.hysteresis().deactivationThreshold() : std::nan(""); },
                             "delta [rad or m] (NaN until bound).")
      .def_property_readonly("state", [](const JointLimit& t) { return t.isBound() ? t.hysteresis().state() : 0; },
                             "Hysteresis state: -1, 0 or +1.");

  py::classh<Obstacle, Task>(m, "Obstacle", R"doc(
Sphere obstacle avoidance set task (lecture 4, section 1.3) for the tip.

With ``d = norm(p_tip - center)`` and ``n = (p_tip - center) / d``, the task switches on when
``d <= activation`` and off when ``d >= deactivation`` (``radius < activation < deactivation``).

* three-row form (default, the lecture's): ``J = J_v`` (linear rows of ``J_world_tip``),
  ``xdot = rate * n``. It dictates the whole tip velocity while active.
* one-row form (``one_row=True``): ``J = n^T J_v``, ``xdot = rate``. Only the approach speed is
  fixed; tangential motion stays free for lower tasks, so the tip slides around the sphere
  towards the goal. Prefer it when the obstacle lies between the tip and the goal.

Args:
    center: (3,) sphere centre [m], world frame.
    radius: sphere radius [m], >= 0.
    activation, deactivation: distances from the centre [m].
    rate: speed away from the centre while active [m/s], > 0.
    one_row: use the one-row (gradient) form.
)doc")
      .def(py::init([](const py::object& center, double radius, double activation, double deactivation, double rate, bool one_row) {
             return std::make_shared<Obstacle>(vector3(center, "obstacle center"), radius, activation, deactivation, rate, one_row);
           }),
           py::arg("center"), py::arg("radius"), py::arg("activation"), py::arg("deactivation"), py::arg("rate") = 1.0,
           py::arg("one_row") = false)
      .def_property("center", [](const Obstacle& t) { return Eigen::Vector3d(t.center()); },
                    [](Obstacle& t, const py::object& v) { t.setCenter(vector3(v, "obstacle center")); })
      .def_property_readonly("radius", &Obstacle::radius)
      .def_property("rate", &Obstacle::rate, &Obstacle::setRate)
      .def_property_readonly("one_row", &Obstacle::oneRow)
      .def_property_readonly("distance", &Obstacle::distance, "``norm(p_tip - center)`` after the last update [m].")
      .def_property_readonly("activation_distance", [](const Obstacle& t) { return t.hysteresis().activationThreshold(); },
                             "Distance from the centre at which the task switches on [m].")
      .def_property_readonly("deactivation_distance", [](const Obstacle& t) { return t.hysteresis().deactivationThreshold(); },
                             "Distance from the centre at which the task switches off [m].")
      .def_property_readonly("state", [](const Obstacle& t) { return t.hysteresis().state(); }, "Hysteresis state: 0 or 1.");

  bindWholeBodyTasks(m);
}

}  // namespace bindings
}  // namespace kinstack
