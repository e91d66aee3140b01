"""The compiled Table 1 functions give their NumPy definitions' bits, and NumPy-order sums are NumPy's."""

import math
from functools import partial

import numpy as np
import pytest

import problems
from problems import classical as c
from problems.numpy_order import NUMPY_SUM_MAX, numpy_column_sums, numpy_sum

DEFINITIONS = {
    "f8": c.shekel_foxholes,
    "f9": c.kowalik,
    "f10": c.goldstein_price,
    "f11": partial(c.hartman, c=c.HARTMAN_C, a=c.HARTMAN3_A, p=c.HARTMAN3_P),
    "f12": partial(c.hartman, c=c.HARTMAN_C, a=c.HARTMAN6_A, p=c.HARTMAN6_P),
    "f12-authors": partial(c.hartman, c=c.HARTMAN_C, a=c.HARTMAN6_A, p=c.HARTMAN6_P_AUTHORS),
    "f13": partial(c.shekel, m=5),
    "f14": partial(c.shekel, m=7),
    "f15": partial(c.shekel, m=10),
}
SCALABLE = {"f1": c.sphere, "f2": c.schwefel_2_22, "f3": c.schwefel_1_2, "f4": c.schwefel_2_21,
            "f5": c.schwefel_2_26, "f6": c.ackley, "f7": c.griewank}


def _points(problem, rng, n=20_000):
    """In the box, at its corners and edges, at the minimiser and one ulp away, far outside, and ±0."""
    D, lo, hi = problem.dim, problem.lower, problem.upper
    inside = rng.uniform(lo, hi, (n, D))
    corners = np.where(rng.random((64, D)) < 0.5, lo, hi)
    far = rng.normal(size=(2000, D)) * np.exp(rng.uniform(-40, 40, (2000, D)))
    x_star = np.asarray(problem.minimiser, dtype=float)
    near = np.stack([x_star, np.nextafter(x_star, np.inf), np.nextafter(x_star, -np.inf)])
    zeros = np.array([np.zeros(D), -np.zeros(D)])
    return np.concatenate([inside, corners, far, near, zeros])


@pytest.mark.parametrize("name", sorted(DEFINITIONS))
def test_compiled_function_is_its_numpy_definition_bit_for_bit(name):
    problem = problems.get(name)
    X = _points(problem, np.random.default_rng(abs(hash(name)) % 2**32))
    with np.errstate(all="ignore"):
        expected = DEFINITIONS[name](X)
        got = problem.fn(X)
    np.testing.assert_array_equal(got, expected)
    assert np.array_equal(np.signbit(got), np.signbit(expected))
    # any batch shape and memory layout: (R, n, D), a strided view, one point
    batch = X[: 3 * 50].reshape(3, 50, -1)
    np.testing.assert_array_equal(problem.fn(batch), expected[: 150].reshape(3, 50))
    np.testing.assert_array_equal(problem.fn(X[::7]), expected[::7])
    assert problem.fn(X[0]).shape == () and problem.fn(X[0]) == expected[0]


@pytest.mark.parametrize("dim", [1, 2, 7, 8, 30, NUMPY_SUM_MAX, NUMPY_SUM_MAX + 1])
@pytest.mark.parametrize("name", sorted(SCALABLE))
def test_compiled_scalable_function_is_its_numpy_definition_bit_for_bit(name, dim):
    """f1-f7 at dims below, at and above NumPy's unrolling (8) and its pairwise split (128: the NumPy form
    itself above it), with NaN, inf, ±0 and huge coordinates, in a batch and a strided view."""
    problem = problems.get(name, dim=dim)
    rng = np.random.default_rng(dim * 100 + int(name[1:]))
    X = _points(problem, rng, n=3000)
    X[::97, 0], X[1::97, -1] = np.nan, -np.inf
    with np.errstate(all="ignore"):
        expected = SCALABLE[name](X)
        got = problem.fn(X)
        np.testing.assert_array_equal(got, expected)
        finite = ~np.isnan(expected)
        assert np.array_equal(np.signbit(got[finite]), np.signbit(expected[finite]))
        np.testing.assert_array_equal(problem.fn(X[:150].reshape(3, 50, -1)), expected[:150].reshape(3, 50))
        np.testing.assert_array_equal(problem.fn(X[::7]), expected[::7])


def test_compiled_functions_reach_their_optima():
    for name in [*DEFINITIONS, *SCALABLE]:
        problem = problems.get(name)
        assert problem(np.asarray(problem.minimiser)) == pytest.approx(problem.optimum, rel=1e-15, abs=1e-15), name


def test_numpy_order_sums_are_ndarray_sums():
    rng = np.random.default_rng(3)
    for n in range(1, NUMPY_SUM_MAX + 1):
        rows = rng.normal(size=(20, n)) * np.exp(rng.uniform(-30, 30, (20, n)))
        rows[0] = -0.0
        sums = rows.sum(axis=-1)
        flat = rows.reshape(-1)
        for r in range(len(rows)):
            assert numpy_sum(flat, r * n, n) == sums[r], (n, r)
        assert math.copysign(1.0, numpy_sum(flat, 0, n)) == math.copysign(1.0, sums[0])


def test_numpy_order_column_sums_are_ndarray_sums():
    """All columns at once (the horizon kernel's sums over zones and stages), as numpy_sum and ndarray.sum add."""
    rng = np.random.default_rng(3)
    acc, out = np.empty((8, 7)), np.empty(7)
    for n in range(1, NUMPY_SUM_MAX + 1):
        columns = rng.normal(size=(n, 7)) * np.exp(rng.uniform(-30, 30, (n, 7)))
        columns[:, 0] = -0.0
        numpy_column_sums(columns, n, out, acc)
        rows = np.ascontiguousarray(columns.T)
        np.testing.assert_array_equal(out, rows.sum(axis=-1))
        np.testing.assert_array_equal(out, [numpy_sum(rows.reshape(-1), i * n, n) for i in range(7)])
        assert np.array_equal(np.signbit(out), np.signbit(rows.sum(axis=-1)))
