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
      "quaternion_wxyz", [](const py::object& R) { return quaternionWxyz(Eigen::Matrix3d(matrixX(R, "R", 3, 3))); },
      py::arg("R"), "Unit quaternion (w, x, y, z), w >= 0, of a rotation matrix (kinstack.geometry.quaternion_wxyz).");
  m.def(
      "rotation_from_wxyz",
      [](double w, double x, double y, double z) {
        const double n = std::sqrt(w * w + x * x + y * y + z * z);
        if (!std::isfinite(n) || n < 1e-9) {
          throw InvalidArgument("the orientation quaternion (x=" + std::to_string(x) + ", y=" + std::to_string(y) +
                                ", z=" + std::to_string(z) + ", w=" + std::to_string(w) +
                                ") is not a rotation (its norm is zero or not finite)");
        }
        return rotationFromQuaternion(Eigen::Vector4d(w, x, y, z));
      },
      py::arg("w"), py::arg("x"), py::arg("y"), py::arg("z"),
      "Rotation matrix of a quaternion, normalised first (kinstack.geometry.rotation_from_wxyz).");
  m.def(
      "log_so3", [](const py::object& R) { return logSo3(Eigen::Matrix3d(matrixX(R, "R", 3, 3))); }, py::arg("R"),
      "log(R): the rotation vector [rad], angle in [0, pi] (kinstack.geometry.log_so3).");
  m.def(
      "align_z", [](const py::object& d) { return alignZ(vector3(d, "direction")); }, py::arg("direction"),
      "A rotation whose z axis is along direction (kinstack.geometry.align_z).");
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
