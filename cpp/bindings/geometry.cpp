// kinstack._core's rotation helpers and the SE(3) pose update (integration.hpp, rotation.hpp):
// the one implementation, which kinstack.geometry, the Python base models and the reference
// simulator loop call, as the C++ simulator does.
#include "bindings.hpp"
#include "kinstack/integration.hpp"

namespace kinstack {
namespace bindings {

void bindGeometry(py::module_& m) {
  m.def(
      "rotation_rpy", [](double roll, double pitch, double yaw) { return Eigen::Matrix3d(rotationFromRpy(roll, pitch, yaw)); },
      py::arg("roll"), py::arg("pitch"), py::arg("yaw"),
      "R = Rz(yaw) Ry(pitch) Rx(roll) [rad] (kinstack.geometry.rotation_rpy).");
  m.def(
      "rpy_from_rotation",
      [](const py::object& R, double yaw_hint) {
        const Eigen::Vector3d rpy = rpyFromRotation(Eigen::Matrix3d(matrixX(R, "R", 3, 3)), yaw_hint);
        return py::make_tuple(rpy[0], rpy[1], rpy[2]);
      },
      py::arg("R"), py::arg("yaw_hint") = 0.0,
      "(roll, pitch, yaw) [rad] of R, yaw within pi of yaw_hint (kinstack.geometry.rpy_from_rotation).");
  m.def(
      "rpy_rates_to_body_rates",
      [](double roll, double pitch, const py::object& rates) {
        const Eigen::Vector3d r = vector3(rates, "rates");
        return Eigen::Vector3d(rpyRatesToBodyRates(roll, pitch, r[0], r[1], r[2]));
      },
      py::arg("roll"), py::arg("pitch"), py::arg("rates"),
      "Body angular velocity [p, q, r] from RPY rates for R = Rz(yaw) Ry(pitch) Rx(roll) "
      "(kinstack.geometry.rpy_rates_to_body_rates).");
  m.def(
      "exp_so3", [](const py::object& w) { return expSo3(vector3(w, "w")); }, py::arg("w"),
      "exp([w]) of a rotation vector w [rad] (kinstack.geometry.exp_so3).");
  m.def(
      "integrate_pose",
      [](const py::object& eta, const py::object& v, const py::object& w, double dt) {
        Vector6d pose = vectorX(eta, "eta", 6);
        integratePose(pose, vector3(v, "v_body"), vector3(w, "w_body"), dt);
        return Eigen::VectorXd(pose);
      },
      py::arg("eta"), py::arg("v_body"), py::arg("w_body"), py::arg("dt"),
      "eta after dt [s] under a constant body twist, with the SE(3) exponential "
      "(kinstack.geometry.integrate_pose).");
}

}  // namespace bindings
}  // namespace kinstack
