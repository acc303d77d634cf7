"""TaskPriority(..., solver="hqp"): the stack of tasks as a hierarchical QP.

Checked independently: the damper rows against the issue's formulas written out here from the
task's own parameters and the kinematics; the solve against DAQP (through the explicit solver on
the controller's rows, on unit rows as DAQP measures violations per unit row); equality-only stacks
against the recursion; the limits in closed loop from starts inside and outside them, with the
joint-limit rows seen held (so that the property cannot hold vacuously).
"""

import numpy as np
import pytest

import kinstack
from kinstack import tasks as T
from conftest import require
from test_hqp_solver import daqp_hierarchy, lexicographically_no_worse, level_costs

ARMS = ["girona500_arm", "bluerov2_alpha", "youbot", "kobuki_swift", "multirotor_arm", "arm7", "car_arm"]


def limited_joints(robot):
    lim = robot.joint_limits
    return [j for j in range(robot.n_joints) if np.all(np.isfinite(lim[j]))]


def random_state(robot, rng, inside=True):
    lim = robot.joint_limits
    q = np.zeros(robot.n_joints)
    for j in range(robot.n_joints):
        lo, hi = lim[j] if np.all(np.isfinite(lim[j])) else (-np.pi, np.pi)
        q[j] = rng.uniform(lo, hi) if inside else rng.uniform(lo - 0.3, hi + 0.3)
    eta = np.r_[rng.uniform(-1, 1, 3), rng.uniform(-0.2, 0.2, 2), rng.uniform(-np.pi, np.pi)]
    return eta, q


def stack_for(robot, rng, activation=0.2):
    """Joint limits on every limited joint, an obstacle near the tip, a position goal through it,
    a posture below: conflicting levels, bounds and set rows that bind."""
    eta, q = random_state(robot, rng)
    tip = robot.ee_pose(eta, q)[:3, 3]
    goal = tip + rng.normal(size=3) * 0.6
    limits = [T.JointLimit(j, activation, 2 * activation, rate=0.5) for j in limited_joints(robot)]
    obstacle = T.Obstacle((tip + goal) / 2, 0.1, 0.25, 0.3, rate=0.5, one_row=bool(rng.integers(0, 2)))
    return limits + [obstacle, T.Position(goal, gain=1.0), T.Posture(np.zeros(robot.n_joints), gain=0.3)]


@pytest.mark.parametrize("name", ARMS)
def test_damper_rows_are_the_issue_formulas(name):
    robot = kinstack.load_robot(name)
    rng = np.random.default_rng(1)
    nb = robot.dof - robot.n_joints
    for _ in range(10):
        stack = stack_for(robot, rng)
        ctrl = kinstack.TaskPriority(robot, stack, solver="hqp", max_velocity=0.5)
        eta, q = random_state(robot, rng, inside=False)
        ctrl.update(eta, q)
        for t in stack:
            if isinstance(t, T.JointLimit):
                xi = t.rate / t.activation_threshold
                j = t.joint_index
                row = np.zeros(robot.dof)
                row[nb + j] = 1.0
                assert np.array_equal(t.inequality_jacobian, row[None, :])
                assert t.inequality_lower[0] == pytest.approx(xi * (t.lower - q[j]), rel=1e-14, abs=1e-14)
                assert t.inequality_upper[0] == pytest.approx(xi * (t.upper - q[j]), rel=1e-14, abs=1e-14)
            elif isinstance(t, T.Obstacle):
                p = robot.ee_pose(eta, q)[:3, 3]
                d = np.linalg.norm(p - t.center)
                n = (p - t.center) / d
                Jv = robot.jacobian(eta, q)[:3]
                xi = t.rate / (t.activation_distance - t.radius)
                assert t.damper_band == pytest.approx(t.activation_distance - t.radius)
                assert np.allclose(t.inequality_jacobian, n @ Jv, atol=1e-12)
                assert t.inequality_lower[0] == pytest.approx(xi * (t.radius - d), rel=1e-12)
                assert t.inequality_upper[0] == np.inf


@pytest.mark.parametrize("name", ARMS)
def test_controller_solves_its_rows_as_daqp_does(name):
    robot = kinstack.load_robot(name)
    rng = np.random.default_rng(2)
    held_bounds = held_rows = 0
    for trial in range(15):
        stack = stack_for(robot, rng)
        ctrl = kinstack.TaskPriority(robot, stack, solver="hqp", max_velocity=0.4)
        eta, q = random_state(robot, rng, inside=trial % 3 != 0)
        zeta = ctrl.update(eta, q)
        levels = []
        for t in stack:
            if t.kind == "set":
                levels.append((t.inequality_jacobian, t.inequality_lower, t.inequality_upper))
            else:
                levels.append((t.jacobian, t.desired_velocity, t.desired_velocity))
        b = np.full(robot.dof, 0.4)
        # The controller is the explicit solver on its tasks' rows ...
        hqp = kinstack.HierarchicalSolver(robot.dof, [len(lo) for _, lo, _ in levels])
        assert np.allclose(zeta, hqp.solve(-b, b, levels), rtol=0, atol=1e-12)
        held_bounds += hqp.active_inequalities(0)
        held_rows += sum(r.active_inequalities for r in ctrl.report())
        # ... and on unit rows it is DAQP's answer (or a lexicographically better one).
        unit = []
        for A, lo, hi in levels:
            s = np.maximum(np.linalg.norm(A, axis=1), 1e-300)
            unit.append((A / s[:, None], lo / s, hi / s))
        ours = kinstack.HierarchicalSolver(robot.dof, [len(lo) for _, lo, _ in unit]).solve(-b, b, unit)
        oracle = daqp_hierarchy(-b, b, unit)
        error = np.linalg.norm(ours - oracle) / max(1.0, np.linalg.norm(oracle))
        if error > 1e-6:
            assert lexicographically_no_worse(level_costs(ours, -b, b, unit), level_costs(oracle, -b, b, unit)), (trial, error)
    assert held_bounds > 0 and held_rows > 0


@pytest.mark.parametrize("name", ARMS)
def test_equality_only_stack_equals_the_recursion(name):
    robot = kinstack.load_robot(name)
    rng = np.random.default_rng(3)
    for _ in range(10):
        eta, q = random_state(robot, rng)
        tip = robot.ee_pose(eta, q)[:3, 3]
        make = lambda: [T.Position(tip + rng.normal(size=3) * 0.3, gain=1.0), T.Posture(np.zeros(robot.n_joints), gain=0.5)]
        state = rng.bit_generator.state
        a = kinstack.TaskPriority(robot, make()).update(eta, q)
        rng.bit_generator.state = state
        b = kinstack.TaskPriority(robot, make(), solver="hqp").update(eta, q)
        assert np.allclose(a, b, rtol=1e-9, atol=1e-9 * max(1.0, np.linalg.norm(a)))


def closed_loop(robot, stack, eta, q, solver, steps=400, dt=0.01, vmax=0.5):
    ctrl = kinstack.TaskPriority(robot, stack, solver=solver, max_velocity=vmax)
    limits = robot.joint_limits
    joints = [t.joint_index for t in stack if isinstance(t, T.JointLimit)]
    worst, speed, held = -np.inf, 0.0, 0
    margins = []
    for _ in range(steps):
        zeta = ctrl.update(eta, q)
        speed = max(speed, float(np.max(np.abs(zeta))))
        held += sum(r.active_inequalities for r, t in zip(ctrl.report(), stack) if isinstance(t, T.JointLimit))
        eta, q = robot.integrate(eta, q, zeta, dt)
        beyond = max(max(limits[j][0] - q[j], q[j] - limits[j][1]) for j in joints)
        worst = max(worst, beyond)
        margins.append(-beyond)
    return worst, speed, held, np.array(margins)


@pytest.mark.parametrize("name", ARMS)
def test_limits_hold_in_closed_loop_from_inside(name):
    robot = kinstack.load_robot(name)
    rng = np.random.default_rng(4)
    held_total = 0
    for _ in range(4):
        stack = stack_for(robot, rng, activation=0.3)
        # A goal pulling a joint into its limit: the posture asks for a joint far beyond it.
        lim = robot.joint_limits
        j = limited_joints(robot)[int(rng.integers(0, len(limited_joints(robot))))]
        posture = np.zeros(robot.n_joints)
        posture[j] = lim[j][1] + 1.0
        stack[-1] = T.Posture(posture, gain=2.0)
        eta, q = random_state(robot, rng)
        worst, speed, held, _ = closed_loop(robot, stack, eta, q, "hqp")
        assert worst <= 1e-9, f"a joint went {worst} beyond its limit"
        assert speed <= 0.5 + 1e-12, f"|zeta| reached {speed} > max_velocity"
        held_total += held
    assert held_total > 0, "the joint-limit rows were never held: the property held vacuously"


@pytest.mark.parametrize("name", ARMS)
def test_starts_outside_the_limits_recover_monotonically(name):
    robot = kinstack.load_robot(name)
    rng = np.random.default_rng(5)
    lim = robot.joint_limits
    for _ in range(3):
        stack = stack_for(robot, rng, activation=0.3)
        eta, q = random_state(robot, rng)
        j = limited_joints(robot)[0]
        q[j] = lim[j][1] + 0.2  # 0.2 beyond the upper limit, and a posture pushing further out
        posture = np.zeros(robot.n_joints)
        posture[j] = lim[j][1] + 1.0
        stack[-1] = T.Posture(posture, gain=2.0)
        worst, speed, held, margins = closed_loop(robot, stack, eta, q, "hqp", steps=300, vmax=2.0)
        assert held > 0
        recovering = margins[: np.argmax(margins >= 0)] if np.any(margins >= 0) else margins
        assert np.all(np.diff(recovering) >= -1e-12), "the way back was not monotone"
        # At least the damper's rate: beyond_(k+1) <= (1 - xi dt) beyond_k, xi = rate / band.
        xi = 0.5 / 0.3
        assert -margins[-1] <= 0.2 * (1 - xi * 0.01) ** 300 + 1e-12, "slower than the damper's rate"
        assert speed <= 2.0 + 1e-12


def test_acceleration_bound_holds_and_max_velocity_wins():
    robot = kinstack.load_robot("girona500_arm")
    rng = np.random.default_rng(6)
    stack = stack_for(robot, rng)
    dt, amax = 0.01, 2.0
    ctrl = kinstack.TaskPriority(robot, stack, solver="hqp", max_velocity=0.5, max_acceleration=amax, dt=dt)
    eta, q = random_state(robot, rng)
    previous = np.zeros(robot.dof)
    jumps = 0
    for _ in range(200):
        zeta = ctrl.update(eta, q)
        change = np.max(np.abs(zeta - previous))
        assert change <= amax * dt + 1e-12
        jumps += change >= amax * dt - 1e-9  # the bound was the one that held the command
        previous = zeta.copy()
        eta, q = robot.integrate(eta, q, zeta, dt)
    assert jumps > 0
    assert not ctrl.acceleration_overridden
    # Taking over a robot moving at 2 m/s: the box [-0.5, 0.5] wins over the acceleration window.
    moving = np.zeros(robot.dof)
    moving[1] = 2.0
    ctrl.set_previous_command(moving)
    zeta = ctrl.update(eta, q)
    assert ctrl.acceleration_overridden and zeta[1] == pytest.approx(0.5)
    assert np.all(np.abs(zeta) <= 0.5 + 1e-12)


def test_bad_options_are_named():
    robot = kinstack.load_robot("girona500_arm")
    pos = lambda: T.Position([1, 0, 0])
    with pytest.raises(kinstack.InvalidArgumentError, match='solver must be "recursive" or "hqp"'):
        kinstack.TaskPriority(robot, [pos()], solver="qp")
    with pytest.raises(kinstack.InvalidArgumentError, match="no band"):
        kinstack.TaskPriority(robot, [T.JointLimit(0, 0.0, 0.1), pos()], solver="hqp")
    with pytest.raises(kinstack.InvalidArgumentError, match="damping belongs to the recursion"):
        kinstack.TaskPriority(robot, [pos()], solver="hqp", damping=0.1)
    with pytest.raises(kinstack.InvalidArgumentError, match="switching='continuous' belongs to the recursion"):
        kinstack.TaskPriority(robot, [pos()], solver="hqp", switching="continuous")
    with pytest.raises(kinstack.InvalidArgumentError, match="max_acceleration is a hard bound of solver 'hqp'"):
        kinstack.TaskPriority(robot, [pos()], max_acceleration=1.0, dt=0.01)
    with pytest.raises(kinstack.InvalidArgumentError, match="needs the control period dt > 0"):
        kinstack.TaskPriority(robot, [pos()], solver="hqp", max_acceleration=1.0)
    with pytest.raises(kinstack.ShapeError, match=r"max_acceleration.*\(8,\)"):
        kinstack.TaskPriority(robot, [pos()], solver="hqp", max_acceleration=[1.0, 2.0], dt=0.01)
    with pytest.raises(kinstack.InvalidArgumentError, match="max_acceleration: every bound must be > 0"):
        kinstack.TaskPriority(robot, [pos()], solver="hqp", max_acceleration=-1.0, dt=0.01)
    ctrl = kinstack.TaskPriority(robot, [pos()], solver="hqp")
    with pytest.raises(kinstack.InvalidArgumentError, match="solver 'hqp'.*does not support"):
        ctrl.set_reach_weighting(0, 0.5, 0.8, 100.0)
    with pytest.raises(kinstack.ShapeError, match="previous command"):
        ctrl.set_previous_command(np.zeros(3))

    class Custom(T.Task):
        def __init__(self):
            super().__init__(1, name="custom_set", kind="set")

        def update(self, robot, data):
            pass

    with pytest.raises(kinstack.InvalidArgumentError, match="set task without inequality rows"):
        kinstack.TaskPriority(robot, [Custom(), pos()], solver="hqp")


def test_the_solvers_experiment_runs_both_schemes_and_reports_them():
    from kinstack import experiments as E

    out, logs = E.run_solvers(["joint_limits", "obstacle"])
    assert set(out) == {"joint_limits/recursive", "joint_limits/hqp", "obstacle/recursive", "obstacle/hqp"}
    for key, r in out.items():
        assert r["converged"] and r["max_joint_limit_violation"] == 0.0, key
        assert r["max_velocity_excess"] <= 1e-12 and r["cycle_median_us"] > 0.0, key
    # the obstacle was approached (its damper or activation engaged), and never entered, by both
    for solver in E.SOLVERS:
        assert 0.0 < out[f"obstacle/{solver}"]["min_clearance"] < 0.1
    table = E.format_table("solvers", out)
    assert "obstacle/hqp" in table and "cycle p99" in table


def test_the_limits_campaign_holds_the_limits_with_hqp(monkeypatch):
    from kinstack import experiments as E
    from kinstack import robots

    monkeypatch.setattr(robots, "ROBOTS", {k: robots.ROBOTS[k] for k in ("girona500_arm", "arm7")})
    out = E.run_limits_campaign(runs=4)
    for name in ("girona500_arm", "arm7"):
        inside, outside = out[f"{name}/inside/hqp"], out[f"{name}/outside/hqp"]
        assert inside["runs_with_limits_engaged"] > 0 and outside["runs_with_limits_engaged"] > 0
        assert inside["runs_beyond_a_limit"] == 0 and inside["max_joint_excess"] == 0.0
        assert outside["monotone_recovery"] == 4 and outside["max_final_excess"] < 1e-4
        assert inside["max_velocity_excess"] == 0.0 and outside["max_velocity_excess"] == 0.0


def test_the_solvers_experiment_on_mujoco_counts_the_contacts():
    require("mujoco", "the MuJoCo plant")
    from kinstack import experiments as E

    out, _ = E.run_solvers(["obstacle"], plant="mujoco")
    for solver in E.SOLVERS:
        r = out[f"obstacle/{solver}"]
        assert r["converged"] and r["robot_obstacle_contacts"] == 0 and r["robot_self_contacts"] == 0, (solver, r)
        assert 0.0 < r["min_clearance"] < 0.1
    assert "contacts robot-world" in E.format_table("solvers", out)


def test_the_status_says_which_level_was_not_met_and_why():
    robot = kinstack.load_robot("arm7")
    eta, q = np.zeros(6), np.array([0.1, -0.3, 0.2, -2.0, 0.1, 1.8, 0.7])
    tip = robot.ee_pose(eta, q)[:3, 3]
    near = kinstack.TaskPriority(robot, [T.Position(tip + [0.01, 0, 0], gain=1.0)], solver="hqp", max_velocity=1.0)
    near.update(eta, q)
    assert near.status == "ok"
    # A goal that needs more than the bounds give: the bounds stopped the level.
    far = kinstack.TaskPriority(robot, [T.Position(tip + [5.0, 0, 0], gain=1.0)], solver="hqp", max_velocity=0.1)
    far.update(eta, q)
    assert far.status.startswith("saturated") and far.report()[0].slack > 0
    # Two levels that want the tip in two places, no bounds: the level above took it.
    both = kinstack.TaskPriority(robot, [T.Position(tip + [0.1, 0, 0], gain=1.0), T.Position(tip - [0.1, 0, 0], gain=1.0)],
                                 solver="hqp")
    both.update(eta, q)
    assert both.status.startswith("rank_deficient") and both.report()[1].slack > 0.1


def test_a_non_finite_row_is_named_whatever_the_activation():
    robot = kinstack.load_robot("girona500_arm")
    # The tip 2e308 m from the centre: the distance overflows, so the damper's direction is NaN
    # (the task is far from active: the recursion would not read it; the HQP does).
    obstacle = T.Obstacle([-1e308, 0.0, 0.0], 0.1, 0.3, 0.4)
    ctrl = kinstack.TaskPriority(robot, [obstacle, T.JointPosition(0, 0.0)], solver="hqp")
    eta = np.zeros(6)
    eta[0] = 1e308
    with pytest.raises(kinstack.NonFiniteError, match=r"task 0 \('obstacle'\) produced a non-finite damper row"):
        ctrl.update(eta, np.zeros(4))
    assert ctrl.status == "invalid_input" and np.all(ctrl.zeta == 0.0)


def test_the_velocity_scale_keeps_the_hard_bounds():
    robot = kinstack.load_robot("girona500_arm")
    rng = np.random.default_rng(8)
    dt, amax = 0.01, 2.0
    ctrl = kinstack.TaskPriority(robot, stack_for(robot, rng), solver="hqp", max_velocity=0.5, max_acceleration=amax, dt=dt)
    ctrl.velocity_scale_setting = 0.4
    eta, q = random_state(robot, rng)
    previous, moved = np.zeros(robot.dof), 0.0
    for _ in range(100):
        zeta = ctrl.update(eta, q)
        assert np.max(np.abs(zeta - previous)) <= amax * dt + 1e-12 and np.max(np.abs(zeta)) <= 0.5 + 1e-12
        moved = max(moved, float(np.max(np.abs(zeta))))
        previous = zeta.copy()
        eta, q = robot.integrate(eta, q, zeta, dt)
    assert ctrl.velocity_scale == pytest.approx(0.4) and moved > 0.3  # scaled, and the bounds were reached


def test_a_held_damper_row_is_not_a_rank_deficiency():
    # A three-row obstacle contributes one damper row with solver hqp: held, it is full rank.
    robot = kinstack.load_robot("arm7")
    eta, q = np.zeros(6), np.array([0.1, -0.3, 0.2, -2.0, 0.1, 1.8, 0.7])
    tip = robot.ee_pose(eta, q)[:3, 3]
    centre = tip + np.array([0.12, 0.0, 0.0])  # 0.02 m outside a 0.1 m sphere, the goal beyond it
    stack = [T.Obstacle(centre, 0.1, 0.2, 0.3, rate=0.5), T.Position(tip + [0.4, 0, 0], gain=1.0)]
    ctrl = kinstack.TaskPriority(robot, stack, solver="hqp", max_velocity=1.0)
    ctrl.update(eta, q)
    obstacle, position = ctrl.report()
    assert obstacle.active and obstacle.active_inequalities == 1 and obstacle.rank == 1 and obstacle.rows == 3
    assert not obstacle.deficient
    assert ctrl.first_rank_deficient in (None, 1)
    # The recursion's rule is unchanged: two goals for one tip, the second level deficient.
    both = kinstack.TaskPriority(robot, [T.Position(tip + [0.1, 0, 0]), T.Position(tip - [0.1, 0, 0])])
    both.update(eta, q)
    assert [r.deficient for r in both.report()] == [False, True]
