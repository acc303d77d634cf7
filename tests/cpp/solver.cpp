// RecursiveSolver, activation state machines and the controller's firmware path.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <algorithm>
#include <numeric>

#include "test_helpers.hpp"

using namespace kinstack;

namespace {
// The lecture's recursion with an explicit SVD pseudo-inverse, for reference: singular values
// <= tol dropped, or with damping > 0 the damped least-squares inverse s / (s^2 + damping^2).
Eigen::MatrixXd pinv(const Eigen::MatrixXd& A, double tol, double damping = 0.0) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  Eigen::VectorXd s = svd.singularValues();
  for (Eigen::Index i = 0; i < s.size(); ++i) {
    s[i] = damping > 0 ? s[i] / (s[i] * s[i] + damping * damping) : (s[i] > tol ? 1.0 / s[i] : 0.0);
  }
  return svd.matrixV() * s.asDiagonal() * svd.matrixU().transpose();
}
}  // namespace

TEST(RecursiveSolver, MatchesTheLectureRecursion) {
  std::mt19937 gen(2);
  std::normal_distribution<double> nd;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 3 + trial % 8;
    std::vector<int> dims;
    std::vector<Eigen::MatrixXd> J;
    std::vector<Eigen::VectorXd> x;
    std::vector<double> a;
    for (int i = 0; i < 1 + trial % 4; ++i) {
      const int m = 1 + (trial + i) % 5;
      dims.push_back(m);
      J.push_back(Eigen::MatrixXd::NullaryExpr(m, n, [&] { return nd(gen); }));
      if (i == 2) J.back().row(0) = J.back().row(m - 1);  // rank deficient when m > 1
      x.push_back(Eigen::VectorXd::NullaryExpr(m, [&] { return nd(gen); }));
      a.push_back((trial + i) % 5 == 0 ? 0.0 : 1.0);
    }
    RecursiveSolver solver(n, dims);
    std::vector<TaskTerm> terms;
    for (std::size_t i = 0; i < J.size(); ++i) terms.push_back({&J[i], &x[i], a[i]});
    Eigen::VectorXd zeta(n);
    ASSERT_FALSE(isFailure(solver.solve(terms.data(), zeta)));

    Eigen::VectorXd ref = Eigen::VectorXd::Zero(n);
    Eigen::MatrixXd P = Eigen::MatrixXd::Identity(n, n);
    for (std::size_t i = 0; i < J.size(); ++i) {
      if (a[i] == 0.0) continue;
      const Eigen::MatrixXd Jbar = J[i] * P;
      const Eigen::MatrixXd Jp = pinv(Jbar, 1e-6);
      ref += Jp * (a[i] * x[i] - J[i] * ref);
      P -= Jp * Jbar;
    }
    EXPECT_LT((zeta - ref).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((solver.nullSpaceProjector() - P).cwiseAbs().maxCoeff(), 1e-9);
  }
}

namespace {
// The lecture's recursion with damped least squares in the velocity update and the exact
// projector, written out with Jacobi SVDs.
struct Reference {
  Eigen::VectorXd zeta;
  Eigen::MatrixXd P;
};
Reference lectureRecursion(const std::vector<Eigen::MatrixXd>& J, const std::vector<Eigen::VectorXd>& x, int n,
                           double damping, double tol) {
  Reference ref{Eigen::VectorXd::Zero(n), Eigen::MatrixXd::Identity(n, n)};
  for (std::size_t i = 0; i < J.size(); ++i) {
    const Eigen::MatrixXd Jbar = J[i] * ref.P;
    ref.zeta += pinv(Jbar, tol, damping) * (x[i] - J[i] * ref.zeta);
    ref.P -= pinv(Jbar, tol) * Jbar;
  }
  return ref;
}
}  // namespace

TEST(RecursiveSolver, AnnihilatedRowsStayOnTheCertifiedCholeskyPath) {
  // A 3-row task above a 6-row task that repeats it (the lecture's obstacle task above a pose
  // task): the lower level's first three rows vanish in J P. The pivoted Cholesky leaves them
  // out with a certified rank, and matches the SVD recursion, with and without damping; with
  // fewer directions left than the level's rows (n < 9) the complement path takes the level.
  std::mt19937 gen(7);
  std::normal_distribution<double> nd;
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 6 + trial % 7;
    const double damping = trial % 3 == 0 ? 0.05 : 0.0;
    std::vector<Eigen::MatrixXd> J(2);
    std::vector<Eigen::VectorXd> x(2);
    J[0] = Eigen::MatrixXd::NullaryExpr(3, n, [&] { return nd(gen); });
    J[1].resize(6, n);
    J[1] << J[0], Eigen::MatrixXd::NullaryExpr(3, n, [&] { return nd(gen); });
    x[0] = Eigen::VectorXd::NullaryExpr(3, [&] { return nd(gen); });
    x[1] = Eigen::VectorXd::NullaryExpr(6, [&] { return nd(gen); });
    RecursiveSolver solver(n, {3, 6}, SolverOptions{damping, 1e-6});
    std::vector<TaskTerm> terms{{&J[0], &x[0], 1.0}, {&J[1], &x[1], 1.0}};
    Eigen::VectorXd zeta(n);
    EXPECT_EQ(solver.solve(terms.data(), zeta), Status::RankDeficient);
    EXPECT_EQ(solver.method(0), LevelMethod::Cholesky);
    EXPECT_EQ(solver.method(1), n - 3 < 6 ? LevelMethod::Svd : LevelMethod::Cholesky) << "n " << n;
    EXPECT_EQ(solver.rank(1), 3);
    const Reference ref = lectureRecursion(J, x, n, damping, 1e-6);
    EXPECT_LT((zeta - ref.zeta).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial;
    EXPECT_LT((solver.nullSpaceProjector() - ref.P).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial;
  }
}

TEST(RecursiveSolver, RankDeficientLevelTakesTheCertifiedEigenPath) {
  // Singular values 1 and 1e-7 (below the 1e-6 tolerance, far from it): the Cholesky certificate
  // cannot decide, the eigen-decomposition of the Gram matrix can, and drops the small one.
  const int n = 5;
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(2, n);
  J(0, 0) = 1.0;
  J(1, 1) = 1e-7;
  Eigen::VectorXd x(2);
  x << 1.0, 1.0;
  RecursiveSolver solver(n, {2});
  TaskTerm t{&J, &x, 1.0};
  Eigen::VectorXd zeta(n);
  EXPECT_EQ(solver.solve(&t, zeta), Status::RankDeficient);
  EXPECT_EQ(solver.method(0), LevelMethod::Eigen);
  EXPECT_EQ(solver.rank(0), 1);
  Eigen::VectorXd expected = Eigen::VectorXd::Zero(n);
  expected[0] = 1.0;
  EXPECT_LT((zeta - expected).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(RecursiveSolver, SingularValueWithinRoundingOfTheToleranceTakesTheSvdPath) {
  // sigma = tolerance (1 +- 1e-5) with ||J|| = 1e3: the Gram matrix cannot tell the two apart
  // (its rounding is eps ||J||^2 ~ 1e-10 >> tolerance^2 = 1e-12), the SVD of Jbar can.
  const int n = 6;
  for (const double rel : {1.0 - 1e-5, 1.0 + 1e-5}) {
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3, n);
    J(0, 0) = 1e3;
    J(1, 1) = 1.0;
    J(2, 2) = 1e-6 * rel;
    Eigen::VectorXd x = Eigen::VectorXd::Ones(3);
    RecursiveSolver solver(n, {3});
    TaskTerm t{&J, &x, 1.0};
    Eigen::VectorXd zeta(n);
    solver.solve(&t, zeta);
    EXPECT_EQ(solver.method(0), LevelMethod::Svd);
    EXPECT_EQ(solver.rank(0), rel > 1.0 ? 3 : 2);
    EXPECT_NEAR(zeta[2], rel > 1.0 ? 1.0 / J(2, 2) : 0.0, 1e-6 / J(2, 2)) << rel;
    EXPECT_NEAR(zeta[0], 1e-3, 1e-15);
  }
}

TEST(RecursiveSolver, LevelWithMoreRowsThanDirectionsLeftIsSolvedExactlyInTheComplement) {
  // Joint selections (coordinate directions) and a general row above a 6-row level with fewer
  // directions left than rows, ill-conditioned (singular values down to 1e-4, condition^2 past
  // the fast path's certificate): the SVD of J N on the directions left, equal to the lecture's
  // recursion with an SVD of Jbar itself, damped or not.
  std::mt19937 gen(11);
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> ud(-4.0, 0.0);
  int complement = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 7 + trial % 6;
    const int selections = n - 1 - (2 + trial % 4);  // leaves 2 to 5 directions for 6 rows
    std::vector<int> coordinate(static_cast<std::size_t>(n));
    std::iota(coordinate.begin(), coordinate.end(), 0);
    std::shuffle(coordinate.begin(), coordinate.end(), gen);
    std::vector<Eigen::MatrixXd> J;
    std::vector<Eigen::VectorXd> x;
    std::vector<int> dims;
    for (int c = 0; c < selections; ++c) {
      J.push_back(Eigen::MatrixXd::Zero(1, n));
      J.back()(0, coordinate[static_cast<std::size_t>(c)]) = 1.0;
    }
    J.push_back(Eigen::MatrixXd::NullaryExpr(1, n, [&] { return nd(gen); }));
    const int m = 6;
    const int left = n - static_cast<int>(J.size());
    // J_last = U diag(s) V^T with s spread over [1e-4, 1] on a random subspace.
    Eigen::MatrixXd U = Eigen::MatrixXd::NullaryExpr(m, m, [&] { return nd(gen); }).householderQr().householderQ();
    Eigen::MatrixXd V = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return nd(gen); }).householderQr().householderQ();
    Eigen::VectorXd s(m);
    for (int i = 0; i < m; ++i) s[i] = std::pow(10.0, ud(gen));
    s[0] = 1.0;
    s[1] = 1e-4;
    J.push_back(U * s.asDiagonal() * V.leftCols(m).transpose());
    for (const auto& j : J) {
      dims.push_back(static_cast<int>(j.rows()));
      x.push_back(Eigen::VectorXd::NullaryExpr(j.rows(), [&] { return nd(gen); }));
    }
    for (double damping : {0.0, 1e-3}) {
      RecursiveSolver solver(n, dims, SolverOptions{damping, 1e-6});
      std::vector<TaskTerm> terms;
      for (std::size_t i = 0; i < J.size(); ++i) terms.push_back({&J[i], &x[i], 1.0});
      Eigen::VectorXd zeta(n);
      ASSERT_FALSE(isFailure(solver.solve(terms.data(), zeta)));
      Eigen::VectorXd ref = Eigen::VectorXd::Zero(n);
      Eigen::MatrixXd P = Eigen::MatrixXd::Identity(n, n);
      for (std::size_t i = 0; i < J.size(); ++i) {
        const Eigen::MatrixXd Jbar = J[i] * P;
        Eigen::JacobiSVD<Eigen::MatrixXd> svd(Jbar, Eigen::ComputeThinU | Eigen::ComputeThinV);
        const auto& sv = svd.singularValues();
        Eigen::MatrixXd Jp = Eigen::MatrixXd::Zero(n, Jbar.rows()), Pinv = Jp;
        for (Eigen::Index j = 0; j < sv.size(); ++j) {
          if (!(sv[j] > 1e-6)) continue;
          const double f = damping > 0 ? sv[j] / (sv[j] * sv[j] + damping * damping) : 1.0 / sv[j];
          Jp += f * svd.matrixV().col(j) * svd.matrixU().col(j).transpose();
          Pinv += svd.matrixV().col(j) * svd.matrixU().col(j).transpose() / sv[j];
        }
        ref += Jp * (x[i] - J[i] * ref);
        P -= Pinv * Jbar;
      }
      const std::size_t last = J.size() - 1;
      if (solver.method(static_cast<int>(last)) == LevelMethod::Svd) ++complement;
      EXPECT_EQ(solver.rank(static_cast<int>(last)), left) << "trial " << trial;
      EXPECT_LT((zeta - ref).norm(), 1e-8 * std::max(1.0, ref.norm())) << "trial " << trial << " damping " << damping;
      EXPECT_LT((solver.nullSpaceProjector() - P).cwiseAbs().maxCoeff(), 1e-8) << "trial " << trial;
    }
  }
  EXPECT_GT(complement, 150);  // many draws are past the certificate: the complement route ran
}

TEST(RecursiveSolver, UsedDirectionsAreAnOrthonormalBasisOfTheSolvedRows) {
  // Q after the solve (the last level's directions are formed on request): Q^T Q = I,
  // P = I - Q Q^T, and every task row lies in span(Q).
  std::mt19937 gen(11);
  std::normal_distribution<double> nd;
  const int n = 9;
  std::vector<Eigen::MatrixXd> J{Eigen::MatrixXd::NullaryExpr(2, n, [&] { return nd(gen); }),
                                 Eigen::MatrixXd::NullaryExpr(3, n, [&] { return nd(gen); }),
                                 Eigen::MatrixXd::NullaryExpr(12, n, [&] { return nd(gen); })};
  std::vector<Eigen::VectorXd> x{Eigen::VectorXd::Ones(2), Eigen::VectorXd::Ones(3), Eigen::VectorXd::Ones(12)};
  for (int levels = 1; levels <= 3; ++levels) {
    RecursiveSolver solver(n, {2, 3, 12});
    std::vector<TaskTerm> terms;
    for (int i = 0; i < 3; ++i) terms.push_back({&J[i], &x[i], i < levels ? 1.0 : 0.0});
    Eigen::VectorXd zeta(n);
    ASSERT_FALSE(isFailure(solver.solve(terms.data(), zeta)));
    const Eigen::MatrixXd Q = solver.usedDirections();
    const int expected_rank = std::min(n, levels == 1 ? 2 : levels == 2 ? 5 : n);
    ASSERT_EQ(Q.cols(), expected_rank);
    EXPECT_LT((Q.transpose() * Q - Eigen::MatrixXd::Identity(Q.cols(), Q.cols())).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((solver.nullSpaceProjector() - (Eigen::MatrixXd::Identity(n, n) - Q * Q.transpose())).cwiseAbs().maxCoeff(),
              1e-12);
    for (int i = 0; i < levels; ++i) EXPECT_LT((J[i] * solver.nullSpaceProjector()).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(RecursiveSolver, ZeroToleranceNeverUsesMoreDirectionsThanUnknowns) {
  // With tolerance 0 round-off could make a level look full rank after the null space is used
  // up; the basis must never grow beyond n columns.
  std::mt19937 gen(3);
  std::normal_distribution<double> nd;
  const int n = 4;
  std::vector<Eigen::MatrixXd> J{Eigen::MatrixXd::NullaryExpr(3, n, [&] { return nd(gen); }),
                                 Eigen::MatrixXd::NullaryExpr(3, n, [&] { return nd(gen); }),
                                 Eigen::MatrixXd::NullaryExpr(3, n, [&] { return nd(gen); })};
  std::vector<Eigen::VectorXd> x(3, Eigen::VectorXd::Ones(3));
  RecursiveSolver solver(n, {3, 3, 3}, SolverOptions{0.0, 0.0});
  std::vector<TaskTerm> terms{{&J[0], &x[0], 1.0}, {&J[1], &x[1], 1.0}, {&J[2], &x[2], 1.0}};
  Eigen::VectorXd zeta(n);
  EXPECT_FALSE(isFailure(solver.solve(terms.data(), zeta)));
  EXPECT_TRUE(zeta.allFinite());
  EXPECT_LE(solver.usedDirections().cols(), n);
  EXPECT_LE(solver.rank(0) + solver.rank(1) + solver.rank(2), n);
}

TEST(RecursiveSolver, BadTermsGiveInvalidInputAndZero) {
  RecursiveSolver solver(3, {2});
  Eigen::MatrixXd J = Eigen::MatrixXd::Identity(2, 3);
  Eigen::VectorXd x = Eigen::VectorXd::Ones(2), zeta = Eigen::VectorXd::Ones(3);
  J(0, 0) = std::nan("");
  TaskTerm t{&J, &x, 1.0};
  EXPECT_EQ(solver.solve(&t, zeta), Status::InvalidInput);
  EXPECT_TRUE(zeta.isZero());
  Eigen::MatrixXd wrong = Eigen::MatrixXd::Identity(3, 3);
  TaskTerm w{&wrong, &x, 1.0};
  EXPECT_EQ(solver.solve(&w, zeta), Status::InvalidInput);
  EXPECT_THROW(RecursiveSolver(0, {1}), InvalidArgument);
  EXPECT_THROW(RecursiveSolver(3, {0}), InvalidArgument);
  EXPECT_THROW(RecursiveSolver(3, {1}, SolverOptions{-1.0, 1e-6}), InvalidArgument);
}

TEST(Activation, IntervalHysteresisCaseTable) {
  IntervalHysteresis h(-1.0, 1.0, 0.1, 0.3);
  const std::vector<std::pair<double, int>> steps{{0.0, 0},  {0.9, -1}, {0.8, -1}, {0.7, 0},  {0.85, 0},
                                                  {-0.9, 1}, {-0.8, 1}, {-0.7, 0}, {-0.85, 0}};
  for (const auto& [q, expected] : steps) EXPECT_EQ(h.update(q), expected) << "q = " << q;
  EXPECT_THROW(IntervalHysteresis(-1, 1, 0.3, 0.3), InvalidArgument);
  EXPECT_THROW(IntervalHysteresis(-1, 1, 0.3, 1.2), InvalidArgument);
  EXPECT_THROW(IntervalHysteresis(1, -1, 0.1, 0.2), InvalidArgument);
}

TEST(Activation, DistanceHysteresisCaseTable) {
  DistanceHysteresis h(0.5, 0.8);
  const std::vector<std::pair<double, int>> steps{{1.0, 0}, {0.5, 1}, {0.7, 1}, {0.8, 0}, {0.6, 0}, {0.4, 1}};
  for (const auto& [d, expected] : steps) EXPECT_EQ(h.update(d), expected) << "d = " << d;
  EXPECT_THROW(DistanceHysteresis(0.8, 0.5), InvalidArgument);
}

TEST(TaskPriority, FirmwarePathNeverThrowsAndCommandsZeroOnBadInput) {
  auto model = std::make_shared<const RobotModel>(
      RobotModel::fromUrdfFile(test::urdfPath("girona500_arm.urdf"), "ee", "", baseAxesFromPreset("girona500")));
  TaskPriority ctrl(model, {std::make_shared<tasks::Position>(Eigen::Vector3d(2, 0, 1))});
  Eigen::VectorXd zeta(8);
  Vector6d eta = Vector6d::Zero();
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(4);
  EXPECT_FALSE(isFailure(ctrl.update(eta, q, zeta)));
  EXPECT_GT(zeta.norm(), 0);
  eta[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ctrl.update(eta, q, zeta), Status::InvalidInput);
  EXPECT_TRUE(zeta.isZero());
  EXPECT_EQ(ctrl.update(Vector6d::Zero(), Eigen::VectorXd::Zero(3), zeta), Status::InvalidInput);
  EXPECT_TRUE(zeta.isZero());
  EXPECT_THROW(ctrl.update(eta, q), NonFiniteError);
}

TEST(TaskPriority, TopPriorityTaskIsMetExactly) {
  auto model = std::make_shared<const RobotModel>(
      RobotModel::fromUrdfFile(test::urdfPath("arm7.urdf"), "tcp", "", baseAxesFromPreset("planar")));
  auto top = std::make_shared<tasks::Position>(Eigen::Vector3d(0.5, 0.2, 0.6), 1.0);
  auto lower = std::make_shared<tasks::Posture>(Eigen::VectorXd::Constant(7, 0.5), 2.0);
  TaskPriority ctrl(model, {top, lower});
  Eigen::VectorXd q(7);
  q << 0, 0.2, 0, -1.5, 0, 1.5, 0;
  const Eigen::VectorXd& zeta = ctrl.update(Vector6d::Zero(), q);
  EXPECT_LT((top->jacobian() * zeta - top->desiredVelocity()).norm(), 1e-10);
}

namespace {
std::shared_ptr<TaskPriority> auvController(std::vector<TaskPriority::TaskPtr> stack, ControllerOptions o = {}) {
  auto model = std::make_shared<const RobotModel>(
      RobotModel::fromUrdfFile(test::urdfPath("girona500_arm.urdf"), "ee", "", baseAxesFromPreset("girona500")));
  return std::make_shared<TaskPriority>(model, std::move(stack), o);
}
Eigen::VectorXd auvQ() {
  Eigen::VectorXd q(4);
  q << 0.0, 0.6, 0.8, 0.0;
  return q;
}
}  // namespace

TEST(Remedies, ReachWeightingShiftsMotionFromTheBaseToTheArm) {
  KinematicsData probe(*auvController({std::make_shared<tasks::Position>(Eigen::Vector3d::Zero())})->modelPtr());
  auto near = std::make_shared<tasks::Position>(Eigen::Vector3d::Zero(), 1.0);
  auto ctrl = auvController({near});
  computeKinematics(ctrl->model(), probe, Vector6d::Zero(), auvQ());
  near->setTarget(probe.joint_origin_world[0] + Eigen::Vector3d(0.3, 0.1, 0.2));  // within reach of the arm
  const Eigen::VectorXd plain = ctrl->update(Vector6d::Zero(), auvQ());
  ctrl->setReachWeighting(ReachWeighting{0, 0.6, 1.0, 100.0});
  const Eigen::VectorXd weighted = ctrl->update(Vector6d::Zero(), auvQ());
  EXPECT_NEAR(ctrl->effectiveWeights()[0], 100.0, 1e-9);  // goal within `inner`: full base weight
  EXPECT_NEAR(ctrl->effectiveWeights()[4], 1.0, 1e-12);
  EXPECT_LT(weighted.head(4).norm(), 0.5 * plain.head(4).norm());  // the base does much less
  // ... exactly the weighted pseudo-inverse W^-1 J^T (J W^-1 J^T)^-1 xdot, written out here.
  Eigen::VectorXd winv = Eigen::VectorXd::Ones(8);
  winv.head(4).setConstant(1.0 / 100.0);
  const Eigen::MatrixXd& J = near->jacobian();
  const Eigen::MatrixXd JWJ = J * winv.asDiagonal() * J.transpose();
  const Eigen::VectorXd expected = winv.asDiagonal() * J.transpose() * JWJ.ldlt().solve(near->desiredVelocity());
  EXPECT_LT((weighted - expected).norm(), 1e-9);
  // The task is still met exactly: weights redistribute, they do not change the task velocity.
  EXPECT_LT((near->jacobian() * weighted - near->desiredVelocity()).norm(), 1e-9);
  // Out of reach the weights fall back to 1, smoothly in between.
  near->setTarget(probe.T_world_tip.translation() + Eigen::Vector3d(3.0, 0.0, 0.0));
  ctrl->update(Vector6d::Zero(), auvQ());
  EXPECT_NEAR(ctrl->effectiveWeights()[0], 1.0, 1e-12);
  near->setTarget(probe.joint_origin_world[0] + Eigen::Vector3d(0.8, 0.0, 0.0));  // halfway: blend
  ctrl->update(Vector6d::Zero(), auvQ());
  EXPECT_NEAR(ctrl->effectiveWeights()[0], 1.0 + 99.0 * 0.5, 1e-9);
}

TEST(Remedies, VelocityScaleAndSlowdownScaleUniformly) {
  auto goal = std::make_shared<tasks::Position>(Eigen::Vector3d(3.0, 1.0, 2.0), 1.0);
  auto ctrl = auvController({goal});
  const Eigen::VectorXd plain = ctrl->update(Vector6d::Zero(), auvQ());
  ctrl->setVelocityScale(0.25);
  EXPECT_LT((ctrl->update(Vector6d::Zero(), auvQ()) - 0.25 * plain).norm(), 1e-12);
  ctrl->setVelocityScale(1.0);
  const double d = goal->error().norm();
  ctrl->setSlowdown(DistanceSlowdown{0, 2.0 * d, 0.2});
  const double expected = 0.2 + 0.8 * 0.5;
  EXPECT_LT((ctrl->update(Vector6d::Zero(), auvQ()) - expected * plain).norm(), 1e-12);
  EXPECT_THROW(ctrl->setSlowdown(DistanceSlowdown{5, 1.0, 0.2}), InvalidArgument);
  EXPECT_THROW(ctrl->setVelocityScale(0.0), InvalidArgument);
}

TEST(MultiRate, ArmOnlyUpdateLeavesTheBaseAtZeroAndMeetsTheTaskWithTheArm) {
  auto goal = std::make_shared<tasks::Position>(Eigen::Vector3d(1.2, 0.2, 0.6), 1.0);
  auto ctrl = auvController({goal});
  const Eigen::VectorXd& zeta = ctrl->updateArmOnly(Vector6d::Zero(), auvQ());
  EXPECT_TRUE(zeta.head(4).isZero(0.0));
  EXPECT_GT(zeta.tail(4).norm(), 0.0);
  // The arm alone does the best it can: the residual is orthogonal to the arm's columns.
  const Eigen::Vector3d residual = goal->desiredVelocity() - goal->jacobian() * zeta;
  EXPECT_LT((goal->jacobian().rightCols(4).transpose() * residual).norm(), 1e-9);
}

TEST(MultiRate, SchedulerRunsEachUpdateAtItsRate) {
  auto goal = std::make_shared<tasks::Position>(Eigen::Vector3d(3.0, 1.0, 2.0), 1.0);
  auto ctrl = auvController({goal});
  MultiRateScheduler sched(ctrl, 10.0, 200.0);
  EXPECT_EQ(sched.ticksPerFullUpdate(), 20);
  Eigen::VectorXd held;
  for (int k = 0; k < 200; ++k) {  // one second at 200 Hz
    const Eigen::VectorXd& cmd = sched.step(Vector6d::Zero(), auvQ());
    EXPECT_EQ(sched.lastWasFull(), k % 20 == 0) << k;
    if (k % 20 == 0) held = cmd.head(4);
    EXPECT_TRUE(cmd.head(4).isApprox(held)) << "the base command is held between full updates";
  }
  EXPECT_EQ(sched.fullUpdates(), 10);
  EXPECT_EQ(sched.armUpdates(), 190);
  EXPECT_THROW(MultiRateScheduler(ctrl, 10.0, 15.0), InvalidArgument);
}

TEST(ContinuousSwitching, CommandIsContinuousAcrossTheBand) {
  // A joint driven through its activation band: the discrete command jumps, the continuous one not.
  Eigen::MatrixXd dh(2, 4), limits(2, 2);
  dh << 0, 0, 1, 0, 0, 0, 1, 0;
  limits << -1, 1, -1, 1;
  auto model = std::make_shared<const RobotModel>(RobotModel::fromDh(dh, {}, Eigen::Isometry3d::Identity(), limits));
  double worst[2] = {0, 0};
  for (int mode = 0; mode < 2; ++mode) {
    auto jl = std::make_shared<tasks::JointLimit>(0, 0.1, 0.3, std::nullopt, std::nullopt, 0.5);
    auto cfg = std::make_shared<tasks::Posture>((Eigen::VectorXd(2) << 1.5, 0.0).finished(), 1.0);
    ControllerOptions o;
    o.switching = mode ? Switching::Continuous : Switching::Discrete;
    TaskPriority ctrl(model, {jl, cfg}, o);
    Eigen::VectorXd prev;
    for (double q0 = 0.5; q0 < 0.95; q0 += 0.001) {
      const Eigen::VectorXd z = ctrl.update(Vector6d::Zero(), (Eigen::VectorXd(2) << q0, 0.2).finished());
      if (prev.size()) worst[mode] = std::max(worst[mode], (z - prev).cwiseAbs().maxCoeff());
      prev = z;
    }
  }
  EXPECT_GT(worst[0], 0.5);   // discrete: a jump of the order of the command
  EXPECT_LT(worst[1], 0.05);  // continuous: steps of the order of the state change
}

TEST(TaskPriority, ObstacleAbovePoseStaysOnTheFastPathAndMatchesTheSvdRecursion) {
  // The benchmark's problem (2) over many states: the lecture's three-row obstacle task above a
  // pose task on a 10-DOF mobile manipulator. The pose level is rank deficient (its position
  // rows vanish below the obstacle) and must still be solved by the certified Cholesky path,
  // with the numbers of the SVD recursion applied to the same task Jacobians.
  auto model = std::make_shared<const RobotModel>(
      RobotModel::fromUrdfFile(test::urdfPath("arm7.urdf"), "tcp", "", baseAxesFromPreset("planar")));
  std::mt19937 gen(13);
  for (int trial = 0; trial < 40; ++trial) {
    const test::State s = test::randomState(*model, gen);
    KinematicsData data(*model);
    computeKinematics(*model, data, s.eta, s.q);
    const Eigen::Vector3d tip = data.T_world_tip.translation();
    auto obstacle = std::make_shared<tasks::Obstacle>(tip + Eigen::Vector3d(0.1, -0.2, 0.15), 0.1, 0.5, 0.6, 0.2, false);
    Eigen::Isometry3d goal = Eigen::Isometry3d::Identity();
    goal.translation() = tip + Eigen::Vector3d(0.3, 0.2, -0.1);
    auto pose = std::make_shared<tasks::Pose>(goal, 1.0);
    TaskPriority ctrl(model, {obstacle, pose});
    const Eigen::VectorXd zeta = ctrl.update(s.eta, s.q);
    ASSERT_EQ(ctrl.activations()[0], 1.0);
    EXPECT_EQ(ctrl.solver().method(0), LevelMethod::Cholesky);
    EXPECT_EQ(ctrl.solver().method(1), LevelMethod::Cholesky);
    EXPECT_EQ(ctrl.solver().rank(1), 3);
    const Reference ref = lectureRecursion({obstacle->jacobian(), pose->jacobian()},
                                           {obstacle->desiredVelocity(), pose->desiredVelocity()}, model->dof(), 0.0,
                                           1e-6);
    EXPECT_LT((zeta - ref.zeta).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial;
  }
}

namespace {
// A C++ task whose outputs the test sets by hand (what a faulty user task could return).
class ScriptedTask : public tasks::Task {
 public:
  explicit ScriptedTask(Kind kind, int dim = 1) : Task("scripted", dim, kind) {}
  double a = 1.0, scale = 1.0, xdot_value = 0.1;
  int resize_to = -1;
  void update(const RobotModel& model, const KinematicsData& data) override {
    J_ = scale * data.J_world_tip.topRows(dim());
    xdot_.setConstant(xdot_value);
    activation_ = a;
    if (resize_to > 0) J_.resize(resize_to, model.dof());  // a task that changes its dimension
  }
};

std::shared_ptr<const RobotModel> arm7Planar() {
  return std::make_shared<const RobotModel>(
      RobotModel::fromUrdfFile(test::urdfPath("arm7.urdf"), "tcp", "", baseAxesFromPreset("planar")));
}

template <typename E>
void expectThrowNaming(TaskPriority& ctrl, const Eigen::VectorXd& q, const std::string& needle, bool arm_only = false) {
  try {
    if (arm_only) {
      ctrl.updateArmOnly(Vector6d::Zero(), q);
    } else {
      ctrl.update(Vector6d::Zero(), q);
    }
    ADD_FAILURE() << "no exception; expected one naming '" << needle << "'";
  } catch (const E& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
  // The firmware path reports the same failure as a status and a zero command.
  Eigen::VectorXd out = Eigen::VectorXd::Ones(ctrl.model().dof());
  EXPECT_TRUE(isFailure(arm_only ? ctrl.updateArmOnly(Vector6d::Zero(), q, out) : ctrl.update(Vector6d::Zero(), q, out)));
  EXPECT_TRUE(out.isZero(0.0));
}
}  // namespace

TEST(TaskPriority, NoSilentZerosOnTheThrowingPaths) {
  const auto model = arm7Planar();
  const Eigen::VectorXd q = (Eigen::VectorXd(7) << 0.1, 0.5, -0.2, -1.2, 0.3, 0.8, 0.1).finished();
  for (const bool arm_only : {false, true}) {
    auto nan_a = std::make_shared<ScriptedTask>(tasks::Task::Kind::Equality);
    nan_a->a = std::numeric_limits<double>::quiet_NaN();
    TaskPriority c1(model, {nan_a});
    expectThrowNaming<NonFiniteError>(c1, q, "'scripted') returned a non-finite activation", arm_only);

    for (const Switching mode : {Switching::Discrete, Switching::Continuous}) {
      auto over = std::make_shared<ScriptedTask>(tasks::Task::Kind::Set);
      over->a = 1.0 + 1e-15;
      ControllerOptions o;
      o.switching = mode;
      TaskPriority c2(model, {over}, o);
      expectThrowNaming<InvalidArgument>(c2, q, "returned activation 1.0000000000000011", arm_only);
    }

    auto resized = std::make_shared<ScriptedTask>(tasks::Task::Kind::Equality, 2);
    TaskPriority c3(model, {resized});
    c3.update(Vector6d::Zero(), q);
    resized->resize_to = 3;
    expectThrowNaming<ShapeError>(c3, q, "Jacobian of shape (3, 10), expected (2, 10)", arm_only);

    auto overflow = std::make_shared<ScriptedTask>(tasks::Task::Kind::Equality, 3);
    overflow->scale = 1e-5;
    overflow->xdot_value = 1e305;
    auto below = std::make_shared<tasks::Posture>(Eigen::VectorXd::Zero(7), 1.0);
    TaskPriority c4(model, {overflow, below});
    expectThrowNaming<NonFiniteError>(c4, q, "overflowed (is not finite) at task 0 ('scripted')", arm_only);
  }
}

TEST(TaskPriority, ConflictReportNamesWhatEachLevelAskedForAndGot) {
  // A position task, then a joint task that conflicts with it, then a configuration task that
  // has no DOF left: ranks 3, 1 and 0 of rows 3, 1 and 7 on a 7-joint arm; the report's achieved
  // velocities are J zeta and the residuals say who lost.
  auto model = std::make_shared<const RobotModel>(
      RobotModel::fromUrdfFile(test::urdfPath("arm7.urdf"), "tcp", "", {}));
  const Eigen::VectorXd q = (Eigen::VectorXd(7) << 0.1, 0.5, -0.2, -1.2, 0.3, 0.8, 0.1).finished();
  KinematicsData data(*model);
  computeKinematics(*model, data, Vector6d::Zero(), q);
  auto top = std::make_shared<tasks::Position>(data.T_world_tip.translation() + Eigen::Vector3d(0.1, 0, 0), 1.0);
  auto off = std::make_shared<tasks::Obstacle>(Eigen::Vector3d(5, 5, 5), 0.1, 0.2, 0.3);  // far away: inactive
  std::vector<TaskPriority::TaskPtr> stack{top, off};
  for (int j = 0; j < 4; ++j) stack.push_back(std::make_shared<tasks::JointPosition>(j, 0.5, 1.0));
  auto last = std::make_shared<tasks::Posture>(Eigen::VectorXd::Constant(7, -0.3), 1.0);
  stack.push_back(last);
  TaskPriority ctrl(model, stack);
  const Eigen::VectorXd zeta = ctrl.update(Vector6d::Zero(), q);
  const auto& report = ctrl.report();
  ASSERT_EQ(report.size(), stack.size());
  EXPECT_TRUE(report[0].active);
  EXPECT_EQ(report[0].rank, 3);
  EXPECT_LT(report[0].residual, 1e-12);
  EXPECT_FALSE(report[1].active);
  EXPECT_EQ(report[1].method, LevelMethod::Skipped);
  EXPECT_EQ(report[1].residual, 0.0);
  // Ranks of J_i P_(i-1), written out with SVDs; the first deficient level is the first of them
  // below its row count.
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(7, 7);
  int first_deficient = -1, used = 0;
  for (std::size_t i = 0; i < stack.size(); ++i) {
    if (!report[i].active) continue;
    const Eigen::MatrixXd Jbar = stack[i]->jacobian() * P;
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(Jbar, Eigen::ComputeThinV);
    int rank = 0;
    for (Eigen::Index k = 0; k < svd.singularValues().size(); ++k) rank += svd.singularValues()[k] > 1e-6;
    EXPECT_EQ(report[i].rank, rank) << i;
    if (first_deficient < 0 && rank < report[i].rows) first_deficient = static_cast<int>(i);
    P -= svd.matrixV().leftCols(rank) * svd.matrixV().leftCols(rank).transpose();
    used += rank;
  }
  EXPECT_EQ(used, 7);  // every DOF used: the configuration task at the bottom is deficient
  EXPECT_EQ(report[6].rank, 7 - 3 - report[2].rank - report[3].rank - report[4].rank - report[5].rank);
  EXPECT_EQ(ctrl.firstRankDeficientLevel(), first_deficient);
  EXPECT_EQ(ctrl.status(), Status::RankDeficient);
  for (std::size_t i = 0; i < stack.size(); ++i) {
    const Eigen::VectorXd achieved = report[i].active ? Eigen::VectorXd(stack[i]->jacobian() * zeta)
                                                      : Eigen::VectorXd::Zero(report[i].rows);
    EXPECT_LT((report[i].achieved - achieved).cwiseAbs().maxCoeff(), 1e-12) << i;
    if (report[i].active) {
      EXPECT_LT((report[i].requested - stack[i]->desiredVelocity()).cwiseAbs().maxCoeff(), 1e-15) << i;
      EXPECT_NEAR(report[i].residual, (report[i].requested - report[i].achieved).norm(), 1e-12) << i;
    }
  }
  EXPECT_GT(report[6].residual, 0.1);  // the configuration task does not get what it asked for
}

TEST(RecursiveSolver, InactiveOrMalformedTermsAreNeverDereferenced) {
  // An inactive term (a = 0, or weight 0) is never read, whatever its pointers; an active one in
  // transition with a null or wrong-size J is a checked InvalidInput, not a crash.
  RecursiveSolver solver(3, {2, 2});
  Eigen::MatrixXd J = Eigen::MatrixXd::Identity(2, 3), wrong = Eigen::MatrixXd::Identity(3, 3);
  Eigen::VectorXd x = Eigen::VectorXd::Ones(2), zeta(3);
  std::vector<TaskTerm> inactive{{nullptr, nullptr, 0.0, 0.5, true}, {&J, &x, 1.0}};
  EXPECT_FALSE(isFailure(solver.solve(inactive.data(), zeta)));
  std::vector<TaskTerm> off{{nullptr, nullptr, 1.0, 0.0, true}, {&J, &x, 1.0}};
  EXPECT_FALSE(isFailure(solver.solve(off.data(), zeta)));
  for (const Eigen::MatrixXd* bad : {static_cast<const Eigen::MatrixXd*>(nullptr), static_cast<const Eigen::MatrixXd*>(&wrong)}) {
    std::vector<TaskTerm> transition{{bad, &x, 1.0, 0.5, true}, {&J, &x, 1.0}};
    zeta.setOnes();
    EXPECT_EQ(solver.solve(transition.data(), zeta), Status::InvalidInput);
    EXPECT_TRUE(zeta.isZero(0.0));
    EXPECT_EQ(solver.rank(0), 0);
  }
  std::vector<TaskTerm> over{{&J, &x, 1.0, 1.0 + 1e-15, true}, {&J, &x, 1.0}};
  EXPECT_EQ(solver.solve(over.data(), zeta), Status::InvalidInput);
}

TEST(TaskPriority, ATaskServesOneControllerAtATime) {
  const auto arm = arm7Planar();
  Eigen::MatrixXd dh(1, 4);
  dh << 0, 0, 0.5, 0;
  auto floating = std::make_shared<const RobotModel>(
      RobotModel::fromDh(dh, baseAxesFromPreset("floating"), Eigen::Isometry3d::Identity(), Eigen::MatrixXd()));
  auto shared = std::make_shared<tasks::JointLimit>(0, 0.05, 0.1, -1.0, 1.0);
  {
    TaskPriority first(floating, {shared});
    EXPECT_THROW(TaskPriority(arm, {shared}), InvalidArgument);
    Eigen::VectorXd q(1);
    q << 0.98;
    EXPECT_LT(first.update(Vector6d::Zero(), q)[6], 0.0);  // intact after the refused construction
  }
  TaskPriority second(arm, {shared});  // released by the first controller's destructor
  EXPECT_LT(second.update(Vector6d::Zero(), Eigen::VectorXd::Constant(7, 0.98))[3], 0.0);
  auto fresh = std::make_shared<tasks::Position>(Eigen::Vector3d(0.3, 0.0, 0.5));
  EXPECT_THROW(TaskPriority(arm, {fresh, fresh}), InvalidArgument);
  ControllerOptions bad;
  bad.max_velocity = Eigen::VectorXd::Constant(1, -1.0);
  EXPECT_THROW(TaskPriority(arm, {fresh}, bad), InvalidArgument);
  EXPECT_NO_THROW(TaskPriority(arm, {fresh}));  // the failed constructions left it free
}

TEST(RecursiveSolver, TheControllerGivesTheDirectionsOfItsLastUpdate) {
  // TaskPriority::usedDirections() completes the last level's directions (left unformed by the
  // update): orthonormal, and every task's Jacobian vanishes on P = I - Q Q^T.
  Eigen::MatrixXd dh(4, 4);  // a planar arm (d, theta_offset, a, alpha per joint)
  dh << 0, 0, 0.3, 0, 0, 0, 0.25, 0, 0, 0, 0.2, 0, 0, 0, 0.15, 0;
  auto model = std::make_shared<const RobotModel>(RobotModel::fromDh(dh, {}, Eigen::Isometry3d::Identity(), Eigen::MatrixXd()));
  auto task = std::make_shared<tasks::Position>(Eigen::Vector3d(0.4, 0.3, 0.0));
  TaskPriority ctrl(model, {task});
  const Eigen::VectorXd q = Eigen::VectorXd::Constant(4, 0.3);
  ctrl.update(Vector6d::Zero(), q);
  const Eigen::MatrixXd Q = ctrl.usedDirections();
  EXPECT_EQ(Q.cols(), 2);  // a planar arm: the position task uses two directions
  EXPECT_LT((Q.transpose() * Q - Eigen::MatrixXd::Identity(2, 2)).norm(), 1e-12);
  EXPECT_LT((task->jacobian() * ctrl.nullSpaceProjector()).norm(), 1e-9);
}
