"""COCO's BBOB suite (problems/bbob) against cocoex itself, and the contract the harness relies on.

cocoex (coco-experiment) is a test dependency: the reference values here are the ones its C code
computes, for all 24 functions x D in {2, 3, 5, 10, 20, 40} x instances 1-15.
"""

import math

import cocoex
import numpy as np
import pytest
from cocoex.bare_problem import BareProblem

import problems
from harness import minimize
from problems import bbob
from problems.bbob import BBOB, FUNCTIONS, GROUPS, functions, kernels
from problems.bbob.instances import compute_rotation, gauss, unif

DIMS = (2, 3, 5, 10, 20, 40)
INSTANCES = tuple(range(1, 16))
FUNCTION_IDS = tuple(range(1, 25))


def close(ours, reference, fopt):
    """Agreement with cocoex: 1e-12 relative to the terms COCO adds, |f - f_opt| + |f_opt|, and at least 1e-10
    absolute where |f| < 1.

    Relative to f itself would be too strict where f_opt and Delta f nearly cancel (f17, instance 6:
    f = -5.58 = -221.89 + 216.31): there a 4e-14 relative difference in Delta f is 1.5e-12 of f.
    """
    ours, reference, fopt = np.asarray(ours), np.asarray(reference), np.asarray(fopt)
    scale = np.abs(reference - fopt) + np.abs(fopt)
    tolerance = np.where(np.abs(reference) < 1.0, np.maximum(1e-10, 1e-12 * scale), 1e-12 * scale)
    return np.abs(ours - reference) <= tolerance


@pytest.fixture(scope="module")
def coco_values():
    """cocoex's f at 8 points of each of the 2160 problems: 4 uniform in [-5, 5]^D, 2 outside the box (the
    penalties), COCO's best_parameter, and a point near it. {(f, D): (X (15, 8, D), F (15, 8))}."""
    rng = np.random.default_rng(2009)
    points, values = {}, {}
    suite = cocoex.Suite("bbob", "instances: 1-15", "dimensions: 2,3,5,10,20,40")
    for problem in suite:
        f, dim, instance = problem.id_function, problem.dimension, problem.id_instance
        best = BareProblem("bbob", f, dim, instance).best_parameter()
        X = np.vstack([rng.uniform(-5, 5, (4, dim)), rng.uniform(-7, 7, (2, dim)), best,
                       best + rng.normal(0, 1e-3, dim)])
        points.setdefault((f, dim), np.empty((len(INSTANCES), len(X), dim)))[instance - 1] = X
        values.setdefault((f, dim), np.empty((len(INSTANCES), len(X))))[instance - 1] = [problem(x) for x in X]
    return {key: (points[key], values[key]) for key in points}


# ---------------------------------------------------------------------------------------------
# Against cocoex
# ---------------------------------------------------------------------------------------------


def test_fopt_xopt_and_optimum_are_cocos_for_every_problem():
    for f in FUNCTION_IDS:
        for dim in DIMS:
            for instance in INSTANCES:
                reference = BareProblem("bbob", f, dim, instance)
                data = bbob.instance_data(f, instance, dim)
                assert data.optimum == reference.best_value(), (f, dim, instance)
                np.testing.assert_array_equal(data.xopt, reference.best_parameter(), err_msg=str((f, dim, instance)))
                if f != 20:  # f20's raw function is about 2e-15 above 0 at its nominal optimum
                    assert data.fopt == data.optimum


def test_single_instances_report_cocos_optimum_and_minimiser():
    for f in FUNCTION_IDS:
        problem = problems.get(f"bbob_f{f:03d}_i07_d05")
        reference = BareProblem("bbob", f, 5, 7)
        assert problem.optimum == reference.best_value()
        np.testing.assert_array_equal(problem.minimiser, reference.best_parameter())
        assert close(problem(problem.minimiser), problem.optimum, problem.optimum)
    assert set(np.abs(problems.get("bbob_f005_i01_d10").minimiser)) == {5.0}  # f5's optimum is a corner of the box


def test_values_agree_with_cocoex_on_all_2160_problems(coco_values):
    """Every function, D and instance 1-15: the raw value (single instances) and the family's Delta f + f_opt,
    which are the same numbers (the family is bound to instances 1-15, one per run)."""
    for (f, dim), (X, reference) in coco_values.items():
        family = BBOB(f, dim).for_runs(INSTANCES)
        fopt = np.array([bbob.instance_data(f, i, dim).fopt for i in INSTANCES])
        raw = family(X) + fopt[:, None]
        bad = ~close(raw, reference, fopt[:, None])
        assert not bad.any(), f"f{f} D={dim}: {raw[bad][:3]} against cocoex {reference[bad][:3]}"
        single = BBOB(f, dim, 4)(X[3])
        np.testing.assert_array_equal(single, raw[3])


def test_delta_f_is_f_minus_fopt_without_its_rounding(coco_values):
    for (f, dim), (X, reference) in coco_values.items():
        family = BBOB(f, dim).for_runs(INSTANCES)
        optimum = np.array([bbob.instance_data(f, i, dim).optimum for i in INSTANCES])
        delta, coco_delta = family(X), reference - optimum[:, None]
        assert np.all(np.abs(delta - coco_delta) <= 1e-12 * (np.abs(coco_delta) + np.abs(optimum[:, None])))
        assert np.all(np.abs(delta[:, 6]) < 1e-13)  # at the optimum (f20: its 2e-15)


def test_far_outside_the_box_and_on_exact_coordinates_as_cocoex():
    """Points at 30 to 1e40 (T_osz and T_asy overflow: COCO's value is then inf), 1e-200, and points whose
    coordinates equal x_opt's (T_osz of 0): cocoex's values, infinities included."""
    rng = np.random.default_rng(24)
    suite = cocoex.Suite("bbob", "instances: 1-3", "dimensions: 2,5,20")
    for problem in suite:
        f, dim, instance = problem.id_function, problem.dimension, problem.id_instance
        data = bbob.instance_data(f, instance, dim)
        X = np.vstack([rng.uniform(-1, 1, (6, dim)) * np.array([[30.0], [1e3], [1e8], [1e20], [1e40], [1e-200]]),
                       np.where(np.arange(dim) % 2 == 0, data.xopt, rng.uniform(-5, 5, dim))])
        with np.errstate(all="ignore"):
            reference = np.array([problem(x) for x in X])
            ours = BBOB(f, dim, instance)(X)
        finite = np.isfinite(reference)
        np.testing.assert_array_equal(ours[~finite], reference[~finite], err_msg=f"f{f} D={dim} i{instance}")
        assert close(ours[finite], reference[finite], data.fopt).all(), (f, dim, instance, ours, reference)


def _unif_by_hand(n, seed):
    """bbob2009_unif transcribed in plain Python: Park-Miller by Schrage's method, a 32-entry shuffle."""
    state, table = max(abs(seed), 1), [0] * 32
    for i in range(39, -1, -1):
        state = 16807 * (state % 127773) - 2836 * (state // 127773)
        state += 2147483647 if state < 0 else 0
        if i < 32:
            table[i] = state
    current, out = table[0], []
    for _ in range(n):
        state = 16807 * (state % 127773) - 2836 * (state // 127773)
        state += 2147483647 if state < 0 else 0
        k = current // 67108865
        current, table[k] = table[k], state
        out.append(current / 2.147483647e9 or 1e-99)
    return out


@pytest.mark.parametrize("seed", [1, 10003, 1000017, 150024])
def test_the_compiled_generator_is_bbob2009_unif(seed):
    assert unif(50, seed).tolist() == _unif_by_hand(50, seed)
    u = _unif_by_hand(6, seed)
    assert gauss(3, seed).tolist() == [math.sqrt(-2.0 * math.log(u[i])) * math.cos(2.0 * math.pi * u[3 + i])
                                       for i in range(3)]
    q = compute_rotation(seed, 7)
    np.testing.assert_allclose(q.T @ q, np.eye(7), atol=1e-14)


# ---------------------------------------------------------------------------------------------
# The same bits alone and in any batch; the numba path and its NumPy twin
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("f", FUNCTION_IDS)
def test_a_point_gives_the_same_bits_alone_or_in_any_batch(f):
    dim = 6
    rng = np.random.default_rng(f)
    seeds = (3, 1, 12, 5)
    X = rng.uniform(-6, 6, (len(seeds), 9, dim))
    batch = BBOB(f, dim).for_runs(seeds)(X)
    wide = rng.uniform(-6, 6, (100, 31, dim))  # the same points among others, in a batch of 100 runs
    wide[[10, 20, 30, 99], 5:14] = X
    wide_seeds = np.arange(1, 101)
    wide_seeds[[10, 20, 30, 99]] = seeds
    many = BBOB(f, dim).for_runs(tuple(wide_seeds.tolist()))(wide)
    np.testing.assert_array_equal(many[[10, 20, 30, 99], 5:14], batch)
    for r, seed in enumerate(seeds):
        alone = BBOB(f, dim).for_runs((seed,))
        single = BBOB(f, dim, seed)
        fopt = bbob.instance_data(f, seed, dim).fopt
        np.testing.assert_array_equal(alone(X[r : r + 1]), batch[r : r + 1])
        np.testing.assert_array_equal(single(X[r]), batch[r] + fopt)
        for n in (0, 4, 8):
            assert alone(X[r : r + 1, n : n + 1])[0, 0] == batch[r, n]
            assert single(X[r, n]) == batch[r, n] + fopt
            assert single(X[r, n][None, None, None])[0, 0, 0] == batch[r, n] + fopt


@pytest.mark.parametrize("f", FUNCTION_IDS)
def test_the_numba_path_gives_the_numpy_paths_bits(f):
    """The numba path (the whole-function kernel where the function has one, its core for the points the kernel
    leaves: here the ones outside the box and on x_opt's coordinates) against the cores on the NumPy path; and
    beyond the kernels' largest D, the cores on both paths."""
    rng = np.random.default_rng(100 + f)
    for dim in (2, 3, 7, 9, 20, 40, kernels.WHOLE_MAX_DIM + 2):
        X = np.concatenate([rng.uniform(-5, 5, (3, 6, dim)), rng.uniform(-60, 60, (3, 2, dim))], axis=1)
        X[0, 0, 0] = 0.0
        X[1, 1, ::2] = bbob.instance_data(f, 9, dim).xopt[::2]
        X[2, 2] = np.nextafter(bbob.instance_data(f, 15, dim).xopt, np.inf)
        problem = BBOB(f, dim).for_runs((2, 9, 15))
        with np.errstate(all="ignore"):
            compiled = problem(X)
            with kernels.using(kernels.NUMPY):
                reference = problem(X)
        np.testing.assert_array_equal(compiled, reference, err_msg=f"f{f} D={dim}")


@pytest.mark.parametrize("f", sorted(functions.WHOLE))
def test_a_whole_function_kernel_gives_its_cores_bits(f):
    """Inside the box, the kernel itself computes every point (it leaves none to the core), with the core's bits;
    blocks of any size (runs of 1, 5 and 300 points) give the same."""
    rng = np.random.default_rng(200 + f)
    for dim in (2, 5, 20):
        seeds = (1, 4, 6, 13)
        X = rng.uniform(-5, 5, (len(seeds), 300, dim))
        constants = BBOB(f, dim).for_runs(seeds)._constants
        with np.errstate(all="ignore"):
            values, outside = functions.WHOLE[f](X, constants)
            with kernels.using(kernels.NUMPY):
                reference = functions.delta(f, X, constants)
        assert not outside.any(), f"f{f} D={dim}: {outside.sum()} points left to the core"
        np.testing.assert_array_equal(values, reference, err_msg=f"f{f} D={dim}")
        for count in (1, 5):
            np.testing.assert_array_equal(functions.WHOLE[f](X[:, :count].copy(), constants)[0], values[:, :count])


def _awkward(rng, n=4000):
    """Ordinary values, and the ones the fast paths hand to libm: 0, -0, subnormals, huge, inf, NaN."""
    special = [0.0, -0.0, 5e-324, -1e-310, 2.2250738585072014e-308, 1e-60, 1e4, 1.0001e4, 1e50, 1e60, 1e8, -1e9,
               np.inf, -np.inf, np.nan]
    return np.concatenate([rng.uniform(-10, 10, n), np.exp(rng.uniform(-700, 700, n)) * rng.choice([-1, 1], n),
                           special])


@pytest.mark.parametrize("name", ["sin", "cos", "tosz", "tosz_libm", "tasy", "power", "round_step", "weierstrass",
                                  "katsuura"])
def test_each_kernel_gives_its_numpy_twins_bits(name):
    rng = np.random.default_rng(7)
    x = _awkward(rng).reshape(1, -1, 1)
    args = {"tasy": (np.array([0.3]),), "power": (np.array([2.5]),)}.get(name, ())
    if name == "power":
        x = np.abs(x)
    with np.errstate(all="ignore"):
        compiled = getattr(kernels.NUMBA, name)(x, *args)
        reference = getattr(kernels.NUMPY, name)(x, *args)
    np.testing.assert_array_equal(compiled, reference)


def test_the_fast_math_is_within_two_ulp_of_libm():
    rng = np.random.default_rng(11)
    x = rng.uniform(-1e4, 1e4, 200_000)
    for ours, libm in ((kernels.NUMBA.sin, np.sin), (kernels.NUMBA.cos, np.cos)):
        assert np.max(np.abs(ours(x) - libm(x))) <= 2.3e-16
    z = x / 1000.0  # T_osz where the BBOB functions use it; COCO's pow(exp(10 log|z| + ...), 0.1) loses digits beyond
    tosz = kernels.NUMBA.tosz(z)
    assert np.max(np.abs(tosz - kernels.NUMBA.tosz_libm(z)) / np.abs(tosz)) < 3e-15
    t = np.exp(rng.uniform(-100, 100, (200_000, 1)))  # exp(e log t) carries log t's rounding: |e log t| ulp
    assert np.max(np.abs(kernels.NUMBA.power(t, np.array([0.1])) / t**0.1 - 1.0)) < 2e-15
    with pytest.raises(ValueError, match="shape"):
        kernels.NUMBA.power(t.reshape(-1), np.array([0.1]))


def test_rotations_sums_and_gallagher_give_their_twins_bits():
    rng = np.random.default_rng(5)
    x, mt = rng.uniform(-7, 7, (3, 11, 6)), rng.normal(size=(3, 6, 6))
    shift, offset = rng.normal(size=(3, 6)), rng.normal(size=(3, 6))
    np.testing.assert_array_equal(kernels.NUMBA.rotate(mt, x, shift, offset), kernels.NUMPY.rotate(mt, x, shift, offset))
    np.testing.assert_array_equal(kernels.NUMBA.penalty(x), kernels.NUMPY.penalty(x))
    np.testing.assert_array_equal(kernels.NUMBA.sector(x, shift), kernels.NUMPY.sector(x, shift))
    np.testing.assert_array_equal(kernels.NUMBA.rosenbrock(x), kernels.NUMPY.rosenbrock(x))
    w = rng.uniform(0, 10, 6)
    np.testing.assert_array_equal(kernels.NUMBA.weighted_squares(x, w), kernels.NUMPY.weighted_squares(x, w))
    centres, scales, heights = rng.normal(size=(3, 6, 9)), rng.uniform(0.1, 3, (3, 6, 9)), rng.uniform(1, 10, (3, 9))
    args = (x, centres, scales, np.log(heights), heights, -0.5 / 6)
    np.testing.assert_array_equal(kernels.NUMBA.gallagher(*args), kernels.NUMPY.gallagher(*args))


# ---------------------------------------------------------------------------------------------
# Names, registration, families
# ---------------------------------------------------------------------------------------------


def test_names_groups_and_parsing():
    assert len(FUNCTIONS) == 24 and FUNCTIONS[1] == "Sphere" and FUNCTIONS[24] == "Lunacek bi-Rastrigin"
    assert list(GROUPS) == ["separable", "low or moderate conditioning", "high conditioning and unimodal",
                            "multimodal with adequate global structure", "multimodal with weak global structure"]
    assert sorted(sum(GROUPS.values(), ())) == list(FUNCTION_IDS)
    assert [bbob.group_of(f) for f in (5, 9, 14, 19, 24)] == list(GROUPS)
    assert bbob.family_name(10) == "bbob_f010" and bbob.instance_name(10, 3, 20) == "bbob_f010_i03_d20"
    assert bbob.instance_name(1, 123, 5) == "bbob_f001_i123_d05"
    assert bbob.parse("bbob_f010") == (10, None, None) and bbob.parse("bbob_f010_i03_d20") == (10, 3, 20)
    for other in ("f10", "bbob_f025", "bbob_f10", "bbob_f010_i3_d20", "bbob_f010_i03", None):
        assert bbob.parse(other) is None
    with pytest.raises(ValueError, match="1..24"):
        bbob.family_name(0)


def test_registered_families_suite_and_pattern():
    assert [f"bbob_f{f:03d}" for f in FUNCTION_IDS] == [n for n in problems.available() if n.startswith("bbob_")]
    assert problems.suite("bbob") == tuple(f"bbob_f{f:03d}" for f in FUNCTION_IDS)
    family = problems.get("bbob_f010")
    assert family.dim == 10 and family.optimum == 0.0 and family.minimiser is None and not family.pointwise
    assert family.spec() == {"problem": "bbob_f010", "dim": 10, "problem_version": "1"} and family.group == "high conditioning and unimodal"
    assert np.all(family.lower == -5.0) and np.all(family.upper == 5.0)
    one = problems.get("bbob_f010_i03_d20")
    assert isinstance(one, BBOB) and one.pointwise and one.dim == 20 and one.instances == 3
    assert one.spec() == {"problem": "bbob_f010_i03_d20", "dim": 20, "problem_version": "1"}
    assert problems.get("bbob_f010_i03_d20", dim=20).name == one.name
    with pytest.raises(ValueError, match=r"bbob_f010_i03_d20 is defined in dimension 20; got dim=5"):
        problems.get("bbob_f010_i03_d20", dim=5)
    with pytest.raises(ValueError, match="dim >= 2"):
        problems.get("bbob_f001", dim=1)
    with pytest.raises(ValueError, match="1..24"):
        problems.get("bbob_f025_i01_d05")
    with pytest.raises(ValueError, match="instances start at 1"):
        problems.get("bbob_f001_i00_d05")


def test_a_family_is_evaluated_only_bound_to_runs():
    family = BBOB(3, 4)
    with pytest.raises(ValueError, match="family whose instance is each run's seed"):
        family(np.zeros((2, 4)))
    with pytest.raises(ValueError, match=r"COCO's instances start at 1.*start = 1, count = 15"):
        family.for_runs((0, 1, 2))
    bound = family.for_runs((1, 2, 3))
    assert bound.name == "bbob_f003" and bound.spec() == family.spec() and not bound.pointwise
    assert bound.for_runs((4,)).instances == (4,)
    with pytest.raises(ValueError, match="bound to 3 runs"):
        bound(np.zeros((2, 5, 4)))
    single = BBOB(3, 4, 2)
    assert single.for_runs((1, 2, 3)) is single


def test_minimize_runs_a_family_one_instance_per_seed():
    result = minimize("PSO", "bbob_f001", seeds=[1, 2, 3], dim=5, iterations=20, pop_size=10)
    assert np.all(result.best_f >= 0.0) and np.all(np.isfinite(result.best_f))
    again = minimize("PSO", "bbob_f001", seeds=[2], dim=5, iterations=20, pop_size=10)
    np.testing.assert_array_equal(again.trace[0], result.trace[1])
    raw = BBOB(1, 5, 2)(result.best_x[1])
    assert result.best_f[1] == pytest.approx(raw - bbob.instance_data(1, 2, 5).fopt, rel=1e-12, abs=1e-12)
    with pytest.raises(ValueError, match="start at 1"):
        minimize("PSO", "bbob_f001", seeds=[0, 1], dim=5, iterations=2)
