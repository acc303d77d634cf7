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
// pinv is the Moore-Penrose pseudo-inverse of the truncated SVD of Jbar_i = U S V^T: singular
// values <= `tolerance` count as zero, in the velocity update and in the projector alike. What
// is guaranteed: the rank decision and zeta are those of a truncated SVD of Jbar_i itself (to
// rounding, about 1e-9 relative), at any scale and conditioning. Each level runs four named
// steps (project, factor, decide the rank, update zeta and extend the basis) on one of two paths:
//  - certified fast path (levels of up to kSmallTask rows): rows that the levels above have
//    annihilated (zero up to the rounding of the projection, and below tolerance / 1000) are
//    left out, and the Gram matrix of the kept rows is factorised, G_kept = L L^T (as U D U^T).
//    It is used only when a rounding-aware certificate proves that it gives the SVD's numbers:
//    sigma_min^2 >= 1 / ||L^-1||_F^2 - c eps tr(G) > tolerance^2, and the conditioning bound
//    tr(G) ||L^-1||_F^2 >= cond(Jbar_kept)^2 is at most kMaxCertifiedCondition2, so that
//    squaring the condition number costs at most about 1e-9 of relative accuracy. Then
//    pinv = B^T L^-1 with B = L^-1 Jbar_kept (orthonormal rows), and P -= B^T B.
//    A rank-deficient level (dependent rows, e.g. a pose task with fewer DOF left than rows)
//    takes the eigen-decomposition G = U S^2 U^T instead, under the same kind of certificate:
//    every eigenvalue farther than the rounding c eps tr(G) from tolerance^2, and the kept ones
//    with tr(G) / (s_r^2 - s_(r+1)^2) <= kMaxCertifiedCondition2; then V_r = Jbar^T U_r S_r^-1.
//    When the level has more rows than the d = n - k directions left (a pose task below joint
//    limits that took most DOF), neither factorisation of the Gram matrix is tried: the SVD runs
//    on the small m x d matrix J N instead, where N (n x d, from a Householder QR of Q) is an
//    orthonormal basis of the directions left, so Jbar = J N N^T has the singular values of J N
//    and V = N V_(J N) (one-sided Jacobi SVD of J N). This is an exact route too (no squared
//    condition number).
//  - exact path (any other level): Jacobi SVD of Jbar_i itself (Eigen's JacobiSVD, with its
//    QR preconditioner; singular values to eps ||J|| absolute accuracy).
// Every path returns the same small factor of its level (solver/workspace.hpp, LevelFactor): rank,
// smallest kept singular value, method, the level's directions Y and w = pinv(M) residual, where
// Jbar = M Y^T; one updateZeta (zeta += Y w) and one extendBasis (Q <- [Q Y]) serve them all. The
// recursion is cpp/src/solver/recursion.cpp, each path a file beside it (gram_path.cpp,
// eigen_path.cpp, complement_path.cpp, svd_path.cpp).
// method(i) tells which path solved level i. The projector is never formed in the loop:
// P_i = I - Q Q^T, where the columns of Q are the orthonormal directions V_r (or B^T) that the
// levels above have used, so Jbar = J - (J Q) Q^T costs 2 m n k rather than m n^2.
// With damping lambda > 0 the velocity update uses damped least squares over the kept singular
// values, V_r diag(s / (s^2 + lambda^2)) U_r^T, while the projector stays exact: a level can act
// only in directions that it also removes from the levels below, so strict priority holds
// (directions that the levels above have used up carry singular values at rounding level,
// below the tolerance, and are never damped-inverted).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "kinstack/level_method.hpp"
#include "kinstack/solver/workspace.hpp"
#include "kinstack/status.hpp"

namespace kinstack {

/// One level of the stack as the solver sees it: J_i (m_i x n), xdot_i (m_i)
/// and the activation a_i (0 skips the task; equality tasks use 1).
///
/// A regularised level (continuous task switching) has a weight w in [0, 1]: w = 0 omits it,
/// w = 1 is the lecture's level, and 0 < w < 1 marks a set task in transition. With t tasks in
/// transition, of weights w_(1) >= ... >= w_(t) (and w_(0) = 1, w_(t+1) = 0), the command is the
/// "layer-cake" blend of t + 1 discrete solves,
///   zeta = sum_j (w_(j) - w_(j+1)) zeta(C_j),
/// where configuration C_j has the j most active transitioning tasks on and the others off. Each
/// task is on with total weight w_i; zeta is continuous in every weight (a configuration's
/// coefficient vanishes exactly when two weights cross or a weight reaches 0 or 1); each branch is
/// the exact discrete algorithm, so nothing is amplified while a task fades (scaling only the
/// projector, P -= w V V^T, would leave directions with singular values of order (1 - w) for the
/// lower levels to invert); and the cost is at most t + 1 solves of the levels from the first task
/// in transition down (for one task in transition: the blend of the stack with it on and off).
/// A term is active when a != 0 and, if regularised, w > 0; only active terms are read.
struct TaskTerm {
  const Eigen::MatrixXd* J = nullptr;
  const Eigen::VectorXd* xdot = nullptr;
  double activation = 1.0;
  double weight = 1.0;
  bool regularized = false;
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
  /// Rank of Jbar_i in the last solve (0 for skipped tasks). With tasks in transition
  /// (continuous switching) the per-level figures are those of the configuration with the
  /// largest blend coefficient.
  int rank(int task) const { return reported_[static_cast<std::size_t>(task)].rank; }
  /// Smallest kept singular value of Jbar_i in the last solve (0 if none): exact on the SVD
  /// path, a certified lower bound on the fast path (within a factor sqrt(m)).
  double minSingularValue(int task) const { return reported_[static_cast<std::size_t>(task)].min_sv; }
  /// Factorisation used for level `task` in the last solve.
  LevelMethod method(int task) const { return reported_[static_cast<std::size_t>(task)].method; }
  /// The first level whose update made zeta non-finite (overflow) in the last solve, -1 if none.
  int firstNonFiniteLevel() const { return first_nonfinite_; }
  /// Tasks in transition (0 < w < 1) in the last solve, and the discrete solves it ran.
  int transitions() const { return transitions_; }
  int configurations() const { return configurations_; }
  /// The projector P_k = I - Q Q^T after the last solve (n x n), in the scaled coordinates
  /// xi = D^-1 zeta when column scales are set. Formed on request (it allocates nothing, but
  /// costs n^2 k): the loop itself never needs it. Not const: it may first form the last level's
  /// directions, which solve() leaves unformed (nothing below that level reads them).
  const Eigen::MatrixXd& nullSpaceProjector();
  /// Q (n x k): an orthonormal basis of the directions used by the levels of the last solve
  /// (k = sum of their ranks); P_k = I - Q Q^T. Not const, as nullSpaceProjector().
  Eigen::Block<const Eigen::MatrixXd, Eigen::Dynamic, Eigen::Dynamic, true> usedDirections() {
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
  using Level = solver_detail::LevelWorkspace;
  using LevelFactor = solver_detail::LevelFactor;
  using Recursion = solver_detail::Recursion;
  using Coordinates = solver_detail::Coordinates;
  static bool isActive(const TaskTerm& t) { return t.activation != 0.0 && !(t.regularized && t.weight <= 0.0); }
  static bool inTransition(const TaskTerm& t) { return isActive(t) && t.regularized && t.weight < 1.0; }
  static void checkOptions(const SolverOptions& options);

  // The recursion (solver/recursion.cpp). runLevels: the levels from `from` down of one
  // discrete configuration (tasks in transition on where on_[i]); the last active level's
  // directions are left unformed when its path allows (deferred_ names it); with `snapshots`, the
  // state is saved where snap_[i], at the levels where a later configuration starts again.
  void runLevels(const TaskTerm* terms, std::size_t from, Recursion r, bool snapshots);
  // One level: project and factor (one of the paths), update zeta, extend the basis.
  void solveLevel(Level& L, const TaskTerm& t, Recursion r, bool need_basis);
  void factorLevel(Level& L, const TaskTerm& t, Recursion r, LevelFactor& f);
  void solveBlended(const TaskTerm* terms, Eigen::Ref<Eigen::VectorXd> zeta);
  const Eigen::MatrixXd* termJacobian(Level& L, const TaskTerm& t);
  void report(std::size_t levels);  // the levels' figures into what rank(), method() ... report
  void completeBasis();             // forms the deferred level's directions into Q_

  // The two steps every path shares (solver/level_update.cpp): zeta += Y w, and Q <- [Q Y]
  // (P -= Y Y^T), recording in `coords` how the new columns enter later projections.
  static void updateZeta(const LevelFactor& f, const Level& L, Recursion r);
  static void extendBasis(const LevelFactor& f, const Level& L, Eigen::MatrixXd& Q, int& k, Coordinates& coords);
  static void formBasis(const Level& L, double* BT);  // Y = Jbar_kept^T L11^-T (the Gram paths)

  // The paths. Each projects (or finds Jbar projected) and factors its level into f.
  // Gram (gram_path.cpp): a one-row level, or the certified Cholesky of the kept rows' Gram
  // matrix; false when no certificate holds (Jbar and the residual are then formed).
  bool solveCertified(Level& L, const Eigen::MatrixXd& J, double activation, const Eigen::VectorXd& xdot, Recursion r,
                      LevelFactor& f);
  void solveOneRow(Level& L, const Eigen::MatrixXd& J, double activation, const Eigen::VectorXd& xdot, Recursion r,
                   LevelFactor& f);
  // Eigen (eigen_path.cpp): the eigen-decomposition of the Gram matrix, certified, else false.
  bool solveByEigen(Level& L, Recursion r, LevelFactor& f);
  // Complement (complement_path.cpp): a small level with more rows than directions left, by the
  // SVD of J N (N an orthonormal basis of the directions left).
  void solveInComplement(Level& L, const Eigen::MatrixXd& J, double activation, const Eigen::VectorXd& xdot, Recursion r,
                         LevelFactor& f);
  int complementBasis(Recursion r);  // N into complement_.basis; returns the free coordinates' count or -1
  void jacobiSvd(Eigen::Index m, Eigen::Index d, std::array<int, solver_detail::kSmallTask>& order,
                 std::array<double, solver_detail::kSmallTask>& sv);
  // SVD (svd_path.cpp): Jacobi SVD of Jbar itself, the exact path for any level.
  void project(Level& L, const Eigen::MatrixXd& J, double activation, const Eigen::VectorXd& xdot, Recursion r);
  // residual = a_i xdot_i - J_i zeta_(i-1), the step project() and the complement path share.
  static void formResidual(Level& L, const Eigen::MatrixXd& J, double activation, const Eigen::VectorXd& xdot,
                           Recursion r);
  void solveBySvd(Level& L, Recursion r, LevelFactor& f);

  int dof_;
  SolverOptions options_;
  std::vector<Level> levels_;
  // The basis of the last solve: the n x n buffer Q_ (first k_ columns used) and how its columns
  // enter projections; pending_level_ names the level whose directions are not yet in it.
  Eigen::MatrixXd Q_;
  int k_ = 0;
  Coordinates coords_;
  int pending_level_ = -1;
  int last_active_ = -1;
  int first_nonfinite_ = -1;
  int transitions_ = 0, configurations_ = 0;
  Eigen::MatrixXd P_;  // nullSpaceProjector(), formed on request
  solver_detail::ComplementWorkspace complement_;
  std::vector<solver_detail::LevelInfo> reported_;
  // Continuous switching: tasks in transition by decreasing weight, which are on in the
  // configuration being solved, its working state, and the state saved at each level.
  std::vector<int> order_;
  std::vector<char> on_, snap_;
  std::vector<int> run_config_;         // the configurations solved, in order
  std::vector<std::size_t> run_from_;  // the level each of them starts again from
  int deferred_ = -1;
  Eigen::VectorXd work_zeta_, blend_;
  Eigen::MatrixXd work_Q_;
  Coordinates work_coords_;
  std::vector<solver_detail::Snapshot> snapshots_;
  Eigen::VectorXd scales_;
  bool scaled_ = false;
};

}  // namespace kinstack
