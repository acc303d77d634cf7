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
  auto hull = std::make_shared<Capsule>(0.35, Eigen::Vector3d(-0.4, 0, 0), Eigen::Vector3d(0.4, 0, 0),
                                        tasks::FrameRef("girona500"), "hull");
  auto rock = std::make_shared<Sphere>(0.4, std::nullopt, Eigen::Vector3d(3.0, 0.62, 2.43), "rock");
  p.tasks.push_back(std::make_shared<tasks::Clearance>(hull, rock, 0.1, 0.2, 0.3));
  p.tasks.push_back(std::make_shared<tasks::Obstacle>(Eigen::Vector3d(3.0, 0.62, 2.43), 0.4, 0.55, 0.7, 0.3, true));
  for (int j = 0; j < 3; ++j) p.tasks.push_back(std::make_shared<tasks::JointLimit>(j, 0.05, 0.12, std::nullopt, std::nullopt, 0.5));
  p.tasks.push_back(std::make_shared<tasks::BaseHeading>(0.0, 0.3));
  p.tasks.push_back(std::make_shared<tasks::Position>(Eigen::Vector3d(5.26, 1.2, 2.8), 0.6));
  return p;
}

// (3) uvms: scenarios/uvms_intervention.toml's stack (13 tasks: 3 joint limits, altitude,
// attitude, 4 clearances, field of view, manipulability, position, heading) on the 6-DOF ROV with
// its 4-joint arm (10 DOF), at the scenario's initial state, where 6 of the 13 are active.
inline Problem uvms() {
  using tasks::FrameRef;
  Problem p;
  p.model = std::make_shared<const RobotModel>(
      RobotModel::fromUrdfFile(urdf("bluerov2_alpha.urdf"), "jaws", "", baseAxesFromPreset("floating")));
  p.eta << 0.0, 0.0, 3.0, 0.0, 0.0, 0.0;
  p.q.resize(4);
  p.q << 0.0, 1.66, -1.66, 0.0;
  auto capsule = [](double r, Eigen::Vector3d a, Eigen::Vector3d b, const char* link, const char* name) {
    return std::make_shared<Capsule>(r, a, b, FrameRef(link), name);
  };
  auto hull_port = capsule(0.13, {-0.1, -0.16, 0}, {0.1, -0.16, 0}, "bluerov2", "hull_port");
  auto hull_starboard = capsule(0.13, {-0.1, 0.16, 0}, {0.1, 0.16, 0}, "bluerov2", "hull_starboard");
  auto forearm = capsule(0.025, {0, 0, 0}, {0.1628, 0, 0}, "alpha_link3", "forearm");
  auto jaws = std::make_shared<Sphere>(0.03, FrameRef("jaws"), Eigen::Vector3d::Zero(), "jaws");
  auto seabed = std::make_shared<Plane>(Eigen::Vector3d(0, 0, -1), -6.0, "seabed");
  auto rock = std::make_shared<Sphere>(0.15, std::nullopt, Eigen::Vector3d(1.961, 0.345, 5.474), "rock");
  auto wall = std::make_shared<Plane>(Eigen::Vector3d(0, -1, 0), -0.47, "wall");
  auto wall_port = std::make_shared<Plane>(Eigen::Vector3d(0, 1, 0), -0.31, "wall_port");
  const Eigen::Vector3d target(2.15, 0.15, 5.8);
  for (int j = 0; j < 3; ++j) p.tasks.push_back(std::make_shared<tasks::JointLimit>(j, 0.25, 0.35, std::nullopt, std::nullopt, 0.3));
  p.tasks.push_back(std::make_shared<tasks::Altitude>(0.45, 0.55, 0.7, 0.1, FrameRef::root(), Eigen::Vector3d::Zero(), seabed));
  p.tasks.push_back(std::make_shared<tasks::HorizontalAttitude>(0.2, 0.12, 0.08, 0.1));
  p.tasks.push_back(std::make_shared<tasks::Clearance>(hull_starboard, wall, 0.06, 0.1, 0.1));
  p.tasks.push_back(std::make_shared<tasks::Clearance>(hull_port, wall_port, 0.06, 0.1, 0.1));
  p.tasks.push_back(std::make_shared<tasks::Clearance>(forearm, rock, 0.06, 0.1, 0.1));
  p.tasks.push_back(std::make_shared<tasks::Clearance>(jaws, rock, 0.06, 0.1, 0.1));
  p.tasks.push_back(std::make_shared<tasks::FieldOfView>(FrameRef("camera"), Eigen::Vector3d::UnitZ(), target, 0.45, 0.25, 0.2, 0.1));
  p.tasks.push_back(std::make_shared<tasks::Manipulability>(0.0008, 0.0012, 0.0016, 0.005));
  p.tasks.push_back(std::make_shared<tasks::Position>(target, 0.5));
  p.tasks.push_back(std::make_shared<tasks::BaseHeading>(0.0, 0.5));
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
