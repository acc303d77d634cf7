"""The ``kinstack`` command line.

``kinstack demo``: load a shipped robot and print its tip pose and Jacobian.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

import kinstack
from kinstack.robots import ROBOTS, load_robot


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


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="kinstack", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"kinstack {kinstack.__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="print the tip pose and Jacobian of a shipped robot")
    demo.add_argument("--robot", default="girona500_arm", choices=sorted(ROBOTS))
    demo.add_argument("--base", default=None, help="base preset (default: the robot's own)")
    demo.set_defaults(func=_demo)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except kinstack.Error as error:
        print(f"kinstack: error: {error}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
