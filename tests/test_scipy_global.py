"""scipy's global optimisers as yardsticks (optimizers/adapters/scipy_global.py): scipy's own numbers.

Each adapter run is compared with scipy's own call on the same function (the problem's own
``evaluate``, one point at a time, as the context evaluates a one-run batch): the same points in the same
order, so the same best value bit for bit, for the deterministic DIRECT, DIRECT-L and SHGO and for the
seeded dual annealing and differential evolution (scipy's ``rng`` from the run's library seed). Also:
budgets cut exactly where scipy overshoots its own limit, a run over when scipy returns, deterministic
methods giving one run for every seed of a classical function (and one per instance on BBOB), a seed the
same alone or in a batch, and one-line errors for what scipy cannot take.
"""

import gc
import re

import numpy as np
import pytest

import optimizers
import problems
from harness import minimize
from harness.run.streams import Streams
from optimizers.adapters.base import SEED_BOUND
from optimizers.adapters.scipy_global import SHGO_MAX_DIM
from problems.base import Function

NAMES = ["DIRECT", "DIRECT-L", "SHGO", "dual-annealing", "scipy-DE"]
DETERMINISTIC = ["DIRECT", "DIRECT-L", "SHGO"]


def library_seed(seed):
    """The run's first library seed (``ctx.rng.integers(0, 2**32, 2)[0]``), which seeds scipy's ``rng``."""
    return int(Streams([seed]).integers(0, SEED_BOUND, 2)[0, 0])


def theirs(name, problem, seed, budget):
    """scipy's own call of ``name`` on a one-run ``problem`` (the same options as the adapter), its
    values in evaluation order, and its result."""
    from scipy import optimize

    box = optimize.Bounds(problem.lower, problem.upper)
    values = []

    def f(x):
        values.append(float(problem.evaluate(np.array(x, dtype=float)[None, None])[0, 0]))
        return values[-1]

    rng = np.random.default_rng(library_seed(seed))
    D = problem.dim
    if name in ("DIRECT", "DIRECT-L"):
        res = optimize.direct(f, box, maxfun=budget, locally_biased=name == "DIRECT-L")
    elif name == "SHGO":
        res = optimize.shgo(f, box, options={"maxfev": budget})
    elif name == "dual-annealing":
        res = optimize.dual_annealing(f, box, maxfun=budget, rng=rng)
    else:
        res = optimize.differential_evolution(f, box, maxiter=budget // (15 * D) - 1, rng=rng)
    return np.array(values), res


def shifted_sphere(dim):
    """sum((x - 1)^2) on [-3, 7]^D: the optimum 0 at 1, off the centre and the grid DIRECT samples."""
    return Function(lambda X: np.sum((X - 1.0) ** 2, axis=-1), name="shifted_sphere", dim=dim, lower=-3.0,
                    upper=7.0)


CASES = [  # (problem, dim, seed): a shifted sphere, BBOB's sphere and its Rastrigin
    ("shifted", 3, 0), ("bbob_f001", 2, 1), ("bbob_f015", 3, 2),
]


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("problem, dim, seed", CASES)
def test_a_run_is_scipys_own_call_bit_for_bit(name, problem, dim, seed):
    budget = 100 * dim
    one = shifted_sphere(dim) if problem == "shifted" else problems.get(problem, dim=dim)
    ours = minimize(name, one, seeds=[seed], max_evals=budget)
    values, res = theirs(name, one.for_runs((seed,)), seed, budget)
    spent = min(len(values), budget)
    assert ours.evals_used[0] == spent  # every point scipy asked for, cut at the budget
    assert ours.best_f[0] == values[:spent].min()  # bit for bit
    if len(values) <= budget:  # scipy stopped within the budget: what it reports (its best, for DIRECT) we found
        assert ours.best_f[0] == res.fun if name.startswith("DIRECT") else ours.best_f[0] <= res.fun


def test_direct_reaches_what_scipy_reaches_on_the_shifted_sphere():
    from scipy.optimize import Bounds, direct

    f = problems.get("f1", dim=2)
    ours = minimize("DIRECT", f, seeds=[0], max_evals=2000)
    res = direct(lambda x: float(np.sum(x * x)), Bounds(f.lower, f.upper), maxfun=2000, locally_biased=False)
    assert ours.best_f[0] == res.fun == 0.0  # DIRECT samples the centre of the box first: f1's optimum
    assert ours.evals_used[0] == res.nfev < 2000  # scipy's vol_tol ended it: the run is over, not restarted


@pytest.mark.parametrize("name", DETERMINISTIC)
def test_deterministic_methods_give_one_run_for_every_seed(name):
    f = problems.get("f5", dim=3)  # Rosenbrock
    res = minimize(name, f, seeds=[0, 1, 7], max_evals=400)
    assert np.array_equal(res.trace[0], res.trace[1]) and np.array_equal(res.trace[0], res.trace[2])
    bbob = minimize(name, "bbob_f010", seeds=[1, 2], max_evals=400, dim=3)  # each instance its own problem
    assert bbob.best_f[0] != bbob.best_f[1]


@pytest.mark.parametrize("name", NAMES)
def test_a_seed_gives_the_same_bits_alone_or_in_a_batch(name):
    kw = dict(max_evals=240, dim=3)
    alone = minimize(name, "bbob_f003", seeds=[3], **kw)
    batch = minimize(name, "bbob_f003", seeds=[1, 3, 2], **kw)
    assert np.array_equal(alone.trace[0], batch.trace[1]) and alone.best_f[0] == batch.best_f[1]


@pytest.mark.parametrize("name", ["dual-annealing", "scipy-DE"])
def test_seeded_methods_differ_by_seed(name):
    res = minimize(name, "f5", seeds=[0, 1], max_evals=300, dim=3)
    assert res.best_f[0] != res.best_f[1]


@pytest.mark.parametrize("name", NAMES)
def test_the_budget_is_honoured_exactly(name):
    res = minimize(name, "bbob_f015", seeds=[1, 2, 3], max_evals=157, dim=4)
    assert (res.evals_used <= 157).all() and (np.diff(res.evals, axis=1) >= 0).all()
    if name in ("dual-annealing", "scipy-DE", "SHGO"):  # they spend it (DE's polish uses what is left)
        assert (res.evals_used == 157).all()


def test_direct_asks_beyond_its_maxfun_and_is_cut_there():
    one = problems.get("bbob_f001", dim=2).for_runs((1,))
    values, res = theirs("DIRECT", one, 1, 447)
    assert res.nfev > 447  # scipy checks maxfun once per iteration
    ours = minimize("DIRECT", "bbob_f001", seeds=[1], max_evals=447, dim=2)
    assert ours.evals_used[0] == 447 and ours.best_f[0] == values[:447].min()


def test_a_run_that_reaches_its_target_stops():
    res = minimize("DIRECT-L", "bbob_f001", seeds=[1, 2], max_evals=2000, dim=2, stop_at=1e-8)
    assert (res.best_f <= 1e-8).all() and (res.evals_used < 2000).all()


# -- bad input -------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name, params, match", [
    ("DIRECT", {"eps": -1.0}, "eps must be a number"),
    ("DIRECT-L", {"len_tol": 2.0}, "len_tol must be a number in"),
    ("DIRECT", {"locally_biased": "yes"}, "locally_biased must be true or false"),
    ("SHGO", {"sampling_method": "grid"}, "sampling_method must be"),
    ("dual-annealing", {"visit": 3.5}, "visit must be a number in"),
    ("scipy-DE", {"popsize": 0}, "popsize must be an integer"),
    ("scipy-DE", {"strategy": "best9bin"}, "strategy must be one of scipy's"),
    ("scipy-DE", {"mutation": [0.5, 1.0, 2.0]}, "mutation must be F or"),
])
def test_bad_parameters_are_one_line_errors(name, params, match):
    with pytest.raises(optimizers.ParameterError, match=match) as info:
        optimizers.get(name, **params)
    assert "\n" not in str(info.value)


def test_shgo_does_not_support_a_dimension_its_simplicial_start_cannot_take():
    shgo = optimizers.get("SHGO")
    assert shgo.supports(problems.get("f1", dim=SHGO_MAX_DIM))
    reason = shgo.unsupported_reason(problems.get("f1", dim=SHGO_MAX_DIM + 1))
    assert re.search(r"2\*\*D \+ 1 = 2,049 vertices .* D = 11", reason)
    with pytest.raises(ValueError, match="optimizer 'SHGO' does not support problem 'f1': its simplicial") as info:
        minimize("SHGO", "f1", seeds=[0], max_evals=100, dim=SHGO_MAX_DIM + 1)
    assert "\n" not in str(info.value) and str(info.value).endswith(reason)


def test_the_yardsticks_are_registered_with_scipy():
    import scipy

    for name in NAMES:
        cls = optimizers.entry(name).cls
        assert cls.kind == "baseline" and cls.library == f"scipy {scipy.__version__}"
        assert cls.version == f"1+scipy-{scipy.__version__}"
    assert optimizers.get("DIRECT").locally_biased is False and optimizers.get("DIRECT-L").locally_biased is True
    assert optimizers.get("scipy-DE").mutation == (0.5, 1.0)


def test_the_coroutines_end_with_the_run():
    from tests.test_adapters import drive

    for name in NAMES:
        ctx, state = drive(name, "f5", [0, 1, 2], iterations=15, max_evals=300, dim=3)  # every call mid-way
        runs = list(state.runs)
        assert not any(run.coroutine.dead for run in runs)
        del state
        gc.collect()
        assert all(run.coroutine.dead for run in runs)  # ended when the state was dropped


def test_a_bbob_report_with_scipys_direct_says_how_it_differs_from_the_archives():
    from types import SimpleNamespace

    from harness.report import sections

    def meta(problem, *algorithms):
        return SimpleNamespace(meta={"problems": [{"name": problem}], "algorithms": [
            {"label": a, "implementation": "DIRECT" if a.startswith("DIRECT") else a} for a in algorithms]})

    (note,) = sections._direct_note(meta("bbob_f001@5", "DIRECT", "DIRECT-L", "PSO"))
    assert note.text.startswith("DIRECT and DIRECT-L are scipy's") and "[−6, 6]^D" in note.text
    assert sections._direct_note(meta("bbob_f001@5", "DIRECT"))[0].text.startswith("DIRECT is scipy's")
    assert sections._direct_note(meta("f1", "DIRECT")) == []  # not a BBOB suite
    assert sections._direct_note(meta("bbob_f001@5", "PSO")) == []


def test_a_classical_report_says_where_directs_first_point_is_the_optimum():
    from types import SimpleNamespace

    from harness.report import sections

    def meta(*algorithms):  # f1 and f6 have their minimiser at the centre of the box, f5 and f9 not
        return SimpleNamespace(meta={"problems": [{"name": f, "label": f, "dim": d} for f, d in
                                                  (("f1", 30), ("f5", 30), ("f6", 30), ("f9", 4))],
                                     "algorithms": [{"label": a, "implementation": a.split("-")[0]} for a in algorithms]})

    (note,) = sections._direct_centre(meta("PSO", "DIRECT", "DIRECT-L"))
    assert note.text.startswith("DIRECT and DIRECT-L evaluate the centre of the box first") and "on f1, f6 the" in note.text
    assert sections._direct_centre(meta("PSO")) == []
