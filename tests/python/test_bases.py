"""Base models: Pfaffian constraints along simulated trajectories, mappings that invert, allocation."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import kinstack
from conftest import URDF_DIR
from kinstack import bases as B
from kinstack.geometry import integrate_pose
from kinstack.thruster_layouts import THRUSTER_LAYOUTS


def drive(base, commands, eta0=None, dt=1e-3, steps=4000):
    """Integrates the base alone under a sequence of controller commands; returns the states
    [x, y, theta(, alpha)] and their finite-difference rates."""
    eta = np.zeros(6) if eta0 is None else np.array(eta0, dtype=float)
    states, rates = [], []
    for k in range(steps):
        u = base.command(commands(k * dt), eta)
        v, w = base.twist(u, eta)
        base.step(u, dt)
        before = [eta[0], eta[1], eta[5]] + ([base.steering] if isinstance(base, B.CarLike) else [])
        A = base.constraints(eta)
        eta = integrate_pose(eta, v, w, dt)
        after = [eta[0], eta[1], eta[5]] + ([base.steering] if isinstance(base, B.CarLike) else [])
        states.append((A, (np.array(after) - np.array(before)) / dt))
    return eta, states


@pytest.mark.parametrize(
    "base",
    [B.Unicycle(), B.DifferentialDrive(), B.CarLike()],
    ids=["unicycle", "differential_drive", "car_like"],
)
def test_pfaffian_constraints_hold_along_trajectories(base):
    commands = lambda t: np.array([0.8 * math.sin(0.7 * t), 0.4 + 0.2 * math.cos(1.3 * t)])  # [yaw rate, v_x]
    eta, states = drive(base, commands, eta0=[1, 2, 0, 0, 0, 0.3])
    worst = max(np.max(np.abs(A @ qdot)) for A, qdot in states)
    speed = max(np.linalg.norm(qdot[:2]) for _, qdot in states)
    assert speed > 0.1  # it really moved
    assert worst < 1e-3 * max(speed, 1.0), f"constraint residual {worst}"
    # The robot went somewhere else than straight ahead: the constraint is not trivially met.
    assert abs(eta[5] - 0.3) > 0.1


def test_unicycle_cannot_move_sideways():
    base = B.Unicycle()
    u = base.command(np.array([0.0, 0.3]), np.zeros(6))
    v, w = base.twist(u, np.zeros(6))
    assert v[1] == 0.0 and v[0] == pytest.approx(0.3)


def test_differential_drive_relations_and_special_cases():
    dd = B.DifferentialDrive(track=0.4, max_wheel_speed=10.0)
    for v, w in [(0.3, 0.5), (-0.2, 1.0), (0.5, 0.0), (0.0, -2.0)]:
        v1, v2 = dd.wheel_speeds(v, w)
        assert dd.body_speeds(v1, v2) == pytest.approx((v, w))
        assert (v2 - v1) / 0.4 == pytest.approx(w)
    assert dd.turning_radius(0.3, 0.3) == math.inf  # v1 = v2: straight
    assert dd.turning_radius(-0.3, 0.3) == pytest.approx(0.0)  # v1 = -v2: on the spot
    assert dd.body_speeds(-0.3, 0.3)[1] == pytest.approx(2 * 0.3 / 0.4)
    assert dd.turning_radius(0.0, 0.3) == pytest.approx(0.2)  # v1 = 0: R = L/2
    assert dd.body_speeds(0.0, 0.3)[1] == pytest.approx(0.3 / 0.4)
    v1, v2 = 0.1, 0.5
    assert dd.turning_radius(v1, v2) == pytest.approx(0.4 / 2 * (v1 + v2) / (v2 - v1))


def test_wheel_speed_limits_keep_the_direction():
    dd = B.DifferentialDrive(track=0.4, max_wheel_speed=0.5)
    u = dd.command(np.array([3.0, 1.0]), np.zeros(6))
    assert np.max(np.abs(u)) == pytest.approx(0.5)
    v, w = dd.body_speeds(*u)
    assert w / v == pytest.approx(3.0)


def test_mecanum_wheel_speeds_and_back():
    m = B.Mecanum()
    rng = np.random.default_rng(1)
    for _ in range(20):
        twist = rng.uniform(-0.5, 0.5, 3)
        wheels = m.wheel_speeds(*twist)
        v, w = m.twist(wheels, np.zeros(6))
        np.testing.assert_allclose([v[0], v[1], w[2]], twist, atol=1e-12)
    # Pure sideways motion: front-left and rear-right wheels turn backwards.
    wl = m.wheel_speeds(0.0, 0.3, 0.0)
    assert wl[0] < 0 < wl[1] and wl[3] < 0 < wl[2]


def test_car_like_steering_follows_the_yaw_rate_command_within_limits():
    car = B.CarLike(wheelbase=0.5, max_steering=0.6, max_steering_rate=1.0)
    u = car.command(np.array([0.2, 0.4]), np.zeros(6))  # psi_dot 0.2 at v 0.4
    assert u[1] == pytest.approx(math.atan(0.5 * 0.2 / 0.4))
    for _ in range(1000):
        car.step(u, 1e-3)
    v, w = car.twist(u, np.zeros(6))
    assert w[2] == pytest.approx(0.2, rel=1e-6)  # reached the yaw rate
    u = car.command(np.array([5.0, 0.4]), np.zeros(6))
    assert u[1] == pytest.approx(0.6)  # steering limit
    car.reset()
    car.step(u, 0.1)
    assert car.steering == pytest.approx(0.1)  # steering-rate limit
    assert car.command(np.array([1.0, 0.0]), np.zeros(6))[1] == pytest.approx(0.1)  # held at standstill


def layout():
    return THRUSTER_LAYOUTS["thruster_auv_arm"]


def test_thruster_allocation_meets_the_demand_and_reallocates_after_a_failure():
    tv = B.ThrusterVehicle(layout())
    tau = np.array([1.0, 5.0, -2.0, 3.0])  # (yaw torque, x, y, z forces)
    u = tv.allocate(tau)
    np.testing.assert_allclose(tv.generalized_force(u), tau, atol=1e-9)
    # Minimum norm among all exact solutions: adding a null-space component only grows it.
    null = np.linalg.svd(tv.B)[2][-1]
    assert np.linalg.norm(u) < np.linalg.norm(u + 0.1 * null)
    tv.fail(0)
    u2 = tv.allocate(tau)
    assert u2[0] == 0.0
    np.testing.assert_allclose(tv.generalized_force(u2), tau, atol=1e-9)


def test_thruster_weights_shift_the_effort():
    tv = B.ThrusterVehicle(layout(), weights=[1, 1, 1, 1, 10, 10, 1, 1])
    u = tv.allocate(np.array([0.0, 0.0, 0.0, 10.0]))
    assert abs(u[4]) < abs(u[6])


def test_thruster_saturation_keeps_the_direction():
    tv = B.ThrusterVehicle(layout(), max_thrust=5.0)
    tau = np.array([10.0, 200.0, -50.0, 30.0])
    u = tv.allocate(tau)
    assert np.max(np.abs(u)) == pytest.approx(5.0)
    achieved = tv.generalized_force(u)
    np.testing.assert_allclose(achieved / np.linalg.norm(achieved), tau / np.linalg.norm(tau), atol=1e-9)


def test_thruster_layout_matches_the_urdf():
    text = (URDF_DIR / "thruster_auv_arm.urdf").read_text()
    for name, pos, _ in layout():
        m = re.search(rf'<child link="{name}"/>\s*<origin xyz="([^"]+)"', text)
        assert m, name
        np.testing.assert_allclose([float(x) for x in m.group(1).split()], pos)


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: B.Unicycle(max_speed=0), "max_speed must be finite and > 0"),
        (lambda: B.Mecanum(wheel_radius=-1), "wheel_radius"),
        (lambda: B.ThrusterVehicle(layout()[:4]), "more thrusters"),
        (lambda: B.ThrusterVehicle(layout(), axes=("heave", "x", "y", "z")), "axis .heave. is not one of them"),
        (lambda: B.ThrusterVehicle(layout(), damping=[1.0, 2.0]), "damping"),
        (lambda: B.ThrusterVehicle([(n, p, (0, 0, 1)) for n, p, _ in layout()]), "rank"),
    ],
)
def test_bad_base_parameters(make, match):
    with pytest.raises(kinstack.InvalidArgumentError, match=match):
        make()


def test_base_axes_must_match_the_robot():
    robot = kinstack.load_robot("girona500_arm", base="planar")
    with pytest.raises(kinstack.InvalidArgumentError, match="build the robot with base="):
        B.Girona500().check_axes(robot.base_axes)


def test_multirotor_tilts_to_accelerate_and_tracks_its_set_point():
    """The multirotor base: the velocity follows the set-point with its lag; to accelerate it
    pitches forward (positive pitch for +x, z up) and rolls the other way for +y, within
    max_tilt, and comes back level once the velocity is reached."""
    from kinstack.geometry import integrate_pose

    drone = B.Multirotor(max_speed=1.0, max_tilt=0.3)
    eta = np.array([0.0, 0.0, 2.0, 0.0, 0.0, 0.0])
    u = np.array([1.0, 0.5, 0.0, 0.0])
    dt, pitches, rolls = 0.002, [], []
    for _ in range(3000):
        v, w = drone.twist(u, eta)
        drone.step(u, dt)
        eta = integrate_pose(eta, v, w, dt)
        pitches.append(eta[4])
        rolls.append(eta[3])
    assert max(pitches) > 0.05 and min(rolls) < -0.02  # forward: nose down; +y (left): roll negative
    assert max(np.abs(pitches)) <= 0.3 + 1e-9 and max(np.abs(rolls)) <= 0.3 + 1e-9
    np.testing.assert_allclose(drone.velocity, [1.0, 0.5, 0.0], atol=1e-3)
    assert abs(eta[3]) < 1e-3 and abs(eta[4]) < 1e-3  # level again at constant velocity
    # Commands: the set-points, scaled to the limits
    u = drone.command(np.array([0.0, 3.0, 0.0, 0.0]), np.zeros(6))
    np.testing.assert_allclose(u, [1.0, 0.0, 0.0, 0.0], atol=1e-12)
    with pytest.raises(kinstack.InvalidArgumentError, match="max_tilt"):
        B.Multirotor(max_tilt=2.0)


def test_drone_scenario_flies_tilted_and_converges():
    from kinstack import runner
    from kinstack import scenario as S

    log, summary = runner.run(S.load("drone_arm"))
    assert summary["converged"] and summary["problems"] == []
    tilt = np.abs(log.eta[:, 3:5]).max()
    assert 0.05 < tilt <= 0.3 + 1e-9  # the tilt entered the kinematics, within max_tilt


def test_quasi_velocities_invert_the_desired_body_twist(rng):
    for axes in [("yaw", "x", "y", "z"), ("yaw", "pitch", "roll", "x", "y", "z"), ("yaw", "x")]:
        for _ in range(5):
            eta = np.concatenate([rng.uniform(-1, 1, 3), rng.uniform(-0.6, 0.6, 2), rng.uniform(-3, 3, 1)])
            zeta = rng.normal(size=len(axes))
            v, w = B.desired_body_twist(axes, zeta, eta)
            np.testing.assert_allclose(B.quasi_velocities(axes, v, w, eta), zeta, atol=1e-12)
