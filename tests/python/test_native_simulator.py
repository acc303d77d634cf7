"""The simulator's C++ loop (simulate(simulator="native"), kinstack._core.sim) against the Python
reference loop of kinstack/sim.py: every shipped scenario, every base model, the events, the
goals, streaming, the callbacks, the errors; and the reference's independence of the BLAS
kernel (the fixed-order products of kinstack.fixed_order)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import kinstack
from kinstack import bases as B
from kinstack import scenario as S
from kinstack import sim
from kinstack import tasks as T
from kinstack._core import InvalidArgumentError, ShapeError
from kinstack.fixed_order import matmul, matvec, norm, pinv

SCENARIOS = S.list_scenarios()


def _run(name: str, simulator: str, **kw):
    sc = S.load(name)
    log = sim.simulate_scenario(sc, simulator=simulator, **kw)
    return sc, log


def _series(log) -> dict:
    return {k: v for k, v in log.__dict__.items() if isinstance(v, np.ndarray) and v.ndim >= 1 and len(v) == len(log.t)}


def _max_difference(a: np.ndarray, b: np.ndarray) -> float:
    assert a.shape == b.shape and a.dtype == b.dtype
    a, b = a.astype(float), b.astype(float)
    assert np.array_equal(np.isnan(a), np.isnan(b)), "NaN in one log and not the other"
    same = (a == b) | (np.isnan(a) & np.isnan(b))  # infinities (unlimited joints) compare equal
    d = np.abs(np.where(same, 0.0, a) - np.where(same, 0.0, b))
    return float(d.max()) if d.size else 0.0


def test_shipped_scenarios_are_listed():
    assert len(SCENARIOS) >= 9


@pytest.mark.parametrize("name", SCENARIOS)
def test_native_loop_gives_the_reference_run(name):
    sc, ref = _run(name, "python")
    _, fast = _run(name, "native")
    assert set(_series(ref)) == set(_series(fast))
    for key, value in _series(ref).items():
        assert _max_difference(value, _series(fast)[key]) <= 1e-9, key
    assert ref.events == fast.events
    assert ref.actuator_names == fast.actuator_names and ref.task_names == fast.task_names
    # Not a run that does nothing: the robot moved.
    assert np.ptp(fast.q, axis=0).max() > 0.05


def _set_tasks_switched(name: str) -> int:
    sc, log = _run(name, "native")
    set_columns = [i for i, t in enumerate(sc.tasks) if t.kind == "set"]
    return int((log.activations[:, set_columns] != 0).any(axis=0).sum())


def test_the_compared_runs_switch_set_tasks():
    # The comparison above covers the switching (the native runs equal the reference runs): in
    # the runs of the flagship, the joint-limit, obstacle, youbot and UVMS scenarios set tasks
    # switch on and off (11 of them in the UVMS run). Native runs only: they take a second each.
    switched = {name: _set_tasks_switched(name) for name in SCENARIOS}
    assert sum(n > 0 for n in switched.values()) >= 5, switched
    assert switched["uvms_intervention"] >= 10, switched


def test_thruster_failure_event_reaches_the_native_plant():
    sc, log = _run("thruster_failure", "native")
    (when, label), = log.events
    assert label.startswith("fail_thruster") and when == pytest.approx(8.0)
    failed = sc.base.actuator_names.index(label[len("fail_thruster("):-1])
    k = int(round(when * sc.control_rate))
    assert np.abs(log.actuators[:k, failed]).max() > 1e-3  # it pushed before the failure ...
    assert np.abs(log.actuators[k + 1:, failed]).max() == 0.0  # ... and gets nothing after it
    assert not sc.base.healthy[failed]


def _plants():
    vehicle = B.ThrusterVehicle(B.THRUSTER_LAYOUTS["thruster_auv_arm"])
    failed = B.ThrusterVehicle(B.THRUSTER_LAYOUTS["bluerov2_alpha"], axes=("yaw", "x", "y", "z"))
    failed.fail(2)
    return [B.FixedBase(), B.Girona500(), B.Multirotor(), B.Mecanum(), B.Unicycle(), B.DifferentialDrive(),
            B.CarLike(), vehicle, failed]


@pytest.mark.parametrize("base", _plants(), ids=lambda b: b.name)
def test_each_native_base_model_matches_its_python_class(base):
    plant = sim._native_plant(base)
    assert plant is not None and plant.n_actuators == len(base.actuator_names)
    rng = np.random.default_rng(3)  # (no reset: it would heal the failed thruster)
    worst = 0.0
    for _ in range(300):
        zeta = rng.normal(size=len(base.axes)) * rng.choice([0.05, 1.0, 30.0])  # inside and beyond the limits
        eta = np.r_[rng.normal(size=3), rng.normal(size=3) * 0.4]
        u, u_native = base.command(zeta, eta), plant.command(zeta, eta)
        v, w = base.twist(u, eta)
        v_native, w_native = plant.twist(u, eta)
        base.step(u, 0.002)
        plant.step(u, 0.002)
        worst = max(worst, np.abs(u - u_native).max(initial=0.0), np.abs(np.r_[v - v_native, w - w_native]).max())
        np.testing.assert_array_equal(plant.state, sim._native_plant(base).state)  # the same internal state
    assert worst == 0.0  # the same operations in the same order: the same bits


def test_python_base_models_run_in_the_reference_loop():
    class Slow(B.Unicycle):  # a subclass may change anything: it runs at Python speed
        def twist(self, u, eta):
            v, w = super().twist(u, eta)
            return 0.5 * v, w

    robot = kinstack.load_robot("kobuki_swift", base=("yaw", "x"))
    q0 = np.zeros(robot.n_joints)
    goal = robot.ee_pose(np.zeros(6), q0)[:3, 3] + [1.0, 0.5, 0.0]
    task = T.Position(goal, gain=1.0)
    ctrl = kinstack.TaskPriority(robot, [task], damping=0.01)
    assert "written in Python" in sim._why_not_native(Slow(), None, task, [goal])
    with pytest.raises(InvalidArgumentError, match="Slow is written in Python"):
        sim.simulate(robot, ctrl, Slow(), np.zeros(6), q0, 1.0, goal_task=task, simulator="native")
    auto = sim.simulate(robot, ctrl, Slow(), np.zeros(6), q0, 2.0, goal_task=task)
    ref = sim.simulate(robot, ctrl, Slow(), np.zeros(6), q0, 2.0, goal_task=task, simulator="python")
    np.testing.assert_array_equal(auto.eta, ref.eta)
    # ... and so does a method replaced on an instance of a shipped class.
    patched = B.Unicycle()
    patched.twist = lambda u, eta: (np.zeros(3), np.zeros(3))
    assert sim._native_plant(patched) is None
    still = sim.simulate(robot, ctrl, patched, np.zeros(6), q0, 1.0, goal_task=task)
    assert np.abs(still.eta).max() == 0.0


def test_simulator_argument_is_checked():
    sc = S.load("obstacle")
    with pytest.raises(InvalidArgumentError, match="simulator must be 'auto', 'native' or 'python'"):
        sim.simulate(sc.robot, sc.controller, sc.base, sc.eta0, sc.q0, 1.0, simulator="fast")
    with pytest.raises(InvalidArgumentError, match="custom step callable"):
        sim.simulate(sc.robot, sc.controller, sc.base, sc.eta0, sc.q0, 1.0, step=sc.controller.update, simulator="native")


def test_streamed_native_run_equals_the_in_memory_one(tmp_path):
    _, memory = _run("flagship", "native", stream=None)
    _, streamed = _run("flagship", "native", stream=tmp_path / "log")
    for key, value in _series(memory).items():
        assert _max_difference(value, _series(streamed)[key]) == 0.0, key
    on_disk = sim.open_stream(tmp_path / "log")
    np.testing.assert_array_equal(on_disk["eta"], memory.eta)
    assert json.loads((tmp_path / "log" / "meta.json").read_text())["task_names"] == memory.task_names


def test_on_control_and_progress_in_the_native_loop(capsys):
    seen = []
    sc, log = _run("joint_limits", "native", on_control=lambda t, eta, q, zeta: seen.append((t, q.copy(), zeta.copy())),
                   progress=True)
    assert len(seen) == len(log.t)
    np.testing.assert_array_equal([s[0] for s in seen], log.t)
    np.testing.assert_array_equal(np.array([s[1] for s in seen]), log.q)
    np.testing.assert_array_equal(np.array([s[2] for s in seen]), log.zeta)
    err = capsys.readouterr().err
    assert "100.0%" in err and "simulated 20.0 s" in err


def test_goals_switch_in_the_native_loop_as_in_the_reference():
    robot = kinstack.load_robot("girona500_arm")
    q0 = np.array([0.0, 0.4, 0.3, 0.0])
    p0 = robot.ee_pose(np.zeros(6), q0)
    goals = [p0[:3, 3] + [0.5, 0.0, 0.2], p0[:3, 3] + [0.8, 0.3, 0.1]]
    pose_goal = np.array(p0)
    pose_goal[:3, 3] += [0.2, -0.3, 0.0]
    goals.append(pose_goal)
    logs = {}
    for simulator in ("python", "native"):
        task = T.Pose(p0, gain=1.0)
        ctrl = kinstack.TaskPriority(robot, [task], damping=0.01)
        logs[simulator] = sim.simulate(robot, ctrl, B.Girona500(), np.zeros(6), q0, 20.0, goal_task=task, goals=goals,
                                       goal_tolerance=0.02, simulator=simulator)
    assert logs["native"].goal_index.max() == 2  # every goal reached and switched to
    for key, value in _series(logs["python"]).items():
        assert _max_difference(value, _series(logs["native"])[key]) <= 1e-9, key


def test_closed_loop_names_a_bad_series():
    sc = S.load("obstacle")
    ctrl = sc.controller
    steps = 10
    arrays = {name: np.zeros((steps,) + ((sc.robot.n_joints,) if name == "q" else ()), dtype=float) for name in ("t", "q")}
    with pytest.raises(InvalidArgumentError, match="the series 'eta' is missing"):
        kinstack._core.sim.ClosedLoop(ctrl, sc.eta0, sc.q0, steps, 100.0, 10, arrays, None, np.zeros((0, 16)), [], 0.01)
    arrays["eta"] = np.zeros((steps, 5))
    with pytest.raises(ShapeError, match=r"the series 'eta' has shape \(10, 5\), expected \(10, 6\)"):
        kinstack._core.sim.ClosedLoop(ctrl, sc.eta0, sc.q0, steps, 100.0, 10, arrays, None, np.zeros((0, 16)), [], 0.01)


def test_fixed_order_products():
    rng = np.random.default_rng(0)
    A, B_, x = rng.normal(size=(4, 3)), rng.normal(size=(3, 3)), rng.normal(size=3)
    np.testing.assert_allclose(matvec(A, x), A @ x, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(matmul(A, B_), A @ B_, rtol=1e-14, atol=1e-15)
    assert norm(x) == pytest.approx(np.linalg.norm(x), rel=1e-15)
    M = rng.normal(size=(4, 8))
    np.testing.assert_allclose(pinv(M), np.linalg.pinv(M), atol=1e-13)
    np.testing.assert_allclose(pinv(np.outer([1.0, 2.0], [3.0, 4.0, 5.0])), np.linalg.pinv(np.outer([1.0, 2.0], [3.0, 4.0, 5.0])), atol=1e-14)
    # The order is the stated one: the first column, then the others added one at a time.
    big = np.array([[1e16, 1.0, -1e16]])
    assert matvec(big, [1.0, 1.0, 1.0])[0] == 0.0  # (1e16 + 1) - 1e16 rounds the 1 away


def test_reference_run_does_not_depend_on_the_blas_kernel():
    """The base models and the pose update sum in a fixed order, so the reference run is the same
    with another OpenBLAS kernel (it was not, by 0.04 m, when they used numpy's BLAS products)."""
    code = ("import json, sys; from kinstack import scenario as S, sim; sc = S.load('uvms_intervention'); "
            "log = sim.simulate_scenario(sc, simulator='python'); "
            "json.dump(log.eta.tolist(), sys.stdout)")
    env = dict(os.environ, OPENBLAS_CORETYPE="Sandybridge", OPENBLAS_NUM_THREADS="1")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    other_kernel = np.array(json.loads(out.stdout))
    sc = S.load("uvms_intervention")
    native = sim.simulate_scenario(sc, simulator="native")
    assert np.abs(other_kernel - native.eta).max() <= 1e-12


def _flagship_in_current(steady, gusts):
    text = (S.SCENARIO_DIR / "flagship.toml").read_text()
    text = text.replace("steady = [0.0, 0.0, 0.0]       # [m/s]", f"steady = {list(steady)}")
    text = text.replace("gust_amplitude = 0.0           # [m/s]", f"gust_amplitude = {gusts}\ngust_periods = [3.0, 5.0]\nseed = 4")
    return text


@pytest.mark.parametrize("steady, gusts", [((0.06, -0.04, 0.01), 0.0), ((0.0, 0.03, 0.0), 0.08)])
def test_a_current_in_the_native_loop_is_the_reference_current(tmp_path, steady, gusts):
    path = tmp_path / "flagship_current.toml"
    path.write_text(_flagship_in_current(steady, gusts))
    logs = {}
    for simulator in ("python", "native"):
        sc = S.load(path)
        assert isinstance(sc.base, kinstack.dynamics.InCurrent)
        logs[simulator] = sim.simulate_scenario(sc, simulator=simulator)
    for key, value in _series(logs["python"]).items():
        assert _max_difference(value, _series(logs["native"])[key]) <= 1e-9, key
    _, calm = _run("flagship", "native")
    assert np.abs(logs["native"].eta - calm.eta).max() > 0.01  # the current moved the vehicle


def test_a_current_carries_a_vehicle_that_holds_still():
    # Zero commands, steady current c: the vehicle drifts at c exactly (world axes), whatever its heading.
    from kinstack.dynamics import Current, InCurrent

    robot = kinstack.load_robot("girona500_arm")
    q0 = np.zeros(robot.n_joints)
    ctrl = kinstack.TaskPriority(robot, [T.Posture(q0, gain=0.0)])
    c = np.array([0.1, -0.05, 0.02])
    eta0 = np.array([1.0, 2.0, 3.0, 0.0, 0.0, 0.7])
    for simulator in ("python", "native"):
        base = InCurrent(B.Girona500(), Current(steady=tuple(c)))
        log = sim.simulate(robot, ctrl, base, eta0, q0, 5.0, simulator=simulator)
        np.testing.assert_allclose(log.eta[-1, :3], eta0[:3] + c * log.t[-1], atol=1e-12)
        np.testing.assert_allclose(log.eta[:, 3:], np.tile(eta0[3:], (len(log.t), 1)), atol=1e-15)
        assert base.t == pytest.approx(5.0)  # the plant's time came back to the Python object


def test_a_current_needs_a_floating_base(tmp_path):
    text = (S.SCENARIO_DIR / "kobuki_swift.toml").read_text() + "\n[current]\nsteady = [0.1, 0.0, 0.0]\n"
    (tmp_path / "wheels.toml").write_text(text)
    with pytest.raises(S.ScenarioError, match="current: a current carries floating bases"):
        S.load(tmp_path / "wheels.toml")
    (tmp_path / "bad.toml").write_text(_flagship_in_current((0.0, 0.0, 0.0), 0.0).replace("seed = 4", "seed = -1"))
    with pytest.raises(S.ScenarioError, match="current.seed: expected an integer >= 0"):
        S.load(tmp_path / "bad.toml")


def _auv_case():
    robot = kinstack.load_robot("girona500_arm")
    q0 = np.array([0.0, 0.4, 0.3, 0.0])
    goal = robot.ee_pose(np.zeros(6), q0)[:3, 3] + [1.5, 0.5, 0.3]
    return robot, q0, goal


def _dynamics_models():
    from kinstack import dynamics as D

    current = D.Current(steady=(0.05, -0.03, 0.0), gust_amplitude=0.1, gust_periods=(3.0, 5.0), seed=2)
    lag = D.FirstOrderLag(B.Girona500(), time_constants=[1.5, 1.5, 1.5, 1.0, 1.0, 1.0], noise=0.02,
                          bias=[0.01, 0.0, 0.0, 0.0, 0.0, 0.005], current=current, seed=4)
    vehicle = B.ThrusterVehicle(B.THRUSTER_LAYOUTS["thruster_auv_arm"])
    mass = D.MassDampingThrusters(vehicle, mass=[30.0, 80.0, 90.0, 100.0], noise=0.01, current=current, seed=5)
    return {"first_order_lag": lag, "mass_damping": mass}


@pytest.mark.parametrize("which", ["first_order_lag", "mass_damping"])
def test_dynamics_models_in_the_native_loop_are_the_reference(which):
    robot, q0, goal = _auv_case()
    logs, states = {}, {}
    for simulator in ("python", "native"):
        base = _dynamics_models()[which]
        task = T.Position(goal, gain=1.0)
        ctrl = kinstack.TaskPriority(robot, [T.JointLimit(1, 0.1, 0.2), task], damping=0.01, max_velocity=0.5)
        events = [(4.0, lambda r, c, b: b.base.fail(1), "fail")] if which == "mass_damping" else []
        logs[simulator] = sim.simulate(robot, ctrl, base, np.zeros(6), q0, 12.0, control_rate=50, plant_rate=500,
                                       goal_task=task, events=events, simulator=simulator)
        states[simulator] = (base.nu.copy(), base.t, base.rng.bit_generator.state["state"]["state"])
    for key, value in _series(logs["python"]).items():
        assert _max_difference(value, _series(logs["native"])[key]) <= 1e-9, key
    np.testing.assert_allclose(states["native"][0], states["python"][0], atol=1e-12)  # the model's state came back
    assert states["native"][1] == pytest.approx(12.0) and states["native"][2] == states["python"][2]  # and its generator
    assert np.ptp(logs["native"].eta[:, 0]) > 0.3  # the vehicle moved


def test_a_multi_rate_scheduler_runs_in_the_native_loop():
    robot, q0, goal = _auv_case()
    logs = {}
    for simulator in ("python", "native"):
        from kinstack import dynamics as D

        base = D.FirstOrderLag(B.Girona500(), time_constants=1.5, current=D.Current(steady=(0.05, 0.0, 0.0)))
        task = T.Position(goal, gain=2.0)
        ctrl = kinstack.TaskPriority(robot, [task], damping=0.01)
        sched = kinstack.MultiRateScheduler(ctrl, 10.0, 100.0, arm_tick="known_base_motion")
        assert sim._why_not_native(base, sched.step, task, [], ctrl) == ""
        logs[simulator] = sim.simulate(robot, ctrl, base, np.zeros(6), q0, 8.0, control_rate=100, plant_rate=1000,
                                       goal_task=task, step=sched.step, simulator=simulator)
        assert sched.full_updates == 80 and sched.arm_updates == 720
    for key, value in _series(logs["python"]).items():
        assert _max_difference(value, _series(logs["native"])[key]) <= 1e-9, key
    other = kinstack.TaskPriority(robot, [T.Position(goal)])
    assert "another controller" in sim._why_not_native(B.Girona500(), kinstack.MultiRateScheduler(other, 10, 100).step,
                                                       None, [], kinstack.TaskPriority(robot, [T.Position(goal)]))


def _with_dynamics(tmp_path, name, dynamics, current=None):
    text = (S.SCENARIO_DIR / f"{name}.toml").read_text()
    if current is None:  # the shipped [current] table (zero) stays
        text += "\n[dynamics]\n" + dynamics + "\n"
    else:
        text = text.replace("steady = [0.0, 0.0, 0.0]       # [m/s]", f"steady = {current}") + "\n[dynamics]\n" + dynamics + "\n"
    path = tmp_path / f"{name}_dynamics.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("name, dynamics", [
    ("flagship", 'model = "first_order_lag"\ntime_constants = [1.5, 1.5, 1.5, 1.0, 1.0, 1.0]\nnoise = 0.01\nseed = 3'),
    ("thruster_failure", 'model = "mass_damping"\nmass = [40.0, 90.0, 100.0, 110.0]\nnoise = 0.005\nbias = [0.01, 0, 0, 0, 0, 0]'),
])
def test_scenario_dynamics_run_natively_as_the_reference(tmp_path, name, dynamics):
    from kinstack import dynamics as D

    path = _with_dynamics(tmp_path, name, dynamics, current="[0.03, -0.02, 0.0]")
    logs = {}
    for simulator in ("python", "native"):
        sc = S.load(path)
        assert isinstance(sc.base, (D.FirstOrderLag, D.MassDampingThrusters)) and sc.base.current is not None
        logs[simulator] = sim.simulate_scenario(sc, duration=20.0, simulator=simulator)
    for key, value in _series(logs["python"]).items():
        assert _max_difference(value, _series(logs["native"])[key]) <= 1e-9, key
    if name == "thruster_failure":  # the event reached the thrusters inside the dynamics
        assert len(logs["native"].events) == 1 and not sc.base.base.healthy.all()
        k = int(round(logs["native"].events[0][0] * 50))
        assert np.abs(logs["native"].actuators[k + 2:, 0]).max() == 0.0
    _, kinematic = _run(name, "native")
    assert np.abs(logs["native"].eta[:1000] - kinematic.eta[:1000]).max() > 0.01  # the dynamics changed the run


def test_scenario_dynamics_are_checked(tmp_path):
    with pytest.raises(S.ScenarioError, match=r"dynamics.model: unknown value 'slow'"):
        S.load(_with_dynamics(tmp_path, "flagship", 'model = "slow"'))
    with pytest.raises(S.ScenarioError, match=r"dynamics.model: mass_damping needs base.model = \"thrusters\""):
        S.load(_with_dynamics(tmp_path, "flagship", 'model = "mass_damping"\nmass = 50.0'))
    with pytest.raises(S.ScenarioError, match=r"dynamics.time_constants: expected 6 numbers"):
        S.load(_with_dynamics(tmp_path, "flagship", 'model = "first_order_lag"\ntime_constants = [1.0, 2.0]'))
    with pytest.raises(S.ScenarioError, match=r"dynamics.mass: missing required key"):
        S.load(_with_dynamics(tmp_path, "thruster_failure", 'model = "mass_damping"'))
