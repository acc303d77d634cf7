// Manipulability of the arm, kept above a minimum (away from singular configurations).
#pragma once

#include <Eigen/SVD>

#include "kinstack/tasks/scalar_set_task.hpp"

namespace kinstack {
namespace tasks {

/// mu = sqrt(det(J_a J_a^T)) with J_a the arm columns of the tip Jacobian, its position rows
/// (rows = Position: mu in m^3 for three or more joints) or all six (rows = Full: needs six
/// or more joints), kept at least `minimum`. mu does not depend on the base (a rigid motion of
/// the whole arm rotates J_a), so J has arm columns only: the analytic gradient
///   dmu/dq_i = sum_k (prod_(l != k) s_l) u_k^T (dJ_a/dq_i) v_k
/// from the SVD J_a = U S V^T (well defined at singular poses) and the analytic derivative of
/// the geometric Jacobian. xdot = rate [units of mu per second]. On at mu <= activation, off at
/// mu >= deactivation (minimum < activation < deactivation).
class Manipulability : public ScalarSetTask {
 public:
  enum class Rows { Position, Full };
  Manipulability(double minimum, double activation, double deactivation, double rate = 1.0, Rows rows = Rows::Position);
  Rows rows() const { return rows_; }
  void update(const RobotModel& model, const KinematicsData& data) override;
  double measure(const RobotModel& model, const KinematicsData& data) const override;

 private:
  void onBind(const RobotModel& model) override;
  Rows rows_;
  int m_ = 3;
  Eigen::MatrixXd Ja_, M_;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd_;

 private:
  std::shared_ptr<Task> copy() const override { return std::make_shared<Manipulability>(*this); }
};

}  // namespace tasks
}  // namespace kinstack
