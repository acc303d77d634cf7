"""The hierarchical QP on explicit rows (kinstack.HierarchicalSolver) against an oracle kinstack
does not write: DAQP's hierarchical mode (daqp.solve with break_points), and against the lecture's
recursion (kinstack.solve) on equality-only stacks.

DAQP measures a row's violation in the row's normalised units (its distance divided by |a_r|);
kinstack in the row's own units, as the recursion does. The two problems coincide on rows of
unit norm, so the comparison hands both solvers unit rows.
"""

import numpy as np
import pytest

import kinstack
from conftest import require

INF = np.inf


def daqp_hierarchy(lower0, upper0, levels):
    """zeta by DAQP's hierarchical mode: level 0 the bounds, then the levels, then I zeta = 0
    (the minimum norm), each level a break point; tolerances tightened to 1e-10 so that DAQP's own
    rounding (1e-6 by default) does not decide the comparison."""
    daqp = require("daqp", "the oracle of the hierarchical QP")
    n = len(lower0)
    A, lo, hi, breaks = [np.eye(n)], [lower0], [upper0], [n]
    for Ak, lk, uk in levels:
        A.append(Ak)
        lo.append(np.maximum(lk, -1e30))
        hi.append(np.minimum(uk, 1e30))
        breaks.append(breaks[-1] + len(lk))
    A.append(np.eye(n))
    lo.append(np.zeros(n))
    hi.append(np.zeros(n))
    breaks.append(breaks[-1] + n)
    A, lo, hi = np.vstack(A), np.concatenate(lo), np.concatenate(hi)
    x, _, flag, _ = daqp.solve(None, None, A, hi, lo, np.zeros(len(hi), dtype=np.int32),
                               np.array(breaks, dtype=np.int32), primal_tol=1e-10, dual_tol=1e-14, rho_soft=1e-10)
    assert flag > 0, f"DAQP failed (exit flag {flag})"
    return x


def level_costs(zeta, lower0, upper0, levels):
    """The lexicographic objective written out: the bounds' violation, each level's squared
    violation, |zeta|^2."""
    out = [max(0.0, float(np.max(lower0 - zeta)), float(np.max(zeta - upper0)))]
    for A, lo, hi in levels:
        v = A @ zeta
        d = np.maximum(0.0, lo - v) + np.maximum(0.0, v - hi)
        out.append(float(d @ d))
    out.append(float(zeta @ zeta))
    return np.array(out)


def lexicographically_no_worse(a, b, tol=1e-9):
    """Cost vector a is no worse than b: at the first entry where they differ by more than tol
    (relative), a is smaller."""
    for x, y in zip(a, b):
        if abs(x - y) > tol * max(1.0, abs(y)):
            return x < y
    return True


def random_stack(rng, unit_rows=True):
    n = int(rng.integers(3, 12))
    rows = [int(rng.integers(1, 6)) for _ in range(int(rng.integers(1, 5)))]
    lower0, upper0 = -rng.uniform(0.2, 2.0, n), rng.uniform(0.2, 2.0, n)
    levels = []
    for m in rows:
        A = rng.normal(size=(m, n))
        if unit_rows:
            A /= np.linalg.norm(A, axis=1)[:, None]
        b = 2.0 * rng.normal(size=m)
        kind = rng.integers(0, 4)
        if kind == 0:  # equalities
            lo, hi = b, b.copy()
        elif kind == 1:  # lower bounds only
            lo, hi = b, np.full(m, INF)
        elif kind == 2:  # upper bounds only
            lo, hi = np.full(m, -INF), b
        else:  # intervals
            lo, hi = b - rng.uniform(0, 1, m), b + rng.uniform(0, 1, m)
        levels.append((A, lo, hi))
    return n, rows, lower0, upper0, levels


def test_random_stacks_match_daqp():
    rng = np.random.default_rng(36)
    exact, better, bound_hits, conflicts = 0, 0, 0, 0
    for trial in range(300):
        n, rows, lower0, upper0, levels = random_stack(rng)
        solver = kinstack.HierarchicalSolver(n, rows)
        zeta = solver.solve(lower0, upper0, levels)
        assert solver.status in ("ok", "rank_deficient"), (trial, solver.status)
        # Level 0 is hard: never violated.
        assert np.all(zeta >= lower0 - 1e-12) and np.all(zeta <= upper0 + 1e-12), trial
        bound_hits += solver.active_inequalities(0) > 0
        conflicts += any(solver.slack_norm(k) > 1e-6 for k in range(1, len(rows) + 1))
        oracle = daqp_hierarchy(lower0, upper0, levels)
        error = np.linalg.norm(zeta - oracle) / max(1.0, np.linalg.norm(oracle))
        if error <= 1e-6:
            exact += 1
            continue
        # Where they differ, DAQP's answer must be the worse one (it keeps its own tolerances).
        ours, theirs = level_costs(zeta, lower0, upper0, levels), level_costs(oracle, lower0, upper0, levels)
        assert lexicographically_no_worse(ours, theirs), (trial, error, ours, theirs)
        better += 1
    # The comparison is about stacks where the hierarchy matters: bounds held and levels in conflict.
    assert bound_hits > 100 and conflicts > 100, (bound_hits, conflicts)
    assert exact >= 290, (exact, better)


def test_equality_only_stack_equals_the_recursion():
    rng = np.random.default_rng(7)
    for _ in range(100):
        n = int(rng.integers(3, 12))
        rows = [int(rng.integers(1, 7)) for _ in range(int(rng.integers(1, 5)))]
        tasks = [(rng.normal(size=(m, n)) * rng.uniform(0.1, 10), rng.normal(size=m), 1.0) for m in rows]
        solver = kinstack.HierarchicalSolver(n, rows)
        zeta = solver.solve(np.full(n, -INF), np.full(n, INF), [(J, x, x) for J, x, _ in tasks])
        reference = kinstack.solve(tasks)
        assert np.allclose(zeta, reference, rtol=1e-9, atol=1e-9 * max(1.0, np.linalg.norm(reference)))
        assert solver.iterations == 1  # nothing to hold: one recursion


def test_warm_start_repeats_the_answer_in_one_iteration():
    rng = np.random.default_rng(3)
    for _ in range(50):
        n, rows, lower0, upper0, levels = random_stack(rng)
        solver = kinstack.HierarchicalSolver(n, rows)
        cold = solver.solve(lower0, upper0, levels)
        warm = solver.solve(lower0, upper0, levels)
        assert np.allclose(warm, cold, atol=1e-10)
        assert solver.iterations == 1
        solver.reset_working_set()
        again = solver.solve(lower0, upper0, levels)
        assert np.allclose(again, cold, atol=1e-10)


def test_degenerate_rows_match_daqp():
    rng = np.random.default_rng(11)
    n = 6
    lower0, upper0 = np.full(n, -1.0), np.full(n, 1.0)
    a = rng.normal(size=n)
    a /= np.linalg.norm(a)
    cases = {
        "zero row (met)": [(np.zeros((1, n)), np.array([-1.0]), np.array([1.0]))],
        "redundant rows": [(np.vstack([a, a]), np.array([0.5, 0.5]), np.array([0.5, 0.5]))],
        "conflicting copies": [(np.vstack([a, a]), np.array([0.5, -0.5]), np.array([0.5, -0.5]))],
        "coincident bounds": [(a[None, :], np.array([0.3]), np.array([0.3])), (np.eye(n)[:2], -np.ones(2), np.ones(2))],
        "bound beyond the box": [(np.eye(n)[:1], np.array([3.0]), np.array([INF]))],
    }
    for name, levels in cases.items():
        solver = kinstack.HierarchicalSolver(n, [len(lo) for _, lo, _ in levels])
        zeta = solver.solve(lower0, upper0, levels)
        oracle = daqp_hierarchy(lower0, upper0, levels)
        assert np.allclose(zeta, oracle, atol=1e-6), (name, zeta, oracle)
    # A zero row that cannot be met: it stays violated, nothing else moves.
    solver = kinstack.HierarchicalSolver(n, [1])
    zeta = solver.solve(lower0, upper0, [(np.zeros((1, n)), np.array([1.0]), np.array([INF]))])
    assert np.allclose(zeta, 0.0) and solver.slack_norm(1) == pytest.approx(1.0)


def test_bounds_hold_and_the_level_takes_what_is_left():
    # One joint's bound stops a task that asks for more: the other joints make up the rest.
    n = 3
    solver = kinstack.HierarchicalSolver(n, [1])
    zeta = solver.solve(np.full(n, -0.5), np.full(n, 0.5), [(np.ones((1, n)), np.array([2.0]), np.array([2.0]))])
    assert np.allclose(zeta, 0.5)  # all three at their bound: 1.5 of the 2.0 asked
    assert solver.active_inequalities(0) == 3 and solver.slack_norm(1) == pytest.approx(0.5)
    zeta = solver.solve(np.array([-0.5, -2, -2]), np.array([0.5, 2, 2]),
                        [(np.array([[1.0, 1.0, 1.0]]), np.array([2.0]), np.array([2.0]))])
    assert zeta[0] == pytest.approx(0.5) and zeta[1] == pytest.approx(0.75) and zeta[2] == pytest.approx(0.75)
    assert solver.row_state(0, 0) == 1 and solver.row_state(0, 1) == 0


def test_bad_input_is_named():
    solver = kinstack.HierarchicalSolver(3, [2])
    A, lo, hi = np.eye(3)[:2], np.zeros(2), np.ones(2)
    with pytest.raises(kinstack.InvalidArgumentError, match=r"level 1 row 1: lower bound 2\.0+ > upper bound 1"):
        solver.solve(-np.ones(3), np.ones(3), [(A, np.array([0.0, 2.0]), hi)])
    with pytest.raises(kinstack.InvalidArgumentError, match=r"bound on zeta\[2\]: lower bound"):
        solver.solve(np.array([-1, -1, 2.0]), np.ones(3), [(A, lo, hi)])
    with pytest.raises(kinstack.NonFiniteError, match="level 1 row 0: a bound is NaN"):
        solver.solve(-np.ones(3), np.ones(3), [(A, np.array([np.nan, 0.0]), hi)])
    with pytest.raises(kinstack.NonFiniteError, match="level 1 A"):
        solver.solve(-np.ones(3), np.ones(3), [(np.array([[np.inf, 0, 0], [0, 1, 0]]), lo, hi)])
    with pytest.raises(kinstack.ShapeError, match=r"level 1 A.*\(2, 3\)"):
        solver.solve(-np.ones(3), np.ones(3), [(np.eye(3), lo, hi)])
    with pytest.raises(kinstack.ShapeError, match="expected 1 levels"):
        solver.solve(-np.ones(3), np.ones(3), [])
    with pytest.raises(kinstack.InvalidArgumentError, match="level 1 row 0: the interval is empty"):
        solver.solve(-np.ones(3), np.ones(3), [(A, np.array([INF, 0.0]), np.array([INF, 1.0]))])
    with pytest.raises(kinstack.InvalidArgumentError, match="level 2 has -1 rows"):
        kinstack.HierarchicalSolver(3, [2, -1])
    with pytest.raises(kinstack.InvalidArgumentError, match="dof must be >= 1"):
        kinstack.HierarchicalSolver(0, [1])


def test_iteration_limit_returns_the_last_feasible_iterate():
    rng = np.random.default_rng(5)
    hit = 0
    for _ in range(30):
        n, rows, lower0, upper0, levels = random_stack(rng)
        solver = kinstack.HierarchicalSolver(n, rows, max_iterations=1)
        zeta = solver.solve(lower0, upper0, levels)
        if solver.status != "iteration_limit":
            continue
        hit += 1
        assert np.all(np.isfinite(zeta))
        assert np.all(zeta >= lower0 - 1e-12) and np.all(zeta <= upper0 + 1e-12)
    assert hit > 10
