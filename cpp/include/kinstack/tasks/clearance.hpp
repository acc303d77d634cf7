// Clearance between a robot body and an obstacle (a world shape or another robot body).
#pragma once

#include "kinstack/distance.hpp"
#include "kinstack/shape.hpp"
#include "kinstack/tasks/scalar_set_task.hpp"

namespace kinstack {
namespace tasks {

/// Keeps the surface-to-surface distance d [m] between `body` (a Sphere or Capsule carried by a
/// robot link) and `obstacle` (a world Sphere, Capsule or Plane, or another robot body:
/// self-collision) above zero. One row:
///   sigma = d (exact closest points of the cores, minus the radii; signed: < 0 in contact),
///   J = n^T (J_pA - J_pB) with pA, pB the witness points of the closest pair and n the unit
///   direction from B to A (J_pB = 0 for a world obstacle), xdot = rate [m/s].
/// On at d <= activation, off at d >= deactivation (0 < activation < deactivation) [m].
/// When the cores meet (no direction between them) the last well-defined n is kept; a capsule
/// parallel to a plane is represented by its middle.
class Clearance : public ScalarSetTask {
 public:
  Clearance(ShapePtr body, ShapePtr obstacle, double activation, double deactivation, double rate = 1.0);
  const ShapePtr& body() const { return body_; }
  const ShapePtr& obstacle() const { return obstacle_; }
  /// The closest pair of the last update (distance, witness points, normal), world frame.
  const ClosestPair& closest() const { return pair_; }
  double distance() const { return pair_.distance; }
  void update(const RobotModel& model, const KinematicsData& data) override;
  double measure(const RobotModel& model, const KinematicsData& data) const override;
  void reset() override;

 private:
  void onBind(const RobotModel& model) override;
  WorldCore core(const Shape& shape, int frame, const KinematicsData& data) const;
  ClosestPair pairAt(const KinematicsData& data) const;
  ShapePtr body_, obstacle_;
  int body_frame_ = -1, obstacle_frame_ = -1;
  ClosestPair pair_;
  bool have_normal_ = false;

 private:
  std::shared_ptr<Task> copy() const override { return std::make_shared<Clearance>(*this); }
};

}  // namespace tasks
}  // namespace kinstack
