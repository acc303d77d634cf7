// A firmware-style 1 kHz control loop of the Girona500 AUV with its arm.
//
// The model is compiled in (girona500_arm_model.hpp, written by
//   kinstack export-model girona500_arm --tip ee --base girona500 --name girona500_arm
//       --out examples/firmware/girona500_arm_model.hpp
// ), so nothing is parsed or read at run time; the program links kinstack::core only and is
// built with -fno-exceptions: the controller comes from the noexcept factory
// TaskPriority::create and every cycle goes through the noexcept update, whose Status is
// checked. Everything is allocated before the loop; the loop allocates nothing.
//
// The plant is ideal (the command is integrated exactly). The program prints the command of
// every 250th cycle of a fixed sequence with 17 digits, so that a native and a cross-compiled
// build (qemu-aarch64) can be compared number by number.
#include <cstdio>
#include <kinstack/integration.hpp>
#include <kinstack/kinematics.hpp>
#include <kinstack/status.hpp>
#include <kinstack/task_priority.hpp>
#include <kinstack/tasks/joint_limit.hpp>
#include <kinstack/tasks/obstacle.hpp>
#include <kinstack/tasks/position.hpp>
#include <memory>
#include <string>
#include <vector>

#include "girona500_arm_model.hpp"

using namespace kinstack;

int main() {
  const auto model = std::make_shared<const RobotModel>(kinstack_models::girona500_arm());
  Vector6d eta = Vector6d::Zero();  // [x, y, z] m, [roll, pitch, yaw] rad (NED)
  Eigen::VectorXd q(model->nJoints());
  q << 0.0, 0.4, 0.3, 0.0;  // [rad]
  KinematicsData start(*model);
  computeKinematics(*model, start, eta, q);
  const Eigen::Vector3d goal = start.T_world_tip.translation() + Eigen::Vector3d(1.5, 0.8, 0.4);  // [m]
  const Eigen::Vector3d center = 0.5 * (start.T_world_tip.translation() + goal);                  // [m]

  // Priority order: the obstacle, the joint limits, then the goal.
  std::vector<TaskPriority::TaskPtr> stack;
  const auto obstacle = std::make_shared<tasks::Obstacle>(center, 0.2, 0.3, 0.4, 0.3, /*one_row=*/true);
  stack.push_back(obstacle);
  for (int j = 0; j < 3; ++j) stack.push_back(std::make_shared<tasks::JointLimit>(j, 0.05, 0.1));  // joint 4 is continuous
  const auto position = std::make_shared<tasks::Position>(goal, 1.0);
  stack.push_back(position);
  ControllerOptions options;
  options.max_velocity = Eigen::VectorXd::Constant(1, 0.5);  // [m/s], [rad/s]

  Status status = Status::Ok;
  std::string why;
  const std::unique_ptr<TaskPriority> ctrl = TaskPriority::create(model, stack, options, status, &why);
  if (!ctrl) {
    std::fprintf(stderr, "controller: %s (%s)\n", statusString(status), why.c_str());
    return 1;
  }

  const double dt = 0.001;  // [s]: 1 kHz
  const int cycles = 15000;  // 15 s
  Eigen::VectorXd zeta(model->dof()), eta_next(6), q_next(model->nJoints());
  int rank_deficient = 0, saturated = 0;
  double min_clearance = 1e9;  // [m]
  std::printf("# cycle, then zeta (yaw rate, v_x, v_y, v_z, joint rates)\n");
  for (int k = 0; k < cycles; ++k) {
    status = ctrl->update(eta, q, zeta);
    if (isFailure(status)) {
      std::fprintf(stderr, "cycle %d: %s\n", k, statusString(status));
      return 1;
    }
    rank_deficient += status == Status::RankDeficient || status == Status::RankDeficientAndSaturated;
    saturated += status == Status::Saturated || status == Status::RankDeficientAndSaturated;
    if (k % 250 == 0) {
      std::printf("%d", k);
      for (Eigen::Index i = 0; i < zeta.size(); ++i) std::printf(" %.17g", zeta[i]);
      std::printf("\n");
    }
    integrate(*model, eta, q, zeta, dt, eta_next, q_next);  // the ideal plant
    eta = eta_next;
    q = q_next;
    min_clearance = std::min(min_clearance, obstacle->distance() - obstacle->radius());
  }
  std::printf("# cycles %d, rank deficient %d, saturated %d\n", cycles, rank_deficient, saturated);
  std::printf("# final position error %.3e m, minimum obstacle clearance %.4f m\n", position->error().norm(),
              min_clearance);
  return position->error().norm() < 1e-3 && min_clearance > 0 ? 0 : 1;
}
