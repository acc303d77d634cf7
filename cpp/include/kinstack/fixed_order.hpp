// Small matrix products summed in one fixed order (kinstack::fixed_order): column by column,
// y = A(:,0) x_0 + A(:,1) x_1 + ..., as python/kinstack/fixed_order.py does. numpy's BLAS orders
// its sums by CPU; these give the same bits on every machine, in C++ and in Python. Built
// without -ffast-math or FMA contraction (the project's flags).
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace kinstack {
namespace fixed_order {

/// y = A x, y_i = A(i,0) x_0 + A(i,1) x_1 + ..., added left to right.
template <typename MatA, typename VecX>
Eigen::Matrix<double, MatA::RowsAtCompileTime, 1> matvec(const MatA& A, const VecX& x) {
  Eigen::Matrix<double, MatA::RowsAtCompileTime, 1> y(A.rows());
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    double s = A(i, 0) * x[0];
    for (Eigen::Index j = 1; j < A.cols(); ++j) s = s + A(i, j) * x[j];
    y[i] = s;
  }
  return y;
}
/// matvec into `y` (sized already), for the dynamic sizes: allocates nothing.
template <typename MatA, typename VecX, typename VecY>
void matvecInto(const MatA& A, const VecX& x, VecY&& y) {
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    double s = A(i, 0) * x[0];
    for (Eigen::Index j = 1; j < A.cols(); ++j) s = s + A(i, j) * x[j];
    y[i] = s;
  }
}
/// A B in the same order (matvec on each column of B), for 3 x 3 matrices.
inline Eigen::Matrix3d matmul(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  Eigen::Matrix3d C;
  for (int k = 0; k < 3; ++k) C.col(k) = matvec(A, B.col(k));
  return C;
}
/// A B for any sizes, in the same order (matvecInto on each column of B): allocates its result.
inline Eigen::MatrixXd matmul(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  Eigen::MatrixXd C(A.rows(), B.cols());
  for (Eigen::Index k = 0; k < B.cols(); ++k) matvecInto(A, B.col(k), C.col(k));
  return C;
}
/// sqrt(x0^2 + x1^2 + ...), added left to right (fixed_order.norm).
template <typename Vec>
double norm(const Vec& x) {
  double total = 0.0;
  for (Eigen::Index i = 0; i < x.size(); ++i) total += x[i] * x[i];
  return std::sqrt(total);
}

}  // namespace fixed_order
}  // namespace kinstack
