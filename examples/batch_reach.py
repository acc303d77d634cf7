"""4,096 Panda arms reaching random targets in one kinematic rollout: kinstack.Batch.

Every arm has the same stack (joint limits on top, the flange's position, a posture below) and its
own target. An arm whose flange is within 1 cm of its target has reached it and gets a new one; an
arm that has not reached its target in 4 s gives up on it (a failure) and gets a new one too. No
Python runs per arm: targets are drawn from a pool of reachable points computed once, and every
step is three calls on (n, k) arrays (set_targets, update, integrate).

    python examples/batch_reach.py [--robots 4096] [--seconds 10] [--threads N] [--seed 0]

Needs the Panda of example-robot-data (``pip install example-robot-data``). Prints the solves per
second (one solve = one arm's control cycle and integration), the success rate and the largest
joint-limit violation (none: the joint limits hold in every arm).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import kinstack
from kinstack import tasks as T

DT = 0.01  # [s] control period, 100 Hz
REACHED = 0.01  # [m]
TIMEOUT = 4.0  # [s] per target
HOME = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])  # [rad]


def panda() -> kinstack.Robot:
    """The Panda of example-robot-data, fixed base, the chain to its flange (7 joints)."""
    try:
        import cmeel
    except ImportError:
        sys.exit("this example needs the Panda of example-robot-data: pip install example-robot-data")
    urdf = (Path(cmeel.__file__).resolve().parent.parent / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
            / "panda_description" / "urdf" / "panda.urdf")
    if not urdf.exists():
        sys.exit(f"{urdf} is missing: pip install example-robot-data")
    return kinstack.Robot.from_urdf(str(urdf), "panda_link8")


def reachable_points(robot: kinstack.Robot, count: int, rng: np.random.Generator) -> np.ndarray:
    """(count, 3) flange positions [m] of random configurations well inside the joint limits."""
    lo, hi = robot.joint_limits.T
    mid, half = (lo + hi) / 2, (hi - lo) / 2
    q = mid + 0.7 * half * rng.uniform(-1, 1, size=(count, robot.n_joints))
    eta = np.zeros(6)
    return np.array([robot.ee_pose(eta, qi)[:3, 3] for qi in q])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--robots", type=int, default=4096)
    ap.add_argument("--seconds", type=float, default=10.0, help="simulated time [s]")
    ap.add_argument("--threads", type=int, default=None, help="worker threads (default: the machine's cores)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    robot = panda()
    n = args.robots
    stack = ([T.JointLimit(j, 0.05, 0.1) for j in range(robot.n_joints)]
             + [T.Position(np.zeros(3), gain=2.0), T.Posture(HOME, gain=0.2)])
    goal = robot.n_joints  # the stack index of the position task
    batch = kinstack.Batch(robot, stack, n, threads=args.threads, damping=1e-3, max_velocity=2.0)

    pool = reachable_points(robot, 8192, rng)
    targets = pool[rng.integers(len(pool), size=n)]
    eta = np.zeros((n, 6))  # fixed base: the base state stays zero
    q = np.tile(HOME, (n, 1))
    zeta = np.empty((n, robot.dof))
    since = np.zeros(n)  # [s] time on the current target
    reached = failed = 0
    times = []
    lo, hi = robot.joint_limits.T
    violation = 0.0
    limited = np.zeros(n, dtype=bool)  # arms in which a joint limit came into play
    steps = int(round(args.seconds / DT))
    solve_time = 0.0
    for _ in range(steps):
        t0 = time.perf_counter()
        batch.set_targets(goal, targets)
        batch.update(eta, q, out=zeta)
        eta, q = batch.integrate(eta, q, zeta, DT)
        solve_time += time.perf_counter() - t0
        since += DT
        done = np.linalg.norm(batch.errors(goal), axis=1) < REACHED
        late = ~done & (since >= TIMEOUT)
        reached += int(done.sum())
        failed += int(late.sum())
        times.extend(since[done])
        new = done | late
        targets[new] = pool[rng.integers(len(pool), size=int(new.sum()))]
        since[new] = 0.0
        violation = max(violation, float(np.max(lo - q)), float(np.max(q - hi)))
        limited |= (batch.activations[:, :goal] != 0).any(axis=1)
    assert (batch.status >= 0).all(), "a copy failed"
    rate = n * steps / solve_time
    print(f"{n} Panda arms, {args.seconds:g} s at {1 / DT:g} Hz, {batch.threads} threads")
    print(f"solves per second: {rate:,.0f}  ({solve_time / steps * 1e3:.2f} ms per step of every arm)")
    total = reached + failed
    print(f"targets: {reached} reached, {failed} not within {TIMEOUT:g} s: success rate {reached / max(total, 1):.3f}")
    if times:
        print(f"time to reach: median {np.median(times):.2f} s, 95th percentile {np.percentile(times, 95):.2f} s")
    print(f"largest joint-limit violation: {max(violation, 0.0):.2e} rad")
    print(f"joint limits in play: in {int(limited.sum())} of the {n} arms")


if __name__ == "__main__":
    main()
