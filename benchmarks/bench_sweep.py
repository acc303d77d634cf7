"""Sweep throughput: runs per minute of a flagship sweep with 1 and 2 workers on each engine
(a local process pool, a local Ray cluster), and the wall time of one run. Writes
benchmarks/sweep_results.json, which report.py puts into RESULTS.md:

    OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_sweep.py [--runs 400]
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from kinstack import sweep as W

HERE = Path(__file__).resolve().parent


def main(argv=None):
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=400)
    parser.add_argument("--out", default=str(HERE / "sweep_results.json"))
    args = parser.parse_args(argv)
    spec = W.load(HERE.parent / "examples" / "sweeps" / "flagship.toml")
    results = {"scenario": "flagship", "simulated_seconds_per_run": spec.duration, "runs": args.runs, "cases": {}}
    for engine in ("local", "ray"):
        for workers in (1, 2):
            with tempfile.TemporaryDirectory() as out:
                t0 = time.perf_counter()
                summary = W.run(spec, out, runs=args.runs, workers=workers, engine=engine, progress=False)
                wall = time.perf_counter() - t0
            case = {"wall_s": wall, "runs_per_minute": 60.0 * args.runs / wall,
                    "median_run_s": summary["wall_time_per_run"], "failed": summary["failed"]}
            results["cases"][f"{engine}_{workers}"] = case
            print(f"{engine:5s} {workers} worker(s): {case['runs_per_minute']:6.1f} runs/min "
                  f"(median run {1e3 * case['median_run_s']:.1f} ms wall for {spec.duration:.0f} s simulated)")
    Path(args.out).write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
