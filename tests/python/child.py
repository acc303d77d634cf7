"""Runs test code in a fresh interpreter, for cases that used to crash or hang: a regression then
fails its test (a signal, a timeout) instead of killing the test run."""

from __future__ import annotations

import subprocess
import sys
import textwrap


def in_child(code: str, timeout: float = 60.0) -> str:
    """Runs ``code`` (dedented) in a new Python; returns its standard output and asserts that it
    ended normally (exit status 0, no signal) within ``timeout`` seconds."""
    proc = subprocess.run([sys.executable, "-"], input=textwrap.dedent(code), capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, f"child died with {proc.returncode}: {proc.stderr[-2000:]}"
    return proc.stdout
