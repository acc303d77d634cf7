// kinstack::Batch: each row is its own TaskPriority bit for bit, for every thread count; a bad
// row fails alone; targets from arrays are all-or-nothing; every task kind can be cloned.
#include <gtest/gtest.h>

#include "test_helpers.hpp"

using namespace kinstack;
using namespace kinstack::tasks;

namespace {

RobotModelPtr arm7Planar() {
  return std::make_shared<const RobotModel>(
      RobotModel::fromUrdfFile(test::urdfPath("arm7.urdf"), "tcp", "", baseAxesFromPreset("planar")));
}

// Every built-in task kind that fits a planar mobile arm, set tasks first.
std::vector<TaskPriority::TaskPtr> everyKindOfTask() {
  std::vector<TaskPriority::TaskPtr> s;
  for (int j = 0; j < 7; ++j) s.push_back(std::make_shared<JointLimit>(j, 0.3, 0.5));
  // The obstacle sits beside the pose's goal, so that the tool comes near it on its way there.
  s.push_back(std::make_shared<Obstacle>(Eigen::Vector3d(0.6, 0.35, 0.4), 0.1, 0.25, 0.35));
  s.push_back(std::make_shared<Clearance>(std::make_shared<Sphere>(0.05, FrameRef::tip()),
                                          std::make_shared<Sphere>(0.1, std::nullopt, Eigen::Vector3d(0.3, 0.3, 0.5)), 0.2, 0.3));
  Eigen::Isometry3d goal = Eigen::Isometry3d::Identity();
  goal.translation() << 0.6, 0.2, 0.4;
  s.push_back(std::make_shared<Pose>(goal, 1.0));
  s.push_back(std::make_shared<Position>(Eigen::Vector3d(0.5, 0.1, 0.5), 0.5));
  s.push_back(std::make_shared<Orientation>(Eigen::Matrix3d::Identity(), 0.5));
  s.push_back(std::make_shared<JointPosition>(std::string("joint4"), -1.5, 1.0));
  s.push_back(std::make_shared<Posture>(Eigen::VectorXd::Zero(7), 0.2));
  s.push_back(std::make_shared<BasePosition>(Eigen::Vector3d(1.0, 0.0, 0.0), 0.5));
  s.push_back(std::make_shared<BaseHeading>(0.3, 0.5));
  return s;
}

ControllerOptions someOptions() {
  ControllerOptions o;
  o.damping = 0.01;
  o.max_velocity = Eigen::VectorXd::Constant(1, 0.8);
  return o;
}

}  // namespace

TEST(Batch, EveryRowIsItsOwnControllerBitForBitWhateverTheThreadCount) {
  const RobotModelPtr model = arm7Planar();
  const int n = 23, steps = 60;
  const double dt = 0.1;
  std::mt19937 gen(11);
  BatchArray eta0(n, 6), q0(n, model->nJoints());
  for (int i = 0; i < n; ++i) {
    const test::State s = test::randomState(*model, gen);
    eta0.row(i) = s.eta.transpose();
    q0.row(i) = s.q.transpose();
  }
  // The reference: one controller per row, each with its own tasks.
  std::vector<BatchArray> reference(static_cast<std::size_t>(steps), BatchArray(n, model->dof()));
  Eigen::VectorXd active = Eigen::VectorXd::Zero(9);
  for (int i = 0; i < n; ++i) {
    TaskPriority ctrl(model, everyKindOfTask(), someOptions());
    Eigen::VectorXd eta = eta0.row(i).transpose(), q = q0.row(i).transpose(), z(model->dof());
    for (int k = 0; k < steps; ++k) {
      ctrl.update(eta, q, z);
      reference[static_cast<std::size_t>(k)].row(i) = z.transpose();
      active += ctrl.activations().head(9).cwiseAbs();
      integrate(*model, eta, q, z, dt, eta, q);
    }
  }
  for (int i = 0; i < 9; ++i) EXPECT_GT(active[i], 0) << "set task " << i << " never came into play";
  for (int threads : {1, 2, 3, 7}) {
    const auto stack = everyKindOfTask();
    Batch batch(model, stack, n, someOptions(), threads);
    EXPECT_EQ(batch.threads(), threads);
    BatchArray eta = eta0, q = q0, z(n, model->dof());
    for (int k = 0; k < steps; ++k) {
      batch.update(eta, q, z);
      ASSERT_TRUE((z.array() == reference[static_cast<std::size_t>(k)].array()).all()) << threads << " threads, step " << k;
      EXPECT_EQ(batch.integrate(eta, q, z, dt, eta, q), 0);
    }
    for (const auto& t : stack) EXPECT_FALSE(t->isBound()) << "the given tasks stay free";
  }
}

TEST(Batch, ANonFiniteRowFailsAloneAndIsPassedThroughByIntegrate) {
  const RobotModelPtr model = arm7Planar();
  const int n = 40;
  Batch clean(model, everyKindOfTask(), n, someOptions(), 2);
  Batch batch(model, everyKindOfTask(), n, someOptions(), 2);
  std::mt19937 gen(2);
  BatchArray eta(n, 6), q(n, 7), z(n, 10), z_clean(n, 10);
  for (int i = 0; i < n; ++i) {
    const test::State s = test::randomState(*model, gen);
    eta.row(i) = s.eta.transpose();
    q.row(i) = s.q.transpose();
  }
  clean.update(eta, q, z_clean);
  q(17, 2) = std::numeric_limits<double>::quiet_NaN();
  batch.update(eta, q, z);
  EXPECT_EQ(batch.status()[17], Status::InvalidInput);
  EXPECT_TRUE((z.row(17).array() == 0.0).all());
  for (int i = 0; i < n; ++i) {
    if (i == 17) continue;
    EXPECT_FALSE(isFailure(batch.status()[static_cast<std::size_t>(i)]));
    EXPECT_TRUE((z.row(i).array() == z_clean.row(i).array()).all()) << "row " << i;
  }
  BatchArray eta2(n, 6), q2(n, 7);
  EXPECT_EQ(batch.integrate(eta, q, z, 0.1, eta2, q2), 1);
  EXPECT_TRUE(std::isnan(q2(17, 2)));
  EXPECT_EQ(q2(17, 1), q(17, 1));
}

TEST(Batch, TargetsAreAllOrNothingAndShapesAreNamed) {
  const RobotModelPtr model = arm7Planar();
  const int n = 5;
  Batch batch(model, everyKindOfTask(), n, someOptions(), 2);
  EXPECT_EQ(batch.targetShape(9), (std::array<int, 2>{4, 4}));
  EXPECT_EQ(batch.targetShape(13), (std::array<int, 2>{7, 0}));
  EXPECT_EQ(batch.targetShape(0), (std::array<int, 2>{0, 0}));  // a joint limit has no target
  BatchArray poses = BatchArray::Zero(n, 16);
  for (int i = 0; i < n; ++i) poses.row(i) << 1, 0, 0, 0.5, 0, 1, 0, 0.1 * i, 0, 0, 1, 0.4, 0, 0, 0, 1;
  poses(3, 0) = 2.0;  // row 3 is no rotation
  try {
    batch.setTargets(9, poses);
    FAIL() << "a bad row was accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("row 3"), std::string::npos) << e.what();
  }
  for (int i = 0; i < n; ++i) {
    const auto& pose = static_cast<const Pose&>(*batch.controller(i).tasks()[9]);
    EXPECT_EQ(pose.target().translation().y(), 0.2) << "copy " << i << " changed";
  }
  poses(3, 0) = 1.0;
  batch.setTargets(9, poses);
  for (int i = 0; i < n; ++i) {
    EXPECT_EQ(static_cast<const Pose&>(*batch.controller(i).tasks()[9]).target().translation().y(), 0.1 * i);
  }
  EXPECT_THROW(batch.setTargets(0, BatchArray(n, 1)), InvalidArgument);
  EXPECT_THROW(batch.setTargets(10, BatchArray(n, 2)), ShapeError);  // a position is (n, 3)
  BatchArray eta(n, 6), q(n, 6), z(n, 10);
  EXPECT_THROW(batch.update(eta, q, z), ShapeError);
}

TEST(Batch, ATaskThatCannotBeClonedIsRefusedByName) {
  class Opaque : public Task {
   public:
    Opaque() : Task("opaque", 1, Kind::Equality) {}
    void update(const RobotModel&, const KinematicsData&) override {}
  };
  const RobotModelPtr model = arm7Planar();
  try {
    Batch batch(model, {std::make_shared<Opaque>()}, 3);
    FAIL() << "an opaque task was cloned";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("'opaque' cannot be copied"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Batch(model, everyKindOfTask(), 0), InvalidArgument);
  EXPECT_THROW(Batch(model, everyKindOfTask(), 3, {}, -1), InvalidArgument);
}
