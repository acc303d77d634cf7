// The complement path of the recursive solver: a level of up to kSmallTask rows with more rows
// than the d = n - k directions left (a pose task below joint limits that took most DOF).
// Jbar = J P = J N N^T with N (n x d) an orthonormal basis of the directions left, so the SVD of
// the small m x d matrix J N gives Jbar's singular values and, through V = N V_(J N), its right
// singular vectors: an exact route (no Gram matrix, no squared condition number).
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "kinstack/recursive_solver.hpp"

namespace kinstack {

using solver_detail::kSmallTask;

// N lives on the free coordinates F (those no joint selection above has zeroed; the general
// columns G of Q vanish on the zeroed ones): N_F spans the complement of G_F in R^|F|, the last
// d columns of H = H_0 ... H_(g-1) in the Householder QR G_F = H R. Returns |F|, or -1 when the
// basis is not split as expected (|F| - g != d).
int RecursiveSolver::complementBasis(Recursion r) {
  auto& w = complement_;
  const Eigen::Index n = r.Q.rows(), d = n - r.k;
  int nf = 0;
  for (Eigen::Index c = 0; c < n; ++c) {
    if (!r.coords.zeroed[static_cast<std::size_t>(c)]) w.free[static_cast<std::size_t>(nf++)] = static_cast<int>(c);
  }
  const int g = r.coords.n_general;
  if (nf - g != d) return -1;
  // G_F (nf x g, column-major, leading dimension n) and its QR, reflectors in place:
  // H_j = I - tau_j v_j v_j^T on rows j..nf, v_j = (1, A[j+1..nf, j]).
  double* A = w.qr.data();
  const double* Q = r.Q.data();
  for (int a = 0; a < g; ++a) {
    const double* q = Q + r.coords.general[static_cast<std::size_t>(a)] * n;
    for (int i = 0; i < nf; ++i) A[a * n + i] = q[w.free[static_cast<std::size_t>(i)]];
  }
  double* tau = w.tau.data();
  for (int j = 0; j < g; ++j) {
    double* x = A + j * n;
    double tail = 0.0;
    for (int i = j + 1; i < nf; ++i) tail += x[i] * x[i];
    const double alpha = x[j];
    const double norm = std::sqrt(alpha * alpha + tail);
    if (norm == 0.0) {
      tau[j] = 0.0;
      continue;
    }
    const double beta = alpha >= 0.0 ? -norm : norm;  // x -> beta e_j, v = x - beta e_j scaled to v_j = 1
    const double v0 = alpha - beta;
    for (int i = j + 1; i < nf; ++i) x[i] /= v0;
    tau[j] = (beta - alpha) / beta;
    x[j] = beta;
    for (int c = j + 1; c < g; ++c) {  // apply H_j to the later columns
      double* y = A + c * n;
      double s = y[j];
      for (int i = j + 1; i < nf; ++i) s += x[i] * y[i];
      s *= tau[j];
      y[j] -= s;
      for (int i = j + 1; i < nf; ++i) y[i] -= s * x[i];
    }
  }
  // N_F = H_0 ... H_(g-1) [e_g .. e_(nf-1)], applied from the last reflector back.
  double* N = w.basis.data();  // nf x d, leading dimension n
  for (Eigen::Index c = 0; c < d; ++c) {
    double* y = N + c * n;
    for (int i = 0; i < nf; ++i) y[i] = 0.0;
    y[g + c] = 1.0;
    for (int j = g - 1; j >= 0; --j) {
      const double* v = A + j * n;
      double s = y[j];
      for (int i = j + 1; i < nf; ++i) s += v[i] * y[i];
      s *= tau[j];
      y[j] -= s;
      for (int i = j + 1; i < nf; ++i) y[i] -= s * v[i];
    }
  }
  return nf;
}

// One-sided Jacobi SVD of J N (complement_.JN, m x d): rotate pairs of its columns (and of V = I)
// until every pair is orthogonal to rounding; then the column norms are the singular values, V
// the right singular vectors, and the normalised columns U. Accurate to eps ||J N|| like any
// Jacobi SVD, and bounded: at most kJacobiSweeps sweeps of d (d - 1) / 2 rotations. `order` lists
// the columns by decreasing singular value `sv`.
void RecursiveSolver::jacobiSvd(Eigen::Index m, Eigen::Index d, std::array<int, kSmallTask>& order,
                                std::array<double, kSmallTask>& sv) {
  auto& JN = complement_.JN;
  auto& JV = complement_.JV;
  JV.resize(d, d);
  JV.setIdentity();
  const double eps = static_cast<double>(m) * std::numeric_limits<double>::epsilon();
  for (int sweep = 0; sweep < solver_detail::kJacobiSweeps; ++sweep) {
    bool rotated = false;
    for (Eigen::Index p = 0; p + 1 < d; ++p) {
      for (Eigen::Index q = p + 1; q < d; ++q) {
        const double alpha = JN.col(p).squaredNorm(), beta = JN.col(q).squaredNorm();
        const double gamma = JN.col(p).dot(JN.col(q));
        if (!(std::abs(gamma) > eps * std::sqrt(alpha * beta))) continue;
        rotated = true;
        const double theta = (beta - alpha) / (2.0 * gamma);
        const double t = std::abs(theta) > 1e150 ? 0.5 / theta
                                                 : std::copysign(1.0, theta) / (std::abs(theta) + std::sqrt(1.0 + theta * theta));
        const double c = 1.0 / std::sqrt(1.0 + t * t), sn = c * t;
        for (Eigen::Index i = 0; i < m; ++i) {
          const double bp = JN(i, p), bq = JN(i, q);
          JN(i, p) = c * bp - sn * bq;
          JN(i, q) = sn * bp + c * bq;
        }
        for (Eigen::Index i = 0; i < d; ++i) {
          const double vp = JV(i, p), vq = JV(i, q);
          JV(i, p) = c * vp - sn * vq;
          JV(i, q) = sn * vp + c * vq;
        }
      }
    }
    if (!rotated) break;
  }
  for (Eigen::Index c = 0; c < d; ++c) {  // d <= 7: a selection sort of the column indices
    order[static_cast<std::size_t>(c)] = static_cast<int>(c);
    sv[static_cast<std::size_t>(c)] = JN.col(c).norm();
  }
  for (Eigen::Index a = 0; a < d; ++a) {
    Eigen::Index best = a;
    for (Eigen::Index b = a + 1; b < d; ++b) {
      if (sv[static_cast<std::size_t>(order[static_cast<std::size_t>(b)])] >
          sv[static_cast<std::size_t>(order[static_cast<std::size_t>(best)])])
        best = b;
    }
    std::swap(order[static_cast<std::size_t>(a)], order[static_cast<std::size_t>(best)]);
  }
}

void RecursiveSolver::solveInComplement(Level& L, const Eigen::MatrixXd& J, double activation,
                                        const Eigen::VectorXd& xdot, Recursion r, LevelFactor& f) {
  const Eigen::Index n = L.Jbar.cols(), m = L.m, d = n - r.k;
  const int nf = complementBasis(r);
  if (nf < 0) {  // the basis is not split as expected: take Jbar's own SVD
    project(L, J, activation, xdot, r);
    solveBySvd(L, r, f);
    return;
  }
  formResidual(L, J, activation, xdot, r);  // (Jbar itself is never formed on this path)
  f.method = LevelMethod::Svd;
  // J N = J_F N_F (m x d), and its SVD.
  const double* N = complement_.basis.data();
  const std::vector<int>& free = complement_.free;
  auto& JN = complement_.JN;
  JN.resize(m, d);
  const double* Jd = J.data();
  for (Eigen::Index c = 0; c < d; ++c) {
    const double* y = N + c * n;
    for (Eigen::Index i = 0; i < m; ++i) {
      double v = 0.0;
      for (int t = 0; t < nf; ++t) v += Jd[free[static_cast<std::size_t>(t)] * m + i] * y[t];
      JN(i, c) = v;
    }
  }
  std::array<int, kSmallTask> order{};
  std::array<double, kSmallTask> sv{};
  jacobiSvd(m, d, order, sv);
  // Decide the rank; the factor: M = U_r S_r, w_j = f(s_j) U_j^T residual with U_j^T residual =
  // (J N)_j^T residual / s_j (column j of the rotated J N is s_j U_j), f(s) = 1/s or s/(s^2 + lambda^2).
  for (Eigen::Index j = 0; j < d; ++j) {
    const double sj = sv[static_cast<std::size_t>(order[static_cast<std::size_t>(j)])];
    if (!(sj > options_.tolerance)) break;
    ++f.rank;
    f.min_sv = sj;
  }
  const double lambda2 = options_.damping * options_.damping;
  for (Eigen::Index j = 0; j < f.rank; ++j) {
    const int col = order[static_cast<std::size_t>(j)];
    const double sj = sv[static_cast<std::size_t>(col)];
    const double ur = JN.col(col).dot(L.residual) / sj;
    L.w[j] = ur * (lambda2 > 0.0 ? sj / (sj * sj + lambda2) : 1.0 / sj);
  }
  // Y = N V_r into Q's next columns (zero on the zeroed coordinates).
  const auto& JV = complement_.JV;
  for (Eigen::Index j = 0; j < f.rank; ++j) {
    double* out = r.Q.data() + (r.k + j) * n;
    for (Eigen::Index t = 0; t < n; ++t) out[t] = 0.0;
    for (int t = 0; t < nf; ++t) {
      double v = 0.0;
      for (Eigen::Index c = 0; c < d; ++c) v += N[c * n + t] * JV(c, order[static_cast<std::size_t>(j)]);
      out[free[static_cast<std::size_t>(t)]] = v;
    }
  }
  f.basis_formed = true;
}

}  // namespace kinstack
