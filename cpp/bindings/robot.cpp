// Python binding of kinstack::Robot (model + kinematics workspace).
#include <cstdio>
#include <limits>

#include "bindings.hpp"
#include "kinstack/model_export.hpp"

namespace kinstack {
namespace bindings {

namespace {

py::tuple axesTuple(const RobotModel& model) {
  py::tuple t(model.baseAxes().size());
  for (std::size_t i = 0; i < model.baseAxes().size(); ++i) t[i] = py::str(baseAxisName(model.baseAxes()[i]));
  return t;
}

}  // namespace

namespace {
// A 4x4 homogeneous transform argument (mount=), checked; identity for None.
Eigen::Isometry3d mountArgument(const py::object& mount) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (mount.is_none()) return T;
  rejectComplex(mount, "mount");
  const Array mount_array = Array::ensure(mount);
  if (!mount_array) throw InvalidArgument("mount: expected a 4x4 array of numbers");
  const MatrixMap M = matrixView(mount_array, "mount", 4, 4);
  checks::finite("mount", M);
  if (!M.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1), 1e-12)) {
    throw InvalidArgument("mount: the last row of a homogeneous transform must be [0, 0, 0, 1]");
  }
  T.matrix() = M;
  return T;
}
}  // namespace

void bindRobot(py::module_& m) {
  py::class_<Robot, std::shared_ptr<Robot>>(m, "Robot", py::dynamic_attr(), R"doc(
A vehicle-manipulator system: an immutable chain model plus its own kinematics workspace.

Frames and conventions (see README, "Conventions"):

* ``eta = [x, y, z, roll, pitch, yaw]`` is the pose of the base body frame {B} in the world
  frame {W}, in [m] and [rad], with ``R_world_body = Rz(yaw) @ Ry(pitch) @ Rx(roll)``.
* ``q`` holds the arm joint positions in chain order, [rad] (revolute) or [m] (prismatic).
* ``zeta = [base rates in base_axes order; joint rates]`` is the quasi-velocity vector of length
  ``dof``: yaw, pitch and roll rates [rad/s] (rates of the RPY angles), then the body-frame linear
  velocities v_x, v_y, v_z [m/s], only for the controlled axes, then the joint rates.

Build one with :meth:`from_urdf` or :meth:`from_dh`.
)doc")
      .def_static(
          "from_urdf",
          [](const py::object& path, const std::string& tip, const py::object& root, const py::object& base,
             const py::object& mount) {
            // str or os.PathLike (kinstack.urdf_path returns a pathlib.Path)
            py::object fs = py::module_::import("os").attr("fspath")(path);
            if (!py::isinstance<py::str>(fs)) {
              throw InvalidArgument("path must be a str or an os.PathLike of str, received " +
                                    std::string(py::str(py::type::of(path).attr("__name__"))));
            }
            if (!root.is_none() && !py::isinstance<py::str>(root)) {
              throw InvalidArgument("root must be a link name (str) or None, received an object of type " +
                                    std::string(py::str(py::type::of(root).attr("__name__"))));
            }
            const std::string root_name = root.is_none() ? std::string() : root.cast<std::string>();
            py::object robot = py::cast(std::make_shared<Robot>(
                RobotModel::fromUrdfFile(fs.cast<std::string>(), tip, root_name, parseBase(base), mountArgument(mount))));
            // Where the model came from, for what it does not hold: collision geometry, velocity limits.
            robot.attr("urdf_path") = py::module_::import("os").attr("path").attr("abspath")(fs);
            return robot;
          },
          py::arg("path"), py::arg("tip"), py::arg("root") = py::none(), py::arg("base") = "fixed",
          py::arg("mount") = py::none(),
          R"doc(
Load the chain from link ``root`` to link ``tip`` of a URDF file.

Args:
    path: URDF file (str or os.PathLike); a regular file of at most 64 MiB. Visual and collision
        geometry is ignored, so meshes need not exist.
    tip: the end-effector link; its origin is the point whose velocity the Jacobian gives.
    root: first link of the chain (default: the URDF's root link, taken as the body frame {B}).
    base: a preset (``"fixed"``, ``"unicycle"``, ``"planar"``, ``"girona500"``, ``"floating"``)
        or a sequence of controlled base axes in canonical order, a subset of
        ``("yaw", "pitch", "roll", "x", "y", "z")``.
    mount: ``4x4`` transform ``B_T_root``: the pose of the URDF's root link in the body frame,
        to put an arm URDF on a vehicle without editing it (default: the root link is the body
        frame). With a mount, ``frame_names[0]`` is ``"body"``, the vehicle body itself.

Raises:
    FileError: the file is missing, unreadable, a directory, not a regular file or too large.
    ModelError: malformed or too deeply nested XML, joints that do not form a tree (a link
        joined to itself, a link with two parents, a cycle), unknown link, unsupported joint on
        the chain, no degree of freedom.
    InvalidArgumentError: unknown base preset or axis.
)doc")
      .def_static(
          "from_urdf_string",
          [](const std::string& xml, const std::string& tip, const py::object& root, const py::object& base,
             const py::object& mount) {
            if (!root.is_none() && !py::isinstance<py::str>(root)) {
              throw InvalidArgument("root must be a link name (str) or None, received an object of type " +
                                    std::string(py::str(py::type::of(root).attr("__name__"))));
            }
            const std::string root_name = root.is_none() ? std::string() : root.cast<std::string>();
            py::object robot = py::cast(std::make_shared<Robot>(
                RobotModel::fromUrdfString(xml, tip, root_name, parseBase(base), "<string>", mountArgument(mount))));
            robot.attr("urdf_xml") = xml;
            return robot;
          },
          py::arg("xml"), py::arg("tip"), py::arg("root") = py::none(), py::arg("base") = "fixed",
          py::arg("mount") = py::none(),
          "As :meth:`from_urdf`, from the URDF's XML text.")
      .def_static(
          "from_dh",
          [](const Array& dh, const py::object& base, const py::object& mount, const py::object& limits) {
            const MatrixMap D = matrixView(dh, "dh", -1, 4);
            const Eigen::Isometry3d T = mountArgument(mount);
            Eigen::MatrixXd L;
            if (!limits.is_none()) {
              rejectComplex(limits, "limits");
              const Array limits_array = Array::ensure(limits);
              if (!limits_array) throw InvalidArgument("limits: expected an (n, 2) array of numbers");
              L = matrixView(limits_array, "limits", D.rows(), 2);
            }
            return std::make_shared<Robot>(RobotModel::fromDh(D, parseBase(base), T, L));
          },
          py::arg("dh"), py::arg("base") = "fixed", py::arg("mount") = py::none(), py::arg("limits") = py::none(),
          R"doc(
An all-revolute arm from standard Denavit-Hartenberg parameters.

Args:
    dh: ``(n, 4)`` rows ``(d [m], theta_offset [rad], a [m], alpha [rad])``; link ``i`` is
        ``Tz(d) Rz(q_i + theta_offset) Tx(a) Rx(alpha)``, as in the lecture.
    base: base preset or axes, as in :meth:`from_urdf`.
    mount: ``4x4`` transform ``B_T_0`` from the body frame to the arm's base frame
        (default: identity).
    limits: ``(n, 2)`` joint limits ``[lower, upper]`` [rad]; default unlimited.

Joints are named ``joint1`` ... ``jointn``; the tip is called ``ee``.
)doc")
      .def_property_readonly(
          "dof", [](const Robot& r) { return r.model().dof(); },
          "Length of zeta, n_base + n_joints.")
      .def_property_readonly(
          "n_base", [](const Robot& r) { return r.model().nBase(); }, "Number of controlled base axes.")
      .def_property_readonly(
          "n_joints", [](const Robot& r) { return r.model().nJoints(); }, "Number of movable arm joints.")
      .def_property_readonly(
          "base_axes", [](const Robot& r) { return axesTuple(r.model()); },
          "Controlled base axes, in zeta order (a subset of yaw, pitch, roll, x, y, z).")
      .def_property_readonly(
          "joint_names",
          [](const Robot& r) {
            std::vector<std::string> names;
            for (const auto& j : r.model().joints()) names.push_back(j.name);
            return names;
          },
          "Arm joint names in chain order.")
      .def_property_readonly(
          "joint_types",
          [](const Robot& r) {
            std::vector<std::string> types;
            for (const auto& j : r.model().joints())
              types.push_back(j.type == JointModel::Type::Revolute ? "revolute" : "prismatic");
            return types;
          },
          "Arm joint types in chain order: 'revolute' or 'prismatic'.")
      .def_property_readonly(
          "joint_limits",
          [](const Robot& r) {
            Eigen::MatrixX2d L(r.model().nJoints(), 2);
            for (int i = 0; i < r.model().nJoints(); ++i) L.row(i) << r.model().joint(i).lower, r.model().joint(i).upper;
            return L;
          },
          "``(n_joints, 2)`` array of [lower, upper] limits [rad] or [m]; -inf, inf for continuous joints.")
      .def(
          "velocity_limits", [](const Robot& r) { return r.model().velocityLimits(); },
          R"doc(``max_velocity`` per DOF, ``(dof,)``: inf for the base axes, then each joint's ``<limit
velocity>`` [rad/s] or [m/s] from the URDF (inf where it gives none, or 0); all inf for a robot
not loaded from a URDF. What ``TaskPriority(..., max_velocity="urdf")`` and a scenario's
``max_velocity = "urdf"`` bound the command by.)doc")
      .def_property_readonly(
          "root_link", [](const Robot& r) { return r.model().rootLink(); }, "First link of the chain.")
      .def_property_readonly(
          "tip_link", [](const Robot& r) { return r.model().tipLink(); }, "End-effector link.")
      .def_property_readonly(
          "frame_names", [](const Robot& r) { return r.model().frameNames(); },
          "Every link frame on the chain, in chain order: the root link (the vehicle body) first, the tip last.")
      .def(
          "frame_index",
          [](const Robot& r, const py::object& frame) { return frameRef(frame, "frame_index").resolve(r.model()); },
          py::arg("frame"), "Index of a frame (name or index) in ``frame_names`` (raises InvalidArgumentError listing them).")
      .def(
          "frame_part",
          [](const Robot& r, const py::object& frame) {
            return r.model().frames()[static_cast<std::size_t>(frameRef(frame, "frame_part").resolve(r.model()))].parent_joint;
          },
          py::arg("frame"),
          "The rigid part that carries a frame: the index of the last arm joint before it, -1 for the vehicle body.")
      .def(
          "frame_pose",
          [](Robot& r, const InArray& eta, const InArray& q, const py::object& frame) {
            const int k = frameRef(frame, "frame_pose").resolve(r.model());
            const StateView st = stateView(r.model(), eta, q);
            r.eePose(st.eta, st.q);
            return matrixResult(framePose(r.model(), r.data(), k).matrix());
          },
          py::arg("eta"), py::arg("q"), py::arg("frame"), R"doc(
Pose of a link frame in the world.

Args:
    eta: ``(6,)`` base pose ``[x, y, z, roll, pitch, yaw]`` [m, rad].
    q: ``(n_joints,)`` joint positions [rad or m].
    frame: a link name or an index in :attr:`frame_names`.

Returns:
    ``(4, 4)`` homogeneous transform ``T_world_frame``.
)doc")
      .def(
          "frame_jacobian",
          [](Robot& r, const InArray& eta, const InArray& q, const py::object& frame, const py::object& point) {
            const int k = frameRef(frame, "frame_jacobian").resolve(r.model());
            const Eigen::Vector3d local = point.is_none() ? Eigen::Vector3d::Zero() : vector3(point, "point");
            checks::finite("point", local);
            const StateView st = stateView(r.model(), eta, q);
            r.eePose(st.eta, st.q);
            Eigen::MatrixXd J(6, r.model().dof());
            frameJacobian(r.model(), r.data(), k, framePose(r.model(), r.data(), k) * local, J);
            return matrixResult(J);
          },
          py::arg("eta"), py::arg("q"), py::arg("frame"), py::arg("point") = py::none(), R"doc(
Geometric Jacobian of a point rigidly attached to a link frame.

Args:
    eta, q: the state, as for :meth:`frame_pose`.
    frame: a link name or an index in :attr:`frame_names`.
    point: ``(3,)`` the point in the frame's coordinates [m]; default its origin.

Returns:
    ``(6, dof)`` array ``J`` with ``[v; w] = J @ zeta``: the point's linear velocity [m/s] and
    the frame's angular velocity [rad/s], both in world axes (Pinocchio's
    ``LOCAL_WORLD_ALIGNED``). Joints after the frame have zero columns; the root link (vehicle
    body) has base columns only.
)doc")
      .def(
          "joint_index",
          [](const Robot& r, const std::string& name) { return r.model().jointIndex(name); }, py::arg("name"),
          "Index of the joint called ``name`` in q (raises InvalidArgumentError listing the names).")
      .def(
          "ee_pose",
          [](Robot& r, const InArray& eta, const InArray& q) {
            const StateView st = stateView(r.model(), eta, q);
            return matrixResult(r.eePose(st.eta, st.q).matrix());
          },
          py::arg("eta"), py::arg("q"), R"doc(
Pose of the tip link in the world frame.

Args:
    eta: ``(6,)`` base pose ``[x, y, z, roll, pitch, yaw]`` [m, rad].
    q: ``(n_joints,)`` joint positions [rad or m].

Returns:
    ``(4, 4)`` homogeneous transform ``T_world_tip``.
)doc")
      .def(
          "integrate",
          [](const Robot& r, const InArray& eta, const InArray& q, const InArray& zeta, double dt) {
            const StateView st = stateView(r.model(), eta, q);
            const VectorMap z = vectorView(zeta, "zeta", r.model().dof());
            char dt_text[32];
            std::snprintf(dt_text, sizeof dt_text, "%.6g", dt);
            if (!std::isfinite(dt)) throw InvalidArgument(std::string("integrate: dt must be finite, received ") + dt_text);
            Eigen::VectorXd eta_out(6), q_out(r.model().nJoints());
            integrate(r.model(), st.eta, st.q, z, dt, eta_out, q_out);
            if (!eta_out.allFinite() || !q_out.allFinite()) {
              throw NonFiniteError(std::string("integrate: the state after dt = ") + dt_text +
                                   " s is not finite (the displacement zeta * dt overflows); use a smaller dt");
            }
            return py::make_tuple(vectorResult(eta_out, OutArray{py::none()}), vectorResult(q_out, OutArray{py::none()}));
          },
          py::arg("eta"), py::arg("q"), py::arg("zeta"), py::arg("dt"), R"doc(
The state after ``dt`` [s] of the constant command ``zeta`` (what the simulator does; Pink's
``Configuration.integrate_inplace``).

The base quasi-velocities (rates of the controlled RPY angles [rad/s], body-frame linear
velocities [m/s]; uncontrolled ones zero) become a body twist at the current roll and pitch,
integrated exactly with the SE(3) exponential; yaw stays continuous; ``q' = q + qdot dt``.

Returns:
    ``(eta, q)``: new ``(6,)`` and ``(n_joints,)`` arrays.
)doc")
      .def(
          "jacobian",
          [](Robot& r, const InArray& eta, const InArray& q) {
            const StateView st = stateView(r.model(), eta, q);
            return matrixResult(r.jacobian(st.eta, st.q));
          },
          py::arg("eta"), py::arg("q"), R"doc(
Geometric Jacobian of the tip.

Returns:
    ``(6, dof)`` array ``J`` with ``[v; w] = J @ zeta``: ``v`` the linear velocity of the tip's
    origin [m/s] and ``w`` its angular velocity [rad/s], both in world axes.
)doc")
      .def(
          "link_points",
          [](Robot& r, const InArray& eta, const InArray& q) {
            const StateView st = stateView(r.model(), eta, q);
            r.eePose(st.eta, st.q);
            const KinematicsData& d = r.data();
            Eigen::MatrixX3d P(r.model().nJoints() + 2, 3);
            P.row(0) = d.T_world_body.translation().transpose();
            for (int i = 0; i < r.model().nJoints(); ++i) P.row(i + 1) = d.joint_origin_world[static_cast<std::size_t>(i)].transpose();
            P.row(r.model().nJoints() + 1) = d.T_world_tip.translation().transpose();
            return P;
          },
          py::arg("eta"), py::arg("q"),
          "``(n_joints + 2, 3)`` world positions [m]: body origin, each joint origin, tip (for drawing).")
      .def("__repr__", [](const Robot& r) {
        std::string axes;
        for (auto a : r.model().baseAxes()) axes += std::string(axes.empty() ? "" : ", ") + baseAxisName(a);
        return "<kinstack.Robot " + r.model().rootLink() + " -> " + r.model().tipLink() + ", base axes (" + axes +
               "), " + std::to_string(r.model().nJoints()) + " joints, dof " + std::to_string(r.model().dof()) + ">";
      });

  m.def(
      "export_model_header",
      [](const Robot& robot, const std::string& name, const std::string& provenance) {
        return exportModelHeader(robot.model(), name, provenance);
      },
      py::arg("robot"), py::arg("name"), py::arg("provenance") = "", R"doc(
C++ source of a header that builds ``robot``'s model from constants, for firmware without a URDF.

The header defines ``inline kinstack::RobotModel kinstack_models::NAME()`` and needs only
``kinstack::core`` (Eigen): the base axes, the arm mount, every joint (name, type, fixed
transform, axis, limits), the tip transform and every link frame, written with 17 significant
digits, so the model it builds is bit-identical to this one (same poses and Jacobians).
``kinstack export-model`` writes it to a file.

Args:
    robot: the model to export (its kinematics workspace is not part of it).
    name: the C++ function name, an identifier that is not a keyword.
    provenance: lines for the header's opening comment (the URDF, the command).

Raises:
    InvalidArgumentError: ``name`` is not a C++ identifier.
)doc");
}

}  // namespace bindings
}  // namespace kinstack
