// A link frame named by its index in RobotModel::frames() or by its link name, or the tip;
// resolved when the task is bound to a robot.
#pragma once

#include <string>

#include "kinstack/robot_model.hpp"

namespace kinstack {
namespace tasks {

class FrameRef {
 public:
  /// The tip (the model's last frame), whatever it is called.
  static FrameRef tip() { return FrameRef(kTip); }
  /// The root link: the vehicle body.
  static FrameRef root() { return FrameRef(0); }
  FrameRef(int index) : index_(index) {}                  // NOLINT: implicit on purpose
  FrameRef(std::string name) : name_(std::move(name)) {}  // NOLINT
  FrameRef(const char* name) : name_(name) {}             // NOLINT

  /// Index in model.frames(); throws InvalidArgument naming the frame and the valid choices.
  int resolve(const RobotModel& model) const {
    if (!name_.empty()) return model.frameIndex(name_);
    if (index_ == kTip) return model.tipFrame();
    model.checkFrameIndex(index_);
    return index_;
  }
  /// The link name, empty when given by index (or the tip).
  const std::string& name() const { return name_; }
  /// The index when given by index (-2 for the tip, whatever the name).
  int index() const { return index_; }
  bool isTip() const { return name_.empty() && index_ == kTip; }
  /// The name as given, "tip", or "#index".
  std::string label() const { return !name_.empty() ? name_ : index_ == kTip ? "tip" : "#" + std::to_string(index_); }

 private:
  static constexpr int kTip = -2;
  int index_ = kTip;
  std::string name_;
};

}  // namespace tasks
}  // namespace kinstack
