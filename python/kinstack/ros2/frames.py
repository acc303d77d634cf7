"""The frames on the ROS 2 topics and kinstack's own (README, "Conventions").

ROS puts the world ENU and the body FLU (REP 103: x forward, y left, z up; REP 105: ``odom`` ->
``base_link``). kinstack's wheeled and aerial worlds are already so. Its underwater scenarios
(``z_down``) use NED and a body x forward, y right, z down (FRD), as marine robotics does; on the
topics, with ``frames = "rep103"`` (the default), their poses, twists, goals and markers are
converted:

- world: ``p_enu = C_w p_ned`` with ``C_w = [[0, 1, 0], [1, 0, 0], [0, 0, -1]]`` (north -> y, east -> x,
  down -> -z; a proper rotation, 180 deg about (1, 1, 0)/sqrt 2);
- body: ``v_flu = C_b v_frd`` with ``C_b = diag(1, -1, -1)`` (180 deg about x);
- the base's orientation: ``R_enu_flu = C_w R_ned_frd C_b``;
- a goal of the tool (a URDF frame, neither FRD nor FLU): ``R_enu_tool = C_w R_ned_tool``.

``frames = "native"`` leaves every value in the scenario's own frames (a driver that speaks NED).
"""

from __future__ import annotations

import numpy as np

from kinstack._core import InvalidArgumentError
from kinstack.geometry import log_so3, quaternion_wxyz, rotation_from_wxyz, rotation_rpy, rpy_from_rotation

ENU_FROM_NED = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
FLU_FROM_FRD = np.diag([1.0, -1.0, -1.0])
CONVENTIONS = ("rep103", "native")


def quaternion_xyzw(R: np.ndarray) -> np.ndarray:
    """Unit quaternion ``[x, y, z, w]`` (ROS's order, w >= 0) of a rotation matrix
    (:func:`kinstack.geometry.quaternion_wxyz`, reordered)."""
    w, x, y, z = quaternion_wxyz(np.asarray(R, dtype=float))
    return np.array([x, y, z, w])


def rotation_from_quaternion(x: float, y: float, z: float, w: float) -> np.ndarray:
    """Rotation matrix of a quaternion ``(x, y, z, w)`` (ROS's order); it must have a finite,
    non-zero norm (normalised here; InvalidArgumentError otherwise): :func:`kinstack.geometry.rotation_from_wxyz`."""
    return rotation_from_wxyz(w, x, y, z)


class TopicFrames:
    """The conversion between a scenario's frames and those on the topics (module docstring).

    Args:
        z_down: the scenario's world is NED (``Scenario.z_down``).
        convention: ``"rep103"`` (ENU/FLU on the topics) or ``"native"`` (the scenario's frames).
    """

    def __init__(self, z_down: bool, convention: str = "rep103"):
        if convention not in CONVENTIONS:
            raise InvalidArgumentError(f"frames must be one of {CONVENTIONS}, received {convention!r}")
        self.convention = convention
        self.converts = bool(z_down) and convention == "rep103"
        self._w = ENU_FROM_NED if self.converts else np.eye(3)
        self._b = FLU_FROM_FRD if self.converts else np.eye(3)

    # -- the base: pose (eta) and body twist ---------------------------------------------
    def base_pose_to_topic(self, eta) -> tuple[np.ndarray, np.ndarray]:
        """(position, rotation) on the topic of the base pose ``eta = [x, y, z, roll, pitch, yaw]``."""
        eta = np.asarray(eta, dtype=float)
        return self._w @ eta[:3], self._w @ rotation_rpy(*eta[3:]) @ self._b

    def base_pose_from_topic(self, p, R, yaw_hint: float = 0.0) -> np.ndarray:
        """``eta`` of a base pose on the topic (position, rotation matrix); the yaw nearest
        ``yaw_hint`` (continuous across +-pi)."""
        Rn = self._w @ np.asarray(R, dtype=float) @ self._b
        return np.concatenate([self._w @ np.asarray(p, dtype=float), rpy_from_rotation(Rn, yaw_hint)])

    def body_to_topic(self, v) -> np.ndarray:
        """A body-frame vector (linear or angular velocity) on the topic's body frame (and back:
        the conversion is its own inverse)."""
        return self._b @ np.asarray(v, dtype=float)

    body_from_topic = body_to_topic

    # -- world points and the tool's goals -----------------------------------------------
    def point_to_topic(self, p) -> np.ndarray:
        return self._w @ np.asarray(p, dtype=float)

    point_from_topic = point_to_topic

    def goal_from_topic(self, p, R=None) -> np.ndarray:
        """A goal of the tool on the topic as the scenario's (3,) position or (4, 4) pose."""
        if R is None:
            return self.point_from_topic(p)
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = self._w @ np.asarray(R, dtype=float), self.point_from_topic(p)
        return T

    def frame_to_topic(self, T) -> np.ndarray:
        """A world pose (4, 4) of a link (a URDF frame) on the topic's world."""
        out = np.array(T, dtype=float)
        out[:3, :3], out[:3, 3] = self._w @ out[:3, :3], self._w @ out[:3, 3]
        return out


def body_twist_between(eta0, eta1, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """(v, w): the body twist [m/s, rad/s] that moves the pose ``eta0`` to ``eta1`` in ``dt`` [s]
    (the rotation's log over dt, the displacement in eta0's body frame over dt): the twist an
    odometry message gives for a step."""
    if dt <= 0:
        return np.zeros(3), np.zeros(3)
    R0, R1 = rotation_rpy(*eta0[3:]), rotation_rpy(*eta1[3:])
    return R0.T @ (np.asarray(eta1[:3]) - np.asarray(eta0[:3])) / dt, log_so3(R0.T @ R1) / dt
