// The virtual joints of the mobile base (lecture 4, section 2.2).
//
// The base is treated as part of the chain: rotational joints for the rates of
// the controlled roll-pitch-yaw angles come first, in the order yaw rate, pitch
// rate, roll rate, then prismatic joints for the body-frame linear velocities
// v_x, v_y, v_z. Only controlled axes get a column in the Jacobian; the
// uncontrolled angles still enter the kinematics through eta.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace kinstack {

/// One virtual base joint. The enumerator values give the canonical order.
enum class BaseAxis : int { Yaw = 0, Pitch = 1, Roll = 2, X = 3, Y = 4, Z = 5 };

/// "yaw", "pitch", "roll", "x", "y", "z".
const char* baseAxisName(BaseAxis axis);

/// Parses one axis name; throws InvalidArgument listing the valid names.
BaseAxis parseBaseAxis(const std::string& name);

/// Axes of a preset: "fixed" = (), "unicycle" = (yaw, x), "planar" = (yaw, x, y),
/// "girona500" = (yaw, x, y, z), "floating" = all six. Throws InvalidArgument
/// listing the presets for an unknown name.
std::vector<BaseAxis> baseAxesFromPreset(const std::string& preset);

/// Parses a list of axis names. They must be distinct and in canonical order
/// (yaw, pitch, roll, x, y, z), which is the order of the quasi-velocities;
/// otherwise InvalidArgument.
std::vector<BaseAxis> baseAxesFromNames(const std::vector<std::string>& names);

/// Names of all presets, for error messages and documentation.
const std::array<const char*, 5>& baseAxisPresets();

}  // namespace kinstack
