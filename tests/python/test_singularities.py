"""Near and at singular configurations the commands stay finite, and bounded with damping."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import kinstack
from conftest import URDF_ROBOTS, load
from kinstack import tasks as T


def task_jacobian(robot, q):
    """The Jacobian a goal task inverts: the full one for six joints or more, else the position rows."""
    J = robot.jacobian(np.zeros(6), q)
    return J if robot.n_joints >= 6 else J[:3]


def singular_configurations(robot, count=6):
    """Configurations where that Jacobian loses rank: combinations of the joints at 0, +-pi/2
    and pi (limits ignored: the controller must stay sane outside them too), ranked by the
    smallest singular value."""
    candidates = itertools.islice(itertools.product((0.0, np.pi / 2, -np.pi / 2, np.pi), repeat=robot.n_joints), 4000)
    scored = []
    for q in candidates:
        q = np.array(q)
        scored.append((np.linalg.svd(task_jacobian(robot, q), compute_uv=False)[-1], tuple(q)))
    scored.sort()
    return [refine(robot, np.array(q)) for _, q in scored[:count]]


def smallest_sv(robot, q):
    return np.linalg.svd(task_jacobian(robot, q), compute_uv=False)[-1]


def refine(robot, q, iterations=60):
    """Coordinate descent on the smallest singular value, onto the singular set nearby."""
    best, step = smallest_sv(robot, q), 0.2
    for _ in range(iterations):
        improved = False
        for j in range(len(q)):
            for sign in (1.0, -1.0):
                trial = q.copy()
                trial[j] += sign * step
                value = smallest_sv(robot, trial)
                if value < best:
                    q, best, improved = trial, value, True
        if not improved:
            step /= 2
    return q


@pytest.mark.parametrize("name", sorted(URDF_ROBOTS))
def test_commands_stay_finite_and_bounded_at_singularities(name):
    robot = load(name, "fixed")
    configs = singular_configurations(robot)
    assert np.linalg.svd(task_jacobian(robot, configs[0]), compute_uv=False)[-1] < 1e-6  # the sweep found one
    lam = 0.05
    for q in configs:
        T_tip = robot.ee_pose(np.zeros(6), q)
        goal = T_tip.copy()
        goal[:3, 3] += [0.3, -0.2, 0.25]  # a goal that asks for motion in the singular directions too
        for damping in (0.0, lam):
            for make in (lambda: [T.Pose(goal, 1.0)], lambda: [T.Position(goal[:3, 3], 1.0)],
                         lambda: [T.Position(goal[:3, 3], 1.0), T.Posture(np.zeros(robot.n_joints), 0.5)]):
                stack = make()
                ctrl = kinstack.TaskPriority(robot, stack, damping=damping)
                zeta = ctrl.update(np.zeros(6), q)
                assert np.isfinite(zeta).all()
                if damping > 0:
                    # Damped least squares: ||pinv_lambda|| <= 1 / (2 lambda) per level.
                    bound = sum(np.linalg.norm(t.desired_velocity) for t in stack) / (2 * lam) * len(stack)
                    assert np.linalg.norm(zeta) <= bound + 1e-9
    # Approaching the singularity along a random direction, with the goal in the direction the
    # arm is losing: the undamped command is capped by the tolerance (||zeta|| <= ||xdot|| / tol),
    # the damped one by 1 / (2 lambda).
    q_sing = configs[0]
    direction = np.random.default_rng(0).normal(size=robot.n_joints)
    norms = {0.0: [], lam: []}
    for eps in (1e-2, 1e-3, 1e-4):
        q = q_sing + eps * direction / np.linalg.norm(direction)
        u_lost = np.linalg.svd(robot.jacobian(np.zeros(6), q)[:3])[0][:, -1]
        goal = robot.ee_pose(np.zeros(6), q)[:3, 3] + 0.3 * u_lost
        for damping in norms:
            ctrl = kinstack.TaskPriority(robot, [T.Position(goal)], damping=damping)
            norms[damping].append(np.linalg.norm(ctrl.update(np.zeros(6), q)))
    assert all(np.isfinite(norms[0.0]))
    assert max(norms[0.0]) <= 0.3 / 1e-6
    assert max(norms[lam]) <= 0.3 / (2 * lam) + 1e-9
