"""``kinstack ros2`` and ``kinstack ros2-sim``: the nodes from the command line (arguments after
``--ros-args`` go to ROS, as for any node: ``-p rate:=100.0``, ``-r /cmd_vel:=/vehicle/cmd``)."""

from __future__ import annotations

import json
import signal
import sys
from pathlib import Path


def _load(args):
    """The scenario, with the ``--set`` overrides (kinstack.cli parsed them into ``args.overrides``)."""
    from kinstack.scenario import load as load_scenario

    return load_scenario(args.scenario, getattr(args, "overrides", None))


def _init(ros_args):
    from kinstack import ros2

    ros2.require()
    import rclpy

    from kinstack import InvalidArgumentError

    try:
        rclpy.init(args=["kinstack", "--ros-args", *ros_args] if ros_args else None,
                   signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    except Exception as e:  # rcl's own parser: a malformed rule or parameter
        reason = " ".join(str(e).split())[:300]
        raise InvalidArgumentError(f"--ros-args {' '.join(ros_args)}: ROS could not parse them ({reason})") from None
    # SIGINT and SIGTERM end the spin (the nodes' stop() runs: the zero command), not the process
    signal.signal(signal.SIGINT, ros2.request_stop)
    signal.signal(signal.SIGTERM, ros2.request_stop)


def fault_counts(faults) -> dict:
    """The zero-command cycles by the kind of their fault: how many, and the first one's time
    [s from the node's start] and text (a stale joint state's text carries its age; its kind
    counts once)."""
    counts: dict[str, dict] = {}
    for t, fault in faults:
        kind = getattr(fault, "kind", str(fault))
        entry = counts.setdefault(kind, {"cycles": 0, "first_t": float(t), "first": str(fault)})
        entry["cycles"] += 1
    return counts


def write_run(node, out: Path) -> dict:
    """The controller node's run as a run folder (log.npz, summary.json, scene.json), as
    ``kinstack run`` writes one; returns the summary."""
    from kinstack import runner
    from kinstack.files import output_folder, write_text

    sc = node.scenario
    log = node.log()
    out = output_folder(out)
    summary = {"source": "ros2", "cycles": node.cycles, "zero_command_cycles": node.faults,
               "log_rows": int(len(log.t)),
               "log_note": "log.npz holds the control steps that ran the update; the zero-command cycles are "
                           "counted by kind under 'faults', not logged",
               "faults": fault_counts(node.recorder.faults)}
    if len(log.t):
        summary = runner.summarize(log, sc) | summary
        log.save(out / "log.npz")
        write_text(out / "scene.json", json.dumps(runner.scene(log, sc), indent=1) + "\n")
    # the wall time the node ran, not the scenario's duration (the node runs until stopped)
    summary["duration"] = float(node.now() - node._t0)
    summary["scenario_duration"] = float(sc.duration)
    write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    return summary


def controller(args, ros_args) -> int:
    sc = _load(args)
    _init(ros_args)
    from kinstack import ros2
    from kinstack.ros2.controller_node import ControllerNode

    node = ControllerNode(sc, record=bool(args.out))
    p = node.params
    print(f"kinstack ros2: {sc.name} at {p['rate']} Hz ({p['trigger']}, solver {node.controller.solver}); "
          f"in {p['joint_states_topic']}"
          + (f", {p['odom_topic']}" if node.n_base else "") + f"; out {p['joint_command_topic']}"
          + ((f", {p['thrusters_topic']}" if node.thrusters else f", {p['cmd_vel_topic']}") if node.n_base else ""),
          flush=True)
    ros2.spin([node], args.duration, busy=p["spin"] == "busy", realtime_priority=p["realtime_priority"])
    if args.out:
        s = write_run(node, Path(args.out))
        print(f"wrote {args.out}: {node.cycles} cycles, {node.faults} with a zero command; "
              f"final position error {s.get('final_position_error')}", flush=True)
    return 0


def sim(args, ros_args) -> int:
    sc = _load(args)
    _init(ros_args)
    from kinstack import ros2
    from kinstack.ros2.sim_node import RobotSimNode

    node = RobotSimNode(sc, plant=args.plant)
    print(f"kinstack ros2-sim: {sc.name} on the {node.plant_name} plant at {node.params['rate']} Hz",
          flush=True)
    ros2.spin([node], args.duration)
    if node.dropped:
        print(f"kinstack ros2-sim: {node.dropped:.3f} s of simulated time skipped (the process fell behind real time)",
              file=sys.stderr)
    if args.out:
        from kinstack.files import output_folder, write_text

        contacts = node.plant.contacts() if hasattr(node.plant, "contacts") else None
        report = {"scenario": node.scenario.name, "plant": node.plant_name, "plant_steps": node.steps,
                  "simulated_s": node.steps * node.dt, "skipped_s": node.dropped, "contacts": contacts,
                  "robot_obstacle_contacts": None if contacts is None else
                  sum(1 for c in contacts if c["kind"] == "robot-obstacle")}
        write_text(output_folder(Path(args.out)) / "sim.json", json.dumps(report, indent=2) + "\n")
        print(f"wrote {args.out}/sim.json", flush=True)
    return 0


def add_parsers(sub) -> None:
    for name, func, help_ in (("ros2", controller, "run a scenario's controller as a ROS 2 node (kinstack[ros2])"),
                              ("ros2-sim", sim, "a simulated robot as a ROS 2 node, for `kinstack ros2` (kinstack[ros2])")):
        p = sub.add_parser(name, help=help_, epilog="Arguments after --ros-args go to ROS (parameters: -p NAME:=VALUE).")
        p.add_argument("scenario", help="a shipped scenario name or a .toml file")
        p.add_argument("--set", action="append", metavar="KEY=VALUE", help="a scenario key's value (TOML); repeatable")
        p.add_argument("--duration", type=float, help="stop after this wall time [s] (default: until Ctrl-C)")
        if name == "ros2":
            p.add_argument("--out", help="when the node stops, write its run there (log.npz, summary.json, scene.json)")
        else:
            p.add_argument("--out", help="when the node stops, write sim.json there (plant steps, skipped time; "
                                         "MuJoCo's contacts)")
            p.add_argument("--plant", choices=["kinematic", "mujoco"], default=None,
                           help="what the commands drive: kinstack's base models (kinematic) or MuJoCo "
                                "(kinstack[mujoco]); default: the scenario's [simulation] plant")
        p.set_defaults(ros_func=func)
