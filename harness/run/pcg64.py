"""NumPy's PCG64 and its ziggurat compiled into block fills: the Generator's own numbers, a whole block at once.

``numpy.random.Generator`` calls its bit generator through a function pointer for every number
(``random(out=)``: about 3 ns a double on an AMD EPYC Zen 3, ``standard_normal``: 12-14 ns). Here the
bit generator is inlined:

- **PCG64** (O'Neill 2014, "PCG: a family of simple fast space-efficient statistically good algorithms
  for random number generation", HMC-CS-2014-0905; NumPy's ``pcg64.h``): a 128-bit linear congruential
  step ``s <- s * 0x2360ED051FC65DA44385DF649FCCF645 + inc (mod 2^128)``, then the XSL-RR output
  ``rotr64(hi(s) ^ lo(s), hi(s) >> 58)`` of the new state. The 128-bit arithmetic is LLVM's ``i128``
  (:func:`_step`), one ``mul`` of 64 x 64 -> 128 bits and two more of 64 bits on x86-64.
- **Doubles** as NumPy's ``next_double``: ``(next64 >> 11) * 2^-53``.
- **Normals** as NumPy's ``random_standard_normal`` (``distributions.c``): the 256-layer ziggurat of
  Marsaglia & Tsang (2000), "The ziggurat method for generating random variables", J. Stat. Softw. 5(8),
  with NumPy's tables (``ziggurat_constants.h``, as numba ships them), the same use of each 64-bit draw
  (8 bits of layer, 1 of sign, 52 of magnitude), the same wedge test and the same tail (Marsaglia 1964,
  with ``log1p(-u)``).

The state of one stream is four ``uint64`` words, ``[hi(s), lo(s), hi(inc), lo(inc)]`` (:func:`state_of`),
kept by the caller between blocks (:class:`harness.run.streams.Streams` reads its generators once), so a
block costs one compiled call for all runs. :func:`fill_uniforms` and :func:`fill_normals` write exactly the
numbers ``g.random(out=)`` and ``g.standard_normal(out=)`` would, and advance the words exactly as the
Generator's state would advance (``tests/test_streams.py``: millions of draws, the tail, the states after);
NumPy's buffered 32-bit half (``has_uint32``) is never used by doubles or normals, so it is not part of it.
"""

from __future__ import annotations

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic
from numba.np.random._constants import fi_double, ki_double, wi_double, ziggurat_nor_inv_r, ziggurat_nor_r

#: PCG64's 128-bit multiplier (NumPy's ``PCG_DEFAULT_MULTIPLIER_128``).
MULTIPLIER = 0x2360ED051FC65DA44385DF649FCCF645
_MASK64 = (1 << 64) - 1
_TO_UNIT = 1.0 / 9007199254740992.0  # 2^-53, NumPy's next_double
_SIGNS = np.array([1.0, -1.0])  # the ziggurat's sign bit as a factor

_compiled = numba.njit(cache=True, nogil=True, error_model="numpy")


@intrinsic
def _step(typingctx, hi, lo, inc_hi, inc_lo):
    """PCG64's step and output: ``(hi, lo)`` of ``s * MULTIPLIER + inc`` and its XSL-RR 64-bit output."""
    u64 = types.uint64
    signature = types.UniTuple(u64, 3)(u64, u64, u64, u64)

    def codegen(context, builder, sig, args):
        i64, i128 = ir.IntType(64), ir.IntType(128)

        def wide(high, low):
            return builder.or_(builder.shl(builder.zext(high, i128), ir.Constant(i128, 64)), builder.zext(low, i128))

        s = builder.add(builder.mul(wide(args[0], args[1]), ir.Constant(i128, MULTIPLIER)), wide(args[2], args[3]))
        new_hi = builder.trunc(builder.lshr(s, ir.Constant(i128, 64)), i64)
        new_lo = builder.trunc(s, i64)
        x = builder.xor(new_hi, new_lo)
        rot = builder.lshr(new_hi, ir.Constant(i64, 58))
        back = builder.and_(builder.sub(ir.Constant(i64, 0), rot), ir.Constant(i64, 63))
        out = builder.or_(builder.lshr(x, rot), builder.shl(x, back))  # rotr64(x, rot)
        return context.make_tuple(builder, sig.return_type, [new_hi, new_lo, out])

    return signature, codegen


@_compiled
def _double(s):
    """The next double of U[0, 1) of the stream with words ``s`` and its new words: NumPy's ``next_double``."""
    hi, lo, bits = _step(s[0], s[1], s[2], s[3])
    return (hi, lo, s[2], s[3]), np.float64(bits >> np.uint64(11)) * _TO_UNIT


@_compiled
def _layer(r):
    """A 64-bit draw read as the ziggurat reads it: layer ``r & 0xff``, then a sign bit, then 52 bits of
    magnitude; and the candidate ``x = ±rabs * w[layer]``."""
    idx = r & np.uint64(0xFF)
    r >>= np.uint64(8)
    rabs = (r >> np.uint64(1)) & np.uint64(0x000FFFFFFFFFFFFF)
    x = (np.float64(rabs) * wi_double[idx]) * _SIGNS[r & np.uint64(1)]  # ±: exact, and without a branch
    return idx, rabs, x


@_compiled
def _normal(s):
    """The next standard normal of the stream with words ``s`` and its new words: NumPy's
    ``random_standard_normal``. The draw inside its layer's rectangle (99.3%) is the fast path; the rest
    (:func:`_normal_rest`) is a call of its own, so that the fast path inlines into the fills."""
    hi, lo, r = _step(s[0], s[1], s[2], s[3])
    s = (hi, lo, s[2], s[3])
    idx, rabs, x = _layer(r)
    if rabs < np.uint64(ki_double[idx]):
        return s, x
    return _normal_rest(s, idx, rabs, x)


@numba.njit(cache=True, nogil=True, error_model="numpy", inline="never")
def _normal_rest(s, idx, rabs, x):
    """``random_standard_normal`` from a draw outside its rectangle: the tail or a wedge, and, if rejected,
    new draws until one is accepted, line by line as NumPy's loop."""
    while True:
        if idx == 0:  # the tail beyond ziggurat_nor_r
            while True:
                s, u = _double(s)
                xx = -ziggurat_nor_inv_r * np.log1p(-u)
                s, u = _double(s)
                yy = -np.log1p(-u)
                if yy + yy > xx * xx:
                    if (rabs >> np.uint64(8)) & np.uint64(1):
                        return s, -(ziggurat_nor_r + xx)
                    return s, ziggurat_nor_r + xx
        s, u = _double(s)  # a wedge
        if (fi_double[idx - np.uint64(1)] - fi_double[idx]) * u + fi_double[idx] < np.exp(-0.5 * x * x):
            return s, x
        hi, lo, r = _step(s[0], s[1], s[2], s[3])
        s = (hi, lo, s[2], s[3])
        idx, rabs, x = _layer(r)
        if rabs < np.uint64(ki_double[idx]):
            return s, x


def _filler(draw):
    """A compiled fill of ``out`` (R, n) with ``draw``: row r <- the next n numbers of stream r, ``states``
    (R, 4) advanced in place. Four streams are drawn side by side (the LCG's multiply-add is a chain of
    about seven cycles per number: four independent chains keep the multiplier busy), the rest one by one."""

    @_compiled
    def fill(states, out):
        R, n = out.shape
        r = 0
        while r + 4 <= R:
            a, b, c, d = _words(states, r), _words(states, r + 1), _words(states, r + 2), _words(states, r + 3)
            for i in range(n):
                a, out[r, i] = draw(a)
                b, out[r + 1, i] = draw(b)
                c, out[r + 2, i] = draw(c)
                d, out[r + 3, i] = draw(d)
            for j, s in enumerate((a, b, c, d)):
                states[r + j, 0], states[r + j, 1] = s[0], s[1]
            r += 4
        for r in range(r, R):
            s = _words(states, r)
            for i in range(n):
                s, out[r, i] = draw(s)
            states[r, 0], states[r, 1] = s[0], s[1]

    return fill


@_compiled
def _words(states, r):
    """Stream r's words as a tuple (kept in registers by the fills)."""
    return states[r, 0], states[r, 1], states[r, 2], states[r, 3]


fill_uniforms = _filler(_double)
fill_normals = _filler(_normal)


def state_of(bit_generator: np.random.PCG64) -> np.ndarray:
    """The state of a PCG64 bit generator as the words ``[hi(s), lo(s), hi(inc), lo(inc)]`` (4,) uint64."""
    state = bit_generator.state
    if state["bit_generator"] != "PCG64":
        raise TypeError(f"a PCG64 generator is needed, got {state['bit_generator']}: use np.random.PCG64(seed)")
    s, inc = state["state"]["state"], state["state"]["inc"]
    return np.array([s >> 64, s & _MASK64, inc >> 64, inc & _MASK64], dtype=np.uint64)
