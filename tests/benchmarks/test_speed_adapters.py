"""Adapter overhead: each baseline against its library's own loop, per evaluation (pytest-benchmark;
``python -m pytest tests/benchmarks/test_speed_adapters.py``).

Ours is timed by pytest-benchmark as one batch of R runs (``minimize``, one library instance per run,
one ``ctx.evaluate`` per step); before each of its rounds the library's own loop is timed in the
(untimed) setup for R runs one after another on the same function, dimension and budget, so the two
sides interleave and machine drift hits both:

- pycma: ``while not es.stop(): X = es.ask(); es.tell(X, [f(x) for x in X])`` with the same options
  (bounds, sigma0, ``maxfevals``);
- scipy: ``scipy.optimize.minimize(f, x0, method="L-BFGS-B", bounds=...)`` restarted from uniform
  points until the budget is spent;
- Nevergrad: ``c = opt.ask(); opt.tell(c, f(c.value))`` for the budget.

``extra_info`` holds both sides' seconds per evaluation and ``ratio`` = ours / theirs (the issue's
target for CMA-ES: at most 1.5). Nothing asserts on seconds. ``BEETLEBENCH_QUICK=1`` runs a smoke-sized
version. Needs the ``baselines`` extra: ``pip install 'beetlebench[baselines]'``.
"""

import os
import statistics
import time
import warnings

import numpy as np
import pytest

from harness.run.loop import minimize
from optimizers.adapters import INSTALL_HINT

cma = pytest.importorskip("cma", reason=INSTALL_HINT)
ng = pytest.importorskip("nevergrad", reason=INSTALL_HINT)

QUICK = bool(os.environ.get("BEETLEBENCH_QUICK"))
RUNS = 3 if QUICK else 10
ROUNDS = 1 if QUICK else 3
LOWER, UPPER = -100.0, 100.0  # f1's box


def sphere(x):
    return float(np.sum(x * x))


def pycma_runs(dim, budget, runs):
    """R runs of pycma's own ask/tell loop; (seconds, evaluations)."""
    evals, start = 0, time.perf_counter()
    for seed in range(runs):
        rng = np.random.default_rng(seed)
        es = cma.CMAEvolutionStrategy(rng.uniform(LOWER, UPPER, dim), 0.25 * (UPPER - LOWER),
                                      dict(bounds=[LOWER, UPPER], maxfevals=budget, seed=seed + 1, verbose=-9,
                                           verb_log=0, verb_disp=0))
        while not es.stop():
            X = es.ask()
            es.tell(X, [sphere(x) for x in X])
        evals += es.countevals
    return time.perf_counter() - start, evals


def scipy_runs(dim, budget, runs):
    from scipy.optimize import Bounds
    from scipy.optimize import minimize as scipy_minimize

    evals, start = 0, time.perf_counter()
    box = Bounds(np.full(dim, LOWER), np.full(dim, UPPER))
    for seed in range(runs):
        rng, spent = np.random.default_rng(seed), 0
        while spent < budget:
            spent += scipy_minimize(sphere, rng.uniform(LOWER, UPPER, dim), method="L-BFGS-B", bounds=box).nfev
        evals += spent
    return time.perf_counter() - start, evals


def nevergrad_runs(name, dim, budget, runs):
    start = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for seed in range(runs):
            param = ng.p.Array(shape=(dim,), lower=LOWER, upper=UPPER)
            param.random_state = np.random.RandomState(seed)
            opt = ng.optimizers.registry[name](parametrization=param, budget=budget, num_workers=1)
            for _ in range(budget):
                c = opt.ask()
                opt.tell(c, sphere(c.value))
    return time.perf_counter() - start, runs * budget


CASES = {  # name: (dim, budget, the library's own loop)
    "CMA-ES": (10, 300 if QUICK else 2000, pycma_runs),
    "IPOP-CMA-ES": (10, 300 if QUICK else 2000, pycma_runs),  # no restart within this budget: the same loop
    "L-BFGS-B": (10, 300 if QUICK else 2000, scipy_runs),
    "DE": (10, 100 if QUICK else 500, lambda d, b, r: nevergrad_runs("DE", d, b, r)),
    "NGOpt": (20, 100 if QUICK else 1000, lambda d, b, r: nevergrad_runs("NGOpt", d, b, r)),  # Cobyla here
}


@pytest.mark.parametrize("name", list(CASES))
def test_adapter_overhead_against_the_librarys_own_loop(benchmark, name):
    dim, budget, theirs_fn = CASES[name]
    minimize(name, "f1", seeds=range(2), max_evals=min(budget, 50), dim=dim)  # warm-up of both sides
    theirs_fn(dim, min(budget, 50), 1)
    theirs = []

    def their_loop():
        theirs.append(theirs_fn(dim, budget, RUNS))

    result = benchmark.pedantic(minimize, args=(name, "f1"),
                                kwargs={"seeds": range(RUNS), "max_evals": budget, "dim": dim},
                                setup=their_loop, rounds=ROUNDS, iterations=1)
    ours = benchmark.stats.stats.median / float(result.evals_used.sum())
    their = statistics.median(s / e for s, e in theirs)
    benchmark.extra_info.update({
        "ours_s_per_eval": ours, "theirs_s_per_eval": their, "ratio": ours / their, "runs": RUNS,
        "dim": dim, "budget": budget, "ours_evals": int(result.evals_used.sum()),
        "theirs_evals": theirs[-1][1],
    })
    assert np.all(result.evals_used <= budget) and theirs
