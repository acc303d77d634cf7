#include "kinstack/integration.hpp"

#include <cmath>

#include "kinstack/checks.hpp"
#include "kinstack/errors.hpp"
#include "kinstack/fixed_order.hpp"

namespace kinstack {

namespace {
Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d K;
  K << 0, -w[2], w[1], w[2], 0, -w[0], -w[1], w[0], 0;
  return K;
}
}  // namespace

Eigen::Vector3d rpyFromRotation(const Eigen::Matrix3d& R, double yaw_hint) {
  Eigen::Vector3d rpy = rpyFromRotation(R);
  const double two_pi = 2 * M_PI;
  rpy[2] += two_pi * std::nearbyint((yaw_hint - rpy[2]) / two_pi);  // half to even, as Python's round
  return rpy;
}

Eigen::Matrix3d expSo3(const Eigen::Vector3d& phi) {
  const double a = fixed_order::norm(phi);
  const Eigen::Matrix3d K = skew(phi);
  if (a < 1e-12) return Eigen::Matrix3d::Identity() + K;
  return Eigen::Matrix3d::Identity() + std::sin(a) / a * K + fixed_order::matmul((1 - std::cos(a)) / std::pow(a, 2.0) * K, K);
}

void integratePose(Vector6d& eta, const Eigen::Vector3d& v, const Eigen::Vector3d& w, double dt) {
  using fixed_order::matmul;
  const Eigen::Matrix3d R = rotationFromRpy(eta[3], eta[4], eta[5]);
  const Eigen::Vector3d phi = w * dt;
  const double a = fixed_order::norm(phi);
  const Eigen::Matrix3d K = skew(phi);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d V = a < 1e-9 ? Eigen::Matrix3d(I + 0.5 * K)
                                     : Eigen::Matrix3d(I + (1 - std::cos(a)) / std::pow(a, 2.0) * K +
                                                       matmul((a - std::sin(a)) / std::pow(a, 3.0) * K, K));
  const Eigen::Vector3d dp = fixed_order::matvec(matmul(R, V), v) * dt;
  eta.head<3>() += dp;
  eta.tail<3>() = rpyFromRotation(matmul(R, expSo3(phi)), eta[5]);
}

void integrate(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& eta,
               const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& zeta, double dt,
               Eigen::Ref<Eigen::VectorXd> eta_out, Eigen::Ref<Eigen::VectorXd> q_out) {
  checks::vectorSize("eta", eta.size(), 6);
  checks::vectorSize("q", q.size(), model.nJoints());
  checks::vectorSize("zeta", zeta.size(), model.dof());
  checks::vectorSize("eta_out", eta_out.size(), 6);
  checks::vectorSize("q_out", q_out.size(), model.nJoints());
  checks::finite("eta", eta);
  checks::finite("q", q);
  checks::finite("zeta", zeta);
  if (!std::isfinite(dt) || dt < 0) throw InvalidArgument("dt must be finite and >= 0 [s], received " + std::to_string(dt));
  // The body twist asked for: RPY rates -> body angular velocity at the current roll and pitch.
  double rates[3] = {0, 0, 0};  // roll, pitch, yaw rates
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  for (int k = 0; k < model.nBase(); ++k) {
    switch (model.baseAxes()[static_cast<std::size_t>(k)]) {
      case BaseAxis::Yaw: rates[2] = zeta[k]; break;
      case BaseAxis::Pitch: rates[1] = zeta[k]; break;
      case BaseAxis::Roll: rates[0] = zeta[k]; break;
      case BaseAxis::X: v[0] = zeta[k]; break;
      case BaseAxis::Y: v[1] = zeta[k]; break;
      case BaseAxis::Z: v[2] = zeta[k]; break;
    }
  }
  const Eigen::Vector3d w = rpyRatesToBodyRates(eta[3], eta[4], rates[0], rates[1], rates[2]);
  Vector6d pose = eta;
  integratePose(pose, v, w, dt);
  // Entry by entry (q_out may alias q: each entry reads only its own), so nothing is allocated.
  const int n_base = model.nBase();
  for (Eigen::Index j = 0; j < q.size(); ++j) q_out[j] = q[j] + zeta[n_base + j] * dt;
  eta_out = pose;
}

}  // namespace kinstack
