// Altitude of the vehicle (or of any body point) above a seabed plane.
#pragma once

#include <memory>

#include "kinstack/shape.hpp"
#include "kinstack/tasks/frame_point.hpp"
#include "kinstack/tasks/scalar_set_task.hpp"

namespace kinstack {
namespace tasks {

/// Keeps the height h = n . p - offset [m] of a body point p (default: the origin of the root
/// link, i.e. the vehicle body) above the seabed plane (n, offset) at least `minimum`. One row:
/// J = n^T J_p, xdot = rate [m/s]. On at h <= activation, off at h >= deactivation
/// (minimum < activation < deactivation) [m].
/// The seabed defaults to the world plane z = 0 (n = +z); it is shared, so Clearance tasks
/// against the same Plane see the same seabed. setMeasuredAltitude(h) (an altimeter reading)
/// moves the plane at the next update so that the point is h above it along n.
class Altitude : public ScalarSetTask {
 public:
  Altitude(double minimum, double activation, double deactivation, double rate = 1.0,
           FrameRef body = FrameRef::root(), const Eigen::Vector3d& point = Eigen::Vector3d::Zero(),
           std::shared_ptr<Plane> seabed = nullptr);
  const std::shared_ptr<Plane>& seabed() const { return seabed_; }
  /// The measured altitude [m] (finite), applied to the seabed at the next update.
  void setMeasuredAltitude(double altitude);
  void update(const RobotModel& model, const KinematicsData& data) override;
  double measure(const RobotModel& model, const KinematicsData& data) const override;

 private:
  void onBind(const RobotModel& model) override;
  FramePoint at_;
  std::shared_ptr<Plane> seabed_;
  bool measured_ = false;
  double measured_altitude_ = 0.0;

 private:
  std::shared_ptr<Task> copy() const override { return std::make_shared<Altitude>(*this); }
};

}  // namespace tasks
}  // namespace kinstack
