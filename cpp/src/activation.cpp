#include "kinstack/activation.hpp"

#include <cmath>
#include <string>

#include "kinstack/errors.hpp"

namespace kinstack {
namespace {
std::string num(double v) {
  std::string s = std::to_string(v);
  return s;
}
void requireFinite(const char* what, double v) {
  if (!std::isfinite(v)) throw NonFiniteError(std::string(what) + " must be finite, received " + num(v));
}
}  // namespace

IntervalHysteresis::IntervalHysteresis(double lower, double upper, double alpha, double delta)
    : lower_(lower), upper_(upper), alpha_(alpha), delta_(delta) {
  requireFinite("lower limit", lower);
  requireFinite("upper limit", upper);
  requireFinite("activation threshold", alpha);
  requireFinite("deactivation threshold", delta);
  if (alpha < 0) throw InvalidArgument("activation threshold must be >= 0, received " + num(alpha));
  if (!(delta > alpha)) {
    throw InvalidArgument("deactivation threshold (" + num(delta) + ") must be greater than the activation threshold (" +
                          num(alpha) + ") to avoid chatter");
  }
  if (!(upper > lower)) {
    throw InvalidArgument("lower limit (" + num(lower) + ") must be below the upper limit (" + num(upper) + ")");
  }
  if (!(upper - lower > 2 * delta)) {
    throw InvalidArgument("the deactivation bands (2 x " + num(delta) + ") do not fit in the range [" + num(lower) +
                          ", " + num(upper) + "]");
  }
}

int IntervalHysteresis::update(double q) noexcept {
  if (state_ == 0) {
    if (q >= upper_ - alpha_) {
      state_ = -1;
    } else if (q <= lower_ + alpha_) {
      state_ = 1;
    }
  } else if (state_ == -1 && q <= upper_ - delta_) {
    state_ = 0;
  } else if (state_ == 1 && q >= lower_ + delta_) {
    state_ = 0;
  }
  return state_;
}

DistanceHysteresis::DistanceHysteresis(double activation, double deactivation) : on_(activation), off_(deactivation) {
  requireFinite("activation distance", activation);
  requireFinite("deactivation distance", deactivation);
  if (activation < 0) throw InvalidArgument("activation distance must be >= 0, received " + num(activation));
  if (!(deactivation > activation)) {
    throw InvalidArgument("deactivation distance (" + num(deactivation) +
                          ") must be greater than the activation distance (" + num(activation) + ") to avoid chatter");
  }
}

int DistanceHysteresis::update(double d) noexcept {
  if (state_ == 0 && d <= on_) {
    state_ = 1;
  } else if (state_ == 1 && d >= off_) {
    state_ = 0;
  }
  return state_;
}

}  // namespace kinstack
