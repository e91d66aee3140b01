"""Adapter overhead of scipy's global optimisers against scipy's own call, per evaluation (pytest-benchmark;
``python -m pytest tests/benchmarks/test_speed_scipy_global.py``).

As ``test_speed_adapters.py``: ours is timed by pytest-benchmark as one batch of R runs (``minimize`` on
f1, one scipy call per run in its thread, one ``ctx.evaluate`` per step for all runs); before each of its
rounds scipy's own call is timed in the (untimed) setup, R calls one after another on the same function
(``float(np.sum(x * x))``), dimension and budget, with the options the adapter passes (``direct(maxfun=B,
locally_biased=...)``, ``shgo(options={"maxfev": B})``, ``dual_annealing(maxfun=B, rng=...)``,
``differential_evolution(maxiter=B // (15 D) - 1, rng=...)``). Both sides evaluate the same points, so
the ratio is ours / theirs per evaluation (``extra_info["ratio"]``; the issue's target: at most 1.5).
Nothing asserts on seconds. ``BEETLEBENCH_QUICK=1`` runs a smoke-sized version.

What the ratio measures: scipy asks for one point at a time in all five, so every point crosses between
its run's thread and the harness (a queue hand-off each way, an OS thread switch under the GIL); against
scipy's C DIRECT, whose own work per point is a few microseconds, that hand-off is most of the cost.
"""

import os
import statistics
import time

import numpy as np
import pytest

from harness.run.loop import minimize

QUICK = bool(os.environ.get("BEETLEBENCH_QUICK"))
RUNS = 3 if QUICK else 10
ROUNDS = 1 if QUICK else 3
LOWER, UPPER = -100.0, 100.0  # f1's box


def sphere(x):
    return float(np.sum(x * x))


def scipy_runs(name, dim, budget, runs):
    """R of scipy's own calls; (seconds, evaluations)."""
    from scipy import optimize

    box = optimize.Bounds(np.full(dim, LOWER), np.full(dim, UPPER))
    evals, start = 0, time.perf_counter()
    for seed in range(runs):
        rng = np.random.default_rng(seed)
        if name in ("DIRECT", "DIRECT-L"):
            res = optimize.direct(sphere, box, maxfun=budget, locally_biased=name == "DIRECT-L")
        elif name == "SHGO":
            res = optimize.shgo(sphere, box, options={"maxfev": budget})
        elif name == "dual-annealing":
            res = optimize.dual_annealing(sphere, box, maxfun=budget, rng=rng)
        else:
            res = optimize.differential_evolution(sphere, box, maxiter=budget // (15 * dim) - 1, rng=rng)
        evals += min(res.nfev, budget)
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
    minimize(name, "f1", seeds=range(2), max_evals=min(budget, 60), dim=dim)  # warm-up of both sides
    scipy_runs(name, dim, min(budget, 60), 1)
    theirs = []

    def their_loop():
        theirs.append(scipy_runs(name, dim, budget, RUNS))

    result = benchmark.pedantic(minimize, args=(name, "f1"),
                                kwargs={"seeds": range(RUNS), "max_evals": budget, "dim": dim},
                                setup=their_loop, rounds=ROUNDS, iterations=1)
    ours = benchmark.stats.stats.median / float(result.evals_used.sum())
    their = statistics.median(s / e for s, e in theirs)
    benchmark.extra_info.update({
        "ours_s_per_eval": ours, "theirs_s_per_eval": their, "ratio": ours / their, "runs": RUNS,
        "dim": dim, "budget": budget, "ours_evals": int(result.evals_used.sum()), "theirs_evals": theirs[-1][1],
    })
    assert np.all(result.evals_used <= budget) and theirs
