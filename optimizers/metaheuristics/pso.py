"""Particle Swarm Optimization with a linearly decreasing inertia weight.

Kennedy, J. & Eberhart, R. "Particle swarm optimization." Proc. ICNN'95, 1942-1948
(1995); inertia weight: Shi, Y. & Eberhart, R. "A modified particle swarm
optimizer." Proc. IEEE ICEC 1998, 69-73; linearly decreasing from 0.9 to 0.4:
Shi & Eberhart, "Empirical study of particle swarm optimization." Proc. CEC 1999.
Code: the Mirjalili-style ``PSO.m`` used in the GWO/WOA-era comparisons, read in
the circulating copy VG-TechCenter/Optimizers ``28种优化算法/PSO.m`` (commit 7bf99b7).

One iteration, synchronous over the swarm (every particle moves with the
personal and global bests of the previous sweep):

    v_ij <- w v_ij + c1 r1_ij (pbest_ij - x_ij) + c2 r2_ij (gbest_j - x_ij),
    v_ij <- max(min(v_ij, Vmax_j), -Vmax_j),   x_ij <- x_ij + v_ij,

then x is clipped to the box and evaluated, and pbest (per particle) and gbest
are replaced where strictly better (the code's ``>``), positions always move and
velocities are never reset. ``w = w_max - l (w_max - w_min) / T`` with the
code's l = 1 .. T: the first move uses w_max - (w_max - w_min)/T, the last
w_min. r1, r2 are fresh per (particle, coordinate). pbest and gbest start at
``zeros`` with score ``inf``, as in the code, and are filled by the initial
sweep (a particle whose first value is ``inf`` keeps the origin as its pbest
until it finds a finite value).

Deliberate choices, each a parameter:

- ``v_max``, ``v_max_scale``: the velocity clamp. PSO.m uses ``Vmax = 6`` in
  absolute units on every problem (``v_max=6, v_max_scale="absolute"``). Our
  benchmark boxes span widths from 1 (Hartman) to 1200 (Griewank), so an
  absolute 6 never binds on some and throttles others to 0.5 % of the box per
  step; the default ties the clamp to the box instead, ``Vmax_j = 0.2 (ub_j -
  lb_j)`` (``v_max_scale="range"``), a common convention that keeps the
  algorithm invariant to rescaling the box. Eberhart & Shi's ``Vmax = Xmax``
  for a symmetric box [-Xmax, Xmax] is ``v_max=0.5``. On f1-f7 at 30 x 500 the
  choice moves the means by orders of magnitude (sphere: 0.74 at 0.2, 4.3 at
  0.5, 0.013 at an absolute 6), so it is part of every reported PSO number.
- ``w_min``: 0.4, Shi & Eberhart's 0.9 -> 0.4. Mirjalili's PSO.m uses 0.2
  (which matches the GWO paper's PSO column) and the VG copy 0.6.
- ``v_init``: the circulating PSO.m initialises ``vel = 0.3 * rand`` per
  coordinate (absolute units, never negative), drawn here as ``v_init * U[0,1)``;
  ``v_init=0`` starts from rest as Mirjalili's PSO.m (``vel = zeros``) and draws
  nothing.
- All particles are clipped before every evaluation; the copy's bound check
  sits outside its particle loop and clips only one particle, a bug not
  reproduced (peers.md §1.3).

Evaluation count: PSO.m evaluates at the top of its loop, so its last move is
never evaluated. Here ``init`` is the initial swarm plus the first sweep and
step t is move l = t followed by its sweep: N evaluations at initialisation and
N per iteration (15,030 for 30 x 500, the code's 15,000 plus the last move).
Random numbers are drawn in a fixed order with the code's distributions.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from optimizers.base import Optimizer
from optimizers.metaheuristics import fused
from optimizers.metaheuristics.common import Leader, scan
from optimizers.registry import register


@dataclasses.dataclass
class PSOState:
    """Positions and velocities (R, N, D), personal bests (R, N, D)/(R, N), the global best."""

    x: np.ndarray
    v: np.ndarray
    pbest: np.ndarray
    pbest_f: np.ndarray
    gbest: Leader


def inertia(l: int, T: int, w_max: float, w_min: float) -> float:
    """``w = w_max - l ((w_max - w_min) / T)`` (PSO.m), l = 1 .. T."""
    return w_max - l * ((w_max - w_min) / T)


def velocity(v, x, pbest, gbest, w: float, c1: float, c2: float, r1, r2, v_max):
    """Shi & Eberhart's velocity update, clamped above at Vmax, then below at -Vmax (PSO.m).

    The definition; :meth:`PSO.step` runs its compiled form with the move, ``fused.pso_move``.
    """
    new = np.multiply(w, v)  # (w v + c1 r1 (pbest - x)) + c2 r2 (gbest - x), in place in three arrays
    gap = np.subtract(pbest, x)
    weight = np.multiply(c1, r1)
    np.multiply(weight, gap, out=gap)
    np.add(new, gap, out=new)
    np.subtract(gbest, x, out=gap)
    np.multiply(c2, r2, out=weight)
    np.multiply(weight, gap, out=gap)
    np.add(new, gap, out=new)
    np.minimum(new, v_max, out=new)
    return np.maximum(new, -v_max, out=new)


def remember(x, fit, pbest, pbest_f, gbest: Leader):
    """Strictly better values replace the personal bests and the global best."""
    better = fit < pbest_f
    pbest = np.where(better[..., None], x, pbest)
    return pbest, np.where(better, fit, pbest_f), scan(gbest, fit, x)


@register("PSO")
@dataclasses.dataclass(frozen=True)
class PSO(Optimizer):
    """Inertia-weight PSO (Kennedy & Eberhart 1995; Shi & Eberhart 1998/1999).

    Parameters
    ----------
    w_max, w_min : the inertia weight falls linearly from w_max to w_min, 0.9 -> 0.4.
    c1, c2 : cognitive and social acceleration coefficients, 2 and 2.
    v_max : the velocity clamp, 0.2; with ``v_max_scale="range"`` a fraction of
        ``ub - lb`` per coordinate, with ``"absolute"`` in the problem's units
        (PSO.m: 6).
    v_init : initial velocities are ``v_init * U[0, 1)`` per coordinate (PSO.m copy: 0.3).
    """

    version = "1"
    accepts_initial = True

    w_max: float = 0.9
    w_min: float = 0.4
    c1: float = 2.0
    c2: float = 2.0
    v_max: float = 0.2
    v_max_scale: str = "range"
    v_init: float = 0.3

    def __post_init__(self):
        if self.v_max_scale not in ("range", "absolute"):
            raise ValueError(f"v_max_scale must be 'range' or 'absolute', got {self.v_max_scale!r}")
        if not self.v_max >= 0:
            raise ValueError(f"v_max must be >= 0, got {self.v_max!r}")

    def clamp(self, ctx) -> np.ndarray:
        """Vmax per coordinate, (D,)."""
        if self.v_max_scale == "range":
            return self.v_max * (ctx.upper - ctx.lower)
        return np.full(ctx.dim, float(self.v_max))

    def init(self, ctx) -> PSOState:
        N, D = ctx.pop_size, ctx.dim
        x = ctx.initial_population(ctx.rng.uniform(ctx.lower, ctx.upper, N, D))
        v = self.v_init * ctx.rng.random(N, D) if self.v_init else np.zeros((ctx.n_runs, N, D))
        pbest, pbest_f = np.zeros((ctx.n_runs, N, D)), np.full((ctx.n_runs, N), np.inf)
        return self.sweep(ctx, x, v, pbest, pbest_f, Leader.unset(ctx.n_runs, D))

    def step(self, ctx, s: PSOState) -> PSOState:
        w = inertia(ctx.t, ctx.T, self.w_max, self.w_min)
        r1 = ctx.rng.random(ctx.pop_size, ctx.dim)
        r2 = ctx.rng.random(ctx.pop_size, ctx.dim)
        # velocity() and the move x + v, compiled (the same numbers)
        v, x = fused.pso_move(s.v, s.x, s.pbest, s.gbest.pos, w, self.c1, self.c2, r1, r2, self.clamp(ctx))
        return self.sweep(ctx, x, v, s.pbest, s.pbest_f, s.gbest)

    @staticmethod
    def sweep(ctx, x, v, pbest, pbest_f, gbest: Leader) -> PSOState:
        """The top of PSO.m's loop: clip, evaluate, update the personal and global bests."""
        x = ctx.clip(x)
        fit = ctx.evaluate(x)
        return PSOState(x, v, *remember(x, fit, pbest, pbest_f, gbest))
