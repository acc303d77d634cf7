// Bad input to the model and the kinematics: typed exceptions with messages
// that name the problem.
#include <gtest/gtest.h>

#include <fstream>
#include <limits>

#include "test_helpers.hpp"

using namespace kinstack;

namespace {
template <typename E, typename F>
std::string messageOf(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("wrong exception type: ") + e.what();
  }
  return "no exception";
}
}  // namespace

TEST(ModelErrors, MissingFileNamesThePath) {
  const auto msg = messageOf<FileError>([] { RobotModel::fromUrdfFile("/nonexistent/robot.urdf", "ee", "", {}); });
  EXPECT_NE(msg.find("/nonexistent/robot.urdf"), std::string::npos) << msg;
}

TEST(ModelErrors, MalformedXml) {
  const auto msg = messageOf<ModelError>([] { RobotModel::fromUrdfString("<robot name='x'><link", "ee", "", {}, "'inline'"); });
  EXPECT_NE(msg.find("'inline' could not be parsed"), std::string::npos) << msg;
}

TEST(ModelErrors, UnknownLinkListsTheLinks) {
  const auto msg = messageOf<ModelError>([] { RobotModel::fromUrdfFile(test::urdfPath("arm7.urdf"), "hand", "", {}); });
  EXPECT_NE(msg.find("no link 'hand'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'tcp'"), std::string::npos) << msg;
}

TEST(ModelErrors, NoDegreeOfFreedom) {
  const auto msg = messageOf<ModelError>([] { RobotModel::fromUrdfFile(test::urdfPath("arm7.urdf"), "tcp", "flange", {}); });
  EXPECT_NE(msg.find("no degree of freedom"), std::string::npos) << msg;
}

TEST(ModelErrors, BaseAxesAndPresets) {
  EXPECT_NE(messageOf<InvalidArgument>([] { baseAxesFromPreset("boat"); }).find("valid presets"), std::string::npos);
  EXPECT_NE(messageOf<InvalidArgument>([] { baseAxesFromNames({"yaw", "heave"}); }).find("\"heave\""), std::string::npos);
  EXPECT_NE(messageOf<InvalidArgument>([] { baseAxesFromNames({"x", "yaw"}); }).find("canonical order"), std::string::npos);
  EXPECT_EQ(baseAxesFromNames({"pitch", "z"}), (std::vector<BaseAxis>{BaseAxis::Pitch, BaseAxis::Z}));
}

TEST(ModelErrors, StateShapeAndFiniteness) {
  const RobotModel model = RobotModel::fromUrdfFile(test::urdfPath("arm7.urdf"), "tcp", "", {});
  KinematicsData data(model);
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(7);
  const auto shape = messageOf<ShapeError>([&] { computeKinematics(model, data, Eigen::VectorXd::Zero(5), q); });
  EXPECT_EQ(shape, "eta: expected shape (6,), received (5,)");
  Eigen::VectorXd bad = q;
  bad[3] = std::nan("");
  const auto nan = messageOf<NonFiniteError>([&] { computeKinematics(model, data, Vector6d::Zero(), bad); });
  EXPECT_NE(nan.find("q: entry 3 is nan"), std::string::npos) << nan;
  const RobotModel other = RobotModel::fromUrdfFile(test::urdfPath("arm7.urdf"), "tcp", "", baseAxesFromPreset("planar"));
  EXPECT_NE(messageOf<ShapeError>([&] { computeKinematics(other, data, Vector6d::Zero(), q); }).find("KinematicsData"),
            std::string::npos);
}

TEST(ModelErrors, VelocityLimitsFromTheUrdf) {
  // <limit velocity> per joint (0 or none: unbounded), +inf on the base axes; a negative one
  // names its joint.
  const std::string urdf = R"(<robot name='r'>
    <link name='base'/><link name='a'/><link name='b'/>
    <joint name='j1' type='revolute'><parent link='base'/><child link='a'/><axis xyz='0 0 1'/>
      <limit lower='-1' upper='1' effort='1' velocity='2.5'/></joint>
    <joint name='j2' type='continuous'><parent link='a'/><child link='b'/><axis xyz='0 0 1'/>
      <limit effort='1' velocity='0'/></joint>
  </robot>)";
  const RobotModel m = RobotModel::fromUrdfString(urdf, "b", "", baseAxesFromPreset("planar"));
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(m.loadedFromUrdf());
  EXPECT_EQ(m.velocityLimits(), (Eigen::VectorXd(5) << inf, inf, inf, 2.5, inf).finished());
  std::string negative = urdf;
  negative.replace(negative.find("velocity='2.5'"), 14, "velocity='-2.5'");
  const auto msg = messageOf<ModelError>([&] { RobotModel::fromUrdfString(negative, "b", "", {}); });
  EXPECT_NE(msg.find("joint 'j1' has a velocity limit of -2.5"), std::string::npos) << msg;
  const RobotModel dh = RobotModel::fromDh((Eigen::MatrixXd(1, 4) << 0, 0, 1, 0).finished(), {},
                                           Eigen::Isometry3d::Identity(), Eigen::MatrixXd());
  EXPECT_FALSE(dh.loadedFromUrdf());
  EXPECT_TRUE(std::isinf(dh.velocityLimits()[0]));
}
