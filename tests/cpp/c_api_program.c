/* A C99 program on kinstack's C interface (kinstack_c.h): a 3-joint planar arm from DH rows, a
 * joint limit above a position task, 600 cycles at 100 Hz integrating q with the command. Exits 0
 * when the tip reached its goal, the joint kept its limit, the set task was active at some point
 * and every error path answered with a status or NULL and a message. Run by ctest. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "kinstack/kinstack_c.h"

static int check(int ok, const char* what) {
  if (!ok) fprintf(stderr, "c_api_program: FAILED: %s\n", what);
  return ok ? 0 : 1;
}

int main(void) {
  int failures = 0;
  char err[256];
  /* d, theta_offset, a, alpha per joint: three 0.4 m links in a plane */
  const double dh[3 * 4] = {0, 0, 0.4, 0, 0, 0, 0.4, 0, 0, 0, 0.4, 0};
  const double limits[3 * 2] = {-3.0, 3.0, -0.6, 0.6, -2.5, 2.5};
  kinstack_model* model = kinstack_model_from_dh(3, dh, "fixed", NULL, limits, err, sizeof err);
  failures += check(model != NULL, err);
  if (model == NULL) return 1;
  failures += check(kinstack_model_dof(model) == 3 && kinstack_model_n_joints(model) == 3, "model size");

  const double goal[3] = {0.2, 0.75, 0.0};
  kinstack_task* tasks[2] = {kinstack_task_joint_limit(1, 0.1, 0.2, 0.5), kinstack_task_position(goal, 2.0)};
  kinstack_controller* ctrl = kinstack_controller_create(model, tasks, 2, 0.01, 1.0, err, sizeof err);
  failures += check(ctrl != NULL, err);
  kinstack_model_destroy(model); /* the controller keeps what it uses */
  kinstack_task_destroy(tasks[0]);
  if (ctrl == NULL) return 1;

  double eta[6] = {0, 0, 0, 0, 0, 0}, q[3] = {0.3, 0.2, 0.4}, zeta[3];
  int limit_active = 0;
  double worst_margin = 1.0;
  for (int k = 0; k < 600; ++k) {
    kinstack_status s = kinstack_controller_update(ctrl, eta, q, zeta);
    if (s < 0) {
      failures += check(0, kinstack_status_string(s));
      break;
    }
    limit_active |= kinstack_controller_activation(ctrl, 0) != 0.0;
    for (int i = 0; i < 3; ++i) q[i] += 0.01 * zeta[i];
    worst_margin = fmin(worst_margin, 0.6 - fabs(q[1]));
  }
  /* forward kinematics of the planar arm, written out */
  const double x = 0.4 * (cos(q[0]) + cos(q[0] + q[1]) + cos(q[0] + q[1] + q[2]));
  const double y = 0.4 * (sin(q[0]) + sin(q[0] + q[1]) + sin(q[0] + q[1] + q[2]));
  const double error = hypot(x - goal[0], y - goal[1]);
  printf("c_api_program: tip error %.3g m, joint 2 margin %.3g rad, limit active: %d\n", error, worst_margin, limit_active);
  failures += check(error < 1e-3, "the tip reached its goal");
  failures += check(worst_margin > 0.0 && limit_active, "the joint limit was active and kept");

  /* a new goal, then the error paths */
  const double goal2[3] = {0.6, 0.3, 0.0};
  failures += check(kinstack_task_set_position_target(tasks[1], goal2) == KINSTACK_OK, "new target");
  const double bad[3] = {NAN, 0, 0};
  failures += check(kinstack_task_set_position_target(tasks[1], bad) == KINSTACK_INVALID_INPUT, "NaN target refused");
  q[0] = NAN;
  failures += check(kinstack_controller_update(ctrl, eta, q, zeta) == KINSTACK_INVALID_INPUT && zeta[0] == 0.0,
                    "a NaN state gives INVALID_INPUT and a zero command");
  failures += check(kinstack_controller_update(NULL, eta, q, zeta) == KINSTACK_INVALID_INPUT, "NULL controller");
  failures += check(kinstack_model_from_dh(3, dh, "hovercraft", NULL, NULL, err, sizeof err) == NULL &&
                        strstr(err, "hovercraft") != NULL,
                    "an unknown base preset is named in the error");
  kinstack_model* m2 = kinstack_model_from_dh(3, dh, "fixed", NULL, NULL, err, sizeof err);
  kinstack_task* used[1] = {tasks[1]};
  failures += check(kinstack_controller_create(m2, used, 1, 0.0, 0.0, err, sizeof err) == NULL && strlen(err) > 0,
                    "a task already serving a controller is refused, with the reason");
  printf("c_api_program: second controller refused: %s\n", err);
  kinstack_task* fresh[1] = {kinstack_task_position(goal2, 1.0)};
  failures += check(kinstack_controller_create(m2, fresh, 1, 0.0, NAN, err, sizeof err) == NULL &&
                        strstr(err, "max_velocity is NaN") != NULL,
                    "a NaN max_velocity is refused (it used to give an unbounded controller)");
  kinstack_task_destroy(fresh[0]);
  const double skewed_mount[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 5};
  failures += check(kinstack_model_from_dh(3, dh, "fixed", skewed_mount, NULL, err, sizeof err) == NULL &&
                        strstr(err, "[0, 0, 0, 1]") != NULL,
                    "a mount whose last row is not [0, 0, 0, 1] is refused");
  kinstack_model_destroy(m2);
  kinstack_task_destroy(tasks[1]);
  kinstack_controller_destroy(ctrl);

  /* A hierarchical QP: a posture below the position task pulls joint 2 beyond its limit, which holds
   * (never crossed, not only at the end), |zeta| <= 0.8 and |zeta - zeta_prev| <= 5 * 0.01. */
  kinstack_model* m3 = kinstack_model_from_dh(3, dh, "fixed", NULL, limits, err, sizeof err);
  const double far[3] = {0.0, 1.15, 0.0};
  const double bent[3] = {0.0, 1.5, 0.0};
  kinstack_task* hqp_tasks[3] = {kinstack_task_joint_limit(1, 0.1, 0.2, 0.5), kinstack_task_position(far, 2.0),
                                 kinstack_task_configuration(bent, 3, 1.0)};
  kinstack_controller* hqp = kinstack_controller_create_hqp(m3, hqp_tasks, 3, 0.8, 5.0, 0.01, err, sizeof err);
  failures += check(hqp != NULL, err);
  if (hqp != NULL) {
    double qh[3] = {0.3, 0.2, 0.4}, prev[3] = {0, 0, 0}, worst = 1.0, fastest = 0.0, jerk = 0.0;
    for (int k = 0; k < 600; ++k) {
      if (kinstack_controller_update(hqp, eta, qh, zeta) < 0) {
        failures += check(0, "hqp update");
        break;
      }
      for (int i = 0; i < 3; ++i) {
        fastest = fmax(fastest, fabs(zeta[i]));
        jerk = fmax(jerk, fabs(zeta[i] - prev[i]));
        prev[i] = zeta[i];
        qh[i] += 0.01 * zeta[i];
      }
      worst = fmin(worst, 0.6 - fabs(qh[1]));
    }
    printf("c_api_program: hqp joint 2 margin %.3g rad, max |zeta| %.3g, max change %.3g\n", worst, fastest, jerk);
    failures += check(worst > -1e-12 && worst < 0.05, "hqp: the joint went up to its limit and not beyond");
    failures += check(fastest <= 0.8 + 1e-12 && jerk <= 0.05 + 1e-12, "hqp: velocity and acceleration bounds held");
    kinstack_controller_destroy(hqp);
  }
  kinstack_task* no_band[1] = {kinstack_task_joint_limit(1, 0.0, 0.2, 0.5)};
  failures += check(kinstack_controller_create_hqp(m3, no_band, 1, 0.8, 0.0, 0.0, err, sizeof err) == NULL &&
                        strstr(err, "no band") != NULL,
                    "hqp: a joint limit with activation 0 is refused, named");
  kinstack_task_destroy(no_band[0]);
  kinstack_task_destroy(hqp_tasks[0]);
  kinstack_task_destroy(hqp_tasks[1]);
  kinstack_task_destroy(hqp_tasks[2]);
  kinstack_model_destroy(m3);
  return failures == 0 ? 0 : 1;
}
