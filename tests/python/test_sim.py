"""The simulator: exact pose integration, determinism, rates, the log."""

from __future__ import annotations

import math

import numpy as np
import pytest

import kinstack
from kinstack import bases as B
from kinstack import tasks as T
from kinstack.geometry import integrate_pose, rotation_rpy, rpy_from_rotation
from kinstack.sim import simulate, simulate_scenario


def test_constant_twist_drives_a_circle_exactly():
    # v = 1 m/s forward, w = 0.5 rad/s about body z: a circle of radius 2 m.
    eta = np.zeros(6)
    for _ in range(1000):
        eta = integrate_pose(eta, [1.0, 0, 0], [0, 0, 0.5], 0.01)
    t = 10.0
    np.testing.assert_allclose(eta[:2], [2 * math.sin(0.5 * t), 2 * (1 - math.cos(0.5 * t))], atol=1e-10)
    assert eta[5] == pytest.approx(5.0)  # yaw kept continuous past pi


def test_rotation_update_is_exact_with_roll_and_pitch():
    eta = np.array([0, 0, 0, 0.3, -0.4, 1.0])
    w = np.array([0.2, -0.1, 0.4])
    out = integrate_pose(eta, np.zeros(3), w, 2.0)
    from kinstack.geometry import exp_so3

    np.testing.assert_allclose(rotation_rpy(*out[3:]), rotation_rpy(*eta[3:]) @ exp_so3(w * 2.0), atol=1e-12)
    R = rotation_rpy(0.1, 0.2, 0.3)
    np.testing.assert_allclose(rpy_from_rotation(R), (0.1, 0.2, 0.3), atol=1e-12)


def make_run():
    robot = kinstack.load_robot("girona500_arm")
    q0 = np.array([0.0, 0.4, 0.3, 0.0])
    goal = robot.ee_pose(np.zeros(6), q0)[:3, 3] + [1.0, 0.5, 0.2]
    pos = T.Position(goal, 0.8)
    ctrl = kinstack.TaskPriority(robot, [T.JointLimit(0, 0.05, 0.1), pos], max_velocity=0.5)
    return robot, ctrl, pos, q0


def test_runs_are_deterministic_and_converge():
    robot, ctrl, pos, q0 = make_run()
    a = simulate(robot, ctrl, B.Girona500(), np.zeros(6), q0, 10.0, 50, 500, goal_task=pos)
    b = simulate(robot, ctrl, B.Girona500(), np.zeros(6), q0, 10.0, 50, 500, goal_task=pos)
    np.testing.assert_array_equal(a.eta, b.eta)
    np.testing.assert_array_equal(a.zeta, b.zeta)
    assert len(a.t) == 500 and a.t[1] - a.t[0] == pytest.approx(0.02)
    assert a.goal_error[-1] < 1e-3 < a.goal_error[0]
    assert a.actuators.shape == (500, 4) and a.actuator_names == ["u", "v", "w", "yaw_rate"]


def test_controller_and_plant_rates():
    robot, ctrl, pos, q0 = make_run()
    calls = []
    simulate(robot, ctrl, B.Girona500(), np.zeros(6), q0, 1.0, 20, 1000, goal_task=pos, on_control=lambda *a: calls.append(a[0]))
    assert len(calls) == 20 and calls[1] == pytest.approx(0.05)
    with pytest.raises(kinstack.InvalidArgumentError, match="integer multiple"):
        simulate(robot, ctrl, B.Girona500(), np.zeros(6), q0, 1.0, 30, 1000)
    with pytest.raises(kinstack.InvalidArgumentError, match="duration"):
        simulate(robot, ctrl, B.Girona500(), np.zeros(6), q0, -1.0)
    with pytest.raises(kinstack.InvalidArgumentError, match="build the robot with base"):
        simulate(robot, ctrl, B.Mecanum(), np.zeros(6), q0, 1.0)


def test_goal_sequence_and_events():
    robot, ctrl, pos, q0 = make_run()
    tip0 = robot.ee_pose(np.zeros(6), q0)[:3, 3]
    goals = [tip0 + [0.5, 0, 0], tip0 + [0.5, 0.5, 0]]
    fired = []
    log = simulate(robot, ctrl, B.Girona500(), np.zeros(6), q0, 20.0, 50, 500, goal_task=pos, goals=goals,
                   events=[(3.0, lambda r, c, b: fired.append(True))])
    assert fired == [True]
    assert log.goal_index[0] == 0 and log.goal_index[-1] == 1
    np.testing.assert_allclose(log.tip[-1], goals[1], atol=1e-3)


def test_log_saves_to_npz(tmp_path):
    robot, ctrl, pos, q0 = make_run()
    log = simulate(robot, ctrl, B.Girona500(), np.zeros(6), q0, 2.0, 50, 500, goal_task=pos)
    data = np.load(log.save(tmp_path / "log.npz"))
    np.testing.assert_array_equal(data["eta"], log.eta)
    assert list(data["task_names"]) == log.task_names
    assert data["limit_margins"].shape == (100, 4)


def test_a_streamed_log_equals_the_in_memory_one_and_stays_on_disk(tmp_path):
    """simulate(stream=folder): the same numbers, as .npy files mapped from disk (the memory of a
    long run stays bounded); the CLI's --stream writes them under OUT/log."""
    import subprocess
    import sys

    from kinstack import scenario as S
    from kinstack.sim import open_stream

    def run(stream=None):
        sc = S.load("uvms_intervention")
        return simulate_scenario(sc, duration=2.0, goal_tolerance=0.01, stream=stream)

    memory, disk = run(), run(tmp_path / "log")
    assert isinstance(disk.eta, np.memmap) and not isinstance(memory.eta, np.memmap)
    for name, value in memory.__dict__.items():
        if isinstance(value, np.ndarray):
            np.testing.assert_array_equal(getattr(disk, name), value, err_msg=name)
    stored = open_stream(tmp_path / "log")
    np.testing.assert_array_equal(stored["task_margins"], memory.task_margins)
    assert stored["meta"]["task_names"] == memory.task_names
    out = tmp_path / "cli"
    proc = subprocess.run([sys.executable, "-m", "kinstack.cli", "run", "obstacle", "--out", str(out), "--stream",
                           "--no-plots", "--duration", "1.0"], capture_output=True, text=True)
    assert "wrote" in proc.stdout and "log/*.npy" in proc.stdout, proc.stderr  # (1 s is too short to converge)
    assert (out / "log" / "eta.npy").exists() and not (out / "log.npz").exists()
    assert open_stream(out / "log")["eta"].shape == (int(round(1.0 * S.load("obstacle").control_rate)), 6)
