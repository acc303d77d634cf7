"""kinstack on a ROS 2 robot: the controller as a node, a simulated robot, ROS 2 bags.

``kinstack ros2 SCENARIO`` runs the scenario's controller as a ROS 2 node
(:mod:`kinstack.ros2.controller_node`), ``kinstack ros2-sim SCENARIO`` a robot that obeys it
(:mod:`kinstack.ros2.sim_node`), ``kinstack export RUN --format rosbag2`` a run as a bag
(:mod:`kinstack.ros2.bag`). The nodes need ROS 2 Jazzy's rclpy and message packages, installed
as wheels by ``pip install 'kinstack[ros2]'``; the bag needs only ``rosbags``
(``kinstack[rosbag]``). The core never imports this package.

The controller node's topics (every name a parameter; defaults after REP 103/105 and
ros2_control's forward command controller):

- in: ``/joint_states`` (``sensor_msgs/JointState``, by name, any order), ``/odom``
  (``nav_msgs/Odometry``, the base pose), ``/goal_pose`` and ``/goal_point``
  (``geometry_msgs/PoseStamped``, ``PointStamped``: replace the goals), ``/altitude``
  (``sensor_msgs/Range``, for the altitude tasks);
- out: ``/cmd_vel`` (``geometry_msgs/Twist`` or ``TwistStamped``, the body twist) or, for a
  thruster base, ``/thruster_setpoints`` (``std_msgs/Float64MultiArray``, thrusts [N]);
  ``/forward_velocity_controller/commands`` (``std_msgs/Float64MultiArray``, the joint rates in
  the order of the ``joints`` parameter); ``/diagnostics`` (``diagnostic_msgs/DiagnosticArray``:
  the controller's status and one per task); ``/kinstack/markers``
  (``visualization_msgs/MarkerArray``: obstacles and goal).

Frames: :mod:`kinstack.ros2.frames` (the NED scenarios' conversion to ENU/FLU).
"""

from __future__ import annotations

import os
from pathlib import Path

from kinstack._core import InvalidArgumentError

# A Fast DDS profile that keeps every DDS socket on the loopback interface (and shared memory):
# what the tests and CI use, and a bench setup that must not reach the network.
LOOPBACK_PROFILE = Path(__file__).with_name("loopback_profile.xml")


def require():
    """Imports rclpy, or an InvalidArgumentError that says what to install."""
    from kinstack.extras import require as require_extra

    for module in ("rclpy", "diagnostic_msgs.msg", "nav_msgs.msg", "visualization_msgs.msg"):
        require_extra(module, "a ROS 2 node (ROS 2 Jazzy's rclpy and messages)", "ros2")


def loopback_environment(domain_id: int) -> dict:
    """Environment variables that keep ROS 2 traffic on this machine: the discovery range
    LOCALHOST, a domain of its own and the loopback profile (the caller's own profile kept)."""
    env = {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "ROS_DOMAIN_ID": str(int(domain_id)),
           "RMW_IMPLEMENTATION": "rmw_fastrtps_cpp"}
    if "FASTRTPS_DEFAULT_PROFILES_FILE" not in os.environ:
        env["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(LOOPBACK_PROFILE)
    return env


def steady() -> None:
    """Moves every object made so far (modules, the scenario, the nodes) out of the garbage
    collector's reach (``gc.freeze``): a full collection over them would otherwise pause the
    control loop for milliseconds now and then."""
    import gc

    gc.collect()
    gc.freeze()


_STOP = []  # set by request_stop(): the spin loop ends at its next turn


def request_stop(*_):
    """Ends :func:`spin` at its next turn (within 50 ms): what SIGINT and SIGTERM do. A flag,
    not an exception: an exception raised from a signal handler can land inside rclpy's C++
    conversion of a message, which turns it into another error."""
    _STOP.append(True)


def realtime(priority: int) -> None:
    """This thread under SCHED_FIFO at ``priority`` (1..99; 0 leaves the default policy): no
    ordinary process preempts the control step, such as the one its own publication wakes."""
    if priority <= 0:
        return
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    except (PermissionError, OSError) as e:
        raise InvalidArgumentError(f"parameter 'realtime_priority': SCHED_FIFO at {priority} was refused ({e}); it needs "
                                   "CAP_SYS_NICE or an rtprio limit (ulimit -r), or realtime_priority:=0") from None


def check_executor(spin_mode: str, realtime_priority: int) -> None:
    """Refuses busy polling under a real-time priority (the parameters ``spin`` and
    ``realtime_priority``): the kernel throttles a real-time thread that never sleeps (50 ms in
    every second by default, sched_rt_runtime_us), which stalls the loop."""
    if spin_mode == "busy" and realtime_priority > 0:
        raise InvalidArgumentError("parameters 'spin' and 'realtime_priority': spin:=busy with a real-time priority "
                                   "would have the kernel throttle a thread that never sleeps (sched_rt_runtime_us); "
                                   "choose one")


def spin(nodes, duration: float | None = None, on_stop=None, busy: bool = False, realtime_priority: int = 0) -> None:
    """Spins ``nodes`` in one executor until SIGINT (or ``duration`` [s] of wall time), then calls
    each node's ``stop()`` (the controller's zero command) and shuts rclpy down. ``busy``: the
    executor polls without sleeping (the process stays on its core, caches hot: a whole core);
    ``realtime_priority``: :func:`realtime` (not with ``busy``: the kernel throttles a
    real-time thread that never sleeps, 50 ms in every second by default)."""
    import time

    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

    check_executor("busy" if busy else "blocking", realtime_priority)
    ex = SingleThreadedExecutor()
    for n in nodes:
        ex.add_node(n)
    realtime(realtime_priority)
    steady()
    end = None if duration is None else time.monotonic() + duration
    timeout = 0.0 if busy else 0.05
    _STOP.clear()
    try:
        while rclpy.ok() and not _STOP and (end is None or time.monotonic() < end):
            ex.spin_once(timeout_sec=timeout)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        for n in nodes:
            stop = getattr(n, "stop", None)
            if stop is not None and rclpy.ok():
                stop()
        if on_stop is not None:
            on_stop()
        for n in nodes:
            n.destroy_node()
        ex.shutdown()
        if rclpy.ok():
            rclpy.shutdown()
