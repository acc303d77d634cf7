"""Fuzzes the URDF loader (urdfdom -> KDL tree -> kinstack chain) with atheris.

Any input must end in a kinstack.Robot or a kinstack.Error, never a crash, a hang or another
exception. Bounded run (as in the test suite):
    python tests/fuzz/fuzz_urdf.py -runs=3000 CORPUS_DIR
Long run (documented in the README):
    mkdir -p /tmp/urdf_corpus && cp urdf/*.urdf /tmp/urdf_corpus/
    python tests/fuzz/fuzz_urdf.py -max_total_time=600 -timeout=10 /tmp/urdf_corpus
"""

import re
import sys

import atheris

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from mutators import mutate_urdf  # noqa: E402

custom_mutator = mutate_urdf  # the structure-aware mutator, for atheris and tests/fuzz/replay.py

with atheris.instrument_imports():
    import numpy as np

    import kinstack

BASES = ["fixed", "planar", "floating", ("pitch", "z")]


def one_input(data: bytes) -> None:
    xml = data.decode("utf-8", errors="replace")
    links = re.findall(r'link name="([^"]+)"', xml) + ["ee", "ghost"]
    h = sum(data[:64]) if data else 0
    tip, root = links[h % len(links)], (links[(h // 7) % len(links)] if h % 3 == 0 else None)
    base = BASES[h % len(BASES)]
    try:
        robot = kinstack.Robot.from_urdf_string(xml, tip, root=root, base=base)
    except kinstack.Error:
        return
    # Its generated header: string literals and comments safe in every C and C++ mode.
    header = kinstack.export_model_header(robot, "fuzzed_model", xml[:200])
    for line in header.split("\n"):
        if "\r" in line or "??" in line or (line.startswith("//") and ("\\" in line or not line.isascii())):
            raise RuntimeError(f"unsafe line in a generated header: {line!r}")
    lim = np.clip(robot.joint_limits, -3.0, 3.0)
    q = 0.5 * (lim[:, 0] + lim[:, 1]) + 0.25 * (lim[:, 1] - lim[:, 0]) * np.sin(np.arange(robot.n_joints) + h)
    eta = np.array([0.1, -0.2, 0.3, 0.05, -0.05, 0.2])
    T = robot.ee_pose(eta, q)
    J = robot.jacobian(eta, q)
    if not (np.isfinite(T).all() and np.isfinite(J).all()):
        raise RuntimeError("non-finite kinematics from a model that loaded")
    # ... and the controller on it: joint limits on every limited joint, a goal next to the tip.
    stack = [
        kinstack.tasks.JointLimit(j, 0.01, 0.02)
        for j in range(robot.n_joints)
        if np.isfinite(robot.joint_limits[j]).all() and robot.joint_limits[j, 1] - robot.joint_limits[j, 0] > 0.05
    ]
    stack.append(kinstack.tasks.Position(T[:3, 3] + [0.1, -0.05, 0.02], 1.0))
    for switching in ("discrete", "continuous"):
        try:
            zeta = kinstack.TaskPriority(robot, stack, damping=0.01 * (h % 2), switching=switching).update(eta, q)
        except kinstack.Error:
            continue
        if not np.isfinite(zeta).all():
            raise RuntimeError("non-finite command from a model that loaded")


if __name__ == "__main__":
    atheris.Setup(sys.argv, one_input, custom_mutator=custom_mutator)
    atheris.Fuzz()
