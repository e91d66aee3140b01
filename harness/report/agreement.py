"""Does our number agree in regime with a published one?

Means of values near 1e-100 are ruled by the worst seed, so two rules:

- where the published mean is below 1e-10 (and the optimum is 0), the orders of
  magnitude must agree: log10(ours) within a factor of two of log10(theirs);
- elsewhere, |ours - theirs| <= max(their std, 10 % of |theirs - f*|), never
  tighter than the precision the paper printed (4 decimals for values it prints
  in fixed notation); where f* = 0 the 10 % becomes a factor of 10 either way
  (theirs / 10 <= ours <= 10 theirs).

Each verdict says which rule decided it, so a reader can judge the margin.
"""

from __future__ import annotations

import math


def printed_precision(value: float) -> float:
    """Half a unit of the last digit the paper printed: 5e-5 for fixed-point values, else 0."""
    return 5e-5 if 1e-4 <= abs(value) < 1e5 else 0.0


def agrees(ours: float, theirs: float, their_std: float, optimum: float | None) -> tuple[bool, str]:
    """``(verdict, rule)`` for our mean against a published mean and std."""
    fstar = 0.0 if optimum is None else optimum
    if abs(theirs) < 1e-10 and fstar == 0:
        if theirs <= 0 or ours <= 0:
            return (ours <= 1e-10, "both at the optimum" if ours <= 1e-10 else "published 0, ours not")
        ratio = math.log10(ours) / math.log10(theirs)
        return (0.5 <= ratio <= 2.0, f"log10 ratio {ratio:.2f}")
    gap = abs(ours - theirs)
    tol = max(their_std, printed_precision(theirs))
    if fstar == 0 and theirs > 0 and ours > 0:
        ratio = ours / theirs
        return (gap <= tol or 0.1 <= ratio <= 10, f"ratio {ratio:.3g}")
    tol = max(tol, 0.1 * abs(theirs - fstar))
    return (gap <= tol, f"|Δ| {gap:.3g} vs tol {tol:.3g}")
