// Python binding of the whole-body and UVMS tasks (kinstack.tasks.Clearance, Altitude, ...).
#include "bindings.hpp"

namespace kinstack {
namespace bindings {

namespace {
using namespace kinstack::tasks;

Eigen::Vector3d vec3Or(const py::object& v, const char* what, const Eigen::Vector3d& fallback) {
  return v.is_none() ? fallback : vector3(v, what);
}
}  // namespace

void bindWholeBodyTasks(py::module_& m) {
  py::classh<ScalarSetTask, Task>(m, "ScalarSetTask", R"doc(
Base of the one-row set tasks that keep a scalar ``sigma`` on one side of a limit.

``J`` is ``dsigma/dt`` per unit of zeta. A lower bound (``sigma >= limit``) is held with
``xdot = +rate``, an upper bound (``sigma <= limit``) with ``xdot = -rate``. Hysteresis: a lower
bound switches on at ``sigma <= activation`` and off at ``sigma >= deactivation``
(``limit < activation < deactivation``); an upper bound on at ``sigma >= activation`` and off at
``sigma <= deactivation`` (``deactivation < activation < limit``). ``error`` is the margin to the
limit (>= 0 inside the safe set).
)doc")
      .def_property_readonly("value", &ScalarSetTask::value, "sigma after the last update.")
      .def_property_readonly("limit", &ScalarSetTask::limit)
      .def_property_readonly("bound", [](const ScalarSetTask& t) { return t.bound() == ScalarSetTask::Bound::Lower ? "lower" : "upper"; })
      .def_property_readonly("activation_threshold", &ScalarSetTask::activationThreshold)
      .def_property_readonly("deactivation_threshold", &ScalarSetTask::deactivationThreshold)
      .def_property("rate", &ScalarSetTask::rate, &ScalarSetTask::setRate, "Speed of sigma away from the limit, > 0.")
      .def_property_readonly("state", &ScalarSetTask::state, "Hysteresis state: 0 or 1.");

  py::classh<Clearance, ScalarSetTask>(m, "Clearance", R"doc(
Keeps a robot body clear of an obstacle: ``sigma = d``, the signed surface-to-surface distance
[m] (exact closest points of the two cores minus the radii; < 0 in contact), kept >= 0.

One row: ``J = n^T (J_pA - J_pB)`` with ``pA``, ``pB`` the witness points of the closest pair and
``n`` the unit direction from the obstacle to the body (``J_pB = 0`` for a world obstacle),
``xdot = rate`` [m/s]. On at ``d <= activation``, off at ``d >= deactivation``
(``0 < activation < deactivation``) [m].

Args:
    body: a :class:`kinstack.Sphere` or :class:`kinstack.Capsule` carried by a robot link.
    obstacle: a world Sphere, Capsule or Plane, or another robot body (self-collision).
    activation, deactivation: [m].
    rate: separation speed while active [m/s], > 0.
)doc")
      .def(py::init([](const ShapePtr& body, const ShapePtr& obstacle, double activation, double deactivation, double rate) {
             if (!body || !obstacle) throw InvalidArgument("Clearance: body and obstacle must be kinstack shapes, received None");
             return std::make_shared<Clearance>(body, obstacle, activation, deactivation, rate);
           }),
           py::arg("body"), py::arg("obstacle"), py::arg("activation"), py::arg("deactivation"), py::arg("rate") = 1.0)
      .def_property_readonly("body", &Clearance::body)
      .def_property_readonly("obstacle", &Clearance::obstacle)
      .def_property_readonly("distance", &Clearance::distance, "Signed surface distance of the last update [m].")
      .def_property_readonly("witness_points", [](const Clearance& t) {
        return py::make_tuple(Eigen::Vector3d(t.closest().point_a), Eigen::Vector3d(t.closest().point_b));
      }, "Closest points (on the body, on the obstacle), world [m], of the last update.")
      .def_property_readonly("normal", [](const Clearance& t) { return Eigen::Vector3d(t.closest().normal); },
                             "Unit direction from the obstacle to the body (world) of the last update.");

  py::classh<Altitude, ScalarSetTask>(m, "Altitude", R"doc(
Keeps a body above the seabed: ``sigma = h = n . p - offset`` [m], the height of the point ``p``
(default: the vehicle body origin) above the seabed plane ``(n, offset)``, kept >= ``minimum``.

One row: ``J = n^T J_p``, ``xdot = rate`` [m/s]. On at ``h <= activation``, off at
``h >= deactivation`` (``minimum < activation < deactivation``) [m]. The seabed is a shared
:class:`kinstack.Plane` (default ``z = 0``, normal ``+z``); :meth:`set_measured_altitude` moves
it at the next update so that the point is the measured height above it.

Args:
    minimum, activation, deactivation: [m].
    rate: [m/s], > 0.
    body: the link carrying the point (default the root link: the vehicle body).
    point: (3,) in that link's coordinates [m] (default its origin).
    seabed: a :class:`kinstack.Plane`, shared with other tasks if wanted.
)doc")
      .def(py::init([](double minimum, double activation, double deactivation, double rate, const py::object& body,
                       const py::object& point, std::shared_ptr<Plane> seabed) {
             return std::make_shared<Altitude>(minimum, activation, deactivation, rate, frameRef(body, "Altitude", FrameRef::root()),
                                               vec3Or(point, "Altitude point", Eigen::Vector3d::Zero()), std::move(seabed));
           }),
           py::arg("minimum"), py::arg("activation"), py::arg("deactivation"), py::arg("rate") = 1.0,
           py::arg("body") = py::none(), py::arg("point") = py::none(), py::arg("seabed") = py::none())
      .def_property_readonly("seabed", &Altitude::seabed)
      .def("set_measured_altitude", &Altitude::setMeasuredAltitude, py::arg("altitude"),
           "An altimeter reading [m], applied to the seabed plane at the next update.");

  py::classh<ToolAxisTilt, ScalarSetTask>(m, "ToolAxisTilt", R"doc(
Keeps an axis of a link within ``max_angle`` of a world direction: ``sigma = theta`` [rad], the
angle between ``c = R_world_frame @ axis`` and ``direction``.

One row: with ``u = (c x d) / |c x d|``, ``J = -u^T J_w(frame)``, ``xdot = -rate`` [rad/s]. On at
``theta >= activation``, off at ``theta <= deactivation`` (``deactivation < activation <
max_angle``) [rad]. Rotation about the axis stays free.

Args:
    max_angle, activation, deactivation: [rad], in [0, pi].
    rate: [rad/s], > 0.
    frame: the link (default the tip).
    axis: (3,) in the frame's coordinates (default z).
    direction: (3,) world direction (default down, -z).
)doc")
      .def(py::init([](double max_angle, double activation, double deactivation, double rate, const py::object& frame,
                       const py::object& axis, const py::object& direction) {
             return std::make_shared<ToolAxisTilt>(max_angle, activation, deactivation, rate, frameRef(frame, "ToolAxisTilt"),
                                                   vec3Or(axis, "ToolAxisTilt axis", Eigen::Vector3d::UnitZ()),
                                                   vec3Or(direction, "ToolAxisTilt direction", -Eigen::Vector3d::UnitZ()));
           }),
           py::arg("max_angle"), py::arg("activation"), py::arg("deactivation"), py::arg("rate") = 1.0,
           py::arg("frame") = py::none(), py::arg("axis") = py::none(), py::arg("direction") = py::none())
      .def_property_readonly("axis", [](const ToolAxisTilt& t) { return Eigen::Vector3d(t.axis()); })
      .def_property("direction", [](const ToolAxisTilt& t) { return Eigen::Vector3d(t.direction()); },
                    [](ToolAxisTilt& t, const py::object& d) { t.setDirection(vector3(d, "ToolAxisTilt direction")); });

  py::classh<HorizontalAttitude, ToolAxisTilt>(m, "HorizontalAttitude", R"doc(
Keeps the vehicle level: ``sigma`` = the angle between the body z axis and the world vertical
[rad], kept <= ``max_tilt`` (a :class:`ToolAxisTilt` on the root link, axis z, direction +z).
Only for bases whose roll and pitch are controlled (an error naming the base axes otherwise).

Args:
    max_tilt, activation, deactivation: [rad] (``deactivation < activation < max_tilt``).
    rate: [rad/s], > 0.
)doc")
      .def(py::init<double, double, double, double>(), py::arg("max_tilt"), py::arg("activation"), py::arg("deactivation"),
           py::arg("rate") = 1.0);

  py::classh<Manipulability, ScalarSetTask>(m, "Manipulability", R"doc(
Keeps the arm away from singular poses: ``sigma = mu = sqrt(det(J_a J_a^T))``, with ``J_a`` the arm
columns of the tip Jacobian (its position rows, ``rows="position"``: mu in m^3; or all six,
``rows="full"``), kept >= ``minimum``.

One row: the analytic gradient ``dmu/dq`` (from the SVD of ``J_a`` and the analytic derivative of
the geometric Jacobian; zero base columns, since the base does not change mu), ``xdot = rate``.
On at ``mu <= activation``, off at ``mu >= deactivation`` (``minimum < activation <
deactivation``).
)doc")
      .def(py::init([](double minimum, double activation, double deactivation, double rate, const std::string& rows) {
             if (rows != "position" && rows != "full") {
               throw InvalidArgument("Manipulability: rows must be \"position\" or \"full\", received \"" + rows + "\"");
             }
             return std::make_shared<Manipulability>(minimum, activation, deactivation, rate,
                                                     rows == "full" ? Manipulability::Rows::Full : Manipulability::Rows::Position);
           }),
           py::arg("minimum"), py::arg("activation"), py::arg("deactivation"), py::arg("rate") = 1.0,
           py::arg("rows") = "position")
      .def_property_readonly("rows", [](const Manipulability& t) { return t.rows() == Manipulability::Rows::Full ? "full" : "position"; });

  py::classh<FieldOfView, ScalarSetTask>(m, "FieldOfView", R"doc(
Keeps a world point in a camera's view cone: ``sigma = phi`` [rad], the angle between the optical
axis ``c = R_world_frame @ axis`` and the line of sight ``r = target - p`` (``p`` the frame's
origin), kept <= ``max_angle``.

One row: with ``u = (c x r^) / sin(phi)``, ``w = r^ x u``, ``J = -u^T J_w + w^T J_v / |r|``,
``xdot = -rate`` [rad/s]. On at ``phi >= activation``, off at ``phi <= deactivation``
(``deactivation < activation < max_angle``) [rad].

Args:
    frame: the camera's link (name or index).
    axis: (3,) optical axis in the frame's coordinates.
    target: (3,) world point [m]; ``task.target = ...`` moves it.
    max_angle, activation, deactivation: [rad], in [0, pi].
    rate: [rad/s], > 0.
)doc")
      .def(py::init([](const py::object& frame, const py::object& axis, const py::object& target, double max_angle,
                       double activation, double deactivation, double rate) {
             return std::make_shared<FieldOfView>(frameRef(frame, "FieldOfView"), vector3(axis, "FieldOfView axis"),
                                                  vector3(target, "FieldOfView target"), max_angle, activation, deactivation, rate);
           }),
           py::arg("frame"), py::arg("axis"), py::arg("target"), py::arg("max_angle"), py::arg("activation"),
           py::arg("deactivation"), py::arg("rate") = 1.0)
      .def_property_readonly("axis", [](const FieldOfView& t) { return Eigen::Vector3d(t.axis()); })
      .def_property_readonly("frame_index", &FieldOfView::frameIndex, "The camera's frame index once bound, -1 before.")
      .def_property("target", [](const FieldOfView& t) { return Eigen::Vector3d(t.target()); },
                    [](FieldOfView& t, const py::object& v) { t.setTarget(vector3(v, "FieldOfView target")); });

  py::classh<Reach, ScalarSetTask>(m, "Reach", R"doc(
Keeps the vehicle within the arm's reach of a work point: ``sigma = rho`` [m], the horizontal
distance from the body origin to ``target``, kept <= ``max_distance``.

One row: with ``h`` the unit horizontal direction from the body to the target,
``J = -h^T J_v(body origin)``, ``xdot = -rate`` [m/s]. On at ``rho >= activation``, off at
``rho <= deactivation`` (``deactivation < activation < max_distance``) [m]. Needs a controlled x
or y base axis.
)doc")
      .def(py::init([](const py::object& target, double max_distance, double activation, double deactivation, double rate) {
             return std::make_shared<Reach>(vector3(target, "Reach target"), max_distance, activation, deactivation, rate);
           }),
           py::arg("target"), py::arg("max_distance"), py::arg("activation"), py::arg("deactivation"), py::arg("rate") = 1.0)
      .def_property("target", [](const Reach& t) { return Eigen::Vector3d(t.target()); },
                    [](Reach& t, const py::object& v) { t.setTarget(vector3(v, "Reach target")); });

  py::classh<AxisAlignment, EqualityTask>(m, "AxisAlignment", R"doc(
Equality task, 2 rows: an axis of a link points along a world direction, the rotation about it
left free (a gripper pointing down).

With ``c = R_world_frame @ axis`` and ``(u1, u2)`` an orthonormal basis normal to ``c``:
``J = [u1^T; u2^T] J_w(frame)``, error = ``[u1; u2] . theta (c x d)/|c x d|`` [rad] (the
rotation vector taking ``c`` to ``d``), ``xdot = feedforward + gain * error``.

Args:
    axis: (3,) in the frame's coordinates.
    direction: (3,) world direction.
    gain: K [1/s], >= 0.
    frame: the link (default the tip).
)doc")
      .def(py::init([](const py::object& axis, const py::object& direction, double gain, const py::object& frame) {
             return std::make_shared<AxisAlignment>(vector3(axis, "AxisAlignment axis"), vector3(direction, "AxisAlignment direction"),
                                                    gain, frameRef(frame, "AxisAlignment"));
           }),
           py::arg("axis"), py::arg("direction"), py::arg("gain") = 1.0, py::arg("frame") = py::none())
      .def_property_readonly("axis", [](const AxisAlignment& t) { return Eigen::Vector3d(t.axis()); })
      .def_property("direction", [](const AxisAlignment& t) { return Eigen::Vector3d(t.direction()); },
                    [](AxisAlignment& t, const py::object& d) { t.setDirection(vector3(d, "AxisAlignment direction")); })
      .def_property_readonly("angle", &AxisAlignment::angle, "Angle between the axis and the direction [rad], last update.");
}

}  // namespace bindings
}  // namespace kinstack
