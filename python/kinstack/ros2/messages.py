"""The nodes' parameters and the ROS 2 messages they build (rclpy's message classes, imported
when a node starts: the module itself imports no ROS package)."""

from __future__ import annotations

import math
import types as _types

import numpy as np

from kinstack._core import InvalidArgumentError
from kinstack.ros2.frames import CONVENTIONS, quaternion_xyzw

TRIGGERS = ("timer", "joint_states")
SPINS = ("blocking", "busy")


def types():
    """The message classes the nodes use, as one namespace (imported once)."""
    global _TYPES
    if _TYPES is None:
        from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
        from geometry_msgs.msg import PointStamped, PoseStamped, Twist, TwistStamped
        from nav_msgs.msg import Odometry
        from sensor_msgs.msg import JointState, Range
        from std_msgs.msg import Float64MultiArray
        from visualization_msgs.msg import Marker, MarkerArray

        _TYPES = _types.SimpleNamespace(**{c.__name__: c for c in (
            DiagnosticArray, DiagnosticStatus, KeyValue, PointStamped, PoseStamped, Twist, TwistStamped, Odometry,
            JointState, Range, Float64MultiArray, Marker, MarkerArray)})
    return _TYPES


_TYPES = None

# -- parameters ------------------------------------------------------------------------


def common_parameters(sc) -> dict:
    """The parameters both nodes have, with the scenario's values as defaults."""
    return {
        "scenario": sc.name,
        "frames": "rep103",  # "rep103": ENU world and FLU body on the topics; "native": the scenario's
        "world_frame": "odom",
        "base_frame": "base_link",
        "joints": list(sc.robot.joint_names),  # the order of the joint command array
        "joint_states_topic": "/joint_states",
        "odom_topic": "/odom",
        "cmd_vel_topic": "/cmd_vel",
        "cmd_vel_stamped": False,  # geometry_msgs/TwistStamped instead of Twist
        "thrusters_topic": "/thruster_setpoints",
        "joint_command_topic": "/forward_velocity_controller/commands",
        "timeout": 0.0,  # [s] a measurement (or command) older than this is a fault; 0: five control periods, >= 0.25 s
    }


def controller_parameters(sc) -> dict:
    return {
        **common_parameters(sc),
        "rate": float(sc.control_rate),  # [Hz]
        "solver": sc.controller.solver,  # "recursive" or "hqp" (the scenario's [controller] solver by default)
        "trigger": "timer",  # or "joint_states": a control step on each joint state
        "diagnostics_topic": "/diagnostics",
        "diagnostics_rate": 10.0,  # [Hz], and at once on each change of the fault
        "markers_topic": "/kinstack/markers",
        "goal_pose_topic": "/goal_pose",
        "goal_point_topic": "/goal_point",
        "altitude_topic": "/altitude",  # sensor_msgs/Range: an altimeter, for the scenario's altitude tasks
        # "blocking": the executor sleeps until data or a timer is due; "busy": it polls without
        # sleeping, so the process stays on its core, hot (lower latency and jitter; a whole core)
        "spin": "blocking",
        "realtime_priority": 0,  # 1..99: the node's thread under SCHED_FIFO at that priority (0: the default policy)
    }


def sim_parameters(sc) -> dict:
    return {
        **common_parameters(sc),
        "rate": float(sc.plant_rate),  # [Hz], the plant's steps and the states' publication
        "control_rate": float(sc.control_rate),  # [Hz], the default timeout's unit
    }


# [s] the least default timeout: five periods at 50 Hz (0.1 s) trip on a loaded machine's
# scheduling several times a minute; the floor's cost is a dead driver noticed 0.25 s late.
DEFAULT_TIMEOUT = 0.25
# The rates a node accepts [Hz]: a Python timer above 10 kHz cannot keep up, and below 0.1 Hz a
# control loop is not one (1 / 1e-300 would overflow the timer's period).
RATE_RANGE = (0.1, 10_000.0)
# What a running node takes through the parameter service (``ros2 param set``); every other
# parameter is read at start and a change is refused, saying so.
RUNTIME_PARAMETERS = ("timeout", "diagnostics_rate")


def declare(node, defaults: dict) -> dict:
    """Declares every parameter (``--ros-args -p name:=value`` overrides it) and returns the
    values, checked (InvalidArgumentError naming the parameter). An integer is taken where a
    float is expected (``-p rate:=100``, as ROS users write it)."""
    from rcl_interfaces.msg import ParameterDescriptor

    values = {}
    for name, default in defaults.items():
        try:  # dynamic typing: a value of another type gets this function's message, not rclpy's traceback
            value = node.declare_parameter(name, default, ParameterDescriptor(dynamic_typing=True)).value
        except Exception as e:
            raise InvalidArgumentError(f"parameter {name!r}: {e}") from None
        values[name] = check_parameter(name, value, default)
    return values


def check_parameter(name: str, value, default):
    """``value`` as the parameter's type (an integer where a float is expected becomes a float),
    or an InvalidArgumentError naming the parameter and what it must be."""
    if isinstance(default, float) and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if isinstance(default, list) and isinstance(value, (list, tuple)):
        value = list(value)
    why = _bad_parameter(name, value)
    if why is None and type(value) is not type(default):
        why = f"of type {type(default).__name__}"
    if why:
        raise InvalidArgumentError(f"parameter {name!r} must be {why}, received {value!r}")
    return value


def _bad_parameter(name: str, value) -> str | None:
    """What the parameter's value must be, when it is not."""
    if name in ("rate", "diagnostics_rate", "control_rate"):
        lo, hi = RATE_RANGE
        ok = isinstance(value, float) and math.isfinite(value) and lo <= value <= hi
        return None if ok else f"a rate in [{lo:g}, {hi:g}] Hz"
    if name == "timeout":
        ok = isinstance(value, float) and math.isfinite(value) and 0 <= value <= 3600
        return None if ok else "in [0, 3600] s (0: five control periods)"
    if name == "frames":
        return None if value in CONVENTIONS else f"one of {CONVENTIONS}"
    if name == "solver":
        return None if value in ("recursive", "hqp") else '"recursive" or "hqp"'
    if name == "trigger":
        return None if value in TRIGGERS else f"one of {TRIGGERS}"
    if name == "spin":
        return None if value in SPINS else f"one of {SPINS}"
    if name == "realtime_priority":
        ok = isinstance(value, int) and not isinstance(value, bool) and 0 <= value <= 99
        return None if ok else "an integer from 0 (off) to 99"
    if name == "joints":
        ok = isinstance(value, list) and value and all(isinstance(n, str) for n in value)
        return None if ok else "a non-empty list of joint names"
    if name.endswith("_topic"):
        return None if isinstance(value, str) and _topic_problem(value) is None else \
            f"a valid ROS topic name ({_topic_problem(value) if isinstance(value, str) else 'not a string'})"
    if name.endswith("_frame"):
        ok = isinstance(value, str) and value and value.strip() == value and not value.startswith("/")
        return None if ok else "a frame id (not empty, no leading '/' or spaces)"
    return None


def _topic_problem(name: str) -> str | None:
    """Why rclpy would refuse ``name`` as a topic, or None."""
    from rclpy.expand_topic_name import expand_topic_name
    from rclpy.validate_full_topic_name import validate_full_topic_name

    try:
        validate_full_topic_name(expand_topic_name(name, "kinstack", "/"))
    except Exception as e:
        return str(e).splitlines()[0] or type(e).__name__
    return None


def refuse_or_apply(node, params, apply) -> object:
    """The nodes' answer to ``ros2 param set``: a parameter of RUNTIME_PARAMETERS is checked as
    at start and handed to ``apply(name, value)``; any other change is refused with the reason
    (never reported as set and then ignored)."""
    from rcl_interfaces.msg import SetParametersResult

    for p in params:
        if p.name not in node.params:
            continue  # rclpy's own (use_sim_time, ...)
        if p.name not in RUNTIME_PARAMETERS:
            if p.value == node.params[p.name]:
                continue
            return SetParametersResult(successful=False, reason=f"parameter {p.name!r} is read at start only: "
                                                                 "restart the node to change it")
        try:
            check_parameter(p.name, p.value, node.params[p.name])
        except InvalidArgumentError as e:
            return SetParametersResult(successful=False, reason=str(e))
    for p in params:
        if p.name in RUNTIME_PARAMETERS:
            value = check_parameter(p.name, p.value, node.params[p.name])
            node.params[p.name] = value
            apply(p.name, value)
    return SetParametersResult(successful=True)


def joint_order(names, robot_joints, key: str) -> list[int]:
    """Indices into the robot's joints of the names of parameter ``key``, which must list every
    joint of the robot once."""
    robot_joints = list(robot_joints)
    names = list(names)
    unknown = [n for n in names if n not in robot_joints]
    if unknown:
        raise InvalidArgumentError(f"parameter {key!r}: {unknown[0]!r} is not a joint of the robot {robot_joints}")
    if sorted(names) != sorted(robot_joints):
        missing = [n for n in robot_joints if n not in names]
        raise InvalidArgumentError(f"parameter {key!r} must list every joint of the robot once: "
                                   f"missing {missing}, received {names}")
    return [robot_joints.index(n) for n in names]


def is_thruster_base(kinematic) -> bool:
    from kinstack.bases import ThrusterVehicle

    return isinstance(kinematic, ThrusterVehicle)


# -- messages -----------------------------------------------------------------------------


def stamp(node):
    return node.get_clock().now().to_msg()


def twist(node, v, w):
    """The body twist command, in the node's message (Twist, or TwistStamped in the base frame)."""
    msg = node._twist_msg
    t = msg if not node.params["cmd_vel_stamped"] else msg.twist
    t.linear.x, t.linear.y, t.linear.z = float(v[0]), float(v[1]), float(v[2])
    t.angular.x, t.angular.y, t.angular.z = float(w[0]), float(w[1]), float(w[2])
    if node.params["cmd_vel_stamped"]:
        msg.header.stamp, msg.header.frame_id = stamp(node), node.params["base_frame"]
    return msg


def _pair(key, value) -> object:
    kv = types().KeyValue()
    kv.key = key
    kv.value = value if isinstance(value, str) else (f"{value:.6g}" if isinstance(value, float) else str(value))
    return kv


def diagnostics(node, fault, level: str | None = None):
    """A DiagnosticArray: the controller's status (OK, or ERROR naming the fault) and one status
    per task (activation, error or margin, rank, residual: the conflict report)."""
    msgs = types()
    S = msgs.DiagnosticStatus
    arr = msgs.DiagnosticArray()
    arr.header.stamp = stamp(node)
    head = S()
    head.name, head.hardware_id = "kinstack: controller", node.scenario.name
    lvl = {"OK": S.OK, "WARN": S.WARN, "ERROR": S.ERROR}[level or ("OK" if fault is None else "ERROR")]
    head.level = lvl  # DiagnosticStatus's levels are bytes constants (b"\x00" OK ... b"\x02" ERROR)
    head.message = "running" if fault is None else fault
    head.values = [_pair("rate_hz", float(node.params["rate"])), _pair("cycles", node.cycles),
                   _pair("zero_command_cycles", node.faults)]
    arr.status.append(head)
    c = node.controller
    try:
        reports = c.report()
        margins = c.margins(node.meas.eta, node.meas.q) if fault is None else [math.nan] * len(reports)
    except Exception:  # no update yet: the tasks have no state to give
        return arr
    for task, r, margin in zip(c.tasks, reports, margins):
        s = S()
        s.name, s.hardware_id = f"kinstack: task {task.name}", node.scenario.name
        s.level = head.level if fault is not None else (S.WARN if r.deficient else S.OK)
        s.message = ("active" if r.active else "inactive") + (f", rank {r.rank}/{r.rows}" if r.active else "")
        values = [_pair("kind", task.kind), _pair("activation", float(r.activation)), _pair("rank", r.rank),
                  _pair("residual", float(r.residual))]
        values.append(_pair("error", float(np.linalg.norm(task.error))) if task.kind == "equality"
                      else _pair("margin", float(margin)))
        s.values = values
        arr.status.append(s)
    return arr


def _marker(node, ns, i, kind, p, scale, rgba, R=None):
    msgs = types()
    m = msgs.Marker()
    m.header.stamp, m.header.frame_id = stamp(node), node.params["world_frame"]
    m.ns, m.id, m.type, m.action = ns, i, kind, msgs.Marker.ADD
    p = node.frames.point_to_topic(p)
    m.pose.position.x, m.pose.position.y, m.pose.position.z = (float(x) for x in p)
    qx, qy, qz, qw = quaternion_xyzw(node.frames._w @ R if R is not None else np.eye(3))
    m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z, m.pose.orientation.w = qx, qy, qz, qw
    m.scale.x, m.scale.y, m.scale.z = (float(x) for x in scale)
    m.color.r, m.color.g, m.color.b, m.color.a = rgba
    return m


def world_markers(node, shapes, goal):
    """The obstacles (kinstack.export.shape_primitives: spheres; capsules as a cylinder and two
    spheres; planes as a thin box) and the goal, in the world frame of the topics."""
    from kinstack.export import shape_primitives

    msgs = types()
    out = msgs.MarkerArray()
    kinds = {"sphere": msgs.Marker.SPHERE, "cylinder": msgs.Marker.CYLINDER, "cube": msgs.Marker.CUBE}
    grey, ground, green = (0.6, 0.6, 0.6, 0.8), (0.5, 0.4, 0.3, 0.5), (0.1, 0.8, 0.2, 0.9)
    i = 0
    for sh in shapes:
        for kind, p, R, size in shape_primitives(sh):
            out.markers.append(_marker(node, "obstacles", i, kinds[kind], p, size, ground if kind == "cube" else grey, R))
            i += 1
    if goal is not None:
        out.markers.append(_marker(node, "goal", 0, msgs.Marker.SPHERE, goal, [0.05] * 3, green))
    return out


def markers(node):
    from kinstack.sim import _world_shapes

    # the goal the goal task holds now (its GoalSwitch set it as the task's target)
    task = node.scenario.goal_task
    goal = np.asarray(task.target, float) if task is not None and node.goals.goal_count else None
    if goal is not None and goal.shape == (4, 4):
        goal = goal[:3, 3]
    from kinstack.tasks import Obstacle

    shapes = _world_shapes(node.controller.tasks) + [
        {"name": t.name, "type": "sphere", "radius": t.radius, "a": np.array(t.center)}
        for t in node.controller.tasks if isinstance(t, Obstacle)]
    return world_markers(node, shapes, goal)
