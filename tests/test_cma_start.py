"""CMA-ES's start (``x0``): uniform in the box (ours, the default) or COCO's ``initial_solution_proposal``.

COCO's proposal is the box centre first, then per coordinate the mean of two uniforms in the box (cocoex's
docstring: on bbob, density 0.2 (x/5 + 1) on [-5, 0] and 0.2 (1 - x/5) on [0, 5]). The default keeps
every key and every bit of the runs stored before the option existed.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

import optimizers
from optimizers.registry import ParameterError
from harness.run.context import Context
from harness.run.loop import minimize
import problems

pytest.importorskip("cma")


def started(x0: str, seeds=(1, 2)):
    opt = optimizers.get("CMA-ES", x0=x0)
    ctx = Context(problems.get("bbob_f001", dim=5).for_runs(seeds), seeds, 30, 10, max_evals=500)
    return opt, opt.init(ctx)


def test_a_centre_start_is_the_box_centre_and_a_uniform_one_is_not():
    _, state = started("centre")
    for run in state.runs:
        assert np.array_equal(run.es.x0, np.zeros(5))
    _, state = started("uniform")
    assert all(not np.array_equal(run.es.x0, np.zeros(5)) and np.all(np.abs(run.es.x0) <= 5) for run in state.runs)


def test_a_restart_from_cocos_proposal_is_triangular_about_the_centre():
    opt, state = started("centre", seeds=(1,))
    run = state.runs[0]
    sample = np.concatenate([opt._x0(run, restart=True) for _ in range(800)])  # 4,000 coordinates
    assert np.all(np.abs(sample) <= 5)
    assert stats.kstest(sample, stats.triang(c=0.5, loc=-5, scale=10).cdf).pvalue > 0.01
    assert stats.kstest(sample, stats.uniform(loc=-5, scale=10).cdf).pvalue < 1e-6


def test_the_default_start_keeps_the_keys_and_bits_and_another_is_keyed():
    default, centre = optimizers.get("CMA-ES"), optimizers.get("CMA-ES", x0="centre")
    assert "x0" not in default.key_params() and default.params()["x0"] == "uniform"
    assert centre.key_params()["x0"] == "centre"
    with pytest.raises(ParameterError, match="x0 must be one of 'uniform', 'centre'"):
        optimizers.get("CMA-ES", x0="middle")


def test_ipop_restarts_from_cocos_proposals():
    res = minimize("IPOP-CMA-ES", "bbob_f015", seeds=[1], max_evals=4000, dim=2, x0="centre", sigma0=0.2)
    assert res.evals_used[0] == 4000 and np.isfinite(res.best_f[0])
