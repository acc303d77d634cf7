"""The code blocks of the README and of the documentation site's pages (docs/site/*.md) run as
written, from the repository root: every Python block, every TOML scenario block, the command
lines of the command-line sections. (The C++ blocks: ctest installed_package_example.)"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np

import pytest

from conftest import ROOT

PAGES = [ROOT / "README.md", *sorted((ROOT / "docs" / "site").glob("*.md"))]
TEXT = {page.relative_to(ROOT).as_posix(): page.read_text() for page in PAGES}


def _blocks(language: str) -> list[tuple[str, str]]:
    """(``page:index``, code) of every block of that language, in page order."""
    return [(f"{page}:{i}", code) for page, text in TEXT.items()
            for i, code in enumerate(re.findall(r"```" + language + r"\n(.*?)```", text, re.S))]


BLOCKS = _blocks("python")


@pytest.mark.parametrize("where, code", BLOCKS, ids=[w for w, _ in BLOCKS])
def test_python_block_runs(where, code):
    proc = subprocess.run([sys.executable, "-"], input=code, capture_output=True, text=True, cwd=ROOT,
                          timeout=300, env=os.environ | {"MPLBACKEND": "Agg"})
    assert proc.returncode == 0, f"Python block {where} failed:\n{code}\n{proc.stderr[-3000:]}"


def test_the_readme_and_the_pages_have_python_examples():
    assert any(w.startswith("README.md:") for w, _ in BLOCKS)
    assert len(BLOCKS) >= 4


def test_the_readme_example_reaches_its_goal():
    code = next(c for w, c in BLOCKS if w.startswith("README.md:"))
    out = subprocess.run([sys.executable, "-"], input=code, capture_output=True, text=True, cwd=ROOT, timeout=300).stdout
    assert float(re.search(r"tip error ([0-9.]+) m", out).group(1)) < 0.01, out


TOML_BLOCKS = _blocks("toml")
# The whole-body block is a fragment: it runs inside this minimal scenario of the ROV.
ROV = """robot = "bluerov2_alpha"
[base]
model = "floating"
[initial]
eta = [0.0, 0.0, 3.0, 0.0, 0.0, 0.0]
q = [0.0, 0.8, -0.9, 0.0]
"""


@pytest.mark.parametrize("where, text", TOML_BLOCKS, ids=[w for w, _ in TOML_BLOCKS])
def test_toml_block_loads_and_runs(where, text):
    from kinstack import runner
    from kinstack import scenario as S

    if "robot =" not in text:
        text = ROV + text + '[[tasks]]\ntype = "position"\n[simulation]\nduration = 0.5\n'
    sc = S.loads(text, source=f"toml block {where}", base_dir=ROOT)
    log, summary = runner.run(sc, duration=0.5)
    assert np.isfinite(log.zeta).all() and summary["max_joint_limit_violation"] == 0.0


ALL_TEXT = "\n".join(TEXT.values())


def test_cli_lines_run(tmp_path):
    block = re.search(r"```\n(kinstack list.*?)```", ALL_TEXT, re.S).group(1)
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
    block = re.search(r"```\n(" + re.escape(first) + r".*?)```", ALL_TEXT, re.S).group(1)
    return [line.split("#")[0].strip() for line in block.strip().splitlines()]


def test_sweep_and_export_lines_run(tmp_path):
    exe = str(Path(sys.executable).parent / "kinstack")
    sweep = _cli_block("kinstack sweep")[0].split()
    assert sweep[:3] == ["kinstack", "sweep", "scenarios/sweeps/flagship.toml"]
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
