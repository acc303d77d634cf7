// The extended recursive task-priority algorithm (lecture 4, section 1.4).
//
//   zeta_0 = 0, P_0 = I
//   for i = 1..k:
//     if a_i != 0:
//       Jbar_i = J_i P_{i-1}
//       zeta_i = zeta_{i-1} + pinv(Jbar_i) (a_i xdot_i - J_i zeta_{i-1})
//       P_i    = P_{i-1} - pinv(Jbar_i) Jbar_i
//     else: zeta_i = zeta_{i-1}, P_i = P_{i-1}     (the task is skipped)
//
// pinv is the Moore-Penrose pseudo-inverse of Jbar_i = U S V^T. For tasks of up to
// kSmallTask rows it is computed from the small Gram matrix G = Jbar Jbar^T = U S^2 U^T:
//  - fast path: rows of Jbar whose squared norm is below (tolerance / 1000)^2 / m (rows the
//    levels above have annihilated, e.g. a pose task's position rows below a three-row
//    obstacle task) are left out, and the Gram matrix of the kept rows is factorised,
//    G_kept = L L^T (as U D U^T, no square root on the critical path). The rank decision is
//    certified, not guessed: the kept singular values are at least 1 / ||L^-1||_F > tolerance,
//    the dropped ones at most tolerance / 1000. Then Jbar_kept = L B with B = L^-1 Jbar_kept,
//    whose rows are orthonormal, so pinv = B^T L^-1 (with damping B^T (L^T L + lambda^2 I)^-1
//    L^T) and P -= B^T B: the numbers of the truncated SVD.
//  - otherwise (a singular value near the tolerance, or dependent but non-zero rows) the
//    eigen-decomposition of G gives U and S, and V_r = Jbar^T U_r S_r^-1 for the singular
//    values kept.
// Larger tasks use Eigen's JacobiSVD; method(i) tells which path solved level i.
// The projector is never formed in the loop: P_i = I - Q Q^T, where the columns of Q are the
// orthonormal directions V_r (or B^T) that the levels above have used (each level appends its
// own; the last active level only when asked), so Jbar = J - (J Q) Q^T costs 2 m n k rather
// than m n^2. Singular values at or below `tolerance` count as zero, both for the velocity
// update and for the null-space projector, which is P_i = P_{i-1} - V_r V_r^T over the kept
// singular vectors (exactly pinv(Jbar) Jbar). With damping lambda > 0 the velocity update uses
// damped least squares, V diag(s / (s^2 + lambda^2)) U^T, while the projector stays exact, so
// that priorities are still respected.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <array>
#include <vector>

#include "kinstack/status.hpp"

namespace kinstack {

/// One level of the stack as the solver sees it: J_i (m_i x n), xdot_i (m_i)
/// and the activation a_i (0 skips the task; equality tasks use 1).
///
/// A regularised level (continuous task switching) has a weight w in [0, 1]:
/// w = 0 omits it, w = 1 is the lecture's level, and for 0 < w < 1 (a set task
/// in transition) the rest of the stack is solved twice, with the task fully
/// on and with it omitted, and the two commands are blended,
///   zeta = w zeta_on + (1 - w) zeta_off.
/// zeta is then continuous in w, and each branch is the exact discrete
/// algorithm, so nothing is amplified while a task fades (scaling only the
/// projector, P -= w V V^T, would leave directions with singular values of
/// order (1 - w) for the lower levels to invert). Up to kMaxBranchDepth
/// transitions at the same time are blended; beyond that a transitioning task
/// is taken as on (w >= 0.5) or off.
struct TaskTerm {
  const Eigen::MatrixXd* J = nullptr;
  const Eigen::VectorXd* xdot = nullptr;
  double activation = 1.0;
  double weight = 1.0;
  bool regularized = false;
};

/// How the solver factorised a level in the last solve (a diagnostic).
enum class LevelMethod {
  Skipped,          ///< inactive (a = 0 or weight 0)
  Cholesky,         ///< Cholesky of the Gram matrix of the kept rows, rank certified
  Eigen,            ///< eigen-decomposition of the Gram matrix (near a singularity)
  Svd,              ///< Jacobi SVD (tasks of more than 8 rows)
};

struct SolverOptions {
  /// Damping lambda >= 0 of the velocity update (same units as the singular
  /// values of J). 0: exact Moore-Penrose pseudo-inverse.
  double damping = 0.0;
  /// Singular values <= tolerance are treated as zero (rank decision).
  double tolerance = 1e-6;
};

class RecursiveSolver {
 public:
  /// Sizes every buffer for `dof` unknowns and tasks of `task_dims` rows.
  /// Throws InvalidArgument for dof < 1, a dimension < 1 or invalid options.
  RecursiveSolver(int dof, const std::vector<int>& task_dims, SolverOptions options = {});

  /// Runs the algorithm on terms[0..numTasks()-1] and writes zeta (size dof).
  /// Sizes must match the construction (checked; InvalidInput otherwise), as
  /// must finiteness of every active J and xdot. Never allocates, never throws.
  /// On failure zeta is zero.
  Status solve(const TaskTerm* terms, Eigen::Ref<Eigen::VectorXd> zeta) noexcept;

  int dof() const { return dof_; }
  int numTasks() const { return static_cast<int>(levels_.size()); }
  const SolverOptions& options() const { return options_; }
  /// Throws InvalidArgument for negative or non-finite values.
  void setOptions(const SolverOptions& options);
  /// Rank of Jbar_i in the last solve (0 for skipped tasks).
  int rank(int task) const { return levels_[static_cast<std::size_t>(task)].rank; }
  /// Smallest kept singular value of Jbar_i in the last solve (0 if none); on the Cholesky
  /// fast path a certified lower bound on it (within a factor sqrt(m)).
  double minSingularValue(int task) const { return levels_[static_cast<std::size_t>(task)].min_sv; }
  /// Factorisation used for level `task` in the last solve.
  LevelMethod method(int task) const { return levels_[static_cast<std::size_t>(task)].method; }
  /// The projector P_k = I - Q Q^T after the last solve (n x n), in the scaled
  /// coordinates xi = D^-1 zeta when column scales are set. Formed on request
  /// (it allocates nothing, but costs n^2 k): the loop itself never needs it.
  /// Like usedDirections(), it may complete the last level's directions, so it
  /// must not run concurrently with another call on the same solver.
  const Eigen::MatrixXd& nullSpaceProjector() const;
  /// Q (n x k): an orthonormal basis of the directions used by the levels of
  /// the last solve (k = sum of their ranks); P_k = I - Q Q^T.
  Eigen::Block<const Eigen::MatrixXd, Eigen::Dynamic, Eigen::Dynamic, true> usedDirections() const {
    completeBasis();
    return static_cast<const Eigen::MatrixXd&>(Q_).leftCols(k_);
  }

  /// Column scales D (size dof, entries >= 0): the recursion runs on J D and
  /// returns zeta = D xi, which is the task-priority solution that minimises
  /// ||D^-1 zeta|| at every level, i.e. a weighted pseudo-inverse with weights
  /// W = D^-2 (a large weight, a small scale, makes a DOF expensive). A zero
  /// scale freezes that DOF (zeta_k = 0), as in an arm-only update. Copies into
  /// a preallocated buffer; throws InvalidArgument for a wrong size, negative
  /// or non-finite entries (use the noexcept setter in the loop).
  void setColumnScales(const Eigen::Ref<const Eigen::VectorXd>& scales);
  /// Loop variant: no checks, no allocation.
  void setColumnScalesUnchecked(const Eigen::Ref<const Eigen::VectorXd>& scales) noexcept;
  /// Back to D = I.
  void clearColumnScales() noexcept { scaled_ = false; }
  bool hasColumnScales() const { return scaled_; }
  const Eigen::VectorXd& columnScales() const { return scales_; }

 private:
  static constexpr int kSmallTask = 8;
  using SmallMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kSmallTask, kSmallTask>;

  struct Level {
    Level(int m, int n);
    bool small;  // Gram-matrix path (m <= kSmallTask) or JacobiSVD
    int m;
    Eigen::MatrixXd Jbar;  // m x n: J P_(i-1)
    Eigen::MatrixXd JQ;    // m x n (first k columns used): J Q
    // Gram path
    Eigen::Matrix<double, kSmallTask, kSmallTask> factor_gram;  // G = Jbar Jbar^T (top-left m x m)
    // Cholesky path: the factor (dropped rows replaced by unit rows), the reciprocals of its
    // diagonal and the kept rows (perm), so that the level's directions can be formed later.
    Eigen::Matrix<double, kSmallTask, kSmallTask> factor;
    std::array<double, kSmallTask> dinv{};
    std::array<int, kSmallTask> perm{};
    Eigen::SelfAdjointEigenSolver<SmallMatrix> eig;
    Eigen::MatrixXd JtU;  // n x m: Jbar^T U (eigen path)
    // SVD path
    Eigen::JacobiSVD<Eigen::MatrixXd> svd;
    Eigen::VectorXd residual, w, s;
    Eigen::MatrixXd Js;  // J D (scaled columns), when scales are set
    int rank = 0;
    double min_sv = 0.0;
    LevelMethod method = LevelMethod::Skipped;
  };
  static constexpr int kMaxBranchDepth = 4;
  struct Branch {
    Eigen::VectorXd zeta;
    Eigen::MatrixXd Q;
    int k = 0;
  };
  // Each level reads the basis Q (n x k, the first k columns of a preallocated n x n buffer)
  // and appends its own directions, increasing k.
  bool solveSmall(Level& L, const Eigen::MatrixXd& J, double activation, const Eigen::VectorXd& xdot,
                  Eigen::Ref<Eigen::VectorXd> xi, Eigen::MatrixXd& Q, int& k, double lambda2, bool need_basis);
  static void formBasis(const Level& L, double* BT);
  void completeBasis() const;
  void solveByEigen(Level& L, Eigen::Ref<Eigen::VectorXd> xi, Eigen::MatrixXd& Q, int& k, double lambda2);
  void solveBySvd(Level& L, Eigen::Ref<Eigen::VectorXd> xi, Eigen::MatrixXd& Q, int& k, double lambda2);
  void solveLevel(Level& L, const Eigen::MatrixXd& J, double activation, const Eigen::VectorXd& xdot,
                  Eigen::Ref<Eigen::VectorXd> xi, Eigen::MatrixXd& Q, int& k, double lambda2, bool need_basis);
  bool runLevels(const TaskTerm* terms, std::size_t from, Eigen::Ref<Eigen::VectorXd> xi, Eigen::MatrixXd& Q, int& k,
                 int depth, bool& rank_deficient);
  const Eigen::MatrixXd* termJacobian(Level& L, const TaskTerm& t);
  static void checkOptions(const SolverOptions& options);

  int dof_;
  SolverOptions options_;
  std::vector<Level> levels_;
  // n x n buffer; the first k_ columns are used. Mutable because the last active level's
  // directions are formed only on request (pending_level_), never in the loop.
  mutable Eigen::MatrixXd Q_;
  mutable int k_ = 0;
  mutable int pending_level_ = -1;
  int last_active_ = -1;
  mutable Eigen::MatrixXd P_;  // nullSpaceProjector(), formed on request
  std::array<Branch, kMaxBranchDepth> branches_;  // per transition depth, preallocated
  Eigen::VectorXd scales_;
  bool scaled_ = false;
};

}  // namespace kinstack
