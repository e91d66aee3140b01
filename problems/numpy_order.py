"""Sums in NumPy's order, for compiled code that must give NumPy's bits (one row, or many columns at once).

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


@numba.njit(cache=True, error_model="numpy", nogil=True)
def numpy_column_sums(a, n, out, acc):
    """``out[i] = numpy_sum(a[:, i], 0, n)`` for every column ``i``: :func:`numpy_sum`'s additions
    (n <= NUMPY_SUM_MAX), each done for all columns in a row, so they run as vector instructions (for
    compiled code summing many rows at once); ``acc`` is scratch (8, columns)."""
    N = out.size
    if n < 8:
        for i in range(N):
            out[i] = 0.0
        for k in range(n):
            row = a[k]
            for i in range(N):
                out[i] += row[i]
    else:
        for k in range(8):
            row, partial = a[k], acc[k]
            for i in range(N):
                partial[i] = row[i]
        b = 8
        while b < n - n % 8:
            for k in range(8):
                row, partial = a[b + k], acc[k]
                for i in range(N):
                    partial[i] += row[i]
            b += 8
        for i in range(N):
            out[i] = (((acc[0, i] + acc[1, i]) + (acc[2, i] + acc[3, i]))
                      + ((acc[4, i] + acc[5, i]) + (acc[6, i] + acc[7, i])))
        while b < n:
            row = a[b]
            for i in range(N):
                out[i] += row[i]
            b += 1
    for i in range(N):
        out[i] = 0.0 + out[i]
