// A million control cycles of the flagship (AUV + arm, obstacle, joint limits, heading,
// position) with goals that move every 20 s of simulated time, on an ideal plant:
// memory stays flat, every command is finite, the set tasks hold throughout.
#include <gtest/gtest.h>

#include <fstream>

#include "test_helpers.hpp"

using namespace kinstack;

namespace {
long residentKiB() {
  std::ifstream statm("/proc/self/statm");
  long size = 0, resident = 0;
  statm >> size >> resident;
  return resident * 4;  // pages of 4 KiB
}
}  // namespace

TEST(LongRun, MillionCyclesOfTheFlagshipWithMovingGoals) {
  auto model = std::make_shared<const RobotModel>(
      RobotModel::fromUrdfFile(test::urdfPath("girona500_arm.urdf"), "ee", "", baseAxesFromPreset("girona500")));
  const Eigen::Vector3d center(3.0, 0.6, 2.4);
  const double radius = 0.4;
  auto obstacle = std::make_shared<tasks::Obstacle>(center, radius, 0.55, 0.7, 0.3, true);
  auto position = std::make_shared<tasks::Position>(Eigen::Vector3d(5.3, 1.2, 2.8), 0.6);
  std::vector<TaskPriority::TaskPtr> stack{obstacle};
  for (int j = 0; j < 3; ++j) stack.push_back(std::make_shared<tasks::JointLimit>(j, 0.05, 0.12, std::nullopt, std::nullopt, 0.5));
  stack.push_back(std::make_shared<tasks::BaseHeading>(0.0, 0.3));
  stack.push_back(position);
  ControllerOptions options;
  options.damping = 0.01;
  options.max_velocity = Eigen::VectorXd::Constant(1, 0.5);
  TaskPriority ctrl(model, stack, options);

  Vector6d eta;
  eta << 0.0, 0.0, 2.0, 0.05, -0.03, 0.0;
  Eigen::VectorXd q(4);
  q << 0.0, 1.0, 1.7, 0.0;
  Eigen::VectorXd zeta(model->dof());
  std::mt19937 gen(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double dt = 0.01;
  const long cycles = 1000000;
  double min_clearance = 1e9, worst_limit = -1e9;
  long non_finite = 0, failures = 0, goals = 0;
  Eigen::VectorXd active_cycles = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(stack.size()));
  long rss_after_warmup = 0;
  for (long k = 0; k < cycles; ++k) {
    if (k % 2000 == 0) {  // a new goal every 20 s, outside the sphere's activation distance
      Eigen::Vector3d g;
      do {
        g = center + Eigen::Vector3d(4 * u(gen), 4 * u(gen), 1.5 * u(gen));
      } while ((g - center).norm() < 0.8);
      position->setTarget(g);
      ++goals;
    }
    if (isFailure(ctrl.update(eta, q, zeta))) ++failures;
    if (!zeta.allFinite()) ++non_finite;
    active_cycles += ctrl.activations().cwiseAbs().cwiseSign();
    eta[5] += zeta[0] * dt;
    eta.head<3>() += rotationFromRpy(eta[3], eta[4], eta[5]) * zeta.segment<3>(1) * dt;
    q += zeta.tail(4) * dt;
    min_clearance = std::min(min_clearance, (ctrl.data().T_world_tip.translation() - center).norm() - radius);
    for (int j = 0; j < 3; ++j) {
      worst_limit = std::max({worst_limit, q[j] - model->joint(j).upper, model->joint(j).lower - q[j]});
    }
    if (k == 10000) rss_after_warmup = residentKiB();
  }
  const long rss_end = residentKiB();
  EXPECT_EQ(non_finite, 0);
  // The safety properties below hold because the set tasks acted, not vacuously: the obstacle
  // and every joint limit were active during part of the run.
  for (std::size_t i = 0; i + 2 < stack.size(); ++i) {
    EXPECT_GT(active_cycles[static_cast<Eigen::Index>(i)], 100) << stack[i]->name() << " was (almost) never active";
  }
  EXPECT_EQ(failures, 0);
  EXPECT_GT(min_clearance, 0.0) << "the tip entered the sphere";
  EXPECT_LE(worst_limit, 1e-3) << "a joint left its limits";
#ifdef KINSTACK_UNDER_SANITIZER
  // ASan's own memory moves: its fake stacks for use-after-return detection are touched slot by
  // slot as frames are reused (measured: 2.1 MiB over this run with it on, 0.5 MiB with it off),
  // bounded by ASan, not by the loop. Leaks are LeakSanitizer's job here, and the plain build
  // holds the tight bound.
  const long allowed_growth = 8192;
#else
  const long allowed_growth = 256;
#endif
  EXPECT_LE(rss_end - rss_after_warmup, allowed_growth) << "resident memory grew from " << rss_after_warmup << " KiB to " << rss_end;
  EXPECT_EQ(goals, 500);
  std::printf("long run: %ld cycles, %ld goals, min clearance %.4f m, worst joint margin %.4f rad, RSS %ld -> %ld KiB\n",
              cycles, goals, min_clearance, -worst_limit, rss_after_warmup, rss_end);
}
