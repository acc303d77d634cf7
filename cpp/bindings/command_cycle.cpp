// kinstack._core.cdr (kinstack::ros2::cdr: a joint state's positions read in place, commands written
// in place) and kinstack._core.CommandCycle (kinstack::ros2::CommandCycle): the hot path of kinstack.ros2's
// controller node, one call from the bytes a subscription took to the bytes a publisher sends.
#include <memory>
#include <vector>

#include "bindings.hpp"
#include "kinstack/ros2/cdr.hpp"
#include "kinstack/ros2/command_cycle.hpp"

namespace kinstack {
namespace bindings {

namespace {

using ros2::BaseCommand;
using ros2::CommandCycle;
namespace cdr = ros2::cdr;

const std::uint8_t* bytesData(const py::bytes& b, std::size_t& size) {
  char* data = nullptr;
  Py_ssize_t n = 0;
  if (PyBytes_AsStringAndSize(b.ptr(), &data, &n) != 0) throw py::error_already_set();
  size = static_cast<std::size_t>(n);
  return reinterpret_cast<const std::uint8_t*>(data);
}

py::bytes messageBytes(const cdr::Float64Message& m) {
  return py::bytes(reinterpret_cast<const char*>(m.bytes().data()), static_cast<py::ssize_t>(m.bytes().size()));
}

py::array_t<double> messageValues(const cdr::Float64Message& m) {
  py::array_t<double> out = newArray(m.size());
  for (int i = 0; i < m.size(); ++i) out.mutable_data()[i] = m.value(i);
  return out;
}

BaseCommand parseBaseCommand(const std::string& kind) {
  if (kind == "none") return BaseCommand::None;
  if (kind == "twist") return BaseCommand::Twist;
  if (kind == "actuators") return BaseCommand::Actuators;
  throw InvalidArgument("CommandCycle: base_command must be 'none', 'twist' or 'actuators', received '" + kind + "'");
}

}  // namespace

void bindCommandCycle(py::module_& root) {
  py::module_ m = root.def_submodule(
      "cdr", "CDR, the serialization of ROS 2 messages, for the fixed layouts of a control cycle (kinstack::cdr).");

  py::classh<cdr::Float64Message>(m, "Float64Message", R"doc(
A message whose CDR bytes are a fixed head and then float64 values, serialized once and its values
rewritten in place: ``std_msgs/Float64MultiArray`` (an empty layout) or ``geometry_msgs/Twist``.
The bytes are rclpy's ``serialize_message`` of the same message but for alignment padding, which
CDR leaves unspecified (kinstack writes zeros).
)doc")
      .def_static("float64_multi_array", &cdr::Float64Message::float64MultiArray, py::arg("n"),
                  "A Float64MultiArray of ``n`` values (all zero).")
      .def_static("twist", &cdr::Float64Message::twist, "A Twist (linear x, y, z, angular x, y, z; all zero).")
      .def(
          "pack",
          [](cdr::Float64Message& msg, const py::object& values) {
            if (PyFloat_Check(values.ptr()) || PyLong_Check(values.ptr())) {
              const double x = py::cast<double>(values);
              for (int i = 0; i < msg.size(); ++i) msg.set(i, x);
            } else {
              const Eigen::VectorXd v = vectorX(values, "values", msg.size());
              for (int i = 0; i < msg.size(); ++i) msg.set(i, v[i]);
            }
            return messageBytes(msg);
          },
          py::arg("values"), "Sets the values (a (size,) array, or one number for all) and returns the message's bytes.")
      .def_property_readonly("size", &cdr::Float64Message::size)
      .def_property_readonly("values", &messageValues, "The values, a new (size,) array.")
      .def_property_readonly("bytes", &messageBytes, "The serialized message (encapsulation header first).");

  py::classh<cdr::JointStatePositions>(m, "JointStatePositions", R"doc(
The positions of a ``sensor_msgs/JointState`` read in place from its CDR bytes (a subscription
with ``raw=True``), when its names are, byte for byte, those of the message :meth:`learn` was
given: a driver's usual stream. Any other message reads as None (other names or order, a
big-endian sender, a position count other than the name count, a short buffer); the caller then
deserializes it whole.
)doc")
      .def(py::init<>())
      .def(
          "learn",
          [](cdr::JointStatePositions& r, const py::bytes& data, const std::vector<int>& order) {
            std::size_t size = 0;
            const std::uint8_t* p = bytesData(data, size);
            return r.learn(p, size, order);
          },
          py::arg("data"), py::arg("order"),
          "Learns the names of ``data`` (a JointState's CDR bytes) and that slot i of :meth:`read` takes the "
          "message's position ``order[i]``. False, nothing learned, for bytes that are not a little-endian "
          "JointState with as many positions as names, or an index outside them.")
      .def(
          "read",
          [](const cdr::JointStatePositions& r, const py::bytes& data) -> py::object {
            std::size_t size = 0;
            const std::uint8_t* p = bytesData(data, size);
            if (!r.learned()) return py::none();
            py::array_t<double> q = newArray(r.slots());
            Eigen::Map<Eigen::VectorXd> out(q.mutable_data(), r.slots());
            if (!r.read(p, size, out)) return py::none();
            return std::move(q);
          },
          py::arg("data"), "The positions in the learned order (a new array), or None (see the class).")
      .def_static(
          "malformed",
          [](const py::bytes& data) -> py::object {
            std::size_t size = 0;
            const std::uint8_t* p = bytesData(data, size);
            const char* why = cdr::JointStatePositions::malformed(p, size);
            return why ? py::object(py::str(why)) : py::object(py::none());
          },
          py::arg("data"),
          "Why ``data`` is not a whole little-endian JointState (header, names, positions, velocities, efforts "
          "within the buffer), or None: checked before rclpy's deserializer, which raises on such bytes and "
          "prints a line per message.")
      .def_property_readonly("learned", &cdr::JointStatePositions::learned);

  py::classh<CommandCycle>(root, "CommandCycle", R"doc(
One control cycle of a controller node on serialized messages: ``step(eta, q)`` runs the
controller's update at the measured state and writes the commands in place, as the bytes a ROS 2
publisher sends (``publish(bytes)``): the joint rates as a ``std_msgs/Float64MultiArray`` in the
order of ``joints`` (for ros2_control's forward_command_controller), and the base's part as a
``geometry_msgs/Twist`` in the topic's base frame (``base_command="twist"``: the base model's
commanded twist, rotated by ``to_topic``) or as a Float64MultiArray of the base model's actuator
commands (``"actuators"``: a thruster allocation). After construction nothing allocates in C++.

Args:
    controller: the :class:`TaskPriority` to run.
    base: the base model's C++ plant (``kinstack.bases.loop_plant(model)``), None for a fixed base.
    base_command: "none" (a fixed base), "twist" or "actuators".
    joints: for each entry of the joint command, the index of the robot's joint (its
        ``joint_names`` order).
    to_topic: (3, 3) rotation from body axes to the topic's base frame (identity; the FRD to
        FLU flip of a z-down world).
)doc")
      .def(py::init([](const std::shared_ptr<TaskPriority>& controller, const std::shared_ptr<sim::BasePlant>& base,
                       const std::string& kind, const std::vector<int>& joints, const Eigen::Matrix3d& to_topic) {
             return std::make_shared<CommandCycle>(controller, base, parseBaseCommand(kind), joints, to_topic);
           }),
           py::arg("controller"), py::arg("base").none(true), py::arg("base_command"), py::arg("joints"), py::arg("to_topic"))
      .def(
          "step",
          [](CommandCycle& c, const InArray& eta, const InArray& q) {
            const StateView st = stateView(c.controller().model(), eta, q);
            const UpdateGuard guard(c.controller());
            return c.step(st.eta, st.q);
          },
          py::arg("eta"), py::arg("q"),
          "The update at (eta, q) and both commands written: True; False when the command is not finite (both "
          "commands then zero). Raises as TaskPriority.update.")
      .def("zero", &CommandCycle::zero, "Both commands zero (a fault; the shutdown).")
      .def_property_readonly(
          "joint_command", [](const CommandCycle& c) { return messageBytes(c.jointCommand()); },
          "The joint command's bytes (Float64MultiArray).")
      .def_property_readonly(
          "base_command", [](const CommandCycle& c) { return messageBytes(c.baseCommand()); },
          "The base command's bytes (Twist, or Float64MultiArray of the actuators; an empty array for none).")
      .def_property_readonly(
          "base_values", [](const CommandCycle& c) { return messageValues(c.baseCommand()); },
          "The base command's values (the twist's six, or the actuators'), a new array.")
      .def_property_readonly(
          "joint_values", [](const CommandCycle& c) { return messageValues(c.jointCommand()); },
          "The joint command's values, a new array.")
      .def_property_readonly(
          "zeta", [](const CommandCycle& c) { return vectorResult(c.zeta(), OutArray{py::none()}); },
          "zeta of the last step, a new array.");
}

}  // namespace bindings
}  // namespace kinstack
