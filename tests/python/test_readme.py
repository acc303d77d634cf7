"""The README's Python examples run as written (from the repository root)."""

from __future__ import annotations

import os
import re
import subprocess
import sys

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
