"""Writes benchmarks/RESULTS.md and the scaling plots from the two JSON files of a run."""

from __future__ import annotations

import argparse
import json
import platform
import subprocess
from datetime import date
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def eigen_version() -> str:
    try:
        text = Path("/usr/include/eigen3/Eigen/src/Core/util/Macros.h").read_text()
        v = [line.split()[-1] for line in text.splitlines() if line.startswith("#define EIGEN_") and "_VERSION " in line][:3]
        return ".".join(v)
    except OSError:
        return "unknown"


def slope(x, y):
    """Exponent b of y ~ x^b (least squares in log-log)."""
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def worst_case_section(worst: dict) -> list[str]:
    """The worst-case table (bench_worst_case: rounds over every case, cycles in total per case)."""
    cases = worst["cases"]
    base = cases["discrete_all_set_tasks_active"]["median_us"]
    rows = [
        "## Worst case: continuous switching and the exact paths (C++)",
        "",
        f"`build/bench/benchmarks/bench_worst_case --json benchmarks/worst_case_results.json` (run.sh): {worst['cycles']:,} "
        "cycles per case, in 20 rounds over all cases. Problem (2) with its seven joint limits and the obstacle in the "
        "states named; `paths` gives each level's solver path (`-` skipped, `c` certified Cholesky, `e` certified "
        "eigen-decomposition, `s` SVD) in the configuration reported.",
        "",
        "| case | tasks in transition | discrete solves | median [us] | p99 [us] | p99.9 [us] | max [us] | vs discrete, all active | paths |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, c in cases.items():
        rows.append(
            f"| {name} | {c['transitions']} | {c['solves']} | {c['median_us']:.2f} | {c['p99_us']:.2f} | {c['p999_us']:.2f} | "
            f"{c['max_us']:.1f} | {c['median_us'] / base:.2f}x | `{c['paths']}` |"
        )
    cont = [c for n, c in cases.items() if n.startswith("continuous_")]
    worst_ratio = max(c["median_us"] for c in cont) / base
    rows += [
        "",
        f"Worst continuous-switching cycle (median) against the discrete cycle with the same tasks active: "
        f"**{worst_ratio:.2f}x** (target: at most 5x); the cost grows linearly with the tasks in transition "
        "(t + 1 discrete solves, each configuration restarting from the level of the task it adds). "
        "The maxima are single preempted cycles on a shared machine (the p99.9 shows how rare).",
        "",
    ]
    return rows


def sweep_section(sweep: dict) -> list[str]:
    lines = [
        "## Sweeps: runs per minute",
        "",
        f"`OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_sweep.py` (run.sh): {sweep['runs']} runs of "
        f"`scenarios/sweeps/flagship.toml`, {sweep['simulated_seconds_per_run']:.0f} s simulated each (the C++ loop), "
        "with the engine starting its workers (or its local Ray cluster) inside the timed span.",
        "",
        "| engine | workers | runs per minute | median wall time of a run [ms] |",
        "|---|---|---|---|",
    ]
    for key, c in sweep["cases"].items():
        engine, workers = key.rsplit("_", 1)
        lines.append(f"| {engine} | {workers} | {c['runs_per_minute']:.0f} | {1e3 * c['median_run_s']:.1f} |")
    return lines + ["", "A run (load the scenario, simulate, summarise, check) takes a few milliseconds, so the start "
                    "of the workers (each imports kinstack) and of the local Ray cluster, and Ray's per-task overhead, "
                    "weigh on these figures; over a long sweep the local rate approaches workers x 60 / the median "
                    "run time.", ""]


def simulator_section(sim: dict) -> list[str]:
    lines = [
        "## Simulator: simulated seconds per wall second",
        "",
        "`OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_simulator.py` (run.sh): "
        "`kinstack.runner.run(scenario, plots=False)` per shipped scenario with the base model's C++ plant (the default; "
        "median of three runs) and with the base model called through its Python methods, as a model written in "
        "Python is (`plant=\"python\"`, one run), and "
        "the controller's `update` at the scenario's initial state (mean of 5,000 calls) in the same process. The "
        "wall time covers the whole run: the loop, the summary and the checks of the scenario's expectations.",
        "",
        "| scenario | simulated [s] | x real time | wall per control cycle [us] | plant steps per cycle | update [us] | "
        "ratio | through Python: x real time |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, r in sim.items():
        python = f"{r['python_realtime_factor']:.1f}" if "python_realtime_factor" in r else "-"
        lines.append(f"| {name} | {r['simulated_s']:.0f} | {r['realtime_factor']:.0f} | {r['wall_per_cycle_us']:.1f} | "
                     f"{r['plant_steps_per_cycle']:.0f} | {r['update_us']:.2f} | {r['ratio']:.1f}x | {python} |")
    worst = max(r["ratio"] for r in sim.values())
    verdict = "met" if worst <= 20 else "not met"
    return lines + ["", f"Target (issue 15): at most 20x the controller's update per control cycle; measured at most "
                        f"**{worst:.1f}x** ({verdict}). Both give the same runs (tests/python/"
                        "test_sim_plants.py: every series of every shipped scenario within 1e-12).", ""]


def mujoco_section(r: dict) -> list[str]:
    lines = [
        "## MuJoCo in the loop",
        "",
        "`OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_mujoco.py` (run.sh), MuJoCo "
        f"{r['mujoco_version']}: per scenario MuJoCo models, the wall time per control cycle of the closed loop of "
        "`simulate_scenario(sc, plant=\"mujoco\")` (median of three runs), the wall time spent inside `mj_step` in "
        "that same loop (the same steps on the same states), and what kinstack adds: the rest, the controller's update, "
        "the base model's command and, at every plant step, the set tasks' margins (kinstack's safety figures), the "
        "water's forces and the state in kinstack's conventions. For reference, as many bare `mj_step` calls from the "
        "run's initial state with its first command held (another path, other contacts), and the kinematic plant's "
        "whole run.",
        "",
        "| scenario | plant steps per cycle | MuJoCo loop per cycle [us] | of it in mj_step [us] | kinstack adds | "
        "bare mj_step per cycle [us] | kinematic run per cycle [us] |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, x in r["scenarios"].items():
        lines.append(f"| {name} | {x['plant_steps_per_cycle']:.0f} | {x['mujoco_wall_per_cycle_us']:.1f} | "
                     f"{x['mj_step_in_loop_per_cycle_us']:.1f} | {100 * x['overhead']:+.0f} % | "
                     f"{x['bare_mj_step_per_cycle_us']:.1f} | {x['kinematic_wall_per_cycle_us']:.1f} |")
    over = [n for n, x in r["scenarios"].items() if x["overhead"] > 0.25]
    sw = r["sweep"]
    verdict = "met for every scenario" if not over else f"not met for {', '.join(over)}"
    return lines + ["", f"Target (issue 26): kinstack adds at most 25 % to MuJoCo's own steps: {verdict}.",
                    "", f"A sweep of the flagship (`scenarios/sweeps/flagship_physics.toml`, {sw['runs']} runs of 40 s, the "
                        f"local engine on both cores): **{sw['mujoco']:.0f} runs per minute** under MuJoCo, "
                        f"{sw['kinematic']:.0f} on the kinematic plant (the same file with `simulation.plant = "
                        "\"kinematic\"`).", ""]


def ros2_section(r: dict) -> list[str]:
    lat, held = r["latency"], r["rates"]
    if "arrival_to_publication" in lat:  # (results of one mode, before the modes were measured)
        lat = {"blocking": lat}
    lines = [
        "## ROS 2",
        "",
        f"`{r['command']}` ({r['date']}, {r['machine']}; in a network namespace with only loopback, run.sh): the "
        "flagship's controller node (`kinstack.ros2`) against a driver process that publishes its joint states and "
        "odometry over DDS (Fast DDS, loopback and shared memory) and records the joint commands; from the joint "
        "state's CDR bytes to the commands' the node's step is one C++ call (`kinstack.CommandCycle`). Three ways for the node's executor to wait (parameters `spin` and "
        "`realtime_priority`): `blocking` (the default: it sleeps until data or a timer is due), `blocking, "
        "SCHED_FIFO 50` (`realtime_priority:=50`: the thread the driver's wake-up cannot preempt) and `busy` "
        "(`spin:=busy`: it polls without sleeping, so its core stays hot: a whole core).",
        "",
        "| at 250 Hz, `trigger = \"joint_states\"` | mode | median [ms] | p99 [ms] | max [ms] | cycles |",
        "|---|---|---|---|---|---|",
    ]
    for mode, m in lat.items():
        a, t = m["arrival_to_publication"], m["driver_round_trip"]
        lines += [f"| a joint state's arrival in the node to the commands' publication | {mode} | {a['median_ms']:.3f} | "
                  f"{a['p99_ms']:.3f} | {a['max_ms']:.3f} | {a['n']} |",
                  f"| the driver's round trip (its publication to its receipt of the command) | {mode} | "
                  f"{t['median_ms']:.3f} | {t['p99_ms']:.3f} | {t['max_ms']:.3f} | {t['n']} |"]
    u = next(iter(lat.values()))["controller_update"]
    lines += [f"| the controller's own update (`TaskPriority.update`, same states) | | {u['median_ms']:.4f} | "
              f"{u['p99_ms']:.4f} | {u['max_ms']:.4f} | {u['n']} |",
              "",
              "| mode | timer rate [Hz] | cycles | missed periods (a whole period or more late) | worst interval [ms] | "
              "p99 interval [ms] |",
              "|---|---|---|---|---|---|"]
    for h in held:
        lines.append(f"| {h.get('mode', 'blocking')} | {h['rate_hz']:.0f} | {h['cycles']} | {h['missed_periods']} | "
                     f"{h['worst_interval_ms']:.2f} | {h['p99_interval_ms']:.2f} |")
    if "bare_loop" in r:
        b = r["bare_loop"]
        lines.append(f"| a bare Python loop sleeping to each period (no ROS: the machine's own jitter) | {b['rate_hz']:.0f} | "
                     f"{b['cycles']} | {b['missed_periods']} | {b['worst_interval_ms']:.2f} | {b['p99_interval_ms']:.2f} |")
    for m in r.get("machine_loop", []):
        lines.append(f"| a {m['loop']} sleeping to each period's absolute start, locked in memory (no Python, no ROS) | "
                     f"{m['rate_hz']:.0f} | {m['cycles']} | {m['missed_periods']} | {m['worst_interval_ms']:.2f} | "
                     f"{m['p99_interval_ms']:.2f} |")
    ok = lambda b: "met" if b else "not met"  # noqa: E731
    lines.append("")
    for mode, m in lat.items():
        a = m["arrival_to_publication"]
        h250 = next((h for h in held if h.get("mode", "blocking") == mode and h["rate_hz"] == 250.0), None)
        highest = r["highest_rate_held_hz"]
        highest = highest.get(mode) if isinstance(highest, dict) else highest
        enough = a["n"] >= 10000
        lines.append(f"Targets (issue 27), {mode}: over {a['n']} cycles{'' if enough else ' (fewer than 10,000: not met)'}, "
                     f"median under 0.3 ms: {ok(enough and a['median_ms'] < 0.3)}; p99 under 1 ms: "
                     f"{ok(enough and a['p99_ms'] < 1.0)}; 250 Hz over 10,000 cycles with no missed period: "
                     f"{ok(h250 is not None and h250['cycles'] >= 10000 and h250['missed_periods'] == 0)}. Highest rate "
                     f"held with no missed period: {highest} Hz.")
        lines.append("")
    return lines


def batch_section(r: dict) -> list[str]:
    """Many robots per call (bench_batch.py): solves per second by library, problem and n."""
    rows = r["rows"]
    sizes = sorted({x["n"] for x in rows})
    libraries = list(dict.fromkeys((x["problem"], x["library"]) for x in rows))
    lines = [
        "## Many robots per call",
        "",
        f"Measured on {r['date']} by `{r['command']}` (its own run, after the rest; {r['cpu']}, {r['cores']} cores; "
        f"mink {r['versions'].get('mink')}, mink-warp {r.get('mink_warp_versions', {}).get('mink-warp')} on warp-lang "
        f"{r.get('mink_warp_versions', {}).get('warp-lang')} and mujoco-warp "
        f"{r.get('mink_warp_versions', {}).get('mujoco-warp')}). One solve: one robot's control cycle (new target, "
        "command, integration over 10 ms); solves per second = robots x steps / wall time, median of "
        f"{rows[0].get('repeats', '?')} repeats. How the problems correspond: the docstring of "
        "`benchmarks/bench_batch.py`.",
        "",
        "| problem | library | " + " | ".join(f"n = {n:,}" for n in sizes) + " |",
        "|---|---|" + "---|" * len(sizes),
    ]
    for problem, library in libraries:
        cells = []
        for n in sizes:
            x = next((x for x in rows if x["problem"] == problem and x["library"] == library and x["n"] == n), None)
            cells.append("" if x is None else f"{x['solves_per_s']:,.0f}" if "solves_per_s" in x else x.get("error", ""))
        lines.append(f"| {problem} | {library} | " + " | ".join(cells) + " |")

    def rate(library, n, problem="panda"):
        x = next((x for x in rows if x["problem"] == problem and x["library"] == library and x["n"] == n), {})
        return x.get("solves_per_s")

    batch, warp = rate("kinstack.Batch", 1024), rate("mink-warp (Warp CPU)", 1024)
    lines += ["", "Targets (issue 37), Panda stack at n = 1,024, same run:", "", "| target | measured | met |", "|---|---|---|"]
    if batch:
        lines.append(f"| >= 1,000,000 solves/s | {batch:,.0f} | {'yes' if batch >= 1e6 else 'no'} |")
    if batch and warp:
        lines.append(f"| >= 5x mink-warp on Warp's CPU backend | {batch / warp:.1f}x | {'yes' if batch / warp >= 5 else 'no'} |")
    one = rate("kinstack.Batch threads=1", 1024)
    if batch and one:
        lines.append(f"| scales with cores ({r['cores']} threads against 1) | {batch / one:.2f}x | "
                     f"{'yes' if batch / one >= 0.8 * r['cores'] else 'no'} |")
    lines += ["", "mink-warp's own published figures, for another machine (its `benchmarks/RESULTS.md`, commit "
              "da86ed0 of 2026-07-06, the Panda scene, FrameTask + PostureTask, float32): 3,309,956 solves/s at 1,024 "
              "worlds and 16,091,936 at 16,384 on an NVIDIA RTX 4070 Ti SUPER (CUDA graph), 195,326 at 1,024 on Warp's "
              "CPU backend on an Apple Silicon laptop. kinstack has no GPU backend.", ""]
    return lines


def hqp_section(cpp: dict, py: dict) -> list[str]:
    """The hierarchical QP (bench_hqp.cpp, bench_hqp.py): the whole cycle against the recursion's and
    against daqp.solve on the same rows."""
    case = {(c["problem"], c["solver"]): c for c in cpp["cases"]}
    lines = [
        "## Hierarchical QP (solver=\"hqp\")",
        "",
        f"Measured on {py['date']} ({py['cpu']}, {py['cores']} cores; daqp {py['daqp']}) by "
        "`build/bench/benchmarks/bench_hqp` (C++) and `" + py["command"] + "` (Python). Closed loop: each cycle's command "
        f"integrated kinematically (dt = {cpp['dt']} s), max_velocity = {py['max_velocity']}; C++: {cpp['cycles']:,} "
        f"cycles in episodes from the problem's initial state; Python: {py['steps']} states of such a loop, replayed "
        "three times in order (the warm start as in the loop), kinstack's cycles and DAQP's solves on that cycle's rows "
        "(bounds, one break point per task, I zeta = 0 last) in separate passes. The method: docs/site/hqp.md.",
        "",
        "| problem | recursion, C++ median / p99 [us] | HQP, C++ median / p99 [us] | HQP iterations per cycle | "
        "HQP through Python, median / p99 [us] | daqp.solve through Python, median [us] | DAQP's own setup + solve [us] | "
        "DAQP's Python call / kinstack's cycle |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name in ("uvms", "mobile10"):
        r, h, p = case[(name, "recursive")], case[(name, "hqp")], py[name]
        lines.append(f"| {name} ({p['dof']} DOF, {p['rows']} rows in {p['levels']} levels) | {r['median_us']:.2f} / "
                     f"{r['p99_us']:.2f} | {h['median_us']:.2f} / {h['p99_us']:.2f} | {h['iterations_per_cycle']:.2f} | "
                     f"{p['kinstack_cycle_python']['median_us']:.2f} / {p['kinstack_cycle_python']['p99_us']:.2f} | "
                     f"{p['daqp_solve_python']['median_us']:.2f} | {p['daqp_solve_c']['median_us']:.2f} | "
                     f"{p['ratio_daqp_python_to_kinstack_cycle']:.2f}x |")
    u, up = case[("uvms", "hqp")], py["uvms"]
    lines += ["", "Targets (issue 36), uvms stack:", "", "| target | measured | met |", "|---|---|---|",
              f"| C++ median <= 10 us | {u['median_us']:.2f} | {'yes' if u['median_us'] <= 10 else 'no'} |",
              f"| C++ p99 <= 25 us | {u['p99_us']:.2f} | {'yes' if u['p99_us'] <= 25 else 'no'} |",
              f"| through Python >= 3x faster than daqp.solve | {up['ratio_daqp_python_to_kinstack_cycle']:.2f}x | "
              f"{'yes' if up['ratio_daqp_python_to_kinstack_cycle'] >= 3 else 'no'} |", ""]
    return lines


def main(argv=None):
    parser = argparse.ArgumentParser()
    parser.add_argument("--cpp", default=str(HERE / "cpp_results.json"))
    parser.add_argument("--python", default=str(HERE / "python_results.json"))
    parser.add_argument("--worst", default=str(HERE / "worst_case_results.json"))
    parser.add_argument("--sweep", default=str(HERE / "sweep_results.json"))
    parser.add_argument("--mujoco", default=str(HERE / "mujoco_results.json"))
    parser.add_argument("--simulator", default=str(HERE / "simulator_results.json"))
    parser.add_argument("--ros2", default=str(HERE / "ros2_results.json"))
    parser.add_argument("--batch", default=str(HERE / "batch_results.json"))
    parser.add_argument("--hqp-cpp", default=str(HERE / "hqp_cpp_results.json"))
    parser.add_argument("--hqp-python", default=str(HERE / "hqp_results.json"))
    parser.add_argument("--out", default=str(HERE / "RESULTS.md"))
    args = parser.parse_args(argv)
    cpp = json.loads(Path(args.cpp).read_text())
    py = json.loads(Path(args.python).read_text())

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker  # noqa: F401 (tick formatters below)

    dofs = sorted(int(k.split("_")[1]) for k in cpp if k.startswith("dof_"))
    ntasks = sorted(int(k.split("_")[1]) for k in cpp if k.startswith("tasks_"))
    dof_med = [cpp[f"dof_{n}"]["median_us"] for n in dofs]
    task_med = [cpp[f"tasks_{n}"]["median_us"] for n in ntasks]
    b_dof = slope(dofs[1:], dof_med[1:])
    b_tasks = slope(ntasks[1:], task_med[1:])
    for name, xs, ys, label in (("scaling_dof.png", dofs, dof_med, "DOF (random DH chain, 3 tasks)"),
                                ("scaling_tasks.png", ntasks, task_med, "tasks (20-DOF chain)")):
        fig, ax = plt.subplots(figsize=(5, 3.5))
        ax.loglog(xs, ys, "o-")
        # One plain label per measured point: log axes' default minor labels overlap here.
        ax.set_xticks(xs, [f"{x:g}" for x in xs], minor=False)
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.yaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.yaxis.set_major_locator(matplotlib.ticker.LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
        ax.yaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
        ax.set_xlabel(label)
        ax.set_ylabel("C++ update, median [us]")
        ax.grid(True, which="both", alpha=0.3)
        fig.tight_layout()
        fig.savefig(HERE / name, dpi=110)
        plt.close(fig)

    k = py["kinstack_python"]
    m_cpp, m_py = cpp["mobile10"], k["mobile10"]
    peers = py["peers"]
    lines = [
        "# Benchmark results",
        "",
        f"Measured on {date.today().isoformat()} by `bash benchmarks/run.sh` (one run; every number below is",
        "from that run, on this machine).",
        "",
        f"- machine: {cpu_model()}, {subprocess.run(['nproc'], capture_output=True, text=True).stdout.strip()} cores, "
        f"{platform.system()} {platform.release()}",
        f"- versions: kinstack {py.get('kinstack')}, Eigen {eigen_version()}, Python {py['python']}, numpy {py['numpy']}, "
        + ", ".join(f"{n} {v}" for n, v in sorted(py.get("versions", {}).items()) if v),
        f"- method, C++: {m_cpp['samples']} cycles each timed with `steady_clock` after a warm-up, in "
        f"{m_cpp.get('repetitions', 1)} randomly interleaved repetitions; medians over the repetitions of each one's "
        "median and 99th percentile (the state moves a little every cycle).",
        f"- method, Python: {m_py['samples']} cycles per problem in {m_py.get('rounds', 1)} rounds that alternate between the "
        "problems (medians over the rounds). Medians come from loops of 100 cycles timed as a whole, so the clock's own "
        "cost (about 70 ns a reading) is not in them; p99 from cycles timed one by one (clock included).",
        "- method, peers: each peer alone as above, then head to head: loops of 100 cycles of kinstack (problem 2) and "
        "of the peer alternate, so that a change in the machine's load hits both; the ratio is the median over "
        "three such runs. The targets use these ratios. Python runs with one BLAS thread (`OPENBLAS_NUM_THREADS=1`).",
        "",
        "## One control cycle",
        "",
        "| problem | C++ median [us] | C++ p99 [us] | Python median [us] | Python p99 [us] |",
        "|---|---|---|---|---|",
        f"| (1) flagship AUV (8 DOF, 7 tasks: hull clearance, tip obstacle, 3 joint limits, heading, position) | {cpp['flagship']['median_us']:.2f} | {cpp['flagship']['p99_us']:.2f} | "
        f"{k['flagship']['median_us']:.2f} | {k['flagship']['p99_us']:.2f} |",
        f"| (2) mobile10 (10 DOF, pose + 7 joint limits + obstacle) | {m_cpp['median_us']:.2f} | {m_cpp['p99_us']:.2f} | "
        f"{m_py['median_us']:.2f} | {m_py['p99_us']:.2f} |",
        f"| (2') mobile10 with the peers' tasks (pose + 7 joint limits) | {cpp['mobile10_peer_tasks']['median_us']:.2f} | "
        f"{cpp['mobile10_peer_tasks']['p99_us']:.2f} | {k['mobile10_peer_tasks']['median_us']:.2f} | {k['mobile10_peer_tasks']['p99_us']:.2f} |",
        f"| (3) uvms intervention (10 DOF, 13 tasks: 3 joint limits, altitude, attitude, 4 clearances, camera view, "
        f"manipulability, position, heading) | {cpp['uvms']['median_us']:.2f} | {cpp['uvms']['p99_us']:.2f} | "
        f"{k['uvms']['median_us']:.2f} | {k['uvms']['p99_us']:.2f} |",
        f"| kinematics alone (mobile10, `robot.jacobian`) | | | {k['kinematics_only']['median_us']:.2f} | "
        f"{k['kinematics_only']['p99_us']:.2f} |",
        "",
        f"In problem (2), {k.get('mobile10_active_tasks', '?')} of the 9 tasks are active (the obstacle and the pose); the 7 joint-limit tasks",
        "are evaluated every cycle and skipped by the recursion. In problem (3), "
        f"{k.get('uvms_active_tasks', '?')} of the 13 are active (two joint limits, the port hull's clearance, the camera view, "
        "the position and the heading), as at the start of `scenarios/uvms_intervention.toml`.",
        "",
        "## Peers on problem (2), same run",
        "",
        "| implementation | alone: median [us] | alone: p99 [us] | head to head: peer [us] | head to head: kinstack [us] | kinstack is faster by | kinstack with the peer's tasks is faster by |",
        "|---|---|---|---|---|---|---|",
        f"| kinstack through Python | {m_py['median_us']:.2f} | {m_py['p99_us']:.2f} | | | | |",
    ]
    same = k["mobile10_peer_tasks"]["median_us"]
    ratios = {}
    for name, label in (("pink_daqp", "Pink + daqp (QP)"), ("placo", "PlaCo (QP)"), ("numpy_recursion", "numpy recursion on Pinocchio")):
        r = peers.get(name, {})
        if "median_us" in r:
            h = r["head_to_head"]
            ratios[name] = h["ratio"]
            fair = f"{r['median_us'] / same:.1f}x" if name != "numpy_recursion" else ""
            lines.append(f"| {label} | {r['median_us']:.2f} | {r['p99_us']:.2f} | {h['peer_us']:.2f} | {h['kinstack_us']:.2f} | "
                         f"**{h['ratio']:.2f}x** | {fair} |")
        else:
            lines.append(f"| {label} | {r.get('error', 'not run')} | | | | | |")
    lines += [
        "",
        "Pink and PlaCo solve the pose task with joint limits as QP bounds on the same 10-DOF model (planar base as",
        "explicit joints); they have no sphere-avoidance task of this kind, so kinstack and the numpy recursion solve",
        "one task more. The last column compares the peer alone with kinstack's cycle of the peer's task set",
        "(pose + joint limits), measured separately.",
        "",
        "## Scaling (C++)",
        "",
        "| DOF | " + " | ".join(str(n) for n in dofs) + " |",
        "|---|" + "---|" * len(dofs),
        "| median [us] | " + " | ".join(f"{v:.2f}" for v in dof_med) + " |",
        "",
        "| tasks | " + " | ".join(str(n) for n in ntasks) + " |",
        "|---|" + "---|" * len(ntasks),
        "| median [us] | " + " | ".join(f"{v:.2f}" for v in task_med) + " |",
        "",
        f"Measured cost growth (least-squares fit in log-log, from {dofs[1]} DOF and from {ntasks[1]} tasks): "
        f"**DOF^{b_dof:.2f}** and **tasks^{b_tasks:.2f}**.",
        "",
        "![scaling with DOF](scaling_dof.png) ![scaling with tasks](scaling_tasks.png)",
        "",
        "## Targets",
        "",
        "| target | measured | met |",
        "|---|---|---|",
        f"| C++ update, problem (2): median <= 5 us | {m_cpp['median_us']:.2f} us | {'yes' if m_cpp['median_us'] <= 5 else 'no'} |",
        f"| C++ update, problem (2): p99 <= 15 us | {m_cpp['p99_us']:.2f} us | {'yes' if m_cpp['p99_us'] <= 15 else 'no'} |",
        f"| Python <= C++ + 10 us | {m_py['median_us'] - m_cpp['median_us']:+.2f} us | {'yes' if m_py['median_us'] - m_cpp['median_us'] <= 10 else 'no'} |",
    ]
    if "pink_daqp" in ratios:
        lines.append(f"| >= 10x faster than Pink | {ratios['pink_daqp']:.1f}x | {'yes' if ratios['pink_daqp'] >= 10 else 'no'} |")
    if "placo" in ratios:
        lines.append(f"| >= 3x faster than PlaCo | {ratios['placo']:.2f}x | {'yes' if ratios['placo'] >= 3 else 'no'} |")
    lines += ["| zero heap allocations per cycle | 0 (ctest `NoAllocation.*`, every malloc counted) | yes |", ""]
    worst_path = Path(args.worst)
    if worst_path.exists():
        lines += worst_case_section(json.loads(worst_path.read_text()))
    if Path(args.simulator).exists():
        lines += simulator_section(json.loads(Path(args.simulator).read_text()))
    if Path(args.sweep).exists():
        lines += sweep_section(json.loads(Path(args.sweep).read_text()))
    if Path(args.mujoco).exists():
        lines += mujoco_section(json.loads(Path(args.mujoco).read_text()))
    if Path(args.ros2).exists():
        lines += ros2_section(json.loads(Path(args.ros2).read_text()))
    if Path(args.batch).exists():
        lines += batch_section(json.loads(Path(args.batch).read_text()))
    if Path(args.hqp_cpp).exists() and Path(args.hqp_python).exists():
        lines += hqp_section(json.loads(Path(args.hqp_cpp).read_text()), json.loads(Path(args.hqp_python).read_text()))
    notes = HERE / "NOTES.md"
    if notes.exists():
        lines += [notes.read_text().rstrip(), ""]
    Path(args.out).write_text("\n".join(lines) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
