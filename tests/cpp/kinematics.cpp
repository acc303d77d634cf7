// Kinematics: Jacobian against finite differences on every robot and preset,
// and DH chains against KDL's own solvers.
#include <gtest/gtest.h>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include "test_helpers.hpp"

using namespace kinstack;

namespace {
const std::vector<std::pair<std::string, std::string>> kRobots{
    {"girona500_arm.urdf", "ee"}, {"arm7.urdf", "tcp"},     {"kobuki_swift.urdf", "ee"},      {"youbot.urdf", "ee"},
    {"car_arm.urdf", "ee"},       {"planar3.urdf", "ee"}, {"thruster_auv_arm.urdf", "ee"}};
const std::vector<std::string> kPresets{"fixed", "unicycle", "planar", "girona500", "floating"};
}  // namespace

TEST(Kinematics, JacobianMatchesFiniteDifferencesOnEveryRobotAndPreset) {
  std::mt19937 gen(7);
  for (const auto& [file, tip] : kRobots) {
    for (const auto& preset : kPresets) {
      const RobotModel model = RobotModel::fromUrdfFile(test::urdfPath(file), tip, "", baseAxesFromPreset(preset));
      KinematicsData data(model);
      for (int trial = 0; trial < 10; ++trial) {
        const test::State s = test::randomState(model, gen);
        computeKinematics(model, data, s.eta, s.q);
        const Matrix6Xd fd = test::finiteDifferenceJacobian(model, s);
        EXPECT_LT((data.J_world_tip - fd).cwiseAbs().maxCoeff(), 1e-7) << file << " base " << preset;
      }
    }
  }
}

TEST(Kinematics, DhChainMatchesKdlSolvers) {
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    const int n = 3 + trial % 6;
    Eigen::MatrixXd dh(n, 4);
    KDL::Chain chain;
    for (int i = 0; i < n; ++i) {
      dh.row(i) << 0.5 * u(gen), M_PI * u(gen), 0.5 * u(gen), M_PI * u(gen);
      // KDL::Frame::DH(a, alpha, d, theta) = Rz(theta) Tz(d) Tx(a) Rx(alpha).
      chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame::DH(dh(i, 2), dh(i, 3), dh(i, 0), dh(i, 1))));
    }
    const RobotModel model = RobotModel::fromDh(dh, {}, Eigen::Isometry3d::Identity(), Eigen::MatrixXd());
    KinematicsData data(model);
    KDL::ChainFkSolverPos_recursive fk(chain);
    KDL::ChainJntToJacSolver jac(chain);
    KDL::JntArray q(static_cast<unsigned>(n));
    Eigen::VectorXd qe(n);
    for (int i = 0; i < n; ++i) qe[i] = q(static_cast<unsigned>(i)) = M_PI * u(gen);
    KDL::Frame F;
    KDL::Jacobian J(static_cast<unsigned>(n));
    ASSERT_EQ(fk.JntToCart(q, F), 0);
    ASSERT_EQ(jac.JntToJac(q, J), 0);
    computeKinematics(model, data, Vector6d::Zero(), qe);
    for (int r = 0; r < 3; ++r) {
      EXPECT_NEAR(data.T_world_tip.translation()[r], F.p(r), 1e-12);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(data.T_world_tip.linear()(r, c), F.M(r, c), 1e-12);
    }
    // KDL's Jacobian: reference point at the tip, base-frame axes, rows [v; w].
    EXPECT_LT((data.J_world_tip - J.data).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Kinematics, ReversedChainIsTheInverse) {
  const RobotModel fwd = RobotModel::fromUrdfFile(test::urdfPath("arm7.urdf"), "tcp", "", {});
  const RobotModel bwd = RobotModel::fromUrdfFile(test::urdfPath("arm7.urdf"), "base", "tcp", {});
  ASSERT_EQ(bwd.nJoints(), 7);
  KinematicsData df(fwd), db(bwd);
  std::mt19937 gen(3);
  for (int trial = 0; trial < 10; ++trial) {
    const test::State s = test::randomState(fwd, gen);
    computeKinematics(fwd, df, Vector6d::Zero(), s.q);
    computeKinematics(bwd, db, Vector6d::Zero(), s.q.reverse());
    EXPECT_TRUE((df.T_world_tip.inverse().matrix() - db.T_world_tip.matrix()).isZero(1e-10));
  }
}

TEST(Kinematics, BaseColumnsAtZeroAttitude) {
  // Level base: yaw turns about world z through the body origin, v_x moves along world x.
  const RobotModel model = RobotModel::fromUrdfFile(test::urdfPath("girona500_arm.urdf"), "ee", "", baseAxesFromPreset("girona500"));
  KinematicsData data(model);
  Vector6d eta = Vector6d::Zero();
  eta.head<3>() << 3, 4, 5;
  computeKinematics(model, data, eta, Eigen::VectorXd::Zero(4));
  const Eigen::Vector3d r = data.T_world_tip.translation() - eta.head<3>();
  EXPECT_TRUE(data.J_world_tip.col(0).isApprox((Vector6d() << -r.y(), r.x(), 0, 0, 0, 1).finished(), 1e-12));
  EXPECT_TRUE(data.J_world_tip.col(1).isApprox((Vector6d() << 1, 0, 0, 0, 0, 0).finished(), 1e-12));
}
