"""The optional parts of kinstack (pip extras) imported in one place.

The core never imports them; a feature that needs one calls :func:`require`, which returns the
module or raises an error naming the feature, the missing package and the extra that installs it
(``pip install 'kinstack[EXTRA]'``). ``EXTRAS`` lists, per extra, the modules it provides, and a
test checks it against ``pyproject.toml``.
"""

from __future__ import annotations

import importlib

from kinstack._core import InvalidArgumentError

#: extra -> the top-level modules it installs that kinstack imports.
EXTRAS = {
    "mujoco": ("mujoco",),
    "viewer": ("viser", "mcap"),
    "ray": ("ray",),
    "ros2": ("rclpy", "diagnostic_msgs", "nav_msgs", "visualization_msgs"),
    "rosbag": ("rosbags",),
}


def require(module: str, feature: str, extra: str, error: type[Exception] = InvalidArgumentError):
    """Imports ``module`` (dotted names too), or raises ``error``: "<feature> needs <package>: pip
    install 'kinstack[<extra>]'". ``extra`` must be one of :data:`EXTRAS` and provide the module."""
    top = module.split(".")[0]
    if top not in EXTRAS.get(extra, ()):
        raise ValueError(f"extra {extra!r} does not provide {top!r} (kinstack.extras.EXTRAS)")
    try:
        return importlib.import_module(module)
    except ImportError as e:
        missing = (e.name or module).split(".")[0]
        raise error(f"{feature} needs the {missing} package: pip install 'kinstack[{extra}]'") from None
