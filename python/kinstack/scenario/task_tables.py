"""Builders of the ``[[tasks]]`` tables: one function per task kind, registered with
:func:`task_kind` (the kind's keys are ``schema.TASK_KEYS[kind]``). A new kind is a function and
its schema entry, not a branch in the loader."""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import numpy as np

from kinstack import tasks
from kinstack._core import Error, Robot
from kinstack.scenario.context import LoadContext
from kinstack.scenario.schema import TASK_KEYS


def relative_path(here: Path, path) -> Path:
    """``path`` as written in a scenario file: relative to the file's folder ``here``."""
    p = Path(path)
    return p if p.is_absolute() else here / p


class _TaskTable:
    """One ``[[tasks]]`` table being built: the loader's context, the table, its key
    (``tasks[i]``) and what its builder may need (the robot, the tip at the initial state, the
    named bodies and obstacles, the ``[collision]`` table), with the readers every builder uses."""

    def __init__(self, ctx: LoadContext, spec: dict, key: str, robot: Robot, tip0: np.ndarray, bodies, obstacles, state0,
                 collision, here: Path):
        self.ctx, self.spec, self.key, self.robot, self.tip0 = ctx, spec, key, robot, tip0
        self.bodies, self.obstacles, self.state0, self.collision, self.here = bodies or {}, obstacles or {}, state0, collision, here
        self.gain = ctx.number(spec.get("gain", 1.0), f"{key}.gain", 0.0)
        self.rate = self.num("rate", 0.0, True, 1.0)

    def fail(self, what: str, message: str):
        self.ctx.fail(f"{self.key}.{what}" if what else self.key, message)

    def rot(self, k):
        from kinstack.geometry import rotation_rpy

        return rotation_rpy(*self.ctx.vector(self.spec[k], f"{self.key}.{k}", 3))

    def joint_ref(self, value, k):
        if isinstance(value, bool) or not isinstance(value, (int, str)):
            self.ctx.fail(k, f"expected a joint index or name, received {value!r}")
        return value

    def frame_ref(self, k, default=None):
        value = self.spec.get(k, default)
        if value is not None and (isinstance(value, bool) or not isinstance(value, (int, str))):
            self.fail(k, f"expected a link name or a frame index, received {value!r}")
        return value

    def vec(self, k, default=None):
        return self.ctx.vector(self.spec[k], f"{self.key}.{k}", 3) if k in self.spec else default

    def num(self, k, minimum=None, exclusive=False, default=None):
        return self.ctx.number(self.spec[k], f"{self.key}.{k}", minimum, exclusive) if k in self.spec else default

    def set_args(self):
        return (self.num("activation"), self.num("deactivation"))

    def named(self, names, k, pool, what):
        if names == "all":
            return list(pool.values())
        if isinstance(names, str):
            names = [names]
        if not isinstance(names, list) or not names:
            self.fail(k, f"expected \"all\" or a list of {what} names, received {names!r}")
        out = []
        for n in names:
            if n not in pool:
                self.fail(k, f"unknown {what} {n!r}; defined: {', '.join(pool) or 'none'}")
            out.append(pool[n])
        return out


# Task kind -> builder(table) -> list of tasks; each kind's keys are TASK_KEYS[kind].
TASK_BUILDERS: dict[str, Callable[[_TaskTable], list]] = {}


def task_kind(name: str):
    """Registers the builder of the ``type = name`` tables (its keys: ``TASK_KEYS[name]``)."""

    def register(builder):
        TASK_BUILDERS[name] = builder
        return builder

    return register


@task_kind("position")
def _position(t: _TaskTable) -> list:
    frame, point = t.frame_ref("frame"), t.vec("point")
    if "target" in t.spec:
        target = t.vec("target")
    elif frame is None and point is None:
        target = t.tip0
    else:
        t.fail("target", "a position task on a frame other than the tip needs a target")
    return [tasks.Position(target, t.gain, frame=frame, point=point)]


@task_kind("orientation")
def _orientation(t: _TaskTable) -> list:
    return [tasks.Orientation(t.rot("target_rpy"), t.gain, frame=t.frame_ref("frame"))]


@task_kind("pose")
def _pose(t: _TaskTable) -> list:
    # Default orientation: the controlled frame's at the initial state (the tip's by default).
    M = np.eye(4)
    if t.state0 is not None:
        M = np.array(t.robot.frame_pose(*t.state0, t.frame_ref("frame")) if "frame" in t.spec else t.robot.ee_pose(*t.state0))
    if "target" not in t.spec and ("frame" in t.spec or "point" in t.spec):
        t.fail("target", "a pose task on a frame other than the tip needs a target")
    M[:3, 3] = t.vec("target", t.tip0)
    if "target_rpy" in t.spec:
        M[:3, :3] = t.rot("target_rpy")
    return [tasks.Pose(M, t.gain, frame=t.frame_ref("frame"), point=t.vec("point"))]


@task_kind("axis_alignment")
def _axis_alignment(t: _TaskTable) -> list:
    return [tasks.AxisAlignment(t.vec("axis"), t.vec("direction"), t.gain, frame=t.frame_ref("frame"))]


@task_kind("clearance")
def _clearance(t: _TaskTable) -> list:
    body_list = t.named(t.spec["bodies"], "bodies", t.bodies, "body")
    if t.spec["obstacles"] == "self":  # every pair of the bodies that can collide (kinstack.collision)
        from kinstack.collision import self_collision_pairs

        collision = t.collision or {}
        srdf = collision.get("srdf")
        pairs = self_collision_pairs(t.robot, body_list, srdf=None if srdf is None else relative_path(t.here, srdf),
                                     exclude=collision.get("exclude", ()))
        made = [tasks.Clearance(a, b, *t.set_args(), t.rate) for a, b in pairs]
    else:
        obstacle_list = t.named(t.spec["obstacles"], "obstacles", {**t.obstacles, **t.bodies}, "obstacle or body")
        made = tasks.clearances(t.robot, body_list, obstacle_list, *t.set_args(), rate=t.rate)
    if not made:
        t.fail("", "no pair to keep apart (each body was paired only with itself or its own rigid part)")
    return made


@task_kind("altitude")
def _altitude(t: _TaskTable) -> list:
    seabed = None
    if "seabed" in t.spec:
        seabed = t.named(t.spec["seabed"], "seabed", t.obstacles, "obstacle")[0]
        if seabed.type != "plane":
            t.fail("seabed", f"{t.spec['seabed']!r} is a {seabed.type}; the seabed must be a plane")
    return [tasks.Altitude(t.num("minimum"), *t.set_args(), rate=t.rate, body=t.frame_ref("body"), point=t.vec("point"),
                       seabed=seabed)]


@task_kind("horizontal_attitude")
def _horizontal_attitude(t: _TaskTable) -> list:
    return [tasks.HorizontalAttitude(t.num("max_tilt"), *t.set_args(), rate=t.rate)]


@task_kind("tool_axis_tilt")
def _tool_axis_tilt(t: _TaskTable) -> list:
    return [tasks.ToolAxisTilt(t.num("max_angle"), *t.set_args(), rate=t.rate, frame=t.frame_ref("frame"), axis=t.vec("axis"),
                           direction=t.vec("direction"))]


@task_kind("manipulability")
def _manipulability(t: _TaskTable) -> list:
    rows = t.ctx.string(t.spec.get("rows", "position"), f"{t.key}.rows", {"position", "full"})
    return [tasks.Manipulability(t.num("minimum", 0.0), *t.set_args(), rate=t.rate, rows=rows)]


@task_kind("field_of_view")
def _field_of_view(t: _TaskTable) -> list:
    return [tasks.FieldOfView(t.frame_ref("frame"), t.vec("axis"), t.vec("target", t.tip0), t.num("max_angle"), *t.set_args(),
                          rate=t.rate)]


@task_kind("reach")
def _reach(t: _TaskTable) -> list:
    return [tasks.Reach(t.vec("target", t.tip0), t.num("max_distance"), *t.set_args(), rate=t.rate)]


@task_kind("joint_position")
def _joint_position(t: _TaskTable) -> list:
    joint = t.joint_ref(t.spec["joint"], f"{t.key}.joint")
    return [tasks.JointPosition(joint, t.ctx.number(t.spec["target"], f"{t.key}.target"), t.gain)]


@task_kind("posture")
def _posture(t: _TaskTable) -> list:
    return [tasks.Posture(t.ctx.vector(t.spec["target"], f"{t.key}.target", t.robot.n_joints), t.gain)]


@task_kind("base_position")
def _base_position(t: _TaskTable) -> list:
    return [tasks.BasePosition(t.ctx.vector(t.spec["target"], f"{t.key}.target", 3), t.gain)]


@task_kind("base_heading")
def _base_heading(t: _TaskTable) -> list:
    return [tasks.BaseHeading(t.ctx.number(t.spec["target"], f"{t.key}.target"), t.gain)]


@task_kind("joint_limit")
def _joint_limit(t: _TaskTable) -> list:
    ctx, spec, key, robot = t.ctx, t.spec, t.key, t.robot
    joints = spec.get("joints", "all")
    if joints == "limited" or joints == "all":
        finite = np.isfinite(robot.joint_limits).all(axis=1)
        joints = [n for n, ok in zip(robot.joint_names, finite) if ok]
    elif not isinstance(joints, list):
        t.fail("joints", f"expected \"all\" or a list of joint indices or names, received {joints!r}")
    a = ctx.number(spec["activation"], f"{key}.activation", 0.0)
    d = ctx.number(spec["deactivation"], f"{key}.deactivation", 0.0)
    if not d > a:
        t.fail("deactivation", f"must be greater than activation ({a}) to avoid chatter, received {d}")
    rate = ctx.number(spec.get("rate", 1.0), f"{key}.rate", 0.0, exclusive=True)
    hold = ctx.boolean(spec.get("hold", False), f"{key}.hold")
    # lower / upper: limits of the task's own instead of the URDF's (one value for every joint
    # of the table, or one per joint).
    bounds = {}
    for k in ("lower", "upper"):
        if k in spec:
            v = spec[k]
            bounds[k] = ctx.vector(v, f"{key}.{k}", len(joints)) if isinstance(v, list) else np.full(len(joints), ctx.number(v, f"{key}.{k}"))
    if len(bounds) == 2 and not (bounds["lower"] < bounds["upper"]).all():
        t.fail("upper", f"must be above lower for every joint, received lower {bounds['lower'].tolist()}, "
                        f"upper {bounds['upper'].tolist()}")
    made = []
    for n, j in enumerate(joints):
        limits = {k: float(v[n]) for k, v in bounds.items()}
        try:
            made.append(tasks.JointLimit(t.joint_ref(j, f"{key}.joints"), a, d, rate=rate, hold=hold, **limits))
        except Error as e:
            ctx.fail(key, str(e))
    return made


@task_kind("obstacle")
def _obstacle(t: _TaskTable) -> list:
    ctx, spec, key = t.ctx, t.spec, t.key
    r = ctx.number(spec["radius"], f"{key}.radius", 0.0)
    a = ctx.number(spec["activation"], f"{key}.activation", 0.0)
    d = ctx.number(spec["deactivation"], f"{key}.deactivation", 0.0)
    if not r < a < d:
        ctx.fail(key, f"expected radius < activation < deactivation, received {r}, {a}, {d}")
    return [tasks.Obstacle(ctx.vector(spec["center"], f"{key}.center", 3), r, a, d,
                       ctx.number(spec.get("rate", 1.0), f"{key}.rate", 0.0, exclusive=True),
                       ctx.boolean(spec.get("one_row", False), f"{key}.one_row"))]


assert set(TASK_BUILDERS) == set(TASK_KEYS), set(TASK_BUILDERS) ^ set(TASK_KEYS)  # one builder per kind
