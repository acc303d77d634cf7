"""Plots of a run (matplotlib, Agg backend): errors, activations, the conflict report, joints
against their limits, quasi-velocities, base and tip paths (from above and in 3D), and an
animated GIF."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.animation import FuncAnimation, PillowWriter  # noqa: E402

from kinstack.sim import Log  # noqa: E402


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_errors(log: Log, path: Path, title: str = "") -> Path:
    fig, ax = plt.subplots(figsize=(8, 4))
    for i, name in enumerate(log.task_names):
        e = log.task_errors[:, i]
        if np.isfinite(e).any():
            ax.semilogy(log.t, np.maximum(e, 1e-9), label=name)
    if np.isfinite(log.goal_error).any():
        ax.semilogy(log.t, np.maximum(log.goal_error, 1e-9), "k--", lw=1, label="goal position error [m]")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("task error norm (floored at 1e-9)")
    ax.set_title(f"{title}: task errors".strip(": "))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    return _save(fig, path)


def plot_activations(log: Log, path: Path, title: str = "") -> Path:
    # Set tasks by what they do, not by their names (custom or renamed set tasks included): the
    # ones whose activation is not constantly 1.
    set_tasks = [i for i in range(len(log.task_names)) if np.any(log.activations[:, i] != 1.0)]
    fig, ax = plt.subplots(figsize=(8, 1.2 + 0.45 * max(len(set_tasks), 1)))
    for row, i in enumerate(set_tasks):
        ax.step(log.t, 2.5 * row + log.activations[:, i], where="post", label=log.task_names[i])
    ax.set_yticks([2.5 * r for r in range(len(set_tasks))], [log.task_names[i] for i in set_tasks], fontsize=7)
    ax.set_xlabel("time [s]")
    ax.set_title(f"{title}: set-task activations (each row -1 / 0 / +1)".strip(": "))
    ax.grid(True, alpha=0.3)
    return _save(fig, path)


def plot_joints(log: Log, path: Path, title: str = "") -> Path:
    n = log.q.shape[1]
    fig, axes = plt.subplots(n, 1, figsize=(8, 1.6 * n + 0.5), sharex=True, squeeze=False)
    for j in range(n):
        ax = axes[j, 0]
        ax.plot(log.t, log.q[:, j], label="q")
        lo, hi = log.joint_limits[j]
        if np.isfinite(lo):
            ax.axhline(lo, color="r", lw=1)
            ax.axhline(hi, color="r", lw=1, label="limits")
        if j in log.limit_thresholds:
            lo, hi, a, d = log.limit_thresholds[j]
            for v in (lo + a, hi - a):
                ax.axhline(v, color="orange", ls="--", lw=0.8)
            for v in (lo + d, hi - d):
                ax.axhline(v, color="green", ls=":", lw=0.8)
        ax.set_ylabel(f"{log.joint_names[j]}\n[rad]", fontsize=7)
        ax.grid(True, alpha=0.3)
    axes[0, 0].set_title(f"{title}: joints, limits (red), activation (orange) and deactivation (green) thresholds".strip(": "), fontsize=9)
    axes[-1, 0].set_xlabel("time [s]")
    return _save(fig, path)


def plot_velocities(log: Log, path: Path, title: str = "") -> Path:
    fig, ax = plt.subplots(figsize=(8, 4))
    labels = [f"base {a}" for a in log.base_axes] + list(log.joint_names)
    for k in range(log.zeta.shape[1]):
        ax.plot(log.t, log.zeta[:, k], label=labels[k], ls="-" if k < len(log.base_axes) else "--")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("zeta [rad/s or m/s]")
    ax.set_title(f"{title}: quasi-velocities".strip(": "))
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, ncol=3)
    return _save(fig, path)


def _draw_world_shapes(ax, shapes, a, b, lo, hi, names=False):
    """The world shapes of the clearance and altitude tasks on the view of axes (a, b): spheres
    as discs, capsules as their outlines (to scale), planes seen edge-on (normal in the view) as lines
    across the view's box (lo, hi: its corners)."""
    for s in shapes:
        if s["type"] == "sphere":
            ax.add_patch(plt.Circle((s["a"][a], s["a"][b]), s["radius"], color="saddlebrown", alpha=0.35))
        elif s["type"] == "capsule":  # to scale: seen along its axis (a pipe from its end) it is a disc
            ax.add_patch(plt.Polygon(_capsule_outline((s["a"][a], s["a"][b]), (s["b"][a], s["b"][b]), s["radius"]),
                                     closed=True, color="saddlebrown", alpha=0.35, lw=0))
        else:
            n, off = np.array([s["normal"][a], s["normal"][b]]), s["offset"]
            if np.linalg.norm(n) < 0.15:
                continue  # the plane lies across this view (a seabed from above): nothing to draw
            # the line n . x = off, through the point nearest the box's centre
            d = np.array([-n[1], n[0]]) / np.linalg.norm(n)
            p0 = n * off / (n @ n)
            c = 0.5 * (np.asarray(lo) + np.asarray(hi))
            p0 = p0 + d * (d @ (c - p0))
            span = float(np.linalg.norm(np.asarray(hi) - np.asarray(lo)))
            ax.plot(*np.array([p0 - span * d, p0 + span * d]).T, color="0.35", lw=3, alpha=0.6)
            if names:
                ax.annotate(s["name"], p0, fontsize=7, color="0.3")


def plot_paths_top(log: Log, path: Path, title: str = "") -> Path:
    fig, ax = plt.subplots(figsize=(6, 6))
    if np.ptp(log.eta[:, :3], axis=0).max() > 0:  # a fixed arm has no base path to show
        ax.plot(log.eta[:, 0], log.eta[:, 1], label="base")
    ax.plot(log.tip[:, 0], log.tip[:, 1], label="tip")
    ax.plot(*log.tip[0, :2], "go", label="start")
    for c, r, a, _ in log.obstacles:
        ax.add_patch(plt.Circle(c[:2], r, color="r", alpha=0.3))
        ax.add_patch(plt.Circle(c[:2], a, color="r", fill=False, ls="--"))
    pts = np.vstack([log.eta[:, :2], log.tip[:, :2]])
    lo, hi = pts.min(axis=0) - 0.5, pts.max(axis=0) + 0.5
    _draw_world_shapes(ax, log.world_shapes, 0, 1, lo, hi, names=True)
    if log.goals is not None:
        ax.plot(log.goals[:, 0], log.goals[:, 1], "k*", ms=10, label="goals")
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{title}: paths from above".strip(": "))
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path)


def _capsule_wire(ax, a, b, r, color, lw=0.5):
    """A capsule in a 3D axes, to scale: rings along its segment and a sphere at each end."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = b - a
    n = d / np.linalg.norm(d) if np.linalg.norm(d) > 1e-12 else np.array([0.0, 0.0, 1.0])  # a sphere: any axis
    e1 = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    phi = np.linspace(0, 2 * np.pi, 17)
    for t in np.linspace(0.0, 1.0, 5):
        ring = a + t * d + r * (np.outer(np.cos(phi), e1) + np.outer(np.sin(phi), e2))
        ax.plot(*ring.T, color=color, lw=lw)
    for k in (0, 4, 8, 12):
        off = r * (np.cos(phi[k]) * e1 + np.sin(phi[k]) * e2)
        ax.plot(*np.array([a + off, b + off]).T, color=color, lw=lw)
    u, v = np.mgrid[0 : 2 * np.pi : 10j, 0 : np.pi : 6j]
    for c in (a, b):
        ax.plot_wireframe(c[0] + r * np.cos(u) * np.sin(v), c[1] + r * np.sin(u) * np.sin(v), c[2] + r * np.cos(v),
                          color=color, lw=lw * 0.6)


def _closest_approach(log: Log):
    """(step, task name, margin) of the least clearance over the run, or None without clearance tasks."""
    if log.task_margins is None:
        return None
    columns = [i for i, n in enumerate(log.task_names) if n.startswith("clearance[")]
    if not columns:
        return None
    m = log.task_margins[:, columns]
    if not np.isfinite(m).any():
        return None
    k, j = np.unravel_index(int(np.nanargmin(m)), m.shape)
    return int(k), log.task_names[columns[j]], float(m[k, j])


def plot_paths_3d(log: Log, path: Path, title: str = "", robot=None) -> Path:
    """The base and tip paths, the obstacles and world shapes to scale, and, with ``robot`` and
    clearance tasks, the protected bodies where they came closest to what they avoid."""
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    if np.ptp(log.eta[:, :3], axis=0).max() > 0:
        ax.plot(*log.eta[:, :3].T, label="base")
    ax.plot(*log.tip.T, label="tip")
    u, v = np.mgrid[0 : 2 * np.pi : 16j, 0 : np.pi : 8j]
    for c, r, _, _ in log.obstacles:
        ax.plot_wireframe(c[0] + r * np.cos(u) * np.sin(v), c[1] + r * np.sin(u) * np.sin(v), c[2] + r * np.cos(v), color="r", lw=0.5)
    for s in log.world_shapes:
        if s["type"] == "sphere":
            c, r = s["a"], s["radius"]
            ax.plot_wireframe(c[0] + r * np.cos(u) * np.sin(v), c[1] + r * np.sin(u) * np.sin(v), c[2] + r * np.cos(v),
                              color="saddlebrown", lw=0.5)
        elif s["type"] == "capsule":
            _capsule_wire(ax, s["a"], s["b"], s["radius"], "saddlebrown")
    closest = _closest_approach(log) if robot is not None and log.robot_bodies else None
    body_points = []
    if closest is not None:
        k, name, margin = closest
        for frame, _, pa, pb, r in log.robot_bodies:
            T = robot.frame_pose(log.eta[k], log.q[k], frame)
            A, B = T[:3, :3] @ pa + T[:3, 3], T[:3, :3] @ pb + T[:3, 3]
            _capsule_wire(ax, A, B, r, "C2", lw=0.6)
            body_points += [A - r, A + r, B - r, B + r]
        ax.plot([], [], color="C2", label=f"bodies at the closest approach: {name} {margin:.3f} m, t = {log.t[k]:.1f} s")
    if log.goals is not None:
        ax.scatter(*log.goals.T, marker="*", s=80, color="k", label="goals")
    everything = np.vstack([log.eta[:, :3], log.tip] + [c + r * np.eye(3) for c, r, _, _ in log.obstacles]
                           + [c - r * np.eye(3) for c, r, _, _ in log.obstacles] + [np.array(p)[None] for p in body_points])
    lo, hi = everything.min(axis=0), everything.max(axis=0)
    ax.set_box_aspect(np.maximum(hi - lo, 0.05))  # metres look like metres on every axis
    ax.set_xlabel("x [m]", labelpad=8)
    ax.set_ylabel("y [m]", labelpad=8)
    ax.tick_params(labelsize=7)  # the 3D ticks would overlap at the default size
    extent = np.maximum(hi - lo, 0.05)
    for axis, e in zip((ax.xaxis, ax.yaxis, ax.zaxis), extent):  # fewer ticks on a short axis
        axis.set_major_locator(matplotlib.ticker.MaxNLocator(int(np.clip(round(5 * e / extent.max()), 1, 5)) + 1))
    ax.set_zlabel("z [m]" + (" (down)" if log.z_down else ""))
    if log.z_down:
        ax.invert_zaxis()
    ax.set_title(f"{title}: paths in 3D".strip(": "))
    ax.legend(fontsize=8)
    return _save(fig, path)


def _capsule_outline(u, v, r) -> np.ndarray:
    """The outline of a capsule whose segment projects to u-v in a view, radius r [m]: a half
    circle around each end (a disc when the ends meet)."""
    u, v = np.asarray(u, float), np.asarray(v, float)
    d = v - u
    heading = np.arctan2(d[1], d[0]) if np.linalg.norm(d) > 1e-12 else 0.0
    arc = np.linspace(-np.pi / 2, np.pi / 2, 13)  # odd: the point along the axis is on it
    return np.vstack([v + r * np.c_[np.cos(heading + arc), np.sin(heading + arc)],
                      u + r * np.c_[np.cos(heading + np.pi + arc), np.sin(heading + np.pi + arc)]])


def _body_patches(ax, robot, eta, q, bodies, a, b):
    """The robot's collision bodies (capsules, spheres) projected on axes (a, b), as patches."""
    patches = []
    for frame, _, pa, pb, r in bodies:
        T = robot.frame_pose(eta, q, frame)
        A, B = T[:3, :3] @ pa + T[:3, 3], T[:3, :3] @ pb + T[:3, 3]
        patches.append(plt.Polygon(_capsule_outline((A[a], A[b]), (B[a], B[b]), r), closed=True, color="C0", alpha=0.35, lw=0))
    for p in patches:
        ax.add_patch(p)
    return patches


def animate(log: Log, robot, path: Path, title: str = "", frames: int = 50) -> Path:
    """The robot from above and from the side: its skeleton (body origin, joints, tip), its
    collision bodies at their size (the hull, the links) or, without any, the body frame's axes,
    the obstacles, and depth drawn downwards for NED worlds."""
    idx = np.linspace(0, len(log.t) - 1, frames).astype(int)
    pts = np.array([robot.link_points(log.eta[i], log.q[i]) for i in idx])
    pad = 0.3 + max((r for *_, r in log.robot_bodies), default=0.0)
    lo = np.minimum(pts.reshape(-1, 3).min(axis=0), log.tip.min(axis=0)) - pad
    hi = np.maximum(pts.reshape(-1, 3).max(axis=0), log.tip.max(axis=0)) + pad
    span = hi - lo
    aspect = max(span[1], span[2]) / max(span[0], 1e-9)  # height / width of the taller panel
    fig, (top, side) = plt.subplots(1, 2, figsize=(11, float(np.clip(5.5 * aspect + 1.2, 3.0, 6.5))))
    axis_len = 0.25 * max(float(np.max(hi - lo)) / 4, 0.2)
    for ax, (a, b), names in ((top, (0, 1), ("x", "y")), (side, (0, 2), ("x", "z"))):
        ax.set_xlim(lo[a], hi[a])
        ax.set_ylim(lo[b], hi[b])
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel(f"{names[0]} [m]")
        ax.set_ylabel(f"{names[1]} [m]" + (" (down)" if b == 2 and log.z_down else ""))
        ax.grid(True, alpha=0.3)
        for c, r, _, _ in log.obstacles:
            ax.add_patch(plt.Circle((c[a], c[b]), r, color="r", alpha=0.3))
        _draw_world_shapes(ax, log.world_shapes, a, b, lo[[a, b]], hi[[a, b]])
        if log.goals is not None:
            ax.plot(log.goals[:, a], log.goals[:, b], "k*", ms=9)
        ax.plot(log.tip[:, a], log.tip[:, b], color="0.7", lw=0.8)
    if log.z_down:
        side.invert_yaxis()
    lines = [top.plot([], [], "o-", lw=2, color="C1")[0], side.plot([], [], "o-", lw=2, color="C1")[0]]
    frame_axes = [ax.plot([], [], color=c, lw=2)[0] for ax in (top, side) for c in ("C3", "C2")]
    label = fig.suptitle("")
    drawn = []

    def draw(k):
        i = idx[k]
        P = pts[k]
        lines[0].set_data(P[:, 0], P[:, 1])
        lines[1].set_data(P[:, 0], P[:, 2])
        for p in drawn:
            p.remove()
        drawn.clear()
        if log.robot_bodies:
            for ax, (a, b) in ((top, (0, 1)), (side, (0, 2))):
                drawn.extend(_body_patches(ax, robot, log.eta[i], log.q[i], log.robot_bodies, a, b))
        else:  # the body frame's x (red) and y (green) axes
            from kinstack.geometry import rotation_rpy

            R, o = rotation_rpy(*log.eta[i, 3:]), log.eta[i, :3]
            for n, (ax, (a, b)) in enumerate(((top, (0, 1)), (side, (0, 2)))):
                for m, col in enumerate((0, 1)):
                    e = o + axis_len * R[:, col]
                    frame_axes[2 * n + m].set_data([o[a], e[a]], [o[b], e[b]])
        label.set_text(f"{title}  t = {log.t[i]:.1f} s")
        return lines

    FuncAnimation(fig, draw, frames=frames).save(path, writer=PillowWriter(fps=10))
    plt.close(fig)
    return path


def plot_conflicts(log: Log, path: Path, title: str = "") -> Path:
    """Residual |a xdot - J zeta| of every active task over time (log scale, floored at 1e-12),
    shaded where the task lost rank to the levels above it (rank of J P below its rows)."""
    floor = 1e-12
    fig, ax = plt.subplots(figsize=(8, 4))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, name in enumerate(log.task_names):
        color = colors[i % len(colors)]
        res = log.task_residuals[:, i]
        ax.semilogy(log.t, np.maximum(res, floor), color=color, lw=1.2, label=name)
        lost = log.task_deficient[:, i]
        if lost.any():
            ax.fill_between(log.t, floor, np.maximum(res, floor), where=lost, step="post", color=color, alpha=0.15, lw=0)
        dropped = log.task_dropped[:, i] if getattr(log, "task_dropped", None) is not None else None
        if dropped is not None and dropped.any():  # left out by saturation="priority": hatched, not shaded
            ax.fill_between(log.t, floor, np.maximum(res, floor), where=dropped, step="post", facecolor="none",
                            edgecolor=color, hatch="///", lw=0, alpha=0.5)
    ax.set_ylim(bottom=floor / 2)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("residual |a xdot - J zeta| [task units / s]")
    ax.set_title(f"{title}: conflicts (shaded: rank deficient below its rows; hatched: dropped by priority saturation; "
                 "floor 1e-12)".strip(": "), fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    return _save(fig, path)


def plot_set_tasks(log: Log, path: Path, title: str = "") -> Path:
    """sigma of each one-row set task (clearance, altitude, tilt, manipulability, view angle,
    reach) against its limit and thresholds: the worst value over each control step's plant
    sub-steps, shaded where the task was active."""
    names = list(log.set_task_thresholds)
    index = {n: i for i, n in enumerate(log.task_names)}
    cols = 2 if len(names) > 3 else 1
    rows = max(1, -(-len(names) // cols))
    fig, axes = plt.subplots(rows, cols, figsize=(8 if cols == 2 else 7, 1.9 * rows + 0.6), sharex=True, squeeze=False)
    for k, name in enumerate(names):
        ax = axes[k // cols, k % cols]
        bound, limit, on, off = log.set_task_thresholds[name]
        i = index[name]
        m = log.task_margins[:, i]
        sigma = limit + m if bound == "lower" else limit - m
        ax.plot(log.t, sigma, lw=1.2, color="C0")
        band = abs(off - limit)
        if np.nanmax(np.abs(sigma - limit)) > 6 * band:  # a long approach would flatten the band
            lo, hi = sorted((limit - 0.3 * (off - limit), limit + 3 * (off - limit)))
            if np.isfinite(sigma).any():  # and the curve's nearest approach to its limit stays in view
                near = np.nanmin(sigma) if bound == "lower" else np.nanmax(sigma)
                lo, hi = min(lo, near - 0.3 * band), max(hi, near + 0.3 * band)
            ax.set_ylim(lo, hi)
        ax.axhline(limit, color="C3", lw=1.2, label="limit")
        ax.axhline(on, color="C1", lw=0.9, ls="--", label="on")
        ax.axhline(off, color="C2", lw=0.9, ls=":", label="off")
        active = log.activations[:, i] != 0
        if active.any():
            ax.fill_between(log.t, 0, 1, where=active, step="post", color="C1", alpha=0.12, lw=0, transform=ax.get_xaxis_transform())
        ax.set_title(name, fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, alpha=0.3)
        if k == 0:
            ax.legend(fontsize=6, loc="best")
    for k in range(len(names), rows * cols):
        axes[k // cols, k % cols].axis("off")
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.suptitle(f"{title}: set tasks, worst over plant sub-steps (shaded: active)".strip(": "), fontsize=9)
    return _save(fig, path)


def plot_actuators(log: Log, path: Path, title: str = "") -> Path:
    """Each actuator's command (thrusts [N], wheel speeds, set-points) against its limit, with the
    run's events (a thruster failure) marked."""
    n = log.actuators.shape[1]
    cols = 2 if n > 4 else 1
    rows = -(-n // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(8, 1.3 * rows + 0.8), sharex=True, squeeze=False)
    limits = log.actuator_limits if log.actuator_limits is not None else np.full(n, np.inf)
    for i in range(n):
        ax = axes[i % rows, i // rows]
        ax.plot(log.t, log.actuators[:, i], lw=1.1)
        if np.isfinite(limits[i]):
            for sign in (-1, 1):
                ax.axhline(sign * limits[i], color="C3", lw=0.9, ls="--")
        for t, label in log.events:
            ax.axvline(t, color="k", lw=0.9, ls=":")
            if i == 0:
                ax.annotate(label, (t, 1.0), xycoords=("data", "axes fraction"), fontsize=7, va="top", ha="left")
        name = log.actuator_names[i] if i < len(log.actuator_names) else f"u{i}"
        ax.set_ylabel(name, fontsize=7)
        ax.tick_params(labelsize=7)
        ax.grid(True, alpha=0.3)
    for k in range(n, rows * cols):
        axes[k % rows, k // rows].axis("off")
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.suptitle(f"{title}: actuator commands (dashed: limits; dotted: events)".strip(": "), fontsize=9)
    return _save(fig, path)


def plot_all(log: Log, robot, out: Path, title: str = "", animation: bool = True) -> list[Path]:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = [
        plot_errors(log, out / "errors.png", title),
        plot_activations(log, out / "activations.png", title),
        plot_conflicts(log, out / "conflicts.png", title),
        *([plot_set_tasks(log, out / "set_tasks.png", title)] if log.set_task_thresholds else []),
        plot_joints(log, out / "joints.png", title),
        plot_velocities(log, out / "velocities.png", title),
        *([plot_actuators(log, out / "actuators.png", title)] if log.actuators.shape[1] else []),
        plot_paths_top(log, out / "paths_top.png", title),
        plot_paths_3d(log, out / "paths_3d.png", title, robot=robot),
    ]
    if animation:
        paths.append(animate(log, robot, out / "animation.gif", title))
    return paths
