#include "kinstack/recursive_solver.hpp"

#include <cmath>
#include <string>

#include "kinstack/errors.hpp"

namespace kinstack {

RecursiveSolver::Level::Level(int m, int n)
    : Jbar(Eigen::MatrixXd::Zero(m, n)),
      svd(m, n, Eigen::ComputeThinU | Eigen::ComputeThinV),
      residual(Eigen::VectorXd::Zero(m)),
      w(Eigen::VectorXd::Zero(std::min(m, n))) {}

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
}

void RecursiveSolver::setOptions(const SolverOptions& options) {
  checkOptions(options);
  options_ = options;
}

Status RecursiveSolver::solve(const TaskTerm* terms, Eigen::Ref<Eigen::VectorXd> zeta) noexcept {
  if (zeta.size() != dof_) return Status::InvalidInput;
  zeta.setZero();
  P_.setIdentity();
  bool rank_deficient = false;
  const double lambda2 = options_.damping * options_.damping;
  for (std::size_t i = 0; i < levels_.size(); ++i) {
    Level& L = levels_[i];
    const TaskTerm& t = terms[i];
    L.rank = 0;
    L.min_sv = 0.0;
    if (t.activation == 0.0) continue;  // the lecture's "task is omitted"
    if (!t.J || !t.xdot || t.J->rows() != L.Jbar.rows() || t.J->cols() != dof_ || t.xdot->size() != L.Jbar.rows() ||
        !std::isfinite(t.activation) || !t.J->allFinite() || !t.xdot->allFinite()) {
      zeta.setZero();
      return Status::InvalidInput;
    }
    const Eigen::MatrixXd& J = *t.J;
    L.Jbar.noalias() = J * P_;
    L.svd.compute(L.Jbar);
    const auto& s = L.svd.singularValues();
    const auto& U = L.svd.matrixU();
    const auto& V = L.svd.matrixV();

    // residual = a_i xdot_i - J_i zeta_{i-1}
    L.residual = t.activation * *t.xdot;
    L.residual.noalias() -= J * zeta;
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
    if (L.rank > 0) P_.noalias() -= V.leftCols(L.rank) * V.leftCols(L.rank).transpose();
    if (L.rank < std::min<Eigen::Index>(L.Jbar.rows(), J.cols())) rank_deficient = true;
  }
  if (!zeta.allFinite()) {
    zeta.setZero();
    return Status::NonFiniteResult;
  }
  return rank_deficient ? Status::RankDeficient : Status::Ok;
}

}  // namespace kinstack
