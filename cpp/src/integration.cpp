#include "kinstack/integration.hpp"

#include <cmath>

#include "kinstack/checks.hpp"
#include "kinstack/errors.hpp"

namespace kinstack {

namespace {
Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d K;
  K << 0, -w[2], w[1], w[2], 0, -w[0], -w[1], w[0], 0;
  return K;
}
}  // namespace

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
  const double sr = std::sin(eta[3]), cr = std::cos(eta[3]), sp = std::sin(eta[4]), cp = std::cos(eta[4]);
  const Eigen::Vector3d w(rates[0] - sp * rates[2], cr * rates[1] + sr * cp * rates[2], -sr * rates[1] + cr * cp * rates[2]);
  // SE(3) exponential of the constant body twist.
  const Eigen::Matrix3d R = rotationFromRpy(eta[3], eta[4], eta[5]);
  const Eigen::Vector3d phi = w * dt;
  const double a = phi.norm();
  const Eigen::Matrix3d K = skew(phi);
  Eigen::Matrix3d expK, V;
  if (a < 1e-9) {
    expK = Eigen::Matrix3d::Identity() + K;
    V = Eigen::Matrix3d::Identity() + 0.5 * K;
  } else {
    expK = Eigen::Matrix3d::Identity() + std::sin(a) / a * K + (1 - std::cos(a)) / (a * a) * K * K;
    V = Eigen::Matrix3d::Identity() + (1 - std::cos(a)) / (a * a) * K + (a - std::sin(a)) / (a * a * a) * K * K;
  }
  const Eigen::Vector3d p = eta.head<3>() + R * V * v * dt;
  Eigen::Vector3d rpy = rpyFromRotation(R * expK);
  rpy[2] += 2.0 * M_PI * std::round((eta[5] - rpy[2]) / (2.0 * M_PI));  // keep yaw continuous
  const Eigen::VectorXd qn = q + zeta.tail(model.nJoints()) * dt;  // before writing: the outputs may alias the inputs
  eta_out.head<3>() = p;
  eta_out.tail<3>() = rpy;
  q_out = qn;
}

}  // namespace kinstack
