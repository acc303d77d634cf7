// The extended recursive task-priority algorithm (lecture 4, section 1.4), the recursion itself:
//   for each level i (skipped when inactive): project and factor Jbar_i = J_i P_(i-1) = M Y^T
//   (one of the paths), update zeta (zeta += Y pinv(M) residual), extend the basis (P -= Y Y^T);
// and, for tasks in transition, the blend of the discrete configurations (TaskTerm).
#include <algorithm>
#include <cmath>
#include <string>

#include "kinstack/errors.hpp"
#include "kinstack/recursive_solver.hpp"

namespace kinstack {

namespace {
// Finite check of a whole matrix at the cost of a sum: a finite sum means finite entries
// (a NaN or an infinity would propagate); only an overflowing sum needs the entry-wise check.
template <typename Derived>
bool allFiniteFast(const Eigen::DenseBase<Derived>& a) {
  return std::isfinite(a.sum()) || a.allFinite();
}
}  // namespace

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
  reported_.assign(levels_.size(), solver_detail::LevelInfo{});
  snapshots_.resize(levels_.size());
  for (auto& sn : snapshots_) {
    sn.zeta = Eigen::VectorXd::Zero(dof);
    sn.Q = Eigen::MatrixXd::Zero(dof, dof);
    sn.coords.resize(dof);
  }
  on_.assign(levels_.size(), 1);
  work_zeta_ = blend_ = Eigen::VectorXd::Zero(dof);
  work_Q_ = Eigen::MatrixXd::Zero(dof, dof);
  complement_.qr = complement_.basis = Eigen::MatrixXd::Zero(dof, dof);
  complement_.tau = Eigen::VectorXd::Zero(dof);
  complement_.free.assign(static_cast<std::size_t>(dof), 0);
  complement_.JN.resize(solver_detail::kSmallTask, std::min(dof, solver_detail::kSmallTask));
  coords_.resize(dof);
  work_coords_.resize(dof);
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

void RecursiveSolver::report(std::size_t levels) {
  for (std::size_t i = 0; i < levels; ++i) {
    const LevelFactor& f = levels_[i].result;
    reported_[i] = {f.rank, f.min_sv, f.method};
  }
}

void RecursiveSolver::factorLevel(Level& L, const TaskTerm& t, Recursion r, LevelFactor& f) {
  const Eigen::MatrixXd& J = *termJacobian(L, t);
  const double activation = t.regularized ? (t.activation < 0 ? -1.0 : 1.0) : t.activation;
  if (L.small) {
    if (L.m > dof_ - r.k) {
      // More rows than directions left (a posture under a pose, a pose under joint limits): the
      // rows are dependent, so no Gram factor is tried; the SVD of the small m x (n - k) matrix
      // J N is exact and cheaper than a pivoted factorisation of the m x m Gram matrix.
      solveInComplement(L, J, activation, *t.xdot, r, f);
      return;
    }
    // The Gram kernels project as they go; when no certificate holds, Jbar and the residual are
    // already formed for the other paths.
    if (solveCertified(L, J, activation, *t.xdot, r, f)) return;
    if (solveByEigen(L, r, f)) return;  // (a path that fails leaves f as it found it)
  } else {
    project(L, J, activation, *t.xdot, r);
  }
  solveBySvd(L, r, f);
}

void RecursiveSolver::solveLevel(Level& L, const TaskTerm& t, Recursion r, bool need_basis) {
  LevelFactor& f = L.result;  // cleared by runLevels
  if (r.k >= dof_) {
    // The levels above used every direction: Jbar = J (I - Q Q^T) is zero up to rounding, and every
    // path caps the rank at n - k = 0 anyway. Nothing to factorise.
    f.method = LevelMethod::Cholesky;
    return;
  }
  factorLevel(L, t, r, f);
  updateZeta(f, L, r);
  // Nothing below the last active level reads its directions: where a path has not formed them,
  // they are formed only if nullSpaceProjector() or usedDirections() asks.
  if (f.rank > 0 && (f.basis_formed || need_basis)) extendBasis(f, L, r.Q, r.k, r.coords);
}

void RecursiveSolver::runLevels(const TaskTerm* terms, std::size_t from, Recursion r, bool snapshots) {
  deferred_ = -1;
  for (std::size_t i = from; i < levels_.size(); ++i) {
    Level& L = levels_[i];
    const TaskTerm& t = terms[i];
    L.result.clear();
    if (snapshots && snap_[i]) {  // where a later configuration will start again
      solver_detail::Snapshot& sn = snapshots_[i];
      sn.zeta = r.zeta;
      sn.Q.leftCols(r.k) = r.Q.leftCols(r.k);
      sn.k = r.k;
      sn.coords.copyFrom(r.coords);
    }
    if (!isActive(t) || (inTransition(t) && !on_[i])) continue;  // the lecture's "task is omitted"
    const bool defer = static_cast<int>(i) == last_active_;
    solveLevel(L, t, r, !defer);
    if (defer && L.result.rank > 0 && !L.result.basis_formed) deferred_ = static_cast<int>(i);
    if (first_nonfinite_ < 0 && !std::isfinite(r.zeta.sum())) first_nonfinite_ = static_cast<int>(i);
  }
}

const Eigen::MatrixXd* RecursiveSolver::termJacobian(Level& L, const TaskTerm& t) {
  // With column scales the recursion runs on J D in xi; J D xi = J zeta keeps the residuals right.
  if (!scaled_) return t.J;
  L.Js.noalias() = *t.J * scales_.asDiagonal();
  return &L.Js;
}

void RecursiveSolver::completeBasis() {
  if (pending_level_ < 0) return;
  const Level& L = levels_[static_cast<std::size_t>(pending_level_)];
  extendBasis(L.result, L, Q_, k_, coords_);
  pending_level_ = -1;
}

const Eigen::MatrixXd& RecursiveSolver::nullSpaceProjector() {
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
      const solver_detail::Snapshot& sn = snapshots_[from];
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
      if (deferred_ >= 0) {
        const Level& L = levels_[static_cast<std::size_t>(deferred_)];
        extendBasis(L.result, L, work_Q_, k, work_coords_);
      }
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
      std::fill(reported_.begin(), reported_.end(), solver_detail::LevelInfo{});  // nothing was solved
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
    const solver_detail::LevelInfo& info = reported_[i];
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
