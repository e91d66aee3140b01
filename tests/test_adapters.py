"""The library baselines (optimizers/adapters): the library's own numbers, under the harness's contract.

Each adapter runs one library instance per run and one ``ctx.evaluate`` per step; these tests check that
a run is the library's own loop bit for bit (pycma, scipy, Nevergrad), the same alone or in a batch,
that budgets are cut exactly, bounds kept, NaN objectives survived, restarts counted, the global NumPy
stream untouched, threads cleaned up, and that a missing library is an install hint. A case that runs pycma
or Nevergrad is skipped without it; the scipy and random-search cases always run.
"""

import gc
import importlib
import subprocess
import sys

import numpy as np
import pytest

import optimizers
from harness import minimize
from harness.run.context import Context
from harness.run.loop import resolve_problem, schedule
from harness.run.streams import Streams
from optimizers.adapters import INSTALL_HINT, MissingLibraryError
from optimizers.adapters.base import SEED_BOUND, GlobalStream, uniform_in_box
from problems.base import Function

BASELINES = ["CMA-ES", "IPOP-CMA-ES", "NGOpt", "DE", "L-BFGS-B", "RandomSearch"]
FAST = ["CMA-ES", "IPOP-CMA-ES", "DE", "L-BFGS-B", "RandomSearch"]  # NGOpt is ms per point: its own cases



def _installed(module):
    try:
        return importlib.import_module(module)
    except ImportError:
        return None


cma, ng = _installed("cma"), _installed("nevergrad")
needs_cma = pytest.mark.skipif(cma is None, reason=f"pycma is not installed: {INSTALL_HINT}")
needs_nevergrad = pytest.mark.skipif(ng is None or cma is None,
                                     reason=f"nevergrad (with pycma) is not installed: {INSTALL_HINT}")
NEEDS = {"CMA-ES": needs_cma, "IPOP-CMA-ES": needs_cma, "NGOpt": needs_nevergrad, "DE": needs_nevergrad}


def cases(names):
    """``names`` as parameters, each skipped when its library is not installed."""
    return [pytest.param(n, marks=NEEDS.get(n, ())) for n in names]


class Logged(Function):
    """sum((x - 1)^2) on a box not symmetric about 0, recording every evaluated point, call by call."""

    def __init__(self, dim=4, lower=-3.0, upper=7.0, centre=1.0):
        super().__init__(lambda X: np.sum((X - centre) ** 2, axis=-1), name="logged", dim=dim, lower=lower,
                         upper=upper)
        self.calls = []

    def evaluate(self, X):
        self.calls.append(np.array(X, copy=True))
        return super().evaluate(X)

    def points(self):
        return np.concatenate([c.reshape(-1, self.dim) for c in self.calls])


def drive(name, problem, seeds, *, max_evals=None, iterations=None, stop_at=None, dim=None, **params):
    """minimize's loop by hand, keeping the optimizer's state (restarts, finished runs) for inspection."""
    opt = optimizers.get(name, **params)
    prob = resolve_problem(problem, dim).for_runs(tuple(seeds))
    T = schedule(opt, 30, iterations, max_evals)
    ctx = Context(prob, seeds, 30, T, max_evals, check_bounds=not type(opt).in_bounds, stop_at=stop_at)
    state = opt.init(ctx)
    for t in range(1, T + 1):
        if ctx.exhausted.all():
            break
        ctx.t = t
        state = opt.step(ctx, state)
    return ctx, state


def own_seeds(seed):
    """The two library seeds a run draws at init (``ctx.rng.integers(0, 2**32, 2)``)."""
    return Streams([seed]).integers(0, SEED_BOUND, 2)[0]


# -- registry ------------------------------------------------------------------------------------------


@needs_cma
@needs_nevergrad
def test_the_baselines_are_registered_with_their_library_and_version():
    for name in BASELINES:
        cls = optimizers.entry(name).cls
        assert cls.kind == "baseline" and cls.library
    assert optimizers.entry("CMA-ES").cls.library == f"cma {cma.__version__}"
    assert optimizers.entry("NGOpt").cls.library == f"nevergrad {ng.__version__}"
    assert optimizers.entry("CMA-ES").cls.version == f"1+cma-{cma.__version__}"  # in every run key
    assert optimizers.entry("DE").cls.version.startswith(f"1+nevergrad-{ng.__version__}+cma-{cma.__version__}+scipy-")
    assert optimizers.get("IPOP-CMA-ES").restarts == 9 and optimizers.get("CMA-ES").restarts == 0
    assert optimizers.get("DE").optimizer == "DE" and optimizers.get("NGOpt").optimizer == "NGOpt"
    with pytest.raises(optimizers.ParameterError, match="popsize"):
        optimizers.get("CMA-ES", popsize=1)
    with pytest.raises(optimizers.ParameterError, match="set by the adapter"):
        optimizers.get("CMA-ES", options={"bounds": [0, 1]})
    with pytest.raises(optimizers.ParameterError, match="no optimizer 'NoSuchThing'"):
        optimizers.get("NGOpt", optimizer="NoSuchThing").require_libraries()  # only nevergrad knows its names


# -- the library's own loop ----------------------------------------------------------------------------


@needs_cma
def test_cma_es_is_pycmas_own_ask_tell_loop():
    problem = Logged()
    minimize("CMA-ES", problem, seeds=[5], iterations=40)
    rng = np.random.Generator(np.random.PCG64(int(own_seeds(5)[0])))
    lower, upper = problem.lower, problem.upper
    opts = dict(bounds=[lower, upper], randn=lambda *s: rng.standard_normal(s), seed=np.nan, verbose=-9,
                verb_log=0, verb_disp=0)
    es = cma.CMAEvolutionStrategy(uniform_in_box(rng, lower, upper), 0.25 * 10.0, opts)
    theirs = []
    for _ in range(40):
        X = es.ask()
        es.tell(X, [float(np.sum((x - 1.0) ** 2)) for x in X])
        theirs.extend(X)
    assert len(problem.calls) == 40  # one evaluation call per generation
    assert np.array_equal(problem.points(), np.array(theirs))


def test_l_bfgs_b_is_scipys_own_minimize_from_the_same_start():
    from scipy.optimize import Bounds
    from scipy.optimize import minimize as scipy_minimize

    problem = Logged(dim=3)
    minimize("L-BFGS-B", problem, seeds=[2], max_evals=300)
    x0 = uniform_in_box(np.random.default_rng(int(own_seeds(2)[0])), problem.lower, problem.upper)
    theirs = []

    def f(x):
        theirs.append(np.array(x))
        return float(np.sum((x - 1.0) ** 2))

    res = scipy_minimize(f, x0, method="L-BFGS-B", bounds=Bounds(problem.lower, problem.upper))
    ours = problem.points()
    assert res.nfev == len(theirs) and len(ours) == 300  # then restarts until the budget is spent
    assert np.array_equal(ours[: len(theirs)], np.array(theirs))
    assert not np.array_equal(ours[len(theirs)], x0)  # the next start is a new point


@needs_nevergrad
def test_nevergrad_de_is_nevergrads_own_ask_tell_loop():
    problem = Logged(dim=3)
    minimize("DE", problem, seeds=[4], max_evals=120)
    seeds = own_seeds(4)
    param = ng.p.Array(shape=(3,), lower=problem.lower, upper=problem.upper)
    param.random_state = np.random.RandomState(int(seeds[0]))
    stream, theirs = GlobalStream(int(seeds[1])), []
    with stream.inside():
        opt = ng.optimizers.DE(parametrization=param, budget=120, num_workers=1)
        for _ in range(120):
            c = opt.ask()
            theirs.append(c.value)
            opt.tell(c, float(np.sum((c.value - 1.0) ** 2)))
    assert len(problem.calls) == 120 and np.array_equal(problem.points(), np.array(theirs))


# -- seeds, alone or in a batch ------------------------------------------------------------------------


@pytest.mark.parametrize("name", cases(FAST))
def test_a_seed_gives_the_same_bits_alone_or_in_a_batch(name):
    kw = dict(max_evals=150, dim=3)
    alone = minimize(name, "f5", seeds=[17], **kw)
    batch = minimize(name, "f5", seeds=[3, 17, 40, 41], **kw)
    assert np.array_equal(alone.trace[0], batch.trace[1]) and np.array_equal(alone.evals[0], batch.evals[1])
    assert np.array_equal(alone.best_x[0], batch.best_x[1])
    assert len(np.unique(batch.best_f)) > 1  # the runs are not copies of each other


@needs_nevergrad
def test_ngopt_gives_the_same_bits_alone_or_in_a_batch_through_pycmas_fmin():
    """At D = 20 and 1,000·D NGOpt picks CmaFmin2: pycma's fmin in a thread, seeded from the clock unless
    each run's turn pins pycma's default seed to nan and swaps in the run's own global stream."""
    ctx_alone, _ = drive("NGOpt", "f1", [3], max_evals=20000, iterations=60, dim=20)
    ctx_batch, state = drive("NGOpt", "f1", [1, 3], max_evals=20000, iterations=60, dim=20)
    assert state.runs[0].optimizer._info()["sub-optim"] == "CmaFmin2"
    assert ctx_alone.best_f[0] == ctx_batch.best_f[1] and np.array_equal(ctx_alone.best_x[0], ctx_batch.best_x[1])
    assert np.all(ctx_batch.evals == 60)


@needs_nevergrad
def test_ngopt_spends_a_small_budget_exactly():
    res = minimize("NGOpt", "f5", seeds=[0, 1], max_evals=40, dim=6)  # Cobyla at this budget
    assert np.all(res.evals_used == 40) and np.all(np.isfinite(res.best_f))
    again = minimize("NGOpt", "f5", seeds=[1], max_evals=40, dim=6)
    assert np.array_equal(again.trace[0], res.trace[1])


@needs_cma
@needs_nevergrad
def test_the_global_numpy_stream_is_left_alone():
    np.random.seed(1234)
    before = np.random.get_state()[1].copy()
    for name in FAST + ["NGOpt"]:
        minimize(name, "f1", seeds=[0, 1], max_evals=60, dim=3)
    assert np.array_equal(np.random.get_state()[1], before)


# -- budgets ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", cases(["IPOP-CMA-ES", "DE", "L-BFGS-B", "RandomSearch"]))
def test_a_budget_is_spent_exactly_and_never_more(name):
    problem = Logged(dim=3)
    res = minimize(name, problem, seeds=range(3), max_evals=101)  # 101: no population divides it
    assert np.all(res.evals_used == 101)
    assert len(problem.points()) == 3 * 101  # a pointwise problem computes the charged points alone
    assert np.all(np.diff(res.evals, axis=1) >= 0)


@needs_cma
def test_cma_es_asks_no_more_than_a_run_has_left():
    problem = Logged(dim=3)  # λ = 4 + floor(3 ln 3) = 7
    ctx, state = drive("CMA-ES", problem, [0, 1], max_evals=53)
    assert np.all(ctx.evals == 53)
    assert problem.calls[-1].size == 2 * 4 * 3  # 53 = 7·7 + 4: the last generation is es.ask(4), per run
    assert len(problem.points()) == 2 * 53
    assert all(run.es is None for run in state.runs) and state.finished.all()


@needs_cma
def test_a_run_that_stops_early_idles_and_leaves_the_others_alone():
    """Plain CMA-ES stops on its own criteria (tolfun, ...) before a large budget: that run evaluates its
    final mean, is charged nothing after, and no other run of the batch notices."""
    ctx, state = drive("CMA-ES", "f1", [0, 1, 2], max_evals=20000, dim=3)
    assert state.finished.all() and np.all(ctx.evals < 20000) and len(set(ctx.evals.tolist())) > 1
    assert all(run.stops and {"tolfun", "tolx"} & set(run.stops[0]) for run in state.runs)
    alone, _ = drive("CMA-ES", "f1", [1], max_evals=20000, dim=3)
    assert alone.evals[0] == ctx.evals[1] and alone.best_f[0] == ctx.best_f[1]


@needs_cma
def test_a_run_that_reaches_its_target_stops_and_the_batch_goes_on():
    res = minimize("CMA-ES", "f1", seeds=range(4), max_evals=3000, dim=5, stop_at=1e-8)
    assert np.all(res.best_f <= 1e-8) and len(set(res.evals_used.tolist())) > 1
    alone = minimize("CMA-ES", "f1", seeds=[2], max_evals=3000, dim=5, stop_at=1e-8)
    assert alone.evals_used[0] == res.evals_used[2] and alone.best_f[0] == res.best_f[2]


# -- restarts --------------------------------------------------------------------------------------------


@needs_cma
def test_ipop_restarts_are_counted_and_double_the_population():
    ctx, state = drive("IPOP-CMA-ES", "f1", [0, 1], max_evals=6000, dim=3)
    assert np.all(ctx.evals == 6000) and np.all(state.restarts >= 1)
    for run, restarts in zip(state.runs, state.restarts):
        assert run.irun == restarts and len(run.stops) >= restarts
        assert run.popsize == 7 * 2**restarts  # λ0 = 4 + floor(3 ln 3), doubled at each restart


def test_l_bfgs_b_restarts_from_new_points_until_the_budget_is_spent():
    ctx, state = drive("L-BFGS-B", "f1", [0, 1, 2], max_evals=400, dim=3)
    assert np.all(ctx.evals == 400) and np.all(state.restarts >= 3) and state.finished.all()


# -- bounds ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", cases(FAST + ["NGOpt"]))
def test_every_point_lies_in_a_box_of_unequal_widths(name):
    """The optimum (the origin) lies outside the box, so the algorithms press against its faces."""
    problem = Logged(dim=3, lower=np.array([0.5, -1.0, 10.0]), upper=np.array([1.5, 5.0, 10.5]), centre=0.0)
    minimize(name, problem, seeds=range(2), max_evals=50 if name == "NGOpt" else 300)
    points = problem.points()
    assert np.isfinite(points).all()
    assert np.all((points >= problem.lower) & (points <= problem.upper))


def test_l_bfgs_b_ends_at_the_face_of_the_box():
    problem = Logged(dim=3, lower=np.array([0.5, -1.0, 10.0]), upper=np.array([1.5, 5.0, 10.5]), centre=0.0)
    res = minimize("L-BFGS-B", problem, seeds=[0], max_evals=200)
    assert np.allclose(res.best_x[0], [0.5, 0.0, 10.0], atol=1e-6)


# -- NaN objectives ----------------------------------------------------------------------------------------


def patchy(X):
    return np.where(np.sin(3 * X.sum(axis=-1)) > 0.5, np.nan, np.sum(X**2, axis=-1))


@pytest.mark.parametrize("name", cases(FAST))
def test_nan_values_are_told_as_inf_and_the_library_copes(name):
    seen = []

    def logged(X):
        seen.append(X.reshape(-1, 4).copy())
        return patchy(X)

    res = minimize(name, Function(logged, name="patchy", dim=4, lower=-5, upper=5), seeds=range(3), max_evals=200)
    assert np.all(res.evals_used == 200) or name == "CMA-ES"
    assert np.all(np.isfinite(res.best_f)) and np.all(res.nonfinite > 0)
    assert np.isfinite(np.concatenate(seen)).all()  # L-BFGS-B restarts instead of asking for NaN points


def test_l_bfgs_b_restarts_where_the_objective_is_nan():
    nowhere = Function(lambda X: np.full(X.shape[:-1], np.nan), name="nowhere", dim=3, lower=-1, upper=1)
    ctx, state = drive("L-BFGS-B", nowhere, [0, 1], max_evals=40)
    assert np.all(ctx.evals == 40) and np.all(ctx.nonfinite == 40)
    assert np.all(state.restarts == 9)  # each start: f(x0) and a 3-point gradient, all NaN, then a new start


# -- what they find -------------------------------------------------------------------------------------


@needs_cma
def test_cma_es_reaches_1e_8_on_the_5d_sphere_within_its_usual_budget():
    """pycma on the 5-D sphere: about 1,000 evaluations to 1e-8 from a quarter-box step size."""
    res = minimize("CMA-ES", "f1", seeds=range(10), max_evals=3000, dim=5, stop_at=1e-8)
    assert np.all(res.best_f <= 1e-8)
    assert np.median(res.evals_used) < 1500 and res.evals_used.max() < 3000


def test_l_bfgs_b_finds_the_sphere_optimum():
    res = minimize("L-BFGS-B", "f1", seeds=range(5), max_evals=200, dim=5)
    assert np.all(res.best_f < 1e-10)


# -- threads and missing libraries ------------------------------------------------------------------------


def test_l_bfgs_b_coroutines_end_with_the_run():
    ctx, state = drive("L-BFGS-B", "f1", range(4), iterations=20, dim=3)  # every start mid-way
    runs = list(state.runs)
    assert not any(run.coroutine.dead for run in runs)
    del state
    gc.collect()
    assert all(run.coroutine.dead for run in runs)


@pytest.mark.parametrize("name, module", [("CMA-ES", "cma"), ("IPOP-CMA-ES", "cma"), ("NGOpt", "nevergrad"),
                                          ("DE", "nevergrad")])
def test_a_missing_library_is_an_install_hint(monkeypatch, name, module):
    monkeypatch.setitem(sys.modules, module, None)  # `import module` now raises ImportError
    opt = optimizers.get(name)  # building needs no library (experiments load, reports read)
    with pytest.raises(MissingLibraryError, match=r"pip install 'beetlebench\[baselines\]'"):
        opt.require_libraries()
    with pytest.raises(ImportError, match="not installed"):
        minimize(name, "f1", seeds=[0], iterations=1)
    ctx = Context(resolve_problem("f1", 2), [0], 30, 1)
    with pytest.raises(MissingLibraryError):  # nor can init (the closed loop's way in) reach the library
        opt.init(ctx)


def test_importing_optimizers_needs_neither_library():
    code = ("import sys; sys.modules['cma'] = None; sys.modules['nevergrad'] = None\n"
            "import optimizers\n"
            "assert 'CMA-ES' in optimizers.available() and optimizers.entry('NGOpt').cls.library\n"
            "opt = optimizers.get('CMA-ES', popsize=8)\n"
            "try:\n    opt.require_libraries()\nexcept ImportError as e:\n    print(e)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "CMA-ES needs pycma (cma), which is not installed: pip install 'beetlebench[baselines]'"


@pytest.mark.parametrize("name", [
    pytest.param("CMA-ES", marks=needs_cma),  # pycma stops, then asks its final mean: the last request
    "DIRECT-L",  # scipy's vol_tol returns it after some 600 evaluations
])
def test_the_schedule_ends_once_every_run_is_over_and_keeps_what_idling_would(monkeypatch, name):
    from optimizers.adapters.base import AskTell

    one = Function(lambda X: np.sum((X - 1.0) ** 2, axis=-1), name="shifted_sphere", dim=3, lower=-3.0, upper=7.0)
    steps, cls = [], type(optimizers.get(name))
    step = cls.step
    monkeypatch.setattr(cls, "step", lambda self, ctx, state: (steps.append(ctx.t), step(self, ctx, state))[1])
    ended = minimize(name, one, seeds=[0, 1, 2], max_evals=5000)
    assert ended.evals_used.max() < 5000 and len(steps) < ended.iterations  # over before the budget and schedule
    monkeypatch.setattr(AskTell, "over", lambda self, state: False)  # idle to the end of the schedule instead
    steps.clear()
    idled = minimize(name, one, seeds=[0, 1, 2], max_evals=5000)
    assert len(steps) == idled.iterations
    for field in ("trace", "evals", "best_f", "best_x", "evals_used"):
        assert np.array_equal(getattr(ended, field), getattr(idled, field)), field
