#include "kinstack/robot_model.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_set>

#include "kinstack/checks.hpp"
#include "kinstack/errors.hpp"

namespace kinstack {

namespace {
// Offsets beyond this cannot belong to a robot, and would overflow poses and Jacobians.
constexpr double kMaxOffset = 1e6;  // [m]

void checkIsometry(const char* what, const Eigen::Isometry3d& T) {
  checks::finite(what, T.matrix());
  if (T.matrix().row(3) != Eigen::RowVector4d(0.0, 0.0, 0.0, 1.0)) {
    throw InvalidArgument(std::string(what) + ": the last row of a homogeneous transform must be [0, 0, 0, 1]");
  }
  if (T.translation().cwiseAbs().maxCoeff() > kMaxOffset) {
    throw ModelError(std::string(what) + ": an offset of " + std::to_string(T.translation().cwiseAbs().maxCoeff()) +
                     " m is beyond the 1e6 m a robot model may have");
  }
  const Eigen::Matrix3d R = T.linear();
  if (!(R.transpose() * R).isIdentity(1e-9) || R.determinant() < 0) {
    throw InvalidArgument(std::string(what) + ": the rotation part is not a proper rotation matrix");
  }
}
// A rotation M with M e_z = a (unit a).
Eigen::Matrix3d alignZ(const Eigen::Vector3d& a) {
  if ((a - Eigen::Vector3d::UnitZ()).norm() < 1e-15) return Eigen::Matrix3d::Identity();
  if ((a + Eigen::Vector3d::UnitZ()).norm() < 1e-15) return Eigen::Matrix3d(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), a).toRotationMatrix();
}
// A rotation within 1e-12 of a signed permutation becomes exactly that permutation.
void snapPermutation(Eigen::Matrix3d& R) {
  Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
  for (int j = 0; j < 3; ++j) {
    int row = -1;
    for (int i = 0; i < 3; ++i) {
      const double a = std::abs(R(i, j));
      if (a > 1.0 - 1e-12) {
        row = i;
      } else if (a > 1e-12) {
        return;
      }
    }
    if (row < 0) return;
    P(row, j) = R(row, j) > 0 ? 1.0 : -1.0;
  }
  R = P;
}
}  // namespace

RobotModel::RobotModel(std::vector<BaseAxis> base_axes, const Eigen::Isometry3d& T_body_root,
                       std::vector<JointModel> joints, const Eigen::Isometry3d& T_last_tip, std::string root_link,
                       std::string tip_link, std::vector<FrameModel> frames)
    : base_axes_(std::move(base_axes)),
      T_body_root_(T_body_root),
      joints_(std::move(joints)),
      T_last_tip_(T_last_tip),
      root_link_(std::move(root_link)),
      tip_link_(std::move(tip_link)),
      frames_(std::move(frames)) {
  for (int& c : base_column_) c = -1;
  for (std::size_t i = 0; i < base_axes_.size(); ++i) {
    const int a = static_cast<int>(base_axes_[i]);
    if (base_column_[a] >= 0 || (i > 0 && a < static_cast<int>(base_axes_[i - 1]))) {
      throw InvalidArgument("base axes must be distinct and in the canonical order yaw, pitch, roll, x, y, z");
    }
    base_column_[a] = static_cast<int>(i);
  }
  checkIsometry("mount transform (body to arm root)", T_body_root_);
  checkIsometry("tip transform", T_last_tip_);
  for (auto& j : joints_) {
    checkIsometry(("origin of joint '" + j.name + "'").c_str(), j.T_prev_joint);
    const double norm = j.axis.norm();
    if (!std::isfinite(norm) || norm < 1e-12) {
      throw ModelError("joint '" + j.name + "' has a zero or non-finite axis");
    }
    j.axis /= norm;
    if (std::isnan(j.lower) || std::isnan(j.upper) || j.lower > j.upper) {
      throw ModelError("joint '" + j.name + "' has invalid limits [" + std::to_string(j.lower) + ", " +
                       std::to_string(j.upper) + "]: lower must not exceed upper");
    }
    if (!(j.max_velocity > 0)) {
      throw ModelError("joint '" + j.name + "' has a velocity limit of " + std::to_string(j.max_velocity) +
                       ": it must be > 0 (or not given)");
    }
  }
  const int last = static_cast<int>(joints_.size()) - 1;
  if (frames_.empty()) {
    frames_.push_back({root_link_, -1, T_body_root_});
    if (tip_link_ != root_link_) {
      frames_.push_back({tip_link_, last, last >= 0 ? T_last_tip_ : T_body_root_ * T_last_tip_});
    }
  }
  const bool root_listed = std::any_of(frames_.begin(), frames_.end(), [&](const FrameModel& f) {
    return f.name == root_link_ && f.parent_joint == -1;
  });
  if (frames_.empty() || !root_listed || frames_.front().parent_joint != -1 || frames_.back().name != tip_link_) {
    throw ModelError("the frame list must start with the body frame, hold the root link '" + root_link_ +
                     "' on the body and end with the tip '" + tip_link_ + "'");
  }
  std::unordered_set<std::string> frame_names;  // a hash set: a 300,000-link chain loads in linear time
  for (std::size_t k = 0; k < frames_.size(); ++k) {
    const FrameModel& f = frames_[k];
    if (f.parent_joint < -1 || f.parent_joint > last) {
      throw ModelError("frame '" + f.name + "' is carried by joint " + std::to_string(f.parent_joint) +
                       ", but the chain has " + std::to_string(joints_.size()) + " joints");
    }
    checkIsometry(("pose of frame '" + f.name + "'").c_str(), f.T_parent_frame);
    if (!frame_names.insert(f.name).second) throw ModelError("two frames are called '" + f.name + "'");
  }
  std::vector<Eigen::Matrix3d> M_joint;
  Eigen::Matrix3d M_prev = Eigen::Matrix3d::Identity();
  for (const auto& j : joints_) {
    const Eigen::Matrix3d M = alignZ(j.axis);
    AlignedJoint f{M_prev.transpose() * j.T_prev_joint.linear() * M, M_prev.transpose() * j.T_prev_joint.translation(),
                   j.type == JointModel::Type::Revolute};
    snapPermutation(f.R);
    aligned_.push_back(f);
    M_prev = M;
    M_joint.push_back(M);
  }
  for (const FrameModel& f : frames_) {
    // F' = M_i^T F: the frame's pose in joint i's aligned frame (whose z is the joint axis).
    Eigen::Isometry3d A = f.T_parent_frame;
    if (f.parent_joint >= 0) {
      const Eigen::Matrix3d& M = M_joint[static_cast<std::size_t>(f.parent_joint)];
      A.linear() = M.transpose() * f.T_parent_frame.linear();
      A.translation() = M.transpose() * f.T_parent_frame.translation();
    }
    aligned_frames_.push_back(A);
  }
  aligned_tip_ = Eigen::Isometry3d::Identity();
  aligned_tip_.linear() = M_prev.transpose() * T_last_tip_.linear();
  aligned_tip_.translation() = M_prev.transpose() * T_last_tip_.translation();
  if (dof() == 0) {
    throw ModelError("the chain from '" + root_link_ + "' to '" + tip_link_ +
                     "' has no movable joint and the base is fixed: the model has no degree of freedom");
  }
}

Eigen::VectorXd RobotModel::velocityLimits() const {
  Eigen::VectorXd v = Eigen::VectorXd::Constant(dof(), std::numeric_limits<double>::infinity());
  for (int i = 0; i < nJoints(); ++i) v[nBase() + i] = joints_[static_cast<std::size_t>(i)].max_velocity;
  return v;
}

int RobotModel::jointIndex(const std::string& name) const {
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    if (joints_[i].name == name) return static_cast<int>(i);
  }
  std::string names;
  for (const auto& j : joints_) names += (names.empty() ? "'" : ", '") + j.name + "'";
  throw InvalidArgument("unknown joint '" + name + "'; the chain's joints are: " + names);
}

std::vector<std::string> RobotModel::frameNames() const {
  std::vector<std::string> names;
  for (const auto& f : frames_) names.push_back(f.name);
  return names;
}

int RobotModel::frameIndex(const std::string& name) const {
  for (std::size_t i = 0; i < frames_.size(); ++i) {
    if (frames_[i].name == name) return static_cast<int>(i);
  }
  std::string names;
  for (const auto& f : frames_) names += (names.empty() ? "'" : ", '") + f.name + "'";
  throw InvalidArgument("unknown frame '" + name + "'; the chain's link frames are: " + names);
}

void RobotModel::checkFrameIndex(int index) const {
  if (index < 0 || index >= nFrames()) {
    throw InvalidArgument("frame index " + std::to_string(index) + " is out of range; the chain has " +
                          std::to_string(nFrames()) + " link frames (0 to " + std::to_string(nFrames() - 1) + ")");
  }
}

void RobotModel::checkJointIndex(int index) const {
  if (index < 0 || index >= nJoints()) {
    throw InvalidArgument("joint index " + std::to_string(index) + " is out of range; the chain has " +
                          std::to_string(nJoints()) + " joints (0 to " + std::to_string(nJoints() - 1) + ")");
  }
}

RobotModel RobotModel::fromDh(const Eigen::MatrixXd& dh, const std::vector<BaseAxis>& base_axes,
                              const Eigen::Isometry3d& mount, const Eigen::MatrixXd& limits) {
  if (dh.cols() != 4) {
    throw ShapeError("dh: expected shape (n, 4) with rows (d, theta_offset, a, alpha), received (" +
                     std::to_string(dh.rows()) + ", " + std::to_string(dh.cols()) + ")");
  }
  checks::finite("dh", dh);
  if (limits.size() != 0) {
    checks::matrixShape("limits", limits.rows(), limits.cols(), dh.rows(), 2);
    for (Eigen::Index i = 0; i < limits.rows(); ++i) {
      for (int k = 0; k < 2; ++k) {
        if (std::isnan(limits(i, k))) throw NonFiniteError("limits: entry (" + std::to_string(i) + ", " + std::to_string(k) + ") is nan");
      }
    }
  }
  // Tz(d) Rz(q + theta) Tx(a) Rx(alpha): the joint rotates about z of the
  // frame reached by Tz(d) Rz(theta) from the previous link frame; Tx(a)
  // Rx(alpha) follows the motion and is carried into the next joint's origin.
  std::vector<JointModel> joints;
  // Frames: "base" (the vehicle body), "link0" (the DH frame 0 at the mount), "link1" ...
  // "link(n-1)" after each joint but the last, and "ee" (DH frame n).
  std::vector<FrameModel> frames{{"base", -1, Eigen::Isometry3d::Identity()}, {"link0", -1, mount}};
  Eigen::Isometry3d carry = Eigen::Isometry3d::Identity();
  for (Eigen::Index i = 0; i < dh.rows(); ++i) {
    if (i > 0) frames.push_back({"link" + std::to_string(i), static_cast<int>(i) - 1, carry});
    const double d = dh(i, 0), theta = dh(i, 1), a = dh(i, 2), alpha = dh(i, 3);
    JointModel j;
    j.name = "joint" + std::to_string(i + 1);
    j.type = JointModel::Type::Revolute;
    j.T_prev_joint = carry * Eigen::Translation3d(0, 0, d) * Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ());
    j.axis = Eigen::Vector3d::UnitZ();
    if (limits.size() != 0) {
      j.lower = limits(i, 0);
      j.upper = limits(i, 1);
    }
    joints.push_back(j);
    carry = Eigen::Translation3d(a, 0, 0) * Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX());
  }
  frames.push_back({"ee", static_cast<int>(dh.rows()) - 1, carry});
  if (dh.rows() == 0) frames.back() = {"ee", -1, mount};
  return RobotModel(base_axes, mount, std::move(joints), carry, "base", "ee", std::move(frames));
}

}  // namespace kinstack
