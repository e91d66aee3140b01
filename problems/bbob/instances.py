"""COCO's pseudo-random BBOB instances: x_opt, f_opt, rotations and Gallagher peaks, bit for bit.

The generator is the legacy BBOB 2009 code, ``suite_bbob_legacy_code.c`` of COCO (github
numbbo/coco, code-experiments/src): a Park-Miller minimal-standard generator (16807 mod 2^31 - 1 by
Schrage's method) behind a 32-entry Bays-Durham shuffle (:func:`unif`), Box-Muller normals
(:func:`gauss`), uniform x_opt on a 1e-4 grid in [-4, 4] (:func:`compute_xopt`), f_opt a clipped
ratio of two normals rounded to 0.01 (:func:`compute_fopt`) and rotations by Gram-Schmidt on a
normal matrix (:func:`compute_rotation`). The loops are compiled (numba) and run in C's order, with
libm's log, cos and pow, so every number is the one COCO computes.

Which seeds a function uses is in ``suite_bbob.c`` and the ``f_*.c`` files: rseed = f + 10000 i,
except that f4 uses f3's (its x_opt and f_opt are f3's) and f18 uses f17's (the same x_opt,
rotations and f_opt as f17, only the conditioning differs); a second rotation (and f12's x_opt)
uses rseed + 1000000. :func:`instance_data` builds what each function needs, named as in
:mod:`problems.bbob.functions`; ``xopt`` is always COCO's ``best_parameter``.

COCO's own buffers limit it to D <= 44 (``compute_rotation`` holds 2000 normals); the same recipe
is used here for any D >= 2.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from types import MappingProxyType

import numba
import numpy as np

from ..base import frozen_array
from .transforms import exponents

_jit = numba.njit(cache=True, error_model="numpy", nogil=True)

#: The second seed of a function, COCO's ``rseed + 1000000``.
SECOND_SEED = 1_000_000


@_jit
def unif(n: int, seed: int) -> np.ndarray:
    """``bbob2009_unif``: n uniform numbers in (0, 1) from ``seed``."""
    r = np.empty(n)
    seed = abs(seed)
    seed = max(seed, 1)
    table = np.empty(32, dtype=np.int64)
    state = np.int64(seed)
    for i in range(39, -1, -1):
        tmp = np.int64(np.floor(state / 127773.0))
        state = 16807 * (state - tmp * 127773) - 2836 * tmp
        if state < 0:
            state += 2147483647
        if i < 32:
            table[i] = state
    current = table[0]
    for i in range(n):
        tmp = np.int64(np.floor(state / 127773.0))
        state = 16807 * (state - tmp * 127773) - 2836 * tmp
        if state < 0:
            state += 2147483647
        tmp = np.int64(np.floor(current / 67108865.0))
        current = table[tmp]
        table[tmp] = state
        r[i] = current / 2.147483647e9
        if r[i] == 0.0:
            r[i] = 1e-99
    return r


@_jit
def gauss(n: int, seed: int) -> np.ndarray:
    """``bbob2009_gauss``: n normals by Box-Muller on ``unif(2 n, seed)``."""
    u = unif(2 * n, seed)
    g = np.empty(n)
    for i in range(n):
        g[i] = math.sqrt(-2.0 * math.log(u[i])) * math.cos(2.0 * math.pi * u[n + i])
        if g[i] == 0.0:
            g[i] = 1e-99
    return g


@_jit
def compute_rotation(seed: int, dim: int) -> np.ndarray:
    """``bbob2009_compute_rotation``: modified Gram-Schmidt on the columns of a normal matrix (B[i, j] = g[j D + i])."""
    g = gauss(dim * dim, seed)
    b = np.empty((dim, dim))
    for i in range(dim):
        for j in range(dim):
            b[i, j] = g[j * dim + i]
    for i in range(dim):
        for j in range(i):
            prod = 0.0
            for k in range(dim):
                prod += b[k, i] * b[k, j]
            for k in range(dim):
                b[k, i] -= prod * b[k, j]
        prod = 0.0
        for k in range(dim):
            prod += b[k, i] * b[k, i]
        for k in range(dim):
            b[k, i] /= math.sqrt(prod)
    return b


@_jit
def _compose(first, scale, second):
    """M = first diag(scale) second, each entry summed over k in order from 0 (f_attractive_sector.c etc.)."""
    dim = first.shape[0]
    m = np.zeros((dim, dim))
    for i in range(dim):
        for j in range(dim):
            for k in range(dim):
                m[i, j] += first[i, k] * scale[k] * second[k, j]
    return m


@_jit
def _peak_centres(rotation, u, b, c, peaks):
    """Gallagher's local optima y_k = R (b u_k - c), (D, K), summed in order (f_gallagher.c)."""
    dim = rotation.shape[0]
    y = np.zeros((dim, peaks))
    for i in range(dim):
        for j in range(peaks):
            for k in range(dim):
                y[i, j] += rotation[i, k] * (b * u[j * dim + k] - c)
    return y


def compute_xopt(seed: int, dim: int) -> np.ndarray:
    """``bbob2009_compute_xopt``: 8 floor(1e4 u) / 1e4 - 4, with 0 replaced by -1e-5."""
    x = 8.0 * np.floor(1e4 * unif(dim, seed)) / 1e4 - 4.0
    return np.where(x == 0.0, -1e-5, x)


def compute_fopt(function: int, instance: int) -> float:
    """``bbob2009_compute_fopt``: round(1e4 g1 / g2) / 100 clipped to [-1000, 1000] (f4 and f18 borrow f3's and f17's)."""
    seed = {4: 3, 18: 17}.get(function, function) + 10000 * instance
    ratio = 100.0 * 100.0 * gauss(1, seed)[0] / gauss(1, seed + 1)[0]
    return min(1000.0, max(-1000.0, math.floor(ratio + 0.5) / 100.0))


def rseed(function: int, instance: int) -> int:
    """The seed ``coco_get_bbob_problem`` (suite_bbob.c) gives function f on instance i: f4 and f18 use f3's and f17's."""
    return {4: 3, 18: 17}.get(function, function) + 10000 * instance


def _lambda(alpha: float, dim: int) -> np.ndarray:
    """The diagonal of Lambda^alpha, sqrt(alpha)^((i-1)/(D-1)), as COCO computes it (``pow(sqrt(alpha), .)``)."""
    return np.power(math.sqrt(alpha), exponents(dim))


@dataclass(frozen=True, eq=False)
class Instance:
    """One BBOB problem's constants: f_opt, x_opt (COCO's ``best_parameter``), the optimum (COCO's ``best_value``)
    and the arrays its function reads."""

    function: int
    instance: int
    dim: int
    fopt: float
    xopt: np.ndarray
    optimum: float
    arrays: MappingProxyType

    def __getitem__(self, name: str) -> np.ndarray:
        return self.arrays[name]


def _shifted(seed, dim, **arrays):
    """The common case: x_opt from ``compute_xopt(seed)``, used as the shift x - x_opt."""
    xopt = compute_xopt(seed, dim)
    return xopt, {"shift": xopt, **arrays}


def _build(function: int, instance: int, dim: int):
    """(x_opt, arrays) of one problem, following the ``f_*_bbob_problem_allocate`` of each function."""
    seed = rseed(function, instance)
    second = seed + SECOND_SEED
    if function in (1, 2, 3):
        return _shifted(seed, dim)
    if function == 4:  # f_bueche_rastrigin.c: the odd coordinates (1-based) of x_opt made positive
        xopt = compute_xopt(seed, dim)
        xopt[::2] = np.abs(xopt[::2])
        return xopt, {"shift": xopt}
    if function == 5:  # f_linear_slope.c: the corner of the box on x_opt's side
        return np.where(compute_xopt(seed, dim) < 0.0, -5.0, 5.0), {}
    if function in (6, 13, 23):  # M = R Lambda Q, with Lambda^10 (f6, f13) or Lambda^100 (f23)
        alpha = 100.0 if function == 23 else 10.0
        return _shifted(seed, dim, M=_compose(compute_rotation(second, dim), _lambda(alpha, dim),
                                              compute_rotation(seed, dim)))
    if function == 7:  # f_step_ellipsoid.c: z_hat = Lambda^10 R (x - x_opt), z = Q round(z_hat)
        scale = np.sqrt(np.power(100.0 / 10.0, exponents(dim)))
        return _shifted(seed, dim, A=scale[:, None] * compute_rotation(seed, dim), Q=compute_rotation(second, dim))
    if function == 8:  # f_rosenbrock.c: x_opt scaled by 0.75
        xopt = 0.75 * compute_xopt(seed, dim)
        return xopt, {"shift": xopt}
    if function in (9, 19):  # f9: z = c R x + 1/2; f19: z = c R x, then + 1/2; x_opt = R^T 1 / (2 c)
        factor = max(1.0, math.sqrt(dim) / 8.0)
        rotation = compute_rotation(seed, dim)
        m = factor * rotation  # f19 sums the scaled rotation's columns, f9 the rotation's
        return _column_sums(m if function == 19 else rotation) / (2.0 * factor), {"M": m}
    if function in (10, 11, 14):
        return _shifted(seed, dim, R=compute_rotation(second, dim))
    if function == 12:  # f_bent_cigar.c: x_opt from the second seed too
        return _shifted(second, dim, R=compute_rotation(second, dim))
    if function in (15, 16):  # z = R Lambda Q T(R (x - x_opt)): Lambda^10 (f15), Lambda^(1/100) (f16)
        r = compute_rotation(second, dim)
        scale = _lambda(10.0, dim) if function == 15 else np.power(1.0 / math.sqrt(100.0), exponents(dim))
        return _shifted(seed, dim, R=r, M=_compose(r, scale, compute_rotation(seed, dim)))
    if function in (17, 18):  # f_schaffers.c: z = Lambda Q T_asy(R (x - x_opt)), condition 10 or 1000
        condition = 10.0 if function == 17 else 1000.0
        scale = np.power(math.sqrt(condition), exponents(dim))
        return _shifted(seed, dim, R=compute_rotation(second, dim), M=compute_rotation(seed, dim) * scale[:, None])
    if function == 20:
        return _schwefel(seed, dim)
    if function in (21, 22):
        return _gallagher(seed, dim, 101 if function == 21 else 21)
    if function == 24:
        return _lunacek(seed, dim)
    raise ValueError(f"BBOB has functions 1..24, got {function}")


def _column_sums(m):
    """sum_i m[i, j] in order i = 0, 1, ... (f_rosenbrock.c's ``tmp += rot1[row][column]``)."""
    total = np.zeros(m.shape[1])
    for row in m:
        total = total + row
    return total


def _schwefel(seed, dim):
    """f_schwefel.c: x_opt = +-4.2096874637 / 2 by the signs of unif(D, rseed); COCO's best_parameter is the
    raw optimum 420.96874633 carried back through the transformations that update it (scale 1/100,
    shifts -2|x_opt| and +2|x_opt|, scale 1/2, the sign flip), which differs from x_opt in the 10th digit."""
    u = unif(dim, seed)
    sign = np.where(u < 0.5, -1.0, 1.0)
    two_abs = 2.0 * np.abs(sign * 0.5 * 4.2096874637)
    best = (((np.full(dim, 420.96874633) / 100.0) + -two_abs) + two_abs) / 2.0
    return np.where(u < 0.5, -best, best), {"sign": sign, "two_abs_xopt": two_abs}


def _gallagher(seed, dim, peaks):
    """f_gallagher.c (``f_gallagher_bbob_problem_allocate``): rotation, peak heights, conditionings and centres."""
    first_condition, b, c = (math.sqrt(1000.0), 10.0, 5.0) if peaks == 101 else (1000.0, 9.8, 4.9)
    order = np.argsort(unif(peaks - 1, seed), kind="stable")
    condition = np.concatenate([[first_condition], np.power(1000.0, order / (peaks - 2.0))])
    heights = np.concatenate([[10.0], np.arange(peaks - 1) / (peaks - 2.0) * (9.1 - 1.1) + 1.1])
    scales = np.empty((peaks, dim))
    for k in range(peaks):  # C_k's diagonal: condition_k^(rank/(D-1) - 1/2), ranks from unif(D, rseed + 1000 k)
        ranks = np.argsort(unif(dim, seed + 1000 * k), kind="stable")
        scales[k] = np.power(condition[k], ranks / (dim - 1.0) - 0.5)
    rotation = compute_rotation(seed, dim)
    u = unif(dim * peaks, seed)
    centres = _peak_centres(rotation, u, b, c, peaks)
    centres[:, 0] *= 0.8
    return 0.8 * (b * u[:dim] - c), {"R": rotation, "centres": centres, "scales": np.ascontiguousarray(scales.T),
                                      "heights": heights, "log_heights": np.log(heights)}


def _lunacek(seed, dim):
    """f_lunacek_bi_rastrigin.c: x_opt = 1.25 sign(g), g = gauss(D, rseed); A = Lambda^100 R, then Q."""
    sign = np.where(gauss(dim, seed) < 0.0, -1.0, 1.0)
    scale = np.power(math.sqrt(100.0), exponents(dim))
    return 0.5 * 2.5 * sign, {"sign": sign, "A": scale[:, None] * compute_rotation(seed, dim),
                              "Q": compute_rotation(seed + SECOND_SEED, dim)}


def best_value(function: int, dim: int, fopt: float) -> float:
    """COCO's ``best_value``: the raw function at its own optimum plus f_opt. That raw value is 0 except for
    f20, whose constant 418.9828872724339 exceeds the maximum of z sin(sqrt(z)) (about 2e-15 above f_opt)."""
    if function != 20:
        return fopt
    term, total = 420.96874633 * math.sin(math.sqrt(420.96874633)), 0.0
    for _ in range(dim):
        total += term
    return 0.01 * (0.0 + 418.9828872724339 - total / dim) + fopt


def stack(function: int, instances, dim: int) -> tuple[np.ndarray, dict]:
    """f_opt (R,) and the constants of R instances stacked along a leading axis, ``xopt`` included."""
    data = [instance_data(function, instance, dim) for instance in instances]
    arrays = {name: np.stack([d[name] for d in data]) for name in data[0].arrays}
    arrays["xopt"] = np.stack([d.xopt for d in data])
    return np.array([d.fopt for d in data]), arrays


def check(function, instance, dim) -> tuple[int, int, int]:
    """(function, instance, dim) as ints, or a ValueError saying which is out of range."""
    for label, value in (("function", function), ("instance", instance), ("dim", dim)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
            raise TypeError(f"BBOB {label} must be an integer, got {value!r}")
    if not 1 <= function <= 24:
        raise ValueError(f"BBOB has functions 1..24, got {function}")
    if instance < 1:
        raise ValueError(f"COCO's instances start at 1, got instance {instance}")
    if dim < 2:
        raise ValueError(f"BBOB functions are defined for dim >= 2, got {dim}")
    return int(function), int(instance), int(dim)


@functools.lru_cache(maxsize=4096)
def instance_data(function: int, instance: int, dim: int) -> Instance:
    """The constants of BBOB function ``function``, instance ``instance`` (>= 1), dimension ``dim`` (>= 2)."""
    function, instance, dim = check(function, instance, dim)
    xopt, arrays = _build(function, instance, dim)
    fopt = compute_fopt(function, instance)
    return Instance(function, instance, dim, fopt, frozen_array(xopt), best_value(function, dim, fopt),
                    MappingProxyType({name: frozen_array(value) for name, value in arrays.items()}))
