"""kinstack: task-priority kinematic control of vehicle-manipulator systems.

Conventions (see README, "Conventions"): world frame {W}, base body frame {B};
``eta = [x, y, z, roll, pitch, yaw]`` [m, rad] with ``R = Rz(yaw) Ry(pitch) Rx(roll)``;
twists ``[v; w]`` (linear, then angular) in world axes; quasi-velocities
``zeta = [base rates in base_axes order; joint rates]``.
"""

from kinstack._core import (
    Batch,
    Capsule,
    CommandCycle,
    Error,
    FileError,
    HierarchicalSolver,
    InvalidArgumentError,
    KinematicsData,
    LevelReport,
    ModelError,
    MultiRateScheduler,
    NonFiniteError,
    Plane,
    Robot,
    Shape,
    ShapeError,
    Sphere,
    TaskPriority,
    __version__,
    export_model_header,
    solve,
)
from kinstack import tasks
from kinstack.robots import load_robot, urdf_path

__all__ = [
    "Batch",
    "Capsule",
    "CommandCycle",
    "Error",
    "FileError",
    "HierarchicalSolver",
    "InvalidArgumentError",
    "KinematicsData",
    "LevelReport",
    "ModelError",
    "MultiRateScheduler",
    "NonFiniteError",
    "Plane",
    "Robot",
    "Shape",
    "ShapeError",
    "Sphere",
    "TaskPriority",
    "__version__",
    "export_model_header",
    "solve",
    "tasks",
    "load_robot",
    "urdf_path",
]

# The pure-Python submodules, imported on first use (`kinstack.runner.run(...)` works after a plain
# `import kinstack`, which stays quick: matplotlib is loaded only by the plots).
_SUBMODULES = ("bases", "cli", "collision", "dynamics", "experiments", "export", "files", "geometry", "plots", "runner",
               "scenario", "sim", "sweep")


def __getattr__(name):
    if name in _SUBMODULES:
        import importlib

        return importlib.import_module(f"kinstack.{name}")
    raise AttributeError(f"module 'kinstack' has no attribute '{name}'")


def __dir__():
    return sorted(list(globals()) + list(_SUBMODULES))
