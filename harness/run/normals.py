"""Standard normals written into a buffer by compiled code: NumPy's own numbers, at half the cost.

``numpy.random.Generator.standard_normal`` draws with a ziggurat whose per-number cost is
dominated by the call into the bit generator and a branch on the sign; numba's implementation of
``Generator.standard_normal`` is a port of the same algorithm (the same tables, the same use of
each 64-bit draw) and consumes the generator's state the same way, so :func:`fill` gives exactly
the numbers ``g.standard_normal(out=out)`` gives and leaves ``g`` in the same state
(tests/test_streams.py). What it saves depends on the CPU: about half the time on an Intel Xeon
(5 ns against 10.5 ns a number), nothing on an AMD EPYC (Zen 3), where both take about 12 ns
(``tests/benchmarks/test_speed_compiled.py``, December 2026).
"""

from __future__ import annotations

import numba


@numba.njit(cache=True, nogil=True)
def fill(g, out):
    """Write g's next ``out.size`` standard normals into the 1-D float64 array ``out``."""
    for i in range(out.size):
        out[i] = g.standard_normal()
