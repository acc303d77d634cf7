"""The ROS 2 tests' other side, run inside their network namespace (ros2_bench.RosBench):

    ros2_probe.py observe OUT SECONDS   records the controller's commands and diagnostics
    ros2_probe.py faults OUT            feeds a controller node crafted measurements, phase by
                                        phase, and records what it published in each
    ros2_probe.py inputs OUT            a thruster vehicle's node: thrusts, altimeter, goal
    ros2_probe.py parameters OUT        bad start values and run-time changes of the nodes' parameters
    ros2_probe.py malformed OUT SECONDS publishes malformed joint-state bytes (and a joint named
                                        twice) on /joint_states, beside the robot's own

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
        self.create_subscription(T.Twist, "/cmd_vel", lambda m, info: self._put("cmd_vel", [
            m.linear.x, m.linear.y, m.linear.z, m.angular.x, m.angular.y, m.angular.z], info), 50)
        self.create_subscription(T.Float64MultiArray, "/forward_velocity_controller/commands",
                                 lambda m, info: self._put("joints", list(m.data), info), 50)
        self.create_subscription(T.DiagnosticArray, "/diagnostics",
                                 lambda m, info: self._put("diagnostics", _status(m), info), 50)

    def _put(self, key, value, info):
        if key == "joints" and not self.rows["joints"]:
            print("first joint command", flush=True)  # (a test waits for it: the topics are matched)
        # when it was published (DDS's source timestamp, the publisher's wall clock on this
        # machine), not when this process got to it: a stalled observer takes queued messages late
        self.rows[key].append([info["source_timestamp"] * 1e-9, value])


def observe(out, seconds):
    """Records for SECONDS, or until SIGINT (then writes what it has: a test that waits for
    events on a loaded machine stops it when they are over, instead of guessing a duration)."""
    import signal

    stop = []
    signal.signal(signal.SIGINT, lambda *_: stop.append(True))
    rclpy.init(signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    node = Observer()
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    print("observing", flush=True)
    end = time.monotonic() + float(seconds)
    while time.monotonic() < end and not stop:
        ex.spin_once(timeout_sec=0.02)
    # What has arrived but not been taken yet (the controller's last, zero command, acknowledged
    # by DDS before its node exits) is taken before writing: half a second more of spinning.
    drain = time.monotonic() + 0.5
    while time.monotonic() < drain:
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

    def publish(self, names=None, positions=None, odom=True, odom_frame="odom"):
        T = M.types()
        m = T.JointState()
        m.name = list(self.names if names is None else names)
        m.position = [float(x) for x in (self.q if positions is None else positions)]
        self.js.publish(m)
        if odom:
            from kinstack.ros2.frames import TopicFrames, quaternion_xyzw

            p, R = TopicFrames(True).base_pose_to_topic(self.eta)
            o = T.Odometry()
            o.header.frame_id, o.child_frame_id = odom_frame, "base_link"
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
        "odometry_in_another_frame": {"odom_frame": "map"},
        "duplicate_joint": {"names": drv.names + drv.names[:1], "positions": np.r_[drv.q, drv.q[:1]]},
        "stale": None,  # nothing published
        "resumed": {},
        # good messages the executor takes 0.6 s late (a starved executor): their age is counted
        # from their reception, so they are stale when taken, not fresh for another timeout
        "queued": {"queued": True},
        "controller_raises": {"raise": True},
        "recovered": {},
    }
    result = {}
    original = ctrl._cycle  # the node's update and commands, in one C++ call

    class Raising:
        def __getattr__(self, attr):
            return getattr(original, attr)

        def step(self, eta, q):
            raise RuntimeError("a fault injected by the test")

    for name, phase in phases.items():
        obs.rows = {"cmd_vel": [], "joints": [], "diagnostics": []}
        ctrl._cycle = Raising() if phase and phase.get("raise") else original
        end = time.monotonic() + 0.8
        if phase and phase.get("queued"):
            for _ in range(3):
                drv.publish()
            time.sleep(0.6)  # nothing spins: the messages wait in the middleware's queue
            end = time.monotonic() + 0.15  # (less than the timeout, 0.25 s)
            phase = None  # and nothing more is published
        while time.monotonic() < end:
            if phase is not None:
                drv.publish(phase.get("names"), phase.get("positions"), odom_frame=phase.get("odom_frame", "odom"))
            for _ in range(5):
                ex.spin_once(timeout_sec=0.002)
        tail = lambda key: [v for t, v in obs.rows[key]][-5:]  # noqa: E731
        result[name] = {"fault": ctrl.fault, "cmd_vel": tail("cmd_vel"), "joints": tail("joints"),
                        "diagnostics": tail("diagnostics")}
    ctrl._cycle = original
    from kinstack.bases import desired_body_twist

    rng = np.random.default_rng(1)
    worst, q = 0.0, np.array(ctrl.meas.q)
    for _ in range(50):  # the node's hot-path body twist is kinstack.bases.desired_body_twist, in FLU
        eta = np.r_[rng.normal(size=3), rng.uniform(-1, 1, 3)]
        assert original.step(eta, q)
        v, w = desired_body_twist(sc.robot.base_axes, original.zeta[: ctrl.n_base], eta)
        B = ctrl.frames._b
        worst = max(worst, float(np.abs(original.base_values - np.r_[B @ v, B @ w]).max()))
    with open(out, "w") as f:
        json.dump({"phases": result, "n_joints": n, "body_twist_difference": worst}, f, default=float)


def inputs(out):
    """uvms_intervention (a thruster vehicle with an altitude task): its thrusts, an altimeter
    reading and one outside the sensor's range, a goal point in ENU."""
    from kinstack import scenario as S
    from kinstack.ros2.controller_node import ControllerNode
    from kinstack.tasks import Altitude

    rclpy.init()
    T = M.types()
    ctrl = ControllerNode(S.load("uvms_intervention"))
    drv = Driver(S.load("uvms_intervention"))
    extra = Node("kinstack_test_inputs")
    thrusts = []
    extra.create_subscription(T.Float64MultiArray, "/thruster_setpoints", lambda m: thrusts.append(list(m.data)), 50)
    alt_pub = extra.create_publisher(T.Range, "/altitude", 10)
    goal_pub = extra.create_publisher(T.PointStamped, "/goal_point", 10)
    ex = SingleThreadedExecutor()
    for n in (ctrl, drv, extra):
        ex.add_node(n)
    altitude = [t for t in ctrl.controller.tasks if isinstance(t, Altitude)][0]

    def run(seconds, publish=None):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            drv.publish()
            if publish is not None:
                publish()
            for _ in range(5):
                ex.spin_once(timeout_sec=0.002)

    result = {"altitude_before": None}
    run(0.6)
    result["thrusts"] = thrusts[-3:]
    result["altitude_before"] = altitude.value

    def reading(r, top=30.0):
        m = T.Range()
        m.range, m.min_range, m.max_range = r, 0.1, top
        return lambda: alt_pub.publish(m)

    run(0.4, reading(1.7))
    result["altitude_measured"] = altitude.value
    run(0.4, reading(50.0))
    result["altitude_after_out_of_range"] = altitude.value
    # a second source on the joint command topic (another controller): warned about, by name
    extra.create_publisher(T.Float64MultiArray, "/forward_velocity_controller/commands", 10)
    run(0.3)
    result["publisher_warnings"] = ctrl.check_command_publishers()
    result["publisher_warnings_again"] = ctrl.check_command_publishers()
    p = T.PointStamped()
    p.point.x, p.point.y, p.point.z = 1.0, 2.0, -3.0
    run(0.4, lambda: goal_pub.publish(p))
    result["goal_target"] = list(map(float, ctrl.scenario.goal_task.target))
    # a goal in the base frame: placed through the measured base pose; in an unknown frame: refused
    p.header.frame_id = "base_link"
    run(0.4, lambda: goal_pub.publish(p))
    result["goal_in_base"] = list(map(float, ctrl.scenario.goal_task.target))
    pos, R = ctrl.frames.base_pose_to_topic(ctrl.meas.eta)
    result["goal_in_base_expected"] = ctrl.frames.goal_from_topic(pos + R @ np.array([1.0, 2.0, -3.0])).tolist()
    p.header.frame_id = "some_other_robot/base_link"
    run(0.4, lambda: goal_pub.publish(p))
    result["goal_after_unknown_frame"] = list(map(float, ctrl.scenario.goal_task.target))
    result["fault"] = ctrl.fault
    with open(out, "w") as f:
        json.dump(result, f, default=float)


def malformed(out, seconds):
    """Bytes no reader can take, from a participant other than the robot: every cut of a valid
    joint state, a name count of 2^31, lengths past the end, random bytes, random mutations,
    and a well-formed message that names a joint twice, in turn at about 500 Hz."""
    from rclpy.serialization import serialize_message

    from kinstack import scenario as S

    rclpy.init()
    T = M.types()
    node = Node("kinstack_test_malformed")
    pub = node.create_publisher(T.JointState, "/joint_states", 10)
    names = list(S.load("flagship").robot.joint_names)
    m = T.JointState()
    m.header.frame_id, m.name, m.position = "base_link", names, [0.1] * len(names)
    good = bytes(serialize_message(m))
    m.name, m.position = names + names[:1], [0.1] * (len(names) + 1)
    twice = bytes(serialize_message(m))
    rng = np.random.default_rng(6)
    fixed = [b"\x00\x01\x00\x00" + bytes(8) + (1).to_bytes(4, "little") + bytes(4) + (2**31).to_bytes(4, "little")]
    fixed += [good[:k] for k in range(0, len(good), 5)] + [twice]
    sent = 0
    end = time.monotonic() + float(seconds)
    while time.monotonic() < end:
        k = sent % (len(fixed) + 2)
        if k < len(fixed):
            data = fixed[k]
        elif k == len(fixed):
            data = bytes(rng.integers(0, 256, int(rng.integers(1, 300)), dtype=np.uint8))
        else:
            b = bytearray(good)
            for i in rng.integers(4, len(b), int(rng.integers(1, 6))):
                b[i] = int(rng.integers(0, 256))
            data = bytes(b)
        pub.publish(data)
        sent += 1
        time.sleep(0.002)
    with open(out, "w") as f:
        json.dump({"sent": sent}, f)


def parameters(out):
    """Each bad start value of the controller's and the simulated robot's parameters (the error's
    text, or the exception's type when it is not kinstack's), then run-time changes through the
    parameter service's own call (set_parameters): whether each was taken and the node's value."""
    from rclpy.parameter import Parameter

    from kinstack import Error
    from kinstack import scenario as S
    from kinstack.ros2.controller_node import ControllerNode
    from kinstack.ros2.sim_node import RobotSimNode

    rclpy.init()
    sc = S.load("flagship")
    bad = {"rate": [-5.0, 0.0, 1e-300, 1e9, float("nan"), "fast", True], "timeout": [-5.0, float("inf")],
           "joints": [[], ["arm_joint1"], [1, 2]], "trigger": ["bogus"], "spin": ["fast"],
           "realtime_priority": [100, -1, 2.5], "frames": ["ned"], "world_frame": ["", "/odom"],
           "joint_states_topic": ["bad topic", "123abc", "/a//b", "~/x/{y}", ""],
           "cmd_vel_topic": ["a b"], "diagnostics_rate": [0.0]}
    result = {"start": [], "accepted": {}, "runtime": []}
    for kind, cls in (("controller", ControllerNode), ("sim", RobotSimNode)):
        for name, values in bad.items():
            if kind == "sim" and name in ("trigger", "spin", "realtime_priority", "diagnostics_rate", "cmd_vel_topic"):
                continue
            for v in values:
                try:
                    node = cls(S.load("flagship"), parameter_overrides=[Parameter(name, value=v)])
                    node.destroy_node()
                    result["start"].append([kind, name, repr(v), None])
                except Error as e:
                    result["start"].append([kind, name, repr(v), str(e)])
                except Exception as e:  # not kinstack's: a raw traceback on the command line
                    result["start"].append([kind, name, repr(v), f"RAW {type(e).__name__}: {e}"])
    for name, v in (("rate", 100), ("timeout", 1), ("diagnostics_rate", 20)):  # integers where floats are expected
        node = ControllerNode(S.load("flagship"), parameter_overrides=[Parameter(name, value=v)])
        result["accepted"][name] = [node.params[name], type(node.params[name]).__name__]
        node.destroy_node()
    # a simulated robot whose timer tick comes 1000 s late (a stalled process, or a huge rate):
    # one tick runs at most MAX_CATCH_UP plant steps and skips the rest, and it returns
    from kinstack.ros2.sim_node import MAX_CATCH_UP

    robot = RobotSimNode(S.load("flagship"), parameter_overrides=[Parameter("rate", value=10000.0)])
    robot._t0 -= 1000.0
    t = time.monotonic()
    robot.tick()
    result["late_tick"] = {"steps": robot.steps, "dropped": robot.dropped, "seconds": time.monotonic() - t,
                           "most": MAX_CATCH_UP, "dt": robot.dt}
    robot.destroy_node()
    node = ControllerNode(sc)
    for name, v in (("rate", -1.0), ("rate", 200.0), ("timeout", -5.0), ("timeout", 0.5), ("trigger", "bogus"),
                    ("diagnostics_rate", 2.0), ("diagnostics_rate", 0.0), ("joints", ["x"])):
        r = node.set_parameters([Parameter(name, value=v)])[0]
        result["runtime"].append([name, repr(v), bool(r.successful), r.reason, repr(node.params[name]),
                                  node.timeout if name == "timeout" else None])
    node.destroy_node()
    with open(out, "w") as f:
        json.dump(result, f, default=float)


if __name__ == "__main__":
    {"observe": observe, "faults": faults, "inputs": inputs, "malformed": malformed,
     "parameters": parameters}[sys.argv[1]](*sys.argv[2:])
