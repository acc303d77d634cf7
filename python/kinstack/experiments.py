"""The practical extensions of lecture 4, section 3 (and section 1.1's warning), measured.

``kinstack experiment base_dynamics``: a slow, inaccurate base; the plain controller against
    each remedy (a) slow everything down, (b) slow down by the distance to the goal, (c) weight
    the base DOF as the goal comes within the arm's reach.
``kinstack experiment multirate``: the AUV holding its tip on a target under currents and
    gusts, single rate against multi-rate.
``kinstack experiment switching``: the jump of the commanded velocities when set tasks switch,
    discrete against continuous switching, in the joint-limit and obstacle scenarios.
``kinstack experiment physics`` and ``coupling``: on MuJoCo (:mod:`kinstack.mujoco_experiments`).

Each writes ``summary.json`` and a plot into its output folder and returns the figures.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

import kinstack
from kinstack import bases
from kinstack import dynamics
from kinstack.scenario import SCENARIO_DIR, load as load_scenario
from kinstack import tasks
from kinstack.runner import summarize
from kinstack.tables import rows_table
from kinstack.sim import simulate, simulate_scenario

ROOT_SCENARIOS = SCENARIO_DIR


# --- metrics --------------------------------------------------------------------------------
def step_metrics(log, tolerance=0.02, band=0.02):
    """Settling time, overshoot and oscillations of the tip's approach to one goal.

    settling_time [s]: from then on the position error stays below ``band`` times the initial
    error (at least ``tolerance``); overshoot [m]: how far the tip went past the goal along the
    initial direction of approach; oscillations: sign changes of that signed distance once
    within 10 % of the initial error; mission_time [s]: error below ``tolerance`` for good.
    """
    err_vec = log.goals[-1] - log.tip if log.goals is not None else None
    e = np.linalg.norm(err_vec, axis=1)
    direction = err_vec[0] / np.linalg.norm(err_vec[0])
    along = err_vec @ direction  # > 0 before the goal, < 0 past it
    threshold = max(band * e[0], tolerance)

    def settle(th):
        bad = np.nonzero(e >= th)[0]
        if len(bad) == 0:
            return 0.0
        return float(log.t[bad[-1] + 1]) if bad[-1] + 1 < len(e) else None

    close = np.nonzero(e < 0.1 * e[0])[0]
    tail = along[close[0]:] if len(close) else along[-1:]
    signs = np.sign(tail[np.abs(tail) > 1e-4])
    return {
        "settling_time": settle(threshold),
        "mission_time": settle(tolerance),
        "overshoot": float(max(0.0, -along.min())),
        "oscillations": int(np.count_nonzero(np.diff(signs) != 0)) if len(signs) > 1 else 0,
        "final_error": float(e[-1]),
        "base_path_length": float(np.sum(np.linalg.norm(np.diff(log.eta[:, :3], axis=0), axis=1))),
    }


# --- base dynamics (section 3.1) ------------------------------------------------------------
def base_dynamics_setup(remedy: str, goal_offset=(2.5, 0.8, 0.4)):
    """The Girona500 AUV with a slow base velocity loop (tau = 2 s linear, 1.5 s yaw), a biased
    and noisy velocity feedback and a goal ``goal_offset`` [m] from the tip."""
    robot = kinstack.load_robot("girona500_arm")
    eta0 = np.array([0.0, 0.0, 2.0, 0.0, 0.0, 0.0])
    q0 = np.array([0.0, 0.6, 0.8, 0.0])
    goal = robot.ee_pose(eta0, q0)[:3, 3] + np.asarray(goal_offset)
    stack = [tasks.JointLimit(j, 0.05, 0.12, rate=0.5) for j in range(3)]
    position = tasks.Position(goal, 1.0)
    stack.append(position)
    ctrl = kinstack.TaskPriority(robot, stack, max_velocity=0.6)
    goal_index = len(stack) - 1
    if remedy == "slow":
        ctrl.velocity_scale_setting = 0.3
    elif remedy == "slowdown":
        ctrl.set_slowdown(goal_index, distance=4.0, min_scale=0.2)
    elif remedy == "reach":
        ctrl.set_reach_weighting(goal_index, inner=0.6, outer=1.0, base_weight=200.0)
    elif remedy == "slowdown+reach":
        ctrl.set_slowdown(goal_index, distance=4.0, min_scale=0.2)
        ctrl.set_reach_weighting(goal_index, inner=0.6, outer=1.0, base_weight=200.0)
    elif remedy != "plain":
        raise kinstack.InvalidArgumentError(f"unknown remedy {remedy!r}")
    base = dynamics.FirstOrderLag(bases.Girona500(max_linear=0.6, max_yaw_rate=0.5), time_constants=[2.0, 2.0, 2.0, 1.5, 1.5, 1.5],
                           noise=0.003, bias=[0.002, -0.002, 0.0, 0, 0, 0.0], seed=1)
    return robot, ctrl, base, eta0, q0, position, goal


REMEDIES = ["plain", "slow", "slowdown", "reach", "slowdown+reach"]


def run_base_dynamics(duration=60.0, goal_offsets=None):
    """Every remedy on two goals: one out of the arm's reach, one within it."""
    goal_offsets = goal_offsets or {"far": (2.5, 0.8, 0.4), "in_reach": (0.25, 0.2, 0.15)}
    results = {}
    logs = {}
    for goal_name, offset in goal_offsets.items():
        for remedy in REMEDIES:
            robot, ctrl, base, eta0, q0, position, goal = base_dynamics_setup(remedy, offset)
            log = simulate(robot, ctrl, base, eta0, q0, duration, control_rate=20, plant_rate=1000, goal_task=position, goals=[goal])
            results[f"{goal_name}/{remedy}"] = step_metrics(log)
            logs[f"{goal_name}/{remedy}"] = log
    return results, logs


# --- multi-rate (section 3.2) ---------------------------------------------------------------
def multirate_setup():
    robot = kinstack.load_robot("girona500_arm")
    eta0 = np.array([0.0, 0.0, 2.0, 0.0, 0.0, 0.0])
    q0 = np.array([0.0, 0.6, 0.8, 0.0])
    target = robot.ee_pose(eta0, q0)[:3, 3]
    # Gain 8 [1/s]: about the largest the 10 Hz single-rate loop tolerates (K dt = 0.8).
    stack = [tasks.JointLimit(j, 0.05, 0.12, rate=0.5) for j in range(3)] + [tasks.Position(target, 8.0)]
    ctrl = kinstack.TaskPriority(robot, stack, max_velocity=1.0)
    base = dynamics.FirstOrderLag(bases.Girona500(max_linear=0.6, max_yaw_rate=0.5), time_constants=[1.5, 1.5, 1.5, 1.0, 1.0, 1.0],
                           current=dynamics.Current(steady=(0.05, -0.03, 0.0), gust_amplitude=0.15, gust_periods=(3.0, 5.0, 8.0), seed=3),
                           seed=2)
    return robot, ctrl, base, eta0, q0, stack[-1], target


# single rate; the lecture's multi-rate (arm for a fixed base, held base command added); two-pass
# (the arm with the held base command as a known motion).
MULTIRATE_MODES = ("single_rate", "multi_rate", "multi_rate_two_pass", "multi_rate_two_pass_measured")


def _two_pass_measured(robot, ctrl, base, ratio):
    """Two-pass multi-rate with the base velocity measured at every arm tick (the base model's
    realized twist, as a DVL and a gyro would give it) instead of the held command."""
    nb, state = robot.n_base, {"tick": 0, "held": np.zeros(robot.n_base)}

    def step(eta, q):
        if state["tick"] % ratio == 0:
            zeta = ctrl.update(eta, q).copy()
            state["held"] = zeta[:nb].copy()
        else:
            measured = bases.quasi_velocities(robot.base_axes, *base.twist(np.zeros(len(base.actuator_names)), eta), eta)
            zeta = ctrl.update_arm_only(eta, q, base_velocity=measured).copy()
            zeta[:nb] = state["held"]
        state["tick"] += 1
        return zeta

    return step


def run_multirate(duration=60.0, full_rate=10.0, arm_rate=200.0, settle=5.0):
    out, logs = {}, {}
    for mode in MULTIRATE_MODES:
        robot, ctrl, base, eta0, q0, task, target = multirate_setup()
        if mode == "single_rate":
            log = simulate(robot, ctrl, base, eta0, q0, duration, control_rate=full_rate, plant_rate=1000, goal_task=task)
        else:
            if mode == "multi_rate_two_pass_measured":
                step = _two_pass_measured(robot, ctrl, base, int(round(arm_rate / full_rate)))
            else:
                arm_tick = "known_base_motion" if mode == "multi_rate_two_pass" else "locked_base"
                step = kinstack.MultiRateScheduler(ctrl, full_rate, arm_rate, arm_tick=arm_tick).step
            log = simulate(robot, ctrl, base, eta0, q0, duration, control_rate=arm_rate, plant_rate=1000, goal_task=task,
                           step=step)
        # The tip error is measured at 1 kHz-equivalent resolution: use the logged control steps
        # after the initial transient.
        keep = log.t >= settle
        e = np.linalg.norm(log.tip[keep] - target, axis=1)
        out[mode] = {"rms_tip_error": float(np.sqrt(np.mean(e**2))), "max_tip_error": float(e.max()),
                     "base_path_length": float(np.sum(np.linalg.norm(np.diff(log.eta[:, :3], axis=0), axis=1))),
                     "control_rate_hz": full_rate if mode == "single_rate" else arm_rate}
        logs[mode] = log
    out["rms_reduction"] = out["single_rate"]["rms_tip_error"] / out["multi_rate"]["rms_tip_error"]
    out["max_reduction"] = out["single_rate"]["max_tip_error"] / out["multi_rate"]["max_tip_error"]
    out["two_pass_rms_reduction"] = out["single_rate"]["rms_tip_error"] / out["multi_rate_two_pass"]["rms_tip_error"]
    out["two_pass_measured_rms_reduction"] = (out["single_rate"]["rms_tip_error"]
                                              / out["multi_rate_two_pass_measured"]["rms_tip_error"])
    return out, logs


# --- task switching (section 1.1) -----------------------------------------------------------
def jump_metrics(log):
    """Largest change of zeta between consecutive cycles (infinity norm), against its typical
    (median) change over the cycles in which the robot is moving (||zeta|| above 5 % of its
    maximum)."""
    dz = np.abs(np.diff(log.zeta, axis=0)).max(axis=1)
    speed = np.linalg.norm(log.zeta[1:], axis=1)
    moving = dz[speed > 0.05 * speed.max()] if speed.max() > 0 else dz
    typical = float(np.median(moving)) if len(moving) else 0.0
    return {"max_jump": float(dz.max()), "typical_change": typical,
            "jump_ratio": float(dz.max() / typical) if typical > 0 else math.inf}


def run_switching(names=("joint_limits", "obstacle")):
    out, logs = {}, {}
    for name in names:
        for mode in ("discrete", "continuous"):
            sc = load_scenario(ROOT_SCENARIOS / f"{name}.toml")
            sc.controller.switching = mode  # the same stack and gains, only the switching differs
            log = simulate_scenario(sc)
            summary = summarize(log, sc)
            out[f"{name}/{mode}"] = jump_metrics(log) | {
                "converged": summary["converged"], "time_to_converge": summary["time_to_converge"],
                "final_position_error": summary["final_position_error"],
                "max_joint_limit_violation": summary["max_joint_limit_violation"],
                "min_obstacle_clearance": summary["min_obstacle_clearance"],
            }
            logs[f"{name}/{mode}"] = log
    return out, logs


SOLVERS = ("recursive", "hqp")


def cycle_times(path, solver, log):
    """Per-cycle time [us] of the scenario's controller along the states of `log` (a fresh copy
    replays them in order, so the hierarchical QP's warm start sees what it saw in the run)."""
    import time

    ctrl = load_scenario(path, {"controller.solver": solver}).controller
    clock = time.perf_counter_ns
    times = np.empty(len(log.t))
    for k, (eta, q) in enumerate(zip(log.eta, log.q)):
        t0 = clock()
        ctrl.update(eta, q)
        times[k] = (clock() - t0) / 1000.0
    return times


def run_solvers(names=None, plant=None):
    """Every shipped scenario with each solver: time to goal, final error, minimum clearance and
    joint margin, limit and bound violations, command smoothness, cycle time; on the scenario's
    plant, or ``plant`` ("kinematic" or "mujoco": then MuJoCo's contacts too)."""
    paths = [Path(n) if str(n).endswith(".toml") else ROOT_SCENARIOS / f"{n}.toml" for n in names] if names \
        else sorted(ROOT_SCENARIOS.glob("*.toml"))
    out, logs = {}, {}
    for path in paths:
        name = path.stem
        for solver in SOLVERS:
            sc = load_scenario(path, {"controller.solver": solver})
            log = simulate_scenario(sc, **({"plant": plant} if plant else {}))
            summary = summarize(log, sc)
            clearances = [summary["min_obstacle_clearance"]] if summary.get("min_obstacle_clearance") is not None else []
            clearances += list((summary.get("min_clearance") or {}).values())
            margins = log.task_margins[:, [i for i, t in enumerate(sc.tasks) if t.kind == "set"]] \
                if log.task_margins is not None else np.zeros((len(log.t), 0))
            bound = sc.controller_options.get("max_velocity")
            bound = np.inf if bound is None or isinstance(bound, str) else np.max(bound)
            switches = sum((summary.get("activation_switches") or {}).values())
            times = cycle_times(path, solver, log)
            out[f"{name}/{solver}"] = jump_metrics(log) | {
                "converged": summary["converged"], "time_to_converge": summary["time_to_converge"],
                "final_position_error": summary["final_position_error"],
                "min_clearance": float(min(clearances)) if clearances else None,
                "min_set_margin": float(np.nanmin(margins)) if margins.size else None,
                "max_joint_limit_violation": summary["max_joint_limit_violation"],
                "max_velocity_excess": float(max(0.0, np.max(np.abs(log.zeta)) - bound)),
                "activation_switches": int(switches),
                "cycle_median_us": float(np.median(times)), "cycle_p99_us": float(np.percentile(times, 99)),
                "problems": summary.get("problems", []),
            }
            if log.physics:  # MuJoCo's contacts, the independent check (not those of the initial pose)
                made = [c for c in log.contacts if not c.get("at_start")]
                out[f"{name}/{solver}"] |= {
                    "robot_obstacle_contacts": sum(c["kind"] == "robot-obstacle" for c in made),
                    "robot_self_contacts": sum(c["kind"] == "robot-self" for c in made)}
            logs[f"{name}/{solver}"] = log
    return out, logs


def _limits_run(robot, solver, rng, outside, steps=400, dt=0.01, vmax=0.5):
    """One closed-loop run of the limits campaign: joint limits on every limited joint, a one-row
    obstacle between the tip and a random goal, a posture that pulls one joint 1 rad beyond its
    upper limit; the start inside the limits, or with that joint 0.15 rad beyond it."""
    lim = robot.joint_limits
    limited = [j for j in range(robot.n_joints) if np.all(np.isfinite(lim[j]))]
    q = np.array([rng.uniform(*lim[j]) if j in limited else rng.uniform(-np.pi, np.pi) for j in range(robot.n_joints)])
    eta = np.r_[rng.uniform(-1, 1, 3), 0.0, 0.0, rng.uniform(-np.pi, np.pi)]
    tip = robot.ee_pose(eta, q)[:3, 3]
    goal = tip + rng.normal(size=3) * 0.5
    pulled = limited[int(rng.integers(0, len(limited)))]
    if outside:
        q[pulled] = lim[pulled][1] + 0.15
    posture = np.zeros(robot.n_joints)
    posture[pulled] = lim[pulled][1] + 1.0
    centre = (tip + goal) / 2
    stack = [tasks.JointLimit(j, 0.2, 0.4, rate=0.5) for j in limited]
    stack += [tasks.Obstacle(centre, 0.08, 0.2, 0.3, rate=0.5, one_row=True), tasks.Position(goal, gain=1.0),
              tasks.Posture(posture, gain=2.0)]
    ctrl = kinstack.TaskPriority(robot, stack, solver=solver, max_velocity=vmax)
    excess, speed, clearance, engaged = [], 0.0, math.inf, 0
    for _ in range(steps):
        zeta = ctrl.update(eta, q)
        speed = max(speed, float(np.max(np.abs(zeta))))
        report = ctrl.report()
        engaged += sum(r.active for r, t in zip(report, stack) if isinstance(t, tasks.JointLimit))
        eta, q = robot.integrate(eta, q, zeta, dt)
        excess.append(max(max(lim[j][0] - q[j], q[j] - lim[j][1]) for j in limited))
        clearance = min(clearance, float(np.linalg.norm(robot.ee_pose(eta, q)[:3, 3] - centre)) - 0.08)
    excess = np.array(excess)
    back = int(np.argmax(excess <= 0)) if np.any(excess <= 0) else len(excess)
    return {"max_excess": float(max(0.0, excess.max())), "monotone": bool(np.all(np.diff(excess[:back]) <= 1e-12)),
            "final_excess": float(max(0.0, excess[-1])), "velocity_excess": max(0.0, speed - vmax),
            "min_obstacle_clearance": clearance, "joint_limits_engaged": engaged > 0}


def run_limits_campaign(runs=20, seed=36):
    """Limits in closed loop over the shipped robots: random goals that pull into a joint limit and
    past an obstacle, starts inside and outside the limits, both solvers (kinematic plant)."""
    out = {}
    from kinstack.robots import ROBOTS

    for name in ROBOTS:
        robot = kinstack.load_robot(name)
        for start in ("inside", "outside"):
            for solver in SOLVERS:
                rng = np.random.default_rng(seed)  # the same runs for both solvers
                rs = [_limits_run(robot, solver, rng, start == "outside") for _ in range(runs)]
                out[f"{name}/{start}/{solver}"] = {
                    "runs": runs,
                    "max_joint_excess": max(r["max_excess"] for r in rs),
                    "runs_beyond_a_limit": sum(r["max_excess"] > 1e-9 for r in rs) if start == "inside" else None,
                    "monotone_recovery": sum(r["monotone"] for r in rs) if start == "outside" else None,
                    "max_final_excess": max(r["final_excess"] for r in rs),
                    "max_velocity_excess": max(r["velocity_excess"] for r in rs),
                    "min_obstacle_clearance": min(r["min_obstacle_clearance"] for r in rs),
                    "runs_with_limits_engaged": sum(r["joint_limits_engaged"] for r in rs),
                }
    return out


# --- plots and the command line -------------------------------------------------------------
def _plot_errors(logs, path, title, goal_of=None):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.2))
    for name, log in logs.items():
        if goal_of is not None:
            e = np.linalg.norm(log.tip - goal_of(name), axis=1)
        else:
            e = log.goal_error
        ax.semilogy(log.t, np.maximum(e, 1e-5), label=name)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("tip position error [m]")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _plot_zeta(logs, path, title):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(logs), 1, figsize=(8, 2.2 * len(logs)), sharex=True, squeeze=False)
    for ax, (name, log) in zip(axes[:, 0], logs.items()):
        labels = [f"base {a}" for a in log.base_axes] + list(log.joint_names)
        for k in range(log.zeta.shape[1]):
            ax.plot(log.t, log.zeta[:, k], lw=0.9, label=labels[k] if k < len(labels) else f"zeta[{k}]")
        ax.set_ylabel("zeta [rad/s or m/s]", fontsize=8)
        ax.set_title(name, fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=6, ncol=min(len(labels), 6), loc="upper right")
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def experiment(name: str, out_dir, scenarios=None, plant=None) -> dict:
    """Runs experiment ``name`` and writes its summary.json and plots in ``out_dir``;
    ``scenarios`` (names or .toml paths) are the ones ``physics`` and ``solvers`` run (default: the
    shipped ones); ``plant`` the one ``solvers`` runs on (default: each scenario's)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if name == "base_dynamics":
        results, logs = run_base_dynamics()
        for goal in ("far", "in_reach"):
            _plot_errors({k.split("/")[1]: v for k, v in logs.items() if k.startswith(goal)}, out / f"errors_{goal}.png",
                         f"slow base (tau = 2 s): goal {'out of' if goal == 'far' else 'within'} the arm's reach")
    elif name == "multirate":
        results, logs = run_multirate()
        target = multirate_setup()[-1]
        _plot_errors(logs, out / "tip_error.png", "AUV holding its tip under currents and gusts", goal_of=lambda _: target)
    elif name == "switching":
        results, logs = run_switching()
        _plot_zeta(logs, out / "zeta.png", "commanded quasi-velocities, discrete and continuous switching")
    elif name == "solvers":
        results, logs = run_solvers(scenarios, plant)
        _plot_errors(logs, out / "goal_error.png", "goal error, the recursion and the hierarchical QP")
    elif name == "limits":
        results = run_limits_campaign()
    elif name in PHYSICS_EXPERIMENTS:  # on MuJoCo (kinstack[mujoco]): imported only here
        from kinstack import mujoco_experiments
        if name == "physics":
            results, _ = mujoco_experiments.run_physics(tuple(scenarios) if scenarios else mujoco_experiments.PHYSICS_SCENARIOS)
        else:
            results, logs = mujoco_experiments.run_coupling()
            mujoco_experiments.plot_coupling(logs, out / "coupling.png")
    else:
        raise kinstack.InvalidArgumentError(f"unknown experiment {name!r}; choose one of {', '.join(EXPERIMENTS)}")
    (out / "summary.json").write_text(json.dumps(results, indent=2) + "\n")
    return results


PHYSICS_EXPERIMENTS = ("physics", "coupling")
EXPERIMENTS = ("base_dynamics", "multirate", "switching", "solvers", "limits", *PHYSICS_EXPERIMENTS)


def format_table(name: str, results: dict) -> str:
    """A Markdown table of an experiment's figures (the README's tables come from here)."""
    if name in PHYSICS_EXPERIMENTS:
        from kinstack import mujoco_experiments
        return mujoco_experiments.format_physics(results) if name == "physics" else mujoco_experiments.format_coupling(results)
    if name == "base_dynamics":
        cols = ["settling_time", "mission_time", "overshoot", "oscillations", "final_error", "base_path_length"]
        head = "| goal / controller | settling [s] | mission [s] | overshoot [m] | oscillations | final error [m] | base path [m] |"
    elif name == "multirate":
        rows = [f"| {m} | {results[m]['control_rate_hz']:g} | {results[m]['rms_tip_error']:.4f} | {results[m]['max_tip_error']:.4f} |"
                for m in MULTIRATE_MODES]
        return "\n".join(["| controller | arm update rate [Hz] | tip error RMS [m] | tip error max [m] |", "|---|---|---|---|", *rows,
                          f"\nRMS reduced {results['rms_reduction']:.2f}x (lecture's multi-rate), "
                          f"{results['two_pass_rms_reduction']:.2f}x (two-pass, held command), "
                          f"{results['two_pass_measured_rms_reduction']:.2f}x (two-pass, measured base velocity); "
                          f"maximum {results['max_reduction']:.2f}x (lecture's)."])
    elif name == "limits":
        cols = ["runs", "runs_with_limits_engaged", "max_joint_excess", "runs_beyond_a_limit", "monotone_recovery",
                "max_final_excess", "max_velocity_excess", "min_obstacle_clearance"]
        head = ("| robot / start / solver | runs | joint limits engaged | largest excess beyond a limit [rad or m] |"
                " runs beyond a limit | monotone recoveries | excess at the end | velocity bound excess |"
                " min obstacle clearance [m] |")
    elif name == "solvers":
        cols = ["converged", "time_to_converge", "final_position_error", "min_clearance", "min_set_margin",
                "max_joint_limit_violation", "max_velocity_excess", "max_jump", "activation_switches", "cycle_median_us",
                "cycle_p99_us"]
        head = ("| scenario / solver | converged | time to goal [s] | final error [m] | min clearance [m] | min set margin |"
                " joint-limit violation | bound excess | largest change of zeta | switches | cycle median [us] |"
                " cycle p99 [us] |")
        if any("robot_obstacle_contacts" in r for r in results.values()):
            cols += ["robot_obstacle_contacts", "robot_self_contacts"]
            head += " contacts robot-world | contacts robot-self |"
    else:
        cols = ["max_jump", "typical_change", "jump_ratio", "converged", "time_to_converge", "final_position_error",
                "max_joint_limit_violation", "min_obstacle_clearance"]
        head = ("| scenario / switching | largest change of zeta | typical change | ratio | converged | time to converge [s] |"
                " final error [m] | joint-limit violation | min clearance [m] |")
    return rows_table(head, results, cols)
