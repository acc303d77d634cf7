"""kinstack.Batch: n copies of one stack in one call, each row bit for bit its own TaskPriority."""

from __future__ import annotations

import numpy as np
import pytest

import kinstack
from kinstack import scenario as S
from kinstack import tasks as T

from conftest import example_robot_urdf


def panda():
    """The Panda of example-robot-data on a fixed base: the chain to the flange, its 7 arm joints
    (the two finger joints are not on it)."""
    return kinstack.Robot.from_urdf(str(example_robot_urdf("panda_description/urdf/panda.urdf")), "panda_link8")


def panda_stack(robot, q0):
    """The benchmark's stack: joint limits, a pose and a posture."""
    limits = [T.JointLimit(j, 0.1, 0.2) for j in range(7)]
    goal = robot.ee_pose(np.zeros(6), q0)
    goal[:3, 3] += [0.1, -0.1, 0.05]
    return limits + [T.Pose(goal, gain=2.0), T.Posture(q0, gain=0.5)]


def random_states(robot, n, rng, spread=1.0):
    lo, hi = robot.joint_limits.T
    mid, half = (lo + hi) / 2, (hi - lo) / 2
    q = mid + spread * half * rng.uniform(-1, 1, size=(n, robot.n_joints))
    eta = np.zeros((n, 6))
    return eta, q


def rollout_single(robot, make_stack, eta, q, steps, dt, options=None, targets=None):
    """Each row with its own TaskPriority: the reference a batch row must equal bit for bit."""
    out = []
    for i in range(eta.shape[0]):
        stack = make_stack()
        if targets is not None:
            targets(stack, i)
        ctrl = kinstack.TaskPriority(robot, stack, **(options or {}))
        e, qi = eta[i].copy(), q[i].copy()
        zs, acts = [], []
        for _ in range(steps):
            z = ctrl.update(e, qi).copy()
            zs.append(z)
            acts.append(ctrl.activations.copy())
            e, qi = robot.integrate(e, qi, z, dt)
        out.append((np.array(zs), np.array(acts)))
    return out


def rollout_batch(batch, eta, q, steps, dt):
    zs, acts, statuses = [], [], []
    for _ in range(steps):
        z = batch.update(eta, q)
        zs.append(z.copy())
        acts.append(batch.activations)
        statuses.append(batch.status)
        eta, q = batch.integrate(eta, q, z, dt)
    return np.array(zs), np.array(acts), np.array(statuses)


@pytest.mark.parametrize("threads", [1, 2, 3])
def test_every_row_is_its_own_controller_bit_for_bit_whatever_the_thread_count(threads):
    robot = panda()
    rng = np.random.default_rng(7)
    q0 = np.array([0, -0.5, 0, -2.0, 0, 1.6, 0.8])
    n, steps, dt = 37, 25, 0.05
    eta, q = random_states(robot, n, rng, spread=0.97)  # near the limits: the set tasks come into play
    batch = kinstack.Batch(robot, panda_stack(robot, q0), n, threads=threads, damping=1e-3, max_velocity=2.0)
    assert batch.threads == threads and batch.n == n and batch.dof == 7
    zb, ab, sb = rollout_batch(batch, eta, q, steps, dt)
    ref = rollout_single(robot, lambda: panda_stack(robot, q0), eta, q, steps, dt, dict(damping=1e-3, max_velocity=2.0))
    for i, (z, a) in enumerate(ref):
        np.testing.assert_array_equal(zb[:, i], z, err_msg=f"row {i}")
        np.testing.assert_array_equal(ab[:, i], a, err_msg=f"row {i}")
    # Not vacuous: joint limits were active in many rows, and the rows moved.
    assert np.count_nonzero(ab[:, :, :7]) > n
    assert np.abs(zb).max() > 0.1 and (sb >= 0).all()


def test_the_uvms_intervention_stack_batched_equals_its_controllers():
    sc = S.load("uvms_intervention")
    n, steps, dt = 8, 40, 1.0 / sc.control_rate
    rng = np.random.default_rng(3)
    eta = np.tile(sc.eta0, (n, 1)) + rng.normal(0, 0.05, size=(n, 6))
    q = np.tile(sc.q0, (n, 1)) + rng.normal(0, 0.1, size=(n, sc.robot.n_joints))
    batch = sc.batch(n, threads=2)
    zb, ab, _ = rollout_batch(batch, eta, q, steps, dt)
    for i in range(n):
        fresh = S.load("uvms_intervention")  # its own controller, with the file's options
        e, qi = eta[i].copy(), q[i].copy()
        for k in range(steps):
            z = fresh.controller.update(e, qi)
            np.testing.assert_array_equal(zb[k, i], z, err_msg=f"row {i}, step {k}")
            np.testing.assert_array_equal(ab[k, i], fresh.controller.activations)
            e, qi = fresh.robot.integrate(e, qi, z, dt)
    assert len(sc.tasks) >= 5 and ab.shape == (steps, n, len(sc.tasks))
    # The set tasks of the stack are in play (not a stack of equality tasks alone).
    kinds = [t.kind for t in sc.tasks]
    assert "set" in kinds


def test_the_hierarchical_qp_batched_equals_its_controllers():
    # solver="hqp" in every copy (the scenario's options), each row its own controller's command
    # bit for bit, the warm start included (the same sequence of states).
    overrides = {"controller.solver": "hqp", "controller.max_acceleration": 3.0}
    sc = S.load("uvms_intervention", overrides)
    n, steps, dt = 4, 40, 1.0 / sc.control_rate
    rng = np.random.default_rng(4)
    eta = np.tile(sc.eta0, (n, 1)) + rng.normal(0, 0.05, size=(n, 6))
    q = np.tile(sc.q0, (n, 1)) + rng.normal(0, 0.1, size=(n, sc.robot.n_joints))
    batch = sc.batch(n, threads=2)
    zb, _, _ = rollout_batch(batch, eta, q, steps, dt)
    held = 0
    for i in range(n):
        fresh = S.load("uvms_intervention", overrides)
        assert fresh.controller.solver == "hqp"
        e, qi = eta[i].copy(), q[i].copy()
        previous = np.zeros(sc.robot.dof)
        for k in range(steps):
            z = fresh.controller.update(e, qi)
            np.testing.assert_array_equal(zb[k, i], z, err_msg=f"row {i}, step {k}")
            assert np.max(np.abs(z - previous)) <= 3.0 * dt + 1e-12  # the scenario's max_acceleration
            assert np.max(np.abs(z)) <= 0.3 + 1e-12  # its max_velocity, hard
            previous = z.copy()
            held += sum(r.active_inequalities for r in fresh.controller.report())
            e, qi = fresh.robot.integrate(e, qi, z, dt)
    assert held > 0


def test_max_acceleration_in_a_scenario_needs_the_hqp():
    with pytest.raises(S.ScenarioError, match="controller.max_acceleration"):
        S.load("joint_limits", {"controller.max_acceleration": 1.0})
    with pytest.raises(S.ScenarioError, match="controller.solver"):
        S.load("joint_limits", {"controller.solver": "qp"})


def test_a_nan_row_fails_alone_and_the_others_are_untouched():
    robot = panda()
    q0 = np.array([0, -0.5, 0, -2.0, 0, 1.6, 0.8])
    n = 20
    eta, q = random_states(robot, n, np.random.default_rng(1), spread=0.5)
    clean = kinstack.Batch(robot, panda_stack(robot, q0), n).update(eta, q)
    q_bad = q.copy()
    q_bad[5, 3] = np.nan
    batch = kinstack.Batch(robot, panda_stack(robot, q0), n)
    z = batch.update(eta, q_bad)
    assert batch.status[5] < 0 and kinstack.Batch.STATUS[int(batch.status[5])] == "invalid_input"
    np.testing.assert_array_equal(z[5], 0.0)
    others = np.arange(n) != 5
    np.testing.assert_array_equal(z[others], clean[others])
    assert (batch.status[others] >= 0).all()
    # integrate passes the failed row through unchanged and moves the others.
    e2, q2 = batch.integrate(eta, q_bad, z, 0.1)
    np.testing.assert_array_equal(q2[5], q_bad[5])
    for i in np.flatnonzero(others)[:4]:
        e_ref, q_ref = robot.integrate(eta[i], q[i], z[i], 0.1)
        np.testing.assert_array_equal(q2[i], q_ref)
        np.testing.assert_array_equal(e2[i], e_ref)


def test_targets_from_arrays_equal_setting_each_controllers_task():
    robot = kinstack.load_robot("girona500_arm")
    n = 9
    rng = np.random.default_rng(5)
    q0 = np.array([0.0, 0.4, 0.3, 0.0])
    eta = rng.normal(0, 0.2, size=(n, 6))
    q = np.tile(q0, (n, 1))

    def stack():
        return [T.Obstacle([5, 5, 5], 0.3, 0.5, 0.6), T.Pose(np.eye(4)), T.Posture(q0), T.BaseHeading(0.0)]

    poses = np.tile(np.eye(4), (n, 1, 1))
    for i in range(n):
        c, s = np.cos(0.3 * i), np.sin(0.3 * i)
        poses[i, :3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
        poses[i, :3, 3] = [1.0 + 0.1 * i, 0.2, 1.5]
    centres = rng.normal(0, 1, size=(n, 3))
    postures = q0 + rng.normal(0, 0.1, size=(n, 4))
    headings = rng.uniform(-3, 3, size=n)
    batch = kinstack.Batch(robot, stack(), n)
    batch.set_targets(0, centres)
    batch.set_targets(batch.tasks[1], poses)
    batch.set_targets(2, postures)
    batch.set_targets(3, headings)
    z = batch.update(eta, q)
    for i in range(n):
        s = stack()
        s[0].center, s[1].target, s[2].target, s[3].target = centres[i], poses[i], postures[i], headings[i]
        np.testing.assert_array_equal(z[i], kinstack.TaskPriority(robot, s).update(eta[i], q[i]))
    assert len({tuple(r) for r in np.round(z, 9)}) == n  # the rows differ: each copy got its own target


def test_a_bad_row_of_targets_is_named_and_changes_no_copy():
    robot = kinstack.load_robot("girona500_arm")
    n = 6
    batch = kinstack.Batch(robot, [T.Pose(np.eye(4)), T.Position([1, 0, 1])], n)
    eta, q = np.zeros((n, 6)), np.tile([0.0, 0.4, 0.3, 0.0], (n, 1))
    before = batch.update(eta, q).copy()
    poses = np.tile(np.eye(4), (n, 1, 1))
    poses[:, 0, 3] = 2.0
    poses[4, :3, :3] *= 2.0  # not a rotation
    with pytest.raises(kinstack.InvalidArgumentError, match=r"task 'pose', row 4"):
        batch.set_targets(0, poses)
    points = np.ones((n, 3))
    points[2, 1] = np.inf
    with pytest.raises(kinstack.NonFiniteError, match=r"row 2"):
        batch.set_targets(1, points)
    np.testing.assert_array_equal(batch.update(eta, q), before)  # no copy changed
    with pytest.raises(kinstack.ShapeError, match=r"expected shape \(6, 4, 4\), received \(6, 16\)"):
        batch.set_targets(0, poses.reshape(n, 16))
    with pytest.raises(kinstack.ShapeError, match=r"expected shape \(6, 3\), received \(5, 3\)"):
        batch.set_targets(1, points[:5])
    with pytest.raises(kinstack.InvalidArgumentError, match="out of range"):
        batch.set_targets(2, points)


def test_shapes_that_do_not_match_are_named():
    robot = kinstack.load_robot("girona500_arm")
    batch = kinstack.Batch(robot, [T.Position([1, 0, 1])], 4)
    eta, q = np.zeros((4, 6)), np.zeros((4, 4))
    with pytest.raises(kinstack.ShapeError, match=r"Batch.update eta: expected shape \(4, 6\), received \(4, 5\)"):
        batch.update(np.zeros((4, 5)), q)
    with pytest.raises(kinstack.ShapeError, match=r"Batch.update q: expected shape \(4, 4\), received \(3, 4\)"):
        batch.update(eta, np.zeros((3, 4)))
    with pytest.raises(kinstack.ShapeError, match=r"Batch.update q: expected shape \(4, 4\), received \(16,\)"):
        batch.update(eta, np.zeros(16))
    with pytest.raises(kinstack.ShapeError, match=r"Batch.update out"):
        batch.update(eta, q, out=np.zeros((4, 7)))
    with pytest.raises(kinstack.InvalidArgumentError, match="writeable C-contiguous"):
        batch.update(eta, q, out=np.zeros((8, 8))[::2])
    with pytest.raises(kinstack.ShapeError, match=r"Batch.integrate zeta"):
        batch.integrate(eta, q, np.zeros((4, 9)), 0.1)
    with pytest.raises(kinstack.InvalidArgumentError, match="dt must be finite"):
        batch.integrate(eta, q, np.zeros((4, 8)), -1.0)
    with pytest.raises(kinstack.ShapeError, match=r"mask"):
        batch.reset(np.ones(3, dtype=bool))
    with pytest.raises(kinstack.InvalidArgumentError, match="must be >= 1"):
        kinstack.Batch(robot, [T.Position([1, 0, 1])], 0)
    with pytest.raises(kinstack.InvalidArgumentError, match="threads must be an integer"):
        kinstack.Batch(robot, [T.Position([1, 0, 1])], 4, threads=0)
    out = np.empty((4, 8))
    assert batch.update(eta, q, out=out) is out  # written in place


def test_the_given_tasks_are_left_free_and_a_python_task_is_refused():
    robot = kinstack.load_robot("girona500_arm")
    pos = T.Position([1, 0, 1])
    kinstack.Batch(robot, [pos], 3)
    kinstack.TaskPriority(robot, [pos]).update(np.zeros(6), np.zeros(4))  # pos is still free

    class Custom(T.Task):
        def __init__(self):
            super().__init__(dim=1, name="custom")

        def compute(self, state):
            return np.zeros((1, 8)), np.zeros(1), 1.0

    with pytest.raises(kinstack.InvalidArgumentError, match="'custom' cannot be copied"):
        kinstack.Batch(robot, [pos, Custom()], 3)


def test_reset_with_a_mask_clears_only_those_copies():
    robot = kinstack.load_robot("girona500_arm")
    n = 4
    lo, hi = robot.joint_limits.T
    stack = [T.JointLimit(1, 0.2, 0.4), T.JointPosition(1, float(hi[1]) + 1.0, gain=1.0)]
    batch = kinstack.Batch(robot, stack, n, threads=2)
    eta = np.zeros((n, 6))
    q = np.tile([0.0, float(hi[1]) - 0.1, 0.3, 0.0], (n, 1))
    batch.update(eta, q)
    assert (batch.activations[:, 0] == -1).all()
    q_mid = np.tile([0.0, float(hi[1]) - 0.3, 0.3, 0.0], (n, 1))  # inside the band: hysteresis holds
    batch.update(eta, q_mid)
    assert (batch.activations[:, 0] == -1).all()
    batch.reset(np.array([True, False, True, False]))
    batch.update(eta, q_mid)
    np.testing.assert_array_equal(batch.activations[:, 0], [0, -1, 0, -1])
    assert batch.controller(1).activations[0] == -1 and batch.controller(0).activations[0] == 0


def test_errors_are_each_copys_task_error():
    robot = panda()
    q0 = np.array([0, -0.5, 0, -2.0, 0, 1.6, 0.8])
    n = 12
    eta, q = random_states(robot, n, np.random.default_rng(4), spread=0.6)
    batch = kinstack.Batch(robot, panda_stack(robot, q0), n, threads=2)
    batch.update(eta, q)
    pose = batch.errors(7)
    assert pose.shape == (n, 6)
    np.testing.assert_array_equal(batch.errors(batch.tasks[7]), pose)
    limits = batch.errors(0)
    assert limits.shape == (n, 1)
    for i in range(n):
        np.testing.assert_array_equal(pose[i], batch.controller(i).tasks[7].error)
        # Independently: the pose error's position part is the goal minus the flange position.
        goal = batch.tasks[7].target
        np.testing.assert_allclose(pose[i, :3], goal[:3, 3] - robot.ee_pose(eta[i], q[i])[:3, 3], atol=1e-12)
    assert len({round(float(np.linalg.norm(p)), 9) for p in pose}) == n
    with pytest.raises(kinstack.InvalidArgumentError, match="out of range"):
        batch.errors(9)


def test_the_batch_reach_example_reaches_its_targets_within_the_joint_limits():
    """examples/batch_reach.py, small: most targets reached, the joint limits in play and held."""
    import re
    import subprocess
    import sys
    from pathlib import Path

    example = Path(__file__).resolve().parents[2] / "examples" / "batch_reach.py"
    example_robot_urdf("panda_description/urdf/panda.urdf")  # fails in CI if missing
    out = subprocess.run([sys.executable, str(example), "--robots", "96", "--seconds", "8", "--threads", "2"],
                         capture_output=True, text=True, timeout=300, check=True).stdout
    reached, late = map(int, re.search(r"targets: (\d+) reached, (\d+) not", out).groups())
    assert reached >= 96 and reached / (reached + late) >= 0.9, out
    assert float(re.search(r"violation: ([0-9.e+-]+) rad", out).group(1)) <= 1e-9, out
    assert int(re.search(r"in play: in (\d+) of", out).group(1)) > 0, out
    assert float(re.search(r"solves per second: ([0-9,]+)", out).group(1).replace(",", "")) > 0
