"""Sweeps: draws from (seed, i) only, every key checked before a run, failures kept
as complete scenario files that reproduce the run, resume, and identical tables whatever the
engine (local process pool with 1 or 2 workers, a local Ray cluster of 2 CPUs)."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import require
from kinstack import runner
from kinstack import scenario as S
from kinstack import sweep as W

SPEC = {
    "scenario": "obstacle",
    "runs": 6,
    "seed": 3,
    "duration": 3.0,
    "vary": [
        {"key": "goals[0].position", "uniform": [[0.1, 0.9, 0.0], [0.5, 1.2, 0.0]]},
        {"key": "initial.q", "normal": {"mean": [0.2, 0.4, 0.4], "std": [0.1, 0.1, 0.1]}},
        {"key": "tasks[1].activation", "choice": [0.04, 0.05, 0.06]},
        {"key": "controller.max_velocity", "range": [0.5, 1.5, 0.25]},
    ],
}


def table(out: Path) -> list[dict]:
    with (out / "runs.csv").open() as f:
        return [{k: v for k, v in row.items() if k != "wall_time"} for row in csv.DictReader(f)]


def test_run_i_draws_from_seed_and_i_only():
    a, b = W.from_dict(SPEC), W.from_dict(dict(SPEC, runs=500))
    assert a.draws(4) == b.draws(4) and a.draws(4) != a.draws(5)
    assert W.from_dict(dict(SPEC, seed=4)).draws(4) != a.draws(4)
    many = [a.draws(i) for i in range(200)]
    assert {d["tasks[1].activation"] for d in many} == {0.04, 0.05, 0.06}
    assert {d["controller.max_velocity"] for d in many} == {0.5, 0.75, 1.0, 1.25}
    goals = np.array([d["goals[0].position"] for d in many])
    assert np.all(goals >= [0.1, 0.9, 0.0]) and np.all(goals <= [0.5, 1.2, 0.0])
    q = np.array([d["initial.q"] for d in many])
    assert np.allclose(q.mean(axis=0), [0.2, 0.4, 0.4], atol=0.03) and np.allclose(q.std(axis=0), 0.1, atol=0.02)


@pytest.mark.parametrize("change, match", [
    ({"vary": [{"key": "goals[3].position", "uniform": [[0, 0, 0], [1, 1, 1]]}]}, r"vary\[0\].key: 'goals\[3\].position' is not a key"),
    ({"vary": [{"key": "goals[0].position", "uniform": [[0, 0], [1, 1]]}]}, r"vary\[0\].uniform: low: expected 3 numbers"),
    ({"vary": [{"key": "goals[0].position", "uniform": [[1, 1, 1], [0, 0, 0]]}]}, r"high must not be below low"),
    ({"vary": [{"key": "initial.q", "normal": {"mean": [0, 0, 0]}}]}, r"vary\[0\].normal: expected \{ mean"),
    ({"vary": [{"key": "robot", "uniform": [0, 1]}]}, r"robot is 'planar3', not a number"),
    ({"vary": [{"key": "tasks[0].radius", "choice": [0.5]}]}, r"tasks\[0\]: expected radius < activation < deactivation"),
    ({"vary": [{"key": "tasks[1].activation", "choice": [0.05], "uniform": [0, 1]}]}, r"exactly one of"),
    ({"vary": [{"key": "tasks[1].activation", "choice": [0.5]}]}, r"tasks\[1\].deactivation: must be greater than activation"),
    ({"scenario": "nowhere"}, r"scenario: no scenario 'nowhere'"),
    ({"runs": 0}, r"runs: expected an integer >= 1"),
    ({"speed": 3}, r"speed: unknown key"),
])
def test_every_key_is_checked_before_any_run(change, match):
    with pytest.raises(W.SweepError, match=match):
        W.from_dict(dict(SPEC, **change))


def test_the_sweep_writes_its_table_summary_plots_and_reproducible_failures(tmp_path):
    # A short duration: some goals are not reached in time, and those runs fail.
    spec = W.from_dict(dict(SPEC, runs=8, duration=6.0))
    summary = W.run(spec, tmp_path, workers=1)
    rows = table(tmp_path)
    assert [int(r["run"]) for r in rows] == list(range(8))
    assert {"goals[0].position[0]", "initial.q[2]", "tasks[1].activation", "final_position_error", "converged"} <= set(rows[0])
    failed = [r for r in rows if r["ok"] == "False"]
    assert 0 < len(failed) < 8 and summary["failed"] == len(failed)
    assert summary["success_rate"] == pytest.approx(1 - len(failed) / 8)
    assert summary["figures"]["final_position_error"]["runs"] == 8
    assert (tmp_path / "histograms.png").stat().st_size > 1000 and (tmp_path / "success.png").stat().st_size > 1000
    saved = json.loads((tmp_path / "summary.json").read_text())
    assert saved["worst"]["final_position_error"][0]["final_position_error"] == max(
        float(r["final_position_error"]) for r in rows)
    # Each failure is a complete scenario that reproduces the run exactly, from anywhere.
    files = sorted((tmp_path / "failures").glob("run_*.toml"))
    assert [f.stem for f in files] == [f"run_{int(r['run']):04d}" for r in failed]
    _, again = runner.run(S.load(files[0]), plots=False)
    assert again["final_position_error"] == float(failed[0]["final_position_error"])
    assert "did not converge" in files[0].read_text()


def test_a_run_that_raises_is_recorded_and_does_not_stop_the_sweep(tmp_path):
    # Each key loads at every value of its own (the support check), but some runs draw an
    # activation above the deactivation drawn with it, which the scenario loader refuses in that run.
    spec = dict(SPEC, runs=12, vary=[{"key": "tasks[1].activation", "choice": [0.05, 0.14]},
                                     {"key": "tasks[1].deactivation", "choice": [0.1, 0.2]}])
    summary = W.run(W.from_dict(spec), tmp_path, workers=1)
    rows = table(tmp_path)
    raised = [r for r in rows if r["tasks[1].activation"] == "0.14" and r["tasks[1].deactivation"] == "0.1"]
    assert raised and len(rows) == 12
    assert all(r["ok"] == "False" and "tasks[1].deactivation: must be greater than activation" in r["error"] for r in raised)
    assert summary["failed"] >= len(raised) and summary["invalid_draws"] == len(raised)


def test_an_interrupted_sweep_resumes_without_redoing_finished_runs(tmp_path):
    spec = W.from_dict(SPEC)
    W.run(spec, tmp_path, runs=3, workers=1)
    first = table(tmp_path)
    journal = (tmp_path / "runs.jsonl").read_text().splitlines()
    W.run(spec, tmp_path, runs=6, workers=1, resume=True)
    lines = (tmp_path / "runs.jsonl").read_text().splitlines()
    # The header (the sweep's digest), three new runs, the old ones kept as they were.
    assert lines[:4] == journal and len(lines) == 7 and '"digest"' in lines[0]
    assert table(tmp_path)[:3] == first
    fresh = tmp_path / "fresh"
    W.run(spec, fresh, runs=6, workers=1)
    assert table(fresh) == table(tmp_path)


@pytest.mark.ray
def test_tables_are_identical_whatever_the_engine_or_the_workers(tmp_path):
    require("ray", "the Ray engine of kinstack sweep")
    spec = W.from_dict(SPEC)
    W.run(spec, tmp_path / "one", workers=1)
    W.run(spec, tmp_path / "two", workers=2)
    W.run(spec, tmp_path / "ray", workers=2, engine="ray")
    assert table(tmp_path / "one") == table(tmp_path / "two") == table(tmp_path / "ray")
    assert len(table(tmp_path / "one")) == 6


def test_the_cli_runs_a_sweep_file(tmp_path):
    (tmp_path / "s.toml").write_text(W.to_toml(dict(SPEC, runs=2)))
    proc = subprocess.run([str(Path(sys.executable).parent / "kinstack"), "sweep", str(tmp_path / "s.toml"),
                           "--out", str(tmp_path / "out"), "--workers", "1"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "success rate" in proc.stdout and (tmp_path / "out" / "runs.csv").exists()
    bad = subprocess.run([str(Path(sys.executable).parent / "kinstack"), "sweep", str(tmp_path / "nope.toml")],
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 1 and "does not exist" in bad.stderr and "Traceback" not in bad.stderr


SHIPPED_SWEEPS = sorted(p.stem for p in (Path(__file__).resolve().parents[2] / "scenarios" / "sweeps").glob("*.toml"))


def test_every_sweep_file_is_in_one_folder():
    assert set(SHIPPED_SWEEPS) >= {"flagship", "flagship_tuning", "flagship_robustness", "thruster_failure_robustness"}


@pytest.mark.parametrize("name", SHIPPED_SWEEPS)
def test_the_shipped_sweeps_load_and_their_runs_are_complete_scenarios(name):
    path = Path(__file__).resolve().parents[2] / "scenarios" / "sweeps" / f"{name}.toml"
    spec = W.load(path)
    assert spec.runs >= 200
    data = spec.scenario_for(3)
    S.from_dict(data, S.LoadContext(name), spec.scenario_path.parent)  # every run's scenario loads
    if name == "flagship_robustness":  # one draw for both copies of the rock
        assert data["obstacles"][0]["center"] == data["tasks"][1]["center"] == spec.draws(3)["obstacles[0].center"]
        assert data["obstacles"][0]["radius"] == data["tasks"][1]["radius"]
        # the water current is drawn, and the run's vehicle is in it
        assert data["current"]["steady"] == spec.draws(3)["current.steady"] != [0.0, 0.0, 0.0]
        assert S.from_dict(data, S.LoadContext(name), spec.scenario_path.parent).base.current.steady.tolist() == data["current"]["steady"]


def test_a_list_of_keys_takes_one_draw_and_every_key_is_checked():
    spec = W.from_dict(dict(SPEC, vary=[{"key": ["tasks[0].rate", "tasks[1].rate"], "uniform": [0.1, 0.4]}]))
    for i in range(5):
        data, drawn = spec.scenario_for(i), spec.draws(i)["tasks[0].rate"]
        assert data["tasks"][0]["rate"] == data["tasks"][1]["rate"] == drawn and 0.1 <= drawn <= 0.4
    with pytest.raises(W.SweepError, match=r"'tasks\[9\].radius' is not a key"):
        W.from_dict(dict(SPEC, vary=[{"key": ["tasks[0].radius", "tasks[9].radius"], "choice": [0.1]}]))


def test_set_gives_every_run_the_same_value_and_is_checked():
    spec = W.from_dict(dict(SPEC, set={"simulation.tolerance": 0.05, "tasks[0].center": [0.3, 1.0, 0.0]}))
    for i in range(3):
        data = spec.scenario_for(i)
        assert data["simulation"]["tolerance"] == 0.05 and data["tasks"][0]["center"] == [0.3, 1.0, 0.0]
    assert "#   set simulation.tolerance = 0.05" in spec.scenario_text(1)
    # a key the file leaves at its default may be set; the loader names a key that does not exist
    assert W.from_dict(dict(SPEC, set={"controller.saturation": "priority"})).scenario_for(0)["controller"]["saturation"] == "priority"
    with pytest.raises(W.SweepError, match=r"simulation.speed: unknown key; valid keys here: control_rate"):
        W.from_dict(dict(SPEC, set={"simulation.speed": 1.0}))
    with pytest.raises(W.SweepError, match=r"set.nowhere.speed: 'nowhere.speed' is not a key"):
        W.from_dict(dict(SPEC, set={"nowhere.speed": 1.0}))
    with pytest.raises(W.SweepError, match=r"set.tasks\[0\].center: .* not of its shape"):
        W.from_dict(dict(SPEC, set={"tasks[0].center": [0.3, 1.0]}))


TUNE = dict(SPEC, runs=8, duration=12.0, objective="min_obstacle_clearance",
            vary=[{"key": "tasks[0].activation", "uniform": [0.12, 0.19]}, {"key": "tasks[0].rate", "uniform": [0.05, 0.5]}])


def _best_by_hand(rows, key):
    ok = [r for r in rows if r["ok"] == "True" and r[key] != ""]
    return max(ok, key=lambda r: float(r[key]))


def test_tuning_finds_the_best_run_and_writes_its_scenario(tmp_path):
    spec = W.from_dict(TUNE)
    assert spec.direction == "maximize"  # a min_* figure is raised by default
    summary = W.run(spec, tmp_path, workers=1)
    rows = table(tmp_path)
    values = [float(r["min_obstacle_clearance"]) for r in rows]
    assert max(values) - min(values) > 1e-3  # the parameters matter, so there is something to tune
    best = summary["tuning"]["best"]
    by_hand = _best_by_hand(rows, "min_obstacle_clearance")
    assert best["run"] == int(by_hand["run"]) and best["value"] == pytest.approx(float(by_hand["min_obstacle_clearance"]))
    assert best["ok"] and best["parameters"] == spec.draws(best["run"])
    tops = [t["value"] for t in summary["tuning"]["top"] if t["ok"]]
    assert tops == sorted(tops, reverse=True)
    # best.toml is the best run's complete scenario: running it gives the best value again
    sc = S.load(tmp_path / "best.toml")
    assert sc.tasks[0].activation_distance == pytest.approx(best["parameters"]["tasks[0].activation"])
    _, again = runner.run(sc, plots=False)
    assert again["min_obstacle_clearance"] == pytest.approx(best["value"], abs=1e-12)
    assert (tmp_path / "objective.png").stat().st_size > 10000
    worst = W.run(W.from_dict(dict(TUNE, direction="minimize")), tmp_path / "min", workers=1)["tuning"]["best"]
    assert worst["value"] == pytest.approx(min(float(r["min_obstacle_clearance"]) for r in rows if r["ok"] == "True"))


@pytest.mark.ray
def test_tuning_on_ray_runs_a_ray_tune_experiment_with_the_same_trials(tmp_path):
    require("ray.tune", "the Ray Tune engine of kinstack sweep's tuning mode")
    spec = W.from_dict(TUNE)
    local = W.run(spec, tmp_path / "local", workers=2)
    on_ray = W.run(spec, tmp_path / "ray", workers=2, engine="ray")
    assert table(tmp_path / "local") == table(tmp_path / "ray")
    assert on_ray["tuning"]["best"] == local["tuning"]["best"]
    assert any((tmp_path / "ray" / "tune").iterdir())  # Tune's own experiment folder


@pytest.mark.parametrize("change, match", [
    ({"objective": "speed"}, r"objective: expected a figure of the runs, one of: final_position_error"),
    ({"objective": "final_position_error", "direction": "down"}, r"direction: expected \"maximize\" or \"minimize\""),
    ({"direction": "minimize"}, r"direction: needs an objective"),
])
def test_the_objective_is_checked(change, match):
    with pytest.raises(W.SweepError, match=match):
        W.from_dict(dict(SPEC, **change))
    assert W.from_dict(dict(SPEC, objective="final_position_error")).direction == "minimize"


def test_the_parquet_table_is_the_csv_table_with_types(tmp_path):
    pq = require("pyarrow.parquet", "the sweep's runs.parquet")
    summary = W.run(W.from_dict(dict(SPEC, runs=4)), tmp_path, workers=1)
    assert summary["tables"] == ["runs.csv", "runs.parquet"]
    parquet = pq.read_table(tmp_path / "runs.parquet").to_pylist()
    rows = table(tmp_path)
    assert [r["run"] for r in parquet] == [0, 1, 2, 3]
    assert parquet[0]["converged"] in (True, False) and isinstance(parquet[0]["final_position_error"], float)
    for p, c in zip(parquet, rows):
        for k, v in c.items():
            assert (p[k] is None and v == "") or str(p[k]) == v or float(p[k]) == pytest.approx(float(v), rel=1e-15), k


def test_the_cli_sets_a_key_for_every_run_and_prints_the_best(tmp_path):
    (tmp_path / "t.toml").write_text(W.to_toml(dict(TUNE, runs=3)))
    exe = str(Path(sys.executable).parent / "kinstack")
    proc = subprocess.run([exe, "sweep", str(tmp_path / "t.toml"), "--out", str(tmp_path / "out"), "--workers", "1",
                           "--set", "controller.saturation=priority", "--set", "simulation.tolerance=0.05"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "best min_obstacle_clearance (maximize)" in proc.stdout and "best.toml" in proc.stdout
    best = S.load(tmp_path / "out" / "best.toml")
    assert best.controller.saturation == "priority" and best.tolerance == 0.05
    bad = subprocess.run([exe, "sweep", str(tmp_path / "t.toml"), "--set", "controller.saturation"],
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 1 and "expected KEY=VALUE" in bad.stderr and "Traceback" not in bad.stderr
