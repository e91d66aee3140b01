"""DBO against a literal, per-beetle transcription of the authors' Matlab/DBO.m."""

import math

import numpy as np
import pytest

from harness import minimize
from harness.run.streams import Streams
from harness.run.context import Context
from optimizers.metaheuristics.dbo import breeding, matlab_round, region, role_bounds
from problems.base import Function
from tests.matlab import bounds, shifted, sphere


def dbo_matlab(fobj, lb, ub, pop, dim, M, rng):
    """Matlab/DBO.m line by line for one run (pop = 30), reading its random numbers from ``rng``.

    The random numbers are taken in the order the vectorised code draws them;
    everything else is the Matlab code, loop for loop.
    """
    lb, ub = np.full(dim, lb, float), np.full(dim, ub, float)
    pNum = matlab_round(pop * 0.2)
    x = (lb + (ub - lb) * rng.random(pop, dim))[0]
    fit = np.array([fobj(x[i]) for i in range(pop)])
    pFit, pX = fit.copy(), x.copy()
    XX = pX.copy()
    fMin, bestI = fit.min(), fit.argmin()
    bestX = x[bestI].copy()
    curve = []
    for t in range(1, M + 1):
        B = np.argmax(fit)
        worse = x[B].copy()
        r2 = rng.random(1, 1)[0, 0, 0]
        a_draw = rng.random(pNum, 1)[0, :, 0]
        aaa = rng.integers(1, 181, pNum, 1)[0, :, 0]
        for i in range(pNum):
            if r2 < 0.9:
                a = 1 if a_draw[i] > 0.1 else -1
                x[i] = pX[i] + 0.3 * np.abs(pX[i] - worse) + a * 0.1 * XX[i]
            else:
                theta = aaa[i] * math.pi / 180
                x[i] = pX[i] + math.tan(theta) * np.abs(pX[i] - XX[i])
            x[i] = bounds(x[i], lb, ub)
            fit[i] = fobj(x[i])
        bestII = np.argmin(fit)
        bestXX = x[bestII].copy()
        R = 1 - t / M
        Xnew1, Xnew2 = bounds(bestXX * (1 - R), lb, ub), bounds(bestXX * (1 + R), lb, ub)
        Xnew11, Xnew22 = bounds(bestX * (1 - R), lb, ub), bounds(bestX * (1 + R), lb, ub)
        b1, b2 = rng.random(12 - pNum, dim)[0], rng.random(12 - pNum, dim)[0]
        for i in range(pNum, 12):
            x[i] = bestXX + (b1[i - pNum] * (pX[i] - Xnew1) + b2[i - pNum] * (pX[i] - Xnew2))
            x[i] = bounds(x[i], Xnew1, Xnew2)
            fit[i] = fobj(x[i])
        C1, C2 = rng.normal(7, 1)[0, :, 0], rng.random(7, dim)[0]
        for i in range(12, 19):
            x[i] = pX[i] + (C1[i - 12] * (pX[i] - Xnew11) + C2[i - 12] * (pX[i] - Xnew22))
            x[i] = bounds(x[i], lb, ub)
            fit[i] = fobj(x[i])
        g = rng.normal(pop - 19, dim)[0]
        for j in range(19, pop):
            x[j] = bestX + g[j - 19] * (np.abs(pX[j] - bestXX) + np.abs(pX[j] - bestX)) / 2
            x[j] = bounds(x[j], lb, ub)
            fit[j] = fobj(x[j])
        XX = pX.copy()
        for i in range(pop):
            if fit[i] < pFit[i]:
                pFit[i] = fit[i]
                pX[i] = x[i].copy()
            if pFit[i] < fMin:
                fMin = pFit[i]
                bestX = pX[i].copy()
        curve.append(fMin)
    return fMin, bestX, np.array(curve)


@pytest.mark.parametrize("fn, lo, hi", [(sphere, -100.0, 100.0), (shifted, -10.0, 10.0)])
def test_vectorised_dbo_equals_the_matlab_transcription(fn, lo, hi):
    dim, T, seeds = 5, 40, [3, 11]
    problem = Function(fn, name="p", dim=dim, lower=lo, upper=hi)
    res = minimize("DBO", problem, seeds=seeds, iterations=T, pop_size=30)
    for row, seed in enumerate(seeds):
        fmin, best_x, curve = dbo_matlab(lambda v: float(fn(v)), lo, hi, 30, dim, T, Streams([seed]))
        assert np.array_equal(res.trace[row, 1:], curve)
        assert res.best_f[row] == fmin
        assert np.array_equal(res.best_x[row], best_x)


def test_matlab_round_is_half_away_from_zero():
    assert matlab_round([0.5, 1.5, 2.5, -2.5, 6.0]).tolist() == [1, 2, 3, -3, 6]


@pytest.mark.parametrize("n, expected", [(30, (6, 12, 19)), (60, (12, 24, 38)), (50, (10, 20, 32)), (10, (2, 4, 6)), (1, (0, 0, 1))])
def test_role_split_scales_6_6_7_11(n, expected):
    assert role_bounds(n, (6, 6, 7, 11)) == expected


def test_dbo_on_sphere_reaches_the_canonical_regime():
    # The canonical code gives a median near 1e-135 on 30-D sphere (dbo-canonical.md, 30 seeds).
    res = minimize("DBO", "f1", seeds=range(20), iterations=500, pop_size=30)
    assert np.median(res.best_f) < 1e-100
    assert np.all(res.evals_used == 30 + 500 * 30)


def test_inverted_spawning_box_sends_brood_balls_to_its_upper_end():
    # Where X* < 0, Lb* = X*(1-R) > Ub* = X*(1+R); the clamp lower-then-upper gives Ub*.
    problem = Function(sphere, name="p", dim=4, lower=-10, upper=10)
    ctx = Context(problem, seeds=[0], pop_size=6, T=10)
    local = np.array([[-2.0, -0.5, 1.0, 3.0]])
    lo, hi = region(local, 0.4, ctx, swap=False)
    assert np.allclose(lo, [[-1.2, -0.3, 0.6, 1.8]]) and np.allclose(hi, [[-2.8, -0.7, 1.4, 4.2]])
    balls = ctx.clip(breeding(local[:, None], ctx.rng.uniform(-10, 10, 6, 4), lo[:, None], hi[:, None],
                              ctx.rng.random(6, 4), ctx.rng.random(6, 4)), lo[:, None], hi[:, None])
    assert np.all(balls[..., :2] == hi[:, None, :2])  # inverted: always the upper end
    assert np.all((balls[..., 2:] >= lo[:, None, 2:]) & (balls[..., 2:] <= hi[:, None, 2:]))
    lo_s, hi_s = region(local, 0.4, ctx, swap=True)
    assert np.all(lo_s <= hi_s)


def test_paper_intent_switches_change_the_numbers_but_keep_the_contract():
    base = minimize("DBO", "f5", seeds=[1], iterations=60, dim=10)
    for switch in ("dance_exclusion", "swap_inverted_bounds"):
        res = minimize("DBO", "f5", seeds=[1], iterations=60, dim=10, **{switch: True})
        assert res.evals_used[0] == base.evals_used[0]
    per_beetle = minimize("DBO", "f5", seeds=[1], iterations=60, dim=10, shared_obstacle_draw=False)
    from_bests = minimize("DBO", "f5", seeds=[1], iterations=60, dim=10, leaders_from_trials=False)
    assert not np.array_equal(per_beetle.trace, base.trace)
    assert not np.array_equal(from_bests.trace, base.trace)
