// Model export: a RobotModel as C++ source, for firmware that has no URDF, file system or XML
// parser at run time.
//
//   kinstack export-model ROBOT.urdf --tip LINK --base PRESET --name NAME --out NAME.hpp
//
// writes a self-contained header defining `inline kinstack::RobotModel kinstack_models::NAME()`,
// which builds the same model from constants through the RobotModel constructor: the base axes,
// the arm mount, every joint (name, type, fixed transform, axis, limits), the tip transform and
// every link frame. Numbers are written with 17 significant digits, which round-trips every
// double exactly, so the rebuilt model is bit-identical to the exported one (same poses and
// Jacobians, not merely close). The header needs kinstack::core only.
#pragma once

#include <string>

#include "kinstack/robot_model.hpp"

namespace kinstack {

/// The C++ header text for `model` (see above). `name` is the function's name, a C++
/// identifier; `provenance` (e.g. the URDF file and the command that exported it) goes into the
/// header's opening comment, one line per line. Throws InvalidArgument for a name that is not
/// an identifier or is a C++ keyword.
std::string exportModelHeader(const RobotModel& model, const std::string& name, const std::string& provenance = "");

}  // namespace kinstack
