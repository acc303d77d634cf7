// LevelMethod: how the recursive solver factorised a level (a diagnostic of its reports).
#pragma once

namespace kinstack {

/// How the solver factorised a level in the last solve (a diagnostic).
enum class LevelMethod {
  Skipped,   ///< inactive (a = 0 or weight 0, or off in the configuration reported)
  Cholesky,  ///< certified fast path: Cholesky of the Gram matrix of the kept rows (full rank)
  Eigen,     ///< certified fast path: eigen-decomposition of the Gram matrix (rank deficient)
  Svd,       ///< exact path: Jacobi SVD of Jbar (ill-conditioned, near the tolerance, large levels),
             ///< or of J N when fewer directions are left than the level has rows
};

/// Short name of a LevelMethod ("skipped", "cholesky", "eigen", "svd"), for logs and reports.
inline const char* levelMethodName(LevelMethod m) {
  switch (m) {
    case LevelMethod::Skipped: return "skipped";
    case LevelMethod::Cholesky: return "cholesky";
    case LevelMethod::Eigen: return "eigen";
    case LevelMethod::Svd: return "svd";
  }
  return "unknown";
}

}  // namespace kinstack
