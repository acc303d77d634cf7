"""The URDF loader on hostile input: every case gets a clear error, never a crash or a
hang. Cases that used to crash run in a child process, so that a regression shows as a failed
test rather than a dead test run."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from child import in_child

import kinstack

LINK = '<link name="{}"/>'
JOINT = '<joint name="{n}" type="{t}"><parent link="{p}"/><child link="{c}"/><axis xyz="0 0 1"/>' \
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'


def urdf(links, joints):
    body = "".join(LINK.format(x) for x in links)
    body += "".join(JOINT.format(n=n, t=t, p=p, c=c) for n, t, p, c in joints)
    return f'<robot name="r">{body}</robot>'



def load_error(xml: str, tip: str = "c", timeout: float = 60.0) -> str:
    out = in_child(
        f"""
        import kinstack
        try:
            kinstack.Robot.from_urdf_string({xml!r}, {tip!r})
            print("LOADED")
        except kinstack.ModelError as e:
            print("ModelError:", e)
        """,
        timeout=timeout,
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


@pytest.mark.parametrize("xml, tip, expect", [
    # A self-loop hidden from a text scan by spaces around '=' ...
    ('<robot name="r"><link name="l0"/><link name="l1"/>'
     '<joint name="j0" type="revolute"><parent link="l0"/><child link="l1"/><axis xyz="0 0 1"/>'
     '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
     '<joint name="loop" type="revolute"><parent link = "l1"/><child link="l1"/><axis xyz="0 0 1"/>'
     '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>', "l1", "joint 'loop' connects link 'l1' to itself"),
    # ... or by a character entity (&#108; is 'l'),
    ('<robot name="r"><link name="l0"/><link name="l1"/>'
     '<joint name="j0" type="revolute"><parent link="l0"/><child link="l1"/><axis xyz="0 0 1"/>'
     '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
     '<joint name="loop" type="revolute"><parent link="&#108;1"/><child link="l1"/><axis xyz="0 0 1"/>'
     '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>', "l1", "joint 'loop' connects link 'l1' to itself"),
    # and a 3-link cycle beside a tree, its edges spaced and written with entities.
    ('<robot name="r"><link name="r0"/><link name="t"/><link name="a"/><link name="b"/><link name="c"/>'
     '<joint name="j0" type="revolute"><parent link="r0"/><child link="t"/><axis xyz="0 0 1"/>'
     '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
     '<joint name="ab" type="fixed"><parent link = "a"/><child link="b"/></joint>'
     '<joint name="bc" type="fixed"><parent\tlink="&#98;"/><child link="c"/></joint>'
     '<joint name="ca" type="fixed"><parent link="c"/><child link = "&#97;"/></joint></robot>', "t",
     "the joints form a cycle through the links"),
])
def test_loops_hidden_from_a_text_scan_are_found_on_the_parsed_model(xml, tip, expect):
    # These used to hang with memory growing without bound: checked now on urdfdom's joints.
    out = load_error(xml, tip, timeout=30)
    assert out.startswith("ModelError:") and expect in out, out


@pytest.mark.parametrize("prefix", ["</q>" * 40000, "</q>" * 40000 + "<!-- -->", "</robot>" * 1000 + "<x/>" * 10])
def test_stray_closing_tags_cannot_pay_for_deep_nesting(prefix):
    # Stray closing tags used to push the counted depth negative, so that 40,000 levels of real
    # nesting passed the check and crashed the XML parser (SIGSEGV).
    xml = prefix + '<robot name="r"><link name="a"/>' + "<a>" * 40000 + "</a>" * 40000 + "</robot>"
    out = load_error(xml, tip="a")
    assert "XML nested more than 100 elements deep" in out or "could not be parsed" in out, out


CHAIN = """
import kinstack, sys
n = int(sys.argv[1])
xml = ['<robot name="r">'] + [f'<link name="l{i}"/>' for i in range(n + 1)]
xml += [f'<joint name="f{i}" type="fixed"><parent link="l{i}"/><child link="l{i + 1}"/></joint>' for i in range(n - 1)]
xml += [f'<joint name="q" type="revolute"><parent link="l{n - 1}"/><child link="l{n}"/><axis xyz="0 0 1"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>']
xml += ['<link name="stray"/>'] if sys.argv[2] == "two_roots" else []
try:
    r = kinstack.Robot.from_urdf_string("".join(xml) + "</robot>", f"l{n}")
    print(r.n_joints, len(r.frame_names))
except kinstack.ModelError as e:
    print("ModelError:", e)
"""


def chain(n: int, variant: str = "") -> str:
    proc = subprocess.run([sys.executable, "-c", CHAIN, str(n), variant or "-"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, f"child died with {proc.returncode}: {proc.stderr[-2000:]}"
    return proc.stdout.strip()


def test_a_long_chain_loads_in_linear_time_and_too_many_links_are_refused():
    # The frame-name check compared every pair (40,000 links took 8.6 s; 300,000 did not finish in
    # 900 s): a hash set now. Bounded by the child's timeout, not timed.
    assert chain(29_000) == "1 29001"
    # urdfdom frees a chain recursively, one stack frame per link: 200,000 links overflowed the
    # stack (SIGSEGV) when a parse failed (two roots here) and when the model was released.
    for n, variant in ((300_000, ""), (200_000, "two_roots")):
        assert "has more than 30000 links; real robots have a few hundred" in chain(n, variant)
    assert "ModelError:" in chain(20_000, "two_roots")  # below the bound, a failed parse frees its chain safely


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


def one_joint_urdf(origin="0 0 0.1", axis="0 0 1", kind="revolute"):
    return ('<robot name="r"><link name="a"/><link name="b"/>'
            f'<joint name="j" type="{kind}"><parent link="a"/><child link="b"/><origin xyz="{origin}"/>'
            f'<axis xyz="{axis}"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>')


@pytest.mark.parametrize("axis", ["0 0 0", "1e-320 0 0", "1e-13 0 0"])
def test_a_zero_or_denormal_joint_axis_names_the_joint(axis):
    with pytest.raises(kinstack.ModelError, match=r"joint 'j' has a zero or non-finite axis"):
        kinstack.Robot.from_urdf_string(one_joint_urdf(axis=axis), "b")


@pytest.mark.parametrize("origin", ["1e308 0 0", "0 -1e7 0"])
def test_offsets_that_would_overflow_are_refused_at_load_time(origin):
    with pytest.raises(kinstack.ModelError, match=r"joint 'j' has an origin offset of .* at most 1e6 m"):
        kinstack.Robot.from_urdf_string(one_joint_urdf(origin=origin), "b")
    with pytest.raises(kinstack.ModelError, match="beyond the 1e6 m a robot model may have"):
        kinstack.Robot.from_dh(np.array([[0.0, 0.0, 1e308, 0.0]]))


def test_obstacle_distance_does_not_overflow():
    robot = kinstack.Robot.from_urdf_string(one_joint_urdf(), "b")
    far = kinstack.tasks.Obstacle([1.4e200, 0.0, 0.0], 0.1, 0.2, 0.3)
    ctrl = kinstack.TaskPriority(robot, [far, kinstack.tasks.JointPosition(0, 0.5)])
    zeta = ctrl.update(np.zeros(6), np.zeros(1))
    assert np.isfinite(zeta).all()
    assert far.distance == pytest.approx(1.4e200, rel=1e-12)


def test_task_and_controller_arguments_get_clear_errors():
    import numpy as np

    robot = kinstack.load_robot("arm7")
    assert kinstack.tasks.JointLimit(np.int64(1), 0.05, 0.1).name.startswith("joint_limit")
    with pytest.raises(kinstack.InvalidArgumentError, match="joint index must be between 0"):
        kinstack.tasks.JointLimit(2**40, 0.05, 0.1)
    with pytest.raises(kinstack.NonFiniteError, match="lower limit must be finite"):
        kinstack.tasks.JointLimit(1, 0.05, 0.1, lower=float("nan"), upper=1.0)
    ctrl = kinstack.TaskPriority(robot, [kinstack.tasks.Posture(np.zeros(7))], max_velocity=np.float32(0.5))
    assert np.abs(ctrl.update(np.zeros(6), np.ones(7))).max() <= 0.5 + 1e-12
    with pytest.raises(kinstack.InvalidArgumentError, match='max_velocity must be a number, one per DOF, None or "urdf", received "fast"'):
        kinstack.TaskPriority(robot, [kinstack.tasks.Posture(np.zeros(7))], max_velocity="fast")
