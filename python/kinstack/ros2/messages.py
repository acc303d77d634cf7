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
        "timeout": 0.0,  # [s] a measurement (or command) older than this is a fault; 0: five control periods
    }


def controller_parameters(sc) -> dict:
    return {
        **common_parameters(sc),
        "rate": float(sc.control_rate),  # [Hz]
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


def declare(node, defaults: dict) -> dict:
    """Declares every parameter (``--ros-args -p name:=value`` overrides it) and returns the
    values, checked (InvalidArgumentError naming the parameter)."""
    values = {name: node.declare_parameter(name, default).value for name, default in defaults.items()}
    for name, value in values.items():
        why = _bad_parameter(name, value)
        if why:
            raise InvalidArgumentError(f"parameter {name!r} must be {why}, received {value!r}")
    return values


def _bad_parameter(name: str, value) -> str | None:
    """What the parameter's value must be, when it is not."""
    if name in ("rate", "diagnostics_rate", "control_rate"):
        ok = isinstance(value, float) and math.isfinite(value) and value > 0
        return None if ok else "a finite rate > 0 [Hz]"
    if name == "timeout":
        return None if math.isfinite(value) and value >= 0 else ">= 0 [s]"
    if name == "frames":
        return None if value in CONVENTIONS else f"one of {CONVENTIONS}"
    if name == "trigger":
        return None if value in TRIGGERS else f"one of {TRIGGERS}"
    if name == "spin":
        return None if value in SPINS else f"one of {SPINS}"
    if name == "realtime_priority":
        return None if isinstance(value, int) and 0 <= value <= 99 else "an integer from 0 (off) to 99"
    if name.endswith("_topic"):
        return None if isinstance(value, str) and value else "a topic name"
    return None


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
        s.level = head.level if fault is not None else (S.WARN if (r.active and r.rank < min(r.rows, c.dof)
                                                                     and r.method != "skipped") else S.OK)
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

    g = node.goals
    goal = np.asarray(g.goals[g.index], float) if g.task is not None and g.goals else None
    if goal is not None and goal.shape == (4, 4):
        goal = goal[:3, 3]
    from kinstack.tasks import Obstacle

    shapes = _world_shapes(node.controller.tasks) + [
        {"name": t.name, "type": "sphere", "radius": t.radius, "a": np.array(t.center)}
        for t in node.controller.tasks if isinstance(t, Obstacle)]
    return world_markers(node, shapes, goal)
