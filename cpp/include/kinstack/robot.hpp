// Robot: one shared RobotModel plus its own KinematicsData, for the simple
// calls of scripts and tests (the Python kinstack.Robot wraps this class).
#pragma once

#include <memory>

#include "kinstack/kinematics.hpp"
#include "kinstack/kinematics_data.hpp"
#include "kinstack/robot_model.hpp"

namespace kinstack {

class Robot {
 public:
  explicit Robot(RobotModelPtr model) : model_(std::move(model)), data_(*model_) { data_.requireAllFrames(); }
  explicit Robot(RobotModel model) : Robot(std::make_shared<const RobotModel>(std::move(model))) {}

  const RobotModel& model() const { return *model_; }
  const RobotModelPtr& modelPtr() const { return model_; }
  /// The workspace of the last eePose / jacobian call.
  const KinematicsData& data() const { return data_; }

  /// T_world_tip for (eta, q); see computeKinematics for sizes and units.
  const Eigen::Isometry3d& eePose(const Eigen::Ref<const Eigen::VectorXd>& eta,
                                  const Eigen::Ref<const Eigen::VectorXd>& q) {
    computeKinematics(*model_, data_, eta, q);
    return data_.T_world_tip;
  }
  /// J_world_tip (6 x dof, rows [v; w] in world axes) for (eta, q).
  const Matrix6Xd& jacobian(const Eigen::Ref<const Eigen::VectorXd>& eta, const Eigen::Ref<const Eigen::VectorXd>& q) {
    computeKinematics(*model_, data_, eta, q);
    return data_.J_world_tip;
  }

 private:
  RobotModelPtr model_;
  KinematicsData data_;
};

}  // namespace kinstack
