"""Adapter overhead of scipy's global optimisers against scipy's own call, per evaluation (pytest-benchmark;
``python -m pytest tests/benchmarks/test_speed_scipy_global.py``).

As ``test_speed_adapters.py``: ours is timed by pytest-benchmark as one batch of R runs (``minimize`` on
the sphere shifted to 33.3 in f1's box, one scipy call per run as a coroutine, one ``ctx.evaluate`` per
step for all runs); before each of its rounds scipy's own call is timed in the (untimed) setup, R calls
one after another on the same function (``float(np.sum((x - 33.3) ** 2))``), dimension and budget, with
the options the adapter passes (``direct(maxfun=B, locally_biased=...)``, ``shgo(options={"maxfev":
B})``, ``dual_annealing(maxfun=B, rng=...)``, ``differential_evolution(maxiter=B // (15 D) - 1,
rng=...)``), each ended at the budget as the context ends ours. Both sides evaluate the same number of
points (the same points for the deterministic three), so the ratio is ours / theirs per evaluation
(``extra_info["ratio"]``; the issue's target: at most 1.5). Nothing asserts on seconds.
``BEETLEBENCH_QUICK=1`` runs a smoke-sized version.

What the ratio measures: scipy asks for one point at a time in all five, so every step of the harness
(a ``ctx.evaluate`` call, the trace, the switch into and out of each run's greenlet) serves one point
per run; against scipy's C DIRECT, whose own work per point is a few µs, that per-step cost is most of
the difference (``Coroutine._generation`` is the lean step that keeps it within the target). DIRECT-L
returns by itself here (scipy's ``vol_tol``, after some 600 evaluations): the schedule ends with the
last run's return (:meth:`optimizers.base.Optimizer.over`), so its ratio is per evaluation too.
"""

import os
import statistics
import time

import numpy as np
import pytest

from harness.run.loop import minimize
from problems.base import Function

QUICK = bool(os.environ.get("BEETLEBENCH_QUICK"))
RUNS = 3 if QUICK else 10
ROUNDS = 1 if QUICK else 3
LOWER, UPPER = -100.0, 100.0  # f1's box


SHIFT = 33.3  # the optimum off the centre, which DIRECT samples first (f1's optimum: it would return at once)


class _Spent(Exception):
    """Ends scipy's own call at the budget, where the harness's context cuts ours."""


def problem(dim):
    """sum((x - 33.3)^2) on f1's box, vectorised: ours."""
    return Function(lambda X: np.sum((X - SHIFT) ** 2, axis=-1), name="shifted_sphere", dim=dim, lower=LOWER,
                    upper=UPPER)


def scipy_runs(name, dim, budget, runs):
    """R of scipy's own calls on the same function, one point at a time, each ended at the budget;
    (seconds, evaluations)."""
    from scipy import optimize

    box = optimize.Bounds(np.full(dim, LOWER), np.full(dim, UPPER))
    evals, start = 0, time.perf_counter()
    for seed in range(runs):
        rng, count = np.random.default_rng(seed), [0]

        def f(x):
            count[0] += 1
            if count[0] > budget:
                raise _Spent
            return float(np.sum((x - SHIFT) ** 2))

        try:
            if name in ("DIRECT", "DIRECT-L"):
                optimize.direct(f, box, maxfun=budget, locally_biased=name == "DIRECT-L")
            elif name == "SHGO":
                optimize.shgo(f, box, options={"maxfev": budget})
            elif name == "dual-annealing":
                optimize.dual_annealing(f, box, maxfun=budget, rng=rng)
            else:
                optimize.differential_evolution(f, box, maxiter=budget // (15 * dim) - 1, rng=rng)
        except _Spent:
            pass
        evals += min(count[0], budget)
    return time.perf_counter() - start, evals


CASES = {  # name: (dim, budget)
    "DIRECT": (10, 400 if QUICK else 4000),
    "DIRECT-L": (10, 400 if QUICK else 4000),
    "SHGO": (4, 200 if QUICK else 1000),
    "dual-annealing": (10, 400 if QUICK else 2000),
    "scipy-DE": (10, 450 if QUICK else 3000),
}


@pytest.mark.parametrize("name", list(CASES))
def test_adapter_overhead_against_scipys_own_call(benchmark, name):
    dim, budget = CASES[name]
    minimize(name, problem(dim), seeds=range(2), max_evals=min(budget, 60))  # warm-up of both sides
    scipy_runs(name, dim, min(budget, 60), 1)
    theirs = []

    def their_loop():
        theirs.append(scipy_runs(name, dim, budget, RUNS))

    result = benchmark.pedantic(minimize, args=(name, problem(dim)), kwargs={"seeds": range(RUNS), "max_evals": budget},
                                setup=their_loop, rounds=ROUNDS, iterations=1)
    ours = benchmark.stats.stats.median / float(result.evals_used.sum())
    their = statistics.median(s / e for s, e in theirs)
    benchmark.extra_info.update({
        "ours_s_per_eval": ours, "theirs_s_per_eval": their, "ratio": ours / their, "runs": RUNS,
        "dim": dim, "budget": budget, "ours_evals": int(result.evals_used.sum()), "theirs_evals": theirs[-1][1],
    })
    assert np.all(result.evals_used <= budget) and theirs
