"""HHO, SSA and FOA against literal, per-individual transcriptions of their authors' MATLAB codes."""

import math

import numpy as np
import pytest

import optimizers
import optimizers.metaheuristics.foa  # noqa: F401  (registers FOA)
import optimizers.metaheuristics.hho  # noqa: F401  (registers HHO)
import optimizers.metaheuristics.ssa  # noqa: F401  (registers SSA)
from harness import minimize
from harness.run.context import Context
from harness.run.streams import Streams
from optimizers.metaheuristics.dbo import matlab_round
from optimizers.metaheuristics.hho import levy_sigma
from problems.base import Function
from tests.matlab import bounds, shifted, sphere


class Calls:
    """An objective that counts its calls and keeps the best value seen (the harness's record).

    With a box, only points inside it count for the record (as the harness records
    for optimizers that evaluate outside the box).
    """

    def __init__(self, fn, lo=-math.inf, hi=math.inf):
        self.fn, self.n, self.best, self.best_x = fn, 0, math.inf, None
        self.lo, self.hi = lo, hi

    def __call__(self, x):
        self.n += 1
        value = float(self.fn(x))
        inside = np.all((x >= self.lo) & (x <= self.hi))
        if inside and value < self.best:
            self.best, self.best_x = value, x.copy()
        return value


def run_steps(name, problem, seeds, T, N, **params):
    """Drive an optimizer by hand; return the context and the state after init and each step."""
    opt = optimizers.get(name, **params)
    ctx = Context(problem, seeds, N, T, check_bounds=not type(opt).in_bounds)
    states = [opt.init(ctx)]
    records = [ctx.best_f.copy()]
    for t in range(1, T + 1):
        ctx.t = t
        states.append(opt.step(ctx, states[-1]))
        records.append(ctx.best_f.copy())
    return ctx, states, np.array(records).T


# -- HHO ----------------------------------------------------------------------------------------------


def levy(u, v, beta=1.5):
    """HHO.m's Levy(d), fed the normal numbers u, v."""
    sigma = (math.gamma(1 + beta) * math.sin(math.pi * beta / 2)
             / (math.gamma((1 + beta) / 2) * beta * 2 ** ((beta - 1) / 2))) ** (1 / beta)
    u = u * sigma
    return u / np.abs(v) ** (1 / beta)


def hho_matlab(fobj, lb, ub, N, dim, T, rng):
    """HHO.m line by line for one run, reading its random numbers from ``rng``.

    The random numbers are taken in the order the vectorised code draws them
    (every hawk's full set, whatever branch it takes); everything else is the
    MATLAB code, hawk by hawk, in place. After the loop, one more sweep: the
    harness evaluates the last move, which HHO.m never does.
    """
    lb, ub = np.full(dim, lb, float), np.full(dim, ub, float)
    Rabbit_Location, Rabbit_Energy = np.zeros(dim), math.inf
    X = (rng.random(N, dim) * (ub - lb) + lb)[0]
    CNVG, record = [], []

    def sweep():
        nonlocal Rabbit_Energy, Rabbit_Location
        for i in range(N):
            FU, FL = X[i] > ub, X[i] < lb
            X[i] = X[i] * ~(FU | FL) + ub * FU + lb * FL
            fitness = fobj(X[i])
            if fitness < Rabbit_Energy:
                Rabbit_Energy, Rabbit_Location = fitness, X[i].copy()

    t = 0
    while t < T:
        sweep()
        record.append(fobj.best)
        E1 = 2 * (1 - (t / T))
        E0s, qs, ks = rng.random(N, 1)[0, :, 0], rng.random(N, 1)[0, :, 0], rng.integers(0, N, N)[0]
        r1s, r2s, r3s, r4s, rs = (rng.random(N, 1)[0, :, 0] for _ in range(5))
        Js = rng.random(N, 1)[0, :, 0]
        S, u, v = rng.random(N, dim)[0], rng.normal(N, dim)[0], rng.normal(N, dim)[0]
        for i in range(N):
            E0 = 2 * E0s[i] - 1
            Escaping_Energy = E1 * E0
            if abs(Escaping_Energy) >= 1:
                q = qs[i]
                X_rand = X[ks[i]].copy()
                if q < 0.5:
                    X[i] = X_rand - r1s[i] * np.abs(X_rand - 2 * r2s[i] * X[i])
                elif q >= 0.5:
                    X[i] = (Rabbit_Location - X.mean(axis=0)) - r3s[i] * ((ub - lb) * r4s[i] + lb)
            elif abs(Escaping_Energy) < 1:
                r = rs[i]
                if r >= 0.5 and abs(Escaping_Energy) < 0.5:
                    X[i] = Rabbit_Location - Escaping_Energy * np.abs(Rabbit_Location - X[i])
                if r >= 0.5 and abs(Escaping_Energy) >= 0.5:
                    Jump_strength = 2 * (1 - Js[i])
                    X[i] = (Rabbit_Location - X[i]) - Escaping_Energy * np.abs(Jump_strength * Rabbit_Location - X[i])
                if r < 0.5 and abs(Escaping_Energy) >= 0.5:
                    Jump_strength = 2 * (1 - Js[i])
                    X1 = Rabbit_Location - Escaping_Energy * np.abs(Jump_strength * Rabbit_Location - X[i])
                    if fobj(X1) < fobj(X[i]):
                        X[i] = X1
                    else:
                        X2 = (Rabbit_Location - Escaping_Energy * np.abs(Jump_strength * Rabbit_Location - X[i])
                              + S[i] * levy(u[i], v[i]))
                        if fobj(X2) < fobj(X[i]):
                            X[i] = X2
                if r < 0.5 and abs(Escaping_Energy) < 0.5:
                    Jump_strength = 2 * (1 - Js[i])
                    X1 = Rabbit_Location - Escaping_Energy * np.abs(Jump_strength * Rabbit_Location - X.mean(axis=0))
                    if fobj(X1) < fobj(X[i]):
                        X[i] = X1
                    else:
                        X2 = (Rabbit_Location
                              - Escaping_Energy * np.abs(Jump_strength * Rabbit_Location - X.mean(axis=0))
                              + S[i] * levy(u[i], v[i]))
                        if fobj(X2) < fobj(X[i]):
                            X[i] = X2
        t = t + 1
        CNVG.append(Rabbit_Energy)
    sweep()
    CNVG.append(Rabbit_Energy)
    record.append(fobj.best)
    return np.array(CNVG), np.array(record), X, Rabbit_Location


@pytest.mark.parametrize("fn, lo, hi, N", [(sphere, -100.0, 100.0, 30), (shifted, -10.0, 10.0, 30),
                                           (shifted, -2.0, 10.0, 7)])
def test_in_place_hho_equals_the_matlab_transcription(fn, lo, hi, N):
    dim, T, seeds = 5, 60, [3, 11]
    problem = Function(fn, name="p", dim=dim, lower=lo, upper=hi)
    ctx, states, trace = run_steps("HHO", problem, seeds, T, N)
    for row, seed in enumerate(seeds):
        fobj = Calls(fn, lo, hi)
        cnvg, record, X, rabbit = hho_matlab(fobj, lo, hi, N, dim, T, Streams([seed]))
        assert np.array_equal([s.rabbit.score[row] for s in states], cnvg)
        assert np.array_equal(states[-1].x[row], X)
        assert np.array_equal(states[-1].rabbit.pos[row], rabbit)
        # The record (every evaluated point inside the box, dives included) is the transcription's.
        assert np.array_equal(trace[row], record)
        assert np.array_equal(ctx.best_x[row], fobj.best_x)
        # Charged exactly the code's calls (and the one extra final sweep the transcription also makes).
        assert ctx.evals[row] == fobj.n


def test_hho_dives_are_charged_per_run_and_cached_fitness_gives_the_same_numbers():
    problem = Function(shifted, name="p", dim=6, lower=-10, upper=10)
    fresh = minimize("HHO", problem, seeds=[0, 1, 2], iterations=50, pop_size=20)
    cached = minimize("HHO", problem, seeds=[0, 1, 2], iterations=50, pop_size=20, reevaluate=False)
    assert np.array_equal(fresh.trace, cached.trace) and np.array_equal(fresh.best_x, cached.best_x)
    dives = cached.evals_used - (20 + 50 * 20)  # 1 or 2 calls per diving hawk; fresh pays f(X) again
    assert np.all(dives > 0) and len(set(fresh.evals_used)) > 1
    assert np.all(fresh.evals_used - (20 + 50 * 20) == 2 * dives)
    init, per_iteration = optimizers.get("HHO").evaluations(20)
    assert np.all(fresh.evals[:, 0] == init) and np.all(np.diff(fresh.evals, axis=1) >= per_iteration)


def test_hho_defaults_are_the_code_and_the_levy_sigma_is_0_6966():
    hho = optimizers.get("HHO")
    assert (hho.beta, hho.levy_scale, hho.in_place, hho.reevaluate, hho.clip_dives) == (1.5, 1.0, True, True, False)
    assert levy_sigma(1.5) == pytest.approx(0.696574502, abs=1e-9)


def test_hho_readings_change_the_numbers_but_keep_the_contract():
    problem = Function(shifted, name="p", dim=8, lower=-10, upper=10)
    base = minimize("HHO", problem, seeds=[5], iterations=60)
    for params in ({"in_place": False}, {"levy_scale": 0.01}, {"clip_dives": True}):
        res = minimize("HHO", problem, seeds=[5], iterations=60, **params)
        assert not np.array_equal(res.trace, base.trace), params
        assert res.evals_used[0] > 30 + 60 * 30  # the sweeps, and some dives


class Logged(Function):
    def __init__(self, fn, dim, lo, hi):
        super().__init__(fn, name="logged", dim=dim, lower=lo, upper=hi)
        self.points = []

    def evaluate(self, X):
        self.points.append(X.reshape(-1, self.dim).copy())
        return super().evaluate(X)


def test_hho_evaluates_outside_the_box_only_in_unclipped_dives():
    def schwefel(X):
        return np.sum(-X * np.sin(np.sqrt(np.abs(X))), axis=-1)

    for clip_dives in (False, True):
        problem = Logged(schwefel, 10, -500, 500)
        minimize("HHO", problem, seeds=range(4), iterations=100, clip_dives=clip_dives)
        X = np.concatenate(problem.points)
        outside = np.any((X < -500) | (X > 500), axis=1).mean()
        assert (outside > 0) != clip_dives


# -- SSA ----------------------------------------------------------------------------------------------


def ssa_matlab(fobj, lb, ub, pop, dim, M, rng, n_scouts=20):
    """SSA.m line by line for one run, reading its random numbers from ``rng`` in the vectorised order."""
    lb, ub = np.full(dim, lb, float), np.full(dim, ub, float)
    pNum = matlab_round(pop * 0.2)
    x = (lb + (ub - lb) * rng.random(pop, dim))[0]
    fit = np.array([fobj(x[i]) for i in range(pop)])
    pFit, pX = fit.copy(), x.copy()
    fMin, bestI = fit.min(), fit.argmin()
    bestX = x[bestI].copy()
    curve, record = [], []
    for t in range(1, M + 1):
        sortIndex = np.argsort(pFit, kind="stable")
        B = np.argmax(pFit)
        fmax, worse = pFit[B], x[B].copy()
        r2 = rng.random(1, 1)[0, 0, 0]
        r1s, Qs = rng.random(pNum, 1)[0, :, 0], rng.normal(pNum, 1)[0, :, 0]
        for i in range(1, pNum + 1):
            s = sortIndex[i - 1]
            if r2 < 0.8:
                x[s] = pX[s] * np.exp(-(i) / (r1s[i - 1] * M))
            else:
                x[s] = pX[s] + Qs[i - 1] * np.ones(dim)
            x[s] = bounds(x[s], lb, ub)
            fit[s] = fobj(x[s])
        bestII = np.argmin(fit)
        bestXX = x[bestII].copy()
        As, Qs = rng.random(pop - pNum, dim)[0], rng.normal(pop - pNum, 1)[0, :, 0]
        for i in range(pNum + 1, pop + 1):
            s = sortIndex[i - 1]
            A = np.floor(As[i - pNum - 1] * 2) * 2 - 1
            if i > pop / 2:
                x[s] = Qs[i - pNum - 1] * np.exp((worse - pX[s]) / (i) ** 2)
            else:
                # abs(pX - bestXX) * (A' * (A*A')^(-1)) * ones(1,dim): a dot product, summed in index order
                x[s] = bestXX + np.sum(np.abs(pX[s] - bestXX) * (A * (1 / (A @ A)))) * np.ones(dim)
            x[s] = bounds(x[s], lb, ub)
            fit[s] = fobj(x[s])
        n = min(n_scouts, pop)
        c = rng.permutation(pop)[0]
        b = sortIndex[c[:n]]
        betas, Ks = rng.normal(n, dim)[0], rng.random(n, 1)[0, :, 0]
        for j in range(n):
            s = sortIndex[b[j]]
            if pFit[s] > fMin:
                x[s] = bestX + betas[j] * np.abs(pX[s] - bestX)
            else:
                x[s] = pX[s] + (2 * Ks[j] - 1) * np.abs(pX[s] - worse) / (pFit[s] - fmax + 1e-50)
            x[s] = bounds(x[s], lb, ub)
            fit[s] = fobj(x[s])
        for i in range(pop):
            if fit[i] < pFit[i]:
                pFit[i], pX[i] = fit[i], x[i].copy()
            if pFit[i] < fMin:
                fMin, bestX = pFit[i], pX[i].copy()
        curve.append(fMin)
        record.append(fobj.best)
    return fMin, bestX, np.array(curve), np.array(record), pX


@pytest.mark.parametrize("fn, lo, hi, N, n_scouts", [(sphere, -100.0, 100.0, 30, 20), (shifted, -10.0, 10.0, 30, 20),
                                                     (shifted, -10.0, 10.0, 12, 20), (sphere, -5.0, 5.0, 40, 4)])
def test_vectorised_ssa_equals_the_matlab_transcription(fn, lo, hi, N, n_scouts):
    dim, T, seeds = 5, 40, [3, 11]
    problem = Function(fn, name="p", dim=dim, lower=lo, upper=hi)
    ctx, states, trace = run_steps("SSA", problem, seeds, T, N, n_scouts=n_scouts)
    for row, seed in enumerate(seeds):
        fobj = Calls(fn)
        fmin, best_x, curve, record, pX = ssa_matlab(fobj, lo, hi, N, dim, T, Streams([seed]), n_scouts)
        assert np.array_equal([s.fMin[row] for s in states[1:]], curve)
        assert np.array_equal(states[-1].bestX[row], best_x)
        assert np.array_equal(states[-1].pX[row], pX)
        # The record holds every evaluated point, also the moves a scout's move overwrites before
        # the personal-best update (SSA.m's fMin never sees those), so it can lie below fMin.
        assert np.array_equal(trace[row, 1:], record) and np.all(record <= curve)
        assert np.array_equal(ctx.best_x[row], fobj.best_x)
        assert ctx.evals[row] == fobj.n == N + T * (N + min(n_scouts, N))


def test_ssa_defaults_and_evaluation_count():
    ssa = optimizers.get("SSA")
    assert (ssa.PD, ssa.ST, ssa.n_scouts, ssa.SD) == (0.2, 0.8, 20, 0.1)
    assert ssa.evaluations(30) == (30, 50) and ssa.evaluations(10) == (10, 20)
    assert optimizers.get("SSA", n_scouts=None).evaluations(30) == (30, 33)
    res = minimize("SSA", Function(sphere, name="p", dim=30, lower=-100, upper=100), seeds=range(3), iterations=500)
    assert np.all(res.evals_used == 25_030)


@pytest.mark.parametrize("N", [1, 2, 3, 5])
def test_ssa_tiny_populations_stay_in_the_box(N):
    problem = Logged(shifted, 3, -10, 10)
    res = minimize("SSA", problem, seeds=range(3), iterations=30, pop_size=N)
    X = np.concatenate(problem.points)
    assert np.all((X >= -10) & (X <= 10)) and np.all(np.isfinite(res.best_f))
    assert np.all(res.evals_used == N + 30 * (N + min(20, N)))


def test_ssa_survives_a_run_without_finite_values():
    def nowhere(X):
        return np.full(X.shape[:-1], np.inf)

    problem = Logged(nowhere, 3, -10, 10)
    minimize("SSA", problem, seeds=range(2), iterations=10, pop_size=6)
    X = np.concatenate(problem.points)
    assert np.all((X >= -10) & (X <= 10))


# -- FOA ----------------------------------------------------------------------------------------------


def foa_matlab(fobj, lb, ub, sizepop, dim, maxgen, rng, axis_init="bounds"):
    """Pan's appendix code, coordinate by coordinate in D dimensions, minimising; random numbers from ``rng``."""
    lb, ub = np.full(dim, lb, float), np.full(dim, ub, float)
    lo, hi = (np.zeros(dim), np.full(dim, 10.0)) if axis_init == "pan" else (lb, ub)
    X_axis = (lo + (hi - lo) * rng.random(dim))[0]
    Y_axis = (lo + (hi - lo) * rng.random(dim))[0]

    def osphresis():
        ux, uy = rng.random(sizepop, dim)[0], rng.random(sizepop, dim)[0]
        X, Y, Smell = np.empty((sizepop, dim)), np.empty((sizepop, dim)), np.empty(sizepop)
        for i in range(sizepop):
            S = np.empty(dim)
            for j in range(dim):
                X[i, j] = X_axis[j] + 2 * ux[i, j] - 1
                Y[i, j] = Y_axis[j] + 2 * uy[i, j] - 1
                D = math.sqrt(X[i, j] ** 2 + Y[i, j] ** 2)
                S[j] = 1 / D
            Smell[i] = fobj(bounds(S, lb, ub))
        return X, Y, Smell

    X, Y, Smell = osphresis()
    bestindex = int(np.argmin(Smell))
    X_axis, Y_axis, Smellbest = X[bestindex].copy(), Y[bestindex].copy(), Smell[bestindex]
    yy = []
    for g in range(maxgen):
        X, Y, Smell = osphresis()
        bestindex = int(np.argmin(Smell))
        if Smell[bestindex] < Smellbest:
            X_axis, Y_axis, Smellbest = X[bestindex].copy(), Y[bestindex].copy(), Smell[bestindex]
        yy.append(Smellbest)
    return np.array(yy), X_axis, Y_axis


@pytest.mark.parametrize("fn, lo, hi, axis_init", [(sphere, -100.0, 100.0, "pan"), (shifted, -10.0, 10.0, "pan"),
                                                   (sphere, -100.0, 100.0, "bounds")])
def test_vectorised_foa_equals_the_transcription_of_pans_code(fn, lo, hi, axis_init):
    dim, T, seeds, N = 5, 60, [3, 11], 30
    problem = Function(fn, name="p", dim=dim, lower=lo, upper=hi)
    ctx, states, trace = run_steps("FOA", problem, seeds, T, N, axis_init=axis_init)
    for row, seed in enumerate(seeds):
        fobj = Calls(fn)
        yy, X_axis, Y_axis = foa_matlab(fobj, lo, hi, N, dim, T, Streams([seed]), axis_init)
        assert np.array_equal([s.Smellbest[row] for s in states[1:]], yy)
        assert np.array_equal(trace[row, 1:], yy)
        assert np.array_equal(states[-1].X_axis[row], X_axis) and np.array_equal(states[-1].Y_axis[row], Y_axis)
        assert ctx.evals[row] == fobj.n == N * (T + 1)


def test_foa_defaults_and_its_structural_floor():
    foa = optimizers.get("FOA")
    assert (foa.FR, foa.axis_init) == (1.0, "bounds") and foa.evaluations(30) == (30, 30)
    with pytest.raises(optimizers.ParameterError):
        optimizers.get("FOA", axis_init="origin")
    # S = 1/Dist > 0: FOA never proposes a negative coordinate, whatever the box.
    problem = Logged(shifted, 4, -10, 10)
    minimize("FOA", problem, seeds=range(3), iterations=50)
    assert np.all(np.concatenate(problem.points) > 0)
