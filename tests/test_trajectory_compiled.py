"""The compiled horizon cost gives its NumPy definition's bits (problems/trajectory/compiled.py)."""

import math

import numpy as np
import pytest

from problems import trajectory as tr
from problems.trajectory import compiled
from problems.trajectory.horizon import HorizonError

COSTS = {"default": tr.Cost(), "smoothed": tr.Cost(abs_eps=1.0, distance_eps=1.0, penalty_floor=50.0)}


def assert_same(got, expected):
    assert got.dtype == np.float64 and got.shape == expected.shape
    np.testing.assert_array_equal(got, expected)
    assert np.array_equal(np.signbit(got), np.signbit(expected))


def exact_states(hazards):
    """States whose first predicted point lands exactly on a boundary, a centre, an axis, the platform.

    Heading 0 at 100 m/s, not turning: the first step moves exactly +100 m along x.
    """
    points = [(0.0, 0.0), (0.0, -5000.0)]
    for e in hazards.ellipses:
        (cx, cy), a = e.centre, e.semi_x
        points += [(cx, cy), (cx + a, cy), (cx - a, cy), (cx, cy + e.semi_y), (cx + a + 5.0, cy)]
    for r in hazards.rectangles:
        (cx, cy), (hx, hy) = r.centre, r.half
        points += [(cx + hx, cy), (cx - hx, cy + hy), (cx, cy), (cx + hx + 3.0, cy + hy + 4.0)]
    return np.array([[x - 100.0, y, 0.0, 100.0, 0.0] for x, y in points])


def random_states(scenario, rng, n):
    """Across the field, around and inside every zone, over the platform; random headings and rates."""
    zones = [(e.centre, max(e.semi_x, e.semi_y)) for e in scenario.hazards.ellipses]
    zones += [(r.centre, max(r.half)) for r in scenario.hazards.rectangles]
    sy = scenario.start[1]
    xy = np.column_stack([rng.uniform(-8000.0, 3000.0, n), rng.uniform(sy - 12000.0, sy + 12000.0, n)])
    for k in range(n):
        kind = rng.integers(3)
        if kind == 0 and zones:  # near a zone: inside, within the floor and the margin, beyond
            (cx, cy), size = zones[rng.integers(len(zones))]
            xy[k] = (cx, cy) + rng.uniform(-1.0, 1.0, 2) * (size + 900.0)
        elif kind == 1:  # over the platform and on the collinear lines
            xy[k] = (rng.normal(0.0, 150.0), rng.choice([rng.normal(0.0, 200.0), rng.uniform(-20000.0, 90000.0)]))
    return np.column_stack([xy, rng.uniform(-math.pi, math.pi, n), rng.uniform(60.0, 140.0, n),
                            rng.uniform(-0.4, 0.4, n)])


def random_targets(scenario, rng, n):
    return scenario.target.position(rng.uniform(0.0, 400.0, n)) + rng.normal(0.0, 2000.0, (n, 3))


def controls(rng, R, N, D):
    """Uniform in the box, and the box's corners."""
    return rng.uniform(-1.0, 1.0, (R, N, D)), np.where(rng.random((R, N, D)) < 0.5, -1.0, 1.0)


def check(problem, X):
    """problem(X) against NumPy, on the zones in reach (as evaluate runs) and on the full layout."""
    near = problem.in_reach()
    assert compiled.applies(near, X)
    assert_same(problem(X), near._evaluate_numpy(X))
    assert_same(compiled.horizon_cost(problem, X, problem.parameters()), problem._evaluate_numpy(X))


@pytest.mark.parametrize("horizon", [1, 3, 10])
@pytest.mark.parametrize("cost", list(COSTS))
@pytest.mark.parametrize("name", ["posture1", "posture2", "posture3", "posture4"])
def test_compiled_cost_is_the_numpy_cost_bit_for_bit(name, cost, horizon):
    base = tr.HorizonProblem(tr.scenario(name), horizon, cost=COSTS[cost])
    rng = np.random.default_rng([horizon, len(cost), int(name[-1])])
    R, N = 20, 30
    batches = [random_states(base.scenario, rng, R) for _ in range(3)]
    batches.append(exact_states(tr.scenario("posture3").hazards) if name in ("posture1", "posture3")
                   else exact_states(tr.scenario("posture4").hazards))
    for states in batches:
        problem = base.at(states, random_targets(base.scenario, rng, len(states)), np.zeros((len(states), base.dim)))
        for X in controls(rng, len(states), N, base.dim):
            check(problem, X)


def test_the_states_reach_inside_the_zones_the_floor_and_the_margin():
    """The random states of the test above put predicted points everywhere the penalty changes form."""
    base = tr.HorizonProblem("posture3", 10)
    rng = np.random.default_rng(0)
    problem = base.at(random_states(base.scenario, rng, 200), random_targets(base.scenario, rng, 200),
                      np.zeros((200, base.dim)))
    x, y, *_ = problem.rollout(controls(rng, 200, 30, base.dim)[0])
    clearance = base.scenario.hazards.clearance(np.stack([x, y], axis=-1))
    assert (clearance < 0).any() and ((0 < clearance) & (clearance < 5)).any()
    assert ((5 < clearance) & (clearance < 50)).any() and ((50 < clearance) & (clearance < 500)).any()


def test_many_zones_and_one_kind_only():
    """Zone sums of 8 and more (NumPy's pairwise order), ellipses or rectangles alone, a longer horizon."""
    ellipses = tuple(tr.Ellipse((-6000.0 + 1500.0 * i, -12000.0 + 700.0 * (i % 3)), 300.0 + 40 * i, 500.0 - 20 * i)
                     for i in range(9))
    rectangles = tuple(tr.Rectangle((-5000.0 + 1200.0 * i, -8000.0 - 500.0 * (i % 2)), 600.0 + 50 * i, 800.0)
                       for i in range(11))
    rng = np.random.default_rng(7)
    for hazards in [tr.HazardField(ellipses, rectangles), tr.HazardField(ellipses), tr.HazardField((), rectangles)]:
        scenario = tr.Scenario("many", "many zones", (-9000.0, -10000.0), hazards=hazards, target=tr.Target(
            velocity=(1.0, 5.0, 0.0)))
        for horizon, cost in [(10, COSTS["default"]), (17, COSTS["smoothed"])]:
            base = tr.HorizonProblem(scenario, horizon, cost=cost)
            states = np.concatenate([random_states(scenario, rng, 20), exact_states(hazards)])
            problem = base.at(states, random_targets(scenario, rng, len(states)), np.zeros((len(states), base.dim)))
            for X in controls(rng, len(states), 30, base.dim):
                check(problem, X)


def test_one_row_parameters_broadcast_against_the_runs():
    rng = np.random.default_rng(11)
    for name in ["posture3", "posture4"]:
        base = tr.HorizonProblem(name, 10)
        states = random_states(base.scenario, rng, 20)
        targets = random_targets(base.scenario, rng, 20)
        for k in range(3):  # one state for all runs
            one = base.at(states[k], targets[k], np.zeros(base.dim))
            assert one.n_runs == 1 and len(one.parameters()) == 1
            for X in controls(rng, 20, 30, base.dim):
                check(one, X)
        mixed = base.at(states, targets[0], np.zeros(base.dim))  # R states, one target
        for X in controls(rng, 20, 30, base.dim):
            check(mixed, X)


def test_every_shape_of_points():
    rng = np.random.default_rng(5)
    base = tr.HorizonProblem("posture4", 10)
    state = np.array([-4000.0, 12200.0, math.pi / 2, 100.0, 0.05])
    one = base.at(state, base.target, np.zeros(base.dim))
    x = rng.uniform(-1.0, 1.0, base.dim)
    value = one(x)
    assert value.shape == () and value == one.in_reach()._evaluate_numpy(x.reshape(1, 1, -1)).reshape(())
    states = random_states(base.scenario, rng, 20)
    many = base.at(states, np.repeat(base.target, 20, axis=0), np.zeros((20, base.dim)))
    X2 = rng.uniform(-1.0, 1.0, (20, base.dim))  # one point per run
    assert_same(many(X2), many.in_reach()._evaluate_numpy(X2[:, None, :])[:, 0])
    X4 = rng.uniform(-1.0, 1.0, (20, 5, 6, base.dim))  # more point axes
    assert_same(many(X4), many.in_reach()._evaluate_numpy(X4.reshape(20, 30, -1)).reshape(20, 5, 6))
    X3 = rng.uniform(-1.0, 1.0, (20, 60, base.dim))[:, ::2]  # a strided view
    assert_same(many(X3), many.in_reach()._evaluate_numpy(X3))
    with pytest.raises(HorizonError, match="runs"):
        many(rng.uniform(-1.0, 1.0, (3, 30, base.dim)))


def test_other_models_and_dtypes_keep_numpy():
    rng = np.random.default_rng(2)
    X = rng.uniform(-1.0, 1.0, (1, 30, 20))
    for model in [tr.AzimuthError(), tr.FullError()]:
        problem = tr.HorizonProblem("posture3", 10, model=model)
        assert not compiled.applies(problem, X)
        assert_same(problem(X), problem._evaluate_numpy(X))
    problem = tr.HorizonProblem("posture3", 10)
    X32 = X.astype(np.float32)  # evaluate itself (problem(X) makes X float64 first) computes in part in float32
    assert compiled.applies(problem, X) and not compiled.applies(problem, X32)
    np.testing.assert_array_equal(problem.evaluate(X32), problem._evaluate_numpy(X32))


def test_a_subclass_with_other_formulas_keeps_numpy():
    class Softer(tr.HorizonProblem):
        def penalty(self, xp, s):
            return 0.5 * super().penalty(xp, s)

    X = np.random.default_rng(8).uniform(-1.0, 1.0, (1, 30, 20))
    problem = Softer(tr.scenario("posture3").with_start(-2700.0, -11200.0), 10)
    assert not compiled.applies(problem, X) and compiled.applies(tr.HorizonProblem("posture3", 10), X)
    assert_same(problem(X), problem.in_reach()._evaluate_numpy(X))
