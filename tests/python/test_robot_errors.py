"""Bad input to the robot model: a clear kinstack exception naming the problem."""

from __future__ import annotations

import numpy as np
import pytest

import kinstack
from conftest import URDF_DIR, load

ARM7 = str(URDF_DIR / "arm7.urdf")


def test_error_family():
    assert issubclass(kinstack.FileError, kinstack.Error) and issubclass(kinstack.FileError, OSError)
    assert issubclass(kinstack.ModelError, ValueError)
    assert issubclass(kinstack.ShapeError, kinstack.InvalidArgumentError)
    assert issubclass(kinstack.NonFiniteError, ValueError)


def test_missing_file(tmp_path):
    path = tmp_path / "missing.urdf"
    with pytest.raises(kinstack.FileError, match="missing.urdf"):
        kinstack.Robot.from_urdf(str(path), "ee")


def test_directory_instead_of_file(tmp_path):
    with pytest.raises(kinstack.Error, match=str(tmp_path)):
        kinstack.Robot.from_urdf(str(tmp_path), "ee")


@pytest.mark.parametrize(
    "text, detail",
    [
        ("<robot name='r'><link name='a'></robot>", "malformed|parse"),
        ("this is not xml", "malformed|parse"),
        ("", "malformed|parse"),
        ("<robot name='r'><link name='a'/><joint name='j' type='revolute'><parent link='a'/><child link='b'/></joint></robot>", "parse"),
        ("<robot name='r'><link name='a'/><link name='b'/><joint name='j' type='screw'><parent link='a'/><child link='b'/></joint></robot>", "parse"),
    ],
)
def test_malformed_urdf(tmp_path, text, detail):
    path = tmp_path / "bad.urdf"
    path.write_text(text)
    with pytest.raises(kinstack.ModelError, match=detail) as info:
        kinstack.Robot.from_urdf(str(path), "a")
    assert "bad.urdf" in str(info.value)


def test_unknown_tip_and_root():
    with pytest.raises(kinstack.ModelError, match="no link 'gripper'.*'tcp'"):
        kinstack.Robot.from_urdf(ARM7, "gripper")
    with pytest.raises(kinstack.ModelError, match="no link 'plinth'"):
        kinstack.Robot.from_urdf(ARM7, "tcp", root="plinth")


def test_no_degree_of_freedom():
    with pytest.raises(kinstack.ModelError, match="no degree of freedom"):
        kinstack.Robot.from_urdf(ARM7, "tcp", root="flange")
    # ...but a mobile base alone is a valid model.
    assert kinstack.Robot.from_urdf(ARM7, "tcp", root="flange", base="planar").dof == 3


def test_unsupported_joint_on_chain(tmp_path):
    path = tmp_path / "float.urdf"
    path.write_text(
        "<robot name='r'><link name='a'/><link name='b'/><link name='c'/>"
        "<joint name='free' type='floating'><parent link='a'/><child link='b'/></joint>"
        "<joint name='hinge' type='continuous'><parent link='b'/><child link='c'/><axis xyz='0 0 1'/></joint></robot>"
    )
    with pytest.raises(kinstack.ModelError, match="'free'.*floating"):
        kinstack.Robot.from_urdf(str(path), "c")
    assert kinstack.Robot.from_urdf(str(path), "c", root="b").dof == 1


@pytest.mark.parametrize("base, match", [("hovercraft", "unknown base preset"), (("yaw", "surge"), "unknown base axis \"surge\""),
                                         (("x", "yaw"), "canonical order"), (("x", "x"), "canonical order"), (3, "preset name or a sequence")])
def test_bad_base(base, match):
    with pytest.raises(kinstack.InvalidArgumentError, match=match):
        kinstack.Robot.from_urdf(ARM7, "tcp", base=base)


@pytest.mark.parametrize(
    "eta, q, error, match",
    [
        (np.zeros(5), np.zeros(4), kinstack.ShapeError, r"eta: expected shape \(6,\), received \(5,\)"),
        (np.zeros((6, 1)), np.zeros(4), kinstack.ShapeError, r"eta: expected shape \(6,\), received \(6, 1\)"),
        (np.zeros(6), np.zeros(7), kinstack.ShapeError, r"q: expected shape \(4,\), received \(7,\)"),
        (np.zeros(6), np.zeros(0), kinstack.ShapeError, r"q: expected shape \(4,\), received \(0,\)"),
        (np.array([0, 0, np.nan, 0, 0, 0]), np.zeros(4), kinstack.NonFiniteError, "eta: entry 2 is nan"),
        (np.zeros(6), np.array([0, np.inf, 0, 0]), kinstack.NonFiniteError, "q: entry 1 is inf"),
        (np.zeros(6), np.array([0, 0, -np.inf, 0]), kinstack.NonFiniteError, "q: entry 2 is -inf"),
    ],
)
def test_bad_state(eta, q, error, match):
    robot = load("girona500_arm", "girona500")
    for call in (robot.ee_pose, robot.jacobian):
        with pytest.raises(error, match=match):
            call(eta, q)


def test_state_as_lists_and_ints_is_accepted():
    robot = load("girona500_arm", "girona500")
    np.testing.assert_allclose(robot.ee_pose([0, 0, 0, 0, 0, 0], [0, 0, 0, 0]), robot.ee_pose(np.zeros(6), np.zeros(4)))


def test_non_numeric_state_is_a_type_error():
    robot = load("girona500_arm")
    with pytest.raises(TypeError):
        robot.ee_pose("abcdef", np.zeros(4))


@pytest.mark.parametrize(
    "kwargs, error, match",
    [
        (dict(dh=np.zeros((3, 3))), kinstack.ShapeError, r"dh: expected shape \(m, 4\)"),
        (dict(dh=np.zeros(4)), kinstack.ShapeError, r"dh: expected shape"),
        (dict(dh=np.array([[0, 0, np.nan, 0]])), kinstack.NonFiniteError, "dh: entry"),
        (dict(dh=np.zeros((2, 4)), limits=np.zeros((3, 2))), kinstack.ShapeError, r"limits: expected shape \(2, 2\)"),
        (dict(dh=np.zeros((1, 4)), limits=np.array([[1.0, -1.0]])), kinstack.ModelError, "lower must not exceed upper"),
        (dict(dh=np.zeros((1, 4)), mount=np.zeros((3, 3))), kinstack.ShapeError, r"mount: expected shape \(4, 4\)"),
        (dict(dh=np.zeros((1, 4)), mount=np.diag([1.0, 1.0, 2.0, 1.0])), kinstack.InvalidArgumentError, "not a proper rotation"),
        (dict(dh=np.zeros((1, 4)), mount=np.eye(4) + np.eye(4, k=-3)), kinstack.InvalidArgumentError, "last row"),
        (dict(dh=np.zeros((0, 4))), kinstack.ModelError, "no degree of freedom"),
    ],
)
def test_bad_dh(kwargs, error, match):
    with pytest.raises(error, match=match):
        kinstack.Robot.from_dh(**kwargs)
