"""The peers of bench_batch.py: mink (one world at a time) and mink-warp (Warp's CPU backend) on
the Panda, and the helpers every row shares (the circle of targets, the timing).

This file imports neither kinstack nor, at the top, the peers: mink-warp 0.1.0 needs the
mujoco-warp of MuJoCo 3.8, not the MuJoCo 4 kinstack's plant uses, so bench_batch.py runs its rows
in an interpreter of their own (benchmarks/run.sh makes it, .venv-mink-warp):

    .venv-mink-warp/bin/python benchmarks/batch_peers.py mink-warp --urdf PANDA.urdf --n 1024

prints one JSON line, the row.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

DT = 0.01
Q_HOME = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785, 0.02, 0.02])  # the MjModel's 9 joints
AMP, FREQ = 0.08, 0.5


def panda_urdf() -> Path:
    """The Panda URDF of example-robot-data (installed with cmeel under site-packages)."""
    import cmeel

    return (Path(cmeel.__file__).resolve().parent.parent / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
            / "panda_description" / "urdf" / "panda.urdf")


def circle(base: np.ndarray, t: float, phase: np.ndarray) -> np.ndarray:
    """(n, 3) positions: `base` moved on an x-z circle at time t, one phase per robot."""
    a = 2 * math.pi * FREQ * t + phase
    out = np.repeat(base[None, :], phase.size, axis=0)
    out[:, 0] += AMP * np.cos(a)
    out[:, 2] += AMP * np.sin(a)
    return out


def timed(step, robots: int, steps: int, repeats: int) -> dict:
    """Solves per second of `step` (one call = one step of `robots` robots), median of repeats."""
    step(0)  # warm-up (first-call set-up, JIT)
    rates = []
    for r in range(repeats):
        t0 = time.perf_counter()
        for k in range(steps):
            step(1 + r * steps + k)
        rates.append(robots * steps / (time.perf_counter() - t0))
    return {"solves_per_s": statistics.median(rates), "robots": robots, "steps": steps, "repeats": repeats}


def steps_for(n: int, per_solve_s: float, budget_s: float = 1.0) -> int:
    return max(3, min(200, int(budget_s / max(n * per_solve_s, 1e-9))))


# --- mink and mink-warp -------------------------------------------------------------------------

def panda_mjmodel(urdf: Path):
    """An MjModel of the same URDF, kinematics only (no meshes), panda_link8 kept as a body."""
    import mujoco

    text = Path(urdf).read_text()
    text = re.sub(r"<visual>.*?</visual>|<collision>.*?</collision>", "", text, flags=re.S)
    text = re.sub(r"(<robot[^>]*>)", r'\1<mujoco><compiler fusestatic="false" discardvisual="true"/></mujoco>', text, count=1)
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "panda.urdf"
        path.write_text(text)
        model = mujoco.MjModel.from_xml_path(str(path))
    assert model.nv == 9, model.nv
    return model


def bench_mink(urdf: Path, n: int, repeats: int) -> dict:
    """mink, one world at a time: n solves per step (solves/s does not depend on n)."""
    import mink

    model = panda_mjmodel(urdf)
    worlds = min(n, 64)  # one world at a time: its rate is the same for any n
    cfgs = []
    frames = []
    for _ in range(worlds):
        cfg = mink.Configuration(model)
        cfg.update(Q_HOME.copy())
        frame = mink.FrameTask("panda_link8", "body", position_cost=1.0, orientation_cost=1.0, lm_damping=1e-3)
        posture = mink.PostureTask(model, cost=1e-2)
        frame.set_target_from_configuration(cfg)
        posture.set_target_from_configuration(cfg)
        cfgs.append(cfg)
        frames.append((frame, posture, frame.transform_target_to_world.copy()))
    phase = np.arange(worlds) * (2 * math.pi / worlds)

    def step(k):
        for i in range(worlds):
            frame, posture, home = frames[i]
            wxyz_xyz = home.wxyz_xyz.copy()
            a = 2 * math.pi * FREQ * k * DT + phase[i]
            wxyz_xyz[4] += AMP * math.cos(a)
            wxyz_xyz[6] += AMP * math.sin(a)
            frame.set_target(mink.SE3(wxyz_xyz=wxyz_xyz))
            vel = mink.solve_ik(cfgs[i], [frame, posture], DT, "daqp", damping=1e-3)
            cfgs[i].integrate_inplace(vel, DT)

    result = timed(step, worlds, steps_for(worlds, 100e-6), repeats)
    result["worlds_timed"] = worlds
    return result


def bench_mink_warp(urdf: Path, n: int, repeats: int) -> dict:
    import warp as wp

    import mink_warp as mw

    wp.config.quiet = True
    model = panda_mjmodel(urdf)
    cfg = mw.Configuration(model, nworld=n, device="cpu")
    cfg.update(q=np.tile(Q_HOME, (n, 1)).astype(np.float32))
    frame = mw.FrameTask("panda_link8", "body", position_cost=1.0, orientation_cost=1.0, lm_damping=1e-3)
    posture = mw.PostureTask(model, cost=1e-2)
    frame.set_target_from_configuration(cfg)
    posture.set_target_from_configuration(cfg)
    base = cfg.get_transform_frame_to_world("panda_link8", "body").numpy().copy()  # (n, 7) wxyz_xyz
    solver = mw.make_solver(cfg, "dls", damping=1e-3)
    phase = np.arange(n) * (2 * math.pi / n)

    def step(k):
        tg = base.copy()
        a = 2 * math.pi * FREQ * k * DT + phase
        tg[:, 4] += AMP * np.cos(a)
        tg[:, 6] += AMP * np.sin(a)
        frame.set_target(tg, configuration=cfg)
        solver.solve_and_integrate([frame, posture], DT, iterations=1, use_graph=False)
        wp.synchronize()

    return timed(step, n, steps_for(n, 10e-6), repeats)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("peer", choices=["mink", "mink-warp"])
    ap.add_argument("--urdf", type=Path, required=True)
    ap.add_argument("--n", type=int, required=True)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    fn = bench_mink if args.peer == "mink" else bench_mink_warp
    print(json.dumps(fn(args.urdf, args.n, args.repeats)))


if __name__ == "__main__":
    main()
