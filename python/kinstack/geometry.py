"""Rotations and the pose integration shared by the base models, the simulator, the scenario
loader and the viewer: the bottom of kinstack's Python layers (it imports no kinstack module,
only the compiled core, whose one implementation of each it calls: ``cpp/src/integration.cpp``,
``cpp/include/kinstack/rotation.hpp``; the C++ simulator calls the same functions).

Conventions (README, "Conventions"): a base pose ``eta = (x, y, z, roll, pitch, yaw)`` is the
body frame's position [m] and roll-pitch-yaw angles [rad] in the world frame; a body twist
``(v, w)`` is expressed in the body frame [m/s, rad/s].
"""

from __future__ import annotations

import numpy as np

from kinstack import _core


def rotation_rpy(roll, pitch, yaw) -> np.ndarray:
    """Rotation matrix of roll, pitch, yaw [rad] about the fixed x, y, z axes (Z-Y-X Euler, as in
    URDF's ``rpy``): ``R = Rz(yaw) Ry(pitch) Rx(roll)``; maps body-frame vectors into the parent
    frame."""
    return _core.rotation_rpy(float(roll), float(pitch), float(yaw))


def rpy_from_rotation(R, yaw_hint=0.0) -> tuple[float, float, float]:
    """Roll, pitch, yaw [rad] of a rotation matrix, the inverse of :func:`rotation_rpy`, with yaw
    moved by whole turns to the one closest to ``yaw_hint`` (so that a logged yaw is continuous).
    At pitch = +-pi/2 (gimbal lock: ``hypot(R[0, 0], R[1, 0]) < 1e-12``) roll and yaw are not
    separable: roll is 0 and yaw carries the whole turn about the vertical."""
    return _core.rpy_from_rotation(R, float(yaw_hint))


def rpy_rates_to_body_rates(roll, pitch, rates) -> np.ndarray:
    """Body angular velocity ``[p, q, r]`` [rad/s] from the RPY rates ``[roll_dot, pitch_dot,
    yaw_dot]`` [rad/s] for ``R = Rz(yaw) Ry(pitch) Rx(roll)`` (it does not depend on yaw)."""
    return _core.rpy_rates_to_body_rates(float(roll), float(pitch), rates)


def exp_so3(w) -> np.ndarray:
    """Rotation matrix ``exp([w])`` of a rotation vector ``w`` [rad] (Rodrigues' formula)."""
    return _core.exp_so3(w)


def log_so3(R) -> np.ndarray:
    """``log(R)``: the rotation vector (axis times angle, angle in [0, pi]) [rad] of a rotation matrix."""
    return _core.log_so3(R)


def quaternion_wxyz(R) -> tuple[float, float, float, float]:
    """The unit quaternion ``(w, x, y, z)``, ``w >= 0``, of a rotation matrix (the viewer's,
    Foxglove's and MuJoCo's order; ROS's is :func:`kinstack.ros2.frames.quaternion_xyzw`)."""
    return tuple(float(c) for c in _core.quaternion_wxyz(R))


def rotation_from_wxyz(w, x, y, z) -> np.ndarray:
    """The rotation matrix of a quaternion ``(w, x, y, z)``, normalised first; a zero or
    non-finite one is an InvalidArgumentError naming it."""
    return _core.rotation_from_wxyz(float(w), float(x), float(y), float(z))


def align_z(direction) -> np.ndarray:
    """A rotation whose z axis is along ``direction`` (cylinders, planes, camera cones): its x axis
    is ``e_y x z`` normalised (``e_x x z`` when the direction is within 26 degrees of ``e_y``)."""
    return _core.align_z(direction)


def integrate_pose(eta, v_body, w_body, dt) -> np.ndarray:
    """Pose after dt [s] under a constant body twist, exactly (the SE(3) exponential):
    R' = R exp([w] dt), p' = p + R V(w dt) v dt with V = I + (1 - cos a)/a^2 K + (a - sin a)/a^3 K^2.
    The products are summed in a fixed order, so that every machine gives the same numbers; the
    C++ simulator and ``Robot.integrate`` call the same function."""
    return _core.integrate_pose(eta, v_body, w_body, float(dt))
