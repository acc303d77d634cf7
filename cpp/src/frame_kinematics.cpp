#include "kinstack/frame_kinematics.hpp"

#include <cmath>

namespace kinstack {

namespace {
// World axis of each controlled rotational base rate (lecture 4, section 2.2), or zero.
struct BaseRotationAxes {
  int column[3];
  Eigen::Vector3d axis[3];
};
BaseRotationAxes baseRotationAxes(const RobotModel& model, const KinematicsData& data) {
  const double yaw = data.eta[5];
  return {{model.baseColumn(BaseAxis::Yaw), model.baseColumn(BaseAxis::Pitch), model.baseColumn(BaseAxis::Roll)},
          {Eigen::Vector3d::UnitZ(), Eigen::Vector3d(-std::sin(yaw), std::cos(yaw), 0.0), data.T_world_body.linear().col(0)}};
}
}  // namespace

Eigen::Isometry3d framePose(const RobotModel& model, const KinematicsData& data, int frame) noexcept {
  const int parent = model.frames()[static_cast<std::size_t>(frame)].parent_joint;
  const Eigen::Isometry3d& P = parent >= 0 ? data.T_world_joint[static_cast<std::size_t>(parent)] : data.T_world_body;
  return P * model.alignedFrame(frame);
}

void frameJacobian(const RobotModel& model, const KinematicsData& data, int frame, const Eigen::Vector3d& p,
                   Eigen::Ref<Eigen::MatrixXd> J) noexcept {
  J.setZero();
  const BaseRotationAxes rot = baseRotationAxes(model, data);
  const Eigen::Vector3d lever = p - data.T_world_body.translation();
  for (int k = 0; k < 3; ++k) {
    if (rot.column[k] < 0) continue;
    J.col(rot.column[k]).head<3>() = rot.axis[k].cross(lever);
    J.col(rot.column[k]).tail<3>() = rot.axis[k];
  }
  for (int k = 0; k < 3; ++k) {
    const int c = model.baseColumn(static_cast<BaseAxis>(static_cast<int>(BaseAxis::X) + k));
    if (c >= 0) J.col(c).head<3>() = data.T_world_body.linear().col(k);
  }
  const int parent = model.frames()[static_cast<std::size_t>(frame)].parent_joint;
  const int nb = model.nBase();
  for (int i = 0; i <= parent; ++i) {
    const Eigen::Vector3d& a = data.joint_axis_world[static_cast<std::size_t>(i)];
    if (model.alignedJoints()[static_cast<std::size_t>(i)].revolute) {
      J.col(nb + i).head<3>() = a.cross(p - data.joint_origin_world[static_cast<std::size_t>(i)]);
      J.col(nb + i).tail<3>() = a;
    } else {
      J.col(nb + i).head<3>() = a;
    }
  }
}

void addPointVelocityRow(const RobotModel& model, const KinematicsData& data, int frame, const Eigen::Vector3d& p,
                         const Eigen::Vector3d& d, double scale, RowRef row) noexcept {
  const BaseRotationAxes rot = baseRotationAxes(model, data);
  const Eigen::Vector3d lever = p - data.T_world_body.translation();
  // d . (a x r) = a . (r x d)
  const Eigen::Vector3d moment = lever.cross(d);
  for (int k = 0; k < 3; ++k) {
    if (rot.column[k] >= 0) row[rot.column[k]] += scale * rot.axis[k].dot(moment);
  }
  for (int k = 0; k < 3; ++k) {
    const int c = model.baseColumn(static_cast<BaseAxis>(static_cast<int>(BaseAxis::X) + k));
    if (c >= 0) row[c] += scale * data.T_world_body.linear().col(k).dot(d);
  }
  const int parent = model.frames()[static_cast<std::size_t>(frame)].parent_joint;
  const int nb = model.nBase();
  for (int i = 0; i <= parent; ++i) {
    const Eigen::Vector3d& a = data.joint_axis_world[static_cast<std::size_t>(i)];
    if (model.alignedJoints()[static_cast<std::size_t>(i)].revolute) {
      row[nb + i] += scale * a.dot((p - data.joint_origin_world[static_cast<std::size_t>(i)]).cross(d));
    } else {
      row[nb + i] += scale * a.dot(d);
    }
  }
}

void addAngularVelocityRow(const RobotModel& model, const KinematicsData& data, int frame, const Eigen::Vector3d& d,
                           double scale, RowRef row) noexcept {
  const BaseRotationAxes rot = baseRotationAxes(model, data);
  for (int k = 0; k < 3; ++k) {
    if (rot.column[k] >= 0) row[rot.column[k]] += scale * rot.axis[k].dot(d);
  }
  const int parent = model.frames()[static_cast<std::size_t>(frame)].parent_joint;
  const int nb = model.nBase();
  for (int i = 0; i <= parent; ++i) {
    if (model.alignedJoints()[static_cast<std::size_t>(i)].revolute) {
      row[nb + i] += scale * data.joint_axis_world[static_cast<std::size_t>(i)].dot(d);
    }
  }
}

}  // namespace kinstack
