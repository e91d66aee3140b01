"""The BBOB transformations of RR-6829 Sec. 0.2 (Hansen, Finck, Ros, Auger, "Real-parameter black-box
optimization benchmarking 2009: noiseless functions definitions", INRIA RR-6829), as COCO computes them.

Arrays are ``(R, P, D)``: R runs (instances), P points, D coordinates; a per-run constant has a
leading R axis. Every function here is pointwise along P. The vectors that depend only on D are
computed once per D (:func:`per_dim`), with COCO's expressions for them.
"""

from __future__ import annotations

import functools

import numpy as np

from . import kernels


def per_dim(fn):
    """Cache ``fn(*args)`` (a vector for one D) and make it read-only."""

    @functools.cache
    def cached(*args):
        value = np.ascontiguousarray(fn(*args), dtype=np.float64)
        value.setflags(write=False)
        return value

    return functools.wraps(fn)(cached)


@per_dim
def exponents(dim: int) -> np.ndarray:
    """(i-1)/(D-1) for i = 1..D, as COCO computes it (``i / (D - 1.0)`` from i = 0)."""
    return np.arange(dim) / (dim - 1.0)


@per_dim
def powers(base: float, dim: int) -> np.ndarray:
    """base^((i-1)/(D-1)): f_ellipsoid.c's weights, f_step_ellipsoid.c's, f_linear_slope.c's slopes."""
    return np.power(base, exponents(dim))


@per_dim
def conditioning(alpha: float, dim: int) -> np.ndarray:
    """The diagonal of Lambda^alpha, alpha^((i-1) / (2 (D-1))) (transform_vars_conditioning.c: ``pow(alpha, 0.5 i / (D - 1))``)."""
    return np.power(alpha, 0.5 * np.arange(dim) / (dim - 1.0))


@per_dim
def asymmetry(beta: float, dim: int) -> np.ndarray:
    """T_asy's beta (i-1)/(D-1) (transform_vars_asymmetric.c: ``(beta i) / (D - 1.0)``)."""
    return (beta * np.arange(dim)) / (dim - 1.0)


@per_dim
def brs_factors(dim: int) -> np.ndarray:
    """sqrt(10)^((i-1)/(D-1)) (transform_vars_brs.c)."""
    return np.power(np.sqrt(10.0), exponents(dim))


@per_dim
def brs_boosted(dim: int) -> np.ndarray:
    """Bueche-Rastrigin's s_i where x_i > 0: 10 times :func:`brs_factors` on the odd coordinates (1-based), the
    factor itself on the even ones."""
    factor = brs_factors(dim)
    return np.where(np.arange(dim) % 2 == 0, factor * 10.0, factor)


def rotate(mt, x, shift=None, offset=None):
    """offset + M (x - shift) per run, ``mt`` = M transposed (R, D, D_out), added term by term in COCO's order
    (transform_vars_shift.c, then transform_vars_affine.c); shift (R, D) and offset (R, D_out), zero by default."""
    if shift is None:
        shift = np.zeros(mt.shape[:2])
    if offset is None:
        offset = np.zeros(mt.shape[::2])
    return kernels.active().rotate(mt, x, shift, offset)


def tosz(x):
    """T_osz, the oscillation (RR-6829 Sec. 0.2; transform_vars_oscillate.c, transform_obj_oscillate.c)."""
    return kernels.active().tosz(x)


def tasy(x, beta: float):
    """T_asy^beta: x_i^(1 + beta (i-1)/(D-1) sqrt(x_i)) where x_i > 0 (RR-6829 Sec. 0.2; transform_vars_asymmetric.c)."""
    return kernels.active().tasy(x, asymmetry(beta, x.shape[-1]))


def brs(x):
    """Bueche-Rastrigin's scaling: 10^((i-1)/(2(D-1))), times 10 on odd coordinates (1-based) where x_i > 0
    (RR-6829 f4, s_i; transform_vars_brs.c)."""
    return np.where(x > 0.0, brs_boosted(x.shape[-1]), brs_factors(x.shape[-1])) * x


def penalty(x):
    """f_pen = sum_i max(0, |x_i| - 5)^2 (RR-6829 Sec. 0.2; transform_obj_penalize.c)."""
    return kernels.active().penalty(x)
