// The vehicle kept level: its tilt below a bound.
#pragma once

#include "kinstack/tasks/tool_axis_tilt.hpp"

namespace kinstack {
namespace tasks {

/// The vehicle's tilt: the angle between the body z axis and the world vertical (+z) [rad], kept
/// at most `max_tilt` (a ToolAxisTilt on the root link). Only for bases whose roll and pitch
/// are controlled (the angle does not depend on yaw or on linear motion); InvalidArgument
/// naming the base axes otherwise.
class HorizontalAttitude : public ToolAxisTilt {
 public:
  HorizontalAttitude(double max_tilt, double activation, double deactivation, double rate = 1.0);

 private:
  void onBind(const RobotModel& model) override;

 private:
  std::shared_ptr<Task> copy() const override { return std::make_shared<HorizontalAttitude>(*this); }
};

}  // namespace tasks
}  // namespace kinstack
