"""Rotations and the pose integration shared by the base models, the simulator, the scenario
loader and the viewer: the bottom of kinstack's Python layers (it imports only numpy and
:mod:`kinstack.fixed_order`).

Conventions (README, "Conventions"): a base pose ``eta = (x, y, z, roll, pitch, yaw)`` is the
body frame's position [m] and roll-pitch-yaw angles [rad] in the world frame; a body twist
``(v, w)`` is expressed in the body frame [m/s, rad/s].
"""

from __future__ import annotations

import math

import numpy as np

from kinstack.fixed_order import matmul, matvec, norm


def rotation_rpy(roll, pitch, yaw) -> np.ndarray:
    """Rotation matrix of roll, pitch, yaw [rad] about the fixed x, y, z axes (Z-Y-X Euler, as in
    URDF's ``rpy``): ``R = Rz(yaw) Ry(pitch) Rx(roll)``; maps body-frame vectors into the parent
    frame."""
    cr, sr, cp, sp, cy, sy = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch), math.cos(yaw), math.sin(yaw)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def rpy_from_rotation(R, yaw_hint=0.0) -> tuple[float, float, float]:
    """Roll, pitch, yaw [rad] of a rotation matrix, the inverse of :func:`rotation_rpy`, with yaw
    moved by whole turns to the one closest to ``yaw_hint`` (so that a logged yaw is continuous).
    Near pitch = +-pi/2 (gimbal lock) roll and yaw are not separable and come out ill-conditioned:
    roll from ``R[2, 1:]``, yaw from the first column."""
    pitch = math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0]))
    roll = math.atan2(R[2, 1], R[2, 2])
    yaw = math.atan2(R[1, 0], R[0, 0])
    yaw += 2 * math.pi * round((yaw_hint - yaw) / (2 * math.pi))  # keep yaw continuous
    return roll, pitch, yaw


def exp_so3(w) -> np.ndarray:
    """Rotation matrix ``exp([w])`` of a rotation vector ``w`` [rad] (Rodrigues' formula)."""
    angle = norm(w)
    K = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    if angle < 1e-12:
        return np.eye(3) + K
    return np.eye(3) + math.sin(angle) / angle * K + matmul((1 - math.cos(angle)) / angle**2 * K, K)


def integrate_pose(eta, v_body, w_body, dt):
    """Pose after dt [s] under a constant body twist, exactly (the SE(3) exponential):
    R' = R exp([w] dt), p' = p + R V(w dt) v dt with V = I + (1 - cos a)/a^2 K + (a - sin a)/a^3 K^2.
    The products are summed in a fixed order (:mod:`kinstack.fixed_order`), so that every
    machine, and the C++ simulator, gives the same numbers."""
    R = rotation_rpy(*eta[3:])
    phi = np.asarray(w_body, dtype=float) * dt
    a = norm(phi)
    K = np.array([[0, -phi[2], phi[1]], [phi[2], 0, -phi[0]], [-phi[1], phi[0], 0]])
    if a < 1e-9:
        V = np.eye(3) + 0.5 * K
    else:
        V = np.eye(3) + (1 - math.cos(a)) / a**2 * K + matmul((a - math.sin(a)) / a**3 * K, K)
    out = np.empty(6)
    out[:3] = eta[:3] + matvec(matmul(R, V), np.asarray(v_body, dtype=float)) * dt
    out[3:] = rpy_from_rotation(matmul(R, exp_so3(phi)), yaw_hint=eta[5])
    return out
