// Base of the one-row set tasks that keep a scalar sigma on one side of a bound (the
// whole-body and UVMS tasks: clearance, altitude, tilt, manipulability, field of view, reach).
//
// sigma is measured by the subclass, which writes dsigma/dt = J zeta into row 0 of J. A lower
// bound (sigma >= limit) is held with xdot = +rate, an upper bound (sigma <= limit) with
// xdot = -rate. The activation has the lecture's hysteresis: on when sigma reaches the
// activation threshold, off once it is back past the deactivation threshold, which lies further
// inside the safe set:
//   lower bound: limit < activation < deactivation; a = 1 at sigma <= activation, 0 again at
//                sigma >= deactivation;
//   upper bound: deactivation < activation < limit; a = 1 at sigma >= activation, 0 again at
//                sigma <= deactivation.
// In continuous mode a smooth ramp across [activation, deactivation] replaces the switch.
// error() is the margin to the limit (>= 0 inside the safe set).
// Hierarchical QP (solver "hqp"): one damper row on sigma, edge `limit`, band
// |activation - limit| (see Task::inequalityJacobian).
#pragma once

#include <string>

#include "kinstack/tasks/task.hpp"

namespace kinstack {
namespace tasks {

class ScalarSetTask : public Task {
 public:
  enum class Bound { Lower, Upper };
  Bound bound() const { return bound_; }
  /// sigma after the last update (units of the task).
  double value() const { return value_; }
  /// The bound sigma must respect.
  double limit() const { return limit_; }
  double activationThreshold() const { return on_; }
  double deactivationThreshold() const { return off_; }
  /// Speed of sigma away from the bound while active (> 0, units of sigma per second).
  double rate() const { return rate_; }
  void setRate(double rate);
  /// Hysteresis state: 0 or 1.
  int state() const { return state_; }
  void reset() override { state_ = 0; }
  /// sigma at the state of `data`, without changing the task.
  virtual double measure(const RobotModel& model, const KinematicsData& data) const = 0;
  double margin(const RobotModel& model, const KinematicsData& data) const override {
    const double sigma = measure(model, data);
    return bound_ == Bound::Lower ? sigma - limit_ : limit_ - sigma;
  }

 protected:
  /// Checks the thresholds' order for `bound` (InvalidArgument naming the task and `unit`).
  ScalarSetTask(std::string name, Bound bound, double limit, double activation, double deactivation, double rate,
                const char* unit);
  /// Sets xdot, the activation, the error and the damper from sigma (J row 0 already holds
  /// dsigma/dt).
  void finish(double sigma);
  int inequalityRows() const override { return 1; }

 private:
  Bound bound_;
  double limit_, on_, off_, rate_;
  double value_ = 0.0;
  int state_ = 0;
};

}  // namespace tasks
}  // namespace kinstack
