"""URDFs whose root link is called ``world`` (the UR5 and xArm7 of example-robot-data): the world
is not a link of the robot, so the chain starts at its child (the fixed joint as a mount) and no
exported frame is its own parent."""

from __future__ import annotations

import json
import numpy as np
import pytest

import kinstack
from conftest import example_robot_urdf
from kinstack import export as E
from kinstack import scenario as S
from kinstack.runner import run as run_scenario


ROBOTS = {"ur5": ("ur_description/urdf/ur5_robot.urdf", "tool0", "base_link"),
          "xarm7": ("xarm_description/urdf/xarm7.urdf", "link_eef", "link_base")}


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_a_world_root_is_taken_as_a_fixed_mount(name):
    relative, tip, first = ROBOTS[name]
    path = example_robot_urdf(relative)
    assert '<link name="world"/>' in path.read_text()
    robot = kinstack.Robot.from_urdf(path, tip)
    assert "world" not in robot.frame_names and robot.frame_names[0] == first
    assert repr(robot).startswith(f"<kinstack.Robot {first} -> {tip}")
    # The same kinematics as the chain loaded from the robot's own root (the world joint is the identity here).
    same = kinstack.Robot.from_urdf(path, tip, root=first)
    q = np.linspace(-0.5, 0.5, robot.n_joints)
    assert np.allclose(robot.ee_pose(np.zeros(6), q), same.ee_pose(np.zeros(6), q), atol=1e-15)
    # Asked for on purpose, the world link is still a root.
    assert kinstack.Robot.from_urdf(path, tip, root="world").frame_names[0] == "world"


def test_a_world_joint_with_an_offset_becomes_the_mount():
    xml = ('<robot name="r"><link name="world"/><link name="base"/><link name="ee"/>'
           '<joint name="w" type="fixed"><parent link="world"/><child link="base"/><origin xyz="1 2 3" rpy="0 0 0.5"/></joint>'
           '<joint name="j" type="revolute"><parent link="base"/><child link="ee"/><origin xyz="0.5 0 0"/><axis xyz="0 0 1"/>'
           '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>')
    robot = kinstack.Robot.from_urdf_string(xml, "ee")
    rooted = kinstack.Robot.from_urdf_string(xml, "ee", root="world")
    assert robot.frame_names == ["body", "base", "ee"] and "world" not in robot.frame_names
    for q in (np.array([0.3]), np.array([-0.7])):
        assert np.allclose(robot.ee_pose(np.zeros(6), q), rooted.ee_pose(np.zeros(6), q), atol=1e-14)


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_no_exported_frame_is_its_own_parent(name, tmp_path):
    from mcap.reader import make_reader

    relative, tip, first = ROBOTS[name]
    path = example_robot_urdf(relative)
    text = f'robot = {{ urdf = "{path}", tip = "{tip}" }}\n[initial]\n[[tasks]]\ntype = "position"\n[[goals]]\noffset = [0.05, 0, 0]\n' \
           '[simulation]\nduration = 0.2\n'
    sc = S.loads(text, source=f"<{name}>")
    run_scenario(sc, out_dir=tmp_path, plots=False)
    with E.to_mcap(tmp_path).open("rb") as f:
        tf = [json.loads(m.data) for _, c, m in make_reader(f).iter_messages() if c.topic == "/tf"]
    pairs = {(t["parent_frame_id"], t["child_frame_id"]) for msg in tf for t in msg["transforms"]}
    assert pairs and all(p != c for p, c in pairs) and {p for p, _ in pairs} == {"world"}


def test_a_link_called_world_below_the_root_moves_the_world_frame_id():
    assert E.world_frame_id(["base", "ee"]) == "world"
    assert E.world_frame_id(["base", "world", "world_0"]) == "world_1"
