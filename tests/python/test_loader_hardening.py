"""The URDF loader on hostile input (issue 13): every case gets a clear error, never a crash or a
hang. Cases that used to crash run in a child process, so that a regression shows as a failed
test rather than a dead test run."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import kinstack

LINK = '<link name="{}"/>'
JOINT = '<joint name="{n}" type="{t}"><parent link="{p}"/><child link="{c}"/><axis xyz="0 0 1"/>' \
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'


def urdf(links, joints):
    body = "".join(LINK.format(x) for x in links)
    body += "".join(JOINT.format(n=n, t=t, p=p, c=c) for n, t, p, c in joints)
    return f'<robot name="r">{body}</robot>'


def in_child(code: str, timeout: float = 60.0) -> str:
    """Runs `code` in a fresh interpreter; returns its output (stdout + stderr) and asserts it
    ended normally (no signal)."""
    proc = subprocess.run([sys.executable, "-"], input=textwrap.dedent(code), capture_output=True, text=True,
                          timeout=timeout)
    assert proc.returncode == 0, f"child died with {proc.returncode}: {proc.stderr[-2000:]}"
    return proc.stdout


def load_error(xml: str, tip: str = "c") -> str:
    out = in_child(
        f"""
        import kinstack
        try:
            kinstack.Robot.from_urdf_string({xml!r}, {tip!r})
            print("LOADED")
        except kinstack.ModelError as e:
            print("ModelError:", e)
        """
    )
    return out.strip()


def test_a_link_with_two_parents_is_named():
    xml = urdf("abc", [("j1", "revolute", "a", "b"), ("j2", "revolute", "b", "c"), ("j3", "revolute", "c", "b")])
    out = load_error(xml)
    assert out.startswith("ModelError:") and "link 'b' has two parents, 'a' (joint 'j1') and 'c' (joint 'j3')" in out


def test_a_joint_from_a_link_to_itself_is_named():
    out = load_error(urdf("ab", [("j1", "revolute", "a", "b"), ("self", "revolute", "b", "b")]), tip="b")
    assert "joint 'self' connects link 'b' to itself" in out


def test_a_cycle_without_second_parents_is_named():
    # r -> z is a tree; x -> y -> x is a cycle beside it (each link has one parent).
    xml = urdf("rzxy", [("j1", "revolute", "r", "z"), ("j2", "revolute", "x", "y"), ("j3", "revolute", "y", "x")])
    out = load_error(xml, tip="z")
    assert "the joints form a cycle through the links" in out and "'x'" in out and "'y'" in out


@pytest.mark.parametrize("n", [7000, 20000])
def test_long_chains_load(n):
    links = [f"l{i}" for i in range(n + 1)]
    joints = [(f"f{i}", "fixed", links[i], links[i + 1]) for i in range(n - 1)] + [("q", "revolute", links[n - 1], links[n])]
    out = in_child(
        f"""
        import numpy as np, kinstack
        r = kinstack.Robot.from_urdf_string({urdf(links, joints)!r}, "l{n}")
        print(r.n_joints, r.ee_pose(np.zeros(6), np.zeros(1)).shape)
        """,
        timeout=120,
    )
    assert out.split() == ["1", "(4,", "4)"]


def test_deeply_nested_xml_is_refused_before_parsing():
    xml = '<robot name="r"><link name="a"/>' + "<x>" * 100000 + "</x>" * 100000 + "</robot>"
    out = load_error(xml, tip="a")
    assert "XML nested more than 100 elements deep" in out


def test_shallow_unknown_elements_still_parse():
    # Nesting within the limit (and comments, CDATA, quoted '>' in attributes) is not refused.
    xml = ('<?xml version="1.0"?><!-- a > b --><robot name="r"><link name="a"><visual><geometry><box size="1 1 1"/>'
           '</geometry></visual></link><link name="b"/><joint name="j" type="revolute"><parent link="a"/><child link="b"/>'
           '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
           '<gazebo reference="a"><![CDATA[<<<]]><material value="x>y"/></gazebo></robot>')
    robot = kinstack.Robot.from_urdf_string(xml, "b")
    assert robot.n_joints == 1


def test_files_that_are_not_regular_files_are_refused(tmp_path):
    with pytest.raises(kinstack.FileError, match="is a directory, not a file"):
        kinstack.Robot.from_urdf(str(tmp_path), "ee")
    with pytest.raises(kinstack.FileError, match="not a regular file"):
        kinstack.Robot.from_urdf("/dev/zero", "ee")
    fifo = tmp_path / "pipe.urdf"
    os.mkfifo(fifo)
    out = in_child(
        f"""
        import kinstack
        try:
            kinstack.Robot.from_urdf({str(fifo)!r}, "ee")
        except kinstack.FileError as e:
            print("FileError:", e)
        """,
        timeout=30,
    )
    assert "not a regular file" in out
    with pytest.raises(kinstack.FileError, match="contains a NUL character"):
        kinstack.Robot.from_urdf(str(tmp_path / "a.urdf") + "\0tail", "ee")
    big = tmp_path / "big.urdf"
    with open(big, "wb") as f:
        f.truncate((64 << 20) + 1)
    with pytest.raises(kinstack.FileError, match="more than the 67108864 accepted"):
        kinstack.Robot.from_urdf(big, "ee")


def test_path_like_and_root_arguments():
    path = kinstack.urdf_path("arm7")
    assert isinstance(path, Path)
    assert kinstack.Robot.from_urdf(path, "tcp").n_joints == 7
    with pytest.raises(kinstack.InvalidArgumentError, match="root must be a link name"):
        kinstack.Robot.from_urdf(path, "tcp", root=5)
    with pytest.raises(kinstack.InvalidArgumentError, match="path must be a str or an os.PathLike"):
        kinstack.Robot.from_urdf(b"bytes.urdf", "tcp")
