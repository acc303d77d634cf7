"""Through the bindings: 200,000 cycles of the flagship controller with moving goals keep the
process's memory flat and every command finite (the million-cycle run is in ctest, LongRun.*)."""

from __future__ import annotations

import numpy as np

from conftest import ROOT
from kinstack import scenario as S


def resident_kib() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4


def test_bindings_do_not_leak_over_many_cycles():
    sc = S.load(ROOT / "scenarios" / "flagship.toml")
    ctrl, goal = sc.controller, sc.goal_task
    rng = np.random.default_rng(7)
    eta, q = sc.eta0.copy(), sc.q0.copy()
    rss = []
    active = np.zeros(len(ctrl.tasks))
    obstacle = next(t for t in ctrl.tasks if t.name == "obstacle[0]")
    for k in range(200_000):
        if k % 2000 == 0:
            goal.target = sc.eta0[:3] + rng.uniform(-3, 3, 3)
            if k % 4000 == 0:  # every other goal, the obstacle stands in the way
                tip = sc.robot.ee_pose(eta, q)[:3, 3]
                obstacle.center = tip + 0.5 * (goal.target - tip) + rng.uniform(-0.2, 0.2, 3)
        zeta = ctrl.update(eta, q)
        if not np.isfinite(zeta).all():  # every command, not a sample of them
            raise AssertionError(f"non-finite command at cycle {k}: {zeta}")
        active += ctrl.activations != 0
        if k % 20_000 == 0:
            rss.append(resident_kib())
        eta = eta + np.concatenate([zeta[1:4], [0, 0, zeta[0]]]) * 0.001
        q = q + zeta[4:] * 0.001
    assert rss[-1] - rss[1] <= 512, f"resident memory grew: {rss}"
    # The set tasks were exercised (the run is not vacuous): the obstacle and some joint limit.
    names = [t.name for t in ctrl.tasks]
    assert active[names.index("obstacle[0]")] > 0, dict(zip(names, active))
    assert sum(active[i] for i, n in enumerate(names) if n.startswith("joint_limit")) > 0, dict(zip(names, active))
