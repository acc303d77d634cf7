#include "kinstack/multirate.hpp"

#include <cmath>

#include "kinstack/errors.hpp"

namespace kinstack {

MultiRateScheduler::MultiRateScheduler(std::shared_ptr<TaskPriority> controller, double full_rate, double arm_rate,
                                       ArmTick arm_tick)
    : controller_(controller ? std::move(controller) : throw InvalidArgument("multi-rate scheduler: controller is null")),
      arm_tick_(arm_tick) {
  if (!(full_rate > 0) || !(arm_rate > 0) || !std::isfinite(full_rate) || !std::isfinite(arm_rate)) {
    throw InvalidArgument("multi-rate scheduler: rates must be finite and > 0 [Hz]");
  }
  const double r = arm_rate / full_rate;
  if (r < 1 || std::abs(r - std::round(r)) > 1e-9 || r > 1e6) {
    throw InvalidArgument("multi-rate scheduler: arm_rate (" + std::to_string(arm_rate) +
                          " Hz) must be an integer multiple of full_rate (" + std::to_string(full_rate) + " Hz)");
  }
  ratio_ = static_cast<int>(std::lround(r));
  const int dof = controller_->model().dof();
  command_ = Eigen::VectorXd::Zero(dof);
  held_base_ = Eigen::VectorXd::Zero(controller_->model().nBase());
}

void MultiRateScheduler::compose(const Eigen::VectorXd& zeta, bool full) {
  const int nb = controller_->model().nBase();
  if (full) {
    held_base_ = zeta.head(nb);
    ++full_updates_;
  } else {
    ++arm_updates_;
  }
  command_.head(nb) = held_base_;
  command_.tail(command_.size() - nb) = zeta.tail(command_.size() - nb);
  last_full_ = full;
  ++tick_;
}

const Eigen::VectorXd& MultiRateScheduler::step(const Eigen::Ref<const Eigen::VectorXd>& eta,
                                                const Eigen::Ref<const Eigen::VectorXd>& q) {
  const bool full = tick_ % ratio_ == 0;
  if (full) {
    compose(controller_->update(eta, q), true);
  } else if (arm_tick_ == ArmTick::KnownBaseMotion) {
    compose(controller_->updateArmWithKnownBase(eta, q, held_base_), false);
  } else {
    compose(controller_->updateArmOnly(eta, q), false);
  }
  return command_;
}

Status MultiRateScheduler::step(const Eigen::Ref<const Eigen::VectorXd>& eta, const Eigen::Ref<const Eigen::VectorXd>& q,
                                Eigen::Ref<Eigen::VectorXd> zeta_out) noexcept {
  if (zeta_out.size() != command_.size()) return Status::InvalidInput;
  const bool full = tick_ % ratio_ == 0;
  Status s;
  if (full || arm_tick_ == ArmTick::LockedBase) {
    s = full ? controller_->update(eta, q, zeta_out) : controller_->updateArmOnly(eta, q, zeta_out);
  } else {
    try {  // the firmware path never throws
      controller_->updateArmWithKnownBase(eta, q, held_base_);
      s = controller_->status();
    } catch (...) {
      s = Status::InvalidInput;
    }
  }
  if (isFailure(s)) {
    command_.setZero();
    held_base_.setZero();
    zeta_out.setZero();
    ++tick_;
    return s;
  }
  compose(controller_->zeta(), full);
  zeta_out = command_;
  return s;
}

void MultiRateScheduler::reset() {
  tick_ = full_updates_ = arm_updates_ = 0;
  last_full_ = false;
  command_.setZero();
  held_base_.setZero();
  controller_->reset();
}

}  // namespace kinstack
