"""What a finished sweep writes: runs.csv and runs.parquet, summary.json, the tuning, the plots.
Part of :mod:`kinstack.sweep`."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

from kinstack.sweep.spec import Sweep


def _objective_value(row, objective):
    v = row.get(objective)
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) else None


def _tuning(sweep: Sweep, out: Path, rows: list) -> dict:
    """The best runs by the objective (successful runs first: a setting that breaks the run does
    not win), ``best.toml`` (the best run's complete scenario) and ``objective.png``."""
    sign = 1.0 if sweep.direction == "maximize" else -1.0
    scored = [r for r in rows if _objective_value(r, sweep.objective) is not None]
    scored.sort(key=lambda r: (bool(r["ok"]), sign * _objective_value(r, sweep.objective)), reverse=True)
    top = [{"run": r["run"], "value": _objective_value(r, sweep.objective), "ok": bool(r["ok"]),
            "parameters": sweep.draws(r["run"])} for r in scored[:10]]
    tuning = {"objective": sweep.objective, "direction": sweep.direction, "search": "random",
              "best": top[0] if top else None, "top": top, "runs_with_a_value": len(scored)}
    if top:
        from kinstack.files import write_text

        best = top[0]
        note = (f"best run by {sweep.objective} ({sweep.direction}): {best['value']!r}"
                + ("" if best["ok"] else " (no run succeeded: the best of the failed ones)") + "\nreproduce: kinstack run best.toml")
        write_text(out / "best.toml", sweep.scenario_text(best["run"], note))
    return tuning


def _write_parquet(path: Path, rows: list, columns: list) -> bool:
    """runs.parquet, the same table as runs.csv with its types (numbers, booleans, strings; null
    where a run has no value), when pyarrow is installed (``pip install kinstack[parquet]``)."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        if path.exists():
            path.unlink()  # not an older sweep's table beside this one's CSV
        return False
    arrays = {}
    for k in columns:
        values = [r.get(k) for r in rows]
        kinds = {type(v) for v in values if v is not None}
        if kinds <= {bool}:
            arrays[k] = pa.array(values, type=pa.bool_())
        elif kinds <= {int}:
            arrays[k] = pa.array(values, type=pa.int64())
        elif kinds <= {int, float}:
            arrays[k] = pa.array([None if v is None else float(v) for v in values], type=pa.float64())
        else:
            arrays[k] = pa.array([None if v is None else str(v) for v in values], type=pa.string())
    pq.write_table(pa.table(arrays), path)
    return True


def _write_results(sweep: Sweep, out: Path, rows: list) -> dict:
    columns = []
    from kinstack.files import write_text

    for row in rows:
        columns += [k for k in row if k not in columns]
    with (out / "runs.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns)
        w.writeheader()
        for row in rows:
            w.writerow({k: ("" if row.get(k) is None else row.get(k)) for k in columns})
    tables = ["runs.csv"]
    if _write_parquet(out / "runs.parquet", rows, columns):
        tables.append("runs.parquet")
    failures = out / "failures"
    failures.mkdir(exist_ok=True)
    for old in failures.glob("run_*.toml"):
        old.unlink()
    failed = [r for r in rows if not r["ok"]]
    for r in failed:
        write_text(failures / f"run_{r['run']:04d}.toml",
            sweep.scenario_text(r["run"], f"failed: {r['error']}\nreproduce: kinstack run failures/run_{r['run']:04d}.toml"))
    params = [k for k in columns if any(k == p or k.startswith(p + "[") for p in (v.key for v in sweep.vary))]
    figures = {}
    for k in columns:
        if k in params or k in ("run", "ok", "error", "wall_time"):
            continue
        values = np.array([r[k] for r in rows if isinstance(r.get(k), (int, float)) and not isinstance(r.get(k), bool)], float)
        values = values[np.isfinite(values)]
        if values.size:
            q = np.quantile(values, [0.0, 0.05, 0.5, 0.95, 1.0])
            figures[k] = dict(zip(("min", "p5", "median", "p95", "max"), map(float, q)), runs=int(values.size))
    worst = {}
    for k, lowest in (("min_obstacle_clearance", True), ("final_position_error", False), ("max_joint_limit_violation", False)):
        have = [r for r in rows if isinstance(r.get(k), (int, float))]
        have.sort(key=lambda r: r[k], reverse=not lowest)
        worst[k] = [{"run": r["run"], k: r[k]} for r in have[:5]]
    summary = {
        "scenario": sweep.scenario_path.stem,
        "runs": len(rows),
        "seed": sweep.seed,
        "success": sweep.success,
        "failed": len(failed),  # every run that did not succeed: control failures and invalid draws
        # Runs whose draws together broke a scenario constraint (the loader refused them: they never
        # ran), apart from the runs the controller failed.
        "invalid_draws": sum(bool(r.get("invalid")) for r in rows),
        "control_failures": sum(not r["ok"] and not r.get("invalid") for r in rows),
        "success_rate": 1.0 - len(failed) / len(rows),
        "success_rate_of_valid_draws": (sum(bool(r["ok"]) for r in rows) / max(1, sum(not r.get("invalid") for r in rows))),
        "errors": [{"run": r["run"], "error": r["error"]} for r in failed[:50]],
        "figures": figures,
        "worst": worst,
        "parameters": params,
        "wall_time_per_run": float(np.median([r["wall_time"] for r in rows])),
        "tables": tables,
    }
    if sweep.objective is not None:
        summary["tuning"] = _tuning(sweep, out, rows)
    write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    _plots(out, rows, params, figures, sweep.objective, summary.get("tuning"))
    return summary


def _plots(out: Path, rows, params, figures, objective=None, tuning=None):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(figures)[:12]
    if names:
        cols = 3
        fig, axes = plt.subplots((len(names) + cols - 1) // cols, cols, figsize=(12, 3 * ((len(names) + cols - 1) // cols)),
                                 squeeze=False)
        for ax, k in zip(axes.flat, names):
            values = np.array([r[k] for r in rows if isinstance(r.get(k), (int, float)) and not isinstance(r.get(k), bool)], float)
            values = values[np.isfinite(values)]
            spread = np.ptp(values) if values.size else 0.0
            # A figure that is the same in every run gets one bar, not 30 empty ones.
            ax.hist(values, bins=30 if spread > 1e-9 * max(1.0, float(np.abs(values).max())) else 1, color="tab:blue")
            ax.set_title(k, fontsize=9)
            ax.set_ylabel("runs")
        for ax in list(axes.flat)[len(names):]:
            ax.axis("off")
        fig.tight_layout()
        fig.savefig(out / "histograms.png", dpi=90)
        plt.close(fig)
    if params:
        cols = 3
        fig, axes = plt.subplots((len(params) + cols - 1) // cols, cols, figsize=(12, 3 * ((len(params) + cols - 1) // cols)),
                                 squeeze=False)
        ok = np.array([r["ok"] for r in rows])
        for ax, k in zip(axes.flat, params):
            # The success rate per bin of the parameter (per value for a few distinct values), with
            # the number of runs in each, and every failed run as a tick at the bottom.
            x = np.array([r.get(k, np.nan) if isinstance(r.get(k), (int, float)) else np.nan for r in rows], float)
            finite = np.isfinite(x)
            values = np.unique(x[finite])
            if values.size == 0:
                ax.text(0.5, 0.5, "not a number", ha="center", transform=ax.transAxes)
            elif values.size <= 12:
                rate = [ok[finite][x[finite] == v].mean() for v in values]
                width = 0.6 * (np.min(np.diff(values)) if values.size > 1 else 1.0)
                ax.bar(values, rate, width=width, color="tab:green", alpha=0.6)
                for v, r_ in zip(values, rate):
                    ax.text(v, min(r_, 0.92) + 0.03, str(int(np.sum(x[finite] == v))), ha="center", fontsize=6)
            else:
                edges = np.linspace(values[0], values[-1], 13)
                which = np.clip(np.digitize(x[finite], edges) - 1, 0, 11)
                counts = np.bincount(which, minlength=12)
                rate = np.bincount(which, weights=ok[finite].astype(float), minlength=12) / np.maximum(counts, 1)
                centres = 0.5 * (edges[:-1] + edges[1:])
                ax.plot(centres[counts > 0], rate[counts > 0], "o-", color="tab:green", ms=3)
            bad = finite & ~ok
            ax.plot(x[bad], np.full(bad.sum(), -0.04), "|", color="tab:red", ms=6)
            ax.set_ylim(-0.08, 1.05)
            ax.set_ylabel("success rate", fontsize=8)
            ax.set_xlabel(k, fontsize=9)
        for ax in list(axes.flat)[len(params):]:
            ax.axis("off")
        fig.tight_layout()
        fig.savefig(out / "success.png", dpi=90)
        plt.close(fig)
    if params and objective is not None:
        cols = 3
        fig, axes = plt.subplots((len(params) + cols - 1) // cols, cols, figsize=(12, 3 * ((len(params) + cols - 1) // cols)),
                                 squeeze=False)
        ok = np.array([r["ok"] for r in rows])
        y = np.array([_objective_value(r, objective) if _objective_value(r, objective) is not None else np.nan for r in rows])
        best = tuning["best"]["run"] if tuning and tuning["best"] else None
        for ax, k in zip(axes.flat, params):
            x = np.array([r.get(k, np.nan) if isinstance(r.get(k), (int, float)) else np.nan for r in rows], float)
            ax.scatter(x[ok], y[ok], s=6, color="tab:green", label="success")
            ax.scatter(x[~ok], y[~ok], s=6, color="tab:red", label="failure")
            if best is not None:
                i = [r["run"] for r in rows].index(best)
                ax.scatter([x[i]], [y[i]], s=60, marker="*", color="black", label="best")
            ax.set_xlabel(k, fontsize=9)
            ax.set_ylabel(objective, fontsize=8)
        axes.flat[0].legend(fontsize=7)
        for ax in list(axes.flat)[len(params):]:
            ax.axis("off")
        fig.tight_layout()
        fig.savefig(out / "objective.png", dpi=90)
        plt.close(fig)
