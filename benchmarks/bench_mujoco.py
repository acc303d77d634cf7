"""MuJoCo in the loop, timed: per scenario MuJoCo models, the wall time per control cycle of
``simulate_scenario(sc, plant="mujoco")``'s closed loop next to the kinematic plant's whole
run (same process, the median of three runs each), and what kinstack adds on top of MuJoCo's own
steps: the loop's wall time against the wall time spent inside ``mj_step`` in that same loop
(``log.physics["loop_wall_s"]`` and ``["engine_wall_s"]``, the same steps on the same states),
and against as many bare ``mujoco.mj_step`` calls on the same model from the run's initial state
with its first command held (another path, so other contacts: a coarser reference). Then runs
per minute of a sweep (``kinstack.sweep``, the local engine on every core) of the flagship under
MuJoCo and on the kinematic plant. Writes benchmarks/mujoco_results.json, which report.py puts
into RESULTS.md:

    OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_mujoco.py
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
import warnings
from pathlib import Path

import mujoco

from kinstack import scenario as S
from kinstack.mujoco import MujocoPlant, PhysicsOptions, build_scene
from kinstack.mujoco_experiments import PHYSICS_SCENARIOS
from kinstack.mujoco.model import MeshFallbackWarning
from kinstack.sim import simulate_scenario

HERE = Path(__file__).resolve().parent


def _median(xs):
    return sorted(xs)[len(xs) // 2]


def _run_wall(name: str, plant: str) -> tuple[float, float, float]:
    """The whole run's wall time, and (MuJoCo) its loop's and MuJoCo's own steps' in it [s]."""
    sc = S.load(name)
    t0 = time.perf_counter()
    log = simulate_scenario(sc, plant=plant)
    wall = time.perf_counter() - t0
    return wall, log.physics.get("loop_wall_s", wall), log.physics.get("engine_wall_s", float("nan"))


def _bare_wall(name: str) -> tuple[float, int]:
    """The scenario's model stepped by bare mj_step calls, as many as the run's plant steps, from
    the run's initial state with its first command held (the wheels on the ground, the vehicle
    at its depth, as in the run)."""
    sc = S.load(name)
    scene = build_scene(sc.robot, sc.base, sc.tasks, sc.eta0, sc.plant_rate, PhysicsOptions(**sc.physics, z_down=sc.z_down))
    plant = MujocoPlant(scene, sc.robot, sc.base, sc.eta0, sc.q0)
    plant.command(sc.controller.update(sc.eta0, sc.q0), sc.eta0, sc.q0)
    m, d = scene.model, plant.data
    steps = int(round(sc.duration * sc.plant_rate))
    t0 = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(m, d)
    return time.perf_counter() - t0, steps


def _sweep_runs_per_minute(plant: str, runs: int) -> float:
    from kinstack import sweep

    text = (HERE.parent / "scenarios" / "sweeps" / "flagship_physics.toml").read_text()
    with tempfile.TemporaryDirectory() as tmp:
        spec = Path(tmp) / "sweep.toml"
        spec.write_text(text.replace('"simulation.plant" = "mujoco"', f'"simulation.plant" = "{plant}"')
                        .replace("runs = 200", f"runs = {runs}"))
        t0 = time.perf_counter()
        sweep.run(spec, Path(tmp) / "out", progress=False)
        return runs / (time.perf_counter() - t0) * 60.0


def main(argv=None):
    parser = argparse.ArgumentParser()
    parser.add_argument("--out", default=str(HERE / "mujoco_results.json"))
    parser.add_argument("--sweep-runs", type=int, default=40)
    args = parser.parse_args(argv)
    warnings.simplefilter("ignore", MeshFallbackWarning)
    results = {"mujoco_version": mujoco.__version__, "scenarios": {}}
    for name in PHYSICS_SCENARIOS:
        sc = S.load(name)
        cycles = sc.duration * sc.control_rate
        runs = sorted((_run_wall(name, "mujoco") for _ in range(3)), key=lambda r: r[1])
        _, loop, engine = runs[1]  # the median loop
        kin = _median([_run_wall(name, "kinematic")[0] for _ in range(3)])
        bare = [_bare_wall(name) for _ in range(3)]
        bare_wall, steps = _median([b[0] for b in bare]), bare[0][1]
        r = results["scenarios"][name] = {
            "control_cycles": cycles, "plant_steps_per_cycle": sc.plant_rate / sc.control_rate,
            "mujoco_wall_per_cycle_us": loop / cycles * 1e6, "mj_step_in_loop_per_cycle_us": engine / cycles * 1e6,
            "overhead": loop / engine - 1.0, "kinematic_wall_per_cycle_us": kin / cycles * 1e6,
            "bare_mj_step_per_cycle_us": bare_wall / cycles * 1e6, "bare_mj_step_us": bare_wall / steps * 1e6,
            "overhead_over_bare": loop / bare_wall - 1.0,
        }
        print(f"{name:18s} MuJoCo loop {r['mujoco_wall_per_cycle_us']:7.1f} us per control cycle, of which mj_step "
              f"{r['mj_step_in_loop_per_cycle_us']:7.1f} us: kinstack adds {100 * r['overhead']:5.1f} % (bare mj_step "
              f"{r['bare_mj_step_per_cycle_us']:7.1f} us); kinematic run {r['kinematic_wall_per_cycle_us']:6.1f} us")
    results["sweep"] = {plant: _sweep_runs_per_minute(plant, args.sweep_runs) for plant in ("mujoco", "kinematic")}
    results["sweep"]["runs"] = args.sweep_runs
    print(f"sweep of the flagship ({args.sweep_runs} runs, local engine): MuJoCo {results['sweep']['mujoco']:.0f} runs per "
          f"minute, kinematic {results['sweep']['kinematic']:.0f}")
    Path(args.out).write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
