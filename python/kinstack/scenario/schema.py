"""The scenario file's schema, written once: for each table, its keys (key -> required), and for
each key its meaning and units; the sweep file's too. The loader checks files against it, the
sweep checks its own keys here and a scenario's through the loader, and ``python -m kinstack.scenario_reference`` prints it as
docs/scenario_reference.md. A key without a description fails at import."""

from __future__ import annotations

_SET = {"activation": True, "deactivation": True, "rate": False, "name": False}
TASK_KEYS = {
    "position": {"type": True, "gain": False, "target": False, "name": False, "frame": False, "point": False},
    "orientation": {"type": True, "gain": False, "target_rpy": True, "name": False, "frame": False},
    "pose": {"type": True, "gain": False, "target": False, "target_rpy": False, "name": False, "frame": False,
             "point": False},
    "axis_alignment": {"type": True, "gain": False, "axis": True, "direction": True, "frame": False, "name": False},
    "clearance": {"type": True, "bodies": True, "obstacles": True, **_SET},
    "altitude": {"type": True, "minimum": True, "seabed": False, "body": False, "point": False, **_SET},
    "horizontal_attitude": {"type": True, "max_tilt": True, **_SET},
    "tool_axis_tilt": {"type": True, "max_angle": True, "frame": False, "axis": False, "direction": False, **_SET},
    "manipulability": {"type": True, "minimum": True, "rows": False, **_SET},
    "field_of_view": {"type": True, "frame": True, "axis": True, "target": False, "max_angle": True, **_SET},
    "reach": {"type": True, "target": False, "max_distance": True, **_SET},
    "joint_position": {"type": True, "gain": False, "joint": True, "target": True, "name": False},
    "posture": {"type": True, "gain": False, "target": True, "name": False},
    "base_position": {"type": True, "gain": False, "target": True, "name": False},
    "base_heading": {"type": True, "gain": False, "target": True, "name": False},
    "joint_limit": {"type": True, "joints": False, "activation": True, "deactivation": True, "rate": False,
                    "hold": False, "lower": False, "upper": False},
    "obstacle": {"type": True, "center": True, "radius": True, "activation": True, "deactivation": True,
                 "rate": False, "one_row": False, "name": False},
}
TOP_KEYS = {"name": False, "description": False, "robot": True, "base": False, "initial": True, "controller": False,
            "tasks": True, "goals": False, "simulation": True, "events": False, "expect": False, "bodies": False,
            "collision": False,
            "obstacles": False, "world": False, "current": False, "dynamics": False, "mujoco": False}
# The other tables, key -> required (the loader checks against these; docs/scenario_reference.md
# is generated from them).
ROBOT_KEYS = {"urdf": False, "mjcf": False, "tip": True, "root": False, "mount": False}  # urdf or mjcf: exactly one
MOUNT_KEYS = {"xyz": False, "rpy": False}
THRUSTER_BASE_KEYS = {"model": True, "layout": False, "thrusters": False, "damping": False, "weights": False,
                      "max_thrust": False, "axes": False}
THRUSTER_KEYS = {"name": True, "position": True, "direction": True}
INITIAL_KEYS = {"eta": False, "q": False}
GOAL_KEYS = {"position": False, "offset": False, "rpy": False}
CONTROLLER_KEYS = {"damping": False, "max_velocity": False, "tolerance": False, "switching": False, "saturation": False,
                   "solver": False, "max_acceleration": False}
SIMULATION_KEYS = {"duration": True, "control_rate": False, "plant_rate": False, "tolerance": False, "plant": False}
# The physics of a MuJoCo run (kinstack.mujoco.PhysicsOptions), key -> required.
MUJOCO_KEYS = {"joint_gain": False, "joint_time_constant": False, "joint_armature": False, "autopilot_time_constant": False, "buoyancy": False,
               "buoyancy_offset": False, "linear_damping": False, "quadratic_damping": False,
               "thruster_velocity_gain": False, "attitude_frequency": False, "rotor_arm": False,
               "rotor_thrust_to_weight": False, "rotor_torque": False, "friction": False, "exclude": False, "wheel_gain": False,
               "steering_gain": False}
EVENT_KEYS = {"time": True, "action": True, "thruster": False}
CURRENT_KEYS = {"steady": False, "gust_amplitude": False, "gust_periods": False, "seed": False}
DYNAMICS_KEYS = {
    "first_order_lag": {"model": True, "time_constants": False, "noise": False, "bias": False, "seed": False},
    "mass_damping": {"model": True, "mass": True, "damping": False, "kp": False, "ki": False, "noise": False, "bias": False,
                     "seed": False},
}
EXPECT_KEYS = {"converged": False, "max_final_error": False, "min_clearance": False, "max_joint_limit_violation": False,
               "min_margin": False}
SHAPE_KEYS = {
    "sphere": {"name": True, "shape": True, "radius": True, "center": False, "link": False},
    "capsule": {"name": True, "shape": True, "radius": True, "a": True, "b": True, "link": False},
    "plane": {"name": True, "shape": True, "normal": True, "offset": True},
}


COLLISION_KEYS = {"srdf": False, "exclude": False, "package_dirs": False}

# A sweep file (kinstack.sweep): its top-level keys, and the keys of one [[vary]] table besides
# its distribution (exactly one of VARY_DISTRIBUTIONS).
SWEEP_KEYS = {"scenario": True, "runs": False, "seed": False, "duration": False, "success": False, "vary": True,
              "set": False, "objective": False, "direction": False}
VARY_DISTRIBUTIONS = ("uniform", "normal", "choice", "range")
VARY_KEYS = {"key": True, "offset_of": False, **{d: False for d in VARY_DISTRIBUTIONS}}

# One line per key: meaning and units (the sections name the tables above).
DOCS = {
    "": {
        "name": "run name (default: the file's stem)", "description": "one line shown by `kinstack run`",
        "robot": "a shipped robot's name, or a table `{ urdf, tip, root, mount }` (or `mjcf` in place of `urdf`)",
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
        "mujoco": "the physics of a MuJoCo run (`plant = \"mujoco\"`, `--plant mujoco`; kinstack.mujoco)",
    },
    "mujoco": {"joint_gain": "[N m s/rad] each arm joint's velocity servo, within the URDF's effort, at the least (default 20)",
               "joint_time_constant": "[s] the servos' time constant: a joint's gain is at least its largest inertia over it (default 0.01)",
               "joint_armature": "[kg m^2] each arm joint's rotor inertia (default 0.01)",
               "autopilot_time_constant": "[s] the body-velocity loop of girona500 and floating (default 0.3)",
               "buoyancy": "the vehicle's buoyancy over its weight, in water (default 1: neutral)",
               "buoyancy_offset": "[m] the centre of buoyancy above the vehicle's centre of mass (default 0.05)",
               "linear_damping": "(6,) body x, y, z [N s/m], roll, pitch, yaw [N m s/rad] (default: the thruster "
                                 "model's damping on its axes, else mass / 1 s and 2 x inertia / 1 s)",
               "quadratic_damping": "(6,) [N s^2/m^2, N m s^2/rad^2] (default 0)",
               "thruster_velocity_gain": "(6,) body x, y, z [N s/m], roll, pitch, yaw [N m s/rad]: a thruster vehicle's "
                                         "velocity loop on MuJoCo's measured twist, thrusts = allocation(D nu_cmd + "
                                         "K (nu_cmd - nu)) (default 0: the allocation alone, open loop)",
               "attitude_frequency": "[rad/s] a multirotor's roll-pitch loop, critically damped (default 20)",
               "rotor_arm": "[m] a multirotor's four rotors from its centre, an X (default 0.25)",
               "rotor_thrust_to_weight": "each rotor's largest thrust over its share of the robot's weight, > 1 (default 2)",
               "rotor_torque": "[m] a rotor's reaction torque about body z per newton of its thrust (default 0.016)",
               "friction": "sliding friction coefficient of every geom, the wheels' on the ground too (default 1)",
               "wheel_gain": "[N m s/rad] each wheel's velocity servo, unicycle and differential_drive; twice it on a car's "
                             "differential (default 2)",
               "steering_gain": "[N m/rad] a car's steering position servos, damped by a tenth of it [N m s/rad] (default 20)",
               "exclude": "[[link, link], ...]: pairs MuJoCo never collides (a joint housing inside the vehicle's frame)"},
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
    "robot": {"urdf": "URDF path (relative to the file)",
              "mjcf": "or an MJCF path (a robot written for MuJoCo: kinstack.mujoco.robot_from_mjcf, the extra kinstack[mujoco]); "
                      "its bodies are the links", "tip": "tip link", "root": "first link (default: the URDF root)",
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
                                 'the first that exceeds a bound keep their solution; that level is scaled, those below dropped)',
                   "solver": '`"recursive"` (default: the lecture\'s recursion) or `"hqp"` (the hierarchical QP: '
                             'max_velocity and max_acceleration hard, set tasks as velocity-damper inequalities)',
                   "max_acceleration": 'solver `"hqp"` only: one bound or one per DOF [m/s^2, rad/s^2] on the change of the '
                                       'command per control period (dt = 1 / control_rate), hard'},
    "simulation": {"duration": "[s]", "control_rate": "[Hz] (default 100)",
                   "plant_rate": "[Hz], an integer multiple of control_rate (default 1000)",
                   "tolerance": "goal convergence threshold [m] (default 0.01)",
                   "plant": 'what the controller drives: `"kinematic"` (default: kinstack\'s base models) or `"mujoco"` '
                            "(the MuJoCo physics engine, the extra kinstack[mujoco]; see `[mujoco]`)"},
    "events": {"time": "[s]", "action": '`"fail_thruster"`', "thruster": "thruster name or index"},
    "expect": {"converged": "the run must converge (default true)", "max_final_error": "[m]",
               "min_clearance": "least tip obstacle clearance [m] (default 0)",
               "max_joint_limit_violation": "[rad or m] (default 0)", "min_margin": "least set-task margin (default 0)"},
    "shape": {"name": "referred to by tasks", "shape": "sphere | capsule | plane", "radius": "[m]",
              "center": "(3,) sphere centre [m] (link or world coordinates)", "a": "(3,) capsule end [m]",
              "b": "(3,) capsule end [m]", "link": "the carrying link (bodies only)", "normal": "(3,) plane normal (world)",
              "offset": "[m], free side normal . x >= offset"},
    "sweep": {
        "scenario": "a shipped scenario's name, or a .toml path (relative to the sweep file)",
        "runs": "number of runs (default 100, at most 1,000,000)", "seed": "integer >= 0: the draws (default 0)",
        "duration": "[s] of every run, instead of the scenario's simulation.duration",
        "success": '`"converged"` (default), `"expectations"` (the scenario\'s [expect]) or `"no_error"`',
        "vary": "`[[vary]]`: the keys drawn for each run (below)",
        "set": "`[set]`: scenario keys fixed for every run (`\"tasks[1].activation\" = 0.05`)",
        "objective": "tuning: a figure of the runs to optimise (`min_obstacle_clearance`, ..., `min_clearance[TASK]`)",
        "direction": '`"maximize"` (default) or `"minimize"` the objective',
    },
    "vary": {
        "key": "a scenario key as in the file (`table.key`, `array[index].key`), or a list drawn together",
        "offset_of": "another key: the draw is an offset from its value (a capsule's end from its other end)",
        "uniform": "`[low, high]` (numbers, or arrays of the key's shape)",
        "normal": "`{ mean = ..., std = ... }`", "choice": "an array of values, one drawn",
        "range": "`[start, stop, step]`: one of its values, drawn by index",
    },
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


def _check_documented() -> None:
    tables = {"": TOP_KEYS, "robot": ROBOT_KEYS, "initial": INITIAL_KEYS, "controller": CONTROLLER_KEYS,
              "simulation": SIMULATION_KEYS, "goals": GOAL_KEYS, "events": EVENT_KEYS, "current": CURRENT_KEYS,
              "expect": EXPECT_KEYS, "thrusters": THRUSTER_BASE_KEYS, "thruster": THRUSTER_KEYS, "mujoco": MUJOCO_KEYS,
              "dynamics": {k: 0 for m in DYNAMICS_KEYS.values() for k in m},
              "shape": {k: 0 for m in SHAPE_KEYS.values() for k in m},
              "task": {k: 0 for m in TASK_KEYS.values() for k in m}, "sweep": SWEEP_KEYS, "vary": VARY_KEYS}
    for section, keys in tables.items():
        missing = [k for k in keys if k not in DOCS[section]]
        if missing:
            raise KeyError(f"scenario schema: key(s) {missing} of table {section!r} have no description in DOCS")


_check_documented()
