"""The batched run loop and its context: determinism, budgets, records, bad input."""

import numpy as np
import pytest

import optimizers
from harness import BudgetError, OptimizerFailure, minimize
from problems.base import Function


def sphere(X):
    return np.sum(X**2, axis=-1)


class Logged(Function):
    """Records every point the context asks for, to check the record independently."""

    def __init__(self, fn=sphere, dim=4):
        super().__init__(fn, name="logged", dim=dim, lower=-5, upper=5)
        self.calls = []

    def evaluate(self, X):
        F = super().evaluate(X)
        self.calls.append((X.copy(), F.copy()))
        return F


def test_seed_17_alone_and_in_a_batch_of_100_give_identical_traces():
    alone = minimize("DBO", "f1", seeds=[17], iterations=500, pop_size=30)
    batch = minimize("DBO", "f1", seeds=range(100), iterations=500, pop_size=30)
    assert np.array_equal(alone.trace[0], batch.trace[17])
    assert np.array_equal(alone.evals[0], batch.evals[17])
    assert np.array_equal(alone.best_x[0], batch.best_x[17])


def test_same_seed_same_result_and_different_seeds_differ():
    a = minimize("DBO", "f5", seeds=[4, 5], iterations=50, dim=10)
    b = minimize("DBO", "f5", seeds=[4, 5], iterations=50, dim=10)
    assert np.array_equal(a.trace, b.trace)
    assert not np.array_equal(a.trace[0], a.trace[1])


def test_result_shapes_and_trace_is_monotone():
    res = minimize("DBO", "f2", seeds=range(3), iterations=20, pop_size=12, dim=7)
    assert res.best_f.shape == (3,) and res.best_x.shape == (3, 7)
    assert res.trace.shape == (3, 21) and res.evals.shape == (3, 21)
    assert np.all(np.diff(res.trace, axis=1) <= 0)
    assert np.array_equal(res.evals[0], 12 + 12 * np.arange(21))
    assert np.array_equal(res.trace[:, -1], res.best_f)


@pytest.mark.parametrize("budget", [1, 29, 30, 31, 1000, 1007])
def test_evaluation_budget_is_never_exceeded_and_cut_at_the_evaluation(budget):
    problem = Logged()
    res = minimize("DBO", problem, seeds=range(3), max_evals=budget, pop_size=30)
    assert np.all(res.evals_used == budget)
    assert np.all(res.evals <= budget)
    # The record only ever contains charged evaluations: the first `budget` points per run.
    charged = np.concatenate([F.reshape(3, -1) for _, F in problem.calls], axis=1)[:, :budget]
    assert np.array_equal(res.best_f, charged.min(axis=1))


def test_best_record_matches_every_evaluated_point():
    problem = Logged()
    res = minimize("DBO", problem, seeds=range(4), iterations=15, pop_size=10)
    X = np.concatenate([x.reshape(4, -1, 4) for x, _ in problem.calls], axis=1)
    F = np.concatenate([f.reshape(4, -1) for _, f in problem.calls], axis=1)
    i = F.argmin(axis=1)
    assert np.array_equal(res.best_f, F[np.arange(4), i])
    assert np.array_equal(res.best_x, X[np.arange(4), i])
    assert np.all(res.evals_used == F.shape[1])
    assert np.all((X >= -5) & (X <= 5))


def test_nan_and_inf_objective_values_count_as_inf_and_do_not_crash():
    def holes(X):
        F = sphere(X)
        return np.where(X[..., 0] > 0, np.nan, np.where(X[..., 1] > 3, np.inf, F))

    res = minimize("DBO", Function(holes, name="holes", dim=3, lower=-5, upper=5), seeds=range(5), iterations=30)
    assert np.all(np.isfinite(res.best_f))
    assert np.all(res.best_x[:, 0] <= 0)
    assert np.all(res.nonfinite > 0)


def test_all_nan_objective_gives_inf_not_an_exception():
    res = minimize("DBO", Function(lambda X: np.full(X.shape[:-1], np.nan), name="nan", dim=2, lower=0, upper=1),
                   seeds=[0], iterations=3, pop_size=5)
    assert res.best_f[0] == np.inf
    assert res.nonfinite[0] == res.evals_used[0] == 20


def test_small_populations_and_dim_one_work():
    for pop in (1, 2, 5, 7, 100):
        res = minimize("DBO", "f1", seeds=[0, 1], iterations=10, pop_size=pop, dim=1)
        assert np.all(res.evals_used == pop * 11)


def test_bad_budgets_seeds_and_params_are_named():
    with pytest.raises(BudgetError, match="give a budget"):
        minimize("DBO", "f1", seeds=[0])
    with pytest.raises(BudgetError, match="iterations must be a positive integer"):
        minimize("DBO", "f1", seeds=[0], iterations=0)
    with pytest.raises(BudgetError, match="pop_size"):
        minimize("DBO", "f1", seeds=[0], iterations=5, pop_size=0)
    with pytest.raises(ValueError, match="seeds must be non-negative integers, got 'x'"):
        minimize("DBO", "f1", seeds=["x"], iterations=5)
    with pytest.raises(ValueError, match="non-negative"):
        minimize("DBO", "f1", seeds=[-1], iterations=5)
    with pytest.raises(optimizers.ParameterError, match="has no parameter 'bb'.*did you mean 'b'"):
        minimize("DBO", "f1", seeds=[0], iterations=5, bb=0.3)
    with pytest.raises(optimizers.UnknownOptimizerError, match="unknown optimizer 'DB0'.*did you mean 'DBO'.*available: .*DBO"):
        minimize("DB0", "f1", seeds=[0], iterations=5)


def test_an_objective_that_raises_is_reported_with_where_it_happened():
    def broken(X):
        raise ZeroDivisionError("boom")

    with pytest.raises(OptimizerFailure, match="failed in init: ZeroDivisionError: boom"):
        minimize("DBO", Function(broken, name="b", dim=2, lower=0, upper=1), seeds=[0], iterations=3)


def test_an_objective_with_the_wrong_shape_is_named():
    bad = Function(lambda X: np.zeros(3), name="bad", dim=2, lower=0, upper=1)
    with pytest.raises(OptimizerFailure, match="returned shape"):
        minimize("DBO", bad, seeds=[0], iterations=3)


def test_evaluate_where_charges_and_records_only_the_selected_points():
    from harness.run.context import Context

    problem = Logged(dim=2)
    ctx = Context(problem, seeds=[0, 1, 2], pop_size=4, T=1, max_evals=5)
    X = np.arange(3 * 4 * 2, dtype=float).reshape(3, 4, 2) / 10 - 1
    where = np.array([[True, False, True, False], [False, False, False, False], [True, True, True, True]])
    F = ctx.evaluate(X, where=where)
    assert ctx.evals.tolist() == [2, 0, 4]
    expected = sphere(X)
    assert np.array_equal(F[0], [expected[0, 0], np.inf, expected[0, 2], np.inf])
    assert np.all(F[1] == np.inf) and ctx.best_f[1] == np.inf
    assert ctx.best_f[0] == min(expected[0, 0], expected[0, 2])
    F = ctx.evaluate(X, where=where)  # budget 5: run 0 gets 2 more, run 2 only 1 more (in order)
    assert ctx.evals.tolist() == [4, 0, 5]
    assert np.isfinite(F[2, 0]) and np.all(F[2, 1:] == np.inf)


def test_points_outside_the_box_do_not_count_for_an_optimizer_that_evaluates_there():
    from harness.run.context import Context

    problem = Function(lambda X: -np.abs(X).sum(axis=-1), name="v", dim=1, lower=-1, upper=1)
    ctx = Context(problem, seeds=[0], pop_size=2, T=1, check_bounds=True)
    ctx.evaluate(np.array([[[0.5], [7.0]]]))
    assert ctx.best_f[0] == -0.5 and ctx.evals[0] == 2


def test_a_masked_evaluation_of_a_pointwise_problem_computes_only_the_charged_points():
    from harness.run.context import Context

    problem = Logged(dim=2)
    assert problem.pointwise
    ctx = Context(problem, seeds=[0, 1, 2], pop_size=4, T=1, max_evals=5)
    X = np.arange(3 * 4 * 2, dtype=float).reshape(3, 4, 2) / 10 - 1
    where = np.array([[True, False, True, False], [False] * 4, [True] * 4])
    ctx.evaluate(X, where=where)
    ctx.evaluate(X, where=where)  # run 0: 2 more; run 2: 1 more before its budget of 5
    computed = [x for x, _ in problem.calls]
    assert [len(x[0]) for x in computed] == [6, 3]
    assert np.array_equal(computed[1][0], X[[0, 0, 2], [0, 2, 0]])


def test_every_registered_pointwise_problem_gives_a_subset_the_same_bits():
    import problems

    rng = np.random.default_rng(4)
    for name in problems.available():
        p = problems.get(name)
        if not p.pointwise:
            continue
        X = rng.uniform(p.lower, p.upper, (5, 7, p.dim))
        mask = rng.random((5, 7)) < 0.4
        assert np.array_equal(p(X)[mask], p(X[mask][None])[0]), name


def test_reevaluate_charges_budgets_and_counts_like_evaluate_without_calling_a_deterministic_problem():
    from harness.run.context import Context

    def with_nan(X):
        F = sphere(X)
        return np.where(X[..., 0] > 0.9, np.nan, F)

    def fresh_and_again(deterministic):
        problem = Logged(with_nan, dim=2)
        problem.deterministic = deterministic
        ctx = Context(problem, seeds=[0, 1], pop_size=3, T=1, max_evals=5)
        X = np.array([[[0.1, 0.2], [1.0, 0.0], [0.3, 0.3]], [[0.5, 0.5], [0.2, 0.1], [-0.4, 0.0]]])
        F = ctx.evaluate(X)
        again = ctx.reevaluate(X, F, where=np.array([[True, True, False], [True, True, True]]))
        return F, again, ctx.evals.tolist(), ctx.nonfinite.tolist(), len(problem.calls)

    F, again, evals, nonfinite, calls = fresh_and_again(True)
    assert calls == 1  # not called again
    assert evals == [5, 5] and nonfinite == [2, 0]  # the NaN point counted twice
    assert np.array_equal(again[0], [F[0, 0], np.inf, np.inf]) and np.array_equal(again[1], [F[1, 0], F[1, 1], np.inf])
    noisy = fresh_and_again(False)
    assert noisy[4] == 2 and noisy[2:4] == (evals, nonfinite) and np.array_equal(noisy[1], again)


def test_clip_into_out_is_the_clip():
    from harness.run.context import Context

    ctx = Context(Function(sphere, name="s", dim=3, lower=-1, upper=2), seeds=[0], pop_size=2, T=1)
    X = np.array([[[-3.0, 0.5, 9.0], [np.nan, 2.0, -1.0]]])
    expected = ctx.clip(X)
    assert ctx.clip(X, out=X) is X and np.array_equal(X, expected, equal_nan=True)
    assert np.array_equal(expected[0, 0], [-1, 0.5, 2])


@pytest.mark.parametrize("check_bounds", [False, True])
@pytest.mark.parametrize("masked", [False, True])
def test_the_record_is_the_first_least_in_box_value_per_run_over_calls(check_bounds, masked):
    """Against a point-by-point scan in evaluation order: ties (rounded values) and points outside the box."""
    from harness.run.context import Context

    def coarse(X):
        return np.round(np.sum(X**2, axis=-1), 1)  # many exact ties

    rng = np.random.default_rng(8)
    problem = Function(coarse, name="coarse", dim=2, lower=-1, upper=1)
    ctx = Context(problem, seeds=range(6), pop_size=5, T=1, check_bounds=check_bounds)
    best_f, best_x = np.full(6, np.inf), np.full((6, 2), np.nan)
    for _ in range(8):
        X = rng.uniform(-1.3, 1.3, (6, 5, 2))
        where = rng.random((6, 5)) < 0.6 if masked else np.ones((6, 5), bool)
        ctx.evaluate(X, where=where if masked else None)
        for r in range(6):
            for j in np.flatnonzero(where[r]):
                f = coarse(X[r, j])
                if f < best_f[r] and (not check_bounds or np.all(np.abs(X[r, j]) <= 1)):
                    best_f[r], best_x[r] = f, X[r, j]
    assert np.array_equal(ctx.best_f, best_f) and np.array_equal(ctx.best_x, best_x, equal_nan=True)
