"""Simulator speed per shipped scenario: simulated seconds per wall second of
``kinstack.runner.run(scenario, plots=False)``, its wall time per control cycle, and that time
against the controller's own ``update`` at the scenario's initial state (issue 15 asks for at most
20x), with the base model's C++ plant (the default; the median of three runs) and with the base
model called through its Python methods, as a model written in Python is (``plant="python"``,
one run). Writes benchmarks/simulator_results.json,
which report.py puts into RESULTS.md:

    OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_simulator.py
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from kinstack import runner
from kinstack import scenario as S

HERE = Path(__file__).resolve().parent


def main(argv=None):
    parser = argparse.ArgumentParser()
    parser.add_argument("--out", default=str(HERE / "simulator_results.json"))
    args = parser.parse_args(argv)
    results = {}
    for name in S.list_scenarios():
        sc = S.load(name)
        ctrl = sc.controller
        for _ in range(200):
            ctrl.update(sc.eta0, sc.q0)
        n = 5000
        t0 = time.perf_counter()
        for _ in range(n):
            ctrl.update(sc.eta0, sc.q0)
        update_us = (time.perf_counter() - t0) / n * 1e6
        walls = []
        for _ in range(3):
            sc = S.load(name)  # fresh state for the run
            t0 = time.perf_counter()
            runner.run(sc, plots=False)
            walls.append(time.perf_counter() - t0)
        wall = sorted(walls)[1]
        sc = S.load(name)
        t0 = time.perf_counter()
        runner.run(sc, plots=False, plant="python")
        python_wall = time.perf_counter() - t0
        cycles = sc.duration * sc.control_rate
        per_cycle_us = wall / cycles * 1e6
        results[name] = {"simulated_s": sc.duration, "wall_s": wall, "realtime_factor": sc.duration / wall,
                         "control_cycles": cycles, "plant_steps_per_cycle": sc.plant_rate / sc.control_rate,
                         "wall_per_cycle_us": per_cycle_us, "update_us": update_us, "ratio": per_cycle_us / update_us,
                         "python_wall_s": python_wall, "python_wall_per_cycle_us": python_wall / cycles * 1e6,
                         "python_realtime_factor": sc.duration / python_wall}
        r = results[name]
        print(f"{name:18s} {r['realtime_factor']:7.1f} x real time, {per_cycle_us:6.1f} us per control cycle, "
              f"update {update_us:5.2f} us: {r['ratio']:5.1f}x (through Python: {r['python_realtime_factor']:5.1f} x real time)")
    Path(args.out).write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
