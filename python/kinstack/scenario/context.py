"""What the scenario loader checks values with: :class:`LoadContext` names the file (or the
sweep run) in every error, and :class:`ScenarioError` is what it raises."""

from __future__ import annotations

import math

import numpy as np

from kinstack._core import InvalidArgumentError


class ScenarioError(InvalidArgumentError):
    """A scenario file is invalid; the message names the file and the key."""


class LoadContext:
    """Checks the values of one scenario source (a file, a string, a sweep's run): every failure
    raises :class:`ScenarioError` with ``scenario SOURCE: KEY: what was expected and received``."""

    def __init__(self, source: str):
        self.source = source

    def fail(self, key: str, message: str):
        raise ScenarioError(f"scenario {self.source}: {key}: {message}")

    def table(self, value, key, allowed: dict[str, bool]):
        """Checks a table: `allowed` maps key -> required."""
        if not isinstance(value, dict):
            self.fail(key, f"expected a table, received {type(value).__name__}")
        for k in value:
            if k not in allowed:
                self.fail(f"{key}.{k}" if key else k, f"unknown key; valid keys here: {', '.join(sorted(allowed))}")
        for k, required in allowed.items():
            if required and k not in value:
                self.fail(f"{key}.{k}" if key else k, "missing required key")
        return value

    def number(self, value, key, minimum=None, exclusive=False):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(key, f"expected a number, received {value!r}")
        value = self._float(value, key)
        if not math.isfinite(value):
            self.fail(key, f"expected a finite number, received {value}")
        if minimum is not None and (value < minimum or (exclusive and value == minimum)):
            self.fail(key, f"expected a number {'>' if exclusive else '>='} {minimum}, received {value}")
        return value

    def vector(self, value, key, size=None):
        if not isinstance(value, list) or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            self.fail(key, f"expected an array of numbers, received {value!r}")
        if size is not None and len(value) != size:
            self.fail(key, f"expected {size} numbers, received {len(value)}")
        arr = np.array([self._float(v, key) for v in value], dtype=float)
        if not np.isfinite(arr).all():
            self.fail(key, "expected finite numbers")
        return arr

    def _float(self, value, key) -> float:
        try:
            return float(value)
        except OverflowError:  # a TOML integer beyond any double
            self.fail(key, f"an integer of {value.bit_length()} bits is too large for a number (at most about 1.8e308)")

    def string(self, value, key, choices=None):
        if not isinstance(value, str):
            self.fail(key, f"expected a string, received {value!r}")
        if choices is not None and value not in choices:
            self.fail(key, f"unknown value {value!r}; expected one of: {', '.join(sorted(choices))}")
        return value

    def boolean(self, value, key):
        if not isinstance(value, bool):
            self.fail(key, f"expected true or false, received {value!r}")
        return value


