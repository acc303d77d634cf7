// Model export: every robot of urdf/ on every base preset, exported as C++ and compiled into
// this test (see export_models_tool), rebuilds a model whose poses and Jacobians are identical
// to the URDF-loaded one's, for every frame.
#include <gtest/gtest.h>

#include "exported_models.hpp"
#include "test_helpers.hpp"

using namespace kinstack;

TEST(ModelExport, ExportedModelsEqualTheUrdfLoadedOnesForEveryFrame) {
  const auto cases = test::exportCases();
  const auto& exported = test::exportedModels();
  ASSERT_EQ(exported.size(), cases.size());
  std::mt19937 gen(17);
  for (std::size_t c = 0; c < cases.size(); ++c) {
    ASSERT_EQ(cases[c].name, exported[c].name);
    const RobotModel urdf = test::loadExportCase(cases[c], KINSTACK_URDF_DIR);
    const RobotModel built = exported[c].make();
    ASSERT_EQ(built.dof(), urdf.dof()) << cases[c].name;
    ASSERT_EQ(built.frameNames(), urdf.frameNames()) << cases[c].name;
    ASSERT_EQ(built.rootLink(), urdf.rootLink());
    ASSERT_EQ(built.tipLink(), urdf.tipLink());
    for (int i = 0; i < urdf.nJoints(); ++i) {
      EXPECT_EQ(built.joint(i).name, urdf.joint(i).name);
      EXPECT_EQ(built.joint(i).lower, urdf.joint(i).lower);
      EXPECT_EQ(built.joint(i).upper, urdf.joint(i).upper);
    }
    KinematicsData du(urdf), db(built);
    du.requireAllFrames();
    db.requireAllFrames();
    Matrix6Xd Ju(6, urdf.dof()), Jb(6, urdf.dof());
    for (int trial = 0; trial < 20; ++trial) {
      const test::State s = test::randomState(urdf, gen);
      computeKinematics(urdf, du, s.eta, s.q);
      computeKinematics(built, db, s.eta, s.q);
      for (int k = 0; k < urdf.nFrames(); ++k) {
        const double dpose = (framePose(urdf, du, k).matrix() - framePose(built, db, k).matrix()).cwiseAbs().maxCoeff();
        EXPECT_LE(dpose, 1e-15) << cases[c].name << " frame " << urdf.frameNames()[static_cast<std::size_t>(k)];
        const Eigen::Vector3d point(0.1, -0.2, 0.05);
        frameJacobian(urdf, du, k, point, Ju);
        frameJacobian(built, db, k, point, Jb);
        EXPECT_LE((Ju - Jb).cwiseAbs().maxCoeff(), 1e-15) << cases[c].name << " frame " << k;
      }
      EXPECT_LE((du.J_world_tip - db.J_world_tip).cwiseAbs().maxCoeff(), 1e-15) << cases[c].name;
    }
  }
}

TEST(ModelExport, NamesThatAreNotIdentifiersAreRefused) {
  const RobotModel model = RobotModel::fromUrdfFile(test::urdfPath("planar3.urdf"), "ee", "", {});
  for (const char* bad : {"", "3arm", "my-arm", "double", "arm model"}) {
    try {
      exportModelHeader(model, bad);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find("C++ identifier"), std::string::npos) << e.what();
    }
  }
  const std::string text = exportModelHeader(model, "planar3", "line one\nline two");
  EXPECT_NE(text.find("// line one\n// line two\n"), std::string::npos);
  EXPECT_NE(text.find("inline kinstack::RobotModel planar3()"), std::string::npos);
}
