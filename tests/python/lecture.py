"""The lecture's recursion (lecture 4, section 1.4) written out in numpy, line by line: the one
independent reference every solver test compares kinstack against.

    zeta_0 = 0, P_0 = I
    for each task i, highest priority first, with a_i != 0:
        Jbar_i = J_i P_(i-1)
        zeta_i = zeta_(i-1) + pinv(Jbar_i) (a_i xdot_i - J_i zeta_(i-1))
        P_i    = P_(i-1) - pinv(Jbar_i) Jbar_i

``pinv`` is the pseudo-inverse of the truncated SVD (singular values <= ``tol`` count as zero);
with ``damping`` lambda > 0 the velocity update is damped least squares over the kept singular
values, ``s / (s^2 + lambda^2)``, while the projector stays exact (kinstack's documented rule)."""

from __future__ import annotations

import numpy as np

TOL = 1e-6


def truncated_pinv(A, tol: float = TOL, damping: float = 0.0) -> np.ndarray:
    """pinv of the truncated SVD of A (singular values > tol kept); damped least squares over
    the kept ones when damping > 0."""
    U, s, Vt = np.linalg.svd(A, full_matrices=False)
    keep = s > tol
    f = s[keep] / (s[keep] ** 2 + damping**2) if damping > 0 else 1.0 / s[keep]
    return Vt[keep].T @ np.diag(f) @ U[:, keep].T


def lecture_recursion(tasks, n: int, *, tol: float = TOL, damping: float = 0.0) -> np.ndarray:
    """zeta of the recursion over ``tasks``, a list of ``(J, xdot, a)`` (a = 0 skips the task)."""
    zeta, P = np.zeros(n), np.eye(n)
    for J, xdot, a in tasks:
        if a == 0:
            continue
        Jbar = J @ P
        zeta = zeta + truncated_pinv(Jbar, tol, damping) @ (a * xdot - J @ zeta)
        P = P - truncated_pinv(Jbar, tol) @ Jbar
    return zeta
