// The models that the model-export test exports and rebuilds: every robot of urdf/ on every base
// preset, and one arm on a mount (so that the mount is exported too).
#pragma once

#include <string>
#include <vector>

#include "kinstack/kinstack.hpp"

namespace kinstack {
namespace test {

struct ExportCase {
  std::string name;  // the exported function's name
  std::string file, tip, preset;
  bool mounted;
};

inline Eigen::Isometry3d exportMount() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() << 0.7, -0.1, 0.35;
  return T;
}

inline std::vector<ExportCase> exportCases() {
  const std::vector<std::pair<std::string, std::string>> robots{
      {"girona500_arm", "ee"}, {"bluerov2_alpha", "jaws"}, {"multirotor_arm", "ee"},
      {"arm7", "tcp"},         {"kobuki_swift", "ee"},     {"youbot", "ee"},
      {"car_arm", "ee"},       {"planar3", "ee"},          {"thruster_auv_arm", "ee"}};
  std::vector<ExportCase> cases;
  for (const auto& [robot, tip] : robots) {
    for (const char* preset : {"fixed", "unicycle", "planar", "girona500", "floating"}) {
      cases.push_back({robot + "_" + preset, robot + ".urdf", tip, preset, false});
    }
  }
  cases.push_back({"arm7_mounted", "arm7.urdf", "tcp", "floating", true});
  return cases;
}

inline RobotModel loadExportCase(const ExportCase& c, const std::string& urdf_dir) {
  return RobotModel::fromUrdfFile(urdf_dir + "/" + c.file, c.tip, "", baseAxesFromPreset(c.preset),
                                  c.mounted ? exportMount() : Eigen::Isometry3d::Identity());
}

}  // namespace test
}  // namespace kinstack
