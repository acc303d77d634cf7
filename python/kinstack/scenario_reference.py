"""The scenario file reference, generated from the schema the loader checks (kinstack.scenario)
and the base models' parameters, so that the two cannot drift apart:

    python -m kinstack.scenario_reference > docs/scenario_reference.md

(tests/python/test_scenarios.py checks that the committed file is what this prints, and that
every key of the schema has a description here.)
"""

from __future__ import annotations

import dataclasses
import sys

from kinstack import bases as B
from kinstack import scenario as S

# One line per key: meaning and units. A key the schema has and this lacks is an error.
DOCS = {
    "": {
        "name": "run name (default: the file's stem)", "description": "one line shown by `kinstack run`",
        "robot": "a shipped robot's name, or a table `{ urdf, tip, root, mount }`",
        "base": "the base model table (omit: fixed; a shipped vehicle robot needs one, or `model = \"fixed\"` to hold it)",
        "initial": "the initial state", "controller": "controller options", "tasks": "the stack, highest priority first",
        "goals": "goals the last position/pose task follows in turn", "simulation": "duration and rates",
        "events": "timed events (thruster vehicles)", "expect": "the run's own success criteria",
        "bodies": 'collision bodies carried by links (`[[bodies]]`), or `"collision"`: one per `<collision>` element of '
                  "the URDF's links (spheres; cylinders and capsules as capsules; boxes and meshes bounded by capsules)",
        "collision": "with `bodies = \"collision\"`: `srdf` (its disable_collisions pairs are left out of `obstacles = "
                     "\"self\"`), `exclude` ([[link, link], ...]), `package_dirs` (where package:// meshes live)",
        "obstacles": "world obstacles",
        "world": '`"ned"` (z down) or `"enu"`; default: NED for the shipped underwater robots',
        "current": "a water current carrying the vehicle (floating bases)",
        "dynamics": "the base's own dynamics around its kinematic model (kinstack.dynamics)",
    },
    "dynamics": {"model": '`"first_order_lag"` (any base) or `"mass_damping"` (thruster vehicles)',
                 "time_constants": "first_order_lag: [s], one or six (body v, w; default 1)",
                 "mass": "mass_damping: [kg, kg m^2], one or one per controlled DOF",
                 "damping": "mass_damping: per controlled DOF (default: the vehicle's)",
                 "kp": "mass_damping: PI gain (default 2)", "ki": "mass_damping: PI gain (default 0.5)",
                 "noise": "std of the velocity feedback noise [m/s, rad/s] (default 0)",
                 "bias": "velocity feedback bias, body [v; w] (six values)", "seed": "integer >= 0: the noise"},
    "current": {"steady": "[m/s], world axes (default [0, 0, 0])", "gust_amplitude": "[m/s] (default 0)",
                "gust_periods": "[s] of the gusts' sinusoids (default [4, 7, 11])",
                "seed": "integer >= 0: the gusts' phases (default 0)"},
    "robot": {"urdf": "URDF path (relative to the file)", "tip": "tip link", "root": "first link (default: the URDF root)",
              "mount": "the root link in the body frame: `{ xyz = [m], rpy = [rad] }` or a 4x4 transform (default: the identity)"},
    "thrusters": {"model": '`"thrusters"`', "layout": "a shipped layout name", "thrusters": "`[[base.thrusters]]` list",
                  "damping": "per controlled DOF [N s/m or N m s/rad]", "weights": "allocation weight per thruster",
                  "max_thrust": "[N], uniform scaling", "axes": "controlled axes (default yaw, x, y, z)"},
    "thruster": {"name": "thruster name", "position": "(3,) body frame [m]", "direction": "(3,) thrust direction"},
    "initial": {"eta": "(6,) [x, y, z, roll, pitch, yaw] [m, rad] (default zeros)", "q": "(n_joints,) [rad or m] (default zeros)"},
    "goals": {"position": "(3,) world [m]", "offset": "(3,) from the initial tip [m]",
              "rpy": "(3,) orientation for a pose task [rad]"},
    "controller": {"damping": "damped least squares lambda (default 0)",
                   "max_velocity": 'one bound or one per DOF [m/s, rad/s], or `"urdf"` (each joint\'s `<limit velocity>`, '
                                   'none on the base axes); see saturation',
                   "tolerance": "singular values at or below it count as zero (default 1e-6)",
                   "switching": '`"discrete"` (the lecture\'s) or `"continuous"`',
                   "saturation": '`"uniform"` (default: the whole zeta scaled down) or `"priority"` (the levels above '
                                 'the first that exceeds a bound keep their solution; that level is scaled, those below dropped)'},
    "simulation": {"duration": "[s]", "control_rate": "[Hz] (default 100)",
                   "plant_rate": "[Hz], an integer multiple of control_rate (default 1000)",
                   "tolerance": "goal convergence threshold [m] (default 0.01)"},
    "events": {"time": "[s]", "action": '`"fail_thruster"`', "thruster": "thruster name or index"},
    "expect": {"converged": "the run must converge (default true)", "max_final_error": "[m]",
               "min_clearance": "least tip obstacle clearance [m] (default 0)",
               "max_joint_limit_violation": "[rad or m] (default 0)", "min_margin": "least set-task margin (default 0)"},
    "shape": {"name": "referred to by tasks", "shape": "sphere | capsule | plane", "radius": "[m]",
              "center": "(3,) sphere centre [m] (link or world coordinates)", "a": "(3,) capsule end [m]",
              "b": "(3,) capsule end [m]", "link": "the carrying link (bodies only)", "normal": "(3,) plane normal (world)",
              "offset": "[m], free side normal . x >= offset"},
    "task": {
        "type": "the task type", "gain": "[1/s], default 1", "target": "target (position [m], or per the task)",
        "target_rpy": "(3,) [rad]", "name": "name in logs and plots", "frame": "a link name or frame index",
        "point": "(3,) point in the frame [m]", "joint": "joint index or name",
        "joints": '`"all"` or `"limited"` (both: every joint with finite limits; continuous joints have none) or a list', "activation": "threshold where it switches on",
        "deactivation": "threshold where it switches off (further inside the safe set)",
        "rate": "speed away from the border while active (default 1)", "center": "(3,) sphere centre [m]",
        "radius": "[m]", "one_row": "one-row obstacle form (default false)", "axis": "(3,) axis in the frame",
        "direction": "(3,) world direction", "bodies": 'body names or `"all"`',
        "obstacles": 'obstacle/body names, `"all"`, or `"self"` (every pair of the bodies that can collide: not on one '
                     'rigid part, not on links joined by a joint, not disabled by the SRDF or `collision.exclude`)',
        "minimum": "lower limit (altitude [m], manipulability)", "seabed": "a plane obstacle's name",
        "body": "the link carrying the point (default the vehicle body)", "max_tilt": "[rad]", "max_angle": "[rad]",
        "rows": '`"position"` or `"full"`', "max_distance": "[m]",
        "hold": "hold the boundary (stop the joint only where the command would cross it) instead of pushing back (default false)",
        "lower": "joint_limit: the task's own lower limit [rad or m], one value or one per joint (default: the URDF's)",
        "upper": "joint_limit: the task's own upper limit [rad or m], one value or one per joint (default: the URDF's)",
    },
}


def _table(title: str, keys: dict, docs: dict) -> list[str]:
    lines = [f"| {title} | required | meaning |", "|---|---|---|"]
    for k, required in keys.items():
        if k not in docs:
            raise KeyError(f"scenario reference: key {k!r} of {title!r} has no description")
        lines.append(f"| `{k}` | {'yes' if required else ''} | {docs[k]} |")
    return lines + [""]


def markdown() -> str:
    out = ["# Scenario file reference", "",
           "Generated by `python -m kinstack.scenario_reference` from the schema that `kinstack.scenario` checks;",
           "every key below is checked when a file loads (unknown keys are errors naming file and key).", ""]
    out += ["## Top level", ""] + _table("key", S.TOP_KEYS, DOCS[""])
    out += ["## `robot = { ... }`", ""] + _table("key", S.ROBOT_KEYS, DOCS["robot"])
    out += ["## `[initial]`", ""] + _table("key", S.INITIAL_KEYS, DOCS["initial"])
    out += ["## `[controller]`", ""] + _table("key", S.CONTROLLER_KEYS, DOCS["controller"])
    out += ["## `[simulation]`", ""] + _table("key", S.SIMULATION_KEYS, DOCS["simulation"])
    out += ["## `[[goals]]`", ""] + _table("key", S.GOAL_KEYS, DOCS["goals"])
    out += ["## `[[events]]`", ""] + _table("key", S.EVENT_KEYS, DOCS["events"])
    out += ["## `[current]`", "", "The vehicle achieves its model's body twist relative to the water, which carries it: "
            "`v_body = v_model + R^T c(t)`, `c(t) = steady + gust_amplitude / n sum_k sin(2 pi t / T_k + phase)` per world "
            "axis (kinstack.dynamics.InCurrent). Girona500, thruster vehicles and the multirotor (as a wind).", ""]
    out += _table("key", S.CURRENT_KEYS, DOCS["current"])
    out += ["## `[dynamics]`", "", "The base's own dynamics around its kinematic model (kinstack.dynamics): "
            "`first_order_lag`, a velocity loop with lag, bias and noise; `mass_damping`, the rigid-body dynamics of a "
            "thruster vehicle per DOF with a PI velocity controller through the allocation. With `[current]` the "
            "current acts on the dynamics.", ""]
    keys = {k: v for m in S.DYNAMICS_KEYS.values() for k, v in m.items()}
    out += _table("key", {k: (k == "model") for k in keys}, DOCS["dynamics"])
    out += ["## `[expect]`", ""] + _table("key", S.EXPECT_KEYS, DOCS["expect"])
    out += ["## `[base]`", "", "`model` is one of the base models below; the other keys are its parameters.", ""]
    for name, cls in B.BASE_MODELS.items():
        # The docstring's first paragraph, whole (its first line alone can end mid-sentence).
        doc = " ".join((cls.__doc__ or "").strip().split("\n\n")[0].split())
        out += [f"### `model = \"{name}\"`", "", doc, ""]
        if cls is B.ThrusterVehicle:
            out += _table("key", S.THRUSTER_BASE_KEYS, DOCS["thrusters"])
            out += ["`[[base.thrusters]]`:", ""] + _table("key", S.THRUSTER_KEYS, DOCS["thruster"])
            continue
        fields = [f for f in dataclasses.fields(cls) if f.init] if dataclasses.is_dataclass(cls) else []
        if fields:
            out += ["| parameter | default |", "|---|---|"] + [f"| `{f.name}` | {f.default} |" for f in fields] + [""]
        else:
            out += ["No parameters.", ""]
    out += ["## `[[bodies]]` and `[[obstacles]]`", ""]
    for shape, keys in S.SHAPE_KEYS.items():
        out += [f"### `shape = \"{shape}\"`", ""] + _table("key", keys, DOCS["shape"])
    out += ["## `[[tasks]]`", "", "One table per task (a `joint_limit` or `clearance` table may make several).", ""]
    for kind, keys in S.TASK_KEYS.items():
        out += [f"### `type = \"{kind}\"`", ""]
        out += [f"Formerly `type = \"{old}\"` (still read, with a DeprecationWarning, for one release)."
                for old, new in S.RENAMED_TASK_KINDS.items() if new == kind]
        out += [""] if out[-1] != "" else []
        out += _table("key", keys, DOCS["task"])
    return "\n".join(out).rstrip() + "\n"


if __name__ == "__main__":
    sys.stdout.write(markdown())
