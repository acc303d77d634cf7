"""Lecture 4, section 3 (base dynamics, multi-rate control) and smooth task switching."""

from __future__ import annotations

import numpy as np
import pytest

import kinstack
from kinstack import bases as B
from kinstack import dynamics as D
from kinstack import experiments as E
from kinstack import tasks as T
from kinstack.sim import simulate
from kinstack.thruster_layouts import THRUSTER_LAYOUTS


def test_first_order_lag_step_response_and_feedback_bias():
    base = D.FirstOrderLag(B.Girona500(), time_constants=2.0, bias=[0.05, 0, 0, 0, 0, 0])
    u = base.command(np.array([0.0, 0.4, 0.0, 0.0]), np.zeros(6))  # 0.4 m/s surge
    v = []
    for _ in range(20000):  # 20 s at 1 kHz
        base.twist(u, np.zeros(6))
        base.step(u, 1e-3)
        v.append(base.nu[0])
    # The loop regulates the *measured* velocity: the real one settles at command - bias.
    assert v[-1] == pytest.approx(0.4 - 0.05, abs=1e-4)
    assert v[1999] == pytest.approx((0.4 - 0.05) * (1 - np.exp(-1)), rel=1e-3)  # 63 % at t = tau


def test_current_moves_a_floating_base_and_is_deterministic():
    cur = D.Current(steady=(0.1, 0.0, 0.0), gust_amplitude=0.2, seed=4)
    assert np.allclose(cur.velocity(3.0), D.Current(steady=(0.1, 0.0, 0.0), gust_amplitude=0.2, seed=4).velocity(3.0))
    samples = np.array([cur.velocity(t) for t in np.linspace(0, 60, 600)])
    assert samples[:, 0].mean() == pytest.approx(0.1, abs=0.05) and samples.std(axis=0).max() > 0.02
    base = D.FirstOrderLag(B.Girona500(), current=D.Current(steady=(0.0, 0.2, 0.0)))
    v, _ = base.twist(base.command(np.zeros(4), np.zeros(6)), np.array([0, 0, 0, 0, 0, np.pi / 2]))
    np.testing.assert_allclose(v, [0.2, 0.0, 0.0], atol=1e-12)  # world +y is body +x at yaw = 90 deg


def test_mass_damping_thrusters_track_the_velocity_command():
    vehicle = B.ThrusterVehicle(THRUSTER_LAYOUTS["thruster_auv_arm"], max_thrust=30.0)
    base = D.MassDampingThrusters(vehicle, mass=[15.0, 120.0, 120.0, 150.0])
    base.command(np.array([0.1, 0.3, 0.0, -0.1]), np.zeros(6))  # (yaw, x, y, z)
    for _ in range(30000):
        base.step(None, 1e-3)
    np.testing.assert_allclose(base.nu[[5, 0, 1, 2]], [0.1, 0.3, 0.0, -0.1], atol=2e-3)
    assert np.max(np.abs(base.u)) <= 30.0 + 1e-9


@pytest.fixture(scope="module")
def base_dynamics():
    results = {}
    for goal, offset in (("far", (2.5, 0.8, 0.4)), ("in_reach", (0.25, 0.2, 0.15))):
        for remedy in (("plain", "slow", "slowdown", "reach") if goal == "far" else ("plain", "reach")):
            robot, ctrl, base, eta0, q0, task, target = E.base_dynamics_setup(remedy, offset)
            log = simulate(robot, ctrl, base, eta0, q0, 40.0, 20, 1000, goal_task=task, goals=[target])
            results[f"{goal}/{remedy}"] = E.step_metrics(log)
    return results


def test_the_slow_base_makes_the_plain_controller_overshoot_and_oscillate(base_dynamics):
    plain = base_dynamics["far/plain"]
    assert plain["overshoot"] > 0.2 and plain["oscillations"] >= 3


def test_slowing_everything_down_reduces_overshoot(base_dynamics):
    assert base_dynamics["far/slow"]["overshoot"] < 0.5 * base_dynamics["far/plain"]["overshoot"]
    assert base_dynamics["far/slow"]["oscillations"] < base_dynamics["far/plain"]["oscillations"]


def test_slowing_down_by_distance_reduces_overshoot(base_dynamics):
    assert base_dynamics["far/slowdown"]["overshoot"] < 0.75 * base_dynamics["far/plain"]["overshoot"]
    assert base_dynamics["far/slowdown"]["oscillations"] < base_dynamics["far/plain"]["oscillations"]


def test_reach_weighting_avoids_needless_base_motion(base_dynamics):
    plain, reach = base_dynamics["in_reach/plain"], base_dynamics["in_reach/reach"]
    assert reach["base_path_length"] < 0.8 * plain["base_path_length"]
    assert reach["settling_time"] < plain["settling_time"]
    assert reach["overshoot"] < plain["overshoot"]


def test_multirate_reduces_the_tip_error_under_disturbances():
    out, _ = E.run_multirate(duration=30.0)
    assert out["rms_reduction"] > 1.5
    assert out["multi_rate"]["max_tip_error"] < out["single_rate"]["max_tip_error"]


def test_arm_only_update_and_scheduler_through_python():
    robot = kinstack.load_robot("girona500_arm")
    ctrl = kinstack.TaskPriority(robot, [T.Position([2.0, 0.5, 1.0])])
    q = np.array([0.0, 0.6, 0.8, 0.0])
    zeta = ctrl.update_arm_only(np.zeros(6), q)
    assert np.all(zeta[:4] == 0.0) and np.linalg.norm(zeta[4:]) > 0
    sched = kinstack.MultiRateScheduler(ctrl, full_rate=10, arm_rate=200)
    full_flags = []
    for _ in range(100):
        sched.step(np.zeros(6), q)
        full_flags.append(sched.last_was_full)
    assert sched.full_updates == 5 and sched.arm_updates == 95
    assert [i for i, f in enumerate(full_flags) if f] == [0, 20, 40, 60, 80]
    with pytest.raises(kinstack.InvalidArgumentError, match="integer multiple"):
        kinstack.MultiRateScheduler(ctrl, full_rate=10, arm_rate=25)


def test_continuous_switching_removes_the_jump_and_keeps_the_set_tasks():
    out, _ = E.run_switching()
    for name in ("joint_limits", "obstacle"):
        discrete, continuous = out[f"{name}/discrete"], out[f"{name}/continuous"]
        assert continuous["max_jump"] < 0.2 * discrete["max_jump"], name
        assert continuous["jump_ratio"] < discrete["jump_ratio"] / 5, name
        for mode in (discrete, continuous):
            assert mode["max_joint_limit_violation"] == 0.0
            assert mode["min_obstacle_clearance"] is None or mode["min_obstacle_clearance"] > 0.0
    assert out["obstacle/continuous"]["converged"]


def test_bad_remedy_parameters():
    robot = kinstack.load_robot("girona500_arm")
    ctrl = kinstack.TaskPriority(robot, [T.JointLimit(0, 0.05, 0.1), T.Position([1, 0, 0])])
    with pytest.raises(kinstack.InvalidArgumentError, match="not a Position or Pose task"):
        ctrl.set_slowdown(0, distance=1.0)
    with pytest.raises(kinstack.InvalidArgumentError, match="inner < outer"):
        ctrl.set_reach_weighting(1, inner=1.0, outer=0.5)
    with pytest.raises(kinstack.InvalidArgumentError, match=r"in \(0, 1\]"):
        ctrl.velocity_scale_setting = 2.0
    with pytest.raises(kinstack.InvalidArgumentError, match="switching"):
        ctrl.switching = "smooth"
    with pytest.raises(kinstack.InvalidArgumentError, match="mobile base"):
        kinstack.TaskPriority(kinstack.load_robot("arm7"), [T.Position([0.5, 0, 0.5])]).set_reach_weighting(0, 0.3, 0.6)


def test_remedies_take_the_goal_task_object_or_its_index():
    robot = kinstack.load_robot("girona500_arm")
    goal = kinstack.tasks.Position([3.0, 1.0, 2.0], 1.0)
    ctrl = kinstack.TaskPriority(robot, [kinstack.tasks.JointLimit(0, 0.05, 0.1), goal])
    ctrl.set_slowdown(goal, distance=2.0)
    ctrl.set_reach_weighting(goal, inner=0.6, outer=1.0)
    ctrl.set_slowdown(1, distance=2.0)
    with pytest.raises(kinstack.InvalidArgumentError, match="is not in this controller's stack"):
        ctrl.set_slowdown(kinstack.tasks.Position([0.0, 0.0, 0.0]), distance=2.0)
    with pytest.raises(kinstack.InvalidArgumentError, match="goal task index 5 is out of range"):
        ctrl.set_reach_weighting(5, inner=0.6, outer=1.0)
    with pytest.raises(kinstack.InvalidArgumentError, match="is not a Position or Pose task"):
        ctrl.set_slowdown(0, distance=2.0)


def test_two_pass_arm_update_meets_the_tasks_with_the_base_moving():
    """On an arm-only tick the lecture's scheme adds the held base command on top of an arm
    solution for a fixed base, so J zeta is not xdot; the two-pass scheme (base_velocity as a
    known motion) makes the whole command meet the task, as the full update would."""
    robot = kinstack.load_robot("girona500_arm")
    eta, q = np.array([0.0, 0.0, 2.0, 0.05, -0.03, 0.2]), np.array([0.1, 0.6, 0.9, 0.0])
    target = robot.ee_pose(eta, q)[:3, 3] + np.array([1.0, 0.4, 0.3])
    task = T.Position(target, gain=0.5)
    ctrl = kinstack.TaskPriority(robot, [task])
    nb = robot.n_base
    held = ctrl.update(eta, q)[:nb].copy()
    eta2, q2 = robot.integrate(eta, q, np.concatenate([held, np.zeros(robot.n_joints)]), 0.05)
    J = robot.jacobian(eta2, q2)[:3]
    lecture = ctrl.update_arm_only(eta2, q2)
    xdot = task.desired_velocity.copy()
    assert np.all(lecture[:nb] == 0)
    miss = np.linalg.norm(J @ np.concatenate([held, lecture[nb:]]) - xdot)
    two_pass = ctrl.update_arm_only(eta2, q2, base_velocity=held)
    assert np.all(two_pass[:nb] == 0)
    np.testing.assert_allclose(J @ np.concatenate([held, two_pass[nb:]]), xdot, atol=1e-9)
    assert miss > 0.1 * np.linalg.norm(xdot)
    # The scheduler's mode does the same at every arm tick.
    task2 = T.Position(target, gain=0.5)
    sched = kinstack.MultiRateScheduler(kinstack.TaskPriority(robot, [task2]), 10.0, 100.0, arm_tick="known_base_motion")
    assert sched.arm_tick == "known_base_motion"
    e, qq = eta, q
    for k in range(30):
        zeta = sched.step(e, qq)
        if not sched.last_was_full:
            Jk = robot.jacobian(e, qq)[:3]
            np.testing.assert_allclose(Jk @ zeta, task2.desired_velocity, atol=1e-9)
        e, qq = robot.integrate(e, qq, zeta, 0.01)
    with pytest.raises(kinstack.InvalidArgumentError, match='arm_tick must be "locked_base" or "known_base_motion"'):
        kinstack.MultiRateScheduler(ctrl, 10.0, 100.0, arm_tick="two_pass")
    with pytest.raises(kinstack.ShapeError, match=r"base_velocity: expected shape \(4,\)"):
        ctrl.update_arm_only(eta2, q2, base_velocity=np.zeros(3))


def test_chatter_against_a_limit_and_continuous_switching_holds():
    """A lower task pushing a joint against its limit: hysteresis does not stop the discrete mode
    from cycling between the thresholds; continuous switching settles inside the band, and a
    joint limit that holds its boundary stops the joint at the activation threshold."""
    robot = kinstack.Robot.from_urdf(str(kinstack.urdf_path("planar3")), "ee")
    upper = robot.joint_limits[1, 1]
    result = {}
    for mode in ("discrete", "continuous", "hold"):
        limit = T.JointLimit(1, 0.05, 0.12, rate=0.5, hold=mode == "hold")
        ctrl = kinstack.TaskPriority(robot, [limit, T.JointPosition(1, 2.0, gain=1.0)],
                                     switching="continuous" if mode == "continuous" else "discrete")
        eta, q = np.zeros(6), np.array([0.0, 1.0, 0.0])
        acts, qs = [], []
        for _ in range(1000):  # 10 s at 100 Hz
            zeta = ctrl.update(eta, q)
            acts.append(ctrl.activations[0])
            qs.append(q[1])
            eta, q = robot.integrate(eta, q, zeta, 0.01)
        acts, qs = np.array(acts[500:]), np.array(qs[500:])  # the last 5 s
        result[mode] = (int(np.count_nonzero(np.diff(acts) != 0)), qs.min(), qs.max())
        assert qs.max() <= upper - 0.04  # the limit held in both modes
    switches, lo, hi = result["discrete"]
    assert switches >= 20 and hi - lo > 0.05  # cycling between the thresholds
    switches, lo, hi = result["continuous"]
    assert switches == 0 and hi - lo < 1e-6 and upper - 0.12 < lo < upper - 0.05  # at rest inside the band
    switches, lo, hi = result["hold"]
    assert switches == 0 and hi - lo < 1e-12 and upper - 0.06 < lo <= upper - 0.05 + 0.02  # stopped at alpha
    assert ctrl.activations[0] == -1.0 and limit.hold_direction == -1.0  # on: the command would cross


def test_a_holding_joint_limit_lets_go_as_soon_as_the_tasks_below_move_away():
    """Holding is decided every cycle from the command without the task (its tangent cone): the
    joint is never frozen. Pushed against the limit it stops; when the lower task turns round the
    joint leaves at once, inside the deactivation band, and the other joints keep serving the
    tasks below meanwhile."""
    robot = kinstack.Robot.from_urdf(str(kinstack.urdf_path("planar3")), "ee")
    upper = robot.joint_limits[1, 1]
    limit = T.JointLimit(1, 0.05, 0.12, rate=0.5, hold=True)
    goal = T.JointPosition(1, 2.0, gain=1.0)
    other = T.JointPosition(0, 0.4, gain=3.0)
    ctrl = kinstack.TaskPriority(robot, [limit, goal, other])
    eta, q = np.zeros(6), np.array([0.0, 1.0, 0.0])
    for _ in range(400):
        q = robot.integrate(eta, q, ctrl.update(eta, q), 0.01)[1]
    held = q[1]
    assert upper - 0.06 < held <= upper - 0.03 and abs(q[0] - 0.4) < 1e-3  # stopped; joint 0 served
    goal.target = 0.0  # the lower task now pulls the joint away from the limit
    zeta = ctrl.update(eta, q)
    assert limit.hold_direction == -1.0 and ctrl.activations[0] == 0.0  # armed, but not needed: off
    assert zeta[1] < -0.1  # moving away at once, though still inside the deactivation band
    for _ in range(600):
        q = robot.integrate(eta, q, ctrl.update(eta, q), 0.01)[1]
    assert abs(q[1]) < 0.05 and limit.hold_direction == 0.0  # left the band, disarmed
    # Beyond the limit itself it pushes back as the lecture's task does.
    zeta = ctrl.update(eta, np.array([0.0, upper + 0.01, 0.0]))
    assert ctrl.activations[0] == -1.0 and np.isclose(zeta[1], -0.5)
