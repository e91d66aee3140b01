"""PSO, GWO and WOA against literal, per-individual transcriptions of their authors' MATLAB codes.

Each transcription is the MATLAB loop line by line for one run (GWO.m, WOA.m, PSO.m), reading its
random numbers from ``Streams`` in the order the vectorised code draws them. The codes evaluate at
the top of their loop, so the transcriptions run the authors' T iterations and then the sweep at the
top of the iteration after the last: the harness's ``trace[:, :T]`` must be the code's
``Convergence_curve`` and ``trace[:, T]`` the score of the last move.
"""

import numpy as np
import pytest

import optimizers
import optimizers.metaheuristics.gwo  # noqa: F401  (registers GWO)
import optimizers.metaheuristics.pso  # noqa: F401  (registers PSO)
import optimizers.metaheuristics.woa  # noqa: F401  (registers WOA)
from harness import minimize
from harness.run.context import Context
from harness.run.streams import Streams
from optimizers.metaheuristics.gwo import Leader, coefficient_a, hierarchy
from optimizers.metaheuristics.pso import inertia
from optimizers.metaheuristics.woa import in_place_search, schedules, searching
from problems.base import Function


def sphere(X):
    return np.sum(X**2, axis=-1)


def shifted(X):
    return np.sum((X - 7.5) ** 2, axis=-1)


PROBLEMS = [(sphere, -100.0, 100.0), (shifted, -10.0, 10.0)]


def return_back(x, lb, ub):
    """The codes' ``(x.*(~(Flag4ub+Flag4lb)))+ub.*Flag4ub+lb.*Flag4lb``."""
    flag_ub, flag_lb = x > ub, x < lb
    return x * ~(flag_ub | flag_lb) + ub * flag_ub + lb * flag_lb


def final_state(name, fn, lo, hi, dim, T, seed, pop, **params):
    """Drive init/step by hand for one seed and return the optimizer's last state."""
    opt = optimizers.get(name, **params)
    ctx = Context(Function(fn, name="p", dim=dim, lower=lo, upper=hi), [seed], pop, T)
    state = opt.init(ctx)
    for t in range(1, T + 1):
        ctx.t = t
        state = opt.step(ctx, state)
    return state


# -- GWO.m ---------------------------------------------------------------------------------------


def gwo_matlab(fobj, lb, ub, N, dim, Max_iter, rng):
    lb, ub = np.full(dim, lb), np.full(dim, ub)
    Alpha_pos, Alpha_score = np.zeros(dim), np.inf
    Beta_pos, Beta_score = np.zeros(dim), np.inf
    Delta_pos, Delta_score = np.zeros(dim), np.inf
    Positions = (lb + (ub - lb) * rng.random(N, dim))[0]
    curve = []

    def sweep():
        nonlocal Alpha_pos, Alpha_score, Beta_pos, Beta_score, Delta_pos, Delta_score
        for i in range(N):
            Positions[i] = return_back(Positions[i], lb, ub)
            fitness = fobj(Positions[i])
            if fitness < Alpha_score:
                Alpha_score, Alpha_pos = fitness, Positions[i].copy()
            if fitness > Alpha_score and fitness < Beta_score:
                Beta_score, Beta_pos = fitness, Positions[i].copy()
            if fitness > Alpha_score and fitness > Beta_score and fitness < Delta_score:
                Delta_score, Delta_pos = fitness, Positions[i].copy()

    l = 0
    while l < Max_iter:
        sweep()
        a = 2 - l * (2 / Max_iter)
        r1, r2 = rng.random(3, N, dim)[0], rng.random(3, N, dim)[0]
        for i in range(N):
            for j in range(dim):
                A1, C1 = 2 * a * r1[0, i, j] - a, 2 * r2[0, i, j]
                X1 = Alpha_pos[j] - A1 * abs(C1 * Alpha_pos[j] - Positions[i, j])
                A2, C2 = 2 * a * r1[1, i, j] - a, 2 * r2[1, i, j]
                X2 = Beta_pos[j] - A2 * abs(C2 * Beta_pos[j] - Positions[i, j])
                A3, C3 = 2 * a * r1[2, i, j] - a, 2 * r2[2, i, j]
                X3 = Delta_pos[j] - A3 * abs(C3 * Delta_pos[j] - Positions[i, j])
                Positions[i, j] = (X1 + X2 + X3) / 3
        l += 1
        curve.append(Alpha_score)
    sweep()  # the top of iteration T: the last move, evaluated
    leaders = [(Alpha_pos, Alpha_score), (Beta_pos, Beta_score), (Delta_pos, Delta_score)]
    return np.array(curve), Positions, leaders


@pytest.mark.parametrize("fn, lo, hi", PROBLEMS)
@pytest.mark.parametrize("pop", [30, 2])
def test_vectorised_gwo_equals_the_matlab_transcription(fn, lo, hi, pop):
    dim, T, seeds = 5, 40, [3, 11]
    problem = Function(fn, name="p", dim=dim, lower=lo, upper=hi)
    res = minimize("GWO", problem, seeds=seeds, iterations=T, pop_size=pop)
    for row, seed in enumerate(seeds):
        curve, positions, leaders = gwo_matlab(lambda v: float(fn(v)), lo, hi, pop, dim, T, Streams([seed]))
        assert np.array_equal(res.trace[row, :T], curve)
        assert res.trace[row, T] == res.best_f[row] == leaders[0][1]
        assert np.array_equal(res.best_x[row], leaders[0][0])
        state = final_state("GWO", fn, lo, hi, dim, T, seed, pop)
        assert np.array_equal(state.x[0], positions)
        for leader, (pos, score) in zip((state.alpha, state.beta, state.delta), leaders):
            assert np.array_equal(leader.pos[0], pos) and leader.score[0] == score


def test_hierarchy_equals_the_sequential_scan_with_ties_and_infs():
    rng = np.random.default_rng(0)
    R, N, D = 400, 7, 2
    fit = rng.integers(0, 5, (R, N)).astype(float)
    fit[rng.random((R, N)) < 0.2] = np.inf
    x = rng.random((R, N, D))
    scores = np.sort(rng.choice([1.0, 2.0, 3.0, np.inf], (R, 3)), axis=1)  # alpha <= beta <= delta
    start = [Leader(rng.random((R, D)), scores[:, k]) for k in range(3)]
    got = hierarchy(fit, x, *start)
    for r in range(R):
        (ap, a), (bp, b), (dp, d) = [(L.pos[r], L.score[r]) for L in start]
        for i in range(N):
            f = fit[r, i]
            if f < a:
                a, ap = f, x[r, i]
            if f > a and f < b:
                b, bp = f, x[r, i]
            if f > a and f > b and f < d:
                d, dp = f, x[r, i]
        for leader, (pos, score) in zip(got, [(ap, a), (bp, b), (dp, d)]):
            assert leader.score[r] == score and np.array_equal(leader.pos[r], pos)


def test_gwo_schedule_uses_the_codes_counter():
    assert coefficient_a(0, 500) == 2 and coefficient_a(499, 500) == pytest.approx(2 / 500)


# -- WOA.m ---------------------------------------------------------------------------------------


def woa_matlab(fobj, lb, ub, N, dim, Max_iter, rng):
    lb, ub = np.full(dim, lb), np.full(dim, ub)
    Leader_pos, Leader_score = np.zeros(dim), np.inf
    Positions = (lb + (ub - lb) * rng.random(N, dim))[0]
    curve = []

    def sweep():
        nonlocal Leader_pos, Leader_score
        for i in range(N):
            Positions[i] = return_back(Positions[i], lb, ub)
            fitness = fobj(Positions[i])
            if fitness < Leader_score:
                Leader_score, Leader_pos = fitness, Positions[i].copy()

    t = 0
    while t < Max_iter:
        sweep()
        a = 2 - t * (2 / Max_iter)
        a2 = -1 + t * (-1 / Max_iter)
        r1s, r2s, us, ps = (rng.random(N, 1)[0, :, 0] for _ in range(4))
        rand_leader_index = rng.integers(0, N, N, dim)[0]
        for i in range(N):
            r1, r2 = r1s[i], r2s[i]
            A = 2 * a * r1 - a
            C = 2 * r2
            b = 1
            l = (a2 - 1) * us[i] + 1
            p = ps[i]
            for j in range(dim):
                if p < 0.5:
                    if abs(A) >= 1:
                        X_rand = Positions[rand_leader_index[i, j], :].copy()
                        D_X_rand = abs(C * X_rand[j] - Positions[i, j])
                        Positions[i, j] = X_rand[j] - A * D_X_rand
                    elif abs(A) < 1:
                        D_Leader = abs(C * Leader_pos[j] - Positions[i, j])
                        Positions[i, j] = Leader_pos[j] - A * D_Leader
                elif p >= 0.5:
                    distance2Leader = abs(Leader_pos[j] - Positions[i, j])
                    Positions[i, j] = distance2Leader * np.exp(b * l) * np.cos(l * 2 * np.pi) + Leader_pos[j]
        t += 1
        curve.append(Leader_score)
    sweep()  # the top of iteration T: the last move, evaluated
    return np.array(curve), Positions, (Leader_pos, Leader_score)


@pytest.mark.parametrize("fn, lo, hi", PROBLEMS)
@pytest.mark.parametrize("pop", [30, 3])
def test_vectorised_woa_equals_the_matlab_transcription(fn, lo, hi, pop):
    dim, T, seeds = 5, 40, [3, 11]
    problem = Function(fn, name="p", dim=dim, lower=lo, upper=hi)
    res = minimize("WOA", problem, seeds=seeds, iterations=T, pop_size=pop)
    for row, seed in enumerate(seeds):
        curve, positions, (pos, score) = woa_matlab(lambda v: float(fn(v)), lo, hi, pop, dim, T, Streams([seed]))
        assert np.array_equal(res.trace[row, :T], curve)
        assert res.trace[row, T] == res.best_f[row] == score
        assert np.array_equal(res.best_x[row], pos)
        state = final_state("WOA", fn, lo, hi, dim, T, seed, pop)
        assert np.array_equal(state.x[0], positions)


def test_in_place_search_follows_the_longest_copy_chain():
    # Every whale searches and copies the whale just before it: one chain through all N whales.
    rng = np.random.default_rng(1)
    R, N, D = 3, 12, 4
    x, moved = rng.normal(size=(R, N, D)), rng.normal(size=(R, N, D))
    A, C = rng.uniform(1, 2, (R, N, 1)), rng.uniform(0, 2, (R, N, 1))
    k = np.broadcast_to(np.maximum(np.arange(N) - 1, 0)[None, :, None], (R, N, D)).copy()
    k[:, :, 1] = N - 1  # coordinate 1 copies a whale that has not moved yet
    search = np.ones((R, N, 1), bool)
    search[:, 5] = False  # a non-searching whale in the middle of the chain
    expected = x.copy()
    for i in range(N):
        for j in range(D):
            if search[0, i, 0]:
                expected[:, i, j] = searching(expected[:, k[0, i, j], j], expected[:, i, j], A[:, i, 0], C[:, i, 0])
            else:
                expected[:, i, j] = moved[:, i, j]
    assert np.array_equal(in_place_search(x, moved, k, search, A, C), expected)


def test_woa_schedules_use_the_codes_counter():
    assert schedules(0, 500) == (2, -1)
    a, a2 = schedules(499, 500)
    assert a == pytest.approx(2 / 500) and a2 == pytest.approx(-2 + 1 / 500)


# -- PSO.m ---------------------------------------------------------------------------------------


def pso_matlab(fobj, lb, ub, N, dim, Max_iteration, rng, Vmax, wMax=0.9, wMin=0.4, c1=2, c2=2, v_init=0.3):
    """PSO.m with every particle clipped before evaluation (the copy clips one: not reproduced)."""
    lb, ub = np.full(dim, lb), np.full(dim, ub)
    Vmax = np.broadcast_to(Vmax, (dim,))
    pos = (lb + (ub - lb) * rng.random(N, dim))[0]
    vel = v_init * rng.random(N, dim)[0] if v_init else np.zeros((N, dim))
    pBestScore, pBest = np.full(N, np.inf), np.zeros((N, dim))
    gBestScore, gBest = np.inf, np.zeros(dim)
    curve = []

    def sweep():
        nonlocal gBestScore, gBest
        for i in range(N):
            pos[i] = return_back(pos[i], lb, ub)
            fitness = fobj(pos[i])
            if pBestScore[i] > fitness:
                pBestScore[i], pBest[i] = fitness, pos[i].copy()
            if gBestScore > fitness:
                gBestScore, gBest = fitness, pos[i].copy()

    for l in range(1, Max_iteration + 1):
        sweep()
        w = wMax - l * ((wMax - wMin) / Max_iteration)
        r1, r2 = rng.random(N, dim)[0], rng.random(N, dim)[0]
        for i in range(N):
            for j in range(dim):
                vel[i, j] = (w * vel[i, j] + c1 * r1[i, j] * (pBest[i, j] - pos[i, j])
                             + c2 * r2[i, j] * (gBest[j] - pos[i, j]))
                if vel[i, j] > Vmax[j]:
                    vel[i, j] = Vmax[j]
                if vel[i, j] < -Vmax[j]:
                    vel[i, j] = -Vmax[j]
                pos[i, j] = pos[i, j] + vel[i, j]
        curve.append(gBestScore)
    sweep()  # the top of iteration T + 1: the last move, evaluated
    return np.array(curve), pos, vel, (gBest, gBestScore)


@pytest.mark.parametrize("fn, lo, hi", PROBLEMS)
@pytest.mark.parametrize(
    "params, vmax, v_init",
    [({}, lambda lo, hi: 0.2 * (hi - lo), 0.3), ({"v_max": 6, "v_max_scale": "absolute", "v_init": 0}, lambda lo, hi: 6.0, 0)],
)
def test_vectorised_pso_equals_the_matlab_transcription(fn, lo, hi, params, vmax, v_init):
    dim, T, seeds = 5, 40, [3, 11]
    problem = Function(fn, name="p", dim=dim, lower=lo, upper=hi)
    res = minimize("PSO", problem, seeds=seeds, iterations=T, pop_size=30, **params)
    for row, seed in enumerate(seeds):
        curve, pos, vel, (gbest, score) = pso_matlab(
            lambda v: float(fn(v)), lo, hi, 30, dim, T, Streams([seed]), vmax(lo, hi), v_init=v_init)
        assert np.array_equal(res.trace[row, :T], curve)
        assert res.trace[row, T] == res.best_f[row] == score
        assert np.array_equal(res.best_x[row], gbest)
        state = final_state("PSO", fn, lo, hi, dim, T, seed, 30, **params)
        assert np.array_equal(state.x[0], pos) and np.array_equal(state.v[0], vel)


def test_pso_inertia_falls_from_just_below_w_max_to_w_min():
    assert inertia(1, 500, 0.9, 0.4) == pytest.approx(0.9 - 0.5 / 500)
    assert inertia(500, 500, 0.9, 0.4) == pytest.approx(0.4)


def test_pso_rejects_an_unknown_clamp_scale():
    with pytest.raises(optimizers.ParameterError):
        optimizers.get("PSO", v_max_scale="relative")


# -- all three -----------------------------------------------------------------------------------


def test_published_defaults():
    assert optimizers.get("PSO").params() == {
        "w_max": 0.9, "w_min": 0.4, "c1": 2.0, "c2": 2.0, "v_max": 0.2, "v_max_scale": "range", "v_init": 0.3}
    assert optimizers.get("GWO").params() == {}
    assert optimizers.get("WOA").params() == {"b": 1.0, "p_spiral": 0.5}
    for name in ("PSO", "GWO", "WOA"):
        assert optimizers.get(name).version == "1"
        assert optimizers.get(name).evaluations(30) == (30, 30)


@pytest.mark.parametrize("name", ["PSO", "GWO", "WOA"])
def test_sphere_regime_evaluations_and_batch_independence(name):
    problem = Function(sphere, name="sphere", dim=30, lower=-100, upper=100)
    batch = minimize(name, problem, seeds=range(8), iterations=500, pop_size=30)
    alone = minimize(name, problem, seeds=[5], iterations=500, pop_size=30)
    assert np.all(batch.evals_used == 30 + 500 * 30)
    assert np.array_equal(alone.trace[0], batch.trace[5]) and np.array_equal(alone.best_x[0], batch.best_x[5])
    # Orders of magnitude of the canonical codes on 30-D sphere (GWO paper: 6.6e-28; WOA paper: 1.4e-30).
    ceiling = {"PSO": 1e2, "GWO": 1e-20, "WOA": 1e-40}[name]
    assert np.median(batch.best_f) < ceiling


@pytest.mark.parametrize("name", ["PSO", "GWO", "WOA"])
@pytest.mark.parametrize("pop", [1, 2, 5])
def test_tiny_populations_stay_in_the_box_and_survive_nan_values(name, pop):
    calls = []

    def holes(X):
        calls.append(X.copy())
        F = shifted(X)
        return np.where(X[..., 0] > 5, np.nan, np.where(X[..., 1] < -5, np.inf, F))

    problem = Function(holes, name="holes", dim=3, lower=-10, upper=10)
    res = minimize(name, problem, seeds=range(4), iterations=30, pop_size=pop)
    X = np.concatenate([c.reshape(4, -1, 3) for c in calls], axis=1)
    assert np.all((X >= -10) & (X <= 10))
    assert np.all(res.evals_used == pop * 31)
    assert np.all(np.isfinite(res.best_f) | (res.nonfinite == res.evals_used))
