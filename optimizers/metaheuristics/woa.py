"""Whale Optimization Algorithm (WOA), exactly as its authors' MATLAB code runs it.

Mirjalili, S. & Lewis, A. "The Whale Optimization Algorithm." Advances in
Engineering Software 95, 51-67 (2016), doi:10.1016/j.advengsoft.2016.01.008.
Code: github.com/alimirjalili/WOA, ``WOA.m`` (commit ede99e0, "demo 1.0").

With the code's counter t = 0 .. T-1, ``a = 2 - t (2/T)`` (2 down to 2/T) and
``a2 = -1 + t (-1/T)`` (-1 down to -2 + 1/T). Every whale draws four scalars
r1, r2, u, p and takes ``A = 2 a r1 - a``, ``C = 2 r2``, ``l = (a2 - 1) u + 1``
(so l lies in [a2, 1]) and ``b = 1``; then, coordinate by coordinate:

- p < 0.5 and |A| >= 1, search for prey (Eqs. 2.7-2.8): a random whale k is drawn
  *for every coordinate*, ``X_ij = X_kj - A |C X_kj - X_ij|``;
- p < 0.5 and |A| < 1, encircling (Eqs. 2.1-2.2): ``X_ij = L_j - A |C L_j - X_ij|``;
- p >= 0.5, the spiral (Eq. 2.5): ``X_ij = |L_j - X_ij| e^{b l} cos(2 pi l) + L_j``.

``|A|`` is the test for that whale's scalar A (not a vector norm). L is the
leader: the best point ever evaluated (strict ``<``), starting at
``zeros(1, dim)`` with score ``inf``, never reset. No greedy selection.

The update is *in place*: WOA.m overwrites ``Positions`` whale by whale, so in
the search branch ``X_kj`` is whale k's *new* coordinate when k < i (it has
already moved this iteration) and its old one otherwise (k >= i; for k = i the
coordinate has not been overwritten yet). Coordinates never interact, and only
the search branch reads other whales, so the dependency is a forest per
coordinate, each whale pointing at one of lower index. :func:`in_place_search`
resolves it exactly without a loop over whales: it recomputes, all at once,
only the searching coordinates whose source moved earlier in the sweep, until
nothing changes. After round d every chain of length <= d is final, so it stops
after the longest copy chain (a handful of rounds, at most N), and the unique
fixed point of an acyclic system is the sequential result, bit for bit.

Evaluation count: WOA.m evaluates at the top of its loop, so the last move is
never evaluated and T iterations cost N T. As in ``gwo.py``, ``init`` is the
initial population plus the first sweep, and step t is the move of t - 1 followed
by the next sweep: N evaluations at initialisation and N per iteration, with
``trace[:, :T]`` equal to WOA.m's ``Convergence_curve`` (15,030 for 30 x 500).
Positions are clipped at the top of the sweep (before evaluation), as the code.

Tiny populations: at N = 1 the random whale is always the whale itself.
Random numbers are drawn in a fixed order with the code's distributions, the
whale index for every (whale, coordinate) whether or not it is used.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from optimizers.base import Optimizer
from optimizers.metaheuristics import fused
from optimizers.metaheuristics.common import Leader, scan
from optimizers.registry import register


@dataclasses.dataclass
class WOAState:
    """Positions (R, N, D) as last evaluated, and the leader."""

    x: np.ndarray
    leader: Leader


def schedules(t: int, T: int) -> tuple[float, float]:
    """``a = 2 - t (2/T)`` and ``a2 = -1 + t (-1/T)`` (WOA.m), t = 0 .. T-1."""
    return 2 - t * (2 / T), -1 + t * (-1 / T)


def encircling(leader, x, A, C):
    """Eqs. (2.1)-(2.2): X = L - A |C L - X| (in place in one array)."""
    out = np.multiply(C, leader)
    np.subtract(out, x, out=out)
    np.abs(out, out=out)
    np.multiply(A, out, out=out)
    return np.subtract(leader, out, out=out)


def searching(prey, x, A, C):
    """Eqs. (2.7)-(2.8): X = X_rand - A |C X_rand - X|."""
    return prey - A * np.abs(C * prey - x)


def spiral(leader, x, l, b: float):
    """Eq. (2.5): X = |L - X| e^{b l} cos(2 pi l) + L, in WOA.m's order of operations (in place)."""
    out = np.subtract(leader, x)
    np.abs(out, out=out)
    np.multiply(out, np.exp(b * l), out=out)
    np.multiply(out, np.cos(l * 2 * np.pi), out=out)
    return np.add(out, leader, out=out)


def in_place_search(x, moved, k, search, A, C):
    """Eq. (2.8) over WOA.m's in-place sweep, without a loop over whales.

    ``x`` (R, N, D) are the positions before the sweep, ``moved`` the positions
    every whale takes where it does not search, ``k`` (R, N, D) the random whale
    of each coordinate and ``search`` (R, N, 1) where the whale searches. Whale
    i's source coordinate is ``moved``'s if k < i (already overwritten by the
    sweep) and ``x``'s otherwise. Only the searching whales are computed; with
    none, ``moved`` itself is returned (else a new array).
    """
    R, N, D = x.shape
    rows = np.flatnonzero(search)  # the searching whales, as flat (run, whale) indices
    if not len(rows):
        return moved
    new = moved.copy()
    line, start = new.reshape(-1), (rows - rows % N)[:, None]  # row of whale 0 of the same run
    cols = np.arange(D)
    prey = x.reshape(-1)[(start + k.reshape(R * N, D)[rows]) * D + cols]  # X_kj, before the sweep
    A, C = A.reshape(-1)[rows][:, None], C.reshape(-1)[rows][:, None]
    own = x.reshape(R * N, D)[rows]
    searched = searching(prey, own, A, C)
    new.reshape(R * N, D)[rows] = searched
    # The searching coordinates whose source whale moved earlier in the sweep (k < i): recompute
    # them from the new positions until nothing changes.
    late = k.reshape(R * N, D)[rows] < (rows % N)[:, None]
    m, j = np.nonzero(late)
    if not len(m):
        return new
    flat = rows[m] * D + j
    src = (start[m, 0] + k.reshape(-1)[flat]) * D + j
    A, C, own = A[m, 0], C[m, 0], own[m, j]
    for _ in range(N):  # a copy chain visits whales of decreasing index: at most N - 1 links
        value = searching(line[src], own, A, C)
        if np.array_equal(value, line[flat], equal_nan=True):
            break
        line[flat] = value
    return new


@register("WOA")
@dataclasses.dataclass(frozen=True)
class WOA(Optimizer):
    """Whale Optimization Algorithm (Mirjalili & Lewis 2016), faithful to ``WOA.m``.

    Parameters
    ----------
    b : spiral shape constant of Eq. (2.5), 1.
    p_spiral : probability of the spiral branch (the code: p >= 0.5), 0.5.
    """

    version = "1"
    accepts_initial = True

    b: float = 1.0
    p_spiral: float = 0.5

    def init(self, ctx) -> WOAState:
        x = ctx.initial_population(ctx.rng.uniform(ctx.lower, ctx.upper, ctx.pop_size, ctx.dim))
        return self.sweep(ctx, x, Leader.unset(ctx.n_runs, ctx.dim))

    def step(self, ctx, s: WOAState) -> WOAState:
        a, a2 = schedules(ctx.t - 1, ctx.T)
        N, D = ctx.pop_size, ctx.dim
        r1, r2, u, p = (ctx.rng.random(N, 1) for _ in range(4))
        k = ctx.rng.integers(0, N, N, D)
        A = 2 * a * r1 - a
        C = 2 * r2
        l = (a2 - 1) * u + 1
        shrinking = p < 1 - self.p_spiral
        x = fused.woa_sweep(s.x, s.leader.pos, A, C, l, self.b, shrinking, shrinking & (np.abs(A) >= 1), k)
        return self.sweep(ctx, x, s.leader)

    def reference_sweep(self, s: WOAState, A, C, l, shrinking, k) -> np.ndarray:
        """The sweep of :meth:`step` in NumPy (:func:`spiral`, :func:`encircling`, :func:`in_place_search`): the
        definition that ``fused.woa_sweep`` computes whale by whale, the same numbers."""
        L = s.leader.pos[:, None, :]
        moved = spiral(L, s.x, l, self.b)
        np.copyto(moved, encircling(L, s.x, A, C), where=shrinking)
        return in_place_search(s.x, moved, k, shrinking & (np.abs(A) >= 1), A, C)

    @staticmethod
    def sweep(ctx, x, leader: Leader) -> WOAState:
        """The top of WOA.m's loop: clip, evaluate, update the leader."""
        x = ctx.clip(x)
        fit = ctx.evaluate(x)
        return WOAState(x, scan(leader, fit, x))
