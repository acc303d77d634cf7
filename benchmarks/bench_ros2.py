"""The controller node on ROS 2, timed (the flagship's controller; a driver process publishes
its joint states and odometry over DDS, loopback and shared memory):

1. latency: with ``trigger = "joint_states"``, from a joint state's arrival in the node (its
   callback's start) to the commands' publication (after the last publish), and the driver's
   round trip (its publication to its receipt of the joint command: two DDS hops more), over
   at least 10,000 cycles at 250 Hz; next to the controller's own update (``TaskPriority.update``
   on the same states, in the same process);
2. rates held: with ``trigger = "timer"`` at 250, 500 and 1000 Hz over 10,000 cycles each, the
   cycles whose start came a whole period or more late (a missed period), and the worst interval;
   next to the machine's own: a bare Python loop that sleeps to each period of 250 Hz, no ROS, and
   a C loop that sleeps to each period's absolute start, locked in memory, as an ordinary process
   and under SCHED_FIFO (the missed periods no process on the machine avoids).

Writes benchmarks/ros2_results.json and prints the figures:

    ip netns add NS && ip netns exec NS ip link set lo up   # loopback only (benchmarks/run.sh does this)
    OPENBLAS_NUM_THREADS=1 ip netns exec NS .venv/bin/python benchmarks/bench_ros2.py
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def driver(rate: float, seconds: float, out: str) -> None:
    """Publishes the flagship's initial state at ``rate`` and records the joint commands' round trip."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node

    from kinstack import scenario as S
    from kinstack.ros2 import messages as M
    from kinstack.ros2.frames import TopicFrames, quaternion_xyzw

    rclpy.init()
    T = M.types()
    sc = S.load("flagship")
    node = Node("kinstack_bench_driver")
    js_pub = node.create_publisher(T.JointState, "/joint_states", 10)
    od_pub = node.create_publisher(T.Odometry, "/odom", 10)
    sent, trips = {}, []

    def on_command(msg):
        t = time.perf_counter()
        if sent:
            trips.append(t - sent.pop(max(sent)))
            sent.clear()

    node.create_subscription(T.Float64MultiArray, "/forward_velocity_controller/commands", on_command, 10)
    p, R = TopicFrames(True).base_pose_to_topic(sc.eta0)
    od = T.Odometry()
    od.pose.pose.position.x, od.pose.pose.position.y, od.pose.pose.position.z = (float(x) for x in p)
    o = od.pose.pose.orientation
    o.x, o.y, o.z, o.w = (float(x) for x in quaternion_xyzw(R))
    js = T.JointState()
    js.name = list(sc.robot.joint_names)
    k = [0]

    def tick():
        od_pub.publish(od)
        js.position = [float(x) + 1e-4 * np.sin(0.01 * k[0]) for x in sc.q0]  # the state moves a little
        sent[k[0]] = time.perf_counter()
        js_pub.publish(js)
        k[0] += 1

    node.create_timer(1.0 / rate, tick)
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    from kinstack.ros2 import steady

    steady()
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        ex.spin_once(timeout_sec=0.01)
    Path(out).write_text(json.dumps({"round_trip_s": trips, "published": k[0]}))


def _stats(xs) -> dict:
    a = np.asarray(xs) * 1e3
    return {"median_ms": float(np.median(a)), "p99_ms": float(np.percentile(a, 99)), "max_ms": float(a.max()), "n": len(a)}


# How the node's executor waits (the parameters spin and realtime_priority): the default, a
# real-time thread (SCHED_FIFO, which the driver's wake-up cannot preempt), and busy polling.
MODES = {"blocking": ("blocking", 0), "blocking, SCHED_FIFO 50": ("blocking", 50), "busy": ("busy", 0)}


def _controller(trigger: str, rate: float, seconds: float, drive_rate: float, mode: str = "blocking"):
    """Runs the controller node against a driver process; returns the node and the driver's data."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from kinstack import scenario as S
    from kinstack.ros2.controller_node import ControllerNode

    out = Path(os.environ.get("TMPDIR", "/tmp")) / f"kinstack_bench_driver_{os.getpid()}.json"
    drv = subprocess.Popen([sys.executable, __file__, "--driver", str(drive_rate), str(seconds + 3.0), str(out)])
    rclpy.init()
    spin, priority = MODES[mode]
    node = ControllerNode(S.load("flagship"), parameter_overrides=[
        rclpy.parameter.Parameter("trigger", value=trigger), rclpy.parameter.Parameter("rate", value=float(rate)),
        rclpy.parameter.Parameter("diagnostics_rate", value=1.0), rclpy.parameter.Parameter("spin", value=spin),
        rclpy.parameter.Parameter("realtime_priority", value=priority)])
    starts = []
    step = node.step

    def timed():
        starts.append(time.perf_counter())
        step()

    node.step = timed
    if trigger == "timer":
        node.destroy_timer(node.timer)
        node.timer = node.create_timer(1.0 / rate, timed)
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    from kinstack.ros2 import realtime, steady

    realtime(priority)  # as kinstack.ros2.spin does
    steady()
    time.sleep(1.5)  # the driver's start
    node.latencies.clear()
    starts.clear()
    end = time.monotonic() + seconds
    timeout = 0.0 if spin == "busy" else 0.05
    while time.monotonic() < end:
        ex.spin_once(timeout_sec=timeout)
    node.destroy_node()
    if priority:
        os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
    rclpy.shutdown()
    drv.wait()
    data = json.loads(out.read_text())
    out.unlink()
    return node, starts, data


def latency(cycles: int, mode: str) -> dict:
    rate = 250.0
    node, starts, data = _controller("joint_states", rate, cycles / rate + 1.0, rate, mode)
    good = len(starts) - node.faults
    from kinstack import scenario as S

    sc = S.load("flagship")
    c, eta, q = sc.controller, sc.eta0, np.array(sc.q0, float)
    c.update(eta, q)
    ts = []
    for _ in range(5000):
        t0 = time.perf_counter()
        c.update(eta, q)
        ts.append(time.perf_counter() - t0)
    return {"rate_hz": rate, "cycles": len(starts), "zero_command_cycles": node.faults, "good_cycles": good,
            "arrival_to_publication": _stats(node.latencies), "driver_round_trip": _stats(data["round_trip_s"]),
            "controller_update": _stats(ts)}


def bare_loop(rate: float, cycles: int) -> dict:
    """The machine's own jitter: a Python loop that sleeps to each period's start, no ROS."""
    period, starts = 1.0 / rate, []
    nxt = time.perf_counter()
    for _ in range(cycles):
        nxt += period
        wait = nxt - time.perf_counter()
        if wait > 0:
            time.sleep(wait)
        starts.append(time.perf_counter())
    gaps = np.diff(starts)
    return {"rate_hz": rate, "cycles": cycles, "missed_periods": int(np.count_nonzero(gaps >= 2.0 * period)),
            "worst_interval_ms": float(gaps.max() * 1e3), "p99_interval_ms": float(np.percentile(gaps, 99) * 1e3)}


# The machine's own jitter without Python: a C loop that sleeps to each period's absolute start
# (clock_nanosleep, TIMER_ABSTIME), locked in memory; run as is and under SCHED_FIFO.
MACHINE_LOOP_C = r"""
#include <stdio.h>
#include <stdlib.h>
#include <sys/mman.h>
#include <time.h>
int main(int argc, char** argv) {
  const int n = atoi(argv[1]);
  const double period = 1.0 / atof(argv[2]);
  double* t = malloc(sizeof(double) * (size_t)n);
  mlockall(MCL_CURRENT | MCL_FUTURE);
  struct timespec next, now;
  clock_gettime(CLOCK_MONOTONIC, &next);
  for (int k = 0; k < n; ++k) {
    next.tv_nsec += (long)(period * 1e9);
    if (next.tv_nsec >= 1000000000L) { next.tv_nsec -= 1000000000L; next.tv_sec += 1; }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL);
    clock_gettime(CLOCK_MONOTONIC, &now);
    t[k] = (double)now.tv_sec + 1e-9 * (double)now.tv_nsec;
  }
  for (int k = 0; k < n; ++k) printf("%.9f\n", t[k]);
  return 0;
}
"""


def machine_loop(rate: float, cycles: int) -> list[dict]:
    """MACHINE_LOOP_C at ``rate``, as an ordinary process and under SCHED_FIFO 50 (chrt): the
    missed periods that no process on this machine avoids."""
    import shutil
    import tempfile

    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        return []
    rows = []
    with tempfile.TemporaryDirectory() as d:
        src, exe = Path(d) / "loop.c", Path(d) / "loop"
        src.write_text(MACHINE_LOOP_C)
        subprocess.run([cc, "-O2", "-o", str(exe), str(src)], check=True)
        for label, prefix in (("C loop", []), ("C loop, SCHED_FIFO 50", ["chrt", "-f", "50"])):
            out = subprocess.run(prefix + [str(exe), str(cycles), str(rate)], capture_output=True, text=True)
            if out.returncode != 0:
                continue
            gaps = np.diff(np.array(out.stdout.split(), dtype=float))
            period = 1.0 / rate
            rows.append({"loop": label, "rate_hz": rate, "cycles": cycles,
                         "missed_periods": int(np.count_nonzero(gaps >= 2.0 * period)),
                         "worst_interval_ms": float(gaps.max() * 1e3), "p99_interval_ms": float(np.percentile(gaps, 99) * 1e3)})
            print(f"  {label} sleeping to {rate:.0f} Hz (no Python, no ROS): {rows[-1]['missed_periods']} missed periods "
                  f"in {cycles}, worst interval {rows[-1]['worst_interval_ms']:.2f} ms", flush=True)
    return rows


def rates(cycles: int, mode: str) -> list[dict]:
    rows = []
    for rate in (250.0, 500.0, 1000.0):
        node, starts, _ = _controller("timer", rate, cycles / rate + 0.5, rate, mode)
        gaps = np.diff(starts)
        period = 1.0 / rate
        missed = int(np.count_nonzero(gaps >= 2.0 * period))
        rows.append({"mode": mode, "rate_hz": rate, "cycles": len(starts), "missed_periods": missed,
                     "late_cycles_over_half_a_period": int(np.count_nonzero(gaps > 1.5 * period)),
                     "worst_interval_ms": float(gaps.max() * 1e3), "p99_interval_ms": float(np.percentile(gaps, 99) * 1e3),
                     "zero_command_cycles": node.faults})
        print(f"  {mode}: timer at {rate:.0f} Hz: {len(starts)} cycles, {missed} missed periods, worst interval "
              f"{gaps.max() * 1e3:.2f} ms", flush=True)
    return rows


def main() -> None:
    if len(sys.argv) > 1 and sys.argv[1] == "--driver":
        driver(float(sys.argv[2]), float(sys.argv[3]), sys.argv[4])
        return
    ap = argparse.ArgumentParser()
    ap.add_argument("--cycles", type=int, default=10_000)
    ap.add_argument("--out", default=str(HERE / "ros2_results.json"))
    args = ap.parse_args()
    from kinstack import ros2

    os.environ.update({k: v for k, v in ros2.loopback_environment(int(os.environ.get("ROS_DOMAIN_ID", "77"))).items()})
    lat, held = {}, []
    for mode in MODES:
        lat[mode] = latency(args.cycles, mode)
        a, r, u = lat[mode]["arrival_to_publication"], lat[mode]["driver_round_trip"], lat[mode]["controller_update"]
        print(f"{mode}: latency over {a['n']} cycles at 250 Hz: arrival to publication median {a['median_ms']:.3f} ms, "
              f"p99 {a['p99_ms']:.3f} ms, max {a['max_ms']:.3f} ms; driver round trip median {r['median_ms']:.3f} ms, "
              f"p99 {r['p99_ms']:.3f} ms; the controller's update alone median {u['median_ms'] * 1e3:.1f} us", flush=True)
        held += rates(args.cycles, mode)
    bare = bare_loop(250.0, args.cycles)
    print(f"  a bare Python loop sleeping to 250 Hz (no ROS): {bare['missed_periods']} missed periods in "
          f"{bare['cycles']}, worst interval {bare['worst_interval_ms']:.2f} ms", flush=True)
    machine = machine_loop(250.0, args.cycles)
    sys.path.insert(0, str(HERE))
    from report import cpu_model

    result = {"command": "OPENBLAS_NUM_THREADS=1 ip netns exec NS .venv/bin/python benchmarks/bench_ros2.py", "date": time.strftime("%Y-%m-%d"),
              "machine": f"{cpu_model()}, {os.cpu_count()} cores",
              "latency": lat, "rates": held, "bare_loop": bare, "machine_loop": machine,
              "highest_rate_held_hz": {m: max([h["rate_hz"] for h in held if h["mode"] == m and h["missed_periods"] == 0],
                                              default=None) for m in MODES}}
    Path(args.out).write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
