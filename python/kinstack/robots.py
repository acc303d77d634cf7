"""The robot descriptions shipped with kinstack (the URDFs of the repository's ``urdf/``)."""

from __future__ import annotations

from pathlib import Path

from kinstack._core import Robot

_URDF_DIR = Path(__file__).resolve().parent / "urdf"

#: name -> (URDF file, tip link, base preset) of each shipped robot.
ROBOTS = {
    "girona500_arm": ("girona500_arm.urdf", "ee", "girona500"),
    "bluerov2_alpha": ("bluerov2_alpha.urdf", "jaws", "floating"),
    "multirotor_arm": ("multirotor_arm.urdf", "ee", "girona500"),
    "arm7": ("arm7.urdf", "tcp", "fixed"),
    "kobuki_swift": ("kobuki_swift.urdf", "ee", "unicycle"),
    "youbot": ("youbot.urdf", "ee", "planar"),
    "car_arm": ("car_arm.urdf", "ee", "unicycle"),
    "planar3": ("planar3.urdf", "ee", "fixed"),
    "thruster_auv_arm": ("thruster_auv_arm.urdf", "ee", "girona500"),
}


#: The shipped robots whose world frame is NED (z down): the underwater vehicles.
Z_DOWN_ROBOTS = {"girona500_arm", "thruster_auv_arm", "bluerov2_alpha"}


def urdf_path(name: str) -> Path:
    """Path of a shipped URDF, by robot name (``"girona500_arm"``) or file name."""
    file = ROBOTS[name][0] if name in ROBOTS else name
    path = _URDF_DIR / file
    if not path.is_file():
        from kinstack._core import InvalidArgumentError

        raise InvalidArgumentError(f"unknown robot {name!r}; shipped robots: {', '.join(sorted(ROBOTS))}")
    return path


def load_robot(name: str, base: str | tuple[str, ...] | None = None) -> Robot:
    """A shipped robot with its default tip and base preset (``base`` overrides the preset)."""
    if name not in ROBOTS:
        from kinstack._core import InvalidArgumentError

        raise InvalidArgumentError(f"unknown robot {name!r}; shipped robots: {', '.join(sorted(ROBOTS))}")
    file, tip, preset = ROBOTS[name]
    return Robot.from_urdf(str(_URDF_DIR / file), tip, base=preset if base is None else base)
