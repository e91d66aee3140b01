"""BBOB in batches against cocoex point by point (pytest-benchmark).

``python -m pytest tests/benchmarks/test_speed_bbob.py``: for each of the 24 functions, a (100, 30, 20)
batch (the family bound to instances 1-100, one per run, 30 points each, D = 20) is evaluated by
``problems.bbob`` (timed by pytest-benchmark) and the same 3000 points by calling cocoex's problem of
each instance point by point (timed once per round in the untimed setup, so machine drift hits
both). Both sides are first checked to give the same numbers. The speed-up goes to ``extra_info``;
nothing asserts on seconds (the issue asks for at least 10x).
"""

import time

import cocoex
import numpy as np
import pytest

from harness.run.numerics import cpu_model
from problems.bbob import BBOB, instance_data

RUNS, POINTS, DIM = 100, 30, 20
INSTANCES = tuple(range(1, RUNS + 1))


@pytest.fixture(scope="module")
def suite():
    return cocoex.Suite("bbob", f"instances: 1-{RUNS}", f"dimensions: {DIM}")


@pytest.mark.parametrize("function", range(1, 25))
def test_batch_against_cocoex_point_by_point(benchmark, suite, function):
    X = np.random.default_rng(function).uniform(-5.0, 5.0, (RUNS, POINTS, DIM))
    batch = BBOB(function, DIM).for_runs(INSTANCES)
    coco = [suite.get_problem_by_function_dimension_instance(function, DIM, i) for i in INSTANCES]

    def point_by_point():
        return np.array([[problem(x) for x in points] for problem, points in zip(coco, X)])

    fopt = np.array([instance_data(function, i, DIM).fopt for i in INSTANCES])[:, None]
    reference = point_by_point()
    np.testing.assert_allclose(batch(X) + fopt, reference, rtol=1e-12, atol=1e-10 + 1e-12 * np.max(np.abs(fopt)))
    reference_times = []

    def setup():
        start = time.perf_counter()
        point_by_point()
        reference_times.append(time.perf_counter() - start)
        return (X,), {}

    benchmark.pedantic(batch, setup=setup, rounds=15, iterations=1, warmup_rounds=2)
    reference_s = float(np.median(reference_times))
    benchmark.extra_info.update({"cocoex_s": reference_s, "speedup": reference_s / benchmark.stats.stats.median,
                                 "cpu": cpu_model()})
