// kinstack's C interface: a controller for code written in C (a C-only firmware, another
// language's foreign-function interface). Opaque handles; every call returns a status or NULL and
// never throws, exits or prints; a function that can fail writes the reason into `error` (at most
// `error_size` bytes, always terminated) when `error` is not NULL. Frames and units as everywhere
// in kinstack: eta = [x, y, z, roll, pitch, yaw] [m, rad], R = Rz(yaw) Ry(pitch) Rx(roll); zeta =
// [base rates in the base axes' order; joint rates]. Arrays are row-major C arrays of doubles.
//
// Allocation: the create functions allocate; kinstack_controller_update allocates nothing. A
// controller keeps what it uses: its model and tasks may be destroyed (by their handles) right
// after it is created. Not thread-safe per controller: one controller per thread.
//
//   kinstack_model* model = kinstack_model_from_dh(3, dh, "fixed", NULL, limits, err, sizeof err);
//   kinstack_task* tasks[2] = {kinstack_task_joint_limit(1, 0.1, 0.2, 0.5),
//                              kinstack_task_position(goal, 1.0)};
//   kinstack_controller* ctrl = kinstack_controller_create(model, tasks, 2, 0.01, 0.5, err, sizeof err);
//   kinstack_status s = kinstack_controller_update(ctrl, eta, q, zeta);   (each cycle)
//
#ifndef KINSTACK_KINSTACK_C_H
#define KINSTACK_KINSTACK_C_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct kinstack_model kinstack_model;
typedef struct kinstack_task kinstack_task;
typedef struct kinstack_controller kinstack_controller;

/// The values of kinstack::Status (status.hpp): 0 success, > 0 a degraded but usable command,
/// < 0 a failure after which the command is a safe zero.
typedef enum kinstack_status {
  KINSTACK_OK = 0,
  KINSTACK_RANK_DEFICIENT = 1,
  KINSTACK_SATURATED = 2,
  KINSTACK_RANK_DEFICIENT_AND_SATURATED = 3,
  /// The hierarchical QP reached its iteration limit; the command is its last feasible iterate.
  KINSTACK_ITERATION_LIMIT = 4,
  KINSTACK_INVALID_INPUT = -1,
  KINSTACK_NON_FINITE_RESULT = -2
} kinstack_status;

/// A short English description of a status, for logs (a static string).
const char* kinstack_status_string(kinstack_status status);

// --- models -------------------------------------------------------------------------------

/// An all-revolute arm from standard Denavit-Hartenberg rows, n_joints x 4 (d [m], theta_offset
/// [rad], a [m], alpha [rad]; link transform Tz(d) Rz(q + theta_offset) Tx(a) Rx(alpha)), on the
/// virtual base joints of `base_preset` ("fixed", "unicycle", "planar", "girona500", "floating").
/// `mount`: the arm's base in the body frame, a 4 x 4 homogeneous transform, or NULL (identity).
/// `limits`: n_joints x 2 (lower, upper) [rad], or NULL (unlimited). NULL on error.
kinstack_model* kinstack_model_from_dh(int n_joints, const double* dh, const char* base_preset, const double* mount,
                                       const double* limits, char* error, size_t error_size);
void kinstack_model_destroy(kinstack_model* model);
/// The model's size: dof (base axes + joints) and joints; -1 for NULL.
int kinstack_model_dof(const kinstack_model* model);
int kinstack_model_n_joints(const kinstack_model* model);

// --- tasks (see the C++ classes of kinstack/tasks/ for sigma, J and units) --------------------

/// The tip's position [m, world], gain [1/s].
kinstack_task* kinstack_task_position(const double target[3], double gain);
/// A joint's limits as a set task (the model's limits of joint `joint`, 0-based), the lecture's
/// activation < deactivation thresholds [rad] and the rate [rad/s] away from the border.
kinstack_task* kinstack_task_joint_limit(int joint, double activation, double deactivation, double rate);
/// The tip out of a sphere: centre [m], radius [m], activation < deactivation distances from the
/// centre [m], rate [m/s].
kinstack_task* kinstack_task_obstacle(const double center[3], double radius, double activation, double deactivation,
                                      double rate);
/// The arm's posture: every arm joint towards `target` (n values) with gain [1/s].
kinstack_task* kinstack_task_posture(const double* target, int n, double gain);
/// The name of kinstack_task_posture up to kinstack 0.1; removed in the next release.
#if defined(__GNUC__) || defined(__clang__)
__attribute__((deprecated("kinstack_task_configuration is now kinstack_task_posture")))
#endif
kinstack_task* kinstack_task_configuration(const double* target, int n, double gain);
/// A new target for a position task (between updates); KINSTACK_INVALID_INPUT for another task
/// kind or a non-finite target.
kinstack_status kinstack_task_set_position_target(kinstack_task* task, const double target[3]);
void kinstack_task_destroy(kinstack_task* task);

// --- the controller ----------------------------------------------------------------------------

/// The task-priority controller of `model` with `tasks` in priority order (first highest);
/// damping lambda >= 0; max_velocity > 0 bounds every |zeta_i| (priority-preserving saturation:
/// the levels above the first that exceeds the bound keep their solution), <= 0 for none. A task
/// serves one controller. NULL on error (the reason in `error`).
kinstack_controller* kinstack_controller_create(const kinstack_model* model, kinstack_task* const* tasks, int n_tasks,
                                                double damping, double max_velocity, char* error, size_t error_size);
/// The same stack solved as a hierarchical QP (solver "hqp"): |zeta_i| <= max_velocity and
/// |zeta_i - zeta_prev_i| <= max_acceleration dt hard (each <= 0 for none; max_acceleration needs
/// dt > 0), set tasks as velocity-damper inequalities, levels solved lexicographically. NULL on
/// error (the reason in `error`, e.g. a joint limit whose activation distance is 0).
kinstack_controller* kinstack_controller_create_hqp(const kinstack_model* model, kinstack_task* const* tasks, int n_tasks,
                                                    double max_velocity, double max_acceleration, double dt, char* error,
                                                    size_t error_size);
/// One control cycle at the measured eta (6) and q (n_joints): zeta (dof values) written into
/// zeta_out. On a failure (< 0) zeta_out is all zeros. Allocates nothing.
kinstack_status kinstack_controller_update(kinstack_controller* controller, const double eta[6], const double* q,
                                           double* zeta_out);
/// The activation of task `index` after the last update (0 inactive; NaN for a bad index).
double kinstack_controller_activation(const kinstack_controller* controller, int index);
void kinstack_controller_destroy(kinstack_controller* controller);

#ifdef __cplusplus
}  // extern "C"

#include "kinstack/robot_model.hpp"

/// C++ glue: a model built in C++ (an exported model header, kinstack export-model) as a C handle,
/// for a C program's controller:
/// extern "C" kinstack_model* my_robot(void) { return kinstack_model_from(my_robot_model()); }
kinstack_model* kinstack_model_from(kinstack::RobotModel model) noexcept;
#endif

#endif  // KINSTACK_KINSTACK_C_H
