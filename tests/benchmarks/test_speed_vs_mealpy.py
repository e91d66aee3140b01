"""Speed against mealpy 3.0.2 (pytest-benchmark; ``python -m pytest tests/benchmarks/test_speed_vs_mealpy.py``).

The issue-6 protocol: PSO, FOA, GWO, WOA, HHO, SSA on f1, f5, f12, pop 30, 500 iterations.
Ours is timed by pytest-benchmark as one batch of 100 seeds; before each of its rounds one
run of mealpy's ``Original*`` class on the same function and budget is timed in the
(untimed) setup, so the two sides interleave and machine drift hits both. The ratio
(mealpy's median time per run over ours) and the evaluations each side used go to
``extra_info``; nothing asserts on seconds. mealpy's classes deviate from the original
algorithms (peers.md §3): this compares cost, not results.

``BEETLEBENCH_QUICK=1`` runs the bench's quick settings (a smoke test). Needs the
``compare`` extra: ``pip install 'beetlebench[compare]'``.
"""

import os
import statistics

import pytest

from harness import bench
from harness.run.loop import minimize

pytest.importorskip("mealpy", reason=bench.MEALPY_MISSING)

SETTINGS = bench.QUICK if os.environ.get("BEETLEBENCH_QUICK") else bench.FULL
PAIRS = [(a, f) for a in SETTINGS.algorithms for f in SETTINGS.functions]


@pytest.mark.parametrize("algorithm, function", PAIRS)
def test_speed_against_mealpy(benchmark, algorithm, function):
    s = SETTINGS
    bench.mealpy_run(algorithm, function, 2, s.pop_size, 0)  # warm-up of both sides
    minimize(algorithm, function, seeds=range(2), iterations=2, pop_size=s.pop_size)
    theirs = []

    def one_mealpy_run():
        theirs.append(bench.mealpy_run(algorithm, function, s.iterations, s.pop_size, seed=len(theirs)))

    result = benchmark.pedantic(minimize, args=(algorithm, function),
                                kwargs={"seeds": range(s.seeds), "iterations": s.iterations, "pop_size": s.pop_size},
                                setup=one_mealpy_run, rounds=max(s.repeats, 1), iterations=1)
    ours = benchmark.stats.stats.median / s.seeds
    mealpy = statistics.median(r["wall_s"] for r in theirs)
    benchmark.extra_info.update({
        "ours_s_per_run": ours, "mealpy_s_per_run": mealpy, "ratio": mealpy / ours,
        "ours_evals_per_run": float(result.evals_used.mean()),
        "mealpy_evals_per_run": statistics.mean(r["evals"] for r in theirs),
        "mealpy_class": bench.MEALPY_CLASSES[algorithm][1], "seeds": s.seeds, "iterations": s.iterations,
    })
    assert result.best_f.shape == (s.seeds,) and theirs
