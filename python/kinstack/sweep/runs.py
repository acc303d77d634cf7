"""One run of a sweep (its draws, the scenario, the figures), the journal runs.jsonl and the
progress line. Part of :mod:`kinstack.sweep`."""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

from kinstack.scenario import LoadContext, ScenarioError, from_dict as scenario_from_dict
from kinstack.sweep.spec import JOURNAL_FORMAT, Sweep, SweepError


def _flatten_params(draws: dict) -> dict:
    row = {}
    for k, v in draws.items():
        if isinstance(v, list) and all(isinstance(x, (int, float)) for x in v):
            for c, x in enumerate(v):
                row[f"{k}[{c}]"] = x
        else:
            row[k] = v if isinstance(v, (int, float, str, bool)) else json.dumps(v)
    return row


def _figures(summary: dict) -> dict:
    out = {}
    for k, v in summary.items():
        if isinstance(v, bool) or v is None or isinstance(v, (int, float)):
            out[k] = v
        elif isinstance(v, dict) and k == "min_clearance":
            for pair, d in v.items():
                out[f"min_clearance[{pair}]"] = d
    return out


def run_one(sweep: Sweep, i: int) -> dict:
    """Runs ``i`` of ``sweep`` (no files): its drawn parameters, its figures, ``ok`` and ``error``."""
    from kinstack import runner

    row = {"run": i}
    row.update(_flatten_params(sweep.draws(i)))
    t0 = time.perf_counter()
    try:
        sc = scenario_from_dict(sweep.scenario_for(i), LoadContext(f"run {i} of the sweep {sweep.source}"), sweep.scenario_path.parent)
    except ScenarioError as e:  # the draws together break a constraint: not a control failure
        row["ok"], row["invalid"], row["error"] = False, True, f"invalid draw: {e}"
        row["wall_time"] = time.perf_counter() - t0
        return row
    try:
        _, summary = runner.run(sc, plots=False)
        figures = _figures(summary)
        problems = summary.get("problems", [])
        if sweep.success == "no_error":
            ok, why = True, ""
        elif sweep.success == "expectations":
            ok, why = not problems, "; ".join(problems)
        else:
            ok = bool(summary["converged"]) and not problems
            why = "; ".join(problems) or ("" if summary["converged"] else "did not converge")
        row.update(figures)
        row["ok"], row["error"] = ok, why
    except Exception as e:  # a run that raises is a failed run, never a lost one
        row["ok"], row["error"] = False, f"{type(e).__name__}: {e}"
    row["wall_time"] = time.perf_counter() - t0
    return row


class _Progress:
    def __init__(self, total, done, enabled):
        self.total, self.start_done, self.done, self.failed = total, done, done, 0
        self.t0, self.enabled, self.last = time.monotonic(), enabled, 0.0

    def update(self, row):
        self.done += 1
        self.failed += not row["ok"]
        now = time.monotonic()
        if self.enabled and (now - self.last > 0.5 or self.done == self.total):
            self.last = now
            rate = (self.done - self.start_done) / max(now - self.t0, 1e-9)
            left = (self.total - self.done) / rate if rate > 0 else float("inf")
            bar = "#" * int(30 * self.done / self.total)
            sys.stderr.write(f"\r[{bar:<30s}] runs {self.done}/{self.total}, failures {self.failed}, "
                             f"{rate:.2f} runs/s, {_duration(left)} left ")
            if self.done == self.total:
                sys.stderr.write("\n")
            sys.stderr.flush()


def _duration(s):
    if not math.isfinite(s):
        return "?"
    s = int(round(s))
    return f"{s // 3600}h {s // 60 % 60:02d}m" if s >= 3600 else f"{s // 60}m {s % 60:02d}s"


def _worker_run(args):
    sweep, i = args
    return run_one(sweep, i)


class SweepInterrupted(SweepError):
    """A sweep stopped by Ctrl-C (SIGINT): every finished run is in the journal; ``--resume`` runs the rest."""


def digest(sweep: Sweep) -> str:
    """What a journal belongs to: a hash of the scenario and of every key of the sweep that
    decides a run (not ``runs``: a resumed sweep may run more of the same draws)."""
    import hashlib

    what = {"scenario": sweep.scenario, "seed": sweep.seed, "duration": sweep.duration, "success": sweep.success,
            "vary": [[v.key, v.kind, v.spec, v.path, v.also] for v in sweep.vary],
            "set": [[k, p, v] for k, p, v in sweep.fixed], "objective": sweep.objective, "direction": sweep.direction}
    return hashlib.sha256(json.dumps(what, sort_keys=True, default=str).encode()).hexdigest()


class _Journal:
    """``DIR/runs.jsonl``: a header naming the sweep's digest, then one line per finished run,
    flushed as it lands. ``DIR/.sweep.lock`` is held while the sweep runs, so that two sweeps
    cannot write into one folder."""

    def __init__(self, out: Path, sweep: Sweep, resume: bool):
        import fcntl

        self.path, self.digest, self.skipped = out / "runs.jsonl", digest(sweep), []
        self.lock = open(out / ".sweep.lock", "a+")
        try:
            fcntl.flock(self.lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            self.lock.close()
            raise SweepError(f"the folder '{out}' is in use by another sweep (its .sweep.lock is held); "
                             "wait for it, or give another --out") from None
        try:
            self.done = self._read() if resume and self.path.exists() else {}
            # Rewritten whole (atomically): the header, then the runs kept; a truncated line is dropped.
            from kinstack.files import write_text

            header = {"kinstack_sweep": JOURNAL_FORMAT, "digest": self.digest, "source": sweep.source}
            write_text(self.path, "".join(json.dumps(r) + "\n" for r in [header, *self.done.values()]))
            self.file = self.path.open("a")
        except BaseException:
            self.lock.close()
            raise

    def _read(self) -> dict:
        lines = self.path.read_text(errors="replace").splitlines()
        try:
            header = json.loads(lines[0]) if lines else None
        except json.JSONDecodeError:
            header = None
        if not isinstance(header, dict) or header.get("kinstack_sweep") != JOURNAL_FORMAT:
            raise SweepError(f"cannot resume: '{self.path}' has no sweep header (written by an older kinstack, "
                             "or not a journal); run without --resume to start again")
        if header.get("digest") != self.digest:
            raise SweepError(f"cannot resume: '{self.path}' is the journal of another sweep ({header.get('source')}, "
                             "or this sweep file or its scenario changed since); give another --out, or run without "
                             "--resume to start again")
        done = {}
        for n, line in enumerate(lines[1:], start=2):
            try:
                row = json.loads(line)
                done[int(row["run"])] = row
            except (json.JSONDecodeError, KeyError, TypeError, ValueError):
                if line.strip():
                    self.skipped.append(n)
        if self.skipped:
            print(f"kinstack: warning: {self.path}: {len(self.skipped)} unreadable line(s) skipped (line "
                  f"{', '.join(map(str, self.skipped[:5]))}); those runs are run again", file=sys.stderr)
        return done

    def record(self, row: dict) -> None:
        self.done[row["run"]] = row
        self.file.write(json.dumps(row) + "\n")
        self.file.flush()

    def close(self) -> None:
        self.file.close()
        self.lock.close()
