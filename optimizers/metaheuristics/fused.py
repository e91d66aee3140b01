"""Elementwise update rules compiled into one pass (numba): the same numbers as their NumPy forms.

An update such as GWO's Eq. (3.7) is some twenty NumPy operations over (R, N, D) arrays, each a
pass through memory; compiled, it is one pass with the same IEEE operations per number in the same
order (numba's default ``fastmath=False``: no fused multiply-adds, no reassociation). Each kernel
names the NumPy function it mirrors, which stays the readable definition and the reference the
kernel is tested against bit for bit (``tests/test_fused_updates.py``). ``np.minimum(a, b)`` and
``np.maximum(a, b)`` are :func:`_minimum` and :func:`_maximum`: NaN if either is NaN, and ``b`` when
the two compare equal (so -0.0 and 0.0 come out as NumPy gives them).
"""

from __future__ import annotations

import numba
import numpy as np

_compiled = numba.njit(cache=True, error_model="numpy", nogil=True)


@_compiled
def _minimum(a, b):
    """``np.minimum(a, b)`` of two numbers."""
    return a if a < b or a != a else b


@_compiled
def _maximum(a, b):
    """``np.maximum(a, b)`` of two numbers."""
    return a if a > b or a != a else b


@_compiled
def _gwo_hunting(x, alpha, beta, delta, a, r1, r2, out):
    R, N, D = x.shape
    twice_a = 2 * a
    for r in range(R):
        for i in range(N):
            for d in range(D):
                X = x[r, i, d]
                total = 0.0
                for k in range(3):
                    L = alpha[r, d] if k == 0 else (beta[r, d] if k == 1 else delta[r, d])
                    pull = abs(2.0 * r2[r, k, i, d] * L - X)  # |C X_k - X|, C = 2 r2
                    A = twice_a * r1[r, k, i, d] - a
                    moved = L - A * pull  # X_k - A D_k
                    total = moved if k == 0 else total + moved
                out[r, i, d] = total / 3.0


def gwo_hunting(x, alpha, beta, delta, a: float, r1, r2) -> np.ndarray:
    """:func:`optimizers.metaheuristics.gwo.hunting` compiled: x (R, N, D), leaders (R, D), r1/r2 (R, 3, N, D)."""
    out = np.empty(x.shape)
    _gwo_hunting(x, alpha, beta, delta, float(a), r1, r2, out)
    return out


@_compiled
def _pso_move(v, x, pbest, gbest, w, c1, c2, r1, r2, v_max, new_v, new_x):
    R, N, D = x.shape
    for r in range(R):
        for i in range(N):
            for d in range(D):
                X = x[r, i, d]
                u = w * v[r, i, d] + (c1 * r1[r, i, d]) * (pbest[r, i, d] - X)
                u = u + (c2 * r2[r, i, d]) * (gbest[r, d] - X)
                u = _maximum(_minimum(u, v_max[d]), -v_max[d])
                new_v[r, i, d] = u
                new_x[r, i, d] = X + u


def pso_move(v, x, pbest, gbest, w: float, c1: float, c2: float, r1, r2, v_max) -> tuple[np.ndarray, np.ndarray]:
    """``(v', x + v')``: :func:`optimizers.metaheuristics.pso.velocity` compiled, and the move.

    v, x, pbest, r1, r2 (R, N, D); gbest (R, D); v_max (D,).
    """
    new_v, new_x = np.empty(x.shape), np.empty(x.shape)
    _pso_move(v, x, pbest, gbest, float(w), float(c1), float(c2), r1, r2,
              np.ascontiguousarray(np.broadcast_to(v_max, x.shape[-1]), dtype=float), new_v, new_x)
    return new_v, new_x


@_compiled
def _woa_sweep(x, leader, A, C, l, b, shrinking, search, k, out):
    R, N, D = x.shape
    for r in range(R):
        for i in range(N):
            a_, c_ = A[r, i, 0], C[r, i, 0]
            if not shrinking[r, i, 0]:  # spiral(), Eq. (2.5)
                grow, turn = np.exp(b * l[r, i, 0]), np.cos(l[r, i, 0] * 2 * np.pi)
                for d in range(D):
                    out[r, i, d] = abs(leader[r, d] - x[r, i, d]) * grow * turn + leader[r, d]
            elif not search[r, i, 0]:  # encircling(), Eqs. (2.1)-(2.2)
                for d in range(D):
                    out[r, i, d] = leader[r, d] - a_ * abs(c_ * leader[r, d] - x[r, i, d])
            else:  # searching(), Eqs. (2.7)-(2.8), from whale k's coordinate as the sweep has left it
                for d in range(D):
                    j = k[r, i, d]
                    prey = out[r, j, d] if j < i else x[r, j, d]
                    out[r, i, d] = prey - a_ * abs(c_ * prey - x[r, i, d])


def woa_sweep(x, leader, A, C, l, b: float, shrinking, search, k) -> np.ndarray:
    """WOA.m's in-place sweep compiled, whale by whale: :func:`~optimizers.metaheuristics.woa.spiral`,
    :func:`~optimizers.metaheuristics.woa.encircling` where ``shrinking``, and
    :func:`~optimizers.metaheuristics.woa.in_place_search` where ``search``.

    x (R, N, D), leader (R, D), A, C, l (R, N, 1), masks (R, N, 1), k (R, N, D) the random whales.
    """
    out = np.empty(x.shape)
    _woa_sweep(x, leader, A, C, l, float(b), shrinking, search, k, out)
    return out
