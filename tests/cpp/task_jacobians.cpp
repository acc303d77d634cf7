// Every built-in task's Jacobian against central finite differences of its own sigma, written
// here from the kinematics (tip pose, q, eta), along random motions zeta: J zeta = d(sigma)/dt.
// The Python suite checks the same through the bindings (test_numerics.py); this one needs no
// Python, for a C++-only build.
#include <gtest/gtest.h>

#include <functional>
#include <variant>

#include "test_helpers.hpp"

using namespace kinstack;

namespace {

// sigma of a task at (eta, q): a vector, or a rotation whose rate is the angular velocity, or
// both (a pose: position rows first).
struct Sigma {
  Eigen::VectorXd vector;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  bool has_rotation = false;
};
using SigmaOf = std::function<Sigma(const Vector6d& eta, const Eigen::VectorXd& q)>;

// d(eta)/dt and dq/dt under zeta (first order, from the conventions): base rates move the RPY
// angles, body-frame velocities move the base along R_world_body's columns.
void motion(const RobotModel& model, const Vector6d& eta, const Eigen::VectorXd& zeta, Vector6d& d_eta,
            Eigen::VectorXd& d_q) {
  const Eigen::Matrix3d R = rotationFromRpy(eta[3], eta[4], eta[5]);
  d_eta.setZero();
  for (int c = 0; c < model.nBase(); ++c) {
    const BaseAxis a = model.baseAxes()[static_cast<std::size_t>(c)];
    switch (a) {
      case BaseAxis::Yaw: d_eta[5] += zeta[c]; break;
      case BaseAxis::Pitch: d_eta[4] += zeta[c]; break;
      case BaseAxis::Roll: d_eta[3] += zeta[c]; break;
      default: d_eta.head<3>() += R.col(static_cast<int>(a) - static_cast<int>(BaseAxis::X)) * zeta[c];
    }
  }
  d_q = zeta.tail(model.nJoints());
}

Eigen::VectorXd sigmaRate(const RobotModel& model, const SigmaOf& sigma, const test::State& s,
                          const Eigen::VectorXd& zeta, double h = 1e-6) {
  Vector6d d_eta;
  Eigen::VectorXd d_q;
  motion(model, s.eta, zeta, d_eta, d_q);
  const Sigma plus = sigma(s.eta + h * d_eta, s.q + h * d_q), minus = sigma(s.eta - h * d_eta, s.q - h * d_q);
  const int n = static_cast<int>(plus.vector.size());
  Eigen::VectorXd rate(n + (plus.has_rotation ? 3 : 0));
  rate.head(n) = (plus.vector - minus.vector) / (2 * h);
  if (plus.has_rotation) rate.tail<3>() = test::rotationLog(plus.rotation * minus.rotation.transpose()) / (2 * h);
  return rate;
}

struct Case {
  std::string what;
  TaskPriority::TaskPtr task;
  SigmaOf sigma;
};

std::vector<Case> catalogue(const RobotModel& model, const test::State& s) {
  KinematicsData data(model);
  computeKinematics(model, data, s.eta, s.q);
  const Eigen::Isometry3d T = data.T_world_tip;
  auto tip = [&model](const Vector6d& eta, const Eigen::VectorXd& q) {
    KinematicsData d(model);
    computeKinematics(model, d, eta, q);
    return d.T_world_tip;
  };
  const Eigen::Vector3d center = T.translation() + Eigen::Vector3d(0.2, -0.1, 0.15);
  std::vector<Case> cases{
      {"position", std::make_shared<tasks::Position>(T.translation() + Eigen::Vector3d::Constant(0.1), 1.0),
       [tip](auto& e, auto& q) { return Sigma{tip(e, q).translation()}; }},
      {"orientation", std::make_shared<tasks::Orientation>(Eigen::Matrix3d::Identity(), 1.0),
       [tip](auto& e, auto& q) { return Sigma{Eigen::VectorXd(0), tip(e, q).linear(), true}; }},
      {"pose", std::make_shared<tasks::Pose>(Eigen::Isometry3d::Identity(), 1.0),
       [tip](auto& e, auto& q) {
         const Eigen::Isometry3d Tq = tip(e, q);
         return Sigma{Tq.translation(), Tq.linear(), true};
       }},
      {"obstacle", std::make_shared<tasks::Obstacle>(center, 0.05, 0.3, 0.4),
       [tip](auto& e, auto& q) { return Sigma{tip(e, q).translation()}; }},
      {"obstacle, one row", std::make_shared<tasks::Obstacle>(center, 0.05, 0.3, 0.4, 1.0, true),
       [tip, center](auto& e, auto& q) {
         return Sigma{Eigen::VectorXd::Constant(1, (tip(e, q).translation() - center).norm())};
       }},
  };
  if (model.nJoints() > 0) {
    const int j = model.nJoints() - 1;
    cases.push_back({"joint position", std::make_shared<tasks::JointPosition>(j, 0.0, 1.0),
                     [j](auto&, auto& q) { return Sigma{Eigen::VectorXd::Constant(1, q[j])}; }});
    cases.push_back({"posture", std::make_shared<tasks::Posture>(Eigen::VectorXd::Zero(model.nJoints()), 1.0),
                     [](auto&, auto& q) { return Sigma{q}; }});
    cases.push_back({"joint limit", std::make_shared<tasks::JointLimit>(j, 0.05, 0.1, -4.0, 4.0),
                     [j](auto&, auto& q) { return Sigma{Eigen::VectorXd::Constant(1, q[j])}; }});
  }
  if (model.controls(BaseAxis::X) || model.controls(BaseAxis::Y) || model.controls(BaseAxis::Z)) {
    cases.push_back({"base position", std::make_shared<tasks::BasePosition>(Eigen::Vector3d::Zero(), 1.0),
                     [](auto& e, auto&) { return Sigma{e.template head<3>()}; }});
  }
  if (model.controls(BaseAxis::Yaw)) {
    cases.push_back({"base heading", std::make_shared<tasks::BaseHeading>(0.0, 1.0),
                     [](auto& e, auto&) { return Sigma{Eigen::VectorXd::Constant(1, e[5])}; }});
  }
  return cases;
}

}  // namespace

TEST(TaskJacobians, EveryTaskJacobianIsTheRateOfItsSigma) {
  std::mt19937 gen(25);
  std::normal_distribution<double> normal;
  int checked = 0;
  for (const auto& [file, tip] : std::vector<std::pair<std::string, std::string>>{
           {"girona500_arm.urdf", "ee"}, {"arm7.urdf", "tcp"}, {"planar3.urdf", "ee"}}) {
    for (const std::string preset : {"fixed", "planar", "girona500", "floating"}) {
      auto model = std::make_shared<const RobotModel>(
          RobotModel::fromUrdfFile(test::urdfPath(file), tip, "", baseAxesFromPreset(preset)));
      for (int trial = 0; trial < 4; ++trial) {
        const test::State s = test::randomState(*model, gen);
        for (const Case& c : catalogue(*model, s)) {
          TaskPriority ctrl(model, {c.task});
          ctrl.update(s.eta, s.q);
          for (int k = 0; k < 3; ++k) {
            Eigen::VectorXd zeta(model->dof());
            for (int i = 0; i < zeta.size(); ++i) zeta[i] = normal(gen);
            const Eigen::VectorXd expected = sigmaRate(*model, c.sigma, s, zeta);
            const Eigen::VectorXd got = c.task->jacobian() * zeta;
            ASSERT_EQ(got.size(), expected.size()) << c.what;
            EXPECT_LT((got - expected).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + expected.cwiseAbs().maxCoeff()))
                << c.what << " on " << file << " base " << preset << "\n got " << got.transpose() << "\n fd  "
                << expected.transpose();
            ++checked;
          }
        }
      }
    }
  }
  EXPECT_GT(checked, 300);  // not vacuous: every robot, base and task kind was compared
}
