#include "kinstack/recursive_solver.hpp"

#include <cmath>
#include <string>

#include "kinstack/errors.hpp"

namespace kinstack {

RecursiveSolver::Level::Level(int m_, int n)
    : small(m_ <= kSmallTask),
      m(m_),
      Jbar(Eigen::MatrixXd::Zero(m_, n)),
      JbarT(Eigen::MatrixXd::Zero(n, m_)),
      gram(small ? SmallMatrix::Zero(m_, m_) : SmallMatrix()),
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
constexpr int kLd = 8;  // leading dimension of Level::factor (kSmallTask)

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

// out -= c * v and dot(a, b) over n contiguous entries; restrict lets the compiler vectorise
// without run-time alias checks.
inline void axpy(Eigen::Index n, double c, const double* __restrict v, double* __restrict out) {
  for (Eigen::Index t = 0; t < n; ++t) out[t] += c * v[t];
}
inline double dot(Eigen::Index n, const double* __restrict a, const double* __restrict b) {
  double sum = 0.0;
#pragma omp simd reduction(+ : sum)
  for (Eigen::Index t = 0; t < n; ++t) sum += a[t] * b[t];
  return sum;
}
// x -= sum_j (x . q_j) q_j over B columns q_j of Q at once (classical Gram-Schmidt within the
// block: the B dot products are independent and share the loads of x).
template <int B>
inline void projectBlock(Eigen::Index n, const double* __restrict Q, double* __restrict x) {
  double c[B] = {};
  for (int j = 0; j < B; ++j) {
    double sum = 0.0;
#pragma omp simd reduction(+ : sum)
    for (Eigen::Index t = 0; t < n; ++t) sum += x[t] * Q[j * n + t];
    c[j] = sum;
  }
  for (Eigen::Index t = 0; t < n; ++t) {
    double v = x[t];
    for (int j = 0; j < B; ++j) v -= c[j] * Q[j * n + t];
    x[t] = v;
  }
}

// x -= Q Q^T x for the k orthonormal columns of Q, in blocks of up to four.
inline void projectOut(Eigen::Index n, int k, const double* Q, double* x) {
  int j = 0;
  for (; j + 4 <= k; j += 4) projectBlock<4>(n, Q + j * n, x);
  switch (k - j) {
    case 3: projectBlock<3>(n, Q + j * n, x); break;
    case 2: projectBlock<2>(n, Q + j * n, x); break;
    case 1: projectBlock<1>(n, Q + j * n, x); break;
    default: break;
  }
}
}  // namespace

// The small dense kernels below are plain loops over contiguous columns: for these sizes
// (m <= 8 rows, n unknowns) they beat Eigen's general products, whose dispatch and packing
// cost more than the arithmetic.
void RecursiveSolver::formBasis(const Level& L, double* BT) {
  // B^T = (Pi Jbar)_1:r^T L11^-T, column by column (forward substitution on whole columns).
  const Eigen::Index n = L.JbarT.rows();
  const double* JT = L.JbarT.data();
  const double* A = L.factor.data();  // L11, column-major with leading dimension kLd
  for (int c = 0; c < L.rank; ++c) {
    double* __restrict out = BT + c * n;
    const double* __restrict src = JT + L.perm[static_cast<std::size_t>(c)] * n;
    const double inv = L.dinv[c];
    for (Eigen::Index t = 0; t < n; ++t) out[t] = src[t];
    for (int j = 0; j < c; ++j) axpy(n, -A[j * kLd + c], BT + j * n, out);
    for (Eigen::Index t = 0; t < n; ++t) out[t] *= inv;
  }
}

namespace {
// What the Cholesky kernel needs and returns; plain pointers so that the kernel can be a
// template on the number of rows (all loops over rows unrolled at compile time).
struct GramProblem {
  Eigen::Index n;            // unknowns
  const double* JT;          // n x m, column i = row i of Jbar
  const double* residual;    // m
  const int* rows;           // the candidate rows (those with a non-negligible norm)
  const double* diag;        // their squared norms
  double stop, tol2, lambda2;
  int free_dims;             // n - k: room left in the null space
  // outputs
  double* zeta;
  double* factor;            // r x r leading factor L11 (column-major, leading dimension kSmall)
  double* dinv;              // 1 / L11(c, c)
  int* perm;                 // row of Jbar behind each pivot
  int rank;
  double min_sv;
};

template <int M>
bool choleskyKernel(GramProblem& g) {
  const Eigen::Index n = g.n;
  double A[M][M];  // symmetric Gram matrix of the candidate rows, factorised in place
  int perm[M];
  for (int i = 0; i < M; ++i) {
    perm[i] = g.rows[i];
    A[i][i] = g.diag[i];
    for (int j = 0; j < i; ++j) A[i][j] = A[j][i] = dot(n, g.JT + g.rows[i] * n, g.JT + g.rows[j] * n);
  }
  // Cholesky with diagonal pivoting (largest remaining pivot first), stopped at the drop threshold.
  double dinv[M];
  int r = 0;
  for (int c = 0; c < M; ++c) {
    int p = c;
    for (int i = c + 1; i < M; ++i) {
      if (A[i][i] > A[p][p]) p = i;
    }
    if (!(A[p][p] > g.stop)) break;
    if (p != c) {
      for (int j = 0; j < M; ++j) std::swap(A[c][j], A[p][j]);
      for (int i = 0; i < M; ++i) std::swap(A[i][c], A[i][p]);
      std::swap(perm[c], perm[p]);
    }
    const double lcc = std::sqrt(A[c][c]);
    const double inv = 1.0 / lcc;
    A[c][c] = lcc;
    dinv[c] = inv;
    for (int i = c + 1; i < M; ++i) A[i][c] *= inv;
    for (int j = c + 1; j < M; ++j) {
      for (int i = j; i < M; ++i) A[i][j] = A[j][i] = A[i][j] - A[i][c] * A[j][c];
    }
    r = c + 1;
  }
  // Nothing above the drop threshold, or more directions than the null space can hold
  // (round-off with a zero tolerance): the eigen path decides.
  if (r == 0 || r > g.free_dims) return false;

  // Certificate. Kept: s_r^2 >= sigma_min(L11)^2 >= 1 / ||L11^-1||_F^2 must exceed tolerance^2.
  // Dropped: s_(r+1)^2 <= ||Schur complement|| <= its trace <= drop^2 < tolerance^2 by the stop
  // rule (rows left out before the factorisation had squared norms below `stop` as well).
  double Li[M][M];
  double frob2 = 0.0;
  for (int j = 0; j < r; ++j) {
    Li[j][j] = dinv[j];
    frob2 += dinv[j] * dinv[j];
    for (int i = j + 1; i < r; ++i) {
      double sum = 0.0;
      for (int c = j; c < i; ++c) sum += A[i][c] * Li[c][j];
      Li[i][j] = -sum * dinv[i];
      frob2 += Li[i][j] * Li[i][j];
    }
  }
  const double bound = 1.0 / frob2;
  if (!(bound > g.tol2)) return false;

  // Coefficients y of zeta += B^T y: y = L^-1 Pi res at full rank without damping, otherwise
  // y = (C^T C + lambda^2 I)^-1 C^T Pi res with C = [L11; L21] (the push-through identity).
  double rp[M], y[M];
  for (int i = 0; i < M; ++i) rp[i] = g.residual[perm[i]];
  if (r == M && g.lambda2 == 0.0) {
    for (int i = 0; i < M; ++i) {
      double sum = 0.0;
      for (int c = 0; c <= i; ++c) sum += Li[i][c] * rp[c];
      y[i] = sum;
    }
  } else {
    double N[M][M];  // C^T C + lambda^2 I, then its Cholesky factor
    for (int a = 0; a < r; ++a) {
      double rhs = 0.0;
      for (int i = a; i < M; ++i) rhs += A[i][a] * rp[i];
      y[a] = rhs;
      for (int b = 0; b <= a; ++b) {
        double sum = 0.0;
        for (int i = a; i < M; ++i) sum += A[i][a] * A[i][b];  // C is lower trapezoidal
        N[a][b] = sum + (a == b ? g.lambda2 : 0.0);
      }
    }
    double ninv[M];
    for (int c = 0; c < r; ++c) {
      double d = N[c][c];
      for (int j = 0; j < c; ++j) d -= N[c][j] * N[c][j];
      if (!(d > 0.0)) return false;
      N[c][c] = std::sqrt(d);
      ninv[c] = 1.0 / N[c][c];
      for (int i = c + 1; i < r; ++i) {
        double sum = N[i][c];
        for (int j = 0; j < c; ++j) sum -= N[i][j] * N[c][j];
        N[i][c] = sum * ninv[c];
      }
    }
    for (int i = 0; i < r; ++i) {
      double sum = y[i];
      for (int c = 0; c < i; ++c) sum -= N[i][c] * y[c];
      y[i] = sum * ninv[i];
    }
    for (int i = r - 1; i >= 0; --i) {
      double sum = y[i];
      for (int c = i + 1; c < r; ++c) sum -= N[c][i] * y[c];
      y[i] = sum * ninv[i];
    }
  }
  // zeta += B^T y = (Pi Jbar)_1:r^T (L11^-T y): r columns of Jbar^T, without forming B.
  for (int c = 0; c < r; ++c) {
    double wc = 0.0;
    for (int i = c; i < r; ++i) wc += Li[i][c] * y[i];
    axpy(n, wc, g.JT + perm[c] * n, g.zeta);
  }
  // Keep what formBasis needs.
  for (int c = 0; c < r; ++c) {
    g.perm[c] = perm[c];
    g.dinv[c] = dinv[c];
    for (int i = c; i < r; ++i) g.factor[c * kLd + i] = A[i][c];
  }
  g.rank = r;
  g.min_sv = std::sqrt(bound);
  return true;
}
}  // namespace

bool RecursiveSolver::solveByCholesky(Level& L, Eigen::Ref<Eigen::VectorXd> zeta, Eigen::MatrixXd& Q, int& k,
                                      double lambda2, bool need_basis) {
  const int m = L.m;
  const Eigen::Index n = L.JbarT.rows();
  const double* JT = L.JbarT.data();
  const double drop = dropThreshold(options_.tolerance, lambda2);
  const double stop = drop * drop / m;  // then the trace of what is dropped is <= drop^2
  // Rows the levels above have annihilated (squared norm below `stop`) can never become a pivot
  // (a Schur complement's diagonal only shrinks): leave them out of the factorisation.
  int rows[kSmallTask];
  double diag[kSmallTask];
  int mk = 0;
  for (int i = 0; i < m; ++i) {
    const double d = dot(n, JT + i * n, JT + i * n);
    if (d > stop) {
      rows[mk] = i;
      diag[mk++] = d;
    }
  }
  GramProblem g{n, JT, L.residual.data(), rows, diag, stop, options_.tolerance * options_.tolerance, lambda2,
                static_cast<int>(n) - k, zeta.data(), L.factor.data(), L.dinv.data(), L.perm.data(), 0, 0.0};
  bool ok = false;
  switch (mk) {
    case 1: ok = choleskyKernel<1>(g); break;
    case 2: ok = choleskyKernel<2>(g); break;
    case 3: ok = choleskyKernel<3>(g); break;
    case 4: ok = choleskyKernel<4>(g); break;
    case 5: ok = choleskyKernel<5>(g); break;
    case 6: ok = choleskyKernel<6>(g); break;
    case 7: ok = choleskyKernel<7>(g); break;
    case 8: ok = choleskyKernel<8>(g); break;
    default: ok = false;  // nothing above the drop threshold: the eigen path decides
  }
  if (!ok) return false;
  L.rank = g.rank;
  L.min_sv = g.min_sv;
  L.method = LevelMethod::Cholesky;
  if (need_basis) {
    formBasis(L, Q.data() + k * n);
    k += L.rank;  // P_i = P_(i-1) - B^T B: the new directions are now part of Q
  }
  return true;
}

void RecursiveSolver::solveByEigen(Level& L, Eigen::Ref<Eigen::VectorXd> zeta, Eigen::MatrixXd& Q, int& k,
                                   double lambda2) {
  // Near or at a singularity: Jbar = U S V^T from G = U S^2 U^T; V = Jbar^T U S^-1.
  L.method = LevelMethod::Eigen;
  L.rank = 0;
  L.min_sv = 0.0;
  const Eigen::Index m = L.m, n = L.JbarT.rows();
  L.gram.noalias() = L.JbarT.transpose().lazyProduct(L.JbarT);
  L.eig.compute(L.gram);
  const auto& U = L.eig.eigenvectors();  // eigenvalues ascending
  L.JtU.noalias() = L.JbarT.lazyProduct(U);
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
  const Eigen::Index n = L.JbarT.rows();
  L.Jbar = L.JbarT.transpose();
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
  const Eigen::Index m = J.rows(), n = J.cols();
  const double* Jd = J.data();
  // residual = a_i xdot_i - J_i zeta_{i-1}
  double* res = L.residual.data();
  for (Eigen::Index i = 0; i < m; ++i) res[i] = activation * xdot[i];
  for (Eigen::Index c = 0; c < n; ++c) {
    const double zc = zeta[c];
    if (zc == 0.0) continue;
    for (Eigen::Index i = 0; i < m; ++i) res[i] -= Jd[c * m + i] * zc;
  }
  L.rank = 0;
  L.min_sv = 0.0;

  // Jbar^T = (J (I - Q Q^T))^T: each row of J loses its components along the used directions.
  double* JT = L.JbarT.data();
  const double* Qd = Q.data();
  for (Eigen::Index i = 0; i < m; ++i) {
    double* out = JT + i * n;
    for (Eigen::Index c = 0; c < n; ++c) out[c] = Jd[c * m + i];
    projectOut(n, k, Qd, out);
  }
  if (!L.small) {
    solveBySvd(L, zeta, Q, k, lambda2);
  } else if (!solveByCholesky(L, zeta, Q, k, lambda2, need_basis)) {
    solveByEigen(L, zeta, Q, k, lambda2);
  }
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
