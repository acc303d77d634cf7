"""Where a sweep's runs go: the local process pool, Ray, or Ray Tune (tuning). Part of
:mod:`kinstack.sweep`."""

from __future__ import annotations

import json
import math
import os
import sys
from pathlib import Path

from kinstack.extras import require
from kinstack.sweep.results import _write_results
from kinstack.sweep.runs import SweepInterrupted, _Journal, _Progress, _worker_run, run_one
from kinstack.sweep.spec import MAX_RUNS, Sweep, SweepError, load


def run(sweep, out_dir, runs: int | None = None, workers: int | None = None, engine: str = "local",
        address: str | None = None, resume: bool = False, progress: bool | None = None) -> dict:
    """Runs a sweep (a ``Sweep``, or a sweep file's path) into ``out_dir``; returns its summary.

    ``engine`` is ``"local"`` (a process pool of ``workers`` processes, default: every core) or
    ``"ray"`` (``pip install kinstack[ray]``; the cluster at ``address``, or a local one started for
    the run with ``workers`` CPUs, listening on 127.0.0.1 only). ``resume`` skips the runs already
    in ``out_dir/runs.jsonl``, which must be this sweep's (same digest). Ctrl-C stops the sweep
    within seconds (runs in progress are abandoned) and raises :class:`SweepInterrupted`; every
    finished run is in the journal."""
    from kinstack.files import output_folder

    sweep = sweep if isinstance(sweep, Sweep) else load(sweep)
    if engine not in ("local", "ray"):
        raise SweepError(f"engine must be \"local\" or \"ray\", received {engine!r}")
    total = runs if runs is not None else sweep.runs
    if isinstance(total, bool) or not isinstance(total, int) or not 1 <= total <= MAX_RUNS:
        raise SweepError(f"runs must be an integer from 1 to {MAX_RUNS}, received {total!r}")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise SweepError(f"workers must be an integer >= 1, received {workers!r}")
    workers = workers or os.cpu_count() or 1
    out = output_folder(out_dir, "sweep output folder")
    journal = _Journal(out, sweep, resume)
    try:
        done = journal.done
        todo = [i for i in range(total) if i not in done]
        bar = _Progress(total, len(done), sys.stderr.isatty() if progress is None else progress)

        def record(row):
            journal.record(row)
            bar.update(row)

        try:
            if engine == "local" and workers == 1:
                for i in todo:
                    record(run_one(sweep, i))
            elif engine == "local":
                _run_on_pool(sweep, todo, workers, record)
            elif sweep.objective is not None:
                _run_on_ray_tune(sweep, todo, workers, address, record, out)
            else:
                _run_on_ray(sweep, todo, workers, address, record)
        except KeyboardInterrupt:
            missing = total - len(done)
            raise SweepInterrupted(f"interrupted: {len(done)} of {total} runs finished and are in {journal.path}; "
                                   f"`kinstack sweep ... --out {out} --resume` runs the other {missing}") from None
        missing = [i for i in range(total) if i not in done]
        if missing:  # Ray Tune stops an experiment on SIGINT and returns
            raise SweepInterrupted(f"interrupted: {total - len(missing)} of {total} runs finished and are in "
                                   f"{journal.path}; `kinstack sweep ... --out {out} --resume` runs the other {len(missing)}")
        rows = [done[i] for i in range(total)]
    finally:
        journal.close()
    summary = _write_results(sweep, out, rows)
    if journal.skipped:
        summary["journal_lines_skipped"] = journal.skipped
    return summary


def _ignore_sigint():
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # a pool worker: Ctrl-C is the parent's to handle


def _run_on_pool(sweep, todo, workers, record):
    """The local engine: ``workers`` processes, at most two runs queued per worker (so that Ctrl-C
    has little to cancel and memory stays bounded for any number of runs)."""
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"), initializer=_ignore_sigint)
    try:
        queue, pending = iter(todo), set()
        while True:
            for i in queue:
                pending.add(pool.submit(_worker_run, (sweep, i)))
                if len(pending) >= 2 * workers:
                    break
            if not pending:
                break
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for f in finished:
                record(f.result())
    except BaseException:
        # Ctrl-C (or an error): drop what is queued and stop the runs in progress now.
        for p in list(getattr(pool, "_processes", {}).values()):
            p.terminate()
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def _run_on_ray(sweep, todo, workers, address, record):
    ray = require("ray", 'engine "ray"', "ray", SweepError)
    started = _ray_init(ray, workers, address)
    try:
        remote = ray.remote(num_cpus=1)(run_one)
        ref = ray.put(sweep)
        pending = [remote.remote(ref, i) for i in todo]
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            for r in ready:
                record(ray.get(r))
    finally:
        if started:
            ray.shutdown()


def _ray_init(ray, workers, address):
    """Joins the cluster at ``address``, or starts a local one whose every server (GCS, raylet,
    workers, agents) listens on 127.0.0.1 only: Ray has no authentication of its own, so a cluster
    open on every interface would let anyone who reaches the machine run code. Ray binds its
    servers to the node's IP; the node IP is the loopback one when Ray takes this machine as a
    single-node cluster (``RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0``, read by ``ray._private.services``),
    and ``_node_ip_address`` names it. The started node is checked, and refused if not loopback.
    Returns whether this call started Ray (and so must shut it down)."""
    if ray.is_initialized():
        return False
    if address:
        ray.init(address=address, ignore_reinit_error=True, log_to_driver=False)
        return True
    from ray._private import ray_constants

    saved = os.environ.get("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"), ray_constants.ENABLE_RAY_CLUSTER
    os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"  # the raylet's and workers' Python too
    ray_constants.ENABLE_RAY_CLUSTER = False
    try:
        ray.init(num_cpus=workers, include_dashboard=False, ignore_reinit_error=True, log_to_driver=False,
                 _node_ip_address="127.0.0.1")
    finally:
        if saved[0] is None:
            os.environ.pop("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", None)
        else:
            os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = saved[0]
        ray_constants.ENABLE_RAY_CLUSTER = saved[1]
    ips = {n.get("NodeManagerAddress") for n in ray.nodes()}
    if not ips or not all(str(ip).startswith("127.") for ip in ips):
        ray.shutdown()
        raise SweepError(f"the local Ray cluster did not start on 127.0.0.1 (its node: {', '.join(map(str, ips))}); "
                         "refusing to run a sweep on a cluster reachable from the network")
    return True


def _tune_journal(tune, record):
    """A Ray Tune callback that records each run as its trial reports (the progress bar, runs.jsonl
    and so --resume work as on the other engines). A module-level class, so that Tune saving its
    experiment state pickles it by reference; the record function (it holds the open journal)
    stays out of the pickled state."""
    global _TuneJournal
    if "_TuneJournal" not in globals():
        class _TuneJournal(tune.Callback):
            def __init__(self, record):
                self.record = record

            def on_trial_result(self, iteration, trials, trial, result, **info):
                self.record(json.loads(result["row"]))

            def __getstate__(self):
                return {}

        _TuneJournal.__qualname__ = "_TuneJournal"
    return _TuneJournal(record)


def _run_on_ray_tune(sweep, todo, workers, address, record, out: Path):
    """A tuning sweep on Ray: the runs are the trials of a Ray Tune experiment (``Tuner``; its
    results and logs in ``out/tune``), each trial one run ``i`` of the sweep with the parameters
    drawn from ``(seed, i)``, so the table is the one a local random search gives."""
    ray = require("ray", 'engine "ray" with an objective', "ray", SweepError)
    tune = require("ray.tune", 'engine "ray" with an objective (Ray Tune)', "ray", SweepError)
    started = _ray_init(ray, workers, address)
    try:
        ref = ray.put(sweep)
        worst = -math.inf if sweep.direction == "maximize" else math.inf

        def trial(config):
            row = run_one(ray.get(ref), config["run"])
            value = row.get(sweep.objective)
            score = float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else worst
            return {"objective": score, "row": json.dumps(row)}

        tuner = tune.Tuner(
            tune.with_resources(trial, {"cpu": 1}),
            param_space={"run": tune.grid_search(list(todo))},
            tune_config=tune.TuneConfig(metric="objective", mode="max" if sweep.direction == "maximize" else "min",
                                        max_concurrent_trials=workers),
            run_config=tune.RunConfig(name="tune", storage_path=str(out.resolve()), verbose=0,
                                      callbacks=[_tune_journal(tune, record)]),
        )
        for result in tuner.fit():
            if result.error is not None:
                raise SweepError(f"a Ray Tune trial failed: {result.error}")
    finally:
        if started:
            ray.shutdown()
