"""The plots show what the safety figures are about: world capsules and the robot's bodies to
scale in every view, and the 3D path plot with the protected bodies at their closest approach."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from kinstack import plots as P  # noqa: E402
from kinstack import scenario as S  # noqa: E402
from kinstack.runner import run as run_scenario  # noqa: E402


def test_the_closest_approach_is_the_least_clearance_of_the_run(tmp_path):
    sc = S.load("uvms_intervention")
    log, summary = run_scenario(sc, duration=6.0, plots=False)
    k, name, margin = P._closest_approach(log)
    assert name in summary["min_clearance"] and margin == min(summary["min_clearance"].values())
    assert margin == summary["min_clearance"][name] and 0 <= k < len(log.t)
    path = P.plot_paths_3d(log, tmp_path / "with.png", "uvms", robot=sc.robot)
    assert matplotlib.image.imread(path).std() > 0.01
    # The bodies are drawn, and named in the legend, only with the robot.
    lines = {}
    original = P._save
    try:
        P._save = lambda fig, p: lines.setdefault(p.name, [len(fig.axes[0].lines), fig.axes[0].get_legend_handles_labels()[1]])
        P.plot_paths_3d(log, tmp_path / "without.png", "uvms")
        P.plot_paths_3d(log, tmp_path / "bodies.png", "uvms", robot=sc.robot)
    finally:
        P._save = original
        plt.close("all")
    assert lines["bodies.png"][0] > lines["without.png"][0] + 10
    assert any(label.startswith(f"bodies at the closest approach: {name}") for label in lines["bodies.png"][1])


def test_a_capsule_seen_along_its_axis_is_a_disc_of_its_radius():
    outline = P._capsule_outline((1.0, 2.0), (1.0, 2.0), 0.3)  # a pipe seen from its end
    r = np.linalg.norm(outline - [1.0, 2.0], axis=1)
    assert np.allclose(r, 0.3)
    long = P._capsule_outline((0.0, 0.0), (2.0, 0.0), 0.1)
    assert np.isclose(long[:, 0].max(), 2.1) and np.isclose(long[:, 0].min(), -0.1) and np.isclose(np.abs(long[:, 1]).max(), 0.1)


def test_world_capsules_are_patches_to_scale_in_every_view():
    shapes = [{"type": "capsule", "name": "pipe", "a": [0.0, -1.0, 0.5], "b": [0.0, 1.0, 0.5], "radius": 0.2}]
    for a, b in ((0, 1), (0, 2)):  # from above (a bar), from the side (its end: a disc)
        fig, ax = plt.subplots()
        P._draw_world_shapes(ax, shapes, a, b, (-2, -2), (2, 2))
        (patch,) = ax.patches
        xy = patch.get_xy()
        extent = xy.max(axis=0) - xy.min(axis=0)
        assert np.allclose(extent, [0.4, 2.4] if b == 1 else [0.4, 0.4], atol=1e-9)
        plt.close(fig)
