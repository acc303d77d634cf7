"""Closed-loop properties (hypothesis): random feasible goals, obstacles and limits on each robot
of urdf/. Stated tolerances: no joint leaves its limits by more than JOINT_TOL, the tip never
comes closer to an obstacle's centre than its radius, and no command is ever non-finite."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import kinstack
from conftest import URDF_ROBOTS, load
from kinstack import tasks as T
from sim_helpers import integrate

JOINT_TOL = 1e-3  # [rad]: at most one step of overshoot past the activation band is allowed
BASES = {"girona500_arm": "girona500", "thruster_auv_arm": "girona500", "kobuki_swift": "unicycle",
         "car_arm": "unicycle", "youbot": "planar", "arm7": "fixed", "planar3": "fixed", "bluerov2_alpha": "floating",
         "multirotor_arm": "girona500"}
DT, STEPS, MAX_VEL = 0.01, 300, 0.5


@st.composite
def problems(draw):
    name = draw(st.sampled_from(sorted(URDF_ROBOTS)))
    robot = load(name, BASES[name])
    lim = robot.joint_limits
    finite = np.isfinite(lim).all(axis=1)
    # Start inside the limits, away from the activation bands.
    u = np.array(draw(st.lists(st.floats(0.25, 0.75), min_size=robot.n_joints, max_size=robot.n_joints)))
    lo, hi = np.where(finite, lim[:, 0], -np.pi), np.where(finite, lim[:, 1], np.pi)
    q0 = lo + u * (hi - lo)
    eta0 = np.zeros(6)
    tip0 = robot.ee_pose(eta0, q0)[:3, 3]
    reach = 0.4 if robot.n_base == 0 else 1.5
    offset = np.array(draw(st.lists(st.floats(-1, 1), min_size=3, max_size=3))) * reach
    if robot.n_base == 0 and name == "planar3":
        offset[2] = 0.0
    goal = tip0 + offset
    # An obstacle off the straight line, clear of the start and of the goal.
    t = draw(st.floats(0.3, 0.7))
    side = np.array(draw(st.lists(st.floats(-0.15, 0.15), min_size=3, max_size=3)))
    if name == "planar3":
        side[2] = 0.0
    center = tip0 + t * offset + side
    radius = draw(st.floats(0.03, 0.1))
    clear = min(np.linalg.norm(center - tip0), np.linalg.norm(center - goal))
    activation = radius + 0.05
    return name, robot, eta0, q0, goal, center, radius, activation, clear


EXERCISED = {"examples": 0, "obstacle active": 0, "joint limits active": 0}


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
@given(problems())
def closed_loop_property(problem):
    name, robot, eta, q, goal, center, radius, activation, clear = problem
    stack = [T.JointLimit(j, 0.05, 0.1, rate=0.5) for j in range(robot.n_joints) if np.isfinite(robot.joint_limits[j]).all()]
    with_obstacle = clear > activation + 0.05  # feasible: neither the start nor the goal is in the band
    if with_obstacle:
        stack.insert(0, T.Obstacle(center, radius, activation, activation + 0.05, rate=0.3, one_row=True))
    stack.append(T.Position(goal, 1.0))
    ctrl = kinstack.TaskPriority(robot, stack, damping=0.01, max_velocity=MAX_VEL)
    lim = robot.joint_limits
    seen = np.zeros(len(stack))
    for _ in range(STEPS):
        zeta = ctrl.update(eta, q)
        assert np.isfinite(zeta).all(), f"{name}: non-finite command"
        seen += ctrl.activations != 0
        eta, q = integrate(robot, eta, q, zeta, DT)
        over = np.maximum(q - lim[:, 1], lim[:, 0] - q)
        assert np.all(over <= JOINT_TOL), f"{name}: joint limits violated by {over.max():.4f} rad"
        if with_obstacle:
            d = np.linalg.norm(robot.ee_pose(eta, q)[:3, 3] - center)
            assert d > radius, f"{name}: tip inside the obstacle (distance {d:.4f} m, radius {radius:.4f} m)"
    # Reported with --hypothesis-show-statistics: how often the set tasks were exercised.
    event(f"obstacle {'active' if with_obstacle and seen[0] else 'inactive' if with_obstacle else 'absent'}")
    event(f"joint limits {'active' if seen[int(with_obstacle):-1].any() else 'inactive'}")
    EXERCISED["examples"] += 1
    EXERCISED["obstacle active"] += int(bool(with_obstacle and seen[0]))
    EXERCISED["joint limits active"] += int(bool(seen[int(with_obstacle):-1].any()))


def test_closed_loop_respects_limits_and_obstacles():
    # The property holds vacuously if no set task ever switches on: count the examples in which
    # the obstacle and the joint limits were active, and require both to be common.
    for key in EXERCISED:
        EXERCISED[key] = 0
    closed_loop_property()
    assert EXERCISED["examples"] >= 100, EXERCISED
    assert EXERCISED["obstacle active"] >= 10, EXERCISED
    assert EXERCISED["joint limits active"] >= 10, EXERCISED
