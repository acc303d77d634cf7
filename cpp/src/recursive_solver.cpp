#include "kinstack/recursive_solver.hpp"

#include <cmath>
#include <string>

#include "kinstack/errors.hpp"

namespace kinstack {

RecursiveSolver::Level::Level(int m_, int n)
    : small(m_ <= kSmallTask),
      m(m_),
      Jbar(Eigen::MatrixXd::Zero(m_, n)),
      JQ(Eigen::MatrixXd::Zero(m_, n)),
      factor_gram(Eigen::Matrix<double, kSmallTask, kSmallTask>::Zero()),
      factor(Eigen::Matrix<double, kSmallTask, kSmallTask>::Zero()),
      eig(small ? m_ : 0),
      JtU(small ? Eigen::MatrixXd::Zero(n, m_) : Eigen::MatrixXd()),
      svd(small ? 0 : m_, small ? 0 : n, Eigen::ComputeThinU | Eigen::ComputeThinV),
      residual(Eigen::VectorXd::Zero(m_)),
      w(Eigen::VectorXd::Zero(small ? m_ : std::min(m_, n))),
      s(Eigen::VectorXd::Zero(small ? m_ : std::min(m_, n))),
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
  for (auto& b : branches_) {
    b.zeta = Eigen::VectorXd::Zero(dof);
    b.Q = Eigen::MatrixXd::Zero(dof, dof);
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

// Threshold under which a pivot of the Gram matrix counts as an annihilated row: far below the
// rank tolerance, and with damping also far below lambda, so that dropping such a direction
// changes the damped update by a relative 1e-6 at most (its gain would be s / lambda^2).
double dropThreshold(double tolerance, double lambda2) {
  double eps = 1e-3 * tolerance;
  if (lambda2 > 0.0) eps = std::min(eps, 1e-6 * std::sqrt(lambda2));
  return eps;
}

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
  double activation;
  const double* xdot;      // M
  double stop, tol2, lambda2;
  // out
  double* zeta;            // n, updated when the Cholesky path succeeds
  double* Jbar;            // M x n: J (I - Q Q^T)
  double* JQ;              // M x k scratch
  double* residual;        // M: a xdot - J zeta
  double* G;               // M x M Gram matrix of Jbar (leading dimension kLd), for the eigen path
  double* factor;          // r x r Cholesky factor of the kept rows (leading dimension kLd)
  double* dinv;            // 1 / factor(i, i)
  int* kept;               // the rows kept, in order (r of them)
  int rank;
  double min_sv;
};

// Jbar = J - (J Q) Q^T, the residual a xdot - J zeta and G = Jbar Jbar^T (full, symmetric);
// returns the rows whose squared norm exceeds `stop`. The others, annihilated by the levels
// above, can never carry a singular value above the drop threshold and are left out.
template <int M>
int prepareSmallLevel(SmallLevel& s) {
  const Eigen::Index n = s.n;
  const double* J = s.J;
  double res[M];
  for (int i = 0; i < M; ++i) res[i] = s.activation * s.xdot[i];
  for (Eigen::Index t = 0; t < n; ++t) {
    const double z = s.zeta[t];
    for (int i = 0; i < M; ++i) res[i] -= J[t * M + i] * z;
  }
  for (int i = 0; i < M; ++i) s.residual[i] = res[i];
  for (int j = 0; j < s.k; ++j) {  // JQ = J Q
    const double* q = s.Q + j * n;
    double c[M] = {};
    for (Eigen::Index t = 0; t < n; ++t) {
      for (int i = 0; i < M; ++i) c[i] += J[t * M + i] * q[t];
    }
    for (int i = 0; i < M; ++i) s.JQ[j * M + i] = c[i];
  }
  double g[M][M] = {};  // lower triangle
  for (Eigen::Index t = 0; t < n; ++t) {
    double x[M];
    for (int i = 0; i < M; ++i) x[i] = J[t * M + i];
    for (int j = 0; j < s.k; ++j) {
      const double f = s.Q[j * n + t];
      for (int i = 0; i < M; ++i) x[i] -= s.JQ[j * M + i] * f;
    }
    for (int i = 0; i < M; ++i) {
      s.Jbar[t * M + i] = x[i];
      for (int j = 0; j <= i; ++j) g[i][j] += x[i] * x[j];
    }
  }
  int r = 0;
  for (int i = 0; i < M; ++i) {
    for (int j = 0; j <= i; ++j) s.G[j * kLd + i] = s.G[i * kLd + j] = g[i][j];
    if (g[i][i] > s.stop) s.kept[r++] = i;
  }
  return r;
}

// The Cholesky path on the R kept rows, the certificate and the update of zeta. The
// factorisation is G_kept = U D U^T (U unit lower, D diagonal), i.e. L = U D^1/2: its chain of
// dependent operations has one division per column and no square root (sqrt and divide are the
// slowest instructions, and here they are on the critical path). Returns false (eigen path)
// when the rank cannot be certified.
template <int R>
bool choleskySmallLevel(SmallLevel& s) {
  const Eigen::Index n = s.n;
  const int m = s.m;
  const int* kept = s.kept;
  double A[R][R];  // lower triangle: G_kept, then U D (column c scaled by d_c) below the diagonal
  for (int i = 0; i < R; ++i) {
    for (int j = 0; j <= i; ++j) A[i][j] = s.G[kept[j] * kLd + kept[i]];
  }
  // A pivot at or below `stop` means dependent (not annihilated) rows: eigen path.
  double d[R], dinv[R], U[R][R];
  for (int c = 0; c < R; ++c) {
    d[c] = A[c][c];
    if (!(d[c] > s.stop)) return false;
    dinv[c] = 1.0 / d[c];
    for (int i = c + 1; i < R; ++i) U[i][c] = A[i][c] * dinv[c];
    for (int j = c + 1; j < R; ++j) {
      for (int i = j; i < R; ++i) A[i][j] -= U[i][c] * A[j][c];
    }
  }
  // Ui = U^-1 (unit lower); L^-1 = D^-1/2 U^-1.
  double Ui[R][R];
  for (int j = 0; j < R; ++j) {
    Ui[j][j] = 1.0;
    for (int i = j + 1; i < R; ++i) {
      double sum = 0.0;
      for (int c = j; c < i; ++c) sum += U[i][c] * Ui[c][j];
      Ui[i][j] = -sum;
    }
  }
  // Certificate. Kept: s_R^2 >= sigma_min(L)^2 >= 1 / ||L^-1||_F^2 must exceed tolerance^2.
  // Dropped: s_(R+1)^2 <= sum of the dropped rows' squared norms <= m stop = drop^2 < tolerance^2.
  double frob2 = 0.0;
  for (int i = 0; i < R; ++i) {
    double row = 0.0;
    for (int j = 0; j <= i; ++j) row += Ui[i][j] * Ui[i][j];
    frob2 += row * dinv[i];
  }
  const double bound = 1.0 / frob2;
  if (!(bound > s.tol2) || R > static_cast<int>(n) - s.k) return false;

  // L itself (off the critical path: R independent square roots), for the damped update and
  // for the basis B = L^-1 Jbar_kept.
  double sq[R];
  for (int c = 0; c < R; ++c) sq[c] = std::sqrt(d[c]);
  double rp[R], w[R];  // zeta += Jbar_kept^T w
  for (int i = 0; i < R; ++i) rp[i] = s.residual[kept[i]];
  if (s.lambda2 == 0.0) {
    // w = L^-T L^-1 rp = U^-T D^-1 U^-1 rp.
    double u[R];
    for (int i = 0; i < R; ++i) {
      double sum = 0.0;
      for (int c = 0; c <= i; ++c) sum += Ui[i][c] * rp[c];
      u[i] = sum * dinv[i];
    }
    for (int c = 0; c < R; ++c) {
      double sum = 0.0;
      for (int i = c; i < R; ++i) sum += Ui[i][c] * u[i];
      w[c] = sum;
    }
  } else {
    // pinv = B^T (L^T L + lambda^2 I)^-1 L^T (push-through): y = N^-1 L^T rp, w = L^-T y.
    double L[R][R], y[R], N[R][R];
    for (int i = 0; i < R; ++i) {
      for (int c = 0; c < i; ++c) L[i][c] = U[i][c] * sq[c];
      L[i][i] = sq[i];
    }
    for (int a = 0; a < R; ++a) {
      double rhs = 0.0;
      for (int i = a; i < R; ++i) rhs += L[i][a] * rp[i];
      y[a] = rhs;
      for (int b = 0; b <= a; ++b) {
        double sum = 0.0;
        for (int i = a; i < R; ++i) sum += L[i][a] * L[i][b];
        N[a][b] = sum + (a == b ? s.lambda2 : 0.0);
      }
    }
    double ninv[R];
    for (int c = 0; c < R; ++c) {
      double dd = N[c][c];
      for (int j = 0; j < c; ++j) dd -= N[c][j] * N[c][j];
      if (!(dd > 0.0)) return false;
      N[c][c] = std::sqrt(dd);
      ninv[c] = 1.0 / N[c][c];
      for (int i = c + 1; i < R; ++i) {
        double sum = N[i][c];
        for (int j = 0; j < c; ++j) sum -= N[i][j] * N[c][j];
        N[i][c] = sum * ninv[c];
      }
    }
    for (int i = 0; i < R; ++i) {
      double sum = y[i];
      for (int c = 0; c < i; ++c) sum -= N[i][c] * y[c];
      y[i] = sum * ninv[i];
    }
    for (int i = R - 1; i >= 0; --i) {
      double sum = y[i];
      for (int c = i + 1; c < R; ++c) sum -= N[c][i] * y[c];
      y[i] = sum * ninv[i];
    }
    // w = L^-T y = U^-T D^-1/2 y
    for (int i = 0; i < R; ++i) y[i] /= sq[i];
    for (int c = 0; c < R; ++c) {
      double sum = 0.0;
      for (int i = c; i < R; ++i) sum += Ui[i][c] * y[i];
      w[c] = sum;
    }
  }
  for (Eigen::Index t = 0; t < n; ++t) {
    double sum = 0.0;
    for (int i = 0; i < R; ++i) sum += w[i] * s.Jbar[t * m + kept[i]];
    s.zeta[t] += sum;
  }
  for (int c = 0; c < R; ++c) {  // what formBasis needs: L and 1 / L(c, c)
    s.dinv[c] = 1.0 / sq[c];
    s.factor[c * kLd + c] = sq[c];
    for (int i = c + 1; i < R; ++i) s.factor[c * kLd + i] = U[i][c] * sq[c];
  }
  s.rank = R;
  s.min_sv = std::sqrt(bound);
  return true;
}
}  // namespace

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

bool RecursiveSolver::solveSmall(Level& L, const Eigen::MatrixXd& J, double activation, const Eigen::VectorXd& xdot,
                                 Eigen::Ref<Eigen::VectorXd> zeta, Eigen::MatrixXd& Q, int& k, double lambda2,
                                 bool need_basis) {
  const double drop = dropThreshold(options_.tolerance, lambda2);
  SmallLevel s{J.cols(),
               L.m,
               J.data(),
               Q.data(),
               k,
               activation,
               xdot.data(),
               drop * drop / L.m,  // then the dropped rows' squared norms sum to <= drop^2
               options_.tolerance * options_.tolerance,
               lambda2,
               zeta.data(),
               L.Jbar.data(),
               L.JQ.data(),
               L.residual.data(),
               L.factor_gram.data(),
               L.factor.data(),
               L.dinv.data(),
               L.perm.data(),
               0,
               0.0};
  static constexpr int (*kPrepare[kSmallTask + 1])(SmallLevel&) = {
      nullptr,              prepareSmallLevel<1>, prepareSmallLevel<2>, prepareSmallLevel<3>, prepareSmallLevel<4>,
      prepareSmallLevel<5>, prepareSmallLevel<6>, prepareSmallLevel<7>, prepareSmallLevel<8>};
  static constexpr bool (*kCholesky[kSmallTask + 1])(SmallLevel&) = {
      nullptr,               choleskySmallLevel<1>, choleskySmallLevel<2>, choleskySmallLevel<3>,
      choleskySmallLevel<4>, choleskySmallLevel<5>, choleskySmallLevel<6>, choleskySmallLevel<7>,
      choleskySmallLevel<8>};
  const int kept = kPrepare[L.m](s);
  if (kept == 0 || !kCholesky[kept](s)) return false;  // none kept: the eigen path decides
  L.rank = s.rank;
  L.min_sv = s.min_sv;
  L.method = LevelMethod::Cholesky;
  if (need_basis) {
    formBasis(L, Q.data() + k * Q.rows());
    k += L.rank;  // P_i = P_(i-1) - B^T B: the new directions are now part of Q
  }
  return true;
}

void RecursiveSolver::solveByEigen(Level& L, Eigen::Ref<Eigen::VectorXd> zeta, Eigen::MatrixXd& Q, int& k,
                                   double lambda2) {
  // Near or at a singularity: Jbar = U S V^T from G = U S^2 U^T; V = Jbar^T U S^-1.
  L.method = LevelMethod::Eigen;
  const Eigen::Index m = L.m, n = L.Jbar.cols();
  L.eig.compute(L.factor_gram.topLeftCorner(m, m));
  const auto& U = L.eig.eigenvectors();  // eigenvalues ascending
  L.JtU.noalias() = L.Jbar.transpose().lazyProduct(U);
  L.w.noalias() = U.transpose() * L.residual;
  for (Eigen::Index j = m - 1; j >= 0; --j) {  // largest first
    const double s2 = std::max(L.eig.eigenvalues()[j], 0.0);
    const double sv = std::sqrt(s2);
    L.s[j] = sv;
    const bool kept = sv > options_.tolerance && L.rank < n - k;
    if (kept) {
      ++L.rank;
      L.min_sv = sv;
    }
    // zeta += V_j f(s_j) w_j with V_j = JtU_j / s_j: the factor on JtU_j is f(s_j) / s_j.
    if (lambda2 > 0.0) {
      L.w[j] *= 1.0 / (s2 + lambda2);
    } else {
      L.w[j] = kept ? L.w[j] / s2 : 0.0;
    }
  }
  zeta.noalias() += L.JtU.lazyProduct(L.w);
  // Q gains V_r = JtU_r S_r^-1 (the kept columns are the last `rank`).
  for (int j = 0; j < L.rank; ++j) {
    const Eigen::Index c = m - 1 - j;
    Q.col(k + j) = L.JtU.col(c) / L.s[c];
  }
  k += L.rank;
}

void RecursiveSolver::solveBySvd(Level& L, Eigen::Ref<Eigen::VectorXd> zeta, Eigen::MatrixXd& Q, int& k,
                                 double lambda2) {
  L.method = LevelMethod::Svd;
  const Eigen::Index n = L.Jbar.cols();
  L.svd.compute(L.Jbar);
  const auto& s = L.svd.singularValues();
  const auto& U = L.svd.matrixU();
  const auto& V = L.svd.matrixV();
  // zeta_i = zeta_{i-1} + pinv(Jbar_i) residual, as V (f(S) (U^T residual)).
  L.w.noalias() = U.transpose() * L.residual;
  for (Eigen::Index j = 0; j < s.size(); ++j) {
    const bool kept = s[j] > options_.tolerance && L.rank < n - k;
    if (kept) {
      ++L.rank;
      L.min_sv = s[j];
    }
    if (lambda2 > 0.0) {
      L.w[j] *= s[j] / (s[j] * s[j] + lambda2);
    } else {
      L.w[j] = kept ? L.w[j] / s[j] : 0.0;
    }
  }
  zeta.noalias() += V * L.w;
  Q.middleCols(k, L.rank) = V.leftCols(L.rank);
  k += L.rank;
}

void RecursiveSolver::solveLevel(Level& L, const Eigen::MatrixXd& J, double activation, const Eigen::VectorXd& xdot,
                                 Eigen::Ref<Eigen::VectorXd> zeta, Eigen::MatrixXd& Q, int& k, double lambda2,
                                 bool need_basis) {
  L.rank = 0;
  L.min_sv = 0.0;
  if (L.small) {
    if (!solveSmall(L, J, activation, xdot, zeta, Q, k, lambda2, need_basis)) solveByEigen(L, zeta, Q, k, lambda2);
    return;
  }
  // residual = a_i xdot_i - J_i zeta_{i-1};  Jbar = J - (J Q) Q^T  (lazy products: no allocation)
  L.residual = activation * xdot;
  L.residual.noalias() -= J.lazyProduct(zeta);
  L.Jbar = J;
  if (k > 0) {
    L.JQ.leftCols(k).noalias() = J.lazyProduct(Q.leftCols(k));
    L.Jbar.noalias() -= L.JQ.leftCols(k).lazyProduct(Q.leftCols(k).transpose());
  }
  solveBySvd(L, zeta, Q, k, lambda2);
}

bool RecursiveSolver::runLevels(const TaskTerm* terms, std::size_t from, Eigen::Ref<Eigen::VectorXd> zeta,
                                Eigen::MatrixXd& Q, int& k, int depth, bool& rank_deficient) {
  const double lambda2 = options_.damping * options_.damping;
  for (std::size_t i = from; i < levels_.size(); ++i) {
    Level& L = levels_[i];
    const TaskTerm& t = terms[i];
    double activation = t.activation;
    if (t.regularized) {
      if (t.weight <= 0.0) continue;
      if (t.weight < 1.0 && depth < kMaxBranchDepth) {
        // A set task in transition: the rest of the stack is solved with the task fully on and
        // with it off, and the two commands are blended with its weight.
        Branch& on = branches_[static_cast<std::size_t>(depth)];
        on.zeta = zeta;
        on.Q.leftCols(k) = Q.leftCols(k);
        on.k = k;
        solveLevel(L, *termJacobian(L, t), activation, *t.xdot, on.zeta, on.Q, on.k, lambda2, true);
        if (!runLevels(terms, i + 1, on.zeta, on.Q, on.k, depth + 1, rank_deficient)) return false;
        if (!runLevels(terms, i + 1, zeta, Q, k, depth + 1, rank_deficient)) return false;
        zeta = t.weight * on.zeta + (1.0 - t.weight) * zeta;
        return true;
      }
      if (t.weight < 0.5) continue;  // beyond kMaxBranchDepth simultaneous transitions: nearest of on / off
    }
    if (activation == 0.0) continue;  // the lecture's "task is omitted"
    // Nothing below the last active level reads its directions: on the main path they are
    // formed only if nullSpaceProjector() or usedDirections() asks for them.
    const bool defer = depth == 0 && static_cast<int>(i) == last_active_;
    solveLevel(L, *termJacobian(L, t), activation, *t.xdot, zeta, Q, k, lambda2, !defer);
    if (defer && L.method == LevelMethod::Cholesky) pending_level_ = static_cast<int>(i);
    if (L.rank < std::min<Eigen::Index>(L.m, dof_)) rank_deficient = true;
  }
  return true;
}

const Eigen::MatrixXd* RecursiveSolver::termJacobian(Level& L, const TaskTerm& t) {
  // With column scales the recursion runs on J D in xi; J D xi = J zeta keeps the residuals right.
  if (!scaled_) return t.J;
  L.Js.noalias() = *t.J * scales_.asDiagonal();
  return &L.Js;
}

void RecursiveSolver::completeBasis() const {
  if (pending_level_ < 0) return;
  const Level& L = levels_[static_cast<std::size_t>(pending_level_)];
  formBasis(L, Q_.data() + k_ * Q_.rows());
  k_ += L.rank;
  pending_level_ = -1;
}

const Eigen::MatrixXd& RecursiveSolver::nullSpaceProjector() const {
  completeBasis();
  P_.setIdentity();
  P_.noalias() -= Q_.leftCols(k_).lazyProduct(Q_.leftCols(k_).transpose());
  return P_;
}

Status RecursiveSolver::solve(const TaskTerm* terms, Eigen::Ref<Eigen::VectorXd> zeta) noexcept {
  if (zeta.size() != dof_) return Status::InvalidInput;
  zeta.setZero();
  last_active_ = -1;
  for (std::size_t i = 0; i < levels_.size(); ++i) {
    const TaskTerm& t = terms[i];
    levels_[i].rank = 0;
    levels_[i].min_sv = 0.0;
    levels_[i].method = LevelMethod::Skipped;
    const bool skipped = t.activation == 0.0 || (t.regularized && t.weight <= 0.0);
    if (skipped) continue;
    last_active_ = static_cast<int>(i);
    if (!t.J || !t.xdot || t.J->rows() != levels_[i].m || t.J->cols() != dof_ || t.xdot->size() != levels_[i].m ||
        !std::isfinite(t.activation) || !std::isfinite(t.weight) || t.weight > 1.0 || !allFiniteFast(*t.J) ||
        !allFiniteFast(*t.xdot)) {
      return Status::InvalidInput;
    }
  }
  k_ = 0;
  pending_level_ = -1;
  bool rank_deficient = false;
  runLevels(terms, 0, zeta, Q_, k_, 0, rank_deficient);
  if (scaled_) zeta.array() *= scales_.array();  // zeta = D xi
  if (!allFiniteFast(zeta)) {
    zeta.setZero();
    return Status::NonFiniteResult;
  }
  return rank_deficient ? Status::RankDeficient : Status::Ok;
}

}  // namespace kinstack
