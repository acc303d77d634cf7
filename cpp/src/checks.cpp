#include "kinstack/checks.hpp"

namespace kinstack {
namespace checks {

void vectorSize(const char* what, Eigen::Index received, Eigen::Index expected) {
  if (received != expected) {
    throw ShapeError(std::string(what) + ": expected shape (" + std::to_string(expected) + ",), received (" +
                     std::to_string(received) + ",)");
  }
}

void matrixShape(const char* what, Eigen::Index rows, Eigen::Index cols, Eigen::Index expected_rows,
                 Eigen::Index expected_cols) {
  if (rows != expected_rows || cols != expected_cols) {
    throw ShapeError(std::string(what) + ": expected shape (" + std::to_string(expected_rows) + ", " +
                     std::to_string(expected_cols) + "), received (" + std::to_string(rows) + ", " +
                     std::to_string(cols) + ")");
  }
}

}  // namespace checks
}  // namespace kinstack
