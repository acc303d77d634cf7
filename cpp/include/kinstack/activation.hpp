// Activation functions with hysteresis for set (inequality) tasks, exactly as
// in lecture 4, sections 1.2 and 1.3. They are small state machines: the task
// switches on when the variable crosses the activation threshold and off only
// after it has gone back past the deactivation threshold, which lies further
// inside the safe set (deactivation > activation), so that the task does not
// chatter at the border.
#pragma once

namespace kinstack {

/// Joint-limit activation (section 1.2). For a variable q in [lower, upper]:
///   a = -1  when a == 0 and q >= upper - alpha   (push down, away from upper)
///   a = +1  when a == 0 and q <= lower + alpha   (push up, away from lower)
///   a =  0  when a == -1 and q <= upper - delta
///   a =  0  when a == +1 and q >= lower + delta
/// otherwise a keeps its value. alpha >= 0 is the activation threshold, delta
/// > alpha the deactivation threshold, both in the variable's units.
class IntervalHysteresis {
 public:
  /// Throws InvalidArgument unless alpha >= 0, delta > alpha, lower < upper,
  /// the bands fit (upper - lower > 2 delta) and all values are finite.
  IntervalHysteresis(double lower, double upper, double alpha, double delta);

  /// Advances the state machine with the current value; returns -1, 0 or +1.
  int update(double q) noexcept;
  int state() const noexcept { return state_; }
  void reset() noexcept { state_ = 0; }

  double lower() const noexcept { return lower_; }
  double upper() const noexcept { return upper_; }
  double activationThreshold() const noexcept { return alpha_; }
  double deactivationThreshold() const noexcept { return delta_; }

 private:
  double lower_, upper_, alpha_, delta_;
  int state_ = 0;
};

/// Sphere-avoidance activation (section 1.3), for a distance d:
///   a = 1  when a == 0 and d <= activation
///   a = 0  when a == 1 and d >= deactivation
/// otherwise a keeps its value.
class DistanceHysteresis {
 public:
  /// Throws InvalidArgument unless 0 <= activation < deactivation (finite).
  DistanceHysteresis(double activation, double deactivation);

  int update(double distance) noexcept;
  int state() const noexcept { return state_; }
  void reset() noexcept { state_ = 0; }
  double activationThreshold() const noexcept { return on_; }
  double deactivationThreshold() const noexcept { return off_; }

 private:
  double on_, off_;
  int state_ = 0;
};

}  // namespace kinstack
