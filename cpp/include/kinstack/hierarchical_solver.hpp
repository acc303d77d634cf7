// HierarchicalSolver: strict priorities over equalities and inequalities (hierarchical QP),
// beside the lecture's recursion (recursive_solver.hpp).
//
// The problem, in the unknowns zeta (size n):
//   level 0 (hard):  lower_0 <= zeta <= upper_0                    (never violated)
//   level k >= 1:    lower_k <= A_k zeta <= upper_k                 (lower == upper: an equality row)
// solved lexicographically (Kanoun et al. 2011; Escande, Mansard and Wieber 2014): level k
// minimises the squared violation of its rows, ||w_k||^2 with w_k the distance of A_k zeta to
// [lower_k, upper_k], among the zeta that keep every level above at its optimum; last, zeta is
// the minimum-norm vector among the optima, so the solution is unique. Only level 0 is hard and
// it always has a point (lower_0 <= upper_0), so the problem is never infeasible.
//
// Method: a primal active-set method over the whole hierarchy (Escande et al.'s iHQP), whose
// equality subproblem is exactly the lecture's recursion:
//   working set W: the rows held at one of their bounds (equality rows always);
//   1. solve the equality hierarchy of W   -> zeta*   (RecursiveSolver: the levels' rows in W,
//      the others zero; its minimum-norm least-squares solution is the lexicographic optimum);
//   2. primal step: zeta += tau (zeta* - zeta), the largest tau <= 1 that keeps every row outside
//      W inside its bounds; a row that stops the step enters W (at that bound);
//   3. at zeta*, the lexicographic multipliers, level by level: level k's gradient
//      g = A_k^T w_k (g = zeta for the minimum-norm level) is written as sum_j A_j^T mu_j over the
//      levels above, from the lowest up, with the recursion's orthonormal bases Y_j of each level
//      (Y_j^T g = (A_j Y_j)^T mu_j, since A_i has no component along Y_j for i < j); a row held at
//      its lower bound needs mu >= 0, at its upper bound mu <= 0 (only rows that the level above
//      meets exactly, w = 0: a violated row is pinned by its level's optimum); a row of level k
//      itself is wrongly held when its residual points inside its bounds. The first level with a
//      wrongly held row releases the worst one and the loop goes on; none: zeta* is optimal.
// Warm start: the working set of the previous solve (same sizes) is the first guess; a control
// loop whose active set does not change converges in one recursion and one multiplier pass.
// Degenerate inputs: a zero row, redundant rows and coincident bounds (an equality) are handled
// by the recursion's rank decision; active-set cycling is bounded by max_iterations
// (Status::IterationLimit, zeta the last iterate: level 0 holds and no row outside W was pushed
// past its bound).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "kinstack/recursive_solver.hpp"
#include "kinstack/status.hpp"

namespace kinstack {

/// One level of the hierarchical QP: the rows lower <= A zeta <= upper (A: m x n). +-inf for a
/// side without a bound; lower == upper makes the row an equality.
struct HqpLevel {
  const Eigen::MatrixXd* A = nullptr;
  const Eigen::VectorXd* lower = nullptr;
  const Eigen::VectorXd* upper = nullptr;
};

struct HqpOptions {
  /// Singular values <= tolerance count as zero (the recursion's rank decision).
  double tolerance = 1e-6;
  /// Active-set iterations (recursions) per solve before Status::IterationLimit.
  int max_iterations = 200;
  /// A row counts as inside its bounds to this much (absolute, in the row's units).
  double feasibility_tolerance = 1e-9;
  /// Multipliers and residuals of the wrong sign smaller than this are taken as zero.
  double dual_tolerance = 1e-9;
};

class HierarchicalSolver {
 public:
  /// Sizes every buffer for `dof` unknowns and levels of `level_rows` rows (level 0, the bounds
  /// on zeta, is not counted). Throws InvalidArgument for dof < 1, a level of < 0 rows or invalid
  /// options. A level of 0 rows is allowed (it is always met).
  HierarchicalSolver(int dof, const std::vector<int>& level_rows, HqpOptions options = {});

  /// Solves the hierarchy: bounds lower0 <= zeta <= upper0 (size dof; +-inf for none) and
  /// levels[0 .. numLevels()) in priority order; writes zeta. Never allocates, never throws.
  /// Status: Ok, RankDeficient (a level was met in least squares only: some of its rows held
  /// were dependent or conflicting), IterationLimit (see above); InvalidInput for a wrong size,
  /// a NaN, lower > upper, an infinite equality or an infinite entry of A (zeta is zero then).
  Status solve(const Eigen::Ref<const Eigen::VectorXd>& lower0, const Eigen::Ref<const Eigen::VectorXd>& upper0,
               const HqpLevel* levels, Eigen::Ref<Eigen::VectorXd> zeta) noexcept;

  int dof() const { return dof_; }
  int numLevels() const { return static_cast<int>(rows_.size()) - 1; }
  /// Rows of `level` (level 0: dof, the bounds).
  int levelRows(int level) const { return rows_[static_cast<std::size_t>(level)]; }
  const HqpOptions& options() const { return options_; }
  /// Throws InvalidArgument for invalid options.
  void setOptions(const HqpOptions& options);
  /// Forgets the working set (the next solve starts cold, from the equalities only).
  void resetWorkingSet();

  // The last solve's figures (level >= 1 is a level of the stack; level 0 the bounds on zeta).
  /// Active-set iterations (recursions) of the last solve.
  int iterations() const { return iterations_; }
  /// ||w_level||: the violation of the level's rows by zeta (0 when every row is met).
  double slackNorm(int level) const { return slack_[static_cast<std::size_t>(level)]; }
  /// Inequality rows of the level held at a bound in the solution (level 0: bounds on zeta).
  int activeInequalities(int level) const { return active_count_[static_cast<std::size_t>(level)]; }
  /// Rank of the level's held rows projected into what the levels above leave (the recursion's).
  int rank(int level) const { return level == 0 ? 0 : recursion_.rank(level - 1); }
  /// Factorisation of the level in the final recursion (LevelMethod; Skipped for level 0).
  LevelMethod method(int level) const { return level == 0 ? LevelMethod::Skipped : recursion_.method(level - 1); }
  /// Whether row `row` of `level` is held at a bound: -1 lower, +1 upper, 2 an equality, 0 free.
  int rowState(int level, int row) const {
    return state_[static_cast<std::size_t>(level)][static_cast<std::size_t>(row)];
  }

 private:
  // Row states of the working set.
  static constexpr signed char kFree = 0, kAtLower = -1, kAtUpper = 1, kEquality = 2;
  static void checkOptions(const HqpOptions& options);
  bool checkInput(const Eigen::Ref<const Eigen::VectorXd>& lower0, const Eigen::Ref<const Eigen::VectorXd>& upper0,
                  const HqpLevel* levels) const noexcept;
  // The rows of level k (0: the bounds), read in one place.
  double rowLower(int k, int r) const;
  double rowUpper(int k, int r) const;
  double rowTimes(int k, int r, const Eigen::VectorXd& x) const;  // A_k[r] . x
  void setState(int k, int r, signed char s);                     // and the recursion's copy of the row
  // The steps of one iteration.
  void initWorkingSet();
  bool startFrom(Eigen::VectorXd& x);
  Status fail(Eigen::Ref<Eigen::VectorXd> zeta, Status status) noexcept;
  Status solveHeld(Eigen::VectorXd& target);  // the equality hierarchy of the working set
  bool primalStep(Eigen::VectorXd& x, const Eigen::VectorXd& target);
  bool releaseWrongRow(const Eigen::VectorXd& x);
  double residual(int k, int r, const Eigen::VectorXd& x) const;  // A x - bound held
  void multiplierPass(int k, const Eigen::VectorXd& x, int& worst_level, int& worst_row, double& worst);
  void consider(int level, int row, double wrong, int& worst_level, int& worst_row, double& worst);
  void finish(const Eigen::VectorXd& x);

  int dof_;
  HqpOptions options_;
  std::vector<int> rows_;  // rows_[0] = dof (the bounds), rows_[k] = m_k
  RecursiveSolver recursion_;
  // This solve's input.
  const double* lower0_ = nullptr;
  const double* upper0_ = nullptr;
  const HqpLevel* levels_ = nullptr;
  // The working set and the recursion's levels built from it (held rows copied, the others zero).
  std::vector<std::vector<signed char>> state_;
  std::vector<std::vector<char>> locked_;  // the multiplier pass: rows a level above needs held
  std::vector<Eigen::MatrixXd> held_A_;
  std::vector<Eigen::VectorXd> held_b_;
  std::vector<int> held_count_;   // rows held per level (equalities included)
  std::vector<int> active_held_;  // rows held at a bound per level (the inequalities)
  std::vector<TaskTerm> terms_;
  bool warm_ = false;
  // Iterates and the multiplier pass's buffers.
  Eigen::VectorXd x_, target_, step_, gradient_, coef_, mu_;
  Eigen::VectorXd fixed_, scales_;  // the held bounds: z0 (their values) and the column scales (0 where held)
  Eigen::MatrixXd M_, gram_;
  std::vector<double> slack_;
  std::vector<int> active_count_;
  int iterations_ = 0;
};

}  // namespace kinstack
