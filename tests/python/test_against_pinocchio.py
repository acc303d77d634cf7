"""Pose and Jacobian against Pinocchio (an independent implementation).

The arm comes from Pinocchio's own URDF parser. For the mobile base the test builds, in
Pinocchio, the chain the lecture describes: a fixed placement at the base position, revolute
joints about z (yaw), y (pitch) and x (roll), prismatic joints along the rotated x, y and z,
then the arm. Its joint velocities are exactly kinstack's quasi-velocities, so the columns of
the controlled axes must match kinstack's Jacobian.
"""

from __future__ import annotations

import numpy as np
import pytest

import kinstack

from conftest import BASE_PRESETS, URDF_DIR, URDF_ROBOTS, load, random_state, require

pin = require("pinocchio", "the kinematics oracle")

AXIS_JOINTS = [("yaw", "RZ"), ("pitch", "RY"), ("roll", "RX"), ("x", "PX"), ("y", "PY"), ("z", "PZ")]


def pin_config(model, names, q_arm: np.ndarray, q_base: np.ndarray | None = None) -> np.ndarray:
    """Pinocchio configuration: the chain's joints by name (continuous joints take (cos, sin)),
    joints off the chain (wheels, steering) at neutral."""
    config = pin.neutral(model)
    values = dict(zip(names, q_arm))
    if q_base is not None:
        values.update(zip([a for a, _ in AXIS_JOINTS], q_base))
    for name, value in values.items():
        joint = model.joints[model.getJointId(name)]
        if joint.nq == 2:
            config[joint.idx_q : joint.idx_q + 2] = [np.cos(value), np.sin(value)]
        else:
            config[joint.idx_q] = value
    return config


def velocity_columns(model, names):
    return [model.joints[model.getJointId(n)].idx_v for n in names]


def vehicle_model(arm, eta):
    base = pin.Model()
    parent = 0
    placement = pin.SE3(np.eye(3), np.asarray(eta[:3], dtype=float))
    for name, kind in AXIS_JOINTS:
        parent = base.addJoint(parent, getattr(pin, f"JointModel{kind}")(), placement, name)
        placement = pin.SE3.Identity()
    body = base.addFrame(pin.Frame("body", parent, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    return pin.appendModel(base, arm, body, pin.SE3.Identity())


@pytest.mark.parametrize("name", sorted(URDF_ROBOTS))
def test_fixed_base_pose_and_jacobian(name, rng):
    path, tip = URDF_ROBOTS[name]
    robot = load(name)
    model = pin.buildModelFromUrdf(str(URDF_DIR / path))
    data = model.createData()
    frame = model.getFrameId(tip)
    columns = velocity_columns(model, robot.joint_names)
    for _ in range(20):
        _, q = random_state(robot, rng)
        qp = pin_config(model, robot.joint_names, q)
        pin.framesForwardKinematics(model, data, qp)
        np.testing.assert_allclose(robot.ee_pose(np.zeros(6), q), data.oMf[frame].homogeneous, atol=1e-10)
        J = pin.computeFrameJacobian(model, data, qp, frame, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(robot.jacobian(np.zeros(6), q), J[:, columns], atol=1e-10)


@pytest.mark.parametrize("name", sorted(URDF_ROBOTS))
@pytest.mark.parametrize("base", BASE_PRESETS[1:])
def test_mobile_base_pose_and_jacobian(name, base, rng):
    path, tip = URDF_ROBOTS[name]
    robot = load(name, base)
    arm = pin.buildModelFromUrdf(str(URDF_DIR / path))
    for _ in range(10):
        eta, q = random_state(robot, rng)
        model = vehicle_model(arm, eta)
        data = model.createData()
        frame = model.getFrameId(tip)
        qp = pin_config(model, robot.joint_names, q, q_base=[eta[5], eta[4], eta[3], 0.0, 0.0, 0.0])
        pin.framesForwardKinematics(model, data, qp)
        np.testing.assert_allclose(robot.ee_pose(eta, q), data.oMf[frame].homogeneous, atol=1e-10)
        J = pin.computeFrameJacobian(model, data, qp, frame, pin.LOCAL_WORLD_ALIGNED)
        names = [axis for axis, _ in AXIS_JOINTS if axis in robot.base_axes] + robot.joint_names
        columns = velocity_columns(model, names)
        np.testing.assert_allclose(robot.jacobian(eta, q), J[:, columns], atol=1e-10)


def _pin_frame_at(model, frame_name, point):
    """A Pinocchio operational frame at `point` (coordinates of link `frame_name`)."""
    fid = model.getFrameId(frame_name, pin.FrameType.BODY)
    f = model.frames[fid]
    placement = f.placement * pin.SE3(np.eye(3), np.asarray(point, dtype=float))
    return model.addFrame(pin.Frame(frame_name + "_point", f.parentJoint, fid, placement, pin.FrameType.OP_FRAME))


@pytest.mark.parametrize("name", sorted(URDF_ROBOTS))
@pytest.mark.parametrize("base", BASE_PRESETS)
def test_every_frame_pose_and_point_jacobian(name, base, rng):
    """Every link frame (frame_names): placement and LOCAL_WORLD_ALIGNED Jacobian at a point."""
    path, tip = URDF_ROBOTS[name]
    robot = load(name, base)
    arm = pin.buildModelFromUrdf(str(URDF_DIR / path))
    assert robot.frame_names[0] == robot.root_link and robot.frame_names[-1] == tip
    names = [axis for axis, _ in AXIS_JOINTS if axis in robot.base_axes] + robot.joint_names
    for _ in range(3):
        eta, q = random_state(robot, rng)
        model = vehicle_model(arm, eta) if base != "fixed" else pin.buildModelFromUrdf(str(URDF_DIR / path))
        points = {f: rng.uniform(-0.3, 0.3, 3) for f in robot.frame_names}
        ids = {f: _pin_frame_at(model, f, points[f]) for f in robot.frame_names}
        data = model.createData()
        qp = pin_config(model, robot.joint_names, q, q_base=[eta[5], eta[4], eta[3], 0, 0, 0] if base != "fixed" else None)
        pin.framesForwardKinematics(model, data, qp)
        pin.computeJointJacobians(model, data, qp)
        eta_k = eta if base != "fixed" else np.zeros(6)
        columns = velocity_columns(model, names if base != "fixed" else robot.joint_names)
        for k, f in enumerate(robot.frame_names):
            np.testing.assert_allclose(robot.frame_pose(eta_k, q, f), data.oMf[model.getFrameId(f, pin.FrameType.BODY)].homogeneous,
                                       atol=1e-10)
            J = pin.getFrameJacobian(model, data, ids[f], pin.LOCAL_WORLD_ALIGNED)
            np.testing.assert_allclose(robot.frame_jacobian(eta_k, q, f, point=points[f]), J[:, columns], atol=1e-10,
                                       err_msg=f"{name} {base} frame {f}")
            np.testing.assert_allclose(robot.frame_jacobian(eta_k, q, k), robot.frame_jacobian(eta_k, q, f), atol=0)


def test_the_pose_update_and_rotation_helpers_are_pinocchios_exponential():
    """kinstack.geometry (the one C++ implementation the simulators call) against Pinocchio's
    exp3 / exp6: random body twists and poses, pitch near and at +-pi/2 (gimbal lock) included."""
    from kinstack import geometry as G

    rng = np.random.default_rng(7)
    pitches = list(rng.uniform(-1.5, 1.5, 40)) + [np.pi / 2, -np.pi / 2, np.pi / 2 - 1e-7]
    for pitch in pitches:
        eta = np.concatenate([rng.normal(size=3), [rng.uniform(-3, 3), pitch, rng.uniform(-3, 3)]])
        v, w, dt = rng.normal(size=3), rng.normal(size=3), rng.uniform(0.001, 0.5)
        R = G.rotation_rpy(*eta[3:])
        start = pin.SE3(R, eta[:3])
        end = start * pin.exp6(pin.Motion(v * dt, w * dt))  # body twist: right multiplication
        out = G.integrate_pose(eta, v, w, dt)
        np.testing.assert_allclose(out[:3], end.translation, atol=1e-12)
        np.testing.assert_allclose(G.rotation_rpy(*out[3:]), end.rotation, atol=1e-12)
        np.testing.assert_allclose(G.exp_so3(w * dt), pin.exp3(w * dt), atol=1e-14)
        # the angles give back the rotation, whatever their representation at gimbal lock
        rpy = G.rpy_from_rotation(R, yaw_hint=eta[5])
        np.testing.assert_allclose(G.rotation_rpy(*rpy), R, atol=1e-12)
        assert abs(rpy[2] - eta[5]) <= np.pi + 1e-12
    locked = G.rpy_from_rotation(G.rotation_rpy(0.3, np.pi / 2, 0.5))
    assert locked[0] == 0.0 and locked[1] == pytest.approx(np.pi / 2)  # roll 0 at the lock, yaw the rest


def test_the_quaternion_the_so3_log_and_align_z_are_pinocchios():
    """The quaternion of a rotation (w >= 0), its rotation back, the SO(3) log and a rotation
    whose z axis is a given direction, from the C++ core (kinstack.geometry: the viewer, the
    exports and the ROS 2 nodes read them), against Pinocchio's log3 and Quaternion, near the
    identity, at half turns and at random."""
    from kinstack import geometry as G

    rng = np.random.default_rng(35)
    vectors = [rng.normal(size=3) * rng.uniform(0.0, np.pi) for _ in range(200)]
    vectors += [np.array([1e-9, 0.0, 0.0]), np.zeros(3)]
    vectors += [np.pi * a / np.linalg.norm(a) * (1 - 1e-12) for a in rng.normal(size=(20, 3))]  # half turns
    for w in vectors:
        R = pin.exp3(w)
        np.testing.assert_allclose(G.log_so3(R), pin.log3(R), atol=1e-9)
        q = G.quaternion_wxyz(R)
        ref = pin.Quaternion(R).coeffs()  # (x, y, z, w)
        ref = -ref if ref[3] < 0 else ref
        assert q[0] >= 0.0 and abs(np.linalg.norm(q) - 1.0) < 1e-15
        np.testing.assert_allclose([q[1], q[2], q[3], q[0]], ref, atol=1e-12)
        np.testing.assert_allclose(G.rotation_from_wxyz(*q), R, atol=1e-14)
    np.testing.assert_allclose(G.rotation_from_wxyz(2.0, 0.0, 0.0, 0.0), np.eye(3))  # normalised first
    with pytest.raises(kinstack.InvalidArgumentError, match="not a rotation"):
        G.rotation_from_wxyz(0.0, 0.0, 0.0, 0.0)
    with pytest.raises(kinstack.InvalidArgumentError, match="not a rotation"):
        G.rotation_from_wxyz(np.nan, 0.0, 0.0, 1.0)
    for d in list(rng.normal(size=(100, 3))) + [np.array([0.0, 1.0, 0.0]), np.array([0.0, -3.0, 0.1])]:
        A = G.align_z(d)
        np.testing.assert_allclose(A.T @ A, np.eye(3), atol=1e-14)
        assert np.linalg.det(A) == pytest.approx(1.0, abs=1e-14)
        np.testing.assert_allclose(A[:, 2], d / np.linalg.norm(d), atol=1e-15)
