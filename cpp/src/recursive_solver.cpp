#include "kinstack/recursive_solver.hpp"

#include <cmath>
#include <string>

#include "kinstack/errors.hpp"

namespace kinstack {

RecursiveSolver::Level::Level(int m, int n)
    : small(m <= kSmallTask),
      Jbar(Eigen::MatrixXd::Zero(m, n)),
      gram(small ? SmallMatrix::Zero(m, m) : SmallMatrix()),
      gram_damped(gram),
      Linv(gram),
      llt(small ? m : 0),
      llt_damped(small ? m : 0),
      eig(small ? m : 0),
      B(small ? Eigen::MatrixXd::Zero(m, n) : Eigen::MatrixXd()),
      JtU(small ? Eigen::MatrixXd::Zero(n, m) : Eigen::MatrixXd()),
      svd(small ? 0 : m, small ? 0 : n, Eigen::ComputeThinU | Eigen::ComputeThinV),
      residual(Eigen::VectorXd::Zero(m)),
      w(Eigen::VectorXd::Zero(small ? m : std::min(m, n))),
      s(Eigen::VectorXd::Zero(small ? m : std::min(m, n))),
      Js(Eigen::MatrixXd::Zero(m, n)) {}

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
  P_ = Eigen::MatrixXd::Identity(dof, dof);
  scales_ = Eigen::VectorXd::Ones(dof);
  for (auto& b : branches_) {
    b.zeta = Eigen::VectorXd::Zero(dof);
    b.P = Eigen::MatrixXd::Identity(dof, dof);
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

void RecursiveSolver::solveLevel(Level& L, const Eigen::MatrixXd& J, double activation, const Eigen::VectorXd& xdot,
                                 Eigen::Ref<Eigen::VectorXd> zeta, Eigen::MatrixXd& P, bool& P_is_identity, double lambda2) {
  // The matrices are small: coefficient-based (lazy) products beat Eigen's blocked GEMM here.
  if (P_is_identity) {
    L.Jbar = J;
  } else {
    L.Jbar.noalias() = J.lazyProduct(P);
  }
  // residual = a_i xdot_i - J_i zeta_{i-1}
  L.residual = activation * xdot;
  L.residual.noalias() -= J * zeta;
  L.rank = 0;
  L.min_sv = 0.0;

  if (L.small) {
    L.gram.noalias() = L.Jbar.lazyProduct(L.Jbar.transpose());
    const Eigen::Index m = L.gram.rows();
    // Fast path: Cholesky, with the full-rank certificate s_min^2 >= 1 / ||L^-1||_F^2.
    L.llt.compute(L.gram);
    if (L.llt.info() == Eigen::Success) {
      L.Linv.setIdentity();
      L.llt.matrixL().solveInPlace(L.Linv);
      const double bound = 1.0 / L.Linv.squaredNorm();
      if (bound > options_.tolerance * options_.tolerance) {
        L.rank = static_cast<int>(m);
        L.min_sv = std::sqrt(bound);
        L.w = L.residual;
        if (lambda2 > 0.0) {
          L.gram_damped = L.gram;
          L.gram_damped.diagonal().array() += lambda2;
          L.llt_damped.compute(L.gram_damped);
          L.llt_damped.solveInPlace(L.w);  // (G + lambda^2 I)^-1 residual
        } else {
          L.llt.solveInPlace(L.w);  // G^-1 residual
        }
        zeta.noalias() += L.Jbar.transpose().lazyProduct(L.w);
        L.B.noalias() = L.Linv.triangularView<Eigen::Lower>() * L.Jbar;
        P.noalias() -= L.B.transpose().lazyProduct(L.B);
        P_is_identity = false;
        return;
      }
    }
    // Near or at a singularity: Jbar = U S V^T from G = U S^2 U^T; V = Jbar^T U S^-1.
    L.eig.compute(L.gram);
    const auto& U = L.eig.eigenvectors();  // eigenvalues ascending
    L.JtU.noalias() = L.Jbar.transpose().lazyProduct(U);
    L.w.noalias() = U.transpose() * L.residual;
    for (Eigen::Index j = m - 1; j >= 0; --j) {  // largest first
      const double s2 = std::max(L.eig.eigenvalues()[j], 0.0);
      const double sv = std::sqrt(s2);
      L.s[j] = sv;
      const bool kept = sv > options_.tolerance;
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
    zeta.noalias() += L.JtU * L.w;
    // P -= V_r V_r^T with V_r = JtU_r S_r^-1 (the kept columns are the last `rank`).
    if (L.rank > 0) {
      const Eigen::Index r = L.rank;
      for (Eigen::Index j = m - r; j < m; ++j) L.JtU.col(j) /= L.s[j];
      P.noalias() -= L.JtU.rightCols(r).lazyProduct(L.JtU.rightCols(r).transpose());
      P_is_identity = false;
    }
    return;
  }

  L.svd.compute(L.Jbar);
  const auto& s = L.svd.singularValues();
  const auto& U = L.svd.matrixU();
  const auto& V = L.svd.matrixV();
  // zeta_i = zeta_{i-1} + pinv(Jbar_i) residual, as V (f(S) (U^T residual)).
  L.w.noalias() = U.transpose() * L.residual;
  for (Eigen::Index j = 0; j < s.size(); ++j) {
    const bool kept = s[j] > options_.tolerance;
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
  // P_i = P_{i-1} - V_r V_r^T
  if (L.rank > 0) {
    P.noalias() -= V.leftCols(L.rank) * V.leftCols(L.rank).transpose();
    P_is_identity = false;
  }
}

bool RecursiveSolver::runLevels(const TaskTerm* terms, std::size_t from, Eigen::Ref<Eigen::VectorXd> zeta,
                                Eigen::MatrixXd& P, bool P_is_identity, int depth, bool& rank_deficient) {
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
        on.P = P;
        bool on_identity = P_is_identity;
        solveLevel(L, *termJacobian(L, t), activation, *t.xdot, on.zeta, on.P, on_identity, lambda2);
        if (!runLevels(terms, i + 1, on.zeta, on.P, on_identity, depth + 1, rank_deficient)) return false;
        if (!runLevels(terms, i + 1, zeta, P, P_is_identity, depth + 1, rank_deficient)) return false;
        zeta = t.weight * on.zeta + (1.0 - t.weight) * zeta;
        return true;
      }
      if (t.weight < 0.5) continue;  // beyond kMaxBranchDepth simultaneous transitions: nearest of on / off
    }
    if (activation == 0.0) continue;  // the lecture's "task is omitted"
    solveLevel(L, *termJacobian(L, t), activation, *t.xdot, zeta, P, P_is_identity, lambda2);
    if (L.rank < std::min<Eigen::Index>(L.Jbar.rows(), dof_)) rank_deficient = true;
  }
  return true;
}

const Eigen::MatrixXd* RecursiveSolver::termJacobian(Level& L, const TaskTerm& t) {
  // With column scales the recursion runs on J D in xi; J D xi = J zeta keeps the residuals right.
  if (!scaled_) return t.J;
  L.Js.noalias() = *t.J * scales_.asDiagonal();
  return &L.Js;
}

Status RecursiveSolver::solve(const TaskTerm* terms, Eigen::Ref<Eigen::VectorXd> zeta) noexcept {
  if (zeta.size() != dof_) return Status::InvalidInput;
  zeta.setZero();
  for (std::size_t i = 0; i < levels_.size(); ++i) {
    const TaskTerm& t = terms[i];
    levels_[i].rank = 0;
    levels_[i].min_sv = 0.0;
    const bool skipped = t.activation == 0.0 || (t.regularized && t.weight <= 0.0);
    if (skipped) continue;
    if (!t.J || !t.xdot || t.J->rows() != levels_[i].Jbar.rows() || t.J->cols() != dof_ ||
        t.xdot->size() != levels_[i].Jbar.rows() || !std::isfinite(t.activation) || !std::isfinite(t.weight) ||
        t.weight > 1.0 || !t.J->allFinite() || !t.xdot->allFinite()) {
      return Status::InvalidInput;
    }
  }
  P_.setIdentity();
  bool rank_deficient = false;
  runLevels(terms, 0, zeta, P_, true, 0, rank_deficient);
  if (scaled_) zeta.array() *= scales_.array();  // zeta = D xi
  if (!zeta.allFinite()) {
    zeta.setZero();
    return Status::NonFiniteResult;
  }
  return rank_deficient ? Status::RankDeficient : Status::Ok;
}

}  // namespace kinstack
