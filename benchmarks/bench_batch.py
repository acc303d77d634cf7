"""Many robots per call: solves per second of kinstack.Batch against a Python loop of single
updates, mink (one world at a time) and mink-warp on Warp's CPU backend, in one run.

The problems, side by side:
- **panda** (the Panda of example-robot-data, fixed base). kinstack controls the chain to
  ``panda_link8``, the 7 arm joints (the fingers are not on it); mink and mink-warp solve for all
  9 joints of the MjModel (7 arm joints and 2 fingers, which only the posture task moves).
  kinstack: joint limits on the 7 arm joints (set tasks, top), a pose task on ``panda_link8``
  (gain 2 [1/s]), a posture task (gain 0.5), strict priorities; damping 1e-3. mink and mink-warp:
  their published benchmark scene (mink-warp's ``benchmarks/scenes.py``): a ``FrameTask`` on the
  same body (position and orientation cost 1, ``lm_damping`` 1e-3) and a ``PostureTask`` (cost
  1e-2) on an MjModel of the same URDF (visuals and collisions stripped). mink-warp: damped
  least squares, one iteration (damping 1e-3), no limits (its published figures' problem); mink:
  ``solve_ik`` with daqp and its default ``ConfigurationLimit`` (joint limits, as kinstack's).
- **uvms** (kinstack only: the shipped ``uvms_intervention`` scenario's stack, 12 tasks on 10
  DOF: joint limits, altitude, attitude, three clearances, field of view, manipulability, the
  grasp position, heading): ``Scenario.batch``; the grasp point moves on the circle.
One *solve* is one differential-IK step of one robot: new targets in (the tool's goal moving on a
small x-z circle, 8 cm at 0.5 Hz, a different phase per robot: mink-warp's ``scenes.py``), the
command out and the state integrated over dt = 10 ms.
Every library does all three per step (mink-warp: ``set_target`` + ``solve_and_integrate``; mink:
``set_target`` + ``solve_ik`` + ``integrate_inplace``; kinstack: ``set_targets`` + ``update`` +
``integrate``). Solves per second = robots x steps / wall time, median over repeats.

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_batch.py [--sizes 1 64 1024 16384] [--repeats 5]
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import platform
import subprocess
from pathlib import Path

import numpy as np

import kinstack
from batch_peers import DT, Q_HOME, bench_mink, circle, panda_urdf, steps_for, timed  # beside this script
from report import cpu_model
from kinstack import scenario as S
from kinstack import tasks as T

ROOT = Path(__file__).resolve().parents[1]
SIZES = (1, 64, 1024, 16384)
Q_ARM = Q_HOME[:7]  # kinstack's chain: the 7 arm joints


# --- kinstack ---------------------------------------------------------------------------------------

def kinstack_panda():
    robot = kinstack.Robot.from_urdf(str(panda_urdf()), "panda_link8")
    home = robot.ee_pose(np.zeros(6), Q_ARM)

    def stack():
        return [T.JointLimit(j, 0.05, 0.1) for j in range(7)] + [T.Pose(home, gain=2.0), T.Posture(Q_ARM, gain=0.5)]

    return robot, home, stack


def bench_kinstack_batch(n: int, threads: int | None, repeats: int) -> dict:
    robot, home, stack = kinstack_panda()
    batch = kinstack.Batch(robot, stack(), n, threads=threads, damping=1e-3)
    eta, q = np.zeros((n, 6)), np.tile(Q_ARM, (n, 1))
    phase = np.arange(n) * (2 * math.pi / n)
    poses = np.tile(home, (n, 1, 1))
    zeta = np.empty((n, robot.dof))
    state = {"q": q}

    def step(k):
        poses[:, :3, 3] = circle(home[:3, 3], k * DT, phase)
        batch.set_targets(7, poses)
        batch.update(eta, state["q"], out=zeta)
        _, state["q"] = batch.integrate(eta, state["q"], zeta, DT)

    result = timed(step, n, steps_for(n, 2e-6), repeats)
    result["threads"] = batch.threads
    result["active_limits_last_step"] = int(np.count_nonzero(batch.activations[:, :7]))
    result["status_ok"] = bool((batch.status >= 0).all())
    return result


def bench_kinstack_loop(n: int, repeats: int) -> dict:
    """A Python loop of single TaskPriority updates (the same stack, one controller per robot)."""
    robot, home, stack = kinstack_panda()
    ctrls, poses = [], []
    for _ in range(n):
        s = stack()
        ctrls.append(kinstack.TaskPriority(robot, s, damping=1e-3))
        poses.append(s[7])
    eta = np.zeros(6)
    q = np.tile(Q_ARM, (n, 1))
    phase = np.arange(n) * (2 * math.pi / n)
    target = home.copy()
    out = np.empty(robot.dof)

    def step(k):
        p = circle(home[:3, 3], k * DT, phase)
        for i in range(n):
            target[:3, 3] = p[i]
            poses[i].target = target
            ctrls[i].update(eta, q[i], out)
            _, q[i] = robot.integrate(eta, q[i], out, DT)

    return timed(step, n, steps_for(n, 12e-6), repeats)


def bench_kinstack_uvms(n: int, threads: int | None, repeats: int) -> dict:
    sc = S.load("uvms_intervention")
    batch = sc.batch(n, threads=threads)
    goal = [k for k, t in enumerate(sc.tasks) if isinstance(t, T.Position)][0]  # the grasp point
    home = np.asarray(sc.tasks[goal].target, dtype=float).copy()
    eta, q = np.tile(sc.eta0, (n, 1)), np.tile(sc.q0, (n, 1))
    phase = np.arange(n) * (2 * math.pi / n)
    zeta = np.empty((n, sc.robot.dof))
    state = {"eta": eta, "q": q}

    def step(k):
        batch.set_targets(goal, circle(home, k * DT, phase))
        batch.update(state["eta"], state["q"], out=zeta)
        state["eta"], state["q"] = batch.integrate(state["eta"], state["q"], zeta, DT)

    result = timed(step, n, steps_for(n, 5e-6), repeats)
    result["threads"] = batch.threads
    result["tasks"] = len(sc.tasks)
    result["dof"] = sc.robot.dof
    return result


def peer_row(python: str, peer: str, n: int, repeats: int) -> dict:
    """One row of a peer, measured by batch_peers.py in the interpreter `python` (its own venv)."""
    if not Path(python).exists():
        return {"error": f"not installed: {python} (benchmarks/run.sh makes it)"}
    out = subprocess.run([python, str(Path(__file__).with_name("batch_peers.py")), peer, "--urdf", str(panda_urdf()),
                          "--n", str(n), "--repeats", str(repeats)], capture_output=True, text=True, timeout=1800)
    if out.returncode != 0:
        return {"error": f"{peer} failed: {out.stderr.strip().splitlines()[-1] if out.stderr.strip() else out.returncode}"}
    return json.loads(out.stdout.strip().splitlines()[-1])


def peer_versions(python: str) -> dict:
    if not Path(python).exists():
        return {}
    code = ("import json; from importlib.metadata import version as v; "
            "print(json.dumps({k: v(k) for k in ('mink-warp', 'warp-lang', 'mujoco-warp', 'mujoco', 'numpy')}))")
    out = subprocess.run([python, "-c", code], capture_output=True, text=True, timeout=120)
    return json.loads(out.stdout) if out.returncode == 0 else {}


def versions() -> dict:
    out = {"kinstack": kinstack.__version__, "numpy": np.__version__, "python": platform.python_version()}
    for name in ("mink", "daqp", "mujoco"):
        try:
            from importlib.metadata import version

            out[name] = version(name)
        except Exception:  # noqa: BLE001 (a missing peer: its rows say so)
            out[name] = None
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "batch_results.json"))
    ap.add_argument("--sizes", type=int, nargs="+", default=list(SIZES))
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--mink-warp-python", default=str(ROOT / ".venv-mink-warp" / "bin" / "python"),
                    help="the interpreter of mink-warp's own environment (default: .venv-mink-warp, made by run.sh)")
    args = ap.parse_args()
    rows = []

    def record(library, problem, n, fn, *a):
        try:
            r = fn(*a)
        except ImportError as e:
            r = {"error": f"not installed: {e}"}
        r.update(library=library, problem=problem, n=n)
        rows.append(r)
        rate = r.get("solves_per_s")
        print(f"  {problem:6s} {library:28s} n={n:6d}  " + (f"{rate:14,.0f} solves/s" if rate else r["error"]), flush=True)

    cores = os.cpu_count()
    for n in args.sizes:
        record("kinstack.Batch", "panda", n, bench_kinstack_batch, n, None, args.repeats)
        record("kinstack.Batch threads=1", "panda", n, bench_kinstack_batch, n, 1, args.repeats)
        record("kinstack Python loop", "panda", n, bench_kinstack_loop, n, args.repeats)
        record("mink (one world at a time)", "panda", n, bench_mink, panda_urdf(), n, args.repeats)
        record("mink-warp (Warp CPU)", "panda", n, peer_row, args.mink_warp_python, "mink-warp", n, args.repeats)
        record("kinstack.Batch", "uvms", n, bench_kinstack_uvms, n, None, args.repeats)
        record("kinstack.Batch threads=1", "uvms", n, bench_kinstack_uvms, n, 1, args.repeats)
    result = {"date": datetime.date.today().isoformat(), "cpu": cpu_model(), "cores": cores, "versions": versions(),
              "mink_warp_versions": peer_versions(args.mink_warp_python),
              "dt": DT, "rows": rows,
              "command": "OPENBLAS_NUM_THREADS=1 python benchmarks/bench_batch.py"}
    Path(args.out).write_text(json.dumps(result, indent=1) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
