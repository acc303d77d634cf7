// kinstack::ros2::cdr against a CDR writer written here field by field (the layout of ROS 2's
// sensor_msgs/JointState, std_msgs/Float64MultiArray, geometry_msgs/Twist), and
// kinstack::ros2::CommandCycle against the controller's own update and the base model's commanded twist.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "kinstack/ros2/cdr.hpp"
#include "kinstack/ros2/command_cycle.hpp"
#include "kinstack/sim.hpp"
#include "test_helpers.hpp"

using namespace kinstack;
using namespace kinstack::ros2;

namespace {

// A little-endian CDR writer: every field aligned to its size from the byte after the header;
// the padding differs from message to message (CDR leaves it unspecified; a sender's holds
// whatever was in its memory).
int g_padding = 0x11;

struct Writer {
  std::vector<std::uint8_t> b{0, 1, 0, 0};
  void align(std::size_t n) {
    while ((b.size() - 4) % n != 0) b.push_back(static_cast<std::uint8_t>(g_padding++));
  }
  void u32(std::uint32_t v) {
    align(4);
    for (int k = 0; k < 4; ++k) b.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
  }
  void f64(double x) {
    align(8);
    std::uint8_t raw[8];
    std::memcpy(raw, &x, 8);
    b.insert(b.end(), raw, raw + 8);
  }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size() + 1));
    b.insert(b.end(), s.begin(), s.end());
    b.push_back(0);
  }
  void f64s(const std::vector<double>& xs) {
    u32(static_cast<std::uint32_t>(xs.size()));
    for (double x : xs) f64(x);
  }
};

std::vector<std::uint8_t> jointState(const std::string& frame, const std::vector<std::string>& names,
                                     const std::vector<double>& positions, const std::vector<double>& velocities = {}) {
  Writer w;
  w.u32(1766000000);  // stamp.sec
  w.u32(123456789);   // stamp.nanosec
  w.str(frame);
  w.u32(static_cast<std::uint32_t>(names.size()));
  for (const auto& n : names) w.str(n);
  w.f64s(positions);
  w.f64s(velocities);
  w.f64s({});  // effort
  return w.b;
}

bool read(const cdr::JointStatePositions& r, const std::vector<std::uint8_t>& m, Eigen::VectorXd& q) {
  return r.read(m.data(), m.size(), q);
}

}  // namespace

TEST(CdrFloat64Message, AFloat64MultiArrayIsItsEmptyLayoutThenTheValuesAlignedTo8) {
  auto m = cdr::Float64Message::float64MultiArray(2);
  m.set(0, 1.5);
  m.set(1, -2.0);
  Writer w;
  w.u32(0);  // layout.dim
  w.u32(0);  // layout.data_offset
  w.u32(2);
  w.b.insert(w.b.end(), 4, 0);  // kinstack's padding is zero
  w.f64(1.5);
  w.f64(-2.0);
  EXPECT_EQ(m.bytes(), w.b);
  m.setZero();
  EXPECT_EQ(m.value(0), 0.0);
  EXPECT_EQ(m.bytes().size(), w.b.size());
  EXPECT_THROW(cdr::Float64Message::float64MultiArray(-1), InvalidArgument);
}

TEST(CdrFloat64Message, ATwistIsSixValuesAfterTheHeader) {
  auto t = cdr::Float64Message::twist();
  Writer w;
  for (int i = 0; i < 6; ++i) {
    t.set(i, 0.25 * i - 0.5);
    w.f64(0.25 * i - 0.5);
  }
  EXPECT_EQ(t.bytes(), w.b);
}

TEST(CdrJointStatePositions, ReadsThePositionsOfTheLearnedNamesInTheLearnedOrderWhateverTheFrameId) {
  const std::vector<std::string> names{"shoulder", "elbow", "wrist_1"};
  cdr::JointStatePositions r;
  const auto first = jointState("", names, {0.1, 0.2, 0.3}, {9, 9, 9});
  ASSERT_TRUE(r.learn(first.data(), first.size(), {2, 0}));
  Eigen::VectorXd q(2);
  ASSERT_TRUE(read(r, first, q));
  EXPECT_EQ(q[0], 0.3);
  EXPECT_EQ(q[1], 0.1);
  // the frame id's length moves every field after it, and the alignment of the positions
  for (const std::string frame : {"a", "ab", "abc", "abcd", "base_link", "arm_base_link_frame"}) {
    const auto m = jointState(frame, names, {-1.0, 2.5, 7.25});
    ASSERT_TRUE(read(r, m, q)) << frame;
    EXPECT_EQ(q[0], 7.25) << frame;
    EXPECT_EQ(q[1], -1.0) << frame;
  }
}

TEST(CdrJointStatePositions, AnyOtherMessageReadsAsFalseWithTheOutputUntouched) {
  const std::vector<std::string> names{"j1", "j2"};
  cdr::JointStatePositions r;
  Eigen::VectorXd q = Eigen::VectorXd::Constant(2, 42.0);
  const auto good = jointState("base", names, {1.0, 2.0});
  EXPECT_FALSE(read(r, good, q)) << "nothing learned yet";
  ASSERT_TRUE(r.learn(good.data(), good.size(), {0, 1}));
  EXPECT_FALSE(read(r, jointState("base", {"j2", "j1"}, {1.0, 2.0}), q)) << "another order";
  EXPECT_FALSE(read(r, jointState("base", {"j1", "j3"}, {1.0, 2.0}), q)) << "another name";
  EXPECT_FALSE(read(r, jointState("base", {"j1", "j2", "j3"}, {1.0, 2.0, 3.0}), q)) << "more names";
  EXPECT_FALSE(read(r, jointState("base", names, {1.0}), q)) << "fewer positions than names";
  auto big_endian = good;
  big_endian[1] = 0;
  EXPECT_FALSE(read(r, big_endian, q));
  for (std::size_t cut : {std::size_t{0}, std::size_t{3}, std::size_t{15}, good.size() / 2, good.size() - 9}) {
    const std::vector<std::uint8_t> short_buffer(good.begin(), good.begin() + static_cast<long>(cut));
    EXPECT_FALSE(read(r, short_buffer, q)) << cut;
  }
  auto huge_frame = good;
  huge_frame[12] = huge_frame[13] = huge_frame[14] = huge_frame[15] = 0xFF;
  EXPECT_FALSE(read(r, huge_frame, q));
  Eigen::VectorXd wrong_size(3);
  EXPECT_FALSE(read(r, good, wrong_size));
  EXPECT_EQ(q, Eigen::VectorXd::Constant(2, 42.0));
  EXPECT_TRUE(read(r, good, q));
  EXPECT_EQ(q, Eigen::Vector2d(1.0, 2.0));
}

// Issue #34 item 8: a count of 4 with 3 values read its 4th from the velocity sequence's bytes.
// Every cut of a message (inside the positions, inside or before the velocity and effort
// sequences) is refused, as rclpy's deserialization refuses it; a whole message reads.
TEST(CdrJointStatePositions, AMessageCutAnywhereIsRefusedAsRclpyRefusesIt) {
  const std::vector<std::string> names{"j1", "j2", "j3", "j4"};
  const auto good = jointState("base_link", names, {1.0, 2.0, 3.0, 4.0}, {0.5, 0.25, 0.125, 0.0625});
  cdr::JointStatePositions r;
  ASSERT_TRUE(r.learn(good.data(), good.size(), {0, 1, 2, 3}));
  Eigen::VectorXd q = Eigen::VectorXd::Constant(4, 42.0);
  for (std::size_t cut = 0; cut < good.size(); ++cut) {
    const std::vector<std::uint8_t> short_buffer(good.begin(), good.begin() + static_cast<long>(cut));
    EXPECT_FALSE(read(r, short_buffer, q)) << "cut at " << cut << " of " << good.size();
    cdr::JointStatePositions fresh;
    EXPECT_FALSE(fresh.learn(short_buffer.data(), short_buffer.size(), {0, 1, 2, 3})) << "cut at " << cut;
    EXPECT_NE(cdr::JointStatePositions::malformed(short_buffer.data(), short_buffer.size()), nullptr) << cut;
  }
  EXPECT_EQ(cdr::JointStatePositions::malformed(good.data(), good.size()), nullptr);
  EXPECT_EQ(q, Eigen::VectorXd::Constant(4, 42.0));
  // Four names, a position count of 4 and only 3 values, then the (empty) velocity and effort.
  Writer w;
  w.u32(1);
  w.u32(2);
  w.str("base_link");
  w.u32(4);
  for (const auto& n : names) w.str(n);
  w.u32(4);
  for (double x : {1.0, 2.0, 3.0}) w.f64(x);
  w.u32(0);
  w.u32(0);
  EXPECT_FALSE(read(r, w.b, q));
  EXPECT_FALSE(cdr::JointStatePositions().learn(w.b.data(), w.b.size(), {0, 1, 2, 3}));
  EXPECT_STREQ(cdr::JointStatePositions::malformed(w.b.data(), w.b.size()), "the velocities end past the message");
  std::vector<std::uint8_t> huge_count{0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0x80};
  EXPECT_STREQ(cdr::JointStatePositions::malformed(huge_count.data(), huge_count.size()),
               "the name count is larger than the message");
  // A velocity count that promises more values than the buffer holds.
  auto lying_velocity = jointState("base_link", names, {1.0, 2.0, 3.0, 4.0}, {0.5});
  lying_velocity.resize(lying_velocity.size() - 4);  // the effort count gone
  EXPECT_FALSE(read(r, lying_velocity, q));
  EXPECT_EQ(q, Eigen::VectorXd::Constant(4, 42.0));
  ASSERT_TRUE(read(r, good, q));
  EXPECT_EQ(q, Eigen::Vector4d(1.0, 2.0, 3.0, 4.0));
}

TEST(CdrFloat64Message, ASizeOutsideItsBoundIsANamedError) {
  EXPECT_THROW(cdr::Float64Message::float64MultiArray(-1), InvalidArgument);
  EXPECT_THROW(cdr::Float64Message::float64MultiArray(cdr::Float64Message::kMaxValues + 1), InvalidArgument);
  EXPECT_THROW(cdr::Float64Message::float64MultiArray(2147483647), InvalidArgument);
  EXPECT_EQ(cdr::Float64Message::float64MultiArray(cdr::Float64Message::kMaxValues).size(),
            cdr::Float64Message::kMaxValues);
}

TEST(CdrJointStatePositions, LearnRefusesWhatItCannotReadAndKeepsWhatItHad) {
  cdr::JointStatePositions r;
  const auto good = jointState("", {"a", "b"}, {1.0, 2.0});
  EXPECT_FALSE(r.learn(good.data(), good.size(), {2})) << "an index outside the names";
  const auto mismatched = jointState("", {"a", "b"}, {1.0});
  EXPECT_FALSE(r.learn(mismatched.data(), mismatched.size(), {0}));
  const std::vector<std::uint8_t> garbage(40, 0xEE);
  EXPECT_FALSE(r.learn(garbage.data(), garbage.size(), {0}));
  EXPECT_FALSE(r.learned());
  ASSERT_TRUE(r.learn(good.data(), good.size(), {1}));
  EXPECT_FALSE(r.learn(garbage.data(), garbage.size(), {0}));
  Eigen::VectorXd q(1);
  EXPECT_TRUE(read(r, good, q));
  EXPECT_EQ(q[0], 2.0);
}

namespace {

struct MecanumArm {
  std::shared_ptr<const RobotModel> model = std::make_shared<const RobotModel>(
      RobotModel::fromUrdfFile(test::urdfPath("arm7.urdf"), "tcp", "", baseAxesFromPreset("planar")));
  std::shared_ptr<TaskPriority> controller = std::make_shared<TaskPriority>(
      model, std::vector<TaskPriority::TaskPtr>{std::make_shared<tasks::Position>(Eigen::Vector3d(1.2, -0.4, 0.6), 1.0)});
  std::shared_ptr<sim::BasePlant> base = std::make_shared<sim::MecanumPlant>(0.05, 0.2, 0.2, 1e9);
};

}  // namespace

TEST(CommandCycle, WritesTheControllersJointRatesInTheCommandsOrderAndTheCommandedTwistInTheTopicsFrame) {
  MecanumArm r;
  const std::vector<int> joints{6, 0, 3};  // a forward_command_controller for three of the seven
  const Eigen::Matrix3d flip = Eigen::Vector3d(1, -1, -1).asDiagonal();
  CommandCycle cycle(r.controller, r.base, BaseCommand::Twist, joints, flip);
  std::mt19937 gen(5);
  const test::State s = test::randomState(*r.model, gen);
  ASSERT_TRUE(cycle.step(s.eta, s.q));
  const Eigen::VectorXd zeta = r.controller->zeta();
  ASSERT_GT(zeta.norm(), 1e-3);
  const auto& jc = cycle.jointCommand();
  ASSERT_EQ(jc.size(), 3);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(jc.value(k), zeta[3 + joints[static_cast<std::size_t>(k)]]);
  Eigen::Vector3d v, w;
  r.base->commandedTwist(zeta.data(), s.eta, v, w);
  const auto& tw = cycle.baseCommand();
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(tw.value(i), (flip * v)[i]);
    EXPECT_EQ(tw.value(3 + i), (flip * w)[i]);
  }
  EXPECT_NE(tw.value(0), 0.0);
  cycle.zero();
  for (int k = 0; k < 3; ++k) EXPECT_EQ(jc.value(k), 0.0);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(tw.value(i), 0.0);
}

TEST(CommandCycle, TheActuatorCommandIsTheBaseModelsAllocation) {
  MecanumArm r;
  CommandCycle cycle(r.controller, r.base, BaseCommand::Actuators, {0}, Eigen::Matrix3d::Identity());
  std::mt19937 gen(6);
  const test::State s = test::randomState(*r.model, gen);
  ASSERT_TRUE(cycle.step(s.eta, s.q));
  Eigen::VectorXd u(4);
  r.base->command(r.controller->zeta().data(), s.eta, u);
  ASSERT_EQ(cycle.baseCommand().size(), 4);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(cycle.baseCommand().value(i), u[i]);
}

TEST(CommandCycle, AMismatchIsAnErrorNamingIt) {
  MecanumArm r;
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  auto message = [&](auto&& make) {
    try {
      make();
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([&] { CommandCycle(r.controller, r.base, BaseCommand::Twist, {7}, I); }).find("joint index 7 is outside the robot's 7 joints"), std::string::npos);
  EXPECT_NE(message([&] { CommandCycle(r.controller, nullptr, BaseCommand::Twist, {0}, I); }).find("needs the base model's plant"), std::string::npos);
  EXPECT_NE(message([&] { CommandCycle(r.controller, nullptr, BaseCommand::None, {0}, I); }).find("3 base axes"), std::string::npos);
  auto unicycle = std::make_shared<sim::UnicyclePlant>(1.0, 1.0, 0.0);
  EXPECT_NE(message([&] { CommandCycle(r.controller, unicycle, BaseCommand::Twist, {0}, I); }).find("the base model has 2 axes, the robot 3"), std::string::npos);
  // Issue #34 item 14: a NaN (or a scaling, or a reflection) as the body-to-topic axes.
  Eigen::Matrix3d nan_axes = I;
  nan_axes(1, 1) = std::nan("");
  for (const Eigen::Matrix3d& bad : {nan_axes, Eigen::Matrix3d(2.0 * I), Eigen::Matrix3d(-I)}) {
    EXPECT_NE(message([&] { CommandCycle(r.controller, r.base, BaseCommand::Twist, {0}, bad); }).find("to_topic must be a rotation"), std::string::npos);
  }
}
