// The equality tasks: Position, Orientation, Pose, JointPosition,
// Posture, BasePosition, BaseHeading.
#include "kinstack/checks.hpp"
#include "kinstack/errors.hpp"
#include "kinstack/rotation.hpp"
#include "kinstack/tasks/base_heading.hpp"
#include "kinstack/tasks/base_position.hpp"
#include "kinstack/tasks/posture.hpp"
#include "kinstack/tasks/joint_position.hpp"
#include "kinstack/tasks/orientation.hpp"
#include "kinstack/tasks/pose.hpp"
#include "kinstack/tasks/position.hpp"

namespace kinstack {
namespace tasks {

namespace {
void requireFinite(const std::string& what, double v) {
  if (!std::isfinite(v)) throw NonFiniteError(what + " must be finite, received " + std::to_string(v));
}
}  // namespace

void checkRotation(const char* what, const Eigen::Matrix3d& R) {
  checks::finite(what, R);
  if (!(R.transpose() * R).isIdentity(1e-6) || R.determinant() < 0) {
    throw InvalidArgument(std::string(what) + ": not a rotation matrix (R^T R != I or det(R) < 0)");
  }
}

// --- FramePoint ---
FramePoint::FramePoint(FrameRef frame, const Eigen::Vector3d& point) : frame_(std::move(frame)), point_(point) {
  checks::finite("frame point", point);
}

void FramePoint::bind(const RobotModel& model, int index) {
  index_ = index;
  tip_origin_ = index == model.tipFrame() && point_.isZero(0.0);
  J_ = Matrix6Xd::Zero(6, model.dof());
}

const Eigen::Isometry3d& FramePoint::pose(const KinematicsData& data) const {
  return data.worldPose(index_);
}

Eigen::Vector3d FramePoint::position(const KinematicsData& data) const {
  if (tip_origin_) return data.T_world_tip.translation();
  return pose(data) * point_;
}

const Matrix6Xd& FramePoint::jacobian(const RobotModel& model, const KinematicsData& data) {
  if (tip_origin_) return data.J_world_tip;
  frameJacobian(model, data, index_, position(data), J_);
  return J_;
}

namespace {
std::string frameName(const char* task, const FrameRef& frame) {
  return frame.isTip() ? std::string(task) : std::string(task) + "[" + frame.label() + "]";
}
}  // namespace

// --- Position ---
Position::Position(const Eigen::Vector3d& target, double gain, FrameRef frame, const Eigen::Vector3d& point)
    : EqualityTask(frameName("position", frame), 3, gain), at_(frame, point) {
  setTarget(target);
}

void Position::onBindEquality(const RobotModel& model) { at_.bind(model, useFrame(model, at_.frame())); }

void Position::setTarget(const Eigen::Vector3d& target) {
  checks::finite("Position target", target);
  target_ = target;
}

void Position::update(const RobotModel& model, const KinematicsData& data) {
  J_ = at_.jacobian(model, data).topRows<3>();
  error_ = target_ - at_.position(data);
  composeDesiredVelocity();
}

// --- Orientation ---
Orientation::Orientation(const Eigen::Matrix3d& target, double gain, FrameRef frame)
    : EqualityTask(frameName("orientation", frame), 3, gain), at_(frame, Eigen::Vector3d::Zero()) {
  setTarget(target);
}

void Orientation::onBindEquality(const RobotModel& model) { at_.bind(model, useFrame(model, at_.frame())); }

void Orientation::setTarget(const Eigen::Matrix3d& target) {
  checkRotation("Orientation target", target);
  target_ = target;
}

void Orientation::update(const RobotModel& model, const KinematicsData& data) {
  J_ = at_.jacobian(model, data).bottomRows<3>();
  error_ = orientationError(target_, at_.pose(data).linear());
  composeDesiredVelocity();
}

// --- Pose ---
Pose::Pose(const Eigen::Isometry3d& target, double gain, FrameRef frame, const Eigen::Vector3d& point)
    : EqualityTask(frameName("pose", frame), 6, gain), at_(frame, point) {
  setTarget(target);
}

void Pose::onBindEquality(const RobotModel& model) { at_.bind(model, useFrame(model, at_.frame())); }

void Pose::setTarget(const Eigen::Isometry3d& target) {
  checks::finite("Pose target", target.matrix());
  checkRotation("Pose target", target.linear());
  target_ = target;
}

void Pose::update(const RobotModel& model, const KinematicsData& data) {
  J_ = at_.jacobian(model, data);
  error_.head<3>() = target_.translation() - at_.position(data);
  error_.tail<3>() = orientationError(target_.linear(), at_.pose(data).linear());
  composeDesiredVelocity();
}

// --- JointPosition ---
JointPosition::JointPosition(JointRef joint, double target, double gain)
    : EqualityTask("joint_position[" + joint.label() + "]", 1, gain), joint_(std::move(joint)) {
  setTarget(target);
}

void JointPosition::setTarget(double target) {
  requireFinite("JointPosition target", target);
  target_ = target;
}

void JointPosition::onBindEquality(const RobotModel& model) { index_ = joint_.resolve(model); }

void JointPosition::initJacobian(const RobotModel& model) { J_(0, model.nBase() + index_) = 1.0; }

void JointPosition::update(const RobotModel&, const KinematicsData& data) {
  error_[0] = target_ - data.q[index_];
  composeDesiredVelocity();
}

// --- Posture ---
Posture::Posture(const Eigen::VectorXd& target, double gain)
    : EqualityTask("posture", static_cast<int>(target.size()), gain) {
  setTarget(target);
}

void Posture::setTarget(const Eigen::VectorXd& target) {
  if (isBound() || dim() > 0) checks::vectorSize("Posture target", target.size(), dim());
  checks::finite("Posture target", target);
  target_ = target;
}

void Posture::onBindEquality(const RobotModel& model) {
  checks::vectorSize("Posture target (one entry per arm joint)", target_.size(), model.nJoints());
}

void Posture::initJacobian(const RobotModel& model) { J_.rightCols(model.nJoints()).setIdentity(); }

void Posture::update(const RobotModel&, const KinematicsData& data) {
  error_ = target_ - data.q;
  composeDesiredVelocity();
}

// --- BasePosition ---
BasePosition::BasePosition(const Eigen::Vector3d& target, double gain) : EqualityTask("base_position", 3, gain) {
  setTarget(target);
}

void BasePosition::setTarget(const Eigen::Vector3d& target) {
  checks::finite("BasePosition target", target);
  target_ = target;
}

void BasePosition::onBindEquality(const RobotModel& model) {
  if (!model.controls(BaseAxis::X) && !model.controls(BaseAxis::Y) && !model.controls(BaseAxis::Z)) {
    throw InvalidArgument("BasePosition needs a controlled linear base axis (x, y or z); the robot's base axes are none of them");
  }
}

void BasePosition::update(const RobotModel& model, const KinematicsData& data) {
  J_.setZero();
  for (int k = 0; k < 3; ++k) {
    const int c = model.baseColumn(static_cast<BaseAxis>(static_cast<int>(BaseAxis::X) + k));
    if (c >= 0) J_.col(c) = data.T_world_body.linear().col(k);
  }
  error_ = target_ - data.T_world_body.translation();
  composeDesiredVelocity();
}

// --- BaseHeading ---
BaseHeading::BaseHeading(double target, double gain) : EqualityTask("base_heading", 1, gain) { setTarget(target); }

void BaseHeading::setTarget(double target) {
  requireFinite("BaseHeading target", target);
  target_ = target;
}

void BaseHeading::onBindEquality(const RobotModel& model) {
  column_ = model.baseColumn(BaseAxis::Yaw);
  if (column_ < 0) throw InvalidArgument("BaseHeading needs a controlled yaw axis; the robot's base does not control yaw");
}

void BaseHeading::initJacobian(const RobotModel&) { J_(0, column_) = 1.0; }

void BaseHeading::update(const RobotModel&, const KinematicsData& data) {
  error_[0] = std::remainder(target_ - data.eta[5], 2.0 * M_PI);
  composeDesiredVelocity();
}

}  // namespace tasks
}  // namespace kinstack
