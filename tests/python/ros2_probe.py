"""The ROS 2 tests' other side, run inside their network namespace (ros2_bench.RosBench):

    ros2_probe.py observe OUT SECONDS   records the controller's commands and diagnostics
    ros2_probe.py faults OUT            feeds a controller node crafted measurements, phase by
                                        phase, and records what it published in each

Each writes a JSON file the test reads."""

from __future__ import annotations

import json
import sys
import time

import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from kinstack.ros2 import messages as M


def _status(msg):
    head = msg.status[0]
    return {"level": int.from_bytes(head.level, "little") if isinstance(head.level, bytes) else int(head.level),
            "message": head.message, "n": len(msg.status)}


class Observer(Node):
    def __init__(self):
        super().__init__("kinstack_test_observer")
        T = M.types()
        self.t0 = time.monotonic()
        self.rows = {"cmd_vel": [], "joints": [], "diagnostics": []}
        self.create_subscription(T.Twist, "/cmd_vel", lambda m: self._put("cmd_vel", [
            m.linear.x, m.linear.y, m.linear.z, m.angular.x, m.angular.y, m.angular.z]), 50)
        self.create_subscription(T.Float64MultiArray, "/forward_velocity_controller/commands",
                                 lambda m: self._put("joints", list(m.data)), 50)
        self.create_subscription(T.DiagnosticArray, "/diagnostics", lambda m: self._put("diagnostics", _status(m)), 50)

    def _put(self, key, value):
        self.rows[key].append([time.time(), value])  # wall time: the test compares it with its own


def observe(out, seconds):
    rclpy.init()
    node = Observer()
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    print("observing", flush=True)
    end = time.monotonic() + float(seconds)
    while time.monotonic() < end:
        ex.spin_once(timeout_sec=0.02)
    with open(out, "w") as f:
        json.dump(node.rows, f)


class Driver(Node):
    """Publishes the joint states and odometry of each phase."""

    def __init__(self, sc):
        super().__init__("kinstack_test_driver")
        T = M.types()
        self.js = self.create_publisher(T.JointState, "/joint_states", 10)
        self.od = self.create_publisher(T.Odometry, "/odom", 10)
        self.names, self.q = list(sc.robot.joint_names), np.array(sc.q0, dtype=float)
        self.eta = np.array(sc.eta0, dtype=float)

    def publish(self, names=None, positions=None, odom=True):
        T = M.types()
        m = T.JointState()
        m.name = list(self.names if names is None else names)
        m.position = [float(x) for x in (self.q if positions is None else positions)]
        self.js.publish(m)
        if odom:
            from kinstack.ros2.frames import TopicFrames, quaternion_xyzw

            p, R = TopicFrames(True).base_pose_to_topic(self.eta)
            o = T.Odometry()
            o.pose.pose.position.x, o.pose.pose.position.y, o.pose.pose.position.z = (float(x) for x in p)
            q = quaternion_xyzw(R)
            o.pose.pose.orientation.x, o.pose.pose.orientation.y, o.pose.pose.orientation.z, o.pose.pose.orientation.w = (
                float(x) for x in q)
            self.od.publish(o)


def faults(out):
    from kinstack import scenario as S
    from kinstack.ros2.controller_node import ControllerNode

    rclpy.init()
    sc = S.load("flagship")
    ctrl = ControllerNode(sc)
    drv = Driver(S.load("flagship"))
    obs = Observer()
    ex = SingleThreadedExecutor()
    for n in (ctrl, drv, obs):
        ex.add_node(n)
    n = len(drv.names)
    shuffled = list(reversed(drv.names)) + ["gripper_finger"]
    phases = {
        "good": {},
        "missing_joint": {"names": drv.names[:-1], "positions": drv.q[:-1]},
        "good_again": {},
        "nan_joint": {"positions": np.r_[drv.q[:-1], np.nan]},
        "any_order_extra_joint": {"names": shuffled, "positions": np.r_[drv.q[::-1], 0.3]},
        "stale": None,  # nothing published
        "resumed": {},
        "controller_raises": {"raise": True},
        "recovered": {},
    }
    result = {}
    original = ctrl.controller
    for name, phase in phases.items():
        obs.rows = {"cmd_vel": [], "joints": [], "diagnostics": []}
        if phase and phase.get("raise"):
            class Raising:
                def __getattr__(self, attr):
                    return getattr(original, attr)

                def update(self, eta, q):
                    raise RuntimeError("a fault injected by the test")

            ctrl.controller = Raising()
        else:
            ctrl.controller = original
        end = time.monotonic() + 0.8
        while time.monotonic() < end:
            if phase is not None:
                drv.publish(phase.get("names"), phase.get("positions"))
            for _ in range(5):
                ex.spin_once(timeout_sec=0.002)
        tail = lambda key: [v for t, v in obs.rows[key]][-5:]  # noqa: E731
        result[name] = {"fault": ctrl.fault, "cmd_vel": tail("cmd_vel"), "joints": tail("joints"),
                        "diagnostics": tail("diagnostics")}
    ctrl.controller = original
    with open(out, "w") as f:
        json.dump({"phases": result, "n_joints": n}, f, default=float)


if __name__ == "__main__":
    {"observe": observe, "faults": faults}[sys.argv[1]](*sys.argv[2:])
