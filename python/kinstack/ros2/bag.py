"""A run as a ROS 2 bag: ``kinstack export RUN --format rosbag2 [--out DIR]`` (default
``RUN/rosbag2``), a rosbag2 folder (``metadata.yaml`` and one ``.mcap`` file, MCAP storage,
CDR-encoded standard messages of ROS 2 Jazzy) that ``ros2 bag play``, RViz (through play) and
Foxglove read. Written with the ``rosbags`` package (``pip install 'kinstack[rosbag]'``); no
ROS installation is needed. One message per topic and control step, stamped with the run's time
(``t`` [s] from 0):

- ``/joint_states`` (``sensor_msgs/msg/JointState``): positions, and the commanded rates as velocities;
- ``/odom`` (``nav_msgs/msg/Odometry``): the base pose, and the body twist to the next step;
- ``/tf`` (``tf2_msgs/msg/TFMessage``): one tree (REP 105), ``odom`` -> ``base_link`` (the base
  pose) -> every link of the chain;
- ``/cmd_vel`` (``geometry_msgs/msg/Twist``): the body twist the controller asked for;
- ``/forward_velocity_controller/commands`` (``std_msgs/msg/Float64MultiArray``): the joint rates;
- ``/diagnostics`` (``diagnostic_msgs/msg/DiagnosticArray``): each task's activation, error or
  margin and rank;
- ``/kinstack/markers`` (``visualization_msgs/msg/MarkerArray``): the obstacles and goals, at the
  first step.

Frames as the nodes' topics (:mod:`kinstack.ros2.frames`): an underwater (NED) run is written
in ENU with a FLU body (REP 103); ``frames="native"`` keeps the run's own. A fixed-base run has
no ``/odom`` and no ``/cmd_vel``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from kinstack.extras import require
from kinstack.ros2.frames import TopicFrames, body_twist_between, quaternion_xyzw

TOPICS = {
    "/joint_states": "sensor_msgs/msg/JointState",
    "/odom": "nav_msgs/msg/Odometry",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/cmd_vel": "geometry_msgs/msg/Twist",
    "/forward_velocity_controller/commands": "std_msgs/msg/Float64MultiArray",
    "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
    "/kinstack/markers": "visualization_msgs/msg/MarkerArray",
}
WRITER_KEY = "writer"  # custom_data of metadata.yaml: "kinstack" marks the bags kinstack may replace
WORLD_FRAME = "odom"
BASE_FRAME = "base_link"


def _typestore():
    typesys = require("rosbags.typesys", "the rosbag2 export", "rosbag")
    return typesys.get_typestore(typesys.Stores.ROS2_JAZZY)


class _Builder:
    """rosbags' message classes, filled from numpy."""

    def __init__(self, ts):
        self.T = ts.types

    def time(self, t: float):
        ns = int(round(t * 1e9))
        return self.T["builtin_interfaces/msg/Time"](sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)

    def header(self, t, frame=""):
        return self.T["std_msgs/msg/Header"](stamp=self.time(t), frame_id=frame)

    def vec(self, v):
        return self.T["geometry_msgs/msg/Vector3"](x=float(v[0]), y=float(v[1]), z=float(v[2]))

    def point(self, v):
        return self.T["geometry_msgs/msg/Point"](x=float(v[0]), y=float(v[1]), z=float(v[2]))

    def quat(self, R):
        x, y, z, w = quaternion_xyzw(R)
        return self.T["geometry_msgs/msg/Quaternion"](x=x, y=y, z=z, w=w)

    def twist(self, v, w):
        return self.T["geometry_msgs/msg/Twist"](linear=self.vec(v), angular=self.vec(w))

    def pose(self, p, R):
        return self.T["geometry_msgs/msg/Pose"](position=self.point(p), orientation=self.quat(R))

    def float_array(self, values):
        T = self.T
        layout = T["std_msgs/msg/MultiArrayLayout"](dim=[], data_offset=0)
        return T["std_msgs/msg/Float64MultiArray"](layout=layout, data=np.asarray(values, dtype=np.float64))

    def transform(self, t, parent, child, T4):
        T = self.T
        tr = T["geometry_msgs/msg/Transform"](translation=self.vec(T4[:3, 3]), rotation=self.quat(T4[:3, :3]))
        return T["geometry_msgs/msg/TransformStamped"](header=self.header(t, parent), child_frame_id=child, transform=tr)


def _value(x) -> str:
    return "nan" if x is None or not math.isfinite(float(x)) else f"{float(x):.9g}"


def _diagnostics(b: _Builder, t, k, arrays, tasks, hardware):
    T = b.T
    S, KV = T["diagnostic_msgs/msg/DiagnosticStatus"], T["diagnostic_msgs/msg/KeyValue"]
    margins = arrays.get("task_margins")
    ranks = arrays.get("task_ranks")
    status = []
    for i, name in enumerate(tasks):
        a = float(arrays["activations"][k, i])
        err = float(arrays["task_errors"][k, i])
        values = [KV(key="activation", value=_value(a))]
        values.append(KV(key="error", value=_value(err)) if math.isfinite(err) else
                      KV(key="margin", value=_value(margins[k, i] if margins is not None else None)))
        if ranks is not None:
            values.append(KV(key="rank", value=str(int(ranks[k, i]))))
        status.append(S(level=S.OK, name=f"kinstack: task {name}", message="active" if a != 0 else "inactive",
                        hardware_id=hardware, values=values))
    return T["diagnostic_msgs/msg/DiagnosticArray"](header=b.header(t), status=status)


def _markers(b: _Builder, t, scene, frames: TopicFrames):
    T = b.T
    M = T["visualization_msgs/msg/Marker"]
    out, i = [], 0
    grey, green = T["std_msgs/msg/ColorRGBA"](r=0.6, g=0.6, b=0.6, a=0.8), T["std_msgs/msg/ColorRGBA"](r=0.1, g=0.8, b=0.2, a=0.9)
    zero = T["builtin_interfaces/msg/Duration"](sec=0, nanosec=0)

    def marker(ns, kind, p, scale, color, R=np.eye(3)):
        nonlocal i
        m = M(header=b.header(t, WORLD_FRAME), ns=ns, id=i, type=kind, action=M.ADD,
              pose=b.pose(frames.point_to_topic(p), frames._w @ R), scale=b.vec(scale), color=color, lifetime=zero,
              frame_locked=False, points=[], colors=[], texture_resource="", texture=T["sensor_msgs/msg/CompressedImage"](
                  header=b.header(0.0), format="", data=np.zeros(0, np.uint8)),
              uv_coordinates=[], text="", mesh_resource="", mesh_file=T["visualization_msgs/msg/MeshFile"](
                  filename="", data=np.zeros(0, np.uint8)), mesh_use_embedded_materials=False)
        i += 1
        return m

    from kinstack.export import shape_primitives

    kinds = {"sphere": M.SPHERE, "cylinder": M.CYLINDER, "cube": M.CUBE}
    for o in scene.get("obstacles", []):
        out += [marker("obstacles", kinds[kind], p, size, grey, R) for kind, p, R, size in shape_primitives(o)]
    for g in scene.get("goals") or []:
        out.append(marker("goals", M.SPHERE, np.asarray(g, float)[:3], [0.05] * 3, green))
    return T["visualization_msgs/msg/MarkerArray"](markers=out)


def _scene_shapes(arrays, scene) -> dict:
    """The world's obstacles (the shapes the clearance tasks avoid, the obstacle tasks' spheres)
    and the goals, from the run's scene.json and log (what the viewer draws)."""
    shapes = list(scene.get("world_shapes") or [])
    seen = {(tuple(np.round(o.get("a", ()), 9)), round(float(o.get("radius", 0.0)), 9)) for o in shapes}
    for row in np.asarray(arrays.get("obstacles", np.zeros((0, 6)))).reshape(-1, 6):
        key = (tuple(np.round(row[:3], 9)), round(float(row[3]), 9))
        if key not in seen:
            shapes.append({"type": "sphere", "a": row[:3].tolist(), "radius": float(row[3])})
            seen.add(key)
    return {"obstacles": shapes, "goals": scene.get("goals")}


def default_folder(run) -> Path:
    """Where a run's bag goes without ``--out``: ``RUN/rosbag2``."""
    return (Path(run) if Path(run).is_dir() else Path(run).parent) / "rosbag2"


def kinstack_bag_files(folder: Path) -> set[str] | None:
    """The files of the bag kinstack wrote in ``folder`` (its ``metadata.yaml`` says so in
    ``custom_data``: ``writer: kinstack``) — the metadata and the storage files it lists — or None
    for a folder that is not such a bag."""
    from ruamel.yaml import YAML

    from kinstack.files import read_text

    meta = folder / "metadata.yaml"
    try:
        info = YAML(typ="safe").load(read_text(meta, "bag metadata", 1 << 20))["rosbag2_bagfile_information"]
        if (info.get("custom_data") or {}).get(WRITER_KEY) != "kinstack":
            return None
        files = [str(f) for f in info.get("relative_file_paths") or []]
    except Exception:  # no metadata, not YAML, not a bag's: not kinstack's
        return None
    if any(Path(f).name != f for f in files):
        return None
    return {"metadata.yaml", *files}


class _Run:
    """The run's series and what each step's messages need."""

    def __init__(self, arrays, scene, frames: str):
        from kinstack import export
        self.arrays, self.scene = arrays, scene
        self.robot = export.robot_of(scene)
        self.tf = TopicFrames(bool(scene.get("z_down", False)), frames)
        self.t, self.eta, self.q, self.zeta = arrays["t"], arrays["eta"], arrays["q"], arrays["zeta"]
        self.joints = [str(n) for n in arrays["joint_names"]]
        self.axes = [str(a) for a in arrays["base_axes"]]
        self.tasks = [str(n) for n in arrays["task_names"]]
        self.nb = len(self.axes)
        self.hardware = str(scene.get("scenario", "kinstack"))
        self.shapes = _scene_shapes(arrays, scene)
        spec = scene.get("robot") or {}
        self.notes = [] if self.robot is not None or not (spec.get("urdf") or spec.get("mjcf")) else [
            f"the run's robot file {spec.get('urdf') or spec.get('mjcf')!r} cannot be found: the bag has no /tf "
            "(the links' poses need the robot's model)"]


def _base_messages(b: _Builder, r: _Run, k: int):
    """/odom (the pose; the twist to the next step) and /cmd_vel (the twist asked for) of step k."""
    from kinstack.bases import desired_body_twist

    T, tf, tk = b.T, r.tf, float(r.t[k])
    p, R = tf.base_pose_to_topic(r.eta[k])
    k1 = min(k + 1, len(r.t) - 1)
    v, w = body_twist_between(r.eta[k], r.eta[k1], float(r.t[k1] - r.t[k])) if k1 > k else (np.zeros(3), np.zeros(3))
    cov = np.zeros(36)
    pose = T["geometry_msgs/msg/PoseWithCovariance"](pose=b.pose(p, R), covariance=cov)
    twist = T["geometry_msgs/msg/TwistWithCovariance"](twist=b.twist(tf.body_to_topic(v), tf.body_to_topic(w)),
                                                        covariance=cov)
    yield "/odom", T["nav_msgs/msg/Odometry"](header=b.header(tk, WORLD_FRAME), child_frame_id=BASE_FRAME, pose=pose,
                                              twist=twist)
    vc, wc = desired_body_twist(r.axes, r.zeta[k, : r.nb], r.eta[k])
    yield "/cmd_vel", b.twist(tf.body_to_topic(vc), tf.body_to_topic(wc))


def _step_messages(b: _Builder, r: _Run, k: int):
    """(topic, message) of every topic at control step k."""
    from kinstack import export
    T, tk = b.T, float(r.t[k])
    qdot = r.zeta[k, r.nb:]
    yield "/joint_states", T["sensor_msgs/msg/JointState"](
        header=b.header(tk), name=r.joints, position=np.asarray(r.q[k], np.float64),
        velocity=np.asarray(qdot, np.float64), effort=np.zeros(0))
    yield "/forward_velocity_controller/commands", b.float_array(qdot)
    finite = np.isfinite(r.eta[k]).all() and np.isfinite(r.q[k]).all()  # (a run that diverged: no pose)
    if r.nb and finite:
        yield from _base_messages(b, r, k)
    if finite and r.robot is not None:
        yield "/tf", T["tf2_msgs/msg/TFMessage"](transforms=_tf_tree(b, r, k, tk, export.link_poses(r.robot, r.eta[k], r.q[k])))
    yield "/diagnostics", _diagnostics(b, tk, k, r.arrays, r.tasks, r.hardware)
    if k == 0:
        yield "/kinstack/markers", _markers(b, tk, r.shapes, r.tf)


def _tf_tree(b: _Builder, r: "_Run", k: int, tk: float, poses) -> list:
    """One connected tree, as REP 105 has it: ``odom`` -> ``base_link`` (the base pose, the
    frame /odom's child names) -> every link of the chain (its pose in the base frame; a link
    that is itself called ``base_link`` is that frame)."""
    p, R = r.tf.base_pose_to_topic(r.eta[k])
    base = np.eye(4)
    base[:3, :3], base[:3, 3] = R, p
    inv = np.eye(4)
    inv[:3, :3], inv[:3, 3] = R.T, -R.T @ p
    out = [b.transform(tk, WORLD_FRAME, BASE_FRAME, base)]
    out += [b.transform(tk, BASE_FRAME, name, inv @ r.tf.frame_to_topic(P))
            for name, P in zip(r.robot.frame_names, poses) if name != BASE_FRAME]
    return out


@dataclass
class BagExport:
    """What :func:`to_rosbag2` wrote: the folder, whether it replaced a bag kinstack had written
    there, and what the bag lacks and why (a run whose robot file is gone has no /tf)."""

    path: Path
    replaced: bool
    notes: list


def to_rosbag2(run, out=None, frames: str = "rep103", force: bool = False) -> BagExport:
    """Writes the run (a folder or its log.npz) as a rosbag2 folder (default RUN/rosbag2). The bag is written beside ``out`` and
    moved there when complete (an interruption leaves the previous one); an existing ``out``
    is replaced only when it is a bag kinstack wrote and holds nothing else, or with ``force``
    (kinstack's files replaced, the others kept); no file kinstack did not write is deleted."""
    ts = _typestore()
    from rosbags.rosbag2 import StoragePlugin, Writer

    from kinstack import export
    from kinstack.files import write_folder

    arrays, scene = export.load_run(run)
    out = Path(out) if out is not None else default_folder(run)
    r = _Run(arrays, scene, frames)
    b = _Builder(ts)

    def write(path: Path) -> None:
        with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
            w.set_custom_data(WRITER_KEY, "kinstack")
            conn = {topic: w.add_connection(topic, msgtype, typestore=ts) for topic, msgtype in TOPICS.items()
                    if r.nb or topic not in ("/odom", "/cmd_vel")}
            for k in range(len(r.t)):
                stamp = int(round(float(r.t[k]) * 1e9))
                for topic, msg in _step_messages(b, r, k):
                    w.write(conn[topic], stamp, ts.serialize_cdr(msg, TOPICS[topic]))

    replaced = write_folder(out, write, kinstack_bag_files, force=force, what="rosbag2 folder")
    return BagExport(out, replaced, r.notes)
