"""Dung Beetle Optimizer (DBO), exactly as its authors' MATLAB code runs it.

Xue, J. & Shen, B. "Dung beetle optimizer: a new meta-heuristic algorithm for
global optimization." J. Supercomputing 79, 7305-7336 (2023),
doi:10.1007/s11227-022-04959-6. Code: github.com/Lancephil/Dung-Beetle-Optimizer,
``Matlab/DBO.m`` ("Programmed by Jian-kai Xue, Updated 28 Nov. 2022").

The population is split by index into four roles (6/6/7/11 at N = 30):
ball-rolling beetles (Eqs. 1-2), brood balls (Eqs. 3-4), small foraging beetles
(Eqs. 5-6) and thieves (Eq. 7). Every update starts from the personal best
``pX``, and one iteration runs, in the code's order:

1. the worst position ``X^w`` of the current *trial* array, one obstacle draw;
2. rolling (Eq. 1) or dancing (Eq. 2), clamped and evaluated;
3. the local best ``X*`` of the trial array, right after rolling;
4. the boxes ``[X*(1-R), X*(1+R)]`` (Eq. 3) and ``[X^b(1-R), X^b(1+R)]`` (Eq. 5),
   ``R = 1 - t/T``, each clamped to the domain;
5. breeding (Eq. 4), foraging (Eq. 6) and stealing (Eq. 7), clamped, evaluated;
6. strict greedy selection per beetle (trial replaces its personal best only if
   strictly better), then the global best ``X^b``.

Deliberate choices, each the code's behaviour with the paper-intent reading as
a parameter:

- ``shared_obstacle_draw``: one obstacle draw r2 per iteration for all rollers
  (code) or one per beetle (the paper's Algorithm 1).
- ``dance_exclusion``: θ is drawn on {1°, ..., 180°} and the code's exclusion of
  0, π/2, π never takes effect (tan 90° = 1.6e16 sends moving coordinates to the
  bound); True leaves a beetle in place at 90° and 180° as the paper intends.
- ``leaders_from_trials``: the worst and ``X*`` come from the trial arrays
  (code); False takes them from the personal bests, with the rollers' greedy
  improvements merged in before ``X*`` is chosen.
- ``swap_inverted_bounds``: where ``X*_j < 0`` the box of Eq. 3 is inverted and
  the code's lower-then-upper clamp puts every brood ball at ``Ub*``; True swaps
  the two ends first.
- ``roles``: the code hard-codes rows 1..6, 7..12, 13..19, 20..N, which only
  makes sense at N = 30. We scale the 6:6:7:11 proportions: the boundaries are
  ``round(N * 6/30)``, ``round(N * 12/30)``, ``round(N * 19/30)`` (MATLAB's
  round-half-away), identical to the code at N = 30.

Random numbers are drawn in a fixed order with the distributions of the code
(MATLAB's draw order is not reproduced; it cannot be, and it does not matter).
Evaluations: N at initialisation and N per iteration (15,030 for 30 x 500).
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

from optimizers.base import Optimizer
from optimizers.metaheuristics import fused
from optimizers.metaheuristics.common import Leader, greedy, matlab_round, pick
from optimizers.registry import register


@dataclasses.dataclass
class DBOState:
    """Arrays shaped (R, N, D) / (R, N) / (R, D) / (R,)."""

    x: np.ndarray  # trial positions (feed the next worst and X*)
    fit: np.ndarray  # trial fitness
    pX: np.ndarray  # personal bests x_i(t)
    pFit: np.ndarray
    XX: np.ndarray  # the previous iteration's personal bests x_i(t-1)
    bestX: np.ndarray  # global best X^b
    fMin: np.ndarray


@functools.lru_cache(maxsize=64)
def role_bounds(pop_size: int, roles: tuple) -> tuple[int, int, int]:
    """Ends of the rolling, breeding and foraging rows for a population of N.

    The role proportions are scaled to N and the cumulative boundaries rounded;
    thieves take the rest. ``roles=(6, 6, 7, 11)`` gives (6, 12, 19) at N = 30.
    Cached: the same for every iteration of a run.
    """
    share = np.cumsum(roles)[:3] / np.sum(roles)
    n1, n2, n3 = matlab_round(pop_size * share)
    return int(n1), int(n2), int(n3)


def rolling(pX, XX, worst, alpha, b: float, k: float):
    """Eq. (1): x(t+1) = x(t) + α k x(t-1) + b |x(t) - X^w|, as (pX + b |pX - X^w|) + (α k) XX, in place."""
    out = np.subtract(pX, worst)
    np.abs(out, out=out)
    np.multiply(b, out, out=out)
    np.add(pX, out, out=out)
    return np.add(out, np.multiply(alpha * k, XX), out=out)


def dancing(pX, XX, theta):
    """Eq. (2): x(t+1) = x(t) + tan(θ) |x(t) - x(t-1)| (in place)."""
    out = np.subtract(pX, XX)
    np.abs(out, out=out)
    np.multiply(np.tan(theta), out, out=out)
    return np.add(pX, out, out=out)


def region(centre, R, ctx, swap: bool):
    """Eqs. (3)/(5): the box [centre (1-R), centre (1+R)] clamped to the domain."""
    lo = ctx.clip(centre * (1 - R))
    hi = ctx.clip(centre * (1 + R))
    if swap:
        lo, hi = np.minimum(lo, hi), np.maximum(lo, hi)
    return lo, hi


def breeding(local, pX, lo, hi, b1, b2):
    """Eq. (4): B_i(t+1) = X* + b1 (B_i - Lb*) + b2 (B_i - Ub*), summed as DBO.m does (in place)."""
    out = _pulls(pX, lo, hi, b1, b2)
    return np.add(local, out, out=out)


def _pulls(pX, lo, hi, c1, c2):
    """``c1 (pX - lo) + c2 (pX - hi)`` in two arrays (Eqs. 4 and 6)."""
    out, other = np.subtract(pX, lo), np.subtract(pX, hi)
    np.multiply(c1, out, out=out)
    np.multiply(c2, other, out=other)
    return np.add(out, other, out=out)


def foraging(pX, lo, hi, C1, C2):
    """Eq. (6): x(t+1) = x(t) + C1 (x(t) - Lb^b) + C2 (x(t) - Ub^b), summed as DBO.m does (in place)."""
    out = _pulls(pX, lo, hi, C1, C2)
    return np.add(pX, out, out=out)


def stealing(pX, local, best, g, S: float):
    """Eq. (7): x(t+1) = X^b + S g (|x(t) - X*| + |x(t) - X^b|), as DBO.m's ``g.*(...)./2`` (in place)."""
    out, other = np.subtract(pX, local), np.subtract(pX, best)
    np.abs(out, out=out)
    np.abs(other, out=other)
    np.add(out, other, out=out)
    np.multiply(g, out, out=out)
    np.multiply(out, S, out=out)
    return np.add(best, out, out=out)


@register("DBO")
@dataclasses.dataclass(frozen=True)
class DBO(Optimizer):
    """Dung Beetle Optimizer (Xue & Shen 2023), faithful to ``Matlab/DBO.m``.

    Parameters
    ----------
    b : deflection coefficient of Eq. (1), 0.3.
    k : default coefficient of Eq. (1), 0.1.
    S : stealing constant of Eq. (7), 0.5 (the code's ``./2``).
    p_dance : probability of meeting an obstacle (dancing, Eq. 2): r2 >= 0.9.
    p_negative : probability that the natural coefficient α is -1 (code: a <= 0.1).
    roles : proportions of rolling, breeding, foraging and stealing beetles.
    shared_obstacle_draw, dance_exclusion, leaders_from_trials,
    swap_inverted_bounds : see the module docstring (defaults = the code).
    """

    version = "1"
    accepts_initial = True

    b: float = 0.3
    k: float = 0.1
    S: float = 0.5
    p_dance: float = 0.1
    p_negative: float = 0.1
    roles: tuple = (6, 6, 7, 11)
    shared_obstacle_draw: bool = True
    dance_exclusion: bool = False
    leaders_from_trials: bool = True
    swap_inverted_bounds: bool = False

    def __post_init__(self):
        roles = tuple(self.roles)
        if len(roles) != 4 or min(roles) < 0 or sum(roles) <= 0:
            raise ValueError(f"roles must be four non-negative proportions, got {self.roles!r}")
        object.__setattr__(self, "roles", roles)

    # -- hooks that AEDBO's switches replace ---------------------------------

    def convergence_factor(self, t: int, T: int) -> float:
        """R = 1 - t/T, below Eq. (3)."""
        return 1.0 - t / T

    def role_bounds(self, ctx) -> tuple[int, int, int]:
        """Ends of the rolling, breeding and foraging rows at this iteration."""
        return role_bounds(ctx.pop_size, self.roles)

    # -- the algorithm --------------------------------------------------------

    def init(self, ctx) -> DBOState:
        x = ctx.initial_population(ctx.rng.uniform(ctx.lower, ctx.upper, ctx.pop_size, ctx.dim))
        return self.start(x, ctx.evaluate(x))

    @staticmethod
    def start(x, fit) -> DBOState:
        """The state after an initial population ``x`` with fitness ``fit``."""
        best = np.argmin(fit, axis=1)
        return DBOState(x=x, fit=fit, pX=x.copy(), pFit=fit.copy(), XX=x.copy(),
                        bestX=pick(x, best), fMin=fit[np.arange(len(best)), best])

    def step(self, ctx, s: DBOState) -> DBOState:
        n1, n2, n3 = self.role_bounds(ctx)
        R_factor = self.convergence_factor(ctx.t, ctx.T)
        x, fit = s.x.copy(), s.fit.copy()

        # Rolling (Eqs. 1-2), against the worst of the trial array.
        worst = pick(s.x, np.argmax(s.fit, axis=1)) if self.leaders_from_trials else pick(s.pX, np.argmax(s.pFit, axis=1))
        pX, XX = s.pX[:, :n1], s.XX[:, :n1]
        obstacle = ctx.rng.random(1 if self.shared_obstacle_draw else n1, 1) >= 1 - self.p_dance
        alpha = np.where(ctx.rng.random(n1, 1) > self.p_negative, 1.0, -1.0)
        degrees = ctx.rng.integers(1, 181, n1, 1)
        # dancing(pX, XX, degrees * pi / 180) where obstacle, else rolling(pX, XX, worst, alpha, b, k): compiled
        moved = fused.dbo_roll(pX, XX, worst, alpha, degrees, obstacle, self.b, self.k)
        if self.dance_exclusion:
            moved = np.where(obstacle & ((degrees == 90) | (degrees == 180)), pX, moved)
        x[:, :n1] = moved = ctx.clip(moved)
        fit[:, :n1] = ctx.evaluate(moved)  # the contiguous copy: the objective need not gather strided rows

        # The local best X* after rolling, and the two regions (Eqs. 3, 5).
        if self.leaders_from_trials:
            local = pick(x, np.argmin(fit, axis=1))
        else:
            merged = np.where(fit[:, :n1] < s.pFit[:, :n1], fit[:, :n1], s.pFit[:, :n1])
            pool_f = np.concatenate([merged, s.pFit[:, n1:]], axis=1)
            pool_x = np.concatenate([np.where((fit[:, :n1] < s.pFit[:, :n1])[..., None], x[:, :n1], pX), s.pX[:, n1:]], axis=1)
            local = pick(pool_x, np.argmin(pool_f, axis=1))
        lo_star, hi_star = region(local, R_factor, ctx, self.swap_inverted_bounds)
        lo_b, hi_b = region(s.bestX, R_factor, ctx, self.swap_inverted_bounds)

        # Breeding (Eq. 4), clamped to the spawning region: breeding(), compiled, written into x.
        pX, out = s.pX[:, n1:n2], x[:, n1:n2]
        b1, b2 = ctx.rng.random(n2 - n1, ctx.dim), ctx.rng.random(n2 - n1, ctx.dim)
        fused.dbo_pulled(np.broadcast_to(local[:, None, :], pX.shape), pX, lo_star, hi_star, b1, b2, out)
        ctx.clip(out, lo_star[:, None, :], hi_star[:, None, :], out=out)

        # Foraging (Eq. 6): C1 one normal scalar per beetle, C2 uniform per coordinate: foraging(), compiled.
        pX, out = s.pX[:, n2:n3], x[:, n2:n3]
        C1, C2 = ctx.rng.normal(n3 - n2, 1), ctx.rng.random(n3 - n2, ctx.dim)
        ctx.clip(fused.dbo_pulled(pX, pX, lo_b, hi_b, C1, C2, out), out=out)

        # Stealing (Eq. 7), around the global best: stealing(), compiled.
        pX, out = s.pX[:, n3:], x[:, n3:]
        g = ctx.rng.normal(ctx.pop_size - n3, ctx.dim)
        ctx.clip(fused.dbo_steal(pX, local, s.bestX, g, self.S, out), out=out)
        fit[:, n1:] = ctx.evaluate(x[:, n1:])

        return self.select(x, fit, s)

    @staticmethod
    def select(x, fit, s: DBOState) -> DBOState:
        """Strict greedy selection per beetle, then the global best (end of DBO.m's loop)."""
        pX, pFit, best = greedy(x, fit, s.pX, s.pFit, Leader(s.bestX, s.fMin))
        return DBOState(x=x, fit=fit, pX=pX, pFit=pFit, XX=s.pX, bestX=best.pos, fMin=best.score)
