"""Whole-body and UVMS tasks: every task's Jacobian against finite differences of its own sigma
(dsigma/dt = J zeta along random directions), exact closest points against brute force, bad
inputs, and the tasks at work in a closed loop."""

from __future__ import annotations

import math

import numpy as np
import pytest

import kinstack
from conftest import URDF_ROBOTS, load, random_state, rate
from kinstack import tasks as T

H = 1e-6


def bind(robot, task):
    """A controller that binds `task` (its kinematics computes the task's frames)."""
    return kinstack.TaskPriority(robot, [task])


def sigma_at(robot, ctrl, task, eta, q):
    ctrl.update(eta, q)
    return task.value


def check_jacobian(robot, task, eta, q, rng, trials=4, rtol=2e-5, atol=2e-7):
    """Central differences of task.value along zeta (conftest.rate) against J @ zeta."""
    ctrl = bind(robot, task)
    for _ in range(trials):
        zeta = rng.normal(size=robot.dof)
        ctrl.update(eta, q)
        predicted = float(task.jacobian[0] @ zeta)
        fd = float(rate(robot, lambda e, qq: sigma_at(robot, ctrl, task, e, qq), eta, q, zeta, H)[0])
        assert fd == pytest.approx(predicted, rel=rtol, abs=atol), f"{task.name}: fd {fd} vs J zeta {predicted}"


@pytest.fixture
def rov():
    return kinstack.load_robot("bluerov2_alpha")


def bent_state(robot, rng):
    eta, q = random_state(robot, rng)
    q[1:3] = rng.uniform(0.4, 1.2, 2) * rng.choice([-1, 1], 2)  # away from the stretched-out singularity
    return eta, q


# --- Jacobians against finite differences --------------------------------------------------
@pytest.mark.parametrize("name", sorted(URDF_ROBOTS))
def test_frame_jacobians_against_finite_differences(name, rng):
    rov = load(name, "floating")
    for _ in range(3):
        eta, q = random_state(rov, rng)
        zeta = rng.normal(size=rov.dof)
        for f in rov.frame_names:
            point = rng.uniform(-0.2, 0.2, 3)

            def frame_point(e, qq, f=f, point=point):  # the point's position and the frame's rotation
                T_frame = rov.frame_pose(e, qq, f)
                return T_frame[:3, :3] @ point + T_frame[:3, 3], T_frame[:3, :3]

            J = rov.frame_jacobian(eta, q, f, point=point)
            np.testing.assert_allclose(J @ zeta, rate(rov, frame_point, eta, q, zeta, H), rtol=1e-5, atol=1e-6, err_msg=f)


def test_clearance_jacobians(rov, rng):
    hull = kinstack.Capsule(0.13, (-0.1, 0.16, 0), (0.1, 0.16, 0), frame="bluerov2", name="hull")
    forearm = kinstack.Capsule(0.02, (0, 0, 0), (0.1628, 0, 0), frame="alpha_link3", name="forearm")
    jaws = kinstack.Sphere(0.03, frame="jaws", point=(0.01, 0, 0), name="jaws")
    world = [kinstack.Sphere(0.3, point=(1.5, 0.4, 2.5)), kinstack.Capsule(0.1, (1, -1, 3), (2, 1, 3.2)),
             kinstack.Plane((0.2, 0.1, -1), -4.0)]
    for _ in range(3):
        eta, q = bent_state(rov, rng)
        for body in (hull, forearm, jaws):
            for obstacle in world:
                check_jacobian(rov, T.Clearance(body, obstacle, 0.1, 0.2), eta, q, rng, trials=2)
        check_jacobian(rov, T.Clearance(jaws, hull, 0.1, 0.2), eta, q, rng)  # self-collision: both move
        check_jacobian(rov, T.Clearance(forearm, hull, 0.1, 0.2), eta, q, rng)


def test_uvms_task_jacobians(rov, rng):
    seabed = kinstack.Plane((0.1, -0.05, -1.0), -6.0)
    for _ in range(4):
        eta, q = bent_state(rov, rng)
        target = eta[:3] + rng.uniform(-1, 1, 3) + np.array([0.5, 0, 1.0])
        for task in [
            T.Altitude(0.5, 1.0, 1.5, seabed=seabed),
            T.Altitude(0.5, 1.0, 1.5, body="alpha_link2", point=(0.05, 0.01, 0.02), seabed=seabed),
            T.HorizontalAttitude(0.3, 0.2, 0.1),
            T.ToolAxisTilt(0.5, 0.4, 0.3, axis=(1, 0, 0), direction=(0, 0, 1)),
            T.Manipulability(1e-4, 2e-4, 3e-4),
            T.Manipulability(1e-6, 2e-6, 3e-6, rows="full") if rov.n_joints >= 6 else None,
            T.FieldOfView("camera", (0, 0, 1), target, 0.6, 0.5, 0.4),
            T.FieldOfView("jaws", (1, 0, 0), target, 0.6, 0.5, 0.4),
            T.Reach(target, 0.6, 0.5, 0.4),
        ]:
            if task is not None:
                check_jacobian(rov, task, eta, q, rng)


def test_manipulability_gradient_on_a_seven_joint_arm_and_near_singular_poses(rng):
    arm7 = load("arm7", "planar")
    for _ in range(4):
        eta, q = random_state(arm7, rng)
        check_jacobian(arm7, T.Manipulability(1e-4, 2e-4, 3e-4), eta, q, rng)
        check_jacobian(arm7, T.Manipulability(1e-6, 2e-6, 3e-6, rows="full"), eta, q, rng)
    # Close to the stretched-out singularity of the ROV's arm: mu small, gradient still exact.
    rov = kinstack.load_robot("bluerov2_alpha")
    eta, q = np.zeros(6), np.array([0.3, 0.02, 0.03, 0.1])
    task = T.Manipulability(1e-6, 2e-6, 3e-6)
    check_jacobian(rov, task, eta, q, rng, atol=1e-8)
    assert 0 < task.value < 1e-3


def test_manipulability_value_is_sqrt_det(rng):
    """The value (the SVD's product of singular values, in update) and the margin measured at the
    simulator's plant steps (the Gram determinant, in margins) both equal sqrt(det(J_a J_a^T))
    written out here with numpy, for the position rows and for the full Jacobian."""
    for name, rows, sl in (("bluerov2_alpha", "position", slice(0, 3)), ("arm7", "full", slice(0, 6))):
        robot = kinstack.load_robot(name)
        task = T.Manipulability(1e-6, 2e-6, 3e-6, rows=rows)
        ctrl = bind(robot, task)
        for _ in range(5):
            eta, q = bent_state(robot, rng)
            ctrl.update(eta, q)
            Ja = robot.jacobian(eta, q)[sl, robot.n_base:]
            mu = math.sqrt(np.linalg.det(Ja @ Ja.T))
            assert task.value == pytest.approx(mu, rel=1e-10)
            assert ctrl.margins(eta, q)[0] == pytest.approx(mu - 1e-6, rel=1e-9)
            assert np.all(task.jacobian[0, : robot.n_base] == 0)


def test_axis_alignment_error_and_jacobian(rov, rng):
    task = T.AxisAlignment((1, 0, 0), (0, 0, 1), gain=1.0)
    ctrl = bind(rov, task)
    for _ in range(4):
        eta, q = bent_state(rov, rng)
        ctrl.update(eta, q)
        c = rov.ee_pose(eta, q)[:3, 0]
        angle = math.atan2(np.linalg.norm(np.cross(c, [0, 0, 1])), c[2])
        assert task.angle == pytest.approx(angle, abs=1e-12)
        assert np.linalg.norm(task.error) == pytest.approx(angle, abs=1e-12)
        # J rows are angular velocity components normal to the axis: J zeta = [u1; u2] . w
        Jw = rov.jacobian(eta, q)[3:]
        zeta = rng.normal(size=rov.dof)
        w = Jw @ zeta
        assert np.linalg.norm(task.jacobian @ zeta) == pytest.approx(np.linalg.norm(w - (w @ c) * c), rel=1e-10)


# --- geometry ------------------------------------------------------------------------------
def brute_segment_distance(a0, a1, b0, b1, n=801):
    s = np.linspace(0, 1, n)[:, None]
    A = a0 + s * (a1 - a0)
    B = b0 + s * (b1 - b0)
    d = np.linalg.norm(A[:, None, :] - B[None, :, :], axis=2)
    return d.min()


def world_clearance(body, obstacle):
    """The distance of a shape on the root link of a robot at the world origin."""
    robot = kinstack.load_robot("bluerov2_alpha")
    task = T.Clearance(body, obstacle, 0.1, 0.2)
    bind(robot, task).update(np.zeros(6), np.full(robot.n_joints, 0.5))
    return task


def test_closest_points_are_exact(rng):
    for _ in range(30):
        a0, a1, b0, b1 = rng.uniform(-1, 1, (4, 3))
        ra, rb = rng.uniform(0, 0.2, 2)
        t = world_clearance(kinstack.Capsule(ra, a0, a1, frame=0), kinstack.Capsule(rb, b0, b1))
        brute = brute_segment_distance(a0, a1, b0, b1)
        # exact: never above a sampled pair, within the sampling step (800 steps per segment) of it
        step = max(np.linalg.norm(a1 - a0), np.linalg.norm(b1 - b0)) / 800
        assert t.distance <= brute - ra - rb + 1e-12 and t.distance == pytest.approx(brute - ra - rb, abs=step)
        pa, pb = t.witness_points
        assert np.linalg.norm(pa - pb) == pytest.approx(abs(t.distance), abs=1e-9)
        assert np.linalg.norm(t.normal) == pytest.approx(1.0)
        # sphere against capsule, capsule against plane
        c = rng.uniform(-1, 1, 3)
        t = world_clearance(kinstack.Sphere(ra, frame=0, point=c), kinstack.Capsule(rb, b0, b1))
        assert t.distance == pytest.approx(brute_segment_distance(c, c, b0, b1) - ra - rb, abs=step)
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        t = world_clearance(kinstack.Capsule(ra, a0, a1, frame=0), kinstack.Plane(n, 0.1))
        assert t.distance == pytest.approx(min(n @ a0, n @ a1) - 0.1 - ra, abs=1e-12)


def test_degenerate_pairs_are_well_defined():
    # Parallel capsules: the middle of the overlap; capsule parallel to a plane: its middle.
    t = world_clearance(kinstack.Capsule(0.1, (0, 0, 0), (1, 0, 0), frame=0), kinstack.Capsule(0.1, (0.5, 1, 0), (2, 1, 0)))
    assert t.distance == pytest.approx(0.8)
    np.testing.assert_allclose(t.witness_points[0], [0.75, 0.1, 0], atol=1e-12)
    t = world_clearance(kinstack.Capsule(0.1, (0, 0, 1), (1, 0, 1), frame=0), kinstack.Plane((0, 0, 1), 0.0))
    np.testing.assert_allclose(t.witness_points[0], [0.5, 0, 0.9], atol=1e-12)
    assert t.distance == pytest.approx(0.9)
    # Touching cores (a sphere centred on a segment): a unit normal, finite J, no warning.
    t = world_clearance(kinstack.Sphere(0.1, frame=0, point=(0.5, 0, 0)), kinstack.Capsule(0.1, (0, 0, 0), (1, 0, 0)))
    assert t.distance == pytest.approx(-0.2) and np.linalg.norm(t.normal) == pytest.approx(1.0)
    assert np.isfinite(t.jacobian).all()


# --- bad inputs ----------------------------------------------------------------------------
@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: kinstack.Sphere(-0.1), "radius must be finite"),
        (lambda: kinstack.Sphere(math.nan), "radius must be finite"),
        (lambda: kinstack.Sphere(0.1, point=(0, math.inf, 0)), "entry 1 is inf"),
        (lambda: kinstack.Sphere(0.1, point=(0, 0)), r"expected shape \(3,\), received \(2,\)"),
        (lambda: kinstack.Sphere(0.1, frame=3.5), "a frame is a link name"),
        (lambda: kinstack.Capsule(0.1, (0, 0, 0), (1e9, 0, 0)), "beyond 1e6 m"),
        (lambda: kinstack.Plane((0, 0, 0), 1.0), "normal must be a non-zero vector"),
        (lambda: kinstack.Plane((0, 0, 1), math.nan), "offset must be finite"),
        (lambda: T.Clearance(kinstack.Sphere(0.1), kinstack.Sphere(0.2), 0.1, 0.2), "body must be a Sphere or Capsule carried"),
        (lambda: T.Clearance(kinstack.Plane((0, 0, 1), 0), kinstack.Sphere(0.2), 0.1, 0.2), "is a plane"),
        (lambda: T.Clearance(kinstack.Sphere(0.1, frame=0), None, 0.1, 0.2), "received None"),
        (lambda: T.Clearance(kinstack.Sphere(0.1, frame=0), kinstack.Sphere(0.1), 0.2, 0.1), "limit < activation < deactivation"),
        (lambda: T.Clearance(kinstack.Sphere(0.1, frame=0), kinstack.Sphere(0.1), 0.0, 0.1), "limit < activation"),
        (lambda: T.Altitude(1.0, 0.5, 2.0), "limit < activation < deactivation"),
        (lambda: T.Altitude(0.5, 1.0, 2.0, rate=0), "rate must be finite and > 0"),
        (lambda: T.HorizontalAttitude(0.2, 0.3, 0.1), "deactivation < activation < limit"),
        (lambda: T.ToolAxisTilt(4.0, 3.5, 3.2), r"angles lie in \[0, pi\]"),
        (lambda: T.ToolAxisTilt(0.5, 0.4, 0.3, axis=(0, 0, 0)), "non-zero vector"),
        (lambda: T.Manipulability(1e-3, 1e-3, 2e-3), "limit < activation"),
        (lambda: T.Manipulability(1e-3, 2e-3, 3e-3, rows="angular"), 'rows must be "position" or "full"'),
        (lambda: T.FieldOfView("camera", (0, 0, 1), (1, 0, math.nan), 0.5, 0.4, 0.3), "entry 2 is nan"),
        (lambda: T.Reach((1, 0, 0), 0.5, 0.6, 0.3), "deactivation < activation < limit"),
        (lambda: T.AxisAlignment((0, 0, 0), (0, 0, 1)), "non-zero vector"),
        (lambda: T.Position((0, 0, 0), frame=[1]), "a frame is a link name"),
    ],
)
def test_bad_inputs_are_named(make, match):
    with pytest.raises(kinstack.InvalidArgumentError, match=match):
        make()


def test_bad_bindings_are_named(rov):
    girona = kinstack.load_robot("girona500_arm")
    with pytest.raises(kinstack.InvalidArgumentError, match=r"roll and pitch are controlled; the robot's base axes are \(yaw, x, y, z\)"):
        bind(girona, T.HorizontalAttitude(0.3, 0.2, 0.1))
    with pytest.raises(kinstack.InvalidArgumentError, match="unknown frame 'elbow'; the chain's link frames are: 'bluerov2'"):
        bind(rov, T.Position((0, 0, 0), frame="elbow"))
    with pytest.raises(kinstack.InvalidArgumentError, match="frame index 99 is out of range"):
        bind(rov, T.Orientation(np.eye(3), frame=99))
    with pytest.raises(kinstack.InvalidArgumentError, match=r"rows=\"full\" needs at least 6 arm joints.*the arm has 4"):
        bind(rov, T.Manipulability(1e-3, 2e-3, 3e-3, rows="full"))
    with pytest.raises(kinstack.InvalidArgumentError, match="same rigid part"):
        bind(rov, T.Clearance(kinstack.Sphere(0.1, frame="camera"), kinstack.Sphere(0.1, frame="bluerov2"), 0.1, 0.2))
    fixed = load("arm7")
    with pytest.raises(kinstack.InvalidArgumentError, match="reach needs a base that moves horizontally"):
        bind(fixed, T.Reach((1, 0, 0), 0.5, 0.4, 0.3))
    with pytest.raises(kinstack.InvalidArgumentError, match="unknown frame"):
        rov.frame_pose(np.zeros(6), np.zeros(4), "nowhere")
    with pytest.raises(kinstack.ShapeError, match=r"q: expected shape \(4,\)"):
        rov.frame_jacobian(np.zeros(6), np.zeros(3), "camera")


# --- frame tasks and behaviour -------------------------------------------------------------
def test_position_task_on_any_frame_and_point_converges(rov):
    """A Position task on the camera link (not the tip) drives that link's point to its target."""
    point = np.array([0.05, 0.0, 0.0])
    eta, q = np.array([0, 0, 3.0, 0, 0, 0]), np.array([0.0, 0.6, 0.8, 0.0])
    T0 = rov.frame_pose(eta, q, "alpha_link3")
    target = T0[:3, :3] @ point + T0[:3, 3] + np.array([0.2, -0.1, 0.15])
    task = T.Position(target, gain=2.0, frame="alpha_link3", point=point)
    assert task.name == "position[alpha_link3]" and task.frame == "alpha_link3"
    ctrl = kinstack.TaskPriority(rov, [task])
    for _ in range(400):
        eta, q = rov.integrate(eta, q, ctrl.update(eta, q), 0.01)
    Tn = rov.frame_pose(eta, q, "alpha_link3")
    np.testing.assert_allclose(Tn[:3, :3] @ point + Tn[:3, 3], target, atol=1e-4)
    # Pose and Orientation on the vehicle body itself
    goal = np.eye(4)
    goal[:3, :3] = kinstack.geometry.rotation_rpy(0.1, -0.1, 0.5)
    goal[:3, 3] = [1.0, 0.5, 2.0]
    pose = T.Pose(goal, gain=2.0, frame="bluerov2")
    ctrl = kinstack.TaskPriority(rov, [pose, T.Posture(q, 1.0)])
    for _ in range(500):
        eta, q = rov.integrate(eta, q, ctrl.update(eta, q), 0.01)
    np.testing.assert_allclose(rov.frame_pose(eta, q, 0), goal, atol=1e-4)


def test_clearance_keeps_the_elbow_out_of_a_rock_and_was_active():
    """A rock the straight-line motion of the forearm would cut: the clearance task holds d >= 0
    at every step, and it was active (the property is not vacuous)."""
    rov = kinstack.load_robot("bluerov2_alpha")
    eta, q = np.array([0, 0, 3.0, 0, 0, 0]), np.array([0.0, 0.9, 0.9, 0.0])
    forearm = kinstack.Capsule(0.025, (0, 0, 0), (0.1628, 0, 0), frame="alpha_link3", name="forearm")
    rock = kinstack.Sphere(0.05, point=(0.26, 0.0, 3.14), name="rock")  # on the forearm's free path
    clear = T.Clearance(forearm, rock, 0.03, 0.06, rate=0.2)
    goal = T.Position(rov.ee_pose(eta, q)[:3, 3] + np.array([0.0, 0.0, 0.25]), gain=1.0)
    hold = np.eye(4)
    hold[:3, 3] = eta[:3]
    ctrl = kinstack.TaskPriority(rov, [clear, goal, T.Pose(hold, 1.0, frame="bluerov2")], max_velocity=0.5)
    dmin, active = math.inf, 0
    for _ in range(600):
        zeta = ctrl.update(eta, q)
        active += clear.activation > 0
        dmin = min(dmin, clear.distance)
        eta, q = rov.integrate(eta, q, zeta, 0.01)
    assert active > 0 and dmin > -1e-3
    # the same motion without the task goes through the rock
    eta, q = np.array([0, 0, 3.0, 0, 0, 0]), np.array([0.0, 0.9, 0.9, 0.0])
    probe = T.Clearance(forearm, rock, 0.03, 0.06)
    free = kinstack.TaskPriority(rov, [T.Position(goal.target, gain=1.0), T.Pose(hold, 1.0, frame="bluerov2")],
                                 max_velocity=0.5)
    watch = kinstack.TaskPriority(rov, [probe])
    worst = math.inf
    for _ in range(600):
        zeta = free.update(eta, q)
        watch.update(eta, q)
        worst = min(worst, probe.distance)
        eta, q = rov.integrate(eta, q, zeta, 0.01)
    assert worst < -0.04


def test_altitude_follows_the_measured_seabed():
    rov = kinstack.load_robot("bluerov2_alpha")
    seabed = kinstack.Plane((0, 0, -1), -10.0)  # NED: seabed at z = 10 m, free side above it
    alt = T.Altitude(1.0, 1.3, 1.6, rate=0.3, seabed=seabed)
    ctrl = bind(rov, alt)
    eta, q = np.array([0, 0, 9.0, 0, 0, 0]), np.zeros(4)
    ctrl.update(eta, q)
    assert alt.value == pytest.approx(1.0) and alt.activation == 1
    alt.set_measured_altitude(2.5)  # the altimeter sees a deeper seabed
    ctrl.update(eta, q)
    assert alt.value == pytest.approx(2.5) and seabed.offset == pytest.approx(-11.5) and alt.activation == 0
    zeta = kinstack.TaskPriority(rov, [T.Altitude(1.0, 1.3, 1.6, rate=0.3, seabed=kinstack.Plane((0, 0, -1), -10.0))]).update(eta, q)
    assert rov.jacobian(eta, q)[2] @ zeta == pytest.approx(-0.3)  # rises (z decreases) at the rate


def test_clearances_builds_the_pairs(rov):
    hull = kinstack.Capsule(0.13, (-0.1, 0, 0), (0.1, 0, 0), frame="bluerov2", name="hull")
    cam = kinstack.Sphere(0.03, frame="camera", name="cam")
    jaws = kinstack.Sphere(0.03, frame="jaws", name="jaws")
    rock, wall = kinstack.Sphere(0.3, point=(2, 0, 3), name="rock"), kinstack.Plane((1, 0, 0), -1.0, name="wall")
    made = T.clearances(rov, [hull, jaws], [rock, wall, cam], 0.1, 0.2)
    names = [t.name for t in made]
    assert names == ["clearance[hull|rock]", "clearance[hull|wall]", "clearance[jaws|rock]", "clearance[jaws|wall]",
                     "clearance[jaws|cam]"]  # hull-cam left out: the same rigid part
    kinstack.TaskPriority(rov, made)
    with pytest.raises(kinstack.InvalidArgumentError, match="must be kinstack shapes"):
        T.clearances(rov, [hull], [1.0], 0.1, 0.2)


def test_continuous_mode_ramps_across_the_band():
    """With switching="continuous" a one-row set task's activation is the smooth ramp: 1 at the
    activation threshold, 0 at the deactivation threshold, in between inside the band."""
    rov = kinstack.load_robot("bluerov2_alpha")
    seabed = kinstack.Plane((0, 0, -1), -10.0)
    alt = T.Altitude(1.0, 1.2, 1.6, seabed=seabed)
    ctrl = kinstack.TaskPriority(rov, [alt], switching="continuous")
    seen = []
    for h in (2.0, 1.6, 1.5, 1.4, 1.3, 1.2, 1.1):
        ctrl.update(np.array([0, 0, 10.0 - h, 0, 0, 0]), np.zeros(4))
        seen.append(alt.activation)
    assert seen[0] == 0 and seen[1] == pytest.approx(0, abs=1e-12) and seen[-1] == 1 and seen[-2] == pytest.approx(1)
    assert all(0 < a < 1 for a in seen[2:5]) and seen[2] < seen[3] < seen[4]
    tilt = T.ToolAxisTilt(0.5, 0.4, 0.3, axis=(0, 0, 1), direction=(0, 0, 1), frame="bluerov2")
    ctrl = kinstack.TaskPriority(rov, [tilt], switching="continuous")
    ctrl.update(np.array([0, 0, 5.0, 0.35, 0, 0]), np.zeros(4))
    assert tilt.value == pytest.approx(0.35) and tilt.activation == pytest.approx(0.5)


def test_every_whole_body_scenario_key_loads():
    """Each whole-body task type of the scenario files builds the task it names."""
    from kinstack import scenario as S

    text = """
robot = "bluerov2_alpha"
[base]
model = "thrusters"
layout = "bluerov2_alpha"
axes = ["yaw", "pitch", "roll", "x", "y", "z"]
[initial]
eta = [0.0, 0.0, 3.0, 0.0, 0.0, 0.0]
q = [0.0, 0.8, -0.9, 0.0]
[[bodies]]
name = "jaws"
link = "jaws"
shape = "sphere"
radius = 0.03
[[obstacles]]
name = "rock"
shape = "capsule"
radius = 0.1
a = [2.0, -1.0, 4.0]
b = [2.0, 1.0, 4.0]
[[tasks]]
type = "clearance"
bodies = "all"
obstacles = "all"
activation = 0.05
deactivation = 0.1
[[tasks]]
type = "tool_axis_tilt"
frame = "jaws"
axis = [1.0, 0.0, 0.0]
direction = [0.0, 0.0, 1.0]
max_angle = 1.5
activation = 1.4
deactivation = 1.3
[[tasks]]
type = "reach"
target = [1.0, 0.0, 4.0]
max_distance = 2.0
activation = 1.8
deactivation = 1.6
[[tasks]]
type = "axis_alignment"
axis = [1.0, 0.0, 0.0]
direction = [0.0, 0.0, 1.0]
gain = 0.5
[[tasks]]
type = "orientation"
frame = "bluerov2"
target_rpy = [0.0, 0.0, 0.0]
[[tasks]]
type = "position"
frame = "alpha_link3"
point = [0.05, 0.0, 0.0]
target = [0.5, 0.0, 3.3]
[simulation]
duration = 0.5
"""
    sc = S.loads(text)
    kinds = [type(t).__name__ for t in sc.tasks]
    assert kinds == ["Clearance", "ToolAxisTilt", "Reach", "AxisAlignment", "Orientation", "Position"]
    assert sc.tasks[-1].frame == "alpha_link3" and sc.tasks[4].name == "orientation[bluerov2]"
    from kinstack import runner

    log, summary = runner.run(sc)
    assert np.isfinite(log.zeta).all() and summary["min_clearance"]["clearance[jaws|rock]"] > 0
    with pytest.raises(S.ScenarioError, match=r"tasks\[5\].target: a position task on a frame other than the tip needs a target"):
        S.loads(text.replace("target = [0.5, 0.0, 3.3]\n", ""))
