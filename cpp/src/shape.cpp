#include "kinstack/shape.hpp"

#include <cmath>

#include "kinstack/checks.hpp"
#include "kinstack/errors.hpp"

namespace kinstack {

namespace {
using checks::kMaxCoordinate;  // [m], as for robot offsets

// The setters run in control loops: the message is built only when a check fails.
void checkPoint(const char* kind, const std::string& name, const char* what, const Eigen::Vector3d& p) {
  checks::finiteCoordinates(p, [&] { return std::string(kind) + " '" + name + "' " + what; });
}
}  // namespace

Shape::Shape(Type type, std::string name, std::optional<tasks::FrameRef> frame, double radius)
    : type_(type), name_(std::move(name)), frame_(std::move(frame)) {
  if (name_.empty()) {  // "<frame>:<kind>" for a body, "<kind>" for a world shape
    const char* kind = type == Type::Sphere ? "sphere" : type == Type::Capsule ? "capsule" : "plane";
    name_ = frame_ ? frame_->label() + ":" + kind : std::string(kind);
  }
  setRadiusChecked(radius);
}

void Shape::setRadiusChecked(double radius) {
  if (!std::isfinite(radius) || radius < 0 || radius > kMaxCoordinate) {
    throw InvalidArgument("shape '" + name_ + "': radius must be finite and in [0, 1e6] m, received " +
                          std::to_string(radius));
  }
  radius_ = radius;
}

Sphere::Sphere(double radius, std::optional<tasks::FrameRef> frame, const Eigen::Vector3d& center, std::string name)
    : Shape(Type::Sphere, std::move(name), std::move(frame), radius) {
  setCenter(center);
}

void Sphere::setCenter(const Eigen::Vector3d& center) {
  checkPoint("sphere", name_, "center", center);
  a_ = b_ = center;
}

Capsule::Capsule(double radius, const Eigen::Vector3d& a, const Eigen::Vector3d& b, std::optional<tasks::FrameRef> frame,
                 std::string name)
    : Shape(Type::Capsule, std::move(name), std::move(frame), radius) {
  setSegment(a, b);
}

void Capsule::setSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  checkPoint("capsule", name_, "end a", a);
  checkPoint("capsule", name_, "end b", b);
  a_ = a;
  b_ = b;
}

Plane::Plane(const Eigen::Vector3d& normal, double offset, std::string name)
    : Shape(Type::Plane, std::move(name), std::nullopt, 0.0) {
  setPlane(normal, offset);
}

void Plane::setPlane(const Eigen::Vector3d& normal, double offset) {
  if (!normal.allFinite()) checks::finite(("plane '" + name_ + "' normal").c_str(), normal);
  const double n = normal.norm();
  if (!(n > 1e-9)) {
    throw InvalidArgument("plane '" + name_ + "': the normal must be a non-zero vector, received norm " + std::to_string(n));
  }
  if (!std::isfinite(offset) || std::abs(offset) > kMaxCoordinate) {
    throw InvalidArgument("plane '" + name_ + "': offset must be finite and at most 1e6 m, received " + std::to_string(offset));
  }
  normal_ = normal / n;
  offset_ = offset;
}

}  // namespace kinstack
