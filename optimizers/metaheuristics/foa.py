"""Fruit Fly Optimization Algorithm (FOA), Pan's demo code in the usual D-dimensional form.

Pan, W.-T. "A new Fruit Fly Optimization Algorithm: Taking the financial
distress model as an example." Knowledge-Based Systems 26, 69-74 (2012),
doi:10.1016/j.knosys.2011.07.001; the MATLAB code of its appendix (the demo with
``X_axis = 10*rand()``, ``X(i) = X_axis + 2*rand() - 1``, ``D = (X^2 + Y^2)^0.5``,
``S = 1/D``, ``Smell = fitness(S)``; reproduced in many repositories).

The swarm has a location ``(X_axis, Y_axis)``; here both are vectors in R^D, the
adaptation used by the common MATLAB comparison codes (peers.md §1.2). One
generation:

1. osphresis: every fly i flies at random around the swarm, per coordinate,
   ``X_ij = X_axis_j + FR (2 rand - 1)`` and the same for ``Y_ij`` (Pan's random
   direction and distance, flight range FR = 1);
2. the distance to the origin ``Dist_ij = sqrt(X_ij^2 + Y_ij^2)`` and the smell
   concentration judgement value ``S_ij = 1 / Dist_ij``;
3. the smell concentration ``Smell_i = f(S_i)``: S_i is the candidate solution,
   clipped to the problem's box before evaluation;
4. vision: if the best fly of the generation smells better (strictly) than the
   best so far, the swarm flies to its ``(X, Y)``.

At initialisation the swarm location is drawn, the first flights are evaluated
and the swarm goes to the best fly unconditionally (Pan's code): N evaluations at
initialisation and N per iteration (15,030 for 30 x 500). There are no other
parameters.

How the encoding maps to a bounded D-dimensional problem: every candidate is
``S = clip(1 / Dist, lower, upper)`` with ``Dist > 0``, so S_j > 0 always (or the
lower bound where that is positive). FOA cannot reach negative coordinates at
all: on foxholes (f8) it stalls at the hole at (0, 0), 12.6705, and on
Goldstein-Price (f10, optimum at (0, -1)) at the local minimum 84 near (1.8, 0.2)
or at about 600 near the origin. Zero coordinates need Dist -> infinity and Dist
grows by at most about FR sqrt(2) per generation, so zero optima are floors
(sphere about 1e-3, and it improves by only about (Dist / (Dist + 1.4))^2 a
generation), and large coordinates need Dist -> 0 (Schwefel 2.26 needs
S = 420.97, Dist = 0.0024). This is structural, not a bug: the paper's FOA column
shows the same numbers. Dist = 0 gives S = inf, clipped to the upper bound.

Deliberate choice, as a parameter:

- ``axis_init``: where the swarm location starts. ``"bounds"`` (default) draws
  X_axis and Y_axis uniform in the problem's box, as the D-dimensional comparison
  codes do and as every other algorithm here initialises; ``"pan"`` is Pan's demo,
  ``10*rand()`` per coordinate, uniform in [0, 10]^D whatever the box. Pan's
  range belongs to his 1-D demo problem: on a box of another scale it fixes where
  the smell values start (S about 1/7 per coordinate) independently of the
  problem, e.g. on Hartman 3 ([0, 1]^3) the swarm then never gets near the
  optimum (mean -1.14 against -3.86, 100 seeds), and where every first flight is
  infeasible (+inf) the swarm never moves, as in Pan's code. Because FOA only ever
  moves its swarm about FR per generation, the start decides FOA's numbers on the
  zero-optimum functions: with ``"bounds"`` sphere ends near 1e-3 (the swarm has
  drifted to Dist ~ 170), with ``"pan"`` near 2e-3. The paper's FOA column agrees
  with ``"bounds"`` (f1 0.0009, f11 -3.8608) and not with ``"pan"``.

Random numbers: X_axis then Y_axis (D each), then per generation the flights of
X then Y (N x D each), uniform as the code.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from optimizers.base import Optimizer
from optimizers.metaheuristics import fused
from optimizers.metaheuristics.common import pick
from optimizers.registry import register

AXIS_INITS = ("bounds", "pan")


@dataclasses.dataclass
class FOAState:
    """The swarm location (R, D) twice, and the best smell so far (R,)."""

    X_axis: np.ndarray
    Y_axis: np.ndarray
    Smellbest: np.ndarray


def flight(axis, u, FR: float):
    """Random direction and distance: ``axis + 2 FR rand - FR`` (Pan: ``X_axis + 2*rand() - 1``)."""
    return axis + 2 * FR * u - FR


def smell_judgement(X, Y):
    """S = 1 / Dist, Dist = sqrt(X^2 + Y^2): the distance to the origin and its reciprocal."""
    with np.errstate(divide="ignore"):
        return 1 / np.sqrt(X**2 + Y**2)


@register("FOA")
@dataclasses.dataclass(frozen=True)
class FOA(Optimizer):
    """Fruit Fly Optimization Algorithm (Pan 2012), D-dimensional swarm location.

    Parameters
    ----------
    FR : flight range of the random search, 1 (Pan's ``2*rand() - 1``).
    axis_init : "bounds" (swarm location uniform in the problem's box) or
        "pan" (uniform in [0, 10]^D, Pan's demo).
    """

    version = "1"

    FR: float = 1.0
    axis_init: str = "bounds"

    def __post_init__(self):
        if self.axis_init not in AXIS_INITS:
            raise ValueError(f"axis_init must be one of {AXIS_INITS}, got {self.axis_init!r}")

    def init(self, ctx) -> FOAState:
        lo, hi = (0.0, 10.0) if self.axis_init == "pan" else (ctx.lower, ctx.upper)
        X_axis = ctx.rng.uniform(lo, hi, ctx.dim)
        Y_axis = ctx.rng.uniform(lo, hi, ctx.dim)
        X, Y, Smell = self.osphresis(ctx, X_axis, Y_axis)
        best = np.argmin(Smell, axis=1)
        return FOAState(pick(X, best), pick(Y, best), Smell[np.arange(len(best)), best])

    def step(self, ctx, s: FOAState) -> FOAState:
        X, Y, Smell = self.osphresis(ctx, s.X_axis, s.Y_axis)
        best = np.argmin(Smell, axis=1)
        bestSmell = Smell[np.arange(len(best)), best]
        better = bestSmell < s.Smellbest
        return FOAState(np.where(better[:, None], pick(X, best), s.X_axis),
                        np.where(better[:, None], pick(Y, best), s.Y_axis),
                        np.where(better, bestSmell, s.Smellbest))

    def osphresis(self, ctx, X_axis, Y_axis):
        """Steps 1-3: the flies' flights, their smell judgement values and smell concentrations."""
        N, D = ctx.pop_size, ctx.dim
        u = ctx.rng.random(N, D)
        X, Y, S = fused.foa_osphresis(X_axis, Y_axis, u, ctx.rng.random(N, D), self.FR)  # flight(), smell_judgement()
        return X, Y, ctx.evaluate(ctx.clip(S))
