"""A simulated robot on the other side of the controller node (``kinstack ros2-sim SCENARIO``).

It subscribes to the commands the controller node publishes (the body twist or the thrusts, the
joint velocities), steps a plant in real time at ``rate`` [Hz] (the scenario's plant rate) and
publishes the joint states and the odometry after each step. The plant is kinstack's own
(:class:`KinematicRobotPlant`: the base model of the scenario, with its dynamics, as in
``kinstack run``) or MuJoCo's (``--plant mujoco``: :class:`kinstack.mujoco.MujocoPlant`); by
default the scenario's ``[simulation] plant``.
Like a robot's driver, it stops (zero command) when the commands are older than ``timeout``.
"""

from __future__ import annotations

import math
import time

import numpy as np

from kinstack.bases import quasi_velocities
from kinstack.dynamics import kinematic_model
from kinstack.geometry import integrate_pose
from kinstack.ros2 import messages
from kinstack.ros2.frames import TopicFrames, body_twist_between, quaternion_xyzw


class KinematicRobotPlant:
    """The simulator's kinematic plant of the whole robot, step by step: per plant step the base
    model's body twist under the held commands, its step (dynamics, steering), the exact SE(3)
    pose update, the joints integrated at their commanded rates (``kinstack::sim::ClosedLoop``'s
    plant steps). The protocol of :class:`kinstack.mujoco.MujocoPlant`: ``command`` and
    ``advance``."""

    def __init__(self, robot, base, eta0, q0):
        self.robot, self.base = robot, base
        self.n_base = len(robot.base_axes)
        self.eta, self.q = np.array(eta0, dtype=float), np.array(q0, dtype=float)
        self.qdot = np.zeros(robot.n_joints)
        base.reset()

    def command(self, zeta, eta, q) -> np.ndarray:
        """The base model's actuator commands for zeta's base part; zeta's joint part is held."""
        zeta = np.asarray(zeta, dtype=float)
        self.qdot = zeta[self.n_base:].copy()
        return np.asarray(self.base.command(zeta[: self.n_base], eta), dtype=float) if self.n_base else np.zeros(0)

    def advance(self, u, dt: float, states) -> None:
        """``len(states)`` plant steps of dt [s]; row s of ``states`` gets [eta, q] after step s."""
        for s in range(len(states)):
            v, w = self.base.twist(u, self.eta)
            self.base.step(u, dt)
            self.eta = np.asarray(integrate_pose(self.eta, v, w, dt))
            self.q = self.q + self.qdot * dt
            states[s, :6], states[s, 6:] = self.eta, self.q


def _plant(sc, plant: str):
    if plant == "kinematic":
        return KinematicRobotPlant(sc.robot, sc.base, sc.eta0, sc.q0)
    if plant != "mujoco":
        from kinstack._core import InvalidArgumentError

        raise InvalidArgumentError(f"plant must be 'kinematic' or 'mujoco', received {plant!r}")
    from kinstack.mujoco import MujocoPlant, build_scene

    options = sc.physics_options()
    scene = build_scene(sc.robot, sc.base, sc.controller.tasks, sc.eta0, sc.plant_rate, options)
    return MujocoPlant(scene, sc.robot, sc.base, sc.eta0, sc.q0)


try:
    from rclpy.node import Node as _Node
except ImportError:  # a node made without rclpy: kinstack.ros2.require() says what to install
    _Node = object


MAX_CATCH_UP = 2500  # plant steps one late tick may run at the most


class RobotSimNode(_Node):
    """The simulated robot node; see the module docstring."""

    def __init__(self, scenario, plant: str | None = None, node_name: str = "kinstack_robot_sim", **node_options):
        from kinstack import ros2

        ros2.require()
        super().__init__(node_name, **node_options)
        sc = self.scenario = scenario
        p = self.params = messages.declare(self, messages.sim_parameters(sc))
        self.robot = sc.robot
        self.frames = TopicFrames(sc.z_down, p["frames"])
        self.joints = messages.joint_order(p["joints"], self.robot.joint_names, "joints")
        self.n_base = len(self.robot.base_axes)
        self.thrusters = messages.is_thruster_base(kinematic_model(sc.base)) if self.n_base else False
        self.plant_name = plant or sc.plant  # (the scenario's [simulation] plant unless one is named)
        self.plant = _plant(sc, self.plant_name)
        self.dt = 1.0 / p["rate"]
        self.timeout = p["timeout"] if p["timeout"] > 0 else max(5.0 / p["control_rate"], messages.DEFAULT_TIMEOUT)
        self.eta, self.q = np.array(sc.eta0, dtype=float), np.array(sc.q0, dtype=float)
        self.v_body, self.w_body = np.zeros(3), np.zeros(3)  # the commanded body twist (scenario frames)
        self.thrust = np.zeros(len(sc.base.actuator_names)) if self.thrusters else None
        self.qdot = np.zeros(self.robot.n_joints)
        self.base_at = self.joints_at = -math.inf
        self.measured_twist = (np.zeros(3), np.zeros(3))
        self.steps = 0
        self.dropped = 0.0  # [s] of simulated time skipped because the process fell behind real time
        self.stale = True
        self._make_topics()
        self.add_on_set_parameters_callback(lambda params: messages.refuse_or_apply(self, params, self._apply_parameter))
        self._t0 = time.monotonic()
        self.create_timer(self.dt, self.tick)

    def _apply_parameter(self, name: str, value) -> None:
        """A change through the parameter service (messages.RUNTIME_PARAMETERS), already checked."""
        if name == "timeout":
            self.timeout = value if value > 0 else max(5.0 / self.params["control_rate"], messages.DEFAULT_TIMEOUT)

    def _make_topics(self):
        p, msgs = self.params, messages.types()
        if self.n_base:
            if self.thrusters:
                self.create_subscription(msgs.Float64MultiArray, p["thrusters_topic"], self._on_thrusts, 10)
            elif p["cmd_vel_stamped"]:
                self.create_subscription(msgs.TwistStamped, p["cmd_vel_topic"], lambda m: self._on_twist(m.twist), 10)
            else:
                self.create_subscription(msgs.Twist, p["cmd_vel_topic"], self._on_twist, 10)
            self.odom_pub = self.create_publisher(msgs.Odometry, p["odom_topic"], 10)
        self.create_subscription(msgs.Float64MultiArray, p["joint_command_topic"], self._on_joint_command, 10)
        self.joint_pub = self.create_publisher(msgs.JointState, p["joint_states_topic"], 10)

    # -- commands -------------------------------------------------------------------
    def _on_twist(self, t):
        v = np.array([t.linear.x, t.linear.y, t.linear.z])
        w = np.array([t.angular.x, t.angular.y, t.angular.z])
        if not (np.isfinite(v).all() and np.isfinite(w).all()):
            self.get_logger().error(f"a twist on {self.params['cmd_vel_topic']} is not finite: ignored")
            return
        self.v_body, self.w_body = self.frames.body_from_topic(v), self.frames.body_from_topic(w)
        self.base_at = time.monotonic()

    def _on_thrusts(self, msg):
        u = np.array(msg.data, dtype=float)
        if u.shape != self.thrust.shape or not np.isfinite(u).all():
            self.get_logger().error(f"thrusts on {self.params['thrusters_topic']}: expected {len(self.thrust)} "
                                    f"finite values, received {len(u)}: ignored")
            return
        self.thrust, self.base_at = u, time.monotonic()

    def _on_joint_command(self, msg):
        rates = np.array(msg.data, dtype=float)
        if rates.shape != (len(self.joints),) or not np.isfinite(rates).all():
            self.get_logger().error(f"joint command on {self.params['joint_command_topic']}: expected "
                                    f"{len(self.joints)} finite values, received {len(rates)}: ignored")
            return
        qdot = np.zeros(self.robot.n_joints)
        qdot[self.joints] = rates
        self.qdot, self.joints_at = qdot, time.monotonic()

    def _zeta(self, now: float) -> np.ndarray:
        """The held command as the controller's zeta (zero where it is older than the timeout)."""
        stale_base = self.n_base and now - self.base_at > self.timeout
        stale_joints = now - self.joints_at > self.timeout
        stale = bool(stale_base or stale_joints)
        if stale and not self.stale and self.steps:
            self.get_logger().warning(f"commands older than {self.timeout:.3f} s: the robot stops")
        self.stale = stale
        base = np.zeros(self.n_base)
        if self.n_base and not stale_base and not self.thrusters:
            base = quasi_velocities(self.robot.base_axes, self.v_body, self.w_body, self.eta)
        return np.concatenate([base, np.zeros(self.robot.n_joints) if stale_joints else self.qdot])

    # -- the plant, in real time ------------------------------------------------------
    def tick(self):
        now = time.monotonic()
        due = int((now - self._t0) / self.dt) - self.steps
        if due <= 0:
            return
        # a stall longer than 0.25 s (or MAX_CATCH_UP steps) is skipped, not replayed: a tick
        # always ends, and the node keeps reading its commands and signals
        most = min(max(1, int(0.25 / self.dt)), MAX_CATCH_UP)
        if due > most:
            self.dropped += (due - most) * self.dt
            self.steps += due - most
            due = most
        zeta = self._zeta(now)
        u = self.plant.command(zeta, self.eta, self.q)
        if self.thrusters:
            u = self.thrust if not (now - self.base_at > self.timeout) else np.zeros_like(self.thrust)
        states = np.empty((due, 6 + self.robot.n_joints))
        eta_before = self.eta
        self.plant.advance(u, self.dt, states)
        self.eta, self.q = states[-1, :6].copy(), states[-1, 6:].copy()
        self.steps += due
        self.measured_twist = body_twist_between(eta_before, self.eta, due * self.dt)
        self.publish_state(zeta)

    def publish_state(self, zeta):
        msgs, p = messages.types(), self.params
        stamp = messages.stamp(self)
        js = msgs.JointState()
        js.header.stamp = stamp
        names = self.robot.joint_names
        js.name = [names[i] for i in self.joints]
        js.position = [float(self.q[i]) for i in self.joints]
        js.velocity = [float(zeta[self.n_base + i]) for i in self.joints]
        self.joint_pub.publish(js)
        if not self.n_base:
            return
        od = msgs.Odometry()
        od.header.stamp, od.header.frame_id, od.child_frame_id = stamp, p["world_frame"], p["base_frame"]
        pos, R = self.frames.base_pose_to_topic(self.eta)
        od.pose.pose.position.x, od.pose.pose.position.y, od.pose.pose.position.z = (float(x) for x in pos)
        o = od.pose.pose.orientation
        o.x, o.y, o.z, o.w = (float(x) for x in quaternion_xyzw(R))
        v, w = (self.frames.body_to_topic(x) for x in self.measured_twist)
        tw = od.twist.twist
        tw.linear.x, tw.linear.y, tw.linear.z = (float(x) for x in v)
        tw.angular.x, tw.angular.y, tw.angular.z = (float(x) for x in w)
        self.odom_pub.publish(od)
