#include "kinstack/kinematics.hpp"

#include "kinstack/checks.hpp"

namespace kinstack {

KinematicsData::KinematicsData(const RobotModel& model)
    : J_world_tip(Matrix6Xd::Zero(6, model.dof())),
      joint_origin_world(static_cast<std::size_t>(model.nJoints()), Eigen::Vector3d::Zero()),
      joint_axis_world(static_cast<std::size_t>(model.nJoints()), Eigen::Vector3d::UnitZ()),
      T_world_joint(static_cast<std::size_t>(model.nJoints()), Eigen::Isometry3d::Identity()),
      T_world_frame(static_cast<std::size_t>(model.nFrames()), Eigen::Isometry3d::Identity()),
      frame_needed(static_cast<std::size_t>(model.nFrames()), 0),
      tip_frame(model.tipFrame()),
      cos_q(Eigen::VectorXd::Ones(model.nJoints())),
      sin_q(Eigen::VectorXd::Zero(model.nJoints())),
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
  // RobotModel::alignedJoints): a revolute joint mixes the first two columns of R. R and p are
  // plain scalars (r[i][j] = R(i, j)) so that they stay in registers across the chain; Eigen's
  // 3 x 3 temporaries went through the stack and stalled on store forwarding.
  const Eigen::Matrix3d R0 = data.T_world_body.linear() * model.T_body_root().linear();
  const Eigen::Vector3d p0 = data.T_world_body * model.T_body_root().translation();
  double r[3][3], p[3];
  for (int i = 0; i < 3; ++i) {
    p[i] = p0[i];
    for (int j = 0; j < 3; ++j) r[i][j] = R0(i, j);
  }
  const auto& aligned = model.alignedJoints();
  for (std::size_t k = 0; k < aligned.size(); ++k) {
    if (aligned[k].revolute) {
      const double qk = q[static_cast<Eigen::Index>(k)];
      data.cos_q[static_cast<Eigen::Index>(k)] = std::cos(qk);
      data.sin_q[static_cast<Eigen::Index>(k)] = std::sin(qk);
    }
  }
  for (std::size_t k = 0; k < aligned.size(); ++k) {
    const RobotModel::AlignedJoint& f = aligned[k];
    const double* F = f.R.data();  // column-major
    double n[3][3];
    for (int i = 0; i < 3; ++i) {
      p[i] += r[i][0] * f.p[0] + r[i][1] * f.p[1] + r[i][2] * f.p[2];
      for (int j = 0; j < 3; ++j) n[i][j] = r[i][0] * F[3 * j] + r[i][1] * F[3 * j + 1] + r[i][2] * F[3 * j + 2];
    }
    data.joint_origin_world[k] = Eigen::Vector3d(p[0], p[1], p[2]);
    data.joint_axis_world[k] = Eigen::Vector3d(n[0][2], n[1][2], n[2][2]);
    const double qk = q[static_cast<Eigen::Index>(k)];
    if (f.revolute) {
      const double c = data.cos_q[static_cast<Eigen::Index>(k)], s = data.sin_q[static_cast<Eigen::Index>(k)];
      for (int i = 0; i < 3; ++i) {
        r[i][0] = c * n[i][0] + s * n[i][1];
        r[i][1] = c * n[i][1] - s * n[i][0];
        r[i][2] = n[i][2];
      }
    } else {
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) r[i][j] = n[i][j];
        p[i] += qk * n[i][2];
      }
    }
    if (data.frames_enabled) {
      Eigen::Isometry3d& Tk = data.T_world_joint[k];
      for (int i = 0; i < 3; ++i) {
        Tk.translation()[i] = p[i];
        for (int j = 0; j < 3; ++j) Tk.linear()(i, j) = r[i][j];
      }
    }
  }
  Eigen::Matrix3d R;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) R(i, j) = r[i][j];
  }
  data.T_world_tip.translation() = Eigen::Vector3d(p[0], p[1], p[2]) + R * model.alignedTip().translation();
  data.T_world_tip.linear() = R * model.alignedTip().linear();

  const std::size_t tip_frame = static_cast<std::size_t>(model.tipFrame());
  for (std::size_t k = 0; data.frames_enabled && k < tip_frame; ++k) {
    if (!data.frame_needed[k]) continue;
    const int parent = model.frames()[k].parent_joint;
    const Eigen::Isometry3d& A = model.alignedFrame(static_cast<int>(k));
    Eigen::Isometry3d& T = data.T_world_frame[k];
    const Eigen::Isometry3d& P = parent >= 0 ? data.T_world_joint[static_cast<std::size_t>(parent)] : data.T_world_body;
    T.linear().noalias() = P.linear() * A.linear();
    T.translation().noalias() = P.linear() * A.translation();
    T.translation() += P.translation();
  }

  if (data.frames_enabled && data.frame_needed[tip_frame]) data.T_world_frame[tip_frame] = data.T_world_tip;

  // Columns of the virtual base joints (lecture 4, section 2.2): the rates of
  // yaw, pitch and roll turn the whole system about axes through the body
  // origin; v_x, v_y, v_z translate it along the body axes.
  const Eigen::Vector3d p_tip = data.T_world_tip.translation();
  const Eigen::Vector3d lever = p_tip - data.T_world_body.translation();
  const Eigen::Matrix3d& Rb = data.T_world_body.linear();
  auto& J = data.J_world_tip;
  auto rotational = [&](int col, const Eigen::Vector3d& axis) {
    J.col(col).head<3>() = axis.cross(lever);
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
