// Multi-rate control of the Girona500 AUV without Python (lecture 4, section 3.2): the full
// update at 10 Hz, the arm alone at 200 Hz, with the reach weighting keeping the base still once
// the goal is within the arm's reach. The plant: a base that only follows its velocity command
// with a 1 s lag and drifts with a 5 cm/s current; an ideal arm.
//
//   multirate_loop URDF
#include <cmath>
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
    q << 0.0, 0.6, 0.8, 0.0;
    KinematicsData start(*model);
    computeKinematics(*model, start, eta, q);
    const Eigen::Vector3d goal = start.T_world_tip.translation() + Eigen::Vector3d(0.3, 0.2, 0.1);  // [m]

    auto position = std::make_shared<tasks::Position>(goal, 4.0);
    std::vector<TaskPriority::TaskPtr> stack;
    for (int j = 0; j < 3; ++j) stack.push_back(std::make_shared<tasks::JointLimit>(j, 0.05, 0.12));
    stack.push_back(position);
    ControllerOptions options;
    options.max_velocity = Eigen::VectorXd::Constant(1, 0.5);
    auto ctrl = std::make_shared<TaskPriority>(model, stack, options);
    ctrl->setReachWeighting(ReachWeighting{3, 0.6, 1.0, 200.0});
    MultiRateScheduler sched(ctrl, 10.0, 200.0);

    const double dt = 1.0 / 200.0, tau = 1.0;  // [s]
    const Eigen::Vector3d current(0.05, 0.0, 0.0);  // [m/s], world
    Eigen::VectorXd zeta(model->dof());
    Eigen::Vector4d base_velocity = Eigen::Vector4d::Zero();  // (yaw rate, u, v, w) really achieved
    double worst_late = 0.0;
    for (int k = 0; k < 200 * 30; ++k) {  // 30 s
      if (isFailure(sched.step(eta, q, zeta))) {
        std::fprintf(stderr, "controller failed: %s\n", statusString(ctrl->status()));
        return 1;
      }
      base_velocity += (zeta.head<4>() - base_velocity) * (1.0 - std::exp(-dt / tau));
      eta[5] += base_velocity[0] * dt;
      eta.head<3>() += (rotationFromRpy(eta[3], eta[4], eta[5]) * base_velocity.tail<3>() + current) * dt;
      q += zeta.tail(4) * dt;
      if (k > 200 * 20) worst_late = std::max(worst_late, position->error().norm());
    }
    std::printf("full updates: %ld, arm-only updates: %ld\n", sched.fullUpdates(), sched.armUpdates());
    std::printf("tip error over the last 10 s: at most %.4f m\n", worst_late);
    std::printf("base weight in reach: %.1f\n", ctrl->effectiveWeights()[0]);
    return worst_late < 0.05 ? 0 : 1;
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
