"""Runs a scenario: simulation, summary.json, log.npz and the plots."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from kinstack.scenario import Scenario, load as load_scenario
from kinstack.sim import Log, simulate_scenario
from kinstack.tasks import (
    Altitude,
    Clearance,
    FieldOfView,
    HorizontalAttitude,
    Manipulability,
)


def _extreme(log: Log, sc: Scenario, kind) -> float | None:
    """The worst value of sigma over the run (plant sub-steps) for the tasks of a kind: the least
    for a lower bound, the largest for an upper bound (sigma = limit +- margin)."""
    worst = None
    for i, task in enumerate(sc.tasks):
        if type(task) is kind and log.task_margins is not None:
            m = float(np.nanmin(log.task_margins[:, i]))
            value = task.limit + m if task.bound == "lower" else task.limit - m
            if worst is None or (value < worst if task.bound == "lower" else value > worst):
                worst = value
    return worst


SERVO_LAG = 0.2  # a joint whose RMS rate error exceeds this share of its RMS command is lagging
SERVO_LAG_FLOOR = 0.01  # [rad/s or m/s] and exceeds this


def servo_tracking(log: Log) -> dict:
    """How a physics run's arm followed its commands: per joint, the RMS of the commanded rate
    and of its error (the measured rate between control steps minus the command held over the
    step) [rad/s or m/s], its servo's peak torque and effort limit; and ``warnings`` for a joint
    that reached its effort limit or lags its command (RMS error above SERVO_LAG of its RMS
    command and above SERVO_LAG_FLOOR). Empty for a run without physics."""
    efforts = (log.physics or {}).get("joint_effort")
    if not efforts or len(log.t) < 2:
        return {}
    nb = log.zeta.shape[1] - log.q.shape[1]
    dt = np.diff(log.t)[:, None]
    rates = np.diff(log.q, axis=0) / dt
    cmd = log.zeta[:-1, nb:]
    joints, warnings = {}, []
    for j, name in enumerate(log.joint_names):
        e = efforts.get(name, {})
        rms_cmd = float(np.sqrt(np.nanmean(cmd[:, j] ** 2)))
        rms_err = float(np.sqrt(np.nanmean((rates[:, j] - cmd[:, j]) ** 2)))
        joints[name] = {"rms_command": rms_cmd, "rms_error": rms_err, "peak_torque": e.get("peak"), "limit": e.get("limit")}
        if e.get("limit") and e.get("peak", 0.0) >= 0.999 * e["limit"]:
            warnings.append(f"joint {name!r} reached its effort limit ({e['limit']:g} N m): it cannot follow its "
                            "command there (raise the URDF's effort, or slow the controller)")
        if rms_err > max(SERVO_LAG * rms_cmd, SERVO_LAG_FLOOR):
            warnings.append(f"joint {name!r} lags its command: RMS rate error {rms_err:.3g} against an RMS command of "
                            f"{rms_cmd:.3g} (more than {SERVO_LAG:.0%}; mujoco.joint_gain or joint_time_constant)")
    return {"servo_tracking": joints, "warnings": warnings}


def summarize(log: Log, sc: Scenario) -> dict:
    """The figures of a run (units in the key descriptions of the README)."""
    err = log.goal_error
    tol = sc.tolerance
    n_goals = max(len(sc.goals), 1)
    on_last_goal = log.goal_index == n_goals - 1 if len(sc.goals) else np.ones(len(err), dtype=bool)
    converged = bool(len(err) and np.isfinite(err[-1]) and err[-1] < tol and on_last_goal[-1])
    time_to_converge = None
    if converged:
        bad = np.nonzero(~((err < tol) & on_last_goal))[0]
        time_to_converge = float(log.t[bad[-1] + 1]) if len(bad) else 0.0
    # Safety figures from the plant sub-steps (the log's margins and clearances are the least
    # over each control step's sub-steps), not only from the control steps.
    lim = log.joint_limits
    finite = np.isfinite(lim).all(axis=1)
    violation = 0.0
    if finite.any() and log.limit_margins.size:
        violation = float(max(0.0, -log.limit_margins[:, finite].min()))
    switches, set_tasks = {}, {}
    for i, task in enumerate(sc.tasks):
        if task.kind == "set":
            switches[task.name] = int(np.count_nonzero(np.diff(log.activations[:, i]) != 0))
            margins = log.task_margins[:, i] if log.task_margins is not None else np.array([math.nan])
            set_tasks[task.name] = {
                "min_margin": float(np.nanmin(margins)) if np.isfinite(margins).any() else None,
                "active_steps": int(np.count_nonzero(log.activations[:, i] != 0)),
            }
    worst_conflict = None
    if log.task_residuals is not None and log.task_residuals.size and np.max(log.task_residuals) > 0:
        k, i = np.unravel_index(int(np.argmax(log.task_residuals)), log.task_residuals.shape)
        worst_conflict = {
            "task": log.task_names[i],
            "time": float(log.t[k]),
            "residual": float(log.task_residuals[k, i]),
            "rank": int(log.task_ranks[k, i]),
            "rank_deficient": bool(log.task_deficient[k, i]),
        }
    return {
        "scenario": sc.name,
        "final_position_error": float(err[-1]) if len(err) and np.isfinite(err[-1]) else None,
        "min_obstacle_clearance": float(log.clearances.min()) if log.clearances.size else None,
        "max_joint_limit_violation": violation,
        # Whole-body and UVMS figures, from the plant sub-steps: surface distance per body pair
        # [m], least vehicle altitude [m], largest tilt [rad], least manipulability, largest
        # camera view angle [rad] (None when the stack has no such task).
        "min_clearance": {t.name: float(np.nanmin(log.task_margins[:, i]))
                          for i, t in enumerate(sc.tasks) if isinstance(t, Clearance)},
        "min_altitude": _extreme(log, sc, Altitude),
        "max_tilt": _extreme(log, sc, HorizontalAttitude),
        "min_manipulability": _extreme(log, sc, Manipulability),
        "max_view_angle": _extreme(log, sc, FieldOfView),
        "set_tasks": set_tasks,
        "activation_switches": switches,
        "base_path_length": float(np.sum(np.linalg.norm(np.diff(log.eta[:, :3], axis=0), axis=1))),
        "tip_path_length": float(np.sum(np.linalg.norm(np.diff(log.tip, axis=0), axis=1))),
        "duration": float(sc.duration),
        "converged": converged,
        "time_to_converge": time_to_converge,
        "goals_reached": int(log.goal_index[-1] + (1 if converged else 0)) if len(sc.goals) else int(converged),
        "max_speed": float(np.max(np.abs(log.zeta))) if log.zeta.size else 0.0,
        "tolerance": tol,
        "worst_conflict": worst_conflict,
        # A physics engine's run: the engine and its version, and its own contact list (each pair
        # of geoms that touched: names, kind robot-obstacle or robot-self, first time [s], plant
        # steps, deepest penetration [m]); robot_obstacle_contacts counts the first kind.
        **({"physics": dict(log.physics), "contacts": list(log.contacts),
            "robot_obstacle_contacts": sum(c["kind"] == "robot-obstacle" for c in log.contacts)} if log.physics else {}),
        **servo_tracking(log),
    }


def check_expectations(summary: dict, sc: Scenario) -> list[str]:
    """Failures of the scenario's own goals ([expect] table, plus no set task violated)."""
    problems = []
    e = sc.expect
    if e.get("converged", True) and not summary["converged"]:
        problems.append(f"did not converge (final error {summary['final_position_error']} m, tolerance {sc.tolerance} m)")
    if "max_final_error" in e and (summary["final_position_error"] or math.inf) > e["max_final_error"]:
        problems.append(f"final error {summary['final_position_error']} m > {e['max_final_error']} m")
    if summary["min_obstacle_clearance"] is not None and summary["min_obstacle_clearance"] < e.get("min_clearance", 0.0):
        problems.append(f"obstacle clearance {summary['min_obstacle_clearance']:.4f} m < {e.get('min_clearance', 0.0)} m")
    if summary["max_joint_limit_violation"] > e.get("max_joint_limit_violation", 0.0):
        problems.append(f"joint limits violated by {summary['max_joint_limit_violation']:.4f}")
    for name, figures in summary.get("set_tasks", {}).items():
        if name.startswith(("joint_limit", "obstacle")) or figures["min_margin"] is None:
            continue  # the two checks above
        if figures["min_margin"] < e.get("min_margin", 0.0):
            problems.append(f"set task {name} left its safe set (margin {figures['min_margin']:.4f})")
    return problems


def _jsonable(x):
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.generic):
        return x.item()
    return x


def scene(log: Log, sc: Scenario) -> dict:
    """What a run's folder holds besides log.npz (scene.json): the robot (URDF, tip, root, base
    axes), the world's orientation, the shapes the tasks avoid, the robot's collision bodies, the
    goals and the cameras of the field-of-view tasks."""
    from kinstack.tasks import FieldOfView

    cameras = [{"task": t.name, "frame": sc.robot.frame_names[t.frame_index], "axis": t.axis, "target": t.target,
                "max_angle": float(t.limit)} for t in sc.tasks if isinstance(t, FieldOfView) and t.frame_index >= 0]
    return _jsonable({
        "scenario": sc.name,
        "robot": sc.robot_spec,
        "z_down": bool(sc.z_down),
        "world_shapes": log.world_shapes,
        "robot_bodies": [{"frame": b[0], "type": b[1], "a": b[2], "b": b[3], "radius": b[4]} for b in log.robot_bodies],
        "goals": log.goals if log.goals is not None else [],
        "cameras": cameras,
    })


def run(scenario, out_dir=None, duration: float | None = None, progress: bool = False, plots: bool = True,
        animation: bool = True, stream: bool = False, on_control=None, plant: str | None = None) -> tuple[Log, dict]:
    """Loads (if given a path or name), simulates and, with ``out_dir``, writes summary.json,
    log.npz and the plots. ``duration`` [s] shortens the run. ``stream`` (with ``out_dir``)
    writes the time series to ``out_dir/log/*.npy`` while the run goes instead of keeping them
    in memory and writing log.npz (for long runs; read them with ``kinstack.sim.open_stream``).
    ``on_control(t, eta, q, zeta)`` is called at every control step (the live viewer uses it).
    ``plant``: what the controller drives, one of :data:`kinstack.sim.PLANTS` (default: the
    scenario's ``[simulation] plant``); see :func:`kinstack.sim.simulate`."""
    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    if duration is not None:
        sc.duration = float(duration)
    if stream and out_dir is None:
        from kinstack._core import InvalidArgumentError

        raise InvalidArgumentError("run(stream=True) needs out_dir: the time series are written there")
    if out_dir is not None:
        from kinstack.files import output_folder

        output_folder(out_dir)  # before the run: a folder that cannot be written fails now, not after it
    log = simulate_scenario(sc, progress=progress, on_control=on_control,
                            stream=Path(out_dir) / "log" if stream else None, plant=plant)
    log.z_down = sc.z_down
    summary = summarize(log, sc)
    summary["problems"] = check_expectations(summary, sc)
    if out_dir is not None:
        from kinstack.files import output_folder, write_text

        out = output_folder(out_dir)
        if not stream:
            log.save(out / "log.npz")
        if plots:
            from kinstack import plots as plotting
            summary["plots"] = [p.name for p in plotting.plot_all(log, sc.robot, out, title=sc.name, animation=animation)]
        write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
        # What the viewer and the exports need besides the time series: the robot, the world.
        write_text(out / "scene.json", json.dumps(scene(log, sc), indent=1) + "\n")
    return log, summary
