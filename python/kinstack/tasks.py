"""Tasks of the priority stack (C++ classes; see each class for frames and units).

Equality tasks: :class:`Position`, :class:`Orientation`, :class:`Pose`, :class:`JointPosition`,
:class:`Configuration`, :class:`BasePosition`, :class:`BaseHeading`.
Set tasks: :class:`JointLimit`, :class:`Obstacle`.
Subclass :class:`Task` to write a task in Python.
"""

from kinstack._core.tasks import (
    BaseHeading,
    BasePosition,
    Configuration,
    EqualityTask,
    JointLimit,
    JointPosition,
    Obstacle,
    Orientation,
    Pose,
    Position,
    Task,
)

__all__ = [
    "BaseHeading",
    "BasePosition",
    "Configuration",
    "EqualityTask",
    "JointLimit",
    "JointPosition",
    "Obstacle",
    "Orientation",
    "Pose",
    "Position",
    "Task",
]
