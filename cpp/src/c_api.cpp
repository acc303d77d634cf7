// kinstack_c.h: the C interface, a thin layer over the C++ classes that turns every exception
// into a status or a NULL with its message (nothing may unwind into C).
#include "kinstack/kinstack_c.h"

#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "kinstack/base_axes.hpp"
#include "kinstack/errors.hpp"
#include "kinstack/task_priority.hpp"
#include "kinstack/tasks/posture.hpp"
#include "kinstack/tasks/joint_limit.hpp"
#include "kinstack/tasks/obstacle.hpp"
#include "kinstack/tasks/position.hpp"

struct kinstack_model {
  kinstack::RobotModelPtr model;
};
struct kinstack_task {
  std::shared_ptr<kinstack::tasks::Task> task;
};
struct kinstack_controller {
  std::unique_ptr<kinstack::TaskPriority> controller;
  Eigen::VectorXd zeta;
};

namespace {

void writeError(char* error, size_t size, const std::string& message) noexcept {
  if (error == nullptr || size == 0) return;
  const size_t n = std::min(size - 1, message.size());
  std::memcpy(error, message.data(), n);
  error[n] = '\0';
}

// Runs `make` and returns its result; on any exception, nullptr and the message in `error`.
template <typename F>
auto guarded(char* error, size_t size, F&& make) noexcept -> decltype(make()) {
  try {
    writeError(error, size, "");
    return make();
  } catch (const std::bad_alloc&) {
    writeError(error, size, "out of memory");
  } catch (const std::exception& e) {
    writeError(error, size, e.what());
  } catch (...) {
    writeError(error, size, "unknown error");
  }
  return nullptr;
}

bool finite(const double* v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

}  // namespace

extern "C" {

const char* kinstack_status_string(kinstack_status status) {
  return kinstack::statusString(static_cast<kinstack::Status>(status));
}

kinstack_model* kinstack_model_from_dh(int n_joints, const double* dh, const char* base_preset, const double* mount,
                                       const double* limits, char* error, size_t error_size) {
  return guarded(error, error_size, [&]() -> kinstack_model* {
    if (n_joints < 1 || dh == nullptr) throw kinstack::InvalidArgument("kinstack_model_from_dh: n_joints >= 1 rows of dh are needed");
    const Eigen::MatrixXd D = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor>>(dh, n_joints, 4);
    Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
    if (mount != nullptr) M.matrix() = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(mount);
    Eigen::MatrixXd L;
    if (limits != nullptr) L = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>(limits, n_joints, 2);
    const auto axes = kinstack::baseAxesFromPreset(base_preset != nullptr ? base_preset : "fixed");
    auto model = std::make_shared<const kinstack::RobotModel>(kinstack::RobotModel::fromDh(D, axes, M, L));
    return new kinstack_model{std::move(model)};
  });
}

void kinstack_model_destroy(kinstack_model* model) { delete model; }
int kinstack_model_dof(const kinstack_model* model) { return model != nullptr ? model->model->dof() : -1; }
int kinstack_model_n_joints(const kinstack_model* model) { return model != nullptr ? model->model->nJoints() : -1; }

kinstack_task* kinstack_task_position(const double target[3], double gain) {
  return guarded(nullptr, 0, [&]() -> kinstack_task* {
    if (target == nullptr) return nullptr;
    return new kinstack_task{std::make_shared<kinstack::tasks::Position>(Eigen::Vector3d(target[0], target[1], target[2]), gain)};
  });
}

kinstack_task* kinstack_task_joint_limit(int joint, double activation, double deactivation, double rate) {
  return guarded(nullptr, 0, [&]() -> kinstack_task* {
    return new kinstack_task{
        std::make_shared<kinstack::tasks::JointLimit>(joint, activation, deactivation, std::nullopt, std::nullopt, rate)};
  });
}

kinstack_task* kinstack_task_obstacle(const double center[3], double radius, double activation, double deactivation,
                                      double rate) {
  return guarded(nullptr, 0, [&]() -> kinstack_task* {
    if (center == nullptr) return nullptr;
    return new kinstack_task{std::make_shared<kinstack::tasks::Obstacle>(Eigen::Vector3d(center[0], center[1], center[2]),
                                                                         radius, activation, deactivation, rate)};
  });
}

kinstack_task* kinstack_task_posture(const double* target, int n, double gain) {
  return guarded(nullptr, 0, [&]() -> kinstack_task* {
    if (target == nullptr || n < 1) return nullptr;
    return new kinstack_task{std::make_shared<kinstack::tasks::Posture>(Eigen::Map<const Eigen::VectorXd>(target, n), gain)};
  });
}

kinstack_task* kinstack_task_configuration(const double* target, int n, double gain) {
  return kinstack_task_posture(target, n, gain);
}

kinstack_status kinstack_task_set_position_target(kinstack_task* task, const double target[3]) {
  if (task == nullptr || target == nullptr || !finite(target, 3)) return KINSTACK_INVALID_INPUT;
  auto* position = dynamic_cast<kinstack::tasks::Position*>(task->task.get());
  if (position == nullptr) return KINSTACK_INVALID_INPUT;
  try {
    position->setTarget(Eigen::Vector3d(target[0], target[1], target[2]));
  } catch (...) {
    return KINSTACK_INVALID_INPUT;
  }
  return KINSTACK_OK;
}

void kinstack_task_destroy(kinstack_task* task) { delete task; }

namespace {

// The stack of a create call as the controller's tasks; InvalidArgument naming a NULL.
std::vector<kinstack::TaskPriority::TaskPtr> cStack(const char* who, const kinstack_model* model, kinstack_task* const* tasks,
                                                    int n_tasks) {
  if (model == nullptr) throw kinstack::InvalidArgument(std::string(who) + ": the model is NULL");
  if (tasks == nullptr || n_tasks < 1) throw kinstack::InvalidArgument(std::string(who) + ": no tasks");
  std::vector<kinstack::TaskPriority::TaskPtr> stack;
  for (int i = 0; i < n_tasks; ++i) {
    if (tasks[i] == nullptr) throw kinstack::InvalidArgument(std::string(who) + ": task " + std::to_string(i) + " is NULL");
    stack.push_back(tasks[i]->task);
  }
  return stack;
}

kinstack_controller* cController(const kinstack_model* model, std::vector<kinstack::TaskPriority::TaskPtr> stack,
                                 const kinstack::ControllerOptions& options) {
  kinstack::Status status = kinstack::Status::Ok;
  std::string message;
  auto controller = kinstack::TaskPriority::create(model->model, std::move(stack), options, status, &message);
  if (!controller) throw kinstack::InvalidArgument(message);
  const int dof = model->model->dof();
  return new kinstack_controller{std::move(controller), Eigen::VectorXd::Zero(dof)};
}

}  // namespace

kinstack_controller* kinstack_controller_create(const kinstack_model* model, kinstack_task* const* tasks, int n_tasks,
                                                double damping, double max_velocity, char* error, size_t error_size) {
  return guarded(error, error_size, [&]() -> kinstack_controller* {
    auto stack = cStack("kinstack_controller_create", model, tasks, n_tasks);
    if (std::isnan(max_velocity)) {
      throw kinstack::InvalidArgument("kinstack_controller_create: max_velocity is NaN; give a bound > 0 (or <= 0 for none)");
    }
    kinstack::ControllerOptions options;
    options.damping = damping;
    if (max_velocity > 0) {
      options.max_velocity = Eigen::VectorXd::Constant(1, max_velocity);
      options.saturation = kinstack::Saturation::Priority;
    }
    return cController(model, std::move(stack), options);
  });
}

kinstack_controller* kinstack_controller_create_hqp(const kinstack_model* model, kinstack_task* const* tasks, int n_tasks,
                                                    double max_velocity, double max_acceleration, double dt, char* error,
                                                    size_t error_size) {
  return guarded(error, error_size, [&]() -> kinstack_controller* {
    auto stack = cStack("kinstack_controller_create_hqp", model, tasks, n_tasks);
    if (std::isnan(max_velocity) || std::isnan(max_acceleration)) {
      throw kinstack::InvalidArgument("kinstack_controller_create_hqp: a bound is NaN; give a bound > 0 (or <= 0 for none)");
    }
    kinstack::ControllerOptions options;
    options.solver = kinstack::SolverKind::Hqp;
    options.dt = dt;
    if (max_velocity > 0) options.max_velocity = Eigen::VectorXd::Constant(1, max_velocity);
    if (max_acceleration > 0) options.max_acceleration = Eigen::VectorXd::Constant(1, max_acceleration);
    return cController(model, std::move(stack), options);
  });
}

kinstack_status kinstack_controller_update(kinstack_controller* controller, const double eta[6], const double* q,
                                           double* zeta_out) {
  if (controller == nullptr || eta == nullptr || q == nullptr || zeta_out == nullptr) return KINSTACK_INVALID_INPUT;
  kinstack::TaskPriority& c = *controller->controller;
  const Eigen::Map<const Eigen::VectorXd> eta_v(eta, 6), q_v(q, c.model().nJoints());
  const kinstack::Status s = c.update(eta_v, q_v, controller->zeta);  // noexcept; zero on failure
  std::memcpy(zeta_out, controller->zeta.data(), sizeof(double) * static_cast<size_t>(controller->zeta.size()));
  return static_cast<kinstack_status>(static_cast<int>(s));
}

double kinstack_controller_activation(const kinstack_controller* controller, int index) {
  if (controller == nullptr || index < 0 || index >= controller->controller->activations().size()) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return controller->controller->activations()[index];
}

void kinstack_controller_destroy(kinstack_controller* controller) { delete controller; }

}  // extern "C"

kinstack_model* kinstack_model_from(kinstack::RobotModel model) noexcept {
  return guarded(nullptr, 0, [&]() -> kinstack_model* {
    return new kinstack_model{std::make_shared<const kinstack::RobotModel>(std::move(model))};
  });
}
