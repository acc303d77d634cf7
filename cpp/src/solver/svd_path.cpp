// The exact path of the recursive solver: the Jacobi SVD of Jbar itself (Eigen's JacobiSVD, with
// its QR preconditioner; singular values to eps ||J|| absolute accuracy), for any level that no
// certified path takes (ill-conditioned, near the tolerance, more than kSmallTask rows).
#include "kinstack/recursive_solver.hpp"

namespace kinstack {

void RecursiveSolver::formResidual(Level& L, const Eigen::MatrixXd& J, double activation, const Eigen::VectorXd& xdot,
                                   Recursion r) {
  L.residual = activation * xdot;
  L.residual.noalias() -= J.lazyProduct(r.zeta);
}

void RecursiveSolver::project(Level& L, const Eigen::MatrixXd& J, double activation, const Eigen::VectorXd& xdot,
                              Recursion r) {
  // residual = a_i xdot_i - J_i zeta_{i-1};  Jbar = J - (J Q) Q^T  (lazy products: no allocation)
  formResidual(L, J, activation, xdot, r);
  L.Jbar = J;
  if (r.k > 0) {
    L.JQ.leftCols(r.k).noalias() = J.lazyProduct(r.Q.leftCols(r.k));
    L.Jbar.noalias() -= L.JQ.leftCols(r.k).lazyProduct(r.Q.leftCols(r.k).transpose());
  }
}

void RecursiveSolver::solveBySvd(Level& L, Recursion r, LevelFactor& f) {
  f.method = LevelMethod::Svd;
  const Eigen::Index n = L.Jbar.cols();
  const double lambda2 = options_.damping * options_.damping;
  L.svd.compute(L.Jbar);
  const auto& s = L.svd.singularValues();  // descending
  const auto& U = L.svd.matrixU();
  const auto& V = L.svd.matrixV();
  // Decide the rank: singular values > tolerance, never more directions than are left.
  for (Eigen::Index j = 0; j < s.size(); ++j) {
    if (!(s[j] > options_.tolerance) || f.rank >= n - r.k) break;
    ++f.rank;
    f.min_sv = s[j];
  }
  // The factor: Y = V_r into Q's next columns, M = U_r S_r, w = f(S_r) U_r^T residual with
  // f(s) = 1/s, or s/(s^2 + lambda^2).
  const Eigen::Index rank = f.rank;
  L.w.head(rank).noalias() = U.leftCols(rank).transpose() * L.residual;
  for (Eigen::Index j = 0; j < rank; ++j) {
    L.w[j] *= lambda2 > 0.0 ? s[j] / (s[j] * s[j] + lambda2) : 1.0 / s[j];
  }
  r.Q.middleCols(r.k, rank) = V.leftCols(rank);
  f.basis_formed = true;
}

}  // namespace kinstack
