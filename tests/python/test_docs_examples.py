"""The README's Python examples run as written (from the repository root)."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np

import pytest

from conftest import ROOT

BLOCKS = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_readme_python_block_runs(index):
    proc = subprocess.run([sys.executable, "-"], input=BLOCKS[index], capture_output=True, text=True, cwd=ROOT,
                          timeout=300, env=os.environ | {"MPLBACKEND": "Agg"})
    assert proc.returncode == 0, f"README Python block {index} failed:\n{BLOCKS[index]}\n{proc.stderr[-3000:]}"


def test_the_readme_has_python_examples():
    assert len(BLOCKS) >= 3


TOML_BLOCKS = re.findall(r"```toml\n(.*?)```", (ROOT / "README.md").read_text(), re.S)
# The whole-body block is a fragment: it runs inside this minimal scenario of the ROV.
ROV = """robot = "bluerov2_alpha"
[base]
model = "floating"
[initial]
eta = [0.0, 0.0, 3.0, 0.0, 0.0, 0.0]
q = [0.0, 0.8, -0.9, 0.0]
"""


@pytest.mark.parametrize("index", range(len(TOML_BLOCKS)))
def test_readme_toml_block_loads_and_runs(index):
    from kinstack import runner
    from kinstack import scenario as S

    text = TOML_BLOCKS[index]
    if "robot =" not in text:
        text = ROV + text + '[[tasks]]\ntype = "position"\n[simulation]\nduration = 0.5\n'
    sc = S.loads(text, source=f"README toml block {index}", base_dir=ROOT)
    log, summary = runner.run(sc, duration=0.5)
    assert np.isfinite(log.zeta).all() and summary["max_joint_limit_violation"] == 0.0


def test_readme_cli_lines_run(tmp_path):
    block = re.search(r"```\n(kinstack list.*?)```", (ROOT / "README.md").read_text(), re.S).group(1)
    lines = [line.split("#")[0].strip() for line in block.strip().splitlines()]
    assert lines[0] == "kinstack list" and lines[-1] == "kinstack demo"
    exe = Path(sys.executable).parent / "kinstack"
    for line in lines:
        args = line.split()[1:]
        if args[0] == "run":  # shortened, into a temporary folder
            args = ["run", args[1], "--out", str(tmp_path / "out"), "--duration", "1.0"]
        proc = subprocess.run([str(exe), *args], capture_output=True, text=True, cwd=tmp_path, timeout=300)
        assert "Traceback" not in proc.stderr, (line, proc.stderr)
        if args[0] == "run":  # 1 s is too short to converge: exit 1, with the summary written
            assert "converged:" in proc.stdout and (tmp_path / "out" / "summary.json").exists(), proc.stdout
        else:
            assert proc.returncode == 0 and proc.stdout.strip(), (line, proc.stderr)
            assert args[0] != "list" or "uvms_intervention" in proc.stdout


def _cli_block(first: str) -> list[str]:
    block = re.search(r"```\n(" + re.escape(first) + r".*?)```", (ROOT / "README.md").read_text(), re.S).group(1)
    return [line.split("#")[0].strip() for line in block.strip().splitlines()]


def test_readme_sweep_and_export_lines_run(tmp_path):
    exe = str(Path(sys.executable).parent / "kinstack")
    sweep = _cli_block("kinstack sweep")[0].split()
    assert sweep[:3] == ["kinstack", "sweep", "examples/sweeps/flagship.toml"]
    out = tmp_path / "sweep"
    args = [exe, *sweep[1:3], "--out", str(out), "--runs", "2", "--workers", "1"]  # shortened
    proc = subprocess.run(args, capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert proc.returncode == 0 and "success rate" in proc.stdout, proc.stderr
    lines = _cli_block("kinstack run flagship --out out/flagship --view")
    run_dir = tmp_path / "flagship"
    subprocess.run([exe, "run", "flagship", "--out", str(run_dir), "--duration", "1.0", "--no-plots"],
                   capture_output=True, text=True, cwd=ROOT, timeout=300)
    for line in lines:
        words = line.split()
        if words[1] != "export":  # the viewer lines serve until stopped (tests/python/test_viewer.py)
            continue
        words = [str(run_dir) if w == "out/flagship" else w for w in words]
        proc = subprocess.run([exe, *words[1:]], capture_output=True, text=True, cwd=ROOT, timeout=300)
        assert proc.returncode == 0, (line, proc.stderr)
    assert (run_dir / "log.mcap").stat().st_size > 0 and (run_dir / "log.csv").stat().st_size > 0
