"""A tiny Euler integrator for closed-loop tests, written from the conventions alone."""

from __future__ import annotations

import numpy as np

from conftest import rpy_matrix


def integrate(robot, eta, q, zeta, dt):
    """One Euler step: RPY angles move with their rates, the position with R [v_x, v_y, v_z]."""
    eta = np.array(eta, dtype=float)
    v_body = np.zeros(3)
    for k, axis in enumerate(robot.base_axes):
        if axis in ("roll", "pitch", "yaw"):
            eta[3 + ("roll", "pitch", "yaw").index(axis)] += zeta[k] * dt
        else:
            v_body["xyz".index(axis)] = zeta[k]
    eta[:3] += rpy_matrix(*eta[3:]) @ v_body * dt
    return eta, np.asarray(q, dtype=float) + zeta[robot.n_base :] * dt


def run(ctrl, robot, eta, q, dt, steps, on_step=None):
    for _ in range(steps):
        zeta = ctrl.update(eta, q)
        eta, q = integrate(robot, eta, q, zeta, dt)
        if on_step is not None:
            on_step(eta, q, zeta)
    return eta, q
