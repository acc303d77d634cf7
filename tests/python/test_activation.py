"""The activation functions of lecture 4, sections 1.2 and 1.3, case by case, through the tasks."""

from __future__ import annotations

import numpy as np
import pytest

import kinstack
from kinstack import tasks as T


def one_joint_robot(lower=-1.0, upper=1.0):
    return kinstack.Robot.from_dh(np.array([[0.0, 0.0, 1.0, 0.0]]), limits=np.array([[lower, upper]]))


def drive_joint_limit(task, qs):
    """Activation after each step of a joint trajectory (the controller refreshes the task)."""
    robot = one_joint_robot()
    ctrl = kinstack.TaskPriority(robot, [task, T.JointPosition(0, 0.0)])
    out = []
    for q in qs:
        ctrl.update(np.zeros(6), np.array([q]))
        out.append(int(ctrl.activations[0]))
    return out


def test_joint_limit_case_table():
    # limits [-1, 1], alpha = 0.1 (on at 0.9 / -0.9), delta = 0.3 (off at 0.7 / -0.7)
    task = T.JointLimit(0, activation=0.1, deactivation=0.3)
    qs = [0.0, 0.85, 0.9, 0.95, 0.8, 0.75, 0.7, 0.75, 0.0, -0.85, -0.9, -0.8, -0.71, -0.7, -0.5]
    expected = [0, 0, -1, -1, -1, -1, 0, 0, 0, 0, 1, 1, 1, 0, 0]
    assert drive_joint_limit(task, qs) == expected


def test_joint_limit_hysteresis_does_not_toggle_between_thresholds():
    task = T.JointLimit(0, activation=0.1, deactivation=0.3)
    # Once active, oscillating anywhere between the two thresholds keeps it active...
    band = [0.92] + list(0.8 + 0.09 * np.sin(np.linspace(0, 20, 200)))
    states = drive_joint_limit(task, band)
    assert states[0] == -1 and all(s == -1 for s in states)
    # ...and, once inactive, so does staying below the activation threshold.
    task.reset()
    states = drive_joint_limit(task, list(0.8 + 0.09 * np.sin(np.linspace(0, 20, 200))))
    assert all(s == 0 for s in states)


def test_joint_limit_pushes_away_from_the_limit_at_its_rate():
    robot = one_joint_robot()
    ctrl = kinstack.TaskPriority(robot, [T.JointLimit(0, 0.1, 0.3, rate=0.4), T.JointPosition(0, 1.0, gain=5.0)])
    np.testing.assert_allclose(ctrl.update(np.zeros(6), np.array([0.95])), [-0.4])
    np.testing.assert_allclose(ctrl.update(np.zeros(6), np.array([0.5])), [2.5])  # released: the goal task acts
    ctrl.reset()
    np.testing.assert_allclose(ctrl.update(np.zeros(6), np.array([-0.95])), [0.4])


def test_joint_limit_uses_explicit_limits():
    task = T.JointLimit(0, activation=0.05, deactivation=0.1, lower=-0.2, upper=0.2)
    assert drive_joint_limit(task, [0.0, 0.16, 0.11, 0.09]) == [0, -1, -1, 0]
    assert (task.lower, task.upper) == (-0.2, 0.2)


def obstacle_states(task, distances):
    # A 1-joint prismatic-like setup is not available from DH, so move a planar base instead.
    robot = kinstack.Robot.from_dh(np.array([[0.0, 0.0, 0.0, 0.0]]), base="planar")
    ctrl = kinstack.TaskPriority(robot, [task, T.BasePosition([0, 0, 0])])
    out = []
    for d in distances:
        eta = np.array([d, 0, 0, 0, 0, 0])
        ctrl.update(eta, np.zeros(1))
        out.append(int(ctrl.activations[0]))
        assert task.distance == pytest.approx(abs(d))
    return out


@pytest.mark.parametrize("one_row", [False, True])
def test_obstacle_case_table(one_row):
    task = T.Obstacle([0, 0, 0], radius=0.2, activation=0.5, deactivation=0.8, one_row=one_row)
    ds = [2.0, 0.6, 0.5, 0.4, 0.6, 0.79, 0.8, 0.7, 0.6, 0.51, 0.5]
    expected = [0, 0, 1, 1, 1, 1, 0, 0, 0, 0, 1]
    assert obstacle_states(task, ds) == expected


def test_obstacle_pushes_the_tip_radially_at_its_rate():
    robot = kinstack.Robot.from_dh(np.array([[0.0, 0.0, 0.0, 0.0]]), base="planar")
    for one_row in (False, True):
        task = T.Obstacle([1.0, 1.0, 0.0], radius=0.1, activation=0.5, deactivation=0.6, rate=0.3, one_row=one_row)
        ctrl = kinstack.TaskPriority(robot, [task, T.BasePosition([0.0, 0.0, 0.0])])
        eta = np.array([1.0 + 0.3, 1.0 + 0.3, 0, 0, 0, 0.7])
        zeta = ctrl.update(eta, np.zeros(1))
        J = robot.jacobian(eta, np.zeros(1))[:3]
        n = np.array([1.0, 1.0, 0.0]) / np.sqrt(2)
        if one_row:
            assert n @ J @ zeta == pytest.approx(0.3)
        else:
            np.testing.assert_allclose(J @ zeta, 0.3 * n, atol=1e-12)
