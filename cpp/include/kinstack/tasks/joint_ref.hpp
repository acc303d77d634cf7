// A joint named by its index in q or by its URDF name, resolved when the task
// is bound to a robot.
#pragma once

#include <string>

#include "kinstack/robot_model.hpp"

namespace kinstack {
namespace tasks {

class JointRef {
 public:
  JointRef(int index) : index_(index) {}  // NOLINT: implicit on purpose
  JointRef(std::string name) : name_(std::move(name)) {}  // NOLINT
  JointRef(const char* name) : name_(name) {}  // NOLINT

  /// Index in q for `model`; throws InvalidArgument naming the joint and the
  /// valid choices.
  int resolve(const RobotModel& model) const {
    if (!name_.empty()) return model.jointIndex(name_);
    model.checkJointIndex(index_);
    return index_;
  }
  /// The name as given, or "#index".
  std::string label() const { return name_.empty() ? "#" + std::to_string(index_) : name_; }

 private:
  int index_ = -1;
  std::string name_;
};

}  // namespace tasks
}  // namespace kinstack
