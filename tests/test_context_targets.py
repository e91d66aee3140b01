"""Runtimes counted as COCO counts them: the context's first hits of the targets and its stop at a target.

- ``first_hits`` is the evaluation at which a run's record first went <= each target, in evaluation order
  within a request: the same whether the points come one per call or all in one, masked or cut by a
  budget; checked against a hand-made sequence and a brute-force scan of every value evaluated.
- ``stop_at`` charges a run through its first point at the target and nothing after it (the points after
  it come back +inf, uncharged, unrecorded, not counted as non-finite); a point outside the box under
  ``check_bounds`` does not stop it; CMA-ES's evaluations used are then the first hits of a run that did
  not stop, no longer whole generations.
- The key of a run that stops at its target says how it is charged; the store keeps the first hits (and
  a store made before the column reads its old runs without them); ``fixed_target.runtimes`` takes them
  where a run has them and the trace where it has not.
"""

from __future__ import annotations

import sqlite3

import numpy as np
import pytest

from harness.report import fixed_target
from harness.run import experiment, targets
from harness.run.context import Context
from harness.run.loop import minimize
from harness.run.store import Store
from problems.base import Problem


class Values(Problem):
    """A 1-D problem whose value is the point's coordinate (so a test chooses each value), on [-10, 10]."""

    pointwise = True

    def __init__(self):
        super().__init__("values", 1, -10.0, 10.0, optimum=0.0)

    def evaluate(self, X):
        return X[..., 0].copy()


TARGETS = np.array([5.0, 2.0, 1.0, 0.5])


def points(values) -> np.ndarray:
    """``values`` (R, n) as 1-D points (R, n, 1)."""
    return np.asarray(values, dtype=float)[..., None]


def test_first_hits_of_a_hand_made_sequence_count_each_point_in_order():
    ctx = Context(Values(), [0, 1], pop_size=4, T=3, targets=TARGETS)
    ctx.evaluate(points([[9.0, 6.0, 4.0, 7.0], [3.0, 8.0, 0.7, 0.2]]))  # run 0 hits 5 at its 3rd point
    assert ctx.first_hits.tolist() == [[3, 0, 0, 0], [1, 3, 3, 4]]
    ctx.evaluate(points([[3.0, 1.5, 0.9, 2.0], [0.1, 0.0, 0.3, 0.1]]))  # run 0: 2 at its 6th, 1 at its 7th
    assert ctx.first_hits.tolist() == [[3, 6, 7, 0], [1, 3, 3, 4]]
    assert ctx.best_f.tolist() == [0.9, 0.0]


def brute_force(values, charged) -> np.ndarray:
    """The first hits from every value in evaluation order (``charged`` (R, n) the points charged)."""
    out = np.zeros((len(values), len(TARGETS)), dtype=np.int64)
    for r, (v, c) in enumerate(zip(values, charged)):
        v = np.where(c, v, np.inf)[c]  # the charged values, numbered 1, 2, ...
        best = np.minimum.accumulate(v)
        for k, t in enumerate(TARGETS):
            at = np.flatnonzero(best <= t)
            out[r, k] = at[0] + 1 if len(at) else 0
    return out


def test_first_hits_do_not_depend_on_how_the_points_are_requested():
    """Random values in random masks and under a budget: one call per point, per row of 6 and all at once
    (a (R, 4, 6) request in C order) give the same first hits, which are the brute-force scan's."""
    rng = np.random.default_rng(3)
    R, n, budget = 8, 24, 19
    values = 10 ** rng.uniform(-0.5, 1.5, (R, n))
    where = rng.uniform(size=(R, n)) < 0.8
    charged = where & (np.cumsum(where, axis=1) <= budget)
    contexts = [Context(Values(), range(R), pop_size=n, T=1, max_evals=budget, targets=TARGETS) for _ in range(3)]
    for j in range(n):
        contexts[0].evaluate(points(values[:, j : j + 1]), where=where[:, j : j + 1])
    for j in range(0, n, 6):
        contexts[1].evaluate(points(values[:, j : j + 6]), where=where[:, j : j + 6])
    contexts[2].evaluate(points(values).reshape(R, 4, 6, 1), where=where.reshape(R, 4, 6))
    expected = brute_force(values, charged)
    assert (expected > 0).any() and (expected == 0).any()
    for ctx in contexts:
        assert np.array_equal(ctx.first_hits, expected)
        assert np.array_equal(ctx.evals, charged.sum(axis=1))


def test_a_point_outside_the_box_hits_no_target_under_check_bounds():
    ctx = Context(Values(), [0], pop_size=3, T=1, check_bounds=True, targets=TARGETS)
    ctx.evaluate(np.array([[[-20.0], [3.0], [0.7]]]))  # -20 is outside [-10, 10]: not in the record
    assert ctx.first_hits.tolist() == [[2, 3, 3, 0]] and ctx.best_f.tolist() == [0.7]


def test_a_run_stopping_at_its_target_is_charged_through_the_point_that_reached_it():
    ctx = Context(Values(), [0, 1, 2], pop_size=5, T=3, stop_at=1.0, targets=TARGETS)
    F = ctx.evaluate(points([[4.0, 0.9, np.nan, 0.1, 3.0], [4.0, 3.0, 2.0, 1.5, 1.2], [1.0, 5.0, 6.0, 7.0, 8.0]]))
    assert ctx.evals.tolist() == [2, 5, 1]
    assert F.tolist() == [[4.0, 0.9, np.inf, np.inf, np.inf], [4.0, 3.0, 2.0, 1.5, 1.2], [1.0] + [np.inf] * 4]
    assert ctx.best_f.tolist() == [0.9, 1.2, 1.0]  # run 0's 0.1 came after its stop: not recorded
    assert ctx.nonfinite.tolist() == [0, 0, 0]  # the NaN after the stop was not charged
    assert ctx.exhausted.tolist() == [True, False, True]
    assert ctx.first_hits.tolist() == [[1, 2, 2, 0], [1, 3, 0, 0], [1, 1, 1, 0]]
    F = ctx.evaluate(points([[0.0] * 5, [0.8, 0.0, 0.0, 0.0, 0.0], [0.0] * 5]))
    assert ctx.evals.tolist() == [2, 6, 1] and np.isinf(F[[0, 2]]).all() and F[1].tolist() == [0.8] + [np.inf] * 4


def test_a_point_outside_the_box_does_not_stop_a_run_under_check_bounds():
    ctx = Context(Values(), [0], pop_size=3, T=1, check_bounds=True, stop_at=1.0)
    ctx.evaluate(np.array([[[-20.0], [3.0], [0.5]]]))
    assert ctx.evals.tolist() == [3] and ctx.best_f.tolist() == [0.5]


def test_cma_es_stopping_at_the_target_spends_the_first_hit_of_a_run_that_goes_on():
    pytest.importorskip("cma")
    seeds = range(1, 5)
    free = minimize("CMA-ES", "bbob_f001", seeds=seeds, max_evals=2500, dim=5)
    stopped = minimize("CMA-ES", "bbob_f001", seeds=seeds, max_evals=2500, dim=5, stop_at=1e-8)
    assert np.all(stopped.best_f <= 1e-8) and stopped.hit_targets[-1] == 1e-8
    assert np.array_equal(stopped.evals_used, free.first_hits[:, -1])
    assert np.array_equal(stopped.first_hits, free.first_hits)
    popsize = 4 + int(3 * np.log(5))
    assert np.any(stopped.evals_used % popsize != 0)  # no longer whole generations


def test_the_key_of_a_run_that_stops_at_its_target_says_how_it_is_charged():
    text = ('name = "x"\nseeds = [1]\nproblems = [{name = "bbob_f001", dim = 2}]\n[budget]\nevals_per_dim = 100\n'
            'STOP[[algorithms]]\nname = "PSO"\n')
    free, stopping = (experiment.parse(text.replace("STOP", s)) for s in ("", "stop_at_target = true\n"))
    spec = experiment.run_spec(stopping.algorithms[0], stopping.problems[0], stopping, 1)
    assert spec["stop_at"] == 1e-8 and spec["stop"] == experiment.STOP_RULE
    assert "stop" not in experiment.run_spec(free.algorithms[0], free.problems[0], free, 1)


def test_the_recorded_targets_hold_every_ladder():
    assert len(targets.RECORDED) == 61 and np.all(np.diff(targets.RECORDED) < 0)
    for ladder in targets.LADDERS.values():
        assert np.isin(ladder, targets.RECORDED).all()
    assert targets.recorded(None) is None
    with pytest.raises(ValueError, match="strictly decreasing"):
        Context(Values(), [0], 1, 1, targets=[1.0, 2.0])


def test_runtimes_take_the_first_hits_where_a_run_has_them_and_the_trace_where_not():
    trace = np.array([[9.0, 3.0, 0.4], [9.0, 3.0, 0.4]])
    evals = np.array([[4, 8, 12], [4, 8, 12]])
    recorded = np.array([5.0, 2.0, 1.0, 0.5, 0.1])
    hits = np.array([[6, 9, 10, 11, 0], [-1, -1, -1, -1, -1]])  # the second run was stored without them
    out = fixed_target.runtimes(trace, evals, [2.0, 0.5, 0.1], hits, recorded)
    assert out.tolist() == [[9, 11, np.inf], [12, 12, np.inf]]
    with pytest.raises(ValueError, match="not among the recorded"):
        fixed_target.runtimes(trace, evals, [3.0], hits, recorded)


def test_the_store_keeps_first_hits_and_reads_a_store_made_before_them(tmp_path):
    path = tmp_path / "old.sqlite"
    with Store(path) as store:
        pass
    db = sqlite3.connect(path)  # the runs table as it was before the column
    db.execute("ALTER TABLE runs DROP COLUMN first_hits")
    db.execute("INSERT INTO runs (key, implementation, version, params, problem, dim, pop_size, seed, status, created)"
               " VALUES ('old', 'PSO', '1', '{}', 'f1', 2, 30, 0, 'ok', 'then')")
    db.commit()
    db.close()
    with Store(path) as store:
        runs = store.runs(traces=True)
        assert runs["first_hits"].tolist() == [None]
