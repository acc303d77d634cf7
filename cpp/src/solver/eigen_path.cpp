// The eigen path of the recursive solver: a rank-deficient level of up to kSmallTask rows (its
// rows dependent) from the eigen-decomposition of its Gram matrix, G = U S^2 U^T, used only when
// the rank decision and the kept directions are certified (see recursive_solver.hpp).
#include <algorithm>
#include <cmath>
#include <limits>

#include "kinstack/recursive_solver.hpp"

namespace kinstack {

bool RecursiveSolver::solveByEigen(Level& L, Recursion r, LevelFactor& f) {
  const Eigen::Index m = L.m, n = L.Jbar.cols();
  const double tol2 = options_.tolerance * options_.tolerance;
  const double lambda2 = options_.damping * options_.damping;
  const double trace = L.gram.diagonal().head(m).sum();
  const double rounding = (static_cast<double>(n) + 8.0 * m + 4.0) * std::numeric_limits<double>::epsilon() * trace;
  L.eig.compute(L.gram.topLeftCorner(m, m));
  if (L.eig.info() != Eigen::Success) return false;
  // Decide the rank: every eigenvalue farther than the rounding from tolerance^2, the kept ones
  // (the last `rank`, ascending order) separated from the others well enough.
  const auto& ev = L.eig.eigenvalues();
  int rank = 0;
  double next = 0.0;  // largest eigenvalue left out
  for (Eigen::Index j = m - 1; j >= 0; --j) {
    if (ev[j] - rounding > tol2) {
      if (rank != m - 1 - j) return false;  // not sorted as expected: let the SVD decide
      ++rank;
    } else if (ev[j] + rounding < tol2) {
      next = std::max(next, ev[j]);
    } else {
      return false;  // within rounding of the tolerance
    }
  }
  if (rank > n - r.k) return false;
  if (rank > 0 && !(trace <= solver_detail::kMaxCertifiedCondition2 * (ev[m - rank] - std::max(next, 0.0)))) return false;
  // The factor: Y = V_r = Jbar^T U_r S_r^-1 into Q's next columns, M = U_r S_r, and
  // w_j = pinv(M) residual = s_j / (s_j^2 + lambda^2) U_j^T residual.
  const auto& U = L.eig.eigenvectors();
  L.JtU.noalias() = L.Jbar.transpose().lazyProduct(U);
  for (int j = 0; j < rank; ++j) {  // the kept columns are the last `rank`, largest first
    const Eigen::Index c = m - 1 - j;
    const double s = std::sqrt(ev[c]);
    r.Q.col(r.k + j) = L.JtU.col(c) / s;
    L.w[j] = U.col(c).dot(L.residual) * (s / (ev[c] + lambda2));
  }
  f.method = LevelMethod::Eigen;
  f.rank = rank;
  f.min_sv = rank > 0 ? std::sqrt(ev[m - rank]) : 0.0;
  f.basis_formed = true;
  return true;
}

}  // namespace kinstack
