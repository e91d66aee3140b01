"""The compiled update rules (optimizers.metaheuristics.fused) give their NumPy definitions' bits.

Independent truth: the NumPy functions of each algorithm's module, on random states that include
what the kernels must treat as NumPy does: ±0, ±inf, NaN, huge and tiny magnitudes, ties at the
clamps, and random numbers taken as the streams hand them over (strided views of their buffers).
"""

import numpy as np
import pytest

from harness.run.streams import Streams
from optimizers.metaheuristics import dbo, foa, fused, gwo, hho, pso, ssa, woa
from optimizers.metaheuristics.common import Leader

R, N, D = 7, 9, 5


def same(a, b) -> bool:
    """Equal bit for bit, with the same signs of zero, and NaN where NaN. (The sign of a NaN is left to the
    operand order of a commutative add on x86, so it is not compared: no comparison or arithmetic result
    other than another NaN depends on it, and the context reads every NaN value as +inf.)"""
    a, b = np.asarray(a), np.asarray(b)
    numbers = ~np.isnan(a)
    return (a.shape == b.shape and np.array_equal(a, b, equal_nan=True)
            and np.array_equal(np.signbit(a[numbers]), np.signbit(b[numbers])))


def awkward(rng, shape, scale=100.0) -> np.ndarray:
    """Random values with about one in eight replaced by 0, -0, ±inf, NaN, 1e300 or 1e-300."""
    x = rng.normal(size=shape) * scale
    special = np.array([0.0, -0.0, np.inf, -np.inf, np.nan, 1e300, -1e-300])
    pick = rng.random(shape) < 0.125
    x[pick] = rng.choice(special, size=int(pick.sum()))
    return x


@pytest.fixture(params=range(4))
def rng(request):
    return np.random.default_rng(request.param)


def test_pso_move_is_velocity_then_the_move(rng):
    streams = Streams(range(R))
    r1, r2 = streams.random(N, D), streams.random(N, D)
    v, x, pbest = (awkward(rng, (R, N, D)) for _ in range(3))
    gbest = awkward(rng, (R, D))
    v_max = np.array([0.0, -0.0, 20.0, np.inf, 3.0])
    v[0, 0, :] = v_max  # ties at the clamp
    with np.errstate(all="ignore"):
        expected_v = pso.velocity(v, x, pbest, gbest[:, None], 0.7, 2.0, 2.0, r1, r2, v_max)
        got_v, got_x = fused.pso_move(v, x, pbest, gbest, 0.7, 2.0, 2.0, r1, r2, v_max)
        assert same(got_v, expected_v) and same(got_x, x + expected_v)


def test_gwo_hunting_is_the_mean_of_the_three_pulls(rng):
    streams = Streams(range(R))
    r1, r2 = streams.random(3, N, D), streams.random(3, N, D)
    x, (alpha, beta, delta) = awkward(rng, (R, N, D)), (awkward(rng, (R, D)) for _ in range(3))
    with np.errstate(all="ignore"):
        expected = gwo.hunting(x, alpha, beta, delta, 1.37, r1, r2)
        assert same(fused.gwo_hunting(x, alpha, beta, delta, 1.37, r1, r2), expected)


def test_woa_sweep_is_spiral_encircling_and_the_in_place_search(rng):
    streams = Streams(range(R))
    r1, r2, u, p = (streams.random(N, 1) for _ in range(4))
    k = streams.integers(0, N, N, D)
    a, a2 = woa.schedules(3, 10)
    A, C, l = 2 * a * r1 - a, 2 * r2, (a2 - 1) * u + 1
    whale = woa.WOA()
    state = woa.WOAState(awkward(rng, (R, N, D)), Leader(awkward(rng, (R, D)), np.zeros(R)))
    shrinking = p < 0.5
    assert (shrinking & (np.abs(A) >= 1)).any() and (~shrinking).any()  # every branch is taken
    with np.errstate(all="ignore"):
        expected = whale.reference_sweep(state, A, C, l, shrinking, k)
        got = fused.woa_sweep(state.x, state.leader.pos, A, C, l, whale.b, shrinking, shrinking & (np.abs(A) >= 1), k)
    assert same(got, expected)


def test_foa_osphresis_is_the_flights_and_the_smell_judgement(rng):
    streams = Streams(range(R))
    u, v = streams.random(N, D), streams.random(N, D)
    X_axis, Y_axis = awkward(rng, (R, D)), awkward(rng, (R, D))
    X_axis[0, 0] = Y_axis[0, 0] = 1.0  # the flight can land on the origin: 1/0
    u[0, 0, 0] = v[0, 0, 0] = 0.5
    with np.errstate(all="ignore"):
        X, Y = foa.flight(X_axis[:, None], u, 1.0), foa.flight(Y_axis[:, None], v, 1.0)
        got = fused.foa_osphresis(X_axis, Y_axis, u, v, 1.0)
        for a, b in zip(got, (X, Y, foa.smell_judgement(X, Y))):
            assert same(a, b)


def test_ssa_scouting_of_the_picked_sparrows(rng):
    streams = Streams(range(R))
    n = 6
    index = np.argsort(streams.random(N), axis=1)[:, :n]
    pX, beta = awkward(rng, (R, N, D)), streams.normal(n, D)
    K = 2 * streams.random(n, 1) - 1
    pFit_all = np.where(rng.random((R, N)) < 0.2, np.inf, rng.normal(size=(R, N)))
    pFit = np.take_along_axis(pFit_all, index, axis=1)
    fMin, fWorst = rng.normal(size=R) - 1, np.where(rng.random(R) < 0.3, np.inf, rng.normal(size=R) + 1)
    fMin[0] = pFit[0, 0]  # a tie: pFit > fMin is False there
    bestX, worst = awkward(rng, (R, D)), awkward(rng, (R, D))
    with np.errstate(all="ignore"):
        expected = ssa.scouting(ssa.rows(pX, index), pFit[..., None], bestX[:, None], fMin[:, None, None],
                                worst[:, None], fWorst[:, None, None], beta, K)
        got = fused.ssa_scouting(pX, index, pFit, bestX, fMin, worst, fWorst, beta, K)
    assert same(got, expected)


@pytest.mark.parametrize("shared", [True, False])
def test_dbo_rollers_dance_or_roll(rng, shared):
    streams = Streams(range(R))
    obstacle = streams.random(1 if shared else N, 1) >= 0.5
    alpha = np.where(streams.random(N, 1) > 0.1, 1.0, -1.0)
    degrees = streams.integers(1, 181, N, 1)
    degrees[0, :2] = [[90], [180]]  # tan(90°) = 1.6e16 and tan(180°) = -1.2e-16
    pX, XX, worst = awkward(rng, (R, N, D)), awkward(rng, (R, N, D)), awkward(rng, (R, D))
    with np.errstate(all="ignore"):
        expected = np.where(obstacle, dbo.dancing(pX, XX, degrees * np.pi / 180),
                            dbo.rolling(pX, XX, worst[:, None], alpha, 0.3, 0.1))
        assert same(fused.dbo_roll(pX, XX, worst, alpha, degrees, obstacle, 0.3, 0.1), expected)


def test_dbo_breeding_foraging_and_stealing(rng):
    streams = Streams(range(R))
    pX, local, best = awkward(rng, (R, N, D)), awkward(rng, (R, D)), awkward(rng, (R, D))
    lo, hi = awkward(rng, (R, D)), awkward(rng, (R, D))
    b1, b2, C2 = streams.random(N, D), streams.random(N, D), streams.random(N, D)
    C1, g = streams.normal(N, 1), streams.normal(N, D)
    out = np.empty((R, N + 2, D))[:, 1:-1]  # written into a slice of the trial array, as DBO.step does
    with np.errstate(all="ignore"):
        breeding = dbo.breeding(local[:, None], pX, lo[:, None], hi[:, None], b1, b2)
        assert same(fused.dbo_pulled(np.broadcast_to(local[:, None], pX.shape), pX, lo, hi, b1, b2, out), breeding)
        foraging = dbo.foraging(pX, lo[:, None], hi[:, None], C1, C2)
        assert same(fused.dbo_pulled(pX, pX, lo, hi, C1, C2, out), foraging)
        stealing = dbo.stealing(pX, local[:, None], best[:, None], g, 0.5)
        assert same(fused.dbo_steal(pX, local, best, g, 0.5, out), stealing)


@pytest.mark.parametrize("scale", [1.0, 0.01])
def test_hho_jumps_are_the_levy_steps_of_the_diving_hawks(rng, scale):
    streams = Streams(range(R))
    S, u, v = streams.random(N, D), streams.normal(N, D), streams.normal(N, D)
    v[0, 0, :2] = [0.0, -0.0]  # a step of 1/0
    u[0, 0, 1] = 0.0  # and 0/0
    diving = streams.random(N) < 0.5
    diving[0, 0] = True
    expected = np.zeros_like(S)
    with np.errstate(all="ignore"):
        expected[diving] = S[diving] * hho.levy_flight(u[diving], v[diving], 1.5, scale)
        assert same(fused.hho_jumps(S, u, v, diving, 1.5, scale, hho.levy_sigma(1.5)), expected)


def test_hhos_clamp_of_a_dive_is_the_contexts_clip_bit_for_bit():
    from optimizers.metaheuristics.hho_fused import _clamp

    values = [0.0, -0.0, np.nan, np.inf, -np.inf, 1.0, -1.0, 5e-324]
    boxes = [(0.0, 1.0), (-0.0, 0.0), (-1.0, -0.0), (0.0, -0.0), (-np.inf, np.inf), (1.0, -1.0)]
    for lo, hi in boxes:
        for x in values:
            want = np.minimum(np.maximum(np.float64(x), lo), hi)  # Context.clip, lower first
            assert np.float64(_clamp(x, lo, hi)).tobytes() == want.tobytes(), (x, lo, hi)
