"""Deterministic fixed-step closed-loop simulation of a vehicle-manipulator system.

The plant runs at ``plant_rate`` [Hz]; the controller at ``control_rate`` [Hz], which must divide
it. At each control step the controller gets the measured ``(eta, q)``, the base model turns the
base part of ``zeta`` into actuator commands, and the arm joints get their rates. Between control
steps the commands are held (zero-order hold) while the plant integrates: the base pose from the
body twist the base model realises (the exact SE(3) exponential of the twist, not a
small-angle shortcut), the joints from their rates.

The loop itself is C++ (``kinstack::sim::ClosedLoop``, ``cpp/src/sim/closed_loop.cpp``), the
same a C++ program runs; this module prepares its series (numpy arrays, in memory or mapped from
disk), runs the events and callbacks between its stretches of steps, and builds the :class:`Log`.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from kinstack._core import InvalidArgumentError
from kinstack.bases import BaseModel, FixedBase
from kinstack.tasks import JointLimit, Obstacle, ScalarSetTask


@dataclass
class Log:
    """Time series of one run (one row per control step), numpy arrays."""

    t: np.ndarray
    eta: np.ndarray
    q: np.ndarray
    zeta: np.ndarray
    actuators: np.ndarray
    task_errors: np.ndarray  # (steps, n_tasks): norm of each task's error (NaN for set tasks)
    activations: np.ndarray  # (steps, n_tasks)
    tip: np.ndarray  # (steps, 3) tip position [m]
    clearances: np.ndarray  # (steps, n_obstacles): |p_tip - c| - r [m], the least over the step's plant sub-steps
    limit_margins: np.ndarray  # (steps, n_joints): min(q - lower, upper - q) over the sub-steps, inf if unlimited
    goal_error: np.ndarray  # (steps,) position error of the goal task [m]
    goal_index: np.ndarray  # (steps,) index of the goal being tracked
    # The conflict report of each control step (TaskPriority.report), (steps, n_tasks):
    task_ranks: np.ndarray | None = None  # rank of J_i P_(i-1) (0 when skipped)
    task_residuals: np.ndarray | None = None  # |a xdot - J zeta| (0 when inactive)
    task_min_singular_values: np.ndarray | None = None  # smallest kept singular value of J_i P_(i-1)
    task_deficient: np.ndarray | None = None  # active and rank < min(rows, dof): lost to the levels above
    task_dropped: np.ndarray | None = None  # dropped for the step by saturation="priority" (below the cut level)
    # Every set task's margin (TaskPriority.margins: signed distance to the border of its safe
    # set, >= 0 inside), the least over the step's plant sub-steps; NaN for equality tasks.
    task_margins: np.ndarray | None = None  # (steps, n_tasks)
    # sigma of each one-row set task (ScalarSetTask.value) at the control steps; NaN otherwise.
    task_values: np.ndarray | None = None  # (steps, n_tasks)
    # For each ScalarSetTask: name -> (bound "lower"/"upper", limit, activation, deactivation).
    set_task_thresholds: dict = field(default_factory=dict)
    # The world shapes the clearance and altitude tasks avoid, at the end of the run: dicts with
    # name, type ("sphere", "capsule", "plane"), radius, a, b (centre / segment) or normal, offset.
    world_shapes: list = field(default_factory=list)
    # The bound on each actuator command (BaseModel.actuator_limits), and the events that ran:
    # (time [s], label).
    actuator_limits: np.ndarray | None = None
    # Robot bodies of the clearance tasks: (frame, type, a, b, radius), frame coordinates.
    robot_bodies: list = field(default_factory=list)
    # True when the world's z points down (NED, the underwater robots): plots draw depth downwards.
    z_down: bool = False
    # A physics engine's run (plant="mujoco"): every pair of geoms that touched (names, kind,
    # first time [s], steps, deepest penetration [m]) and the engine ({"engine", "version"}).
    contacts: list = field(default_factory=list)
    physics: dict = field(default_factory=dict)
    events: list = field(default_factory=list)
    task_names: list[str] = field(default_factory=list)
    actuator_names: list[str] = field(default_factory=list)
    base_axes: list[str] = field(default_factory=list)
    joint_names: list[str] = field(default_factory=list)
    obstacles: list[tuple] = field(default_factory=list)  # (center, radius, activation, deactivation)
    joint_limits: np.ndarray | None = None
    limit_thresholds: dict = field(default_factory=dict)  # joint index -> (lower, upper, alpha, delta)
    goals: np.ndarray | None = None

    def save(self, path) -> Path:
        """Writes every array and the names to a .npz file (under a temporary name, renamed when
        complete: a full disk leaves no partial log)."""
        from kinstack.files import atomic_write

        path = Path(path)
        arrays = {k: v for k, v in self.__dict__.items() if isinstance(v, np.ndarray)}
        thresholds = self.set_task_thresholds
        with atomic_write(path, "wb") as f:
            self._savez(f, arrays, thresholds)
        return path

    def _savez(self, f, arrays, thresholds):
        np.savez(
            f,
            **arrays,
            task_names=np.array(self.task_names),
            actuator_names=np.array(self.actuator_names),
            base_axes=np.array(self.base_axes),
            joint_names=np.array(self.joint_names),
            obstacles=np.array([np.concatenate([c, [r, a, d]]) for c, r, a, d in self.obstacles]).reshape(-1, 6),
            set_task_names=np.array(list(thresholds)),
            set_task_thresholds=np.array([[1.0 if b == "lower" else -1.0, lim, a, d] for b, lim, a, d in thresholds.values()]).reshape(-1, 4),
        )


def _goal(g) -> np.ndarray:
    g = np.asarray(g, dtype=float)
    if g.shape not in ((3,), (4, 4)) or not np.isfinite(g).all():
        raise InvalidArgumentError(f"goals: each goal is a finite (3,) position [m] or (4, 4) pose, received shape {g.shape}")
    return g


def _robot_bodies(tasks) -> list:
    from kinstack.tasks import Clearance

    seen, out = set(), []
    for t in tasks:
        if not isinstance(t, Clearance):
            continue
        for s in (t.body, t.obstacle):
            if s.frame is None:
                continue
            a, b = (s.center, s.center) if s.type == "sphere" else (s.a, s.b)
            key = (s.name, s.frame, s.type, tuple(a), tuple(b), s.radius)  # wrappers are not unique
            if key in seen:
                continue
            seen.add(key)
            out.append((s.frame, s.type, np.array(a), np.array(b), s.radius))
    return out


def _world_shapes(tasks) -> list:
    from kinstack.tasks import Altitude, Clearance

    seen, out = set(), []
    for t in tasks:
        shapes = [t.obstacle] if isinstance(t, Clearance) else [t.seabed] if isinstance(t, Altitude) else []
        for s in shapes:
            if s.frame is not None:
                continue
            d = {"name": s.name, "type": s.type, "radius": s.radius}
            if s.type == "plane":
                d |= {"normal": np.array(s.normal), "offset": s.offset}
            elif s.type == "sphere":
                d |= {"a": np.array(s.center), "b": np.array(s.center)}
            else:
                d |= {"a": np.array(s.a), "b": np.array(s.b)}
            key = repr(sorted((k, np.asarray(v).tolist()) for k, v in d.items()))  # wrappers are not unique
            if key in seen:
                continue
            seen.add(key)
            out.append(d)
    return out


class _Recorder:
    """One row per control step of each time series, in arrays sized once for the whole run:
    in memory, or, with `folder`, as .npy files mapped from disk (np.lib.format.open_memmap),
    so that a long run's memory stays bounded (the operating system writes the pages out)."""

    def __init__(self, steps: int, folder: Path | None):
        self.steps, self.folder, self.arrays = steps, folder, {}
        if folder is not None:
            folder.mkdir(parents=True, exist_ok=True)

    def _make(self, name, tail, dtype):
        shape = (self.steps, *tail)
        if self.folder is None:
            return np.zeros(shape, dtype=dtype)
        from kinstack.files import preallocate

        path = self.folder / f"{name}.npy"
        try:
            a = np.lib.format.open_memmap(path, mode="w+", dtype=dtype, shape=shape)
        except OSError as e:
            from kinstack.files import _write_error

            raise _write_error(path, e) from None
        preallocate(path)  # a full disk is an error now, not a SIGBUS when a page is written
        return a

    def get(self, name: str, tail=(), dtype=float) -> np.ndarray:
        if name not in self.arrays:  # a series with no columns (no obstacles, a fixed base)
            self.arrays[name] = self._make(name, tail, dtype)
        a = self.arrays[name]
        if isinstance(a, np.memmap):
            a.flush()
        return a


def open_stream(folder) -> dict:
    """The time series a run streamed to `folder` (``simulate(..., stream=folder)``), as
    read-only arrays mapped from disk, with ``meta.json``'s names under ``"meta"``."""
    import json

    folder = Path(folder)
    out = {p.stem: np.load(p, mmap_mode="r") for p in sorted(folder.glob("*.npy"))}
    meta = folder / "meta.json"
    out["meta"] = json.loads(meta.read_text()) if meta.exists() else {}
    return out


def _progress(fraction: float, simulated: float = math.nan, started: float | None = None, width: int = 30) -> None:
    """One line on stderr: the bar, the simulated time [s], the wall time and the time left."""
    import time

    filled = int(round(fraction * width))
    line = f"\r[{'#' * filled}{'.' * (width - filled)}] {100 * fraction:5.1f}%"
    if math.isfinite(simulated):
        line += f"  simulated {simulated:.1f} s"
    if started is not None:
        wall = time.monotonic() - started
        left = wall * (1.0 - fraction) / fraction if fraction > 0 else math.nan
        line += f"  wall {wall:.1f} s" + (f", {left:.1f} s left " if math.isfinite(left) else "")
    sys.stderr.write(line)
    if fraction >= 1.0:
        sys.stderr.write("\n")
    sys.stderr.flush()


def _scheduler_of(step):
    """The MultiRateScheduler whose ``step`` method ``step`` is, or None."""
    from kinstack._core import MultiRateScheduler

    owner = getattr(step, "__self__", None)
    if isinstance(owner, MultiRateScheduler) and getattr(step, "__name__", "") == "step":
        return owner
    return None


def _noisy_models(base) -> list:
    """The dynamics models whose C++ plants the loop steps directly and that draw velocity noise:
    their draws are made here, from each model's own generator, before each stretch of steps (a
    model whose methods run in Python draws its own in its ``step``)."""
    from kinstack.bases import runs_natively
    from kinstack.dynamics import _Dynamics

    out, model = [], base
    while model is not None and runs_natively(model):
        if isinstance(model, _Dynamics) and model.noise:
            out.append(model)
        model = model.__dict__.get("base")
    return out


_SERIES = {  # name -> (columns: an int, or the attribute that gives them; dtype)
    "t": ((), float), "eta": ((6,), float), "q": ("n_joints", float), "zeta": ("dof", float),
    "task_errors": ("n_tasks", float), "activations": ("n_tasks", float), "tip": ((3,), float),
    "clearances": ("n_obstacles", float), "limit_margins": ("n_joints", float), "goal_error": ((), float),
    "goal_index": ((), int), "task_ranks": ("n_tasks", int), "task_residuals": ("n_tasks", float),
    "task_min_singular_values": ("n_tasks", float), "task_deficient": ("n_tasks", bool), "task_dropped": ("n_tasks", bool),
    "task_margins": ("n_tasks", float), "task_values": ("n_tasks", float), "actuators": ("n_actuators", float),
}


def goal_switch(goal_task, goals, tolerance: float, hold: float | None = None):
    """The scenario's goals in turn on ``goal_task``, switched as the simulator's loop switches
    them: its C++ ``GoalSwitch`` (the next goal once the task's position error has stayed below
    ``tolerance`` [m] for ``hold`` [s], by default the loop's; a Pose task takes a (4, 4) goal whole, a (3,) goal keeps
    its orientation). Its ``advance(goal_error, dt)`` is called once per control step with its own
    ``error``; ``index`` is the goal the task holds. ``goal_task`` None: no goals (error NaN)."""
    goals = [np.asarray(g, dtype=float) for g in goals] if goal_task is not None else []
    matrices, flags = _goal_matrices(goal_task, goals)
    from kinstack._core import sim as _sim

    return _sim.GoalSwitch(goal_task, matrices, flags, tolerance, *(() if hold is None else (hold,)))


def _goal_matrices(goal_task, goals) -> tuple[np.ndarray, list]:
    """The goals as rows of 16 (homogeneous transforms) and which of them are positions only."""
    from kinstack.tasks import Pose, Position

    if goals and not isinstance(goal_task, (Position, Pose)):
        raise InvalidArgumentError("goals need a Position or Pose goal task")
    matrices, position_only = np.zeros((len(goals), 16)), []
    for i, g in enumerate(goals):
        if g.shape == (4, 4):
            if isinstance(goal_task, Pose) and not np.allclose(g[3], [0, 0, 0, 1], rtol=0, atol=1e-12):
                raise InvalidArgumentError(f"goals[{i}]: the last row of a homogeneous transform must be [0, 0, 0, 1]")
            matrices[i] = g.reshape(16)
        else:
            matrices[i] = np.eye(4).reshape(16)
            matrices[i, [3, 7, 11]] = g
        position_only.append(g.shape == (3,))
    return matrices, position_only


@dataclass
class _Run:
    """One simulate() call's settings, checked."""

    steps: int
    control_rate: float
    substeps: int
    goals: list
    events: list


def _checked_run(duration, control_rate, plant_rate, goals, events, plant) -> _Run:
    if plant not in PLANTS:
        raise InvalidArgumentError(f"plant must be one of {', '.join(map(repr, PLANTS))}, received {plant!r}")
    if not (duration > 0 and math.isfinite(duration)):
        raise InvalidArgumentError(f"duration must be finite and > 0 [s], received {duration}")
    ratio = plant_rate / control_rate if control_rate > 0 else math.inf
    if plant_rate <= 0 or not math.isfinite(ratio) or ratio > 1000 or abs(ratio - round(ratio)) > 1e-9:
        raise InvalidArgumentError(
            f"plant_rate ({plant_rate} Hz) must be a positive integer multiple of control_rate ({control_rate} Hz)"
        )
    if duration * control_rate > 1e7 or duration * plant_rate > 1e8:
        raise InvalidArgumentError(
            f"{duration} s at {control_rate} Hz (plant {plant_rate} Hz) is more than 1e7 control steps or 1e8 plant steps"
        )
    if duration * control_rate < 1:
        raise InvalidArgumentError(f"{duration} s at {control_rate} Hz is less than one control step")
    return _Run(int(round(duration * control_rate)), control_rate, int(round(ratio)), [_goal(g) for g in (goals or [])],
                sorted(events, key=lambda e: e[0]))


def _run_events(run: _Run, t: float, robot, controller, base, ran: list) -> bool:
    """Runs the events due at time t [s] on the Python objects; True if any ran."""
    due = False
    while run.events and run.events[0][0] <= t + 1e-12:
        event = run.events.pop(0)
        event[1](robot, controller, base)
        ran.append((t, event[2] if len(event) > 2 else getattr(event[1], "__name__", "event")))
        due = True
    return due


def _physics_plant(robot, controller, base, eta, q, run: _Run, physics):
    """The MuJoCo plant of a plant="mujoco" run (its ``native()`` is what the C++ loop steps)."""
    from kinstack.mujoco import MujocoPlant, build_scene

    scene = build_scene(robot, base, controller.tasks, eta, run.control_rate * run.substeps, physics)
    engine = MujocoPlant(scene, robot, base, eta, q)
    return engine


def _run_loop(robot, controller, base, eta, q, run: _Run, goal_task, goal_tolerance, rec, ran, on_control, progress,
              step, python_model, engine=None) -> None:
    """The closed loop in C++ (``kinstack._core.sim.ClosedLoop``, ``kinstack::sim``), in stretches
    that end where an event is due (events run here, on the Python objects), at a progress tick,
    or after every step when ``on_control`` is given."""
    import time

    from kinstack._core import sim as _sim
    from kinstack.bases import loop_plant
    from kinstack.tasks import Obstacle

    started = time.monotonic()

    plant = engine.native() if engine is not None else loop_plant(base, python_model)
    sizes = {"n_joints": robot.n_joints, "dof": robot.dof, "n_tasks": len(controller.tasks),
             "n_obstacles": sum(isinstance(t, Obstacle) for t in controller.tasks), "n_actuators": plant.n_actuators}
    for name, (cols, dtype) in _SERIES.items():
        rec.arrays[name] = rec._make(name, (sizes[cols],) if isinstance(cols, str) else cols, dtype)
    goal_matrices, position_only = _goal_matrices(goal_task, run.goals)
    scheduler = _scheduler_of(step) if step is not None else None
    if scheduler is not None and scheduler.controller is not controller:
        raise InvalidArgumentError("the MultiRateScheduler runs another controller than the one simulated")
    loop = _sim.ClosedLoop(controller, eta, q, run.steps, run.control_rate, run.substeps, rec.arrays, goal_task,
                        goal_matrices, position_only, goal_tolerance, scheduler)
    if step is not None and scheduler is None:
        loop.set_step(step)
    noisy = _noisy_models(base) if not (python_model or engine) else []
    steps, tick, k = run.steps, max(1, run.steps // 100), 0
    while k < steps:
        t = k / run.control_rate
        if _run_events(run, t, robot, controller, base, ran):
            # (an event may have changed the model's parameters, and so rebuilt its plant)
            plant = engine.native() if engine is not None else loop_plant(base, python_model)
            noisy = _noisy_models(base) if not (python_model or engine) else []
        end = steps if on_control is None else k + 1
        if progress:
            end = min(end, (k // tick + 1) * tick)
        if run.events:
            end = min(end, _first_step_at(run.events[0][0], k + 1, run.control_rate))
        for model in noisy:
            model.draw_noise((end - k) * run.substeps)
        try:
            t_run = time.perf_counter()
            loop.run(plant, k, end, rec.arrays)
            if engine is not None:
                engine.loop_seconds += time.perf_counter() - t_run
        finally:
            if engine is not None:
                engine.raise_warnings()  # MuJoCo's own words for a diverged step
        if on_control is not None:
            a = rec.arrays
            on_control(t, np.array(a["eta"][k]), np.array(a["q"][k]), np.array(a["zeta"][k]))
        k = end
        if progress and (k % tick == 0 or k == steps):
            _progress(k / steps, k / run.control_rate, started)


def _first_step_at(time: float, k: int, control_rate: float) -> int:
    """The first control step from k on at which an event due at ``time`` [s] runs (t + 1e-12 >=
    time with t = k / control_rate)."""
    k = max(k, int(math.floor((time - 1e-12) * control_rate)) - 1)
    while not (time <= k / control_rate + 1e-12):
        k += 1
    return k


def _make_log(robot, controller, base, rec, ran, goals) -> Log:
    """The Log of a finished run: the recorded series and what the plots and exports need."""
    tasks = list(controller.tasks)
    n_tasks, dof = len(tasks), robot.dof
    obstacles = [t for t in tasks if isinstance(t, Obstacle)]
    scalar = [t for t in tasks if isinstance(t, ScalarSetTask)]
    return Log(
        t=rec.get("t"),
        eta=rec.get("eta", (6,)),
        q=rec.get("q", (robot.n_joints,)),
        zeta=rec.get("zeta", (dof,)),
        actuators=rec.get("actuators", (0,)),
        task_errors=rec.get("task_errors", (n_tasks,)),
        activations=rec.get("activations", (n_tasks,)),
        tip=rec.get("tip", (3,)),
        clearances=rec.get("clearances", (len(obstacles),)),
        limit_margins=rec.get("limit_margins", (robot.n_joints,)),
        goal_error=rec.get("goal_error"),
        goal_index=rec.get("goal_index", (), int),
        task_ranks=rec.get("task_ranks", (n_tasks,), int),
        task_residuals=rec.get("task_residuals", (n_tasks,)),
        task_min_singular_values=rec.get("task_min_singular_values", (n_tasks,)),
        task_deficient=rec.get("task_deficient", (n_tasks,), bool),
        task_dropped=rec.get("task_dropped", (n_tasks,), bool),
        task_margins=rec.get("task_margins", (n_tasks,)),
        task_values=rec.get("task_values", (n_tasks,)),
        set_task_thresholds={t.name: (t.bound, t.limit, t.activation_threshold, t.deactivation_threshold) for t in scalar},
        world_shapes=_world_shapes(tasks),
        robot_bodies=_robot_bodies(tasks),
        actuator_limits=np.asarray(base.actuator_limits(), dtype=float),
        events=ran,
        task_names=[x.name for x in tasks],
        actuator_names=list(base.actuator_names),
        base_axes=list(robot.base_axes),
        joint_names=list(robot.joint_names),
        obstacles=[(np.array(o.center), o.radius, o.activation_distance, o.deactivation_distance) for o in obstacles],
        joint_limits=np.array(robot.joint_limits),
        limit_thresholds={t.joint_index: (t.lower, t.upper, t.activation_threshold, t.deactivation_threshold)
                          for t in tasks if isinstance(t, JointLimit)},
        goals=np.array([g[:3, 3] if g.shape == (4, 4) else g for g in goals]) if goals else None,
    )


def _write_meta(log: Log, stream) -> None:
    import json

    from kinstack.files import write_text

    meta = {k: v for k, v in log.__dict__.items() if k in ("task_names", "actuator_names", "base_axes", "joint_names")}
    write_text(Path(stream) / "meta.json", json.dumps(meta, indent=1) + "\n")


PLANTS = ("kinematic", "python", "mujoco")
"""The plants :func:`simulate` runs: ``"kinematic"``, kinstack's base models; ``"python"``, the same with the base model called through
its Python methods (as a model written in Python is); ``"mujoco"``, the MuJoCo physics engine
(:mod:`kinstack.mujoco`, the extra ``kinstack[mujoco]``)."""


def simulate(
    robot,
    controller,
    base: BaseModel | None,
    eta0,
    q0,
    duration: float,
    control_rate: float = 100.0,
    plant_rate: float = 1000.0,
    goal_task=None,
    goals=None,
    goal_tolerance: float = 0.01,
    events=(),
    on_control: Callable | None = None,
    progress: bool = False,
    step: Callable | None = None,
    stream=None,
    plant: str = "kinematic",
    physics=None,
) -> Log:
    """Runs the closed loop and returns the :class:`Log`.

    Args:
        robot, controller: the :class:`kinstack.Robot` and its :class:`kinstack.TaskPriority`.
        base: the base model (``None`` for a fixed base); its axes must be the robot's. A model
            written in Python runs too (the loop calls its methods, at Python speed).
        eta0, q0: initial base pose (6,) and joints (n_joints,).
        duration: simulated time [s].
        control_rate, plant_rate: [Hz]; plant_rate must be an integer multiple of control_rate, at
            most 1000 times it; at most 1e7 control steps and 1e8 plant steps in all.
        goal_task: the Position or Pose task whose target follows ``goals``.
        goals: sequence of (3,) positions [m] or (4, 4) poses (a Pose task takes the orientation
            too; a (3,) goal keeps its orientation); the next one is set once the goal task's
            position error stays below ``goal_tolerance`` [m] for 0.5 s.
        events: sequence of ``(time [s], callable(robot, controller, base))`` or ``(time, callable,
            label)``, run once; the log records ``(time, label)``.
        on_control: optional ``callable(t, eta, q, zeta)`` after each control step.
        progress: print a progress bar on stderr.
        step: what runs at each control step, ``callable(eta, q) -> zeta`` (default
            ``controller.update``; e.g. a :class:`kinstack.MultiRateScheduler`'s ``step``, which
            runs in C++). It must run the controller's update of (eta, q): the loop records the
            controller's data (tip, conflict report) after it.
        stream: a folder: every time series is written there as it runs (one ``.npy`` per
            series, mapped from disk, plus ``meta.json``), so that a long run's memory stays
            bounded; the returned log's arrays are those files (read them later with
            :func:`open_stream`). Default: in memory.
        plant: what the controller drives, one of :data:`PLANTS`.
        physics: with ``plant="mujoco"``, a :class:`kinstack.mujoco.PhysicsOptions` (default:
            its defaults). The controller then runs on the state MuJoCo measures; the log gets
            MuJoCo's ``contacts`` and the engine's version (``physics``).

    The loop is ``kinstack::sim::ClosedLoop`` (C++): per control step the update, the base
    model's command, one row of every series, the goal switching, then the plant steps (the
    model's twist and step, the exact SE(3) pose update, the joints, the worst margins and
    clearances over the sub-steps).
    """
    base = base or FixedBase()
    base.check_axes(robot.base_axes)
    run = _checked_run(duration, control_rate, plant_rate, goals, events, plant)
    eta, q = np.array(eta0, dtype=float), np.array(q0, dtype=float)
    ran = []
    base.reset()
    controller.reset()
    rec = _Recorder(run.steps, Path(stream) if stream is not None else None)
    if physics is not None and plant != "mujoco":
        raise InvalidArgumentError(f"physics options are for plant='mujoco', received plant={plant!r}")
    engine = _physics_plant(robot, controller, base, eta, q, run, physics) if plant == "mujoco" else None
    _run_loop(robot, controller, base, eta, q, run, goal_task, goal_tolerance, rec, ran, on_control, progress, step,
              python_model=plant == "python", engine=engine)
    log = _make_log(robot, controller, base, rec, ran, run.goals)
    if engine is not None:
        from kinstack.mujoco import mujoco_version

        log.contacts = engine.contacts()
        log.physics = {"engine": "mujoco", "version": mujoco_version(), "peak_effort": engine.peak_efforts(),
                       "joint_effort": engine.joint_efforts(),
                       # wall time [s] of the C++ loop and of MuJoCo's own steps in it (what kinstack adds: the rest)
                       "loop_wall_s": engine.loop_seconds, "engine_wall_s": engine.stepper.engine_seconds}
    if stream is not None:
        _write_meta(log, stream)
    return log


def simulate_scenario(scenario, *, duration: float | None = None, **options) -> Log:
    """Runs a loaded :class:`kinstack.scenario.Scenario` whole: its robot, controller, base model,
    initial state, rates, goals (with its goal task and tolerance) and events, for its duration
    or ``duration`` [s]. ``options`` are :func:`simulate`'s other keywords (``on_control``,
    ``progress``, ``step``, ``stream``, ``plant``, ``physics``) or overrides of the scenario's
    own (``goals``, ``events``, ...). The plant is the scenario's ``[simulation] plant`` unless
    ``plant`` names one; a MuJoCo run takes its physics from the ``[mujoco]`` table."""
    sc = scenario
    run = dict(goal_task=sc.goal_task, goals=sc.goals, goal_tolerance=sc.tolerance, events=list(sc.events))
    run.update(options)
    if run.get("plant") is None:
        run["plant"] = sc.plant
    if run["plant"] == "mujoco" and run.get("physics") is None:
        run["physics"] = sc.physics_options()
    return simulate(sc.robot, sc.controller, sc.base, sc.eta0, sc.q0, sc.duration if duration is None else duration,
                    sc.control_rate, sc.plant_rate, **run)

