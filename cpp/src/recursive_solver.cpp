#include "kinstack/recursive_solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "kinstack/errors.hpp"

namespace kinstack {

RecursiveSolver::Level::Level(int m_, int n)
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

void RecursiveSolver::checkOptions(const SolverOptions& o) {
  if (!std::isfinite(o.damping) || o.damping < 0) {
    throw InvalidArgument("damping must be finite and >= 0, received " + std::to_string(o.damping));
  }
  if (!std::isfinite(o.tolerance) || o.tolerance < 0) {
    throw InvalidArgument("tolerance must be finite and >= 0, received " + std::to_string(o.tolerance));
  }

}

RecursiveSolver::RecursiveSolver(int dof, const std::vector<int>& task_dims, SolverOptions options)
    : dof_(dof), options_(options) {
  if (dof < 1) throw InvalidArgument("the solver needs at least one degree of freedom, received " + std::to_string(dof));
  checkOptions(options);
  levels_.reserve(task_dims.size());
  for (std::size_t i = 0; i < task_dims.size(); ++i) {
    if (task_dims[i] < 1) {
      throw InvalidArgument("task " + std::to_string(i) + " has " + std::to_string(task_dims[i]) +
                            " rows; every task needs at least one");
    }
    levels_.emplace_back(task_dims[i], dof);
  }
  Q_ = Eigen::MatrixXd::Zero(dof, dof);
  P_ = Eigen::MatrixXd::Identity(dof, dof);
  scales_ = Eigen::VectorXd::Ones(dof);
  order_.assign(levels_.size(), 0);
  snap_.assign(levels_.size(), 0);
  run_config_.assign(levels_.size() + 1, 0);
  run_from_.assign(levels_.size() + 1, 0);
  reported_.assign(levels_.size(), LevelInfo{});
  snapshots_.resize(levels_.size());
  for (auto& sn : snapshots_) {
    sn.zeta = Eigen::VectorXd::Zero(dof);
    sn.Q = Eigen::MatrixXd::Zero(dof, dof);
    sn.coords.general.assign(static_cast<std::size_t>(dof), 0);
    sn.coords.zeroed.assign(static_cast<std::size_t>(dof), 0);
  }
  on_.assign(levels_.size(), 1);
  work_zeta_ = blend_ = Eigen::VectorXd::Zero(dof);
  work_Q_ = Eigen::MatrixXd::Zero(dof, dof);
  qr_ = complement_ = Eigen::MatrixXd::Zero(dof, dof);
  tau_ = Eigen::VectorXd::Zero(dof);
  free_.assign(static_cast<std::size_t>(dof), 0);
  JN_.resize(kSmallTask, std::min(dof, kSmallTask));
  for (Coordinates* c : {&coords_, &work_coords_}) {
    c->general.assign(static_cast<std::size_t>(dof), 0);
    c->zeroed.assign(static_cast<std::size_t>(dof), 0);
  }
}

void RecursiveSolver::setColumnScales(const Eigen::Ref<const Eigen::VectorXd>& scales) {
  if (scales.size() != dof_) {
    throw ShapeError("column scales: expected shape (" + std::to_string(dof_) + ",), received (" +
                     std::to_string(scales.size()) + ",)");
  }
  if (!scales.allFinite() || (scales.array() < 0).any()) {
    throw InvalidArgument("column scales must be finite and >= 0");
  }
  setColumnScalesUnchecked(scales);
}

void RecursiveSolver::setColumnScalesUnchecked(const Eigen::Ref<const Eigen::VectorXd>& scales) noexcept {
  scales_ = scales;
  scaled_ = true;
}

void RecursiveSolver::setOptions(const SolverOptions& options) {
  checkOptions(options);
  options_ = options;
}

namespace {
constexpr int kLd = 8;  // leading dimension of the small fixed buffers (kSmallTask)

// A row of Jbar whose norm is at most this fraction of its norm in J has been annihilated by the
// levels above (zero up to the accuracy of the basis Q, whose columns are orthonormal to about
// eps * kMaxCertifiedCondition2 on the fast path and eps n on the SVD path).
constexpr double kAnnihilated = 1e-9;

// Finite check of a whole matrix at the cost of a sum: a finite sum means finite entries
// (a NaN or an infinity would propagate); only an overflowing sum needs the entry-wise check.
template <typename Derived>
bool allFiniteFast(const Eigen::DenseBase<Derived>& a) {
  return std::isfinite(a.sum()) || a.allFinite();
}

// The small kernels below are plain loops with the task's row count M as a template parameter,
// so that every loop over rows is unrolled and its values stay in registers; for these sizes
// (M <= 8 rows, n unknowns) they beat Eigen's general products, whose dispatch and packing cost
// more than the arithmetic. Matrices are column-major: Jbar (M x n, leading dimension M), the
// Gram matrix and the factor (leading dimension kLd).

// One small level (M <= kSmallTask rows) up to the certificate of the Cholesky path.
struct SmallLevel {
  // in
  Eigen::Index n;          // unknowns
  int m;                   // rows
  const double* J;         // M x n task Jacobian
  const double* Q;         // n x k orthonormal directions used above
  int k;
  const int* general;      // the general columns of Q (n_general of them) ...
  int n_general;
  const char* zeroed;      // ... and the coordinate directions: zeroed[c] for +-e_c in Q
  double activation;
  const double* xdot;      // M
  double stop;             // a row is left out when its squared norm is at most stop and ...
  double annihilated2;     // ... at most annihilated2 times its squared norm in J
  double tol2, lambda2, max_cond2;
  // out
  double* zeta;            // n, updated when the Cholesky path succeeds
  double* Jbar;            // M x n: J (I - Q Q^T)
  double* JQ;              // M x k scratch
  double* residual;        // M: a xdot - J zeta
  double* G;               // M x M Gram matrix of Jbar (leading dimension kLd)
  double* Q_out;           // the basis buffer (n x n), whose columns k.. are free
  bool basis_formed;       // the kernel has written this level's directions there
  double norm2[kLd];       // squared row norms of J
  double* factor;          // r x r Cholesky factor of the kept rows (leading dimension kLd)
  double* dinv;            // 1 / factor(i, i)
  int* kept;               // the rows kept, in order (r of them)
  int rank;
  double min_sv;
};

// Step "project", with the Gram matrix: Jbar = J - (J Q) Q^T, the residual a xdot - J zeta and
// G = Jbar Jbar^T (full, symmetric); returns the number of rows kept. A row is left out when
// the levels above have annihilated it (kAnnihilated) and it is below tolerance / 1000, so that
// it can never carry a singular value near the tolerance and leaving it out changes the result
// by rounding only.
template <int M>
int prepareSmallLevel(SmallLevel& s) {
  const Eigen::Index n = s.n;
  const double* __restrict J = s.J;
  const double* __restrict Q = s.Q;
  const int* __restrict general = s.general;
  const char* __restrict zeroed = s.zeroed;
  const int ng = s.n_general;
  double* __restrict JQ = s.JQ;
  double* __restrict Jbar = s.Jbar;
  double res[M];
  for (int i = 0; i < M; ++i) res[i] = s.activation * s.xdot[i];
  for (Eigen::Index t = 0; t < n; ++t) {
    const double z = s.zeta[t];
    for (int i = 0; i < M; ++i) res[i] -= J[t * M + i] * z;
  }
  for (int i = 0; i < M; ++i) s.residual[i] = res[i];
  for (int j = 0; j < ng; ++j) {  // JQ = J Q over the general columns
    const double* q = Q + general[j] * n;
    double c[M] = {};
    for (Eigen::Index t = 0; t < n; ++t) {
      for (int i = 0; i < M; ++i) c[i] += J[t * M + i] * q[t];
    }
    for (int i = 0; i < M; ++i) JQ[j * M + i] = c[i];
  }
  double g[M][M] = {};  // lower triangle
  for (Eigen::Index t = 0; t < n; ++t) {
    double x[M];
    if (zeroed[t]) {  // +-e_t is in Q: the projection removes column t entirely (nothing to add to G)
      for (int i = 0; i < M; ++i) Jbar[t * M + i] = 0.0;
      continue;
    }
    for (int i = 0; i < M; ++i) x[i] = J[t * M + i];
    for (int j = 0; j < ng; ++j) {
      const double f = Q[general[j] * n + t];
      for (int i = 0; i < M; ++i) x[i] -= JQ[j * M + i] * f;
    }
    for (int i = 0; i < M; ++i) {
      Jbar[t * M + i] = x[i];
      for (int j = 0; j <= i; ++j) g[i][j] += x[i] * x[j];
    }
  }
  // Squared row norms of J, what "annihilated" is relative to: needed here only for rows below
  // the absolute threshold (rows above it are kept anyway); the pivoted factorisation, which
  // needs them all, completes them.
  for (int i = 0; i < M; ++i) {
    double a = 0.0;
    if (!(g[i][i] > s.stop)) {
      for (Eigen::Index t = 0; t < n; ++t) a += J[t * M + i] * J[t * M + i];
    }
    s.norm2[i] = a;
  }
  int r = 0;
  for (int i = 0; i < M; ++i) {
    for (int j = 0; j <= i; ++j) s.G[j * kLd + i] = s.G[i * kLd + j] = g[i][j];
    if (g[i][i] > s.stop || g[i][i] > s.annihilated2 * s.norm2[i]) s.kept[r++] = i;
  }
  return r;
}

// Steps "factor", "decide the rank" and "update zeta" of the fast path on the R kept rows:
// pivoted Cholesky G_kept = Pi L L^T Pi^T (largest remaining pivot first). It stops when every
// row left may be dependent on the r rows selected (its Schur pivot, the squared distance of the
// row from their span, is below the annihilation thresholds or the Gram matrix's rounding), so
// that Jbar = M B + E with B = L11^-1 Jbar_selected (orthonormal rows) and M = [L11; C]. Since
// the Gram matrix cannot resolve E below sqrt(eps) ||J||, E is then measured on Jbar itself
// (E_i = Jbar_i - C_i B) and must be zero up to the rounding of the projection (kAnnihilated). The
// truncated SVD then keeps r singular values, those of M, and pinv(Jbar) = B^T pinv(M), with
// pinv(M) = (M^T M + lambda^2 I)^-1 M^T (lambda = 0 and no dependent rows: L11^-1). Returns
// false (exact path) when the certificate cannot prove that this gives the SVD's numbers.
// Returns 1 (done), 0 (exact path) or, without pivoting, -1 when a pivot is small and the
// pivoted factorisation should decide.
template <int R, bool Pivot>
int factorSmallLevel(SmallLevel& s) {
  const Eigen::Index n = s.n;
  const int m = s.m;
  int kept[R];
  for (int i = 0; i < R; ++i) kept[i] = s.kept[i];
  double A[R][R];  // G_kept (full), then its Schur complements
  double trace = 0.0;
  for (int i = 0; i < R; ++i) {
    for (int j = 0; j < R; ++j) A[i][j] = s.G[kept[j] * kLd + kept[i]];
    trace += A[i][i];
  }
  if constexpr (Pivot) {  // the dependency tests need every kept row's norm in J
    for (int i = 0; i < R; ++i) {
      double a = 0.0;
      for (Eigen::Index t = 0; t < n; ++t) a += s.J[t * m + kept[i]] * s.J[t * m + kept[i]];
      s.norm2[kept[i]] = a;
    }
  }
  int p[R];  // pivot order: p[0..r) selected, p[r..R) dependent
  for (int i = 0; i < R; ++i) p[i] = i;
  double L[R][R] = {};  // L[a][c]: row a of the factor in pivot order
  const double gram_rounding =
      (static_cast<double>(n) + 4.0 * R + 4.0) * std::numeric_limits<double>::epsilon() * trace;
  int r = 0;
  for (; r < R; ++r) {
    if constexpr (Pivot) {
      int best = r;
      bool dependent = true;
      for (int i = r; i < R; ++i) {
        const double d = A[p[i]][p[i]];
        if (d > A[p[best]][p[best]]) best = i;
        const bool small = d <= s.stop && d <= s.annihilated2 * s.norm2[kept[p[i]]];
        if (!small && d > gram_rounding) dependent = false;  // E is checked on Jbar below
      }
      if (dependent) break;
      if (!(A[p[best]][p[best]] > s.stop)) return 0;  // nearly, but not exactly, dependent rows
      std::swap(p[r], p[best]);
      for (int c = 0; c < r; ++c) std::swap(L[r][c], L[best][c]);  // L is stored in pivot order
    } else if (!(A[r][r] > 1e-6 * trace)) {
      return -1;  // a small pivot: dependent rows, perhaps; the pivoted factorisation decides
    }
    const double d = A[p[r]][p[r]];
    const double sq = std::sqrt(d), inv = 1.0 / sq;
    L[r][r] = sq;
    for (int i = r + 1; i < R; ++i) L[i][r] = A[p[i]][p[r]] * inv;
    for (int i = r + 1; i < R; ++i) {
      for (int j = r + 1; j <= i; ++j) A[p[i]][p[j]] = A[p[j]][p[i]] = A[p[i]][p[j]] - L[i][r] * L[j][r];
    }
  }
  if (r == 0 || r > static_cast<int>(n) - s.k) return 0;
  // Li = L11^-1 (lower).
  double Li[R][R] = {};
  for (int j = 0; j < r; ++j) {
    Li[j][j] = 1.0 / L[j][j];
    for (int i = j + 1; i < r; ++i) {
      double sum = 0.0;
      for (int c = j; c < i; ++c) sum += L[i][c] * Li[c][j];
      Li[i][j] = -sum / L[i][i];
    }
  }
  // Certificate ("decide the rank"). Kept: sigma_r(Jbar) >= sigma_min(L11) - ||E||, with
  // sigma_min(L11)^2 >= 1 / ||L11^-1||_F^2 - rounding (the rounding of the Gram matrix and of its
  // factorisation is at most (n + 4R + 4) eps tr(G_kept)) and ||E|| <= drop = tolerance / 1000:
  // must exceed the tolerance. Left out: sigma_(r+1) <= ||E|| < tolerance. Accuracy:
  // tr(G) ||L11^-1||_F^2 >= cond(M)^2 bounds what squaring the condition number costs.
  double frob2 = 0.0;
  for (int i = 0; i < r; ++i) {
    for (int j = 0; j <= i; ++j) frob2 += Li[i][j] * Li[i][j];
  }
  const double bound = 1.0 / frob2;
  const double need = std::sqrt(s.tol2) + std::sqrt(s.stop * m);
  if (!(bound * (1.0 - 1e-12) - gram_rounding > need * need) || !(trace * frob2 <= s.max_cond2)) return 0;

  if (r < R) {
    // Dependent rows: B^T (n x r) into the next columns of Q (free: r <= n - k), then E_i.
    double* BT = s.Q_out + s.k * n;
    for (int a = 0; a < r; ++a) {
      const int row = kept[p[a]];
      for (Eigen::Index t = 0; t < n; ++t) {
        double v = s.Jbar[t * m + row];
        for (int b = 0; b < a; ++b) v -= L[a][b] * BT[b * n + t];
        BT[a * n + t] = v * Li[a][a];
      }
    }
    for (int i = r; i < R; ++i) {
      const int row = kept[p[i]];
      double e2 = 0.0;
      for (Eigen::Index t = 0; t < n; ++t) {
        double v = s.Jbar[t * m + row];
        for (int a = 0; a < r; ++a) v -= L[i][a] * BT[a * n + t];
        e2 += v * v;
      }
      if (!(e2 <= s.annihilated2 * s.norm2[row]) || !(e2 <= s.stop)) return 0;
    }
    s.basis_formed = true;
  }

  double rp[R], w[R];  // zeta += Jbar_selected^T w
  for (int a = 0; a < R; ++a) rp[a] = s.residual[kept[p[a]]];
  if (r == R && s.lambda2 == 0.0) {
    // w = L11^-T L11^-1 rp.
    double u[R];
    for (int i = 0; i < r; ++i) {
      double sum = 0.0;
      for (int c = 0; c <= i; ++c) sum += Li[i][c] * rp[c];
      u[i] = sum;
    }
    for (int c = 0; c < r; ++c) {
      double sum = 0.0;
      for (int i = c; i < r; ++i) sum += Li[i][c] * u[i];
      w[c] = sum;
    }
  } else {
    // y = (M^T M + lambda^2 I)^-1 M^T rp with M = L[0..R)[0..r) (the rows of C below L11), w = L11^-T y.
    double N[R][R], y[R];
    for (int a = 0; a < r; ++a) {
      double rhs = 0.0;
      for (int i = a; i < R; ++i) rhs += L[i][a] * rp[i];
      y[a] = rhs;
      for (int b = 0; b <= a; ++b) {
        double sum = 0.0;
        for (int i = a; i < R; ++i) sum += L[i][a] * L[i][b];
        N[a][b] = sum + (a == b ? s.lambda2 : 0.0);
      }
    }
    for (int c = 0; c < r; ++c) {  // Cholesky of N (lower), in place
      double dd = N[c][c];
      for (int j = 0; j < c; ++j) dd -= N[c][j] * N[c][j];
      if (!(dd > 0.0)) return 0;
      N[c][c] = std::sqrt(dd);
      for (int i = c + 1; i < r; ++i) {
        double sum = N[i][c];
        for (int j = 0; j < c; ++j) sum -= N[i][j] * N[c][j];
        N[i][c] = sum / N[c][c];
      }
    }
    for (int i = 0; i < r; ++i) {
      double sum = y[i];
      for (int c = 0; c < i; ++c) sum -= N[i][c] * y[c];
      y[i] = sum / N[i][i];
    }
    for (int i = r - 1; i >= 0; --i) {
      double sum = y[i];
      for (int c = i + 1; c < r; ++c) sum -= N[c][i] * y[c];
      y[i] = sum / N[i][i];
    }
    for (int c = 0; c < r; ++c) {
      double sum = 0.0;
      for (int i = c; i < r; ++i) sum += Li[i][c] * y[i];
      w[c] = sum;
    }
  }
  for (Eigen::Index t = 0; t < n; ++t) {
    double sum = 0.0;
    for (int a = 0; a < r; ++a) sum += w[a] * s.Jbar[t * m + kept[p[a]]];
    s.zeta[t] += sum;
  }
  for (int c = 0; c < r; ++c) {  // what formBasis needs: L11, 1 / L11(c, c) and the selected rows
    s.kept[c] = kept[p[c]];
    s.dinv[c] = Li[c][c];
    for (int i = c; i < r; ++i) s.factor[c * kLd + i] = L[i][c];
  }
  s.rank = r;
  s.min_sv = std::sqrt(bound);
  return 1;
}
template <int R>
bool choleskySmallLevel(SmallLevel& s) {
  // More rows than directions left: they must be dependent, straight to the pivoted factorisation.
  if (R > static_cast<int>(s.n) - s.k) return factorSmallLevel<R, true>(s) == 1;
  const int done = factorSmallLevel<R, false>(s);  // the common case: rows independent, in order
  return done >= 0 ? done == 1 : factorSmallLevel<R, true>(s) == 1;
}
}  // namespace

void RecursiveSolver::report(std::size_t levels) {
  for (std::size_t i = 0; i < levels; ++i) reported_[i] = {levels_[i].rank, levels_[i].min_sv, levels_[i].method};
}

void RecursiveSolver::appendGeneral(int from, int to, Coordinates& coords) {
  for (int j = from; j < to; ++j) coords.general[static_cast<std::size_t>(coords.n_general++)] = j;
}

void RecursiveSolver::classify(const Eigen::MatrixXd& Q, int from, int to, Coordinates& coords) {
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

void RecursiveSolver::formBasis(const Level& L, double* BT) {
  // B^T = Jbar_kept^T L11^-T, column by column (forward substitution over the kept rows).
  const Eigen::Index n = L.Jbar.cols(), m = L.m;
  const double* Jbar = L.Jbar.data();
  const double* A = L.factor.data();  // leading dimension kLd
  for (int a = 0; a < L.rank; ++a) {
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

void RecursiveSolver::solveOneRow(Level& L, const Eigen::MatrixXd& J, double activation,
                                  const Eigen::VectorXd& xdot, Recursion r, bool need_basis) {
  // A one-row level (a joint limit, a one-row obstacle): Jbar is a row vector, whose norm is its
  // only singular value, computed directly (no Gram matrix, so no squared condition number).
  const Eigen::Index n = J.cols();
  const double* j = J.data();
  const double* z = r.zeta.data();
  const double* Q = r.Q.data();
  double* jq = L.JQ.data();
  double* x = L.Jbar.data();
  double res = activation * xdot[0];
  for (Eigen::Index t = 0; t < n; ++t) res -= j[t] * z[t];
  L.residual[0] = res;
  const int ng = r.coords.n_general;
  const int* general = r.coords.general.data();
  for (int g = 0; g < ng; ++g) {  // J Q over the general columns
    const double* q = Q + general[g] * n;
    double sum = 0.0;
    for (Eigen::Index t = 0; t < n; ++t) sum += j[t] * q[t];
    jq[g] = sum;
  }
  double g2 = 0.0;
  for (Eigen::Index t = 0; t < n; ++t) {
    double v = 0.0;
    if (!r.coords.zeroed[static_cast<std::size_t>(t)]) {
      v = j[t];
      for (int g = 0; g < ng; ++g) v -= jq[g] * Q[general[g] * n + t];
    }
    x[t] = v;
    g2 += v * v;
  }
  L.method = LevelMethod::Cholesky;
  const double sigma = std::sqrt(g2);
  // Decide the rank: sigma > tolerance (and a direction left); otherwise the truncated SVD keeps
  // nothing of this level, annihilated by the levels above or not.
  if (!(sigma > options_.tolerance) || r.k >= n) return;
  const double lambda2 = options_.damping * options_.damping;
  const double w = res / (g2 + lambda2);  // pinv(x) res = x^T res / |x|^2, damped: / (|x|^2 + lambda^2)
  double* zo = r.zeta.data();
  for (Eigen::Index t = 0; t < n; ++t) zo[t] += w * x[t];
  L.rank = 1;
  L.min_sv = sigma;
  L.perm[0] = 0;  // what formBasis needs, should the basis be completed later
  L.factor(0, 0) = sigma;
  L.dinv[0] = 1.0 / sigma;
  if (need_basis) {
    double* out = r.Q.data() + r.k * n;
    const double inv = 1.0 / sigma;
    for (Eigen::Index t = 0; t < n; ++t) out[t] = x[t] * inv;
    classify(r.Q, r.k, r.k + 1, r.coords);
    r.k += 1;
  }
}

bool RecursiveSolver::solveCertified(Level& L, const Eigen::MatrixXd& J, double activation,
                                     const Eigen::VectorXd& xdot, Recursion r, bool need_basis) {
  if (L.m == 1) {
    solveOneRow(L, J, activation, xdot, r, need_basis);
    return true;
  }
  const double tol = options_.tolerance;
  const double drop = 1e-3 * tol;
  SmallLevel s;
  s.n = J.cols();
  s.m = L.m;
  s.J = J.data();
  s.Q = r.Q.data();
  s.k = r.k;
  s.general = r.coords.general.data();
  s.n_general = r.coords.n_general;
  s.zeroed = r.coords.zeroed.data();
  s.activation = activation;
  s.xdot = xdot.data();
  s.stop = drop * drop / L.m;  // then the dropped rows' squared norms sum to <= drop^2
  s.annihilated2 = kAnnihilated * kAnnihilated;
  s.tol2 = tol * tol;
  s.lambda2 = options_.damping * options_.damping;
  s.max_cond2 = kMaxCertifiedCondition2;
  s.zeta = r.zeta.data();
  s.Jbar = L.Jbar.data();
  s.JQ = L.JQ.data();
  s.residual = L.residual.data();
  s.factor = L.factor.data();
  s.G = L.gram.data();
  s.Q_out = r.Q.data();
  s.basis_formed = false;
  s.dinv = L.dinv.data();
  s.kept = L.perm.data();
  s.rank = 0;
  s.min_sv = 0.0;
  static constexpr int (*kPrepare[kSmallTask + 1])(SmallLevel&) = {
      nullptr,              prepareSmallLevel<1>, prepareSmallLevel<2>, prepareSmallLevel<3>, prepareSmallLevel<4>,
      prepareSmallLevel<5>, prepareSmallLevel<6>, prepareSmallLevel<7>, prepareSmallLevel<8>};
  static constexpr bool (*kCholesky[kSmallTask + 1])(SmallLevel&) = {
      nullptr,               choleskySmallLevel<1>, choleskySmallLevel<2>, choleskySmallLevel<3>,
      choleskySmallLevel<4>, choleskySmallLevel<5>, choleskySmallLevel<6>, choleskySmallLevel<7>,
      choleskySmallLevel<8>};
  const int kept = kPrepare[L.m](s);
  if (kept > 0 && !kCholesky[kept](s)) return false;
  // Certified: either every row was annihilated by the levels above (rank 0, nothing to do) or
  // the kept rows have the certified rank and zeta has been updated.
  L.rank = s.rank;
  L.min_sv = s.min_sv;
  L.method = LevelMethod::Cholesky;
  if (need_basis && L.rank > 0) {
    if (!s.basis_formed) formBasis(L, r.Q.data() + r.k * r.Q.rows());
    appendGeneral(r.k, r.k + L.rank, r.coords);
    r.k += L.rank;  // P_i = P_(i-1) - B^T B: the new directions are now part of Q
  }
  return true;
}

void RecursiveSolver::project(Level& L, const Eigen::MatrixXd& J, double activation, const Eigen::VectorXd& xdot,
                              Recursion r) {
  // residual = a_i xdot_i - J_i zeta_{i-1};  Jbar = J - (J Q) Q^T  (lazy products: no allocation)
  L.residual = activation * xdot;
  L.residual.noalias() -= J.lazyProduct(r.zeta);
  L.Jbar = J;
  if (r.k > 0) {
    L.JQ.leftCols(r.k).noalias() = J.lazyProduct(r.Q.leftCols(r.k));
    L.Jbar.noalias() -= L.JQ.leftCols(r.k).lazyProduct(r.Q.leftCols(r.k).transpose());
  }
}

bool RecursiveSolver::solveByEigen(Level& L, Recursion r) {
  // Rank deficient (dependent rows): Jbar = U S V^T from G = U S^2 U^T, V_r = Jbar^T U_r S_r^-1,
  // used only when the rank decision and the kept directions are certified (see the header).
  const Eigen::Index m = L.m, n = L.Jbar.cols();
  const double tol2 = options_.tolerance * options_.tolerance;
  const double lambda2 = options_.damping * options_.damping;
  const double trace = L.gram.diagonal().head(m).sum();
  const double rounding = (static_cast<double>(n) + 8.0 * m + 4.0) * std::numeric_limits<double>::epsilon() * trace;
  L.eig.compute(L.gram.topLeftCorner(m, m));
  if (L.eig.info() != Eigen::Success) return false;
  const auto& ev = L.eig.eigenvalues();  // ascending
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
  if (rank > 0 && !(trace <= kMaxCertifiedCondition2 * (ev[m - rank] - std::max(next, 0.0)))) return false;
  L.method = LevelMethod::Eigen;
  L.rank = rank;
  const auto& U = L.eig.eigenvectors();
  L.JtU.noalias() = L.Jbar.transpose().lazyProduct(U);
  L.w.head(m).noalias() = U.transpose() * L.residual;
  for (Eigen::Index j = 0; j < m; ++j) {
    const double s2 = ev[j];
    const bool kept = j >= m - rank;
    // zeta += V_j f(s_j) w_j with V_j = JtU_j / s_j: the factor on JtU_j is f(s_j) / s_j.
    L.w[j] = kept ? L.w[j] / (s2 + lambda2) : 0.0;
  }
  r.zeta.noalias() += L.JtU.lazyProduct(L.w.head(m));
  L.min_sv = rank > 0 ? std::sqrt(ev[m - rank]) : 0.0;
  for (int j = 0; j < rank; ++j) {  // Q gains V_r = JtU_r S_r^-1 (the kept columns are the last `rank`)
    const Eigen::Index c = m - 1 - j;
    r.Q.col(r.k + j) = L.JtU.col(c) / std::sqrt(ev[c]);
  }
  appendGeneral(r.k, r.k + rank, r.coords);
  r.k += rank;
  return true;
}

void RecursiveSolver::solveInComplement(Level& L, const Eigen::MatrixXd& J, Recursion r) {
  // Fewer directions left (d = n - k) than rows: Jbar = J P = J N N^T with N an orthonormal basis
  // of the directions left, so the SVD of the m x d matrix J N gives Jbar's singular values and,
  // through V = N V_(J N), its right singular vectors; Jbar's row count no longer matters.
  // N lives on the free coordinates F (those no joint selection above has zeroed; the general
  // columns G of Q vanish on the zeroed ones, as the fast path also uses): N_F spans the
  // complement of G_F in R^|F|, the last d columns of H = H_0 ... H_(g-1) in G_F = H R.
  L.method = LevelMethod::Svd;
  const Eigen::Index n = L.Jbar.cols(), m = L.m, d = n - r.k;
  int f = 0;
  for (Eigen::Index c = 0; c < n; ++c) {
    if (!r.coords.zeroed[static_cast<std::size_t>(c)]) free_[static_cast<std::size_t>(f++)] = static_cast<int>(c);
  }
  const int g = r.coords.n_general;
  if (f - g != d) {  // the basis is not split as expected: take Jbar's own SVD
    solveBySvd(L, r);
    return;
  }
  // G_F (f x g, column-major, leading dimension n) and its Householder QR, reflectors in place:
  // H_j = I - tau_j v_j v_j^T on rows j..f, v_j = (1, A[j+1..f, j]).
  double* A = qr_.data();
  const double* Q = r.Q.data();
  for (int a = 0; a < g; ++a) {
    const double* q = Q + r.coords.general[static_cast<std::size_t>(a)] * n;
    for (int i = 0; i < f; ++i) A[a * n + i] = q[free_[static_cast<std::size_t>(i)]];
  }
  double* tau = tau_.data();
  for (int j = 0; j < g; ++j) {
    double* x = A + j * n;
    double tail = 0.0;
    for (int i = j + 1; i < f; ++i) tail += x[i] * x[i];
    const double alpha = x[j];
    const double norm = std::sqrt(alpha * alpha + tail);
    if (norm == 0.0) {
      tau[j] = 0.0;
      continue;
    }
    const double beta = alpha >= 0.0 ? -norm : norm;  // x -> beta e_j, v = x - beta e_j scaled to v_j = 1
    const double v0 = alpha - beta;
    for (int i = j + 1; i < f; ++i) x[i] /= v0;
    tau[j] = (beta - alpha) / beta;
    x[j] = beta;
    for (int c = j + 1; c < g; ++c) {  // apply H_j to the later columns
      double* y = A + c * n;
      double w = y[j];
      for (int i = j + 1; i < f; ++i) w += x[i] * y[i];
      w *= tau[j];
      y[j] -= w;
      for (int i = j + 1; i < f; ++i) y[i] -= w * x[i];
    }
  }
  // N_F = H_0 ... H_(g-1) [e_g .. e_(f-1)], applied from the last reflector back.
  double* N = complement_.data();  // f x d, leading dimension n
  for (Eigen::Index c = 0; c < d; ++c) {
    double* y = N + c * n;
    for (int i = 0; i < f; ++i) y[i] = 0.0;
    y[g + c] = 1.0;
    for (int j = g - 1; j >= 0; --j) {
      const double* v = A + j * n;
      double w = y[j];
      for (int i = j + 1; i < f; ++i) w += v[i] * y[i];
      w *= tau[j];
      y[j] -= w;
      for (int i = j + 1; i < f; ++i) y[i] -= w * v[i];
    }
  }
  // J N = J_F N_F (m x d), and its SVD.
  JN_.resize(m, d);
  const double* Jd = J.data();
  for (Eigen::Index c = 0; c < d; ++c) {
    const double* y = N + c * n;
    for (Eigen::Index i = 0; i < m; ++i) {
      double v = 0.0;
      for (int t = 0; t < f; ++t) v += Jd[free_[static_cast<std::size_t>(t)] * m + i] * y[t];
      JN_(i, c) = v;
    }
  }
  // One-sided Jacobi SVD of J N: rotate pairs of its columns (and of V = I) until every pair is
  // orthogonal to rounding; then the column norms are the singular values, V the right singular
  // vectors, and the normalised columns U. Accurate to eps ||J N|| like any Jacobi SVD, and
  // bounded: at most kJacobiSweeps sweeps of d (d - 1) / 2 rotations.
  JV_.resize(d, d);
  JV_.setIdentity();
  const double eps = static_cast<double>(m) * std::numeric_limits<double>::epsilon();
  for (int sweep = 0; sweep < kJacobiSweeps; ++sweep) {
    bool rotated = false;
    for (Eigen::Index p = 0; p + 1 < d; ++p) {
      for (Eigen::Index q = p + 1; q < d; ++q) {
        const double alpha = JN_.col(p).squaredNorm(), beta = JN_.col(q).squaredNorm();
        const double gamma = JN_.col(p).dot(JN_.col(q));
        if (!(std::abs(gamma) > eps * std::sqrt(alpha * beta))) continue;
        rotated = true;
        const double zeta = (beta - alpha) / (2.0 * gamma);
        const double t = std::abs(zeta) > 1e150 ? 0.5 / zeta
                                                : std::copysign(1.0, zeta) / (std::abs(zeta) + std::sqrt(1.0 + zeta * zeta));
        const double c = 1.0 / std::sqrt(1.0 + t * t), sn = c * t;
        for (Eigen::Index i = 0; i < m; ++i) {
          const double bp = JN_(i, p), bq = JN_(i, q);
          JN_(i, p) = c * bp - sn * bq;
          JN_(i, q) = sn * bp + c * bq;
        }
        for (Eigen::Index i = 0; i < d; ++i) {
          const double vp = JV_(i, p), vq = JV_(i, q);
          JV_(i, p) = c * vp - sn * vq;
          JV_(i, q) = sn * vp + c * vq;
        }
      }
    }
    if (!rotated) break;
  }
  // Singular values in decreasing order (d <= 7: a selection sort of the column indices).
  std::array<int, kSmallTask> order{};
  std::array<double, kSmallTask> sv{};
  for (Eigen::Index c = 0; c < d; ++c) {
    order[static_cast<std::size_t>(c)] = static_cast<int>(c);
    sv[static_cast<std::size_t>(c)] = JN_.col(c).norm();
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
  for (Eigen::Index j = 0; j < d; ++j) {
    const double sj = sv[static_cast<std::size_t>(order[static_cast<std::size_t>(j)])];
    if (!(sj > options_.tolerance)) break;
    ++L.rank;
    L.min_sv = sj;
  }
  const Eigen::Index rank = L.rank;
  const double lambda2 = options_.damping * options_.damping;
  for (Eigen::Index j = 0; j < rank; ++j) {
    // U_j^T residual / s_j = (J N)_j^T residual / s_j^2 (column j of the rotated J N is s_j U_j).
    const int col = order[static_cast<std::size_t>(j)];
    const double sj = sv[static_cast<std::size_t>(col)];
    const double ur = JN_.col(col).dot(L.residual) / sj;
    L.w[j] = ur * (lambda2 > 0.0 ? sj / (sj * sj + lambda2) : 1.0 / sj);
  }
  // Q gains the directions N V_r (zero on the zeroed coordinates), and zeta += N V_r w.
  double* z = r.zeta.data();
  for (Eigen::Index j = 0; j < rank; ++j) {
    double* out = r.Q.data() + (r.k + j) * n;
    for (Eigen::Index t = 0; t < n; ++t) out[t] = 0.0;
    for (int t = 0; t < f; ++t) {
      double v = 0.0;
      for (Eigen::Index c = 0; c < d; ++c) v += N[c * n + t] * JV_(c, order[static_cast<std::size_t>(j)]);
      out[free_[static_cast<std::size_t>(t)]] = v;
      z[free_[static_cast<std::size_t>(t)]] += v * L.w[j];
    }
  }
  appendGeneral(r.k, r.k + static_cast<int>(rank), r.coords);
  r.k += static_cast<int>(rank);
}

void RecursiveSolver::solveBySvd(Level& L, Recursion r) {
  // The exact path: Jbar = U S V^T by Jacobi SVD of Jbar itself.
  L.method = LevelMethod::Svd;
  const Eigen::Index n = L.Jbar.cols();
  const double lambda2 = options_.damping * options_.damping;
  L.svd.compute(L.Jbar);
  const auto& s = L.svd.singularValues();  // descending
  const auto& U = L.svd.matrixU();
  const auto& V = L.svd.matrixV();
  // Decide the rank: singular values > tolerance, never more directions than are left.
  for (Eigen::Index j = 0; j < s.size(); ++j) {
    if (!(s[j] > options_.tolerance) || L.rank >= n - r.k) break;
    ++L.rank;
    L.min_sv = s[j];
  }
  // Update zeta: zeta_i = zeta_{i-1} + V_r f(S_r) U_r^T residual, f(s) = 1/s, or s/(s^2 + lambda^2).
  const Eigen::Index rank = L.rank;
  L.w.head(rank).noalias() = U.leftCols(rank).transpose() * L.residual;
  for (Eigen::Index j = 0; j < rank; ++j) {
    L.w[j] *= lambda2 > 0.0 ? s[j] / (s[j] * s[j] + lambda2) : 1.0 / s[j];
  }
  r.zeta.noalias() += V.leftCols(rank) * L.w.head(rank);
  // Extend the basis: P_i = P_(i-1) - V_r V_r^T.
  r.Q.middleCols(r.k, rank) = V.leftCols(rank);
  appendGeneral(r.k, r.k + L.rank, r.coords);
  r.k += L.rank;
}

void RecursiveSolver::solveLevel(Level& L, const TaskTerm& t, Recursion r, bool need_basis) {
  L.rank = 0;
  L.min_sv = 0.0;
  if (r.k >= dof_) {
    // The levels above used every direction: Jbar = J (I - Q Q^T) is zero up to rounding, and every
    // path caps the rank at n - k = 0 anyway. Nothing to factorise.
    L.method = LevelMethod::Cholesky;
    return;
  }
  const Eigen::MatrixXd& J = *termJacobian(L, t);
  const double activation = t.regularized ? (t.activation < 0 ? -1.0 : 1.0) : t.activation;
  if (L.small) {
    // The fast kernels project as they go; when no certificate holds, Jbar and the residual are
    // already formed for the exact path.
    if (solveCertified(L, J, activation, *t.xdot, r, need_basis)) return;
    if (L.m > dof_ - r.k) {  // more rows than directions left: exact and small, in the complement
      solveInComplement(L, J, r);
      return;
    }
    if (solveByEigen(L, r)) return;
  } else {
    project(L, J, activation, *t.xdot, r);
  }
  solveBySvd(L, r);
}

void RecursiveSolver::runLevels(const TaskTerm* terms, std::size_t from, Recursion r, bool snapshots) {
  deferred_ = -1;
  for (std::size_t i = from; i < levels_.size(); ++i) {
    Level& L = levels_[i];
    const TaskTerm& t = terms[i];
    L.rank = 0;
    L.min_sv = 0.0;
    L.method = LevelMethod::Skipped;
    if (snapshots && snap_[i]) {  // where a later configuration will start again
      Snapshot& sn = snapshots_[i];
      sn.zeta = r.zeta;
      sn.Q.leftCols(r.k) = r.Q.leftCols(r.k);
      sn.k = r.k;
      sn.coords.copyFrom(r.coords);
    }
    if (!isActive(t) || (inTransition(t) && !on_[i])) continue;  // the lecture's "task is omitted"
    // Nothing below the last active level reads its directions: they are formed only if
    // nullSpaceProjector() or usedDirections() asks for them.
    const bool defer = static_cast<int>(i) == last_active_;
    solveLevel(L, t, r, !defer);
    if (defer && L.method == LevelMethod::Cholesky && L.rank > 0) deferred_ = static_cast<int>(i);
    if (first_nonfinite_ < 0 && !std::isfinite(r.zeta.sum())) first_nonfinite_ = static_cast<int>(i);
  }
}

const Eigen::MatrixXd* RecursiveSolver::termJacobian(Level& L, const TaskTerm& t) {
  // With column scales the recursion runs on J D in xi; J D xi = J zeta keeps the residuals right.
  if (!scaled_) return t.J;
  L.Js.noalias() = *t.J * scales_.asDiagonal();
  return &L.Js;
}

void RecursiveSolver::appendDeferredBasis(const Level& L, Eigen::MatrixXd& Q, int& k, Coordinates& coords) {
  formBasis(L, Q.data() + k * Q.rows());
  if (L.m == 1) {
    classify(Q, k, k + L.rank, coords);
  } else {
    appendGeneral(k, k + L.rank, coords);
  }
  k += L.rank;
}

void RecursiveSolver::completeBasis() const {
  if (pending_level_ < 0) return;
  appendDeferredBasis(levels_[static_cast<std::size_t>(pending_level_)], Q_, k_, coords_);
  pending_level_ = -1;
}

const Eigen::MatrixXd& RecursiveSolver::nullSpaceProjector() const {
  completeBasis();
  P_.setIdentity();
  P_.noalias() -= Q_.leftCols(k_).lazyProduct(Q_.leftCols(k_).transpose());
  return P_;
}

void RecursiveSolver::solveBlended(const TaskTerm* terms, Eigen::Ref<Eigen::VectorXd> zeta) {
  // Continuous switching with t = transitions_ tasks in transition (see TaskTerm): the layer-cake
  // blend of t + 1 discrete configurations. order_[0..t) lists them by decreasing weight;
  // configuration j has order_[0..j) on, with coefficient w_(j) - w_(j+1) (w_(0) = 1, w_(t+1) = 0).
  // Configuration j differs from j - 1 only from the level of the task it adds down, so it starts
  // again there, from the state that the earlier runs saved at that level: the levels solved add
  // up to (levels below the first transition) + sum over the tasks in transition of the levels
  // from it down, whatever the order of the weights.
  const int t = transitions_;
  auto weight = [&](int j) { return j == 0 ? 1.0 : j > t ? 0.0 : terms[order_[static_cast<std::size_t>(j - 1)]].weight; };
  int dominant = 0;  // the configuration that rank(), method() and the projector describe
  for (int j = 1; j <= t; ++j) {
    if (weight(j) - weight(j + 1) > weight(dominant) - weight(dominant + 1)) dominant = j;
  }
  blend_.setZero();
  configurations_ = 0;
  int k = 0;
  // The configurations to run (coefficient > 0) and the level each starts again from: the
  // highest level of the tasks it adds to the configuration run before it.
  int runs = 0;
  std::size_t from = 0;
  for (int j = 0; j <= t; ++j) {
    if (j > 0) from = std::min(from, static_cast<std::size_t>(order_[static_cast<std::size_t>(j - 1)]));
    if (!(weight(j) - weight(j + 1) > 0.0)) continue;
    run_config_[static_cast<std::size_t>(runs)] = j;
    run_from_[static_cast<std::size_t>(runs)] = runs == 0 ? 0 : from;
    ++runs;
    from = levels_.size();
  }
  for (int a = 0; a < runs; ++a) {
    const int j = run_config_[static_cast<std::size_t>(a)];
    const double coefficient = weight(j) - weight(j + 1);
    from = run_from_[static_cast<std::size_t>(a)];
    for (int r = 0; r < t; ++r) on_[static_cast<std::size_t>(order_[static_cast<std::size_t>(r)])] = r < j;
    // Save the state only where a later run starts again and no run in between passes first
    // (a run passes every level from its start down): one snapshot per later run at most.
    std::fill(snap_.begin(), snap_.end(), 0);
    std::size_t passed = levels_.size();  // the highest start of the runs between
    for (int b = a + 1; b < runs; ++b) {
      const std::size_t level = run_from_[static_cast<std::size_t>(b)];
      if (level >= from && level < passed) snap_[level] = 1;
      passed = std::min(passed, level);
    }
    if (configurations_ == 0) {
      work_zeta_.setZero();
      work_coords_.clear();
      k = 0;
    } else {
      const Snapshot& sn = snapshots_[from];
      work_zeta_ = sn.zeta;
      work_Q_.leftCols(sn.k) = sn.Q.leftCols(sn.k);
      k = sn.k;
      work_coords_.copyFrom(sn.coords);
    }
    runLevels(terms, from, Recursion{work_zeta_, work_Q_, k, work_coords_}, true);
    blend_ += coefficient * work_zeta_;
    ++configurations_;
    from = levels_.size();
    if (j == dominant) {
      report(levels_.size());
      // Complete its basis now: later configurations reuse the level's buffers.
      if (deferred_ >= 0) appendDeferredBasis(levels_[static_cast<std::size_t>(deferred_)], work_Q_, k, work_coords_);
      Q_.leftCols(k) = work_Q_.leftCols(k);
      k_ = k;
      coords_.copyFrom(work_coords_);
    }
  }
  for (auto& o : on_) o = 1;
  zeta = blend_;
}

Status RecursiveSolver::solve(const TaskTerm* terms, Eigen::Ref<Eigen::VectorXd> zeta) noexcept {
  if (zeta.size() != dof_) return Status::InvalidInput;
  zeta.setZero();
  last_active_ = -1;
  first_nonfinite_ = -1;
  transitions_ = 0;
  configurations_ = 1;
  for (std::size_t i = 0; i < levels_.size(); ++i) {
    const TaskTerm& t = terms[i];
    if (!isActive(t)) continue;  // never read
    if (!t.J || !t.xdot || t.J->rows() != levels_[i].m || t.J->cols() != dof_ || t.xdot->size() != levels_[i].m ||
        !std::isfinite(t.activation) || !std::isfinite(t.weight) || (t.regularized && t.weight > 1.0) ||
        !allFiniteFast(*t.J) || !allFiniteFast(*t.xdot)) {
      std::fill(reported_.begin(), reported_.end(), LevelInfo{});  // nothing was solved
      return Status::InvalidInput;
    }
    last_active_ = static_cast<int>(i);
    if (inTransition(t)) {
      // Insertion by decreasing weight (stable: equal weights keep stack order).
      int j = transitions_++;
      while (j > 0 && terms[order_[static_cast<std::size_t>(j - 1)]].weight < t.weight) {
        order_[static_cast<std::size_t>(j)] = order_[static_cast<std::size_t>(j - 1)];
        --j;
      }
      order_[static_cast<std::size_t>(j)] = static_cast<int>(i);
    }
  }
  k_ = 0;
  coords_.clear();
  pending_level_ = -1;
  if (transitions_ == 0) {
    runLevels(terms, 0, Recursion{zeta, Q_, k_, coords_}, false);
    pending_level_ = deferred_;
    report(levels_.size());
  } else {
    solveBlended(terms, zeta);
  }
  bool rank_deficient = false;
  for (std::size_t i = 0; i < levels_.size(); ++i) {
    const LevelInfo& info = reported_[i];
    rank_deficient = rank_deficient || (info.method != LevelMethod::Skipped && info.rank < std::min(levels_[i].m, dof_));
  }
  if (scaled_) zeta.array() *= scales_.array();  // zeta = D xi
  if (!allFiniteFast(zeta)) {
    zeta.setZero();
    if (first_nonfinite_ < 0) first_nonfinite_ = last_active_;
    return Status::NonFiniteResult;
  }
  return rank_deficient ? Status::RankDeficient : Status::Ok;
}

}  // namespace kinstack
