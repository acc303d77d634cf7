// Outcome of a solver call in the control loop (never an exception there).
// KDL-style: 0 is success, > 0 a degraded but usable result, < 0 a failure
// after which the command is a safe zero.
#pragma once

namespace kinstack {

enum class Status : int {
  Ok = 0,
  /// Some active task was rank deficient (singular) after projection: it was
  /// met only in the least-squares sense.
  RankDeficient = 1,
  /// zeta exceeded max_velocity and was saturated (scaled down uniformly, or by priority:
  /// see Saturation).
  Saturated = 2,
  /// Both of the above.
  RankDeficientAndSaturated = 3,
  /// The hierarchical QP (solver "hqp") reached its iteration limit: zeta is its last iterate,
  /// which keeps the bounds on zeta and every inequality it had met (usable, maybe not optimal).
  IterationLimit = 4,
  /// Bad input (size, NaN) or a non-finite intermediate result; zeta is zero.
  InvalidInput = -1,
  NonFiniteResult = -2,
};

/// A short English description, for logs.
inline const char* statusString(Status s) {
  switch (s) {
    case Status::Ok: return "ok";
    case Status::RankDeficient: return "rank deficient (singular task, least-squares result)";
    case Status::Saturated: return "saturated (scaled to max_velocity)";
    case Status::RankDeficientAndSaturated: return "rank deficient and saturated";
    case Status::IterationLimit: return "iteration limit (hierarchical QP: last feasible iterate)";
    case Status::InvalidInput: return "invalid input (zero command)";
    case Status::NonFiniteResult: return "non-finite result (zero command)";
  }
  return "unknown status";
}

inline bool isFailure(Status s) { return static_cast<int>(s) < 0; }

}  // namespace kinstack
