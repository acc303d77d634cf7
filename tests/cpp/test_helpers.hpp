// Helpers for the C++ tests: robots of urdf/, random states, finite differences.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <string>

#include "kinstack/kinstack.hpp"

namespace kinstack {
namespace test {

inline std::string urdfPath(const std::string& file) { return std::string(KINSTACK_URDF_DIR) + "/" + file; }

struct State {
  Vector6d eta;
  Eigen::VectorXd q;
};

inline State randomState(const RobotModel& model, std::mt19937& gen) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  State s;
  s.eta << 2 * u(gen), 2 * u(gen), 2 * u(gen), 0.6 * u(gen), 0.6 * u(gen), M_PI * u(gen);
  s.q.resize(model.nJoints());
  for (int i = 0; i < model.nJoints(); ++i) {
    const double lo = std::max(model.joint(i).lower, -M_PI), hi = std::min(model.joint(i).upper, M_PI);
    s.q[i] = lo + (hi - lo) * 0.5 * (u(gen) + 1.0);
  }
  return s;
}

inline Eigen::Vector3d rotationLog(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

/// Central differences of the tip pose along each quasi-velocity (base rates
/// move the RPY angles, body velocities move the base along R's columns).
inline Matrix6Xd finiteDifferenceJacobian(const RobotModel& model, const State& s, double h = 1e-6) {
  KinematicsData data(model);
  const Eigen::Matrix3d R = rotationFromRpy(s.eta[3], s.eta[4], s.eta[5]);
  Matrix6Xd J(6, model.dof());
  for (int c = 0; c < model.dof(); ++c) {
    Vector6d de = Vector6d::Zero();
    Eigen::VectorXd dq = Eigen::VectorXd::Zero(model.nJoints());
    if (c < model.nBase()) {
      const BaseAxis a = model.baseAxes()[static_cast<std::size_t>(c)];
      switch (a) {
        case BaseAxis::Yaw: de[5] = 1; break;
        case BaseAxis::Pitch: de[4] = 1; break;
        case BaseAxis::Roll: de[3] = 1; break;
        default: de.head<3>() = R.col(static_cast<int>(a) - static_cast<int>(BaseAxis::X));
      }
    } else {
      dq[c - model.nBase()] = 1;
    }
    computeKinematics(model, data, s.eta + h * de, s.q + h * dq);
    const Eigen::Isometry3d Tp = data.T_world_tip;
    computeKinematics(model, data, s.eta - h * de, s.q - h * dq);
    const Eigen::Isometry3d Tm = data.T_world_tip;
    J.col(c).head<3>() = (Tp.translation() - Tm.translation()) / (2 * h);
    J.col(c).tail<3>() = rotationLog(Tp.linear() * Tm.linear().transpose()) / (2 * h);
  }
  return J;
}

}  // namespace test
}  // namespace kinstack
