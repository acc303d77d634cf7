"""Collision geometry and velocity limits from the robot's URDF (kinstack.collision), on
example-robot-data's UR5, Panda and TIAGo: every body contains its primitive (mesh vertices and
box corners inside their capsules), the self-collision pairs leave out adjacent and
SRDF-disabled links, and the clearances kinstack computes between the bodies equal brute-force
distances between the same primitives, sampled densely, at random configurations."""

from __future__ import annotations

import math
import warnings
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import kinstack
from kinstack.files import package_file
from conftest import example_robot_urdf
from kinstack import collision as C
from kinstack import scenario as S
from kinstack.runner import run as run_scenario

ROBOTS = {"ur5": ("ur_description/urdf/ur5_robot.urdf", "tool0"),
          "panda": ("panda_description/urdf/panda.urdf", "panda_link8"),
          "tiago": ("tiago_description/robots/tiago.urdf", "arm_tool_link")}


def load(name):
    relative, tip = ROBOTS[name]
    return kinstack.Robot.from_urdf(example_robot_urdf(relative), tip)


def bodies_of(robot):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        bodies = C.collision_bodies(robot)
    return bodies, [w for w in caught if issubclass(w.category, C.MeshBoundWarning)]


def segment_distance(p, a, b):
    """Distance of points p (n, 3) from the segment a-b."""
    ab = b - a
    t = np.clip(((p - a) @ ab) / max(ab @ ab, 1e-300), 0.0, 1.0)
    return np.linalg.norm(p - (a + np.outer(t, ab)), axis=1)


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_every_body_contains_its_primitive(name):
    robot = load(name)
    bodies, notes = bodies_of(robot)
    root = ET.parse(robot.urdf_path).getroot()
    elements = {}
    for link in root.findall("link"):
        items = [c for c in link.findall("collision") if c.find("geometry") is not None and len(c.find("geometry"))]
        for k, c in enumerate(items):
            elements[link.get("name") if len(items) == 1 else f"{link.get('name')}:{k}"] = c
    assert len(bodies) >= 7 and {b.name for b in bodies} <= set(elements)
    assert all(b.frame in robot.frame_names for b in bodies)
    meshes = 0
    for b in bodies:
        element = elements[b.name]
        geometry = element.find("geometry")[0]
        T = C._origin(element, b.name)
        if geometry.tag == "mesh":
            meshes += 1
            path = package_file(geometry.get("filename"), robot.urdf_path, ())
            points = C._transform(T, C._mesh_vertices(path) * C._numbers(geometry.get("scale", "1 1 1"), 3, "scale"))
        elif geometry.tag == "box":
            points = C._transform(T, C._box_corners(C._numbers(geometry.get("size"), 3, "size")))
        else:
            continue
        assert b.type == "capsule"
        d = segment_distance(points, np.asarray(b.a), np.asarray(b.b))
        assert d.max() <= b.radius, (b.name, d.max(), b.radius)
        assert d.max() > 0.5 * b.radius  # and not needlessly fat: some vertex is near its surface
    assert meshes > 0 and len(notes) == meshes  # each mesh said in a warning


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_self_collision_pairs_leave_out_adjacent_and_disabled_links(name):
    robot = load(name)
    bodies, _ = bodies_of(robot)
    root = ET.parse(robot.urdf_path).getroot()
    adjacent = {frozenset((j.find("parent").get("link"), j.find("child").get("link"))) for j in root.findall("joint")}
    pairs = C.self_collision_pairs(robot, bodies)
    links = [frozenset((a.frame, b.frame)) for a, b in pairs]
    assert pairs and not any(p in adjacent for p in links)
    assert all(robot.frame_part(a.frame) != robot.frame_part(b.frame) for a, b in pairs)
    assert len({frozenset((a.name, b.name)) for a, b in pairs}) == len(pairs)  # each pair once
    srdf = example_robot_urdf(ROBOTS[name][0]).parents[1] / "srdf"
    files = sorted(srdf.glob("*.srdf")) if srdf.is_dir() else []
    if files:
        disabled = C.disabled_in_srdf(files[0])
        fewer = C.self_collision_pairs(robot, bodies, srdf=files[0])
        assert len(fewer) < len(pairs) and not any(frozenset((a.frame, b.frame)) in disabled for a, b in fewer)
    one = next(iter(links))
    assert frozenset(one) not in {frozenset((a.frame, b.frame)) for a, b in C.self_collision_pairs(robot, bodies, exclude=[sorted(one)])}


def brute_distance(robot, eta, q, a, b, n=400):
    """Least distance between the surfaces of two bodies (spheres or capsules), from dense samples
    of their core segments in world coordinates, less their radii."""
    def core(s):
        T = robot.frame_pose(eta, q, robot.frame_index(s.frame))
        ends = (np.asarray(s.center), np.asarray(s.center)) if s.type == "sphere" else (np.asarray(s.a), np.asarray(s.b))
        t = np.linspace(0.0, 1.0, n)[:, None]
        return (ends[0] + t * (ends[1] - ends[0])) @ T[:3, :3].T + T[:3, 3]

    pa, pb = core(a), core(b)
    d = np.sqrt(((pa[:, None, :] - pb[None, :, :]) ** 2).sum(axis=2)).min()
    return d - a.radius - b.radius


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_clearances_equal_brute_force_distances_between_the_primitives(name, rng):
    robot = load(name)
    bodies, _ = bodies_of(robot)
    pairs = C.self_collision_pairs(robot, bodies)
    chosen = [pairs[i] for i in rng.choice(len(pairs), size=min(12, len(pairs)), replace=False)]
    tasks = [kinstack.tasks.Clearance(a, b, 0.02, 0.05) for a, b in chosen]
    ctrl = kinstack.TaskPriority(robot, tasks)
    lim = np.clip(robot.joint_limits, -math.pi, math.pi)
    worst = 0.0
    for _ in range(5):
        q = rng.uniform(lim[:, 0], lim[:, 1])
        eta = np.zeros(6)
        margins = ctrl.margins(eta, q)
        for (a, b), m in zip(chosen, margins):
            ref = brute_distance(robot, eta, q, a, b)
            # The samples sit within half a spacing of the true closest points: the brute force
            # overestimates by at most that, and never underestimates.
            spacing = max(np.linalg.norm(np.asarray(s.b) - np.asarray(s.a)) if s.type == "capsule" else 0.0 for s in (a, b)) / 399
            assert m <= ref + 1e-9 and ref - m <= spacing, (a.name, b.name, m, ref)
            worst = max(worst, abs(ref - m))
    assert worst < 5e-3


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_velocity_limits_are_the_urdfs(name):
    robot = load(name)
    root = ET.parse(robot.urdf_path).getroot()
    urdf = {j.get("name"): float(j.find("limit").get("velocity")) for j in root.findall("joint")
            if j.find("limit") is not None and j.find("limit").get("velocity")}
    assert robot.velocity_limits().tolist() == [urdf.get(n, math.inf) or math.inf for n in robot.joint_names]
    floating = kinstack.Robot.from_urdf(robot.urdf_path, ROBOTS[name][1], base="planar")
    assert floating.velocity_limits()[:3].tolist() == [math.inf] * 3


def test_task_priority_takes_the_urdfs_velocity_limits_by_name_and_refuses_them_without_a_urdf(tmp_path):
    """``TaskPriority(..., max_velocity="urdf")`` bounds the command by each joint's ``<limit
    velocity>`` as the vector would (the bound reached: the command was scaled); a DH robot has
    none, another string is not a bound, and a negative URDF velocity names its joint."""
    robot = load("panda")
    limits = robot.velocity_limits()
    assert np.isfinite(limits).all() and len(set(limits.tolist())) > 1

    def stack():
        return [kinstack.tasks.Posture(np.full(robot.n_joints, 2.5), gain=50.0)]

    q = np.zeros(robot.n_joints)
    by_name = kinstack.TaskPriority(robot, stack(), max_velocity="urdf").update(np.zeros(6), q)
    by_vector = kinstack.TaskPriority(robot, stack(), max_velocity=limits).update(np.zeros(6), q)
    np.testing.assert_array_equal(by_name, by_vector)
    assert np.abs(by_name).max() > 0 and np.isclose(np.abs(by_name / limits).max(), 1.0, rtol=1e-12)
    dh = kinstack.Robot.from_dh(np.array([[0.0, 0.0, 1.0, 0.0]]))
    with pytest.raises(kinstack.InvalidArgumentError, match="not loaded from a URDF"):
        kinstack.TaskPriority(dh, [kinstack.tasks.Posture(np.zeros(1))], max_velocity="urdf")
    with pytest.raises(kinstack.InvalidArgumentError, match='None or "urdf", received "fast"'):
        kinstack.TaskPriority(robot, stack(), max_velocity="fast")
    with open(robot.urdf_path) as f:
        text = f.read()
    bad = tmp_path / "negative.urdf"
    bad.write_text(text.replace('velocity="2.175"', 'velocity="-2.175"', 1))
    assert bad.read_text() != text
    with pytest.raises(kinstack.ModelError, match="joint 'panda_joint1' has a velocity limit of -2.175"):
        kinstack.Robot.from_urdf(bad, ROBOTS["panda"][1])


def test_a_scenario_names_the_urdfs_bodies_self_collision_and_velocity_limits(tmp_path, capsys):
    urdf = example_robot_urdf(ROBOTS["panda"][0])
    srdf = urdf.parents[1] / "srdf" / "panda.srdf"
    text = f'''robot = {{ urdf = "{urdf}", tip = "panda_link8" }}
bodies = "collision"
[collision]
srdf = "{srdf}"
[initial]
q = [0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8]
[controller]
max_velocity = "urdf"
saturation = "priority"
[[obstacles]]
name = "shelf"
shape = "sphere"
center = [0.45, 0.0, 0.35]
radius = 0.08
[[tasks]]
type = "clearance"
bodies = "all"
obstacles = "self"
activation = 0.01
deactivation = 0.03
[[tasks]]
type = "clearance"
bodies = "all"
obstacles = ["shelf"]
activation = 0.04
deactivation = 0.08
[[tasks]]
type = "position"
[[goals]]
offset = [0.15, 0.1, -0.1]
[simulation]
duration = 1.0
'''
    sc = S.loads(text, source="<panda>")
    notes = capsys.readouterr().err
    assert "is bounded by a capsule" in notes  # the meshes said, once each
    clearances = [t for t in sc.tasks if isinstance(t, kinstack.tasks.Clearance)]
    assert len(clearances) > 20
    log, summary = run_scenario(sc, plots=False)
    assert np.isfinite(log.zeta).all()
    assert (np.abs(log.zeta) <= sc.robot.velocity_limits() * (1 + 1e-9)).all()  # each joint within its URDF limit
    assert (np.abs(log.zeta).max(axis=0) > 0.5 * sc.robot.velocity_limits()).any()  # and some limit was reached
    assert all(v["min_margin"] is None or v["min_margin"] > -1e-3 for v in summary["set_tasks"].values())


def test_one_package_resolver_for_collision_viewer_and_mujoco(tmp_path):
    """Issue 35 item 4: package:// was resolved twice, in different orders (collision and the
    viewer), so a mesh could resolve for one and not the other. One resolver, one order: the
    caller's package folders, then the URDF's folder and its parents; under each, pkg/rel,
    share/pkg/rel, rel."""
    import inspect

    from kinstack import viewer
    from kinstack.mujoco import model as mj_model

    urdf = tmp_path / "ws" / "src" / "robot_description" / "urdf" / "robot.urdf"
    urdf.parent.mkdir(parents=True)
    urdf.write_text("<robot name='r'/>")
    layouts = {
        "beside": tmp_path / "ws" / "src" / "robot_description" / "meshes" / "a.stl",  # an ancestor holds pkg/
        "install": tmp_path / "prefix" / "share" / "robot_description" / "meshes" / "b.stl",
        "package_root": tmp_path / "pkgroot" / "meshes" / "c.stl",
    }
    for f in layouts.values():
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_bytes(b"solid x\nendsolid x\n")
    dirs = (tmp_path / "prefix", tmp_path / "pkgroot")
    assert package_file("package://robot_description/meshes/a.stl", urdf) == layouts["beside"]
    assert package_file("package://robot_description/meshes/b.stl", urdf, dirs) == layouts["install"]
    assert package_file("package://robot_description/meshes/c.stl", urdf, dirs) == layouts["package_root"]
    assert package_file("package://robot_description/meshes/b.stl", urdf) is None  # not without its folder
    assert package_file(f"file://{layouts['install']}", urdf) == layouts["install"]
    assert package_file("../meshes/a.stl", urdf) == urdf.parent / "../meshes/a.stl"
    assert package_file("missing.stl", urdf) is None
    # The caller's folders win over the URDF's ancestors: a copy in the install prefix is found first.
    shadow = tmp_path / "prefix" / "robot_description" / "meshes" / "a.stl"
    shadow.parent.mkdir(parents=True)
    shadow.write_bytes(b"solid y\nendsolid y\n")
    assert package_file("package://robot_description/meshes/a.stl", urdf, dirs) == shadow
    # ... and it is the one the three consumers call (no resolver of their own left).
    for module in (C, viewer, mj_model):
        source = inspect.getsource(module)
        assert "package_file(" in source and "def _resolve" not in source, module.__name__
