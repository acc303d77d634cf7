"""A sweep file: its keys (scenario.schema), the draws of its [[vary]] tables, and their checks.
Part of :mod:`kinstack.sweep`."""

from __future__ import annotations

import copy
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from kinstack.scenario import (SCENARIO_DIR, TOP_KEYS, LoadContext, ScenarioError, _parse_toml, get_key, list_scenarios,
                               parse_key, set_key)
from kinstack.scenario import from_dict as scenario_from_dict
from kinstack._core import InvalidArgumentError
from kinstack.scenario.schema import SWEEP_KEYS, VARY_DISTRIBUTIONS, VARY_KEYS
from kinstack.sweep.toml_writer import _toml_value, to_toml


# The scalar figures of a run (runner.summarize) an objective can name, besides min_clearance[TASK].
FIGURES = ("final_position_error", "min_obstacle_clearance", "max_joint_limit_violation", "min_altitude", "max_tilt",
           "min_manipulability", "max_view_angle", "base_path_length", "tip_path_length", "time_to_converge",
           "goals_reached", "max_speed")
DIRECTIONS = ("maximize", "minimize")
SUCCESS = ("converged", "expectations", "no_error")
MAX_RUNS = 1_000_000  # runs of one sweep (the journal and the table hold every run)
MAX_RANGE_VALUES = 10**12  # values of one range = [start, stop, step] (drawn by index, never listed)
MAX_SWEEP_BYTES = 1 << 20  # a sweep file, like a scenario, is a few kB
JOURNAL_FORMAT = 1  # the first line of runs.jsonl: {"kinstack_sweep": JOURNAL_FORMAT, "digest": ...}


class SweepError(InvalidArgumentError):
    """A sweep file that cannot run: names the file and the key."""


@dataclass
class Vary:
    key: str  # the first key (the name of the draw in runs.csv)
    kind: str
    spec: object
    path: list = field(default_factory=list)  # the key parsed: table names and list indices
    also: list = field(default_factory=list)  # the parsed paths of further keys that take the same draw
    offset_of: list | None = None  # a parsed key: the draw is added to that key's value in the run

    def apply(self, data: dict, drawn):
        """Writes a draw into a scenario table (its keys; an offset added to ``offset_of``'s value
        there); returns the value written."""
        value = drawn
        if self.offset_of is not None:
            base = _get(data, self.offset_of)
            value = [float(b) + float(d) for b, d in zip(base, drawn)] if isinstance(base, list) else float(base) + float(drawn)
        for path in [self.path, *self.also]:
            _set(data, path, copy.deepcopy(value))
        return value

    def draw(self, rng: np.random.Generator):
        if self.kind == "uniform":
            lo, hi = self.spec
            return _like(lo, rng.uniform(np.asarray(lo, float), np.asarray(hi, float)))
        if self.kind == "normal":
            return _like(self.spec["mean"], rng.normal(np.asarray(self.spec["mean"], float), np.asarray(self.spec["std"], float)))
        if self.kind == "choice":
            return copy.deepcopy(self.spec[int(rng.integers(len(self.spec)))])
        start, _, step = (float(x) for x in self.spec)
        return round(start + int(rng.integers(_range_count(self.spec))) * step, 12)  # no list: any count


@dataclass
class Sweep:
    """A parsed, checked sweep (see the module's docstring)."""

    scenario_path: Path
    scenario: dict  # the scenario's TOML, as parsed
    runs: int
    seed: int
    vary: list
    duration: float | None = None
    success: str = "converged"
    source: str = "<sweep>"
    fixed: list = field(default_factory=list)  # [set]: (key, parsed path, value), the same in every run
    objective: str | None = None  # tuning: the figure to optimise over the runs
    direction: str = "maximize"

    def draws(self, i: int) -> dict:
        """The parameters of run ``i``, from ``(seed, i)`` only."""
        rng = np.random.default_rng([self.seed, i])
        return {v.key: v.draw(rng) for v in self.vary}

    def scenario_for(self, i: int) -> dict:
        """The complete scenario of run ``i`` (a TOML table)."""
        data = copy.deepcopy(self.scenario)
        for _, path, value in self.fixed:
            _set(data, path, copy.deepcopy(value))
        draws = self.draws(i)
        for v in self.vary:  # in file order, so that an offset adds to its key's value in this run
            v.apply(data, draws[v.key])
        if self.duration is not None:
            data.setdefault("simulation", {})["duration"] = self.duration
        robot = data.get("robot")
        if isinstance(robot, dict) and isinstance(robot.get("urdf"), str) and not Path(robot["urdf"]).is_absolute():
            # so that the scenario runs from anywhere (a failure file in DIR/failures)
            robot["urdf"] = str((self.scenario_path.parent / robot["urdf"]).resolve())
        data["name"] = f"{data.get('name', self.scenario_path.stem)}_run_{i:04d}"
        return data

    def scenario_text(self, i: int, comment: str = "") -> str:
        head = f"# Run {i} of the sweep {self.source} (seed {self.seed}), drawn:\n"
        for k, v in self.draws(i).items():
            head += f"#   {k} = {_toml_value(v)}\n"
        for k, _, v in self.fixed:
            head += f"#   set {k} = {_toml_value(v)}\n"
        if comment:
            head += "".join(f"# {line}\n" for line in comment.splitlines())
        return head + to_toml(self.scenario_for(i))


def _like(template, values: np.ndarray):
    return [float(x) for x in values] if isinstance(template, list) else float(values)


def _range_count(spec) -> int:
    """How many values ``range = [start, stop, step]`` holds (stop exclusive), computed, not listed."""
    start, stop, step = (float(x) for x in spec)
    n = int(math.floor((stop - start) / step + 1e-9))
    return max(n, 0) + (1 if start + n * step < stop - 1e-12 else 0)


# Scenario keys as written in the file (table.key, array[index].key): the scenario module's.
_parse_key, _get, _set = parse_key, get_key, set_key


def _read_toml(path: Path, what: str) -> dict:
    """A TOML file through the scenario loader's guards: a regular file of at most
    ``MAX_SWEEP_BYTES``, UTF-8, nested at most ``scenario.MAX_TOML_DEPTH`` levels."""
    from kinstack.files import read_text

    text = read_text(path, what, MAX_SWEEP_BYTES)
    try:
        return _parse_toml(text, LoadContext(f"'{path}'"))
    except ScenarioError as e:
        raise SweepError(str(e).replace("scenario ", f"{what} ", 1)) from None


def load(path, overrides: dict | None = None) -> Sweep:
    """Reads and checks a sweep file (see the module's docstring); ``overrides`` (scenario key ->
    value) are added to its ``[set]`` table (``kinstack sweep --set KEY=VALUE``)."""
    path = Path(path)
    spec = _read_toml(path, "sweep")
    if overrides:
        if not isinstance(spec.get("set", {}), dict):
            raise SweepError(f"sweep '{path}': set: expected a table")
        spec["set"] = {**spec.get("set", {}), **overrides}
    return from_dict(spec, base_dir=path.parent, source=f"'{path}'")


def from_dict(spec: dict, base_dir=".", source: str = "<sweep>") -> Sweep:
    """Checks a sweep given as a table (the sweep file's TOML, parsed)."""

    def fail(key, message):
        raise SweepError(f"sweep {source}: {key}: {message}")

    for k in spec:
        if k not in SWEEP_KEYS:
            fail(k, f"unknown key; valid keys: {', '.join(sorted(SWEEP_KEYS))}")
    for k, required in SWEEP_KEYS.items():
        if required and k not in spec:
            fail(k, "missing required key")
    name = spec["scenario"]
    if not isinstance(name, str):
        fail("scenario", f"expected a shipped scenario's name or a .toml path, received {name!r}")
    scenario_path = Path(base_dir) / name if name.endswith(".toml") else SCENARIO_DIR / f"{name}.toml"
    if not scenario_path.is_file():
        fail("scenario", f"no scenario {name!r} (shipped: {', '.join(list_scenarios())})")
    scenario = _read_toml(scenario_path, "scenario")
    runs, seed = spec.get("runs", 100), spec.get("seed", 0)
    for k, v in (("runs", runs), ("seed", seed)):
        if isinstance(v, bool) or not isinstance(v, int) or v < (1 if k == "runs" else 0):
            fail(k, f"expected an integer >= {1 if k == 'runs' else 0}, received {v!r}")
    if runs > MAX_RUNS:
        fail("runs", f"{runs} runs is more than the {MAX_RUNS} a sweep accepts (split it, or sweep fewer values)")
    if seed >= 2**63:
        fail("seed", f"expected an integer below 2**63, received {seed}")
    duration = spec.get("duration")
    fixed_keys = spec.get("set") if isinstance(spec.get("set"), dict) else {}
    varied_keys = [k for v in spec["vary"] if isinstance(v, dict) for k in (v.get("key") if isinstance(v.get("key"), list) else [v.get("key")])] \
        if isinstance(spec["vary"], list) else []
    if duration is not None and ("simulation.duration" in fixed_keys or "simulation.duration" in varied_keys):
        fail("duration", "the sweep's duration would override the simulation.duration that [set] or [[vary]] gives; keep one")
    if duration is not None and (isinstance(duration, bool) or not isinstance(duration, (int, float)) or not duration > 0):
        fail("duration", f"expected a number of seconds > 0, received {duration!r}")
    success = spec.get("success", "converged")
    if success not in SUCCESS:
        fail("success", f"expected one of {', '.join(SUCCESS)}, received {success!r}")
    if not isinstance(spec["vary"], list) or not spec["vary"]:
        fail("vary", "expected a non-empty array of tables ([[vary]])")
    vary = []
    for n, v in enumerate(spec["vary"]):
        where = f"vary[{n}]"
        if not isinstance(v, dict) or "key" not in v:
            fail(where, "expected a table with 'key' and one distribution")
        kinds = [k for k in v if k in VARY_DISTRIBUTIONS]
        extra = [k for k in v if k not in VARY_KEYS]
        if len(kinds) != 1 or extra:
            fail(where, f"expected 'key' and exactly one of {', '.join(VARY_DISTRIBUTIONS)}, received {', '.join(v)}")
        keys, kind = v["key"], kinds[0]
        keys = keys if isinstance(keys, list) else [keys]  # several keys: one draw for all (a shape used twice)
        if not keys or not all(isinstance(k, str) for k in keys):
            fail(f"{where}.key", f"expected a scenario key or a list of them, received {v['key']!r}")
        paths = []
        nominal = spec.get("set", {}) if isinstance(spec.get("set", {}), dict) else {}
        for key in keys:
            try:
                path = _parse_key(key)
                # A key the file leaves at its default takes the nominal value [set] gives it (the
                # loader checks it): "mujoco.buoyancy" = 1.0 in [set], drawn around it in [[vary]].
                current = nominal[key] if key in nominal and _absent(scenario, path) else _get(scenario, path)
            except (ValueError, KeyError, IndexError, TypeError):
                fail(f"{where}.key", f"{key!r} is not a key of the scenario {scenario_path.name} "
                                     "(write it as in the file: table.key, array[index].key; a key the file "
                                     "leaves at its default needs its nominal value in [set])")
            _check_distribution(fail, f"{where}.{kind}", kind, v[kind], current, key)
            paths.append(path)
        offset = None
        if "offset_of" in v:  # the draw is an offset from another key's value (a capsule's end from its other end)
            try:
                offset = _parse_key(v["offset_of"]) if isinstance(v["offset_of"], str) else None
                base = _get(scenario, offset) if offset is not None else None
            except (ValueError, KeyError, IndexError, TypeError):
                base = None
            if offset is None or base is None:
                fail(f"{where}.offset_of", f"{v['offset_of']!r} is not a key of the scenario {scenario_path.name}")
            if isinstance(base, list) != isinstance(current, list) or (isinstance(base, list) and len(base) != len(current)):
                fail(f"{where}.offset_of", f"{v['offset_of']} is {base!r}, not of the shape of {keys[0]} ({current!r})")
        vary.append(Vary(keys[0], kind, v[kind], paths[0], paths[1:], offset))
    fixed = []
    for key, value in spec.get("set", {}).items() if isinstance(spec.get("set", {}), dict) else fail("set", "expected a table"):
        try:
            path = _parse_key(key)
            if len(path) == 2 and isinstance(path[0], str) and path[0] in TOP_KEYS and path[0] not in scenario:
                fixed.append((key, path, value))  # a key of a table the file leaves out ([mujoco]; the loader checks it)
                continue
            parent = _get(scenario, path[:-1])
            if isinstance(path[-1], str) and isinstance(parent, dict) and path[-1] not in parent:
                fixed.append((key, path, value))  # a key the file leaves at its default (the loader checks it)
                continue
            current = _get(scenario, path)
        except (ValueError, KeyError, IndexError, TypeError):
            fail(f"set.{key}", f"{key!r} is not a key of the scenario {scenario_path.name} "
                               "(write it as in the file: table.key, array[index].key, quoted)")
        if isinstance(current, list) != isinstance(value, list) or (isinstance(value, list) and len(value) != len(current)):
            fail(f"set.{key}", f"{key} is {current!r} in the scenario; received {value!r}, which is not of its shape")
        fixed.append((key, path, value))
    objective, direction = spec.get("objective"), spec.get("direction")
    if objective is None and direction is not None:
        fail("direction", "needs an objective")
    if objective is not None:
        clearance = [t["name"] if "name" in t else None for t in scenario.get("tasks", []) if t.get("type") == "clearance"]
        valid = FIGURES + tuple(f"min_clearance[{n}]" for n in clearance if n)
        if not isinstance(objective, str) or not (objective in FIGURES or re.fullmatch(r"min_clearance\[.+\]", objective)):
            fail("objective", f"expected a figure of the runs, one of: {', '.join(valid)}; received {objective!r}")
        if direction is None:  # the least clearance or margin is to be raised, errors and lengths lowered
            direction = "maximize" if objective.startswith("min_") or objective == "goals_reached" else "minimize"
        if direction not in DIRECTIONS:
            fail("direction", f"expected \"maximize\" or \"minimize\", received {direction!r}")
    sweep = Sweep(scenario_path, scenario, runs, seed, vary, None if duration is None else float(duration), success, source,
                  fixed, objective, direction or "maximize")
    _check_support(sweep, fail)
    return sweep


def _absent(scenario: dict, path) -> bool:
    """Whether the last key of `path` is missing from a table the scenario has (or from a
    top-level table it lacks)."""
    parent = scenario
    for p in path[:-1]:
        if isinstance(parent, dict) and isinstance(p, str) and p not in parent and p == path[0]:
            return True
        parent = parent[p]
    return isinstance(parent, dict) and isinstance(path[-1], str) and path[-1] not in parent


def _support(v: Vary) -> list:
    """The values at the edges of a draw's support: low and high of a uniform, every choice, the
    first and last value of a range (a normal has none: it is checked at mean +- 3 std)."""
    if v.kind == "uniform":
        return [copy.deepcopy(v.spec[0]), copy.deepcopy(v.spec[1])]
    if v.kind == "choice":
        return copy.deepcopy(v.spec)
    if v.kind == "range":
        start, _, step = (float(x) for x in v.spec)
        return [start, round(start + (_range_count(v.spec) - 1) * step, 12)]
    mean, std = np.asarray(v.spec["mean"], float), np.asarray(v.spec["std"], float)
    return [_like(v.spec["mean"], mean - 3 * std), _like(v.spec["mean"], mean + 3 * std)]


def _check_support(sweep: Sweep, fail) -> None:
    """Every draw's support against the scenario loader, before any run: each [[vary]] at each
    edge of its support (the others at the file's values) must give a scenario that loads, so
    that a range beyond a constraint (an activation above its deactivation) is an error naming
    the key and the value, not runs failed as if the controller had. Draws of several keys
    together can still meet a constraint between them: those runs are counted as invalid draws,
    apart from control failures."""
    for n, v in enumerate(sweep.vary):
        for value in _support(v)[:MAX_SUPPORT_CHECKS]:
            data = copy.deepcopy(sweep.scenario)
            for _, path, fixed in sweep.fixed:
                _set(data, path, copy.deepcopy(fixed))
            value = v.apply(data, value)
            if sweep.duration is not None:
                data.setdefault("simulation", {})["duration"] = sweep.duration
            try:
                scenario_from_dict(data, LoadContext(f"{sweep.scenario_path.name} with {v.key} = {_toml_value(value)}"), sweep.scenario_path.parent)
            except ScenarioError as e:
                edge = "a value of its normal's mean +- 3 std" if v.kind == "normal" else "the edge of its support"
                fail(f"vary[{n}].{v.kind}", f"at {v.key} = {_toml_value(value)} ({edge}) the scenario does not load: {e}")


MAX_SUPPORT_CHECKS = 50  # choices checked, at most


def _check_distribution(fail, where, kind, spec, current, key):
    def numeric(x):
        if not isinstance(x, (int, float)) or isinstance(x, bool):
            return False
        try:  # (an int beyond a double's range, as a [set] value may be, is not a number here)
            return math.isfinite(x)
        except OverflowError:
            return False

    shape = len(current) if isinstance(current, list) else None
    if shape is None and not numeric(current) and kind in ("uniform", "normal"):
        fail(where, f"{key} is {current!r}, not a number or an array of numbers: use choice")

    def same_shape(x, what):
        if shape is None and not numeric(x):
            fail(where, f"{what}: expected a number (as {key}), received {x!r}")
        if shape is not None and not (isinstance(x, list) and len(x) == shape and all(numeric(c) for c in x)):
            fail(where, f"{what}: expected {shape} numbers (as {key}), received {x!r}")

    if kind == "uniform":
        if not (isinstance(spec, list) and len(spec) == 2):
            fail(where, f"expected [low, high], received {spec!r}")
        same_shape(spec[0], "low")
        same_shape(spec[1], "high")
        if np.any(np.asarray(spec[1], float) < np.asarray(spec[0], float)):
            fail(where, f"high must not be below low, received {spec!r}")
    elif kind == "normal":
        if not (isinstance(spec, dict) and set(spec) == {"mean", "std"}):
            fail(where, f"expected {{ mean = ..., std = ... }}, received {spec!r}")
        same_shape(spec["mean"], "mean")
        same_shape(spec["std"], "std")
        if np.any(np.asarray(spec["std"], float) < 0):
            fail(where, "std must be >= 0")
    elif kind == "choice":
        if not (isinstance(spec, list) and spec):
            fail(where, f"expected a non-empty array of values, received {spec!r}")
    else:
        if not (isinstance(spec, list) and len(spec) == 3 and all(numeric(x) for x in spec) and spec[2] > 0 and spec[1] > spec[0]):
            fail(where, f"expected [start, stop, step] with stop > start and step > 0, received {spec!r}")
        if not 1 <= _range_count(spec) <= MAX_RANGE_VALUES:
            fail(where, f"[start, stop, step] = {spec!r} holds {_range_count(spec):.3g} values; at most "
                        f"{MAX_RANGE_VALUES:.0e} (use uniform for a continuum)")
        if shape is not None:
            fail(where, f"{key} is an array: range draws a number")


# --- TOML output (the failure files) ---------------------------------------------------------
