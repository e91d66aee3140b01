"""What the compiled hot spots buy over their NumPy (or interpreted) references (pytest-benchmark).

``python -m pytest tests/benchmarks/test_speed_compiled.py``: HHO's in-place sweep (``hho_fused``,
numba) against :meth:`HHO.in_place_reference` on the same states; the block fills of uniforms and
normals (``harness.run.pcg64``) against ``Generator.random`` and ``Generator.standard_normal`` run by run;
the update rules of ``optimizers.metaheuristics.fused`` (GWO's hunting, PSO's velocity, DBO's rollers)
against their NumPy definitions; the Table 1 functions (``problems.classical_kernels``) against their
NumPy definitions, on one point per run (HHO's dives) and on a whole population; the horizon cost under Eq. 53 (``problems.trajectory.compiled``) against
its NumPy path; and an IPOPT-NMPC step with the NLP as compiled C (``optimizers.exact.codegen``)
against CasADi's virtual machine. The compiled side is timed by pytest-benchmark; the reference is
timed once per round in the (untimed) setup, so machine drift hits both; the speed-up goes to
``extra_info``. Each comparison first checks that both sides give the same numbers. Nothing asserts
on seconds.
"""

import time
from functools import partial

import numpy as np
import pytest

import problems
from harness.bench.costs import hho_mid_run
from harness.run import pcg64
from harness.run.streams import Streams
from harness.run.numerics import cpu_model
from optimizers.metaheuristics import dbo, fused, gwo, pso
from problems import classical
from problems import trajectory as tr


def against(benchmark, fast, reference, args, *, rounds=20, same=np.array_equal):
    """Benchmark ``fast(*args)`` with ``reference(*args)`` timed in the setup; both must agree first."""
    assert same(fast(*args), reference(*args))
    reference_times = []

    def setup():
        start = time.perf_counter()
        reference(*args)
        reference_times.append(time.perf_counter() - start)
        return args, {}

    benchmark.pedantic(fast, setup=setup, rounds=rounds, iterations=1, warmup_rounds=1)
    reference_s = float(np.median(reference_times))
    benchmark.extra_info.update({"reference_s": reference_s, "speedup": reference_s / benchmark.stats.stats.median,
                                 "cpu": cpu_model()})


def test_hho_compiled_sweep_against_the_numpy_reference(benchmark):
    hho, ctx, state, plan = hho_mid_run()
    against(benchmark, hho.in_place_sweep, hho.in_place_reference, (ctx, state, plan), rounds=10)


@pytest.mark.parametrize("kind", ["random", "standard_normal"])
@pytest.mark.parametrize("runs", [1, 100])
def test_compiled_fills_against_the_generators(benchmark, kind, runs):
    """One block of :class:`~harness.run.streams.Streams` (4,096 numbers per run) for 1 and 100 runs."""
    fill = {"random": pcg64.fill_uniforms, "standard_normal": pcg64.fill_normals}[kind]
    numpys = [np.random.Generator(np.random.PCG64(seed)) for seed in range(runs)]
    states = np.array([pcg64.state_of(np.random.PCG64(seed)) for seed in range(runs)])
    out, expected = np.empty((runs, 4096)), np.empty((runs, 4096))

    def compiled():
        fill(states, out)
        return out

    def numpy():
        for g, row in zip(numpys, expected):
            getattr(g, kind)(out=row)
        return expected

    against(benchmark, compiled, numpy, (), rounds=50)  # the two sides advance in lockstep
    benchmark.extra_info["ns_per_number"] = benchmark.stats.stats.median / out.size * 1e9


def _update_cases():
    """Each compiled update rule of ``optimizers.metaheuristics.fused`` and its NumPy definition, on a
    (100, 30, 30) state with random numbers from the streams: ``{name: (compiled, numpy, args)}``."""
    streams, rng = Streams(range(100)), np.random.default_rng(4)
    x, pX, XX = (rng.uniform(-100, 100, (100, 30, 30)) for _ in range(3))
    leaders = [rng.uniform(-100, 100, (100, 30)) for _ in range(3)]
    r1, r2 = streams.random(3, 30, 30), streams.random(3, 30, 30)
    alpha, degrees = np.where(streams.random(30, 1) > 0.1, 1.0, -1.0), streams.integers(1, 181, 30, 1)
    obstacle = streams.random(1, 1) >= 0.9
    return {
        "GWO hunting": (fused.gwo_hunting, gwo.hunting, (x, *leaders, 1.3, r1, r2)),
        "PSO velocity": (lambda *a: fused.pso_move(*a)[0], lambda v, x, p, g, *rest: pso.velocity(v, x, p, g[:, None], *rest),
                         (XX, x, pX, leaders[0], 0.7, 2.0, 2.0, r1[:, 0], r2[:, 0], np.full(30, 40.0))),
        "DBO rolling": (fused.dbo_roll, lambda pX, XX, worst, alpha, degrees, obstacle, b, k: np.where(
            obstacle, dbo.dancing(pX, XX, degrees * np.pi / 180), dbo.rolling(pX, XX, worst[:, None], alpha, b, k)),
                        (pX, XX, leaders[0], alpha, degrees, obstacle, 0.3, 0.1)),
    }


@pytest.mark.parametrize("name", ["GWO hunting", "PSO velocity", "DBO rolling"])
def test_compiled_update_rule_against_its_numpy_definition(benchmark, name):
    compiled, numpy, args = _update_cases()[name]
    against(benchmark, compiled, numpy, args, rounds=50)


DEFINITIONS = {"f1": classical.sphere, "f5": classical.schwefel_2_26, "f10": classical.goldstein_price, "f12": partial(classical.hartman, c=classical.HARTMAN_C,
                                                                 a=classical.HARTMAN6_A, p=classical.HARTMAN6_P),
               "f15": partial(classical.shekel, m=10)}


@pytest.mark.parametrize("points", [1, 30])
@pytest.mark.parametrize("name", sorted(DEFINITIONS))
def test_compiled_table1_function_against_its_numpy_definition(benchmark, name, points):
    problem = problems.get(name)
    X = np.random.default_rng(1).uniform(problem.lower, problem.upper, (100, points, problem.dim))
    against(benchmark, problem.fn, DEFINITIONS[name], (X,), rounds=200)


@pytest.mark.parametrize("scenario", ["posture1", "posture3"])
def test_compiled_horizon_cost_against_its_numpy_path(benchmark, scenario):
    base = tr.HorizonProblem(scenario)
    rng = np.random.default_rng(2)
    state = np.repeat(base.state, 20, 0) + np.array([500.0, 500.0, 0.3, 0.0, 0.0]) * rng.normal(size=(20, 5))
    problem = base.at(state, np.repeat(base.target, 20, 0), np.zeros((20, base.dim)))
    X = rng.uniform(-1.0, 1.0, (20, 30, problem.dim))
    near = problem.in_reach()
    against(benchmark, problem.evaluate, lambda X: near._evaluate_numpy(X), (X,), rounds=100)


def test_ipopt_closed_loop_with_the_compiled_nlp_against_the_virtual_machine(benchmark, monkeypatch):
    from harness.trajectory.loop import closed_loop
    from optimizers.exact import codegen, transcription

    if codegen.compiler() is None:
        pytest.skip("no C compiler on this machine")

    def loop(compiled: bool):
        """A 60-step IPOPT-NMPC loop among zones with solvers built (outside the timing) compiled or not."""
        monkeypatch.setenv("BEETLEBENCH_CODEGEN", "1" if compiled else "0")
        built = {}
        monkeypatch.setattr(transcription, "_BUILT", built)
        closed_loop("IPOPT-NMPC", "posture3", seeds=(0,), duration=1)

        def run():
            monkeypatch.setattr(transcription, "_BUILT", built)
            return closed_loop("IPOPT-NMPC", "posture3", seeds=(0,), duration=60).objective

        return run

    against(benchmark, loop(True), loop(False), (), rounds=5)
