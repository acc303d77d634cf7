// Roll-pitch-yaw conventions, used everywhere in kinstack:
//   eta = [x, y, z, roll, pitch, yaw] is the pose of the base body frame {B}
//   in the world frame {W}; R_world_body = Rz(yaw) Ry(pitch) Rx(roll).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <Eigen/Geometry>

namespace kinstack {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6Xd = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Matrix3Xd = Eigen::Matrix<double, 3, Eigen::Dynamic>;

/// R = Rz(yaw) Ry(pitch) Rx(roll) [rad].
inline Eigen::Matrix3d rotationFromRpy(double roll, double pitch, double yaw) {
  // Planar bases and many vehicles hold roll and pitch at exactly 0: skip their sin / cos.
  const double cr = roll == 0.0 ? 1.0 : std::cos(roll), sr = roll == 0.0 ? 0.0 : std::sin(roll);
  const double cp = pitch == 0.0 ? 1.0 : std::cos(pitch), sp = pitch == 0.0 ? 0.0 : std::sin(pitch);
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  Eigen::Matrix3d R;
  R << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
      -sp, cp * sr, cp * cr;
  return R;
}

/// Inverse of rotationFromRpy: [roll, pitch, yaw] with pitch in [-pi/2, pi/2].
/// At pitch = +-pi/2 (gimbal lock) roll is set to 0 and yaw carries the rest.
inline Eigen::Vector3d rpyFromRotation(const Eigen::Matrix3d& R) {
  const double pitch = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
  if (std::hypot(R(0, 0), R(1, 0)) < 1e-12) {
    return {0.0, pitch, std::atan2(-R(0, 1), R(1, 1))};
  }
  return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

/// Body angular velocity [p, q, r] from RPY rates for R = Rz(yaw) Ry(pitch) Rx(roll)
/// (integrate() and the
/// simulator's base models; bases.rpy_rates_to_body_rates in Python).
inline Eigen::Vector3d rpyRatesToBodyRates(double roll, double pitch, double dr, double dp, double dy) {
  const double sr = std::sin(roll), cr = std::cos(roll), sp = std::sin(pitch), cp = std::cos(pitch);
  return {dr - sp * dy, cr * dp + sr * cp * dy, -sr * dp + cr * cp * dy};
}

/// Pose of {B} in {W} from eta = [x, y, z, roll, pitch, yaw].
inline Eigen::Isometry3d poseFromEta(const Vector6d& eta) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotationFromRpy(eta[3], eta[4], eta[5]);
  T.translation() = eta.head<3>();
  return T;
}

/// The unit quaternion (w, x, y, z) of a rotation matrix, with w >= 0 (Shepperd's method: the
/// largest of the four candidates, accurate at every angle).
inline Eigen::Vector4d quaternionWxyz(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  Eigen::Vector4d wxyz(q.w(), q.x(), q.y(), q.z());
  if (wxyz[0] < 0) wxyz = -wxyz;
  return wxyz / wxyz.norm();
}

/// The rotation of a quaternion (w, x, y, z), normalised first. Precondition: its norm is finite
/// and not zero (the bindings check it, naming the quaternion).
inline Eigen::Matrix3d rotationFromQuaternion(const Eigen::Vector4d& wxyz) {
  return Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]).normalized().toRotationMatrix();
}

/// log(R): the rotation vector (axis times angle, angle in [0, pi]) [rad]; log(exp([w])) = w for
/// |w| < pi.
inline Eigen::Vector3d logSo3(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

/// A rotation whose z axis is along `direction` (any non-zero length; zero: the identity's z):
/// x is the unit vector of ref x z with ref = e_y, or e_x when the direction is within 26 degrees
/// of e_y, and y = z x x. What draws cylinders, planes and cones along an axis.
inline Eigen::Matrix3d alignZ(const Eigen::Vector3d& direction) {
  const double n = direction.norm();
  const Eigen::Vector3d z = n > 0 ? Eigen::Vector3d(direction / n) : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d ref = std::abs(z.y()) < 0.9 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d x = ref.cross(z).normalized();
  Eigen::Matrix3d R;
  R << x, z.cross(x), z;
  return R;
}

/// Orientation error in world axes [rad]: the rotation vector (axis times
/// angle, angle in [0, pi]) of R_target * R_current^T. Commanding the angular
/// velocity w = K e (world axes) turns R_current towards R_target.
inline Eigen::Vector3d orientationError(const Eigen::Matrix3d& R_target, const Eigen::Matrix3d& R_current) {
  const Eigen::AngleAxisd aa(R_target * R_current.transpose());
  return aa.angle() * aa.axis();
}

}  // namespace kinstack
