"""Robot model: pose and Jacobian against finite differences, DH against URDF."""

from __future__ import annotations

import math

import numpy as np
import pytest

import kinstack
from conftest import (
    BASE_PRESETS,
    URDF_DIR,
    URDF_ROBOTS,
    finite_difference_jacobian,
    load,
    load_generator,
    random_state,
)


@pytest.mark.parametrize("name", sorted(URDF_ROBOTS))
@pytest.mark.parametrize("base", BASE_PRESETS)
def test_jacobian_matches_finite_differences(name, base, rng):
    robot = load(name, base)
    for _ in range(10):
        eta, q = random_state(robot, rng)
        J = robot.jacobian(eta, q)
        assert J.shape == (6, robot.dof)
        np.testing.assert_allclose(J, finite_difference_jacobian(robot, eta, q), atol=1e-7)


@pytest.mark.parametrize("axes", [("pitch",), ("roll", "z"), ("yaw", "pitch", "roll"), ("pitch", "roll", "x", "y")])
def test_custom_base_axes_match_finite_differences(axes, rng):
    robot = load("girona500_arm", base=axes)
    assert robot.base_axes == axes
    assert robot.n_base == len(axes) and robot.dof == len(axes) + 4
    for _ in range(5):
        eta, q = random_state(robot, rng)
        np.testing.assert_allclose(robot.jacobian(eta, q), finite_difference_jacobian(robot, eta, q), atol=1e-7)


def test_uncontrolled_roll_and_pitch_still_enter_the_pose():
    robot = load("girona500_arm", "girona500")
    q = np.array([0.2, 0.3, 0.1, 0.0])
    level = robot.ee_pose(np.zeros(6), q)
    tilted = robot.ee_pose(np.array([0, 0, 0, 0.3, -0.2, 0]), q)
    assert np.linalg.norm(level[:3, 3] - tilted[:3, 3]) > 0.05
    # ...and the base position moves the pose but has no column of its own.
    moved = robot.ee_pose(np.array([1.0, -2.0, 3.0, 0, 0, 0]), q)
    np.testing.assert_allclose(moved[:3, 3] - level[:3, 3], [1.0, -2.0, 3.0], atol=1e-12)
    np.testing.assert_allclose(robot.jacobian(np.array([1.0, -2.0, 3.0, 0, 0, 0]), q), robot.jacobian(np.zeros(6), q), atol=1e-12)


def test_body_frame_velocity_columns_follow_the_attitude():
    robot = load("girona500_arm", "floating")
    eta = np.array([0, 0, 0, 0.0, 0.0, math.pi / 2])
    J = robot.jacobian(eta, np.zeros(4))
    x_col = robot.base_axes.index("x")
    # With yaw = 90 deg, the body x axis points along world y.
    np.testing.assert_allclose(J[:, x_col], [0, 1, 0, 0, 0, 0], atol=1e-12)


def test_pose_composes_base_mount_and_arm():
    gen = load_generator()
    robot = load("girona500_arm")
    eta = np.array([1.0, 2.0, -3.0, 0.1, 0.2, 0.3])
    q = np.array([0.3, -0.4, 0.5, 0.6])
    T = np.eye(4)
    T[:3, :3] = gen.rot_rpy(*eta[3:])
    T[:3, 3] = eta[:3]
    T = T @ gen.GIRONA500_ARM_MOUNT
    for (d, theta, a, alpha), qi in zip(gen.GIRONA500_ARM_DH, q):
        T = T @ gen.transform(gen.rot_z(theta + qi), (0, 0, d)) @ gen.transform(gen.rot_x(alpha), (a, 0, 0))
    np.testing.assert_allclose(robot.ee_pose(eta, q), T, atol=1e-10)


def test_girona500_arm_from_dh_equals_urdf(rng):
    gen = load_generator()
    limits = np.array([lim if lim is not None else (-np.inf, np.inf) for lim in gen.GIRONA500_ARM_LIMITS])
    dh = np.array(gen.GIRONA500_ARM_DH)
    from_dh = kinstack.Robot.from_dh(dh, base="girona500", mount=gen.GIRONA500_ARM_MOUNT, limits=limits)
    from_urdf = load("girona500_arm", "girona500")
    np.testing.assert_array_equal(from_dh.joint_limits, from_urdf.joint_limits)
    for _ in range(20):
        eta, q = random_state(from_urdf, rng)
        np.testing.assert_allclose(from_dh.ee_pose(eta, q), from_urdf.ee_pose(eta, q), atol=1e-10)
        np.testing.assert_allclose(from_dh.jacobian(eta, q), from_urdf.jacobian(eta, q), atol=1e-10)


def test_random_dh_chain_equals_its_urdf(tmp_path, rng):
    gen = load_generator()
    for trial in range(5):
        n = int(rng.integers(2, 9))
        dh = np.column_stack(
            [rng.uniform(-0.5, 0.5, n), rng.uniform(-math.pi, math.pi, n), rng.uniform(-0.5, 0.5, n), rng.uniform(-math.pi, math.pi, n)]
        )
        mount = gen.transform(gen.rot_rpy(*rng.uniform(-1, 1, 3)), rng.uniform(-1, 1, 3))
        u = gen.Urdf(f"random{trial}", "random DH chain")
        u.link("body")
        gen.dh_arm(u, "body", mount, dh, [(-2.0, 2.0)] * n, "", "ee")
        path = tmp_path / f"random{trial}.urdf"
        path.write_text(u.text())
        a = kinstack.Robot.from_urdf(str(path), "ee", base="floating")
        b = kinstack.Robot.from_dh(dh, base="floating", mount=mount, limits=np.tile([-2.0, 2.0], (n, 1)))
        for _ in range(5):
            eta, q = random_state(a, rng)
            np.testing.assert_allclose(a.ee_pose(eta, q), b.ee_pose(eta, q), atol=1e-9)
            np.testing.assert_allclose(a.jacobian(eta, q), b.jacobian(eta, q), atol=1e-9)
            np.testing.assert_allclose(b.jacobian(eta, q), finite_difference_jacobian(b, eta, q), atol=1e-7)


def test_reversed_chain_is_the_inverse(rng):
    forward = kinstack.Robot.from_urdf(str(URDF_DIR / "arm7.urdf"), "tcp")
    backward = kinstack.Robot.from_urdf(str(URDF_DIR / "arm7.urdf"), "base", root="tcp")
    assert backward.joint_names == forward.joint_names[::-1]
    for _ in range(10):
        _, q = random_state(forward, rng)
        T = forward.ee_pose(np.zeros(6), q)
        np.testing.assert_allclose(backward.ee_pose(np.zeros(6), q[::-1]), np.linalg.inv(T), atol=1e-10)
        np.testing.assert_allclose(
            backward.jacobian(np.zeros(6), q[::-1]), finite_difference_jacobian(backward, np.zeros(6), q[::-1]), atol=1e-7
        )


def test_prismatic_and_fixed_joints(tmp_path, rng):
    urdf = tmp_path / "gantry.urdf"
    urdf.write_text(
        """<robot name="gantry">
  <link name="base"/><link name="carriage"/><link name="bracket"/><link name="arm"/><link name="tool"/>
  <joint name="slide" type="prismatic"><parent link="base"/><child link="carriage"/>
    <origin xyz="0.1 0.2 0.3" rpy="0.3 -0.2 0.1"/><axis xyz="1 1 0"/>
    <limit lower="-0.5" upper="0.5" effort="1" velocity="1"/></joint>
  <joint name="bolt" type="fixed"><parent link="carriage"/><child link="bracket"/>
    <origin xyz="0 0 0.1" rpy="1.0 0 0"/></joint>
  <joint name="turn" type="continuous"><parent link="bracket"/><child link="arm"/>
    <origin xyz="0.2 0 0" rpy="0 0.4 0"/><axis xyz="0 1 1"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="arm"/><child link="tool"/>
    <origin xyz="0.3 0.1 0" rpy="0 0 0.5"/></joint>
</robot>"""
    )
    robot = kinstack.Robot.from_urdf(str(urdf), "tool", base="unicycle")
    assert robot.joint_names == ["slide", "turn"]
    assert robot.joint_types == ["prismatic", "revolute"]
    np.testing.assert_array_equal(robot.joint_limits, [[-0.5, 0.5], [-np.inf, np.inf]])
    for _ in range(10):
        eta, q = random_state(robot, rng)
        np.testing.assert_allclose(robot.jacobian(eta, q), finite_difference_jacobian(robot, eta, q), atol=1e-7)
    # Moving the prismatic joint by s moves the tip by s along the (normalised) axis, in world axes.
    T0 = robot.ee_pose(np.zeros(6), np.array([0.0, 0.3]))
    T1 = robot.ee_pose(np.zeros(6), np.array([0.2, 0.3]))
    from conftest import rpy_matrix

    axis = rpy_matrix(0.3, -0.2, 0.1) @ np.array([1, 1, 0]) / math.sqrt(2)
    np.testing.assert_allclose(T1[:3, 3] - T0[:3, 3], 0.2 * axis, atol=1e-12)


def test_attributes():
    robot = load("girona500_arm", "girona500")
    assert robot.dof == 8 and robot.n_base == 4 and robot.n_joints == 4
    assert robot.base_axes == ("yaw", "x", "y", "z")
    assert robot.joint_names == ["arm_joint1", "arm_joint2", "arm_joint3", "arm_joint4"]
    assert robot.joint_index("arm_joint3") == 2
    assert robot.root_link == "girona500" and robot.tip_link == "ee"
    assert "dof 8" in repr(robot)
    dh = kinstack.Robot.from_dh(np.array([[0.1, 0, 0.2, 0]]))
    assert dh.joint_names == ["joint1"] and dh.tip_link == "ee"
    np.testing.assert_array_equal(dh.joint_limits, [[-np.inf, np.inf]])


@pytest.mark.parametrize("base", ["fixed", "unicycle", "planar", "girona500", "floating"])
def test_integrate_is_the_simulators_exact_integration(rng, base):
    from kinstack.bases import desired_body_twist
    from kinstack.geometry import integrate_pose

    robot = load("girona500_arm", base=base)
    for _ in range(20):
        eta, q = random_state(robot, rng)
        zeta = rng.normal(size=robot.dof)
        dt = float(rng.uniform(0.001, 0.5))
        eta1, q1 = robot.integrate(eta, q, zeta, dt)
        v, w = desired_body_twist(robot.base_axes, zeta[: robot.n_base], eta)
        np.testing.assert_allclose(eta1, integrate_pose(eta, v, w, dt), atol=1e-12)
        np.testing.assert_allclose(q1, q + zeta[robot.n_base :] * dt, atol=1e-15)
        # first order: the tip moves by J zeta dt
        h = 1e-6
        eta_h, q_h = robot.integrate(eta, q, zeta, h)
        T0, Th = robot.ee_pose(eta, q), robot.ee_pose(eta_h, q_h)
        np.testing.assert_allclose((Th[:3, 3] - T0[:3, 3]) / h, (robot.jacobian(eta, q) @ zeta)[:3], atol=1e-5)
    with pytest.raises(kinstack.ShapeError, match=r"zeta: expected shape \(%d,\)" % robot.dof):
        robot.integrate(eta, q, np.zeros(robot.dof + 1), 0.1)
    with pytest.raises(kinstack.InvalidArgumentError, match="dt must be finite and >= 0"):
        robot.integrate(eta, q, np.zeros(robot.dof), -1.0)


def test_an_arm_urdf_mounted_on_a_vehicle(rng):
    """Robot.from_urdf(..., mount=T): the arm's root link at T in the body frame; the body is
    frame 0 ("body"), every frame and the Jacobian follow (finite differences)."""
    from conftest import URDF_DIR, random_state

    mount = np.eye(4)
    mount[:3, :3] = kinstack.geometry.rotation_rpy(0.2, -0.1, 0.5)
    mount[:3, 3] = [0.3, -0.1, 0.2]
    arm = kinstack.Robot.from_urdf(URDF_DIR / "arm7.urdf", "tcp")
    rov = kinstack.Robot.from_urdf(URDF_DIR / "arm7.urdf", "tcp", base="floating", mount=mount)
    assert rov.frame_names[0] == "body" and rov.frame_names[1:] == arm.frame_names
    for _ in range(5):
        eta, q = random_state(rov, rng)
        T_body = np.eye(4)
        T_body[:3, :3] = kinstack.geometry.rotation_rpy(*eta[3:])
        T_body[:3, 3] = eta[:3]
        np.testing.assert_allclose(rov.ee_pose(eta, q), T_body @ mount @ arm.ee_pose(np.zeros(6), q), atol=1e-12)
        np.testing.assert_allclose(rov.frame_pose(eta, q, "body"), T_body, atol=1e-12)
        np.testing.assert_allclose(rov.frame_pose(eta, q, "base"), T_body @ mount, atol=1e-12)
        zeta = rng.normal(size=rov.dof)
        (ep, qp), (em, qm) = rov.integrate(eta, q, zeta, 1e-6), rov.integrate(eta, q, -zeta, 1e-6)
        v = (rov.ee_pose(ep, qp)[:3, 3] - rov.ee_pose(em, qm)[:3, 3]) / 2e-6
        np.testing.assert_allclose(rov.jacobian(eta, q)[:3] @ zeta, v, rtol=1e-5, atol=1e-6)
    with pytest.raises(kinstack.InvalidArgumentError, match="mount: the last row"):
        kinstack.Robot.from_urdf(URDF_DIR / "arm7.urdf", "tcp", mount=np.ones((4, 4)))
    with pytest.raises(kinstack.ShapeError, match=r"mount: expected shape \(4, 4\)"):
        kinstack.Robot.from_urdf(URDF_DIR / "arm7.urdf", "tcp", mount=np.eye(3))
    body = kinstack.Robot.from_urdf(URDF_DIR / "thruster_auv_arm.urdf", "ee", base="floating", mount=mount)
    assert body.frame_names[0] == "vehicle_body" and "body" in body.frame_names
