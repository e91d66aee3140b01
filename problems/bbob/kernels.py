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
- **Whole functions in one call.** On the numba path most functions run as one compiled kernel
  (:data:`WHOLE`): a block of one run's points at a time through the same steps as the function's
  core, in scratch that stays in cache, every sum in the core's order (``ndarray.sum``'s pairwise
  order where the core sums with NumPy). The cores are their twins, and compute the points a kernel
  leaves to them (outside its fast ranges). Long chains of dependent operations run slower in one
  loop than split into passes, so T_osz, T_asy and the powers are passes over a block; T_asy works
  on its positive entries only, gathered.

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

from problems.numpy_order import NUMPY_SUM_MAX, numpy_sum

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
    def tosz_arguments(x):
        """T_osz's two sine arguments, (1, 0.79) t for x > 0 and (0.55, 0.31) t elsewhere, t = 10 log|x|."""
        t = 10.0 * log(abs(x))
        positive = x > 0.0
        return where(positive, 1.0, 0.55) * t, where(positive, 0.79, 0.31) * t

    @jit
    def tosz_finish(x, s):
        """T_osz from the sum s of its two sines."""
        return x * exp(0.049 * s)

    @jit
    def tosz(x):
        """T_osz (RR-6829 Sec. 0.2; transform_vars_oscillate.c): sign(x) exp(xh + 0.049 (sin(c1 xh) + sin(c2 xh))),
        xh = log|x|, (c1, c2) = (10, 7.9) for x > 0, (5.5, 3.1) for x < 0; written |x| exp(0.049 (...)),
        with COCO's 10 log|x| as the sines' base argument."""
        a, b = tosz_arguments(x)
        return tosz_finish(x, sin(a) + sin(b))

    @jit
    def tosz_fast(x):
        return (abs(x) >= TOSZ_RANGE[0]) & (abs(x) <= TOSZ_RANGE[1])

    @jit
    def tasy_power(x, c, log_x):
        """x^(1 + c sqrt(x)) = x exp(c sqrt(x) log x), from log x."""
        return x * exp(c * sqrt(x) * log_x)

    @jit
    def tasy(x, c):
        """T_asy (transform_vars_asymmetric.c): x^(1 + c sqrt(x)) for x > 0, x elsewhere."""
        return where(x > 0.0, tasy_power(x, c, log(x)), x)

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

    return SimpleNamespace(tosz=tosz, tosz_arguments=tosz_arguments, tosz_finish=tosz_finish, tosz_fast=tosz_fast,
                           tasy=tasy, tasy_power=tasy_power, tasy_fast=tasy_fast, power=power, power_fast=power_fast,
                           trig_fast=trig_fast, round_step=round_step, weierstrass_term=weierstrass_term,
                           weierstrass_fast=weierstrass_fast)


NUMPY_MATH = _math(NUMPY_OPS)
NUMBA_MATH = _math(NUMBA_OPS)
NUMPY_COMPOSITES = _composites(NUMPY_OPS, NUMPY_MATH)
NUMBA_COMPOSITES = _composites(NUMBA_OPS, NUMBA_MATH)

_nb = NUMBA_COMPOSITES
_nb_sin, _nb_cos, _nb_trig_fast = NUMBA_MATH.sin, NUMBA_MATH.cos, _nb.trig_fast
_nb_tosz, _nb_tosz_fast, _nb_tasy, _nb_tasy_fast = _nb.tosz, _nb.tosz_fast, _nb.tasy, _nb.tasy_fast
_nb_tosz_arguments, _nb_tosz_finish, _nb_tasy_power = _nb.tosz_arguments, _nb.tosz_finish, _nb.tasy_power
_nb_exp, _nb_log = NUMBA_MATH.exp, NUMBA_MATH.log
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
# Compiled steps, inlined into the loops below and into the whole-function kernels further down,
# so that both compute the same terms in the same order. A row is
# ``a[lo : lo + n]`` of a flat array.
# ---------------------------------------------------------------------------------------------


@_inline
def _nb_tosz_libm(v):
    """T_osz exactly as transform_vars_oscillate.c computes it, with libm."""
    t = math.log(abs(v)) / 0.1
    if v > 0.0:
        return math.pow(math.exp(t + 0.49 * (math.sin(t) + math.sin(0.79 * t))), 0.1)
    if v < 0.0:
        return -math.pow(math.exp(t + 0.49 * (math.sin(0.55 * t) + math.sin(0.31 * t))), 0.1)
    return v if math.isnan(v) else 0.0  # 0 (C's T_osz(0)), NaN kept


@_jit
def _nb_tosz_block(z, n, a, b):
    """T_osz of z[:n] in place, in three passes (the sines' arguments, the sines, the rest: shorter loops, which
    vectorise better), with a and b scratch of n entries; returns how many entries lie outside the fast range."""
    bad = 0
    for i in range(n):
        v = z[i]
        bad += 0 if _nb_tosz_fast(v) else 1
        a[i], b[i] = _nb_tosz_arguments(v)
    for i in range(n):
        a[i] = _nb_sin(a[i]) + _nb_sin(b[i])
    for i in range(n):
        z[i] = _nb_tosz_finish(z[i], a[i])
    return bad


@_jit
def _nb_tasy_block(z, n, c, index, scratch):
    """T_asy of z[:n] in place, c[:n] each entry's beta (i-1)/(D-1); returns how many entries lie outside the fast
    range. Only entries x > 0 change (x^(1 + c sqrt(x))): they are gathered into contiguous scratch (``index``,
    int64, and the three rows of ``scratch``, n entries each), their logs and powers taken in passes of their own
    (contiguous and short: long chains of dependent operations in one loop run slower), then scattered back."""
    values, factors, logs = scratch[0], scratch[1], scratch[2]
    bad, m = 0, 0
    for i in range(n):  # branch-free: each entry is written at m, which moves on past the positive ones
        v = z[i]
        bad += 0 if _nb_tasy_fast(v) else 1
        index[m] = i
        values[m] = v
        factors[m] = c[i]
        m += 1 if v > 0.0 else 0
    for k in range(m):
        logs[k] = _nb_log(values[k])
    for k in range(m):
        values[k] = _nb_tasy_power(values[k], factors[k], logs[k])
    for k in range(m):
        z[index[k]] = values[k]
    return bad


@_jit
def _nb_sin_block(x, n, factor, out):
    """out[:n] = sin(factor x[:n]); returns how many arguments lie outside the fast range."""
    bad = 0
    for i in range(n):
        a = factor * x[i]
        bad += 0 if _nb_trig_fast(a) else 1
        out[i] = _nb_sin(a)
    return bad


@_jit
def _nb_cos_block(x, n, factor, out):
    """out[:n] = cos(factor x[:n]); returns how many arguments lie outside the fast range."""
    bad = 0
    for i in range(n):
        a = factor * x[i]
        bad += 0 if _nb_trig_fast(a) else 1
        out[i] = _nb_cos(a)
    return bad


@_jit
def _nb_power_block(x, e, n, out):
    """out[:n] = x^e as the composites' power, exp(e log x), for x >= 0 (out may be x), the logs in a pass of their
    own; returns how many entries of x lie outside the fast range."""
    bad = 0
    for i in range(n):
        v = x[i]
        bad += 0 if _nb_power_fast(v) else 1
        out[i] = _nb_log(v)
    for i in range(n):
        out[i] = _nb_exp(e[i] * out[i])
    return bad


@_jit
def _nb_weierstrass_block(z, n, u, out):
    """out[:n] = sum_k a_k cos(2 pi (z + 0.5) b_k) in order k = 0..11 (f_weierstrass.c), the loop over entries
    innermost, u scratch; returns how many entries lie outside the fast range."""
    bad = 0
    for i in range(n):
        u[i] = TWO_PI * (z[i] + 0.5)
        out[i] = 0.0
        bad += 0 if _nb_weierstrass_fast(z[i]) else 1
    for k in range(12):
        for i in range(n):
            out[i] += _nb_weierstrass_term(u[i], k)
    return bad


@_jit
def _nb_affine(mt, src, first, count, shift, offset, out):
    """out[p, i] = offset[i] + sum_j M[i, j] (src[first + p, j] - shift[j]) for p < count, added in order
    j = 0, 1, ... (transform_vars_shift.c, transform_vars_affine.c), for one run.

    ``mt`` is M transposed, (D_in, D_out), so the innermost loop runs along a contiguous row; four
    points at a time share each row of M (a point's sums do not depend on the points beside it), and
    each pass adds two terms, j and j + 1, to each sum (one load and store of it for two terms).
    """
    n_in, n_out = mt.shape
    p = 0
    while p < count:
        if p + 3 < count:
            for i in range(n_out):
                o = offset[i]
                out[p, i] = o
                out[p + 1, i] = o
                out[p + 2, i] = o
                out[p + 3, i] = o
            q = first + p
            j = 0
            while j + 1 < n_in:
                s, t = shift[j], shift[j + 1]
                x0, x1, x2, x3 = src[q, j] - s, src[q + 1, j] - s, src[q + 2, j] - s, src[q + 3, j] - s
                y0, y1, y2, y3 = src[q, j + 1] - t, src[q + 1, j + 1] - t, src[q + 2, j + 1] - t, src[q + 3, j + 1] - t
                for i in range(n_out):
                    m, k = mt[j, i], mt[j + 1, i]
                    out[p, i] = (out[p, i] + m * x0) + k * y0
                    out[p + 1, i] = (out[p + 1, i] + m * x1) + k * y1
                    out[p + 2, i] = (out[p + 2, i] + m * x2) + k * y2
                    out[p + 3, i] = (out[p + 3, i] + m * x3) + k * y3
                j += 2
            if j < n_in:
                s = shift[j]
                x0, x1, x2, x3 = src[q, j] - s, src[q + 1, j] - s, src[q + 2, j] - s, src[q + 3, j] - s
                for i in range(n_out):
                    m = mt[j, i]
                    out[p, i] += m * x0
                    out[p + 1, i] += m * x1
                    out[p + 2, i] += m * x2
                    out[p + 3, i] += m * x3
            p += 4
        else:
            for i in range(n_out):
                out[p, i] = offset[i]
            for j in range(n_in):
                xj = src[first + p, j] - shift[j]
                for i in range(n_out):
                    out[p, i] += mt[j, i] * xj
            p += 1


@_inline
def _nb_penalty(x, lo, n):
    """f_pen of a row: sum_i max(0, |x_i| - 5)^2, in order (transform_obj_penalize.c)."""
    s = 0.0
    for i in range(n):
        e = max(abs(x[lo + i]) - 5.0, 0.0)
        s += e * e
    return s


@_inline
def _nb_weighted_squares(z, lo, w, n):
    """sum_i (w_i z_i) z_i of a row, in order (f_ellipsoid.c, f_discus.c, ...)."""
    s = 0.0
    for i in range(n):
        s += w[i] * z[lo + i] * z[lo + i]
    return s


@_inline
def _nb_rosenbrock(z, lo, n):
    """100 sum_i (z_i^2 - z_{i+1})^2 + sum_i (z_i - 1)^2 of a row, both sums in order (f_rosenbrock.c)."""
    s1, s2 = 0.0, 0.0
    for i in range(lo, lo + n - 1):
        a = z[i] * z[i] - z[i + 1]
        s1 += a * a
        b = z[i] - 1.0
        s2 += b * b
    return 100.0 * s1 + s2


@_inline
def _nb_sector(z, lo, xopt, n):
    """sum_i (s_i z_i) z_i of a row, s_i = 100^2 where x_opt,i z_i > 0 and 1 elsewhere, in order
    (f_attractive_sector.c)."""
    s = 0.0
    for i in range(n):
        v = z[lo + i]
        s += (100.0 * 100.0 * v if xopt[i] * v > 0.0 else v) * v
    return s


@_inline
def _nb_peak(d, log_heights, heights, fac):
    """Gallagher's highest peak h_k exp(fac d_k) from the distances d_k: the peak is chosen by log h_k + fac d_k
    (the first largest), and only its exp is taken (libm's)."""
    best = 0
    best_log = log_heights[0] + fac * d[0]
    for k in range(1, d.size):
        v = log_heights[k] + fac * d[k]
        if v > best_log:
            best, best_log = k, v
    return heights[best] * math.exp(fac * d[best])


@_inline
def _nb_peaks4(d, log_heights, heights, fac, out, p):
    """:func:`_nb_peak` of four points at once, d (4, K), into out[p : p + 4] (four independent searches in one
    loop run faster than one after another)."""
    b0 = b1 = b2 = b3 = 0
    v0 = log_heights[0] + fac * d[0, 0]
    v1 = log_heights[0] + fac * d[1, 0]
    v2 = log_heights[0] + fac * d[2, 0]
    v3 = log_heights[0] + fac * d[3, 0]
    for k in range(1, d.shape[1]):
        h = log_heights[k]
        w0, w1, w2, w3 = h + fac * d[0, k], h + fac * d[1, k], h + fac * d[2, k], h + fac * d[3, k]
        if w0 > v0:
            b0, v0 = k, w0
        if w1 > v1:
            b1, v1 = k, w1
        if w2 > v2:
            b2, v2 = k, w2
        if w3 > v3:
            b3, v3 = k, w3
    out[p] = heights[b0] * math.exp(fac * d[0, b0])
    out[p + 1] = heights[b1] * math.exp(fac * d[1, b1])
    out[p + 2] = heights[b2] * math.exp(fac * d[2, b2])
    out[p + 3] = heights[b3] * math.exp(fac * d[3, b3])


@_jit
def _nb_gallagher(t, count, centres, scales, log_heights, heights, fac, d, out):
    """out[p] = the highest Gallagher peak at t[p] for p < count, one run: d_k = sum_j s_jk (t_j - y_jk)^2 added in
    order j = 0, 1, ... (``centres`` and ``scales`` (D, K); four points at a time share each row of them, ``d``
    scratch (4, K))."""
    dim, peaks = centres.shape
    p = 0
    while p < count:
        if p + 3 < count:
            d[:] = 0.0
            for j in range(dim):
                t0, t1, t2, t3 = t[p, j], t[p + 1, j], t[p + 2, j], t[p + 3, j]
                for k in range(peaks):
                    y, s = centres[j, k], scales[j, k]
                    e0, e1, e2, e3 = t0 - y, t1 - y, t2 - y, t3 - y
                    d[0, k] += s * e0 * e0
                    d[1, k] += s * e1 * e1
                    d[2, k] += s * e2 * e2
                    d[3, k] += s * e3 * e3
            _nb_peaks4(d, log_heights, heights, fac, out, p)
            p += 4
        else:
            d[0, :] = 0.0
            for j in range(dim):
                tj = t[p, j]
                for k in range(peaks):
                    diff = tj - centres[j, k]
                    d[0, k] += scales[j, k] * diff * diff
            out[p] = _nb_peak(d[0], log_heights, heights, fac)
            p += 1


# ---------------------------------------------------------------------------------------------
# Compiled loops (the numba path); a loop with a fast range returns how many entries lie outside it
# ---------------------------------------------------------------------------------------------


@_jit
def _loop_sin(x, out):
    return _nb_sin_block(x, x.size, 1.0, out)


@_jit
def _loop_cos(x, out):
    return _nb_cos_block(x, x.size, 1.0, out)


@_jit
def _loop_tosz(x, out):
    out[:] = x
    return _nb_tosz_block(out, out.size, np.empty(out.size), np.empty(out.size))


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
    return _nb_weierstrass_block(z, z.size, np.empty(z.size), out)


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
    for i in range(x.size):
        out[i] = _nb_tosz_libm(x[i])


@_jit
def _loop_penalty(x, out):
    """f_pen of each row of x (M, D)."""
    flat = x.reshape(x.size)
    for row in range(x.shape[0]):
        out[row] = _nb_penalty(flat, row * x.shape[1], x.shape[1])


@_jit
def _loop_sector(z, xopt, out):
    """f6's sum for each point of z (R, P, D), x_opt (R, D)."""
    for r in range(z.shape[0]):
        for p in range(z.shape[1]):
            out[r, p] = _nb_sector(z[r, p], 0, xopt[r], z.shape[2])


@_jit
def _loop_weighted_squares(z, w, out):
    """sum_i (w_i z_i) z_i for each row of z (M, D)."""
    flat = z.reshape(z.size)
    for row in range(z.shape[0]):
        out[row] = _nb_weighted_squares(flat, row * z.shape[1], w, z.shape[1])


@_jit
def _loop_rosenbrock(z, out):
    """Rosenbrock's sums for each row of z (M, D)."""
    flat = z.reshape(z.size)
    for row in range(z.shape[0]):
        out[row] = _nb_rosenbrock(flat, row * z.shape[1], z.shape[1])


@_jit
def _loop_rotate(mt, x, shift, offset, out):
    """out[r] = offset[r] + M[r] (x[r] - shift[r]) for each run r, ``mt`` (R, D_in, D_out) the M transposed."""
    for r in range(x.shape[0]):
        _nb_affine(mt[r], x[r], 0, x.shape[1], shift[r], offset[r], out[r])


@_jit
def _loop_gallagher(t, centres, scales, log_heights, heights, fac, out):
    """The highest Gallagher peak at each point of t (R, P, D); ``centres`` and ``scales`` are (R, D, K)."""
    d = np.empty((4, centres.shape[2]))
    for r in range(t.shape[0]):
        _nb_gallagher(t[r], t.shape[1], centres[r], scales[r], log_heights[r], heights[r], fac, d, out[r])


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
# Whole-function kernels (the numba path of most functions, :data:`WHOLE`)
#
# A kernel computes its function for a block of points at a time (one run's points, at most
# :data:`BLOCK_FLOATS` floats) with the steps above: the same IEEE operations in the same order as
# the function's core in :mod:`problems.bbob.functions`, so the same bits (``tests/test_bbob.py``
# checks each against its core on the NumPy path). Sums the cores leave to ``ndarray.sum`` are added
# as NumPy adds them (:func:`numpy_sum`), so the kernels serve D <= :data:`WHOLE_MAX_DIM`.
#
# Only the fast arithmetic is here. A kernel marks in ``outside`` (R, P) the points of each block in
# which an entry left one of its fast ranges; :func:`problems.bbob.functions.delta` recomputes them,
# and any point whose value is not finite, with the core, which hands them to libm as COCO computes
# them. A point's value does not depend on the points beside it, so neither the blocks nor the
# recomputation change a bit. Every kernel takes the points ``x`` (R, P, D) and the run constants of
# its core (leading axis R; a matrix M as ``mt`` = M transposed, (R, D, D)), and writes ``out`` and
# ``outside`` (R, P). The steps a kernel calls are compiled once and shared; arrays passed to them
# never alias (an output that may overlap an input costs LLVM its vector loop). The kernels live in
# this module because numba's cache checks only the source file of a compiled function: a kernel
# built from steps of another file could be served stale.
# ---------------------------------------------------------------------------------------------

#: Floats per block of points (at least one point): each scratch array of a block is 8 KB.
BLOCK_FLOATS = 1024
#: The largest D the whole-function kernels serve: their sums over coordinates follow ``ndarray.sum`` up to
#: this many entries.
WHOLE_MAX_DIM = NUMPY_SUM_MAX


@_inline
def _block(x):
    """(points per block, dim) for x (R, P, D)."""
    dim = x.shape[2]
    return max(1, min(x.shape[1], BLOCK_FLOATS // dim)), dim


@_inline
def _tile(c, count):
    """c (D,) repeated for ``count`` points: the per-coordinate constant of each entry of a flat block."""
    dim = c.size
    tiled = np.empty(count * dim)
    for p in range(count):
        for i in range(dim):
            tiled[p * dim + i] = c[i]
    return tiled


@_inline
def _shift(x, r, first, count, shift, z):
    """z[p] = x[r, first + p] - x_opt (transform_vars_shift.c)."""
    for p in range(count):
        for i in range(x.shape[2]):
            z[p, i] = x[r, first + p, i] - shift[r, i]


@_inline
def _maximum(a, b):
    """np.maximum of two floats, NaN if either is (Python's max, as numba compiles it, drops a NaN second)."""
    return a if a >= b or math.isnan(a) else b


@_inline
def _minimum(a, b):
    """np.minimum of two floats, NaN if either is."""
    return a if a <= b or math.isnan(a) else b


@_inline
def _mark(outside, r, first, count, entries_outside):
    """The block's points are recomputed if any of its entries left a fast range."""
    for p in range(first, first + count):
        outside[r, p] = entries_outside > 0


@_inline
def _penalty(row):
    """f_pen of a point (:func:`_nb_penalty`). Inside the box every term is +0, so f_pen is 0 without its sum (whose
    dependent additions cost more than the test)."""
    beyond = False
    for i in range(row.size):
        beyond |= abs(row[i]) > 5.0
    return _nb_penalty(row, 0, row.size) if beyond else 0.0


@_jit
def _add_penalty(x, r, first, count, weight, out):
    """out[r, first + p] += weight f_pen(x[r, first + p]) (transform_obj_penalize.c)."""
    for p in range(first, first + count):
        out[r, p] += weight * _penalty(x[r, p])


@_jit
def _rastrigin_block(z, count, dim, cosines, squares, out, r, first):
    """10 (D - sum_i cos(2 pi z_i)) + sum_i z_i^2 for each point of the flat block z (f_rastrigin.c, the sums as
    ``ndarray.sum``); returns how many cosine arguments left the fast range."""
    outside = _nb_cos_block(z, count * dim, TWO_PI, cosines)
    for e in range(count * dim):
        squares[e] = z[e] * z[e]
    for p in range(count):
        out[r, first + p] = 10.0 * (dim - numpy_sum(cosines, p * dim, dim)) + numpy_sum(squares, p * dim, dim)
    return outside


# ---------------------------------------------------------------------------------------------
# Whole-function kernels, in the order of the functions
# ---------------------------------------------------------------------------------------------


@_jit
def _whole_ellipsoidal(x, mt, shift, w, out, outside):
    """f2, f10, f11: sum_i w_i z_i^2, z = T_osz(R (x - x_opt)), or T_osz(x - x_opt) where ``mt`` is (R, 0, 0)
    (f_ellipsoid.c, f_discus.c)."""
    count, dim = _block(x)
    y, a, b = np.empty((count, dim)), np.empty(count * dim), np.empty(count * dim)
    flat = y.reshape(count * dim)
    for r in range(x.shape[0]):
        for first in range(0, x.shape[1], count):
            n = min(count, x.shape[1] - first)
            if mt.shape[1]:
                _nb_affine(mt[r], x[r], first, n, shift[r], np.zeros(dim), y)
            else:
                _shift(x, r, first, n, shift, y)
            bad = _nb_tosz_block(flat, n * dim, a, b)
            for p in range(n):
                out[r, first + p] = _nb_weighted_squares(flat, p * dim, w, dim)
            _mark(outside, r, first, n, bad)


@_jit
def _whole_rastrigin_separable(x, shift, c, scale, out, outside):
    """f3: Rastrigin of z = Lambda^10 T_asy^0.2(T_osz(x - x_opt)), ``c`` T_asy's beta (i-1)/(D-1), ``scale`` the
    diagonal of Lambda^10 (f_rastrigin.c)."""
    count, dim = _block(x)
    y, a, b = np.empty((count, dim)), np.empty(count * dim), np.empty(count * dim)
    flat = y.reshape(count * dim)
    c, scale = _tile(c, count), _tile(scale, count)
    index, scratch = np.empty(count * dim, np.int64), np.empty((3, count * dim))
    for r in range(x.shape[0]):
        for first in range(0, x.shape[1], count):
            n = min(count, x.shape[1] - first)
            _shift(x, r, first, n, shift, y)
            bad = _nb_tosz_block(flat, n * dim, a, b) + _nb_tasy_block(flat, n * dim, c, index, scratch)
            for e in range(n * dim):
                flat[e] = scale[e] * flat[e]
            bad += _rastrigin_block(flat, n, dim, a, b, out, r, first)
            _mark(outside, r, first, n, bad)


@_jit
def _whole_bueche_rastrigin(x, shift, factor, boosted, out, outside):
    """f4: Rastrigin of z = s T_osz(x - x_opt) + 100 f_pen(x), s_i = ``boosted`` (10 ``factor``) on the odd
    coordinates (1-based) where T_osz is positive, ``factor`` 10^((i-1)/(2(D-1))) elsewhere (f_bueche_rastrigin.c)."""
    count, dim = _block(x)
    y, a, b = np.empty((count, dim)), np.empty(count * dim), np.empty(count * dim)
    flat = y.reshape(count * dim)
    factor, boosted = _tile(factor, count), _tile(boosted, count)
    for r in range(x.shape[0]):
        for first in range(0, x.shape[1], count):
            n = min(count, x.shape[1] - first)
            _shift(x, r, first, n, shift, y)
            bad = _nb_tosz_block(flat, n * dim, a, b)
            for e in range(n * dim):
                v, up, down = flat[e], boosted[e], factor[e]  # both loaded, so that the choice is a select
                flat[e] = (up if v > 0.0 else down) * v
            bad += _rastrigin_block(flat, n, dim, a, b, out, r, first)
            _add_penalty(x, r, first, n, 100.0, out)
            _mark(outside, r, first, n, bad)


@_jit
def _whole_linear_slope(x, best, slopes, out, outside):
    """f5: sum_i 5 |s_i| - s_i x_i where x_i x_opt,i < 5^2, 0 elsewhere, ``slopes`` s (R, D), ``best`` x_opt
    (f_linear_slope.c; the sum as ``ndarray.sum``)."""
    dim = x.shape[2]
    terms = np.empty(dim)
    for r in range(x.shape[0]):
        for p in range(x.shape[1]):
            for i in range(dim):
                s, v = slopes[r, i], x[r, p, i]
                terms[i] = 5.0 * abs(s) - s * v if v * best[r, i] < 25.0 else 0.0
            out[r, p] = numpy_sum(terms, 0, dim)
            outside[r, p] = False


@_jit
def _whole_attractive_sector(x, mt, shift, out, outside):
    """f6 up to its final power: T_osz(sum_i (s_i z_i)^2), s_i = 100 where z_i x_opt,i > 0, z = Q Lambda^10 R
    (x - x_opt) (f_attractive_sector.c, transform_obj_oscillate.c); T_osz in one pass over all points."""
    count, dim = _block(x)
    z = np.empty((count, dim))
    flat = z.reshape(count * dim)
    for r in range(x.shape[0]):
        for first in range(0, x.shape[1], count):
            n = min(count, x.shape[1] - first)
            _nb_affine(mt[r], x[r], first, n, shift[r], np.zeros(dim), z)
            for p in range(n):
                s = _nb_sector(flat, p * dim, shift[r], dim)
                outside[r, first + p] = not _nb_tosz_fast(s)
                out[r, first + p] = s
    _nb_tosz_block(out.reshape(out.size), out.size, np.empty(out.size), np.empty(out.size))


@_jit
def _whole_step_ellipsoid(x, at, shift, qt, w, out, outside):
    """f7: 0.1 max(|z_hat_1| / 1e4, sum_i w_i z_i^2) + f_pen(x), z = Q round(z_hat), z_hat = Lambda^10 R (x - x_opt)
    (``at`` = (Lambda^10 R) transposed; f_step_ellipsoid.c)."""
    count, dim = _block(x)
    zhat, rounded, z = np.empty((count, dim)), np.empty((count, dim)), np.empty((count, dim))
    flat, zero = z.reshape(count * dim), np.zeros(dim)
    for r in range(x.shape[0]):
        for first in range(0, x.shape[1], count):
            n = min(count, x.shape[1] - first)
            _nb_affine(at[r], x[r], first, n, shift[r], zero, zhat)
            for p in range(n):
                for i in range(dim):
                    rounded[p, i] = _nb_round_step(zhat[p, i])
            _nb_affine(qt[r], rounded, 0, n, zero, zero, z)
            for p in range(n):
                squares = _nb_weighted_squares(flat, p * dim, w, dim)
                out[r, first + p] = 0.1 * _maximum(abs(zhat[p, 0]) * 1.0e-4, squares)
            _add_penalty(x, r, first, n, 1.0, out)
            _mark(outside, r, first, n, 0)


@_jit
def _whole_rosenbrock_rotated(x, mt, out, outside):
    """f9: Rosenbrock of z = max(1, sqrt(D)/8) R x + 1/2, ``mt`` the scaled R transposed, the 1/2 starting each sum
    (f_rosenbrock.c)."""
    count, dim = _block(x)
    z = np.empty((count, dim))
    flat, zero, half = z.reshape(count * dim), np.zeros(dim), np.full(dim, 0.5)
    for r in range(x.shape[0]):
        for first in range(0, x.shape[1], count):
            n = min(count, x.shape[1] - first)
            _nb_affine(mt[r], x[r], first, n, zero, half, z)
            for p in range(n):
                out[r, first + p] = _nb_rosenbrock(flat, p * dim, dim)
            _mark(outside, r, first, n, 0)


@_jit
def _whole_bent_cigar(x, rt, shift, c, w, out, outside):
    """f12: sum_i w_i z_i^2, z = R T_asy^0.5(R (x - x_opt)), ``c`` T_asy's beta (i-1)/(D-1) (f_bent_cigar.c)."""
    count, dim = _block(x)
    y, z = np.empty((count, dim)), np.empty((count, dim))
    flat, zero = z.reshape(count * dim), np.zeros(dim)
    c, index, scratch = _tile(c, count), np.empty(count * dim, np.int64), np.empty((3, count * dim))
    for r in range(x.shape[0]):
        for first in range(0, x.shape[1], count):
            n = min(count, x.shape[1] - first)
            _nb_affine(rt[r], x[r], first, n, shift[r], zero, y)
            bad = _nb_tasy_block(y.reshape(count * dim), n * dim, c, index, scratch)
            _nb_affine(rt[r], y, 0, n, zero, zero, z)
            for p in range(n):
                out[r, first + p] = _nb_weighted_squares(flat, p * dim, w, dim)
            _mark(outside, r, first, n, bad)


@_jit
def _whole_sharp_ridge(x, mt, shift, ones, out, outside):
    """f13: z_1^2 + 100 sqrt(sum_{i>1} z_i^2), z = Q Lambda^10 R (x - x_opt), the sum as (1 z_i) z_i
    (f_sharp_ridge.c)."""
    count, dim = _block(x)
    z = np.empty((count, dim))
    flat = z.reshape(count * dim)
    for r in range(x.shape[0]):
        for first in range(0, x.shape[1], count):
            n = min(count, x.shape[1] - first)
            _nb_affine(mt[r], x[r], first, n, shift[r], np.zeros(dim), z)
            for p in range(n):
                ridge = _nb_weighted_squares(flat, p * dim + 1, ones, dim - 1)
                out[r, first + p] = 100.0 * math.sqrt(ridge) + z[p, 0] * z[p, 0]
            _mark(outside, r, first, n, 0)


@_jit
def _whole_different_powers(x, rt, shift, e, out, outside):
    """f14: sqrt(sum_i |z_i|^e_i), e_i = 2 + 4 (i-1)/(D-1), z = R (x - x_opt), the powers exp(e log|z|), the sum
    as ``ndarray.sum`` (f_different_powers.c)."""
    count, dim = _block(x)
    z, powers = np.empty((count, dim)), np.empty(count * dim)
    flat = z.reshape(count * dim)
    e = _tile(e, count)
    for r in range(x.shape[0]):
        for first in range(0, x.shape[1], count):
            n = min(count, x.shape[1] - first)
            _nb_affine(rt[r], x[r], first, n, shift[r], np.zeros(dim), z)
            for k in range(n * dim):
                flat[k] = abs(flat[k])
            bad = _nb_power_block(flat, e, n * dim, powers)
            for p in range(n):
                out[r, first + p] = math.sqrt(numpy_sum(powers, p * dim, dim))
            _mark(outside, r, first, n, bad)


@_jit
def _whole_rastrigin_rotated(x, rt, shift, c, mt, out, outside):
    """f15: Rastrigin of z = R Lambda^10 Q T_asy^0.2(T_osz(R (x - x_opt))), ``mt`` = (R Lambda^10 Q) transposed
    (f_rastrigin.c)."""
    count, dim = _block(x)
    y, z, a, b = np.empty((count, dim)), np.empty((count, dim)), np.empty(count * dim), np.empty(count * dim)
    zero = np.zeros(dim)
    c, index, scratch = _tile(c, count), np.empty(count * dim, np.int64), np.empty((3, count * dim))
    for r in range(x.shape[0]):
        for first in range(0, x.shape[1], count):
            n = min(count, x.shape[1] - first)
            _nb_affine(rt[r], x[r], first, n, shift[r], zero, y)
            flat = y.reshape(count * dim)
            bad = _nb_tosz_block(flat, n * dim, a, b) + _nb_tasy_block(flat, n * dim, c, index, scratch)
            _nb_affine(mt[r], y, 0, n, zero, zero, z)
            bad += _rastrigin_block(z.reshape(count * dim), n, dim, a, b, out, r, first)
            _mark(outside, r, first, n, bad)


@_jit
def _whole_weierstrass(x, rt, shift, mt, f0, out, penalty, outside):
    """f16 up to its cube: 1/D sum_i sum_k 1/2^k cos(2 pi 3^k (z_i + 1/2)) - f0 in ``out`` and 10/D f_pen(x) in
    ``penalty``, z = R Lambda^(1/100) Q T_osz(R (x - x_opt)), T_osz with libm as COCO (f_weierstrass.c)."""
    count, dim = _block(x)
    y, z, u, s = np.empty((count, dim)), np.empty((count, dim)), np.empty(count * dim), np.empty(count * dim)
    zero = np.zeros(dim)
    for r in range(x.shape[0]):
        for first in range(0, x.shape[1], count):
            n = min(count, x.shape[1] - first)
            _nb_affine(rt[r], x[r], first, n, shift[r], zero, y)
            flat = y.reshape(count * dim)[: n * dim]
            _loop_tosz_libm(flat, flat)
            _nb_affine(mt[r], y, 0, n, zero, zero, z)
            bad = _nb_weierstrass_block(z.reshape(count * dim), n * dim, u, s)
            for p in range(n):
                out[r, first + p] = numpy_sum(s, p * dim, dim) / dim - f0
                penalty[r, first + p] = 10.0 / dim * _penalty(x[r, first + p])
            _mark(outside, r, first, n, bad)


@_jit
def _whole_schaffers(x, rt, shift, c, mt, out, outside):
    """f17, f18: (1/(D-1) sum_i sqrt(s_i) (1 + sin^2(50 s_i^(1/5))))^2 + 10 f_pen(x), s_i = sqrt(z_i^2 + z_{i+1}^2),
    z = Lambda Q T_asy^0.5(R (x - x_opt)), ``mt`` = (Lambda Q) transposed; s_i^(1/5) as exp(0.1 log t_i),
    t_i = s_i^2, the sum as ``ndarray.sum`` (f_schaffers.c)."""
    count, dim = _block(x)
    pairs = dim - 1
    y, z = np.empty((count, dim)), np.empty((count, dim))
    t, terms, sines = np.empty(count * pairs), np.empty(count * pairs), np.empty(count * pairs)
    tenths = np.full(count * pairs, 0.1)
    zero = np.zeros(dim)
    c, index, scratch = _tile(c, count), np.empty(count * dim, np.int64), np.empty((3, count * dim))
    for r in range(x.shape[0]):
        for first in range(0, x.shape[1], count):
            n = min(count, x.shape[1] - first)
            _nb_affine(rt[r], x[r], first, n, shift[r], zero, y)
            bad = _nb_tasy_block(y.reshape(count * dim), n * dim, c, index, scratch)
            _nb_affine(mt[r], y, 0, n, zero, zero, z)
            for p in range(n):
                for i in range(pairs):
                    t[p * pairs + i] = z[p, i] * z[p, i] + z[p, i + 1] * z[p, i + 1]
            bad += _nb_power_block(t, tenths, n * pairs, terms)
            bad += _nb_sin_block(terms, n * pairs, 50.0, sines)
            for e in range(n * pairs):
                terms[e] = math.sqrt(math.sqrt(t[e])) * (1.0 + sines[e] * sines[e])
            for p in range(n):
                mean = numpy_sum(terms, p * pairs, pairs) / (dim - 1.0)
                out[r, first + p] = mean * mean
            _add_penalty(x, r, first, n, 10.0, out)
            _mark(outside, r, first, n, bad)


@_jit
def _whole_griewank_rosenbrock(x, mt, out, outside):
    """f19: 10/(D-1) sum_i (s_i/4000 - cos(s_i)) + 10, s_i = 100 (z_i^2 - z_{i+1})^2 + (1 - z_i)^2,
    z = max(1, sqrt(D)/8) R x + 1/2, the sum as ``ndarray.sum`` (f_griewank_rosenbrock.c)."""
    count, dim = _block(x)
    pairs = dim - 1
    z, terms, cosines = np.empty((count, dim)), np.empty(count * pairs), np.empty(count * pairs)
    zero = np.zeros(dim)
    for r in range(x.shape[0]):
        for first in range(0, x.shape[1], count):
            n = min(count, x.shape[1] - first)
            _nb_affine(mt[r], x[r], first, n, zero, zero, z)
            for p in range(n):
                for i in range(dim):
                    z[p, i] = z[p, i] + 0.5
            for p in range(n):
                for i in range(pairs):
                    a = z[p, i] * z[p, i] - z[p, i + 1]
                    b = 1.0 - z[p, i]
                    terms[p * pairs + i] = 100.0 * a * a + b * b
            bad = _nb_cos_block(terms, n * pairs, 1.0, cosines)
            for e in range(n * pairs):
                terms[e] = terms[e] / 4000.0 - cosines[e]
            for p in range(n):
                out[r, first + p] = 10.0 + 10.0 * numpy_sum(terms, p * pairs, pairs) / (dim - 1.0)
            _mark(outside, r, first, n, bad)


@_jit
def _whole_schwefel(x, sign, two_abs, scale, out, outside):
    """f20: -1/(100 D) sum_i z_i sin(sqrt|z_i|) + 4.189828872724339 + 100 f_pen(z / 100),
    z = 100 (Lambda^10 (z_hat - 2|x_opt|) + 2|x_opt|), z_hat_1 = x_hat_1,
    z_hat_i = x_hat_i + 0.25 (x_hat_{i-1} - 2|x_opt,i-1|), x_hat = 2 sign(x_opt) x, ``scale`` Lambda^10's diagonal,
    the sums as ``ndarray.sum`` (f_schwefel.c)."""
    count, dim = _block(x)
    z, excess, roots, terms = np.empty(count * dim), np.empty(count * dim), np.empty(count * dim), np.empty(count * dim)
    for r in range(x.shape[0]):
        for first in range(0, x.shape[1], count):
            n = min(count, x.shape[1] - first)
            for p in range(n):
                previous = 0.0
                for i in range(dim):
                    y = 2.0 * (sign[r, i] * x[r, first + p, i])
                    zhat = y if i == 0 else y + 0.25 * (previous - two_abs[r, i - 1])
                    previous = y
                    v = 100.0 * (scale[i] * (zhat - two_abs[r, i]) - -two_abs[r, i])
                    e = _maximum(abs(v) - 500.0, 0.0)
                    z[p * dim + i], excess[p * dim + i], roots[p * dim + i] = v, e * e, math.sqrt(abs(v))
            bad = _nb_sin_block(roots, n * dim, 1.0, terms)
            for k in range(n * dim):
                terms[k] = z[k] * terms[k]
            for p in range(n):
                total = numpy_sum(terms, p * dim, dim)
                out[r, first + p] = 0.01 * (numpy_sum(excess, p * dim, dim) + 418.9828872724339 - total / dim)
            _mark(outside, r, first, n, bad)


@_jit
def _whole_gallagher(x, rt, centres, scales, log_heights, heights, fac, out, outside):
    """f21, f22: T_osz(10 - max_k w_k exp(fac (x - y_k)^T R^T C_k R (x - y_k)))^2 + f_pen(x), fac = -1/(2D), the
    distances from R x (f_gallagher.c; ``centres`` and ``scales`` (R, D, K)); T_osz in one pass over all points."""
    count, dim = _block(x)
    t, d, tops = np.empty((count, dim)), np.empty((4, centres.shape[2])), np.empty(count)
    zero = np.zeros(dim)
    for r in range(x.shape[0]):
        for first in range(0, x.shape[1], count):
            n = min(count, x.shape[1] - first)
            _nb_affine(rt[r], x[r], first, n, zero, zero, t)
            _nb_gallagher(t, n, centres[r], scales[r], log_heights[r], heights[r], fac, d, tops)
            for p in range(n):
                top = 10.0 - tops[p]
                outside[r, first + p] = not _nb_tosz_fast(top)
                out[r, first + p] = top
    _nb_tosz_block(out.reshape(out.size), out.size, np.empty(out.size), np.empty(out.size))
    for r in range(x.shape[0]):
        for p in range(x.shape[1]):
            out[r, p] = out[r, p] * out[r, p] + _penalty(x[r, p])


@_jit
def _whole_lunacek(x, sign, at, qt, mu0, mu1, s, out, outside):
    """f24: min(sum (x_hat - mu0)^2, D + s sum (x_hat - mu1)^2) + 10 (D - sum cos(2 pi z_i)) + 1e4 f_pen(x),
    x_hat = 2 sign(x_opt) x, z = Q Lambda^100 R (x_hat - mu0), ``at`` = (Lambda^100 R) transposed, the sums as
    ``ndarray.sum`` (f_lunacek_bi_rastrigin.c)."""
    count, dim = _block(x)
    y, v, z = np.empty((count, dim)), np.empty((count, dim)), np.empty((count, dim))
    near, far, cosines = np.empty(count * dim), np.empty(count * dim), np.empty(count * dim)
    zero = np.zeros(dim)
    for r in range(x.shape[0]):
        for first in range(0, x.shape[1], count):
            n = min(count, x.shape[1] - first)
            for p in range(n):
                for i in range(dim):
                    xhat = 2.0 * x[r, first + p, i] * sign[r, i]
                    y[p, i] = xhat - mu0
                    near[p * dim + i] = (xhat - mu0) * (xhat - mu0)
                    far[p * dim + i] = (xhat - mu1) * (xhat - mu1)
            _nb_affine(at[r], y, 0, n, zero, zero, v)
            _nb_affine(qt[r], v, 0, n, zero, zero, z)
            bad = _nb_cos_block(z.reshape(count * dim), n * dim, TWO_PI, cosines)
            for p in range(n):
                low = _minimum(numpy_sum(near, p * dim, dim), dim + s * numpy_sum(far, p * dim, dim))
                out[r, first + p] = low + 10.0 * (dim - numpy_sum(cosines, p * dim, dim))
            _add_penalty(x, r, first, n, 1e4, out)
            _mark(outside, r, first, n, bad)


#: The whole-function kernels by name (:data:`problems.bbob.functions.WHOLE` binds them to functions).
WHOLE = SimpleNamespace(
    ellipsoidal=_whole_ellipsoidal, rastrigin_separable=_whole_rastrigin_separable,
    bueche_rastrigin=_whole_bueche_rastrigin, linear_slope=_whole_linear_slope,
    attractive_sector=_whole_attractive_sector, step_ellipsoid=_whole_step_ellipsoid,
    rosenbrock_rotated=_whole_rosenbrock_rotated, bent_cigar=_whole_bent_cigar, sharp_ridge=_whole_sharp_ridge,
    different_powers=_whole_different_powers, rastrigin_rotated=_whole_rastrigin_rotated,
    weierstrass=_whole_weierstrass, schaffers=_whole_schaffers, griewank_rosenbrock=_whole_griewank_rosenbrock,
    schwefel=_whole_schwefel, gallagher=_whole_gallagher, lunacek=_whole_lunacek,
)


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


def _path(name, whole, sin, cos, tosz, tosz_libm, tasy, power, round_step, penalty, sector, weighted_squares,
          rosenbrock, weierstrass, katsuura, rotate, gallagher):
    """A path's kernels behind one interface: float64 arrays in, fresh arrays out. ``whole``: whether the functions
    run their whole-function kernels (:data:`WHOLE`) on this path."""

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

    return SimpleNamespace(name=name, whole=whole, sin=sin_, cos=cos_, tosz=tosz_, tosz_libm=tosz_libm_, tasy=tasy_,
                           power=power_, round_step=round_step_, penalty=penalty_, sector=sector_,
                           weighted_squares=weighted_squares_, rosenbrock=rosenbrock_, weierstrass=weierstrass_,
                           katsuura=katsuura_, rotate=rotate_, gallagher=gallagher_)


_np = NUMPY_COMPOSITES
NUMBA = _path(
    "numba",
    whole=True,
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
    whole=False,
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
