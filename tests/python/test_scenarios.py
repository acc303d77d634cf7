"""Every shipped scenario runs and meets its own goals; outputs are readable; bad files are refused."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import matplotlib.image
import numpy as np
import pytest
from PIL import Image

import kinstack
from conftest import ROOT
from kinstack import runner
from kinstack import scenario as S

SCENARIOS = sorted(p.stem for p in (ROOT / "scenarios").glob("*.toml"))
REQUIRED = {"joint_limits", "obstacle", "flagship", "kobuki_swift", "youbot", "car_arm", "thruster_failure"}


def test_the_required_scenarios_are_shipped():
    assert REQUIRED <= set(SCENARIOS)
    assert set(S.list_scenarios()) == set(SCENARIOS)  # the installed copies are the repository's
    for name in SCENARIOS:
        assert (S.SCENARIO_DIR / f"{name}.toml").read_text() == (ROOT / "scenarios" / f"{name}.toml").read_text()


@pytest.mark.parametrize("name", SCENARIOS)
def test_scenario_meets_its_own_goals(name):
    sc = S.load(ROOT / "scenarios" / f"{name}.toml")
    log, summary = runner.run(sc)
    assert summary["problems"] == [], summary
    assert summary["converged"], summary
    assert summary["max_joint_limit_violation"] == 0.0
    if summary["min_obstacle_clearance"] is not None:
        assert summary["min_obstacle_clearance"] > 0.0
    assert np.isfinite(log.zeta).all()
    # No chatter: no set task switches more than 0.5 times per second on average.
    assert max(summary["activation_switches"].values(), default=0) <= 0.5 * summary["duration"], summary["activation_switches"]
    # The set tasks of the scenario were exercised where the scenario is about them.
    if name in ("joint_limits",):
        assert sum(v for k, v in summary["activation_switches"].items() if k.startswith("joint_limit")) > 0
    if name in ("obstacle", "flagship", "youbot"):
        assert sum(v for k, v in summary["activation_switches"].items() if k.startswith("obstacle")) > 0


def test_thruster_failure_really_fails_a_thruster():
    sc = S.load(ROOT / "scenarios" / "thruster_failure.toml")
    log, summary = runner.run(sc)
    failed = sc.base.actuator_names.index("thruster_hfl")
    after = log.t >= 8.0
    assert np.any(np.abs(log.actuators[~after, failed]) > 1e-6)
    assert np.all(log.actuators[after, failed] == 0.0)
    assert summary["converged"] and summary["time_to_converge"] > 8.0
    # The log keeps the event and the thrust limits; the plot shows them.
    assert log.events == [(8.0, "fail_thruster(thruster_hfl)")]
    assert np.all(log.actuator_limits == sc.base.max_thrust)
    assert np.all(np.abs(log.actuators) <= log.actuator_limits + 1e-9)


def test_actuator_plot_shows_the_thrusts_and_the_failure(tmp_path):
    from kinstack import plots as P

    sc = S.load("thruster_failure")
    log, _ = runner.run(sc, duration=10.0)
    path = P.plot_actuators(log, tmp_path / "actuators.png", "thruster_failure")
    with Image.open(path) as image:
        assert image.size[0] > 500
    paths = [p.name for p in P.plot_all(log, sc.robot, tmp_path / "all", animation=False)]
    assert "actuators.png" in paths
    fixed = runner.run(S.load("joint_limits"), duration=1.0)[0]  # no actuators: no plot
    assert "actuators.png" not in [p.name for p in P.plot_all(fixed, S.load("joint_limits").robot, tmp_path / "f", animation=False)]


def test_the_conflict_report_is_logged_and_summarised():
    # The flagship's one-row obstacle takes the radial direction from the position task while it
    # is active: the position task is rank deficient (2 of 3) then, and only then has a residual.
    sc = S.load("flagship")
    log, summary = runner.run(sc, duration=12.0)
    pos = log.task_names.index("position")
    obstacle = log.task_names.index("obstacle[0]")
    on = log.activations[:, obstacle] != 0
    assert on.any() and (~on).any()
    assert np.all(log.task_ranks[on, pos] == 2) and np.all(log.task_deficient[on, pos])
    assert np.all(log.task_ranks[~on, pos] == 3) and not log.task_deficient[~on, pos].any()
    assert log.task_residuals[~on, pos].max() < 1e-9 < log.task_residuals[on, pos].max()
    worst = summary["worst_conflict"]
    k = int(np.argmax(log.task_residuals[:, pos]))
    assert worst == {"task": "position", "time": float(log.t[k]), "residual": float(log.task_residuals[k, pos]),
                     "rank": 2, "rank_deficient": True}


def test_outputs_are_written_and_readable(tmp_path):
    log, summary = runner.run("joint_limits", out_dir=tmp_path, duration=8.0)
    data = json.loads((tmp_path / "summary.json").read_text())
    for key in ("final_position_error", "min_obstacle_clearance", "max_joint_limit_violation", "activation_switches",
                "base_path_length", "duration", "converged", "time_to_converge"):
        assert key in data
    assert data["duration"] == 8.0 and data["min_obstacle_clearance"] is None
    for png in ("errors", "activations", "conflicts", "joints", "velocities", "paths_top", "paths_3d"):
        image = matplotlib.image.imread(tmp_path / f"{png}.png")
        assert image.shape[0] > 200 and image.shape[1] > 200 and image.std() > 0.01
    with Image.open(tmp_path / "animation.gif") as gif:
        assert gif.n_frames > 10
    assert np.load(tmp_path / "log.npz")["q"].shape == (800, 3)


def test_cli_list_and_run(tmp_path):
    out = subprocess.run([sys.executable, "-m", "kinstack.cli", "list"], capture_output=True, text=True, check=True).stdout
    for name in REQUIRED:
        assert name in out
    proc = subprocess.run([sys.executable, "-m", "kinstack.cli", "run", "obstacle", "--out", str(tmp_path)],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "converged:                 True" in proc.stdout
    assert json.loads((tmp_path / "summary.json").read_text())["converged"] is True
    assert (tmp_path / "paths_top.png").exists() and not (tmp_path / "animation.gif").exists()
    bad = subprocess.run([sys.executable, "-m", "kinstack.cli", "run", "nowhere"], capture_output=True, text=True)
    assert bad.returncode == 1 and "unknown scenario 'nowhere'" in bad.stderr and "Traceback" not in bad.stderr


BASE = """
robot = "planar3"
[initial]
q = [0.3, 0.3, 0.3]
[[tasks]]
type = "position"
[[goals]]
position = [0.5, 0.5, 0.0]
[simulation]
duration = 1.0
"""


def write(tmp_path, text):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    "edit, match",
    [
        (lambda t: t + "\nspeed = 3\n", r"speed: unknown key; valid keys here:"),
        (lambda t: t.replace('type = "position"', 'type = "position"\nweight = 2'), r"tasks\[0\].weight: unknown key"),
        (lambda t: t.replace('robot = "planar3"', 'robot = "r2d2"'), r"robot: unknown value 'r2d2'; expected one of:.*planar3"),
        (lambda t: t.replace('type = "position"', 'type = "teleport"'), r"tasks\[0\].type: unknown value 'teleport'"),
        (lambda t: t.replace('type = "position"', 'type = ["position"]'), r"tasks\[0\].type: expected a string"),
        (lambda t: t.replace("duration = 1.0", 'duration = "long"'), r"simulation.duration: expected a number, received 'long'"),
        (lambda t: t.replace("duration = 1.0", "duration = -1.0"), r"simulation.duration: expected a number > 0"),
        (lambda t: t.replace("q = [0.3, 0.3, 0.3]", "q = [0.3, 0.3]"), r"initial.q: expected 3 numbers, received 2"),
        (lambda t: t.replace("position = [0.5, 0.5, 0.0]", "position = [0.5, 0.5, 0.0]\noffset = [0, 0, 0]"), r"goals\[0\]: give exactly one"),
        (lambda t: t + '\n[[tasks]]\ntype = "joint_limit"\nactivation = 0.2\ndeactivation = 0.1\n',
         r"tasks\[1\].deactivation: must be greater than activation"),
        (lambda t: t + '\n[[tasks]]\ntype = "obstacle"\ncenter = [0, 0, 0]\nradius = 0.3\nactivation = 0.2\ndeactivation = 0.4\n',
         r"tasks\[1\]: expected radius < activation < deactivation"),
        (lambda t: t + '\n[[tasks]]\ntype = "joint_position"\njoint = "elbow"\ntarget = 0.0\n', r"tasks: .*unknown joint 'elbow'"),
        (lambda t: t.replace("[simulation]", "[simulation]\ncontrol_rate = 30.0"), r"simulation.plant_rate: must be an integer multiple"),
        (lambda t: t + '\n[base]\nmodel = "hovercraft"\n', r"base.model: unknown value 'hovercraft'"),
        (lambda t: t + '\n[base]\nmodel = "mecanum"\ngrip = 2.0\n', r"base.grip: unknown parameter of base model 'mecanum'"),
        (lambda t: t + "\n[[events]]\ntime = 1.0\naction = \"fail_thruster\"\nthruster = 0\n", r"events\[0\].action: fail_thruster needs"),
        (lambda t: "tasks = 3\n" + t.split("[[tasks]]")[0] + "[simulation]\nduration = 1.0\n", r"tasks: expected a non-empty array"),
        (lambda t: "this is = not [toml", r"invalid TOML"),
    ],
)
def test_bad_scenario_files_name_file_key_and_expectation(tmp_path, edit, match):
    path = write(tmp_path, edit(BASE))
    with pytest.raises(S.ScenarioError, match=match) as info:
        S.load(path)
    assert str(path) in str(info.value)
    assert isinstance(info.value, kinstack.InvalidArgumentError)


def test_missing_scenario_file(tmp_path):
    with pytest.raises(kinstack.FileError, match="does not exist"):
        S.load(tmp_path / "none.toml")


def test_base_sample_is_valid(tmp_path):
    sc = S.load(write(tmp_path, BASE))
    assert sc.robot.n_joints == 3 and sc.duration == 1.0


def test_summarize_on_a_synthetic_log():
    # summarize() written out on a log made by hand: the figures are the ones the arrays say.
    from kinstack.sim import Log

    sc = S.load("obstacle")
    steps, n_tasks = 5, len(sc.tasks)
    lim = np.array([[-1.0, 1.0], [-1.0, 1.0], [-np.inf, np.inf]])
    log = Log(
        t=np.arange(steps) * 0.1,
        eta=np.zeros((steps, 6)) + np.arange(steps)[:, None] * np.array([1.0, 0, 0, 0, 0, 0]),
        q=np.zeros((steps, 3)),
        zeta=np.array([[0.1, -0.7, 0.2]] * steps),
        actuators=np.zeros((steps, 0)),
        task_errors=np.zeros((steps, n_tasks)),
        activations=np.array([[0] * n_tasks, [1] * n_tasks, [1] * n_tasks, [0] * n_tasks, [0] * n_tasks]),
        tip=np.array([[0, 0, 0], [0, 1, 0], [0, 1, 1], [0, 1, 1], [0, 1, 1]], dtype=float),
        clearances=np.array([[0.5], [0.2], [-0.01], [0.3], [0.4]]),  # a sub-step inside the sphere at step 2
        limit_margins=np.array([[0.5, 0.5, np.inf], [0.1, 0.4, np.inf], [0.2, -0.03, np.inf], [0.3, 0.3, np.inf], [0.3, 0.3, np.inf]]),
        goal_error=np.array([1.0, 0.5, 0.1, 0.5 * sc.tolerance, 0.1 * sc.tolerance]),
        goal_index=np.zeros(steps, dtype=int),
        task_ranks=np.zeros((steps, n_tasks), dtype=int),
        task_residuals=np.zeros((steps, n_tasks)),
        task_min_singular_values=np.zeros((steps, n_tasks)),
        task_deficient=np.zeros((steps, n_tasks), dtype=bool),
        task_names=[t.name for t in sc.tasks],
        joint_limits=lim,
    )
    summary = runner.summarize(log, sc)
    assert summary["min_obstacle_clearance"] == -0.01
    assert summary["max_joint_limit_violation"] == pytest.approx(0.03)
    assert summary["final_position_error"] == 0.1 * sc.tolerance
    assert summary["base_path_length"] == pytest.approx(4.0)
    assert summary["tip_path_length"] == pytest.approx(2.0)
    assert summary["max_speed"] == pytest.approx(0.7)
    assert summary["converged"] and summary["time_to_converge"] == pytest.approx(0.3)
    assert all(v == 2 for k, v in summary["activation_switches"].items())
    assert summary["worst_conflict"] is None


def test_safety_figures_come_from_the_plant_sub_steps():
    # Between two control steps the plant moves on: the logged clearance of a control step is the
    # least over its sub-steps, so it is never larger than the control-step value alone.
    sc = S.load("obstacle")
    log, summary = runner.run(sc, duration=6.0)
    tips = log.tip
    (center, radius, _, _), = log.obstacles
    at_control_steps = np.linalg.norm(tips - center, axis=1) - radius
    assert np.all(log.clearances[:, 0] <= at_control_steps + 1e-12)
    assert np.any(log.clearances[:, 0] < at_control_steps - 1e-6)  # the sub-steps did go closer
    assert summary["min_obstacle_clearance"] == pytest.approx(log.clearances.min())


FLAGSHIP_TEXT = (ROOT / "scenarios" / "flagship.toml").read_text()
THRUSTER_TEXT = (ROOT / "scenarios" / "thruster_failure.toml").read_text()


@pytest.mark.parametrize(
    "text, match",
    [
        (THRUSTER_TEXT.replace('layout = "thruster_auv_arm"', "thrusters = 5"), r"base.thrusters: expected an array of tables"),
        (THRUSTER_TEXT.replace('layout = "thruster_auv_arm"', 'layout = "thruster_auv_arm"\naxes = 5'), r"base.axes: expected a non-empty array"),
        (THRUSTER_TEXT.replace('layout = "thruster_auv_arm"', 'layout = "thruster_auv_arm"\naxes = []'), r"base.axes: expected a non-empty array"),
        (THRUSTER_TEXT.replace("max_thrust = 30.0", 'max_thrust = "x"'), r"base.max_thrust: expected a number"),
        (FLAGSHIP_TEXT + '\n[expect]\nmax_final_error = "x"\n', r"expect.max_final_error: expected a number, received 'x'"),
        (FLAGSHIP_TEXT + "\n[expect]\nconverged = 1\n", r"expect.converged: expected true or false"),
        (FLAGSHIP_TEXT.replace("rate = 0.5                  # [rad/s]", "hold = 1"), r"tasks\[\d\].hold: expected true or false"),
        (FLAGSHIP_TEXT.replace("duration = 40.0", "duration = 0.001"), r"simulation.duration: 0.001 s at 50.0 Hz is less than one control step"),
        (FLAGSHIP_TEXT.replace("duration = 40.0", "duration = 1e7"), r"more than 1e\+07 control steps"),
        (FLAGSHIP_TEXT.replace("plant_rate = 500.0", "plant_rate = 5e6"), r"simulation.plant_rate: must be an integer multiple"),
        ("x = " + "[" * 5000 + "]" * 5000 + "\n", r"TOML nested more than 32 levels deep"),
    ],
)
def test_bad_scenario_values_are_named_before_anything_runs(text, match):
    with pytest.raises(S.ScenarioError, match=match):
        S.loads(text, "'bad.toml'", ROOT / "scenarios")


def test_joint_limits_that_hold_their_boundary_from_a_scenario():
    sc = S.loads(FLAGSHIP_TEXT.replace("rate = 0.5                  # [rad/s]", "rate = 0.5\nhold = true"),
                 "'hold.toml'", ROOT / "scenarios")
    limits = [t for t in sc.tasks if isinstance(t, kinstack.tasks.JointLimit)]
    assert limits and all(t.hold for t in limits)
    assert not any(t.hold for t in S.load("flagship").tasks if isinstance(t, kinstack.tasks.JointLimit))


def test_bad_scenario_files_get_clear_errors(tmp_path):
    with pytest.raises(kinstack.FileError, match="is a directory, not a scenario file"):
        S.load(tmp_path)
    bad = tmp_path / "latin1.toml"
    bad.write_bytes(b'name = "\xff\xfe"\n')
    with pytest.raises(S.ScenarioError, match=r"not UTF-8 text \(byte 8"):
        S.load(bad)
    out = subprocess.run([sys.executable, "-m", "kinstack.cli", "run", "flagship", "--duration", "1e-9", "--out", str(tmp_path / "o")],
                         capture_output=True, text=True)
    assert out.returncode != 0 and "less than one control step" in out.stderr and "Traceback" not in out.stderr
    out = subprocess.run([sys.executable, "-m", "kinstack.cli", "run", str(tmp_path)], capture_output=True, text=True)
    assert out.returncode != 0 and "is a directory" in out.stderr and "Traceback" not in out.stderr


def test_plots_make_their_folder_and_show_renamed_set_tasks(tmp_path):
    from kinstack import plots as P

    sc = S.load("obstacle")
    for t in sc.tasks:
        if t.name.startswith("obstacle"):
            t.name = "rock"
    log, _ = runner.run(sc, duration=6.0)
    paths = P.plot_all(log, sc.robot, tmp_path / "not" / "yet", animation=False)  # folder made on the way
    assert all(p.exists() for p in paths)
    import matplotlib.pyplot as plt

    assert "rock" in log.task_names and np.any(log.activations[:, log.task_names.index("rock")] != 0)
    plt.close("all")


def test_uvms_intervention_holds_every_set_task_and_each_was_active():
    """The intervention scenario: every set task (joint limits, altitude, attitude, hull and
    link clearances, field of view, manipulability) stays in its safe set at every plant
    sub-step, and each one was active at some point (none holds vacuously)."""
    sc = S.load("uvms_intervention")
    log, summary = runner.run(sc)
    assert summary["problems"] == [] and summary["converged"], summary
    set_tasks = [i for i, t in enumerate(sc.tasks) if t.kind == "set"]
    kinds = {type(sc.tasks[i]).__name__ for i in set_tasks}
    assert {"JointLimit", "Altitude", "HorizontalAttitude", "Clearance", "FieldOfView", "Manipulability"} <= kinds
    for i in set_tasks:
        name = sc.tasks[i].name
        assert np.nanmin(log.task_margins[:, i]) >= 0.0, name
        assert np.any(log.activations[:, i] != 0), f"{name} was never active"
    # Clearances of the hull, both sides, and of the forearm.
    assert {"clearance[hull_starboard|wall]", "clearance[hull_port|wall_port]", "clearance[forearm|rock]"} <= set(
        summary["min_clearance"])
    # The summary's figures, against the log and against geometry written out here.
    altitude = 6.0 - log.eta[:, 2]  # NED: the seabed plane is z = 6 m
    assert summary["min_altitude"] <= altitude.min() + 1e-12 and summary["min_altitude"] >= 0.45
    assert summary["min_altitude"] == pytest.approx(altitude.min(), abs=0.01)
    tilt = np.array([np.arccos(np.clip(kinstack.geometry.rotation_rpy(*e[3:])[2, 2], -1, 1)) for e in log.eta])
    assert tilt.max() <= summary["max_tilt"] + 1e-12 <= 0.2 + 1e-12
    robot = sc.robot
    starboard = [max((robot.frame_pose(e, q, "bluerov2") @ np.array([x, 0.16, 0, 1]))[1] for x in (-0.1, 0.1)) + 0.13
                 for e, q in zip(log.eta, log.q)]
    assert summary["min_clearance"]["clearance[hull_starboard|wall]"] <= 0.47 - max(starboard) + 1e-9
    assert 0 < summary["min_manipulability"] and summary["max_view_angle"] <= 0.45
    for key in ("min_clearance", "min_altitude", "max_tilt", "min_manipulability", "max_view_angle"):
        assert summary[key] is not None


def test_scenario_whole_body_keys_are_checked(tmp_path):
    text = (ROOT / "scenarios" / "uvms_intervention.toml").read_text()
    for edit, match in [
        (text.replace('link = "alpha_link3"', 'link = "elbow"'), r"bodies\[3\].link: unknown frame 'elbow'"),
        (text.replace('obstacles = ["rock"]', 'obstacles = ["boulder"]'), r"obstacles: unknown obstacle or body 'boulder'"),
        (text.replace('seabed = "seabed"', 'seabed = "rock"'), r"seabed: 'rock' is a sphere; the seabed must be a plane"),
        (text.replace('shape = "plane"\nnormal = [0.0, 0.0, -1.0]', 'shape = "cone"\nnormal = [0.0, 0.0, -1.0]'),
         r"obstacles\[0\].shape: unknown value 'cone'"),
        (text.replace('max_tilt = 0.2 ', 'max_tilt = 0.1 '), r"horizontal_attitude: expected deactivation < activation < limit"),
        (text.replace('radius = 0.1\n', 'radius = -0.1\n'), r"obstacles\[1\].radius: expected a number >= 0"),
    ]:
        path = tmp_path / "s.toml"
        path.write_text(edit)
        with pytest.raises(S.ScenarioError, match=match):
            S.load(path)


@pytest.mark.parametrize("name, body, pair, depth", [("flagship", "hull", "clearance[hull|rock]", 0.02),
                                                     ("youbot", "wrist", "clearance[wrist|pipe]", 0.01)])
def test_whole_body_clearance_is_what_keeps_the_body_out(name, body, pair, depth):
    """The flagship's hull and the youBot's wrist: with the clearance task the body stays clear
    and the task was active; without it (same stack otherwise) the body goes into the obstacle
    (by more than ``depth`` [m]), while the tip (protected before, or never threatened) would not
    tell."""
    text = (ROOT / "scenarios" / f"{name}.toml").read_text()
    log, summary = runner.run(S.loads(text, base_dir=ROOT / "scenarios"))
    assert summary["min_clearance"][pair] > 0.0 and summary["set_tasks"][pair]["active_steps"] > 0
    blocks = text.split("[[tasks]]")
    without = S.loads("[[tasks]]".join(b for b in blocks if 'type = "clearance"' not in b), base_dir=ROOT / "scenarios")
    log, _ = runner.run(without)
    sc = S.loads(text, base_dir=ROOT / "scenarios")
    probe = next(t for t in sc.tasks if t.name == pair)
    watch = kinstack.TaskPriority(without.robot, [kinstack.tasks.Clearance(probe.body, probe.obstacle, 0.05, 0.1)])
    worst = min(watch.margins(e, q)[0] for e, q in zip(log.eta, log.q))
    assert worst < -depth, f"{body} clearance without the task: {worst}"


def test_a_pose_task_follows_the_goals_position_and_rpy():
    """The last pose task follows the goals: a goal's position moves the target (the orientation
    kept), a goal with rpy sets the orientation too."""
    text = """
robot = "arm7"
[initial]
q = [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8]
[controller]
max_velocity = 1.0
[[tasks]]
type = "pose"
gain = 2.0
[[goals]]
offset = [0.05, 0.05, -0.05]
[[goals]]
offset = [0.0, -0.05, 0.0]
rpy = [3.14159, 0.0, 0.3]
[simulation]
duration = 10.0
tolerance = 0.001
"""
    sc = S.loads(text)
    R0 = sc.robot.ee_pose(sc.eta0, sc.q0)[:3, :3]
    log, summary = runner.run(sc)
    assert summary["converged"] and summary["goals_reached"] == 2, summary
    T = sc.robot.ee_pose(log.eta[-1], log.q[-1])
    np.testing.assert_allclose(T[:3, 3], log.goals[1], atol=2e-3)
    np.testing.assert_allclose(T[:3, :3], kinstack.geometry.rotation_rpy(3.14159, 0.0, 0.3), atol=2e-3)
    assert not np.allclose(R0, T[:3, :3], atol=1e-2)
    with pytest.raises(S.ScenarioError, match="a goal with rpy needs a pose task"):
        S.loads(text.replace('type = "pose"', 'type = "position"'))


def test_the_animation_draws_the_bodies_and_depth_downwards(tmp_path):
    """The GIF draws the collision bodies at their size and NED depth downwards; the log knows
    the robot bodies, the world shapes and whether z points down."""
    from kinstack import plots as P

    sc = S.load("uvms_intervention")
    log, _ = runner.run(sc, duration=2.0)
    assert log.z_down and not runner.run(S.load("youbot"), duration=0.1)[0].z_down
    assert [b[0] for b in log.robot_bodies] == ["bluerov2", "bluerov2", "alpha_link3"]
    assert {s["name"] for s in log.world_shapes} == {"seabed", "wall", "wall_port", "rock"}
    path = P.animate(log, sc.robot, tmp_path / "a.gif", "uvms", frames=5)
    with Image.open(path) as gif:
        assert gif.n_frames == 5 and gif.size[0] >= 1000
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    patches = P._body_patches(ax, sc.robot, log.eta[0], log.q[0], log.robot_bodies, 0, 1)
    assert len(patches) == len(log.robot_bodies)
    plt.close(fig)
    assert S.loads('robot = "planar3"\nworld = "ned"\n[initial]\nq = [0.1, 0.1, 0.1]\n[[tasks]]\ntype = "position"\n'
                   '[simulation]\nduration = 0.1\n').z_down


def test_the_scenario_reference_is_generated_from_the_schema():
    """docs/scenario_reference.md is what `python -m kinstack.scenario_reference` prints, and that
    fails on a schema key without a description: the reference cannot drift from the loader."""
    from kinstack import scenario_reference as R

    assert (ROOT / "docs" / "scenario_reference.md").read_text() == R.markdown(), \
        "docs/scenario_reference.md is stale: run python -m kinstack.scenario_reference > docs/scenario_reference.md"
    for kind, keys in S.TASK_KEYS.items():
        assert all(f"`{k}`" in R.markdown().split(f'### `type = "{kind}"`')[1].split("###")[0] for k in keys)
    saved = dict(S.EXPECT_KEYS)
    try:
        S.EXPECT_KEYS["surprise"] = False
        with pytest.raises(KeyError, match="'surprise'.*no description"):
            R.markdown()
        from kinstack.scenario import schema

        with pytest.raises(KeyError, match=r"\['surprise'\] of table 'expect' have no description"):
            schema._check_documented()  # what runs at import
    finally:
        S.EXPECT_KEYS.clear()
        S.EXPECT_KEYS.update(saved)
