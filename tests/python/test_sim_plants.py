"""The simulator's plants and its one loop (kinstack::sim, through kinstack.sim.simulate): the
base models as thin classes over their C++ plants, models written in Python (the loop calls their
methods), the events, goals, streaming, callbacks, custom steps and errors; and the run's
independence of the BLAS kernel.

Where two runs are compared (plant="python" against the default), the arithmetic is the same
C++ code, called once directly and once through the model's Python methods: the comparison checks
the path through Python (arguments, state, noise draws, events), not a second implementation."""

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
from kinstack.thruster_layouts import THRUSTER_LAYOUTS

SCENARIOS = S.list_scenarios()


def _run(name: str, plant: str, **kw):
    sc = S.load(name)
    log = sim.simulate_scenario(sc, plant=plant, **kw)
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


def _assert_same_runs(a, b, tol=1e-12):
    assert set(_series(a)) == set(_series(b))
    for key, value in _series(a).items():
        assert _max_difference(value, _series(b)[key]) <= tol, key
    assert a.events == b.events


@pytest.mark.parametrize("name", SCENARIOS)
def test_a_scenario_runs_the_same_through_its_models_python_methods(name):
    sc, through_python = _run(name, "python")
    _, direct = _run(name, "kinematic")
    _assert_same_runs(through_python, direct)
    assert through_python.actuator_names == direct.actuator_names and through_python.task_names == direct.task_names
    # Not a run that does nothing: the robot moved.
    assert np.ptp(direct.q, axis=0).max() > 0.05


def _set_tasks_switched(name: str) -> int:
    sc, log = _run(name, "kinematic")
    set_columns = [i for i, t in enumerate(sc.tasks) if t.kind == "set"]
    return int((log.activations[:, set_columns] != 0).any(axis=0).sum())


def test_the_compared_runs_switch_set_tasks():
    # The comparison above covers the switching: in the runs of the flagship, the joint-limit,
    # obstacle, youbot and UVMS scenarios set tasks switch on and off (11 of them in the UVMS run).
    switched = {name: _set_tasks_switched(name) for name in SCENARIOS}
    assert sum(n > 0 for n in switched.values()) >= 5, switched
    assert switched["uvms_intervention"] >= 10, switched


def test_a_thruster_failure_event_reaches_the_plant():
    sc, log = _run("thruster_failure", "kinematic")
    (when, label), = log.events
    assert label.startswith("fail_thruster") and when == pytest.approx(8.0)
    failed = sc.base.actuator_names.index(label[len("fail_thruster("):-1])
    k = int(round(when * sc.control_rate))
    assert np.abs(log.actuators[:k, failed]).max() > 1e-3  # it pushed before the failure ...
    assert np.abs(log.actuators[k + 1:, failed]).max() == 0.0  # ... and gets nothing after it
    assert not sc.base.healthy[failed]


class _Circling(B.BaseModel):
    """A base model written wholly in Python: a unicycle that ignores its commands and drives a
    circle of radius v / w."""

    name, axes, actuator_names = "circling", ("yaw", "x"), ("v", "w")

    def __init__(self, v=0.3, w=0.2):
        self.v, self.w, self.steps = v, w, 0

    def command(self, zeta_base, eta):
        return np.array([self.v, self.w])

    def twist(self, u, eta):
        return np.array([u[0], 0.0, 0.0]), np.array([0.0, 0.0, u[1]])

    def step(self, u, dt):
        self.steps += 1

    def reset(self):
        self.steps = 0


def _kobuki():
    robot = kinstack.load_robot("kobuki_swift", base=("yaw", "x"))
    q0 = np.zeros(robot.n_joints)
    goal = robot.ee_pose(np.zeros(6), q0)[:3, 3] + [1.0, 0.5, 0.0]
    task = T.Position(goal, gain=1.0)
    return robot, q0, task, kinstack.TaskPriority(robot, [task], damping=0.01)


def test_a_model_written_in_python_runs_in_the_loop():
    robot, q0, task, ctrl = _kobuki()
    model = _Circling()
    assert model.plant is None and not B.runs_natively(model)
    log = sim.simulate(robot, ctrl, model, np.zeros(6), q0, 3.0, goal_task=task)
    assert model.steps == 3000  # its step ran at every plant step (1 kHz)
    # The exact circle of radius v / w, at every control step.
    R, th = 0.3 / 0.2, 0.2 * log.t
    np.testing.assert_allclose(log.eta[:, 0], R * np.sin(th), atol=1e-12)
    np.testing.assert_allclose(log.eta[:, 1], R * (1 - np.cos(th)), atol=1e-12)
    np.testing.assert_allclose(log.eta[:, 5], th, atol=1e-12)
    np.testing.assert_array_equal(log.actuators, np.tile([0.3, 0.2], (len(log.t), 1)))


def test_a_subclass_that_overrides_a_method_runs_its_python_method():
    class Slow(B.Unicycle):  # half the speed of its commands
        def twist(self, u, eta):
            v, w = super().twist(u, eta)
            return 0.5 * v, w

    robot, q0, task, ctrl = _kobuki()
    assert B.runs_natively(B.Unicycle()) and not B.runs_natively(Slow())
    slow = sim.simulate(robot, ctrl, Slow(), np.zeros(6), q0, 2.0, goal_task=task)
    fast = sim.simulate(robot, ctrl, B.Unicycle(), np.zeros(6), q0, 2.0, goal_task=task)
    # The same commands for the first step, half the distance after it.
    np.testing.assert_array_equal(slow.actuators[0], fast.actuators[0])
    assert slow.eta[1, 0] == pytest.approx(0.5 * fast.eta[1, 0], rel=1e-12) and fast.eta[1, 0] > 0
    # ... and so does a method replaced on an instance of a shipped class.
    patched = B.Unicycle()
    patched.twist = lambda u, eta: (np.zeros(3), np.zeros(3))
    assert not B.runs_natively(patched)
    still = sim.simulate(robot, ctrl, patched, np.zeros(6), q0, 1.0, goal_task=task)
    assert np.abs(still.eta).max() == 0.0


@pytest.mark.parametrize("method, bad, match", [
    ("command", lambda self, z, eta: np.zeros(3), r"base model Bad.command\(\).*expected shape \(2,\), received \(3,\)"),
    ("command", lambda self, z, eta: np.array([np.nan, 0.0]), r"base model Bad.command\(\) returned a non-finite value"),
    ("twist", lambda self, u, eta: np.zeros(3), r"base model Bad.twist\(\) must return a pair \(v_body, w_body\)"),
    ("twist", lambda self, u, eta: (np.zeros(3), np.zeros(2)), r"base model Bad.twist\(\): w_body.*expected shape \(3,\)"),
])
def test_what_a_python_model_returns_is_checked(method, bad, match):
    Bad = type("Bad", (B.Unicycle,), {method: bad})
    robot, q0, task, ctrl = _kobuki()
    with pytest.raises((InvalidArgumentError, ShapeError), match=match):
        sim.simulate(robot, ctrl, Bad(), np.zeros(6), q0, 1.0, goal_task=task)


def test_an_exception_in_a_python_model_reaches_the_caller():
    class Broken(B.Unicycle):
        def step(self, u, dt):
            raise RuntimeError("motor driver lost")

    robot, q0, task, ctrl = _kobuki()
    with pytest.raises(RuntimeError, match="motor driver lost"):
        sim.simulate(robot, ctrl, Broken(), np.zeros(6), q0, 1.0, goal_task=task)
    # The controller is usable afterwards (the loop's update guard was released).
    assert ctrl.update(np.zeros(6), q0).shape == (robot.dof,)


def test_a_parameter_change_builds_the_plant_again():
    car = B.CarLike(wheelbase=0.5)
    car.step([0.5, 0.4], 0.1)
    assert car.steering == pytest.approx(0.1)
    car.wheelbase = 1.0  # a new model: its state starts afresh
    assert car.steering == 0.0
    car.step([0.5, 0.4], 1.0)
    _, w = car.twist([0.5, 0.4], np.zeros(6))
    assert w[2] == pytest.approx(0.5 * np.tan(0.4) / 1.0)
    wheels = B.Mecanum()
    wheels.wheel_radius = 0.1
    np.testing.assert_allclose(wheels.inverse[0], np.array([1, -1, -(0.228 + 0.158)]) / 0.1)
    with pytest.raises(InvalidArgumentError, match="wheel_radius must be finite and > 0"):
        wheels.wheel_radius = -1.0


def test_models_pickle_with_their_state():
    import pickle

    from kinstack import dynamics as D

    vehicle = B.ThrusterVehicle(THRUSTER_LAYOUTS["bluerov2_alpha"])
    vehicle.fail(2)
    copy = pickle.loads(pickle.dumps(vehicle))
    assert not copy.healthy[2] and copy.healthy.sum() == 7
    np.testing.assert_array_equal(copy.allocation, vehicle.allocation)
    lag = D.FirstOrderLag(B.CarLike(), time_constants=0.5)
    lag.command([0.0, 0.3], np.zeros(6))
    for _ in range(10):
        lag.twist([0.3, 0.2], np.zeros(6))
        lag.step([0.3, 0.2], 0.01)
    again = pickle.loads(pickle.dumps(lag))
    np.testing.assert_array_equal(again.nu, lag.nu)
    assert again.t == lag.t and again.base.steering == lag.base.steering > 0


def test_simulator_and_step_arguments_are_checked():
    sc = S.load("obstacle")
    with pytest.raises(InvalidArgumentError, match="plant must be one of 'kinematic'"):
        sim.simulate(sc.robot, sc.controller, sc.base, sc.eta0, sc.q0, 1.0, plant="fast")
    with pytest.raises(ShapeError, match=r"step\(eta, q\).*expected shape"):
        sim.simulate(sc.robot, sc.controller, sc.base, sc.eta0, sc.q0, 1.0, step=lambda eta, q: np.zeros(2))


def test_a_custom_step_runs_in_the_loop():
    sc = S.load("obstacle")
    calls = []

    def step(eta, q):
        calls.append(1)
        return sc.controller.update(eta, q)

    custom = sim.simulate(sc.robot, sc.controller, sc.base, sc.eta0, sc.q0, 2.0, step=step)
    plain = sim.simulate(sc.robot, sc.controller, sc.base, sc.eta0, sc.q0, 2.0)
    assert len(calls) == len(custom.t) == 200
    _assert_same_runs(custom, plain, tol=0.0)
    # A step that halves the command moves the arm half as far in the first control period.
    half = sim.simulate(sc.robot, sc.controller, sc.base, sc.eta0, sc.q0, 2.0,
                        step=lambda eta, q: 0.5 * sc.controller.update(eta, q))
    np.testing.assert_allclose(half.q[1] - half.q[0], 0.5 * (plain.q[1] - plain.q[0]), atol=1e-15)


def test_a_streamed_run_equals_the_in_memory_one(tmp_path):
    _, memory = _run("flagship", "kinematic", stream=None)
    _, streamed = _run("flagship", "kinematic", stream=tmp_path / "log")
    for key, value in _series(memory).items():
        assert _max_difference(value, _series(streamed)[key]) == 0.0, key
    on_disk = sim.open_stream(tmp_path / "log")
    np.testing.assert_array_equal(on_disk["eta"], memory.eta)
    assert json.loads((tmp_path / "log" / "meta.json").read_text())["task_names"] == memory.task_names


def test_on_control_and_progress(capsys):
    seen = []
    sc, log = _run("joint_limits", "kinematic", on_control=lambda t, eta, q, zeta: seen.append((t, q.copy(), zeta.copy())),
                   progress=True)
    assert len(seen) == len(log.t)
    np.testing.assert_array_equal([s[0] for s in seen], log.t)
    np.testing.assert_array_equal(np.array([s[1] for s in seen]), log.q)
    np.testing.assert_array_equal(np.array([s[2] for s in seen]), log.zeta)
    err = capsys.readouterr().err
    assert "100.0%" in err and "simulated 20.0 s" in err


def test_goals_switch_once_each_is_held():
    robot = kinstack.load_robot("girona500_arm")
    q0 = np.array([0.0, 0.4, 0.3, 0.0])
    p0 = robot.ee_pose(np.zeros(6), q0)
    goals = [p0[:3, 3] + [0.5, 0.0, 0.2], p0[:3, 3] + [0.8, 0.3, 0.1]]
    pose_goal = np.array(p0)
    pose_goal[:3, 3] += [0.2, -0.3, 0.0]
    goals.append(pose_goal)
    task = T.Pose(p0, gain=1.0)
    ctrl = kinstack.TaskPriority(robot, [task], damping=0.01)
    log = sim.simulate(robot, ctrl, B.Girona500(), np.zeros(6), q0, 20.0, goal_task=task, goals=goals, goal_tolerance=0.02)
    assert log.goal_index.max() == 2  # every goal reached and switched to
    for i in (1, 2):  # each switch came after 0.5 s (50 control steps) within tolerance of the goal before
        k = int(np.argmax(log.goal_index == i))
        assert (log.goal_error[k - 50:k] < 0.02).all() and log.goal_error[k - 51] >= 0.02
    np.testing.assert_allclose(log.tip[-1], pose_goal[:3, 3], atol=0.02)
    np.testing.assert_allclose(np.array(task.target), pose_goal, atol=1e-15)  # the orientation came too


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


def test_a_run_does_not_depend_on_the_blas_kernel():
    """The base models and the pose update sum in a fixed order, in C++, so a run is the same with
    another OpenBLAS kernel (it was not, by 0.04 m, when the models used numpy's BLAS products)."""
    code = ("import json, sys; from kinstack import scenario as S, sim; sc = S.load('uvms_intervention'); "
            "log = sim.simulate_scenario(sc, plant='python'); "
            "json.dump(log.eta.tolist(), sys.stdout)")
    env = dict(os.environ, OPENBLAS_CORETYPE="Sandybridge", OPENBLAS_NUM_THREADS="1")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    other_kernel = np.array(json.loads(out.stdout))
    sc = S.load("uvms_intervention")
    native = sim.simulate_scenario(sc)
    assert np.abs(other_kernel - native.eta).max() <= 1e-12


def _flagship_in_current(steady, gusts):
    text = (S.SCENARIO_DIR / "flagship.toml").read_text()
    text = text.replace("steady = [0.0, 0.0, 0.0]       # [m/s]", f"steady = {list(steady)}")
    text = text.replace("gust_amplitude = 0.0           # [m/s]", f"gust_amplitude = {gusts}\ngust_periods = [3.0, 5.0]\nseed = 4")
    return text


@pytest.mark.parametrize("steady, gusts", [((0.06, -0.04, 0.01), 0.0), ((0.0, 0.03, 0.0), 0.08)])
def test_a_current_moves_the_vehicle_the_same_through_python(tmp_path, steady, gusts):
    path = tmp_path / "flagship_current.toml"
    path.write_text(_flagship_in_current(steady, gusts))
    logs = {}
    for plant in ("python", "kinematic"):
        sc = S.load(path)
        assert isinstance(sc.base, kinstack.dynamics.InCurrent)
        logs[plant] = sim.simulate_scenario(sc, plant=plant)
    _assert_same_runs(logs["python"], logs["kinematic"])
    _, calm = _run("flagship", "kinematic")
    assert np.abs(logs["kinematic"].eta - calm.eta).max() > 0.01  # the current moved the vehicle


def test_a_current_carries_a_vehicle_that_holds_still():
    # Zero commands, steady current c: the vehicle drifts at c exactly (world axes), whatever its heading.
    from kinstack.dynamics import Current, InCurrent

    robot = kinstack.load_robot("girona500_arm")
    q0 = np.zeros(robot.n_joints)
    ctrl = kinstack.TaskPriority(robot, [T.Posture(q0, gain=0.0)])
    c = np.array([0.1, -0.05, 0.02])
    eta0 = np.array([1.0, 2.0, 3.0, 0.0, 0.0, 0.7])
    for plant in ("python", "kinematic"):
        base = InCurrent(B.Girona500(), Current(steady=tuple(c)))
        log = sim.simulate(robot, ctrl, base, eta0, q0, 5.0, plant=plant)
        np.testing.assert_allclose(log.eta[-1, :3], eta0[:3] + c * log.t[-1], atol=1e-12)
        np.testing.assert_allclose(log.eta[:, 3:], np.tile(eta0[3:], (len(log.t), 1)), atol=1e-15)
        assert base.t == pytest.approx(5.0)  # the model's clock ran with the loop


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
    vehicle = B.ThrusterVehicle(THRUSTER_LAYOUTS["thruster_auv_arm"])
    mass = D.MassDampingThrusters(vehicle, mass=[30.0, 80.0, 90.0, 100.0], noise=0.01, current=current, seed=5)
    return {"first_order_lag": lag, "mass_damping": mass}


@pytest.mark.parametrize("which", ["first_order_lag", "mass_damping"])
def test_dynamics_models_run_the_same_through_python(which):
    robot, q0, goal = _auv_case()
    logs, states = {}, {}
    for plant in ("python", "kinematic"):
        base = _dynamics_models()[which]
        task = T.Position(goal, gain=1.0)
        ctrl = kinstack.TaskPriority(robot, [T.JointLimit(1, 0.1, 0.2), task], damping=0.01, max_velocity=0.5)
        events = [(4.0, lambda r, c, b: b.base.fail(1), "fail")] if which == "mass_damping" else []
        logs[plant] = sim.simulate(robot, ctrl, base, np.zeros(6), q0, 12.0, control_rate=50, plant_rate=500,
                                       goal_task=task, events=events, plant=plant)
        states[plant] = (base.nu.copy(), base.t, base.rng.bit_generator.state["state"]["state"])
    # The same noise draws: one row per plant step through Python, a stretch at once directly.
    _assert_same_runs(logs["python"], logs["kinematic"])
    np.testing.assert_array_equal(states["kinematic"][0], states["python"][0])
    assert states["kinematic"][1] == pytest.approx(12.0) and states["kinematic"][2] == states["python"][2]
    assert np.ptp(logs["kinematic"].eta[:, 0]) > 0.3  # the vehicle moved


def test_a_multi_rate_scheduler_runs_in_the_loop():
    robot, q0, goal = _auv_case()
    logs = {}
    for plant in ("python", "kinematic"):
        from kinstack import dynamics as D

        base = D.FirstOrderLag(B.Girona500(), time_constants=1.5, current=D.Current(steady=(0.05, 0.0, 0.0)))
        task = T.Position(goal, gain=2.0)
        ctrl = kinstack.TaskPriority(robot, [task], damping=0.01)
        sched = kinstack.MultiRateScheduler(ctrl, 10.0, 100.0, arm_tick="known_base_motion")
        logs[plant] = sim.simulate(robot, ctrl, base, np.zeros(6), q0, 8.0, control_rate=100, plant_rate=1000,
                                       goal_task=task, step=sched.step, plant=plant)
        assert sched.full_updates == 80 and sched.arm_updates == 720
    _assert_same_runs(logs["python"], logs["kinematic"])
    other = kinstack.TaskPriority(robot, [T.Position(goal)])
    with pytest.raises(InvalidArgumentError, match="another controller"):
        sim.simulate(robot, ctrl, B.Girona500(), np.zeros(6), q0, 1.0, step=kinstack.MultiRateScheduler(other, 10, 100).step)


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
def test_scenario_dynamics_run_the_same_through_python(tmp_path, name, dynamics):
    from kinstack import dynamics as D

    path = _with_dynamics(tmp_path, name, dynamics, current="[0.03, -0.02, 0.0]")
    logs = {}
    for plant in ("python", "kinematic"):
        sc = S.load(path)
        assert isinstance(sc.base, (D.FirstOrderLag, D.MassDampingThrusters)) and sc.base.current is not None
        logs[plant] = sim.simulate_scenario(sc, duration=20.0, plant=plant)
    _assert_same_runs(logs["python"], logs["kinematic"])
    if name == "thruster_failure":  # the event reached the thrusters inside the dynamics
        assert len(logs["kinematic"].events) == 1 and not sc.base.base.healthy.all()
        k = int(round(logs["kinematic"].events[0][0] * 50))
        assert np.abs(logs["kinematic"].actuators[k + 2:, 0]).max() == 0.0
    _, kinematic = _run(name, "kinematic")
    assert np.abs(logs["kinematic"].eta[:1000] - kinematic.eta[:1000]).max() > 0.01  # the dynamics changed the run


def test_scenario_dynamics_are_checked(tmp_path):
    with pytest.raises(S.ScenarioError, match=r"dynamics.model: unknown value 'slow'"):
        S.load(_with_dynamics(tmp_path, "flagship", 'model = "slow"'))
    with pytest.raises(S.ScenarioError, match=r"dynamics.model: mass_damping needs base.model = \"thrusters\""):
        S.load(_with_dynamics(tmp_path, "flagship", 'model = "mass_damping"\nmass = 50.0'))
    with pytest.raises(S.ScenarioError, match=r"dynamics.time_constants: expected 6 numbers"):
        S.load(_with_dynamics(tmp_path, "flagship", 'model = "first_order_lag"\ntime_constants = [1.0, 2.0]'))
    with pytest.raises(S.ScenarioError, match=r"dynamics.mass: missing required key"):
        S.load(_with_dynamics(tmp_path, "thruster_failure", 'model = "mass_damping"'))


class _IntegratingRobot:
    """A whole-robot plant written in Python (the protocol of kinstack._core.sim.PythonRobotPlant)
    that integrates the Girona500 model as the kinematic loop does: the same series must come out."""

    def __init__(self, eta0, q0, bad=None):
        self.base, self.eta, self.q, self.bad = B.Girona500(), np.array(eta0, float), np.array(q0, float), bad

    def command(self, zeta, eta, q):
        assert np.array_equal(eta, self.eta) and np.array_equal(q, self.q)  # the loop measures what we reported
        self.qdot = np.array(zeta[4:])
        u = self.base.command(np.array(zeta[:4]), eta)
        return u[:2] if self.bad == "count" else u

    def advance(self, u, dt, states):
        from kinstack._core import integrate_pose

        for s in range(len(states)):
            v, w = self.base.twist(u, self.eta)
            self.eta = np.asarray(integrate_pose(self.eta, v, w, dt))
            self.q = self.q + self.qdot * dt
            states[s, :6], states[s, 6:] = self.eta, self.q
        if self.bad == "nan":
            states[-1, 0] = np.nan


def _loop_series(robot, controller, plant, eta0, q0, steps, rate=40.0, substeps=5):
    from kinstack._core import sim as _sim

    sizes = {"n_joints": robot.n_joints, "dof": robot.dof, "n_tasks": len(controller.tasks), "n_obstacles": 0,
             "n_actuators": plant.n_actuators}
    arrays = {name: np.zeros((steps, *(((sizes[c],) if isinstance(c, str) else c))), dtype=t)
              for name, (c, t) in sim._SERIES.items()}
    loop = _sim.ClosedLoop(controller, np.array(eta0, float), np.array(q0, float), steps, rate, substeps, arrays, None,
                        np.zeros((0, 16)), [], 0.01)
    loop.run(plant, 0, steps, arrays)
    return arrays


def test_a_whole_robot_plant_written_in_python_runs_in_the_c_loop_and_its_mistakes_are_named():
    from kinstack._core import sim as _sim

    robot = kinstack.load_robot("girona500_arm")
    eta0, q0 = np.zeros(6), np.array([0.0, 0.6, 0.8, 0.0])
    goal = np.asarray(robot.ee_pose(eta0, q0))[:3, 3] + [0.4, 0.1, 0.1]

    def controller():
        return kinstack.TaskPriority(robot, [T.JointLimit(1, 0.05, 0.12, -0.7, 0.7, 0.5), T.Position(goal, 2.0)])

    reference = _loop_series(robot, controller(), B.Girona500().plant, eta0, q0, 120)
    ours = _loop_series(robot, controller(), _sim.PythonRobotPlant(_IntegratingRobot(eta0, q0), 4), eta0, q0, 120)
    for name in ("eta", "q", "zeta", "actuators", "task_errors", "limit_margins", "task_margins"):
        np.testing.assert_allclose(ours[name], reference[name], rtol=0, atol=1e-12, err_msg=name)
    assert reference["task_errors"][-1, 1] < 0.05 < reference["task_errors"][0, 1]  # it moved to the goal
    with pytest.raises(InvalidArgumentError, match=r"plant _IntegratingRobot.command\(\)"):
        _loop_series(robot, controller(), _sim.PythonRobotPlant(_IntegratingRobot(eta0, q0, "count"), 4), eta0, q0, 3)
    with pytest.raises(InvalidArgumentError, match=r"plant _IntegratingRobot.advance\(\) left a non-finite"):
        _loop_series(robot, controller(), _sim.PythonRobotPlant(_IntegratingRobot(eta0, q0, "nan"), 4), eta0, q0, 3)
