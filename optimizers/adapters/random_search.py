"""Random search: points uniform in the box, the floor every other algorithm should beat.

Ours, fully batched (no library): ``init`` and every step draw ``pop_size`` points per run uniform in
``[lower, upper)`` from ``ctx.rng`` and evaluate them; nothing else. Brooks, S. H. "A discussion of
random methods for seeking maxima." Operations Research 6(2), 244-251 (1958); the baseline of
Bergstra & Bengio, "Random search for hyper-parameter optimization", JMLR 13 (2012).

``pop_size`` is only the batch drawn per step (it changes nothing but the trace's resolution):
``evaluations()`` is ``(pop_size, pop_size)``, so an evaluation budget is spent exactly. Starting
points (``minimize(initial=...)``) replace the first draws of ``init`` (``accepts_initial``).
"""

from __future__ import annotations

import dataclasses

from optimizers.base import Optimizer
from optimizers.registry import register


@register("RandomSearch")
@dataclasses.dataclass(frozen=True)
class RandomSearch(Optimizer):
    """Uniform random sampling in the box, ``pop_size`` points per run and step; no parameters."""

    kind = "baseline"
    version = "1"
    library = "beetlebench (ours)"
    accepts_initial = True

    def init(self, ctx):
        x = ctx.initial_population(ctx.rng.uniform(ctx.lower, ctx.upper, ctx.pop_size, ctx.dim))
        ctx.evaluate(ctx.clip(x))
        return None

    def step(self, ctx, state):
        ctx.evaluate(ctx.clip(ctx.rng.uniform(ctx.lower, ctx.upper, ctx.pop_size, ctx.dim)))
        return None
