"""Compiled twins of the Table 1 functions: NumPy's bits without NumPy's per-call cost.

The NumPy forms in :mod:`problems.classical` are the definitions. On the few points an optimizer
evaluates at a time (HHO's dives: one point per run), each of them costs 5-45 µs of NumPy calls
whatever the size, more than the arithmetic; on a whole population the scalable f1-f7 make one
pass instead of two to six (their sines and cosines, the C library's, stay the cost of f5-f7). Each kernel here does the same IEEE operations in the
same order as its NumPy form, point by point: ``x**2`` is ``x * x`` (NumPy's square), products and
sums associate as the Python expression does, every sum over an axis is :func:`numpy_sum` (NumPy's
pairwise order), products over an axis and ``cumsum`` run left to right as NumPy's do, a maximum is
NaN if any entry is, and ``exp``, ``sin`` and ``cos`` are the C library's, which is what NumPy's
float64 ufuncs call under the numerics profile (:mod:`harness.run.numerics`). The scalable
functions use their twin up to D = :data:`~problems.numpy_order.NUMPY_SUM_MAX` and their NumPy
form above it (where NumPy's pairwise sum splits the row). So a point has the same value on either path
(``tests/test_classical_kernels.py``, on random points, the box's corners and far outside it).
"""

from __future__ import annotations

import functools
import math

import numba
import numpy as np

from problems.numpy_order import NUMPY_SUM_MAX, numpy_sum

_jit = numba.njit(cache=True, error_model="numpy", nogil=True)


@_jit
def _foxholes(X, a, j, out):
    sixth = np.empty(a.shape[1])
    for p in range(X.shape[0]):
        for h in range(a.shape[1]):
            total = 0.0
            for i in range(X.shape[1]):
                d = X[p, i] - a[i, h]
                s = d * d
                total += s * s * s
            sixth[h] = 1.0 / (j[h] + (0.0 + total))
        out[p] = 1.0 / (1.0 / 500.0 + numpy_sum(sixth, 0, sixth.size))


@_jit
def _kowalik(X, a, b, b2, out):
    residual = np.empty(a.size)
    for p in range(X.shape[0]):
        x1, x2, x3, x4 = X[p, 0], X[p, 1], X[p, 2], X[p, 3]
        for i in range(a.size):
            r = a[i] - x1 * (b2[i] + b[i] * x2) / (b2[i] + b[i] * x3 + x4)
            residual[i] = r * r
        out[p] = numpy_sum(residual, 0, residual.size)


@_jit
def _goldstein_price(X, out):
    for p in range(X.shape[0]):
        x1, x2 = X[p, 0], X[p, 1]
        s = x1 + x2 + 1.0
        u = 2.0 * x1 - 3.0 * x2
        first = 1.0 + s * s * (19.0 - 14.0 * x1 + 3.0 * (x1 * x1) - 14.0 * x2 + 6.0 * x1 * x2 + 3.0 * (x2 * x2))
        second = 30.0 + u * u * (18.0 - 32.0 * x1 + 12.0 * (x1 * x1) + 48.0 * x2 - 36.0 * x1 * x2 + 27.0 * (x2 * x2))
        out[p] = first * second


@_jit
def _hartman(X, c, a, q, out):
    for p in range(X.shape[0]):
        total = 0.0
        for i in range(c.size):
            inner = 0.0
            for j in range(X.shape[1]):
                d = X[p, j] - q[i, j]
                inner += a[i, j] * (d * d)
            total += c[i] * math.exp(-(0.0 + inner))
        out[p] = -(0.0 + total)


@_jit
def _shekel(X, a, c, out):
    inverse = np.empty(c.size)
    for p in range(X.shape[0]):
        for i in range(c.size):
            squared = 0.0
            for j in range(X.shape[1]):
                d = X[p, j] - a[i, j]
                squared += d * d
            inverse[i] = 1.0 / ((0.0 + squared) + c[i])
        out[p] = -numpy_sum(inverse, 0, c.size)


@_jit
def _sphere(X, out):
    terms = np.empty(X.shape[1])
    for p in range(X.shape[0]):
        for i in range(X.shape[1]):
            terms[i] = X[p, i] * X[p, i]
        out[p] = numpy_sum(terms, 0, terms.size)


@_jit
def _schwefel_2_22(X, out):
    terms = np.empty(X.shape[1])
    for p in range(X.shape[0]):
        product = 1.0
        for i in range(X.shape[1]):
            terms[i] = abs(X[p, i])
            product *= terms[i]
        out[p] = numpy_sum(terms, 0, terms.size) + product


@_jit
def _schwefel_1_2(X, out):
    terms = np.empty(X.shape[1])
    for p in range(X.shape[0]):
        running = 0.0
        for i in range(X.shape[1]):
            running = X[p, i] if i == 0 else running + X[p, i]
            terms[i] = running * running
        out[p] = numpy_sum(terms, 0, terms.size)


@_jit
def _schwefel_2_21(X, out):
    for p in range(X.shape[0]):
        top, nan = 0.0, False
        for i in range(X.shape[1]):
            a = abs(X[p, i])
            top = a if a > top else top
            nan |= a != a
        out[p] = np.nan if nan else top


@_jit
def _schwefel_2_26(X, out):
    terms = np.empty(X.shape[1])
    for p in range(X.shape[0]):
        for i in range(X.shape[1]):
            x = X[p, i]
            terms[i] = -x * math.sin(math.sqrt(abs(x)))
        out[p] = numpy_sum(terms, 0, terms.size)


@_jit
def _ackley(X, out):
    squares, waves = np.empty(X.shape[1]), np.empty(X.shape[1])
    dim, turn = X.shape[1], 2.0 * np.pi
    for p in range(X.shape[0]):
        for i in range(dim):
            x = X[p, i]
            squares[i] = x * x
            waves[i] = math.cos(turn * x)
        radius = math.sqrt(numpy_sum(squares, 0, dim) / dim)
        out[p] = -20.0 * math.exp(-0.2 * radius) - math.exp(numpy_sum(waves, 0, dim) / dim) + 20.0 + np.e


@_jit
def _griewank(X, roots, out):
    squares = np.empty(X.shape[1])
    for p in range(X.shape[0]):
        product = 1.0
        for i in range(X.shape[1]):
            x = X[p, i]
            squares[i] = x * x
            product *= math.cos(x / roots[i])
        out[p] = numpy_sum(squares, 0, squares.size) / 4000.0 - product + 1.0


def _points(X) -> tuple[np.ndarray, tuple]:
    """``X`` (..., D) as contiguous float64 rows (n, D), and the shape of the values."""
    X = np.asarray(X, dtype=float)
    return np.ascontiguousarray(X.reshape(-1, X.shape[-1])), X.shape[:-1]


def compiled(kernel, *constants):
    """A vectorised ``fn(X) -> F`` from ``kernel(rows, *constants, out)``."""
    constants = tuple(np.ascontiguousarray(c, dtype=float) for c in constants)

    def fn(X):
        rows, shape = _points(X)
        out = np.empty(len(rows))
        kernel(rows, *constants, out)
        return out.reshape(shape)

    return fn


def foxholes(a, j):
    """Shekel's foxholes (f8), centres ``a`` (2, 25) and weights ``j``."""
    return compiled(_foxholes, a, j)


def kowalik(a, b):
    """Kowalik (f9), observations ``a`` at abscissae ``b``."""
    return compiled(_kowalik, a, b, np.asarray(b) ** 2)


def goldstein_price():
    """Goldstein-Price (f10)."""
    return compiled(_goldstein_price)


def hartman(c, a, p):
    """The Hartman family (f11, f12), weights ``c``, coefficients ``a``, centres ``p``."""
    return compiled(_hartman, c, a, p)


def shekel(a, c, m):
    """Shekel m (f13-f15), the first m centres ``a`` and widths ``c``."""
    return compiled(_shekel, a[:m], c[:m])


def scalable(kernel, definition, constants_of_dim=None):
    """A vectorised ``fn(X) -> F`` for a function of any D: ``kernel(rows, *constants, out)`` (compiled, the
    constants ``constants_of_dim(D)`` made once per D) up to D = NUMPY_SUM_MAX, ``definition`` (its NumPy
    form) above."""
    constants = functools.lru_cache(maxsize=8)(lambda D: () if constants_of_dim is None else constants_of_dim(D))

    def fn(X):
        rows, shape = _points(X)
        D = rows.shape[1]
        if not 1 <= D <= NUMPY_SUM_MAX:
            return definition(np.asarray(X, dtype=float))
        out = np.empty(len(rows))
        kernel(rows, *constants(D), out)
        return out.reshape(shape)

    return fn


def sphere(definition):
    """f1 (Sphere); ``definition`` its NumPy form."""
    return scalable(_sphere, definition)


def schwefel_2_22(definition):
    """f2 (Schwefel 2.22)."""
    return scalable(_schwefel_2_22, definition)


def schwefel_1_2(definition):
    """f3 (Schwefel 1.2)."""
    return scalable(_schwefel_1_2, definition)


def schwefel_2_21(definition):
    """f4 (Schwefel 2.21)."""
    return scalable(_schwefel_2_21, definition)


def schwefel_2_26(definition):
    """f5 (Schwefel 2.26)."""
    return scalable(_schwefel_2_26, definition)


def ackley(definition):
    """f6 (Ackley)."""
    return scalable(_ackley, definition)


def griewank(definition):
    """f7 (Griewank): the divisors sqrt(i), i = 1..D, as NumPy computes them."""
    return scalable(_griewank, definition, lambda D: (np.sqrt(np.arange(1, D + 1)),))
