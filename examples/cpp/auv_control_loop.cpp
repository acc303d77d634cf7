// A 1 kHz-style control loop of the Girona500 AUV with its arm, without
// Python: the tip goes to a goal out of the arm's reach, past a sphere
// obstacle, with joint limits on the arm. The plant is ideal (the commanded
// quasi-velocities are integrated); the loop allocates nothing.
//
//   auv_control_loop URDF
#include <cstdio>
#include <kinstack/kinstack.hpp>

using namespace kinstack;

int main(int argc, char** argv) {
  // The shipped URDF by default (installed with the package), or the one given.
  const std::string urdf = argc > 1 ? argv[1] : KINSTACK_URDF_DIR "/girona500_arm.urdf";
  try {
    auto model = std::make_shared<const RobotModel>(
        RobotModel::fromUrdfFile(urdf, "ee", "", baseAxesFromPreset("girona500")));
    Vector6d eta = Vector6d::Zero();
    Eigen::VectorXd q(4);
    q << 0.0, 0.4, 0.3, 0.0;
    KinematicsData start(*model);
    computeKinematics(*model, start, eta, q);
    const Eigen::Vector3d goal = start.T_world_tip.translation() + Eigen::Vector3d(3.0, 1.0, 0.5);  // [m]
    const Eigen::Vector3d center = 0.5 * (start.T_world_tip.translation() + goal);                   // [m]

    // Priority order: obstacle, joint limits, then the goal.
    std::vector<TaskPriority::TaskPtr> stack;
    auto obstacle = std::make_shared<tasks::Obstacle>(center, 0.3, 0.4, 0.5, 0.3, /*one_row=*/true);
    stack.push_back(obstacle);
    for (int j = 0; j < 3; ++j) stack.push_back(std::make_shared<tasks::JointLimit>(j, 0.05, 0.1));
    auto position = std::make_shared<tasks::Position>(goal, 1.0);
    stack.push_back(position);
    ControllerOptions options;
    options.max_velocity = Eigen::VectorXd::Constant(1, 0.5);  // [m/s], [rad/s]
    TaskPriority ctrl(model, stack, options);

    const double dt = 0.001;  // [s], 1 kHz
    Eigen::VectorXd zeta(model->dof());
    double min_clearance = 1e9;
    for (int k = 0; k < 30000; ++k) {
      if (isFailure(ctrl.update(eta, q, zeta))) {
        std::fprintf(stderr, "controller failed: %s\n", statusString(ctrl.status()));
        return 1;
      }
      // Ideal plant: yaw rate, then body-frame velocities, then joint rates.
      eta[5] += zeta[0] * dt;
      eta.head<3>() += rotationFromRpy(eta[3], eta[4], eta[5]) * zeta.segment<3>(1) * dt;
      q += zeta.tail(4) * dt;
      min_clearance = std::min(min_clearance, obstacle->distance() - obstacle->radius());
    }
    std::printf("final position error: %.6f m\n", position->error().norm());
    std::printf("minimum obstacle clearance: %.4f m\n", min_clearance);
    std::printf("final joints [rad]: %.3f %.3f %.3f %.3f\n", q[0], q[1], q[2], q[3]);
    return position->error().norm() < 1e-3 && min_clearance > 0 ? 0 : 1;
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
