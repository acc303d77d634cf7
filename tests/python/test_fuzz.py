"""Short, bounded runs of the fuzzers (tests/fuzz/); the README gives the long-run command."""

from __future__ import annotations

import shutil
import subprocess
import sys

import pytest

from conftest import ROOT, require

require("atheris", "the fuzzer")

pytestmark = pytest.mark.fuzz


TARGETS = [("fuzz_urdf.py", ["urdf/*.urdf", "tests/fuzz/seeds/*.urdf"]),
           ("fuzz_scenario.py", ["scenarios/*.toml", "tests/fuzz/seeds/*.toml"]),
           ("fuzz_sweep.py", ["scenarios/sweeps/*.toml", "tests/fuzz/seeds/sweep_*.toml"])]


def _corpus(tmp_path, seeds):
    corpus = tmp_path / "corpus"
    corpus.mkdir()
    for pattern in seeds:
        for seed in ROOT.glob(pattern):
            shutil.copy(seed, corpus)
    return corpus


@pytest.mark.parametrize("target, seeds", TARGETS)
def test_fuzzer_finds_no_crash_in_a_bounded_run(tmp_path, target, seeds):
    corpus = _corpus(tmp_path, seeds)
    proc = subprocess.run(
        [sys.executable, str(ROOT / "tests" / "fuzz" / target), "-runs=4000", "-timeout=10", "-seed=1", str(corpus)],
        capture_output=True, text=True, timeout=600, cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr[-4000:]
    assert "Done 4000 runs" in proc.stderr


@pytest.mark.parametrize("target, seeds", TARGETS)
def test_replay_drives_every_target_with_its_own_mutator(tmp_path, target, seeds):
    # replay.py is what scripts/sanitize.sh runs against the ASan build; a target it cannot drive
    # would only show there.
    corpus = _corpus(tmp_path, seeds)
    proc = subprocess.run(
        [sys.executable, str(ROOT / "tests" / "fuzz" / "replay.py"), str(ROOT / "tests" / "fuzz" / target),
         str(corpus), "--runs", "10", "--seed", "3"],
        capture_output=True, text=True, timeout=600, cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr[-4000:]
    assert f"10 mutants of them through {target}: no failure" in proc.stdout
