// The recursive solver's workspace (kinstack::solver_detail): what RecursiveSolver preallocates
// so that solve() never allocates, and the small factor each level's path returns. Not part of
// the API: read recursive_solver.hpp for what the solver does.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <vector>

#include "kinstack/level_method.hpp"

namespace kinstack {
namespace solver_detail {

/// Levels of up to this many rows may take the certified Gram paths (and their fixed buffers).
constexpr int kSmallTask = 8;
/// Largest bound tr(G) ||L^-1||_F^2 on cond(Jbar)^2 that the Gram paths accept: the Gram matrix
/// then loses at most about eps * 1e6 ~ 2e-10 of relative accuracy.
constexpr double kMaxCertifiedCondition2 = 1e6;
/// Sweeps of the one-sided Jacobi SVD of the complement path (each d (d - 1) / 2 rotations).
constexpr int kJacobiSweeps = 30;
using SmallMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kSmallTask, kSmallTask>;

/// What a level's path returns: the level's factor Jbar = M Y^T, with Y (n x rank) an orthonormal
/// basis of the directions the level uses, already applied to the level's residual,
/// w = pinv(M) (a xdot - J zeta) (damped where the options say so), so that the recursion's step
/// "update zeta" is zeta += Y w and "extend the basis" is Q <- [Q Y] (P -= Y Y^T) for every path.
/// Y is given one of two ways:
///  - explicitly: its columns are already in the basis buffer, Q[:, k .. k + rank) (the SVD,
///    complement and eigen paths), and w holds the rank weights;
///  - through the rows of Jbar (the Gram paths, whose M is a triangular factor): Y w = Jbar^T c
///    with c = `coef` on the rank rows the level selected (its workspace's `perm`, in that
///    order), and Y itself formed only if a later level, or usedDirections(), needs it (from the
///    factor the level's workspace keeps).
struct LevelFactor {
  int rank = 0;
  double min_sv = 0.0;  ///< smallest kept singular value (a certified lower bound on the Gram paths)
  LevelMethod method = LevelMethod::Skipped;
  bool basis_formed = false;  ///< Y is in Q[:, k .. k + rank)
  bool by_rows = false;       ///< zeta += Jbar^T c (else zeta += Q[:, k .. k + rank) w)
  std::array<double, kSmallTask> coef;  // c on the selected rows (the first rank are set)
  /// No factor yet (a skipped level): rank 0, nothing formed.
  void clear() {
    rank = 0;
    min_sv = 0.0;
    method = LevelMethod::Skipped;
    basis_formed = by_rows = false;
  }
};

/// One level's buffers, sized at construction for its m rows and n unknowns.
struct LevelWorkspace {
  LevelWorkspace(int m, int n);
  bool small;  // may take the certified Gram paths (m <= kSmallTask)
  int m;
  Eigen::MatrixXd Jbar;  // m x n: J P_(i-1)
  Eigen::MatrixXd JQ;    // m x n (first k columns used): J Q
  // Gram paths: the factor L of the kept rows' Gram matrix, the reciprocals of its diagonal and
  // the kept rows (perm), so that the level's directions can be formed later.
  Eigen::Matrix<double, kSmallTask, kSmallTask> factor;
  Eigen::Matrix<double, kSmallTask, kSmallTask> gram;  // G = Jbar Jbar^T (top-left m x m)
  Eigen::SelfAdjointEigenSolver<SmallMatrix> eig;
  Eigen::MatrixXd JtU;  // n x m: Jbar^T U (eigen path)
  std::array<double, kSmallTask> dinv{};
  std::array<int, kSmallTask> perm{};
  Eigen::JacobiSVD<Eigen::MatrixXd> svd;  // SVD path
  Eigen::VectorXd residual, w;
  Eigen::MatrixXd Js;  // J D (scaled columns), when scales are set
  LevelFactor result;  // what the path returned in the last solve (rank, method, Y)
};

/// How the columns of Q enter later projections: coordinate directions +-e_c (what a joint
/// selection row, such as a joint limit, contributes: projecting it out just zeroes column c of
/// J) and the general ones, listed; the Gram paths then project with the general ones only.
struct Coordinates {
  std::vector<int> general;  // indices of the general columns of Q
  int n_general = 0;
  std::vector<char> zeroed;  // zeroed[c]: +-e_c is a column of Q
  void resize(int n) {
    general.assign(static_cast<std::size_t>(n), 0);
    zeroed.assign(static_cast<std::size_t>(n), 0);
  }
  void clear() {
    n_general = 0;
    std::fill(zeroed.begin(), zeroed.end(), 0);
  }
  void copyFrom(const Coordinates& o) {
    n_general = o.n_general;
    std::copy(o.general.begin(), o.general.begin() + o.n_general, general.begin());
    zeroed = o.zeroed;
  }
};

/// The running state of one recursion: zeta (or xi with column scales) and the basis Q (n x k,
/// the first k columns of an n x n buffer) of the directions the levels so far used.
struct Recursion {
  Eigen::Ref<Eigen::VectorXd> zeta;
  Eigen::MatrixXd& Q;
  int& k;
  Coordinates& coords;
};

/// The state of a recursion saved at a level (continuous switching restarts there).
struct Snapshot {
  Eigen::VectorXd zeta;
  Eigen::MatrixXd Q;
  int k = 0;
  Coordinates coords;
};

/// The complement path's buffers: the free coordinates, the Householder QR of Q's general columns
/// on them (reflectors below the diagonal, coefficients tau), the basis N of the directions left,
/// J N and its right singular vectors (fixed maximum size: no heap).
struct ComplementWorkspace {
  std::vector<int> free;
  Eigen::MatrixXd qr, basis;
  Eigen::VectorXd tau;
  SmallMatrix JN, JV;
};

/// What rank(), minSingularValue() and method() report for a level.
struct LevelInfo {
  int rank = 0;
  double min_sv = 0.0;
  LevelMethod method = LevelMethod::Skipped;
};

}  // namespace solver_detail
}  // namespace kinstack
