"""The 24 noiseless BBOB functions as COCO defines them, without their f_opt: each gives Delta f = f - f_opt.

Sources: Hansen, Finck, Ros, Auger, "Real-parameter black-box optimization benchmarking 2009:
noiseless functions definitions", INRIA RR-6829 (the formulas, f1-f24, and the transformations of
its Sec. 0.2), and COCO's C code (github numbbo/coco, code-experiments/src), whose ``f_*.c`` files
fix what the report leaves open: which rotation is applied first, where the penalty is added,
the order of the arithmetic. Each function below names its C file; ``COCO`` means "as that file".

A core is ``core(X, p) -> (R, P)`` for points ``X`` (R, P, D) and the stacked constants ``p`` of R
instances (:func:`prepare`; ``p[name]`` is (R, ...)); :func:`delta` evaluates a batch block by block.
COCO's value is the core plus f_opt: the core is the function with the f_opt term left out, which
keeps Delta f's low digits (COCO's ``f - f_opt`` in float64 cannot resolve differences below about
1e-13 |f_opt|). Functions whose C code adds a penalty after f_opt (f4, f16-f18, f23) add it here
before; the difference is rounding.

The heavy steps run in :mod:`problems.bbob.kernels` (rotations, T_osz, T_asy, the trigonometric and
power terms, sums of squares, penalties, Gallagher's peaks); the rest is NumPy on whole blocks. On
the numba path all functions but f1, f8 and f23 (fast enough as they are) run as one compiled
kernel each instead (:data:`WHOLE`), with the core's bits; the core is then the kernel's reference
(on the NumPy path) and computes the points the kernel leaves (outside its fast ranges).
"""

from __future__ import annotations

import math

import numpy as np

from . import kernels
from .transforms import (
    asymmetry,
    brs,
    brs_boosted,
    brs_factors,
    conditioning,
    penalty,
    per_dim,
    powers,
    rotate,
    tasy,
    tosz,
)

#: The constants that are matrices M, stored transposed for :func:`~problems.bbob.transforms.rotate`.
MATRICES = ("A", "M", "Q", "R")
#: Floats per block of points: a block's temporaries (120 KB each) stay in cache and come from the heap
#: rather than from fresh pages, which cost more than the arithmetic on them.
BLOCK = 15360

TWO_PI = kernels.TWO_PI


def _per_run(p, name):
    """The constant ``name`` of each run, broadcasting against (R, P, D)."""
    return p[name][:, None, ...]


def _shifted(x, p):
    return x - _per_run(p, "shift")


def _ellipsoid(z, condition=1e6):
    """sum_i condition^((i-1)/(D-1)) z_i^2 (f_ellipsoid.c)."""
    return kernels.active().weighted_squares(z, powers(condition, z.shape[-1]))


@per_dim
def _weights(first: float, rest: float, dim: int):
    """(first, rest, ..., rest): the weights of f_discus.c (1e6, 1, ...), f_bent_cigar.c (1, 1e6, ...), f_sphere.c."""
    return np.concatenate([[first], np.full(dim - 1, rest)])


def _rastrigin(z):
    """10 (D - sum_i cos(2 pi z_i)) + ||z||^2 (f_rastrigin.c, f_bueche_rastrigin.c)."""
    return 10.0 * (z.shape[-1] - kernels.active().cos(TWO_PI * z).sum(axis=-1)) + (z * z).sum(axis=-1)


def sphere(x, p):
    """f1, ||z||^2, z = x - x_opt (f_sphere.c)."""
    return kernels.active().weighted_squares(_shifted(x, p), _weights(1.0, 1.0, x.shape[-1]))


def ellipsoid_separable(x, p):
    """f2, sum_i 10^(6 (i-1)/(D-1)) z_i^2, z = T_osz(x - x_opt) (f_ellipsoid.c)."""
    return _ellipsoid(tosz(_shifted(x, p)))


def rastrigin_separable(x, p):
    """f3, Rastrigin of z = Lambda^10 T_asy^0.2(T_osz(x - x_opt)) (f_rastrigin.c)."""
    z = tasy(tosz(_shifted(x, p)), 0.2)
    return _rastrigin(conditioning(10.0, x.shape[-1]) * z)


def bueche_rastrigin(x, p):
    """f4, Rastrigin of z = s T_osz(x - x_opt) + 100 f_pen(x) (f_bueche_rastrigin.c; x_opt is f3's, with its odd
    coordinates positive)."""
    return _rastrigin(brs(tosz(_shifted(x, p)))) + 100.0 * penalty(x)


def linear_slope(x, p):
    """f5, sum_i 5 |s_i| - s_i z_i, s_i = sign(x_opt,i) 10^((i-1)/(D-1)), z_i = x_i where x_i x_opt,i < 5^2 and
    x_opt,i elsewhere, x_opt the corner +-5 (f_linear_slope.c)."""
    best = _per_run(p, "xopt")
    s = _slopes(best, x.shape[-1])
    return np.where(x * best < 25.0, 5.0 * np.abs(s) - s * x, 0.0).sum(axis=-1)


def _slopes(best, dim):
    """f5's s_i = sign(x_opt,i) 10^((i-1)/(D-1))."""
    magnitude = powers(math.sqrt(100.0), dim)
    return np.where(best > 0.0, magnitude, -magnitude)


def attractive_sector(x, p):
    """f6, T_osz(sum_i (s_i z_i)^2)^0.9, s_i = 100 where z_i x_opt,i > 0, z = Q Lambda^10 R (x - x_opt)
    (f_attractive_sector.c, with transform_obj_oscillate.c and transform_obj_power.c)."""
    s = kernels.active().sector(rotate(p["M"], x, p["shift"]), p["shift"])
    return np.power(tosz(s), 0.9)


def step_ellipsoid(x, p):
    """f7, 0.1 max(|z_hat_1| / 1e4, sum_i 10^(2 (i-1)/(D-1)) z_i^2) + f_pen(x), z = Q round(z_hat),
    z_hat = Lambda^10 R (x - x_opt), rounded to integers beyond 0.5 and to 0.1 within (f_step_ellipsoid.c)."""
    zhat = rotate(p["A"], x, p["shift"])
    z = rotate(p["Q"], kernels.active().round_step(zhat))
    return 0.1 * np.maximum(np.abs(zhat[..., 0]) * 1.0e-4, _ellipsoid(z, 100.0)) + penalty(x)


def rosenbrock(x, p):
    """f8, Rosenbrock of z = max(1, sqrt(D)/8) (x - x_opt) + 1 (f_rosenbrock.c)."""
    factor = max(1.0, math.sqrt(x.shape[-1]) / 8.0)
    return kernels.active().rosenbrock(factor * _shifted(x, p) + 1.0)


def rosenbrock_rotated(x, p):
    """f9, Rosenbrock of z = max(1, sqrt(D)/8) R x + 1/2 (f_rosenbrock.c, the 1/2 starting COCO's sum)."""
    return kernels.active().rosenbrock(rotate(p["M"], x, offset=np.full(p["M"].shape[::2], 0.5)))


def ellipsoid(x, p):
    """f10, sum_i 10^(6 (i-1)/(D-1)) z_i^2, z = T_osz(R (x - x_opt)) (f_ellipsoid.c)."""
    return _ellipsoid(tosz(rotate(p["R"], x, p["shift"])))


def discus(x, p):
    """f11, 10^6 z_1^2 + sum_{i>1} z_i^2, z = T_osz(R (x - x_opt)) (f_discus.c)."""
    z = tosz(rotate(p["R"], x, p["shift"]))
    return kernels.active().weighted_squares(z, _weights(1.0e6, 1.0, x.shape[-1]))


def bent_cigar(x, p):
    """f12, z_1^2 + 10^6 sum_{i>1} z_i^2, z = R T_asy^0.5(R (x - x_opt)) (f_bent_cigar.c; x_opt from rseed + 1e6)."""
    z = rotate(p["R"], tasy(rotate(p["R"], x, p["shift"]), 0.5))
    return kernels.active().weighted_squares(z, _weights(1.0, 1.0e6, x.shape[-1]))


def sharp_ridge(x, p):
    """f13, z_1^2 + 100 sqrt(sum_{i>1} z_i^2), z = Q Lambda^10 R (x - x_opt) (f_sharp_ridge.c)."""
    z = rotate(p["M"], x, p["shift"])
    ridge = kernels.active().weighted_squares(z[..., 1:], _weights(1.0, 1.0, x.shape[-1] - 1))
    return 100.0 * np.sqrt(ridge) + z[..., 0] * z[..., 0]


def different_powers(x, p):
    """f14, sqrt(sum_i |z_i|^(2 + 4 (i-1)/(D-1))), z = R (x - x_opt) (f_different_powers.c)."""
    z = rotate(p["R"], x, p["shift"])
    return np.sqrt(kernels.active().power(np.abs(z), _power_exponents(x.shape[-1])).sum(axis=-1))


@per_dim
def _power_exponents(dim):
    """2 + 4 (i-1)/(D-1) (f_different_powers.c: ``2.0 + (4.0 i) / (D - 1.0)``)."""
    return 2.0 + (4.0 * np.arange(dim)) / (dim - 1.0)


def rastrigin_rotated(x, p):
    """f15, Rastrigin of z = R Lambda^10 Q T_asy^0.2(T_osz(R (x - x_opt))) (f_rastrigin.c)."""
    return _rastrigin(rotate(p["M"], tasy(tosz(rotate(p["R"], x, p["shift"])), 0.2)))


def _weierstrass_f0() -> float:
    """f0 = sum_k 1/2^k cos(2 pi 3^k / 2), summed in order as f_weierstrass.c does (libm's cos)."""
    total = 0.0
    for a, b in zip(kernels.WEIERSTRASS_A, kernels.WEIERSTRASS_B):
        total += a * math.cos(TWO_PI * b * 0.5)
    return total


WEIERSTRASS_F0 = _weierstrass_f0()


def weierstrass(x, p):
    """f16, 10 (1/D sum_i sum_k 1/2^k cos(2 pi 3^k (z_i + 1/2)) - f0)^3 + 10/D f_pen(x),
    z = R Lambda^(1/100) Q T_osz(R (x - x_opt)) (f_weierstrass.c).

    The terms up to 3^11 (z + 1/2) make f16 so sensitive that an ulp of z moves f by about 1e-11
    relative; its T_osz is therefore COCO's own libm arithmetic, so z is COCO's to the bit."""
    dim = x.shape[-1]
    k = kernels.active()
    z = rotate(p["M"], k.tosz_libm(rotate(p["R"], x, p["shift"])))
    return 10.0 * np.power(k.weierstrass(z).sum(axis=-1) / dim - WEIERSTRASS_F0, 3.0) + 10.0 / dim * penalty(x)


def schaffers(x, p):
    """f17 (condition 10) and f18 (1000), (1/(D-1) sum_i sqrt(s_i) + sqrt(s_i) sin^2(50 s_i^(1/5)))^2 + 10 f_pen(x),
    s_i = sqrt(z_i^2 + z_{i+1}^2), z = Lambda Q T_asy^0.5(R (x - x_opt)) (f_schaffers.c)."""
    z = rotate(p["M"], tasy(rotate(p["R"], x, p["shift"]), 0.5))
    t = z[..., :-1] * z[..., :-1] + z[..., 1:] * z[..., 1:]
    k = kernels.active()
    sine = k.sin(50.0 * k.power(t, _tenths(x.shape[-1])))
    mean = (np.sqrt(np.sqrt(t)) * (1.0 + sine * sine)).sum(axis=-1) / (x.shape[-1] - 1.0)
    return mean * mean + 10.0 * penalty(x)


@per_dim
def _tenths(dim):
    """The exponent 0.1 of f_schaffers.c's ``pow(tmp, 0.1)``, for each of the D - 1 pairs."""
    return np.full(dim - 1, 0.1)


def griewank_rosenbrock(x, p):
    """f19, 10/(D-1) sum_i (s_i/4000 - cos(s_i)) + 10, s_i = 100 (z_i^2 - z_{i+1})^2 + (1 - z_i)^2,
    z = max(1, sqrt(D)/8) R x + 1/2 (f_griewank_rosenbrock.c)."""
    z = rotate(p["M"], x) + 0.5
    a = z[..., :-1] * z[..., :-1] - z[..., 1:]
    b = 1.0 - z[..., :-1]
    s = 100.0 * a * a + b * b
    total = (s / 4000.0 - kernels.active().cos(s)).sum(axis=-1)
    return 10.0 + 10.0 * total / (x.shape[-1] - 1.0)


def schwefel(x, p):
    """f20, -1/(100 D) sum_i z_i sin(sqrt|z_i|) + 4.189828872724339 + 100 f_pen(z / 100),
    z = 100 (Lambda^10 (z_hat - 2|x_opt|) + 2|x_opt|), z_hat_1 = x_hat_1, z_hat_i = x_hat_i + 0.25 (x_hat_{i-1} - 2|x_opt,i-1|),
    x_hat = 2 sign(x_opt) x (f_schwefel.c with transform_vars_x_hat.c and transform_vars_z_hat.c)."""
    y = 2.0 * (_per_run(p, "sign") * x)
    two_abs = _per_run(p, "two_abs_xopt")
    zhat = np.concatenate([y[..., :1], y[..., 1:] + 0.25 * (y[..., :-1] - two_abs[..., :-1])], axis=-1)
    z = 100.0 * (conditioning(10.0, x.shape[-1]) * (zhat - two_abs) - -two_abs)
    excess = np.maximum(np.abs(z) - 500.0, 0.0)
    total = (z * kernels.active().sin(np.sqrt(np.abs(z)))).sum(axis=-1)
    return 0.01 * ((excess * excess).sum(axis=-1) + 418.9828872724339 - total / x.shape[-1])


def gallagher(x, p):
    """f21 (101 peaks) and f22 (21), T_osz(10 - max_k w_k exp(-1/(2D) (x - y_k)^T R^T C_k R (x - y_k)))^2 + f_pen(x)
    (f_gallagher.c: the distances computed as R x - R y_k)."""
    top = kernels.active().gallagher(rotate(p["R"], x), p["centres"], p["scales"], p["log_heights"], p["heights"],
                                     -0.5 / x.shape[-1])
    f = tosz(10.0 - top)
    return f * f + penalty(x)


def katsuura(x, p):
    """f23, 10/D^2 prod_i (1 + i sum_j |2^j z_i - round(2^j z_i)| / 2^j)^(10/D^1.2) - 10/D^2 + f_pen(x),
    z = Q Lambda^100 R (x - x_opt) (f_katsuura.c)."""
    dim = x.shape[-1]
    k = kernels.active()
    terms = 1.0 + (np.arange(dim) + 1.0) * k.katsuura(rotate(p["M"], x, p["shift"]))
    product = k.power(terms, _katsuura_exponent(dim)).prod(axis=-1)
    return 10.0 / dim / dim * (-1.0 + product) + penalty(x)


@per_dim
def _katsuura_exponent(dim):
    """10 / D^1.2 for every coordinate (f_katsuura.c: ``10. / pow(D, 1.2)``)."""
    return np.full(dim, 10.0 / math.pow(dim, 1.2))


def lunacek(x, p):
    """f24, min(sum (x_hat - mu0)^2, D + s sum (x_hat - mu1)^2) + 10 (D - sum cos(2 pi z_i)) + 1e4 f_pen(x),
    x_hat = 2 sign(x_opt) x, z = Q Lambda^100 R (x_hat - mu0), mu0 = 2.5, s = 1 - 1/(2 sqrt(D + 20) - 8.2),
    mu1 = -sqrt((mu0^2 - 1)/s) (f_lunacek_bi_rastrigin.c)."""
    dim = x.shape[-1]
    mu0, mu1, s = _lunacek_constants(dim)
    xhat = 2.0 * x * _per_run(p, "sign")
    z = rotate(p["Q"], rotate(p["A"], xhat - mu0))
    near = ((xhat - mu0) * (xhat - mu0)).sum(axis=-1)
    far = dim + s * ((xhat - mu1) * (xhat - mu1)).sum(axis=-1)
    cosines = kernels.active().cos(TWO_PI * z).sum(axis=-1)
    return np.minimum(near, far) + 10.0 * (dim - cosines) + 1e4 * penalty(x)


def _lunacek_constants(dim):
    """(mu0, mu1, s) of f24: 2.5, -sqrt((mu0^2 - 1)/s), 1 - 1/(2 sqrt(D + 20) - 8.2) (f_lunacek_bi_rastrigin.c)."""
    mu0 = 2.5
    s = 1.0 - 0.5 / (math.sqrt(dim + 20.0) - 4.1)
    return mu0, -math.sqrt((mu0 * mu0 - 1.0) / s), s


#: The core of each function id.
CORES = {
    1: sphere, 2: ellipsoid_separable, 3: rastrigin_separable, 4: bueche_rastrigin, 5: linear_slope,
    6: attractive_sector, 7: step_ellipsoid, 8: rosenbrock, 9: rosenbrock_rotated, 10: ellipsoid,
    11: discus, 12: bent_cigar, 13: sharp_ridge, 14: different_powers, 15: rastrigin_rotated,
    16: weierstrass, 17: schaffers, 18: schaffers, 19: griewank_rosenbrock, 20: schwefel,
    21: gallagher, 22: gallagher, 23: katsuura, 24: lunacek,
}


def prepare(constants: dict) -> dict:
    """Stacked instance constants (:func:`problems.bbob.instances.stack`) as the cores read them: contiguous,
    the matrices transposed."""
    return {name: np.ascontiguousarray(np.swapaxes(value, -1, -2) if name in MATRICES else value)
            for name, value in constants.items()}


def _run(kernel, x, *args, outputs=1):
    """A whole-function kernel (:data:`problems.bbob.kernels.WHOLE`) on x (R, P, D): its ``outputs`` arrays (R, P),
    then ``outside``."""
    results = [np.empty(x.shape[:2]) for _ in range(outputs)] + [np.empty(x.shape[:2], dtype=np.bool_)]
    kernel(x, *args, *results)
    return results


def _whole_sector(x, p):
    value, outside = _run(_W.attractive_sector, x, p["M"], p["shift"])
    return np.power(value, 0.9), outside


def _whole_weierstrass(x, p):
    inner, pen, outside = _run(_W.weierstrass, x, p["R"], p["shift"], p["M"], WEIERSTRASS_F0, outputs=2)
    return 10.0 * np.power(inner, 3.0) + pen, outside


def _whole_gallagher(x, p):
    return _run(_W.gallagher, x, p["R"], p["centres"], p["scales"], p["log_heights"], p["heights"], -0.5 / _dim(x))


def _dim(x):
    return x.shape[-1]


_W = kernels.WHOLE
_NO_MATRIX = np.zeros((1, 0, 0))

#: The numba path's whole-function kernel of each function that has one, ``(x, p) -> (Delta f, outside)``: the
#: same bits as the core wherever ``outside`` is False (:func:`delta`).
WHOLE = {
    2: lambda x, p: _run(_W.ellipsoidal, x, _NO_MATRIX, p["shift"], powers(1e6, _dim(x))),
    3: lambda x, p: _run(_W.rastrigin_separable, x, p["shift"], asymmetry(0.2, _dim(x)), conditioning(10.0, _dim(x))),
    4: lambda x, p: _run(_W.bueche_rastrigin, x, p["shift"], brs_factors(_dim(x)), brs_boosted(_dim(x))),
    5: lambda x, p: _run(_W.linear_slope, x, p["xopt"], _slopes(p["xopt"], _dim(x))),
    6: _whole_sector,
    7: lambda x, p: _run(_W.step_ellipsoid, x, p["A"], p["shift"], p["Q"], powers(100.0, _dim(x))),
    9: lambda x, p: _run(_W.rosenbrock_rotated, x, p["M"]),
    10: lambda x, p: _run(_W.ellipsoidal, x, p["R"], p["shift"], powers(1e6, _dim(x))),
    11: lambda x, p: _run(_W.ellipsoidal, x, p["R"], p["shift"], _weights(1.0e6, 1.0, _dim(x))),
    12: lambda x, p: _run(_W.bent_cigar, x, p["R"], p["shift"], asymmetry(0.5, _dim(x)), _weights(1.0, 1.0e6, _dim(x))),
    13: lambda x, p: _run(_W.sharp_ridge, x, p["M"], p["shift"], _weights(1.0, 1.0, _dim(x) - 1)),
    14: lambda x, p: _run(_W.different_powers, x, p["R"], p["shift"], _power_exponents(_dim(x))),
    15: lambda x, p: _run(_W.rastrigin_rotated, x, p["R"], p["shift"], asymmetry(0.2, _dim(x)), p["M"]),
    16: _whole_weierstrass,
    17: lambda x, p: _run(_W.schaffers, x, p["R"], p["shift"], asymmetry(0.5, _dim(x)), p["M"]),
    18: lambda x, p: _run(_W.schaffers, x, p["R"], p["shift"], asymmetry(0.5, _dim(x)), p["M"]),
    19: lambda x, p: _run(_W.griewank_rosenbrock, x, p["M"]),
    20: lambda x, p: _run(_W.schwefel, x, p["sign"], p["two_abs_xopt"], conditioning(10.0, _dim(x))),
    21: _whole_gallagher,
    22: _whole_gallagher,
    24: lambda x, p: _run(_W.lunacek, x, p["sign"], p["A"], p["Q"], *_lunacek_constants(_dim(x))),
}


def delta(function: int, points: np.ndarray, constants: dict) -> np.ndarray:
    """Delta f of ``function`` at ``points`` (R, P, D), run r on the instance of ``constants[.][r]``, (R, P).

    On the numba path a function with a whole-function kernel (:data:`WHOLE`) runs it, and its core
    recomputes the points the kernel leaves (outside its fast ranges, or a value not finite); otherwise
    the core runs block by block (:func:`_by_blocks`).
    """
    usable = kernels.active().whole and points.dtype == np.float64 and points.shape[-1] <= kernels.WHOLE_MAX_DIM
    whole = WHOLE.get(function) if usable else None
    if whole is None:
        return _by_blocks(CORES[function], points, constants)
    with np.errstate(all="ignore"):
        values, outside = whole(points, constants)
    redo = outside | ~np.isfinite(values)
    if not redo.any():
        return values
    for r in np.flatnonzero(redo.any(axis=1)):
        which = np.flatnonzero(redo[r])
        part = {name: value[r : r + 1] for name, value in constants.items()}
        values[r, which] = _by_blocks(CORES[function], points[r : r + 1, which], part)[0]
    return values


def _by_blocks(core, points: np.ndarray, constants: dict) -> np.ndarray:
    """``core`` on blocks of about :data:`BLOCK` floats (whole runs, or slices of one run's points); every point
    is computed on its own, so the blocks change no bit."""
    runs, count, dim = points.shape
    per_block = max(1, BLOCK // dim)
    run_step, point_step = max(1, per_block // max(count, 1)), max(1, min(count, per_block))
    out = np.empty((runs, count))
    for r in range(0, runs, run_step):
        part = {name: value[r : r + run_step] for name, value in constants.items()}
        for q in range(0, count, point_step):
            out[r : r + run_step, q : q + point_step] = core(points[r : r + run_step, q : q + point_step], part)
    return out
