"""Collision geometry and velocity limits from the robot's own URDF (and SRDF).

- :func:`collision_bodies` turns every ``<collision>`` element of the links the model has (its
  link frames) into a :class:`kinstack.Sphere` or :class:`kinstack.Capsule` carried by that
  link, in link coordinates: a sphere as it is; a cylinder (radius r, length l) as the capsule of
  radius r on its axis segment of length l; a capsule (``<capsule radius length>``, the common
  URDF extension) as it is; a box, and a mesh (STL, OBJ, and DAE when pycollada is installed),
  as the smallest capsule around its vertices along their principal axis. Every capsule
  contains its primitive (a box's corners and a mesh's vertices lie within its radius of the
  segment; the capsule is convex), so a clearance kept between capsules is kept between the
  primitives. A mesh is bounded, not modelled: a warning says so, once per mesh.
- :func:`self_collision_pairs` lists the pairs of bodies that can collide: on different rigid
  parts of the robot, not on links joined by a joint (adjacent links touch at the joint by
  design), not disabled by the SRDF (``<disable_collisions link1 link2>``, MoveIt's), not
  excluded by the caller.

Scenario files name them with ``bodies = "collision"``, ``obstacles = "self"`` in a clearance
task and a ``[collision]`` table (``srdf``, ``exclude``); ``max_velocity = "urdf"`` is each joint's
``<limit velocity>`` (:meth:`kinstack.Robot.velocity_limits`, read with the URDF).
"""

from __future__ import annotations

import re
import struct
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from kinstack._core import Capsule, FileError, ModelError, Shape, Sphere
from kinstack.files import package_file

MAX_XML_BYTES = 64 << 20  # as the URDF loader
MAX_MESH_BYTES = 256 << 20


class MeshBoundWarning(UserWarning):
    """A mesh collision element is bounded by a capsule (conservative), not modelled."""


def _parse(source, what: str) -> ET.Element:
    """The XML root of a URDF or SRDF (a path, or XML text starting with '<')."""
    from kinstack.files import read_text

    text = source if isinstance(source, str) and source.lstrip().startswith("<") else read_text(source, what, MAX_XML_BYTES)
    try:
        return ET.fromstring(text)
    except ET.ParseError as e:
        raise ModelError(f"{what}: malformed XML: {e}") from None


def _numbers(text, n: int, where: str) -> np.ndarray:
    try:
        values = np.array([float(x) for x in (text or "").split()])
    except ValueError:
        raise ModelError(f"{where}: expected {n} numbers, received {text!r}") from None
    if values.shape != (n,) or not np.isfinite(values).all():
        raise ModelError(f"{where}: expected {n} finite numbers, received {text!r}")
    return values


def _origin(element, where: str) -> np.ndarray:
    from kinstack.geometry import rotation_rpy

    T = np.eye(4)
    o = element.find("origin")
    if o is not None:
        T[:3, 3] = _numbers(o.get("xyz", "0 0 0"), 3, f"{where} origin xyz")
        T[:3, :3] = rotation_rpy(*_numbers(o.get("rpy", "0 0 0"), 3, f"{where} origin rpy"))
    return T


def _stl_vertices(data: bytes) -> np.ndarray:
    if data[:5].lower() == b"solid" and b"facet" in data[:2048]:
        found = re.findall(rb"vertex\s+(\S+)\s+(\S+)\s+(\S+)", data)
        return np.array(found, dtype=float).reshape(-1, 3)
    (count,) = struct.unpack_from("<I", data, 80)
    if 84 + 50 * count > len(data):
        raise ValueError(f"binary STL says {count} triangles, the file holds fewer")
    tri = np.frombuffer(data, dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]), count=count, offset=84)
    return tri["v"].reshape(-1, 3).astype(float)


def _mesh_vertices(path: Path) -> np.ndarray:
    if path.stat().st_size > MAX_MESH_BYTES:
        raise ValueError(f"more than {MAX_MESH_BYTES} bytes")
    suffix = path.suffix.lower()
    if suffix == ".stl":
        return _stl_vertices(path.read_bytes())
    if suffix == ".obj":
        rows = [line.split()[1:4] for line in path.read_text(errors="replace").splitlines() if line.startswith("v ")]
        return np.array(rows, dtype=float).reshape(-1, 3)
    if suffix == ".dae":
        import collada  # pycollada, in kinstack[viewer]

        mesh = collada.Collada(str(path))
        points = [prim.vertex[prim.vertex_index].reshape(-1, 3) for geom in mesh.geometries for prim in geom.primitives
                  if hasattr(prim, "vertex_index")]
        return np.vstack(points) if points else np.zeros((0, 3))
    raise ValueError(f"no reader for {suffix} meshes (STL, OBJ, DAE)")


def bounding_capsule(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """(a, b, radius) of a capsule that contains every point: its axis the points' principal
    axis, its radius their largest distance from that axis, its segment as short as the end
    caps allow (a point beyond an end is covered when it lies within the radius of that end)."""
    points = np.asarray(points, float)
    c = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - c, full_matrices=False)
    u = vt[0]
    t = (points - c) @ u
    perp = np.linalg.norm((points - c) - np.outer(t, u), axis=1)
    radius = float(perp.max())
    reach = np.sqrt(np.maximum(radius**2 - perp**2, 0.0))
    hi, lo = float(np.max(t - reach)), float(np.min(t + reach))  # the shortest segment [lo, hi] that covers them
    if lo > hi:  # one sphere covers every point
        lo = hi = 0.5 * (lo + hi)
    # Points on the caps' border lie at the radius to rounding: 1e-9 more keeps every one inside.
    return c + lo * u, c + hi * u, radius * (1 + 1e-9) + 1e-12


def _box_corners(size: np.ndarray) -> np.ndarray:
    h = size / 2
    return np.array([[sx * h[0], sy * h[1], sz * h[2]] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])


def _transform(T: np.ndarray, p) -> np.ndarray:
    return np.asarray(p, float) @ T[:3, :3].T + T[:3, 3]


def _body(link: str, name: str, geometry, T: np.ndarray, where: str, urdf: Path | None, package_dirs) -> Shape | None:
    kind = geometry.tag
    if kind == "sphere":
        r = float(_numbers(geometry.get("radius"), 1, f"{where} sphere radius")[0])
        return Sphere(r, frame=link, point=T[:3, 3], name=name)
    if kind in ("cylinder", "capsule"):
        r = float(_numbers(geometry.get("radius"), 1, f"{where} {kind} radius")[0])
        length = float(_numbers(geometry.get("length"), 1, f"{where} {kind} length")[0])
        half = T[:3, 2] * (length / 2)
        return Capsule(r, T[:3, 3] - half, T[:3, 3] + half, frame=link, name=name)
    if kind == "box":
        a, b, r = bounding_capsule(_transform(T, _box_corners(_numbers(geometry.get("size"), 3, f"{where} box size"))))
        return Capsule(r, a, b, frame=link, name=name)
    if kind == "mesh":
        filename = geometry.get("filename", "")
        path = package_file(filename, urdf, package_dirs)
        scale = _numbers(geometry.get("scale", "1 1 1"), 3, f"{where} mesh scale")
        try:
            if path is None or not path.is_file():
                raise ValueError("file not found")
            points = _mesh_vertices(path) * scale
            if len(points) < 2:
                raise ValueError("no vertices")
        except (ValueError, OSError, ImportError, struct.error) as e:
            warnings.warn(f"{where}: mesh {filename!r} cannot be read ({e}); the link has no collision body from it "
                          "(give package_dirs, or write a [[bodies]] entry)", MeshBoundWarning, stacklevel=4)
            return None
        a, b, r = bounding_capsule(_transform(T, points))
        warnings.warn(f"{where}: mesh {Path(filename).name} is bounded by a capsule (radius {r:.3f} m, length "
                      f"{np.linalg.norm(b - a):.3f} m), a conservative stand-in for the mesh", MeshBoundWarning, stacklevel=4)
        return Capsule(r, a, b, frame=link, name=name)
    raise ModelError(f"{where}: unknown collision geometry <{kind}>")


def collision_bodies(robot, urdf=None, package_dirs=()) -> list[Shape]:
    """The robot's collision bodies from the URDF's ``<collision>`` elements (see the module's
    docstring), one per element, named ``LINK`` (or ``LINK:k`` for a link's k-th element),
    carried by the links that are frames of ``robot``. ``urdf``: a path or XML text (default:
    the file the robot was loaded from); ``package_dirs``: where ``package://`` meshes live."""
    source = urdf if urdf is not None else getattr(robot, "urdf_path", None) or getattr(robot, "urdf_xml", None)
    if source is None:
        raise ModelError("collision_bodies: the robot was not loaded from a URDF; pass urdf=PATH")
    path = None if isinstance(source, str) and source.lstrip().startswith("<") else Path(source)
    root = _parse(source, "URDF" if path is None else f"URDF '{path}'")
    frames = set(robot.frame_names)
    bodies = []
    for link in root.findall("link"):
        name = link.get("name", "")
        elements = link.findall("collision")
        if name not in frames or not elements:
            continue
        for k, element in enumerate(elements):
            geometry = element.find("geometry")
            if geometry is None or len(geometry) == 0:
                continue
            where = f"link '{name}' collision {k}"
            shape = _body(name, name if len(elements) == 1 else f"{name}:{k}", geometry[0], _origin(element, where),
                          where, path, package_dirs)
            if shape is not None:
                bodies.append(shape)
    return bodies


def _adjacent_links(root: ET.Element) -> set[frozenset]:
    pairs = set()
    for joint in root.findall("joint"):
        parent, child = joint.find("parent"), joint.find("child")
        if parent is not None and child is not None:
            pairs.add(frozenset((parent.get("link"), child.get("link"))))
    return pairs


def disabled_in_srdf(srdf) -> set[frozenset]:
    """The link pairs of an SRDF's ``disable_collisions`` elements (a path or the XML text)."""
    root = _parse(srdf, f"SRDF '{srdf}'" if not str(srdf).lstrip().startswith("<") else "SRDF")
    return {frozenset((d.get("link1"), d.get("link2"))) for d in root.iter("disable_collisions")}


def self_collision_pairs(robot, bodies, urdf=None, srdf=None, exclude=()) -> list[tuple[Shape, Shape]]:
    """Pairs of ``bodies`` that can collide (see the module's docstring), each once."""
    source = urdf if urdf is not None else getattr(robot, "urdf_path", None) or getattr(robot, "urdf_xml", None)
    adjacent = _adjacent_links(_parse(source, "URDF")) if source is not None else set()
    disabled = disabled_in_srdf(srdf) if srdf is not None else set()
    excluded = {frozenset(p) for p in exclude}
    for p in excluded:
        if len(p) != 2:
            raise ModelError(f"exclude: a pair names two links, received {sorted(p)}")
    bodies = list(bodies)
    link = {id(b): robot.frame_names[robot.frame_index(b.frame)] for b in bodies}
    part = {id(b): robot.frame_part(b.frame) for b in bodies}
    pairs = []
    for i, a in enumerate(bodies):
        for b in bodies[i + 1:]:
            key = frozenset((link[id(a)], link[id(b)]))
            if part[id(a)] == part[id(b)] or key in adjacent or key in disabled or key in excluded:
                continue
            pairs.append((a, b))
    return pairs


__all__ = ["FileError", "MeshBoundWarning", "bounding_capsule", "collision_bodies", "self_collision_pairs"]
