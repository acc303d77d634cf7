// The two steps of the recursion that every path shares (lecture 4, section 1.4):
//   update zeta:      zeta_i = zeta_(i-1) + pinv(Jbar_i) residual = zeta_(i-1) + Y w
//   extend the basis: P_i = P_(i-1) - Y Y^T, i.e. Q <- [Q Y]
// with Jbar_i = M Y^T the level's factor and w = pinv(M) residual (solver/workspace.hpp).
#include <cmath>

#include "kinstack/recursive_solver.hpp"

namespace kinstack {

namespace solver_detail {

LevelWorkspace::LevelWorkspace(int m_, int n)
    : small(m_ <= kSmallTask),
      m(m_),
      Jbar(Eigen::MatrixXd::Zero(m_, n)),
      JQ(Eigen::MatrixXd::Zero(m_, n)),
      factor(Eigen::Matrix<double, kSmallTask, kSmallTask>::Zero()),
      gram(Eigen::Matrix<double, kSmallTask, kSmallTask>::Zero()),
      eig(small ? m_ : 0),
      JtU(small ? Eigen::MatrixXd::Zero(n, m_) : Eigen::MatrixXd()),
      svd(m_, n, Eigen::ComputeThinU | Eigen::ComputeThinV),
      residual(Eigen::VectorXd::Zero(m_)),
      w(Eigen::VectorXd::Zero(m_)),
      Js(Eigen::MatrixXd::Zero(m_, n)) {}

}  // namespace solver_detail

namespace {

// Records the columns Q[:, from..to) just appended: a one-row level's direction may be a
// coordinate direction +-e_c (a joint selection), which later projections apply by zeroing column c.
void classify(const Eigen::MatrixXd& Q, int from, int to, solver_detail::Coordinates& coords) {
  const Eigen::Index n = Q.rows();
  for (int j = from; j < to; ++j) {
    const double* q = Q.data() + j * n;
    Eigen::Index nonzero = -1;
    int count = 0;
    for (Eigen::Index t = 0; t < n; ++t) {
      if (q[t] != 0.0) {
        ++count;
        nonzero = t;
      }
    }
    if (count == 1 && std::abs(q[nonzero]) == 1.0) {
      coords.zeroed[static_cast<std::size_t>(nonzero)] = 1;
    } else {
      coords.general[static_cast<std::size_t>(coords.n_general++)] = j;
    }
  }
}

// zeta += Jbar^T c over R selected rows, the row count a template parameter so that the loop over
// the rows unrolls (as in the Gram kernels that produced c).
template <int R>
void addRowCombination(const double* Jbar, Eigen::Index n, int m, const int* rows, const double* coef, double* z) {
  int row[R];
  double c[R];
  for (int a = 0; a < R; ++a) {
    row[a] = rows[a];
    c[a] = coef[a];
  }
  for (Eigen::Index t = 0; t < n; ++t) {
    double sum = 0.0;
    for (int a = 0; a < R; ++a) sum += c[a] * Jbar[t * m + row[a]];
    z[t] += sum;
  }
}

}  // namespace

void RecursiveSolver::updateZeta(const LevelFactor& f, const Level& L, Recursion r) {
  if (f.rank == 0) return;
  if (f.by_rows) {  // Y w = Jbar^T c, c on the selected rows
    using Kernel = void (*)(const double*, Eigen::Index, int, const int*, const double*, double*);
    static constexpr Kernel kAdd[solver_detail::kSmallTask + 1] = {
        nullptr, addRowCombination<1>, addRowCombination<2>, addRowCombination<3>, addRowCombination<4>,
        addRowCombination<5>, addRowCombination<6>, addRowCombination<7>, addRowCombination<8>};
    kAdd[f.rank](L.Jbar.data(), L.Jbar.cols(), L.m, L.perm.data(), f.coef.data(), r.zeta.data());
  } else {
    r.zeta.noalias() += r.Q.middleCols(r.k, f.rank) * L.w.head(f.rank);
  }
}

void RecursiveSolver::extendBasis(const LevelFactor& f, const Level& L, Eigen::MatrixXd& Q, int& k, Coordinates& coords) {
  if (!f.basis_formed) formBasis(L, Q.data() + k * Q.rows());
  if (L.m == 1) {
    classify(Q, k, k + f.rank, coords);
  } else {
    for (int j = k; j < k + f.rank; ++j) coords.general[static_cast<std::size_t>(coords.n_general++)] = j;
  }
  k += f.rank;
}

void RecursiveSolver::formBasis(const Level& L, double* BT) {
  // B^T = Jbar_kept^T L11^-T, column by column (forward substitution over the kept rows).
  constexpr int kLd = solver_detail::kSmallTask;
  const Eigen::Index n = L.Jbar.cols(), m = L.m;
  const double* Jbar = L.Jbar.data();
  const double* A = L.factor.data();  // leading dimension kLd
  for (int a = 0; a < L.result.rank; ++a) {
    double* __restrict out = BT + a * n;
    const int row = L.perm[static_cast<std::size_t>(a)];
    const double inv = L.dinv[static_cast<std::size_t>(a)];
    for (Eigen::Index t = 0; t < n; ++t) {
      double v = Jbar[t * m + row];
      for (int b = 0; b < a; ++b) v -= A[b * kLd + a] * BT[b * n + t];
      out[t] = v * inv;
    }
  }
}

}  // namespace kinstack
