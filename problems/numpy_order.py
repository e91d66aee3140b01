"""Sums in NumPy's order, for compiled code that must give NumPy's bits.

``ndarray.sum(axis=-1)`` of a contiguous row does not add left to right: it starts from 0 and adds
NumPy's ``pairwise_sum`` (``loops_utils.h``), in order below 8 entries, else in eight interleaved
partial sums combined as ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7)), then the last n mod 8
entries in order; rows longer than :data:`NUMPY_SUM_MAX` are split in halves first. A compiled twin
of a NumPy formula that sums with :func:`numpy_sum` adds exactly as NumPy does.
"""

from __future__ import annotations

import numba

NUMPY_SUM_MAX = 128  # NumPy's pairwise_sum splits longer rows in halves (PW_BLOCKSIZE)


@numba.njit(cache=True, error_model="numpy", nogil=True)
def numpy_sum(a, lo, n):
    """``a[lo:lo + n].sum()`` as NumPy adds it, for n <= :data:`NUMPY_SUM_MAX`."""
    if n < 8:
        res = 0.0
        for i in range(n):
            res += a[lo + i]
        return 0.0 + res
    r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
    r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
    i = 8
    while i < n - n % 8:
        r0 += a[lo + i]
        r1 += a[lo + i + 1]
        r2 += a[lo + i + 2]
        r3 += a[lo + i + 3]
        r4 += a[lo + i + 4]
        r5 += a[lo + i + 5]
        r6 += a[lo + i + 6]
        r7 += a[lo + i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return 0.0 + res
