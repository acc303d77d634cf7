"""Scenario keys and command-line options that match the Python API: a robot's mount, `run
--set`, `export-model --mount` and its stated default base, the ideal floating base, and a
vehicle whose base the scenario forgot (an error, not a base held still in silence)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import kinstack
from kinstack import bases as B
from kinstack import scenario as S
from kinstack.robots import urdf_path
from kinstack.runner import run as run_scenario
from kinstack.geometry import rotation_rpy


def cli(*args, timeout=120, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "kinstack.cli", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, cwd=cwd)


ARM = f'robot = {{ urdf = "{urdf_path("planar3")}", tip = "ee"{{mount}} }}\n' \
      '[initial]\n[[tasks]]\ntype = "position"\n[[goals]]\noffset = [0.05, 0.0, 0.0]\n[simulation]\nduration = 1.0\n'


@pytest.mark.parametrize("mount, T", [
    (', mount = { xyz = [0.1, -0.2, 0.3], rpy = [0.0, 0.0, 1.5707963267948966] }',
     np.block([[rotation_rpy(0.0, 0.0, np.pi / 2), np.array([[0.1], [-0.2], [0.3]])], [np.zeros((1, 3)), np.ones((1, 1))]])),
    (', mount = [[1, 0, 0, 0.5], [0, 1, 0, 0], [0, 0, 1, 0.25], [0, 0, 0, 1]]',
     np.array([[1, 0, 0, 0.5], [0, 1, 0, 0], [0, 0, 1, 0.25], [0, 0, 0, 1.0]])),
])
def test_a_robot_table_takes_the_mount_of_the_python_api(mount, T):
    sc = S.loads(ARM.replace("{mount}", mount), source="<mount>")
    ref = kinstack.Robot.from_urdf(urdf_path("planar3"), "ee", mount=T)
    q = np.array([0.2, 0.4, -0.3])
    assert np.allclose(sc.robot.ee_pose(np.zeros(6), q), ref.ee_pose(np.zeros(6), q), atol=1e-15)
    assert np.allclose(sc.robot_spec["mount"], T)


@pytest.mark.parametrize("mount, match", [
    (", mount = { xyz = [0, 0] }", r"robot.mount.xyz: expected 3 numbers"),
    (", mount = { offset = [0, 0, 0] }", r"robot.mount.offset: unknown key"),
    (", mount = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 5]]", r"last row of a homogeneous transform"),
    (", mount = [[1, 0, 0], [0, 1, 0]]", r"robot.mount"),
])
def test_a_bad_mount_names_its_key(mount, match):
    with pytest.raises(S.ScenarioError, match=match):
        S.loads(ARM.replace("{mount}", mount), source="<mount>")


def test_a_run_with_a_mount_can_be_replayed_from_its_folder(tmp_path):
    from kinstack import export as E

    sc = S.loads(ARM.replace("{mount}", ", mount = { xyz = [0.1, 0, 0] }"), source="<mount>")
    run_scenario(sc, out_dir=tmp_path, plots=False)
    arrays, scene = E.load_run(tmp_path)
    robot = E.robot_of(scene)
    k = len(arrays["t"]) - 1
    assert np.allclose(robot.ee_pose(arrays["eta"][k], arrays["q"][k])[:3, 3], arrays["tip"][k], atol=1e-12)


def test_run_takes_set_like_sweep(tmp_path):
    proc = cli("run", "obstacle", "--no-plots", "--out", tmp_path, "--set", "simulation.duration=0.5",
               "--set", "controller.saturation=priority", "--set", "tasks[0].radius=0.08")
    assert proc.returncode in (0, 1) and "kinstack: error" not in proc.stderr, proc.stderr
    import json

    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["duration"] == 0.5
    bad = cli("run", "obstacle", "--no-plots", "--out", tmp_path, "--set", "nowhere[3].x=1")
    assert bad.returncode == 1 and "--set nowhere[3].x: not a key of the scenario" in bad.stderr
    bad = cli("run", "obstacle", "--no-plots", "--out", tmp_path, "--set", "tasks[0].radius=-1")
    assert bad.returncode == 1 and "tasks[0]" in bad.stderr and "Traceback" not in bad.stderr


def test_export_model_states_its_default_base_and_takes_a_mount(tmp_path):
    proc = cli("export-model", "planar3", "--tip", "ee", "--name", "arm", "--out", tmp_path / "a.hpp")
    assert proc.returncode == 0 and "base 'fixed' (the default" in proc.stdout
    proc = cli("export-model", "planar3", "--tip", "ee", "--base", "planar", "--name", "arm",
               "--mount", "0.1", "0", "0.2", "0", "0", "0.5", "--out", tmp_path / "b.hpp")
    assert proc.returncode == 0 and "the default" not in proc.stdout, proc.stderr
    text = (tmp_path / "b.hpp").read_text()
    assert "--mount 0.1 0.0 0.2 0.0 0.0 0.5" in text and "BaseAxis::Yaw, BaseAxis::X, BaseAxis::Y" in text
    # The mount is in the header: the body frame comes first, the root at the mount.
    assert 'frames[0].name = "body"' in text


def test_the_floating_base_moves_the_body_as_commanded():
    base = B.Floating()
    eta = np.array([0.0, 0.0, 0.0, 0.2, -0.1, 0.4])
    zeta = np.array([0.3, -0.2, 0.1, 1.0, 0.5, -0.25])  # yaw, pitch, roll rates, then body velocities
    u = base.command(zeta, eta)
    v, w = base.twist(u, eta)
    assert np.allclose(v, zeta[3:]) and np.allclose(B.quasi_velocities(base.axes, v, w, eta), zeta)
    limited = B.Floating(max_linear=0.5).command(zeta, eta)
    assert np.max(np.abs(limited[:3])) == pytest.approx(0.5) and np.allclose(limited / np.linalg.norm(limited), u / np.linalg.norm(u))
    with pytest.raises(kinstack.InvalidArgumentError, match="max_linear must be > 0"):
        B.Floating(max_linear=0.0)


def test_a_floating_robot_without_a_base_table_is_an_error_not_a_fixed_plant(tmp_path):
    text = 'robot = "bluerov2_alpha"\n[initial]\n[[tasks]]\ntype = "position"\n[[goals]]\noffset = [0.1, 0, 0]\n[simulation]\nduration = 5.0\n'
    with pytest.raises(S.ScenarioError, match=r"robot 'bluerov2_alpha' is a vehicle \(base preset 'floating'\), but the "
                                              r"scenario has no \[base\] table"):
        S.loads(text, source="<b>")
    # With the ideal floating base it reaches the goal, moving the vehicle ...
    log, summary = run_scenario(S.loads(text + '[base]\nmodel = "floating"\n', source="<b>"), plots=False)
    assert summary["converged"] and summary["base_path_length"] > 0.05
    # ... and held still on purpose it is the fixed arm.
    sc = S.loads(text + '[base]\nmodel = "fixed"\n', source="<b>")
    assert sc.robot.base_axes == [] or tuple(sc.robot.base_axes) == ()


def test_the_planar_preset_name_is_a_base_model_too():
    text = 'robot = "youbot"\n[base]\nmodel = "planar"\n[initial]\n[[tasks]]\ntype = "position"\n[[goals]]\noffset = [0.3, 0, 0]\n' \
           '[simulation]\nduration = 1.0\n'
    sc = S.loads(text, source="<planar>")
    assert isinstance(sc.base, B.Mecanum) and tuple(sc.robot.base_axes) == ("yaw", "x", "y")


def test_a_joint_limit_table_takes_its_own_limits():
    text = 'robot = "planar3"\n[initial]\nq = [0.2, 0.4, 0.4]\n[[tasks]]\ntype = "joint_limit"\njoints = [0, "joint2"]\n' \
           'activation = 0.05\ndeactivation = 0.1\nlower = [-0.5, -0.25]\nupper = 0.6\n[[tasks]]\ntype = "position"\n' \
           '[[goals]]\noffset = [0.3, 0.3, 0]\n[simulation]\nduration = 1.0\n'
    sc = S.loads(text, source="<limits>")
    limits = [t for t in sc.tasks if isinstance(t, kinstack.tasks.JointLimit)]
    assert [(t.lower, t.upper) for t in limits] == [(-0.5, 0.6), (-0.25, 0.6)]
    with pytest.raises(S.ScenarioError, match=r"tasks\[0\].lower: expected 2 numbers"):
        S.loads(text.replace("lower = [-0.5, -0.25]", "lower = [-0.5]"), source="<limits>")
    with pytest.raises(S.ScenarioError, match=r"tasks\[0\].upper: must be above lower for every joint"):
        S.loads(text.replace("upper = 0.6", "upper = -0.9"), source="<limits>")
