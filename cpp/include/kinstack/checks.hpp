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

}  // namespace checks
}  // namespace kinstack
