"""kinstack.mujoco: the MuJoCo plant against physics' own laws (buoyancy, momentum, damping's
closed form), MuJoCo's kinematics against kinstack's, its contacts as a check that can fail, and
the shipped scenarios under MuJoCo. MuJoCo is a test dependency: these tests fail, not skip,
when it is missing."""

from __future__ import annotations

import math
import warnings

import mujoco  # noqa: F401 (an oracle: missing, the suite fails here)
import numpy as np
import pytest

import kinstack
from kinstack import scenario as S
from kinstack.bases import ThrusterVehicle
from kinstack.mujoco import MujocoPlant, PhysicsOptions, build_scene, contacts_along
from kinstack.mujoco.mjcf import robot_from_mjcf
from kinstack.mujoco.model import MeshFallbackWarning
from kinstack.robots import load_robot
from kinstack.sim import simulate, simulate_scenario

UNMODELLED: set = set()  # every shipped scenario's base has a MuJoCo model


def _quiet_scene(*args, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MeshFallbackWarning)
        return build_scene(*args, **kw)


def _thruster_vehicle(rate=500.0, **physics):
    """The thruster_failure scenario's robot and thrusters, as a MuJoCo plant at `rate` [Hz]."""
    sc = S.load("thruster_failure")
    scene = _quiet_scene(sc.robot, sc.base, [], sc.eta0, rate, PhysicsOptions(z_down=True, **physics))
    return sc, scene, MujocoPlant(scene, sc.robot, sc.base, sc.eta0, sc.q0)


def _hold(plant, robot, seconds, dt=0.002, zeta=None):
    """Runs the plant with a held command (zero by default); the last measured state."""
    zeta = np.zeros(robot.dof) if zeta is None else zeta
    states = np.zeros((int(round(seconds / dt)), 6 + robot.n_joints))
    eta = plant.eta()
    q = states[0, 6:] * 0 + plant.data.qpos[plant.scene.joint_qpos]
    plant.command(zeta, eta, q)
    plant.advance(None, dt, states)
    return states


def test_a_neutrally_buoyant_vehicle_with_a_zero_command_holds_its_depth():
    sc, scene, plant = _thruster_vehicle()
    states = _hold(plant, sc.robot, 10.0)
    assert np.abs(states[:, 2] - sc.eta0[2]).max() < 1e-3  # [m] over 10 s
    assert np.abs(states[:, 3:5]).max() < 1e-3  # level: the centre of buoyancy above the centre of mass
    # Not vacuous: with 2 % less buoyancy it sinks (NED: z grows), with 2 % more it rises.
    for buoyancy, sign in ((0.98, 1.0), (1.02, -1.0)):
        sc, scene, plant = _thruster_vehicle(buoyancy=buoyancy)
        states = _hold(plant, sc.robot, 10.0)
        assert sign * (states[-1, 2] - sc.eta0[2]) > 0.1


def test_a_tilted_vehicle_rights_itself_from_its_centre_of_buoyancy():
    rolls = {}
    for offset in (0.05, 0.0):  # [m] the centre of buoyancy above the centre of mass, and at it
        sc, scene, plant = _thruster_vehicle(buoyancy_offset=offset)
        eta0 = sc.eta0.copy()
        eta0[3] = 0.3  # [rad] roll
        plant = MujocoPlant(scene, sc.robot, sc.base, eta0, sc.q0)
        rolls[offset] = _hold(plant, sc.robot, 20.0)[:, 3]
    assert abs(rolls[0.05][-1]) < 0.01
    assert abs(rolls[0.0][-1]) > 0.2  # no metacentric height, no restoring moment (not vacuous)


def test_a_floating_vehicle_whose_arm_swings_conserves_the_systems_momentum():
    """No thrust, no drag, no gravity: the arm's servos are internal forces, so the linear and
    angular momentum of the whole robot stay zero while the vehicle moves in reaction. (MuJoCo's
    4th-order Runge-Kutta: its semi-implicit Euler conserves momentum only to O(dt); no armature:
    MuJoCo's rotor inertia has no reaction on the vehicle.)"""
    sc, scene, plant = _thruster_vehicle(2000.0, linear_damping=(0.0,) * 6, joint_armature=0.0, joint_gain=0.2,
                                         joint_time_constant=1e6)  # (each servo's gain joint_gain: a soft swing)
    m, d = scene.model, plant.data
    m.opt.gravity[:] = 0.0
    m.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    root = scene.vehicle
    momentum, peak_rate = [], 0.0
    states = np.zeros((1, 6 + sc.robot.n_joints))
    for k in range(6000):  # 3 s of a swing of every joint
        zeta = np.zeros(sc.robot.dof)
        zeta[sc.robot.n_base:] = 1.0 * math.sin(2 * math.pi * k / 2000.0)
        plant.command(zeta, plant.eta(), d.qpos[scene.joint_qpos])
        plant.advance(None, 0.0005, states)
        mujoco.mj_subtreeVel(m, d)
        linear = d.subtree_linvel[root] * m.body_subtreemass[root]
        momentum.append(np.r_[linear, d.subtree_angmom[root]])
        peak_rate = max(peak_rate, float(np.abs(d.qvel[scene.joint_dof]).max()))
    momentum = np.array(momentum)
    assert np.abs(momentum).max() < 1e-6  # [kg m/s], [kg m^2/s]
    # Not vacuous: the arm swung, and the vehicle moved in reaction.
    assert peak_rate > 0.1  # [rad/s]
    moved = np.abs(states[0, :6] - sc.eta0)
    assert moved[:3].max() > 1e-4 and moved[3:].max() > 1e-4


def test_linear_damping_decays_the_vehicles_speed_as_the_closed_form_says():
    """Still water, no gravity, linear damping d on surge only: v(t) = v0 exp(-d t / m)."""
    d_surge = 60.0
    sc, scene, plant = _thruster_vehicle(linear_damping=(d_surge, 0, 0, 0, 0, 0), joint_gain=1e3)
    m, data = scene.model, plant.data
    m.opt.gravity[:] = 0.0
    data.qvel[0] = 0.5  # [m/s] world x = body x (level, heading 0)
    mass = float(m.body_subtreemass[scene.vehicle])
    states = _hold(plant, sc.robot, 2.0)
    x = states[:, 0] - sc.eta0[0]
    t = np.arange(1, len(x) + 1) * 0.002
    expected = 0.5 * mass / d_surge * (1 - np.exp(-d_surge * t / mass))
    assert np.abs(x - expected).max() < 2e-3 * expected[-1]


def test_mujocos_state_is_kinstacks_eta_and_its_tip_is_kinstacks_forward_kinematics():
    robot = load_robot("girona500_arm")
    eta0 = np.array([1.0, -2.0, 3.0, 0.2, -0.3, 2.9])
    q0 = np.array([0.3, -0.4, 0.9, 1.1])
    base = kinstack.bases.Girona500()
    scene = _quiet_scene(robot, base, [], eta0, 500.0, PhysicsOptions(z_down=True))
    plant = MujocoPlant(scene, robot, base, eta0, q0)
    np.testing.assert_allclose(plant.eta(), eta0, atol=1e-12)
    model, data = scene.model, plant.data
    compared = 0
    for name in robot.frame_names:  # every frame of kinstack's chain that is a MuJoCo body
        body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
        if body < 0:
            continue
        T = np.asarray(robot.frame_pose(eta0, q0, name))
        np.testing.assert_allclose(data.xpos[body], T[:3, 3], atol=1e-9, err_msg=name)
        np.testing.assert_allclose(data.xmat[body].reshape(3, 3), T[:3, :3], atol=1e-9, err_msg=name)
        compared += 1
    assert compared >= 6  # the vehicle, the camera, the arm's links and the tip


def test_a_failed_thruster_gives_no_thrust_in_mujoco():
    sc, scene, plant = _thruster_vehicle()
    zeta = np.zeros(sc.robot.dof)
    zeta[sc.robot.base_axes.index("x")] = 0.3
    plant.command(zeta, sc.eta0, sc.q0)
    thrusts = plant.data.ctrl[scene.base_actuators].copy()
    assert np.abs(thrusts[:4]).min() > 0.1  # each horizontal thruster pushes
    sc.base.fail(0)
    plant.command(zeta, sc.eta0, sc.q0)
    after = plant.data.ctrl[scene.base_actuators]
    assert after[0] == 0.0
    gear = scene.model.actuator_gear[scene.base_actuators, :3]  # each thruster's direction in MuJoCo
    np.testing.assert_allclose(gear.T @ after, gear.T @ thrusts, atol=1e-9)  # the others give the same force


def test_a_thruster_vehicles_velocity_loop_adds_the_measured_twists_error_to_the_allocation():
    """[mujoco] thruster_velocity_gain K: thrusts = allocation(D nu_cmd + K (nu_cmd - nu)) on
    MuJoCo's measured twist. The allocation is linear (no saturation here), so the thrusts for a
    command equal the open-loop thrusts for nu_cmd + (K / D) (nu_cmd - nu); with the vehicle at the
    commanded twist they are the open loop's; and from rest the commanded surge is reached
    (D + K) / D times sooner."""
    gain = (90.0, 0.0, 0.0, 0.0, 0.0, 20.0)  # body x [N s/m], yaw [N m s/rad]
    sc, scene, looped = _thruster_vehicle(thruster_velocity_gain=gain)
    _, _, open_loop = _thruster_vehicle()
    axes = list(sc.robot.base_axes)
    damping = dict(zip(axes, sc.base.damping))
    zeta = np.zeros(sc.robot.dof)
    zeta[axes.index("x")], zeta[axes.index("yaw")] = 0.2, 0.1
    for surge, yaw_rate in ((0.2, 0.1), (0.05, -0.03)):  # at the commanded twist, then off it
        looped.data.qvel[0], looped.data.qvel[5] = surge, yaw_rate  # level, heading 0: body axes = world axes
        looped.command(zeta, sc.eta0, sc.q0)
        shifted = zeta.copy()
        shifted[axes.index("x")] += gain[0] / damping["x"] * (0.2 - surge)
        shifted[axes.index("yaw")] += gain[5] / damping["yaw"] * (0.1 - yaw_rate)
        open_loop.command(shifted, sc.eta0, sc.q0)
        thrusts = looped.data.ctrl[scene.base_actuators]
        assert np.abs(thrusts).max() < sc.base.max_thrust  # unsaturated: the allocation is linear
        np.testing.assert_allclose(thrusts, open_loop.data.ctrl[scene.base_actuators], atol=1e-9)
    # From rest, a held surge command: time to 63 % of it, open loop against the loop.
    zeta[:] = 0.0
    zeta[axes.index("x")] = 0.2
    reached = {}
    for name, physics in (("open", {}), ("loop", {"thruster_velocity_gain": gain})):
        sc, scene, plant = _thruster_vehicle(**physics)
        speed = []
        for _ in range(400):  # 4 s, the command refreshed each 10 ms
            plant.command(zeta, plant.eta(), sc.q0)
            plant.advance(None, 0.002, np.zeros((5, 6 + sc.robot.n_joints)))
            speed.append(plant.data.qvel[0])
        reached[name] = 0.01 * np.argmax(np.asarray(speed) >= 0.63 * 0.2)
    assert reached["open"] > 0 and reached["loop"] > 0
    ratio = reached["open"] / reached["loop"]
    assert 0.7 * (damping["x"] + gain[0]) / damping["x"] < ratio < 1.3 * (damping["x"] + gain[0]) / damping["x"], reached


def test_a_velocity_loop_on_a_base_without_thrusters_is_a_named_error():
    robot = load_robot("girona500_arm")
    with pytest.raises(kinstack.InvalidArgumentError, match="mujoco.thruster_velocity_gain: only a thruster vehicle"):
        _quiet_scene(robot, kinstack.bases.Girona500(), [], np.zeros(6), 500.0,
                     PhysicsOptions(thruster_velocity_gain=(1.0, 0, 0, 0, 0, 0)))
    with pytest.raises(kinstack.InvalidArgumentError, match="mujoco.thruster_velocity_gain: expected finite values >= 0"):
        PhysicsOptions(thruster_velocity_gain=(-1.0, 0, 0, 0, 0, 0))


def _drone(max_tilt=0.3, **physics):
    """The drone_arm scenario's quadcopter with its arm as a MuJoCo plant (500 Hz), and a runner
    that holds body-velocity set-points (yaw rate, x, y, z) for some seconds, refreshed at 50 Hz:
    it returns eta, the world velocity of the vehicle and the rotor thrusts at each refresh."""
    sc = S.load("drone_arm")
    base = kinstack.bases.Multirotor(max_speed=1.0, max_tilt=max_tilt)
    scene = _quiet_scene(sc.robot, base, [], sc.eta0, 500.0, PhysicsOptions(**physics))
    plant = MujocoPlant(scene, sc.robot, base, sc.eta0, sc.q0)

    def fly(seconds, yaw_rate=0.0, x=0.0, y=0.0, z=0.0):
        zeta = np.zeros(sc.robot.dof)
        zeta[:4] = [yaw_rate, x, y, z]  # the multirotor's axes: yaw, x, y, z
        etas, velocities, thrusts = [], [], []
        for _ in range(int(round(seconds * 50))):
            eta = plant.eta()
            plant.command(zeta, eta, plant.data.qpos[scene.joint_qpos])
            plant.advance(None, 0.002, np.zeros((10, 6 + sc.robot.n_joints)))
            etas.append(plant.eta())
            velocities.append(plant.data.qvel[:3].copy())
            thrusts.append(plant.data.actuator_force[scene.base_actuators].copy())
        return np.array(etas), np.array(velocities), np.array(thrusts)

    return sc, scene, plant, fly


def test_a_multirotor_under_mujoco_hovers_on_its_rotors_and_moves_sideways_by_tilting():
    """No lift but the four rotors' (no gravity compensation on any body): with zero set-points
    the quadcopter holds its height and its thrusts add up to the robot's weight; asked to fly
    forward it pitches its thrust forward (pitch > 0, z up) and reaches the speed; with the tilt
    limited to 0.02 rad the same speed takes several times longer (the motion comes from the
    tilt, not vacuous)."""
    sc, scene, plant, fly = _drone()
    model = scene.model
    assert np.all(model.body_gravcomp == 0.0)
    weight = float(model.body_subtreemass[scene.vehicle]) * 9.81
    eta, _, thrusts = fly(3.0)
    assert np.abs(eta[:, 2] - sc.eta0[2]).max() < 0.03  # [m] the hover, its arm hanging
    assert thrusts[-1].sum() == pytest.approx(weight, rel=0.01) and (thrusts[-1] > 0).all()
    eta, v, thrusts = fly(4.0, x=0.5)
    assert eta[:50, 4].max() > 0.05 and np.abs(eta[:, 3]).max() < 0.02  # pitched forward, not rolled
    assert v[-1, 0] == pytest.approx(0.5, abs=0.02) and abs(v[-1, 1]) < 0.02
    assert thrusts.max() <= float(model.actuator_ctrlrange[scene.base_actuators[0], 1]) + 1e-9
    speed_time = {}
    for tilt in (0.3, 0.02):
        _, _, _, fly = _drone(max_tilt=tilt)
        fly(1.0)
        _, v, _ = fly(6.0, x=0.5)
        speed_time[tilt] = 0.02 * np.argmax(v[:, 0] >= 0.4)
    assert speed_time[0.3] > 0 and speed_time[0.02] > 3 * speed_time[0.3], speed_time
    with pytest.raises(kinstack.InvalidArgumentError, match="a multirotor under MuJoCo flies in a z-up world"):
        _quiet_scene(sc.robot, sc.base, [], sc.eta0, 500.0, PhysicsOptions(z_down=True))
    with pytest.raises(kinstack.InvalidArgumentError, match="mujoco.rotor_thrust_to_weight: expected more than 1"):
        PhysicsOptions(rotor_thrust_to_weight=0.9)


def _robot_obstacle(log) -> list:
    return [c for c in log.contacts if c["kind"] == "robot-obstacle"]


def test_the_flagships_arm_clearance_prevents_the_contact_mujoco_reports_without_it(tmp_path):
    """MuJoCo's contacts are an independent check of the clearance figures: with the arm's
    links in the clearance task the flagship reaches its goal and nothing touches the rock; with
    the hull alone kept clear (the scenario before MuJoCo showed the gap) the arm hits it."""
    warnings.simplefilter("ignore", MeshFallbackWarning)  # the hull's .dae: replaced by the hull capsule
    sc = S.load("flagship")
    log = simulate_scenario(sc, plant="mujoco")
    summary = kinstack.runner.summarize(log, sc)
    assert summary["converged"]
    assert _robot_obstacle(log) == []
    # the forearm's clearance acted (the upper arm's stays inactive on both plants: with servos
    # that track, MuJoCo's arm passes where the kinematic run's does)
    forearm = [i for i, t in enumerate(sc.tasks) if t.name == "clearance[forearm|rock]"]
    assert len(forearm) == 1 and np.count_nonzero(log.activations[:, forearm[0]]) > 50
    text = (S.SCENARIO_DIR / "flagship.toml").read_text()
    hull_only = tmp_path / "hull_only.toml"
    hull_only.write_text(text.replace('bodies = ["hull", "upper_arm", "forearm"]', 'bodies = ["hull"]'))
    sc = S.load(hull_only)
    assert [t.name for t in sc.tasks if t.name.startswith("clearance")] == ["clearance[hull|rock]"]
    log = simulate_scenario(sc, plant="mujoco")
    touched = {c["geoms"][0].split("/")[0] for c in _robot_obstacle(log)} | {c["geoms"][1].split("/")[0] for c in _robot_obstacle(log)}
    assert {"arm_link2", "arm_link3"} <= touched and "obstacle:rock" in touched
    # kinstack's own geometry agrees that the arm was not kept clear: MuJoCo poses the kinematic run too
    kin = simulate_scenario(sc)
    scene = _quiet_scene(sc.robot, sc.base, sc.tasks, sc.eta0, sc.plant_rate, PhysicsOptions(z_down=True))
    assert any(c["kind"] == "robot-obstacle" and c["max_penetration"] > 0.05 for c in contacts_along(scene, kin.eta, kin.q, kin.t))


@pytest.mark.parametrize("name", sorted(p.stem for p in S.SCENARIO_DIR.glob("*.toml")))
def test_every_shipped_scenario_runs_a_second_under_mujoco_and_records_its_contacts(name, tmp_path):
    import json

    if name in UNMODELLED:
        with pytest.raises(kinstack.InvalidArgumentError, match="has no MuJoCo model yet"):
            kinstack.runner.run(name, tmp_path, duration=1.0, plots=False, plant="mujoco")
        return
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MeshFallbackWarning)
        log, summary = kinstack.runner.run(name, tmp_path, duration=1.0, plots=False, plant="mujoco")
    written = json.loads((tmp_path / "summary.json").read_text())
    assert written["physics"]["engine"] == "mujoco" and written["physics"]["version"] == mujoco.__version__
    effort = written["physics"]["peak_effort"]
    assert effort["arm"] > 0 and (effort["base"] is None) == (name in ("joint_limits", "obstacle"))
    if name in ("kobuki_swift", "youbot"):  # on the ground: no tilt, no sinking
        assert np.abs(log.eta[:, 3:5]).max() < 0.02 and np.abs(log.eta[:, 2] - log.eta[0, 2]).max() < 0.01
    assert isinstance(written["contacts"], list)
    assert np.isfinite(log.eta).all() and np.isfinite(log.q).all()
    assert np.abs(np.diff(log.q, axis=0)).max() > 0 or np.abs(np.diff(log.eta, axis=0)).max() > 0  # it moved


def test_bad_input_is_a_named_error():
    class Hovercraft(kinstack.bases.BaseModel):  # a base model written in Python: MuJoCo cannot know its body
        name = "hovercraft"
        axes = ("yaw", "x")
        actuator_names = ("v", "w")

    robot = load_robot("kobuki_swift")
    with pytest.raises(kinstack.InvalidArgumentError, match="'hovercraft' has no MuJoCo model yet"):
        build_scene(robot, Hovercraft(), [], np.zeros(6), 500.0)
    robot = load_robot("girona500_arm")
    with pytest.raises(kinstack.InvalidArgumentError, match="mujoco.exclude: 'nowhere' is not a link"):
        _quiet_scene(robot, kinstack.bases.Girona500(), [], np.zeros(6), 500.0, PhysicsOptions(exclude=[("nowhere", "ee")]))
    with pytest.raises(kinstack.InvalidArgumentError, match="mujoco.joint_gain"):
        PhysicsOptions(joint_gain=-1.0)
    with pytest.raises(kinstack.InvalidArgumentError, match="mujoco.linear_damping: expected 6 numbers"):
        PhysicsOptions(linear_damping=(1.0, 2.0))
    with pytest.raises(kinstack.InvalidArgumentError, match="physics options are for plant='mujoco'"):
        simulate(robot, kinstack.TaskPriority(robot, [kinstack.tasks.Position([1.0, 0.0, 0.0])]), kinstack.bases.Girona500(),
                 np.zeros(6), np.zeros(4), 0.1, physics=PhysicsOptions())


def test_a_diverging_physics_step_is_an_error_not_a_nan_run(tmp_path, monkeypatch):
    """An explicit force far too stiff for the timestep (quadratic damping of 1e7 on a vehicle
    moving at 1 m/s) makes MuJoCo's state diverge: the run stops with an error naming MuJoCo and
    its warning, and MuJoCo writes no MUJOCO_LOG.TXT into the working folder."""
    monkeypatch.chdir(tmp_path)
    sc, scene, plant = _thruster_vehicle(quadratic_damping=(1e7,) * 6)
    plant.data.qvel[0] = 1.0
    with pytest.raises(kinstack.InvalidArgumentError, match=r"MuJoCo at t = .*diverged.*\(MuJoCo: .*QACC"):
        _hold(plant, sc.robot, 1.0)
    assert list(tmp_path.iterdir()) == []


def test_a_mesh_mujoco_cannot_read_is_replaced_with_a_warning_naming_the_link():
    robot = load_robot("girona500_arm")
    with pytest.warns(MeshFallbackWarning, match="link 'girona500'.*girona500.dae.*box of its inertia"):
        scene = build_scene(robot, kinstack.bases.Girona500(), [], np.zeros(6), 500.0)
    box = mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_GEOM, "girona500:inertia_box")
    np.testing.assert_allclose(2 * scene.model.geom_size[box], [1.5, 1.0, 1.0], rtol=1e-6)  # the generator's extent


def test_a_scenario_selects_mujoco_and_its_physics_table_is_checked(tmp_path):
    text = (S.SCENARIO_DIR / "joint_limits.toml").read_text()
    assert "[mujoco]" not in text and "plant =" not in text
    chosen = tmp_path / "chosen.toml"
    chosen.write_text(text.replace("[simulation]", "[mujoco]\njoint_gain = 40.0\n\n[simulation]\nplant = \"mujoco\""))
    sc = S.load(chosen)
    assert sc.plant == "mujoco" and sc.physics == {"joint_gain": 40.0}
    log, summary = kinstack.runner.run(sc, duration=0.5)  # the scenario's plant, none named
    assert log.physics["engine"] == "mujoco" and summary["physics"]["version"] == mujoco.__version__
    kinematic, _ = kinstack.runner.run(S.load(chosen), duration=0.5, plant="kinematic")
    assert kinematic.physics == {}
    for bad, key in (("joint_gain = -1.0", "mujoco.joint_gain"), ("linear_damping = [1.0]", "mujoco.linear_damping"),
                     ("exclude = [\"a\"]", "mujoco.exclude"), ("gravity = 1.0", "mujoco")):
        f = tmp_path / "bad.toml"
        f.write_text(text.replace("[simulation]", f"[mujoco]\n{bad}\n\n[simulation]"))
        with pytest.raises(S.ScenarioError, match=key):
            S.load(f)
    f = tmp_path / "engine.toml"
    f.write_text(text.replace("[simulation]", "[simulation]\nplant = \"bullet\""))
    with pytest.raises(S.ScenarioError, match="simulation.plant"):
        S.load(f)


def test_a_mujoco_run_folder_has_the_plots_and_exports_of_any_run(tmp_path):
    from mcap.reader import make_reader

    from kinstack import export as E

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MeshFallbackWarning)
        log, summary = kinstack.runner.run("flagship", tmp_path, duration=2.0, animation=False, plant="mujoco")
    assert summary["plots"] and all((tmp_path / p).is_file() for p in summary["plots"])
    arrays, scene = E.load_run(tmp_path)  # what the viewer replays
    np.testing.assert_array_equal(arrays["eta"], log.eta)
    assert scene["scenario"] == "flagship"
    with E.to_mcap(tmp_path, tmp_path / "run.mcap").open("rb") as f:
        assert make_reader(f).get_summary().statistics.message_count > len(log.t)


def _physics_sweep(runs=6):
    from kinstack import sweep as W

    # The obstacle arm on MuJoCo, its servo gain drawn down to where it cannot reach the goal in
    # 10 s: some runs fail, each failure file must reproduce its run.
    return W.from_dict({
        "scenario": "obstacle", "runs": runs, "seed": 4, "duration": 10.0,
        # (joint_time_constant this long: each servo's gain is joint_gain, which the sweep varies)
        "set": {"simulation.plant": "mujoco", "mujoco.joint_gain": 20.0, "mujoco.joint_time_constant": 1e6},
        "vary": [{"key": "mujoco.joint_gain", "choice": [0.005, 20.0]},
                 {"key": "goals[0].position", "uniform": [[0.2, 0.9, 0.0], [0.4, 1.1, 0.0]]}],
    })


def _rows(folder):
    import csv

    with (folder / "runs.csv").open() as f:
        return list(csv.DictReader(f))


def test_a_sweep_varies_physical_parameters_under_mujoco_and_its_failures_reproduce(tmp_path):
    from kinstack import sweep as W

    summary = W.run(_physics_sweep(), tmp_path, workers=2)
    rows = _rows(tmp_path)
    assert {"mujoco.joint_gain", "robot_obstacle_contacts", "final_position_error"} <= set(rows[0])
    failed = [r for r in rows if r["ok"] == "False"]
    assert 0 < len(failed) < len(rows) and summary["failed"] == len(failed)
    files = sorted((tmp_path / "failures").glob("run_*.toml"))
    assert [f.stem for f in files] == [f"run_{int(r['run']):04d}" for r in failed]
    sc = S.load(files[0])
    assert sc.plant == "mujoco"
    _, again = kinstack.runner.run(sc, plots=False)
    assert again["final_position_error"] == float(failed[0]["final_position_error"])  # MuJoCo is deterministic


@pytest.mark.ray
def test_a_physics_sweep_on_ray_gives_the_local_engines_table(tmp_path):
    from kinstack import sweep as W

    spec = _physics_sweep(4)
    W.run(spec, tmp_path / "local", workers=1)
    W.run(spec, tmp_path / "ray", workers=2, engine="ray")
    keep = lambda rows: [{k: v for k, v in r.items() if k != "wall_time"} for r in rows]  # noqa: E731
    assert keep(_rows(tmp_path / "local")) == keep(_rows(tmp_path / "ray"))


def test_a_floating_root_without_inertia_is_a_named_error(tmp_path):
    urdf = tmp_path / "massless.urdf"
    urdf.write_text("""<robot name="massless">
  <link name="hull"/>
  <link name="arm"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="j" type="revolute"><parent link="hull"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="5" velocity="1"/></joint>
</robot>""")
    robot = kinstack.Robot.from_urdf(str(urdf), "arm", base="floating")
    with pytest.raises(kinstack.InvalidArgumentError, match="root link 'hull' of massless.urdf has no mass"):
        build_scene(robot, kinstack.bases.Floating(), [], np.zeros(6), 500.0)
    fixed = kinstack.Robot.from_urdf(str(urdf), "arm")
    scene = build_scene(fixed, kinstack.bases.FixedBase(), [], np.zeros(6), 500.0)  # a fixed root may be massless
    assert not scene.free


DATA = __import__("pathlib").Path(__file__).resolve().parent / "data"


def _mjcf_of_urdf(name: str, folder) -> str:
    """The MJCF MuJoCo writes for a shipped URDF (its own conversion, not kinstack's)."""
    from kinstack.mujoco.model import _prepared_urdf
    from kinstack.robots import urdf_path

    text, _ = _prepared_urdf(urdf_path(name), (), [])
    out = folder / f"{name}.xml"
    out.write_text(mujoco.MjSpec.from_string(text).to_xml())
    return str(out)


def _set_joint(model, data, name, value):
    j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
    data.qpos[model.jnt_qposadr[j]] = value
    return int(model.jnt_dofadr[j])


def test_a_robot_from_mjcf_has_mujocos_body_poses_and_jacobians(tmp_path):
    """Robot.from_mjcf on hand-written MJCF (euler, axisangle, quat and xyaxes orientations,
    joints off their bodies' origins, two joints in one body, a slide joint, degrees, a free
    root) and on the MJCF MuJoCo writes for two shipped URDFs: every body's pose and the
    Jacobian columns of every joint, against MuJoCo's mj_forward and mj_jacBody (1e-9)."""
    from kinstack.geometry import rotation_rpy

    models = [(str(DATA / "mjcf_arm.xml"), "tool"), (str(DATA / "mjcf_vehicle.xml"), "forearm"),
              (_mjcf_of_urdf("arm7", tmp_path), "tcp"), (_mjcf_of_urdf("girona500_arm", tmp_path), "ee")]
    rng = np.random.default_rng(7)
    compared = 0
    for path, tip in models:
        robot = robot_from_mjcf(path, tip)
        m = mujoco.MjModel.from_xml_path(path)
        d = mujoco.MjData(m)
        free = robot.n_base > 0
        assert free == (path.endswith("vehicle.xml"))
        for _ in range(4):
            eta = np.r_[rng.uniform(-1, 1, 3), rng.uniform(-0.5, 0.5, 3)] if free else np.zeros(6)
            if free:
                quat = np.zeros(4)
                mujoco.mju_mat2Quat(quat, rotation_rpy(*eta[3:]).reshape(9))
                d.qpos[:7] = np.r_[eta[:3], quat]
            q = rng.uniform(0.0, 0.15, robot.n_joints)
            dofs = [_set_joint(m, d, n, q[i]) for i, n in enumerate(robot.joint_names)]
            mujoco.mj_forward(m, d)
            for b in range(1, m.nbody):
                name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b)
                if name not in robot.frame_names:
                    continue
                T = np.asarray(robot.frame_pose(eta, q, name))
                np.testing.assert_allclose(T[:3, 3], d.xpos[b], atol=1e-9, err_msg=f"{path}: {name}")
                np.testing.assert_allclose(T[:3, :3], d.xmat[b].reshape(3, 3), atol=1e-9, err_msg=f"{path}: {name}")
                J = np.asarray(robot.frame_jacobian(eta, q, name))
                jp, jr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
                mujoco.mj_jacBody(m, d, jp, jr, b)
                np.testing.assert_allclose(J[:3, robot.n_base:], jp[:, dofs], atol=1e-9, err_msg=f"{path}: {name}")
                np.testing.assert_allclose(J[3:, robot.n_base:], jr[:, dofs], atol=1e-9, err_msg=f"{path}: {name}")
                compared += 1
    assert compared >= 4 * (5 + 3 + 7 + 6)


def test_mjcf_robots_with_what_kinstack_cannot_model_are_named_errors(tmp_path):
    with pytest.raises(kinstack.InvalidArgumentError, match="no body 'hand'; its bodies: base, link1"):
        robot_from_mjcf(str(DATA / "mjcf_arm.xml"), "hand")
    ball = tmp_path / "ball.xml"
    ball.write_text('<mujoco><worldbody><body name="a"><geom size="0.1"/><body name="b"><joint name="wrist" type="ball"/>'
                    '<geom size="0.1"/></body></body></worldbody></mujoco>')
    with pytest.raises(kinstack.InvalidArgumentError, match="joint 'wrist' of body 'b' is a ball joint"):
        robot_from_mjcf(str(ball), "b")
    with pytest.raises(kinstack.FileError, match="does not exist"):
        robot_from_mjcf(str(tmp_path / "missing.xml"), "b")
    bad = tmp_path / "bad.xml"
    bad.write_text("<mujoco><worldbody><body name='a'>")
    with pytest.raises(kinstack.InvalidArgumentError, match="MuJoCo cannot load the MJCF file"):
        robot_from_mjcf(str(bad), "a")


def test_a_scenario_names_an_mjcf_robot_and_runs_it_on_both_plants(tmp_path):
    sc_file = tmp_path / "mjcf_arm.toml"
    sc_file.write_text(f"""
robot = {{ mjcf = "{DATA / 'mjcf_arm.xml'}", tip = "tool" }}
[initial]
q = [0.2, 0.3, 0.2, 0.05, 0.1]
[[tasks]]
type = "joint_limit"
joints = "limited"
activation = 0.02
deactivation = 0.04
[[tasks]]
type = "position"
gain = 1.0
[[goals]]
offset = [0.05, 0.08, -0.04]
[simulation]
duration = 12.0
control_rate = 50.0
plant_rate = 500.0
""")
    sc = S.load(sc_file)
    assert sc.robot.joint_names == ["j1", "j2a", "j2b", "j3", "j4"] and sc.robot_spec["mjcf"].endswith("mjcf_arm.xml")
    for plant in ("kinematic", "mujoco"):
        log, summary = kinstack.runner.run(S.load(sc_file), tmp_path / plant, plots=False, plant=plant)
        assert summary["converged"], (plant, summary["final_position_error"])
    arrays, scene = kinstack.export.load_run(tmp_path / "mujoco")  # the run folder names the MJCF robot
    assert kinstack.export.robot_of(scene).joint_names == sc.robot.joint_names


def _kobuki(friction=1.0, model="unicycle"):
    robot = load_robot("kobuki_swift")
    base = kinstack.bases.Unicycle() if model == "unicycle" else kinstack.bases.DifferentialDrive()
    q0 = np.array([0.0, 0.3, 0.2, 0.0])
    scene = _quiet_scene(robot, base, [], np.zeros(6), 500.0, PhysicsOptions(friction=friction))
    return robot, scene, MujocoPlant(scene, robot, base, np.zeros(6), q0), q0


def test_a_unicycle_under_mujoco_rolls_on_its_wheels_and_cannot_move_sideways_unless_they_slip():
    robot, scene, plant, _ = _kobuki()
    zeta = np.zeros(robot.dof)
    zeta[robot.base_axes.index("x")], zeta[robot.base_axes.index("yaw")] = 0.3, 0.5  # [m/s], [rad/s]
    states = _hold(plant, robot, 4.0, zeta=zeta)
    eta = states[-1, :6]
    # The arc of radius v / w = 0.6 m from the origin, as the wheels draw it: the forward speed
    # within 3 %, the turn rate within 10 % (each wheel's contact is a line across its width,
    # which scrubs as the base turns), so the path within 0.05 m of the arc.
    v = np.linalg.norm(np.diff(states[:, :2], axis=0), axis=1).sum() / 4.0
    assert abs(v - 0.3) < 0.009 and abs(eta[5] / 4.0 - 0.5) < 0.05
    assert abs(math.hypot(eta[0], eta[1] - 0.6) - 0.6) < 0.05
    assert np.abs(states[:, 3:5]).max() < 0.01  # level on its wheels and casters
    # Pushed sideways (10 N at the base, about a third of what its wheels' friction holds), it
    # does not move sideways; on ice (friction 0.01) it slides.
    slid = {}
    for friction in (1.0, 0.01):
        robot, scene, plant, _ = _kobuki(friction)
        plant.data.xfrc_applied[scene.vehicle, 1] = 10.0
        states = _hold(plant, robot, 1.0)
        slid[friction] = abs(states[-1, 1])
    assert slid[1.0] < 0.005 < 0.1 < slid[0.01]


def test_a_differential_drive_turns_on_the_spot_when_its_wheels_turn_opposite_ways():
    robot, scene, plant, _ = _kobuki(model="differential_drive")
    zeta = np.zeros(robot.dof)
    zeta[robot.base_axes.index("yaw")] = 1.0  # [rad/s]: rim speeds -/+ 0.115 m/s
    states = _hold(plant, robot, 2.0, zeta=zeta)
    assert np.hypot(*states[-1, :2]) < 0.01 and 1.6 < states[-1, 5] < 2.05


def test_a_moving_link_whose_mesh_cannot_be_read_and_has_no_fallback_is_a_named_error(tmp_path):
    urdf = tmp_path / "meshy.urdf"
    urdf.write_text("""<robot name="meshy">
  <link name="hull"><inertial><mass value="5"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="claw"><collision><geometry><mesh filename="package://nowhere/claw.dae"/></geometry></collision></link>
  <joint name="j" type="revolute"><parent link="hull"/><child link="claw"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="5" velocity="1"/></joint>
</robot>""")
    robot = kinstack.Robot.from_urdf(str(urdf), "claw", base="floating")
    with pytest.raises(kinstack.InvalidArgumentError, match=r"link 'claw': MuJoCo cannot read or find the mesh "
                                                             r"'package://nowhere/claw.dae'.*\[\[bodies\]\]"):
        build_scene(robot, kinstack.bases.Floating(), [], np.zeros(6), 500.0)


def _mujoco_link_poses_match_kinstacks(robot, base, eta0, rng, trials=5):
    """Every link of kinstack's chain that is a MuJoCo body: its pose after mj_kinematics at
    random states equals kinstack's frame_pose (1e-9). With a mount, MuJoCo's root body is the
    body frame {B} (kinstack's frame 0) and carries the URDF's root at the mount. Returns how
    many poses were compared."""
    from kinstack.mujoco.plant import set_state

    scene = _quiet_scene(robot, base, [], eta0, 500.0, PhysicsOptions(z_down=False))
    model, data = scene.model, mujoco.MjData(scene.model)
    lim = np.array(robot.joint_limits, float).reshape(-1, 2)
    lo, hi = np.maximum(lim[:, 0], -np.pi), np.minimum(lim[:, 1], np.pi)
    names = list(robot.frame_names)
    mounted = names[0] != robot.root_link
    compared = 0
    for _ in range(trials):
        eta = np.array(eta0, float)
        if scene.free:
            eta = np.r_[rng.uniform(-2, 2, 3), rng.uniform(-1.2, 1.2, 2), rng.uniform(-3, 3)]
        elif scene.planar:
            eta[[0, 1, 5]] = np.r_[rng.uniform(-2, 2, 2), rng.uniform(-3, 3)]
        q = rng.uniform(lo, hi)
        set_state(scene, data.qpos, eta, q)
        mujoco.mj_kinematics(model, data)
        for name in names:
            if mounted and name == robot.root_link:
                continue  # (MuJoCo's body of that name is {B}, compared as frame 0)
            body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, robot.root_link if name == names[0] else name)
            if body < 0:
                continue
            T = np.asarray(robot.frame_pose(eta, q, name))
            np.testing.assert_allclose(data.xpos[body], T[:3, 3], atol=1e-9, err_msg=name)
            np.testing.assert_allclose(data.xmat[body].reshape(3, 3), T[:3, :3], atol=1e-9, err_msg=name)
            compared += 1
    return compared


@pytest.mark.parametrize("name", sorted(n for n in S.list_scenarios()))
def test_every_shipped_robots_links_sit_in_mujoco_where_kinstack_puts_them(name):
    sc = S.load(name)
    n = _mujoco_link_poses_match_kinstacks(sc.robot, sc.base, sc.eta0, np.random.default_rng(11))
    assert n >= 3 * 5, n


@pytest.mark.parametrize("urdf, tip, scenario", [
    ("girona500_arm.urdf", "ee", "flagship"),   # floating (a thruster vehicle)
    ("arm7.urdf", "tcp", "joint_limits"),        # fixed
    ("youbot.urdf", None, "youbot"),             # mecanum (planar joints)
    ("kobuki_swift.urdf", None, "kobuki_swift"),  # wheels
])
def test_a_mounted_robot_sits_in_mujoco_at_its_mount_on_every_base_kind(urdf, tip, scenario):
    """Issue #34 item 1: robot.mount was ignored under MuJoCo (the Panda's tool 0.3 m low; a UR5
    mounted upside down flipped over). The same URDF mounted 0.3 m up and upside down, on each
    base kind: every link's pose in MuJoCo is kinstack's."""
    from kinstack.geometry import rotation_rpy

    sc = S.load(scenario)
    ref = sc.robot
    M = np.eye(4)
    M[:3, :3], M[:3, 3] = rotation_rpy(np.pi, 0.0, 0.4), [0.05, -0.02, 0.3]
    path = kinstack.urdf_path(urdf.removesuffix(".urdf"))
    robot = kinstack.Robot.from_urdf(str(path), tip or ref.tip_link, root=ref.root_link, base=tuple(ref.base_axes), mount=M)
    assert robot.frame_names[0] != robot.root_link  # the body frame is a frame of its own
    np.testing.assert_allclose(robot.frame_pose(np.zeros(6), np.zeros(robot.n_joints), robot.root_link), M, atol=1e-12)
    n = _mujoco_link_poses_match_kinstacks(robot, sc.base, sc.eta0, np.random.default_rng(12))
    assert n >= 3 * 5, n


def test_an_obstacle_no_task_avoids_is_in_mujocos_world_and_its_contact_is_reported(tmp_path):
    """Issue #34 item 2: build_scene took its geoms from the tasks' shapes, so an [[obstacles]]
    entry no task avoids was not in MuJoCo at all (an arm driven into such a ball reported no
    contact). The joint-limit scenario with a ball at its goal that no task names: the tip
    converges into it, and MuJoCo, which sees the whole world, reports the contact."""
    from kinstack import runner

    text = (S.SCENARIO_DIR / "joint_limits.toml").read_text() + (
        "\n[[obstacles]]\nname = \"unavoided\"\nshape = \"sphere\"\ncenter = [-0.6, 0.45, 0.0]\nradius = 0.3\n")
    path = tmp_path / "hidden_ball.toml"
    path.write_text(text)
    sc = S.load(path)
    assert [s.name for s in sc.world] == ["unavoided"] and not any("unavoided" in t.name for t in sc.tasks)
    scene = _quiet_scene(sc.robot, sc.base, sc.tasks, sc.eta0, sc.plant_rate, sc.physics_options())
    assert mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_GEOM, "obstacle:unavoided") >= 0
    log = simulate_scenario(sc, duration=8.0)
    assert runner.summarize(log, sc)["final_position_error"] < 0.01  # the controller ignores the ball
    hits = [c for c in contacts_along(scene, log.eta, log.q, log.t) if c["kind"] == "robot-obstacle"]
    assert hits and all("obstacle:unavoided" in c["geoms"] for c in hits), hits[:3]


def _jointed_root_arm(n: int, name=lambda i: f"l{i}", joint=lambda i: f"j{i}") -> str:
    """The usual MJCF arm: the first body under <worldbody> carries a hinge; n bodies in a chain."""
    body = ""
    for i in reversed(range(n)):
        axis = ("0 0 1", "0 1 0", "1 0 0")[i % 3]
        body = (f'<body name="{name(i)}" pos="0 0 {0.1 if i else 0.2}" euler="0 {10 * (i % 4)} 0">'
                f'<joint name="{joint(i)}" type="hinge" axis="{axis}" pos="0 0.01 0"/>'
                f'<geom type="capsule" size="0.02" fromto="0 0 0 0 0 0.1" mass="0.2"/>{body}</body>')
    return f'<mujoco><compiler angle="degree"/><worldbody>{body}</worldbody></mujoco>'


def _compare_with_mujoco(path, robot, rng, trials=4) -> int:
    """Every body of the chain: pose and Jacobian columns against mj_forward and mj_jacBody."""
    m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)
    compared = 0
    for _ in range(trials):
        q = rng.uniform(-1.0, 1.0, robot.n_joints)
        dofs = [_set_joint(m, d, n, q[i]) for i, n in enumerate(robot.joint_names)]
        mujoco.mj_forward(m, d)
        for b in range(1, m.nbody):
            name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b)
            if name not in robot.frame_names:
                continue
            T = np.asarray(robot.frame_pose(np.zeros(6), q, name))
            np.testing.assert_allclose(T[:3, 3], d.xpos[b], atol=1e-9, err_msg=name)
            np.testing.assert_allclose(T[:3, :3], d.xmat[b].reshape(3, 3), atol=1e-9, err_msg=name)
            J = np.asarray(robot.frame_jacobian(np.zeros(6), q, name))
            jp, jr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
            mujoco.mj_jacBody(m, d, jp, jr, b)
            np.testing.assert_allclose(J[:3], jp[:, dofs], atol=1e-9, err_msg=name)
            np.testing.assert_allclose(J[3:], jr[:, dofs], atol=1e-9, err_msg=name)
            compared += 1
    return compared


def test_the_first_bodys_joint_of_an_mjcf_arm_is_a_joint_of_the_chain(tmp_path):
    """Issue #34 item 15: the hinge of the first body (<worldbody><body><joint>) was dropped, the
    tip 0.87 m off. Arms of 1, 3 and 7 bodies whose first body has a hinge, and a 200-body chain:
    every hinge is kinstack's, and poses and Jacobians are MuJoCo's (mj_jacBody, 1e-9)."""
    rng = np.random.default_rng(15)
    for n in (1, 3, 7, 200):
        path = tmp_path / f"arm{n}.xml"
        path.write_text(_jointed_root_arm(n))
        robot = robot_from_mjcf(str(path), f"l{n - 1}")
        assert robot.joint_names == [f"j{i}" for i in range(n)], robot.joint_names[:3]
        assert robot.n_base == 0 and robot.frame_names[0] == "world"
        assert _compare_with_mujoco(path, robot, rng, trials=4 if n < 200 else 1) >= min(n, 200)


def test_an_mjcf_robots_names_are_kept_exactly_and_its_file_checked_as_a_urdfs(tmp_path):
    """Issue #34 item 16: names went into the generated URDF unescaped (``wrist&amp;hand`` became
    ``wristhand``; a ``"`` gave a misleading parse error; a crafted name injected elements); a
    FIFO hung the loader. Tendons and equality constraints on the chain were ignored."""
    import os

    names = ["wrist&hand", 'say "hi"', "a<b>c", "x'/><link name='evil"]
    path = tmp_path / "names.xml"
    xml_names = [n.replace("&", "&amp;").replace('"', "&quot;").replace("<", "&lt;").replace(">", "&gt;") for n in names]
    path.write_text(_jointed_root_arm(4, name=lambda i: xml_names[i], joint=lambda i: f"{xml_names[i]}_joint"))
    robot = robot_from_mjcf(str(path), names[-1])
    assert [f for f in robot.frame_names if f in names] == names and robot.frame_names[-1] == names[-1]
    assert robot.joint_names == [f"{n}_joint" for n in names]
    assert not [f for f in robot.frame_names if f == "evil" or f.startswith("evil")]
    assert _compare_with_mujoco(path, robot, np.random.default_rng(16)) >= 4 * 4
    fifo = tmp_path / "arm.fifo"
    os.mkfifo(fifo)
    with pytest.raises(kinstack.FileError, match="not a regular file"):
        robot_from_mjcf(str(fifo), "l0")
    coupled = tmp_path / "coupled.xml"
    arm = _jointed_root_arm(3)
    coupled.write_text(arm.replace("</worldbody>", "</worldbody><tendon><fixed name='couple'><joint joint='j0' coef='1'/>"
                                                   "<joint joint='j1' coef='-1'/></fixed></tendon>"))
    with pytest.raises(kinstack.InvalidArgumentError, match="tendon 'couple' couples joint 'j0'"):
        robot_from_mjcf(str(coupled), "l2")
    equal = tmp_path / "equal.xml"
    equal.write_text(arm.replace("</worldbody>", "</worldbody><equality><joint joint1='j1' joint2='j2'/></equality>"))
    with pytest.raises(kinstack.InvalidArgumentError, match="equality constraint couples joint 'j1'"):
        robot_from_mjcf(str(equal), "l2")
    # a tendon between joints off the chain (a gripper's fingers) is left to MuJoCo
    assert robot_from_mjcf(str(equal), "l0").joint_names == ["j0"]


def test_every_defaulted_key_can_be_set_and_the_physics_experiment_takes_the_users_scenario(tmp_path):
    """Issue #34 item 5: ``--set mujoco.joint_gain=200`` was refused because the file does not
    write it, and ``kinstack experiment physics`` ran only the shipped scenarios."""
    import json
    import subprocess
    import sys

    sc = S.load("flagship", {"mujoco.joint_gain": 200.0, "controller.damping": 0.01})
    assert sc.physics["joint_gain"] == 200.0 and sc.physics_options().joint_gain == 200.0
    with pytest.raises(S.ScenarioError, match="mujoco.no_such_key: unknown key; valid keys here: .*joint_gain"):
        S.load("flagship", {"mujoco.no_such_key": 1.0})
    mine = tmp_path / "my_arm.toml"
    mine.write_text((S.SCENARIO_DIR / "joint_limits.toml").read_text().replace("duration = 20.0", "duration = 1.0")
                    .replace('name = "joint_limits"', 'name = "my_arm"'))
    r = subprocess.run([sys.executable, "-m", "kinstack.cli", "experiment", "physics", str(mine), "--out", str(tmp_path / "x")],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    results = json.loads((tmp_path / "x" / "summary.json").read_text())
    assert set(results) == {"my_arm/kinematic", "my_arm/mujoco"}, results.keys()


def test_mujoco_collides_the_urdfs_geometry_and_leaves_out_the_srdfs_disabled_pairs(tmp_path):
    """Issue #34 item 3: a pair the SRDF disables (panda_link5 / panda_hand) was "in contact"
    for thousands of plant steps, and kinstack's bounding capsules collided on top of the URDF's
    meshes (a fatter robot than the real one). The Panda of example-robot-data with its SRDF and
    its collision bodies: MuJoCo collides the URDF's meshes alone, has no contact sensor (and no
    collision) for any disabled pair, and a contact present at t = 0 is flagged as the model's."""
    from conftest import example_robot_urdf

    urdf = example_robot_urdf("panda_description/urdf/panda.urdf")
    srdf = urdf.parents[1] / "srdf" / "panda.srdf"
    path = tmp_path / "panda.toml"
    path.write_text(f'''robot = {{ urdf = "{urdf}", tip = "panda_link8" }}
bodies = "collision"
[collision]
srdf = "{srdf}"
[initial]
q = [0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8]
[[tasks]]
type = "clearance"
bodies = "all"
obstacles = "self"
activation = 0.01
deactivation = 0.03
[[tasks]]
type = "position"
[[goals]]
offset = [0.15, 0.1, -0.1]
[simulation]
duration = 1.0
''')
    sc = S.load(path)
    assert ("panda_hand", "panda_link5") in sc.disabled_pairs and len(sc.disabled_pairs) >= 30
    scene = _quiet_scene(sc.robot, sc.base, sc.tasks, sc.eta0, sc.plant_rate, sc.physics_options())
    m = scene.model
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or "" for g in range(m.ngeom)]
    meshes = [g for g in range(m.ngeom) if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH]
    assert len(meshes) >= 9  # the URDF's collision meshes, read by MuJoCo
    assert not [n for g, n in enumerate(names) if n.startswith("body:") and (m.geom_contype[g] or m.geom_conaffinity[g])]
    body_of = lambda geom: mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, m.geom_bodyid[names.index(geom)])  # noqa: E731
    sensed = {frozenset((body_of(a), body_of(b))) for (a, b), kind, *_ in scene.contact_sensors if kind == "robot-self"}
    disabled = {frozenset(p) for p in sc.disabled_pairs}
    assert sensed and not (sensed & disabled), sorted(map(sorted, sensed & disabled))
    # MuJoCo itself never collides a disabled pair: excluded in the model
    excluded = {frozenset((mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, int(p) >> 16),
                           mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, int(p) & 0xFFFF))) for p in m.exclude_signature}
    assert frozenset(("panda_link5", "panda_hand")) in excluded
    # a ball around the hand: in contact from the first row is the model's (at_start), a contact
    # that begins later is the run's
    hand = np.asarray(sc.robot.frame_pose(sc.eta0, sc.q0, "panda_hand"))[:3, 3]
    ball = kinstack.Sphere(0.05, point=hand, name="ball")
    scene = _quiet_scene(sc.robot, sc.base, sc.tasks, sc.eta0, sc.plant_rate, sc.physics_options(shapes=(ball,)))
    away = np.array(sc.q0) + np.r_[1.2, np.zeros(6)]  # the arm turned away from the ball
    eta, t = np.tile(sc.eta0, (2, 1)), np.array([0.0, 0.1])
    from_start = [c for c in contacts_along(scene, eta, np.array([sc.q0, sc.q0]), t) if "obstacle:ball" in c["geoms"]]
    later = [c for c in contacts_along(scene, eta, np.array([away, sc.q0]), t) if "obstacle:ball" in c["geoms"]]
    assert from_start and all(c["at_start"] for c in from_start), from_start
    assert later and not any(c["at_start"] for c in later), later


def test_a_heavy_urdf_arms_servos_track_their_commands_and_a_lagging_joint_is_warned_about(tmp_path):
    """Issue #34 item 4: with joint_gain = 20 for every joint a Panda lagged its commands (on a
    mobile base it ended 0.71 m from its goal). Each servo's gain is now at least the joint's
    inertia over joint_time_constant: the Panda's joints follow their commanded rates (RMS error
    within 20 % of the RMS command); with the old uniform gain the summary warns about the
    joints that lag, naming them."""
    from conftest import example_robot_urdf
    from kinstack import runner

    urdf = example_robot_urdf("panda_description/urdf/panda.urdf")
    path = tmp_path / "panda.toml"
    path.write_text(f'''name = "panda"
robot = {{ urdf = "{urdf}", tip = "panda_link8" }}
[initial]
q = [0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8]
[controller]
max_velocity = 0.5
[[tasks]]
type = "joint_limit"
joints = "all"
activation = 0.05
deactivation = 0.15
[[tasks]]
type = "position"
gain = 1.0
[[goals]]
offset = [0.2, 0.2, -0.2]
[simulation]
duration = 4.0
control_rate = 100.0
plant_rate = 1000.0
''')
    tracking = {}
    for tc in (0.01, 1000.0):
        sc = S.load(path, {"mujoco.joint_time_constant": tc})
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            s = runner.summarize(simulate_scenario(sc, plant="mujoco"), sc)
        tracking[tc] = s
    derived, uniform = tracking[0.01], tracking[1000.0]
    gains = {n: j["gain"] for n, j in derived["physics"]["joint_effort"].items()}
    assert gains["panda_joint2"] > 100.0 and min(gains.values()) == 20.0, gains  # heavy joints stiffer; the floor kept
    assert all(j["gain"] == 20.0 for j in uniform["physics"]["joint_effort"].values())
    for name, j in derived["servo_tracking"].items():
        assert j["rms_error"] <= max(0.2 * j["rms_command"], 0.01), (name, j)
    assert not [w for w in derived["warnings"] if "lags" in w], derived["warnings"]
    lagging = [w for w in uniform["warnings"] if "lags its command" in w]
    assert lagging and any("panda_joint1" in w or "panda_joint3" in w for w in lagging), uniform["warnings"]
    assert derived["converged"]
