#include "kinstack/kinematics.hpp"

#include "kinstack/checks.hpp"

namespace kinstack {

KinematicsData::KinematicsData(const RobotModel& model)
    : J_world_tip(Matrix6Xd::Zero(6, model.dof())),
      joint_origin_world(static_cast<std::size_t>(model.nJoints()), Eigen::Vector3d::Zero()),
      joint_axis_world(static_cast<std::size_t>(model.nJoints()), Eigen::Vector3d::UnitZ()),
      q(Eigen::VectorXd::Zero(model.nJoints())),
      dof(model.dof()),
      n_joints(model.nJoints()) {}

void checkState(const RobotModel& model, const KinematicsData& data, const Eigen::Ref<const Eigen::VectorXd>& eta,
                const Eigen::Ref<const Eigen::VectorXd>& q) {
  checks::vectorSize("eta", eta.size(), 6);
  checks::vectorSize("q", q.size(), model.nJoints());
  checks::finite("eta", eta);
  checks::finite("q", q);
  if (data.dof != model.dof() || data.n_joints != model.nJoints()) {
    throw ShapeError("KinematicsData was built for a model with " + std::to_string(data.dof) +
                     " degrees of freedom, but the model has " + std::to_string(model.dof()));
  }
}

void computeKinematics(const RobotModel& model, KinematicsData& data, const Eigen::Ref<const Eigen::VectorXd>& eta,
                       const Eigen::Ref<const Eigen::VectorXd>& q) {
  checkState(model, data, eta, q);
  computeKinematicsUnchecked(model, data, eta, q);
}

void computeKinematicsUnchecked(const RobotModel& model, KinematicsData& data,
                                const Eigen::Ref<const Eigen::VectorXd>& eta,
                                const Eigen::Ref<const Eigen::VectorXd>& q) noexcept {
  data.eta = eta;
  data.q = q;
  const double roll = eta[3], pitch = eta[4], yaw = eta[5];
  data.T_world_body.linear() = rotationFromRpy(roll, pitch, yaw);
  data.T_world_body.translation() = eta.head<3>();

  // Every joint turns about (or slides along) the z axis of its aligned frame (see
  // RobotModel::alignedJoints): a revolute joint mixes the first two columns of R.
  Eigen::Matrix3d R = data.T_world_body.linear() * model.T_body_root().linear();
  Eigen::Vector3d p = data.T_world_body * model.T_body_root().translation();
  const auto& aligned = model.alignedJoints();
  for (std::size_t i = 0; i < aligned.size(); ++i) {
    const RobotModel::AlignedJoint& f = aligned[i];
    for (int k = 0; k < 3; ++k) {  // p += R f.p; offsets along one axis are common
      if (f.p[k] != 0.0) p += f.p[k] * R.col(k);
    }
    if (f.permutation) {
      const Eigen::Matrix3d R0 = R;
      for (int j = 0; j < 3; ++j) R.col(j) = f.sign[static_cast<std::size_t>(j)] * R0.col(f.col[static_cast<std::size_t>(j)]);
    } else {
      R = R * f.R;
    }
    data.joint_origin_world[i] = p;
    data.joint_axis_world[i] = R.col(2);
    const double qi = q[static_cast<Eigen::Index>(i)];
    if (f.revolute) {
      const double c = std::cos(qi), s = std::sin(qi);
      const Eigen::Vector3d x = R.col(0);
      R.col(0) = c * x + s * R.col(1);
      R.col(1) = c * R.col(1) - s * x;
    } else {
      p.noalias() += qi * R.col(2);
    }
  }
  data.T_world_tip.translation() = p + R * model.alignedTip().translation();
  data.T_world_tip.linear() = R * model.alignedTip().linear();

  // Columns of the virtual base joints (lecture 4, section 2.2): the rates of
  // yaw, pitch and roll turn the whole system about axes through the body
  // origin; v_x, v_y, v_z translate it along the body axes.
  const Eigen::Vector3d p_tip = data.T_world_tip.translation();
  const Eigen::Vector3d r = p_tip - data.T_world_body.translation();
  const Eigen::Matrix3d& Rb = data.T_world_body.linear();
  auto& J = data.J_world_tip;
  auto rotational = [&](int col, const Eigen::Vector3d& axis) {
    J.col(col).head<3>() = axis.cross(r);
    J.col(col).tail<3>() = axis;
  };
  const int cy = model.baseColumn(BaseAxis::Yaw), cp = model.baseColumn(BaseAxis::Pitch),
            cr = model.baseColumn(BaseAxis::Roll);
  if (cy >= 0) rotational(cy, Eigen::Vector3d::UnitZ());
  if (cp >= 0) rotational(cp, Eigen::Vector3d(-std::sin(yaw), std::cos(yaw), 0.0));
  if (cr >= 0) rotational(cr, Rb.col(0));
  for (int k = 0; k < 3; ++k) {
    const int c = model.baseColumn(static_cast<BaseAxis>(static_cast<int>(BaseAxis::X) + k));
    if (c >= 0) {
      J.col(c).head<3>() = Rb.col(k);
      J.col(c).tail<3>().setZero();
    }
  }
  const int nb = model.nBase();
  for (std::size_t i = 0; i < aligned.size(); ++i) {
    const int c = nb + static_cast<int>(i);
    const Eigen::Vector3d& a = data.joint_axis_world[i];
    if (aligned[i].revolute) {
      J.col(c).head<3>() = a.cross(p_tip - data.joint_origin_world[i]);
      J.col(c).tail<3>() = a;
    } else {
      J.col(c).head<3>() = a;
      J.col(c).tail<3>().setZero();
    }
  }
}

}  // namespace kinstack
