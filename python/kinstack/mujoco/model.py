"""The MuJoCo model of a kinstack robot: its URDF through MuJoCo's own URDF import, its base as
the base model says, and the world of its tasks.

- The robot: MuJoCo reads the URDF (inertias, joint limits and efforts, collision geometry);
  ``package://`` mesh paths are resolved first (the URDF's folder and its parents, or
  ``package_dirs``). A mesh MuJoCo cannot read (``.dae``) or cannot find is replaced by the
  link's collision bodies of the scenario (``[[bodies]]``), or else by the box of the link's
  inertia, with a :class:`MeshFallbackWarning` naming the link and the file.
- The base (the base model's ``name``): ``fixed`` welds the URDF's root link to the world at
  ``eta0``; the floating vehicles get a free joint. ``thrusters``: one force actuator per
  thruster at its mount along its direction (``ctrl`` = thrust [N], within ``max_thrust``).
  ``girona500``, ``floating`` are commanded by body velocities: an autopilot (one actuator per
  controlled body DOF at the vehicle's origin) tracks them, ``F = (k + d) v_cmd - k v`` with
  ``k = M / autopilot_time_constant`` and ``d`` the linear damping (so that the damped vehicle
  settles at the commanded speed). ``multirotor``: four rotors (force actuators along the body's
  z at the corners of an X, ``rotor_arm`` from the centre, a reaction torque ``rotor_torque``
  times the thrust about z, each within [0, ``rotor_thrust_to_weight`` times its share of the
  weight]) flown by the vehicle's flight controller (``kinstack::sim::RotorLoop``).
- Water (``girona500``, ``thrusters``): the arm's links are neutrally buoyant (MuJoCo's
  ``gravcomp = 1`` at each link's centre of mass) and the vehicle gets a buoyancy of
  ``buoyancy`` times its weight at a centre ``buoyancy_offset`` [m] above its centre of mass (a
  small body with ``gravcomp`` > 1: MuJoCo's fluid model has no buoyancy); :mod:`kinstack.mujoco.plant`
  applies linear plus quadratic damping (Fossen's form) on the velocity relative to the water.
- Air (``multirotor``): gravity on every link; the rotors carry the robot and move it sideways by
  tilting their thrust (the velocity set-points become an acceleration, a tilt within the base
  model's ``max_tilt`` and a collective thrust; a PD loop on roll and pitch at
  ``attitude_frequency`` and a yaw-rate loop give the torques; a mixer the four thrusts); the
  arm's weight loads the vehicle and the joints.
- Land (``fixed``): the arm's servos compensate gravity (MuJoCo's ``actuatorgravcomp``: the
  compensation counts against the joints' effort limits).
- The arm: one velocity servo per joint, ``torque = K_j (qdot_cmd - qdot)`` within the URDF's
  effort, ``K_j = max(joint_gain, I_j / joint_time_constant)`` with ``I_j`` the joint's largest
  inertia (the diagonal of MuJoCo's mass matrix over sample poses): a heavy arm's servos are
  as quick as a light one's.
- The world: the spheres, capsules and planes of the clearance, obstacle and altitude tasks as
  geoms (``obstacle:<name>``), the robot's collision bodies of the clearance tasks as geoms of
  their links (``body:<name>``).

- Wheeled bases (``unicycle``, ``differential_drive``): real wheels (the URDF's two hinges on the
  root that the controller does not move) with velocity servos, frictionless casters, a ground
  plane only they touch. ``mecanum``: planar joints driven through the wheel kinematics by an
  autopilot.

- ``car_like``: the rear wheels through an open differential (a tendon's velocity servo), the
  steering hinges by position servos, the front wheels rolling free.

A robot from ``Robot.from_mjcf`` brings its own MJCF file, which is the robot's model here (a free
joint on its root stays the floating base's). A base model written in Python has no MuJoCo body:
building one is an error that says so.
"""

from __future__ import annotations

import math
import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from kinstack._core import InvalidArgumentError
from kinstack.extras import require
from kinstack.files import package_file

VELOCITY_BASES = ("floating", "girona500", "multirotor")  # commanded by body velocities: an autopilot tracks them
WHEELED_BASES = ("unicycle", "differential_drive")  # real wheels on a ground plane
CAR_BASES = ("car_like",)  # driven rear wheels, steered front wheels, on a ground plane
PLANAR_BASES = ("mecanum",)  # planar joints (x, y, yaw) driven through the wheel kinematics
FREE_BASES = (*VELOCITY_BASES, "thrusters", *WHEELED_BASES, *CAR_BASES)
WATER_BASES = ("girona500", "thrusters")
LAND_BASES = ("fixed", *WHEELED_BASES, *CAR_BASES, *PLANAR_BASES)
_GROUND, _ROBOT = 2, 1  # collision bits: the ground touches only wheels and casters
MESH_SUFFIXES = (".stl", ".obj", ".msh")  # the mesh files MuJoCo reads
_BODY_DOF = {"x": 0, "y": 1, "z": 2, "roll": 3, "pitch": 4, "yaw": 5}  # [v; w] of the body twist


class MeshFallbackWarning(UserWarning):
    """A URDF mesh that MuJoCo cannot read was replaced by primitives."""


def _mujoco():
    return require("mujoco", "the MuJoCo plant", "mujoco")


def mujoco_version() -> str:
    """The version of the installed MuJoCo."""
    return _mujoco().__version__


def _finite(name: str, value, n: int | None = None, positive: bool = False, nonnegative: bool = False):
    a = np.asarray(value, dtype=float)
    if n is None and a.shape != ():
        raise InvalidArgumentError(f"mujoco.{name}: expected a number, received {value!r}")
    if n is not None and a.shape != (n,):
        raise InvalidArgumentError(f"mujoco.{name}: expected {n} numbers, received shape {a.shape}")
    if not np.isfinite(a).all() or (positive and not (a > 0).all()) or (nonnegative and not (a >= 0).all()):
        rule = " > 0" if positive else " >= 0" if nonnegative else ""
        raise InvalidArgumentError(f"mujoco.{name}: expected finite values{rule}, received {value!r}")
    return float(a) if n is None else tuple(float(x) for x in a)


@dataclass
class PhysicsOptions:
    """The physical parameters of a MuJoCo run (a scenario's ``[mujoco]`` table). Units: SI."""

    joint_gain: float = 20.0  # [N m s/rad] each arm joint's velocity servo, at the least
    # [s] the servos' time constant: each joint's gain is at least its inertia over this (the
    # largest diagonal of MuJoCo's mass matrix over sample poses), so a heavy arm (a Panda) tracks
    # its commanded rates as a light one does; joint_gain is the floor
    joint_time_constant: float = 0.01
    joint_armature: float = 0.01  # [kg m^2] each arm joint's rotor inertia
    autopilot_time_constant: float = 0.3  # [s] the body-velocity loop of girona500 and floating
    buoyancy: float = 1.0  # the vehicle's buoyancy over its weight, in water (1: neutral)
    buoyancy_offset: float = 0.05  # [m] centre of buoyancy above the vehicle's centre of mass
    # [N s/m] x3, [N m s/rad] x3 (body x, y, z, roll, pitch, yaw); None: the thruster model's
    # damping on its axes, else the mass (inertia) over 1 s (0.5 s for the rotations).
    linear_damping: tuple | None = None
    quadratic_damping: tuple = (0.0,) * 6  # [N s^2/m^2] x3, [N m s^2/rad^2] x3
    # [N s/m] x3, [N m s/rad] x3 (body x, y, z, roll, pitch, yaw): a thruster vehicle's velocity
    # loop on MuJoCo's measured body twist, thrusts = allocation(D nu_cmd + K (nu_cmd - nu)), as a
    # real vehicle's low-level controller; zero: the allocation of D nu_cmd alone (open loop).
    thruster_velocity_gain: tuple = (0.0,) * 6
    attitude_frequency: float = 20.0  # [rad/s] the multirotor's roll-pitch loop (critically damped)
    rotor_arm: float = 0.25  # [m] a multirotor's rotors from its centre (an X: at +-45 and +-135 degrees)
    rotor_thrust_to_weight: float = 2.0  # each rotor's largest thrust over its share of the robot's weight
    rotor_torque: float = 0.016  # [m] the reaction torque about body z per newton of a rotor's thrust
    friction: float = 1.0  # sliding friction of every geom
    wheel_gain: float = 2.0  # [N m s/rad] each wheel's velocity servo (wheeled bases)
    steering_gain: float = 20.0  # [N m/rad] a car's steering position servos (their damping a tenth of it, [N m s/rad])
    z_down: bool = False  # the world's z points down (NED): gravity along +z
    package_dirs: tuple = ()  # folders that hold the URDF's package:// paths
    water_current: object = None  # a kinstack.dynamics.Current (None: still water or the base model's)
    exclude: tuple = ()  # pairs of links MuJoCo never collides (a joint housing inside the vehicle's frame)
    # kinstack shapes of the world (and on links) beyond the tasks' own: every obstacle a scenario
    # declares is a MuJoCo geom, avoided by a task or not
    shapes: tuple = ()
    # pairs of links that never collide, from the scenario's SRDF (disable_collisions) and its
    # [collision] exclude: kinstack's self-clearance leaves them out, and so does MuJoCo (a pair
    # whose link MuJoCo's model lacks, fused away with a fixed joint, is skipped)
    disabled_pairs: tuple = ()

    def __post_init__(self):
        self.joint_gain = _finite("joint_gain", self.joint_gain, positive=True)
        self.joint_armature = _finite("joint_armature", self.joint_armature, nonnegative=True)
        self.joint_time_constant = _finite("joint_time_constant", self.joint_time_constant, positive=True)
        self.autopilot_time_constant = _finite("autopilot_time_constant", self.autopilot_time_constant, positive=True)
        self.buoyancy = _finite("buoyancy", self.buoyancy, nonnegative=True)
        self.buoyancy_offset = _finite("buoyancy_offset", self.buoyancy_offset)
        if self.linear_damping is not None:
            self.linear_damping = _finite("linear_damping", self.linear_damping, 6, nonnegative=True)
        self.quadratic_damping = _finite("quadratic_damping", self.quadratic_damping, 6, nonnegative=True)
        self.thruster_velocity_gain = _finite("thruster_velocity_gain", self.thruster_velocity_gain, 6, nonnegative=True)
        self.attitude_frequency = _finite("attitude_frequency", self.attitude_frequency, positive=True)
        self.rotor_arm = _finite("rotor_arm", self.rotor_arm, positive=True)
        self.rotor_thrust_to_weight = _finite("rotor_thrust_to_weight", self.rotor_thrust_to_weight, positive=True)
        if self.rotor_thrust_to_weight <= 1.0:
            raise InvalidArgumentError(f"mujoco.rotor_thrust_to_weight: expected more than 1 (the rotors must lift the "
                                       f"robot), received {self.rotor_thrust_to_weight!r}")
        self.rotor_torque = _finite("rotor_torque", self.rotor_torque, positive=True)
        self.friction = _finite("friction", self.friction, positive=True)
        self.wheel_gain = _finite("wheel_gain", self.wheel_gain, positive=True)
        self.steering_gain = _finite("steering_gain", self.steering_gain, positive=True)
        pairs = []
        for pair in self.exclude:
            if isinstance(pair, str) or len(pair) != 2 or not all(isinstance(x, str) for x in pair):
                raise InvalidArgumentError(f"mujoco.exclude: expected pairs of link names, received {pair!r}")
            pairs.append(tuple(pair))
        self.exclude = tuple(pairs)


@dataclass
class RobotScene:
    """A compiled MuJoCo model of a robot and its world, with the indices the plant needs."""

    model: object  # mujoco.MjModel
    kind: str  # the base model's name
    joint_qpos: np.ndarray  # qpos address of each of the controller's joints (robot.joint_names order)
    joint_dof: np.ndarray  # qvel address of each
    arm_actuators: np.ndarray  # actuator index of each joint's velocity servo
    base_actuators: np.ndarray  # thruster or autopilot actuator indices (base model's order)
    autopilot_dof: list  # for an autopilot: the body DOF (0..5, [v; w]) each base actuator drives
    vehicle: int  # body id of the base (the URDF's root link)
    free: bool  # the base has a free joint
    water: bool
    damping_linear: np.ndarray  # (6,) body [v; w]
    damping_quadratic: np.ndarray  # (6,)
    attitude_gains: np.ndarray | None  # (kp, kd) per roll, pitch axis of a multirotor, or None
    geom_kind: np.ndarray  # per geom: 0 robot, 1 obstacle, 2 other
    # MuJoCo's contact sensors, one per pair of geoms that may touch: (geom names, kind
    # "robot-obstacle" or "robot-self", sensordata index of "found", of "dist").
    contact_sensors: list = field(default_factory=list)
    replaced: list = field(default_factory=list)  # (link, mesh file) replaced by primitives
    options: PhysicsOptions | None = None
    wheel_map: np.ndarray | None = None  # a wheeled base: wheel speeds [rad/s] = wheel_map @ the base model's commands
    planar: bool = False  # the base on planar joints (x, y, yaw) instead of a free joint

    def geom_name(self, i: int) -> str:
        import mujoco

        name = mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_GEOM, i)
        if name:
            return name
        body = mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_BODY, int(self.model.geom_bodyid[i]))
        return f"{body}/geom{i}"


def _prepared_urdf(path: Path, package_dirs, bodies_by_link) -> tuple[str, list]:
    """The URDF's text for MuJoCo: visuals dropped, mesh paths resolved, meshes MuJoCo cannot
    read removed (listed in the second value, to be replaced)."""

    try:
        root = ET.fromstring(path.read_text())
    except (OSError, ET.ParseError) as e:
        raise InvalidArgumentError(f"{path}: cannot read the URDF for MuJoCo: {e}") from None
    replaced = []
    for link in root.iter("link"):
        for visual in link.findall("visual"):
            link.remove(visual)
        for collision in link.findall("collision"):
            mesh = collision.find("geometry/mesh")
            if mesh is None:
                continue
            filename = mesh.get("filename", "")
            found = package_file(filename, path, package_dirs)
            if found is not None and found.is_file() and found.suffix.lower() in MESH_SUFFIXES:
                mesh.set("filename", str(found.resolve()))
                continue
            link.remove(collision)
            replaced.append((link.get("name"), filename))
    for old in root.findall("mujoco"):
        root.remove(old)
    extension = ET.SubElement(root, "mujoco")
    ET.SubElement(extension, "compiler", fusestatic="false", discardvisual="true", strippath="false")
    return ET.tostring(root, encoding="unicode"), replaced


def _spec(mj, text: str, path: Path):
    try:
        return mj.MjSpec.from_string(text)
    except Exception as e:  # MuJoCo raises ValueError with its parser's message
        raise InvalidArgumentError(f"{path}: MuJoCo cannot load the URDF: {e}") from None


def _quat_z_to(n) -> list:
    """The quaternion (w, x, y, z) that turns the z axis onto the unit vector n."""
    n = np.asarray(n, dtype=float) / np.linalg.norm(n)
    z = np.array([0.0, 0.0, 1.0])
    c = float(z @ n)
    if c < -1 + 1e-12:
        return [0.0, 1.0, 0.0, 0.0]
    axis = np.cross(z, n)
    w = math.sqrt((1 + c) / 2)
    return [w, *(axis / (2 * w))]


def _add_shape(mj, body, shape, name: str, friction: float):
    """A kinstack shape (sphere, capsule, plane) as a geom of `body`, in its coordinates."""
    g = body.add_geom(name=name)
    g.friction = [friction, 0.005, 0.0001]
    if shape.type == "sphere":
        g.type = mj.mjtGeom.mjGEOM_SPHERE
        g.size = [shape.radius, 0, 0]
        g.pos = list(shape.center)
    elif shape.type == "capsule":
        a, b = np.asarray(shape.a, float), np.asarray(shape.b, float)
        if np.linalg.norm(b - a) < 1e-9:
            g.type, g.size, g.pos = mj.mjtGeom.mjGEOM_SPHERE, [shape.radius, 0, 0], list(a)
        else:
            g.type = mj.mjtGeom.mjGEOM_CAPSULE
            g.size = [shape.radius, 0, 0]
            g.fromto = [*a, *b]
    else:  # plane: free side normal . x >= offset
        n = np.asarray(shape.normal, float)
        g.type = mj.mjtGeom.mjGEOM_PLANE
        g.size = [0, 0, 1]
        g.pos = list(n * shape.offset)
        g.quat = _quat_z_to(n)
    return g


def _task_shapes(tasks, declared=()):
    """The world shapes (obstacles, seabeds) and the robot's bodies (on links) of the tasks and of
    ``declared`` (the scenario's own, which no task may name), each once."""
    from kinstack.tasks import Altitude, Clearance, Obstacle

    world, bodies, seen = [], [], set()
    groups = []
    for t in sorted(tasks, key=lambda t: isinstance(t, Obstacle)):  # named shapes first
        if isinstance(t, Clearance):
            groups.append([t.body, t.obstacle])
        elif isinstance(t, Altitude):
            groups.append([t.seabed])
        elif isinstance(t, Obstacle):
            groups.append([_Sphere(t.name, np.array(t.center), t.radius)])
    groups.append(list(declared))  # last: the tasks' geoms keep their names and order
    for shapes in groups:
        for s in shapes:
            key = _shape_key(s)  # by geometry: an obstacle task and a clearance task may avoid one sphere
            if key in seen:
                continue
            seen.add(key)
            (world if s.frame is None else bodies).append(s)
    return world, bodies


def _shape_key(s) -> tuple:
    if s.type == "sphere":
        where = tuple(np.round(np.asarray(s.center, float), 12))
    elif s.type == "capsule":
        where = tuple(np.round(np.r_[s.a, s.b], 12))
    else:
        where = tuple(np.round(np.r_[s.normal, s.offset], 12))
    return s.frame, s.type, where, round(float(s.radius), 12)


@dataclass
class _Sphere:  # an Obstacle task's sphere, as a shape
    name: str
    center: np.ndarray
    radius: float
    type: str = "sphere"
    frame: str | None = None


def _replace_meshes(mj, spec, replaced, bodies, friction, static=()):
    """Primitives for the meshes MuJoCo cannot read: the link's collision bodies of the tasks, or
    the box of its inertia. A link with neither is an error, unless it is ``static`` (a fixed
    base's root, welded to the world, whose shape only the arm could touch)."""
    for link, filename in replaced:
        body = spec.body(link)
        own = [s for s in bodies if s.frame == link]
        if own:
            what = "its collision bodies " + ", ".join(repr(s.name) for s in own) + " of the scenario"
        else:
            box = _inertia_box(body)
            if box is None and link not in static:
                raise InvalidArgumentError(
                    f"link {link!r}: MuJoCo cannot read or find the mesh {filename!r}, and the link has neither collision "
                    "bodies ([[bodies]] with link = this link) nor an inertia to size a box from; give it [[bodies]], or "
                    "collision.package_dirs where its package lives")
            if box is None:
                what = "nothing (the link has no inertia to size a box; it is welded to the world)"
            else:
                g = body.add_geom(name=f"{link}:inertia_box", type=mj.mjtGeom.mjGEOM_BOX, size=list(box / 2))
                g.pos = list(body.ipos)
                g.quat = list(body.iquat)
                g.friction = [friction, 0.005, 0.0001]
                what = f"the box of its inertia ({' x '.join(f'{x:.3g}' for x in box)} m)"
        warnings.warn(f"link {link!r}: MuJoCo cannot read the mesh {filename!r}; replaced by {what}",
                      MeshFallbackWarning, stacklevel=4)


def _inertia_box(body):
    """The sides [m] of the uniform box with the body's mass and principal moments, or None."""
    m = float(body.mass)
    i = np.asarray(body.inertia, dtype=float)
    if not (i > 0).all():  # the URDF's inertia arrives as the full matrix (xx, yy, zz, xy, xz, yz)
        f = np.asarray(body.fullinertia, dtype=float)
        i = np.linalg.eigvalsh(np.array([[f[0], f[3], f[4]], [f[3], f[1], f[5]], [f[4], f[5], f[2]]]))
    if not (m > 0 and np.isfinite(i).all() and (i > 0).all()):
        return None
    sq = 6.0 / m * np.array([i[1] + i[2] - i[0], i[0] + i[2] - i[1], i[0] + i[1] - i[2]])
    return np.sqrt(np.maximum(sq, 1e-6))


def _root_body(spec, path: Path):
    children = [b for b in spec.bodies if b.parent is not None and b.parent.name == "world"]
    if len(children) != 1:
        raise InvalidArgumentError(f"{path}: expected one root link, MuJoCo found {len(children)}")
    return children[0]


def _place_base(mj, spec, root, free: bool, eta0, path, planar: bool = False) -> None:
    """A free joint on the root of a floating base (an MJCF robot may bring its own); planar
    joints (slide x, slide y, hinge z, in the world's axes) for a mecanum base, at eta0's height
    and tilt; a fixed root at eta0, composed with the root's own placement in an MJCF file
    (kinstack's mount)."""
    from kinstack.geometry import rotation_rpy

    own_free = [j for j in root.joints if j.type == mj.mjtJoint.mjJNT_FREE]
    if planar:
        if own_free:
            raise InvalidArgumentError(f"base: the root body {root.name!r} of {path.name} has a free joint; a mecanum "
                                       "base moves on planar joints")
        for name, kind, axis in (("kinstack_x", mj.mjtJoint.mjJNT_SLIDE, [1, 0, 0]),
                                 ("kinstack_y", mj.mjtJoint.mjJNT_SLIDE, [0, 1, 0]),
                                 ("kinstack_yaw", mj.mjtJoint.mjJNT_HINGE, [0, 0, 1])):
            root.add_joint(name=name, type=kind, axis=axis)
        root.pos = [0.0, 0.0, float(eta0[2])]
        root.alt.type = mj.mjtOrientation.mjORIENTATION_QUAT
        root.quat = _quat_from_matrix(rotation_rpy(float(eta0[3]), float(eta0[4]), 0.0))
        return
    if free:
        if not own_free:
            root.add_freejoint(name="kinstack_base")
        return
    if own_free:
        raise InvalidArgumentError(f"base: the root body {root.name!r} of {path.name} has a free joint, the scenario's base "
                                   "is fixed; name a floating base model")
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = rotation_rpy(*eta0[3:]), eta0[:3]
    own = np.eye(4)  # the root's placement as MuJoCo compiles it (an MJCF file may give it by euler, axisangle, ...)
    if root.alt.type != mj.mjtOrientation.mjORIENTATION_QUAT or np.any(np.asarray(root.pos) != 0) \
            or np.any(np.asarray(root.quat) != [1, 0, 0, 0]):
        compiled = spec.copy().compile()
        b = mj.mj_name2id(compiled, mj.mjtObj.mjOBJ_BODY, root.name)
        R = np.zeros(9)
        mj.mju_quat2Mat(R, np.asarray(compiled.body_quat[b], dtype=float))
        own[:3, :3], own[:3, 3] = R.reshape(3, 3), compiled.body_pos[b]
    M = T @ own
    root.pos = list(M[:3, 3])
    root.alt.type = mj.mjtOrientation.mjORIENTATION_QUAT
    root.quat = _quat_from_matrix(M[:3, :3])


def _robot_mount(robot) -> np.ndarray:
    """B_T_root: where the robot's root link sits in its body frame {B} (kinstack's ``mount``;
    the identity unless the scenario mounts the URDF elsewhere)."""
    if robot.frame_names[0] == robot.root_link:
        return np.eye(4)
    return np.asarray(robot.frame_pose(np.zeros(6), np.zeros(robot.n_joints), robot.root_link), dtype=float)


def _mount_root(mj, spec, root, M) -> None:
    """Puts the root link at the mount ``M`` (B_T_root) in MuJoCo's root body, which is then the
    body frame {B} that the base's joints move (as kinstack's chain: the body, then the URDF's
    root at its mount): the root's geoms, sites and child bodies are placed through a frame at
    ``M``, its inertia moved and turned by ``M``. What is added later (thrusters, the
    buoyancy's carrier) is given in {B}, as kinstack gives it."""
    if np.allclose(M, np.eye(4), atol=1e-15):
        return
    compiled = spec.copy().compile()  # the root's inertia as MuJoCo compiles it (URDF: a full matrix)
    b = mj.mj_name2id(compiled, mj.mjtObj.mjOBJ_BODY, root.name)
    frame = root.add_frame(pos=list(M[:3, 3]), quat=_quat_from_matrix(M[:3, :3]))
    for child in [*root.geoms, *root.sites, *root.bodies, *root.cameras]:
        child.set_frame(frame)
    if compiled.body_mass[b] > 0:
        Ri = np.zeros(9)
        mj.mju_quat2Mat(Ri, np.asarray(compiled.body_iquat[b], dtype=float))
        root.explicitinertial = True
        root.ipos = list(M[:3, :3] @ compiled.body_ipos[b] + M[:3, 3])
        root.iquat = _quat_from_matrix(M[:3, :3] @ Ri.reshape(3, 3))
        root.inertia = list(compiled.body_inertia[b])
        root.fullinertia = [np.nan] * 6
        root.mass = float(compiled.body_mass[b])


def _quat_from_matrix(R) -> list:
    import mujoco

    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.asarray(R, dtype=float).reshape(9))
    return list(q)


def build_scene(robot, base, tasks, eta0, plant_rate: float, options: PhysicsOptions | None = None) -> RobotScene:
    """The MuJoCo model of ``robot`` (a :class:`kinstack.Robot` loaded from a URDF file) on the
    base of ``base`` (a :mod:`kinstack.bases` model), with the shapes of ``tasks``, at
    ``plant_rate`` [Hz]; ``eta0`` places a fixed base."""
    mj = _mujoco()
    options = options or PhysicsOptions()
    core = _modelled_base(base)
    kind, free, water = core.name, core.name in FREE_BASES, core.name in WATER_BASES
    land = kind in LAND_BASES
    if kind == "multirotor" and options.z_down:
        raise InvalidArgumentError("a multirotor under MuJoCo flies in a z-up world (ENU, world = \"enu\"); this scenario's "
                                   "world is z-down")
    if kind != "thrusters" and any(options.thruster_velocity_gain):
        raise InvalidArgumentError(f"mujoco.thruster_velocity_gain: only a thruster vehicle (base model 'thrusters') has "
                                   f"this velocity loop; the base model is '{kind}' (an autopilot's is "
                                   "autopilot_time_constant)")
    world_shapes, robot_shapes = _task_shapes(tasks, options.shapes)
    spec, path, replaced = _robot_spec(mj, robot, robot_shapes, plant_rate, options)
    root = _root_body(spec, path)
    _add_geoms(mj, spec, path, replaced, robot_shapes, world_shapes, options.friction, () if free or kind in PLANAR_BASES
               else (root.name,))
    _mount_root(mj, spec, root, _robot_mount(robot))
    _place_base(mj, spec, root, free, np.asarray(eta0, dtype=float), path, planar=kind in PLANAR_BASES)
    wheels = _wheels(mj, spec, root, robot, path, options) if kind in WHEELED_BASES else []
    joints = _arm(mj, spec, robot, root, options, water, land, skip={w.parent.name for w, _ in wheels} | _below_steering(spec, root))
    base_names = _base_actuators(mj, spec, core, root, options)
    wheel_map = _wheel_actuators(mj, spec, core, wheels, options) if wheels else None
    if kind == "car_like":
        wheel_map = _car(mj, spec, root, robot, path, options)
    _buoyancy_carrier(spec, root, kind, options)
    _exclude(spec, path, options.exclude)
    disabled = tuple((a, b) for a, b in options.disabled_pairs if spec.body(a) is not None and spec.body(b) is not None)
    for a, b in disabled:
        spec.add_exclude(bodyname1=a, bodyname2=b)
    pairs = _contact_sensors(mj, spec, root, tuple(options.exclude) + disabled)
    model = _compile(mj, spec, path, root.name, free)
    vehicle = mj.mj_name2id(model, mj.mjtObj.mjOBJ_BODY, root.name)
    _lift(mj, model, kind, vehicle, options)
    _servo_gains(mj, model, joints, options)
    scene = _scene(mj, model, kind, robot, joints, base_names, root.name, free, water, core, options, replaced)
    if wheel_map is not None:
        scene.base_actuators = np.array([mj.mj_name2id(model, mj.mjtObj.mjOBJ_ACTUATOR, n) for n in wheel_map[0]], dtype=int)
        scene.wheel_map = wheel_map[1]
    scene.planar = kind in PLANAR_BASES
    for i, (names, pair_kind) in enumerate(pairs):
        adr = int(model.sensor_adr[mj.mj_name2id(model, mj.mjtObj.mjOBJ_SENSOR, f"contact{i}")])
        scene.contact_sensors.append((names, pair_kind, adr, adr + 1))
    return scene


def _modelled_base(base):
    """The base model under the dynamics wrappers, if MuJoCo models its kind."""
    from kinstack.dynamics import kinematic_model

    core = kinematic_model(base)
    if core.name not in (*FREE_BASES, *PLANAR_BASES, "fixed"):
        raise InvalidArgumentError(
            f"base: the MuJoCo plant models fixed bases, floating vehicles and wheeled bases "
            f"({', '.join((*FREE_BASES, *PLANAR_BASES))}); the base model {core.name!r} has no MuJoCo model yet"
        )
    return core


def _robot_spec(mj, robot, robot_shapes, plant_rate, options):
    """MuJoCo's spec of the robot's URDF (or of its MJCF file, for a robot from
    Robot.from_mjcf), with the run's timestep, integrator and gravity."""
    mjcf, urdf = getattr(robot, "mjcf_path", None), getattr(robot, "urdf_path", None)
    replaced = []
    if mjcf is not None:
        path = Path(mjcf)
        try:
            spec = mj.MjSpec.from_file(str(path))
        except Exception as e:  # MuJoCo raises ValueError with its parser's message
            raise InvalidArgumentError(f"{path}: MuJoCo cannot load the MJCF file: {e}") from None
    elif urdf is not None:
        path = Path(urdf)
        text, replaced = _prepared_urdf(path, options.package_dirs, robot_shapes)
        spec = _spec(mj, text, path)
    else:
        raise InvalidArgumentError("robot: the MuJoCo plant builds its model from the robot's URDF or MJCF file; "
                                   "load the robot with Robot.from_urdf or Robot.from_mjcf")
    spec.option.timestep = 1.0 / plant_rate
    spec.option.integrator = mj.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.gravity = [0.0, 0.0, 9.81 if options.z_down else -9.81]
    return spec, path, replaced


def _add_geoms(mj, spec, path, replaced, robot_shapes, world_shapes, friction, static=()) -> None:
    """The fallbacks of unreadable meshes, the robot's collision bodies and the world's shapes."""
    _replace_meshes(mj, spec, replaced, robot_shapes, friction, static)
    # MuJoCo collides the URDF's own collision geometry: kinstack's bodies (bounding capsules,
    # fatter than the robot) are added to a link as colliding geoms only where it has none of
    # its own (no <collision>, or a mesh MuJoCo cannot read), and said; elsewhere they are kept
    # as geoms that collide with nothing (for the viewer and MuJoCo's rendering).
    own = {b.name for b in spec.bodies if any(g.contype or g.conaffinity for g in b.geoms)}
    fallback = {link for link, _ in replaced}
    for s in robot_shapes:
        if spec.body(s.frame) is None:
            raise InvalidArgumentError(f"bodies: {s.name!r} is on link {s.frame!r}, which MuJoCo's model of {path.name} lacks")
        g = _add_shape(mj, spec.body(s.frame), s, f"body:{s.name}", friction)
        if s.frame in own and s.frame not in fallback:
            g.contype, g.conaffinity, g.group = 0, 0, 3
        elif s.frame not in fallback:
            warnings.warn(f"link {s.frame!r} has no collision geometry in {path.name}: MuJoCo collides its body "
                          f"{s.name!r} of the scenario instead", MeshFallbackWarning, stacklevel=3)
    for s in world_shapes:
        _add_shape(mj, spec.worldbody, s, f"obstacle:{s.name}", friction)
    for g in spec.geoms:
        g.friction = [friction, 0.005, 0.0001]


def _exclude(spec, path, pairs) -> None:
    for a, b in pairs:
        for link in (a, b):
            if spec.body(link) is None:
                raise InvalidArgumentError(f"mujoco.exclude: {link!r} is not a link of {path.name}")
        spec.add_exclude(bodyname1=a, bodyname2=b)


def _compile(mj, spec, path, root: str, free: bool):
    try:
        model = spec.compile()
    except Exception as e:  # MuJoCo raises ValueError with its compiler's message
        massless = free and "mass and inertia" in str(e) and f"'{root}'" in str(e)
        if not massless:
            raise InvalidArgumentError(f"{path}: MuJoCo cannot compile the robot's model: {e}") from None
        model = None
    vehicle = mj.mj_name2id(model, mj.mjtObj.mjOBJ_BODY, root) if model is not None else -1
    if free and (model is None or float(model.body_mass[vehicle]) <= 0):
        raise InvalidArgumentError(f"robot: the root link {root!r} of {path.name} has no mass; MuJoCo needs the "
                                   "URDF's <inertial> of a floating vehicle")
    return model


def _arm(mj, spec, robot, root, options, water, land, skip=()) -> list:
    """One velocity servo per controller joint, within the URDF's effort; gravity compensation
    (``skip``: bodies left out of it, a wheeled base's wheels)."""
    joints = []
    for name in robot.joint_names:
        j = spec.joint(name)
        if j is None:
            raise InvalidArgumentError(f"robot: joint {name!r} is not a moving joint of MuJoCo's model of the URDF")
        j.armature = options.joint_armature
        a = spec.add_actuator(name=f"servo:{name}", target=name, trntype=mj.mjtTrn.mjTRN_JOINT)
        a.set_to_velocity(kv=options.joint_gain)
        effort = float(np.max(np.abs(j.actfrcrange))) if j.actfrclimited != mj.mjtLimited.mjLIMITED_FALSE else 0.0
        if effort > 0:
            a.forcelimited = mj.mjtLimited.mjLIMITED_TRUE
            a.forcerange = [-effort, effort]
            j.actfrclimited = mj.mjtLimited.mjLIMITED_FALSE  # the actuator's range applies it
        if land:
            j.actgravcomp = True  # a land arm's servos compensate gravity, within their effort
        joints.append(name)
    moving = _moving_bodies(spec, root)
    for b in spec.bodies:
        if b.name in moving and b.name not in skip and (water or land):
            b.gravcomp = 1.0  # neutrally buoyant in water; a land arm's gravity compensation
    return joints


def _wheel_geom(mj, spec, joint, options) -> float:
    """The wheel of a hinge: its body's URDF cylinder (whose axis is its z) turned about the
    hinge's axis; it touches the ground. Returns the radius [m]."""
    body = joint.parent
    old = [g for g in spec.geoms if g.parent.name == body.name]
    size = np.asarray(old[0].size, dtype=float) if old else np.array([0.05, 0.015, 0])
    for g in old:
        spec.delete(g)
    axis = np.asarray(joint.axis, dtype=float) / np.linalg.norm(joint.axis)
    g = body.add_geom(name=f"wheel:{body.name}", type=mj.mjtGeom.mjGEOM_CYLINDER, size=[float(size[0]), 0, 0],
                      fromto=[*(-size[1] * axis), *(size[1] * axis)])
    g.contype, g.conaffinity = _ROBOT | _GROUND, _ROBOT | _GROUND
    g.friction = [options.friction, 0.005, 0.0001]
    g.condim = 3
    joint.armature = options.joint_armature  # the drive's rotor inertia (and a stable servo on a light wheel)
    return float(size[0])


def _ground(mj, spec, options) -> None:
    ground = spec.worldbody.add_geom(name="ground", type=mj.mjtGeom.mjGEOM_PLANE, size=[0, 0, 1])
    ground.contype, ground.conaffinity = _GROUND, _GROUND
    ground.friction = [options.friction, 0.005, 0.0001]


def _base_hinges(mj, spec, parent: str, robot, about) -> list:
    """The hinges of the bodies below ``parent`` that the controller does not move, whose axis is
    mostly along ``about`` (y: wheels, z: steering)."""
    return [j for j in spec.joints if j.parent.parent is not None and j.parent.parent.name == parent
            and j.type == mj.mjtJoint.mjJNT_HINGE and j.name not in robot.joint_names
            and abs(float(np.asarray(j.axis) @ about)) > 0.9 * float(np.linalg.norm(j.axis))]


def _wheels(mj, spec, root, robot, path, options) -> list:
    """A wheeled base's wheels: the URDF's hinges on the root that the controller does not move,
    each a cylinder about its axis, touching a ground plane (the only robot geoms that do, with two
    frictionless casters fore and aft)."""
    wheels = _base_hinges(mj, spec, root.name, robot, [0.0, 1.0, 0.0])
    if len(wheels) != 2:
        raise InvalidArgumentError(f"base: a {'/'.join(WHEELED_BASES)} base needs two wheels, hinges about y on the "
                                   f"root link {root.name!r} that the controller does not move; {path.name} has {len(wheels)}")
    radii = [_wheel_geom(mj, spec, w, options) for w in wheels]
    radius = min(radii)
    reach = max((float(np.hypot(*np.asarray(g.pos)[:2])) + float(np.asarray(g.size)[0]) for g in spec.geoms
                 if g.parent.name == root.name), default=0.2)
    for sign in (1.0, -1.0):  # casters: no friction (normal force only)
        c = root.add_geom(name=f"caster:{'front' if sign > 0 else 'rear'}", type=mj.mjtGeom.mjGEOM_SPHERE,
                          size=[radius / 2, 0, 0], pos=[sign * 0.7 * reach, 0.0, radius / 2])
        c.contype, c.conaffinity, c.condim = _ROBOT | _GROUND, _ROBOT | _GROUND, 1
        c.priority = 1  # its condim (normal force only) decides its contacts with the ground
    _ground(mj, spec, options)
    return list(zip(wheels, radii))


def _car(mj, spec, root, robot, path, options) -> tuple[list, list, np.ndarray]:
    """A car-like base: the two rear wheels (hinges about y on the root) driven through an open
    differential at the commanded speed, the two steering hinges (about z on the root) by position servos at
    the commanded steering angle (both wheels at the same angle: the base model's bicycle), the
    front wheels below them rolling free; all four wheels on a ground plane. Returns the driven
    joints, the actuator names and the map from the commands (speed, steering) to their ctrl."""
    rear = _base_hinges(mj, spec, root.name, robot, [0.0, 1.0, 0.0])
    steer = _base_hinges(mj, spec, root.name, robot, [0.0, 0.0, 1.0])
    front = [w for s in steer for w in _base_hinges(mj, spec, s.parent.name, robot, [0.0, 1.0, 0.0])]
    if len(rear) != 2 or len(steer) != 2 or len(front) != 2:
        raise InvalidArgumentError(f"base: a car_like base needs two rear wheels (hinges about y on {root.name!r}), two "
                                   f"steering hinges (about z) each carrying a front wheel; {path.name} has {len(rear)}, "
                                   f"{len(steer)} and {len(front)}")
    radius = [_wheel_geom(mj, spec, w, options) for w in rear]
    for w in front:
        _wheel_geom(mj, spec, w, options)
    _ground(mj, spec, options)
    names, rows = [], []
    # An open differential: one velocity servo on the rear wheels' mean speed (a fixed tendon of
    # both), whose torque is shared equally, so that the wheels may turn at the speeds a curve
    # asks of them (a spool would fight the steering).
    axle = spec.add_tendon(name="differential")
    signs = [1.0 if float(np.asarray(w.axis) @ [0.0, 1.0, 0.0]) >= 0 else -1.0 for w in rear]
    for w, sign in zip(rear, signs):
        axle.wrap_joint(w.name, 0.5 * sign)
    a = spec.add_actuator(name="wheel:differential", target="differential", trntype=mj.mjtTrn.mjTRN_TENDON)
    a.set_to_velocity(kv=2 * options.wheel_gain)
    names.append(a.name)
    rows.append([1.0 / float(np.mean(radius)), 0.0])
    for s in steer:
        a = spec.add_actuator(name=f"steering:{s.name}", target=s.name, trntype=mj.mjtTrn.mjTRN_JOINT)
        a.set_to_position(kp=options.steering_gain, kv=0.1 * options.steering_gain)
        sign = 1.0 if float(np.asarray(s.axis) @ [0.0, 0.0, 1.0]) >= 0 else -1.0
        names.append(a.name)
        rows.append([0.0, sign])
    return names, np.array(rows)


def _wheel_actuators(mj, spec, base, wheels, options) -> tuple[list, np.ndarray]:
    """A velocity servo per wheel (``wheel_gain``) and the map from the base model's commands to
    wheel speeds [rad/s]: rim speeds (differential drive) or forward speed and turn rate
    (unicycle) over the wheels' radius and separation, signed by each wheel's axis."""
    pos = [np.asarray(w.parent.pos, dtype=float) for w, _ in wheels]
    left = 0 if pos[0][1] > pos[1][1] else 1
    order = [wheels[left][0], wheels[1 - left][0]]
    track = abs(float(pos[0][1] - pos[1][1]))
    radius = wheels[left][1]
    names, rows = [], []
    for side, w in zip((-1.0, 1.0), order):  # left, right
        a = spec.add_actuator(name=f"wheel:{w.name}", target=w.name, trntype=mj.mjtTrn.mjTRN_JOINT)
        a.set_to_velocity(kv=options.wheel_gain)
        sign = 1.0 if float(np.asarray(w.axis) @ [0.0, 1.0, 0.0]) >= 0 else -1.0  # +y: rolling forward
        if base.name == "differential_drive":
            rows.append([sign / radius if side < 0 else 0.0, sign / radius if side > 0 else 0.0])
        else:  # unicycle: (v, w)
            rows.append([sign / radius, sign * side * track / 2 / radius])
        names.append(a.name)
    return names, np.array(rows)


def _below_steering(spec, root) -> set:
    """The bodies of the wheels and steering of a wheeled base (no arm gravity compensation)."""
    return {b.name for b in spec.bodies if b.name.startswith(("wheel", "steer")) and b.name != root.name}


def _moving_bodies(spec, root) -> set:
    """The names of the bodies below the root that a joint moves relative to it (the arm)."""
    moving = set()
    for b in spec.bodies:  # parents come before their children
        if b.parent is None or b.name == root.name:
            continue
        if b.parent.name in moving or (b.parent.name != "world" and len(b.joints) > 0):
            moving.add(b.name)
    return moving


def _base_actuators(mj, spec, base, root, options) -> list:
    """The thrusters or the autopilot's actuators (names, in the base model's actuator order)."""
    if base.name == "thrusters":
        names = []
        limit = float(base.max_thrust)
        for i, name in enumerate(base.actuator_names):
            site = root.add_site(name=f"thruster:{name}", pos=list(base.positions[:, i]))
            site.size = [0.02, 0, 0]
            d = np.asarray(base.directions[:, i], float)
            a = spec.add_actuator(name=f"thruster:{name}", target=site.name, trntype=mj.mjtTrn.mjTRN_SITE)
            a.set_to_motor()
            a.gear = [*(d / np.linalg.norm(d)), 0, 0, 0]
            a.ctrllimited = mj.mjtLimited.mjLIMITED_TRUE
            a.ctrlrange = [-limit, limit]
            names.append(a.name)
        return names
    if base.name == "multirotor":  # four rotors of an X, spinning in turn (their reaction torques cancel)
        names = []
        a_r = options.rotor_arm / np.sqrt(2.0)
        for i, (x, y, spin) in enumerate(_ROTORS):
            site = root.add_site(name=f"rotor{i}", pos=[x * a_r, y * a_r, 0.0])
            site.size = [0.02, 0, 0]
            a = spec.add_actuator(name=f"rotor{i}", target=site.name, trntype=mj.mjtTrn.mjTRN_SITE)
            a.set_to_motor()
            a.gear = [0, 0, 1, 0, 0, spin * options.rotor_torque]
            a.ctrllimited = mj.mjtLimited.mjLIMITED_TRUE
            a.ctrlrange = [0.0, 1.0]  # [N] (set once the model is compiled: from its mass)
            names.append(a.name)
        return names
    if base.name in (*VELOCITY_BASES, *PLANAR_BASES):
        site = root.add_site(name="autopilot", pos=[0, 0, 0])
        names = []
        for axis in base.axes:
            k = _BODY_DOF[axis]
            gear = [0.0] * 6
            gear[k] = 1.0
            a = spec.add_actuator(name=f"autopilot:{axis}", target=site.name, trntype=mj.mjtTrn.mjTRN_SITE)
            a.gear = gear
            names.append(a.name)
        return names
    return []


def _contact_sensors(mj, spec, root, exclude=()) -> list:
    """One MuJoCo contact sensor ("found" and the least "dist") per pair of geoms that may touch:
    each robot geom with each obstacle geom, and robot geoms of links that are neither the same
    nor parent and child (those pairs are left out of the collisions)."""
    robot, obstacles = [], []
    below = {root.name}
    for b in spec.bodies:  # parents come before their children
        if b.parent is not None and b.parent.name in below:
            below.add(b.name)
    for g in spec.geoms:
        if g.name.startswith("obstacle:"):
            obstacles.append(g)
        elif g.parent.name in below and (g.contype or g.conaffinity):  # (kinstack's non-colliding bodies left out)
            robot.append(g)
    for i, g in enumerate(robot):
        if not g.name:
            g.name = f"{g.parent.name}/geom{i}"
    pairs = [((a.name, o.name), "robot-obstacle") for a in robot for o in obstacles]
    for i, a in enumerate(robot):
        for b in robot[i + 1:]:
            pa, pb = a.parent, b.parent
            if pa.name == pb.name or pa.parent.name == pb.name or pb.parent.name == pa.name:
                continue
            if (pa.name, pb.name) in exclude or (pb.name, pa.name) in exclude:
                continue
            pairs.append(((a.name, b.name), "robot-self"))
    for b in spec.bodies:  # links joined by a joint never collide (MuJoCo keeps a parent welded to the world in)
        if b.name in below and b.name != root.name:
            spec.add_exclude(bodyname1=b.parent.name, bodyname2=b.name)
    data = (1 << int(mj.mjtConDataField.mjCONDATA_FOUND)) | (1 << int(mj.mjtConDataField.mjCONDATA_DIST))
    for i, ((a, b), _) in enumerate(pairs):
        sensor = spec.add_sensor(name=f"contact{i}", type=mj.mjtSensor.mjSENS_CONTACT)
        sensor.objtype, sensor.objname = mj.mjtObj.mjOBJ_GEOM, a
        sensor.reftype, sensor.refname = mj.mjtObj.mjOBJ_GEOM, b
        sensor.intprm = [data, 1, 1, 0, 0, 0, 0, 0, 0, 0][: len(sensor.intprm)]  # found and dist; the least dist; one contact
    return pairs


def _buoyancy_carrier(spec, root, kind, options) -> None:
    """In water, a small body at the centre of buoyancy whose gravcomp will carry the lift (its
    value is set once the model is compiled: MuJoCo computes the masses of links the URDF gives
    no inertia)."""
    if kind in WATER_BASES and options.buoyancy > 0:
        up = -1.0 if options.z_down else 1.0
        cb = root.add_body(name="kinstack_buoyancy", pos=list(np.asarray(root.ipos) + [0, 0, up * options.buoyancy_offset]))
        cb.mass = _CARRIER_MASS
        cb.inertia = [1e-6] * 3
        cb.explicitinertial = True
        cb.gravcomp = 1.0  # set now so that MuJoCo counts it (ngravcomp); its value comes after compiling


_CARRIER_MASS = 0.1  # [kg]
# A multirotor's rotors: (x, y) directions of the X (times rotor_arm / sqrt 2), spin (+1: its
# reaction torque about body +z), front-left, front-right, rear-right, rear-left.
_ROTORS = ((1.0, 1.0, 1.0), (1.0, -1.0, -1.0), (-1.0, -1.0, 1.0), (-1.0, 1.0, -1.0))


def rotor_mixer(options) -> np.ndarray:
    """The rotor thrusts [N] from [collective thrust [N]; roll, pitch, yaw torques [N m]] (body
    axes, about the vehicle's origin) of :data:`_ROTORS` at ``options.rotor_arm``."""
    a_r = options.rotor_arm / np.sqrt(2.0)
    wrench = np.array([[1.0] * 4, [y * a_r for _, y, _ in _ROTORS], [-x * a_r for x, _, _ in _ROTORS],
                       [spin * options.rotor_torque for _, _, spin in _ROTORS]])
    return np.linalg.inv(wrench)


def _lift(mj, model, kind, vehicle: int, options) -> None:
    """Buoyancy in water: ``buoyancy`` times the weight of the vehicle's rigid part (the root
    link and every link welded to it; the arm's links are neutrally buoyant on their own) at the
    centre of buoyancy. The rotors' lift in air: the whole robot's weight at the vehicle's
    centre of mass."""
    rigid = [b for b in range(1, model.nbody) if _welded_to(model, b, vehicle)]
    if kind in WATER_BASES and options.buoyancy > 0:
        cb = mj.mj_name2id(model, mj.mjtObj.mjOBJ_BODY, "kinstack_buoyancy")
        weight = sum(float(model.body_mass[b]) for b in rigid if b != cb)
        model.body_gravcomp[cb] = (options.buoyancy * weight + _CARRIER_MASS) / _CARRIER_MASS
    elif kind == "multirotor":  # each rotor's largest thrust
        share = float(model.body_subtreemass[vehicle]) * float(np.linalg.norm(model.opt.gravity)) / 4.0
        for i in range(4):
            model.actuator_ctrlrange[mj.mj_name2id(model, mj.mjtObj.mjOBJ_ACTUATOR, f"rotor{i}")] = [
                0.0, options.rotor_thrust_to_weight * share]


def _welded_to(model, b: int, root: int) -> bool:
    """Whether body b is the root or hangs from it through bodies without joints."""
    while b != root:
        if b == 0 or model.body_jntnum[b] > 0:
            return False
        b = int(model.body_parentid[b])
    return True


def _servo_gains(mj, model, joints, options, poses: int = 8) -> None:
    """Each arm servo's gain K_j = max(joint_gain, I_j / joint_time_constant) [N m s/rad], I_j
    the joint's largest inertia [kg m^2] (the diagonal of the mass matrix, armature included)
    over the zero pose and ``poses`` poses within the limits (a fixed seed: the model is the
    same every time)."""
    d = mj.MjData(model)
    dof = [int(model.jnt_dofadr[mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, n)]) for n in joints]
    adr = [int(model.jnt_qposadr[mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, n)]) for n in joints]
    lo = np.array([model.jnt_range[mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, n)][0] for n in joints])
    hi = np.array([model.jnt_range[mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, n)][1] for n in joints])
    unlimited = ~(hi > lo)
    lo[unlimited], hi[unlimited] = -np.pi, np.pi
    lo, hi = np.maximum(lo, -np.pi), np.minimum(hi, np.pi)
    rng = np.random.default_rng(0)
    inertia = np.zeros(len(joints))
    M = np.zeros((model.nv, model.nv))
    for k in range(poses + 1):
        d.qpos[:] = model.qpos0
        if k:
            d.qpos[adr] = rng.uniform(lo, hi)
        mj.mj_forward(model, d)
        mj.mj_fullM(model, d, M)
        inertia = np.maximum(inertia, np.diag(M)[dof])
    gains = np.maximum(options.joint_gain, inertia / options.joint_time_constant)
    for n, kv in zip(joints, gains):
        a = mj.mj_name2id(model, mj.mjtObj.mjOBJ_ACTUATOR, f"servo:{n}")
        model.actuator_gainprm[a, 0], model.actuator_biasprm[a, 2] = kv, -kv


def _scene(mj, model, kind, robot, joints, base_names, root_name, free, water, base, options, replaced) -> RobotScene:
    jid = [mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, n) for n in joints]
    vehicle = mj.mj_name2id(model, mj.mjtObj.mjOBJ_BODY, root_name)
    mass = float(model.body_subtreemass[vehicle])
    inertia = np.asarray(model.body_inertia[vehicle], dtype=float)
    lin = np.zeros(6)
    if options.linear_damping is not None:
        lin[:] = options.linear_damping
    else:
        lin[:3] = mass
        lin[3:] = 2.0 * inertia
        if kind == "thrusters":
            for axis, d in zip(base.axes, base.damping):
                lin[_BODY_DOF[axis]] = d
    attitude = None
    if kind == "multirotor":
        w = options.attitude_frequency
        attitude = np.array([[inertia[0] * w * w, 2 * inertia[0] * w], [inertia[1] * w * w, 2 * inertia[1] * w]])
    base_ids = np.array([mj.mj_name2id(model, mj.mjtObj.mjOBJ_ACTUATOR, n) for n in base_names], dtype=int)
    autopilot = []
    if kind in (*VELOCITY_BASES, *PLANAR_BASES) and kind != "multirotor":
        M = np.r_[[mass] * 3, inertia]
        for i, axis in zip(base_ids, base.axes):
            k = _BODY_DOF[axis]
            gain = M[k] / options.autopilot_time_constant
            # (the feed-forward of the water's damping, which only water applies)
            model.actuator_gainprm[i, 0] = gain + (lin[k] if water else 0.0)
            model.actuator_biastype[i] = mj.mjtBias.mjBIAS_AFFINE
            model.actuator_biasprm[i, :3] = [0.0, 0.0, -gain]
            autopilot.append(k)
    robot_bodies = _subtree(model, vehicle)
    geom_kind = np.full(model.ngeom, 2, dtype=int)
    for g in range(model.ngeom):
        name = mj.mj_id2name(model, mj.mjtObj.mjOBJ_GEOM, g) or ""
        if name.startswith("obstacle:"):
            geom_kind[g] = 1
        elif int(model.geom_bodyid[g]) in robot_bodies:
            geom_kind[g] = 0
    return RobotScene(
        model=model, kind=kind,
        joint_qpos=np.array([model.jnt_qposadr[j] for j in jid], dtype=int),
        joint_dof=np.array([model.jnt_dofadr[j] for j in jid], dtype=int),
        arm_actuators=np.array([mj.mj_name2id(model, mj.mjtObj.mjOBJ_ACTUATOR, f"servo:{n}") for n in joints], dtype=int),
        base_actuators=base_ids, autopilot_dof=autopilot, vehicle=vehicle, free=free, water=water,
        damping_linear=lin, damping_quadratic=np.asarray(options.quadratic_damping, dtype=float),
        attitude_gains=attitude, geom_kind=geom_kind, replaced=replaced, options=options,
    )


def _subtree(model, root: int) -> set:
    out = {root}
    for b in range(model.nbody):
        p = b
        while p > 0 and p not in out:
            p = int(model.body_parentid[p])
        if p in out:
            out.add(b)
    return out
