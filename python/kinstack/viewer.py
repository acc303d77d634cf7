"""A 3D view of a run in the browser, with the task stack beside it (``pip install kinstack[viewer]``).

``kinstack view RUN_DIR`` replays a run's ``log.npz`` (``--port``, default 8080; it prints the URL);
``kinstack run SCENARIO --view`` shows the run live while it simulates, then replays it. Built on
viser. The page shows the robot from its URDF (visual meshes where the files exist, boxes,
cylinders and spheres from the URDF's geometry, and capsules between joint origins for links
without visuals), its collision bodies, the obstacles (spheres, capsules, planes such as a
seabed), the goals, the tip and base paths, camera cones for field-of-view tasks, and the world
frame, z up or NED (z down, the underwater robots) as the robot uses. A timeline (play, pause,
speed, a slider over time) drives it; beside it, every task's activation (set tasks coloured by
state) and error at the current time, and a plot of both over the whole run.

The server listens on 127.0.0.1 unless told otherwise, and its websocket (which carries the
whole scene) accepts only pages of its own origin (``http://127.0.0.1:PORT``,
``http://localhost:PORT`` or the host it serves on) and clients that send no ``Origin`` (not
browsers): a page of another site open in the same browser cannot read the scene. ``--allow-origin
URL`` (``allow_origins``) adds an origin on purpose, for example a reverse proxy's.
"""

from __future__ import annotations

import contextlib
import html
import math
import threading
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from kinstack.export import load_run, robot_of
from kinstack.extras import require
from kinstack.files import package_file
from kinstack.geometry import align_z as _align_z
from kinstack.geometry import quaternion_wxyz as _wxyz
from kinstack.geometry import rotation_rpy

ROBOT_COLOR = (235, 120, 30)  # links without a URDF material
BODY_COLOR = (90, 140, 200)  # collision bodies
OBSTACLE_COLOR = (200, 60, 50)
GOAL_COLOR = (40, 170, 60)


def urdf_visuals(urdf: Path, search: list[Path] = ()) -> dict:
    """Per link name: its visuals as (kind, T_link_visual, params, rgb or None)."""
    root = ET.parse(urdf).getroot()
    materials = {}
    for m in root.findall("material"):
        c = m.find("color")
        if c is not None and m.get("name"):
            materials[m.get("name")] = tuple(int(255 * float(v)) for v in c.get("rgba", "1 1 1 1").split()[:3])
    out = {}
    for link in root.findall("link"):
        visuals = []
        for v in link.findall("visual"):
            T = np.eye(4)
            o = v.find("origin")
            if o is not None:
                T[:3, 3] = [float(x) for x in o.get("xyz", "0 0 0").split()]
                T[:3, :3] = rotation_rpy(*[float(x) for x in o.get("rpy", "0 0 0").split()])
            rgb = None
            m = v.find("material")
            if m is not None:
                c = m.find("color")
                rgb = tuple(int(255 * float(x)) for x in c.get("rgba").split()[:3]) if c is not None else materials.get(m.get("name"))
            g = v.find("geometry")
            if g is None or len(g) == 0:
                continue
            shape = g[0]
            if shape.tag == "box":
                visuals.append(("box", T, [float(x) for x in shape.get("size").split()], rgb))
            elif shape.tag == "cylinder":
                visuals.append(("cylinder", T, [float(shape.get("radius")), float(shape.get("length"))], rgb))
            elif shape.tag == "sphere":
                visuals.append(("sphere", T, [float(shape.get("radius"))], rgb))
            elif shape.tag == "mesh":
                path = package_file(shape.get("filename", ""), urdf, list(search))
                scale = [float(x) for x in shape.get("scale", "1 1 1").split()]
                visuals.append(("mesh", T, [path, scale], rgb))
        out[link.get("name")] = visuals
    return out


class Viewer:
    """A viser scene of ``robot`` in ``scene`` (scene.json's content), driven by set_state or a log.

    ``nodes`` lists the scene's node names by kind ("links", "bodies", "obstacles", "goals",
    "paths", "cameras"), for tests and tools."""

    def __init__(self, robot, scene: dict, port: int = 8080, host: str = "127.0.0.1", mesh_search: list | None = None,
                 allow_origins: list[str] = ()):
        viser = _import_viser()

        self.robot, self.scene = robot, scene
        with _same_origin_only(_SameOrigin(self, host, allow_origins)):
            self.server = viser.ViserServer(host=host, port=port, verbose=False)
        self.port = self.server.get_port()
        self.url = f"http://{host}:{self.port}"
        self.nodes: dict[str, list[str]] = {k: [] for k in ("links", "bodies", "obstacles", "goals", "paths", "cameras")}
        s = self.server.scene
        # The world: NED worlds are turned over (z down on screen), so the vehicle's depth grows downwards.
        self.z_down = bool(scene.get("z_down"))
        s.add_frame("/world", show_axes=True, axes_length=0.5, axes_radius=0.01,
                    wxyz=(0.0, 1.0, 0.0, 0.0) if self.z_down else (1.0, 0.0, 0.0, 0.0))
        s.add_grid("/world/grid", width=20.0, height=20.0, cell_size=0.5, section_size=1.0)
        self._frames = []
        spec = scene.get("robot") or {}
        visuals = urdf_visuals(Path(spec["urdf"]), mesh_search or []) if spec.get("urdf") else {}
        names = list(robot.frame_names)
        eta0 = np.zeros(6)
        q0 = np.clip(np.zeros(robot.n_joints), robot.joint_limits[:, 0], robot.joint_limits[:, 1])
        poses0 = [robot.frame_pose(eta0, q0, k) for k in range(len(names))]
        for k, name in enumerate(names):
            node = f"/world/links/{name}"
            self._frames.append(s.add_frame(node, show_axes=False))
            self.nodes["links"].append(node)
            drawn = self._add_visuals(node, visuals.get(name, []))
            if k == 0 and not drawn and not scene.get("robot_bodies"):
                # The vehicle body without a drawable visual (a mesh file that is not there): a box.
                s.add_box(f"{node}/body", color=(120, 120, 130), dimensions=(0.6, 0.4, 0.3), opacity=0.8)
            if k + 1 < len(names):  # the skeleton: a capsule to the next frame's origin
                nxt = np.linalg.solve(poses0[k], poses0[k + 1])[:3, 3]
                length = float(np.linalg.norm(nxt))
                if length > 1e-6:
                    R = _align_z(nxt)
                    radius = 0.025 if drawn else 0.035
                    s.add_cylinder(f"{node}/skeleton", radius=radius, height=length, color=ROBOT_COLOR,
                                   wxyz=_wxyz(R), position=tuple(nxt / 2))
                    s.add_icosphere(f"{node}/joint", radius=radius * 1.3, color=ROBOT_COLOR)
        for i, b in enumerate(scene.get("robot_bodies", [])):
            frame = names[b["frame"]] if isinstance(b["frame"], int) else b["frame"]
            self._add_shape(f"/world/links/{frame}/body_{i}", b["type"], b, BODY_COLOR, 0.35)
            self.nodes["bodies"].append(f"/world/links/{frame}/body_{i}")
        for i, shp in enumerate(scene.get("world_shapes", [])):
            node = f"/world/obstacles/{shp['name']}"
            self._add_shape(node, shp["type"], shp, OBSTACLE_COLOR, 0.5)
            self.nodes["obstacles"].append(node)
        for i, g in enumerate(scene.get("goals", [])):
            node = f"/world/goals/goal_{i}"
            s.add_icosphere(node, radius=0.05, color=GOAL_COLOR, position=tuple(np.asarray(g, float)[:3]))
            self.nodes["goals"].append(node)
        # Every browser that connects looks at the robot's start from above and behind, from a
        # distance in proportion to the robot's size.
        self.home = np.zeros(3)
        reach = max(0.4, max(float(np.linalg.norm(T[:3, 3] - poses0[0][:3, 3])) for T in poses0))
        self.camera_offset = 1.8 * reach * np.array([-1.0, -1.0, 0.8])

        @self.server.on_client_connect
        def _(client):
            p = self._screen(self.home)
            client.camera.position = tuple(p + self.camera_offset)
            client.camera.look_at = tuple(p)
            client.camera.up_direction = (0.0, 0.0, 1.0)

        for c in scene.get("cameras", []):
            node = f"/world/links/{c['frame']}/fov_{c['task']}"
            s.add_camera_frustum(node, fov=2 * c["max_angle"], aspect=1.0, scale=0.4, color=(60, 60, 200),
                                 wxyz=_wxyz(_align_z(c["axis"])))
            self.nodes["cameras"].append(node)

    def _add_visuals(self, node, visuals) -> bool:
        s = self.server.scene
        drawn = False
        for j, (kind, T, params, rgb) in enumerate(visuals):
            color = rgb or ROBOT_COLOR
            name, wxyz, pos = f"{node}/visual_{j}", _wxyz(T[:3, :3]), tuple(T[:3, 3])
            if kind == "box":
                s.add_box(name, color=color, dimensions=tuple(params), wxyz=wxyz, position=pos)
            elif kind == "cylinder":
                s.add_cylinder(name, radius=params[0], height=params[1], color=color, wxyz=wxyz, position=pos)
            elif kind == "sphere":
                s.add_icosphere(name, radius=params[0], color=color, wxyz=wxyz, position=pos)
            elif params[0] is not None:
                import trimesh

                mesh = trimesh.load(params[0], force="mesh")
                mesh.apply_scale(params[1])
                if rgb is not None or not getattr(mesh.visual, "kind", None):
                    mesh.visual = trimesh.visual.ColorVisuals(mesh, face_colors=(*color, 255))
                s.add_mesh_trimesh(name, mesh, wxyz=wxyz, position=pos)
            else:
                continue
            drawn = True
        return drawn

    def _add_shape(self, node, kind, shp, color, opacity):
        s = self.server.scene
        a = np.asarray(shp.get("a", shp.get("center", [0, 0, 0])), float)
        if kind == "sphere":
            s.add_icosphere(node, radius=shp["radius"], color=color, opacity=opacity, position=tuple(a))
        elif kind == "capsule":
            b = np.asarray(shp["b"], float)
            d = b - a
            R = _align_z(d if np.linalg.norm(d) > 0 else [0, 0, 1])
            s.add_frame(node, show_axes=False, position=tuple((a + b) / 2), wxyz=_wxyz(R))
            s.add_cylinder(f"{node}/cylinder", radius=shp["radius"], height=float(np.linalg.norm(d)), color=color, opacity=opacity)
            for e, p in (("a", -np.linalg.norm(d) / 2), ("b", np.linalg.norm(d) / 2)):
                s.add_icosphere(f"{node}/{e}", radius=shp["radius"], color=color, opacity=opacity, position=(0.0, 0.0, p))
        else:  # plane: a large thin slab on its border
            n = np.asarray(shp["normal"], float)
            s.add_box(node, color=(150, 140, 110), opacity=0.2, dimensions=(10.0, 10.0, 0.01),
                      wxyz=_wxyz(_align_z(n)), position=tuple(n * shp["offset"]))

    def _screen(self, p):
        """A world point in the viewer's coordinates (NED worlds are turned over about x)."""
        p = np.asarray(p, float)
        return np.array([p[0], -p[1], -p[2]]) if self.z_down else p

    def set_state(self, eta, q):
        """Places every link at (eta, q); a state that is not finite (a run that diverged) leaves
        the robot where it was."""
        if not (np.isfinite(eta).all() and np.isfinite(q).all()):
            return
        with self.server.atomic():
            for k, frame in enumerate(self._frames):
                T = self.robot.frame_pose(eta, q, k)
                frame.position = tuple(T[:3, 3])
                frame.wxyz = _wxyz(T[:3, :3])

    def add_paths(self, tip: np.ndarray, base: np.ndarray):
        s = self.server.scene
        for name, points, color in (("tip", tip, (150, 60, 200)), ("base", base, (60, 90, 200))):
            if len(points) < 2:
                continue
            segments = np.stack([points[:-1], points[1:]], axis=1).astype(np.float32)
            s.add_line_segments(f"/world/paths/{name}", segments, colors=color, thickness=0.01)
            self.nodes["paths"].append(f"/world/paths/{name}")

    def replay(self, arrays: dict):
        """The timeline and the task panel over a run's arrays (log.npz)."""
        gui = self.server.gui
        t, eta, q = arrays["t"], arrays["eta"], arrays["q"]
        self.arrays = arrays
        tip = arrays["tip"] if arrays.get("tip") is not None and arrays["tip"].shape == (len(t), 3) else eta[:, :3]
        finite = np.isfinite(eta[:, :3]).all(axis=1) & np.isfinite(tip).all(axis=1)
        self.add_paths(tip[finite], eta[finite, :3])
        # The camera frames the whole run: the base and tip paths' bounding box (its finite part).
        pts = np.vstack([eta[finite, :3], tip[finite]]) if finite.any() else np.zeros((1, 3))
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        self.home = 0.5 * (lo + hi)
        scale = max(float(np.linalg.norm(self.camera_offset)), 1.1 * float(np.linalg.norm(hi - lo)))
        self.camera_offset = scale * np.array([-1.0, -1.0, 0.8]) / np.linalg.norm([-1.0, -1.0, 0.8])
        tasks = [str(n) for n in arrays["task_names"]]
        self.playing = gui.add_checkbox("Play", initial_value=False)
        self.speed = gui.add_slider("Speed", min=0.1, max=4.0, step=0.1, initial_value=1.0)
        self.time = gui.add_slider("Time [s]", min=float(t[0]), max=float(t[-1]), step=float(t[1] - t[0]) if len(t) > 1 else 0.01,
                                   initial_value=float(t[0]))
        if getattr(self, "panel", None) is not None:  # the live run's panel gives way to the replay's
            self.panel.remove()
        self._live_tasks = None
        self.panel = gui.add_html("")
        try:
            from viser import uplot

            acts = arrays["activations"]
            gui.add_uplot(data=(t, *[acts[:, i] for i in range(len(tasks))]),
                          series=(uplot.Series(label="t [s]"), *[uplot.Series(label=n, stroke=_stroke(i)) for i, n in enumerate(tasks)]),
                          scales={"x": uplot.Scale(time=False)}, title="activations", aspect=1.6)
            errs = arrays["task_errors"]
            eq = [i for i in range(len(tasks)) if np.isfinite(errs[:, i]).any()]
            if eq:
                gui.add_uplot(data=(t, *[np.nan_to_num(errs[:, i]) for i in eq]),
                              series=(uplot.Series(label="t [s]"), *[uplot.Series(label=tasks[i], stroke=_stroke(i)) for i in eq]),
                              scales={"x": uplot.Scale(time=False)}, title="errors", aspect=1.6)
        except Exception:  # an older viser without uPlot: the panel still shows the values
            pass

        def show(k):
            self.set_state(eta[k], q[k])
            rows = []
            for i, n in enumerate(tasks):
                a = float(arrays["activations"][k, i])
                e = float(arrays["task_errors"][k, i])
                if math.isnan(e):  # a set task: coloured by its state
                    color, state, err = ("#c0392b", "ON", "") if a != 0 else ("#27ae60", "off", "")
                else:
                    color, state, err = ("#555", "", f"{e:.4f}")
                rows.append(f'<tr><td>{html.escape(n)}</td><td style="color:{color};font-weight:600">{a:+.2f} {state}</td>'
                            f"<td>{err}</td></tr>")
            self.panel.content = (f"<div style='font-size:0.8em'><b>t = {t[k]:.2f} s</b><table style='width:100%'>"
                                  "<tr><th align=left>task</th><th align=left>a</th><th align=left>error</th></tr>"
                                  + "".join(rows) + "</table></div>")

        @self.time.on_update
        def _(_):
            show(int(np.clip(np.searchsorted(t, self.time.value - 1e-9), 0, len(t) - 1)))

        show(0)

        def tick():
            while True:
                time.sleep(0.05)
                if self.playing.value:
                    nxt = self.time.value + 0.05 * self.speed.value
                    self.time.value = float(t[0]) if nxt > t[-1] else nxt

        threading.Thread(target=tick, daemon=True).start()

    def on_control(self, t, eta, q, zeta):
        """A live run's callback (runner.run(on_control=...)): shows the state, paced to real time."""
        now = time.monotonic()
        if not hasattr(self, "_live_start"):
            self._live_start, self._shown = now - t, -1.0
        lag = t - (now - self._live_start)
        if lag > 0:
            time.sleep(lag)
        if t - self._shown >= 1.0 / 30.0:  # about 30 frames per second
            self.set_state(eta, q)
            self._shown = t
            if getattr(self, "_live_tasks", None) is not None and hasattr(self, "panel"):
                self.panel.content = (f"<div style='font-size:0.8em'><b>live run</b>: t = {t:.2f} s, "
                                      f"|zeta| max {float(np.max(np.abs(zeta))) if len(zeta) else 0.0:.3f}<br>"
                                      f"tasks: {html.escape(', '.join(self._live_tasks))}<br>"
                                      "(activations, errors and the timeline when the run ends)</div>")

    def serve_forever(self):
        print(f"kinstack viewer: {self.url}  (Ctrl-C to stop)")
        try:
            while True:
                time.sleep(1.0)
        except KeyboardInterrupt:
            pass

    def set_time(self, value: float):
        """Moves the timeline (as dragging the slider does)."""
        self.time.value = float(value)


def _import_viser():
    return require("viser", "the viewer", "viewer")


class _SameOrigin:
    """An entry of the websocket server's ``origins`` list that equals the origins of the
    viewer's own page (known only once the server has its port) and those allowed on purpose."""

    def __init__(self, viewer, host: str, allowed):
        self.viewer, self.host, self.allowed = viewer, host, {a.rstrip("/") for a in allowed}

    def __eq__(self, origin):
        if not isinstance(origin, str):
            return False
        port = getattr(self.viewer, "port", None)
        hosts = {"127.0.0.1", "localhost", "[::1]", self.host if ":" not in self.host else f"[{self.host}]"}
        return origin in self.allowed or origin in {f"{scheme}://{h}:{port}" for h in hosts for scheme in ("http", "https")}

    __hash__ = None


_SERVE_LOCK = threading.Lock()


@contextlib.contextmanager
def _same_origin_only(same_origin: _SameOrigin):
    """While viser starts its server, its ``websockets.asyncio.server.serve`` call gets
    ``origins=[same_origin, None]``: websockets then answers a handshake from any other
    ``Origin`` with HTTP 403 (None admits clients that send no Origin, which browsers always
    send). viser has no option for it, so the call is wrapped for the time of the start only."""
    import websockets.asyncio.server as ws_server

    with _SERVE_LOCK:
        serve = ws_server.serve

        def guarded(handler, *args, **kwargs):
            if getattr(handler, "__module__", "").startswith("viser"):
                kwargs.setdefault("origins", [same_origin, None])
            return serve(handler, *args, **kwargs)

        ws_server.serve = guarded
        try:
            yield
        finally:
            ws_server.serve = serve


def _stroke(i: int) -> str:
    colors = ["#e6781e", "#3c5ac8", "#28aa3c", "#c83c32", "#8c50b4", "#b4963c", "#3cb4b4", "#646464"]
    return colors[i % len(colors)]


def view(run, port: int = 8080, host: str = "127.0.0.1", mesh_search=None, block: bool = True,
         allow_origins: list[str] = ()) -> Viewer:
    """Serves the replay of a run (a folder from ``kinstack run --out`` or its log.npz)."""
    _import_viser()
    arrays, scene = load_run(run)
    robot = robot_of(scene)
    if robot is None:
        from kinstack._core import FileError

        raise FileError(f"'{run}': no scene.json naming an existing URDF beside the log (rerun it with kinstack run --out)")
    v = Viewer(robot, scene, port=port, host=host, mesh_search=mesh_search, allow_origins=allow_origins)
    v.replay(arrays)
    if block:
        v.serve_forever()
    return v


def live(sc, port: int = 8080, host: str = "127.0.0.1") -> Viewer:
    """A viewer of a scenario before it runs: pass its ``on_control`` to ``runner.run``."""
    from kinstack.runner import _jsonable
    from kinstack.sim import _robot_bodies, _world_shapes

    scene = _jsonable({"scenario": sc.name, "robot": sc.robot_spec, "z_down": bool(sc.z_down),
                       "world_shapes": _world_shapes(sc.tasks),
                       "robot_bodies": [{"frame": b[0], "type": b[1], "a": b[2], "b": b[3], "radius": b[4]} for b in _robot_bodies(sc.tasks)],
                       "goals": [np.asarray(g)[:3, 3] if np.asarray(g).shape == (4, 4) else g for g in sc.goals], "cameras": []})
    v = Viewer(sc.robot, scene, port=port, host=host)
    v.set_state(sc.eta0, sc.q0)
    # Look at the robot where it starts (not at the world's origin), and say what the panel shows
    # while the run goes: the replay's timeline and task table follow when it ends.
    v.home = np.asarray(sc.robot.ee_pose(sc.eta0, sc.q0)[:3, 3] + sc.eta0[:3], float) / 2
    v.panel = v.server.gui.add_html("<div style='font-size:0.8em'><b>live run</b>: starting...</div>")
    v._live_tasks = [t.name for t in sc.tasks]
    return v
