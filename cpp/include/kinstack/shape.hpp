// Collision shapes for the clearance tasks: spheres, capsules and planes.
//
// A sphere or a capsule is carried by a robot link (`frame` set: its points are in that
// frame's coordinates) or fixed in the world (`frame` empty: world coordinates); a plane is
// always in the world. Every shape is a core (a point, a segment, a plane) swollen by a radius,
// so that the distance between two shapes is the distance between their cores minus both radii.
// World shapes can be moved between cycles (setCenter, setSegment, setPlane), e.g. from a sonar
// or an altimeter; a task reads its shapes at every update. Shapes are shared (std::shared_ptr)
// between the tasks that use them.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>

#include "kinstack/tasks/frame_ref.hpp"

namespace kinstack {

class Shape {
 public:
  enum class Type { Sphere, Capsule, Plane };
  virtual ~Shape() = default;

  Type type() const { return type_; }
  const std::string& name() const { return name_; }
  void setName(std::string name) { name_ = std::move(name); }
  /// The link that carries the shape; empty for a world shape.
  const std::optional<tasks::FrameRef>& frame() const { return frame_; }
  bool onRobot() const { return frame_.has_value(); }
  /// Radius [m] (0 for a plane).
  double radius() const { return radius_; }
  /// Sphere: the centre; capsule: the segment's ends a and b [m] (frame coordinates, or world).
  const Eigen::Vector3d& a() const { return a_; }
  const Eigen::Vector3d& b() const { return b_; }
  /// Plane: unit normal (world) and offset [m]; the free side is normal . x >= offset.
  const Eigen::Vector3d& normal() const { return normal_; }
  double offset() const { return offset_; }

 protected:
  Shape(Type type, std::string name, std::optional<tasks::FrameRef> frame, double radius);
  void setRadiusChecked(double radius);
  Type type_;
  std::string name_;
  std::optional<tasks::FrameRef> frame_;
  double radius_ = 0.0;
  Eigen::Vector3d a_ = Eigen::Vector3d::Zero(), b_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_ = Eigen::Vector3d::UnitZ();
  double offset_ = 0.0;
};

/// Sphere of `radius` [m] >= 0 around `center` (frame coordinates, or world).
class Sphere : public Shape {
 public:
  Sphere(double radius, std::optional<tasks::FrameRef> frame = std::nullopt,
         const Eigen::Vector3d& center = Eigen::Vector3d::Zero(), std::string name = "");
  void setCenter(const Eigen::Vector3d& center);
  const Eigen::Vector3d& center() const { return a_; }
  void setRadius(double radius) { setRadiusChecked(radius); }
};

/// Capsule: the points within `radius` [m] >= 0 of the segment a-b (frame coordinates, or world).
class Capsule : public Shape {
 public:
  Capsule(double radius, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
          std::optional<tasks::FrameRef> frame = std::nullopt, std::string name = "");
  void setSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b);
  void setRadius(double radius) { setRadiusChecked(radius); }
};

/// Half-space boundary in the world: free side normal . x >= offset (normal normalised here).
class Plane : public Shape {
 public:
  Plane(const Eigen::Vector3d& normal, double offset, std::string name = "");
  void setPlane(const Eigen::Vector3d& normal, double offset);
};

using ShapePtr = std::shared_ptr<Shape>;

}  // namespace kinstack
