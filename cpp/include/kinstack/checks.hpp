// Input checks shared by the public entry points. They throw the exceptions of
// errors.hpp with messages of the form
//   "<what>: expected shape (6,), received (5,)".
// They do not allocate unless they throw.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <string>

#include "kinstack/errors.hpp"

namespace kinstack {
namespace checks {

/// Throws ShapeError unless v.size() == expected.
void vectorSize(const char* what, Eigen::Index received, Eigen::Index expected);

/// Throws ShapeError unless the matrix is rows x cols.
void matrixShape(const char* what, Eigen::Index rows, Eigen::Index cols, Eigen::Index expected_rows,
                 Eigen::Index expected_cols);

/// Throws NonFiniteError naming the first non-finite entry.
template <typename Derived>
void finite(const char* what, const Eigen::DenseBase<Derived>& x) {
  if (x.allFinite()) return;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double v = x.derived().coeff(i % x.rows(), i / x.rows());
    if (!std::isfinite(v)) {
      throw NonFiniteError(std::string(what) + ": entry " + std::to_string(i) + " is " + std::to_string(v) +
                           "; every entry must be finite");
    }
  }
}

/// The bound on coordinates of world points and shapes [m]: beyond it, squares lose precision.
constexpr double kMaxCoordinate = 1e6;

/// Throws NonFiniteError / InvalidArgument unless every entry is finite and at most
/// kMaxCoordinate in magnitude. `label()` names the value and is called only when a check fails,
/// so that the setters control loops call (shape centres, task targets) build no string.
template <typename Derived, typename Label>
void finiteCoordinates(const Eigen::MatrixBase<Derived>& x, Label&& label) {
  if (x.allFinite() && x.cwiseAbs().maxCoeff() <= kMaxCoordinate) return;
  const std::string what = label();
  finite(what.c_str(), x);
  throw InvalidArgument(what + ": coordinates beyond 1e6 m are refused, received " +
                        std::to_string(x.cwiseAbs().maxCoeff()));
}

}  // namespace checks
}  // namespace kinstack
