"""The compiled hot spots of the BBOB functions, each with a NumPy twin that gives the same bits.

COCO's C code calls libm for every coordinate: T_osz alone is a log, two sines, an exp and a pow.
Below AVX512 NumPy's float64 transcendentals are those scalar libm calls too (about 20 ns for a sine
on this project's x86-64 machines), so a NumPy transcription cannot be much faster than cocoex's
point-by-point C. What is here makes the batch fast and keeps it exact:

- **Math on whole arrays.** ``exp``, ``log``, ``sin`` and ``cos`` are fdlibm's polynomials (FreeBSD
  msun ``e_exp.c``, ``e_log.c`` in musl's form, ``k_sin.c``, ``k_cos.c``) behind a branch-free
  argument reduction (Cody-Waite, pi/2 in four 27-bit parts, so valid for |x| < 1e8), which LLVM
  vectorises: about 2 ns a value. They are within 2 ulp of libm. Each kernel has a fast range
  (:data:`TRIG_RANGE`, :data:`TOSZ_RANGE`, ...); entries outside it (0, subnormals, inf, NaN, huge
  values) are recomputed with libm as COCO computes them, by the same NumPy code on both paths.
- **One source, two paths.** Every elementwise kernel is written once, as a function of an ``ops``
  namespace (bit casts, select, floor): with NumPy's ops it is array code (the reference), with
  numba's it is compiled scalar code called in a loop. Both evaluate the same IEEE operations in the
  same order (numba's default: no fused multiply-adds, no reassociation), so they give the same bits,
  which ``tests/test_bbob.py`` checks.
- **Batch-independent sums.** The rotation ``z_i = b_i + sum_j M_ij x_j``, the Gallagher peak
  distances and the Katsuura and Weierstrass inner sums add their terms one by one in index order,
  as COCO's C loops do, so a point gives the same bits alone or in any batch (BLAS does not promise
  that), and the rotated coordinates are COCO's own to the last bit.

:data:`NUMBA` and :data:`NUMPY` hold the kernels of each path; :func:`active` is the one the
functions use (NUMBA; :func:`using` switches, for the tests).
"""

from __future__ import annotations

import contextlib
import math
from fractions import Fraction
from types import SimpleNamespace

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

_jit = numba.njit(cache=True, error_model="numpy", nogil=True)
_inline = numba.njit(inline="always", error_model="numpy")

# ---------------------------------------------------------------------------------------------
# Constants (fdlibm: e_exp.c, e_log.c, k_sin.c, k_cos.c, e_rem_pio2.c)
# ---------------------------------------------------------------------------------------------

INVLN2 = 1.44269504088896338700e00
LN2_HI, LN2_LO = 6.93147180369123816490e-01, 1.90821492927058770002e-10
P1, P2, P3 = 1.66666666666666019037e-01, -2.77777777770155933842e-03, 6.61375632143793436117e-05
P4, P5 = -1.65339022054652515390e-06, 4.13813679705723846039e-08
LG1, LG2, LG3 = 6.666666666666735130e-01, 3.999999999940941908e-01, 2.857142874366239149e-01
LG4, LG5 = 2.222219843214978396e-01, 1.818357216161805012e-01
LG6, LG7 = 1.531383769920937332e-01, 1.479819860511658591e-01
S1, S2, S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
S4, S5, S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
C1, C2, C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
C4, C5, C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11
INVPIO2 = 6.36619772367581382433e-01

TWO_PI = 2.0 * math.pi  # COCO's coco_two_pi
TWO52 = 4503599627370496.0  # 2^52: a float in [2^52, 2^53) holds an integer in its mantissa bits
BITS_TWO52 = 0x4330000000000000
ROUND_SHIFT = 6755399441055744.0  # 1.5 * 2^52: x + this rounds x to an integer, read in the low bits
SMALLEST_NORMAL = 2.2250738585072014e-308
# The fast ranges. exp needs -708 < x < 709 (a normal result and 2^k a normal power of two); the
# ranges of the transformations keep their exp arguments there.
TRIG_RANGE = 1e8  # |x| < this: |n| < 2^26 multiples of pi/2, and n times a 27-bit part is exact
TOSZ_RANGE = (1e-30, 1e30)  # |x|: beyond, COCO's pow(exp(10 log|x| + ...), 0.1) under- or overflows
TASY_RANGE = (SMALLEST_NORMAL, 20.0)  # x > 0; beyond 20 the power grows so fast (20^3.2 for beta 1/2) that its
#                                       last digits move f17's and f18's sines: there COCO's own pow is used
POWER_RANGE = (1e-50, 1e10)  # x: |e log(x)| < 691 for |e| <= 6; beyond 1e10 the last digits of t^0.1 would move
#                             f17's and f18's sin(50 t^0.1): there COCO's own pow is used
WEIERSTRASS_A = 0.5 ** np.arange(12.0)  # f_weierstrass.c: a_k = 0.5^k, b_k = 3^k, k = 0..11
WEIERSTRASS_B = 3.0 ** np.arange(12.0)

_PI_DIGITS = "3.1415926535897932384626433832795028841971693993751058209749445923078164062862089986280348253421170679"


def _pio2_parts(bits: int = 27, parts: int = 4) -> tuple[float, ...]:
    """pi/2 as a sum of floats, all but the last with ``bits`` significant bits (nearest), from 100 digits."""
    rest, out = Fraction(_PI_DIGITS) / 2, []
    for _ in range(parts - 1):
        exponent = math.floor(math.log2(abs(rest)))
        scale = Fraction(2) ** (bits - 1 - exponent)
        part = Fraction(round(rest * scale)) / scale
        out.append(float(part))
        rest -= part
    return (*out, float(rest))


PIO2_1, PIO2_2, PIO2_3, PIO2_4 = _pio2_parts()


# ---------------------------------------------------------------------------------------------
# The two sets of primitive ops
# ---------------------------------------------------------------------------------------------


@intrinsic
def _nb_bits(typingctx, x):
    """The IEEE bits of a float64 as an int64 (an LLVM bitcast)."""
    if x != types.float64:
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return types.int64(types.float64), codegen


@intrinsic
def _nb_from_bits(typingctx, i):
    """The float64 with these IEEE bits."""
    if i != types.int64:
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return types.float64(types.int64), codegen


@_inline
def _nb_where(condition, a, b):
    return a if condition else b


def _np_bits(x):
    return np.asarray(x, dtype=np.float64).view(np.int64)


def _np_from_bits(i):
    return np.asarray(i, dtype=np.int64).view(np.float64)


NUMPY_OPS = SimpleNamespace(bits=_np_bits, from_bits=_np_from_bits, where=np.where, floor=np.floor, sqrt=np.sqrt,
                            jit=lambda f: f)
NUMBA_OPS = SimpleNamespace(bits=_nb_bits, from_bits=_nb_from_bits, where=_nb_where, floor=np.floor, sqrt=np.sqrt,
                            jit=_inline)


# ---------------------------------------------------------------------------------------------
# Elementwise math, written once against ``ops``
# ---------------------------------------------------------------------------------------------


def _math(ops):
    """exp, log, sin, cos, within 2 ulp of libm: exp for -708 < x < 709, log for normal positive x, sin and cos
    for |x| < :data:`TRIG_RANGE`."""
    bits, from_bits, where, floor, jit = ops.bits, ops.from_bits, ops.where, ops.floor, ops.jit

    @jit
    def exp(x):
        """e_exp.c: x = k ln2 + r, |r| <= ln2/2; exp(r) by its Remez form; times 2^k built in the exponent bits."""
        k = floor(x * INVLN2 + 0.5)
        hi = x - k * LN2_HI
        lo = k * LN2_LO
        r = hi - lo
        t = r * r
        c = r - t * (P1 + t * (P2 + t * (P3 + t * (P4 + t * P5))))
        y = 1.0 - ((lo - (r * c) / (2.0 - c)) - hi)
        return y * from_bits((bits(k + (TWO52 + 1023.0)) - BITS_TWO52) << 52)

    @jit
    def log(x):
        """e_log.c (musl): x = 2^k m, sqrt(2)/2 <= m < sqrt(2); log(m) by the series in s = f / (2 + f)."""
        b = bits(x)
        hx = (b >> 32) + (0x3FF00000 - 0x3FE6A09E)
        k = from_bits((hx >> 20) - 0x3FF + (BITS_TWO52 + 1024)) - (TWO52 + 1024.0)
        f = from_bits((((hx & 0x000FFFFF) + 0x3FE6A09E) << 32) | (b & 0xFFFFFFFF)) - 1.0
        hfsq = 0.5 * f * f
        s = f / (2.0 + f)
        z = s * s
        w = z * z
        t1 = w * (LG2 + w * (LG4 + w * LG6))
        t2 = z * (LG1 + w * (LG3 + w * (LG5 + w * LG7)))
        return s * (hfsq + (t2 + t1)) + k * LN2_LO - hfsq + f + k * LN2_HI

    @jit
    def reduce(x):
        """x = n pi/2 + r, |r| <= pi/4 (to about 1e-16), and n mod 4."""
        n = floor(x * INVPIO2 + 0.5)
        r = (((x - n * PIO2_1) - n * PIO2_2) - n * PIO2_3) - n * PIO2_4
        return r, bits(n + ROUND_SHIFT) & 3

    @jit
    def kernel_sin(r):
        """k_sin.c on [-pi/4, pi/4] (no tail)."""
        z = r * r
        return r + z * r * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))))

    @jit
    def kernel_cos(r):
        """k_cos.c on [-pi/4, pi/4] (no tail)."""
        z = r * r
        hz = 0.5 * z
        w = 1.0 - hz
        return w + (((1.0 - w) - hz) + z * (z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))))))

    @jit
    def sin(x):
        r, q = reduce(x)
        v = where((q & 1) == 0, kernel_sin(r), kernel_cos(r))
        return where(q >= 2, -v, v)

    @jit
    def cos(x):
        r, q = reduce(x)
        v = where((q & 1) == 0, kernel_cos(r), kernel_sin(r))
        return where((q == 1) | (q == 2), -v, v)

    return SimpleNamespace(exp=exp, log=log, sin=sin, cos=cos)


def _composites(ops, m):
    """The BBOB transformations built on :func:`_math`, and the domains where they are fast (the rest goes to
    libm, as COCO computes them: ``_tosz_libm``, ``_tasy_libm``, ...)."""
    where, sqrt, floor, jit = ops.where, ops.sqrt, ops.floor, ops.jit
    exp, log, sin, cos = m.exp, m.log, m.sin, m.cos

    @jit
    def tosz(x):
        """T_osz (RR-6829 Sec. 0.2; transform_vars_oscillate.c): sign(x) exp(xh + 0.049 (sin(c1 xh) + sin(c2 xh))),
        xh = log|x|, (c1, c2) = (10, 7.9) for x > 0, (5.5, 3.1) for x < 0; written |x| exp(0.049 (...)),
        with COCO's 10 log|x| as the sines' base argument."""
        t = 10.0 * log(abs(x))
        positive = x > 0.0
        s = sin(where(positive, 1.0, 0.55) * t) + sin(where(positive, 0.79, 0.31) * t)
        return x * exp(0.049 * s)

    @jit
    def tosz_fast(x):
        return (abs(x) >= TOSZ_RANGE[0]) & (abs(x) <= TOSZ_RANGE[1])

    @jit
    def tasy(x, c):
        """T_asy (transform_vars_asymmetric.c): x^(1 + c sqrt(x)) = x exp(c sqrt(x) log x) for x > 0, x elsewhere."""
        return where(x > 0.0, x * exp(c * sqrt(x) * log(x)), x)

    @jit
    def tasy_fast(x):
        return (x <= 0.0) | ((x >= TASY_RANGE[0]) & (x <= TASY_RANGE[1]))

    @jit
    def power(x, e):
        """x^e as exp(e log x), for x > 0 and |e| <= 6."""
        return exp(e * log(x))

    @jit
    def power_fast(x):
        return (x >= POWER_RANGE[0]) & (x <= POWER_RANGE[1])

    @jit
    def trig_fast(x):
        return abs(x) < TRIG_RANGE

    @jit
    def round_step(x):
        """f7's rounding (f_step_ellipsoid.c): to an integer where |x| > 0.5, to 0.1 elsewhere, round = floor(. + 0.5)."""
        return where(abs(x) > 0.5, floor(x + 0.5), floor(10.0 * x + 0.5) / 10.0)

    @jit
    def weierstrass_term(u, k):
        """a_k cos(u b_k), u = 2 pi (z + 0.5) (f_weierstrass.c's argument, ``2 pi (x + 0.5) b_k``)."""
        return cos(u * WEIERSTRASS_B[k]) * WEIERSTRASS_A[k]

    @jit
    def weierstrass_fast(z):
        return abs(TWO_PI * (z + 0.5) * WEIERSTRASS_B[11]) < TRIG_RANGE

    return SimpleNamespace(tosz=tosz, tosz_fast=tosz_fast, tasy=tasy, tasy_fast=tasy_fast, power=power,
                           power_fast=power_fast, trig_fast=trig_fast, round_step=round_step,
                           weierstrass_term=weierstrass_term, weierstrass_fast=weierstrass_fast)


NUMPY_MATH = _math(NUMPY_OPS)
NUMBA_MATH = _math(NUMBA_OPS)
NUMPY_COMPOSITES = _composites(NUMPY_OPS, NUMPY_MATH)
NUMBA_COMPOSITES = _composites(NUMBA_OPS, NUMBA_MATH)

_nb = NUMBA_COMPOSITES
_nb_sin, _nb_cos, _nb_trig_fast = NUMBA_MATH.sin, NUMBA_MATH.cos, _nb.trig_fast
_nb_tosz, _nb_tosz_fast, _nb_tasy, _nb_tasy_fast = _nb.tosz, _nb.tosz_fast, _nb.tasy, _nb.tasy_fast
_nb_power, _nb_power_fast, _nb_round_step = _nb.power, _nb.power_fast, _nb.round_step
_nb_weierstrass_term, _nb_weierstrass_fast = _nb.weierstrass_term, _nb.weierstrass_fast


# ---------------------------------------------------------------------------------------------
# libm, where the fast paths do not hold (the same NumPy code on both paths)
# ---------------------------------------------------------------------------------------------


def _tosz_libm(x):
    """T_osz as transform_vars_oscillate.c computes it, with libm."""
    with np.errstate(all="ignore"):
        t = np.log(np.abs(x)) / 0.1
        positive = x > 0.0
        s = np.sin(np.where(positive, 1.0, 0.55) * t) + np.sin(np.where(positive, 0.79, 0.31) * t)
        y = np.power(np.exp(t + 0.49 * s), 0.1)
    return np.where(positive, y, np.where(x < 0.0, -y, np.where(np.isnan(x), x, 0.0)))


def _tasy_libm(x, c):
    """T_asy as transform_vars_asymmetric.c computes it with libm."""
    return np.where(x > 0.0, np.power(x, 1.0 + c * np.sqrt(x)), x)


def _weierstrass_libm(z):
    u = TWO_PI * (z + 0.5)
    s = np.zeros_like(z)
    for a, b in zip(WEIERSTRASS_A, WEIERSTRASS_B):
        s = s + np.cos(u * b) * a
    return s


def _patch(out, fast, slow, *args):
    """``out`` with its entries where ``fast(args[0])`` is False replaced by ``slow(*args)`` there."""
    with np.errstate(all="ignore"):
        bad = ~fast(args[0])
        if bad.any():
            out[bad] = slow(*(np.broadcast_to(a, out.shape)[bad] for a in args))
    return out


# ---------------------------------------------------------------------------------------------
# Compiled loops (the numba path); a loop with a fast range returns how many entries lie outside it
# ---------------------------------------------------------------------------------------------


@_jit
def _loop_sin(x, out):
    bad = 0
    for i in range(x.size):
        out[i] = _nb_sin(x[i])
        bad += 0 if _nb_trig_fast(x[i]) else 1
    return bad


@_jit
def _loop_cos(x, out):
    bad = 0
    for i in range(x.size):
        out[i] = _nb_cos(x[i])
        bad += 0 if _nb_trig_fast(x[i]) else 1
    return bad


@_jit
def _loop_tosz(x, out):
    bad = 0
    for i in range(x.size):
        out[i] = _nb_tosz(x[i])
        bad += 0 if _nb_tosz_fast(x[i]) else 1
    return bad


@_jit
def _loop_round_step(x, out):
    for i in range(x.size):
        out[i] = _nb_round_step(x[i])


@_jit
def _loop_tasy(x, c, out):
    """x (M, D), c (D,)."""
    bad = 0
    for row in range(x.shape[0]):
        for i in range(x.shape[1]):
            out[row, i] = _nb_tasy(x[row, i], c[i])
            bad += 0 if _nb_tasy_fast(x[row, i]) else 1
    return bad


@_jit
def _loop_power(x, e, out):
    """x (M, D), e (D,)."""
    bad = 0
    for row in range(x.shape[0]):
        for i in range(x.shape[1]):
            out[row, i] = _nb_power(x[row, i], e[i])
            bad += 0 if _nb_power_fast(x[row, i]) else 1
    return bad


@_jit
def _loop_weierstrass(z, out):
    """sum_k a_k cos(2 pi (z + 0.5) b_k) in order k = 0..11 (f_weierstrass.c), the loop over entries innermost."""
    bad = 0
    u = np.empty(z.size)
    for i in range(z.size):
        u[i] = TWO_PI * (z[i] + 0.5)
        out[i] = 0.0
        bad += 0 if _nb_weierstrass_fast(z[i]) else 1
    for k in range(12):
        for i in range(z.size):
            out[i] += _nb_weierstrass_term(u[i], k)
    return bad


@_jit
def _loop_katsuura(z, out):
    """sum_{j=1}^{32} |2^j z - round(2^j z)| / 2^j in order j = 1..32 (f_katsuura.c; round = floor(. + 0.5);
    / 2^j as the exact * 2^-j), the loop over entries innermost."""
    out[:] = 0.0
    two_j, inverse = 1.0, 1.0
    for _ in range(32):
        two_j *= 2.0
        inverse *= 0.5
        for i in range(z.size):
            y = two_j * z[i]
            out[i] += abs(y - np.floor(y + 0.5)) * inverse


@_jit
def _loop_tosz_libm(x, out):
    """T_osz exactly as transform_vars_oscillate.c computes it, with libm."""
    for i in range(x.size):
        v = x[i]
        t = math.log(abs(v)) / 0.1
        if v > 0.0:
            out[i] = math.pow(math.exp(t + 0.49 * (math.sin(t) + math.sin(0.79 * t))), 0.1)
        elif v < 0.0:
            out[i] = -math.pow(math.exp(t + 0.49 * (math.sin(0.55 * t) + math.sin(0.31 * t))), 0.1)
        else:
            out[i] = v if math.isnan(v) else 0.0  # 0 (C's T_osz(0)), NaN kept


@_jit
def _loop_penalty(x, out):
    """sum_i max(0, |x_i| - 5)^2 per row of x (M, D), in order i = 0, 1, ... (transform_obj_penalize.c)."""
    for row in range(x.shape[0]):
        s = 0.0
        for i in range(x.shape[1]):
            e = max(abs(x[row, i]) - 5.0, 0.0)
            s += e * e
        out[row] = s


@_jit
def _loop_sector(z, xopt, out):
    """sum_i (s_i z_i) z_i, s_i = 100^2 where x_opt,i z_i > 0 and 1 elsewhere, per point of z (R, P, D), in order
    (f_attractive_sector.c)."""
    for r in range(z.shape[0]):
        for p in range(z.shape[1]):
            s = 0.0
            for i in range(z.shape[2]):
                v = z[r, p, i]
                s += (100.0 * 100.0 * v if xopt[r, i] * v > 0.0 else v) * v
            out[r, p] = s


@_jit
def _loop_weighted_squares(z, w, out):
    """sum_i (w_i z_i) z_i per row of z (M, D), in order i = 0, 1, ... (f_ellipsoid.c, f_discus.c, ...)."""
    for row in range(z.shape[0]):
        s = 0.0
        for i in range(z.shape[1]):
            s += w[i] * z[row, i] * z[row, i]
        out[row] = s


@_jit
def _loop_rosenbrock(z, out):
    """100 sum_i (z_i^2 - z_{i+1})^2 + sum_i (z_i - 1)^2 per row, both sums in order (f_rosenbrock.c)."""
    for row in range(z.shape[0]):
        s1, s2 = 0.0, 0.0
        for i in range(z.shape[1] - 1):
            a = z[row, i] * z[row, i] - z[row, i + 1]
            s1 += a * a
            b = z[row, i] - 1.0
            s2 += b * b
        out[row] = 100.0 * s1 + s2


@_jit
def _loop_rotate(mt, x, shift, offset, out):
    """out[r, p, i] = offset[r, i] + sum_j M[r, i, j] (x[r, p, j] - shift[r, j]), added in order j = 0, 1, ...

    ``mt`` is M transposed, (R, D_in, D_out), so the innermost loop runs along a contiguous row; four
    points at a time share each row of M (a point's sums do not depend on the points beside it).
    """
    n_out = out.shape[2]
    for r in range(x.shape[0]):
        p = 0
        while p < x.shape[1]:
            if p + 3 < x.shape[1]:
                for i in range(n_out):
                    o = offset[r, i]
                    out[r, p, i] = o
                    out[r, p + 1, i] = o
                    out[r, p + 2, i] = o
                    out[r, p + 3, i] = o
                for j in range(x.shape[2]):
                    s = shift[r, j]
                    x0, x1, x2, x3 = x[r, p, j] - s, x[r, p + 1, j] - s, x[r, p + 2, j] - s, x[r, p + 3, j] - s
                    for i in range(n_out):
                        m = mt[r, j, i]
                        out[r, p, i] += m * x0
                        out[r, p + 1, i] += m * x1
                        out[r, p + 2, i] += m * x2
                        out[r, p + 3, i] += m * x3
                p += 4
            else:
                for i in range(n_out):
                    out[r, p, i] = offset[r, i]
                for j in range(x.shape[2]):
                    xj = x[r, p, j] - shift[r, j]
                    for i in range(n_out):
                        out[r, p, i] += mt[r, j, i] * xj
                p += 1


@_jit
def _loop_gallagher(t, centres, scales, log_heights, heights, fac, out):
    """max_k h_k exp(fac d_k), d_k = sum_j s_jk (t_j - y_jk)^2 added in order j = 0, 1, ..., per point (R, P).

    ``centres`` and ``scales`` are (R, D, K). The peak is chosen by log h_k + fac d_k (the first
    largest), and only its exp is taken (libm's).
    """
    peaks = centres.shape[2]
    d = np.empty(peaks)
    for r in range(t.shape[0]):
        for p in range(t.shape[1]):
            d[:] = 0.0
            for j in range(t.shape[2]):
                tj = t[r, p, j]
                for k in range(peaks):
                    diff = tj - centres[r, j, k]
                    d[k] += scales[r, j, k] * diff * diff
            best = 0
            best_log = log_heights[r, 0] + fac * d[0]
            for k in range(1, peaks):
                v = log_heights[r, k] + fac * d[k]
                if v > best_log:
                    best, best_log = k, v
            out[r, p] = heights[r, best] * math.exp(fac * d[best])


def _fresh(x):
    return np.ascontiguousarray(x, dtype=np.float64)


def _rowwise(x, c):
    """x as a fresh array and c, one value per entry of its last axis."""
    x = _fresh(x)
    if c.shape != x.shape[-1:] or c.dtype != np.float64 or not c.flags.c_contiguous:
        raise ValueError(f"expected a contiguous float64 vector of shape {x.shape[-1:]}, got {c.dtype} {c.shape}")
    return x, c


def _compiled_map(loop, fast, slow):
    def run(x):
        out = np.empty_like(x)
        if loop(x.reshape(-1), out.reshape(-1)):
            _patch(out, fast, slow, x)
        return out
    return run


def _compiled_rowwise(loop, fast, slow):
    def run(x, c):
        out = np.empty_like(x)
        if loop(x.reshape(-1, x.shape[-1]), c, out.reshape(-1, x.shape[-1])):
            _patch(out, fast, slow, x, c)
        return out
    return run


def _compiled_exact_map(loop):
    """An elementwise loop without a fallback (exact arithmetic only)."""
    def run(x):
        out = np.empty_like(x)
        loop(x.reshape(-1), out.reshape(-1))
        return out
    return run


def _compiled_rotate(mt, x, shift, offset):
    out = np.empty(x.shape[:2] + mt.shape[-1:])
    _loop_rotate(mt, x, shift, offset, out)
    return out


def _compiled_sector(z, xopt):
    out = np.empty(z.shape[:2])
    _loop_sector(z, xopt, out)
    return out


def _compiled_reduction(loop):
    def run(x, *args):
        out = np.empty(x.shape[:-1])
        loop(x.reshape(-1, x.shape[-1]), *args, out.reshape(-1))
        return out
    return run


def _compiled_gallagher(t, centres, scales, log_heights, heights, fac):
    out = np.empty(t.shape[:2])
    _loop_gallagher(t, centres, scales, log_heights, heights, float(fac), out)
    return out


# ---------------------------------------------------------------------------------------------
# The same in NumPy (the reference path)
# ---------------------------------------------------------------------------------------------


def _array_map(fn, fast, slow):
    def run(*args):
        with np.errstate(all="ignore"):
            return _patch(np.asarray(fn(*args), dtype=np.float64), fast, slow, *args)
    return run


def _array_weierstrass(z):
    u = TWO_PI * (z + 0.5)
    s = np.zeros_like(z)
    for k in range(12):
        s = s + NUMPY_COMPOSITES.weierstrass_term(u, k)
    return s


def _array_katsuura(z):
    s, two_j, inverse = np.zeros_like(z), 1.0, 1.0
    for _ in range(32):
        two_j *= 2.0
        inverse *= 0.5
        y = two_j * z
        s = s + np.abs(y - np.floor(y + 0.5)) * inverse
    return s


def _array_rotate(mt, x, shift, offset):
    out = offset[:, None, :]
    for j in range(x.shape[2]):
        out = out + mt[:, None, j, :] * (x[:, :, j, None] - shift[:, None, j, None])
    return out


def _array_penalty(x):
    s = np.zeros(x.shape[:-1])
    for i in range(x.shape[-1]):
        e = np.maximum(np.abs(x[..., i]) - 5.0, 0.0)
        s = s + e * e
    return s


def _array_sector(z, xopt):
    s = np.zeros(z.shape[:2])
    for i in range(z.shape[2]):
        v = z[:, :, i]
        s = s + np.where(xopt[:, None, i] * v > 0.0, 100.0 * 100.0 * v, v) * v
    return s


def _array_weighted_squares(z, w):
    s = np.zeros(z.shape[:-1])
    for i in range(z.shape[-1]):
        s = s + w[i] * z[..., i] * z[..., i]
    return s


def _array_rosenbrock(z):
    s1, s2 = np.zeros(z.shape[:-1]), np.zeros(z.shape[:-1])
    for i in range(z.shape[-1] - 1):
        a = z[..., i] * z[..., i] - z[..., i + 1]
        s1 = s1 + a * a
        b = z[..., i] - 1.0
        s2 = s2 + b * b
    return 100.0 * s1 + s2


def _array_gallagher(t, centres, scales, log_heights, heights, fac):
    d = np.zeros(t.shape[:2] + centres.shape[-1:])
    for j in range(t.shape[2]):
        diff = t[:, :, j, None] - centres[:, None, j, :]
        d = d + scales[:, None, j, :] * diff * diff
    best = np.argmax(log_heights[:, None, :] + fac * d, axis=-1)[..., None]
    h = np.take_along_axis(np.broadcast_to(heights[:, None, :], d.shape), best, axis=-1)[..., 0]
    return h * np.exp(fac * np.take_along_axis(d, best, axis=-1)[..., 0])


# ---------------------------------------------------------------------------------------------
# The two paths: the same functions, the same bits
# ---------------------------------------------------------------------------------------------


def _path(name, sin, cos, tosz, tosz_libm, tasy, power, round_step, penalty, sector, weighted_squares, rosenbrock,
          weierstrass, katsuura, rotate, gallagher):
    """A path's kernels behind one interface: float64 arrays in, fresh arrays out."""

    def sin_(x):
        """sin elementwise."""
        return sin(_fresh(x))

    def cos_(x):
        """cos elementwise."""
        return cos(_fresh(x))

    def tosz_(x):
        """T_osz elementwise (RR-6829 Sec. 0.2)."""
        return tosz(_fresh(x))

    def tosz_libm_(x):
        """T_osz elementwise with COCO's own libm arithmetic (for f16, see functions.weierstrass)."""
        return tosz_libm(_fresh(x))

    def tasy_(x, c):
        """T_asy elementwise, c (D,) = beta (i-1)/(D-1) <= 1/2 along the last axis (RR-6829 Sec. 0.2)."""
        return tasy(*_rowwise(x, c))

    def power_(x, e):
        """x^e for x >= 0, e (D,) along the last axis, |e| <= 6."""
        return power(*_rowwise(x, e))

    def round_step_(x):
        """f7's rounding elementwise (f_step_ellipsoid.c)."""
        return round_step(_fresh(x))

    def penalty_(x):
        """f_pen(x) = sum_i max(0, |x_i| - 5)^2 over the last axis, in order (RR-6829 Sec. 0.2)."""
        return penalty(_fresh(x))

    def sector_(z, xopt):
        """f6's sum over the last axis of z (R, P, D), x_opt (R, D) (f_attractive_sector.c)."""
        return sector(_fresh(z), xopt)

    def weighted_squares_(z, w):
        """sum_i w_i z_i^2 over the last axis, w (D,), in order (COCO's ``w * z * z``)."""
        return weighted_squares(*_rowwise(z, w))

    def rosenbrock_(z):
        """Rosenbrock's sum over the last axis, in order (f_rosenbrock.c)."""
        return rosenbrock(_fresh(z))

    def weierstrass_(z):
        """Weierstrass's inner sum, sum_k 0.5^k cos(2 pi 3^k (z + 1/2)) elementwise (f_weierstrass.c)."""
        return weierstrass(_fresh(z))

    def katsuura_(z):
        """Katsuura's inner sum, sum_j |2^j z - round(2^j z)| / 2^j elementwise (f_katsuura.c)."""
        return katsuura(_fresh(z))

    def rotate_(mt, x, shift, offset):
        """offset + M (x - shift) for x (R, P, D), ``mt`` = M transposed (R, D, D_out), shift (R, D) and offset
        (R, D_out), summed in COCO's order (transform_vars_affine.c)."""
        return rotate(mt, _fresh(x), shift, offset)

    def gallagher_(t, centres, scales, log_heights, heights, fac):
        """The highest Gallagher peak at each rotated point t (R, P, D) (f_gallagher.c)."""
        return gallagher(_fresh(t), centres, scales, log_heights, heights, fac)

    return SimpleNamespace(name=name, sin=sin_, cos=cos_, tosz=tosz_, tosz_libm=tosz_libm_, tasy=tasy_, power=power_,
                           round_step=round_step_, penalty=penalty_, sector=sector_,
                           weighted_squares=weighted_squares_, rosenbrock=rosenbrock_,
                           weierstrass=weierstrass_, katsuura=katsuura_, rotate=rotate_, gallagher=gallagher_)


_np = NUMPY_COMPOSITES
NUMBA = _path(
    "numba",
    sin=_compiled_map(_loop_sin, _np.trig_fast, np.sin),
    cos=_compiled_map(_loop_cos, _np.trig_fast, np.cos),
    tosz=_compiled_map(_loop_tosz, _np.tosz_fast, _tosz_libm),
    tosz_libm=_compiled_exact_map(_loop_tosz_libm),
    tasy=_compiled_rowwise(_loop_tasy, _np.tasy_fast, _tasy_libm),
    power=_compiled_rowwise(_loop_power, _np.power_fast, np.power),
    round_step=_compiled_exact_map(_loop_round_step),
    penalty=_compiled_reduction(_loop_penalty),
    sector=_compiled_sector,
    weighted_squares=_compiled_reduction(_loop_weighted_squares),
    rosenbrock=_compiled_reduction(_loop_rosenbrock),
    weierstrass=_compiled_map(_loop_weierstrass, _np.weierstrass_fast, _weierstrass_libm),
    katsuura=_compiled_exact_map(_loop_katsuura),
    rotate=_compiled_rotate,
    gallagher=_compiled_gallagher,
)
NUMPY = _path(
    "numpy",
    sin=_array_map(NUMPY_MATH.sin, _np.trig_fast, np.sin),
    cos=_array_map(NUMPY_MATH.cos, _np.trig_fast, np.cos),
    tosz=_array_map(_np.tosz, _np.tosz_fast, _tosz_libm),
    tosz_libm=_tosz_libm,
    tasy=_array_map(_np.tasy, _np.tasy_fast, _tasy_libm),
    power=_array_map(_np.power, _np.power_fast, np.power),
    round_step=_np.round_step,
    penalty=_array_penalty,
    sector=_array_sector,
    weighted_squares=_array_weighted_squares,
    rosenbrock=_array_rosenbrock,
    weierstrass=_array_map(_array_weierstrass, _np.weierstrass_fast, _weierstrass_libm),
    katsuura=_array_katsuura,
    rotate=_array_rotate,
    gallagher=_array_gallagher,
)

_active = [NUMBA]


def active() -> SimpleNamespace:
    """The kernels the BBOB functions evaluate with: :data:`NUMBA` unless inside :func:`using`."""
    return _active[-1]


@contextlib.contextmanager
def using(path: SimpleNamespace):
    """Evaluate with ``path`` (:data:`NUMPY` or :data:`NUMBA`) inside the block."""
    _active.append(path)
    try:
        yield path
    finally:
        _active.pop()
