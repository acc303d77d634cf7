"""A run in the field's formats: MCAP for Foxglove, and tidy CSV.

``kinstack export RUN_DIR --format mcap [--out FILE]`` (default ``RUN_DIR/log.mcap``) writes, one
message per control step and JSON-encoded with JSON schemas (Foxglove reads ``foxglove.*``
schemas natively):

============== ========================== =================================================
topic          schema                     content
============== ========================== =================================================
/tf            foxglove.FrameTransforms   ``world`` -> every link frame of the robot
                                          (the body first, the tip last; from eta and q)
/joint_states  kinstack.JointState        ``name``, ``position`` [rad or m], ``velocity``
/zeta          kinstack.Quasivelocities   ``name`` (base axes then joints), ``value``
/tasks         kinstack.TaskStates        per task: ``name``, ``activation``, ``error``
                                          (norm; equality tasks), ``margin`` (set tasks)
/scene         foxglove.SceneUpdate       the obstacles and goals (spheres, capsules as
                                          cylinders with end spheres, planes as thin cubes),
                                          once, at the first step
============== ========================== =================================================

Times are the run's (``t`` [s] from 0) as nanoseconds. ``kinstack export RUN_DIR --format csv``
writes ``RUN_DIR/log.csv`` in long form: ``t, series, name, value`` (one row per value).

The optional ``mcap`` package writes the MCAP (``pip install kinstack[viewer]``).
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

from kinstack._core import FileError, InvalidArgumentError
from kinstack.extras import require
from kinstack.geometry import align_z, quaternion_wxyz, rotation_rpy


# The series every run log holds, with their trailing shapes ("n" joints, "b" base axes, "k"
# tasks): load_run checks them, so that a truncated, foreign or hand-edited log is a FileError
# naming what is wrong instead of a traceback in the viewer or an export.
_LOG_SERIES = {"t": (), "eta": (6,), "q": ("n",), "zeta": ("z",), "activations": ("k",), "task_errors": ("k",)}
_LOG_NAMES = ("joint_names", "base_axes", "task_names")
_SHAPE_KEYS = {"sphere": ("a", "radius"), "capsule": ("a", "b", "radius"), "plane": ("normal", "offset")}


def _bad_log(npz: Path, why: str) -> FileError:
    return FileError(f"'{npz}' is not a readable kinstack run log: {why} (write one with `kinstack run SCENARIO --out DIR`)")


def _check_log(arrays: dict, npz: Path) -> None:
    for k in (*_LOG_SERIES, *_LOG_NAMES):
        if k not in arrays:
            raise _bad_log(npz, f"it has no '{k}' series")
    for k in _LOG_NAMES:
        if arrays[k].ndim != 1 or arrays[k].dtype.kind not in "US" and arrays[k].size:
            raise _bad_log(npz, f"'{k}' is not a list of names")
    t = arrays["t"]
    if t.ndim != 1 or t.size == 0 or t.dtype.kind != "f":
        raise _bad_log(npz, f"'t' must hold at least one time [s], received shape {t.shape}")
    if not np.isfinite(t).all() or (t.size > 1 and not (np.diff(t) > 0).all()):
        raise _bad_log(npz, "'t' must be finite and strictly increasing")
    sizes = {"n": len(arrays["joint_names"]), "z": len(arrays["base_axes"]) + len(arrays["joint_names"]),
             "k": len(arrays["task_names"])}
    for k, tail in _LOG_SERIES.items():
        want = (len(t), *(sizes.get(d, d) for d in tail))
        a = arrays[k]
        if a.shape != want or a.dtype.kind not in "fiu":
            raise _bad_log(npz, f"'{k}' has shape {a.shape} ({a.dtype}), expected {want} numbers")
    for k in ("task_margins", "tip", "obstacles"):
        if k in arrays and arrays[k].dtype.kind not in "fiu":
            raise _bad_log(npz, f"'{k}' holds {arrays[k].dtype}, not numbers")
    if "task_margins" in arrays and arrays["task_margins"].shape != arrays["activations"].shape:
        raise _bad_log(npz, f"'task_margins' has shape {arrays['task_margins'].shape}, expected {arrays['activations'].shape}")
    if "obstacles" in arrays and (arrays["obstacles"].ndim != 2 or arrays["obstacles"].shape[1] != 6):
        raise _bad_log(npz, f"'obstacles' has shape {arrays['obstacles'].shape}, expected (N, 6)")


def _vector(x, n=3) -> bool:
    return isinstance(x, list) and len(x) == n and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                       and math.isfinite(v) for v in x)


def _check_scene(scene, path: Path) -> dict:
    def bad(why):
        raise FileError(f"'{path}' is not a valid run scene: {why}")

    if not isinstance(scene, dict):
        bad(f"expected a JSON object, received {type(scene).__name__}")
    robot = scene.get("robot")
    if robot is not None and not (isinstance(robot, dict) and isinstance(robot.get("tip"), str)
                                  and any(isinstance(robot.get(k), str) for k in ("urdf", "mjcf"))
                                  and isinstance(robot.get("base", []), list)
                                  and all(isinstance(a, str) for a in robot.get("base", []))
                                  and isinstance(robot.get("root") or "", str)
                                  and (robot.get("mount") is None or (isinstance(robot["mount"], list) and len(robot["mount"]) == 4
                                                                      and all(_vector(r, 4) for r in robot["mount"])))):
        bad("'robot' must be an object with 'urdf' and 'tip' strings, an optional 'root' and 'mount' (4x4) and a 'base' "
            "list of axis names")
    goals = scene.get("goals", [])
    if not isinstance(goals, list) or not all(_vector(g) for g in goals):
        bad("'goals' must be a list of [x, y, z] points of finite numbers")
    shapes = scene.get("world_shapes", [])
    if not isinstance(shapes, list):
        bad("'world_shapes' must be a list")
    for i, sh in enumerate(shapes):
        kind = sh.get("type") if isinstance(sh, dict) else None
        if kind not in _SHAPE_KEYS or not isinstance(sh.get("name", ""), str):
            bad(f"world_shapes[{i}]: expected an object of type sphere, capsule or plane with a name")
        for k in _SHAPE_KEYS[kind]:
            ok = _vector(sh.get(k)) if k in ("a", "b", "normal") else (
                isinstance(sh.get(k), (int, float)) and not isinstance(sh.get(k), bool) and math.isfinite(sh.get(k)))
            if not ok:
                bad(f"world_shapes[{i}] ({kind}): '{k}' is missing or not finite numbers")
    for key in ("robot_bodies", "cameras"):
        if not isinstance(scene.get(key, []), list) or not all(isinstance(b, dict) for b in scene.get(key, [])):
            bad(f"'{key}' must be a list of objects")
    for i, b in enumerate(scene.get("robot_bodies", [])):
        if not (isinstance(b.get("frame"), str) and b.get("type") in ("sphere", "capsule") and _vector(b.get("a"))
                and (b.get("type") == "sphere" or _vector(b.get("b"))) and isinstance(b.get("radius"), (int, float))):
            bad(f"robot_bodies[{i}]: expected a frame name, a type (sphere or capsule), points a (and b) and a radius")
    return scene


def load_run(path):
    """The arrays of a run's ``log.npz`` and its ``scene.json`` (a run folder, or the .npz),
    checked: a missing, truncated or foreign file, a series of the wrong shape, times that do not
    increase or a scene with bad shapes or goals are a :class:`~kinstack.FileError` naming them."""
    import zipfile

    path = Path(path)
    npz = path / "log.npz" if path.is_dir() else path
    if not npz.is_file():
        raise FileError(f"no log at '{npz}': run `kinstack run SCENARIO --out DIR` first")
    try:
        data = np.load(npz, allow_pickle=False)
        if not isinstance(data, np.lib.npyio.NpzFile):  # a plain .npy: one array
            raise _bad_log(npz, "it is a single array, not a .npz archive")
        with data:
            arrays = {k: data[k] for k in data.files}
    except (zipfile.BadZipFile, ValueError, OSError, EOFError, KeyError) as e:
        raise _bad_log(npz, f"{type(e).__name__}: {e}") from None
    _check_log(arrays, npz)
    scene_file = npz.parent / "scene.json"
    scene = {}
    if scene_file.exists():
        from kinstack.files import read_text

        try:
            scene = json.loads(read_text(scene_file, "run scene", 64 << 20))
        except json.JSONDecodeError as e:
            raise FileError(f"'{scene_file}' is not valid JSON: {e}") from None
        _check_scene(scene, scene_file)
    return arrays, scene


def _output_file(run, out, default: str) -> Path:
    """Where an export goes: ``out``, or ``default`` in the run's folder; never onto one of the
    run's own files (its log, scene or summary), never into a folder that cannot hold it."""
    run = Path(run)
    folder = run if run.is_dir() else run.parent
    target = Path(out) if out else folder / default
    if target.is_dir():
        raise FileError(f"export: '{target}' is a folder; name the file to write")
    inputs = [run if not run.is_dir() else folder / "log.npz", folder / "scene.json", folder / "summary.json"]
    if any(target.resolve() == p.resolve() for p in inputs):
        raise FileError(f"export: '{target}' is one of the run's own files; choose another --out")
    if not target.parent.is_dir():
        raise FileError(f"export: the folder of '{target}' does not exist")
    return target


def robot_of(scene: dict):
    """The run's robot, rebuilt from scene.json (None when the file does not say)."""
    import kinstack

    spec = scene.get("robot") or {}
    if spec.get("mjcf") and Path(spec["mjcf"]).is_file():  # a robot written for MuJoCo (kinstack[mujoco])
        from kinstack.mujoco.mjcf import robot_from_mjcf

        return robot_from_mjcf(spec["mjcf"], spec["tip"], root=spec.get("root"), base=tuple(spec["base"]) or "fixed")
    if not spec.get("urdf") or not Path(spec["urdf"]).is_file():
        return None
    mount = np.array(spec["mount"], float) if spec.get("mount") is not None else None
    return kinstack.Robot.from_urdf(spec["urdf"], spec["tip"], root=spec.get("root"), base=tuple(spec["base"]) or "fixed",
                                    mount=mount)


def link_poses(robot, eta, q) -> list[np.ndarray]:
    """T_world_frame of every frame of ``robot`` at (eta, q)."""
    return [robot.frame_pose(eta, q, k) for k in range(len(robot.frame_names))]


PLANE_SIZE = 20.0  # [m] the side of the square slab that draws a plane (on its free side's border)
PLANE_THICKNESS = 0.01  # [m]


def shape_primitives(shape: dict) -> list[tuple[str, np.ndarray, np.ndarray, list[float]]]:
    """A world shape (a ``world_shapes`` entry of scene.json: ``type`` sphere, capsule or plane,
    world frame) as the primitives every export draws, ``(kind, position [m], rotation, size [m])``
    with ``kind`` "sphere", "cylinder" (its axis the rotation's z) or "cube": a sphere; a capsule as
    a cylinder and a sphere at each end; a plane as a thin square slab. The one walk over the shapes
    that the MCAP scene, the ROS 2 markers and the bag's markers share."""
    eye = np.eye(3)
    if shape["type"] == "sphere":
        d = 2.0 * float(shape["radius"])
        return [("sphere", np.asarray(shape["a"], float), eye, [d, d, d])]
    if shape["type"] == "capsule":
        a, b = np.asarray(shape["a"], float), np.asarray(shape["b"], float)
        d = 2.0 * float(shape["radius"])
        return [("cylinder", (a + b) / 2, align_z(b - a), [d, d, float(np.linalg.norm(b - a))]),
                ("sphere", a, eye, [d, d, d]), ("sphere", b, eye, [d, d, d])]
    if shape["type"] == "plane":
        n = np.asarray(shape["normal"], float)
        return [("cube", n * float(shape["offset"]), align_z(n), [PLANE_SIZE, PLANE_SIZE, PLANE_THICKNESS])]
    raise InvalidArgumentError(f"world shape {shape.get('name', '?')!r}: unknown type {shape['type']!r} "
                               "(expected sphere, capsule or plane)")


def _quaternion(R: np.ndarray) -> dict:
    w, x, y, z = quaternion_wxyz(R)
    return {"x": x, "y": y, "z": z, "w": w}


def _stamp(t: float) -> dict:
    ns = int(round(t * 1e9))
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def _vec(p) -> dict:
    return {"x": float(p[0]), "y": float(p[1]), "z": float(p[2])}


def _num(x) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


_TIME = {"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}}
_XYZ = {"type": "object", "properties": {k: {"type": "number"} for k in "xyz"}}
SCHEMAS = {
    "foxglove.FrameTransforms": {"type": "object", "properties": {"transforms": {"type": "array", "items": {
        "type": "object", "properties": {"timestamp": _TIME, "parent_frame_id": {"type": "string"},
                                         "child_frame_id": {"type": "string"}, "translation": _XYZ,
                                         "rotation": {"type": "object", "properties": {k: {"type": "number"} for k in "xyzw"}}}}}}},
    "kinstack.JointState": {"type": "object", "properties": {
        "timestamp": _TIME, "name": {"type": "array", "items": {"type": "string"}},
        "position": {"type": "array", "items": {"type": ["number", "null"]}},
        "velocity": {"type": "array", "items": {"type": ["number", "null"]}}}},
    "kinstack.Quasivelocities": {"type": "object", "properties": {
        "timestamp": _TIME, "name": {"type": "array", "items": {"type": "string"}},
        "value": {"type": "array", "items": {"type": ["number", "null"]}}}},
    "kinstack.TaskStates": {"type": "object", "properties": {"timestamp": _TIME, "tasks": {"type": "array", "items": {
        "type": "object", "properties": {"name": {"type": "string"}, "activation": {"type": ["number", "null"]},
                                         "error": {"type": ["number", "null"]}, "margin": {"type": ["number", "null"]}}}}}},
    "foxglove.SceneUpdate": {"type": "object", "properties": {"deletions": {"type": "array"}, "entities": {"type": "array"}}},
}
TOPICS = {"/tf": "foxglove.FrameTransforms", "/joint_states": "kinstack.JointState", "/zeta": "kinstack.Quasivelocities",
          "/tasks": "kinstack.TaskStates", "/scene": "foxglove.SceneUpdate"}


def world_frame_id(frame_names) -> str:
    """The world frame's id in the exports: ``world``, or ``world_0``, ``world_1``... when a link
    has that name (a frame must never be its own parent)."""
    taken, name, k = set(frame_names), "world", 0
    while name in taken:
        name, k = f"world_{k}", k + 1
    return name


def _scene_entities(arrays, scene, t0, world="world") -> list[dict]:
    color = {"r": 0.85, "g": 0.35, "b": 0.2, "a": 0.6}
    plane_color = {"r": 0.6, "g": 0.55, "b": 0.4, "a": 0.4}
    entities = []
    ident = {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}
    for i, o in enumerate(arrays.get("obstacles", np.zeros((0, 6)))):
        d = 2 * float(o[3])
        entities.append({"timestamp": _stamp(t0), "frame_id": world, "id": f"obstacle[{i}]", "lifetime": _stamp(0),
                         "frame_locked": False, "metadata": [],
                         "spheres": [{"pose": {"position": _vec(o[:3]), "orientation": ident}, "size": _vec([d, d, d]), "color": color}]})
    for s in scene.get("world_shapes", []):
        e = {"timestamp": _stamp(t0), "frame_id": world, "id": s["name"], "lifetime": _stamp(0), "frame_locked": False,
             "metadata": [{"key": "type", "value": s["type"]}]}
        for kind, p, R, size in shape_primitives(s):
            prim = {"pose": {"position": _vec(p), "orientation": _quaternion(R) if kind != "sphere" else ident},
                    "size": _vec(size), "color": plane_color if kind == "cube" else color}
            if kind == "cylinder":
                prim |= {"bottom_scale": 1.0, "top_scale": 1.0}
            e.setdefault(f"{kind}s", []).append(prim)
        entities.append(e)
    for i, g in enumerate(scene.get("goals", [])):
        entities.append({"timestamp": _stamp(t0), "frame_id": world, "id": f"goal[{i}]", "lifetime": _stamp(0),
                         "frame_locked": False, "metadata": [],
                         "spheres": [{"pose": {"position": _vec(g), "orientation": ident}, "size": _vec([0.06] * 3),
                                      "color": {"r": 0.1, "g": 0.7, "b": 0.2, "a": 1.0}}]})
    return entities


def to_mcap(run, out=None) -> Path:
    """Writes the run (a folder or its log.npz) as MCAP; returns the file (default RUN/log.mcap)."""
    Writer = require("mcap.writer", "MCAP export", "viewer").Writer
    arrays, scene = load_run(run)
    out = _output_file(run, out, "log.mcap")
    robot = robot_of(scene)
    t, eta, q, zeta = arrays["t"], arrays["eta"], arrays["q"], arrays["zeta"]
    names = [str(n) for n in arrays["joint_names"]]
    zeta_names = [str(a) for a in arrays["base_axes"]] + names
    tasks = [str(n) for n in arrays["task_names"]]
    qdot = zeta[:, len(zeta_names) - len(names):] if len(names) else np.zeros((len(t), 0))
    world = world_frame_id(robot.frame_names if robot is not None else ["body"])
    from kinstack.files import atomic_write

    with atomic_write(out, "wb") as f:
        w = Writer(f)
        w.start(profile="", library="kinstack")
        channel = {}
        for topic, schema in TOPICS.items():
            sid = w.register_schema(name=schema, encoding="jsonschema", data=json.dumps(SCHEMAS[schema]).encode())
            channel[topic] = w.register_channel(topic=topic, message_encoding="json", schema_id=sid)

        def put(topic, k, msg):
            ns = int(round(float(t[k]) * 1e9))
            w.add_message(channel[topic], log_time=ns, publish_time=ns, data=json.dumps(msg).encode(), sequence=k)

        for k in range(len(t)):
            stamp = _stamp(t[k])
            if not (np.isfinite(eta[k]).all() and np.isfinite(q[k]).all()):
                poses, frames = [], []  # a run that diverged: no pose to give, the values below are null
            elif robot is not None:
                poses = link_poses(robot, eta[k], q[k])
                frames = robot.frame_names
            else:  # the body's pose from eta; no robot to place the links
                T = np.eye(4)
                T[:3, :3], T[:3, 3] = rotation_rpy(*eta[k, 3:]), eta[k, :3]
                poses, frames = [T], ["body"]
            put("/tf", k, {"transforms": [{"timestamp": stamp, "parent_frame_id": world, "child_frame_id": name,
                                           "translation": _vec(T[:3, 3]), "rotation": _quaternion(T[:3, :3])}
                                          for name, T in zip(frames, poses)]})
            put("/joint_states", k, {"timestamp": stamp, "name": names, "position": [_num(x) for x in q[k]],
                                     "velocity": [_num(x) for x in qdot[k]]})
            put("/zeta", k, {"timestamp": stamp, "name": zeta_names, "value": [_num(x) for x in zeta[k]]})
            margins = arrays.get("task_margins")
            put("/tasks", k, {"timestamp": stamp, "tasks": [
                {"name": n, "activation": _num(arrays["activations"][k, i]), "error": _num(arrays["task_errors"][k, i]),
                 "margin": _num(margins[k, i]) if margins is not None else None} for i, n in enumerate(tasks)]})
            if k == 0:
                put("/scene", k, {"deletions": [], "entities": _scene_entities(arrays, scene, float(t[0]), world)})
        w.finish()
    return out


def to_csv(run, out=None) -> Path:
    """Writes the run's time series in long form (``t, series, name, value``); returns the file."""
    arrays, _ = load_run(run)
    out = _output_file(run, out, "log.csv")
    joints = [str(n) for n in arrays["joint_names"]]
    tasks = [str(n) for n in arrays["task_names"]]
    series = {
        "eta": ["x", "y", "z", "roll", "pitch", "yaw"], "q": joints, "zeta": [str(a) for a in arrays["base_axes"]] + joints,
        "tip": ["x", "y", "z"], "activations": tasks, "task_errors": tasks, "task_margins": tasks, "task_residuals": tasks,
        "goal_error": ["goal"], "limit_margins": joints,
    }
    from kinstack.files import atomic_write

    with atomic_write(out) as f:
        w = csv.writer(f)
        w.writerow(["t", "series", "name", "value"])
        t = arrays["t"]
        for key, labels in series.items():
            if key not in arrays:
                continue
            data = arrays[key].reshape(len(t), -1)
            for k in range(len(t)):
                for j, label in enumerate(labels[: data.shape[1]]):
                    w.writerow([repr(float(t[k])), key, label, repr(float(data[k, j]))])
    return out
