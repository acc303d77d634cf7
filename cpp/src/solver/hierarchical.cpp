// The hierarchical QP (hierarchical_solver.hpp): a primal active-set method whose equality
// subproblem is the lecture's recursion. Read the header first; this file follows its steps.
//
// Level 0 (the bounds on zeta) is not a level of the recursion: a bound held fixes its
// coordinate, zeta_j = b_j, so the recursion runs over the free coordinates only (column scale 0
// for the fixed ones, as in an arm-only update) on the levels' rows shifted by the fixed part,
// A (z0 + xi) = b  <=>  A xi = b - A z0 (z0: the held bounds' values, zero elsewhere). The
// multiplier of a held bound is then what is left of a level's gradient in its coordinate once
// the levels above have taken their part.
#include "kinstack/hierarchical_solver.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>

#include "kinstack/errors.hpp"

namespace kinstack {

namespace {

std::vector<int> rowsOfLevels(int dof, const std::vector<int>& level_rows) {
  if (dof < 1) throw InvalidArgument("HierarchicalSolver: dof must be >= 1, received " + std::to_string(dof));
  std::vector<int> rows{dof};
  for (std::size_t k = 0; k < level_rows.size(); ++k) {
    if (level_rows[k] < 0) {
      throw InvalidArgument("HierarchicalSolver: level " + std::to_string(k + 1) + " has " +
                            std::to_string(level_rows[k]) + " rows; expected >= 0");
    }
    rows.push_back(level_rows[k]);
  }
  return rows;
}

// The recursion's levels: one per level of the stack, at least one row each (a level of 0 rows
// is a zero row that is never held).
std::vector<int> recursionDims(const std::vector<int>& rows) {
  std::vector<int> dims;
  for (std::size_t k = 1; k < rows.size(); ++k) dims.push_back(std::max(rows[k], 1));
  if (dims.empty()) dims.push_back(1);
  return dims;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

HierarchicalSolver::HierarchicalSolver(int dof, const std::vector<int>& level_rows, HqpOptions options)
    : dof_(dof),
      options_(options),
      rows_(rowsOfLevels(dof, level_rows)),
      recursion_(dof, recursionDims(rows_), SolverOptions{0.0, options.tolerance}),
      x_(Eigen::VectorXd::Zero(dof)),
      target_(Eigen::VectorXd::Zero(dof)),
      step_(Eigen::VectorXd::Zero(dof)),
      gradient_(Eigen::VectorXd::Zero(dof)),
      coef_(Eigen::VectorXd::Zero(dof)),
      mu_(Eigen::VectorXd::Zero(dof)),
      fixed_(Eigen::VectorXd::Zero(dof)),
      scales_(Eigen::VectorXd::Ones(dof)),
      gram_(Eigen::MatrixXd::Zero(dof, dof)),
      slack_(rows_.size(), 0.0),
      active_count_(rows_.size(), 0) {
  checkOptions(options);
  int widest = 1;
  for (std::size_t k = 0; k < rows_.size(); ++k) {
    state_.emplace_back(static_cast<std::size_t>(rows_[k]), kFree);
    locked_.emplace_back(static_cast<std::size_t>(rows_[k]), 0);
    if (k == 0) continue;
    widest = std::max(widest, rows_[k]);
    held_A_.push_back(Eigen::MatrixXd::Zero(std::max(rows_[k], 1), dof));
    held_b_.push_back(Eigen::VectorXd::Zero(std::max(rows_[k], 1)));
  }
  if (held_A_.empty()) {  // no level: the recursion still has one (empty) level to run
    held_A_.push_back(Eigen::MatrixXd::Zero(1, dof));
    held_b_.push_back(Eigen::VectorXd::Zero(1));
  }
  held_count_.assign(rows_.size(), 0);
  active_held_.assign(rows_.size(), 0);
  mu_.resize(std::max(widest, dof));
  M_ = Eigen::MatrixXd::Zero(widest, dof);
  for (std::size_t k = 0; k < held_A_.size(); ++k) {
    TaskTerm t;
    t.J = &held_A_[k];
    t.xdot = &held_b_[k];
    t.activation = 0.0;
    terms_.push_back(t);
  }
}

void HierarchicalSolver::checkOptions(const HqpOptions& o) {
  if (!std::isfinite(o.tolerance) || o.tolerance < 0) {
    throw InvalidArgument("HierarchicalSolver: tolerance must be finite and >= 0, received " + std::to_string(o.tolerance));
  }
  if (o.max_iterations < 1) {
    throw InvalidArgument("HierarchicalSolver: max_iterations must be >= 1, received " + std::to_string(o.max_iterations));
  }
  for (const auto& [what, v] : {std::pair<const char*, double>{"feasibility_tolerance", o.feasibility_tolerance},
                                std::pair<const char*, double>{"dual_tolerance", o.dual_tolerance}}) {
    if (!std::isfinite(v) || v < 0) {
      throw InvalidArgument(std::string("HierarchicalSolver: ") + what + " must be finite and >= 0, received " +
                            std::to_string(v));
    }
  }
}

void HierarchicalSolver::setOptions(const HqpOptions& options) {
  checkOptions(options);
  recursion_.setOptions(SolverOptions{0.0, options.tolerance});
  options_ = options;
}

void HierarchicalSolver::resetWorkingSet() { warm_ = false; }

// --- The rows, read in one place ---

double HierarchicalSolver::rowLower(int k, int r) const {
  return k == 0 ? lower0_[r] : (*levels_[k - 1].lower)[r];
}

double HierarchicalSolver::rowUpper(int k, int r) const {
  return k == 0 ? upper0_[r] : (*levels_[k - 1].upper)[r];
}

double HierarchicalSolver::rowTimes(int k, int r, const Eigen::VectorXd& x) const {
  if (k == 0) return x[r];
  const Eigen::MatrixXd& A = *levels_[k - 1].A;
  const Eigen::Index m = A.rows();
  const double* a = A.data() + r;
  double sum = 0.0;
  for (Eigen::Index c = 0; c < dof_; ++c) sum += a[c * m] * x[c];
  return sum;
}

double HierarchicalSolver::residual(int k, int r, const Eigen::VectorXd& x) const {
  const signed char s = state_[static_cast<std::size_t>(k)][static_cast<std::size_t>(r)];
  return rowTimes(k, r, x) - (s == kAtUpper ? rowUpper(k, r) : rowLower(k, r));
}

void HierarchicalSolver::setState(int k, int r, signed char s) {
  signed char& old = state_[static_cast<std::size_t>(k)][static_cast<std::size_t>(r)];
  held_count_[static_cast<std::size_t>(k)] += (s != kFree) - (old != kFree);
  active_held_[static_cast<std::size_t>(k)] += (s == kAtLower || s == kAtUpper) - (old == kAtLower || old == kAtUpper);
  old = s;
  if (k == 0) {  // a bound: its coordinate is fixed (scale 0) at the bound's value
    scales_[r] = s == kFree ? 1.0 : 0.0;
    fixed_[r] = s == kFree ? 0.0 : (s == kAtUpper ? upper0_[r] : lower0_[r]);
    return;
  }
  Eigen::MatrixXd& H = held_A_[static_cast<std::size_t>(k - 1)];
  if (s == kFree) {
    H.row(r).setZero();
  } else {
    H.row(r) = levels_[k - 1].A->row(r);
  }
  terms_[static_cast<std::size_t>(k - 1)].activation = held_count_[static_cast<std::size_t>(k)] > 0 ? 1.0 : 0.0;
}

// --- Input ---

bool HierarchicalSolver::checkInput(const Eigen::Ref<const Eigen::VectorXd>& lower0,
                                    const Eigen::Ref<const Eigen::VectorXd>& upper0,
                                    const HqpLevel* levels) const noexcept {
  if (lower0.size() != dof_ || upper0.size() != dof_) return false;
  for (Eigen::Index j = 0; j < dof_; ++j) {
    if (std::isnan(lower0[j]) || std::isnan(upper0[j]) || lower0[j] > upper0[j] || lower0[j] == kInf ||
        upper0[j] == -kInf) {
      return false;
    }
  }
  if (numLevels() > 0 && levels == nullptr) return false;
  for (int k = 1; k <= numLevels(); ++k) {
    const HqpLevel& L = levels[k - 1];
    const int m = rows_[static_cast<std::size_t>(k)];
    if (L.A == nullptr || L.lower == nullptr || L.upper == nullptr) return false;
    if (L.A->rows() != m || L.A->cols() != dof_ || L.lower->size() != m || L.upper->size() != m) return false;
    if (!L.A->allFinite()) return false;
    for (int r = 0; r < m; ++r) {
      const double lo = (*L.lower)[r], hi = (*L.upper)[r];
      if (std::isnan(lo) || std::isnan(hi) || lo > hi || lo == kInf || hi == -kInf) return false;
      if (lo == hi && !std::isfinite(lo)) return false;
    }
  }
  return true;
}

// --- The steps ---

void HierarchicalSolver::initWorkingSet() {
  // The equalities, and the warm start's held rows (where the previous solve's still are rows
  // with that bound); a bound that excludes 0 is held from the start.
  std::fill(held_count_.begin(), held_count_.end(), 0);
  std::fill(active_held_.begin(), active_held_.end(), 0);
  for (int k = 0; k <= numLevels(); ++k) {
    for (int r = 0; r < rows_[static_cast<std::size_t>(k)]; ++r) {
      signed char& state = state_[static_cast<std::size_t>(k)][static_cast<std::size_t>(r)];
      const double lo = rowLower(k, r), hi = rowUpper(k, r);
      signed char s = warm_ ? state : kFree;
      if (lo == hi) {
        s = kEquality;
      } else if (s == kEquality || (s == kAtLower && lo == -kInf) || (s == kAtUpper && hi == kInf)) {
        s = kFree;
      }
      if (k == 0 && lo > 0.0) s = kAtLower;
      if (k == 0 && hi < 0.0) s = kAtUpper;
      state = kFree;  // counted anew by setState, which also copies the row (J changes every cycle)
      setState(k, r, s);
    }
  }
}

bool HierarchicalSolver::startFrom(Eigen::VectorXd& x) {
  // x (the held bounds' values, 0 or the warm start's solution elsewhere) brought into the
  // bounds, each bound that moves it held; then every free row that x violates is held on its
  // side, so that the primal steps keep all other rows met. Returns whether the set changed.
  bool changed = false;
  const double tol = options_.feasibility_tolerance;
  for (int j = 0; j < dof_; ++j) {
    const signed char s = state_[0][static_cast<std::size_t>(j)];
    const signed char side = x[j] < lower0_[j] - tol ? kAtLower : (x[j] > upper0_[j] + tol ? kAtUpper : kFree);
    if (s == kFree && side != kFree) {
      setState(0, j, side);
      changed = true;
    }
    // Held: the bound's value; free: within the bounds (a rounding's excess clipped).
    x[j] = state_[0][static_cast<std::size_t>(j)] != kFree ? fixed_[j] : std::min(std::max(x[j], lower0_[j]), upper0_[j]);
  }
  for (int k = 1; k <= numLevels(); ++k) {
    for (int r = 0; r < rows_[static_cast<std::size_t>(k)]; ++r) {
      if (state_[static_cast<std::size_t>(k)][static_cast<std::size_t>(r)] != kFree) continue;
      const double v = rowTimes(k, r, x);
      if (v < rowLower(k, r) - tol) {
        setState(k, r, kAtLower);
        changed = true;
      } else if (v > rowUpper(k, r) + tol) {
        setState(k, r, kAtUpper);
        changed = true;
      }
    }
  }
  return changed;
}

Status HierarchicalSolver::solveHeld(Eigen::VectorXd& target) {
  // The equality hierarchy of the working set: the recursion over the free coordinates on the
  // held rows' values shifted by the fixed coordinates' part, then zeta = z0 + xi.
  const bool any_fixed = held_count_[0] > 0;
  for (int k = 1; k <= numLevels(); ++k) {
    Eigen::VectorXd& b = held_b_[static_cast<std::size_t>(k - 1)];
    for (int r = 0; r < rows_[static_cast<std::size_t>(k)]; ++r) {
      const signed char s = state_[static_cast<std::size_t>(k)][static_cast<std::size_t>(r)];
      if (s == kFree) {
        b[r] = 0.0;
        continue;
      }
      b[r] = (s == kAtUpper ? rowUpper(k, r) : rowLower(k, r)) - (any_fixed ? rowTimes(k, r, fixed_) : 0.0);
    }
  }
  if (any_fixed) {
    recursion_.setColumnScalesUnchecked(scales_);
  } else {
    recursion_.clearColumnScales();
  }
  const Status st = recursion_.solve(terms_.data(), target);
  if (isFailure(st)) return st;
  if (any_fixed) target += fixed_;
  return st;
}

bool HierarchicalSolver::primalStep(Eigen::VectorXd& x, const Eigen::VectorXd& target) {
  // From x towards target, as far as the rows outside the working set stay met; the first row
  // that would be pushed past a bound stops the step and is held there.
  step_ = target - x;
  double tau = 1.0;
  int block_level = -1, block_row = -1;
  signed char block_side = kFree;
  for (int k = 0; k <= numLevels(); ++k) {
    for (int r = 0; r < rows_[static_cast<std::size_t>(k)]; ++r) {
      if (state_[static_cast<std::size_t>(k)][static_cast<std::size_t>(r)] != kFree) continue;
      const double v = rowTimes(k, r, step_);
      if (v == 0.0) continue;
      const double ax = rowTimes(k, r, x);
      const double lo = rowLower(k, r), hi = rowUpper(k, r);
      const double t = v < 0.0 ? (lo == -kInf ? kInf : (lo - ax) / v) : (hi == kInf ? kInf : (hi - ax) / v);
      // Only a row that the full step would push past its bound can stop the step.
      const bool crosses = v < 0.0 ? ax + v < lo - options_.feasibility_tolerance : ax + v > hi + options_.feasibility_tolerance;
      if (!crosses) continue;
      const double tc = std::max(0.0, t);
      if (block_level < 0 || tc < tau) {
        tau = tc;
        block_level = k;
        block_row = r;
        block_side = v < 0.0 ? kAtLower : kAtUpper;
      }
    }
  }
  if (block_level < 0) {
    x = target;
    return false;
  }
  x.noalias() += tau * step_;
  setState(block_level, block_row, block_side);
  return true;
}

bool HierarchicalSolver::releaseWrongRow(const Eigen::VectorXd& x) {
  // Level by level (the minimum-norm level last): the first level with a row held on the wrong
  // side releases its worst one.
  const int p = numLevels();
  for (auto& level : locked_) std::fill(level.begin(), level.end(), 0);
  for (int k = 1; k <= p + 1; ++k) {
    int worst_level = -1, worst_row = -1;
    double worst = options_.dual_tolerance;
    gradient_.setZero();
    if (k <= p) {
      for (int r = 0; r < rows_[static_cast<std::size_t>(k)]; ++r) {
        const signed char s = state_[static_cast<std::size_t>(k)][static_cast<std::size_t>(r)];
        if (s == kFree) continue;
        const double w = residual(k, r, x);
        gradient_.noalias() += w * levels_[k - 1].A->row(r).transpose();
        // Its own row held at a bound that zeta would rather leave inwards.
        if (s == kAtLower || s == kAtUpper) consider(k, r, s == kAtLower ? w : -w, worst_level, worst_row, worst);
      }
    } else {
      gradient_ = x;  // the minimum-norm level: 1/2 |zeta|^2
    }
    multiplierPass(k, x, worst_level, worst_row, worst);
    if (worst_level >= 0) {
      // Released; a two-sided row whose residual crossed its interval is held at the other side.
      const double v = rowTimes(worst_level, worst_row, x), tol = options_.feasibility_tolerance;
      const signed char other = v < rowLower(worst_level, worst_row) - tol   ? kAtLower
                                : v > rowUpper(worst_level, worst_row) + tol ? kAtUpper
                                                                              : kFree;
      setState(worst_level, worst_row, other);
      return true;
    }
  }
  return false;
}

void HierarchicalSolver::multiplierPass(int k, const Eigen::VectorXd& x, int& worst_level, int& worst_row,
                                        double& worst) {
  // gradient_ = sum over the levels j < k of A_j^T mu_j (held rows), solved from level k - 1 up:
  // Y_j^T g = (A_j Y_j)^T mu_j, mu_j the minimum-norm solution M (M^T M)^-1 Y_j^T g with
  // M = A_j Y_j; then g -= A_j^T mu_j. What is left lies in the fixed coordinates: the bounds'.
  // Nothing to learn when no row above is held at a bound (the equalities' multipliers have no
  // sign to check), or when level k has no gradient.
  int candidates = 0;
  for (int j = 0; j < k; ++j) candidates += active_held_[static_cast<std::size_t>(j)];
  if (candidates == 0 || gradient_.lpNorm<Eigen::Infinity>() <= options_.dual_tolerance) return;
  const auto Q = recursion_.usedDirections();
  int offset = 0;
  for (int j = 1; j < k; ++j) offset += recursion_.rank(j - 1);
  for (int j = k - 1; j >= 1; --j) {
    const int rj = recursion_.rank(j - 1);
    offset -= rj;
    if (rj == 0) continue;
    const int m = rows_[static_cast<std::size_t>(j)];
    const Eigen::MatrixXd& H = held_A_[static_cast<std::size_t>(j - 1)];
    auto Y = Q.middleCols(offset, rj);
    auto M = M_.topLeftCorner(m, rj);
    M.noalias() = H.topRows(m) * Y;
    auto c = coef_.head(rj);
    c.noalias() = Y.transpose() * gradient_;
    auto G = gram_.topLeftCorner(rj, rj);
    G.noalias() = M.transpose() * M;
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(G);  // in place: factors G where it is, allocates nothing
    if (llt.info() != Eigen::Success) continue;
    llt.solveInPlace(c);
    auto mu = mu_.head(m);
    mu.noalias() = M * c;
    gradient_.noalias() -= H.topRows(m).transpose() * mu;
    for (int r = 0; r < m; ++r) {
      const signed char s = state_[static_cast<std::size_t>(j)][static_cast<std::size_t>(r)];
      if (s != kAtLower && s != kAtUpper) continue;
      const double w = residual(j, r, x);
      if (std::abs(w) > options_.feasibility_tolerance) continue;  // violated: pinned by its level's optimum
      consider(j, r, s == kAtLower ? -mu[r] : mu[r], worst_level, worst_row, worst);
    }
  }
  for (int r = 0; r < dof_; ++r) {  // the bounds: mu_r = what is left of g in coordinate r
    const signed char s = state_[0][static_cast<std::size_t>(r)];
    if (s != kAtLower && s != kAtUpper) continue;
    consider(0, r, s == kAtLower ? -gradient_[r] : gradient_[r], worst_level, worst_row, worst);
  }
}

void HierarchicalSolver::consider(int j, int r, double wrong, int& worst_level, int& worst_row, double& worst) {
  // The lexicographic sign condition: a held row is needed by the first level at which its
  // multiplier is not zero if the sign is right there (then it stays held for every level
  // below: locked), and wrongly held if the sign is wrong.
  char& locked = locked_[static_cast<std::size_t>(j)][static_cast<std::size_t>(r)];
  if (locked) return;
  if (wrong < -options_.dual_tolerance) {
    locked = 1;
  } else if (wrong > worst) {
    worst = wrong;
    worst_level = j;
    worst_row = r;
  }
}

void HierarchicalSolver::finish(const Eigen::VectorXd& x) {
  for (int k = 0; k <= numLevels(); ++k) {
    double sum = 0.0;
    int held = 0;
    for (int r = 0; r < rows_[static_cast<std::size_t>(k)]; ++r) {
      const signed char s = state_[static_cast<std::size_t>(k)][static_cast<std::size_t>(r)];
      held += s == kAtLower || s == kAtUpper;
      if (k == 0) continue;
      const double v = rowTimes(k, r, x);
      const double d = v < rowLower(k, r) ? rowLower(k, r) - v : (v > rowUpper(k, r) ? v - rowUpper(k, r) : 0.0);
      sum += d * d;
    }
    slack_[static_cast<std::size_t>(k)] = std::sqrt(sum);
    active_count_[static_cast<std::size_t>(k)] = held;
  }
}

Status HierarchicalSolver::fail(Eigen::Ref<Eigen::VectorXd> zeta, Status status) noexcept {
  zeta.setZero();
  warm_ = false;
  return status;
}

Status HierarchicalSolver::solve(const Eigen::Ref<const Eigen::VectorXd>& lower0,
                                 const Eigen::Ref<const Eigen::VectorXd>& upper0, const HqpLevel* levels,
                                 Eigen::Ref<Eigen::VectorXd> zeta) noexcept {
  iterations_ = 0;
  if (zeta.size() != dof_ || !checkInput(lower0, upper0, levels)) {
    if (zeta.size() == dof_) zeta.setZero();
    warm_ = false;
    return Status::InvalidInput;
  }
  lower0_ = lower0.data();
  upper0_ = upper0.data();
  levels_ = levels;
  // The start: cold, from 0 (or the bounds' point nearest to it); warm, from the previous
  // working set's solution for this input, which is already the answer when the set still fits.
  const bool warm = warm_;
  initWorkingSet();
  bool have_target = false;
  if (warm) {
    const Status st = solveHeld(target_);
    ++iterations_;
    if (isFailure(st) || !target_.allFinite()) return fail(zeta, isFailure(st) ? st : Status::NonFiniteResult);
    x_ = target_;
    have_target = !startFrom(x_);
  } else {
    x_.setZero();
    startFrom(x_);
  }
  Status status = Status::Ok;
  bool converged = false;
  while (have_target || iterations_ < options_.max_iterations) {
    if (!have_target) {
      ++iterations_;
      const Status st = solveHeld(target_);
      if (isFailure(st) || !target_.allFinite()) return fail(zeta, isFailure(st) ? st : Status::NonFiniteResult);
    }
    have_target = false;
    if (primalStep(x_, target_)) continue;  // a row entered the working set
    if (releaseWrongRow(x_)) continue;      // a row left it
    converged = true;
    break;
  }
  finish(x_);
  zeta = x_;
  warm_ = true;
  if (!converged) return Status::IterationLimit;
  for (int k = 1; k <= numLevels(); ++k) {
    if (rank(k) < held_count_[static_cast<std::size_t>(k)] && slack_[static_cast<std::size_t>(k)] > 0.0) {
      status = Status::RankDeficient;
    }
  }
  return status;
}

}  // namespace kinstack
