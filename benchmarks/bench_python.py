"""One control cycle through the Python bindings, and the peers on problem (2), same run.

Problem (2), "mobile10": the 7-DOF arm of urdf/arm7.urdf on a planar base (10 DOF), a pose task
on the tcp, joint limits on the seven arm joints and, for kinstack and the numpy recursion, one
sphere obstacle (active). Pink and PlaCo get the same model (planar base as explicit x, y, yaw
joints) with the pose task and their joint limits (QP bounds); they have no sphere-avoidance
task of this kind, so they solve slightly less. Each "cycle" is what a control loop calls once
per period: state in, velocity command out.

Writes a JSON file of per-cycle statistics in microseconds: `median_us` from loops of `BATCH`
cycles timed as a whole (median over the loops; the clock is read once per loop, so its own
cost, about 70 ns a reading here, is not in the figure), `p99_us` and `per_call_median_us` from
cycles timed one by one (clock cost included). The peers' ratios come from a head-to-head run
that alternates loops of kinstack and of the peer, so that a change in machine load hits both.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
ETA = np.array([0.3, -0.2, 0.0, 0.0, 0.0, 0.4])
Q = np.array([0.1, -0.3, 0.2, -2.0, 0.1, 1.8, 0.7])
GOAL = np.eye(4)
GOAL[:3, :3] = np.diag([1.0, -1.0, -1.0])
GOAL[:3, 3] = [1.2, 0.5, 0.4]
OBSTACLE = (np.array([0.9, 0.2, 0.5]), 0.1, 0.35, 0.45, 0.2)


BATCH = 100


def timed(cycle, n):
    """Per-cycle statistics of `cycle` [us] (see the module docstring)."""
    for _ in range(min(500, n)):
        cycle()
    clock = time.perf_counter_ns
    single = np.empty(n)
    for i in range(n):
        t0 = clock()
        cycle()
        single[i] = clock() - t0
    loops = []
    for _ in range(max(n // BATCH, 20)):
        t0 = clock()
        for _ in range(BATCH):
            cycle()
        loops.append((clock() - t0) / BATCH)
    single /= 1000.0
    return {
        "median_us": float(np.median(loops)) / 1000.0,
        "p99_us": float(np.percentile(single, 99)),
        "per_call_median_us": float(np.median(single)),
        "samples": n,
    }


def head_to_head(ours, theirs, rounds=200):
    """Medians [us] of alternating loops of BATCH cycles of `ours` and `theirs`."""
    clock = time.perf_counter_ns
    a, b = [], []
    for _ in range(rounds):
        for cycle, out in ((ours, a), (theirs, b)):
            t0 = clock()
            for _ in range(BATCH):
                cycle()
            out.append((clock() - t0) / BATCH / 1000.0)
    return float(np.median(a)), float(np.median(b))


def planar_urdf() -> Path:
    """arm7.urdf with the planar base as explicit joints (world -> x -> y -> yaw -> base)."""
    text = (ROOT / "urdf" / "arm7.urdf").read_text()
    extra = """
  <link name="world"/><link name="base_x"/><link name="base_y"/>
  <joint name="base_x_joint" type="prismatic"><parent link="world"/><child link="base_x"/><axis xyz="1 0 0"/>
    <limit lower="-100" upper="100" effort="1" velocity="1"/></joint>
  <joint name="base_y_joint" type="prismatic"><parent link="base_x"/><child link="base_y"/><axis xyz="0 1 0"/>
    <limit lower="-100" upper="100" effort="1" velocity="1"/></joint>
  <joint name="base_yaw_joint" type="revolute"><parent link="base_y"/><child link="base"/><axis xyz="0 0 1"/>
    <limit lower="-100" upper="100" effort="1" velocity="1"/></joint>
</robot>"""
    path = Path(tempfile.mkdtemp()) / "arm7_planar.urdf"
    # PlaCo loads visual meshes even when it ignores collisions: use plain boxes.
    text = re.sub(r'<mesh filename="[^"]*"/>', '<box size="0.1 0.1 0.1"/>', text)
    path.write_text(text.replace("</robot>", extra))
    return path


def mobile10_cycle(peer_tasks=False):
    """kinstack's cycle of problem (2), or of the peers' task set (pose + joint limits)."""
    import kinstack
    from kinstack import tasks as T

    robot = kinstack.Robot.from_urdf(str(ROOT / "urdf" / "arm7.urdf"), "tcp", base="planar")
    stack = [T.JointLimit(j, 0.1, 0.2) for j in range(7)]
    if not peer_tasks:
        c, r, a, d, rate = OBSTACLE
        stack.append(T.Obstacle(c, r, a, d, rate=rate))
    stack.append(T.Pose(GOAL, 1.0))
    ctrl = kinstack.TaskPriority(robot, stack)
    ctrl.update(ETA, Q)
    return ctrl, robot, (lambda: ctrl.update(ETA, Q))


ROUNDS = 3


def bench_kinstack(n):
    """kinstack's cycles, each timed in ROUNDS rounds that alternate between the problems; the
    figures are the medians over the rounds (a burst of load from another tenant of this
    shared machine then moves one round, not the result)."""
    from kinstack import scenario as S

    ctrl, robot, cycle = mobile10_cycle()
    sc = S.load(ROOT / "scenarios" / "flagship.toml")
    eta, q = sc.eta0, sc.q0
    uvms = S.load(ROOT / "scenarios" / "uvms_intervention.toml")
    cycles = {
        "mobile10": cycle,
        "mobile10_peer_tasks": mobile10_cycle(peer_tasks=True)[2],
        "flagship": lambda: sc.controller.update(eta, q),
        "uvms": lambda: uvms.controller.update(uvms.eta0, uvms.q0),
        "kinematics_only": lambda: robot.jacobian(ETA, Q),
    }
    rounds = {name: [] for name in cycles}
    for _ in range(ROUNDS):
        for name, c in cycles.items():
            rounds[name].append(timed(c, n // ROUNDS))
    result = {name: {key: float(np.median([r[key] for r in rs])) for key in ("median_us", "p99_us", "per_call_median_us")}
              | {"samples": sum(r["samples"] for r in rs), "rounds": ROUNDS}
              for name, rs in rounds.items()}
    result["mobile10_active_tasks"] = int(np.count_nonzero(ctrl.activations))
    result["uvms_active_tasks"] = int(np.count_nonzero(uvms.controller.activations))
    return result


def pin_setup():
    import pinocchio as pin

    model = pin.buildModelFromUrdf(str(planar_urdf()))
    data = model.createData()
    q = np.concatenate([[ETA[0], ETA[1], ETA[5]], Q])
    return pin, model, data, q


def numpy_recursion_cycle():
    """The lecture's recursion in numpy, kinematics from Pinocchio."""
    pin, model, data, q = pin_setup()
    frame = model.getFrameId("tcp")
    goal = pin.SE3(GOAL[:3, :3], GOAL[:3, 3])
    lower, upper = model.lowerPositionLimit[3:], model.upperPositionLimit[3:]
    c, r, a, _, rate = OBSTACLE

    def cycle():
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        J = pin.getFrameJacobian(model, data, frame, pin.LOCAL_WORLD_ALIGNED)
        T = data.oMf[frame]
        err = np.concatenate([goal.translation - T.translation, pin.log3(goal.rotation @ T.rotation.T)])
        tasks = []
        qa = q[3:]
        for j in range(7):  # joint limits (inactive here unless near a limit)
            if qa[j] >= upper[j] - 0.1 or qa[j] <= lower[j] + 0.1:
                Jj = np.zeros((1, 10))
                Jj[0, 3 + j] = 1.0
                tasks.append((Jj, np.array([rate]), -1.0 if qa[j] > 0 else 1.0))
        dvec = T.translation - c
        dist = np.linalg.norm(dvec)
        if dist <= a:
            tasks.append((J[:3], rate * dvec / dist, 1.0))
        tasks.append((J, err, 1.0))
        zeta, P = np.zeros(10), np.eye(10)
        for Ji, xi, ai in tasks:
            Jbar = Ji @ P
            pinv = np.linalg.pinv(Jbar, rcond=1e-6)
            zeta = zeta + pinv @ (ai * xi - Ji @ zeta)
            P = P - pinv @ Jbar
        return zeta

    return cycle, {}


def pink_cycle():
    pin, model, data, q = pin_setup()
    import pink
    from pink.tasks import FrameTask

    task = FrameTask("tcp", position_cost=1.0, orientation_cost=1.0)
    task.set_target(pin.SE3(GOAL[:3, :3], GOAL[:3, 3]))

    def cycle():
        configuration = pink.Configuration(model, data, q)
        return pink.solve_ik(configuration, [task], 0.01, solver="daqp")

    return cycle, {"pink": _version("pin-pink"), "daqp": _version("daqp")}


def placo_cycle():
    import placo

    robot = placo.RobotWrapper(str(planar_urdf()), placo.Flags.ignore_collisions)
    for name, v in zip(["base_x_joint", "base_y_joint", "base_yaw_joint"] + [f"joint{i + 1}" for i in range(7)],
                       [ETA[0], ETA[1], ETA[5], *Q]):
        robot.set_joint(name, v)
    solver = placo.KinematicsSolver(robot)
    solver.mask_fbase(True)
    solver.enable_joint_limits(True)
    solver.add_frame_task("tcp", GOAL)
    robot.update_kinematics()

    def cycle():
        robot.update_kinematics()
        return solver.solve(True)  # as in a control loop: solve and integrate

    return cycle, {"placo": _version("placo")}


def _version(dist):
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version(dist)
    except PackageNotFoundError:
        return None


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "benchmarks" / "python_results.json"))
    parser.add_argument("--cycles", type=int, default=20000)
    args = parser.parse_args(argv)
    results = {"python": sys.version.split()[0], "numpy": np.__version__, "kinstack": _version("kinstack")}
    results["kinstack_python"] = bench_kinstack(args.cycles)
    print("kinstack (python):", results["kinstack_python"], flush=True)
    peers = {}
    ours = mobile10_cycle()[2]
    for name, make in (("numpy_recursion", numpy_recursion_cycle), ("pink_daqp", pink_cycle), ("placo", placo_cycle)):
        try:
            cycle, versions = make()
        except ImportError as e:
            peers[name] = {"error": f"not installed ({e}); pip install .[bench]"}
            print(f"{name}: skipped ({e})", flush=True)
            continue
        results.setdefault("versions", {}).update(versions)
        out = timed(cycle, max(2000, args.cycles // 4))
        # Fewer rounds for the slow peers: the head-to-head run stays under a few seconds each.
        runs = [head_to_head(ours, cycle, rounds=200 if out["median_us"] < 20 else 40) for _ in range(ROUNDS)]
        mine, theirs = (float(np.median([r[i] for r in runs])) for i in (0, 1))
        out["head_to_head"] = {"kinstack_us": mine, "peer_us": theirs, "ratio": float(np.median([b / a for a, b in runs])),
                               "rounds": ROUNDS}
        peers[name] = out
        print(f"{name}:", out, flush=True)
    results["peers"] = peers
    results.setdefault("versions", {})["pin"] = _version("pin")
    Path(args.out).write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
