"""Experiments on physics (``kinstack experiment physics`` and ``kinstack experiment coupling``).

``physics``: every shipped scenario MuJoCo can model, on kinstack's kinematic plant and on
    MuJoCo: final error, time to converge, the smallest clearance by kinstack's geometry, the
    robot-obstacle contacts by MuJoCo's (the kinematic run posed in MuJoCo at each control step:
    :func:`kinstack.mujoco.contacts_along`; the MuJoCo run: its own contact sensors at every plant
    step), the largest tilt, the smallest joint-limit margin and the peak actuator efforts.
``coupling``: the BlueROV2 holds station while its arm's tip draws a fast circle (0.1 m every
    2 s): under MuJoCo the arm's motion pushes the light floating vehicle. The lecture's
    multi-rate scheme (the whole stack at 10 Hz, the arm at 200 Hz for a locked base,
    compensating the vehicle's motion) against a single rate of 10 Hz: the tip error and the
    vehicle's drift, on the kinematic plant and under MuJoCo.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

import kinstack
from kinstack import bases
from kinstack.scenario import load as load_scenario
from kinstack import tasks
from kinstack.mujoco.model import MeshFallbackWarning, PhysicsOptions, build_scene
from kinstack.mujoco.plant import contacts_along
from kinstack.runner import summarize
from kinstack.sim import simulate, simulate_scenario

# The shipped scenarios (kinstack.mujoco.model models every base of theirs).
PHYSICS_SCENARIOS = ("flagship", "uvms_intervention", "thruster_failure", "drone_arm", "kobuki_swift", "youbot",
                     "car_arm", "joint_limits", "obstacle")


def _figures(sc, log, summary, contacts) -> dict:
    clearances = [v for v in summary["min_clearance"].values()]
    if summary["min_obstacle_clearance"] is not None:
        clearances.append(summary["min_obstacle_clearance"])
    margins = log.limit_margins[:, np.isfinite(log.joint_limits).all(axis=1)] if log.limit_margins.size else np.zeros((0, 0))
    effort = log.physics.get("peak_effort", {}) if log.physics else {}
    return {
        "converged": summary["converged"], "time_to_converge": summary["time_to_converge"],
        "final_position_error": summary["final_position_error"],
        "min_clearance": min(clearances) if clearances else None,
        "robot_obstacle_contacts": sum(c["kind"] == "robot-obstacle" for c in contacts),
        "max_penetration": max((c["max_penetration"] for c in contacts if c["kind"] == "robot-obstacle"), default=0.0),
        "max_tilt": float(np.abs(log.eta[:, 3:5]).max()),
        "min_joint_limit_margin": float(margins.min()) if margins.size else None,
        "peak_arm_effort": effort.get("arm"), "peak_base_effort": effort.get("base"),
        "peak_base_command": float(np.abs(log.actuators).max()) if log.actuators.size else None,
    }


def run_physics(names=PHYSICS_SCENARIOS) -> tuple[dict, dict]:
    out, logs = {}, {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MeshFallbackWarning)
        for name in names:  # a shipped scenario's name or a scenario file
            sc = load_scenario(name)
            name = sc.name
            for plant in ("kinematic", "mujoco"):
                log = simulate_scenario(sc, plant=plant)
                summary = summarize(log, sc)
                if plant == "kinematic":  # MuJoCo's geometry on the kinematic run
                    scene = build_scene(sc.robot, sc.base, sc.tasks, sc.eta0, sc.plant_rate,
                                        sc.physics_options())
                    contacts = contacts_along(scene, log.eta, log.q, log.t)
                else:
                    contacts = log.contacts
                out[f"{name}/{plant}"] = _figures(sc, log, summary, contacts)
                logs[f"{name}/{plant}"] = log
    return out, logs


# --- coupling -------------------------------------------------------------------------------
CIRCLE_RADIUS = 0.1  # [m]
CIRCLE_PERIOD = 2.0  # [s]
COUPLING_GAIN = 8.0  # [1/s] the tip task's: about the largest the 10 Hz single rate tolerates (K dt = 0.8)
# The BlueROV2's frame is open where the arm stows (as in the uvms_intervention scenario).
COUPLING_EXCLUDE = (("bluerov2", "alpha_link2"), ("bluerov2", "alpha_link3"))


def coupling_setup():
    """The BlueROV2 (11.5 kg, four controlled DOF: yaw, x, y, z; roll and pitch held by its
    buoyancy) with its arm (four links): the tip's task above heading and position tasks that
    hold the vehicle on station."""
    from kinstack.thruster_layouts import THRUSTER_LAYOUTS

    robot = kinstack.load_robot("bluerov2_alpha", base=("yaw", "x", "y", "z"))
    base = bases.ThrusterVehicle(THRUSTER_LAYOUTS["bluerov2_alpha"], axes=("yaw", "x", "y", "z"), damping=[4.0, 30.0, 30.0, 30.0],
                             max_thrust=40.0)
    eta0 = np.array([0.0, 0.0, 3.0, 0.0, 0.0, 0.0])
    q0 = np.array([0.0, 0.8, -1.2, 0.0])
    start = np.asarray(robot.ee_pose(eta0, q0))[:3, 3]
    tip = tasks.Position(start, COUPLING_GAIN)
    stack = [tasks.JointLimit(j, 0.1, 0.2, rate=0.5) for j in range(3)] + [tip, tasks.BaseHeading(0.0, 1.0),
                                                                         tasks.BasePosition(eta0[:3], 1.0)]
    ctrl = kinstack.TaskPriority(robot, stack, max_velocity=1.0)
    return robot, ctrl, base, eta0, q0, tip, start


def _circle(start, t: float) -> np.ndarray:
    """The tip's target: a circle in the vehicle's y-z plane through the tip's start."""
    a = 2 * math.pi * t / CIRCLE_PERIOD
    return start + CIRCLE_RADIUS * np.array([0.0, math.sin(a), 1.0 - math.cos(a)])


COUPLING_MODES = ("single_rate", "multi_rate")


def run_coupling(duration=12.0, full_rate=10.0, arm_rate=200.0, settle=3.0) -> tuple[dict, dict]:
    out, logs = {}, {}
    for plant in ("kinematic", "mujoco"):
        for mode in COUPLING_MODES:
            robot, ctrl, base, eta0, q0, tip, start = coupling_setup()
            rate = full_rate if mode == "single_rate" else arm_rate

            def move_target(t, eta, q, zeta, tip=tip, start=start, rate=rate):
                tip.target = _circle(start, t + 1.0 / rate)  # the target of the next control step

            step = kinstack.MultiRateScheduler(ctrl, full_rate, arm_rate).step if mode == "multi_rate" else None
            physics = PhysicsOptions(z_down=True, exclude=COUPLING_EXCLUDE) if plant == "mujoco" else None
            log = simulate(robot, ctrl, base, eta0, q0, duration, control_rate=rate, plant_rate=1000.0,
                           on_control=move_target, step=step, plant=plant, physics=physics)
            keep = log.t >= settle
            target = np.array([_circle(start, t) for t in log.t[keep]])
            e = np.linalg.norm(log.tip[keep] - target, axis=1)
            drift = np.linalg.norm(log.eta[keep, :3] - eta0[:3], axis=1)
            out[f"{plant}/{mode}"] = {"control_rate_hz": rate, "rms_tip_error": float(np.sqrt(np.mean(e**2))),
                                      "max_tip_error": float(e.max()), "max_vehicle_drift": float(drift.max()),
                                      "max_tilt": float(np.abs(log.eta[keep, 3:5]).max())}
            logs[f"{plant}/{mode}"] = (log, start)
    for plant in ("kinematic", "mujoco"):
        out[f"{plant}_rms_reduction"] = out[f"{plant}/single_rate"]["rms_tip_error"] / out[f"{plant}/multi_rate"]["rms_tip_error"]
        out[f"{plant}_drift_reduction"] = (out[f"{plant}/single_rate"]["max_vehicle_drift"]
                                           / out[f"{plant}/multi_rate"]["max_vehicle_drift"])
    return out, logs


def plot_coupling(logs, path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for key, (log, start) in logs.items():
        target = np.array([_circle(start, t) for t in log.t])
        ax1.semilogy(log.t, np.linalg.norm(log.tip - target, axis=1), label=key)
        ax2.plot(log.t, np.linalg.norm(log.eta[:, :3] - log.eta[0, :3], axis=1), label=key)
    ax1.set_ylabel("tip error [m]")
    ax2.set_ylabel("vehicle drift [m]")
    ax2.set_xlabel("t [s]")
    ax1.legend(fontsize=8)
    ax1.set_title(f"BlueROV2: tip on a {CIRCLE_RADIUS} m circle every {CIRCLE_PERIOD:g} s, vehicle holding station")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def format_physics(results: dict) -> str:
    from kinstack.tables import rows_table

    cols = ["converged", "time_to_converge", "final_position_error", "min_clearance", "robot_obstacle_contacts",
            "max_penetration", "max_tilt", "min_joint_limit_margin", "peak_arm_effort", "peak_base_effort"]
    head = ("| scenario / plant | converged | time to converge [s] | final error [m] | least clearance, kinstack [m] |"
            " robot-obstacle contacts, MuJoCo | deepest [m] | largest tilt [rad] | least joint-limit margin [rad] |"
            " peak joint torque [N m] | peak base effort [N] |")
    return rows_table(head, results, cols)


def format_coupling(results: dict) -> str:
    rows = [f"| {k} | {r['control_rate_hz']:g} | {r['rms_tip_error']:.4f} | {r['max_tip_error']:.4f} | "
            f"{r['max_vehicle_drift']:.4f} | {r['max_tilt']:.4f} |" for k, r in results.items() if isinstance(r, dict)]
    return "\n".join(["| plant / controller | arm update rate [Hz] | tip error RMS [m] | tip error max [m] | "
                      "vehicle drift max [m] | tilt max [rad] |", "|---|---|---|---|---|---|", *rows,
                      f"\nThe multi-rate scheme reduces the RMS tip error {results['kinematic_rms_reduction']:.2f}x on the "
                      f"kinematic plant and {results['mujoco_rms_reduction']:.2f}x under MuJoCo, the vehicle's largest "
                      f"drift {results['kinematic_drift_reduction']:.2f}x and {results['mujoco_drift_reduction']:.2f}x."])
