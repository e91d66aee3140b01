"""What the compiled hot spots buy over their NumPy references (pytest-benchmark).

``python -m pytest tests/benchmarks/test_speed_compiled.py``: HHO's in-place sweep
(``hho_fused``, numba) against :meth:`HHO.in_place_reference` on the same states, and the
normal-number fill (``harness.run.normals``) against ``Generator.standard_normal``. The compiled side
is timed by pytest-benchmark; the reference is timed once per round in the (untimed) setup, so
machine drift hits both; the speed-up goes to ``extra_info``. Each comparison first checks that
both sides give the same numbers. Nothing asserts on seconds.
"""

import time

import numpy as np
import pytest

from harness.bench.costs import hho_mid_run
from harness.run.normals import fill


def test_hho_compiled_sweep_against_the_numpy_reference(benchmark):
    hho, ctx, state, plan = hho_mid_run()
    reference_times = []

    def setup():
        start = time.perf_counter()
        hho.in_place_reference(ctx, state, plan)
        reference_times.append(time.perf_counter() - start)
        return (ctx, state, plan), {}

    assert np.array_equal(hho.in_place_sweep(ctx, state, plan), hho.in_place_reference(ctx, state, plan))
    benchmark.pedantic(hho.in_place_sweep, setup=setup, rounds=10, iterations=1, warmup_rounds=1)
    reference = float(np.median(reference_times))
    benchmark.extra_info.update({"reference_s": reference, "speedup": reference / benchmark.stats.stats.median})


@pytest.mark.parametrize("size", [4096, 1_000_000])
def test_compiled_normals_against_the_generator(benchmark, size):
    ours, numpys = np.random.Generator(np.random.PCG64(3)), np.random.Generator(np.random.PCG64(3))
    out, expected = np.empty(size), np.empty(size)
    fill(ours, out)
    numpys.standard_normal(out=expected)
    assert np.array_equal(out, expected)
    reference_times = []

    def setup():
        start = time.perf_counter()
        numpys.standard_normal(out=expected)
        reference_times.append(time.perf_counter() - start)
        return (ours, out), {}

    benchmark.pedantic(fill, setup=setup, rounds=50, iterations=1, warmup_rounds=1)
    reference = float(np.median(reference_times))
    benchmark.extra_info.update({"reference_s": reference, "speedup": reference / benchmark.stats.stats.median,
                                 "ns_per_number": benchmark.stats.stats.median / size * 1e9})
