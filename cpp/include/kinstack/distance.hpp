// Exact closest points between the cores of two shapes (points, segments, planes), in world
// coordinates: the geometry of the clearance task.
#pragma once

#include <Eigen/Core>

namespace kinstack {

/// A shape's core placed in the world: a point (Sphere: a = b), a segment a-b (Capsule), or a
/// plane normal . x = offset (Plane), with its radius.
struct WorldCore {
  enum class Kind { Point, Segment, Plane };
  Kind kind = Kind::Point;
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
  double radius = 0.0;
};

/// The closest pair between two shapes.
struct ClosestPair {
  /// Signed surface-to-surface distance [m]: > 0 apart, < 0 in contact (depth, for a plane or
  /// overlapping radii).
  double distance = 0.0;
  /// Witness points on the two surfaces (world) [m].
  Eigen::Vector3d point_a = Eigen::Vector3d::Zero(), point_b = Eigen::Vector3d::Zero();
  /// Unit direction from B to A along which the distance grows (world).
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
};

/// Closest points of segments p1-q1 and p2-q2: parameters s, t in [0, 1] (a point when its
/// ends coincide). Parallel segments that overlap get the middle of the overlap, so that the
/// pair is unique and moves continuously.
void closestSegmentSegment(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1, const Eigen::Vector3d& p2,
                           const Eigen::Vector3d& q2, double& s, double& t) noexcept;

/// The closest pair of shape A (a point or a segment) and shape B (any core). When the cores
/// meet (no direction between them), `fallback` (unit) is the normal: the caller keeps the last
/// well-defined one. A segment parallel to a plane is represented by its middle.
ClosestPair closestPair(const WorldCore& A, const WorldCore& B, const Eigen::Vector3d& fallback) noexcept;

}  // namespace kinstack
