"""The ``kinstack`` command line.

  kinstack list                      the shipped scenarios
  kinstack run SCENARIO [--out DIR]  simulate a scenario (a name from `list` or a .toml path),
                                     print a summary, write summary.json, log.npz and plots
                                     (--plant mujoco: on the MuJoCo physics engine)
  kinstack experiment NAME           base_dynamics, multirate or switching: the practical
                                     extensions of the lecture, measured (summary.json, plots);
                                     physics, coupling: kinematic plant against MuJoCo;
                                     solvers: every scenario with the recursion and the HQP
  kinstack demo                      print the tip pose and Jacobian of a shipped robot
  kinstack sweep SWEEP.toml --out DIR  thousands of randomised runs of a scenario (local cores or
                                     Ray): runs.csv, summary.json, plots, failures/*.toml
  kinstack view RUN_DIR [--port P]     a 3D replay in the browser, with the task stack beside it
  kinstack export RUN_DIR --format mcap|rosbag2|csv  a run for Foxglove (MCAP), as a ROS 2 bag or as tidy CSV
  kinstack export-model URDF --tip LINK --base PRESET --name NAME --out FILE.hpp
                                     a C++ header that builds the model from constants
                                     (firmware: no URDF, KDL or XML parser at run time)
"""

from __future__ import annotations

import argparse
import sys
import tomllib
from pathlib import Path

import numpy as np

import kinstack
from kinstack.robots import ROBOTS, load_robot
from kinstack.sim import PLANTS


def _demo(args: argparse.Namespace) -> int:
    robot = load_robot(args.robot, base=args.base)
    eta = np.array([1.0, 2.0, 5.0, 0.05, -0.03, 0.7])  # [m], [rad]
    q = np.full(robot.n_joints, 0.3)  # [rad]
    np.set_printoptions(precision=4, suppress=True, linewidth=120)
    print(f"robot: {robot!r}")
    print(f"base axes (first {robot.n_base} entries of zeta): {robot.base_axes}")
    print(f"joints: {robot.joint_names}")
    print(f"eta = {eta}  ([x, y, z] m, [roll, pitch, yaw] rad)")
    print(f"q   = {q}  (rad)")
    print("T_world_tip =")
    print(robot.ee_pose(eta, q))
    print("J_world_tip (rows [v; w] in world axes, columns zeta) =")
    print(robot.jacobian(eta, q))
    return 0


def _list(args: argparse.Namespace) -> int:
    from kinstack.scenario import list_scenarios, load as load_scenario

    for name in list_scenarios():
        sc = load_scenario(name)
        print(f"{name:20s} {sc.description}")
    return 0


def _fmt(value, unit=""):
    if value is None:
        return "n/a"
    if isinstance(value, float):
        return f"{value:.4g}{unit}"
    return f"{value}{unit}"


def _run(args: argparse.Namespace) -> int:
    from kinstack import runner
    from kinstack.scenario import load as load_scenario

    sc = load_scenario(args.scenario, _overrides(args.set))
    out = Path(args.out) if args.out else Path("out") / sc.name  # sc.name is a plain file name (scenario loader)
    steps = (args.duration or sc.duration) * sc.control_rate
    progress = args.progress if args.progress is not None else (sys.stderr.isatty() and steps > 1000)
    print(f"running {sc.name}" + (f": {sc.description}" if sc.description else ""))
    live = None
    if args.view:  # the viewer first, so that the run shows while it simulates (at real time)
        from kinstack import viewer

        live = viewer.live(sc, port=args.port)
        print(f"kinstack viewer: {live.url}")
    _, s = runner.run(sc, out_dir=out, duration=args.duration, progress=progress, plots=not args.no_plots, stream=args.stream,
                      animation=args.animation, on_control=live.on_control if live else None,
                      plant=args.plant)
    print(f"  converged:                 {s['converged']} (tolerance {sc.tolerance} m)")
    print(f"  time to converge:          {_fmt(s['time_to_converge'], ' s')}")
    print(f"  final position error:      {_fmt(s['final_position_error'], ' m')}")
    held = [d for d in (s.get("min_clearance") or {}).values() if d is not None]
    if s["min_obstacle_clearance"] is not None or not held:
        print(f"  min obstacle clearance:    {_fmt(s['min_obstacle_clearance'], ' m')}")
    else:  # the obstacles are held by clearance tasks (printed per pair below): their least
        print(f"  min obstacle clearance:    {_fmt(min(held), ' m')} (clearance tasks)")
    print(f"  max joint-limit violation: {_fmt(s['max_joint_limit_violation'])}")
    print(f"  activation switches:       {s['activation_switches']}")
    for pair, d in s.get("min_clearance", {}).items():
        print(f"  min clearance {pair.removeprefix('clearance[').removesuffix(']')}: {_fmt(d, ' m')}")
    for key, unit in (("min_altitude", " m"), ("max_tilt", " rad"), ("min_manipulability", ""), ("max_view_angle", " rad")):
        if s.get(key) is not None:
            print(f"  {key.replace('_', ' ') + ':':<27s}{_fmt(s[key], unit)}")
    print(f"  base path length:          {_fmt(s['base_path_length'], ' m')}")
    if "physics" in s:
        kinds = [c["kind"] for c in s["contacts"] if not c.get("at_start")]
        print(f"  {s['physics']['engine']} {s['physics']['version']} contacts:   robot-obstacle {kinds.count('robot-obstacle')}, "
              f"robot-self {kinds.count('robot-self')} (pairs of geoms; summary.json lists them)")
        start = [c for c in s["contacts"] if c.get("at_start")]
        if start:
            print(f"  in contact from t = 0:     {len(start)} pair(s), the model's geometry in its initial pose, not the "
                  f"run's doing (e.g. {' / '.join(start[0]['geoms'])})")
    plots = "" if args.no_plots else " and plots (*.png" + (", animation.gif" if args.animation else "") + ")"
    print(f"wrote {out}/summary.json, {'log/*.npy' if args.stream else 'log.npz'}{plots}")
    for p in s["problems"]:
        print(f"  PROBLEM: {p}")
    for w in s.get("warnings", []):
        print(f"  WARNING: {w}")
    if live is not None and not args.stream:
        from kinstack.export import load_run

        live.replay(load_run(out)[0])  # then the timeline over the whole run
        live.serve_forever()
    return 1 if s["problems"] else 0


def _experiment(args: argparse.Namespace) -> int:
    from kinstack import experiments

    out = Path(args.out) if args.out else Path("out") / f"experiment_{args.name}"
    if args.scenarios and args.name not in ("physics", "solvers"):
        raise kinstack.InvalidArgumentError(f"experiment {args.name}: scenarios are given to 'physics' and 'solvers' only "
                                            f"(kinstack experiment physics SCENARIO ...), received {args.scenarios}")
    if args.plant and args.name != "solvers":
        raise kinstack.InvalidArgumentError(f"experiment {args.name}: --plant is for 'solvers' only")
    results = experiments.experiment(args.name, out, scenarios=args.scenarios or None, plant=args.plant)
    print(experiments.format_table(args.name, results))
    print(f"wrote {out}/summary.json and plots")
    return 0


def _overrides(items) -> dict:
    """``--set KEY=VALUE`` arguments as scenario key -> value (VALUE in TOML; a bare word is a string)."""
    overrides = {}
    for item in items or []:
        key, sep, text = item.partition("=")
        if not sep or not key.strip():
            raise kinstack.InvalidArgumentError(f"--set {item!r}: expected KEY=VALUE, e.g. controller.saturation=priority")
        try:
            value = tomllib.loads(f"v = {text}")["v"]
        except (tomllib.TOMLDecodeError, ValueError):
            value = text  # a bare word: a string
        overrides[key.strip()] = value
    return overrides


def _sweep(args: argparse.Namespace) -> int:
    from kinstack import sweep
    spec = sweep.load(args.sweep, _overrides(args.set))
    out = Path(args.out) if args.out else Path("out") / f"sweep_{Path(args.sweep).stem}"
    runs = args.runs if args.runs is not None else spec.runs
    print(f"sweep {args.sweep}: {runs} runs of {spec.scenario_path.stem} (seed {spec.seed}), engine {args.engine}")
    s = sweep.run(spec, out, runs=runs, workers=args.workers, engine=args.engine, address=args.address, resume=args.resume,
              progress=args.progress)
    print(f"  success rate: {s['success_rate']:.3f} ({s['failed']} of {s['runs']} runs failed)")
    for k in ("final_position_error", "min_obstacle_clearance"):
        if k in s["figures"]:
            f = s["figures"][k]
            print(f"  {k}: median {f['median']:.4g}, p5 {f['p5']:.4g}, p95 {f['p95']:.4g}, worst {f['max' if 'error' in k else 'min']:.4g}")
    best = s.get("tuning", {}).get("best")
    if best:
        print(f"  best {s['tuning']['objective']} ({s['tuning']['direction']}): {best['value']:.4g} in run {best['run']}"
              f"{'' if best['ok'] else ' (a failed run: none succeeded)'}: " + ", ".join(f"{k} = {v}" for k, v in best["parameters"].items()))
    print(f"wrote {out}/{', '.join(s['tables'])}, summary.json, histograms.png, success.png" + (", objective.png, best.toml" if best else "")
          + (f", failures/ ({s['failed']} scenario files)" if s["failed"] else ""))
    return 0


def _view(args: argparse.Namespace) -> int:
    from kinstack import viewer

    viewer.view(args.run, port=args.port, host=args.host, allow_origins=args.allow_origin or [])
    return 0


def _export(args: argparse.Namespace) -> int:
    from kinstack import export
    if args.format == "rosbag2":
        from kinstack.ros2.bag import to_rosbag2

        bag = to_rosbag2(args.run, args.out, force=args.force)
        print(f"wrote {bag.path}" + (" (replaced the bag kinstack had written there)" if bag.replaced else ""))
        for note in bag.notes:
            print(f"kinstack export: note: {note}", file=sys.stderr)
        return 0
    if args.force:
        print("kinstack export: --force is for --format rosbag2 (a file export replaces its own file whole)",
              file=sys.stderr)
        return 2
    out = export.to_mcap(args.run, args.out) if args.format == "mcap" else export.to_csv(args.run, args.out)
    print(f"wrote {out}")
    return 0


def _export_model(args: argparse.Namespace) -> int:
    import shlex

    path = Path(args.urdf)
    if not path.exists() and args.urdf in ROBOTS:  # a shipped robot's name
        path = kinstack.urdf_path(args.urdf)
    if args.base is None:
        print("export-model: base 'fixed' (the default: the arm alone, no vehicle axes; give --base for a vehicle)")
    base = args.base or "fixed"
    mount = None
    if args.mount is not None:
        from kinstack.geometry import rotation_rpy

        mount = np.eye(4)
        mount[:3, 3], mount[:3, :3] = args.mount[:3], rotation_rpy(*args.mount[3:])
    robot = kinstack.Robot.from_urdf(path, args.tip, root=args.root, base=base, mount=mount)
    name = args.name or path.stem.replace("-", "_")
    out = Path(args.out) if args.out else Path(f"{name}_model.hpp")
    shipped = not Path(args.urdf).exists() and args.urdf in ROBOTS
    command = ["kinstack", "export-model", args.urdf if shipped else path.name, "--tip", args.tip, "--base", base, "--name", name]
    if args.root:
        command[4:4] = ["--root", args.root]
    if args.mount is not None:
        command += ["--mount", *(repr(float(v)) for v in args.mount)]
    provenance = f"From {path.name} (root {robot.frame_names[0]!r}, tip {args.tip!r}, base {base!r}):\n  {shlex.join(command)}"
    text = kinstack.export_model_header(robot, name, provenance)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    print(f"wrote {out}: kinstack_models::{name}() ({robot.n_joints} joints, {robot.n_base} base axes, "
          f"{len(robot.frame_names)} frames)")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="kinstack", description="Task-priority control of vehicle-manipulator systems.",
                                     formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    parser.add_argument("--version", action="version", version=f"kinstack {kinstack.__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="print the tip pose and Jacobian of a shipped robot")
    demo.add_argument("--robot", default="girona500_arm", choices=sorted(ROBOTS))
    demo.add_argument("--base", default=None, help="base preset (default: the robot's own)")
    demo.set_defaults(func=_demo)
    lst = sub.add_parser("list", help="list the shipped scenarios")
    lst.set_defaults(func=_list)
    run = sub.add_parser("run", help="simulate a scenario and write its summary and plots")
    run.add_argument("scenario", help="a shipped scenario name (see `kinstack list`) or a .toml file")
    run.add_argument("--out", help="output folder (default: out/NAME)")
    run.add_argument("--duration", type=float, help="override the simulated time [s]")
    run.add_argument("--set", action="append", metavar="KEY=VALUE",
                     help="give a scenario key a value (TOML), e.g. --set controller.saturation=priority; repeatable")
    run.add_argument("--no-plots", action="store_true", help="write summary.json and log.npz only")
    run.add_argument("--animation", action=argparse.BooleanOptionalAction, default=False,
                     help="also write animation.gif (off by default: it takes about 10 s, the run itself well under one)")
    run.add_argument("--stream", action="store_true",
                     help="write the time series to OUT/log/*.npy as the run goes (bounded memory for long runs)")
    run.add_argument("--plant", default=None, choices=list(PLANTS),
                     help="what the controller drives: kinematic (kinstack's base models), python (the same, the "
                          "base model called through its Python methods) or mujoco (the MuJoCo physics engine, "
                          "kinstack[mujoco]); default: the scenario's [simulation] plant, kinematic unless it says otherwise")
    run.add_argument("--view", action="store_true", help="then serve the run in the 3D viewer (kinstack view)")
    run.add_argument("--port", type=int, default=8080, help="the viewer's port (with --view)")
    run.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                     help="progress bar (default: on for long runs on a terminal)")
    run.set_defaults(func=_run)
    exp = sub.add_parser("experiment", help="the practical extensions, measured: base_dynamics, multirate, switching; "
                                            "on MuJoCo: physics, coupling; both solvers side by side: solvers")
    exp.add_argument("name", choices=["base_dynamics", "multirate", "switching", "solvers", "limits", "physics", "coupling"])
    exp.add_argument("scenarios", nargs="*", metavar="SCENARIO",
                     help="physics: the scenarios to run on both plants; solvers: with both solvers (names or .toml "
                          "files; default: the shipped ones)")
    exp.add_argument("--out", help="output folder (default: out/experiment_NAME)")
    exp.add_argument("--plant", choices=["kinematic", "mujoco"],
                     help="solvers: the plant every scenario runs on (default: each scenario's own)")
    exp.set_defaults(func=_experiment)
    swp = sub.add_parser("sweep", help="randomised runs of a scenario, on this machine's cores or on Ray")
    swp.add_argument("sweep", help="a sweep file (TOML: scenario, runs, seed, [[vary]] keys and distributions)")
    swp.add_argument("--out", help="output folder (default: out/sweep_NAME)")
    swp.add_argument("--runs", type=int, help="override the number of runs")
    swp.add_argument("--workers", type=int, help="processes (local) or CPUs of a local Ray (default: every core)")
    swp.add_argument("--engine", default="local", choices=["local", "ray"])
    swp.add_argument("--address", help="an existing Ray cluster (engine ray); default: start one for the run")
    swp.add_argument("--resume", action="store_true", help="keep the runs already in OUT/runs.jsonl")
    swp.add_argument("--set", action="append", metavar="KEY=VALUE",
                     help="a scenario key given one value in every run (TOML value; repeatable), e.g. controller.saturation=priority")
    swp.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                     help="progress bar (default: on a terminal)")
    swp.set_defaults(func=_sweep)
    vw = sub.add_parser("view", help="replay a run in a 3D viewer in the browser (pip install kinstack[viewer])")
    vw.add_argument("run", help="a run folder (kinstack run --out DIR) or its log.npz")
    vw.add_argument("--port", type=int, default=8080)
    vw.add_argument("--host", default="127.0.0.1", help="the address to listen on (default: this machine only)")
    vw.add_argument("--allow-origin", action="append", metavar="URL",
                    help="a page origin besides the viewer's own that may open its websocket (e.g. a proxy's)")
    vw.set_defaults(func=_view)
    from kinstack.ros2.commands import add_parsers as _ros2_parsers

    _ros2_parsers(sub)
    exp_run = sub.add_parser("export", help="write a run as MCAP (Foxglove), a ROS 2 bag or tidy CSV")
    exp_run.add_argument("run", help="a run folder (kinstack run --out DIR) or its log.npz")
    exp_run.add_argument("--format", default="mcap", choices=["mcap", "rosbag2", "csv"],
                         help="mcap: JSON messages for Foxglove; rosbag2: a ROS 2 bag (MCAP storage, CDR, standard "
                              "messages; kinstack[rosbag]); csv: long form")
    exp_run.add_argument("--out", help="where to write (default: RUN_DIR/log.mcap, RUN_DIR/rosbag2 or RUN_DIR/log.csv)")
    exp_run.add_argument("--force", action="store_true",
                         help="rosbag2: replace the bag kinstack wrote in --out even when the folder holds other "
                              "files (those are kept; nothing kinstack did not write is deleted)")
    exp_run.set_defaults(func=_export)
    exm = sub.add_parser("export-model", help="write a C++ header that builds a robot model from constants (firmware)")
    exm.add_argument("urdf", help="a URDF file, or the name of a shipped robot")
    exm.add_argument("--tip", required=True, help="the end-effector link")
    exm.add_argument("--root", help="first link of the chain (default: the URDF's root link)")
    exm.add_argument("--base", default=None,
                     help="base preset: fixed (default: the arm alone), unicycle, planar, girona500, floating")
    exm.add_argument("--mount", nargs=6, type=float, metavar=("X", "Y", "Z", "ROLL", "PITCH", "YAW"),
                     help="the URDF's root link in the body frame [m, rad] (an arm on a vehicle)")
    exm.add_argument("--name", help="the C++ function name (default: the URDF's file name)")
    exm.add_argument("--out", help="the header to write (default: NAME_model.hpp)")
    exm.set_defaults(func=_export_model)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    ros_args = []
    if "--ros-args" in argv:  # a ROS node's own arguments (kinstack ros2, ros2-sim)
        i = argv.index("--ros-args")
        argv, ros_args = argv[:i], argv[i + 1:]
    args = build_parser().parse_args(argv)
    try:
        if hasattr(args, "ros_func"):
            args.overrides = _overrides(args.set)
            return args.ros_func(args, ros_args)
        if ros_args:
            print(f"kinstack {args.command}: --ros-args is for the ROS 2 nodes (kinstack ros2, ros2-sim)", file=sys.stderr)
            return 2
        return args.func(args)
    except kinstack.Error as error:
        print(f"kinstack: error: {error}", file=sys.stderr)
        return 130 if type(error).__name__ == "SweepInterrupted" else 1
    except KeyboardInterrupt:
        print("kinstack: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `kinstack list | head`: the reader went away, as for any Unix tool
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no second error at exit's flush
        return 141


if __name__ == "__main__":
    sys.exit(main())
