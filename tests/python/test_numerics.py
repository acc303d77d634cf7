"""Numerics at any conditioning: the solver against a truncated SVD of Jbar written
out in numpy, strict priority under damping, every task's Jacobian against finite differences
of its own sigma, and every equality task run closed loop."""

from __future__ import annotations

import math

import numpy as np
import pytest

import kinstack
from conftest import load, rate, rpy_matrix
from sim_helpers import integrate

from lecture import TOL, lecture_recursion, truncated_pinv


def matrix_with_singular_values(rng, m, n, s):
    U, _ = np.linalg.qr(rng.normal(size=(m, m)))
    V, _ = np.linalg.qr(rng.normal(size=(n, n)))
    return U[:, : len(s)] @ np.diag(s) @ V[:, : len(s)].T


def designed_singular_values(rng, r, norm, cond, tol):
    """r singular values: the largest `norm`, the others log-uniform down to norm / cond, and in
    30 % of the draws one of them placed just outside tol (1 +- 1e-6), within 1 % of it on either
    side. The others keep 10 % away from tol: two singular values closer than that straddling the
    truncation make the split itself ill-posed (any SVD's kept subspace then moves by
    eps ||J|| / gap), whatever the algorithm."""
    s = np.exp(rng.uniform(np.log(norm / cond), np.log(norm), r))
    s[0] = norm
    near = (s > 0.9 * tol) & (s < 1.1 * tol)
    s[near] *= np.where(s[near] > tol, 1.25, 0.8)
    if r > 1 and rng.random() < 0.3:
        s[int(rng.integers(1, r))] = tol * (1.0 + rng.choice([-1.0, 1.0]) * rng.uniform(2e-6, 1e-2))
    return np.sort(s)[::-1]


def relative_error(z, ref):
    return np.linalg.norm(z - ref) / max(np.linalg.norm(ref), 1e-300)


@pytest.mark.parametrize("damping", [0.0, 1e-3])
def test_one_level_equals_the_truncated_svd_at_any_scale_and_conditioning(rng, damping):
    worst = 0.0
    for trial in range(600):
        m = int(rng.integers(1, 13))
        n = int(rng.integers(max(m - 2, 1), 15))
        r = int(rng.integers(1, min(m, n) + 1))
        norm = 10.0 ** rng.uniform(-3, 3)
        cond = 10.0 ** rng.uniform(0, 12)
        s = designed_singular_values(rng, r, norm, cond, TOL)
        J = matrix_with_singular_values(rng, m, n, s)
        xdot = rng.normal(size=m) * norm
        z = kinstack.solve([(J, xdot, 1.0)], damping=damping)
        ref = truncated_pinv(J, TOL, damping) @ xdot
        err = relative_error(z, ref)
        worst = max(worst, err)
        assert err < 1e-6, (trial, m, n, s, err)
    assert worst > 0.0  # the comparison was not vacuous


def test_stacks_of_ill_conditioned_levels_equal_the_recursion_with_truncated_svds(rng):
    for trial in range(300):
        n = int(rng.integers(4, 13))
        tasks = []
        for _ in range(int(rng.integers(2, 5))):
            m = int(rng.integers(1, 9))
            r = int(rng.integers(1, min(m, n) + 1))
            s = designed_singular_values(rng, r, 10.0 ** rng.uniform(-1, 2), 10.0 ** rng.uniform(0, 6), TOL)
            tasks.append((matrix_with_singular_values(rng, m, n, s), rng.normal(size=m), 1.0))
        z = kinstack.solve(tasks)
        ref = lecture_recursion(tasks, n)
        assert relative_error(z, ref) < 1e-6, trial


def test_levels_with_more_rows_than_directions_left_equal_the_truncated_svd_recursion(rng):
    # Joint selections and general rows above use most directions; the last level has more rows
    # than are left (the solver then works in the complement of the directions used), at any
    # scale and conditioning.
    for trial in range(400):
        n = int(rng.integers(5, 13))
        left = int(rng.integers(1, min(n - 1, 7)))
        used = n - left
        selections = int(rng.integers(0, used + 1))
        tasks = []
        for c in rng.permutation(n)[:selections]:
            row = np.zeros((1, n))
            row[0, c] = 1.0
            tasks.append((row, rng.normal(size=1), 1.0))
        if used > selections:
            tasks.append((rng.normal(size=(used - selections, n)), rng.normal(size=used - selections), 1.0))
        m = int(rng.integers(left + 1, 9))
        r = int(rng.integers(1, min(m, n) + 1))
        norm = 10.0 ** rng.uniform(-3, 3)
        s = designed_singular_values(rng, r, norm, 10.0 ** rng.uniform(0, 12), TOL)
        tasks.append((matrix_with_singular_values(rng, m, n, s), rng.normal(size=m) * norm, 1.0))
        for damping in (0.0, 1e-3):
            z = kinstack.solve(tasks, damping=damping)
            ref = lecture_recursion(tasks, n, damping=damping)
            assert relative_error(z, ref) < 1e-6, (trial, damping)


def test_exactly_rank_deficient_scaled_jacobians_give_the_least_squares_residual(rng):
    # J = scale * A (3x2) B (2x7): rank 2 whatever the scale; the residual must be the SVD's.
    for scale in (1.0, 30.0, 1000.0):
        for _ in range(100):
            J = scale * rng.normal(size=(3, 2)) @ rng.normal(size=(2, 7))
            xdot = rng.normal(size=3)
            z = kinstack.solve([(J, xdot, 1.0)])
            best = np.linalg.norm(J @ truncated_pinv(J) @ xdot - xdot)
            assert np.linalg.norm(J @ z - xdot) <= best * (1 + 1e-9) + 1e-12
            assert relative_error(z, truncated_pinv(J) @ xdot) < 1e-6


@pytest.mark.parametrize("tolerance", [1e-8, 1e-10, 1e-12])
def test_a_singular_arm_on_a_tilted_base_is_rank_deficient_at_small_tolerances(rng, tolerance):
    dh = np.array([[0, 0, 0.5, 0], [0, 0, 0.4, 0], [0, 0, 0.3, 0]], dtype=float)
    robot = kinstack.Robot.from_dh(dh, base="fixed")
    J = robot.jacobian(np.array([0, 0, 0, 0.3, 0.2, 0.1]), np.zeros(3))
    assert np.linalg.svd(J, compute_uv=False)[2] < 1e-15  # singular at q = 0
    for _ in range(20):
        xdot = rng.normal(size=6)
        z = kinstack.solve([(J, xdot, 1.0)], tolerance=tolerance)
        np.testing.assert_allclose(z, truncated_pinv(J, tolerance) @ xdot, rtol=1e-9, atol=1e-12)
        assert np.linalg.norm(J @ z - xdot) <= np.linalg.norm(xdot)  # never worse than zero


# --- strict priority under damping -------------------------------------------------------


def test_tasks_below_a_stack_that_uses_every_dof_change_nothing_damped_or_not(rng):
    checked = 0
    for trial in range(300):
        n = int(rng.integers(3, 11))
        damping = float(rng.choice([0.0, 1e-4, 1e-3, 0.05]))
        # Upper levels that use all n DOF, some of them nearly singular (singular values
        # down to 10 tolerances) or rank deficient.
        upper, used = [], 0
        while used < n:
            m = int(rng.integers(1, n - used + 2))
            r = min(m, n - used) if rng.random() < 0.7 else max(1, min(m, n - used) - 1)
            s = designed_singular_values(rng, r, 10.0 ** rng.uniform(-1, 1), 10.0 ** rng.uniform(0, 5), 10 * TOL)
            upper.append((matrix_with_singular_values(rng, m, n, s), rng.normal(size=m), 1.0))
            used += r
        lower = [(rng.normal(size=(k, n)) * 10.0 ** rng.uniform(-2, 2), rng.normal(size=k), 1.0) for k in (1, 3, 6)]
        base = kinstack.solve(upper, damping=damping)
        if np.linalg.matrix_rank(np.vstack([J for J, _, _ in upper]), tol=TOL) < n:
            continue  # the upper levels did not use every DOF after all
        checked += 1
        for extra in range(1, 4):
            z = kinstack.solve(upper + lower[:extra], damping=damping)
            assert relative_error(z, base) < 1e-9, (trial, damping, extra)
    assert checked > 150  # most draws did use every DOF


def level_conditioning(tasks, n, tol=TOL) -> float:
    """The largest condition number (largest over smallest kept singular value) of the levels'
    J_i P_(i-1) along the lecture's recursion."""
    P, worst = np.eye(n), 1.0
    for J, _, a in tasks:
        if a == 0:
            continue
        Jbar = J @ P
        s = np.linalg.svd(Jbar, compute_uv=False)
        kept = s[s > tol]
        if kept.size:
            worst = max(worst, kept[0] / kept[-1])
        P = P - truncated_pinv(Jbar, tol) @ Jbar
    return worst


def test_arm7_near_a_singular_pose_meets_the_lecture_within_its_conditioning():
    # A pose 1e-4 rad from a singularity: the pose level's J P has condition 1.6e5 and the
    # undamped command is 7.7e7 rad/s. Two correct implementations of the recursion then differ
    # by rounding amplified by the conditioning: the forward error of a least-squares solution
    # grows as eps * kappa^2 (Golub & Van Loan, Matrix Computations, 5.3.8), so the command is
    # compared to the numpy recursion within 10 eps kappa^2 (5.4e-5 here, measured 1.7e-6 with
    # OpenBLAS's Haswell, Zen, Sandybridge and Prescott kernels) instead of a fixed 1e-6 that one
    # CPU's BLAS met and another's did not. What does not depend on rounding is asserted exactly:
    # the ranks, and strict priority (a third level finds no DOF left and changes nothing).
    robot = load("arm7")
    q = np.array([1.570871, -0.000107, 1.570891, 5.7e-05, -0.000159, 0.000154, 0.000229])
    eta = np.zeros(6)
    goal = robot.ee_pose(eta, q).copy()
    goal[0, 3] += 0.05
    eps = np.finfo(float).eps
    for damping in (0.0, 1e-3):
        two = [kinstack.tasks.Pose(goal, 1.0), kinstack.tasks.JointPosition(0, 0.3, 1.0)]
        ctrl = kinstack.TaskPriority(robot, two, damping=damping)
        zeta = ctrl.update(eta, q).copy()
        levels = [(t.jacobian, t.desired_velocity, 1.0) for t in two]
        kappa = level_conditioning(levels, robot.dof)
        bound = 10 * eps * kappa**2
        assert 1e5 < kappa and bound < 1e-4  # the pose is ill-conditioned, and the bound still says something
        assert relative_error(zeta, lecture_recursion(levels, robot.dof, damping=damping)) < bound
        assert [r.rank for r in ctrl.report()] == [6, 1]
        three = [kinstack.tasks.Pose(goal, 1.0), kinstack.tasks.JointPosition(0, 0.3, 1.0),
                 kinstack.tasks.Posture(np.full(7, 0.4), 1.0)]
        ctrl3 = kinstack.TaskPriority(robot, three, damping=damping)
        assert relative_error(ctrl3.update(eta, q), zeta) < 1e-9
        assert [r.rank for r in ctrl3.report()] == [6, 1, 0]


def test_strict_priority_on_singular_robot_poses(rng):
    # Random stacks on the shipped robots at configurations where the tip Jacobian is singular
    # (every joint at 0 or pi/2): levels that use every DOF are not disturbed by lower levels.
    for name in ("arm7", "planar3", "girona500_arm"):
        robot = load(name, base="planar")
        for trial in range(30):
            q = rng.choice([0.0, math.pi / 2], size=robot.n_joints) + rng.normal(scale=1e-4, size=robot.n_joints)
            eta = np.concatenate([rng.normal(size=3), [0, 0], rng.normal(size=1)])
            goal = robot.ee_pose(eta, q).copy()
            goal[:3, 3] += rng.normal(scale=0.05, size=3)
            damping = float(rng.choice([0.0, 1e-3]))
            upper = [kinstack.tasks.Pose(goal, 1.0), kinstack.tasks.Posture(np.zeros(robot.n_joints), 1.0)]
            for j in range(robot.n_joints):
                upper.append(kinstack.tasks.JointPosition(j, 0.1, 1.0))
            base = kinstack.TaskPriority(robot, upper, damping=damping).update(eta, q).copy()
            lower = [kinstack.tasks.BaseHeading(0.3, 1.0), kinstack.tasks.Position(goal[:3, 3] + 0.2, 1.0)]
            full = kinstack.TaskPriority(robot, upper + lower, damping=damping).update(eta, q)
            assert relative_error(full, base) < 1e-9, (name, trial)


# --- every task's Jacobian against finite differences of its own sigma ----------------------


def task_catalogue(robot, eta, q):
    """(task, sigma(eta, q)) for every built-in task kind."""
    T = robot.ee_pose(eta, q)
    tip = lambda e, qq: robot.ee_pose(e, qq)[:3, 3]  # noqa: E731
    center = T[:3, 3] + np.array([0.2, -0.1, 0.15])
    items = [
        (kinstack.tasks.Position(T[:3, 3] + 0.1, 1.0), tip),
        (kinstack.tasks.Orientation(np.eye(3), 1.0), lambda e, qq: robot.ee_pose(e, qq)[:3, :3]),
        (kinstack.tasks.Pose(np.eye(4), 1.0), lambda e, qq: (robot.ee_pose(e, qq)[:3, 3], robot.ee_pose(e, qq)[:3, :3])),
        (kinstack.tasks.Obstacle(center, 0.05, 0.3, 0.4), tip),
        (kinstack.tasks.Obstacle(center, 0.05, 0.3, 0.4, one_row=True), lambda e, qq: np.linalg.norm(tip(e, qq) - center)),
    ]
    if robot.n_joints:
        j = robot.n_joints - 1
        items += [
            (kinstack.tasks.JointPosition(j, 0.0, 1.0), lambda e, qq: qq[j]),
            (kinstack.tasks.Posture(np.zeros(robot.n_joints), 1.0), lambda e, qq: qq),
            (kinstack.tasks.JointLimit(j, 0.05, 0.1, lower=-4.0, upper=4.0), lambda e, qq: qq[j]),
        ]
    if any(a in robot.base_axes for a in "xyz"):
        items.append((kinstack.tasks.BasePosition(np.zeros(3), 1.0), lambda e, qq: e[:3]))
    if "yaw" in robot.base_axes:
        items.append((kinstack.tasks.BaseHeading(0.0, 1.0), lambda e, qq: e[5]))
    return items


@pytest.mark.parametrize("name", ["girona500_arm", "arm7", "planar3"])
@pytest.mark.parametrize("base", ["fixed", "planar", "girona500", "floating"])
def test_every_task_jacobian_is_the_rate_of_its_sigma(rng, name, base):
    robot = load(name, base=base)
    for _ in range(5):
        eta = np.concatenate([rng.uniform(-1, 1, 3), rng.uniform(-0.4, 0.4, 2), rng.uniform(-3, 3, 1)])
        q = rng.uniform(-1.0, 1.0, robot.n_joints)
        for task, sigma in task_catalogue(robot, eta, q):
            kinstack.TaskPriority(robot, [task]).update(eta, q)
            for _ in range(3):
                zeta = rng.normal(size=robot.dof)
                expected = rate(robot, sigma, eta, q, zeta)
                got = task.jacobian @ zeta
                assert np.allclose(got, expected, atol=1e-6 * (1 + np.abs(expected).max())), (task.name, got, expected)


# --- every equality task closed loop --------------------------------------------------------


def closed_loop(robot, tasks, eta, q, steps=400, dt=0.02):
    ctrl = kinstack.TaskPriority(robot, tasks)
    for _ in range(steps):
        zeta = ctrl.update(eta, q)
        eta, q = integrate(robot, eta, q, zeta, dt)
    ctrl.update(eta, q)
    return [np.linalg.norm(t.error) for t in tasks]


@pytest.mark.parametrize(
    "make",
    [
        lambda T, n: kinstack.tasks.Position(T[:3, 3] + [0.15, -0.1, 0.1], 2.0),
        lambda T, n: kinstack.tasks.Orientation(T[:3, :3] @ rpy_matrix(0.3, -0.2, 0.4), 2.0),
        lambda T, n: kinstack.tasks.Pose(
            np.block([[T[:3, :3] @ rpy_matrix(0.2, 0.1, -0.3), (T[:3, 3] + [0.1, 0.1, -0.05])[:, None]], [np.zeros((1, 3)), np.ones((1, 1))]]), 2.0
        ),
        lambda T, n: kinstack.tasks.JointPosition(1, 0.7, 2.0),
        lambda T, n: kinstack.tasks.Posture(np.linspace(-0.5, 0.5, n), 2.0),
        lambda T, n: kinstack.tasks.BasePosition([0.5, -0.4, 0.3], 2.0),
        lambda T, n: kinstack.tasks.BaseHeading(1.0, 2.0),
    ],
    ids=["position", "orientation", "pose", "joint_position", "posture", "base_position", "base_heading"],
)
def test_every_equality_task_converges_closed_loop(make):
    robot = load("arm7", base="floating")
    eta = np.array([0.1, 0.2, 0.3, 0.1, -0.1, 0.2])
    q = np.array([0.1, 0.5, -0.2, -1.2, 0.3, 0.8, 0.1])
    task = make(robot.ee_pose(eta, q), robot.n_joints)
    kinstack.TaskPriority(robot, [task]).update(eta, q)
    initial = np.linalg.norm(task.error)
    assert initial > 0.05
    (final,) = closed_loop(robot, [task], eta, q)
    assert final < 1e-4 * initial, (task.name, initial, final)


# --- no silent zeros ------------------------------------------------------------------------


def scripted_task(kind, activation, dim=1, scale=1.0, xdot=0.1):
    class Scripted(kinstack.tasks.Task):
        def __init__(self):
            super().__init__(dim=dim, name="scripted", kind=kind)

        def compute(self, state):
            return scale * state.J_world_tip[:dim], np.full(dim, xdot), activation

    return Scripted()


Q7 = np.array([0.1, 0.5, -0.2, -1.2, 0.3, 0.8, 0.1])


@pytest.mark.parametrize("method", ["update", "update_arm_only"])
@pytest.mark.parametrize(
    "make, error, match",
    [
        (lambda: [scripted_task("equality", float("nan"))], kinstack.NonFiniteError, r"'scripted'\) returned a non-finite activation"),
        (lambda: [scripted_task("set", float("inf"))], kinstack.NonFiniteError, "non-finite activation"),
        (lambda: [scripted_task("set", 1.0 + 1e-15)], kinstack.InvalidArgumentError, r"returned activation 1.0000000000000011; a set task"),
        (lambda: [scripted_task("set", -1.5)], kinstack.InvalidArgumentError, "returned activation -1.5"),
        (
            lambda: [scripted_task("equality", 1.0, dim=3, scale=1e-5, xdot=1e305), kinstack.tasks.Posture(np.zeros(7))],
            kinstack.NonFiniteError,
            r"overflowed \(is not finite\) at task 0 \('scripted'\)",
        ),
        (lambda: [scripted_task("equality", "x")], kinstack.InvalidArgumentError, "activation must be a real number, received an object of type str"),
        (lambda: [scripted_task("equality", None)], kinstack.InvalidArgumentError, "type NoneType"),
        (lambda: [scripted_task("equality", np.ones(2))], kinstack.InvalidArgumentError, "type numpy.ndarray"),
    ],
)
@pytest.mark.parametrize("switching", ["discrete", "continuous"])
def test_every_failure_of_a_throwing_update_raises_naming_the_task(make, error, match, method, switching):
    robot = load("arm7", base="planar")
    ctrl = kinstack.TaskPriority(robot, make(), switching=switching)
    with pytest.raises(error, match=match):
        getattr(ctrl, method)(np.zeros(6), Q7)


def test_numpy_scalar_activations_are_accepted():
    robot = load("arm7")
    for a in (np.float32(0.5), np.int64(1), np.array(1.0), 1):
        z = kinstack.TaskPriority(robot, [scripted_task("equality", a)]).update(np.zeros(6), Q7)
        assert np.all(np.isfinite(z)) and np.linalg.norm(z) > 0


# --- the conflict report --------------------------------------------------------------------


def test_conflict_report_says_what_each_level_asked_for_and_got(rng):
    robot = load("arm7")
    T = robot.ee_pose(np.zeros(6), Q7)
    stack = [
        kinstack.tasks.Position(T[:3, 3] + [0.1, 0.0, 0.0], 1.0),
        kinstack.tasks.Obstacle([5.0, 5.0, 5.0], 0.1, 0.2, 0.3),  # far away: inactive
        kinstack.tasks.Orientation(np.eye(3), 1.0),
        kinstack.tasks.Posture(np.zeros(7), 1.0),
    ]
    ctrl = kinstack.TaskPriority(robot, stack)
    zeta = ctrl.update(np.zeros(6), Q7)
    report = ctrl.report()
    assert [r.name for r in report] == [t.name for t in stack]
    assert [r.active for r in report] == [True, False, True, True]
    # ranks against the recursion written out with SVDs
    P = np.eye(7)
    first_deficient = None
    for i, (t, r) in enumerate(zip(stack, report)):
        if not r.active:
            assert r.method == "skipped" and r.rank == 0 and r.residual == 0.0
            assert not r.achieved.any() and not r.requested.any()
            continue
        np.testing.assert_allclose(r.achieved, t.jacobian @ zeta, atol=1e-12)
        Jbar = t.jacobian @ P
        s = np.linalg.svd(Jbar, compute_uv=False)
        assert r.rank == int(np.sum(s > TOL)) and r.rows == t.dim
        assert r.min_singular_value <= s[r.rank - 1] * (1 + 1e-9) if r.rank else r.min_singular_value == 0
        np.testing.assert_allclose(r.requested, t.desired_velocity, atol=1e-15)
        assert r.residual == pytest.approx(np.linalg.norm(r.requested - r.achieved), abs=1e-12)
        assert r.method in ("cholesky", "eigen", "svd")
        if first_deficient is None and r.rank < r.rows:
            first_deficient = i
        P = P - truncated_pinv(Jbar) @ Jbar
    assert report[0].residual < 1e-12  # the top level gets what it asks for
    assert report[3].residual > 0.1  # the configuration task has one DOF left for 7 rows
    assert ctrl.first_rank_deficient == first_deficient == 3
    assert ctrl.status == "rank_deficient"
    assert "task 3 ('posture'), rank 1 of 7 rows" in ctrl.status_detail
    assert "LevelReport('position', active=True" in repr(report[0])


# --- the hand-written fast-call update against the pybind11 path ---------------------------


def test_fast_call_update_matches_the_pybind11_dispatched_methods(rng):
    # update() is a METH_FASTCALL method; MultiRateScheduler.step with full_rate == arm_rate runs
    # the same full update through pybind11's dispatcher: same inputs, same results, same errors.
    robot = load("girona500_arm", base="girona500")
    for _ in range(20):
        eta = np.concatenate([rng.normal(size=3), rng.uniform(-0.3, 0.3, 3)])
        q = rng.uniform(-1, 1, 4)
        goal = robot.ee_pose(eta, q)[:3, 3] + rng.normal(scale=0.5, size=3)
        a = kinstack.TaskPriority(robot, [kinstack.tasks.JointLimit(1, 0.05, 0.1), kinstack.tasks.Position(goal)])
        b = kinstack.TaskPriority(robot, [kinstack.tasks.JointLimit(1, 0.05, 0.1), kinstack.tasks.Position(goal)])
        sched = kinstack.MultiRateScheduler(b, 10.0, 10.0)
        for args in ((eta, q), (list(eta), tuple(q)), (eta.astype(np.float32), q)):
            np.testing.assert_array_equal(a.update(*args), sched.step(*args))
            out1, out2 = np.empty(8), np.empty(8)
            assert a.update(*args, out=out1) is out1 and sched.step(*args, out=out2) is out2
            np.testing.assert_array_equal(out1, out2)
    bad_inputs = [
        ((np.zeros(5), np.zeros(4)), kinstack.ShapeError),
        ((np.zeros(6), np.zeros(3)), kinstack.ShapeError),
        ((np.full(6, np.nan), np.zeros(4)), kinstack.NonFiniteError),
        ((np.zeros(6), "abc"), TypeError),
        ((np.zeros(6), np.zeros(4), np.zeros(3)), kinstack.ShapeError),
    ]
    for args, error in bad_inputs:
        with pytest.raises(error) as fast:
            a.update(*args)
        with pytest.raises(error) as slow:
            sched.step(*args)
        assert type(fast.value) is type(slow.value)
        if error is not TypeError:  # pybind11's own TypeError text names the dispatcher's overloads
            assert str(fast.value) == str(slow.value)


def test_the_conflict_report_example_of_the_readme_runs():
    # README, "The conflict report": the submodules are reachable from a plain `import kinstack`.
    import subprocess
    import sys

    code = (
        "import kinstack\n"
        "from kinstack import scenario\n"
        "sc = scenario.load('flagship')\n"
        "log, summary = kinstack.runner.run(sc, duration=12.0)\n"
        "print(summary['worst_conflict']['task'], len(sc.controller.report()))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["position", "9"]  # the flagship's nine tasks (its clearance: the hull and two arm links)
