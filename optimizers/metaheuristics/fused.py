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


@_compiled
def _foa_osphresis(X_axis, Y_axis, u, v, FR, X, Y, S):
    R, N, D = X.shape
    spread = 2 * FR
    for r in range(R):
        for i in range(N):
            for d in range(D):
                x = X_axis[r, d] + spread * u[r, i, d] - FR
                y = Y_axis[r, d] + spread * v[r, i, d] - FR
                X[r, i, d], Y[r, i, d] = x, y
                S[r, i, d] = 1 / np.sqrt(x * x + y * y)


def foa_osphresis(X_axis, Y_axis, u, v, FR: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(X, Y, S)``: :func:`~optimizers.metaheuristics.foa.flight` of both axes with the uniforms u, v
    (R, N, D) and :func:`~optimizers.metaheuristics.foa.smell_judgement`, compiled; axes (R, D)."""
    X, Y, S = (np.empty(u.shape) for _ in range(3))
    _foa_osphresis(X_axis, Y_axis, u, v, float(FR), X, Y, S)
    return X, Y, S


@_compiled
def _ssa_scouting(pX, index, pFit, bestX, fMin, worst, fWorst, beta, K, out):
    R, n, D = out.shape
    for r in range(R):
        for i in range(n):
            row, f = index[r, i], pFit[r, i]
            if f > fMin[r]:  # at the edge: towards X_best
                for d in range(D):
                    out[r, i, d] = bestX[r, d] + beta[r, i, d] * abs(pX[r, row, d] - bestX[r, d])
            else:  # at the centre: away from X^w
                gap = f - fWorst[r] + 1e-50
                if gap != gap:
                    gap = -np.inf
                k = K[r, i, 0]
                for d in range(D):
                    out[r, i, d] = pX[r, row, d] + k * abs(pX[r, row, d] - worst[r, d]) / gap


def ssa_scouting(pX, index, pFit, bestX, fMin, worst, fWorst, beta, K) -> np.ndarray:
    """:func:`~optimizers.metaheuristics.ssa.scouting` of the sparrows ``index`` (R, n) compiled, with
    their rows of ``pX`` (R, N, D) gathered as it goes: pFit (R, n), bestX and worst (R, D), fMin and
    fWorst (R,), beta (R, n, D), K (R, n, 1)."""
    out = np.empty((*index.shape, pX.shape[-1]))
    _ssa_scouting(pX, index, pFit, bestX, fMin, worst, fWorst, beta, K, out)
    return out


@_compiled
def _dbo_roll(pX, XX, worst, alpha, degrees, obstacle, b, k, out):
    R, n, D = out.shape
    shared = obstacle.shape[1] == 1
    for r in range(R):
        for i in range(n):
            if obstacle[r, 0 if shared else i, 0]:  # dancing(), Eq. (2)
                slope = np.tan(degrees[r, i, 0] * np.pi / 180)
                for d in range(D):
                    out[r, i, d] = pX[r, i, d] + slope * abs(pX[r, i, d] - XX[r, i, d])
            else:  # rolling(), Eq. (1)
                pull = alpha[r, i, 0] * k
                for d in range(D):
                    out[r, i, d] = (pX[r, i, d] + b * abs(pX[r, i, d] - worst[r, d])) + pull * XX[r, i, d]


def dbo_roll(pX, XX, worst, alpha, degrees, obstacle, b: float, k: float) -> np.ndarray:
    """DBO's rollers compiled: :func:`~optimizers.metaheuristics.dbo.dancing` where ``obstacle`` (R, 1 or n, 1),
    else :func:`~optimizers.metaheuristics.dbo.rolling`. pX, XX (R, n, D), worst (R, D), alpha and the
    dance's ``degrees`` (R, n, 1)."""
    out = np.empty(pX.shape)
    _dbo_roll(pX, XX, worst, alpha, degrees, obstacle, float(b), float(k), out)
    return out


@_compiled
def _dbo_pulled(base, pX, lo, hi, c1, c2, out):
    R, n, D = out.shape
    per_beetle = c1.shape[2] == 1
    for r in range(R):
        for i in range(n):
            for d in range(D):
                X = pX[r, i, d]
                out[r, i, d] = base[r, i, d] + (c1[r, i, 0 if per_beetle else d] * (X - lo[r, d]) + c2[r, i, d] * (X - hi[r, d]))


def dbo_pulled(base, pX, lo, hi, c1, c2, out) -> np.ndarray:
    """``base + (c1 (pX - lo) + c2 (pX - hi))`` into ``out`` (R, n, D): DBO's breeding (Eq. 4, base X*) and
    foraging (Eq. 6, base pX), :func:`~optimizers.metaheuristics.dbo.breeding` and
    :func:`~optimizers.metaheuristics.dbo.foraging` compiled. base, pX (R, n, D) (base may be broadcast),
    lo, hi (R, D), c1 (R, n, 1 or D), c2 (R, n, D)."""
    _dbo_pulled(base, pX, lo, hi, c1, c2, out)
    return out


@_compiled
def _dbo_steal(pX, local, best, g, S, out):
    R, n, D = out.shape
    for r in range(R):
        for i in range(n):
            for d in range(D):
                X = pX[r, i, d]
                out[r, i, d] = best[r, d] + (g[r, i, d] * (abs(X - local[r, d]) + abs(X - best[r, d]))) * S


def dbo_steal(pX, local, best, g, S: float, out) -> np.ndarray:
    """:func:`~optimizers.metaheuristics.dbo.stealing` compiled into ``out`` (R, n, D): local, best (R, D)."""
    _dbo_steal(pX, local, best, g, float(S), out)
    return out


@_compiled
def _hho_jumps(S, u, v, diving, sigma, exponent, scale, out):
    R, N, D = out.shape
    for r in range(R):
        for i in range(N):
            if diving[r, i]:
                for d in range(D):
                    step = (u[r, i, d] * sigma) / abs(v[r, i, d]) ** exponent
                    out[r, i, d] = S[r, i, d] * (step if scale == 1 else scale * step)
            else:
                out[r, i] = 0.0


def hho_jumps(S, u, v, diving, beta: float, scale: float, sigma: float) -> np.ndarray:
    """HHO's S ∘ LF(D) (Eq. 8) for the ``diving`` hawks (R, N), 0 for the others: the plan's
    ``S * levy_flight(u, v, beta, scale)`` (:func:`~optimizers.metaheuristics.hho.levy_flight`, σ given)
    compiled, S, u, v (R, N, D)."""
    out = np.empty(S.shape)
    _hho_jumps(S, u, v, diving, float(sigma), 1 / beta, float(scale), out)
    return out
