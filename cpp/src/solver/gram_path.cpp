// The Gram paths of the recursive solver (lecture 4, section 1.4; see recursive_solver.hpp): a
// one-row level, whose only singular value is its norm, and levels of up to kSmallTask rows
// factored through the Gram matrix of their kept rows, G = L L^T, where a rounding-aware
// certificate proves that this gives the truncated SVD's rank and numbers. Each returns the
// level's factor (LevelFactor) with Y given through the rows of Jbar: Y = Jbar_kept^T L11^-T.
#include <algorithm>
#include <cmath>
#include <limits>

#include "kinstack/recursive_solver.hpp"

namespace kinstack {

namespace {
using solver_detail::kMaxCertifiedCondition2;
using solver_detail::kSmallTask;
constexpr int kLd = kSmallTask;  // leading dimension of the small fixed buffers

// A row of Jbar whose norm is at most this fraction of its norm in J has been annihilated by the
// levels above (zero up to the accuracy of the basis Q, whose columns are orthonormal to about
// eps * kMaxCertifiedCondition2 on the Gram paths and eps n on the SVD path).
constexpr double kAnnihilated = 1e-9;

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
  const double* zeta;      // n: zeta of the levels above (the residual's)
  double* Jbar;            // M x n: J (I - Q Q^T)
  double* JQ;              // M x k scratch
  double* residual;        // M: a xdot - J zeta
  double* G;               // M x M Gram matrix of Jbar (leading dimension kLd)
  double* Q_out;           // the basis buffer (n x n), whose columns k.. are free
  bool basis_formed;       // the kernel has written this level's directions there
  double norm2[kLd];       // squared row norms of J
  double* factor;          // r x r Cholesky factor of the kept rows (leading dimension kLd)
  double* dinv;            // 1 / factor(i, i)
  int* kept;               // the rows kept, in order; after the factorisation, the r selected ones
  int rank;
  double min_sv;
  double* coef;            // zeta += Jbar_selected^T coef (pinv(Jbar) residual through the rows)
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

// The factorisation of the R kept rows, step by step (factorSmallLevel runs them): pivoted
// Cholesky G_kept = Pi L L^T Pi^T (largest remaining pivot first), stopping when every row left
// may be dependent on the r selected, so that Jbar = M B + E with B = L11^-1 Jbar_selected
// (orthonormal rows) and M = [L11; C]; the certificate; E measured on Jbar itself; and
// w = pinv(M) residual, pinv(M) = (M^T M + lambda^2 I)^-1 M^T (L11^-1 when undamped and square).
template <int R>
struct GramFactor {
  int kept[R];
  int p[R];             // pivot order: p[0..r) selected, p[r..R) dependent
  double A[R][R];       // G_kept (full), then its Schur complements
  double L[R][R] = {};  // L[a][c]: row a of the factor in pivot order
  double Li[R][R] = {};  // L11^-1 (lower)
  double trace = 0.0, gram_rounding = 0.0, bound = 0.0;
  int r = 0;

  void load(SmallLevel& s, bool pivot) {
    const Eigen::Index n = s.n;
    const int m = s.m;
    for (int i = 0; i < R; ++i) kept[i] = s.kept[i];
    for (int i = 0; i < R; ++i) {
      for (int j = 0; j < R; ++j) A[i][j] = s.G[kept[j] * kLd + kept[i]];
      trace += A[i][i];
    }
    if (pivot) {  // the dependency tests need every kept row's norm in J
      for (int i = 0; i < R; ++i) {
        double a = 0.0;
        for (Eigen::Index t = 0; t < n; ++t) a += s.J[t * m + kept[i]] * s.J[t * m + kept[i]];
        s.norm2[kept[i]] = a;
      }
    }
    for (int i = 0; i < R; ++i) p[i] = i;
    gram_rounding = (static_cast<double>(n) + 4.0 * R + 4.0) * std::numeric_limits<double>::epsilon() * trace;
  }

  // Step "factor". Returns 1 (factored, r rows selected), 0 (nearly but not exactly dependent
  // rows: the exact path) or, without pivoting, -1 (a small pivot: the pivoted run decides).
  template <bool Pivot>
  int factor(const SmallLevel& s) {
    int selected = 0;  // (a local count: GCC tracks it better than the member)
    const int status = factorRows<Pivot>(s, selected);
    r = selected;
    return status;
  }

  template <bool Pivot>
  int factorRows(const SmallLevel& s, int& selected) {
    for (selected = 0; selected < R; ++selected) {
      if constexpr (Pivot) {
        int best = selected;
        bool dependent = true;
        for (int i = selected; i < R; ++i) {
          const double d = A[p[i]][p[i]];
          if (d > A[p[best]][p[best]]) best = i;
          const bool small = d <= s.stop && d <= s.annihilated2 * s.norm2[kept[p[i]]];
          if (!small && d > gram_rounding) dependent = false;  // E is checked on Jbar below
        }
        if (dependent) break;
        if (!(A[p[best]][p[best]] > s.stop)) return 0;
        std::swap(p[selected], p[best]);
        for (int c = 0; c < selected; ++c) std::swap(L[selected][c], L[best][c]);  // L is stored in pivot order
      } else if (!(A[selected][selected] > 1e-6 * trace)) {
        return -1;
      }
      const double d = A[p[selected]][p[selected]];
      const double sq = std::sqrt(d), inv = 1.0 / sq;
      L[selected][selected] = sq;
      for (int i = selected + 1; i < R; ++i) L[i][selected] = A[p[i]][p[selected]] * inv;
      for (int i = selected + 1; i < R; ++i) {
        for (int j = selected + 1; j <= i; ++j) A[p[i]][p[j]] = A[p[j]][p[i]] = A[p[i]][p[j]] - L[i][selected] * L[j][selected];
      }
    }
    return 1;
  }

  void invert() {
    for (int j = 0; j < r; ++j) {
      Li[j][j] = 1.0 / L[j][j];
      for (int i = j + 1; i < r; ++i) {
        double sum = 0.0;
        for (int c = j; c < i; ++c) sum += L[i][c] * Li[c][j];
        Li[i][j] = -sum / L[i][i];
      }
    }
  }

  // Step "decide the rank". Kept: sigma_r(Jbar) >= sigma_min(L11) - ||E||, with
  // sigma_min(L11)^2 >= 1 / ||L11^-1||_F^2 - rounding (the rounding of the Gram matrix and of its
  // factorisation is at most (n + 4R + 4) eps tr(G_kept)) and ||E|| <= drop = tolerance / 1000:
  // must exceed the tolerance. Left out: sigma_(r+1) <= ||E|| < tolerance. Accuracy:
  // tr(G) ||L11^-1||_F^2 >= cond(M)^2 bounds what squaring the condition number costs.
  bool certify(const SmallLevel& s) {
    double frob2 = 0.0;
    for (int i = 0; i < r; ++i) {
      for (int j = 0; j <= i; ++j) frob2 += Li[i][j] * Li[i][j];
    }
    bound = 1.0 / frob2;
    const double need = std::sqrt(s.tol2) + std::sqrt(s.stop * s.m);
    return bound * (1.0 - 1e-12) - gram_rounding > need * need && trace * frob2 <= s.max_cond2;
  }

  // Dependent rows: B^T (n x r) into the next columns of Q (free: r <= n - k), then E_i = Jbar_i -
  // C_i B, which must vanish up to the projection's rounding.
  bool dependentRowsVanish(SmallLevel& s) const {
    const Eigen::Index n = s.n;
    const int m = s.m;
    double* BT = s.Q_out + s.k * n;
    for (int a = 0; a < r; ++a) {
      const int row = kept[p[a]];
      for (Eigen::Index t = 0; t < n; ++t) {
        double v = s.Jbar[t * m + row];
        for (int b = 0; b < a; ++b) v -= L[a][b] * BT[b * n + t];
        BT[a * n + t] = v * Li[a][a];
      }
    }
    s.basis_formed = true;
    for (int i = r; i < R; ++i) {
      const int row = kept[p[i]];
      double e2 = 0.0;
      for (Eigen::Index t = 0; t < n; ++t) {
        double v = s.Jbar[t * m + row];
        for (int a = 0; a < r; ++a) v -= L[i][a] * BT[a * n + t];
        e2 += v * v;
      }
      if (!(e2 <= s.annihilated2 * s.norm2[row]) || !(e2 <= s.stop)) return false;
    }
    return true;
  }

  // Step "pinv(M) residual", as coefficients on the selected rows: zeta += Jbar_selected^T w.
  // False when the damped normal matrix is not positive (the exact path then decides).
  bool rowWeights(const SmallLevel& s, double (&w)[R]) const {
    double rp[R];
    for (int a = 0; a < R; ++a) rp[a] = s.residual[kept[p[a]]];
    if (r == R && s.lambda2 == 0.0) {  // w = L11^-T L11^-1 rp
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
      return true;
    }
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
    if (!choleskySolve(N, y)) return false;
    for (int c = 0; c < r; ++c) {
      double sum = 0.0;
      for (int i = c; i < r; ++i) sum += Li[i][c] * y[i];
      w[c] = sum;
    }
    return true;
  }

  // y = N^-1 y for the r x r lower part of N, by Cholesky in place; false if N is not positive.
  bool choleskySolve(double (&N)[R][R], double (&y)[R]) const {
    for (int c = 0; c < r; ++c) {
      double dd = N[c][c];
      for (int j = 0; j < c; ++j) dd -= N[c][j] * N[c][j];
      if (!(dd > 0.0)) return false;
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
    return true;
  }

  // What the level keeps: the coefficients on the selected rows, and what formBasis needs
  // (L11, 1 / L11(c, c) and the selected rows).
  void store(SmallLevel& s, const double (&w)[R]) const {
    for (int c = 0; c < r; ++c) {
      s.kept[c] = kept[p[c]];
      s.coef[c] = w[c];
      s.dinv[c] = Li[c][c];
      for (int i = c; i < r; ++i) s.factor[c * kLd + i] = L[i][c];
    }
    s.rank = r;
    s.min_sv = std::sqrt(bound);
  }
};

// Steps "factor", "decide the rank" and "pinv(M) residual" of the Cholesky path on the R kept
// rows (GramFactor). Returns 1 (done), 0 (the exact path: no certificate) or, without pivoting,
// -1 when a pivot is small and the pivoted factorisation should decide.
template <int R, bool Pivot>
int factorSmallLevel(SmallLevel& s) {
  GramFactor<R> g;
  g.load(s, Pivot);
  const int status = g.template factor<Pivot>(s);
  if (status != 1) return status;
  if (g.r == 0 || g.r > static_cast<int>(s.n) - s.k) return 0;
  g.invert();
  if (!g.certify(s)) return 0;
  if (g.r < R && !g.dependentRowsVanish(s)) return 0;
  double w[R];
  if (!g.rowWeights(s, w)) return 0;
  g.store(s, w);
  return 1;
}

template <int R>
bool choleskySmallLevel(SmallLevel& s) {
  // (A level with more rows than directions left never comes here: the complement path takes it.)
  const int done = factorSmallLevel<R, false>(s);  // the common case: rows independent, in order
  return done >= 0 ? done == 1 : factorSmallLevel<R, true>(s) == 1;
}

}  // namespace

void RecursiveSolver::solveOneRow(Level& L, const Eigen::MatrixXd& J, double activation, const Eigen::VectorXd& xdot,
                                  Recursion r, LevelFactor& f) {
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
  f.method = LevelMethod::Cholesky;
  const double sigma = std::sqrt(g2);
  // Decide the rank: sigma > tolerance (and a direction left); otherwise the truncated SVD keeps
  // nothing of this level, annihilated by the levels above or not.
  if (!(sigma > options_.tolerance) || r.k >= n) return;
  // M = sigma, Y = x / sigma: pinv(x) res = x^T res / |x|^2, damped: / (|x|^2 + lambda^2).
  const double lambda2 = options_.damping * options_.damping;
  f.rank = 1;
  f.min_sv = sigma;
  f.by_rows = true;
  f.coef[0] = res / (g2 + lambda2);
  L.perm[0] = 0;  // what formBasis needs
  L.factor(0, 0) = sigma;
  L.dinv[0] = 1.0 / sigma;
}

bool RecursiveSolver::solveCertified(Level& L, const Eigen::MatrixXd& J, double activation, const Eigen::VectorXd& xdot,
                                     Recursion r, LevelFactor& f) {
  if (L.m == 1) {
    solveOneRow(L, J, activation, xdot, r, f);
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
  s.coef = f.coef.data();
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
  // the selected rows have the certified rank, with w on them.
  f.method = LevelMethod::Cholesky;
  f.rank = s.rank;
  f.min_sv = s.min_sv;
  f.basis_formed = s.basis_formed && s.rank > 0;
  f.by_rows = true;
  return true;
}

}  // namespace kinstack
