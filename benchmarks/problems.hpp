// The benchmark problems, shared by the C++ benchmark and described identically in
// bench_python.py (same robots, states, task stacks):
//   (1) flagship: the Girona500 AUV + 4-DOF arm with scenarios/flagship.toml's stack;
//   (2) mobile10: a 7-DOF arm on the "planar" base (10 DOF) with a pose task, joint limits on
//       all seven arm joints and one obstacle.
#pragma once

#include <kinstack/kinstack.hpp>
#include <memory>
#include <string>
#include <vector>

namespace bench {

using namespace kinstack;

struct Problem {
  RobotModelPtr model;
  std::vector<TaskPriority::TaskPtr> tasks;
  Vector6d eta;
  Eigen::VectorXd q;
};

inline std::string urdf(const std::string& name) { return std::string(KINSTACK_URDF_DIR) + "/" + name; }

inline Problem flagship() {
  Problem p;
  p.model = std::make_shared<const RobotModel>(
      RobotModel::fromUrdfFile(urdf("girona500_arm.urdf"), "ee", "", baseAxesFromPreset("girona500")));
  p.eta << 0.0, 0.0, 2.0, 0.05, -0.03, 0.0;
  p.q.resize(4);
  p.q << 0.0, 1.0, 1.7, 0.0;
  p.tasks.push_back(std::make_shared<tasks::Obstacle>(Eigen::Vector3d(3.0, 0.62, 2.43), 0.4, 0.55, 0.7, 0.3, true));
  for (int j = 0; j < 3; ++j) p.tasks.push_back(std::make_shared<tasks::JointLimit>(j, 0.05, 0.12, std::nullopt, std::nullopt, 0.5));
  p.tasks.push_back(std::make_shared<tasks::BaseHeading>(0.0, 0.3));
  p.tasks.push_back(std::make_shared<tasks::Position>(Eigen::Vector3d(5.26, 1.2, 2.8), 0.6));
  return p;
}

inline Problem mobile10() {
  Problem p;
  p.model = std::make_shared<const RobotModel>(
      RobotModel::fromUrdfFile(urdf("arm7.urdf"), "tcp", "", baseAxesFromPreset("planar")));
  p.eta << 0.3, -0.2, 0.0, 0.0, 0.0, 0.4;
  p.q.resize(7);
  p.q << 0.1, -0.3, 0.2, -2.0, 0.1, 1.8, 0.7;
  for (int j = 0; j < 7; ++j) p.tasks.push_back(std::make_shared<tasks::JointLimit>(j, 0.1, 0.2));
  // An obstacle near the tip, inside its activation distance: the task is active.
  p.tasks.push_back(std::make_shared<tasks::Obstacle>(Eigen::Vector3d(0.9, 0.2, 0.5), 0.1, 0.35, 0.45, 0.2, false));
  Eigen::Isometry3d goal = Eigen::Isometry3d::Identity();
  goal.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  goal.translation() << 1.2, 0.5, 0.4;
  p.tasks.push_back(std::make_shared<tasks::Pose>(goal, 1.0));
  return p;
}

/// Problem (2) with the peers' task set (pose + joint limits, no obstacle).
inline Problem mobile10PeerTasks() {
  Problem p = mobile10();
  p.tasks.erase(p.tasks.begin() + 7);
  return p;
}

/// A random all-revolute DH chain of n joints (fixed base) with a pose task on top of
/// `extra_tasks` further tasks (alternating joint-position and position tasks).
inline Problem randomChain(int n, int n_tasks, unsigned seed = 1) {
  std::srand(seed);
  auto u = [] { return 2.0 * std::rand() / RAND_MAX - 1.0; };
  Eigen::MatrixXd dh(n, 4), limits(n, 2);
  for (int i = 0; i < n; ++i) {
    dh.row(i) << 0.2 * u(), M_PI * u(), 0.3 * u(), M_PI * u();
    limits.row(i) << -2.5, 2.5;
  }
  Problem p;
  p.model = std::make_shared<const RobotModel>(RobotModel::fromDh(dh, {}, Eigen::Isometry3d::Identity(), limits));
  p.eta.setZero();
  p.q = Eigen::VectorXd::NullaryExpr(n, [&] { return 0.5 * u(); });
  p.tasks.push_back(std::make_shared<tasks::Pose>(Eigen::Isometry3d::Identity(), 1.0));
  for (int k = 1; k < n_tasks; ++k) {
    if (k % 2) {
      p.tasks.push_back(std::make_shared<tasks::JointPosition>(k % n, 0.0, 1.0));
    } else {
      p.tasks.push_back(std::make_shared<tasks::Position>(Eigen::Vector3d(0.1 * k, 0.2, 0.3), 1.0));
    }
  }
  return p;
}

}  // namespace bench
