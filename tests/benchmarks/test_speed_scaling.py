"""How time and memory grow with seeds R, population N and dimension D (pytest-benchmark).

``python -m pytest tests/benchmarks/test_speed_scaling.py``: DBO and AEDBO on f1, one size
varied at a time around R = 100, N = 30, D = 30 (the grids of ``harness.bench``), with the
iteration count that keeps R N D T about constant. The time per run per iteration and the
peak memory (tracemalloc) go to ``extra_info``; nothing asserts on seconds. The fitted
growth exponents are in ``beetlebench bench``'s report. ``BEETLEBENCH_QUICK=1`` for a smoke test.
"""

import os

import pytest

from harness import bench
from harness.run.loop import minimize

SETTINGS = bench.QUICK if os.environ.get("BEETLEBENCH_QUICK") else bench.FULL


def configs(s):
    R0, N0, D0 = s.centre
    out = []
    for axis, grid in (("R", s.R_grid), ("N", s.N_grid), ("D", s.D_grid)):
        for v in grid:
            out.append((axis, v if axis == "R" else R0, v if axis == "N" else N0, v if axis == "D" else D0))
    return out


@pytest.mark.parametrize("algorithm", SETTINGS.scaled)
@pytest.mark.parametrize("axis, R, N, D", configs(SETTINGS), ids=lambda v: str(v))
def test_scaling(benchmark, algorithm, axis, R, N, D):
    T = bench.iterations_for(SETTINGS, R, N, D)
    result = benchmark.pedantic(minimize, args=(algorithm, "f1"),
                                kwargs={"seeds": range(R), "iterations": T, "pop_size": N, "dim": D},
                                rounds=max(SETTINGS.repeats, 1), iterations=1, warmup_rounds=1)
    per_run_iteration = benchmark.stats.stats.median / (R * T)
    benchmark.extra_info.update({
        "axis": axis, "R": R, "N": N, "D": D, "iterations": T, "us_per_run_per_iteration": per_run_iteration * 1e6,
        "peak_mb": bench.peak_memory(algorithm, "f1", R, N, D, min(T, SETTINGS.memory_iterations)),
    })
    assert result.best_f.shape == (R,)


@pytest.mark.parametrize("algorithm", SETTINGS.scaled)
def test_batching_pays(benchmark, algorithm):
    """Time per run at R = 1 against R = 100 (the issue: at most 1/10 at R = 100)."""
    T = SETTINGS.iterations
    R = SETTINGS.centre[0]
    single = bench.measure.timed(minimize, algorithm, "f1", seeds=[0], iterations=T)[1]
    result = benchmark.pedantic(minimize, args=(algorithm, "f1"), kwargs={"seeds": range(R), "iterations": T},
                                rounds=max(SETTINGS.repeats, 1), iterations=1)
    batch = benchmark.stats.stats.median / R
    benchmark.extra_info.update({"s_per_run_R1": single, f"s_per_run_R{R}": batch, "gain": single / batch})
    assert result.best_f.shape == (R,)
