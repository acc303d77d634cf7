// Multi-rate control of the Girona500 AUV without Python (lecture 4, section 3.2): the full
// update at 10 Hz, the arm alone at 200 Hz, with the reach weighting keeping the base still once
// the goal is within the arm's reach. The plant, from kinstack::sim (the models kinstack.sim runs
// from Python): the Girona500's velocity loop (1 m/s, 0.6 rad/s) followed with a 1 s lag on
// every axis, in a steady 5 cm/s current; an ideal arm.
//
//   multirate_loop URDF
#include <cmath>
#include <cstdio>
#include <kinstack/kinstack.hpp>
#include <kinstack/sim.hpp>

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

    const double dt = 1.0 / 200.0;  // [s]
    sim::WaterCurrent current;
    current.steady = Eigen::Vector3d(0.05, 0.0, 0.0);  // [m/s], world
    sim::FirstOrderLagPlant plant(std::make_shared<sim::Girona500Plant>(1.0, 0.6), Vector6d::Constant(1.0),
                                  /*noise=*/0.0, /*bias=*/Vector6d::Zero(), /*has_current=*/true, current);
    Eigen::VectorXd zeta(model->dof()), u(plant.nActuators());
    Eigen::Vector3d v, w;  // the body twist the plant achieves [m/s], [rad/s]
    double worst_late = 0.0;
    for (int k = 0; k < 200 * 30; ++k) {  // 30 s
      if (isFailure(sched.step(eta, q, zeta))) {
        std::fprintf(stderr, "controller failed: %s\n", statusString(ctrl->status()));
        return 1;
      }
      plant.command(zeta.data(), eta, u);  // the base part of zeta: velocity-loop set-points
      plant.twist(u, eta, v, w);
      plant.step(u, dt);
      integratePose(eta, v, w, dt);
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
