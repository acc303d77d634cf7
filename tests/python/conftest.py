"""Shared fixtures: the robots of urdf/, random states, finite differences."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

import kinstack

ROOT = Path(__file__).resolve().parents[2]
URDF_DIR = ROOT / "urdf"

# (file, tip) of every robot in urdf/; tests iterate over all of them.
URDF_ROBOTS = {
    "girona500_arm": ("girona500_arm.urdf", "ee"),
    "arm7": ("arm7.urdf", "tcp"),
    "kobuki_swift": ("kobuki_swift.urdf", "ee"),
    "youbot": ("youbot.urdf", "ee"),
    "car_arm": ("car_arm.urdf", "ee"),
    "planar3": ("planar3.urdf", "ee"),
    "thruster_auv_arm": ("thruster_auv_arm.urdf", "ee"),
    "bluerov2_alpha": ("bluerov2_alpha.urdf", "jaws"),
    "multirotor_arm": ("multirotor_arm.urdf", "ee"),
}

BASE_PRESETS = ["fixed", "unicycle", "planar", "girona500", "floating"]


def require(module: str, why: str):
    """Imports an oracle or tool a test depends on. Missing, the test skips on a developer's
    machine but fails where KINSTACK_REQUIRE_TEST_DEPS=1 (.ci/run sets it): an oracle test must
    never pass by not running."""
    import importlib
    import os
    import warnings

    try:
        with warnings.catch_warnings():  # as pytest.importorskip: a dependency's own import warnings
            warnings.simplefilter("ignore")
            return importlib.import_module(module)
    except ImportError:
        message = f"{module} is not installed ({why}; scripts/bootstrap.sh --test installs it)"
        if os.environ.get("KINSTACK_REQUIRE_TEST_DEPS") == "1":
            pytest.fail(message, pytrace=False)
        pytest.skip(message)


def example_robot_urdf(relative: str) -> Path:
    """A URDF of example-robot-data (a test dependency, installed with cmeel under site-packages),
    e.g. ``"ur_description/urdf/ur5_robot.urdf"``; missing, the test skips, or fails in CI."""
    import os

    cmeel = require("cmeel", "example-robot-data's install prefix")
    path = Path(cmeel.__file__).resolve().parent.parent / "cmeel.prefix" / "share" / "example-robot-data" / "robots" / relative
    if not path.exists():
        message = f"example-robot-data is not installed ({path} missing; scripts/bootstrap.sh --test installs it)"
        pytest.fail(message) if os.environ.get("KINSTACK_REQUIRE_TEST_DEPS") == "1" else pytest.skip(message)
    return path


def load_generator():
    """urdf/generate.py as a module (its DH tables and URDF writer)."""
    spec = importlib.util.spec_from_file_location("kinstack_urdf_generate", URDF_DIR / "generate.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def load(name: str, base="fixed") -> kinstack.Robot:
    path, tip = URDF_ROBOTS[name]
    return kinstack.Robot.from_urdf(str(URDF_DIR / path), tip, base=base)


def random_state(robot: kinstack.Robot, rng: np.random.Generator):
    """A random eta with non-zero roll and pitch, and q inside the joint limits."""
    eta = np.concatenate([rng.uniform(-2, 2, 3), rng.uniform(-0.6, 0.6, 2), rng.uniform(-math.pi, math.pi, 1)])
    lim = np.clip(robot.joint_limits, -math.pi, math.pi)
    q = rng.uniform(lim[:, 0], lim[:, 1])
    return eta, q


def rotation_log(R: np.ndarray) -> np.ndarray:
    """Rotation vector (axis * angle) of R, for angles well below pi."""
    c = np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)
    angle = math.acos(c)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if angle < 1e-12:
        return 0.5 * w
    return angle / (2.0 * math.sin(angle)) * w


def rpy_matrix(roll, pitch, yaw):
    cr, sr, cp, sp, cy, sy = map(float, (np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)))
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def motion(robot: kinstack.Robot, eta, zeta):
    """d(eta)/dt and dq/dt under the quasi-velocities zeta, written out from the conventions alone:
    a base rate moves its RPY angle, a body-frame linear velocity moves the base along the body
    axis R[:, k], a joint rate moves its joint."""
    R = rpy_matrix(*eta[3:])
    d_eta = np.zeros(6)
    for k, axis in enumerate(robot.base_axes):
        if axis in ("roll", "pitch", "yaw"):
            d_eta[3 + ("roll", "pitch", "yaw").index(axis)] += zeta[k]
        else:
            d_eta[:3] += R[:, "xyz".index(axis)] * zeta[k]
    return d_eta, np.asarray(zeta, dtype=float)[robot.n_base:]


def rate(robot: kinstack.Robot, sigma, eta, q, zeta, h: float = 1e-6) -> np.ndarray:
    """The tests' one finite-difference helper: the central difference of sigma(eta, q) along the
    motion zeta (motion()). sigma returns a vector (or a number), a rotation matrix (its rate is
    the angular velocity, world axes), or a (vector, rotation) pair (both, stacked)."""
    d_eta, d_q = motion(robot, eta, zeta)
    plus, minus = sigma(eta + h * d_eta, q + h * d_q), sigma(eta - h * d_eta, q - h * d_q)
    if isinstance(plus, tuple):
        return np.concatenate([(plus[0] - minus[0]) / (2 * h), rotation_log(plus[1] @ minus[1].T) / (2 * h)])
    plus, minus = np.asarray(plus, dtype=float), np.asarray(minus, dtype=float)
    if plus.shape == (3, 3):
        return rotation_log(plus @ minus.T) / (2 * h)
    return (np.atleast_1d(plus) - np.atleast_1d(minus)) / (2 * h)


def finite_difference_jacobian(robot: kinstack.Robot, eta, q, h: float = 1e-6) -> np.ndarray:
    """The tip's (6, dof) Jacobian [linear; angular], world axes, by rate() along each quasi-velocity."""
    def pose(e, qq):
        T = robot.ee_pose(e, qq)
        return T[:3, 3], T[:3, :3]

    return np.column_stack([rate(robot, pose, eta, q, np.eye(robot.dof)[col], h) for col in range(robot.dof)])


SLOW_MARKERS = ("build", "ray", "browser", "fuzz", "ros2")


def pytest_collection_modifyitems(config, items):
    for item in items:
        if any(item.get_closest_marker(m) for m in SLOW_MARKERS):
            item.add_marker(pytest.mark.slow)
        # Under pytest-xdist (scripts/test.sh), tests that start a Ray cluster or list this
        # machine's listening sockets run on one worker, one after the other: two clusters at
        # once share 2 cores, and a socket listing would see the other worker's servers.
        if item.get_closest_marker("ray") or item.module.__name__.endswith("test_network_scope"):
            item.add_marker(pytest.mark.xdist_group("network"))


@pytest.fixture
def rng():
    return np.random.default_rng(20261212)
