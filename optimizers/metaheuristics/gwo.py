"""Grey Wolf Optimizer (GWO), exactly as its authors' MATLAB code runs it.

Mirjalili, S., Mirjalili, S. M. & Lewis, A. "Grey Wolf Optimizer." Advances in
Engineering Software 69, 46-61 (2014), doi:10.1016/j.advengsoft.2013.12.007.
Code: github.com/alimirjalili/GWO, ``GWO.m`` (commit addb3d0, "version 1.0").

Every wolf is pulled towards the three leaders α, β, δ (Eqs. 3.3-3.7):

    A = 2 a r1 - a,  C = 2 r2,  D_k = |C X_k - X|,  X_k' = X_k - A D_k,
    X(t+1) = (X_α' + X_β' + X_δ') / 3,

with r1, r2 fresh for every (wolf, coordinate, leader): six uniforms per
coordinate. ``a = 2 - l (2 / T)`` with the code's counter ``l = 0 .. T-1``, so
``a`` runs from 2 down to 2/T and never reaches 0. There is no greedy selection:
every wolf moves every iteration.

The leaders are GWO.m's bookkeeping, not a sort of the population: during the
evaluation sweep, wolf by wolf,

    if f < α_score:                       α = wolf
    if f > α_score and f < β_score:       β = wolf
    if f > α_score, f > β_score, f < δ_score: δ = wolf

so a new α does not demote the old α to β, β and δ start at ``zeros(1, dim)``
with score ``inf``, and all three persist across iterations (they are never
re-evaluated or reset). This sequential scan has an exact vectorised equivalent
(:func:`hierarchy`): α is a strict running minimum; wolf i becomes β iff
``α_{i-1} < f_i < β_{i-1}`` and δ iff ``f_i > β_{i-1}`` and ``f_i < δ_{i-1}``
(checked against ``α_{i-1}`` too), where ``·_{i-1}`` is the record just before
wolf i is scanned — a running minimum of the admissible values. Each leader is
then the first wolf attaining its minimum, if that is strictly below the old
score.

Evaluation count. GWO.m evaluates at the *top* of its loop (clip, evaluate,
update leaders) and then moves, so its T iterations spend N T evaluations and
the positions of the last move are never evaluated. Here ``init`` is the
initial population plus the code's first sweep (l = 0), and step t is the
move of iteration l = t - 1 followed by the sweep at the top of iteration l = t.
So the harness sees N evaluations at initialisation and N per iteration
(N (T + 1) = 15,030 for 30 x 500, against the code's 15,000), ``trace[:, :T]``
is GWO.m's ``Convergence_curve`` and ``trace[:, T]`` also scores the last move.

Tiny populations: with N = 1 or 2 the δ (and at first β) leader can stay at the
code's initial zeros, so wolves are pulled towards the origin; that is GWO.m's
behaviour and is kept. Random numbers are drawn in a fixed order with the code's
distributions (MATLAB's own stream is not reproduced).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from optimizers.base import Optimizer
from optimizers.metaheuristics import fused
from optimizers.metaheuristics.common import Leader, scan
from optimizers.registry import register


@dataclasses.dataclass
class GWOState:
    """Positions (R, N, D) as last evaluated, and the three leaders."""

    x: np.ndarray
    alpha: Leader
    beta: Leader
    delta: Leader


def held_before_each(leader: Leader, candidates) -> np.ndarray:
    """(R, N): the score a sequential scan holds just before it reaches each wolf."""
    seen = np.concatenate([leader.score[:, None], candidates[:, :-1]], axis=1)
    return np.minimum.accumulate(seen, axis=1)


def hierarchy(fit, x, alpha: Leader, beta: Leader, delta: Leader) -> tuple[Leader, Leader, Leader]:
    """GWO.m's sequential α/β/δ update over one evaluation sweep, vectorised exactly."""
    alpha_before = held_before_each(alpha, fit)
    beta_candidates = np.where(fit > alpha_before, fit, np.inf)
    beta_before = held_before_each(beta, beta_candidates)
    delta_candidates = np.where((fit > alpha_before) & (fit > beta_before), fit, np.inf)
    return scan(alpha, fit, x), scan(beta, beta_candidates, x), scan(delta, delta_candidates, x)


def coefficient_a(l: int, T: int) -> float:
    """``a = 2 - l (2 / T)`` (GWO.m), l = 0 .. T-1: from 2 down to 2/T."""
    return 2 - l * (2 / T)


def encircling(leader, x, a: float, r1, r2, scratch=None):
    """Eqs. (3.3)-(3.6): X_k' = X_k - A |C X_k - X| with A = 2 a r1 - a, C = 2 r2.

    Computed in place in two arrays (``scratch``, if given, is the second), the same
    operations in the same order as the formula.
    """
    pull = np.multiply(2, r2)  # C
    np.multiply(pull, leader, out=pull)
    np.subtract(pull, x, out=pull)
    np.abs(pull, out=pull)
    A = np.multiply(2 * a, r1, out=scratch)
    np.subtract(A, a, out=A)
    np.multiply(A, pull, out=pull)
    return np.subtract(leader, pull, out=pull)


def hunting(x, alpha, beta, delta, a: float, r1, r2):
    """Eq. (3.7): the mean of the three pulls, r1/r2 stacked (α, β, δ) on axis 1.

    The definition; :meth:`GWO.step` runs its compiled form, ``fused.gwo_hunting`` (the same numbers).
    """
    scratch = np.empty(x.shape)
    x1 = encircling(alpha[:, None, :], x, a, r1[:, 0], r2[:, 0], scratch)
    x2 = encircling(beta[:, None, :], x, a, r1[:, 1], r2[:, 1], scratch)
    np.add(x1, x2, out=x1)
    np.add(x1, encircling(delta[:, None, :], x, a, r1[:, 2], r2[:, 2], scratch), out=x1)
    return np.divide(x1, 3, out=x1)  # (x1 + x2 + x3) / 3


@register("GWO")
@dataclasses.dataclass(frozen=True)
class GWO(Optimizer):
    """Grey Wolf Optimizer (Mirjalili et al. 2014), faithful to ``GWO.m``.

    GWO has no parameters besides the population size and the iteration budget
    (``a`` is the code's schedule, :func:`coefficient_a`). See the module
    docstring for the leader bookkeeping and the evaluation count.
    """

    version = "1"
    accepts_initial = True

    def init(self, ctx) -> GWOState:
        x = ctx.initial_population(ctx.rng.uniform(ctx.lower, ctx.upper, ctx.pop_size, ctx.dim))
        R, D = ctx.n_runs, ctx.dim
        return self.sweep(ctx, x, Leader.unset(R, D), Leader.unset(R, D), Leader.unset(R, D))

    def step(self, ctx, s: GWOState) -> GWOState:
        a = coefficient_a(ctx.t - 1, ctx.T)
        r1 = ctx.rng.random(3, ctx.pop_size, ctx.dim)
        r2 = ctx.rng.random(3, ctx.pop_size, ctx.dim)
        x = fused.gwo_hunting(s.x, s.alpha.pos, s.beta.pos, s.delta.pos, a, r1, r2)  # hunting(), compiled
        return self.sweep(ctx, x, s.alpha, s.beta, s.delta)

    @staticmethod
    def sweep(ctx, x, alpha: Leader, beta: Leader, delta: Leader) -> GWOState:
        """The top of GWO.m's loop: clip, evaluate, update the leaders."""
        x = ctx.clip(x)
        fit = ctx.evaluate(x)
        return GWOState(x, *hierarchy(fit, x, alpha, beta, delta))
