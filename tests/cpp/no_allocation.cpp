// The control-loop calls allocate nothing after construction: every call to
// malloc (which operator new uses) is counted while they run.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <cstring>

#include "kinstack/kinstack_c.h"
#include "kinstack/ros2/command_cycle.hpp"
#include "kinstack/sim.hpp"
#include "test_helpers.hpp"

extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

extern "C" void* malloc(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t n, std::size_t m) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, m);
}
extern "C" void* realloc(void* p, std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}

namespace kinstack {
namespace test {
/// Counts the allocations made while f runs.
template <typename F>
long countAllocations(F&& f) {
  g_allocations = 0;
  g_counting = true;
  f();
  g_counting = false;
  return g_allocations.load();
}
}  // namespace test
}  // namespace kinstack

using namespace kinstack;
using kinstack::ros2::BaseCommand;
using kinstack::ros2::CommandCycle;
namespace cdr = kinstack::ros2::cdr;

TEST(NoAllocation, CounterSeesAllocations) {
  // The counter itself works: a vector that grows is seen.
  const long n = test::countAllocations([] {
    std::vector<double> v(100);
    v[0] = 1;
    asm volatile("" : : "g"(v.data()) : "memory");
  });
  EXPECT_GE(n, 1);
}

TEST(NoAllocation, ComputeKinematicsOnTenDofMobileManipulator) {
  const RobotModel model = RobotModel::fromUrdfFile(test::urdfPath("arm7.urdf"), "tcp", "", baseAxesFromPreset("planar"));
  ASSERT_EQ(model.dof(), 10);
  KinematicsData data(model);
  std::mt19937 gen(1);
  std::vector<test::State> states;
  for (int i = 0; i < 100; ++i) states.push_back(test::randomState(model, gen));
  double sink = 0;
  const long n = test::countAllocations([&] {
    for (int k = 0; k < 10000; ++k) {
      const auto& s = states[static_cast<std::size_t>(k % 100)];
      computeKinematics(model, data, s.eta, s.q);
      sink += data.J_world_tip(0, 0);
    }
  });
  EXPECT_EQ(n, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(NoAllocation, TaskPriorityUpdateWithEveryTaskKind) {
  for (int mode = 0; mode < 4; ++mode) {  // discrete / continuous switching, uniform / priority saturation
  auto model = std::make_shared<const RobotModel>(
      RobotModel::fromUrdfFile(test::urdfPath("arm7.urdf"), "tcp", "", baseAxesFromPreset("planar")));
  ASSERT_EQ(model->dof(), 10);
  using namespace kinstack::tasks;
  std::vector<TaskPriority::TaskPtr> stack;
  for (int j = 0; j < 7; ++j) stack.push_back(std::make_shared<JointLimit>(j, 0.3, 0.5));
  stack.push_back(std::make_shared<Obstacle>(Eigen::Vector3d(0.5, 0.0, 0.5), 0.1, 0.3, 0.4));
  stack.push_back(std::make_shared<Obstacle>(Eigen::Vector3d(0.2, 0.3, 0.6), 0.1, 0.3, 0.4, 1.0, true));
  Eigen::Isometry3d goal = Eigen::Isometry3d::Identity();
  goal.translation() << 0.6, 0.2, 0.4;
  stack.push_back(std::make_shared<Pose>(goal, 1.0));
  stack.push_back(std::make_shared<Position>(Eigen::Vector3d(0.5, 0.1, 0.5), 0.5));
  stack.push_back(std::make_shared<Orientation>(Eigen::Matrix3d::Identity(), 0.5));
  stack.push_back(std::make_shared<JointPosition>(std::string("joint4"), -1.5, 1.0));
  stack.push_back(std::make_shared<Posture>(Eigen::VectorXd::Zero(7), 0.2));
  stack.push_back(std::make_shared<BasePosition>(Eigen::Vector3d(1.0, 0.0, 0.0), 0.5));
  stack.push_back(std::make_shared<BaseHeading>(0.3, 0.5));
  ControllerOptions options;
  options.damping = 0.01;
  options.max_velocity = Eigen::VectorXd::Constant(1, 0.5);
  options.switching = (mode & 1) ? Switching::Continuous : Switching::Discrete;
  options.saturation = (mode & 2) ? Saturation::Priority : Saturation::Uniform;
  for (auto& t : stack) t->reset();
  auto ctrl_ptr = std::make_shared<TaskPriority>(model, stack, options);
  TaskPriority& ctrl = *ctrl_ptr;
  ctrl.setReachWeighting(ReachWeighting{9, 0.5, 0.9, 50.0});
  ctrl.setSlowdown(DistanceSlowdown{9, 1.0, 0.3});
  MultiRateScheduler sched(ctrl_ptr, 10.0, 100.0);
  MultiRateScheduler two_pass(ctrl_ptr, 10.0, 100.0, ArmTick::KnownBaseMotion);

  std::mt19937 gen(5);
  std::vector<test::State> states;
  for (int i = 0; i < 200; ++i) states.push_back(test::randomState(*model, gen));
  Eigen::VectorXd out(10);
  double sink = 0;
  Eigen::VectorXd seen_active = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(stack.size()));
  long cut = 0;
  const long n = test::countAllocations([&] {
    for (int k = 0; k < 5000; ++k) {
      const auto& s = states[static_cast<std::size_t>(k % 200)];
      sink += ctrl.update(s.eta, s.q)[0];
      sink += static_cast<double>(ctrl.update(s.eta, s.q, out));
      sink += ctrl.updateArmOnly(s.eta, s.q)[3];
      sink += sched.step(s.eta, s.q)[4];
      sink += two_pass.step(s.eta, s.q)[4];
      seen_active += ctrl.activations().cwiseAbs();
      cut += ctrl.saturatedLevel() >= 0;
    }
  });
  EXPECT_EQ(n, 0);
  EXPECT_TRUE(std::isfinite(sink));
  if (mode & 2) EXPECT_GT(cut, 0) << "the priority saturation ran";
  // The loop exercised the set tasks: each joint limit and obstacle switched on at some point.
  for (int i = 0; i < 9; ++i) EXPECT_GT(seen_active[i], 0) << ctrl.tasks()[static_cast<std::size_t>(i)]->name();
  }
}

TEST(NoAllocation, WholeBodyAndUvmsTasks) {
  // The intervention stack on the 6-DOF ROV with its 4-joint arm: every whole-body task kind,
  // frame tasks on non-tip links, world and robot shapes (self-collision), a moving obstacle and
  // an altimeter reading every cycle.
  for (int mode = 0; mode < 2; ++mode) {
    auto model = std::make_shared<const RobotModel>(RobotModel::fromUrdfFile(
        test::urdfPath("bluerov2_alpha.urdf"), "jaws", "", baseAxesFromPreset("floating")));
    ASSERT_EQ(model->dof(), 10);
    using namespace kinstack::tasks;
    auto hull = std::make_shared<Capsule>(0.13, Eigen::Vector3d(-0.1, 0.16, 0), Eigen::Vector3d(0.1, 0.16, 0),
                                          FrameRef("bluerov2"), "hull");
    auto forearm = std::make_shared<Capsule>(0.02, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.16, 0, 0),
                                             FrameRef("alpha_link3"), "forearm");
    auto jaws = std::make_shared<Sphere>(0.03, FrameRef("jaws"), Eigen::Vector3d::Zero(), "jaws");
    auto rock = std::make_shared<Sphere>(0.3, std::nullopt, Eigen::Vector3d(0.5, 0.0, 0.5), "rock");
    auto pipe = std::make_shared<Capsule>(0.1, Eigen::Vector3d(-1, 1, 0), Eigen::Vector3d(1, -1, 0.3), std::nullopt, "pipe");
    auto wall = std::make_shared<Plane>(Eigen::Vector3d(1, 0, 0), -1.5, "wall");
    auto seabed = std::make_shared<Plane>(Eigen::Vector3d(0, 0, -1), -1.0, "seabed");
    const Eigen::Vector3d target(0.5, 0.3, 1.0);
    auto altitude = std::make_shared<Altitude>(0.2, 1.0, 1.5, 0.3, FrameRef::root(), Eigen::Vector3d::Zero(), seabed);
    auto fov = std::make_shared<FieldOfView>(FrameRef("camera"), Eigen::Vector3d::UnitZ(), target, 1.2, 1.0, 0.8);
    std::vector<TaskPriority::TaskPtr> stack{
        std::make_shared<JointLimit>(1, 0.3, 0.5),
        altitude,
        std::make_shared<HorizontalAttitude>(0.5, 0.4, 0.3),
        std::make_shared<Clearance>(hull, rock, 0.8, 1.0),
        std::make_shared<Clearance>(forearm, pipe, 0.8, 1.0),
        std::make_shared<Clearance>(jaws, wall, 1.5, 2.0),
        std::make_shared<Clearance>(jaws, hull, 0.2, 0.3),
        fov,
        std::make_shared<Manipulability>(1e-4, 1.5e-3, 2e-3),
        std::make_shared<Reach>(target, 2.5, 2.0, 1.8),
        std::make_shared<ToolAxisTilt>(0.8, 0.7, 0.6),
        std::make_shared<AxisAlignment>(Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ(), 1.0),
        std::make_shared<Position>(target, 1.0, FrameRef("alpha_link3"), Eigen::Vector3d(0.05, 0, 0)),
        std::make_shared<Pose>(Eigen::Isometry3d::Identity(), 0.5, FrameRef("bluerov2")),
        std::make_shared<Orientation>(Eigen::Matrix3d::Identity(), 0.5, FrameRef("camera")),
    };
    ControllerOptions options;
    options.max_velocity = Eigen::VectorXd::Constant(1, 0.5);
    options.switching = mode ? Switching::Continuous : Switching::Discrete;
    TaskPriority ctrl(model, stack, options);
    std::mt19937 gen(11);
    std::vector<test::State> states;
    for (int i = 0; i < 200; ++i) states.push_back(test::randomState(*model, gen));
    double sink = 0;
    Eigen::VectorXd seen_active = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(stack.size()));
    Eigen::VectorXd margins(static_cast<Eigen::Index>(stack.size()));
    const long n = test::countAllocations([&] {
      for (int k = 0; k < 4000; ++k) {
        const auto& s = states[static_cast<std::size_t>(k % 200)];
        rock->setCenter(Eigen::Vector3d(0.5, 0.001 * (k % 50), 0.5));
        if (k % 3 == 0) altitude->setMeasuredAltitude(0.8 + 0.001 * (k % 100));
        fov->setTarget(target + Eigen::Vector3d(0.001 * (k % 20), 0, 0));
        sink += ctrl.update(s.eta, s.q)[0];
        ctrl.margins(s.eta, s.q, margins);  // (the simulator's safety figures, at every plant step)
        sink += margins[8];
        seen_active += ctrl.activations().cwiseAbs();
      }
    });
    EXPECT_EQ(n, 0);
    EXPECT_TRUE(std::isfinite(sink));
    for (std::size_t i = 0; i < 11; ++i) {
      EXPECT_GT(seen_active[static_cast<Eigen::Index>(i)], 0) << ctrl.tasks()[i]->name();
    }
  }
}

TEST(NoAllocation, EverySolverPathAndTheProjectorOnRequest) {
  // Every path (certified Cholesky, certified eigen-decomposition of a rank-deficient level,
  // Jacobi SVD above 8 rows), with and without damping, continuous switching with two tasks in
  // transition, and the projector formed on request.
  const int n = 12;
  std::mt19937 gen(4);
  std::normal_distribution<double> nd;
  Eigen::MatrixXd J1 = Eigen::MatrixXd::NullaryExpr(3, n, [&] { return nd(gen); });
  Eigen::MatrixXd J2 = Eigen::MatrixXd::Zero(2, n);  // singular values 1 and 1e-7: eigen path
  J2(0, 4) = 1.0;
  J2(1, 5) = 1e-7;
  Eigen::MatrixXd J3 = Eigen::MatrixXd::NullaryExpr(10, n, [&] { return nd(gen); });  // SVD
  Eigen::VectorXd x1 = Eigen::VectorXd::Ones(3), x2 = Eigen::VectorXd::Ones(2), x3 = Eigen::VectorXd::Ones(10);
  std::vector<TaskTerm> terms{{&J1, &x1, 1.0}, {&J2, &x2, 1.0}, {&J3, &x3, 1.0}};
  std::vector<TaskTerm> blended{{&J1, &x1, 1.0, 0.3, true}, {&J2, &x2, 1.0, 0.7, true}, {&J3, &x3, 1.0}};
  for (double damping : {0.0, 0.05}) {
    RecursiveSolver solver(n, {3, 2, 10}, SolverOptions{damping, 1e-6});
    Eigen::VectorXd zeta(n);
    double sink = 0;
    const long count = test::countAllocations([&] {
      for (int k = 0; k < 1000; ++k) {
        solver.solve(terms.data(), zeta);
        sink += zeta[0] + solver.nullSpaceProjector()(0, 0);
        solver.solve(blended.data(), zeta);
        sink += zeta[1];
      }
    });
    EXPECT_EQ(solver.configurations(), 3);
    solver.solve(terms.data(), zeta);
    EXPECT_EQ(count, 0) << "damping " << damping;
    EXPECT_EQ(solver.method(0), LevelMethod::Cholesky);
    EXPECT_EQ(solver.method(1), LevelMethod::Eigen);
    EXPECT_EQ(solver.method(2), LevelMethod::Svd);
    EXPECT_TRUE(std::isfinite(sink));
  }
}

TEST(NoAllocation, LevelSolvedInTheComplementOfTheDirectionsUsed) {
  // Five joint selections and a general row leave 4 of 10 directions for a 6-row level whose
  // singular values reach 1e-4 (past the fast path's certificate): the SVD of J N.
  const int n = 10;
  std::vector<Eigen::MatrixXd> J;
  for (int c = 0; c < 5; ++c) {
    J.push_back(Eigen::MatrixXd::Zero(1, n));
    J.back()(0, 2 * c) = 1.0;
  }
  std::mt19937 gen(5);
  std::normal_distribution<double> nd;
  J.push_back(Eigen::MatrixXd::NullaryExpr(1, n, [&] { return nd(gen); }));
  // On the five free coordinates (the odd ones), with singular values 1, 1, 1, 1e-4, 1e-4: J N
  // (4 directions) then has one singular value of 1e-4 whatever N is (interlacing).
  Eigen::MatrixXd free = Eigen::MatrixXd::NullaryExpr(6, 5, [&] { return nd(gen); });
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(free, Eigen::ComputeThinU | Eigen::ComputeThinV);
  Eigen::VectorXd s(5);
  s << 1.0, 1.0, 1.0, 1e-4, 1e-4;
  free = svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
  Eigen::MatrixXd last = Eigen::MatrixXd::Zero(6, n);
  for (int c = 0; c < 5; ++c) last.col(2 * c + 1) = free.col(c);
  J.push_back(last);
  std::vector<Eigen::VectorXd> x;
  std::vector<int> dims;
  std::vector<TaskTerm> terms;
  for (const auto& j : J) {
    dims.push_back(static_cast<int>(j.rows()));
    x.push_back(Eigen::VectorXd::Ones(j.rows()));
  }
  for (std::size_t i = 0; i < J.size(); ++i) terms.push_back({&J[i], &x[i], 1.0});
  RecursiveSolver solver(n, dims);
  Eigen::VectorXd zeta(n);
  double sink = 0;
  const long count = test::countAllocations([&] {
    for (int k = 0; k < 1000; ++k) {
      solver.solve(terms.data(), zeta);
      sink += zeta[0];
    }
  });
  EXPECT_EQ(count, 0);
  EXPECT_EQ(solver.method(6), LevelMethod::Svd);
  EXPECT_EQ(solver.rank(6), 4);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(NoAllocation, JointLimitHoldingItsBoundary) {
  // A lower task pushes joint 1 against its upper limit: the holding limit is armed and switched
  // on every cycle (one more solve), without allocating.
  auto model = std::make_shared<const RobotModel>(RobotModel::fromUrdfFile(test::urdfPath("planar3.urdf"), "ee", "", {}));
  auto limit = std::make_shared<tasks::JointLimit>(1, 0.05, 0.12, std::nullopt, std::nullopt, 0.5);
  limit->setHold(true);
  std::vector<TaskPriority::TaskPtr> stack{limit, std::make_shared<tasks::JointPosition>(1, 2.0, 1.0)};
  TaskPriority ctrl(model, stack);
  Vector6d eta = Vector6d::Zero();
  Eigen::VectorXd q(3), zeta(3);
  q << 0.0, model->joint(1).upper - 0.04, 0.0;
  ASSERT_FALSE(isFailure(ctrl.update(eta, q, zeta)));
  const long count = test::countAllocations([&] {
    for (int k = 0; k < 1000; ++k) ctrl.update(eta, q, zeta);
  });
  EXPECT_EQ(count, 0);
  EXPECT_EQ(limit->holdDirection(), -1.0);
  EXPECT_EQ(ctrl.activations()[0], -1.0);
  EXPECT_EQ(zeta[1], 0.0);  // held: J zeta = 0 at the limit's priority
}

TEST(NoAllocation, CInterfaceUpdateIsTheControllersAndAllocatesNothing) {
  const double dh[3 * 4] = {0, 0, 0.4, 0, 0, 0, 0.4, 0, 0, 0, 0.4, 0};
  const double limits[3 * 2] = {-3.0, 3.0, -0.6, 0.6, -2.5, 2.5};
  const double goal[3] = {0.2, 0.75, 0.0};
  char err[256];
  kinstack_model* model = kinstack_model_from_dh(3, dh, "planar", nullptr, limits, err, sizeof err);
  ASSERT_NE(model, nullptr) << err;
  kinstack_task* tasks[2] = {kinstack_task_joint_limit(1, 0.1, 0.2, 0.5), kinstack_task_position(goal, 2.0)};
  kinstack_controller* c_ctrl = kinstack_controller_create(model, tasks, 2, 0.01, 0.3, err, sizeof err);
  ASSERT_NE(c_ctrl, nullptr) << err;
  // The same controller through the C++ API.
  Eigen::MatrixXd D(3, 4), L(3, 2);
  D << 0, 0, 0.4, 0, 0, 0, 0.4, 0, 0, 0, 0.4, 0;
  L << -3.0, 3.0, -0.6, 0.6, -2.5, 2.5;
  auto cpp_model = std::make_shared<const RobotModel>(
      RobotModel::fromDh(D, baseAxesFromPreset("planar"), Eigen::Isometry3d::Identity(), L));
  ControllerOptions options;
  options.damping = 0.01;
  options.max_velocity = Eigen::VectorXd::Constant(1, 0.3);
  options.saturation = Saturation::Priority;
  TaskPriority ctrl(cpp_model,
                    {std::make_shared<tasks::JointLimit>(1, 0.1, 0.2, std::nullopt, std::nullopt, 0.5),
                     std::make_shared<tasks::Position>(Eigen::Vector3d(goal[0], goal[1], goal[2]), 2.0)},
                    options);
  std::mt19937 gen(3);
  std::vector<test::State> states;
  for (int i = 0; i < 100; ++i) states.push_back(test::randomState(*cpp_model, gen));
  std::vector<double> zeta(static_cast<std::size_t>(kinstack_model_dof(model)));
  double worst = 0.0;
  int saturated = 0;
  for (const auto& s : states) {
    const kinstack_status st = kinstack_controller_update(c_ctrl, s.eta.data(), s.q.data(), zeta.data());
    ASSERT_GE(st, 0);
    saturated += st == KINSTACK_SATURATED || st == KINSTACK_RANK_DEFICIENT_AND_SATURATED;
    const Eigen::VectorXd& z = ctrl.update(s.eta, s.q);
    for (Eigen::Index k = 0; k < z.size(); ++k) worst = std::max(worst, std::abs(z[k] - zeta[static_cast<std::size_t>(k)]));
  }
  EXPECT_EQ(worst, 0.0);  // the same code, the same bits
  EXPECT_GT(saturated, 0);  // the bound (priority saturation) was exercised
  double sink = 0;
  const long n = test::countAllocations([&] {
    for (int k = 0; k < 2000; ++k) {
      const auto& s = states[static_cast<std::size_t>(k % 100)];
      sink += kinstack_controller_update(c_ctrl, s.eta.data(), s.q.data(), zeta.data()) + zeta[0];
    }
  });
  EXPECT_EQ(n, 0);
  EXPECT_TRUE(std::isfinite(sink));
  kinstack_controller_destroy(c_ctrl);
  kinstack_task_destroy(tasks[0]);
  kinstack_task_destroy(tasks[1]);
  kinstack_model_destroy(model);
}

TEST(NoAllocation, CommandCycleFromAJointStatesBytesToTheCommandsBytes) {
  // kinstack.ros2's hot path: the positions read in place, the update, both commands written.
  auto model = std::make_shared<const RobotModel>(
      RobotModel::fromUrdfFile(test::urdfPath("arm7.urdf"), "tcp", "", baseAxesFromPreset("planar")));
  auto ctrl = std::make_shared<TaskPriority>(
      model, std::vector<TaskPriority::TaskPtr>{std::make_shared<tasks::JointLimit>(1, 0.3, 0.5),
                                                std::make_shared<tasks::Position>(Eigen::Vector3d(1.2, -0.4, 0.6), 1.0)});
  CommandCycle cycle(ctrl, std::make_shared<sim::MecanumPlant>(0.05, 0.2, 0.2, 20.0), BaseCommand::Twist,
                     {0, 1, 2, 3, 4, 5, 6}, Eigen::Matrix3d::Identity());
  // a JointState with frame_id "" and joints j0..j6 (CDR: stamp, frame_id, names, positions, velocity, effort)
  std::vector<std::uint8_t> msg{0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 7, 0, 0, 0};
  for (int j = 0; j < 7; ++j) {
    const std::uint8_t name[8] = {3, 0, 0, 0, 'j', static_cast<std::uint8_t>('0' + j), 0, 0};
    msg.insert(msg.end(), name, name + (j < 6 ? 8 : 7));
  }
  while ((msg.size() - 4) % 4) msg.push_back(0);
  msg.insert(msg.end(), {7, 0, 0, 0});
  while ((msg.size() - 4) % 8) msg.push_back(0);
  const std::size_t values = msg.size();
  msg.resize(values + 7 * 8 + 8, 0);  // positions, then empty velocity and effort
  cdr::JointStatePositions reader;
  ASSERT_TRUE(reader.learn(msg.data(), msg.size(), {6, 5, 4, 3, 2, 1, 0}));
  Eigen::VectorXd q(7);
  Vector6d eta = Vector6d::Zero();
  double sink = 0;
  const long n = test::countAllocations([&] {
    for (int k = 0; k < 2000; ++k) {
      const double x = 0.001 * (k % 100);
      std::memcpy(msg.data() + values + 8 * (k % 7), &x, 8);
      eta[0] = x;
      if (!reader.read(msg.data(), msg.size(), q)) sink += 1e9;
      if (!cycle.step(eta, q)) sink += 1e9;
      sink += cycle.jointCommand().value(0) + cycle.baseCommand().value(0);
    }
  });
  EXPECT_EQ(n, 0);
  EXPECT_TRUE(std::isfinite(sink));
  EXPECT_LT(std::abs(sink), 1e8);  // every read and step succeeded
}

TEST(NoAllocation, BatchUpdateAndIntegrateOnThePool) {
  auto model = std::make_shared<const RobotModel>(
      RobotModel::fromUrdfFile(test::urdfPath("arm7.urdf"), "tcp", "", baseAxesFromPreset("planar")));
  using namespace kinstack::tasks;
  std::vector<TaskPriority::TaskPtr> stack;
  for (int j = 0; j < 7; ++j) stack.push_back(std::make_shared<JointLimit>(j, 0.3, 0.5));
  stack.push_back(std::make_shared<Obstacle>(Eigen::Vector3d(0.5, 0.0, 0.5), 0.1, 0.3, 0.4));
  stack.push_back(std::make_shared<Position>(Eigen::Vector3d(0.5, 0.1, 0.5), 0.5));
  stack.push_back(std::make_shared<Posture>(Eigen::VectorXd::Zero(7), 0.2));
  const int n = 64;
  Batch batch(model, stack, n, {}, 2);
  ASSERT_EQ(batch.threads(), 2);
  std::mt19937 gen(3);
  BatchArray eta(n, 6), q(n, 7), z(n, 10);
  for (int i = 0; i < n; ++i) {
    const test::State s = test::randomState(*model, gen);
    eta.row(i) = s.eta.transpose();
    q.row(i) = s.q.transpose();
  }
  batch.update(eta, q, z);  // the first call may set up what the threads need
  double sink = 0;
  const long allocations = test::countAllocations([&] {
    for (int k = 0; k < 200; ++k) {
      batch.update(eta, q, z);
      sink += z(k % n, 0);
      batch.integrate(eta, q, z, 0.01, eta, q);
    }
  });
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(NoAllocation, HierarchicalQpWithEveryTaskKind) {
  // solver = Hqp on the intervention stack (every whole-body set task as damper rows) and on a
  // planar arm's stack with joint limits, obstacles and every equality task, velocity and
  // acceleration bounds hard; full, arm-only and two-pass updates and the report.
  auto arm = std::make_shared<const RobotModel>(
      RobotModel::fromUrdfFile(test::urdfPath("arm7.urdf"), "tcp", "", baseAxesFromPreset("planar")));
  auto rov = std::make_shared<const RobotModel>(
      RobotModel::fromUrdfFile(test::urdfPath("bluerov2_alpha.urdf"), "jaws", "", baseAxesFromPreset("floating")));
  using namespace kinstack::tasks;
  std::vector<TaskPriority::TaskPtr> arm_stack;
  for (int j = 0; j < 7; ++j) arm_stack.push_back(std::make_shared<JointLimit>(j, 0.3, 0.5));
  // Obstacles where the tip goes: around the tip of the first state (three rows) and beside it (one row).
  std::mt19937 first(7);
  const test::State s0 = test::randomState(*arm, first);
  KinematicsData d0(*arm);
  computeKinematics(*arm, d0, s0.eta, s0.q);
  const Eigen::Vector3d tip0 = d0.T_world_tip.translation();
  arm_stack.push_back(std::make_shared<Obstacle>(tip0 + Eigen::Vector3d(0.05, 0, 0), 0.1, 0.3, 0.4));
  arm_stack.push_back(std::make_shared<Obstacle>(tip0 - Eigen::Vector3d(0.05, 0, 0), 0.1, 0.3, 0.4, 1.0, true));
  Eigen::Isometry3d goal = Eigen::Isometry3d::Identity();
  goal.translation() << 0.6, 0.2, 0.4;
  arm_stack.push_back(std::make_shared<Pose>(goal, 1.0));
  arm_stack.push_back(std::make_shared<JointPosition>(std::string("joint4"), -1.5, 1.0));
  arm_stack.push_back(std::make_shared<Posture>(Eigen::VectorXd::Zero(7), 0.2));
  arm_stack.push_back(std::make_shared<BasePosition>(Eigen::Vector3d(1.0, 0.0, 0.0), 0.5));
  arm_stack.push_back(std::make_shared<BaseHeading>(0.3, 0.5));
  auto hull = std::make_shared<Capsule>(0.13, Eigen::Vector3d(-0.1, 0.16, 0), Eigen::Vector3d(0.1, 0.16, 0),
                                        FrameRef("bluerov2"), "hull");
  auto jaws = std::make_shared<Sphere>(0.03, FrameRef("jaws"), Eigen::Vector3d::Zero(), "jaws");
  auto rock = std::make_shared<Sphere>(0.3, std::nullopt, Eigen::Vector3d(0.5, 0.0, 0.5), "rock");
  auto seabed = std::make_shared<Plane>(Eigen::Vector3d(0, 0, -1), -1.0, "seabed");
  const Eigen::Vector3d target(0.5, 0.3, 1.0);
  std::vector<TaskPriority::TaskPtr> rov_stack{
      std::make_shared<JointLimit>(1, 0.3, 0.5),
      std::make_shared<Altitude>(0.2, 1.0, 1.5, 0.3, FrameRef::root(), Eigen::Vector3d::Zero(), seabed),
      std::make_shared<HorizontalAttitude>(0.5, 0.4, 0.3),
      std::make_shared<Clearance>(hull, rock, 0.8, 1.0),
      std::make_shared<Clearance>(jaws, hull, 0.2, 0.3),
      std::make_shared<FieldOfView>(FrameRef("camera"), Eigen::Vector3d::UnitZ(), target, 1.2, 1.0, 0.8),
      std::make_shared<Manipulability>(1e-4, 1.5e-3, 2e-3),
      std::make_shared<Reach>(target, 2.5, 2.0, 1.8),
      std::make_shared<ToolAxisTilt>(0.8, 0.7, 0.6),
      std::make_shared<AxisAlignment>(Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ(), 1.0),
      std::make_shared<Position>(target, 1.0),
      std::make_shared<Orientation>(Eigen::Matrix3d::Identity(), 0.5, FrameRef("camera")),
  };
  for (int robot = 0; robot < 2; ++robot) {
    const auto& model = robot == 0 ? arm : rov;
    const auto& stack = robot == 0 ? arm_stack : rov_stack;
    ControllerOptions options;
    options.solver = SolverKind::Hqp;
    options.max_velocity = Eigen::VectorXd::Constant(1, 0.5);
    options.max_acceleration = Eigen::VectorXd::Constant(1, 20.0);
    options.dt = 0.01;
    auto ctrl_ptr = std::make_shared<TaskPriority>(model, stack, options);
    TaskPriority& ctrl = *ctrl_ptr;
    ctrl.setSlowdown(DistanceSlowdown{robot == 0 ? 9 : 10, 1.0, 0.3});
    MultiRateScheduler sched(ctrl_ptr, 10.0, 100.0);
    MultiRateScheduler two_pass(ctrl_ptr, 10.0, 100.0, ArmTick::KnownBaseMotion);
    std::mt19937 gen(7);
    std::vector<test::State> states;
    for (int i = 0; i < 100; ++i) states.push_back(test::randomState(*model, gen));
    const int n_set = robot == 0 ? 9 : 9;
    std::vector<long> held(stack.size(), 0);
    long bounds_held = 0, iterations = 0;
    double sink = 0;
    Eigen::VectorXd out(model->dof());
    Eigen::VectorXd q_work(model->nJoints());
    const long n = test::countAllocations([&] {
      for (int k = 0; k < 2000; ++k) {
        // Small steps around each random state: the warm start's case, and jumps between them.
        const auto& s = states[static_cast<std::size_t>((k / 20) % 100)];
        q_work = s.q.array() + 0.002 * (k % 20);
        const Eigen::VectorXd& q = q_work;
        sink += ctrl.update(s.eta, q)[0];
        sink += static_cast<double>(ctrl.update(s.eta, q, out));
        iterations += ctrl.hierarchicalSolver()->iterations();
        bounds_held += ctrl.hierarchicalSolver()->activeInequalities(0) > 0;
        const auto& report = ctrl.report();
        for (std::size_t i = 0; i < stack.size(); ++i) held[i] += report[i].active_inequalities > 0;
        sink += ctrl.updateArmOnly(s.eta, q)[model->dof() - 1];
        sink += sched.step(s.eta, q)[4];
        sink += two_pass.step(s.eta, q)[4];
      }
    });
    EXPECT_EQ(n, 0) << "robot " << robot;
    EXPECT_TRUE(std::isfinite(sink));
    EXPECT_GT(bounds_held, 0) << "the velocity bounds were held";
    for (int i = 0; i < n_set; ++i) {
      EXPECT_GT(held[static_cast<std::size_t>(i)], 0) << ctrl.tasks()[static_cast<std::size_t>(i)]->name() << " never held";
    }
    std::printf("robot %d: %.2f active-set iterations per update\n", robot, static_cast<double>(iterations) / 2000.0);
  }
}
