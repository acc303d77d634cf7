"""The hierarchical QP through Python against DAQP's hierarchical mode on the same rows, same run.

Problems: "uvms" (scenarios/uvms_intervention.toml's stack, 13 tasks, 10 DOF) and "mobile10" (the
7-DOF arm of urdf/arm7.urdf on a planar base: 7 joint limits, a sphere obstacle, a pose task;
bench_python.py's problem (2)), both with solver="hqp" and max_velocity = 0.3. A closed loop of
STEPS cycles (the command integrated kinematically, dt = 0.01 s) from the problem's initial state
gives the states and rows; then, three times over, each timed alone and in separate passes (so that
neither evicts the other's caches):
  - kinstack: TaskPriority.update(eta, q) through Python, the whole cycle (kinematics, every task's
    rows, the active-set solve, warm-started from the previous cycle as in a control loop);
  - DAQP: daqp.solve on that cycle's rows (bounds, one break point per task, I zeta = 0 last),
    its Python call (the rows already built) and its own C-level time (info: setup + solve).
Prints and writes (--out) medians and p99 [us] and the ratio of DAQP's Python call to kinstack's
whole cycle.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_hqp.py --out benchmarks/hqp_results.json
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
STEPS = 1500
VMAX = 0.3


def uvms():
    from kinstack.scenario import load

    sc = load(ROOT / "scenarios" / "uvms_intervention.toml", {"controller.solver": "hqp", "controller.max_velocity": VMAX})
    return sc.robot, sc.tasks, sc.controller, sc.eta0, sc.q0


def mobile10():
    import kinstack
    from kinstack import tasks as T
    from bench_python import ETA, GOAL, OBSTACLE, Q

    robot = kinstack.Robot.from_urdf(str(ROOT / "urdf" / "arm7.urdf"), "tcp", base="planar")
    c, r, a, d, rate = OBSTACLE
    stack = [T.JointLimit(j, 0.1, 0.2) for j in range(7)] + [T.Obstacle(c, r, a, d, rate=rate), T.Pose(GOAL, 1.0)]
    return robot, stack, kinstack.TaskPriority(robot, stack, solver="hqp", max_velocity=VMAX), ETA.copy(), Q.copy()


def rows(stack, dof):
    """The cycle's hierarchy as DAQP takes it: A, upper, lower, break points."""
    A, hi, lo, breaks = [np.eye(dof)], [np.full(dof, VMAX)], [np.full(dof, -VMAX)], [dof]
    for t in stack:
        if t.kind == "set":
            C, l, u = t.inequality_jacobian, t.inequality_lower, t.inequality_upper
        else:
            C, l, u = t.jacobian, t.desired_velocity, t.desired_velocity
        A.append(C)
        lo.append(np.maximum(l, -1e30))
        hi.append(np.minimum(u, 1e30))
        breaks.append(breaks[-1] + len(l))
    A.append(np.eye(dof))
    lo.append(np.zeros(dof))
    hi.append(np.zeros(dof))
    breaks.append(breaks[-1] + dof)
    A = np.ascontiguousarray(np.vstack(A))
    return A, np.concatenate(hi), np.concatenate(lo), np.array(breaks, dtype=np.int32)


def run(name, problem):
    import daqp

    # Pass 1: the closed loop, its states and each cycle's rows.
    robot, stack, ctrl, eta, q = problem()
    states, hierarchy = [], []
    for _ in range(STEPS):
        states.append((eta.copy(), q.copy()))
        zeta = ctrl.update(eta, q)
        hierarchy.append(rows(stack, robot.dof))
        eta, q = robot.integrate(eta, q, zeta, 0.01)
    # Pass 2: kinstack's cycles on those states, in order (the warm start as in the loop), each
    # timed alone; pass 3: DAQP on the same rows. Apart, so that neither evicts the other's caches.
    clock = time.perf_counter_ns
    ours, theirs, theirs_c, iterations = [], [], [], []
    for _ in range(3):
        robot, stack, ctrl, _, _ = problem()
        for eta, q in states:
            t0 = clock()
            ctrl.update(eta, q)
            ours.append((clock() - t0) / 1000.0)
            iterations.append(ctrl.solver_iterations)
        for A, hi, lo, bp in hierarchy:
            sense = np.zeros(len(hi), dtype=np.int32)
            t0 = clock()
            _, _, flag, info = daqp.solve(None, None, A, hi, lo, sense, bp)
            theirs.append((clock() - t0) / 1000.0)
            theirs_c.append((info["solve_time"] + info["setup_time"]) * 1e6)
            assert flag > 0, f"DAQP exit flag {flag}"
    stats = lambda v: {"median_us": float(np.median(v)), "p99_us": float(np.percentile(v, 99))}
    result = {
        "kinstack_cycle_python": stats(ours),
        "daqp_solve_python": stats(theirs),
        "daqp_solve_c": stats(theirs_c),
        "rows": int(len(hi)),
        "levels": int(len(bp)),
        "dof": int(robot.dof),
        "iterations_per_cycle": float(np.mean(iterations)),
        "ratio_daqp_python_to_kinstack_cycle": float(np.median(theirs) / np.median(ours)),
    }
    print(f"{name:9s} kinstack cycle (Python) median {result['kinstack_cycle_python']['median_us']:6.2f} us "
          f"p99 {result['kinstack_cycle_python']['p99_us']:6.2f} | daqp.solve (Python) median "
          f"{result['daqp_solve_python']['median_us']:6.2f} us, C {result['daqp_solve_c']['median_us']:6.2f} us | "
          f"ratio {result['ratio_daqp_python_to_kinstack_cycle']:.2f}x | {result['rows']} rows, {result['levels']} levels, "
          f"{result['iterations_per_cycle']:.2f} iterations/cycle")
    return result


def main(argv=None):
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path)
    args = parser.parse_args(argv)
    import daqp  # noqa: F401  (fail early: the baseline is required)

    import datetime
    import os
    from importlib.metadata import version

    from bench_batch import cpu_model

    results = {"date": datetime.date.today().isoformat(), "cpu": cpu_model(), "cores": os.cpu_count(),
               "command": "OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_hqp.py", "daqp": version("daqp"),
               "steps": STEPS, "max_velocity": VMAX, "uvms": run("uvms", uvms), "mobile10": run("mobile10", mobile10)}
    if args.out:
        args.out.write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
