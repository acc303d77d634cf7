"""max_velocity's saturation modes: "uniform" (the whole zeta scaled down) and "priority" (the
levels above the first whose command exceeds a bound keep their solution, that level's increment
is scaled to fit, the levels below are dropped), against the rule applied to the lecture's
recursion written out here (tests/python/test_solver.py's), and the campaign case that
motivated it: a near-singular goal level starving the set tasks' push."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import kinstack
from kinstack import scenario as S
from kinstack import tasks as T
from lecture import lecture_recursion


def _prefix_commands(levels, n):
    """zeta_k of the recursion over the first k active levels, k = 0 .. number of active levels."""
    index = [i for i, lv in enumerate(levels) if lv[2] != 0]
    active = [levels[i] for i in index]
    return [lecture_recursion(active[:k], n) for k in range(len(active) + 1)], index


def _priority_rule(levels, n, bound):
    zetas, index = _prefix_commands(levels, n)
    if np.all(np.abs(zetas[-1]) <= bound):
        return zetas[-1], None, 1.0
    k = max(i for i, z in enumerate(zetas) if np.all(np.abs(z) <= bound + 1e-12))
    fit, over = zetas[k], zetas[k + 1]
    d = over - fit
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(d > 0, (bound - fit) / d, np.where(d < 0, (-bound - fit) / d, np.inf))
    s = max(0.0, min(1.0, float(s.min())))
    return fit + s * d, index[k], s


def _stack(robot):
    q_mid = np.zeros(robot.n_joints)
    return [T.Obstacle([0.45, 0.1, 0.55], 0.1, 0.3, 0.4, rate=0.3)] + \
           [T.JointLimit(j, 0.2, 0.3) for j in range(robot.n_joints)] + \
           [T.Pose(robot.ee_pose(np.zeros(6), q_mid) @ np.diag([1, 1, 1, 1.0]), gain=4.0), T.Posture(q_mid, gain=2.0)]


@pytest.mark.parametrize("switching", ["discrete", "continuous"])
def test_priority_saturation_is_the_rule_applied_to_the_lecture_recursion(switching):
    robot = kinstack.load_robot("arm7", base="planar")
    stack = _stack(robot)
    bound = 0.4
    ctrl = kinstack.TaskPriority(robot, stack, max_velocity=bound, saturation="priority", switching=switching)
    rng = np.random.default_rng(8)
    cut_levels, checked, dropped = set(), 0, 0
    lim = robot.joint_limits
    for _ in range(300):
        q = rng.uniform(np.maximum(lim[:, 0], -2.5), np.minimum(lim[:, 1], 2.5))
        eta = np.r_[rng.normal(size=2) * 0.3, 0.0, 0.0, 0.0, rng.normal() * 0.5]
        zeta = ctrl.update(eta, q)
        assert np.all(np.abs(zeta) <= bound * (1 + 1e-12))
        if ctrl.saturated_level is None:
            continue
        if switching == "continuous" and any(0 < abs(t.activation) < 1 for t in stack):
            continue  # a blend of stacks: the rule below is the discrete recursion's
        levels = [(np.array(t.jacobian), np.array(t.desired_velocity), t.activation) for t in stack]
        expected, level, fraction = _priority_rule(levels, robot.dof, bound)
        np.testing.assert_allclose(zeta, expected, atol=1e-8)
        assert ctrl.saturated_level == level and ctrl.saturated_level_fraction == pytest.approx(fraction, abs=1e-8)
        assert ctrl.status in ("saturated", "rank_deficient_and_saturated")
        # The report names the cut: the scaled level, and the active levels below it as dropped
        # (their rank 0 is the cut, not a conflict); the levels above are untouched.
        report = ctrl.report()
        assert report[level].saturation == "scaled" and "saturation=scaled" in repr(report[level])
        assert all(r.saturation == ("dropped" if r.active else "none") for r in report[level + 1:])
        assert all(r.saturation == "none" for r in report[:level])
        dropped += sum(r.saturation == "dropped" for r in report)
        cut_levels.add(level)
        checked += 1
    assert checked > 30 and len(cut_levels) >= 2 and dropped > 0  # several levels were the cut one, some dropped


def test_uniform_saturation_scales_every_level_alike():
    robot = kinstack.load_robot("arm7", base="planar")
    stack = _stack(robot)
    uniform = kinstack.TaskPriority(robot, stack, max_velocity=0.4)
    free = kinstack.TaskPriority(robot, _stack(robot))
    q = np.full(robot.n_joints, 0.3)
    eta = np.array([0.1, 0.0, 0.0, 0.0, 0.0, 0.2])
    z, z_free = uniform.update(eta, q), free.update(eta, q)
    assert uniform.saturation == "uniform" and uniform.saturated_level is None and uniform.velocity_scale < 1
    assert all(r.saturation == "none" for r in uniform.report())
    np.testing.assert_allclose(z, z_free * uniform.velocity_scale, atol=1e-12)


def test_the_campaign_case_priority_saturation_keeps_the_set_tasks_push(tmp_path):
    """Run 1504 of the flagship robustness campaign (its failure file, kept as test data): the goal level near a
    singularity asks for hundreds of times the velocity bound; uniform scaling then slows the
    obstacle task's push to a few mm/s and the current carries the tip into the rock. With
    priority saturation the set tasks keep their full rate and the tip stays out."""
    failure = Path(__file__).resolve().parent / "data" / "flagship_robustness_run_1504.toml"
    text = failure.read_text()
    results = {}
    for mode in ("uniform", "priority"):
        path = tmp_path / f"{mode}.toml"
        path.write_text(text.replace("[controller]\n", f'[controller]\nsaturation = "{mode}"\n', 1))
        sc = S.load(path)
        assert sc.controller.saturation == mode
        scales, obstacle_on = [], []
        i = [t.name for t in sc.tasks].index("obstacle[0]")
        log = kinstack.sim.simulate_scenario(sc, on_control=lambda t, e, q, z: (scales.append(sc.controller.velocity_scale),
                                                                   obstacle_on.append(sc.controller.activations[i] != 0)))
        results[mode] = (float(log.clearances.min()), np.array(scales), np.array(obstacle_on))
        # The log says which levels the saturation dropped (hatched in conflicts.png), and those
        # steps do not count as rank deficiency; uniform scaling drops nothing.
        assert not (log.task_dropped & log.task_deficient).any() and (mode == "priority" or not log.task_dropped.any())
    clearance, scales, on = results["uniform"]
    assert clearance < -0.05 and on.any() and scales[on].min() < 0.01  # the push slowed to under 1 %: contact
    clearance, _, on = results["priority"]
    assert clearance > 0.05 and on.any()  # the obstacle task was active, and the tip stayed out


def test_the_log_records_the_levels_priority_saturation_dropped():
    robot = kinstack.load_robot("arm7")
    stack = _stack(robot)
    ctrl = kinstack.TaskPriority(robot, stack, max_velocity=0.3, saturation="priority")
    q0 = np.array([0.4, -0.6, 0.3, -1.2, 0.5, 0.8, -0.3])
    log = kinstack.sim.simulate(robot, ctrl, kinstack.bases.FixedBase(), np.zeros(6), q0, 3.0, 100.0, 1000.0)
    posture = len(stack) - 1  # below the pose level: dropped while the pose level is the cut
    assert log.task_dropped[:, posture].any() and not (log.task_dropped & log.task_deficient).any()
    assert not log.task_dropped[:, 0].any()  # the obstacle task, at the top, is never dropped


def test_saturation_argument_is_checked():
    robot = kinstack.load_robot("planar3")
    with pytest.raises(kinstack.InvalidArgumentError, match='saturation must be "uniform" or "priority"'):
        kinstack.TaskPriority(robot, [T.Posture(np.zeros(3))], saturation="clip")
