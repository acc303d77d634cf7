// Loads a vehicle-manipulator system from a URDF and prints the tip pose and
// Jacobian for a given state, using only the installed C++ library.
//
//   kinematics_demo [URDF TIP [BASE]]   (default: the shipped girona500_arm.urdf, tip ee;
//                                        BASE: a preset, default girona500)
#include <iomanip>
#include <iostream>
#include <kinstack/kinstack.hpp>

int main(int argc, char** argv) {
  if (argc == 2) {
    std::cerr << "usage: " << argv[0] << " [URDF TIP [BASE]]\n";
    return 2;
  }
  try {
    const std::string urdf = argc > 2 ? argv[1] : KINSTACK_URDF_DIR "/girona500_arm.urdf";
    const std::string tip = argc > 2 ? argv[2] : "ee";
    const std::string base = argc > 3 ? argv[3] : "girona500";
    kinstack::Robot robot(kinstack::RobotModel::fromUrdfFile(urdf, tip, "", kinstack::baseAxesFromPreset(base)));
    kinstack::Vector6d eta;
    eta << 1.0, 2.0, 5.0, 0.05, -0.03, 0.7;  // [m] and [rad]
    const Eigen::VectorXd q = Eigen::VectorXd::Constant(robot.model().nJoints(), 0.3);  // [rad]
    const Eigen::IOFormat fmt(4, 0, "  ", "\n", "  [", "]");
    std::cout << std::fixed << "robot: " << robot.model().rootLink() << " -> " << robot.model().tipLink() << ", "
              << robot.model().dof() << " DOF (" << robot.model().nBase() << " base + " << robot.model().nJoints()
              << " joints)\n";
    std::cout << "T_world_tip =\n" << robot.eePose(eta, q).matrix().format(fmt) << "\n";
    std::cout << "J_world_tip (rows v; w, world axes) =\n" << robot.jacobian(eta, q).format(fmt) << "\n";
  } catch (const kinstack::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
