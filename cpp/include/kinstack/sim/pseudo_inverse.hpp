// The Moore-Penrose pseudo-inverse of the base models' fixed matrices (the mecanum wheel map, the
// thruster allocation), by Eigen's Jacobi SVD: built once per model, never in the loop.
#pragma once

#include <Eigen/Core>
#include <Eigen/SVD>
#include <algorithm>

namespace kinstack {
namespace sim {

/// pinv(A): singular values above `rcond` times the largest are inverted, the others dropped.
inline Eigen::MatrixXd pseudoInverse(const Eigen::MatrixXd& A, double rcond = 1e-15) {
  if (A.size() == 0) return Eigen::MatrixXd(A.cols(), A.rows());
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(s.size());
  for (Eigen::Index i = 0; i < s.size(); ++i) {
    if (s[i] > rcond * s[0]) inv[i] = 1.0 / s[i];
  }
  return svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
}

/// The numerical rank of A as numpy.linalg.matrix_rank decides it: singular values above
/// max(rows, cols) eps times the largest.
inline Eigen::Index numericalRank(const Eigen::MatrixXd& A) {
  if (A.size() == 0) return 0;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A);
  const Eigen::VectorXd& s = svd.singularValues();
  const double tol = s[0] * static_cast<double>(std::max(A.rows(), A.cols())) * Eigen::NumTraits<double>::epsilon();
  Eigen::Index r = 0;
  for (Eigen::Index i = 0; i < s.size(); ++i) r += s[i] > tol ? 1 : 0;
  return r;
}

}  // namespace sim
}  // namespace kinstack
