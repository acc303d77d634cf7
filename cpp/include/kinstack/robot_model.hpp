// RobotModel: the immutable description of a vehicle-manipulator system.
//
// The chain, from the world frame {W} to the tip, is
//   T_world_tip = T_world_body(eta) * T_body_root * prod_i (F_i * M_i(q_i)) * F_tip
// where T_world_body(eta) is the base pose (eta = [x, y, z, roll, pitch, yaw],
// R = Rz(yaw) Ry(pitch) Rx(roll)), T_body_root the arm mount (B_T_0 of the
// lecture; identity for a URDF, whose root link is the body frame), F_i the
// fixed transform in front of joint i and M_i its motion (rotation about, or
// translation along, its unit axis).
//
// The quasi-velocity vector is zeta = [base rates in baseAxes() order; joint
// rates], of length dof() = nBase() + nJoints() (see base_axes.hpp).
//
// A model is built once (fromUrdfFile, fromUrdfString, fromDh) and never
// changes; share it between controllers with std::shared_ptr<const RobotModel>.
// Everything that changes during control lives in KinematicsData.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "kinstack/base_axes.hpp"

namespace kinstack {

/// One link frame on the chain, for tasks on any body (FrameRef names it).
struct FrameModel {
  std::string name;
  /// The arm joint whose motion carries the frame (0-based), or -1 for a frame fixed to the
  /// vehicle body (the root link).
  int parent_joint = -1;
  /// Pose of the frame in the moved frame of that joint (after M_i(q_i)), or in the body frame.
  Eigen::Isometry3d T_parent_frame = Eigen::Isometry3d::Identity();
};

/// One movable joint of the arm.
struct JointModel {
  enum class Type { Revolute, Prismatic };
  std::string name;
  Type type = Type::Revolute;
  /// Fixed transform from the previous joint's moved frame (or the arm root)
  /// to this joint's frame; the joint axis passes through its origin.
  Eigen::Isometry3d T_prev_joint = Eigen::Isometry3d::Identity();
  /// Unit axis in this joint's frame.
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  /// Limits [rad] or [m]; -inf / +inf for continuous or unlimited joints.
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  /// The largest speed the joint's drive allows [rad/s] or [m/s] (a URDF's <limit velocity>);
  /// +inf when none is given (a URDF velocity of 0 means none).
  double max_velocity = std::numeric_limits<double>::infinity();
};

class RobotModel {
 public:
  /// Assembles a model; every argument is checked (unit axes, lower <= upper,
  /// at least one degree of freedom). Prefer the named constructors below.
  ///
  /// `frames` lists the link frames in chain order, the root link first and the tip last; when
  /// empty, the root (T_body_root on the body) and the tip (T_last_tip on the last joint) are
  /// the only ones.
  RobotModel(std::vector<BaseAxis> base_axes, const Eigen::Isometry3d& T_body_root, std::vector<JointModel> joints,
             const Eigen::Isometry3d& T_last_tip, std::string root_link, std::string tip_link,
             std::vector<FrameModel> frames = {});

  /// Loads the chain from link `root` (empty: the URDF's root link) to link
  /// `tip` of a URDF file. Visual and collision geometry is ignored, so meshes
  /// need not exist. Throws FileError (missing or unreadable file) or
  /// ModelError (malformed XML, unknown link, unsupported joint on the chain,
  /// no degree of freedom).
  /// `mount` places the URDF's root link in the body frame (B_T_root, as fromDh's mount): an arm
  /// URDF on a vehicle without editing it. With a mount other than the identity the body frame
  /// is a frame of its own, "body" (or "vehicle_body" when the URDF has a link called body).
  static RobotModel fromUrdfFile(const std::string& path, const std::string& tip, const std::string& root,
                                 const std::vector<BaseAxis>& base_axes,
                                 const Eigen::Isometry3d& mount = Eigen::Isometry3d::Identity());

  /// As fromUrdfFile, from the XML text; `source` names it in error messages.
  static RobotModel fromUrdfString(const std::string& xml, const std::string& tip, const std::string& root,
                                   const std::vector<BaseAxis>& base_axes, const std::string& source = "<string>",
                                   const Eigen::Isometry3d& mount = Eigen::Isometry3d::Identity());

  /// All-revolute arm from standard Denavit-Hartenberg rows (d [m],
  /// theta_offset [rad], a [m], alpha [rad]) with the link transform
  /// Tz(d) Rz(q + theta_offset) Tx(a) Rx(alpha). `mount` is B_T_0, the pose
  /// of the arm's base in the body frame. `limits` is (n, 2) [rad] or empty
  /// (unlimited). Joints are named joint1..jointn, the tip "ee".
  static RobotModel fromDh(const Eigen::MatrixXd& dh, const std::vector<BaseAxis>& base_axes,
                           const Eigen::Isometry3d& mount, const Eigen::MatrixXd& limits);

  int dof() const { return static_cast<int>(base_axes_.size() + joints_.size()); }
  int nBase() const { return static_cast<int>(base_axes_.size()); }
  int nJoints() const { return static_cast<int>(joints_.size()); }
  const std::vector<BaseAxis>& baseAxes() const { return base_axes_; }
  /// True if `axis` is controlled, i.e. has a column in the Jacobian.
  bool controls(BaseAxis axis) const { return base_column_[static_cast<int>(axis)] >= 0; }
  /// Column of `axis` in zeta, or -1 when it is not controlled.
  int baseColumn(BaseAxis axis) const { return base_column_[static_cast<int>(axis)]; }
  const std::vector<JointModel>& joints() const { return joints_; }
  /// max_velocity per DOF (dof()): +inf for the base axes, then each joint's max_velocity.
  Eigen::VectorXd velocityLimits() const;
  /// True for a model loaded from a URDF (fromUrdfFile, fromUrdfString), whose joints carry the
  /// URDF's velocity limits; a DH or assembled model has none (ControllerOptions' "urdf" bound
  /// is refused for it).
  bool loadedFromUrdf() const { return loaded_from_urdf_; }
  const JointModel& joint(int i) const { return joints_.at(static_cast<std::size_t>(i)); }
  /// Index of the joint called `name` among the arm joints (0-based); throws
  /// InvalidArgument listing the joint names when there is none.
  int jointIndex(const std::string& name) const;
  /// Throws InvalidArgument unless 0 <= index < nJoints().
  void checkJointIndex(int index) const;
  const Eigen::Isometry3d& T_body_root() const { return T_body_root_; }
  const Eigen::Isometry3d& T_last_tip() const { return T_last_tip_; }
  const std::string& rootLink() const { return root_link_; }

  /// Every link frame on the chain from the root (the vehicle body) to the tip, in chain order:
  /// index 0 is the body frame (the root link, unless a mount puts the root elsewhere),
  /// nFrames() - 1 the tip.
  const std::vector<FrameModel>& frames() const { return frames_; }
  int nFrames() const { return static_cast<int>(frames_.size()); }
  int tipFrame() const { return nFrames() - 1; }
  std::vector<std::string> frameNames() const;
  /// Index of the frame called `name`; throws InvalidArgument listing the frames when there is none.
  int frameIndex(const std::string& name) const;
  /// Throws InvalidArgument unless 0 <= index < nFrames().
  void checkFrameIndex(int index) const;
  /// Pose of frame k in its parent joint's aligned frame (see alignedJoints), or in the body
  /// frame for parent_joint = -1: T_world_frame = T_world_aligned(parent) * alignedFrame(k).
  const Eigen::Isometry3d& alignedFrame(int k) const { return aligned_frames_[static_cast<std::size_t>(k)]; }
  const std::string& tipLink() const { return tip_link_; }

  /// The chain re-expressed with every joint axis along its frame's z (a rotation M_i with
  /// M_i e_z = axis_i folded into the fixed transforms: F'_i = M_(i-1)^T F_i M_i), so that
  /// the kinematics turns two columns per revolute joint instead of building a rotation
  /// matrix. Same poses, origins and world axes as joints(); computed once, at construction.
  /// Rotations that are signed permutations up to round-off (URDF rpy in multiples of 90
  /// degrees, whose cos(pi/2) = 6e-17 residue is dropped) are stored exactly, so that their
  /// products with R are exact column permutations.
  struct AlignedJoint {
    Eigen::Matrix3d R;  ///< rotation of F'_i
    Eigen::Vector3d p;  ///< translation of F'_i
    bool revolute;
  };
  const std::vector<AlignedJoint>& alignedJoints() const { return aligned_; }
  /// F'_tip = M_last^T F_tip.
  const Eigen::Isometry3d& alignedTip() const { return aligned_tip_; }

 private:
  std::vector<BaseAxis> base_axes_;
  int base_column_[6];
  Eigen::Isometry3d T_body_root_;
  std::vector<JointModel> joints_;
  Eigen::Isometry3d T_last_tip_;
  std::string root_link_;
  std::string tip_link_;
  std::vector<AlignedJoint> aligned_;
  Eigen::Isometry3d aligned_tip_;
  std::vector<FrameModel> frames_;
  bool loaded_from_urdf_ = false;
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> aligned_frames_;
};

using RobotModelPtr = std::shared_ptr<const RobotModel>;

}  // namespace kinstack
