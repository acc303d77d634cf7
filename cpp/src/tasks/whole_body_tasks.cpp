// The one-row set tasks on any body: Clearance, Altitude, ToolAxisTilt, HorizontalAttitude,
// Manipulability, FieldOfView, Reach; and the AxisAlignment equality task.
#include <Eigen/LU>
#include <algorithm>
#include <limits>
#include <cmath>
#include <cstdio>

#include "kinstack/checks.hpp"
#include "kinstack/errors.hpp"
#include "kinstack/frame_kinematics.hpp"
#include "kinstack/tasks/altitude.hpp"
#include "kinstack/tasks/axis_alignment.hpp"
#include "kinstack/tasks/clearance.hpp"
#include "kinstack/tasks/field_of_view.hpp"
#include "kinstack/tasks/horizontal_attitude.hpp"
#include "kinstack/tasks/manipulability.hpp"
#include "kinstack/tasks/reach.hpp"
#include "kinstack/tasks/tool_axis_tilt.hpp"

namespace kinstack {
namespace tasks {

namespace {
std::string num(double v) {
  char s[32];
  std::snprintf(s, sizeof s, "%g", v);
  return s;
}

Eigen::Vector3d unitVector(const std::string& what, const Eigen::Vector3d& v) {
  checks::finite(what.c_str(), v);
  const double n = v.norm();
  if (!(n > 1e-9)) throw InvalidArgument(what + ": expected a non-zero vector, received norm " + num(n));
  return v / n;
}

// Targets are set in control loops: the message is built only when the check fails.
void requireFinite3(const std::string& task, const char* what, const Eigen::Vector3d& v) {
  checks::finiteCoordinates(v, [&] { return task + ": " + what; });
}

// The angle between unit vectors c and d, and a unit u normal to both with dtheta = -u . dphi
// for a rotation dphi of c (any unit normal to c when c and d are (anti)parallel).
// The angle tasks' thresholds lie in [0, pi] rad (the order is ScalarSetTask's check).
void requireAngles(const std::string& task, double deactivation, double limit) {
  if (!(deactivation >= 0.0) || !(limit <= M_PI)) {
    throw InvalidArgument(task + ": angles lie in [0, pi] rad; received deactivation " + num(deactivation) + ", limit " +
                          num(limit));
  }
}

double angleAndAxis(const Eigen::Vector3d& c, const Eigen::Vector3d& d, Eigen::Vector3d& u) {
  const Eigen::Vector3d x = c.cross(d);
  const double s = x.norm();
  u = s > 1e-12 ? Eigen::Vector3d(x / s) : c.unitOrthogonal();
  return std::atan2(s, c.dot(d));
}
}  // namespace

// --- ScalarSetTask ---
ScalarSetTask::ScalarSetTask(std::string name, Bound bound, double limit, double activation, double deactivation,
                             double rate, const char* unit)
    : Task(std::move(name), 1, Kind::Set), bound_(bound), limit_(limit), on_(activation), off_(deactivation) {
  for (const auto& [what, v] : {std::pair<const char*, double>{"limit", limit}, {"activation threshold", activation},
                                {"deactivation threshold", deactivation}}) {
    if (!std::isfinite(v)) throw NonFiniteError(this->name() + ": " + what + " must be finite, received " + num(v));
  }
  const bool ordered = bound == Bound::Lower ? (limit < activation && activation < deactivation)
                                             : (deactivation < activation && activation < limit);
  if (!ordered) {
    throw InvalidArgument(this->name() + ": expected " +
                          (bound == Bound::Lower ? "limit < activation < deactivation" : "deactivation < activation < limit") +
                          " [" + unit + "] (the task switches on at the activation threshold and off past the "
                          "deactivation threshold, further inside the safe set), received limit " + num(limit) +
                          ", activation " + num(activation) + ", deactivation " + num(deactivation));
  }
  setRate(rate);
  error_ = Eigen::VectorXd::Zero(1);
  band_ = std::abs(activation - limit);
}

void ScalarSetTask::setRate(double rate) {
  if (!std::isfinite(rate) || rate <= 0) throw InvalidArgument(name() + ": rate must be finite and > 0, received " + num(rate));
  rate_ = rate;
}

void ScalarSetTask::finish(double sigma) {
  value_ = sigma;
  const bool lower = bound_ == Bound::Lower;
  xdot_[0] = lower ? rate_ : -rate_;
  if (state_ == 0 && (lower ? sigma <= on_ : sigma >= on_)) {
    state_ = 1;
  } else if (state_ == 1 && (lower ? sigma >= off_ : sigma <= off_)) {
    state_ = 0;
  }
  activation_ = state_;
  if (continuous_) activation_ = smoothStep((off_ - sigma) / (off_ - on_));  // 1 at on_, 0 at off_, both sides
  error_[0] = lower ? sigma - limit_ : limit_ - sigma;
  if (!dampers_) return;
  C_.row(0) = J_.row(0);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  setDamper(0, sigma, lower ? limit_ : -kInf, lower ? kInf : limit_, rate_);
}

// --- Clearance ---
namespace {
std::string clearanceName(const ShapePtr& a, const ShapePtr& b) {
  if (!a || !b) throw InvalidArgument("Clearance: body and obstacle must be shapes, received a null one");
  return "clearance[" + a->name() + "|" + b->name() + "]";
}
}  // namespace

Clearance::Clearance(ShapePtr body, ShapePtr obstacle, double activation, double deactivation, double rate)
    : ScalarSetTask(clearanceName(body, obstacle), Bound::Lower, 0.0, activation, deactivation, rate, "m"),
      body_(std::move(body)),
      obstacle_(std::move(obstacle)) {
  if (!body_->onRobot() || body_->type() == Shape::Type::Plane) {
    throw InvalidArgument(name() + ": the body must be a Sphere or Capsule carried by a robot link (frame=...); '" +
                          body_->name() + "' is " + (body_->type() == Shape::Type::Plane ? "a plane" : "fixed in the world"));
  }
  if (body_ == obstacle_) throw InvalidArgument(name() + ": body and obstacle are the same shape");
}

void Clearance::onBind(const RobotModel& model) {
  body_frame_ = useFrame(model, *body_->frame());
  obstacle_frame_ = obstacle_->onRobot() ? useFrame(model, *obstacle_->frame()) : -1;
  if (obstacle_frame_ >= 0 &&
      model.frames()[static_cast<std::size_t>(body_frame_)].parent_joint ==
          model.frames()[static_cast<std::size_t>(obstacle_frame_)].parent_joint) {
    throw InvalidArgument(name() + ": '" + body_->name() + "' and '" + obstacle_->name() +
                          "' are carried by the same rigid part of the robot; their distance cannot change");
  }
  have_normal_ = false;
}

WorldCore Clearance::core(const Shape& shape, int frame, const KinematicsData& data) const {
  WorldCore c;
  c.radius = shape.radius();
  if (shape.type() == Shape::Type::Plane) {
    c.kind = WorldCore::Kind::Plane;
    c.normal = shape.normal();
    c.offset = shape.offset();
    return c;
  }
  c.kind = shape.type() == Shape::Type::Sphere ? WorldCore::Kind::Point : WorldCore::Kind::Segment;
  if (frame >= 0) {
    const Eigen::Isometry3d& T = data.worldPose(frame);
    c.a = T * shape.a();
    c.b = T * shape.b();
  } else {
    c.a = shape.a();
    c.b = shape.b();
  }
  return c;
}

ClosestPair Clearance::pairAt(const KinematicsData& data) const {
  const WorldCore A = core(*body_, body_frame_, data), B = core(*obstacle_, obstacle_frame_, data);
  Eigen::Vector3d fallback = pair_.normal;
  if (!have_normal_) {
    // Before any well-defined direction: from B's middle to A's, else world z.
    const Eigen::Vector3d r = 0.5 * (A.a + A.b) - 0.5 * (B.a + B.b);
    fallback = B.kind == WorldCore::Kind::Plane ? B.normal
                                                : (r.norm() > 1e-12 ? Eigen::Vector3d(r.normalized()) : Eigen::Vector3d::UnitZ());
  }
  return closestPair(A, B, fallback);
}

double Clearance::measure(const RobotModel&, const KinematicsData& data) const { return pairAt(data).distance; }

void Clearance::update(const RobotModel& model, const KinematicsData& data) {
  pair_ = pairAt(data);
  have_normal_ = true;
  J_.setZero();
  addPointVelocityRow(model, data, body_frame_, pair_.point_a, pair_.normal, 1.0, J_.row(0));
  if (obstacle_frame_ >= 0) addPointVelocityRow(model, data, obstacle_frame_, pair_.point_b, pair_.normal, -1.0, J_.row(0));
  finish(pair_.distance);
}

void Clearance::reset() {
  ScalarSetTask::reset();
  have_normal_ = false;
}

// --- Altitude ---
Altitude::Altitude(double minimum, double activation, double deactivation, double rate, FrameRef body,
                   const Eigen::Vector3d& point, std::shared_ptr<Plane> seabed)
    : ScalarSetTask("altitude", Bound::Lower, minimum, activation, deactivation, rate, "m"),
      at_(std::move(body), point),
      seabed_(seabed ? std::move(seabed) : std::make_shared<Plane>(Eigen::Vector3d::UnitZ(), 0.0, "seabed")) {}

void Altitude::setMeasuredAltitude(double altitude) {
  if (!(std::isfinite(altitude) && std::abs(altitude) <= 1e6)) {
    throw InvalidArgument(name() + ": measured altitude must be finite (at most 1e6 m), received " + num(altitude));
  }
  measured_altitude_ = altitude;
  measured_ = true;
}

void Altitude::onBind(const RobotModel& model) { at_.bind(model, useFrame(model, at_.frame())); }

double Altitude::measure(const RobotModel&, const KinematicsData& data) const {
  return seabed_->normal().dot(at_.position(data)) - seabed_->offset();
}

void Altitude::update(const RobotModel& model, const KinematicsData& data) {
  const Eigen::Vector3d p = at_.position(data);
  const Eigen::Vector3d& n = seabed_->normal();
  if (measured_) {
    // The plane moves along its normal so that the point is the measured height above it.
    const double offset = n.dot(p) - measured_altitude_;
    if (std::isfinite(offset) && std::abs(offset) <= 1e6) seabed_->setPlane(n, offset);
    measured_ = false;
  }
  J_.setZero();
  addPointVelocityRow(model, data, at_.index(), p, n, 1.0, J_.row(0));
  finish(n.dot(p) - seabed_->offset());
}

// --- ToolAxisTilt, HorizontalAttitude ---
ToolAxisTilt::ToolAxisTilt(double max_angle, double activation, double deactivation, double rate, FrameRef frame,
                           const Eigen::Vector3d& axis, const Eigen::Vector3d& direction)
    : ToolAxisTilt("tool_axis_tilt", max_angle, activation, deactivation, rate, std::move(frame), axis, direction) {}

ToolAxisTilt::ToolAxisTilt(std::string name, double max_angle, double activation, double deactivation, double rate,
                           FrameRef frame, const Eigen::Vector3d& axis, const Eigen::Vector3d& direction)
    : ScalarSetTask(std::move(name), Bound::Upper, max_angle, activation, deactivation, rate, "rad"),
      at_(std::move(frame), Eigen::Vector3d::Zero()),
      axis_(unitVector(this->name() + ": axis", axis)),
      direction_(unitVector(this->name() + ": direction", direction)) {
  requireAngles(this->name(), deactivation, max_angle);
}

void ToolAxisTilt::setDirection(const Eigen::Vector3d& direction) {
  if (!(direction.allFinite() && direction.norm() > 1e-9)) unitVector(name() + ": direction", direction);  // throws
  direction_ = direction.normalized();
}

void ToolAxisTilt::onBind(const RobotModel& model) { at_.bind(model, useFrame(model, at_.frame())); }

double ToolAxisTilt::measure(const RobotModel&, const KinematicsData& data) const {
  Eigen::Vector3d u;
  return angleAndAxis(at_.pose(data).linear() * axis_, direction_, u);
}

void ToolAxisTilt::update(const RobotModel& model, const KinematicsData& data) {
  const Eigen::Vector3d c = at_.pose(data).linear() * axis_;
  Eigen::Vector3d u;
  const double theta = angleAndAxis(c, direction_, u);
  J_.setZero();
  addAngularVelocityRow(model, data, at_.index(), u, -1.0, J_.row(0));
  finish(theta);
}

HorizontalAttitude::HorizontalAttitude(double max_tilt, double activation, double deactivation, double rate)
    : ToolAxisTilt("horizontal_attitude", max_tilt, activation, deactivation, rate, FrameRef::root(),
                   Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ()) {}

void HorizontalAttitude::onBind(const RobotModel& model) {
  if (!model.controls(BaseAxis::Roll) || !model.controls(BaseAxis::Pitch)) {
    std::string axes;
    for (const BaseAxis a : model.baseAxes()) axes += (axes.empty() ? "" : ", ") + std::string(baseAxisName(a));
    throw InvalidArgument(name() + " needs a base whose roll and pitch are controlled; the robot's base axes are (" +
                          (axes.empty() ? std::string("none: a fixed base") : axes) + ")");
  }
  ToolAxisTilt::onBind(model);
}

// --- Manipulability ---
Manipulability::Manipulability(double minimum, double activation, double deactivation, double rate, Rows rows)
    : ScalarSetTask("manipulability", Bound::Lower, minimum, activation, deactivation, rate, "m^3 (position rows)"),
      rows_(rows),
      m_(rows == Rows::Position ? 3 : 6) {
  if (minimum < 0) throw InvalidArgument(name() + ": minimum must be >= 0, received " + num(minimum));
}

void Manipulability::onBind(const RobotModel& model) {
  if (model.nJoints() < m_) {
    throw InvalidArgument(name() + ": rows=\"" + (rows_ == Rows::Position ? "position" : "full") + "\" needs at least " +
                          std::to_string(m_) + " arm joints (with fewer, mu is 0 at every pose); the arm has " +
                          std::to_string(model.nJoints()));
  }
  Ja_ = Eigen::MatrixXd::Zero(m_, model.nJoints());
  M_ = Eigen::MatrixXd::Zero(m_, model.nJoints());
  svd_ = Eigen::JacobiSVD<Eigen::MatrixXd>(m_, model.nJoints(), Eigen::ComputeThinU | Eigen::ComputeThinV);
}

// mu = prod_k s_k = sqrt(det(J_a J_a^T)): the Gram determinant, far cheaper than the SVD that
// update() needs for the gradient, because the margins are measured at every plant step.
double Manipulability::measure(const RobotModel& model, const KinematicsData& data) const {
  const auto Ja = data.J_world_tip.block(0, model.nBase(), m_, model.nJoints());
  double gram = 0.0;
  if (m_ == 3) {
    const Eigen::Matrix3d G = Ja.lazyProduct(Ja.transpose());
    gram = G.determinant();
  } else {
    const Eigen::Matrix<double, 6, 6> G = Ja.lazyProduct(Ja.transpose());
    gram = G.determinant();
  }
  return std::sqrt(std::max(0.0, gram));
}

void Manipulability::update(const RobotModel& model, const KinematicsData& data) {
  const int nb = model.nBase(), n = model.nJoints();
  const auto& Jt = data.J_world_tip;
  Ja_ = Jt.block(0, nb, m_, n);
  svd_.compute(Ja_);
  const auto& s = svd_.singularValues();
  double mu = 1.0;
  for (int k = 0; k < m_; ++k) mu *= s[k];
  // M = sum_k c_k u_k v_k^T with c_k = prod_(l != k) s_l, so that dmu/dq_i = <M, dJ_a/dq_i>.
  M_.setZero();
  for (int k = 0; k < m_; ++k) {
    double c = 1.0;
    for (int l = 0; l < m_; ++l) {
      if (l != k) c *= s[l];
    }
    M_.noalias() += c * svd_.matrixU().col(k) * svd_.matrixV().col(k).transpose();
  }
  // dJ_j/dq_i (geometric Jacobian, Haviland and Corke 2023): for i <= j and revolute i,
  // [a_i x Jv_j; a_i x Jw_j]; for i > j, [Jw_j x Jv_i; 0]; prismatic i <= j moves nothing.
  J_.setZero();
  const auto& aligned = model.alignedJoints();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d Jv_i = Jt.col(nb + i).head<3>();
    const bool revolute_i = aligned[static_cast<std::size_t>(i)].revolute;
    const Eigen::Vector3d& a_i = data.joint_axis_world[static_cast<std::size_t>(i)];
    double g = 0.0;
    for (int j = 0; j < n; ++j) {
      const Eigen::Vector3d Jv_j = Jt.col(nb + j).head<3>(), Jw_j = Jt.col(nb + j).tail<3>();
      Eigen::Vector3d dv, dw = Eigen::Vector3d::Zero();
      if (i <= j) {
        if (!revolute_i) continue;
        dv = a_i.cross(Jv_j);
        dw = a_i.cross(Jw_j);
      } else {
        dv = Jw_j.cross(Jv_i);
      }
      g += M_.col(j).head<3>().dot(dv);
      if (m_ == 6) g += M_.col(j).tail<3>().dot(dw);
    }
    J_(0, nb + i) = g;
  }
  finish(mu);
}

// --- FieldOfView ---
FieldOfView::FieldOfView(FrameRef frame, const Eigen::Vector3d& axis, const Eigen::Vector3d& target, double max_angle,
                         double activation, double deactivation, double rate)
    : ScalarSetTask("field_of_view", Bound::Upper, max_angle, activation, deactivation, rate, "rad"),
      at_(std::move(frame), Eigen::Vector3d::Zero()),
      axis_(unitVector("field_of_view: axis", axis)) {
  requireAngles(name(), deactivation, max_angle);
  setTarget(target);
}

void FieldOfView::setTarget(const Eigen::Vector3d& target) {
  requireFinite3(name(), "target", target);
  target_ = target;
}

void FieldOfView::onBind(const RobotModel& model) { at_.bind(model, useFrame(model, at_.frame())); }

double FieldOfView::measure(const RobotModel&, const KinematicsData& data) const {
  const Eigen::Isometry3d& T = at_.pose(data);
  const Eigen::Vector3d r = target_ - T.translation();
  if (!(r.norm() > 1e-9)) return 0.0;
  Eigen::Vector3d u;
  return angleAndAxis(T.linear() * axis_, r.normalized(), u);
}

void FieldOfView::update(const RobotModel& model, const KinematicsData& data) {
  const Eigen::Isometry3d& T = at_.pose(data);
  const Eigen::Vector3d c = T.linear() * axis_;
  const Eigen::Vector3d r = target_ - T.translation();
  const double dist = r.norm();
  J_.setZero();
  if (!(dist > 1e-9)) {  // the target at the camera: no line of sight, nothing to steer
    finish(0.0);
    return;
  }
  const Eigen::Vector3d rh = r / dist;
  Eigen::Vector3d u;
  const double phi = angleAndAxis(c, rh, u);
  const Eigen::Vector3d w = rh.cross(u);
  addAngularVelocityRow(model, data, at_.index(), u, -1.0, J_.row(0));
  addPointVelocityRow(model, data, at_.index(), T.translation(), w, 1.0 / dist, J_.row(0));
  finish(phi);
}

// --- Reach ---
Reach::Reach(const Eigen::Vector3d& target, double max_distance, double activation, double deactivation, double rate)
    : ScalarSetTask("reach", Bound::Upper, max_distance, activation, deactivation, rate, "m") {
  if (!(deactivation >= 0.0)) throw InvalidArgument(name() + ": distances are >= 0, received deactivation " + num(deactivation));
  setTarget(target);
}

void Reach::setTarget(const Eigen::Vector3d& target) {
  requireFinite3(name(), "target", target);
  target_ = target;
}

void Reach::onBind(const RobotModel& model) {
  if (!model.controls(BaseAxis::X) && !model.controls(BaseAxis::Y)) {
    throw InvalidArgument(name() + " needs a base that moves horizontally (a controlled x or y axis)");
  }
}

double Reach::measure(const RobotModel&, const KinematicsData& data) const {
  const Eigen::Vector3d& p = data.T_world_body.translation();
  return std::hypot(target_[0] - p[0], target_[1] - p[1]);
}

void Reach::update(const RobotModel& model, const KinematicsData& data) {
  const Eigen::Vector3d& p = data.T_world_body.translation();
  const Eigen::Vector3d h(target_[0] - p[0], target_[1] - p[1], 0.0);
  const double rho = h.norm();
  J_.setZero();
  if (rho > 1e-12) addPointVelocityRow(model, data, 0, p, h / rho, -1.0, J_.row(0));
  finish(rho);
}

// --- AxisAlignment ---
AxisAlignment::AxisAlignment(const Eigen::Vector3d& axis, const Eigen::Vector3d& direction, double gain, FrameRef frame)
    : EqualityTask(frame.isTip() ? "axis_alignment" : "axis_alignment[" + frame.label() + "]", 2, gain),
      at_(frame, Eigen::Vector3d::Zero()),
      axis_(unitVector("axis_alignment: axis", axis)),
      direction_(unitVector("axis_alignment: direction", direction)) {}

void AxisAlignment::setDirection(const Eigen::Vector3d& direction) {
  if (!(direction.allFinite() && direction.norm() > 1e-9)) unitVector(name() + ": direction", direction);  // throws
  direction_ = direction.normalized();
}

void AxisAlignment::onBindEquality(const RobotModel& model) { at_.bind(model, useFrame(model, at_.frame())); }

void AxisAlignment::update(const RobotModel& model, const KinematicsData& data) {
  const Eigen::Vector3d c = at_.pose(data).linear() * axis_;
  Eigen::Vector3d u;
  angle_ = angleAndAxis(c, direction_, u);
  // The rotation vector taking c to d: theta u (a rotation about u = c x d / |c x d| turns c
  // towards d: dtheta = -u . dphi).
  const Eigen::Vector3d e = angle_ * u;
  const Eigen::Vector3d u1 = c.unitOrthogonal(), u2 = c.cross(u1);
  J_.setZero();
  addAngularVelocityRow(model, data, at_.index(), u1, 1.0, J_.row(0));
  addAngularVelocityRow(model, data, at_.index(), u2, 1.0, J_.row(1));
  error_[0] = u1.dot(e);
  error_[1] = u2.dot(e);
  composeDesiredVelocity();
}

}  // namespace tasks
}  // namespace kinstack
