"""Tasks of the priority stack (C++ classes; see each class for sigma, J, frames and units).

Equality tasks: :class:`Position`, :class:`Orientation`, :class:`Pose` (on the tip or any link
frame, ``frame=``), :class:`AxisAlignment`, :class:`JointPosition`, :class:`Posture`,
:class:`BasePosition`, :class:`BaseHeading`.
Set tasks: :class:`JointLimit`, :class:`Obstacle` (the lecture's), and the one-row set tasks on
any body (:class:`ScalarSetTask`): :class:`Clearance`, :class:`Altitude`,
:class:`HorizontalAttitude`, :class:`ToolAxisTilt`, :class:`Manipulability`,
:class:`FieldOfView`, :class:`Reach`.
Subclass :class:`Task` to write a task in Python.
"""

from __future__ import annotations

from collections.abc import Iterable

from kinstack._core import Shape
from kinstack._core.tasks import (
    Altitude,
    AxisAlignment,
    BaseHeading,
    BasePosition,
    Clearance,
    EqualityTask,
    FieldOfView,
    HorizontalAttitude,
    JointLimit,
    JointPosition,
    Manipulability,
    Obstacle,
    Orientation,
    Pose,
    Position,
    Posture,
    Reach,
    ScalarSetTask,
    Task,
    ToolAxisTilt,
)


def clearances(robot, bodies, obstacles, activation: float, deactivation: float, rate: float = 1.0) -> list[Clearance]:
    """One :class:`Clearance` task per (body, obstacle) pair.

    Args:
        robot: the :class:`kinstack.Robot` (checks that every body's link exists, so that a typo
            fails here rather than when the controller is built).
        bodies: robot bodies (:class:`kinstack.Sphere` / :class:`kinstack.Capsule` with a frame).
        obstacles: world shapes, or robot bodies for self-collision pairs.
        activation, deactivation: [m], ``0 < activation < deactivation``.
        rate: [m/s].

    Pairs of a shape with itself, and of two bodies on the same rigid part of the robot (whose
    distance cannot change), are left out.
    """
    bodies, obstacles = _shapes(bodies, "bodies"), _shapes(obstacles, "obstacles")
    parts = {}
    for s in bodies + obstacles:
        if s.frame is not None:
            parts[id(s)] = robot.frame_part(s.frame)
    made = []
    for b in bodies:
        for o in obstacles:
            if o is b or (o.frame is not None and parts[id(o)] == parts[id(b)]):
                continue
            made.append(Clearance(b, o, activation, deactivation, rate))
    return made


def _shapes(items, what) -> list:
    if isinstance(items, Shape):
        return [items]
    if not isinstance(items, Iterable):
        from kinstack._core import InvalidArgumentError

        raise InvalidArgumentError(f"clearances: {what} must be a shape or a list of shapes, received {items!r}")
    items = list(items)
    for s in items:
        if not isinstance(s, Shape):
            from kinstack._core import InvalidArgumentError

            raise InvalidArgumentError(f"clearances: {what} must be kinstack shapes, received {s!r}")
    return items


__all__ = [
    "Altitude",
    "AxisAlignment",
    "BaseHeading",
    "BasePosition",
    "Clearance",
    "EqualityTask",
    "FieldOfView",
    "HorizontalAttitude",
    "JointLimit",
    "JointPosition",
    "Manipulability",
    "Obstacle",
    "Orientation",
    "Pose",
    "Position",
    "Posture",
    "Reach",
    "ScalarSetTask",
    "Task",
    "ToolAxisTilt",
    "clearances",
]
