"""Sweeps on hostile or mistaken input: bounded time and memory for every sweep file, a journal
that belongs to one sweep (digest, lock), Ctrl-C that keeps every finished run, failure files
that are valid TOML whatever their text. Cases that used to hang or fill memory run in a child
process with a timeout, so that a regression fails the test instead of the test run."""

from __future__ import annotations

import fcntl
import json
import os
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
import pytest

from child import in_child

from kinstack import sweep as W

SPEC = {
    "scenario": "obstacle",
    "runs": 4,
    "seed": 3,
    "duration": 2.0,
    "vary": [{"key": "tasks[1].activation", "choice": [0.04, 0.05, 0.06]}],
}


def cli(*args, timeout=120, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "kinstack.cli", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, cwd=cwd)


def write_sweep(path: Path, spec: dict) -> Path:
    path.write_text(W.to_toml(spec))
    return path



def test_a_fine_range_is_drawn_by_index_without_building_its_list():
    # range = [0.05, 0.1, 1e-12] holds 5e10 values: it used to be listed on every draw (RSS +17 MB/s).
    out = in_child(
        """
        import resource
        from kinstack import sweep as W
        spec = {"scenario": "obstacle", "runs": 50, "vary": [{"key": "tasks[1].activation", "range": [0.03, 0.04, 1e-12]}]}
        s = W.from_dict(spec)
        s.draws(0)  # the first draw imports what a draw needs: count from after it
        before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        values = [s.draws(i)["tasks[1].activation"] for i in range(50)]
        assert all(0.03 <= v < 0.04 for v in values) and len(set(values)) > 40, values
        print((resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) // 1024)
        """,
        timeout=60,
    )
    # MiB grown by 50 draws: a listed range grew by 17 MB/s; the interpreter's own size (about
    # 500 MiB with numpy and the extension, more or less by machine) is not what is measured.
    assert int(out) < 32


@pytest.mark.parametrize("change, match", [
    ({"runs": 10**9}, r"runs: 1000000000 runs is more than the 1000000"),
    ({"vary": [{"key": "tasks[1].activation", "range": [0.0, 1.0, 1e-300]}]}, r"holds 1e\+300 values"),
    ({"seed": 2**63}, r"seed: expected an integer below 2\*\*63"),
    ({"set": {"simulation.duration": 5.0}}, r"duration: the sweep's duration would override the simulation.duration"),
    ({"vary": [{"key": "simulation.duration", "choice": [1.0, 2.0]}]}, r"duration: the sweep's duration would override"),
])
def test_bounds_and_conflicts_are_errors_before_any_run(change, match):
    with pytest.raises(W.SweepError, match=match):
        W.from_dict(dict(SPEC, **change))


@pytest.mark.parametrize("make, match", [
    (lambda d: Path("/dev/zero"), "is not a regular file"),
    (lambda d: (os.mkfifo(d / "fifo.toml"), d / "fifo.toml")[1], "is not a regular file"),
    (lambda d: d, "is a directory"),
    (lambda d: (d / "big.toml").write_text("#" * (2 << 20)) and d / "big.toml", "more than the 1048576 accepted"),
    (lambda d: (d / "bin.toml").write_bytes(b"\xff\xfe\x00runs") and d / "bin.toml", "not UTF-8 text"),
])
def test_sweep_files_that_are_not_small_text_files_are_refused_at_once(tmp_path, make, match):
    path = make(tmp_path)
    proc = cli("sweep", path, "--out", tmp_path / "out", timeout=30)  # a FIFO or /dev/zero used to read forever
    assert proc.returncode == 1 and "kinstack: error:" in proc.stderr and match in proc.stderr, proc.stderr
    assert "Traceback" not in proc.stderr


def test_a_deeply_nested_scenario_through_a_sweep_is_refused_by_the_loaders_guard(tmp_path):
    scenario = tmp_path / "deep.toml"
    scenario.write_text("x = " + "[" * 5000 + "]" * 5000 + "\n")
    sweep = write_sweep(tmp_path / "s.toml", dict(SPEC, scenario="deep.toml"))
    proc = cli("sweep", sweep, "--out", tmp_path / "out", timeout=30)
    assert proc.returncode == 1 and "TOML nested more than 32 levels deep" in proc.stderr and "Traceback" not in proc.stderr


@pytest.mark.parametrize("args, match", [
    (["--runs", "0"], "runs must be an integer from 1 to"),
    (["--workers", "-1"], "workers must be an integer >= 1"),
    (["--workers", "0"], "workers must be an integer >= 1"),
])
def test_cli_counts_are_checked(tmp_path, args, match):
    sweep = write_sweep(tmp_path / "s.toml", SPEC)
    proc = cli("sweep", sweep, "--out", tmp_path / "out", *args, timeout=60)
    assert proc.returncode == 1 and match in proc.stderr, proc.stderr
    assert not (tmp_path / "out" / "runs.jsonl").exists() or "runs" in match


def test_output_onto_a_file_or_into_proc_is_a_clear_error(tmp_path):
    sweep = write_sweep(tmp_path / "s.toml", SPEC)
    (tmp_path / "afile").write_text("x")
    for out, match in ((tmp_path / "afile", "exists and is not a folder"), ("/proc/kinstack_test_out", "cannot be written")):
        proc = cli("sweep", sweep, "--out", out, timeout=60)
        assert proc.returncode == 1 and match in proc.stderr and "Traceback" not in proc.stderr, proc.stderr


def test_resume_refuses_the_journal_of_another_sweep(tmp_path):
    W.run(W.from_dict(SPEC), tmp_path, runs=2, workers=1)
    for change in ({"seed": 4}, {"vary": [{"key": "tasks[1].activation", "choice": [0.04, 0.05]}]}, {"duration": 2.5}):
        with pytest.raises(W.SweepError, match="cannot resume: .* is the journal of another sweep"):
            W.run(W.from_dict(dict(SPEC, **change)), tmp_path, runs=4, workers=1, resume=True)
    # The same sweep with more runs resumes: runs 0 and 1 are kept, 2 and 3 run.
    summary = W.run(W.from_dict(SPEC), tmp_path, runs=4, workers=1, resume=True)
    assert summary["runs"] == 4


def test_resume_refuses_a_changed_scenario_file(tmp_path):
    from kinstack import scenario as S

    scenario = tmp_path / "sc.toml"
    scenario.write_text((S.SCENARIO_DIR / "obstacle.toml").read_text())
    sweep = write_sweep(tmp_path / "s.toml", dict(SPEC, scenario="sc.toml"))
    W.run(W.load(sweep), tmp_path / "out", runs=2, workers=1)
    data = tomllib.loads(scenario.read_text())
    data["simulation"]["tolerance"] = 0.02
    scenario.write_text(W.to_toml(data))
    with pytest.raises(W.SweepError, match="cannot resume"):
        W.run(W.load(sweep), tmp_path / "out", runs=3, workers=1, resume=True)


def test_a_folder_in_use_is_locked(tmp_path):
    tmp_path.mkdir(exist_ok=True)
    with open(tmp_path / ".sweep.lock", "a+") as held:
        fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)  # as a running sweep holds it
        with pytest.raises(W.SweepError, match="is in use by another sweep"):
            W.run(W.from_dict(SPEC), tmp_path, runs=2, workers=1)
    assert W.run(W.from_dict(SPEC), tmp_path, runs=2, workers=1)["runs"] == 2  # released: it runs


def test_a_truncated_journal_line_is_skipped_reported_and_run_again(tmp_path, capsys):
    spec = W.from_dict(SPEC)
    W.run(spec, tmp_path, runs=3, workers=1)
    lines = (tmp_path / "runs.jsonl").read_text().splitlines()
    (tmp_path / "runs.jsonl").write_text("\n".join(lines[:-1] + [lines[-1][: len(lines[-1]) // 2]]) + "\n")
    summary = W.run(spec, tmp_path, runs=3, workers=1, resume=True)
    assert "1 unreadable line(s) skipped (line 4)" in capsys.readouterr().err
    assert summary["journal_lines_skipped"] == [4] and summary["runs"] == 3
    rows = [json.loads(x) for x in (tmp_path / "runs.jsonl").read_text().splitlines()[1:]]
    assert sorted(r["run"] for r in rows) == [0, 1, 2]  # no duplicate, the broken run run again


def test_an_old_journal_without_a_digest_is_not_adopted(tmp_path):
    (tmp_path / "runs.jsonl").write_text('{"run": 0, "ok": true}\n')
    with pytest.raises(W.SweepError, match="has no sweep header"):
        W.run(W.from_dict(SPEC), tmp_path, runs=2, workers=1, resume=True)


def test_ctrl_c_stops_a_sweep_within_seconds_and_keeps_every_finished_run(tmp_path):
    spec = dict(SPEC, runs=4000, duration=8.0)
    sweep = write_sweep(tmp_path / "s.toml", spec)
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "kinstack.cli", "sweep", str(sweep), "--out", str(out), "--workers", "2"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    journal = out / "runs.jsonl"
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline and (not journal.exists() or len(journal.read_text().splitlines()) < 6):
        time.sleep(0.1)
    assert proc.poll() is None, proc.communicate()
    os.killpg(proc.pid, signal.SIGINT)  # as Ctrl-C: the whole process group
    t0 = time.monotonic()
    _, err = proc.communicate(timeout=30)
    assert time.monotonic() - t0 < 10, "the sweep took more than 10 s to stop"
    assert proc.returncode == 130 and "interrupted:" in err and "--resume" in err, err
    lines = journal.read_text().splitlines()
    done = [json.loads(x)["run"] for x in lines[1:]]
    assert 5 <= len(done) < 4000 and len(set(done)) == len(done)
    assert f"{len(done)} of 4000 runs finished" in err
    # --resume runs the rest once: the journal then holds each run exactly once.
    proc = cli("sweep", sweep, "--out", out, "--resume", "--runs", len(done) + 3, timeout=120)
    assert proc.returncode == 0, proc.stderr
    runs = [json.loads(x)["run"] for x in journal.read_text().splitlines()[1:]]
    assert sorted(runs) == list(range(len(done) + 3))


def test_failure_files_are_valid_toml_whatever_their_text(tmp_path):
    text = 'Übung 🤖 "quoted" back\\slash\ttab\nline\x01\x7f'
    assert tomllib.loads(W.to_toml({"s": text, "nested": {"k": [text]}})) == {"s": text, "nested": {"k": [text]}}
    assert tomllib.loads(W.to_toml({"lone": "a\ud83db"}))["lone"] == "a\ufffdb"  # no UTF-8 file holds a lone surrogate
    # A failed run's file carries the error text in a comment and the scenario (non-ASCII description) as TOML.
    spec = W.from_dict(dict(SPEC, runs=2, duration=0.5, set={"description": "Prüfung 🤖 \"x\""}))
    summary = W.run(spec, tmp_path, workers=1)
    assert summary["failed"] == 2
    for f in (tmp_path / "failures").glob("run_*.toml"):
        data = tomllib.loads(f.read_text(encoding="utf-8"))
        assert data["description"] == "Prüfung 🤖 \"x\""


def test_a_draws_support_is_checked_against_the_scenario_before_any_run():
    # An activation drawn up to 0.5 passes its joint limit's deactivation (0.15): 27 of 40 runs
    # used to fail as if the controller had. The edge of the support is refused now, by name.
    spec = dict(SPEC, vary=[{"key": "tasks[1].activation", "uniform": [0.04, 0.5]}])
    with pytest.raises(W.SweepError, match=r"vary\[0\].uniform: at tasks\[1\].activation = 0.5 \(the edge of its support\) "
                                           r"the scenario does not load: .*deactivation: must be greater than activation"):
        W.from_dict(spec)
    with pytest.raises(W.SweepError, match=r"vary\[0\].choice: at tasks\[1\].activation = 0.3"):
        W.from_dict(dict(SPEC, vary=[{"key": "tasks[1].activation", "choice": [0.04, 0.3]}]))
    with pytest.raises(W.SweepError, match=r"mean \+- 3 std"):
        W.from_dict(dict(SPEC, vary=[{"key": "tasks[1].activation", "normal": {"mean": 0.06, "std": 0.05}}]))


def test_invalid_draws_are_counted_apart_from_control_failures(tmp_path):
    # Each key alone is valid at every edge; drawn together, activation can exceed deactivation.
    spec = dict(SPEC, runs=30, duration=1.0, vary=[
        {"key": "tasks[1].activation", "uniform": [0.05, 0.14]},
        {"key": "tasks[1].deactivation", "uniform": [0.06, 0.2]},
    ])
    summary = W.run(W.from_dict(spec), tmp_path, workers=1)
    rows = [json.loads(x) for x in (tmp_path / "runs.jsonl").read_text().splitlines()[1:]]
    invalid = [r for r in rows if r.get("invalid")]
    assert 0 < len(invalid) < 30 and all(r["error"].startswith("invalid draw:") for r in invalid)
    assert all(r["tasks[1].activation"] >= r["tasks[1].deactivation"] for r in invalid)
    assert summary["invalid_draws"] == len(invalid)
    assert summary["control_failures"] == sum(not r["ok"] and not r.get("invalid") for r in rows)
    assert summary["failed"] == summary["invalid_draws"] + summary["control_failures"]
    valid = [r for r in rows if not r.get("invalid")]
    assert summary["success_rate_of_valid_draws"] == pytest.approx(sum(r["ok"] for r in valid) / len(valid))


def test_an_offset_draw_adds_to_another_keys_value_in_the_run():
    # `key = [a, b]` gives both the same value (a capsule's two ends drawn together made a pipe a
    # sphere); `offset_of` draws b relative to a instead.
    spec = dict(SPEC, vary=[
        {"key": "goals[0].position", "uniform": [[0.1, 0.9, 0.0], [0.4, 1.2, 0.0]]},
        {"key": "initial.q", "offset_of": "initial.q", "uniform": [[-0.05, -0.05, -0.05], [0.05, 0.05, 0.05]]},
    ])
    s = W.from_dict(spec)
    file_q = np.array(s.scenario["initial"]["q"])
    for i in range(5):
        drawn = np.array(s.draws(i)["initial.q"])
        assert np.allclose(s.scenario_for(i)["initial"]["q"], file_q + drawn) and np.abs(drawn).max() <= 0.05
    with pytest.raises(W.SweepError, match=r"vary\[0\].offset_of: 'nowhere.x' is not a key"):
        W.from_dict(dict(SPEC, vary=[{"key": "initial.q", "offset_of": "nowhere.x", "uniform": [[0, 0, 0], [1, 1, 1]]}]))
    with pytest.raises(W.SweepError, match=r"vary\[0\].offset_of: .* not of the shape"):
        W.from_dict(dict(SPEC, vary=[{"key": "initial.q", "offset_of": "tasks[1].activation", "uniform": [[0, 0, 0], [1, 1, 1]]}]))
