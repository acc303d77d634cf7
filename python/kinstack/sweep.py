"""Campaigns: thousands of randomised runs of one scenario, on this machine's cores or on Ray.

A sweep file names a scenario and the scenario keys to draw, with their distributions::

    scenario = "flagship"        # a shipped scenario or a .toml path (relative to the sweep file)
    runs = 2000
    seed = 7
    duration = 20.0              # optional: shortens every run [s]
    success = "converged"        # optional: "converged" (default: converged and every [expect]
                                 # holds), "expectations" (only the [expect] table) or "no_error"
    [set]                        # optional: scenario keys given one value for every run
    "simulation.tolerance" = 0.05
    [[vary]]
    key = "goals[0].offset"
    uniform = [[3.5, -1.0, 0.2], [5.0, 1.5, 1.2]]      # low, high (per component)
    [[vary]]
    key = "obstacles[0].center"
    normal = { mean = [3.0, 0.6, 2.4], std = [0.3, 0.3, 0.2] }
    [[vary]]
    key = "tasks[1].radius"
    choice = [0.3, 0.4, 0.5]
    [[vary]]
    key = "controller.max_velocity"
    range = [0.3, 0.7, 0.1]                           # start, stop (exclusive), step: a choice
    [[vary]]
    key = ["obstacles[0].radius", "tasks[1].radius"]   # one draw for several keys
    choice = [0.3, 0.4]
    [[vary]]
    key = "obstacles[1].b"                            # an offset from another key's value in the run:
    offset_of = "obstacles[1].a"                      # b = a + draw (a capsule keeps its length)
    uniform = [[1.0, 0.0, 0.0], [1.5, 0.0, 0.0]]

Tuning: with ``objective = "min_obstacle_clearance"`` (a figure of the runs: one of ``FIGURES`` or
``min_clearance[TASK]``) and ``direction = "maximize"`` or ``"minimize"`` (default: maximize a
``min_*`` figure or ``goals_reached``, minimize the others), the sweep is a random search over the
``[[vary]]`` keys (gains, thresholds, ...): ``summary.json`` gains ``tuning`` (the best runs,
successful ones first, with their parameters), ``best.toml`` is the best run's complete scenario
and ``objective.png`` the objective against each parameter. On the ``ray`` engine the runs are the
trials of a Ray Tune experiment (``ray.tune.Tuner``, its logs in ``DIR/tune``), with the same draws.

Each draw's support is checked before any run: the scenario must load at every edge of each
[[vary]] (low and high, every choice, a range's ends, a normal's mean +- 3 std). Draws of several
keys can still break a constraint between them together: such runs are invalid draws, counted
in ``summary.json`` (``invalid_draws``) apart from the runs the controller failed
(``control_failures``).

Run ``i`` draws from ``(seed, i)`` only, so its parameters and results do not depend on the
engine, the number of workers or the order in which runs finish. Every key is checked before any
run starts (it must exist in the scenario, the distribution must have its shape, and the scenario
must load with a draw), with an error naming the key. A run that raises is recorded as failed with
its error and does not stop the sweep. ``DIR/runs.jsonl`` grows by one line per finished run, so
an interrupted sweep resumes (``resume=True``) without redoing finished runs.

Output in ``DIR``: ``runs.csv`` (one row per run: its drawn parameters, one column per component,
and every scalar figure of ``summary.json``) and, with pyarrow installed (``kinstack[parquet]``, part
of ``kinstack[ray]``), the same table with its types in ``runs.parquet``; ``summary.json`` (success rate, quantiles of each
figure, the worst runs), ``histograms.png``, ``success.png`` (the success rate against each parameter) and
``failures/run_NNNN.toml``, a complete scenario file for every failed run: ``kinstack run
failures/run_0042.toml`` reproduces it exactly.
"""

from __future__ import annotations

import copy
import csv
import json
import math
import os
import re
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from kinstack import scenario as S
from kinstack._core import InvalidArgumentError
from kinstack.scenario.schema import SWEEP_KEYS, VARY_DISTRIBUTIONS, VARY_KEYS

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
_parse_key, _get, _set = S.parse_key, S.get_key, S.set_key


def _read_toml(path: Path, what: str) -> dict:
    """A TOML file through the scenario loader's guards: a regular file of at most
    ``MAX_SWEEP_BYTES``, UTF-8, nested at most ``scenario.MAX_TOML_DEPTH`` levels."""
    from kinstack.files import read_text

    text = read_text(path, what, MAX_SWEEP_BYTES)
    try:
        return S._parse_toml(text, S.LoadContext(f"'{path}'"))
    except S.ScenarioError as e:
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
    scenario_path = Path(base_dir) / name if name.endswith(".toml") else S.SCENARIO_DIR / f"{name}.toml"
    if not scenario_path.is_file():
        fail("scenario", f"no scenario {name!r} (shipped: {', '.join(S.list_scenarios())})")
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
        for key in keys:
            try:
                path = _parse_key(key)
                current = _get(scenario, path)
            except (ValueError, KeyError, IndexError, TypeError):
                fail(f"{where}.key", f"{key!r} is not a key of the scenario {scenario_path.name} "
                                     "(write it as in the file: table.key, array[index].key)")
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
                S.from_dict(data, S.LoadContext(f"{sweep.scenario_path.name} with {v.key} = {_toml_value(value)}"), sweep.scenario_path.parent)
            except S.ScenarioError as e:
                edge = "a value of its normal's mean +- 3 std" if v.kind == "normal" else "the edge of its support"
                fail(f"vary[{n}].{v.kind}", f"at {v.key} = {_toml_value(value)} ({edge}) the scenario does not load: {e}")


MAX_SUPPORT_CHECKS = 50  # choices checked, at most


def _check_distribution(fail, where, kind, spec, current, key):
    def numeric(x):
        return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)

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


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            return "nan" if v != v else ("inf" if v > 0 else "-inf")
        return repr(v)
    if isinstance(v, str):
        return _toml_string(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_toml_key(k)} = {_toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {type(v).__name__} as TOML")


_TOML_ESCAPES = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f", "\r": "\\r"}


def _toml_string(text: str) -> str:
    """A TOML basic string: UTF-8 text as it is (not JSON's ``\\ud83d`` surrogate pairs, which TOML
    refuses), quotes, backslashes and control characters escaped; a lone surrogate (which no
    UTF-8 file can hold) as U+FFFD."""
    out = []
    for ch in text:
        if ch in _TOML_ESCAPES:
            out.append(_TOML_ESCAPES[ch])
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04X}")
        elif 0xD800 <= ord(ch) <= 0xDFFF:
            out.append("\uFFFD")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def _toml_key(k: str) -> str:
    return k if re.fullmatch(r"[A-Za-z0-9_-]+", k) else _toml_string(k)


def to_toml(data: dict, prefix: str = "") -> str:
    """A table as TOML text (scalars and arrays first, then sub-tables, then arrays of tables);
    floats are written with repr, so they read back exactly."""
    lines, tables, arrays = [], [], []
    for k, v in data.items():
        if isinstance(v, dict):
            tables.append((k, v))
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            arrays.append((k, v))
        else:
            lines.append(f"{_toml_key(k)} = {_toml_value(v)}")
    out = "\n".join(lines) + ("\n" if lines else "")
    for k, v in tables:
        name = f"{prefix}{_toml_key(k)}"
        out += f"\n[{name}]\n" + to_toml(v, name + ".")
    for k, items in arrays:
        name = f"{prefix}{_toml_key(k)}"
        for item in items:
            out += f"\n[[{name}]]\n" + to_toml(item, name + ".")
    return out


# --- running ------------------------------------------------------------------------------------


def _flatten_params(draws: dict) -> dict:
    row = {}
    for k, v in draws.items():
        if isinstance(v, list) and all(isinstance(x, (int, float)) for x in v):
            for c, x in enumerate(v):
                row[f"{k}[{c}]"] = x
        else:
            row[k] = v if isinstance(v, (int, float, str, bool)) else json.dumps(v)
    return row


def _figures(summary: dict) -> dict:
    out = {}
    for k, v in summary.items():
        if isinstance(v, bool) or v is None or isinstance(v, (int, float)):
            out[k] = v
        elif isinstance(v, dict) and k == "min_clearance":
            for pair, d in v.items():
                out[f"min_clearance[{pair}]"] = d
    return out


def run_one(sweep: Sweep, i: int) -> dict:
    """Runs ``i`` of ``sweep`` (no files): its drawn parameters, its figures, ``ok`` and ``error``."""
    from kinstack import runner

    row = {"run": i}
    row.update(_flatten_params(sweep.draws(i)))
    t0 = time.perf_counter()
    try:
        sc = S.from_dict(sweep.scenario_for(i), S.LoadContext(f"run {i} of the sweep {sweep.source}"), sweep.scenario_path.parent)
    except S.ScenarioError as e:  # the draws together break a constraint: not a control failure
        row["ok"], row["invalid"], row["error"] = False, True, f"invalid draw: {e}"
        row["wall_time"] = time.perf_counter() - t0
        return row
    try:
        _, summary = runner.run(sc, plots=False)
        figures = _figures(summary)
        problems = summary.get("problems", [])
        if sweep.success == "no_error":
            ok, why = True, ""
        elif sweep.success == "expectations":
            ok, why = not problems, "; ".join(problems)
        else:
            ok = bool(summary["converged"]) and not problems
            why = "; ".join(problems) or ("" if summary["converged"] else "did not converge")
        row.update(figures)
        row["ok"], row["error"] = ok, why
    except Exception as e:  # a run that raises is a failed run, never a lost one
        row["ok"], row["error"] = False, f"{type(e).__name__}: {e}"
    row["wall_time"] = time.perf_counter() - t0
    return row


class _Progress:
    def __init__(self, total, done, enabled):
        self.total, self.start_done, self.done, self.failed = total, done, done, 0
        self.t0, self.enabled, self.last = time.monotonic(), enabled, 0.0

    def update(self, row):
        self.done += 1
        self.failed += not row["ok"]
        now = time.monotonic()
        if self.enabled and (now - self.last > 0.5 or self.done == self.total):
            self.last = now
            rate = (self.done - self.start_done) / max(now - self.t0, 1e-9)
            left = (self.total - self.done) / rate if rate > 0 else float("inf")
            bar = "#" * int(30 * self.done / self.total)
            sys.stderr.write(f"\r[{bar:<30s}] runs {self.done}/{self.total}, failures {self.failed}, "
                             f"{rate:.2f} runs/s, {_duration(left)} left ")
            if self.done == self.total:
                sys.stderr.write("\n")
            sys.stderr.flush()


def _duration(s):
    if not math.isfinite(s):
        return "?"
    s = int(round(s))
    return f"{s // 3600}h {s // 60 % 60:02d}m" if s >= 3600 else f"{s // 60}m {s % 60:02d}s"


def _worker_run(args):
    sweep, i = args
    return run_one(sweep, i)


class SweepInterrupted(SweepError):
    """A sweep stopped by Ctrl-C (SIGINT): every finished run is in the journal; ``--resume`` runs the rest."""


def digest(sweep: Sweep) -> str:
    """What a journal belongs to: a hash of the scenario and of every key of the sweep that
    decides a run (not ``runs``: a resumed sweep may run more of the same draws)."""
    import hashlib

    what = {"scenario": sweep.scenario, "seed": sweep.seed, "duration": sweep.duration, "success": sweep.success,
            "vary": [[v.key, v.kind, v.spec, v.path, v.also] for v in sweep.vary],
            "set": [[k, p, v] for k, p, v in sweep.fixed], "objective": sweep.objective, "direction": sweep.direction}
    return hashlib.sha256(json.dumps(what, sort_keys=True, default=str).encode()).hexdigest()


class _Journal:
    """``DIR/runs.jsonl``: a header naming the sweep's digest, then one line per finished run,
    flushed as it lands. ``DIR/.sweep.lock`` is held while the sweep runs, so that two sweeps
    cannot write into one folder."""

    def __init__(self, out: Path, sweep: Sweep, resume: bool):
        import fcntl

        self.path, self.digest, self.skipped = out / "runs.jsonl", digest(sweep), []
        self.lock = open(out / ".sweep.lock", "a+")
        try:
            fcntl.flock(self.lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            self.lock.close()
            raise SweepError(f"the folder '{out}' is in use by another sweep (its .sweep.lock is held); "
                             "wait for it, or give another --out") from None
        try:
            self.done = self._read() if resume and self.path.exists() else {}
            # Rewritten whole (atomically): the header, then the runs kept; a truncated line is dropped.
            from kinstack.files import write_text

            header = {"kinstack_sweep": JOURNAL_FORMAT, "digest": self.digest, "source": sweep.source}
            write_text(self.path, "".join(json.dumps(r) + "\n" for r in [header, *self.done.values()]))
            self.file = self.path.open("a")
        except BaseException:
            self.lock.close()
            raise

    def _read(self) -> dict:
        lines = self.path.read_text(errors="replace").splitlines()
        try:
            header = json.loads(lines[0]) if lines else None
        except json.JSONDecodeError:
            header = None
        if not isinstance(header, dict) or header.get("kinstack_sweep") != JOURNAL_FORMAT:
            raise SweepError(f"cannot resume: '{self.path}' has no sweep header (written by an older kinstack, "
                             "or not a journal); run without --resume to start again")
        if header.get("digest") != self.digest:
            raise SweepError(f"cannot resume: '{self.path}' is the journal of another sweep ({header.get('source')}, "
                             "or this sweep file or its scenario changed since); give another --out, or run without "
                             "--resume to start again")
        done = {}
        for n, line in enumerate(lines[1:], start=2):
            try:
                row = json.loads(line)
                done[int(row["run"])] = row
            except (json.JSONDecodeError, KeyError, TypeError, ValueError):
                if line.strip():
                    self.skipped.append(n)
        if self.skipped:
            print(f"kinstack: warning: {self.path}: {len(self.skipped)} unreadable line(s) skipped (line "
                  f"{', '.join(map(str, self.skipped[:5]))}); those runs are run again", file=sys.stderr)
        return done

    def record(self, row: dict) -> None:
        self.done[row["run"]] = row
        self.file.write(json.dumps(row) + "\n")
        self.file.flush()

    def close(self) -> None:
        self.file.close()
        self.lock.close()


def run(sweep, out_dir, runs: int | None = None, workers: int | None = None, engine: str = "local",
        address: str | None = None, resume: bool = False, progress: bool | None = None) -> dict:
    """Runs a sweep (a ``Sweep``, or a sweep file's path) into ``out_dir``; returns its summary.

    ``engine`` is ``"local"`` (a process pool of ``workers`` processes, default: every core) or
    ``"ray"`` (``pip install kinstack[ray]``; the cluster at ``address``, or a local one started for
    the run with ``workers`` CPUs, listening on 127.0.0.1 only). ``resume`` skips the runs already
    in ``out_dir/runs.jsonl``, which must be this sweep's (same digest). Ctrl-C stops the sweep
    within seconds (runs in progress are abandoned) and raises :class:`SweepInterrupted`; every
    finished run is in the journal."""
    from kinstack.files import output_folder

    sweep = sweep if isinstance(sweep, Sweep) else load(sweep)
    if engine not in ("local", "ray"):
        raise SweepError(f"engine must be \"local\" or \"ray\", received {engine!r}")
    total = runs if runs is not None else sweep.runs
    if isinstance(total, bool) or not isinstance(total, int) or not 1 <= total <= MAX_RUNS:
        raise SweepError(f"runs must be an integer from 1 to {MAX_RUNS}, received {total!r}")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise SweepError(f"workers must be an integer >= 1, received {workers!r}")
    workers = workers or os.cpu_count() or 1
    out = output_folder(out_dir, "sweep output folder")
    journal = _Journal(out, sweep, resume)
    try:
        done = journal.done
        todo = [i for i in range(total) if i not in done]
        bar = _Progress(total, len(done), sys.stderr.isatty() if progress is None else progress)

        def record(row):
            journal.record(row)
            bar.update(row)

        try:
            if engine == "local" and workers == 1:
                for i in todo:
                    record(run_one(sweep, i))
            elif engine == "local":
                _run_on_pool(sweep, todo, workers, record)
            elif sweep.objective is not None:
                _run_on_ray_tune(sweep, todo, workers, address, record, out)
            else:
                _run_on_ray(sweep, todo, workers, address, record)
        except KeyboardInterrupt:
            missing = total - len(done)
            raise SweepInterrupted(f"interrupted: {len(done)} of {total} runs finished and are in {journal.path}; "
                                   f"`kinstack sweep ... --out {out} --resume` runs the other {missing}") from None
        missing = [i for i in range(total) if i not in done]
        if missing:  # Ray Tune stops an experiment on SIGINT and returns
            raise SweepInterrupted(f"interrupted: {total - len(missing)} of {total} runs finished and are in "
                                   f"{journal.path}; `kinstack sweep ... --out {out} --resume` runs the other {len(missing)}")
        rows = [done[i] for i in range(total)]
    finally:
        journal.close()
    summary = _write_results(sweep, out, rows)
    if journal.skipped:
        summary["journal_lines_skipped"] = journal.skipped
    return summary


def _ignore_sigint():
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # a pool worker: Ctrl-C is the parent's to handle


def _run_on_pool(sweep, todo, workers, record):
    """The local engine: ``workers`` processes, at most two runs queued per worker (so that Ctrl-C
    has little to cancel and memory stays bounded for any number of runs)."""
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"), initializer=_ignore_sigint)
    try:
        queue, pending = iter(todo), set()
        while True:
            for i in queue:
                pending.add(pool.submit(_worker_run, (sweep, i)))
                if len(pending) >= 2 * workers:
                    break
            if not pending:
                break
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for f in finished:
                record(f.result())
    except BaseException:
        # Ctrl-C (or an error): drop what is queued and stop the runs in progress now.
        for p in list(getattr(pool, "_processes", {}).values()):
            p.terminate()
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def _run_on_ray(sweep, todo, workers, address, record):
    try:
        import ray
    except ImportError:
        raise SweepError("engine \"ray\" needs Ray: pip install 'kinstack[ray]'") from None
    started = _ray_init(ray, workers, address)
    try:
        remote = ray.remote(num_cpus=1)(run_one)
        ref = ray.put(sweep)
        pending = [remote.remote(ref, i) for i in todo]
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            for r in ready:
                record(ray.get(r))
    finally:
        if started:
            ray.shutdown()


def _ray_init(ray, workers, address):
    """Joins the cluster at ``address``, or starts a local one whose every server (GCS, raylet,
    workers, agents) listens on 127.0.0.1 only: Ray has no authentication of its own, so a cluster
    open on every interface would let anyone who reaches the machine run code. Ray binds its
    servers to the node's IP; the node IP is the loopback one when Ray takes this machine as a
    single-node cluster (``RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0``, read by ``ray._private.services``),
    and ``_node_ip_address`` names it. The started node is checked, and refused if not loopback.
    Returns whether this call started Ray (and so must shut it down)."""
    if ray.is_initialized():
        return False
    if address:
        ray.init(address=address, ignore_reinit_error=True, log_to_driver=False)
        return True
    from ray._private import ray_constants

    saved = os.environ.get("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"), ray_constants.ENABLE_RAY_CLUSTER
    os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"  # the raylet's and workers' Python too
    ray_constants.ENABLE_RAY_CLUSTER = False
    try:
        ray.init(num_cpus=workers, include_dashboard=False, ignore_reinit_error=True, log_to_driver=False,
                 _node_ip_address="127.0.0.1")
    finally:
        if saved[0] is None:
            os.environ.pop("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", None)
        else:
            os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = saved[0]
        ray_constants.ENABLE_RAY_CLUSTER = saved[1]
    ips = {n.get("NodeManagerAddress") for n in ray.nodes()}
    if not ips or not all(str(ip).startswith("127.") for ip in ips):
        ray.shutdown()
        raise SweepError(f"the local Ray cluster did not start on 127.0.0.1 (its node: {', '.join(map(str, ips))}); "
                         "refusing to run a sweep on a cluster reachable from the network")
    return True


def _tune_journal(tune, record):
    """A Ray Tune callback that records each run as its trial reports (the progress bar, runs.jsonl
    and so --resume work as on the other engines). A module-level class, so that Tune saving its
    experiment state pickles it by reference; the record function (it holds the open journal)
    stays out of the pickled state."""
    global _TuneJournal
    if "_TuneJournal" not in globals():
        class _TuneJournal(tune.Callback):
            def __init__(self, record):
                self.record = record

            def on_trial_result(self, iteration, trials, trial, result, **info):
                self.record(json.loads(result["row"]))

            def __getstate__(self):
                return {}

        _TuneJournal.__qualname__ = "_TuneJournal"
    return _TuneJournal(record)


def _run_on_ray_tune(sweep, todo, workers, address, record, out: Path):
    """A tuning sweep on Ray: the runs are the trials of a Ray Tune experiment (``Tuner``; its
    results and logs in ``out/tune``), each trial one run ``i`` of the sweep with the parameters
    drawn from ``(seed, i)``, so the table is the one a local random search gives."""
    try:
        import ray
        from ray import tune
    except ImportError:
        raise SweepError("engine \"ray\" with an objective needs Ray Tune: pip install 'kinstack[ray]'") from None
    started = _ray_init(ray, workers, address)
    try:
        ref = ray.put(sweep)
        worst = -math.inf if sweep.direction == "maximize" else math.inf

        def trial(config):
            row = run_one(ray.get(ref), config["run"])
            value = row.get(sweep.objective)
            score = float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else worst
            return {"objective": score, "row": json.dumps(row)}

        tuner = tune.Tuner(
            tune.with_resources(trial, {"cpu": 1}),
            param_space={"run": tune.grid_search(list(todo))},
            tune_config=tune.TuneConfig(metric="objective", mode="max" if sweep.direction == "maximize" else "min",
                                        max_concurrent_trials=workers),
            run_config=tune.RunConfig(name="tune", storage_path=str(out.resolve()), verbose=0,
                                      callbacks=[_tune_journal(tune, record)]),
        )
        for result in tuner.fit():
            if result.error is not None:
                raise SweepError(f"a Ray Tune trial failed: {result.error}")
    finally:
        if started:
            ray.shutdown()


def _objective_value(row, objective):
    v = row.get(objective)
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) else None


def _tuning(sweep: Sweep, out: Path, rows: list) -> dict:
    """The best runs by the objective (successful runs first: a setting that breaks the run does
    not win), ``best.toml`` (the best run's complete scenario) and ``objective.png``."""
    sign = 1.0 if sweep.direction == "maximize" else -1.0
    scored = [r for r in rows if _objective_value(r, sweep.objective) is not None]
    scored.sort(key=lambda r: (bool(r["ok"]), sign * _objective_value(r, sweep.objective)), reverse=True)
    top = [{"run": r["run"], "value": _objective_value(r, sweep.objective), "ok": bool(r["ok"]),
            "parameters": sweep.draws(r["run"])} for r in scored[:10]]
    tuning = {"objective": sweep.objective, "direction": sweep.direction, "search": "random",
              "best": top[0] if top else None, "top": top, "runs_with_a_value": len(scored)}
    if top:
        from kinstack.files import write_text

        best = top[0]
        note = (f"best run by {sweep.objective} ({sweep.direction}): {best['value']!r}"
                + ("" if best["ok"] else " (no run succeeded: the best of the failed ones)") + "\nreproduce: kinstack run best.toml")
        write_text(out / "best.toml", sweep.scenario_text(best["run"], note))
    return tuning


def _write_parquet(path: Path, rows: list, columns: list) -> bool:
    """runs.parquet, the same table as runs.csv with its types (numbers, booleans, strings; null
    where a run has no value), when pyarrow is installed (``pip install kinstack[parquet]``)."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        if path.exists():
            path.unlink()  # not an older sweep's table beside this one's CSV
        return False
    arrays = {}
    for k in columns:
        values = [r.get(k) for r in rows]
        kinds = {type(v) for v in values if v is not None}
        if kinds <= {bool}:
            arrays[k] = pa.array(values, type=pa.bool_())
        elif kinds <= {int}:
            arrays[k] = pa.array(values, type=pa.int64())
        elif kinds <= {int, float}:
            arrays[k] = pa.array([None if v is None else float(v) for v in values], type=pa.float64())
        else:
            arrays[k] = pa.array([None if v is None else str(v) for v in values], type=pa.string())
    pq.write_table(pa.table(arrays), path)
    return True


def _write_results(sweep: Sweep, out: Path, rows: list) -> dict:
    columns = []
    from kinstack.files import write_text

    for row in rows:
        columns += [k for k in row if k not in columns]
    with (out / "runs.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns)
        w.writeheader()
        for row in rows:
            w.writerow({k: ("" if row.get(k) is None else row.get(k)) for k in columns})
    tables = ["runs.csv"]
    if _write_parquet(out / "runs.parquet", rows, columns):
        tables.append("runs.parquet")
    failures = out / "failures"
    failures.mkdir(exist_ok=True)
    for old in failures.glob("run_*.toml"):
        old.unlink()
    failed = [r for r in rows if not r["ok"]]
    for r in failed:
        write_text(failures / f"run_{r['run']:04d}.toml",
            sweep.scenario_text(r["run"], f"failed: {r['error']}\nreproduce: kinstack run failures/run_{r['run']:04d}.toml"))
    params = [k for k in columns if any(k == p or k.startswith(p + "[") for p in (v.key for v in sweep.vary))]
    figures = {}
    for k in columns:
        if k in params or k in ("run", "ok", "error", "wall_time"):
            continue
        values = np.array([r[k] for r in rows if isinstance(r.get(k), (int, float)) and not isinstance(r.get(k), bool)], float)
        values = values[np.isfinite(values)]
        if values.size:
            q = np.quantile(values, [0.0, 0.05, 0.5, 0.95, 1.0])
            figures[k] = dict(zip(("min", "p5", "median", "p95", "max"), map(float, q)), runs=int(values.size))
    worst = {}
    for k, lowest in (("min_obstacle_clearance", True), ("final_position_error", False), ("max_joint_limit_violation", False)):
        have = [r for r in rows if isinstance(r.get(k), (int, float))]
        have.sort(key=lambda r: r[k], reverse=not lowest)
        worst[k] = [{"run": r["run"], k: r[k]} for r in have[:5]]
    summary = {
        "scenario": sweep.scenario_path.stem,
        "runs": len(rows),
        "seed": sweep.seed,
        "success": sweep.success,
        "failed": len(failed),  # every run that did not succeed: control failures and invalid draws
        # Runs whose draws together broke a scenario constraint (the loader refused them: they never
        # ran), apart from the runs the controller failed.
        "invalid_draws": sum(bool(r.get("invalid")) for r in rows),
        "control_failures": sum(not r["ok"] and not r.get("invalid") for r in rows),
        "success_rate": 1.0 - len(failed) / len(rows),
        "success_rate_of_valid_draws": (sum(bool(r["ok"]) for r in rows) / max(1, sum(not r.get("invalid") for r in rows))),
        "errors": [{"run": r["run"], "error": r["error"]} for r in failed[:50]],
        "figures": figures,
        "worst": worst,
        "parameters": params,
        "wall_time_per_run": float(np.median([r["wall_time"] for r in rows])),
        "tables": tables,
    }
    if sweep.objective is not None:
        summary["tuning"] = _tuning(sweep, out, rows)
    write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    _plots(out, rows, params, figures, sweep.objective, summary.get("tuning"))
    return summary


def _plots(out: Path, rows, params, figures, objective=None, tuning=None):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(figures)[:12]
    if names:
        cols = 3
        fig, axes = plt.subplots((len(names) + cols - 1) // cols, cols, figsize=(12, 3 * ((len(names) + cols - 1) // cols)),
                                 squeeze=False)
        for ax, k in zip(axes.flat, names):
            values = np.array([r[k] for r in rows if isinstance(r.get(k), (int, float)) and not isinstance(r.get(k), bool)], float)
            values = values[np.isfinite(values)]
            spread = np.ptp(values) if values.size else 0.0
            # A figure that is the same in every run gets one bar, not 30 empty ones.
            ax.hist(values, bins=30 if spread > 1e-9 * max(1.0, float(np.abs(values).max())) else 1, color="tab:blue")
            ax.set_title(k, fontsize=9)
            ax.set_ylabel("runs")
        for ax in list(axes.flat)[len(names):]:
            ax.axis("off")
        fig.tight_layout()
        fig.savefig(out / "histograms.png", dpi=90)
        plt.close(fig)
    if params:
        cols = 3
        fig, axes = plt.subplots((len(params) + cols - 1) // cols, cols, figsize=(12, 3 * ((len(params) + cols - 1) // cols)),
                                 squeeze=False)
        ok = np.array([r["ok"] for r in rows])
        for ax, k in zip(axes.flat, params):
            # The success rate per bin of the parameter (per value for a few distinct values), with
            # the number of runs in each, and every failed run as a tick at the bottom.
            x = np.array([r.get(k, np.nan) if isinstance(r.get(k), (int, float)) else np.nan for r in rows], float)
            finite = np.isfinite(x)
            values = np.unique(x[finite])
            if values.size == 0:
                ax.text(0.5, 0.5, "not a number", ha="center", transform=ax.transAxes)
            elif values.size <= 12:
                rate = [ok[finite][x[finite] == v].mean() for v in values]
                width = 0.6 * (np.min(np.diff(values)) if values.size > 1 else 1.0)
                ax.bar(values, rate, width=width, color="tab:green", alpha=0.6)
                for v, r_ in zip(values, rate):
                    ax.text(v, min(r_, 0.92) + 0.03, str(int(np.sum(x[finite] == v))), ha="center", fontsize=6)
            else:
                edges = np.linspace(values[0], values[-1], 13)
                which = np.clip(np.digitize(x[finite], edges) - 1, 0, 11)
                counts = np.bincount(which, minlength=12)
                rate = np.bincount(which, weights=ok[finite].astype(float), minlength=12) / np.maximum(counts, 1)
                centres = 0.5 * (edges[:-1] + edges[1:])
                ax.plot(centres[counts > 0], rate[counts > 0], "o-", color="tab:green", ms=3)
            bad = finite & ~ok
            ax.plot(x[bad], np.full(bad.sum(), -0.04), "|", color="tab:red", ms=6)
            ax.set_ylim(-0.08, 1.05)
            ax.set_ylabel("success rate", fontsize=8)
            ax.set_xlabel(k, fontsize=9)
        for ax in list(axes.flat)[len(params):]:
            ax.axis("off")
        fig.tight_layout()
        fig.savefig(out / "success.png", dpi=90)
        plt.close(fig)
    if params and objective is not None:
        cols = 3
        fig, axes = plt.subplots((len(params) + cols - 1) // cols, cols, figsize=(12, 3 * ((len(params) + cols - 1) // cols)),
                                 squeeze=False)
        ok = np.array([r["ok"] for r in rows])
        y = np.array([_objective_value(r, objective) if _objective_value(r, objective) is not None else np.nan for r in rows])
        best = tuning["best"]["run"] if tuning and tuning["best"] else None
        for ax, k in zip(axes.flat, params):
            x = np.array([r.get(k, np.nan) if isinstance(r.get(k), (int, float)) else np.nan for r in rows], float)
            ax.scatter(x[ok], y[ok], s=6, color="tab:green", label="success")
            ax.scatter(x[~ok], y[~ok], s=6, color="tab:red", label="failure")
            if best is not None:
                i = [r["run"] for r in rows].index(best)
                ax.scatter([x[i]], [y[i]], s=60, marker="*", color="black", label="best")
            ax.set_xlabel(k, fontsize=9)
            ax.set_ylabel(objective, fontsize=8)
        axes.flat[0].legend(fontsize=7)
        for ax in list(axes.flat)[len(params):]:
            ax.axis("off")
        fig.tight_layout()
        fig.savefig(out / "objective.png", dpi=90)
        plt.close(fig)
