// Sphere obstacle avoidance set task (lecture 4, section 1.3).
#pragma once

#include "kinstack/activation.hpp"
#include "kinstack/tasks/task.hpp"

namespace kinstack {
namespace tasks {

/// Keeps the tip out of the sphere of `radius` [m] around `center` (world).
/// d = |p_tip - center|, n = (p_tip - center) / d, activation a from
/// DistanceHysteresis on d: on at d <= activation, off at d >= deactivation
/// (radius < activation < deactivation) [m].
///
/// Three-row form (the lecture's, default): J = J_v (linear rows of
/// J_world_tip), xdot = rate n [m/s]. While active it fixes the whole tip
/// velocity, so lower tasks get no say over the tip's motion.
///
/// One-row form (one_row = true): J = n^T J_v, xdot = rate. It only fixes the
/// velocity along n and leaves tangential motion free for the tasks below, so
/// the tip slides around the sphere towards its goal instead of stopping:
/// prefer it when an obstacle lies between the tip and the goal.
///
/// Hierarchical QP (solver "hqp"): one damper row on d, n^T J_v zeta >= (rate / (activation -
/// radius)) (radius - d), whichever form: edge `radius`, band `activation - radius`.
class Obstacle : public Task {
 public:
  Obstacle(const Eigen::Vector3d& center, double radius, double activation, double deactivation, double rate = 1.0,
           bool one_row = false);
  void setCenter(const Eigen::Vector3d& center);
  const Eigen::Vector3d& center() const { return center_; }
  double radius() const { return radius_; }
  double rate() const { return rate_; }
  void setRate(double rate);
  bool oneRow() const { return one_row_; }
  const DistanceHysteresis& hysteresis() const { return hysteresis_; }
  /// |p_tip - center| after the last update [m].
  double distance() const { return distance_; }
  void update(const RobotModel& model, const KinematicsData& data) override;
  /// |p_tip - center| - radius [m].
  double margin(const RobotModel& model, const KinematicsData& data) const override;
  void reset() override { hysteresis_.reset(); }
 protected:
  int inequalityRows() const override { return 1; }

 private:
  Eigen::Vector3d center_;
  double radius_, rate_;
  bool one_row_;
  DistanceHysteresis hysteresis_;
  double distance_ = 0.0;

 private:
  std::shared_ptr<Task> copy() const override { return std::make_shared<Obstacle>(*this); }
};

}  // namespace tasks
}  // namespace kinstack
