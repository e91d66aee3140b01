"""AEDBO and its ablations: a literal transcription of the paper's equations, and the equations themselves."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy import stats

import optimizers
import optimizers.metaheuristics.aedbo  # noqa: F401  (registers AEDBO, DBO1-DBO4)
from harness import minimize
from harness.run.context import Context
from harness.run.streams import Streams
from optimizers.metaheuristics.aedbo import (
    AEDBO,
    adaptive_convergence_factor,
    adaptive_role_bounds,
    centroid_opposition,
    rolling_proportion,
    tent_sequence,
)
from optimizers.metaheuristics.dbo import DBOState
from problems.base import Function
from tests.matlab import bounds, shifted, sphere

ALL_OFF = dict(initialization=False, convergence=False, population=False, mutation=False)


def mround(x):
    return int(math.floor(abs(x) + 0.5)) * (1 if x >= 0 else -1)


def aedbo_literal(fobj, lb, ub, pop, dim, M, rng, branch="standard", joins=True, variates="coordinate"):
    """AEDBO with all four strategies, beetle by beetle and coordinate by coordinate.

    The paper's equations (58)-(75) on top of Matlab/DBO.m, with the reading of
    the module docstring (standard Tent branch, mod 1, best N in order of
    fitness, roles 6:7 between breeders and foragers, σ = 1, mutant into X^b and
    the best beetle, variates per coordinate) or the alternatives ``branch="printed"``, ``joins=False``,
    ``variates="shared"``,
    reading the random numbers in the vectorised code's order.
    """
    lb, ub = np.full(dim, lb, float), np.full(dim, ub, float)
    first = lambda a: a[0]  # noqa: E731  (the single run of a one-seed stream)
    # Eqs. (59)-(60): the chaotic sequence along the dimensions of each beetle.
    start, reseed, noise = first(rng.random(pop, 1)), first(rng.random(pop, dim - 1)), first(rng.random(pop, dim - 1))
    X = np.empty((pop, dim))
    for i in range(pop):
        z = start[i, 0]
        X[i, 0] = lb[0] + (ub[0] - lb[0]) * z
        for j in range(1, dim):
            if z == 0:
                z = 1 - 1.0 * reseed[i, j - 1] + noise[i, j - 1] / pop
            elif z < 0.5 and branch == "standard":
                z = z / 0.5 + noise[i, j - 1] / pop
            elif z < 0.5:
                z = 1 - z / 0.5 + noise[i, j - 1] / pop
            else:
                z = (1 - z) / (1 - 0.5) + noise[i, j - 1] / pop
            z = z % 1.0
            X[i, j] = lb[j] + (ub[j] - lb[j]) * z
    # Eqs. (61)-(66): centroid opposites inside the dynamic box; the best pop of 2 pop.
    r = first(rng.random(pop, dim))
    Xo = np.empty_like(X)
    for j in range(dim):
        C = 0.0
        for i in range(pop):  # Eq. (62), summed in index order
            C += X[i, j]
        C, a, b = C / pop, X[:, j].min(), X[:, j].max()
        for i in range(pop):
            Xo[i, j] = 2 * C - X[i, j]
            if Xo[i, j] < a:
                Xo[i, j] = a + r[i, j] * (C - a)
            if Xo[i, j] > b:
                Xo[i, j] = C + r[i, j] * (b - C)
    both = np.concatenate([X, Xo])
    both_fit = [fobj(v) for v in both]
    keep = sorted(range(2 * pop), key=lambda k: both_fit[k])[:pop]
    x = both[keep].copy()
    fit = np.array([both_fit[k] for k in keep])
    pFit, pX = fit.copy(), x.copy()
    XX = pX.copy()
    fMin, bestX = fit.min(), x[fit.argmin()].copy()
    curve = []
    for t in range(1, M + 1):
        # Eqs. (68)-(71): the role counts at this iteration.
        c, P1, P2 = np.cos(np.pi * t / M), (0.4 + 0.2) / 2, (0.4 - 0.2) / 2
        P = P1 + P2 * c if t <= M / 2 else P1 - P2 * (-c)
        rest = 1 - 0.6  # breeders + foragers: 1 - P - (0.6 - P), split 6:7
        n1, n2, n3 = mround(pop * P), mround(pop * (P + rest * (6 / 13))), mround(pop * (P + rest))
        worse = x[np.argmax(fit)].copy()
        r2 = first(rng.random(1, 1))[0, 0]
        a_draw = first(rng.random(n1, 1))[:, 0]
        aaa = first(rng.integers(1, 181, n1, 1))[:, 0]
        for i in range(n1):
            if r2 < 0.9:
                a = 1 if a_draw[i] > 0.1 else -1
                x[i] = pX[i] + 0.3 * np.abs(pX[i] - worse) + a * 0.1 * XX[i]
            else:
                x[i] = pX[i] + math.tan(aaa[i] * math.pi / 180) * np.abs(pX[i] - XX[i])
            x[i] = bounds(x[i], lb, ub)
            fit[i] = fobj(x[i])
        bestXX = x[np.argmin(fit)].copy()
        # Eq. (67) in place of 1 - t/M.
        if t <= M / 2:
            R = 1 - (np.exp(2 * t / M) - 1) / (2 * (np.e - 1))
        else:
            R = (np.exp(2 * (1 - t / M)) - 1) / (2 * (np.e - 1))
        Xnew1, Xnew2 = bounds(bestXX * (1 - R), lb, ub), bounds(bestXX * (1 + R), lb, ub)
        Xnew11, Xnew22 = bounds(bestX * (1 - R), lb, ub), bounds(bestX * (1 + R), lb, ub)
        b1, b2 = first(rng.random(n2 - n1, dim)), first(rng.random(n2 - n1, dim))
        for i in range(n1, n2):
            x[i] = bestXX + (b1[i - n1] * (pX[i] - Xnew1) + b2[i - n1] * (pX[i] - Xnew2))
            x[i] = bounds(x[i], Xnew1, Xnew2)
        C1, C2 = first(rng.normal(n3 - n2, 1))[:, 0], first(rng.random(n3 - n2, dim))
        for i in range(n2, n3):
            x[i] = pX[i] + (C1[i - n2] * (pX[i] - Xnew11) + C2[i - n2] * (pX[i] - Xnew22))
            x[i] = bounds(x[i], lb, ub)
        g = first(rng.normal(pop - n3, dim))
        for i in range(n3, pop):
            x[i] = bestX + g[i - n3] * (np.abs(pX[i] - bestXX) + np.abs(pX[i] - bestX)) * 0.5
            x[i] = bounds(x[i], lb, ub)
        for i in range(n1, pop):
            fit[i] = fobj(x[i])
        XX = pX.copy()
        for i in range(pop):
            if fit[i] < pFit[i]:
                pFit[i], pX[i] = fit[i], x[i].copy()
            if pFit[i] < fMin:
                fMin, bestX = pFit[i], pX[i].copy()
        # Eqs. (72)-(75), Algorithm line 22: mutate the best, keep it if strictly better.
        n = dim if variates == "coordinate" else 1
        cau, gau = first(rng.cauchy(n)), first(rng.normal(n))
        lam1, lam2 = 1 - t**2 / M**2, t**2 / M**2
        pick = (lambda j: j) if variates == "coordinate" else (lambda j: 0)  # noqa: E731
        U = np.array([bestX[j] * (1 + lam1 * 1.0 * cau[pick(j)] + lam2 * 1.0 * gau[pick(j)]) for j in range(dim)])
        U = bounds(U, lb, ub)
        fU = fobj(U)
        if fU < fMin:
            holder = int(np.argmin(pFit))
            fMin, bestX = fU, U.copy()
            if joins:
                pFit[holder], pX[holder] = fU, U.copy()
        curve.append(fMin)
    return fMin, bestX, np.array(curve)


@pytest.mark.parametrize(
    "fn, lo, hi, pop, dim, T, params",
    [
        (sphere, -100.0, 100.0, 30, 5, 40, {}),
        (shifted, -10.0, 10.0, 30, 5, 40, {}),
        (shifted, -10.0, 10.0, 13, 5, 40, {}),
        (sphere, -100.0, 100.0, 30, 12, 25, {}),
        (shifted, -10.0, 10.0, 30, 5, 40, {"branch": "printed", "joins": False}),
        (shifted, -10.0, 10.0, 30, 5, 40, {"variates": "shared"}),
        (sphere, -100.0, 100.0, 13, 7, 30, {"variates": "shared", "joins": False}),
    ],
)
def test_vectorised_aedbo_equals_the_literal_transcription(fn, lo, hi, pop, dim, T, params):
    seeds = [3, 11]
    problem = Function(fn, name="p", dim=dim, lower=lo, upper=hi)
    ours = {"tent_branch": params.get("branch", "standard"), "mutant_joins_population": params.get("joins", True),
            "mutation_variates": params.get("variates", "coordinate")}
    res = minimize("AEDBO", problem, seeds=seeds, iterations=T, pop_size=pop, **ours)
    for row, seed in enumerate(seeds):
        fmin, best_x, curve = aedbo_literal(lambda v: float(fn(v)), lo, hi, pop, dim, T, Streams([seed]), **params)
        assert np.array_equal(res.trace[row, 1:], curve)
        assert res.best_f[row] == fmin
        assert np.array_equal(res.best_x[row], best_x)


def named_or_sphere(name):
    if name == "sphere":
        return Function(sphere, name="sphere", dim=6, lower=-100, upper=100)
    problems = pytest.importorskip("problems")
    try:
        return problems.get(name)
    except Exception as exc:  # the benchmark suite is written separately
        pytest.skip(f"problem {name} not available: {exc}")


@pytest.mark.parametrize("name", ["f5", "f13", "sphere"])
@pytest.mark.parametrize("pop", [30, 7])
def test_all_strategies_off_is_dbo_bit_for_bit(name, pop):
    problem = named_or_sphere(name)
    ours = minimize(optimizers.get("AEDBO", **ALL_OFF), problem, seeds=[0, 5, 9], iterations=60, pop_size=pop)
    dbo = minimize("DBO", problem, seeds=[0, 5, 9], iterations=60, pop_size=pop)
    assert np.array_equal(ours.trace, dbo.trace) and np.array_equal(ours.evals, dbo.evals)
    assert np.array_equal(ours.best_x, dbo.best_x)


def test_registered_names_are_configurations_of_one_implementation():
    expected = {
        "AEDBO": (True, True, True, True),
        "DBO1": (True, False, False, False),
        "DBO2": (False, True, False, False),
        "DBO3": (False, False, True, False),
        "DBO4": (False, False, False, True),
    }
    for name, switches in expected.items():
        opt = optimizers.get(name)
        assert type(opt) is AEDBO and type(opt).implementation == "AEDBO"
        assert (opt.initialization, opt.convergence, opt.population, opt.mutation) == switches
    assert optimizers.get("DBO4", mutation=False) == optimizers.get("AEDBO", **ALL_OFF)


@pytest.mark.parametrize(
    "name, init, per_iteration",
    [("AEDBO", 60, 31), ("DBO1", 60, 30), ("DBO2", 30, 30), ("DBO3", 30, 30), ("DBO4", 30, 31)],
)
def test_evaluations_are_declared_and_counted(name, init, per_iteration):
    problem = Function(sphere, name="p", dim=4, lower=-5, upper=5)
    opt = optimizers.get(name)
    assert opt.evaluations(30) == (init, per_iteration)
    res = minimize(opt, problem, seeds=[1, 2], iterations=25, pop_size=30)
    assert np.all(res.evals[:, 0] == init)
    assert np.all(np.diff(res.evals, axis=1) == per_iteration)


# -- Eq. (59): the improved Tent map --------------------------------------------------------------


def tent_population(seed, pop, dim, branch="standard", wrap="mod", n=400):
    rng = np.random.default_rng(seed)
    start, reseed, noise = rng.random((n, pop, 1)), rng.random((n, pop, dim - 1)), rng.random((n, pop, dim - 1))
    return tent_sequence(start, reseed, noise, pop, 1.0, 0.5, branch, wrap)


@pytest.mark.parametrize("branch", ["standard", "printed"])
def test_tent_map_stays_in_the_unit_interval_and_is_close_to_uniform(branch):
    z = tent_population(2024, 30, 30, branch)
    assert z.min() >= 0.0 and z.max() < 1.0
    counts, _ = np.histogram(z, bins=20, range=(0.0, 1.0))
    assert stats.chisquare(counts).pvalue > 0.01
    assert stats.kstest(z.ravel(), "uniform").statistic < 0.005


def test_tent_wrap_clip_is_not_uniform_but_stays_in_range():
    z = tent_population(2024, 30, 30, wrap="clip")
    assert z.min() >= 0.0 and z.max() <= 1.0
    counts, _ = np.histogram(z, bins=20, range=(0.0, 1.0))
    assert stats.chisquare(counts).pvalue < 1e-6


def test_tent_readings_differ_in_the_correlation_of_neighbouring_coordinates():
    lag1 = {}
    for branch in ("standard", "printed"):
        z = tent_population(7, 30, 30, branch)
        a, b = z[..., :-1].ravel(), z[..., 1:].ravel()
        lag1[branch] = np.corrcoef(a, b)[0, 1]
    assert abs(lag1["standard"]) < 0.03
    assert -0.5 < lag1["printed"] < -0.4


def test_tent_map_branches_at_hand_computed_points():
    zero = np.zeros(3)
    start = np.array([[0.0], [0.25], [0.75]])
    reseed, noise = np.full((3, 1), 0.3), np.full((3, 1), 0.6)
    N = 3
    std = tent_sequence(start, reseed, noise, N, 1.0, 0.5, "standard", "mod")[:, 1]
    printed = tent_sequence(start, reseed, noise, N, 1.0, 0.5, "printed", "mod")[:, 1]
    assert np.allclose(std, [1 - 0.3 + 0.2, 0.5 + 0.2, 0.5 + 0.2])
    assert np.allclose(printed, [1 - 0.3 + 0.2, 0.5 + 0.2, 0.5 + 0.2])
    start, quiet = np.array([[0.1], [0.9]]), zero[:2, None]
    assert np.allclose(tent_sequence(start, quiet, quiet, N, 1, 0.5, "standard", "mod")[:, 1], [0.2, 0.2])
    assert np.allclose(tent_sequence(start, quiet, quiet, N, 1, 0.5, "printed", "mod")[:, 1], [0.8, 0.2])
    # 0.9 -> 0.2 + 0.99 = 1.19: wrapped by mod 1, clip or reflect.
    over = np.array([[0.9]]), np.zeros((1, 1)), np.full((1, 1), 0.99 * N)
    assert np.allclose(tent_sequence(*over, N, 1, 0.5, "standard", "mod")[0, 1], 0.19)
    assert np.allclose(tent_sequence(*over, N, 1, 0.5, "standard", "clip")[0, 1], 1.0)
    assert np.allclose(tent_sequence(*over, N, 1, 0.5, "standard", "reflect")[0, 1], 0.81)


def test_initial_population_is_in_the_box_and_the_best_of_2n():
    problem = Function(shifted, name="p", dim=8, lower=-10, upper=10)
    opt = optimizers.get("DBO1")
    ctx = Context(problem, seeds=[4, 8], pop_size=30, T=10)
    s = opt.init(ctx)
    assert ctx.evals.tolist() == [60, 60]
    assert np.all((s.pX >= -10) & (s.pX <= 10))
    assert np.all(np.diff(s.pFit, axis=1) >= 0)  # the kept half, in order of fitness
    assert np.array_equal(s.fit, problem(s.x)) and ctx.best_f.tolist() == s.pFit[:, 0].tolist()


# -- Eqs. (61)-(66): centroid opposition-based learning -------------------------------------------


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 12), st.integers(1, 6), st.integers(0, 2**31 - 1))
def test_opposites_lie_inside_the_dynamic_bounds(pop, dim, seed):
    rng = np.random.default_rng(seed)
    X = rng.uniform(-50, 80, (2, pop, dim)) * rng.choice([1e-3, 1.0, 1e3])
    O = centroid_opposition(X, rng.random((2, pop, dim)))
    assert np.all(O >= X.min(axis=1, keepdims=True)) and np.all(O <= X.max(axis=1, keepdims=True))


def test_opposite_points_by_hand():
    X = np.array([[[0.0, 0.0], [2.0, 1.0], [10.0, 2.0]]])  # centroid (4, 1), box [0, 10] x [0, 2]
    O = centroid_opposition(X, np.full_like(X, 0.5))
    # 2C - X = (8, 2), (6, 1), (-2, 0); -2 < a = 0 -> 0 + 0.5 (4 - 0) = 2.
    assert np.allclose(O, [[[8.0, 2.0], [6.0, 1.0], [2.0, 0.0]]])


# -- Eq. (67): the adaptive convergence factor ----------------------------------------------------


def test_convergence_factor_at_hand_computed_points():
    T = 500
    assert adaptive_convergence_factor([0, T / 2, T], T).tolist() == pytest.approx([1.0, 0.5, 0.0], abs=1e-15)
    quarter = 1 - (math.exp(0.5) - 1) / (2 * (math.e - 1))
    assert adaptive_convergence_factor(T / 4, T) == pytest.approx(quarter)  # 0.8112...
    assert adaptive_convergence_factor(3 * T / 4, T) == pytest.approx(1 - quarter)
    t = np.arange(T + 1)
    R = adaptive_convergence_factor(t, T)
    assert np.all(np.diff(R) < 0)
    assert np.allclose(R + R[::-1], 1.0)  # point-symmetric about (T/2, 1/2)
    slope = -np.diff(R)
    assert np.all(np.diff(slope[: T // 2]) > 0)  # slowly, then quickly, down to T/2
    assert np.all(np.diff(slope[T // 2 :]) < 0)  # quickly, then slowly, after T/2
    assert np.all(R[1:T // 2] > 1 - t[1:T // 2] / T) and np.all(R[T // 2 + 1 : -1] < 1 - t[T // 2 + 1 : -1] / T)


def test_convergence_switch_replaces_only_the_factor():
    assert AEDBO(**ALL_OFF).convergence_factor(100, 500) == 1 - 100 / 500
    assert AEDBO().convergence_factor(250, 500) == pytest.approx(0.5)


# -- Eqs. (68)-(71): the rolling-beetle proportion and the role counts ----------------------------


def test_rolling_proportion_at_hand_computed_points():
    T = 500
    assert rolling_proportion([0, T / 2, T], T, 0.4, 0.2, 1.0).tolist() == pytest.approx([0.4, 0.3, 0.2])
    assert rolling_proportion(T / 3, T, 0.4, 0.2, 1.0) == pytest.approx(0.3 + 0.1 * 0.5)
    assert rolling_proportion(2 * T / 3, T, 0.4, 0.2, 1.0) == pytest.approx(0.3 - 0.1 * 0.5)
    P = rolling_proportion(np.arange(T + 1), T, 0.4, 0.2, 0.5)
    assert np.all(np.diff(P) <= 0) and P[0] == pytest.approx(0.4) and P[-1] == pytest.approx(0.2)


def test_role_counts_at_n30_start_and_end():
    assert adaptive_role_bounds(30, 0.4, 0.6, 6 / 13) == (12, 18, 24)  # 12 / 6 / 6 / 6
    assert adaptive_role_bounds(30, 0.2, 0.6, 6 / 13) == (6, 12, 18)  # 6 / 6 / 6 / 12


@pytest.mark.parametrize("N", [1, 2, 3, 5, 7, 10, 13, 29, 30, 31, 50, 64, 100, 257])
def test_role_counts_sum_to_n_and_depend_on_t_only(N):
    opt, T = AEDBO(), 97
    problem = Function(sphere, name="p", dim=2, lower=-1, upper=1)
    ctx = Context(problem, seeds=[0], pop_size=N, T=T)
    for t in range(0, T + 1):
        ctx.t = t
        n1, n2, n3 = opt.role_bounds(ctx)
        counts = (n1, n2 - n1, n3 - n2, N - n3)
        assert min(counts) >= 0 and sum(counts) == N
        thieves = N - n3
        assert abs(thieves - N * (0.6 - rolling_proportion(t, T, 0.4, 0.2, 1.0))) <= 1
        assert abs(n1 - N * rolling_proportion(t, T, 0.4, 0.2, 1.0)) <= 0.5 + 1e-12


# -- Eqs. (72)-(75): the Cauchy-Gaussian mutation of the best -------------------------------------


class Scripted:
    """A problem whose value at the mutant is chosen by the test."""

    name, dim = "scripted", 3
    lower, upper = np.full(3, -5.0), np.full(3, 5.0)

    def __init__(self, value):
        self.value = value

    def __call__(self, X):
        return np.full(X.shape[:-1], self.value)


def state(R=2, N=4, D=3):
    rng = np.random.default_rng(0)
    pX = rng.uniform(-5, 5, (R, N, D))
    pFit = np.array([[3.0, 1.0, 2.0, 1.0], [5.0, 4.0, 0.5, 6.0]])
    best = np.argmin(pFit, axis=1)
    return DBOState(x=pX.copy(), fit=pFit.copy(), pX=pX, pFit=pFit, XX=pX.copy(),
                    bestX=pX[np.arange(R), best], fMin=pFit[np.arange(R), best])


@pytest.mark.parametrize("joins", [True, False])
def test_mutation_is_greedy_and_costs_one_evaluation(joins):
    opt = AEDBO(mutant_joins_population=joins)
    s = state()
    ctx = Context(Scripted(0.75), seeds=[0, 1], pop_size=4, T=10)
    ctx.t = 3
    out = opt.mutate(ctx, s)
    assert ctx.evals.tolist() == [1, 1]
    # run 0: 0.75 < 1.0 -> accepted (into beetle 1, the first of the two best); run 1: 0.75 > 0.5 -> rejected.
    assert out.fMin.tolist() == [0.75, 0.5]
    assert np.array_equal(out.bestX[1], s.bestX[1]) and not np.array_equal(out.bestX[0], s.bestX[0])
    assert np.all((out.bestX >= -5) & (out.bestX <= 5))
    expected = s.pFit.copy()
    if joins:
        expected[0, 1] = 0.75
        assert np.array_equal(out.pX[0, 1], out.bestX[0])
    assert np.array_equal(out.pFit, expected)
    assert np.array_equal(out.x, s.x) and np.array_equal(out.fit, s.fit)


def test_mutant_beyond_the_budget_is_never_accepted():
    s = state()
    ctx = Context(Scripted(-1.0), seeds=[0, 1], pop_size=4, T=10, max_evals=0)
    ctx.t = 1
    out = AEDBO().mutate(ctx, s)
    assert np.array_equal(out.fMin, s.fMin) and np.array_equal(out.bestX, s.bestX)


def test_mutant_follows_eq72():
    from optimizers.metaheuristics.aedbo import cauchy_gaussian_mutant

    best = np.array([[2.0, -1.0, 0.0]])
    c, g = np.array([[1.0, 2.0, 5.0]]), np.array([[-1.0, 0.5, 3.0]])
    # t = T/2: λ1 = 3/4, λ2 = 1/4.
    U = cauchy_gaussian_mutant(best, c, g, 5, 10, 1.0)
    assert np.allclose(U, [[2 * (1 + 0.75 - 0.25), -1 * (1 + 1.5 + 0.125), 0.0]])
    assert np.allclose(cauchy_gaussian_mutant(best, c, g, 10, 10, 1.0), best * (1 + g))
    assert np.allclose(cauchy_gaussian_mutant(best, c, g, 0, 10, 2.0), best * (1 + 2 * c))


def test_shared_variates_scale_the_whole_best_vector_by_one_hand_computed_factor():
    # One run, D = 3, t = 5 of T = 10 (λ1 = 3/4, λ2 = 1/4): the mutant is X^b (1 + λ1 c + λ2 g) with
    # the one Cauchy and the one Gauss draw of the run's stream, the same factor on every coordinate.
    best = np.array([[0.5, -0.25, 1.0]])
    s = DBOState(x=best[:, None].copy(), fit=np.array([[2.0]]), pX=best[:, None].copy(), pFit=np.array([[2.0]]),
                 XX=best[:, None].copy(), bestX=best.copy(), fMin=np.array([2.0]))
    problem = Function(sphere, name="p", dim=3, lower=-1e6, upper=1e6)
    ctx = Context(problem, seeds=[4], pop_size=1, T=10)
    ctx.t = 5
    twin = Streams([4])
    c, g = float(twin.cauchy(1)[0, 0]), float(twin.normal(1)[0, 0])
    out = AEDBO(mutation_variates="shared").mutate(ctx, s)
    U = best[0] * (1 + 0.75 * c + 0.25 * g)
    fU = float(np.sum(U**2))
    assert ctx.evals.tolist() == [1]
    assert out.fMin[0] == min(fU, 2.0)
    assert np.array_equal(out.bestX[0], U if fU < 2.0 else best[0])
    ratio = U / best[0]
    assert ratio[0] == ratio[1] == ratio[2]  # one factor: the mutant lies on the ray from the origin through X^b
    ctx = Context(problem, seeds=[4], pop_size=1, T=10)
    ctx.t = 5
    twin = Streams([4])
    c, g = twin.cauchy(3)[0], twin.normal(3)[0]
    U = best[0] * (1 + 0.75 * c + 0.25 * g)  # the default: three of each, one per coordinate
    out = AEDBO().mutate(ctx, s)
    assert out.fMin[0] == min(float(np.sum(U**2)), 2.0)
    assert len(set((U / best[0]).tolist())) == 3


def test_best_so_far_never_worsens_and_matches_the_harness_record():
    problem = Function(shifted, name="p", dim=5, lower=-10, upper=10)
    res = minimize("AEDBO", problem, seeds=range(4), iterations=50, pop_size=30)
    assert np.all(np.diff(res.trace, axis=1) <= 0)
    assert np.allclose(res.best_f, problem(res.best_x))


@pytest.mark.parametrize("pop", [1, 2, 3])
@pytest.mark.parametrize("name", ["AEDBO", "DBO1", "DBO3", "DBO4"])
def test_tiny_populations_and_one_dimension(name, pop):
    for dim in (1, 3):
        problem = Function(shifted, name="p", dim=dim, lower=-10, upper=10)
        res = minimize(name, problem, seeds=[0, 1], iterations=20, pop_size=pop)
        init, per = optimizers.get(name).evaluations(pop)
        assert np.all(res.evals_used == init + 20 * per)
        assert np.all(np.isfinite(res.best_f)) and np.all(np.abs(res.best_x) <= 10)


def test_evaluation_budget_cuts_cleanly():
    problem = Function(sphere, name="p", dim=4, lower=-5, upper=5)
    res = minimize("AEDBO", problem, seeds=[0, 1], max_evals=1000, pop_size=30)
    assert np.all(res.evals_used == 1000)
    assert np.all(np.isfinite(res.best_f))


def test_bad_parameters_are_refused():
    bad_values = (dict(tent_branch="x"), dict(tent_wrap="none"), dict(tent_axis="rows"), dict(kappa=1.0),
                  dict(P_initial=0.7), dict(q=0), dict(mutation_variates="per-run"))
    for bad in bad_values:
        with pytest.raises(optimizers.ParameterError):
            optimizers.get("AEDBO", **bad)
    with pytest.raises(optimizers.ParameterError):
        optimizers.get("AEDBO", init=False)  # the switch is `initialization`: `init` is the method


def test_printed_tent_reading_changes_only_the_initial_population():
    problem = Function(shifted, name="p", dim=5, lower=-10, upper=10)
    a = minimize("DBO1", problem, seeds=[2], iterations=5)
    b = minimize("DBO1", problem, seeds=[2], iterations=5, tent_branch="printed")
    assert not np.array_equal(a.trace, b.trace) and np.array_equal(a.evals, b.evals)
    assert dataclasses.replace(AEDBO(), tent_branch="printed").params()["tent_branch"] == "printed"


@pytest.mark.parametrize("axis", ["dimension", "population", "diagonal"])
def test_tent_axes(axis):
    from optimizers.metaheuristics.aedbo import chaotic_population

    z = chaotic_population(Streams([0, 1]), 9, 4, 1.0, 0.5, "standard", "mod", axis)
    assert z.shape == (2, 9, 4) and z.min() >= 0 and z.max() < 1
    diagonal = np.all(z == z[..., :1])
    assert diagonal == (axis == "diagonal")
    # the sequence runs along its axis: neighbours are one map step apart (up to the rand/N term)
    along = z if axis == "dimension" else np.swapaxes(z, 1, 2)
    prev, nxt = along[..., :-1], along[..., 1:]
    step = np.where(prev < 0.5, 2 * prev, 2 - 2 * prev)
    assert np.all((np.mod(nxt - step, 1.0) < 1 / 9 + 1e-12) | (prev == 0))
    res = minimize("DBO1", Function(shifted, name="p", dim=4, lower=-10, upper=10), seeds=[0], iterations=3,
                   pop_size=9, tent_axis=axis)
    assert res.evals_used[0] == 18 + 3 * 9
