"""Scenario files: TOML descriptions of a closed-loop run, validated key by key.

A scenario names a robot, a base model, the task stack in priority order, goals, obstacles,
the duration and the rates. Every error names the file, the key and what was expected.
See ``scenarios/*.toml`` for complete examples and the README for the reference.
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from kinstack import bases
from kinstack import tasks as task_classes
from kinstack._core import Batch, Error, InvalidArgumentError, Robot, TaskPriority
from kinstack.robots import ROBOTS, Z_DOWN_ROBOTS, urdf_path
from kinstack.thruster_layouts import THRUSTER_LAYOUTS
from kinstack.scenario.context import LoadContext, ScenarioError
from kinstack.scenario.schema import (
    CONTROLLER_KEYS,
    COLLISION_KEYS,
    CURRENT_KEYS,
    DYNAMICS_KEYS,
    EVENT_KEYS,
    EXPECT_KEYS,
    GOAL_KEYS,
    INITIAL_KEYS,
    MOUNT_KEYS,
    MUJOCO_KEYS,
    ROBOT_KEYS,
    SHAPE_KEYS,
    SIMULATION_KEYS,
    TASK_KEYS,
    THRUSTER_BASE_KEYS,
    THRUSTER_KEYS,
    TOP_KEYS,
)
from kinstack.scenario.task_tables import TASK_BUILDERS, _TaskTable, relative_path, task_kind  # noqa: F401 (task_kind: public)


SCENARIO_DIR = Path(__file__).resolve().parents[1] / "scenarios"
# Limits no one reaches by intent, checked when a scenario is loaded (and by kinstack.sim): a
# run of at most 1e7 control steps (a day at 100 Hz) and 1e8 plant steps, plant rate at most
# 1000 times the control rate.
MAX_CONTROL_STEPS = 1e7
MAX_PLANT_STEPS = 1e8
MAX_RATE_RATIO = 1000


def _collision_bodies(ctx: LoadContext, robot: Robot, collision: dict, here: Path) -> dict:
    """``bodies = "collision"``: the robot's bodies from its URDF (kinstack.collision), by name."""
    import warnings

    from kinstack.collision import MeshBoundWarning, collision_bodies

    dirs = collision.get("package_dirs", [])
    if not isinstance(dirs, list) or not all(isinstance(d, str) for d in dirs):
        ctx.fail("collision.package_dirs", f"expected an array of folder paths, received {dirs!r}")
    exclude = collision.get("exclude", [])
    if not isinstance(exclude, list) or not all(isinstance(p, list) and len(p) == 2 and all(isinstance(x, str) for x in p)
                                                for p in exclude):
        ctx.fail("collision.exclude", f"expected an array of [link, link] pairs, received {exclude!r}")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", MeshBoundWarning)
        try:
            made = collision_bodies(robot, package_dirs=[relative_path(here, d) for d in dirs])
        except Error as e:
            ctx.fail("bodies", str(e))
    for w in caught:  # said once, as the loader's note (the mesh stand-ins are conservative)
        import sys

        print(f"kinstack: note: {w.message}", file=sys.stderr)
    if not made:
        ctx.fail("bodies", "the URDF has no <collision> element on the links of the chain")
    return {b.name: b for b in made}


def _shapes(ctx: LoadContext, specs, key: str, robot: Robot, on_robot: bool) -> dict:
    """[[bodies]] (carried by a link: `link` required) or [[obstacles]] (world shapes)."""
    import kinstack

    if not isinstance(specs, list):
        ctx.fail(key, f"expected an array of tables ([[{key}]]), received {specs!r}")
    made = {}
    for i, spec in enumerate(specs):
        k = f"{key}[{i}]"
        if not isinstance(spec, dict):
            ctx.fail(k, "expected a table")
        shape = ctx.string(spec.get("shape"), f"{k}.shape", {"sphere", "capsule"} if on_robot else SHAPE_KEYS)
        allowed = dict(SHAPE_KEYS[shape])
        if "link" in allowed:
            allowed["link"] = on_robot
            if not on_robot:
                allowed.pop("link")
        ctx.table(spec, k, allowed)
        name = ctx.string(spec["name"], f"{k}.name")
        if name in made:
            ctx.fail(f"{k}.name", f"a second shape called {name!r}")
        link = None
        if on_robot:
            link = spec["link"]
            if isinstance(link, bool) or not isinstance(link, (str, int)):
                ctx.fail(f"{k}.link", f"expected a link name or a frame index, received {link!r}")
            try:
                robot.frame_index(link)
            except Error as e:
                ctx.fail(f"{k}.link", str(e))
        try:
            if shape == "sphere":
                made[name] = kinstack.Sphere(ctx.number(spec["radius"], f"{k}.radius", 0.0), frame=link,
                                             point=ctx.vector(spec.get("center", [0, 0, 0]), f"{k}.center", 3), name=name)
            elif shape == "capsule":
                made[name] = kinstack.Capsule(ctx.number(spec["radius"], f"{k}.radius", 0.0), ctx.vector(spec["a"], f"{k}.a", 3),
                                              ctx.vector(spec["b"], f"{k}.b", 3), frame=link, name=name)
            else:
                made[name] = kinstack.Plane(ctx.vector(spec["normal"], f"{k}.normal", 3), ctx.number(spec["offset"], f"{k}.offset"),
                                            name=name)
        except Error as e:
            ctx.fail(k, str(e))
    return made


@dataclass
class Scenario:
    """A loaded scenario: everything needed to build and run it."""

    name: str
    description: str
    source: str
    robot: Robot
    base: bases.BaseModel
    controller: TaskPriority
    tasks: list
    goal_task: Any
    goals: list
    eta0: np.ndarray
    q0: np.ndarray
    duration: float
    control_rate: float
    plant_rate: float
    tolerance: float
    events: list = field(default_factory=list)
    expect: dict = field(default_factory=dict)
    z_down: bool = False  # the world's z points down (NED): the shipped underwater robots, or world = "ned"
    # Where the robot comes from, for tools that rebuild it (the viewer, the exports): the URDF
    # file (absolute), its tip and root links and the base axes.
    robot_spec: dict = field(default_factory=dict)
    # The plant of simulate_scenario: "kinematic" (kinstack's base models) or "mujoco"
    # ([simulation] plant), and the [mujoco] table's values (kinstack.mujoco.PhysicsOptions).
    plant: str = "kinematic"
    physics: dict = field(default_factory=dict)
    # Every shape of the world and on the robot that the file declares ([[obstacles]], [[bodies]]),
    # whether or not a task names it: what an independent check (MuJoCo's contacts) must see.
    world: list = field(default_factory=list)
    # Pairs of links that never collide: the SRDF's disable_collisions and [collision] exclude.
    disabled_pairs: list = field(default_factory=list)
    # The [controller] table's options of `controller` (TaskPriority's keyword arguments).
    controller_options: dict = field(default_factory=dict)
    # Where it was loaded from and with which overrides (None for a scenario from a string): what
    # loading it again with one more override needs (the ROS 2 node's "solver" parameter).
    path: Path | None = None
    overrides: dict = field(default_factory=dict)

    def batch(self, n: int, threads: int | None = None) -> Batch:
        """``n`` copies of this scenario's stack with its controller's options, in one
        :class:`kinstack.Batch` (every copy starts with the file's targets; see
        :meth:`kinstack.Batch.set_targets`)."""
        return Batch(self.robot, self.tasks, n, threads=threads, **self.controller_options)

    def physics_options(self, **overrides):
        """The MuJoCo plant's :class:`kinstack.mujoco.PhysicsOptions` of this scenario: its
        ``[mujoco]`` table, its world's orientation, its URDF's package folders and every shape
        of :attr:`world`."""
        from kinstack.mujoco import PhysicsOptions

        options = dict(self.physics, z_down=self.z_down, package_dirs=tuple(self.robot_spec.get("package_dirs", ())),
                       shapes=tuple(self.world), disabled_pairs=tuple(self.disabled_pairs))
        return PhysicsOptions(**(options | overrides))


# The [base] models that move a shipped robot's preset base axes.
_MODELS_FOR_PRESET = {"floating": "floating", "girona500": "girona500, thrusters or multirotor",
                      "unicycle": "unicycle, differential_drive or car_like", "planar": "mecanum (or planar)"}


def _robot(ctx: LoadContext, spec, base_axes, here: Path, held: bool = False) -> Robot:
    if isinstance(spec, str):
        ctx.string(spec, "robot", ROBOTS)
        file, tip, preset = ROBOTS[spec]
        if not base_axes and preset != "fixed" and not held:
            # Without [base] the plant would hold the vehicle still while nothing says so: a goal
            # out of the arm's reach then drives the joints far past their limits.
            ctx.fail("base", f"robot {spec!r} is a vehicle (base preset {preset!r}), but the scenario has no [base] "
                             f"table, so its base would not move; add [base] with model = "
                             f"{_MODELS_FOR_PRESET[preset]} (\"floating\": the body twist as commanded), or name "
                             f"model = \"fixed\" to hold it still on purpose")
        return Robot.from_urdf(str(urdf_path(spec)), tip, base=base_axes)
    ctx.table(spec, "robot", ROBOT_KEYS)
    if ("urdf" in spec) == ("mjcf" in spec):
        ctx.fail("robot", "name the robot's description by exactly one of urdf and mjcf")
    key = "urdf" if "urdf" in spec else "mjcf"
    path = Path(ctx.string(spec[key], f"robot.{key}"))
    if not path.is_absolute():
        path = here / path
    tip = ctx.string(spec["tip"], "robot.tip")
    try:
        if key == "mjcf":
            if spec.get("mount") is not None:
                ctx.fail("robot.mount", "an MJCF robot is placed by its file (its root body's pos and orientation)")
            from kinstack.mujoco.mjcf import robot_from_mjcf  # (the extra kinstack[mujoco])

            return robot_from_mjcf(str(path), tip, base=base_axes or "fixed", root=spec.get("root"))
        return Robot.from_urdf(str(path), tip, root=spec.get("root"), base=base_axes, mount=_mount(ctx, spec.get("mount")))
    except Error as e:
        ctx.fail("robot", str(e))


def _mount(ctx: LoadContext, spec) -> np.ndarray | None:
    """``robot.mount``: where the URDF's root link sits in the body frame, as ``{ xyz = [m],
    rpy = [rad] }`` (URDF's convention: R = Rz(yaw) Ry(pitch) Rx(roll)) or a 4x4 transform."""
    if spec is None:
        return None
    if isinstance(spec, list):
        if len(spec) != 4 or not all(isinstance(row, list) for row in spec):
            ctx.fail("robot.mount", f"expected {{ xyz = [...], rpy = [...] }} or a 4x4 array, received {spec!r}")
        return np.array([ctx.vector(row, f"robot.mount[{i}]", 4) for i, row in enumerate(spec)])
    ctx.table(spec, "robot.mount", MOUNT_KEYS)
    from kinstack.geometry import rotation_rpy

    T = np.eye(4)
    T[:3, 3] = ctx.vector(spec.get("xyz", [0.0, 0.0, 0.0]), "robot.mount.xyz", 3)
    T[:3, :3] = rotation_rpy(*ctx.vector(spec.get("rpy", [0.0, 0.0, 0.0]), "robot.mount.rpy", 3))
    return T


def _base(ctx: LoadContext, spec) -> bases.BaseModel:
    if spec is None:
        return bases.FixedBase()
    ctx.table(spec, "base", {k: False for k in spec} | {"model": True})
    model = ctx.string(spec["model"], "base.model", bases.BASE_MODELS)
    params = {k: v for k, v in spec.items() if k != "model"}
    if model == "thrusters":
        ctx.table(params, "base", {k: v for k, v in THRUSTER_BASE_KEYS.items() if k != "model"})
        if "layout" in params:
            layout = THRUSTER_LAYOUTS[ctx.string(params.pop("layout"), "base.layout", THRUSTER_LAYOUTS)]
        elif "thrusters" in params:
            layout = []
            thrusters = params.pop("thrusters")
            if not isinstance(thrusters, list) or not thrusters:
                ctx.fail("base.thrusters", f"expected an array of tables ([[base.thrusters]]), received {thrusters!r}")
            for i, t in enumerate(thrusters):
                k = f"base.thrusters[{i}]"
                ctx.table(t, k, THRUSTER_KEYS)
                layout.append((ctx.string(t["name"], k + ".name"), ctx.vector(t["position"], k + ".position", 3),
                               ctx.vector(t["direction"], k + ".direction", 3)))
        else:
            ctx.fail("base", "a thruster vehicle needs 'layout' or 'thrusters'")
        if "axes" in params:
            axes = params["axes"]
            if not isinstance(axes, list) or not axes or not all(isinstance(a, str) for a in axes):
                ctx.fail("base.axes", f"expected a non-empty array of axis names (yaw, x, y, z, ...), received {axes!r}")
            params["axes"] = tuple(axes)
        for k in ("damping", "weights"):
            if k in params:
                params[k] = ctx.vector(params[k], f"base.{k}")
        if "max_thrust" in params:
            params["max_thrust"] = ctx.number(params["max_thrust"], "base.max_thrust", 0.0, exclusive=True)
        try:
            return bases.ThrusterVehicle(layout, **params)
        except (TypeError, ValueError, Error) as e:
            ctx.fail("base", str(e))
    cls = bases.BASE_MODELS[model]
    import dataclasses

    valid = {f.name for f in dataclasses.fields(cls) if f.init} if dataclasses.is_dataclass(cls) else set()
    for k, v in params.items():
        if k not in valid:
            ctx.fail(f"base.{k}", f"unknown parameter of base model {model!r}; valid: {', '.join(sorted(valid)) or 'none'}")
        ctx.number(v, f"base.{k}", 0.0, exclusive=True)
    try:
        return cls(**params)
    except Error as e:
        ctx.fail("base", str(e))


def _task(ctx: LoadContext, spec, i: int, robot: Robot, tip0: np.ndarray, bodies=None, obstacles=None, state0=None,
          collision=None, here: Path = Path(".")):
    """The tasks one ``[[tasks]]`` table makes (a joint_limit or clearance table may make several)."""
    key = f"tasks[{i}]"
    if not isinstance(spec, dict):
        ctx.fail(key, "expected a table")
    kind = spec.get("type")
    kind = ctx.string(kind, f"{key}.type", TASK_KEYS)
    ctx.table(spec, key, TASK_KEYS[kind])
    made = TASK_BUILDERS[kind](_TaskTable(ctx, spec, key, robot, tip0, bodies, obstacles, state0, collision, here))
    if "name" in spec:
        if len(made) != 1:
            ctx.fail(f"{key}.name", "a name needs a task that makes a single task (give one body and one obstacle)")
        made[0].name = ctx.string(spec["name"], f"{key}.name")
    return made


_KEY_PART = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)")


def parse_key(key: str) -> list:
    """A scenario key as written in the file (``controller.max_velocity``, ``tasks[2].activation``)
    as a path of table names and list indices; ValueError when it is not of that form."""
    path = []
    for part in key.split("."):
        m = _KEY_PART.fullmatch(part)
        if not m:
            raise ValueError(part)
        path.append(m.group(1))
        path += [int(i) for i in re.findall(r"\[(\d+)\]", m.group(2))]
    return path


def get_key(data, path):
    for p in path:
        data = data[p]
    return data


def set_key(data, path, value):
    if len(path) == 2 and isinstance(path[0], str) and path[0] in TOP_KEYS and path[0] not in data:
        data[path[0]] = {}  # a top-level table the file leaves out ([mujoco], [current]): the loader checks it
    get_key(data, path[:-1])[path[-1]] = value


def _defaulted_key(path) -> bool:
    """Whether ``path`` is a key with a default that a file may leave out (``mujoco.joint_gain``,
    ``robot.mount``, ``controller.damping``): ``--set`` may give it though the file does not."""
    from kinstack.scenario import schema

    tables = {"robot": schema.ROBOT_KEYS, "controller": schema.CONTROLLER_KEYS, "simulation": schema.SIMULATION_KEYS,
              "mujoco": schema.MUJOCO_KEYS, "current": schema.CURRENT_KEYS, "initial": schema.INITIAL_KEYS,
              "expect": schema.EXPECT_KEYS, "collision": schema.COLLISION_KEYS}
    if len(path) == 1:
        return isinstance(path[0], str) and path[0] in TOP_KEYS
    return len(path) == 2 and isinstance(path[1], str) and path[1] in tables.get(path[0], {})


def _set_defaulted(data: dict, path: list, value) -> bool:
    """Sets a defaulted key (and the tables it needs) that the file may not write; False when a
    table on the way is something else in the file (then the key is checked as written)."""
    table = data
    for name in path[:-1]:
        table = table.setdefault(name, {})
        if not isinstance(table, dict):
            return False
    table[path[-1]] = value
    return True


def apply_overrides(data: dict, overrides: dict, source: str) -> dict:
    """``data`` (a scenario's TOML table) with each ``key -> value`` of ``overrides`` set
    (``kinstack run --set KEY=VALUE``); a key must be in the file, or be one with a default."""
    for key, value in overrides.items():
        try:
            path = parse_key(key)
            if all(isinstance(p, str) for p in path) and _defaulted_key(path[:2]) and _set_defaulted(data, path, value):
                continue
            parent = get_key(data, path[:-1])
            if isinstance(path[-1], int) and not (isinstance(parent, list) and path[-1] < len(parent)):
                raise IndexError(key)
            if not isinstance(path[-1], int) and not isinstance(parent, dict):
                raise TypeError(key)
        except (ValueError, KeyError, IndexError, TypeError):
            raise ScenarioError(f"scenario {source}: --set {key}: not a key of the scenario (write it as in the file: "
                                "table.key, array[index].key)") from None
        set_key(data, path, value)
    return data


def load(path, overrides: dict | None = None) -> Scenario:
    """Loads and checks a scenario file; ``path`` may also be a shipped scenario's name.
    ``overrides`` (scenario key -> value) replace values of the file before it is checked."""
    path = Path(path)
    if not path.suffix and not path.exists():
        shipped = SCENARIO_DIR / f"{path}.toml"
        if not shipped.exists():
            raise ScenarioError(f"unknown scenario {str(path)!r}; shipped scenarios: {', '.join(list_scenarios())}")
        path = shipped
    ctx = LoadContext(f"'{path}'")
    from kinstack._core import FileError

    if path.is_dir():
        raise FileError(f"scenario '{path}' is a directory, not a scenario file")
    if path.exists() and not path.is_file():
        raise FileError(f"scenario '{path}' is not a regular file")
    if path.exists() and path.stat().st_size > MAX_SCENARIO_BYTES:
        raise FileError(f"scenario '{path}' has {path.stat().st_size} bytes, more than the {MAX_SCENARIO_BYTES} accepted")
    try:
        text = path.read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise FileError(f"scenario file '{path}' does not exist") from None
    except UnicodeDecodeError as e:
        raise ScenarioError(f"scenario '{path}': not UTF-8 text (byte {e.start}: {e.reason})") from None
    sc = from_dict(apply_overrides(_parse_toml(text, ctx), overrides or {}, ctx.source), ctx, path.parent, path.stem)
    sc.path, sc.overrides = path, dict(overrides or {})
    return sc


# A scenario is a few kB; TOML nested deeper than this (arrays in arrays ...) is refused before
# the parser, which recurses once per level.
MAX_SCENARIO_BYTES = 1 << 20
MAX_TOML_DEPTH = 32


def _parse_toml(text: str, ctx: LoadContext) -> dict:
    # Brackets outside strings and comments. A string or a comment ends at the latest with its
    # line, so an apostrophe in a comment ("the arm's tip") cannot hide what follows.
    depth, deepest, quote, comment = 0, 0, None, False
    for ch in text:
        if ch == "\n":
            quote, comment = None, False
        elif comment:
            continue
        elif quote:
            if ch == quote:
                quote = None
        elif ch in "\"'":
            quote = ch
        elif ch == "#":
            comment = True
        elif ch in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif ch in "]}":
            depth -= 1
    if deepest > MAX_TOML_DEPTH:
        raise ScenarioError(f"scenario {ctx.source}: TOML nested more than {MAX_TOML_DEPTH} levels deep; a scenario needs a few")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(f"scenario {ctx.source}: invalid TOML: {e}") from None
    except ValueError as e:  # an integer of more than 4300 digits (Python's int limit)
        raise ScenarioError(f"scenario {ctx.source}: invalid TOML: {e}") from None
    except RecursionError:
        raise ScenarioError(f"scenario {ctx.source}: TOML nested too deeply") from None


def loads(text: str, source: str = "<string>", base_dir=".") -> Scenario:
    """Parses a scenario from TOML text; ``source`` names it in errors, ``base_dir`` resolves
    relative URDF paths."""
    ctx = LoadContext(source)
    return from_dict(_parse_toml(text, ctx), ctx, Path(base_dir), "scenario")


def _output_name(ctx: LoadContext, data: dict, default_name: str) -> str:
    """The scenario's name, which names its output folder (``out/NAME``): a plain file name, so
    that no scenario file can move a write outside the folder the user chose. Without a ``name``
    key, the file's stem with any other character as ``_``."""
    from kinstack.files import plain_name

    if "name" not in data:
        return re.sub(r"[^A-Za-z0-9_.-]", "_", default_name).lstrip(".")[:100] or "scenario"
    try:
        return plain_name(ctx.string(data["name"], "name"), "name")
    except InvalidArgumentError as e:
        ctx.fail("name", str(e).removeprefix("name: "))


def _bound(ctx, value, key: str, dof: int):
    """A [controller] bound: one number (> 0) for every DOF, or a list of one per DOF."""
    return ctx.vector(value, key, dof) if isinstance(value, list) else ctx.number(value, key, 0.0, exclusive=True)


def from_dict(data: dict, ctx: LoadContext, here: Path, default_name: str = "scenario") -> Scenario:
    ctx.table(data, "", TOP_KEYS)
    base = _base(ctx, data.get("base"))
    held = isinstance(data.get("base"), dict) and data["base"].get("model") == "fixed"  # a vehicle held still on purpose
    robot = _robot(ctx, data["robot"], base.axes, here, held=held)
    init = ctx.table(data["initial"], "initial", INITIAL_KEYS)
    eta0 = ctx.vector(init.get("eta", [0.0] * 6), "initial.eta", 6)
    q0 = ctx.vector(init.get("q", [0.0] * robot.n_joints), "initial.q", robot.n_joints)
    tip0 = robot.ee_pose(eta0, q0)[:3, 3]

    if not isinstance(data["tasks"], list) or not data["tasks"]:
        ctx.fail("tasks", "expected a non-empty array of tables ([[tasks]])")
    collision = ctx.table(data.get("collision", {}), "collision", COLLISION_KEYS)
    bodies = _collision_bodies(ctx, robot, collision, here) if data.get("bodies") == "collision" \
        else _shapes(ctx, data.get("bodies", []), "bodies", robot, True)
    obstacles = obstacles_declared = _shapes(ctx, data.get("obstacles", []), "obstacles", robot, False)
    for name in set(bodies) & set(obstacles):
        ctx.fail("obstacles", f"{name!r} names both a body and an obstacle")
    stack = []
    for i, spec in enumerate(data["tasks"]):
        try:
            stack += _task(ctx, spec, i, robot, tip0, bodies, obstacles, (eta0, q0), collision, here)
        except ScenarioError:
            raise
        except Error as e:
            ctx.fail(f"tasks[{i}]", str(e))
    obstacles = [t for t in stack if isinstance(t, task_classes.Obstacle) and t.name == "obstacle"]
    for k, o in enumerate(obstacles):
        o.name = f"obstacle[{k}]"
    goal_task = next((t for t in reversed(stack) if isinstance(t, (task_classes.Position, task_classes.Pose))), None)

    goals = []
    for i, g in enumerate(data.get("goals", [])):
        k = f"goals[{i}]"
        ctx.table(g, k, GOAL_KEYS)
        if ("position" in g) == ("offset" in g):
            ctx.fail(k, "give exactly one of 'position' (world [m]) or 'offset' (from the initial tip [m])")
        p = ctx.vector(g["position"], k + ".position", 3) if "position" in g else tip0 + ctx.vector(g["offset"], k + ".offset", 3)
        if "rpy" in g:  # a pose goal: for a pose task, the orientation as well
            from kinstack.geometry import rotation_rpy

            M = np.eye(4)
            M[:3, :3] = rotation_rpy(*ctx.vector(g["rpy"], k + ".rpy", 3))
            M[:3, 3] = p
            p = M
        goals.append(p)
    if goals and goal_task is None:
        ctx.fail("goals", "goals need a position or pose task in the stack")
    if any(np.shape(g) == (4, 4) for g in goals) and not isinstance(goal_task, task_classes.Pose):
        ctx.fail("goals", "a goal with rpy needs a pose task to follow it (the last position/pose task is a position task)")

    c = ctx.table(data.get("controller", {}), "controller", CONTROLLER_KEYS)
    mv = c.get("max_velocity")
    # "urdf": each joint's <limit velocity>, none on the base axes, as TaskPriority reads it
    if mv is not None and mv != "urdf":
        mv = _bound(ctx, mv, "controller.max_velocity", robot.dof)
    s = ctx.table(data["simulation"], "simulation", SIMULATION_KEYS)
    control_rate = ctx.number(s.get("control_rate", 100.0), "simulation.control_rate", 0.0, exclusive=True)
    solver = ctx.string(c.get("solver", "recursive"), "controller.solver", {"recursive", "hqp"})
    ma = c.get("max_acceleration")
    if ma is not None:
        if solver != "hqp":
            ctx.fail("controller.max_acceleration", 'a hard bound of solver "hqp"; set controller.solver = "hqp" to use it')
        ma = _bound(ctx, ma, "controller.max_acceleration", robot.dof)
    options = dict(damping=ctx.number(c.get("damping", 0.0), "controller.damping", 0.0), max_velocity=mv,
                   tolerance=ctx.number(c.get("tolerance", 1e-6), "controller.tolerance", 0.0),
                   switching=ctx.string(c.get("switching", "discrete"), "controller.switching", {"discrete", "continuous"}),
                   saturation=ctx.string(c.get("saturation", "uniform"), "controller.saturation", {"uniform", "priority"}),
                   solver=solver, max_acceleration=ma, dt=1.0 / control_rate)
    try:
        controller = TaskPriority(robot, stack, **options)
    except ScenarioError:
        raise
    except Error as e:
        message = str(e)
        key = next((f"controller.{k}" for k in ("max_velocity", "max_acceleration", "solver") if message.startswith(k)), "tasks")
        ctx.fail(key, message)

    plant = ctx.string(s.get("plant", "kinematic"), "simulation.plant", {"kinematic", "mujoco"})
    physics = _physics(ctx, data.get("mujoco"))
    plant_rate = ctx.number(s.get("plant_rate", 1000.0), "simulation.plant_rate", 0.0, exclusive=True)
    ratio = plant_rate / control_rate
    if not math.isfinite(ratio) or ratio > MAX_RATE_RATIO or abs(ratio - round(ratio)) > 1e-9:
        ctx.fail("simulation.plant_rate", f"must be an integer multiple of control_rate ({control_rate} Hz), received {plant_rate}")

    events = []
    for i, e in enumerate(data.get("events", [])):
        k = f"events[{i}]"
        ctx.table(e, k, EVENT_KEYS)
        time = ctx.number(e["time"], k + ".time", 0.0)
        action = ctx.string(e["action"], k + ".action", {"fail_thruster"})
        if not isinstance(base, bases.ThrusterVehicle):
            ctx.fail(k + ".action", "fail_thruster needs base.model = \"thrusters\"")
        which = e.get("thruster")
        index = base.actuator_names.index(which) if which in base.actuator_names else which
        if not isinstance(index, int) or isinstance(index, bool) or not 0 <= index < len(base.actuator_names):
            ctx.fail(k + ".thruster", f"expected a thruster index or one of: {', '.join(base.actuator_names)}; received {which!r}")
        events.append((time, lambda robot, ctrl, b, i=index: _kinematic(b).fail(i), f"{action}({base.actuator_names[index]})"))

    if "dynamics" in data:
        base = _dynamics(ctx, data["dynamics"], base, data.get("current"))
    elif "current" in data:
        base = _current(ctx, data["current"], base)

    expect = ctx.table(data.get("expect", {}), "expect", EXPECT_KEYS)
    # Checked now, not after the whole run.
    if "converged" in expect:
        ctx.boolean(expect["converged"], "expect.converged")
    for k in ("max_final_error", "max_joint_limit_violation"):
        if k in expect:
            ctx.number(expect[k], f"expect.{k}", 0.0)
    for k in ("min_clearance", "min_margin"):
        if k in expect:
            ctx.number(expect[k], f"expect.{k}")
    duration = ctx.number(s["duration"], "simulation.duration", 0.0, exclusive=True)
    if duration * control_rate < 1:
        ctx.fail("simulation.duration", f"{duration} s at {control_rate} Hz is less than one control step")
    if duration * control_rate > MAX_CONTROL_STEPS:
        ctx.fail("simulation.duration", f"{duration} s at {control_rate} Hz is more than {MAX_CONTROL_STEPS:.0e} control steps")
    if duration * plant_rate > MAX_PLANT_STEPS:
        ctx.fail("simulation.duration", f"{duration} s at a plant rate of {plant_rate} Hz is more than {MAX_PLANT_STEPS:.0e} plant steps")
    return Scenario(
        name=_output_name(ctx, data, default_name), description=ctx.string(data.get("description", ""), "description"),
        source=ctx.source, robot=robot, base=base, controller=controller, controller_options=options, tasks=stack,
        goal_task=goal_task, goals=goals,
        eta0=eta0, q0=q0, duration=duration,
        control_rate=control_rate, plant_rate=plant_rate,
        tolerance=ctx.number(s.get("tolerance", 0.01), "simulation.tolerance", 0.0, exclusive=True),
        events=events, expect=dict(expect),
        z_down=(ctx.string(data["world"], "world", {"ned", "enu"}) == "ned") if "world" in data
        else (isinstance(data["robot"], str) and data["robot"] in Z_DOWN_ROBOTS),
        robot_spec=_robot_spec(data["robot"], here, robot), plant=plant, physics=physics,
        world=[*obstacles_declared.values(), *bodies.values()], disabled_pairs=_disabled_pairs(ctx, collision, here),
    )


def _disabled_pairs(ctx: LoadContext, collision: dict, here: Path) -> list:
    """The link pairs that never collide: the SRDF's disable_collisions, then [collision] exclude."""
    pairs = []
    if collision.get("srdf") is not None:
        from kinstack.collision import disabled_in_srdf

        try:
            pairs += [tuple(sorted(p)) for p in disabled_in_srdf(relative_path(here, collision["srdf"])) if len(p) == 2]
        except Error as e:
            ctx.fail("collision.srdf", str(e))
    pairs += [tuple(p) for p in collision.get("exclude", ()) if isinstance(p, (list, tuple)) and len(p) == 2]
    return sorted(set(pairs))


def _physics(ctx: LoadContext, spec) -> dict:
    """The ``[mujoco]`` table, checked (numbers >= 0 or > 0, six-vectors of damping)."""
    if spec is None:
        return {}
    t = ctx.table(spec, "mujoco", MUJOCO_KEYS)
    out = {}
    for key, value in t.items():
        k = f"mujoco.{key}"
        if key in ("linear_damping", "quadratic_damping", "thruster_velocity_gain"):
            v = ctx.vector(value, k, 6)
            if not (v >= 0).all():
                ctx.fail(k, f"expected six values >= 0, received {v.tolist()}")
            out[key] = tuple(float(x) for x in v)
        elif key == "buoyancy_offset":
            out[key] = ctx.number(value, k)
        elif key == "exclude":
            if not isinstance(value, list) or not all(isinstance(p, list) and len(p) == 2 and all(isinstance(x, str) for x in p)
                                                      for p in value):
                ctx.fail(k, f"expected a list of [link, link] pairs, received {value!r}")
            out[key] = tuple(tuple(p) for p in value)
        elif key in ("joint_armature", "buoyancy"):
            out[key] = ctx.number(value, k, 0.0)
        else:
            out[key] = ctx.number(value, k, 0.0, exclusive=True)
    return out


def _kinematic(base):
    """The kinematic base model inside the wrappers of kinstack.dynamics (what events act on)."""
    from kinstack.dynamics import kinematic_model

    return kinematic_model(base)


def _dynamics(ctx: LoadContext, spec, base: bases.BaseModel, current_spec) -> bases.BaseModel:
    """The base model inside the dynamics of the ``[dynamics]`` table (kinstack.dynamics), in the
    ``[current]`` when there is one."""
    from kinstack import dynamics
    if not isinstance(spec, dict) or "model" not in spec:
        ctx.fail("dynamics", f"expected a table with model = \"first_order_lag\" or \"mass_damping\", received {spec!r}")
    model = ctx.string(spec["model"], "dynamics.model", DYNAMICS_KEYS)
    d = ctx.table(spec, "dynamics", DYNAMICS_KEYS[model])
    current = _current(ctx, current_spec, base).current if current_spec is not None else None
    seed = d.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        ctx.fail("dynamics.seed", f"expected an integer >= 0, received {seed!r}")
    noise = ctx.number(d.get("noise", 0.0), "dynamics.noise", 0.0)
    bias = ctx.vector(d["bias"], "dynamics.bias", 6) if "bias" in d else None

    def per_dof(key, size, default=None):
        value = d.get(key, default)
        if isinstance(value, list):
            arr = ctx.vector(value, f"dynamics.{key}", size)
        else:
            arr = np.full(size, ctx.number(value, f"dynamics.{key}", 0.0, exclusive=True))
        if (arr <= 0).any():
            ctx.fail(f"dynamics.{key}", f"expected values > 0, received {arr.tolist()}")
        return arr

    try:
        if model == "first_order_lag":
            return dynamics.FirstOrderLag(base, per_dof("time_constants", 6, 1.0), noise=noise, bias=bias, current=current, seed=seed)
        if not isinstance(base, bases.ThrusterVehicle):
            ctx.fail("dynamics.model", f"mass_damping needs base.model = \"thrusters\", not {base.name!r}")
        n = len(base.axes)
        return dynamics.MassDampingThrusters(base, per_dof("mass", n), damping=per_dof("damping", n) if "damping" in d else None,
                                      kp=ctx.number(d.get("kp", 2.0), "dynamics.kp", 0.0),
                                      ki=ctx.number(d.get("ki", 0.5), "dynamics.ki", 0.0),
                                      noise=noise, bias=bias, current=current, seed=seed)
    except (KeyError, ValueError) as e:
        ctx.fail("dynamics", str(e))
    except InvalidArgumentError as e:
        if isinstance(e, ScenarioError):
            raise
        ctx.fail("dynamics", str(e))


def _current(ctx: LoadContext, spec, base: bases.BaseModel) -> bases.BaseModel:
    """The base model in the water current of the ``[current]`` table (kinstack.dynamics.InCurrent)."""
    from kinstack import dynamics
    if not isinstance(base, (bases.Girona500, bases.ThrusterVehicle, bases.Multirotor)):
        ctx.fail("current", f"a current carries floating bases (girona500, thrusters, multirotor), not base model {base.name!r}")
    c = ctx.table(spec, "current", CURRENT_KEYS)
    periods = ctx.vector(c.get("gust_periods", [4.0, 7.0, 11.0]), "current.gust_periods")
    if len(periods) == 0 or (periods <= 0).any():
        ctx.fail("current.gust_periods", f"expected one or more periods > 0 [s], received {periods.tolist()}")
    seed = c.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        ctx.fail("current.seed", f"expected an integer >= 0, received {seed!r}")
    current = dynamics.Current(steady=tuple(ctx.vector(c.get("steady", [0.0, 0.0, 0.0]), "current.steady", 3)),
                        gust_amplitude=ctx.number(c.get("gust_amplitude", 0.0), "current.gust_amplitude", 0.0),
                        gust_periods=tuple(periods.tolist()), seed=seed)
    return dynamics.InCurrent(base, current)


def _robot_spec(spec, here: Path, robot: Robot) -> dict:
    if isinstance(spec, str):
        file, tip, _ = ROBOTS[spec]
        out = {"name": spec, "urdf": str(urdf_path(spec)), "tip": tip, "root": None}
    else:
        key = "urdf" if "urdf" in spec else "mjcf"
        path = Path(spec[key])
        out = {"name": path.stem, key: str((path if path.is_absolute() else here / path).resolve()), "tip": spec["tip"],
               "root": spec.get("root")}
        if spec.get("mount") is not None:
            out["mount"] = _mount(LoadContext("<spec>"), spec["mount"]).tolist()
    return out | {"base": list(robot.base_axes)}


def list_scenarios() -> list[str]:
    """Names of the shipped scenarios."""
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.toml"))
