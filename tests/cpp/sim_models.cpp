// kinstack::sim against independent oracles: closed-form trajectories of each base model under a
// held command, the SE(3) exponential's group property (gimbal lock included), the exact step
// response of the first-order lag, the steady state of the mass-damping dynamics, and the closed
// loop writing into caller-owned buffers.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <memory>
#include <vector>

#include "kinstack/kinstack.hpp"
#include "kinstack/sim.hpp"

using namespace kinstack;

namespace {

Eigen::Matrix3d rotationOf(const Vector6d& eta) { return rotationFromRpy(eta[3], eta[4], eta[5]); }

// Runs `plant` for `seconds` under the base command zeta_base, integrating the pose as the closed
// loop does (twist, step, exact pose update), from eta.
Vector6d drive(sim::BasePlant& plant, const std::vector<double>& zeta_base, double seconds, double dt,
               Vector6d eta = Vector6d::Zero()) {
  Eigen::VectorXd u(plant.nActuators());
  Eigen::Vector3d v, w;
  const long steps = std::lround(seconds / dt);
  for (long k = 0; k < steps; ++k) {
    plant.command(zeta_base.data(), eta, u);
    plant.twist(u, eta, v, w);
    plant.step(u, dt);
    integratePose(eta, v, w, dt);
  }
  return eta;
}

// The pose after t under a constant planar twist (forward speed vx, turn rate wz) from the origin.
Eigen::Vector3d arc(double vx, double wz, double t) {
  return {vx / wz * std::sin(wz * t), vx / wz * (1 - std::cos(wz * t)), wz * t};
}

}  // namespace

TEST(PoseIntegration, StepsComposeToTheExponentialOfTheWholeTwist) {
  // exp(xi t1) exp(xi t2) = exp(xi (t1 + t2)): 1000 steps of 1 ms equal one step of 1 s.
  const Eigen::Vector3d v(0.3, -0.2, 0.5), w(0.4, -0.7, 1.1);
  Vector6d many;
  many << 1.0, 2.0, -0.5, 0.2, -0.3, 2.9;
  Vector6d once = many;
  for (int k = 0; k < 1000; ++k) integratePose(many, v, w, 1e-3);
  integratePose(once, v, w, 1.0);
  EXPECT_LT((many.head<3>() - once.head<3>()).norm(), 1e-12);
  EXPECT_LT((rotationOf(many) - rotationOf(once)).norm(), 1e-12);
}

TEST(PoseIntegration, APlanarTwistDrawsTheCircularArc) {
  Vector6d eta = Vector6d::Zero();
  for (int k = 0; k < 400; ++k) integratePose(eta, Eigen::Vector3d(0.8, 0, 0), Eigen::Vector3d(0, 0, 0.5), 0.01);
  const Eigen::Vector3d expected = arc(0.8, 0.5, 4.0);
  EXPECT_NEAR(eta[0], expected[0], 1e-12);
  EXPECT_NEAR(eta[1], expected[1], 1e-12);
  EXPECT_NEAR(eta[5], expected[2], 1e-12);
  EXPECT_NEAR(eta[2], 0.0, 1e-15);
}

TEST(PoseIntegration, YawStaysContinuousOverTurns) {
  Vector6d eta = Vector6d::Zero();
  for (int k = 0; k < 1000; ++k) integratePose(eta, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 2.0), 0.01);
  EXPECT_NEAR(eta[5], 20.0, 1e-9);  // about 3.2 turns, no wrap to (-pi, pi]
}

TEST(PoseIntegration, ThroughGimbalLockTheRotationStaysExact) {
  // A pitch rate through pitch = pi/2, where roll and yaw are not separable: the angles may
  // change representation, the rotation they give may not.
  Vector6d eta = Vector6d::Zero();
  eta[5] = 0.4;
  const Eigen::Vector3d w(0.0, 1.0, 0.0);
  const double dt = M_PI / 2 / 500;
  for (int k = 0; k < 1000; ++k) integratePose(eta, Eigen::Vector3d::Zero(), w, dt);  // pitch 0 -> pi/2 -> pi
  const Eigen::Matrix3d expected = rotationFromRpy(0, 0, 0.4) * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_LT((rotationOf(eta) - expected).norm(), 1e-9);
  EXPECT_TRUE(eta.allFinite());
}

TEST(SimBaseModels, UnicycleAndDifferentialDriveDrawTheArcOfTheirCommand) {
  sim::UnicyclePlant unicycle(0.5, 1.5, 0.0);
  const Vector6d a = drive(unicycle, {0.6, 0.4}, 3.0, 0.005);  // axes (yaw, x): turn rate, forward speed
  const Eigen::Vector3d expected = arc(0.4, 0.6, 3.0);
  EXPECT_NEAR(a[0], expected[0], 1e-10);
  EXPECT_NEAR(a[1], expected[1], 1e-10);
  EXPECT_NEAR(a[5], expected[2], 1e-10);

  // Rim speeds v -+ w track / 2: the same arc.
  sim::UnicyclePlant diff(2.0, 2.0, 0.35);
  Eigen::VectorXd u(2);
  const double z[2] = {0.6, 0.4};
  diff.command(z, Vector6d::Zero(), u);
  EXPECT_NEAR(u[0], 0.4 - 0.6 * 0.35 / 2, 1e-15);
  EXPECT_NEAR(u[1], 0.4 + 0.6 * 0.35 / 2, 1e-15);
  const Vector6d b = drive(diff, {0.6, 0.4}, 3.0, 0.005);
  EXPECT_LT((a - b).norm(), 1e-12);
}

TEST(SimBaseModels, CommandsBeyondTheLimitsAreScaledUniformly) {
  // Girona500: (u, v, w, yaw rate) scaled by one factor, so the direction of motion is kept.
  sim::Girona500Plant auv(1.0, 0.6);
  Eigen::VectorXd u(4);
  const double z[4] = {0.3, 2.0, -1.0, 0.5};  // axes (yaw, x, y, z)
  auv.command(z, Vector6d::Zero(), u);
  EXPECT_NEAR(u.cwiseAbs().maxCoeff(), 1.0, 1e-15);
  Eigen::Vector4d expected(2.0, -1.0, 0.5, 0.3);
  EXPECT_LT((u - expected / 2.0).norm(), 1e-15);
}

TEST(SimBaseModels, MecanumWheelSpeedsFollowTheRollerFormula) {
  const double r = 0.05, k = 0.228 + 0.158;
  sim::MecanumPlant base(r, 0.228, 0.158, 20.0);
  const double z[3] = {0.2, 0.3, -0.1};  // axes (yaw, x, y)
  Eigen::VectorXd u(4);
  base.command(z, Vector6d::Zero(), u);
  for (int i = 0; i < 4; ++i) {
    const double sy = (i == 0 || i == 3) ? -1 : 1, sw = (i == 0 || i == 2) ? -1 : 1;
    EXPECT_NEAR(u[i], (0.3 + sy * -0.1 + sw * k * 0.2) / r, 1e-12);
  }
  Eigen::Vector3d v, w;
  base.twist(u, Vector6d::Zero(), v, w);
  EXPECT_LT((v - Eigen::Vector3d(0.3, -0.1, 0)).norm(), 1e-12);
  EXPECT_NEAR(w[2], 0.2, 1e-12);
}

TEST(SimBaseModels, CarLikeSteersAtItsRateThenDrawsTheTurningCircle) {
  sim::CarLikePlant car({0.5, 1.0, 0.6, 1.0, 0.02});  // wheelbase, max speed, max steering, its rate, min speed
  Eigen::VectorXd u(2);
  const double z[2] = {10.0, 0.5};  // a turn rate the steering cannot reach: it saturates at 0.6 rad
  Vector6d eta = Vector6d::Zero();
  Eigen::Vector3d v, w;
  const double dt = 0.01;
  for (int k = 0; k < 30; ++k) {  // 0.3 s at 1 rad/s: 0.3 rad
    car.command(z, eta, u);
    car.twist(u, eta, v, w);
    car.step(u, dt);
  }
  EXPECT_NEAR(car.state()[0], 0.3, 1e-12);
  for (int k = 0; k < 100; ++k) {
    car.command(z, eta, u);
    car.step(u, dt);
  }
  EXPECT_NEAR(car.state()[0], 0.6, 1e-12);
  car.twist(u, eta, v, w);
  EXPECT_NEAR(w[2], 0.5 * std::tan(0.6) / 0.5, 1e-12);  // v tan(delta) / L
}

// Four horizontal thrusters on (yaw, x, y): two along x at y = -+0.3 m, two along y at x = +-0.3 m.
static sim::ThrusterPlant fourHorizontalThrusters() {
  Eigen::Matrix3Xd positions(3, 4), directions(3, 4);
  positions << 0, 0, 0.3, -0.3, -0.3, 0.3, 0, 0, 0, 0, 0, 0;
  directions << 2, 2, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0;  // not unit: the plant normalises them
  return sim::ThrusterPlant({2, 3, 4}, positions, directions, Eigen::Vector3d(20, 50, 60), Eigen::VectorXd::Ones(4), 100.0);
}

TEST(SimBaseModels, ThrusterAllocationDeliversTheDemandedForce) {
  // Four horizontal thrusters on (yaw, x, y): B A = I on the controlled rows while unsaturated.
  sim::ThrusterPlant vehicle = fourHorizontalThrusters();
  Eigen::MatrixXd B(3, 4);  // yaw torque [N m], x and y forces [N] per unit thrust
  B << 0.3, -0.3, 0.3, -0.3, 1, 1, 0, 0, 0, 0, 1, 1;
  EXPECT_LT((vehicle.configuration() - B).norm(), 1e-15);
  const double z[3] = {0.1, 0.4, -0.2};
  Eigen::VectorXd u(4), tau(3);
  vehicle.command(z, Vector6d::Zero(), u);
  vehicle.generalizedForce(u, tau);
  EXPECT_LT((tau - Eigen::Vector3d(20 * 0.1, 50 * 0.4, 60 * -0.2)).norm(), 1e-12);
  Eigen::Vector3d v, w;
  vehicle.twist(u, Vector6d::Zero(), v, w);  // tau / damping: the commanded velocities
  EXPECT_NEAR(w[2], 0.1, 1e-12);
  EXPECT_NEAR(v[0], 0.4, 1e-12);
  EXPECT_NEAR(v[1], -0.2, 1e-12);
}

TEST(SimBaseModels, AFailedThrusterGetsNothingAndTheOthersStillDeliver) {
  sim::ThrusterPlant vehicle = fourHorizontalThrusters();
  vehicle.fail(0);
  const double z[3] = {0.1, 0.4, -0.2};
  Eigen::VectorXd u(4), tau(3);
  vehicle.command(z, Vector6d::Zero(), u);
  EXPECT_EQ(u[0], 0.0);
  vehicle.generalizedForce(u, tau);  // three thrusters left span (yaw, x, y): the demand is met
  EXPECT_LT((tau - Eigen::Vector3d(20 * 0.1, 50 * 0.4, 60 * -0.2)).norm(), 1e-12);
  EXPECT_THROW(vehicle.fail(4), InvalidArgument);
  vehicle.reset();  // every thruster healthy again
  EXPECT_EQ(vehicle.healthy().sum(), 4.0);
}

TEST(SimBaseModels, ThrustersThatCannotActuateADofAreRefused) {
  Eigen::Matrix3Xd positions = Eigen::Matrix3Xd::Zero(3, 5), directions(3, 5);
  directions << 1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0;  // all along x, at the origin: no y, no yaw
  EXPECT_THROW(sim::ThrusterPlant({2, 3, 4}, positions, directions, Eigen::Vector3d::Ones(), Eigen::VectorXd::Ones(5), 10.0),
               InvalidArgument);
}

TEST(SimBaseModels, ResetRestoresTheInitialState) {
  sim::CarLikePlant car({0.5, 1.0, 0.6, 1.0, 0.02});
  Eigen::VectorXd u(2);
  u << 0.5, 0.4;
  car.step(u, 0.1);
  EXPECT_GT(car.steering(), 0.0);
  car.reset();
  EXPECT_EQ(car.steering(), 0.0);
}

TEST(SimDynamics, TheFirstOrderLagIsExactForAHeldCommand) {
  const double tau = 0.8, dt = 0.01;
  Vector6d taus = Vector6d::Constant(tau);
  sim::FirstOrderLagPlant plant(std::make_shared<sim::Girona500Plant>(1.0, 0.6), taus, 0.0, Vector6d::Zero(), false, {});
  Eigen::VectorXd u(4);
  Eigen::Vector3d v, w;
  const double z[4] = {0.0, 0.5, 0.0, 0.0};
  Vector6d eta = Vector6d::Zero();
  for (int k = 1; k <= 200; ++k) {
    plant.command(z, eta, u);
    plant.twist(u, eta, v, w);
    plant.step(u, dt);
    plant.twist(u, eta, v, w);
    ASSERT_NEAR(v[0], 0.5 * (1 - std::exp(-k * dt / tau)), 1e-12) << "step " << k;
  }
}

TEST(SimDynamics, ACurrentCarriesTheVehicleAlong) {
  sim::WaterCurrent current;
  current.steady = Eigen::Vector3d(0.05, -0.02, 0.0);
  sim::InCurrentPlant plant(std::make_shared<sim::Girona500Plant>(1.0, 0.6), current);
  Vector6d eta = Vector6d::Zero();
  eta[5] = 1.0;  // heading: the current is in world axes whatever the heading
  const Vector6d end = drive(plant, {0, 0, 0, 0}, 10.0, 0.01, eta);
  EXPECT_NEAR(end[0], 0.5, 1e-12);
  EXPECT_NEAR(end[1], -0.2, 1e-12);
}

TEST(SimDynamics, MassDampingReachesTheCommandedVelocity) {
  // m nu_dot = B u - d nu under a PI loop: the surge velocity settles at the command.
  auto vehicle = std::make_shared<sim::ThrusterPlant>(fourHorizontalThrusters());
  sim::MassDampingPlant plant(vehicle, {5, 0, 1}, Eigen::Vector3d(40, 150, 160), Eigen::Vector3d(20, 50, 60), 2.0, 0.5,
                              0.0, Vector6d::Zero(), false, {});
  Vector6d eta = Vector6d::Zero();
  Eigen::VectorXd u(4);
  Eigen::Vector3d v, w;
  const double z[3] = {0.0, 0.3, 0.0};
  for (int k = 0; k < 4000; ++k) {  // 40 s
    plant.command(z, eta, u);
    plant.twist(u, eta, v, w);
    plant.step(u, 0.01);
  }
  plant.twist(u, eta, v, w);
  EXPECT_NEAR(v[0], 0.3, 1e-4);
  EXPECT_NEAR(v[1], 0.0, 1e-9);
  EXPECT_NEAR(w[2], 0.0, 1e-9);
}

namespace {

// The Girona500 arm at q0 = (0, 0.6, 0.8, 0) and a goal 0.4 m ahead of its tip.
struct GironaReach {
  std::shared_ptr<const RobotModel> model = std::make_shared<const RobotModel>(
      RobotModel::fromUrdfFile(KINSTACK_URDF_DIR "/girona500_arm.urdf", "ee", "", baseAxesFromPreset("girona500")));
  Eigen::VectorXd q0 = (Eigen::VectorXd(4) << 0.0, 0.6, 0.8, 0.0).finished();
  Eigen::Vector3d goal;
  GironaReach() {
    KinematicsData start(*model);
    computeKinematics(*model, start, Vector6d::Zero(), q0);
    goal = start.T_world_tip.translation() + Eigen::Vector3d(0.4, 0.1, 0.1);
  }
};

}  // namespace

TEST(SimClosedLoop, WritesCallerOwnedSeriesAndReachesTheGoal) {
  const GironaReach r;
  const auto& model = r.model;
  const Eigen::VectorXd& q0 = r.q0;
  const Eigen::Vector3d& goal = r.goal;
  auto position = std::make_shared<tasks::Position>(goal, 2.0);
  auto controller = std::make_shared<TaskPriority>(model, std::vector<TaskPriority::TaskPtr>{position});
  const long steps = 400;
  sim::ClosedLoop loop(controller, Vector6d::Zero(), q0, steps, 40.0, 5);
  ASSERT_EQ(loop.columns().joints, 4);
  ASSERT_EQ(loop.columns().dof, 8);
  ASSERT_EQ(loop.columns().tasks, 1);
  std::vector<double> t(steps), eta(steps * 6), errors(steps), actuators(steps * 4);
  sim::Series series;  // the rest stay null: not written
  series.t = t.data();
  series.eta = eta.data();
  series.task_errors = errors.data();
  loop.setSeries(series);
  sim::Girona500Plant auv(1.0, 0.6);
  loop.run(auv, 0, steps / 2, actuators.data());
  loop.run(auv, steps / 2, steps, actuators.data());  // two stretches: one run
  for (long k = 0; k < steps; ++k) ASSERT_DOUBLE_EQ(t[k], k / 40.0);
  EXPECT_GT(errors[0], 0.4);
  EXPECT_LT(errors[steps - 1], 1e-3);
  EXPECT_GT(std::abs(eta[(steps - 1) * 6]), 0.01);  // the base moved
  EXPECT_NEAR(eta[(steps - 1) * 6], loop.eta()[0], 0.05);  // the last row: the state one step earlier
  EXPECT_THROW(loop.run(auv, 0, steps + 1, nullptr), InvalidArgument);
  sim::UnicyclePlant wrong(1.0, 1.0, 0.0);
  EXPECT_THROW(loop.run(wrong, 0, 1, nullptr), InvalidArgument);  // 2 axes, the robot 4
  EXPECT_THROW(sim::ClosedLoop(controller, Vector6d::Zero(), Eigen::VectorXd::Zero(3), steps, 40.0, 5), ShapeError);
}

namespace {

// A whole-robot plant that integrates the Girona500 model itself (twist, exact pose update, joint
// rates) and hands back what it measured: the same arithmetic as the loop's BasePlant path, so
// both loops must write the same series.
class IntegratingRobotPlant final : public sim::RobotPlant {
 public:
  IntegratingRobotPlant(const Vector6d& eta0, const Eigen::VectorXd& q0) : eta_(eta0), q_(q0), auv_(1.0, 0.6) {}
  int nActuators() const override { return 4; }
  void command(const Eigen::VectorXd& zeta, const Vector6d& eta, const Eigen::VectorXd& q,
               Eigen::Ref<Eigen::VectorXd> u) override {
    EXPECT_EQ((eta - eta_).norm(), 0.0);  // the loop measures what the plant reported
    EXPECT_EQ((q - q_).norm(), 0.0);
    auv_.command(zeta.data(), eta, u);
    qdot_ = zeta.tail(q_.size());
    u_ = u;
    ++commands;
  }
  void advance(const Eigen::VectorXd& u, double dt, Eigen::Ref<sim::StateRows> states) override {
    EXPECT_EQ((u - u_).norm(), 0.0);
    Eigen::Vector3d v, w;
    for (Eigen::Index s = 0; s < states.rows(); ++s) {
      auv_.twist(u, eta_, v, w);
      integratePose(eta_, v, w, dt);
      q_ = q_ + qdot_ * dt;
      states.row(s).head<6>() = eta_.transpose();
      states.row(s).tail(q_.size()) = q_.transpose();
    }
  }
  int commands = 0;

 private:
  Vector6d eta_;
  Eigen::VectorXd q_, qdot_, u_;
  sim::Girona500Plant auv_;
};

}  // namespace

TEST(SimClosedLoop, AWholeRobotPlantThatIntegratesAsTheLoopDoesWritesTheSameSeries) {
  const GironaReach r;
  const auto& model = r.model;
  const Eigen::VectorXd& q0 = r.q0;
  const Eigen::Vector3d& goal = r.goal;
  const long steps = 200;
  std::vector<double> eta[2], q[2], margins[2], errors[2], actuators[2];
  for (int which = 0; which < 2; ++which) {
    auto position = std::make_shared<tasks::Position>(goal, 2.0);
    auto limits = std::make_shared<tasks::JointLimit>(1, 0.05, 0.12, -0.7, 0.7, 0.5);  // joint 1 kept in [-0.7, 0.7]
    auto controller = std::make_shared<TaskPriority>(model, std::vector<TaskPriority::TaskPtr>{limits, position});
    sim::ClosedLoop loop(controller, Vector6d::Zero(), q0, steps, 40.0, 5);
    eta[which].resize(steps * 6);
    q[which].resize(steps * 4);
    margins[which].resize(steps * 4);
    errors[which].resize(steps * 2);
    actuators[which].resize(steps * 4);
    sim::Series series;
    series.eta = eta[which].data();
    series.q = q[which].data();
    series.limit_margins = margins[which].data();
    series.task_errors = errors[which].data();
    loop.setSeries(series);
    if (which == 0) {
      sim::Girona500Plant auv(1.0, 0.6);
      loop.run(auv, 0, steps, actuators[which].data());
    } else {
      IntegratingRobotPlant plant(Vector6d::Zero(), q0);
      loop.run(plant, 0, steps / 2, actuators[which].data());
      loop.run(plant, steps / 2, steps, actuators[which].data());
      EXPECT_EQ(plant.commands, steps);
    }
  }
  for (std::size_t i = 0; i < eta[0].size(); ++i) ASSERT_NEAR(eta[0][i], eta[1][i], 1e-12);
  for (std::size_t i = 0; i < q[0].size(); ++i) ASSERT_NEAR(q[0][i], q[1][i], 1e-12);
  for (std::size_t i = 0; i < margins[0].size(); ++i) {  // (the continuous joint's margin is inf in both)
    ASSERT_TRUE(margins[0][i] == margins[1][i] || std::abs(margins[0][i] - margins[1][i]) < 1e-12) << i;
  }
  for (std::size_t i = 0; i < actuators[0].size(); ++i) ASSERT_NEAR(actuators[0][i], actuators[1][i], 1e-12);
  EXPECT_LT(errors[1][(steps - 1) * 2 + 1], 1e-2);  // it reached the goal
}
