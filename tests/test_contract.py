"""The contract every registered metaheuristic and baseline keeps; a new algorithm is covered with no edits here.

The baselines (``kind = "baseline"``: CMA-ES, NGOpt, L-BFGS-B, ...) run their libraries; a case whose
library is not installed is skipped with the install hint, and an NGOpt case that lands on nevergrad's
MetaModel under NumPy >= 2.4 (facebookresearch/nevergrad#1612, a bug of the library) is an expected failure.
"""

import numpy as np
import pytest

import harness
import optimizers
from optimizers.adapters import MissingLibraryError
from problems.base import Function

METAHEURISTICS = [n for n in optimizers.available()
                  if optimizers.entry(n).cls.kind in ("metaheuristic", "baseline")]


def minimize(name, *args, **kwargs):
    """``harness.minimize``, with a baseline's missing library a skip and nevergrad's known bug an xfail."""
    try:
        return harness.minimize(name, *args, **kwargs)
    except MissingLibraryError as exc:
        pytest.skip(str(exc))
    except harness.OptimizerFailure as exc:
        if "facebookresearch/nevergrad#1612" in str(exc):
            pytest.xfail(str(exc))
        raise


def sphere(X):
    return np.sum(X**2, axis=-1)


class Logged(Function):
    """A box that is not symmetric about 0, recording every evaluated point."""

    def __init__(self, dim=5):
        super().__init__(lambda X: np.sum((X - 1.0) ** 2, axis=-1), name="logged", dim=dim, lower=-3.0, upper=7.0)
        self.points = []

    def evaluate(self, X):
        self.points.append(X.reshape(-1, self.dim).copy())
        return super().evaluate(X)


@pytest.fixture(params=METAHEURISTICS)
def name(request):
    return request.param


def test_evaluated_points_stay_in_bounds(name):
    problem = Logged()
    minimize(name, problem, seeds=range(4), iterations=40, pop_size=20)
    points = np.concatenate(problem.points)
    if optimizers.entry(name).cls.in_bounds:
        assert np.all((points >= problem.lower) & (points <= problem.upper))
    assert np.isfinite(points).all()


def test_same_seed_same_trace_alone_or_in_a_batch(name):
    alone = minimize(name, "f5", seeds=[7], iterations=30, dim=6)
    again = minimize(name, "f5", seeds=[7], iterations=30, dim=6)
    batch = minimize(name, "f5", seeds=[3, 7, 11, 19], iterations=30, dim=6)
    assert np.array_equal(alone.trace, again.trace)
    assert np.array_equal(alone.trace[0], batch.trace[1])
    assert np.array_equal(alone.evals[0], batch.evals[1])


def test_evaluations_match_what_the_algorithm_declares(name):
    opt = optimizers.get(name)  # builds without its library; minimize skips the case when it is missing
    res = minimize(opt, "f2", seeds=range(3), iterations=25, pop_size=30, dim=8)
    init, per_iteration = opt.evaluations(30)
    assert np.all(res.evals[:, 0] == init)
    steps = np.diff(res.evals, axis=1)
    if type(opt).variable_cost:
        assert np.all(steps >= per_iteration)
    else:
        assert np.all(steps == per_iteration)


def test_an_evaluation_budget_is_never_exceeded(name):
    res = minimize(name, "f1", seeds=range(3), max_evals=777, pop_size=30, dim=5)
    assert np.all(res.evals_used <= 777)
    if not optimizers.entry(name).cls.ends_by_itself:  # scipy's DIRECT, DE, ... return when they converge
        assert np.all(res.evals_used == 777)  # spent exactly (plain CMA-ES stops on its own only after ~1,400)


def test_improves_on_sphere_within_50_iterations(name):
    # Strictly better than the initial population in every run (FOA's creep toward 0 is slow by design),
    # unless that already holds the optimum (DIRECT samples the centre of the box first).
    res = minimize(name, "f1", seeds=range(5), iterations=50, pop_size=30, dim=5)  # SHGO: 2**D + 1 corners first
    assert np.all((res.trace[:, -1] < res.trace[:, 0]) | (res.trace[:, 0] == 0.0))


@pytest.mark.parametrize("pop_size, dim", [(30, 1), (1, 3), (2, 2), (7, 4), (100, 3)])
def test_other_population_sizes_and_dim_one(name, pop_size, dim):
    res = minimize(name, "f1", seeds=range(2), iterations=10, pop_size=pop_size, dim=dim)
    assert res.best_x.shape == (2, dim) and np.all(np.isfinite(res.best_f))


def test_nan_returning_objective_does_not_crash(name):
    def patchy(X):
        F = sphere(X)
        return np.where(np.sin(3 * X.sum(axis=-1)) > 0.5, np.nan, F)

    res = minimize(name, Function(patchy, name="patchy", dim=4, lower=-5, upper=5), seeds=range(3), iterations=30)
    assert np.all(np.isfinite(res.best_f)) and np.all(res.nonfinite > 0)
    assert np.all(np.sin(3 * res.best_x.sum(axis=-1)) <= 0.5)


def test_an_objective_that_is_nan_everywhere_does_not_crash(name):
    nowhere = Function(lambda X: np.full(X.shape[:-1], np.nan), name="nowhere", dim=3, lower=-1, upper=1)
    res = minimize(name, nowhere, seeds=range(2), iterations=5, pop_size=10)
    assert np.all(res.best_f == np.inf) and np.all(res.nonfinite == res.evals_used)


def test_starting_points_join_the_population_or_are_evaluated_first(name):
    """``initial``: in the initial population of an optimizer that accepts it (no extra evaluation),
    evaluated before ``init`` for one that does not; the record after init holds it either way, and a
    seed with its own starting point gives the same bits alone or in a batch."""
    problem = Logged()
    point = np.linspace(-2.0, 6.0, problem.dim)  # f = sum((point - 1)^2), far from random-looking
    seeds = range(3)
    plain = minimize(name, problem, seeds=seeds, iterations=3, pop_size=10)
    problem.points.clear()
    started = minimize(name, problem, seeds=seeds, iterations=3, pop_size=10, initial=[point])
    f_point = np.sum((point - 1.0) ** 2)
    assert np.all(started.trace[:, 0] <= f_point)
    extra = 0 if optimizers.entry(name).cls.accepts_initial else 1
    assert np.array_equal(started.evals[:, 0], plain.evals[:, 0] + extra)
    first = problem.points[0].reshape(3, -1, problem.dim)  # the first evaluation call: (R, n, D)
    assert np.array_equal(first[:, 0], np.broadcast_to(point, (3, problem.dim)))
    per_run = np.stack([point, point[::-1], np.full(problem.dim, 2.0)])[:, None, :]  # (R, 1, D)
    batch = minimize(name, Logged(), seeds=seeds, iterations=5, pop_size=10, initial=per_run)
    alone = minimize(name, Logged(), seeds=[2], iterations=5, pop_size=10, initial=per_run[2:])
    assert np.array_equal(batch.trace[2], alone.trace[0]) and np.array_equal(batch.best_x[2], alone.best_x[0])
