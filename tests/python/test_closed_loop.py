"""Closed loop (Euler integration here, not the library's simulator) on a fixed-base arm and the AUV."""

from __future__ import annotations

import numpy as np

import kinstack
from kinstack import tasks as T
from sim_helpers import integrate, run


def test_joint_limits_hold_above_a_position_goal_on_the_fixed_arm():
    robot = kinstack.load_robot("arm7")
    q0 = np.array([0.0, 0.0, 0.0, -1.6, 0.0, 1.6, 0.0])
    # Tight limits around q0 so that the goal cannot be reached without them mattering.
    lower, upper = q0 - 0.4, q0 + 0.4
    limits = [T.JointLimit(j, activation=0.05, deactivation=0.1, lower=lower[j], upper=upper[j], rate=0.5) for j in range(7)]
    # A goal reachable inside the limits (the tip position of q_goal), far enough that the
    # minimum-norm path drives several joints into their activation bands.
    q_goal = q0 + np.array([0.35, -0.35, 0.35, 0.3, -0.35, 0.3, 0.0])
    goal = robot.ee_pose(np.zeros(6), q_goal)[:3, 3]
    ctrl = kinstack.TaskPriority(robot, limits + [T.Position(goal, gain=1.0)], max_velocity=1.0)
    eta, q = np.zeros(6), q0.copy()
    worst = []
    switched = np.zeros(7)

    def check(eta, q, zeta):
        worst.append(max(np.max(q - upper), np.max(lower - q)))
        switched[:] += np.abs(ctrl.activations[:7])

    eta, q = run(ctrl, robot, eta, q, dt=0.01, steps=1500, on_step=check)
    assert max(worst) <= 0.0, f"a joint left its limits by {max(worst):.4f} rad"
    assert switched.sum() > 0, "no joint-limit task ever switched on: the test would not test anything"
    assert np.linalg.norm(goal - robot.ee_pose(eta, q)[:3, 3]) < 5e-3

    # Without the set tasks the same goal drives joints out of the limits.
    free = kinstack.TaskPriority(robot, [T.Position(goal, gain=1.0)], max_velocity=1.0)
    worst.clear()
    run(free, robot, np.zeros(6), q0.copy(), dt=0.01, steps=1500, on_step=lambda e, q, z: worst.append(max(np.max(q - upper), np.max(lower - q))))
    assert max(worst) > 0.0


def auv_setup(one_row, offset):
    robot = kinstack.load_robot("girona500_arm")
    eta0, q0 = np.zeros(6), np.array([0.0, 0.4, 0.3, 0.0])
    start = robot.ee_pose(eta0, q0)[:3, 3]
    goal = start + np.array([2.0, 0.6, 0.4])
    center = 0.5 * (start + goal) + offset
    obstacle = T.Obstacle(center, radius=0.3, activation=0.4, deactivation=0.5, rate=0.3, one_row=one_row)
    limits = [T.JointLimit(j, 0.05, 0.1) for j in range(3)]
    ctrl = kinstack.TaskPriority(robot, [obstacle] + limits + [T.Position(goal, gain=0.8)], max_velocity=0.5)
    return robot, ctrl, eta0, q0, goal, center


def closed_loop_obstacle(one_row, offset):
    robot, ctrl, eta, q, goal, center = auv_setup(one_row, offset)
    min_distance = np.inf
    active = 0
    for _ in range(4000):
        zeta = ctrl.update(eta, q)
        active += ctrl.activations[0] != 0
        eta, q = integrate(robot, eta, q, zeta, 0.01)
        min_distance = min(min_distance, np.linalg.norm(robot.ee_pose(eta, q)[:3, 3] - center))
    return np.linalg.norm(goal - robot.ee_pose(eta, q)[:3, 3]), min_distance, active, robot, eta, q


def test_auv_avoids_an_obstacle_on_the_straight_line_and_reaches_the_goal_one_row():
    error, min_distance, active, robot, eta, q = closed_loop_obstacle(True, np.zeros(3))
    assert active > 0
    assert min_distance > 0.3, f"the tip entered the sphere (distance {min_distance:.3f} m)"
    assert error < 1e-3
    limits = robot.joint_limits[:3]
    assert np.all(q[:3] >= limits[:, 0]) and np.all(q[:3] <= limits[:, 1])


def test_auv_avoids_an_offset_obstacle_and_reaches_the_goal_three_rows():
    error, min_distance, active, *_ = closed_loop_obstacle(False, np.array([0.0, 0.0, 0.15]))
    assert active > 0
    assert min_distance > 0.3
    assert error < 1e-3


def test_max_velocity_scales_uniformly():
    robot = kinstack.load_robot("girona500_arm")
    q = np.array([0.0, 0.4, 0.3, 0.0])
    goal = robot.ee_pose(np.zeros(6), q)[:3, 3] + np.array([5.0, 0.0, 0.0])
    free = kinstack.TaskPriority(robot, [T.Position(goal)]).update(np.zeros(6), q)
    bounded = kinstack.TaskPriority(robot, [T.Position(goal)], max_velocity=0.2)
    zeta = bounded.update(np.zeros(6), q)
    assert np.max(np.abs(zeta)) == np.float64(0.2) or np.isclose(np.max(np.abs(zeta)), 0.2)
    np.testing.assert_allclose(zeta, free * (0.2 / np.max(np.abs(free))), atol=1e-12)
    assert bounded.status.endswith("saturated") and bounded.velocity_scale < 1
    per_dof = kinstack.TaskPriority(robot, [T.Position(goal)], max_velocity=[10, 0.1, 10, 10, 10, 10, 10, 10])
    z = per_dof.update(np.zeros(6), q)
    assert abs(z[1]) <= 0.1 + 1e-12
