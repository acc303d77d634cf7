"""Small matrix products summed in one fixed order, without BLAS, for the simulator's plant.

``A @ x`` on a tiny matrix goes to numpy's BLAS, whose kernels (and so the order of the sums,
and whether they fuse multiply and add) depend on the CPU: the same simulation then differs by
rounding from one machine to the next, and a set task that switches at a threshold can turn
that rounding into a different run. The base models and the pose integration use these instead:
each column is added in turn, ``y = A[:, 0] x_0 + A[:, 1] x_1 + ...`` (elementwise operations,
exact IEEE rounding, no fused multiply-add), which the C++ simulator (``kinstack::sim::fixed_order``,
``cpp/include/kinstack/sim/base_plant.hpp``) does the same way, to the last bit.
"""

from __future__ import annotations

import math

import numpy as np


def matvec(A, x) -> np.ndarray:
    """``A @ x`` for a (m, n) matrix and an (n,) vector, column by column."""
    A = np.asarray(A, dtype=float)
    x = np.asarray(x, dtype=float)
    out = A[:, 0] * x[0]
    for j in range(1, A.shape[1]):
        out = out + A[:, j] * x[j]
    return out


def matmul(A, B) -> np.ndarray:
    """``A @ B`` for (m, n) and (n, p) matrices: :func:`matvec` on each column of ``B``."""
    B = np.asarray(B, dtype=float)
    return np.stack([matvec(A, B[:, k]) for k in range(B.shape[1])], axis=1)


def norm(x) -> float:
    """Euclidean norm, ``sqrt(x0^2 + x1^2 + ...)`` added left to right."""
    total = 0.0
    for value in np.asarray(x, dtype=float).tolist():
        total += value * value
    return math.sqrt(total)


def pinv(A) -> np.ndarray:
    """The Moore-Penrose pseudo-inverse (singular values above 1e-15 times the largest), by
    Eigen's Jacobi SVD in kinstack's C++ core: the same numbers on every CPU, where
    ``numpy.linalg.pinv`` follows the machine's LAPACK kernel."""
    from kinstack._core.sim import pinv as _pinv

    return _pinv(np.asarray(A, dtype=float))
