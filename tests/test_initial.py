"""Starting points handed to the context: checked, placed in the first rows, absent by default."""

from __future__ import annotations

import numpy as np
import pytest

import optimizers
import problems
from harness import minimize
from harness.run.context import Context
from harness.trajectory.loop import LoopError, closed_loop
from problems.trajectory import scenario


def context(initial=None, seeds=(0, 1), pop_size=4):
    return Context(problems.get("f1", dim=3), seeds, pop_size, 10, initial=initial)


@pytest.mark.parametrize("initial, text", [
    (np.zeros(3), r"shaped \(k, D=3\)"),
    (np.zeros((5, 3)), "1 <= k <= pop_size=4"),
    (np.zeros((3, 1, 3)), r"\(R=2, k, D=3\)"),
    (np.zeros((1, 2)), "D=3"),
    ([[np.nan, 0, 0]], "finite"),
    ([[101.0, 0, 0]], "inside the problem's box"),
])
def test_bad_starting_points_are_named(initial, text):
    with pytest.raises(ValueError, match=text):
        context(initial)


def test_without_starting_points_the_population_is_the_very_array_drawn():
    ctx = context()
    x = np.ones((2, 4, 3))
    assert ctx.initial is None and ctx.initial_population(x) is x


def test_starting_points_replace_the_first_rows_and_nothing_else():
    x = np.arange(24.0).reshape(2, 4, 3)
    same = context([[0.5, -0.5, 1.0], [2.0, 2.0, 2.0]]).initial_population(x)
    assert np.array_equal(same[:, 0], [[0.5, -0.5, 1.0]] * 2) and np.array_equal(same[:, 1], [[2.0] * 3] * 2)
    assert np.array_equal(same[:, 2:], x[:, 2:]) and x[0, 0, 0] == 0.0  # the drawn array is left alone
    per_run = context(np.array([[[1.0, 1.0, 1.0]], [[-1.0, -1.0, -1.0]]])).initial_population(x)
    assert np.array_equal(per_run[:, 0], [[1.0] * 3, [-1.0] * 3]) and np.array_equal(per_run[:, 1:], x[:, 1:])


def test_dbo_hand_traced_the_handed_point_is_beetle_one_and_the_others_are_the_draws():
    """DBO.m draws the population uniform in the box; with a starting point, beetle 1 is that point and
    beetles 2..N are the very numbers drawn without it (the stream is read the same way)."""
    dbo = optimizers.get("DBO")
    point = np.array([[0.25, -0.5, 0.75]])
    plain, started = dbo.init(context()), dbo.init(context(point))
    assert np.array_equal(started.x[:, 0], np.repeat(point, 2, axis=0))
    assert np.array_equal(started.x[:, 1:], plain.x[:, 1:])
    assert np.array_equal(started.fit[:, 0], [0.875, 0.875])  # 0.0625 + 0.25 + 0.5625
    assert np.array_equal(started.fMin, np.minimum(plain.fit[:, 1:].min(axis=1), 0.875))


def test_the_optimum_handed_over_is_kept_by_every_optimizer():
    for name in optimizers.available():
        if optimizers.entry(name).cls.kind != "metaheuristic":
            continue
        res = minimize(name, "f1", seeds=range(2), iterations=5, pop_size=8, dim=4, initial=np.zeros((1, 4)))
        assert np.all(res.best_f == 0.0), name


def test_warm_start_modes_of_the_closed_loop():
    with pytest.raises(LoopError, match="warm_start must be one of evaluate, inject"):
        closed_loop("DBO", "posture1", seeds=[0], duration=1, warm_start="reuse")
    kw = dict(seeds=[0, 1], duration=3, iterations=2, pop_size=5, reference=None)
    evaluated = closed_loop("DBO", "posture1", **kw)
    injected = closed_loop("DBO", "posture1", warm_start="inject", **kw)
    assert np.all(evaluated.evaluations == 1 + 5 + 2 * 5)  # the warm start, then init and two iterations
    assert np.all(injected.evaluations == 5 + 2 * 5)  # the warm start is one of the initial five
    assert np.array_equal(evaluated.state[:, 0], injected.state[:, 0])
    assert not np.array_equal(evaluated.control, injected.control)
    assert injected.spec["warm_start"] == "inject" and "warm_start" not in evaluated.spec


def test_a_controller_that_evaluates_outside_the_box_applies_only_feasible_plans():
    """HHO dives unclipped: as in minimize, only points inside the box count for its record, so every
    applied plan is feasible and an injected warm start (the previous plan) is always in the box."""
    for warm_start in ("evaluate", "inject"):
        traj = closed_loop("HHO", "posture1", seeds=[0, 1], duration=4, iterations=3, pop_size=6, reference=None,
                           warm_start=warm_start)
        uav = scenario("posture1").uav
        u_v, u_omega = traj.control[..., 0], traj.control[..., 1]  # Eqs. (2)-(3) of unit controls in [-1, 1]
        assert np.isfinite(traj.objective).all()
        assert np.all(np.abs(u_v - uav.v0) <= uav.v_max) and np.all(np.abs(u_omega) <= uav.omega_max)
