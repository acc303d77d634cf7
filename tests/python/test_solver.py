"""kinstack.solve against the lecture's recursion written out in numpy, and its priority property."""

from __future__ import annotations

import numpy as np
import pytest

import kinstack

from lecture import lecture_recursion


def random_stack(rng, n):
    tasks = []
    for _ in range(int(rng.integers(1, 6))):
        m = int(rng.integers(1, 7))
        if rng.random() < 0.3:  # rank deficient: a product of thin factors
            r = int(rng.integers(1, m + 1)) if m > 1 else 1
            J = rng.normal(size=(m, max(r - 1, 1))) @ rng.normal(size=(max(r - 1, 1), n))
        else:
            J = rng.normal(size=(m, n))
        a = float(rng.choice([0.0, 1.0, 1.0, -1.0, 0.5]))
        tasks.append((J, rng.normal(size=m), a))
    return tasks


@pytest.mark.parametrize("damping", [0.0, 0.05])
def test_solve_matches_the_lecture_equations(rng, damping):
    for _ in range(300):
        n = int(rng.integers(2, 12))
        tasks = random_stack(rng, n)
        expected = lecture_recursion(tasks, n, damping=damping)
        np.testing.assert_allclose(kinstack.solve(tasks, damping=damping), expected, atol=1e-9, rtol=1e-7)


def test_inactive_task_is_skipped(rng):
    J1, J2 = rng.normal(size=(2, 5)), rng.normal(size=(3, 5))
    x1, x2 = rng.normal(size=2), rng.normal(size=3)
    np.testing.assert_allclose(kinstack.solve([(J1, x1, 1.0), (J2, x2, 0.0)]), kinstack.solve([(J1, x1, 1.0)]), atol=1e-12)


def test_top_task_is_met_exactly_and_lower_tasks_cannot_change_it(rng):
    for _ in range(100):
        n = int(rng.integers(4, 12))
        m1 = int(rng.integers(1, n))
        J1, x1 = rng.normal(size=(m1, n)), rng.normal(size=m1)
        zeta = kinstack.solve([(J1, x1, 1.0)])
        np.testing.assert_allclose(J1 @ zeta, x1, atol=1e-9)
        stack = [(J1, x1, 1.0)]
        for _ in range(int(rng.integers(1, 5))):
            stack.append((rng.normal(size=(int(rng.integers(1, 6)), n)), rng.normal(size=1)[0] * np.ones(1), 1.0))
            stack[-1] = (stack[-1][0], rng.normal(size=stack[-1][0].shape[0]), 1.0)
            np.testing.assert_allclose(J1 @ kinstack.solve(stack), x1, atol=1e-8)


def test_second_task_is_met_in_the_null_space_when_feasible(rng):
    n = 8
    J1, J2 = rng.normal(size=(3, n)), rng.normal(size=(4, n))
    x1, x2 = rng.normal(size=3), rng.normal(size=4)
    zeta = kinstack.solve([(J1, x1, 1.0), (J2, x2, 1.0)])
    np.testing.assert_allclose(J1 @ zeta, x1, atol=1e-9)
    np.testing.assert_allclose(J2 @ zeta, x2, atol=1e-9)


def test_singular_and_zero_jacobians_give_finite_bounded_results():
    J = np.array([[1.0, 0.0], [1.0, 1e-12]])  # singular to within the tolerance
    zeta = kinstack.solve([(J, np.array([1.0, 1.0]), 1.0)])
    assert np.all(np.isfinite(zeta)) and np.linalg.norm(zeta) < 10
    zeta = kinstack.solve([(np.zeros((2, 3)), np.ones(2), 1.0)])
    np.testing.assert_array_equal(zeta, np.zeros(3))
    # A task fully inside the span of a higher one leaves zeta to the higher task.
    J1 = np.array([[1.0, 0.0, 0.0]])
    zeta = kinstack.solve([(J1, np.array([1.0]), 1.0), (2 * J1, np.array([5.0]), 1.0)])
    np.testing.assert_allclose(zeta, [1.0, 0.0, 0.0], atol=1e-12)


def test_damping_bounds_the_velocity_near_a_singularity():
    J = np.array([[1.0, 0.0], [0.0, 1e-4]])
    x = np.array([0.0, 1.0])
    exact = kinstack.solve([(J, x, 1.0)])
    damped = kinstack.solve([(J, x, 1.0)], damping=0.05)
    assert abs(exact[1]) > 1e3  # 1 / 1e-4
    assert abs(damped[1]) < 0.05  # s / (s^2 + lambda^2)


@pytest.mark.parametrize(
    "tasks, error, match",
    [
        ([], kinstack.InvalidArgumentError, "empty"),
        ([(np.eye(2), np.ones(3), 1.0)], kinstack.ShapeError, r"task 0 xdot: expected shape \(2,\)"),
        ([(np.eye(2), np.ones(2), 1.0), (np.eye(3), np.ones(3), 1.0)], kinstack.ShapeError, r"task 1 J: expected shape \(m, 2\)"),
        ([(np.ones(2), np.ones(2), 1.0)], kinstack.ShapeError, "task 0 J"),
        ([(np.eye(2) * np.nan, np.ones(2), 1.0)], kinstack.NonFiniteError, "task 0 J"),
        ([(np.eye(2), np.ones(2), float("inf"))], kinstack.NonFiniteError, "activation"),
        ([(np.eye(2), np.ones(2))], kinstack.InvalidArgumentError, r"\(J, xdot, a\)"),
    ],
)
def test_bad_stacks(tasks, error, match):
    with pytest.raises(error, match=match):
        kinstack.solve(tasks)


def test_bad_options():
    with pytest.raises(kinstack.InvalidArgumentError, match="damping"):
        kinstack.solve([(np.eye(2), np.ones(2), 1.0)], damping=-1.0)
    with pytest.raises(kinstack.InvalidArgumentError, match="tolerance"):
        kinstack.solve([(np.eye(2), np.ones(2), 1.0)], tolerance=float("nan"))
