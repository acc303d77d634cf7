"""The scenario's controller as a ROS 2 node (``kinstack ros2 SCENARIO``).

Each control step (a timer at ``rate`` [Hz], or each joint state with ``trigger =
"joint_states"``) checks the measurements, runs the task-priority update on them and publishes
the base command and the joint velocities; a fault publishes a zero command instead, with an
ERROR diagnostic naming it and a log line, and the node goes on (it resumes on good data). From
a joint state's bytes to the commands' bytes the step is C++ (kinstack.CommandCycle and
kinstack._core.cdr): Python checks the measurements' age and publishes. The
topics, parameters and faults are tabled in ``kinstack.ros2``'s docstring and the docs page
"kinstack on a ROS 2 robot".
"""

from __future__ import annotations

import math
import time

import numpy as np

from kinstack._core import CommandCycle, InvalidArgumentError, cdr
from kinstack.bases import loop_plant
from kinstack.dynamics import kinematic_model
from kinstack.ros2 import messages
from kinstack.ros2.frames import TopicFrames
from kinstack.ros2.recorder import StepRecorder
from kinstack.sim import goal_switch


class Fault(str):
    """Why a control step published a zero command: its text (the log line, the diagnostic's
    message) and its ``kind``, which decides when a fault is new. A stale joint state's text
    carries its age and changes every cycle; its kind does not, so it is logged at once and
    then once a second, and counted once by kind in the run's summary."""

    kind: str

    def __new__(cls, kind: str, text: str):
        fault = super().__new__(cls, text)
        fault.kind = kind
        return fault


class Measurements:
    """The latest joint state and odometry, with their arrival times (monotonic [s])."""

    def __init__(self, joint_names, fixed_eta, frames: TopicFrames):
        self.names = list(joint_names)
        self.index = {n: i for i, n in enumerate(self.names)}
        self.q = np.full(len(self.names), np.nan)
        self.eta = np.array(fixed_eta, dtype=float)
        self.needs_odometry = fixed_eta is None
        if self.needs_odometry:
            self.eta = np.full(6, np.nan)
        self.frames = frames
        self.joints_at = -math.inf if self.names else math.inf
        self.odom_at = -math.inf
        self.missing: list[str] = list(self.names)
        self.q_ok = not self.names  # the last joint state's positions are finite
        self.eta_ok = not self.needs_odometry  # the last odometry's pose is finite
        self.odom_problem: str | None = None
        self._cdr = cdr.JointStatePositions()  # reads the positions of a message with the last complete one's names
        self.bad: Fault | None = None  # why the last message could not be used
        # the first message refused since the last control step asked (fault()): a step after a
        # bad message publishes zero even when a good one followed it (corrupt bytes on the topic
        # mean something is wrong; a flood of them between good messages is not averaged away)
        self.refused: Fault | None = None

    def joint_state_cdr(self, data: bytes, now: float, message_type) -> None:
        """A joint state as its CDR bytes (a raw subscription): with the names of the last
        complete one, its positions are read in place; any other is deserialized and taken as
        :meth:`joint_state` takes a message (and, complete, its names are learned)."""
        q = self._cdr.read(data)
        if q is not None:
            self.q, self.joints_at, self.bad, self.missing = q, now, None, []
            self.q_ok = bool(np.isfinite(self.q).all())
            return
        from rclpy.serialization import deserialize_message

        why = cdr.JointStatePositions.malformed(data) if data[1:2] == b"\x01" else None  # (big-endian: rclpy's check)
        if why is not None:
            self._refuse(Fault("unreadable_joint_state", f"a joint state of {len(data)} bytes cannot be read ({why})"))
            return
        try:
            msg = deserialize_message(data, message_type)
        except Exception as e:  # any participant on the domain can publish any bytes: a fault, not an exit
            reason = str(e).splitlines()[0] if str(e) else type(e).__name__
            self._refuse(Fault("unreadable_joint_state", f"a joint state of {len(data)} bytes cannot be read "
                                                         f"({type(e).__name__}: {reason})"))
            return
        order = self.joint_state(msg, now)
        if order is not None:  # complete: the next message with these names is read in place
            self._cdr.learn(data, order)

    def joint_state(self, msg, now: float) -> list[int] | None:
        """A joint state matched by name (any order, extra joints ignored); for a complete one,
        the index in the message of each of the controller's joints, else None."""
        names = list(msg.name)
        if len(set(names)) != len(names):  # which position is the joint's? Neither is taken.
            seen: set[str] = set()
            twice = next(n for n in names if n in seen or seen.add(n))
            self._refuse(Fault("duplicate_joint", f"a joint state names {twice!r} twice"))
            return None
        q = np.full(len(self.names), np.nan)
        found = np.zeros(len(self.names), dtype=bool)
        for name, value in zip(names, msg.position):
            i = self.index.get(name)
            if i is not None:  # extra joints (a gripper, another arm) are not the controller's
                q[i], found[i] = value, True
        self.missing = [n for n, f in zip(self.names, found) if not f]
        if len(msg.position) != len(names):
            self._refuse(Fault("joint_state_shape", f"a joint state has {len(names)} names and {len(msg.position)} positions"))
            return None
        self.bad = None
        self.q, self.joints_at = q, now
        self.q_ok = bool(np.isfinite(q).all())
        if self.missing:
            return None
        return [names.index(n) for n in self.names]

    def _refuse(self, fault: Fault) -> None:
        self.bad = fault
        self.refused = self.refused or fault

    def odometry(self, msg, now: float, world_frame: str, base_frame: str) -> None:
        """An odometry message: the base pose, when its header names ``world_frame`` (and its
        child, when it names one, ``base_frame``); another frame's pose is a fault (another
        robot's odometry, or a map frame, would be taken for this robot's)."""
        p = msg.pose.pose.position
        o = msg.pose.pose.orientation
        self.odom_at = now
        if msg.header.frame_id != world_frame or msg.child_frame_id not in ("", base_frame):
            self.eta, self.eta_ok = np.full(6, np.nan), False
            self.odom_problem = Fault("odometry_frame", f"odometry in frame {msg.header.frame_id!r} -> "
                                                        f"{msg.child_frame_id!r}, expected {world_frame!r} -> "
                                                        f"{base_frame!r}")
            return
        try:
            from kinstack.ros2.frames import rotation_from_quaternion

            R = rotation_from_quaternion(o.x, o.y, o.z, o.w)
        except Exception as e:  # a zero or NaN quaternion: not a pose
            self.eta, self.eta_ok, self.odom_problem = np.full(6, np.nan), False, Fault("bad_odometry", f"odometry: {e}")
            return
        hint = self.eta[5] if np.isfinite(self.eta[5]) else 0.0
        self.eta = self.frames.base_pose_from_topic([p.x, p.y, p.z], R, hint)
        self.eta_ok = bool(np.isfinite(self.eta).all())
        self.odom_problem = None if self.eta_ok else Fault("bad_odometry",
                                                           f"the odometry's pose is not finite: {self.eta.tolist()}")

    def fault(self, now: float, timeout: float, joint_topic: str, odom_topic: str) -> str | None:
        """Why (eta, q) cannot be used now, or None (checked in one expression on the usual,
        good path; the cause is looked for only when there is one)."""
        if (self.bad is None and self.refused is None and self.q_ok and not self.missing and now - self.joints_at <= timeout
                and (not self.needs_odometry or (self.eta_ok and now - self.odom_at <= timeout))):
            return None
        fault = self._cause(now, timeout, joint_topic, odom_topic)
        self.refused = None  # (asked once per control step)
        return fault

    def _cause(self, now, timeout, joint_topic, odom_topic) -> Fault:
        # a message refused since the last step; else the last message's problem, unless nothing
        # has come for longer than the timeout (then that is the news)
        stale = self.names and self.joints_at != -math.inf and now - self.joints_at > timeout
        bad = self.refused or (None if stale else self.bad)
        if bad is not None:
            return Fault(bad.kind, f"{bad} on {joint_topic}")
        if self.names:
            if self.joints_at == -math.inf:
                return Fault("no_joint_state", f"no joint state received yet on {joint_topic}")
            if self.missing:
                return Fault("missing_joint", f"joint {self.missing[0]!r} is missing from {joint_topic}" + (
                    f" (and {len(self.missing) - 1} more)" if len(self.missing) > 1 else ""))
            if now - self.joints_at > timeout:
                return Fault("stale_joint_state", f"the joint state is {now - self.joints_at:.3f} s old "
                                                  f"(timeout {timeout:.3f} s) on {joint_topic}")
            if not self.q_ok:
                bad = [n for n, x in zip(self.names, self.q) if not math.isfinite(x)]
                return Fault("joint_position_not_finite",
                             f"joint {bad[0]!r}'s position is {self.q[self.index[bad[0]]]} on {joint_topic}")
        if self.odom_at == -math.inf:
            return Fault("no_odometry", f"no odometry received yet on {odom_topic}")
        if now - self.odom_at > timeout:
            return Fault("stale_odometry", f"the odometry is {now - self.odom_at:.3f} s old "
                                           f"(timeout {timeout:.3f} s) on {odom_topic}")
        return Fault(self.odom_problem.kind, f"{self.odom_problem} on {odom_topic}")


try:
    from rclpy.node import Node as _Node
except ImportError:  # a node made without rclpy: kinstack.ros2.require() says what to install
    _Node = object


class ControllerNode(_Node):
    """The controller node; see the module docstring. ``scenario`` is a loaded
    :class:`kinstack.scenario.Scenario`. With ``record``, each control step's row of the
    run's series is kept, after the commands went out (:meth:`log`; ``kinstack ros2 --out``
    writes it as a run folder)."""

    def __init__(self, scenario, node_name: str = "kinstack_controller", record: bool = False, **node_options):
        from kinstack import ros2

        ros2.require()
        super().__init__(node_name, **node_options)
        p = self.params = messages.declare(self, messages.controller_parameters(scenario))
        if p["solver"] != scenario.controller.solver:  # -p solver:=hqp: the scenario again, with that solver
            if scenario.path is None:
                raise InvalidArgumentError("parameter 'solver': this scenario was not loaded from a file; give its "
                                           "[controller] solver instead")
            from kinstack.scenario import load

            scenario = load(scenario.path, {**scenario.overrides, "controller.solver": p["solver"]})
        sc = self.scenario = scenario
        self.robot, self.controller, self.base = sc.robot, sc.controller, sc.base
        self.kinematic = kinematic_model(sc.base) if sc.base is not None else None
        ros2.check_executor(p["spin"], p["realtime_priority"])
        self.frames = TopicFrames(sc.z_down, p["frames"])
        self.period = 1.0 / p["rate"]
        self.timeout = p["timeout"] if p["timeout"] > 0 else self._default_timeout()
        self.joints = messages.joint_order(p["joints"], self.robot.joint_names, "joints")
        self.n_base = len(self.robot.base_axes)
        self.thrusters = messages.is_thruster_base(self.kinematic)
        self._plant = loop_plant(self.kinematic) if self.n_base else None  # the base model's C++ arithmetic
        self._to_topic = self.frames._b
        fixed_eta = sc.eta0 if self.n_base == 0 else None
        self.meas = Measurements(self.robot.joint_names, fixed_eta, self.frames)
        self.goals = goal_switch(sc.goal_task, sc.goals, sc.tolerance)  # (the simulator loop's)
        self.record = record
        self.recorder = StepRecorder(self.robot, self.controller, self.base, sc.goal_task)
        self.started = False  # a control step has published a command
        self.fault: Fault | None = Fault("not_started", "not started")
        self.faults = 0
        self.cycles = 0
        self.latencies: list[float] = []  # [s], a joint state's arrival to the command's publication
        self._arrival = math.nan
        self._t0 = time.monotonic()
        self._last_log: dict[str, float] = {}  # a log line's kind -> when it was last written
        self._last_diagnostics = -math.inf
        self.controller.reset()
        self.base.reset()
        self._make_topics()
        self.add_on_set_parameters_callback(lambda params: messages.refuse_or_apply(self, params, self._apply_parameter))
        if p["trigger"] == "timer":
            self.timer = self.create_timer(self.period, self.step)
        self.create_timer(1.0, self.publish_markers)
        self._other_publishers: dict[str, set] = {}  # command topic -> the other publishers warned about
        self.create_timer(1.0, self.check_command_publishers)

    def _default_timeout(self) -> float:
        """Five control periods, and at least DEFAULT_TIMEOUT: at 50 Hz five periods are 0.1 s,
        which a loaded 2-core machine's scheduling exceeds several times a minute (each a zero
        command in mid-motion); the cost of the floor is a dead driver noticed 0.25 s late."""
        return max(5.0 * self.period, messages.DEFAULT_TIMEOUT)

    def _apply_parameter(self, name: str, value) -> None:
        """A change through the parameter service (messages.RUNTIME_PARAMETERS), already checked;
        diagnostics_rate is read from self.params each cycle."""
        if name == "timeout":
            self.timeout = value if value > 0 else self._default_timeout()

    # -- topics -------------------------------------------------------------------
    def _make_topics(self):
        p, msgs = self.params, messages.types()
        qos = 10
        self._joint_state_type = msgs.JointState
        # raw: the bytes, read in place on the usual path (Measurements.joint_state_cdr)
        self.create_subscription(msgs.JointState, p["joint_states_topic"], self._on_joint_state, qos, raw=True)
        if self.n_base:
            self.create_subscription(msgs.Odometry, p["odom_topic"], self._on_odometry, qos)
            if self.thrusters:
                self.base_pub = self.create_publisher(msgs.Float64MultiArray, p["thrusters_topic"], qos)
            elif p["cmd_vel_stamped"]:
                self.base_pub = self.create_publisher(msgs.TwistStamped, p["cmd_vel_topic"], qos)
            else:
                self.base_pub = self.create_publisher(msgs.Twist, p["cmd_vel_topic"], qos)
        self.joint_pub = self.create_publisher(msgs.Float64MultiArray, p["joint_command_topic"], qos)
        # the update and the commands of every cycle in one C++ call, the commands serialized in
        # place (no message built per cycle); a TwistStamped (its header) goes through rclpy's
        # conversion
        kind = "none" if not self.n_base else ("actuators" if self.thrusters else "twist")
        plant = None if not self.n_base else (loop_plant(self.base) if self.thrusters else self._plant)
        self._cycle = CommandCycle(self.controller, plant, kind, [int(j) for j in self.joints], self._to_topic)
        self._twist_msg = msgs.TwistStamped() if p["cmd_vel_stamped"] else msgs.Twist()
        self._stamped_twist = bool(p["cmd_vel_stamped"]) and not self.thrusters
        self.diag_pub = self.create_publisher(msgs.DiagnosticArray, p["diagnostics_topic"], qos)
        self.marker_pub = self.create_publisher(msgs.MarkerArray, p["markers_topic"], qos)
        from kinstack.tasks import Altitude

        self.altitude_tasks = [t for t in self.controller.tasks if isinstance(t, Altitude)]
        if self.altitude_tasks:
            self.create_subscription(msgs.Range, p["altitude_topic"], self._on_altitude, qos)
        if self.scenario.goal_task is not None:
            self.create_subscription(msgs.PoseStamped, p["goal_pose_topic"], self._on_goal_pose, qos)
            self.create_subscription(msgs.PointStamped, p["goal_point_topic"], self._on_goal_point, qos)

    def now(self) -> float:
        return time.monotonic()

    def _on_joint_state(self, data: bytes, info):
        self._arrival = self.now()  # (the latency is counted from here: what the node controls)
        self.meas.joint_state_cdr(data, self.received_at(info, self._arrival), self._joint_state_type)
        if self.params["trigger"] == "joint_states":
            self.step()

    def _on_odometry(self, msg, info):
        self.meas.odometry(msg, self.received_at(info, self.now()), self.params["world_frame"], self.params["base_frame"])

    def received_at(self, info, taken: float) -> float:
        """When the middleware received a message, on the node's clock (:meth:`now`, seconds).

        A measurement's age is counted from its reception, not from when the executor took it:
        an executor starved of CPU takes queued messages late, and a joint state queued before
        the robot's drivers died would otherwise look fresh for as long as the queue lasts. The
        reception time is the middleware's ``received_timestamp`` (system clock, this machine's,
        so no clock skew between hosts enters); where the middleware gives none (0), the time
        it was taken (``taken``, on the node's clock)."""
        ns = info.get("received_timestamp", 0) if info else 0
        if not ns:
            return taken
        return taken - max(0.0, time.time() - ns * 1e-9)  # (a reception is never later than its take)

    def _on_altitude(self, msg):
        """An altimeter reading: each altitude task's seabed plane moves (at the next update)
        so that its point is that high above it; a reading outside the sensor's range is
        ignored, with a log line."""
        r = float(msg.range)
        if not (math.isfinite(r) and msg.min_range <= r <= msg.max_range):
            self.get_logger().warning(f"altitude {r} m on {self.params['altitude_topic']} ignored (outside the "
                                      f"sensor's range [{msg.min_range}, {msg.max_range}] m)", throttle_duration_sec=1.0)
            return
        for t in self.altitude_tasks:
            t.set_measured_altitude(r)

    def _on_goal_pose(self, msg):
        p, o = msg.pose.position, msg.pose.orientation
        from kinstack.ros2.frames import rotation_from_quaternion

        topic = self.params["goal_pose_topic"]
        try:
            R = rotation_from_quaternion(o.x, o.y, o.z, o.w)
        except Exception as e:
            self.get_logger().error(f"goal on {topic} ignored: {e}")
            return
        world = self._goal_in_world(msg.header.frame_id, [p.x, p.y, p.z], R, topic)
        if world is not None:
            self._set_goal(self.frames.goal_from_topic(*world), topic)

    def _on_goal_point(self, msg):
        p = msg.point
        topic = self.params["goal_point_topic"]
        world = self._goal_in_world(msg.header.frame_id, [p.x, p.y, p.z], None, topic)
        if world is not None:
            self._set_goal(self.frames.goal_from_topic(world[0]), topic)

    def _goal_in_world(self, frame_id: str, p, R, topic: str):
        """A goal's point (and rotation) in the world frame of the topics: as it is when its
        header names ``world_frame`` (or no frame), through the measured base pose when it names
        ``base_frame``; None, with a log line, for any other frame (it cannot be placed)."""
        world, base = self.params["world_frame"], self.params["base_frame"]
        if frame_id in ("", world):
            return np.asarray(p, float), R
        if frame_id != base:
            self.get_logger().error(f"goal on {topic} ignored: its frame {frame_id!r} is neither the world frame "
                                    f"{world!r} nor the base frame {base!r}")
            return None
        if not np.isfinite(self.meas.eta).all():
            self.get_logger().error(f"goal on {topic} in {base!r} ignored: no base pose measured yet")
            return None
        pos, R_base = self.frames.base_pose_to_topic(self.meas.eta)
        return pos + R_base @ np.asarray(p, float), (None if R is None else R_base @ R)

    def _set_goal(self, goal, topic: str):
        g = np.asarray(goal, dtype=float)
        if not np.isfinite(g).all():
            self.get_logger().error(f"goal on {topic} ignored: it is not finite")
            return
        self.goals = goal_switch(self.scenario.goal_task, [g], self.scenario.tolerance)  # replaces the sequence
        self.get_logger().info(f"new goal from {topic}: {np.round(g[:3, 3] if g.shape == (4, 4) else g, 4).tolist()}")

    # -- the control step -----------------------------------------------------------
    def step(self):
        """One control step: measurements checked, update, commands (or zero) published."""
        now = self.now()
        m = self.meas
        fault = m.fault(now, self.timeout, self.params["joint_states_topic"], self.params["odom_topic"])
        if fault is None:
            try:
                if not self._cycle.step(m.eta, m.q):
                    fault = Fault("command_not_finite", "the controller's command is not finite")
            except Exception as e:  # the node stays up; the command is zero until the fault clears
                fault = Fault("controller_raised", f"the controller raised {type(e).__name__}: {e}")
        if fault is not None:
            self._cycle.zero()
        self.publish_commands()
        if math.isfinite(self._arrival):  # the commands are out: what follows is bookkeeping
            self.latencies.append(self.now() - self._arrival)
            self._arrival = math.nan
        if fault is None:
            goal = self.goals.index
            self.goals.advance(self.goals.error, self.period)
            if self.record:
                self.recorder.record(now - self._t0, m.eta, m.q, self._cycle.zeta, self._actuators(m.eta), goal)
        else:
            self.recorder.faults.append((now - self._t0, fault))
            self.faults += 1
        self._report(fault, now)
        self.started = self.started or fault is None
        self.cycles += 1

    def publish_commands(self):
        """Publishes the cycle's commands: the joint rates, and the base's part (the body twist
        zeta asks for, or the thrusts of the base model's allocation)."""
        c = self._cycle
        self.joint_pub.publish(c.joint_command)
        if self.n_base:
            if self._stamped_twist:
                t = c.base_values
                self.base_pub.publish(messages.twist(self, t[:3], t[3:]))
            else:
                self.base_pub.publish(c.base_command)

    def _actuators(self, eta) -> np.ndarray:
        """The base model's actuator commands of the last step (the log's series)."""
        if not self.n_base:
            return np.zeros(0)
        if self.thrusters:
            return self._cycle.base_values
        return self.base.command(self._cycle.zeta[: self.n_base], eta)

    def publish_zero(self):
        self._cycle.zero()
        self.publish_commands()

    # -- diagnostics, log lines, markers ------------------------------------------
    def _report(self, fault, now):
        """The fault's log line at once and then at most once a second per kind (a stream of
        bad messages between good ones must not flood the log), the diagnostic on each change
        of kind and at ``diagnostics_rate``."""
        changed = (fault and fault.kind) != (self.fault and self.fault.kind)
        line = "error" if fault is not None else ("resumed" if changed and self.fault is not None else None)
        if line is not None:
            key = fault.kind if fault is not None else line
            if now - self._last_log.get(key, -math.inf) >= 1.0:
                if fault is not None:
                    self.get_logger().error(f"zero command: {fault}")
                else:
                    self.get_logger().info("measurements good: control resumed" if self.started else "control started")
                self._last_log[key] = now
        self.fault = fault
        if changed or now - self._last_diagnostics >= 1.0 / self.params["diagnostics_rate"]:
            self.diag_pub.publish(messages.diagnostics(self, fault))
            self._last_diagnostics = now

    def check_command_publishers(self) -> list[str]:
        """A WARN line for each publisher other than this node on a command topic (a second
        controller, a teleop node: two sources command the same robot, each cycle overriding the
        other); once per publisher. Returns the warnings of this check."""
        p, said = self.params, []
        topics = [p["joint_command_topic"]] + ([p["thrusters_topic"] if self.thrusters else p["cmd_vel_topic"]]
                                              if self.n_base else [])
        me = (self.get_namespace().rstrip("/") + "/" + self.get_name()).lstrip("/")
        for topic in topics:
            others = {f"{i.node_namespace.rstrip('/')}/{i.node_name}".lstrip("/")
                      for i in self.get_publishers_info_by_topic(topic)} - {me}
            new = others - self._other_publishers.setdefault(topic, set())
            if new:
                said.append(f"another node also publishes on {topic}: {', '.join(sorted(new))} (two sources command "
                            "the same robot)")
                self.get_logger().warning(said[-1])
                self._other_publishers[topic] |= new
        return said

    def publish_markers(self):
        self.marker_pub.publish(messages.markers(self))

    def stop(self):
        """The zero command, before the node goes (on shutdown, SIGINT), and up to half a second
        for every matched subscriber (the robot's drivers) to acknowledge it: a process that exits
        right after publishing may take the last sample with it (a soak run on a loaded machine
        saw the robot's side miss the final zero)."""
        self.publish_zero()
        self.diag_pub.publish(messages.diagnostics(self, "the node is shutting down", level="WARN"))
        from rclpy.duration import Duration

        for pub in (self.joint_pub, getattr(self, "base_pub", None)):
            if pub is not None and not pub.wait_for_all_acked(Duration(seconds=0.5)):
                self.get_logger().warning(f"the zero command on {pub.topic_name} was not acknowledged within 0.5 s")

    def log(self):
        """The run as a :class:`kinstack.sim.Log` (the control steps that ran the update)."""
        log = self.recorder.log(self.scenario.goals)
        log.z_down = self.scenario.z_down
        return log
