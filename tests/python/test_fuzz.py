"""Short, bounded runs of the fuzzers (tests/fuzz/); the README gives the long-run command."""

from __future__ import annotations

import shutil
import subprocess
import sys

import pytest

from conftest import ROOT, require

require("atheris", "the fuzzer")


@pytest.mark.parametrize(
    "target, seeds",
    [("fuzz_urdf.py", ["urdf/*.urdf", "tests/fuzz/seeds/*.urdf"]),
     ("fuzz_scenario.py", ["scenarios/*.toml", "tests/fuzz/seeds/*.toml"]),
     ("fuzz_sweep.py", ["scenarios/sweeps/*.toml", "tests/fuzz/seeds/sweep_*.toml"])],
)
def test_fuzzer_finds_no_crash_in_a_bounded_run(tmp_path, target, seeds):
    corpus = tmp_path / "corpus"
    corpus.mkdir()
    for pattern in seeds:
        for seed in ROOT.glob(pattern):
            shutil.copy(seed, corpus)
    proc = subprocess.run(
        [sys.executable, str(ROOT / "tests" / "fuzz" / target), "-runs=4000", "-timeout=10", "-seed=1", str(corpus)],
        capture_output=True, text=True, timeout=600, cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr[-4000:]
    assert "Done 4000 runs" in proc.stderr
