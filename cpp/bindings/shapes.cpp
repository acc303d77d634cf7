// Python binding of the collision shapes (kinstack.Sphere, Capsule, Plane).
#include "bindings.hpp"

namespace kinstack {
namespace bindings {

namespace {
std::optional<tasks::FrameRef> optionalFrame(const py::object& frame, const char* what) {
  if (frame.is_none()) return std::nullopt;
  return frameRef(frame, what);
}
std::string nameOr(const py::object& name) { return name.is_none() ? std::string() : name.cast<std::string>(); }
}  // namespace

void bindShapes(py::module_& m) {
  py::classh<Shape>(m, "Shape", R"doc(
Base of the collision shapes used by :class:`kinstack.tasks.Clearance`: a core (point, segment
or plane) swollen by a radius. A shape with ``frame=None`` is fixed in the world (world
coordinates) and may be moved every cycle; with a frame (a link name or an index in
``Robot.frame_names``) it is a robot body, its points in that link's coordinates.
)doc")
      .def_property("name", &Shape::name, &Shape::setName, "Name used in task names, logs and plots.")
      .def_property_readonly("type", [](const Shape& s) {
        return s.type() == Shape::Type::Sphere ? "sphere" : s.type() == Shape::Type::Capsule ? "capsule" : "plane";
      })
      .def_property_readonly("frame", [](const Shape& s) -> py::object {
        if (!s.frame()) return py::none();
        if (!s.frame()->name().empty()) return py::str(s.frame()->name());
        return py::int_(s.frame()->index());
      }, "The carrying link (its name or index, as given), or None for a world shape.")
      .def_property_readonly("radius", &Shape::radius, "Radius [m] (0 for a plane).")
      .def("__repr__", [](const Shape& s) {
        const char* t = s.type() == Shape::Type::Sphere ? "Sphere" : s.type() == Shape::Type::Capsule ? "Capsule" : "Plane";
        return std::string("<kinstack.") + t + " '" + s.name() + "'" +
               (s.frame() ? " on '" + s.frame()->label() + "'" : std::string(" in the world")) + ">";
      });

  py::classh<Sphere, Shape>(m, "Sphere", R"doc(
Sphere of ``radius`` [m] around ``point``.

Args:
    radius: [m], >= 0.
    frame: None (fixed in the world; ``point`` in world coordinates) or the carrying link.
    point: ``(3,)`` centre [m], in the frame's coordinates (world for ``frame=None``).
    name: for task names and plots (default ``"<frame>:sphere"`` or ``"sphere"``).
)doc")
      .def(py::init([](double radius, const py::object& frame, const py::object& point, const py::object& name) {
             return std::make_shared<Sphere>(radius, optionalFrame(frame, "Sphere"),
                                             point.is_none() ? Eigen::Vector3d::Zero() : vector3(point, "Sphere point"),
                                             nameOr(name));
           }),
           py::arg("radius"), py::arg("frame") = py::none(), py::arg("point") = py::none(), py::arg("name") = py::none())
      .def_property("center", [](const Sphere& s) { return Eigen::Vector3d(s.center()); },
                    [](Sphere& s, const py::object& c) { s.setCenter(vector3(c, "Sphere center")); },
                    "(3,) centre [m] (frame coordinates, or world).")
      .def("set_center", [](Sphere& s, const py::object& c) { s.setCenter(vector3(c, "Sphere center")); }, py::arg("center"),
           "Moves the sphere (e.g. from a sonar detection).")
      .def_property("radius", &Sphere::radius, &Sphere::setRadius, "Radius [m], >= 0.");

  py::classh<Capsule, Shape>(m, "Capsule", R"doc(
Capsule: the points within ``radius`` [m] of the segment ``a``-``b`` (a link, a hull, a pipe).

Args:
    radius: [m], >= 0.
    a, b: ``(3,)`` segment ends [m], in the frame's coordinates (world for ``frame=None``).
    frame: None (fixed in the world) or the carrying link.
    name: for task names and plots.
)doc")
      .def(py::init([](double radius, const py::object& a, const py::object& b, const py::object& frame, const py::object& name) {
             return std::make_shared<Capsule>(radius, vector3(a, "Capsule a"), vector3(b, "Capsule b"),
                                              optionalFrame(frame, "Capsule"), nameOr(name));
           }),
           py::arg("radius"), py::arg("a"), py::arg("b"), py::arg("frame") = py::none(), py::arg("name") = py::none())
      .def_property_readonly("a", [](const Capsule& s) { return Eigen::Vector3d(s.a()); })
      .def_property_readonly("b", [](const Capsule& s) { return Eigen::Vector3d(s.b()); })
      .def("set_segment", [](Capsule& s, const py::object& a, const py::object& b) {
             s.setSegment(vector3(a, "Capsule a"), vector3(b, "Capsule b"));
           }, py::arg("a"), py::arg("b"), "Moves the segment.")
      .def_property("radius", &Capsule::radius, &Capsule::setRadius, "Radius [m], >= 0.");

  py::classh<Plane, Shape>(m, "Plane", R"doc(
A plane in the world (a seabed, a wall): the free side is ``normal . x >= offset``.

Args:
    normal: ``(3,)`` non-zero (normalised here), pointing into the free side.
    offset: [m].
    name: for task names and plots.
)doc")
      .def(py::init([](const py::object& normal, double offset, const py::object& name) {
             return std::make_shared<Plane>(vector3(normal, "Plane normal"), offset, name.is_none() ? std::string() : name.cast<std::string>());
           }),
           py::arg("normal"), py::arg("offset"), py::arg("name") = py::none())
      .def_property_readonly("normal", [](const Plane& s) { return Eigen::Vector3d(s.normal()); }, "Unit normal (world).")
      .def_property_readonly("offset", &Plane::offset, "[m]")
      .def("set_plane", [](Plane& s, const py::object& n, double offset) { s.setPlane(vector3(n, "Plane normal"), offset); },
           py::arg("normal"), py::arg("offset"), "Moves the plane (e.g. from a sonar or an altimeter).");
}

}  // namespace bindings
}  // namespace kinstack
