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
    q = np.zeros(robot.n_joints)
    T = robot.ee_pose(np.zeros(6), q)
    J = robot.jacobian(np.zeros(6), q)
    if not (np.isfinite(T).all() and np.isfinite(J).all()):
        raise RuntimeError("non-finite kinematics from a model that loaded")


if __name__ == "__main__":
    atheris.Setup(sys.argv, one_input, custom_mutator=mutate_urdf)
    atheris.Fuzz()
