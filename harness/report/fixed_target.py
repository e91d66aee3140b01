"""Fixed-target views: how many evaluations a run needs to reach f* + Δ, as COCO and IOHprofiler count them.

- The target ladder: Δ = 10^2, 10^1.5, ..., 10^-8 above the known optimum f* (COCO's range of
  precisions, at half a decade instead of a fifth; Hansen et al., "COCO: a platform for comparing
  continuous optimizers in a black-box setting", Optim. Methods Softw. 36(1), 2021), or COCO's own
  51 targets at a fifth of a decade for an experiment that asks for them (``targets = "coco"``).
- The runtime of a run to a target: the evaluations it had used at the end of the first iteration
  whose best-so-far is <= the target (the harness records best-so-far once per iteration, so this is
  the count at that iteration's end); infinite if the run never reached it.
- The expected running time (Hansen, Auger, Finck & Ros, "Real-parameter black-box optimization
  benchmarking 2009: experimental setup", INRIA RR-6828; Auger & Hansen, CEC 2005):
  ERT = (evaluations spent by all runs until they reached the target or stopped) / (runs that reached
  it), infinite when none did.
- The empirical cumulative distribution of runtimes: the fraction of (run, target) pairs reached within
  a budget of evaluations, pooled over targets (and over functions for the aggregate), as COCO's and
  IOHanalyzer's ECDF plots.
"""

from __future__ import annotations

import numpy as np

#: Δ above f*: 10^2 down to 10^-8 in half decades (21 targets).
LADDER = 10.0 ** np.linspace(2, -8, 21)
#: COCO's 51 targets: Δ = 10^k, k = 2, 1.8, ..., -8 (Hansen et al. 2021, section 4; cocopp's default).
COCO_LADDER = 10.0 ** np.linspace(2, -8, 51)
#: The ladders an experiment may choose (``targets = ...`` in its TOML).
LADDERS = {"half-decades": LADDER, "coco": COCO_LADDER}


def targets(optimum: float, ladder=LADDER) -> np.ndarray:
    """The target values f* + Δ of the ladder."""
    return optimum + np.asarray(ladder, dtype=float)


def runtimes(trace, evals, target_values) -> np.ndarray:
    """``(R, K)`` evaluations each run needed to reach each target (``inf`` if never).

    ``trace`` and ``evals`` are ``(R, T+1)`` best-so-far values and evaluation counts per iteration.
    """
    trace, evals = np.asarray(trace, dtype=float), np.asarray(evals)
    before = (trace[:, :, None] > np.asarray(target_values, dtype=float)[None, None, :]).sum(axis=1)  # (R, K)
    reached = before < trace.shape[1]
    at = np.take_along_axis(evals, np.minimum(before, trace.shape[1] - 1), axis=1)
    return np.where(reached, at, np.inf)


def ert(runtime, evals_used) -> np.ndarray:
    """Expected running time per target from ``(R, K)`` runtimes and ``(R,)`` evaluations used in all."""
    runtime = np.asarray(runtime, dtype=float)
    reached = np.isfinite(runtime)
    spent = np.where(reached, runtime, np.asarray(evals_used, dtype=float)[:, None]).sum(axis=0)
    successes = reached.sum(axis=0)
    with np.errstate(divide="ignore"):
        return np.where(successes > 0, spent / np.maximum(successes, 1), np.inf)


def ecdf(runtime, budgets) -> np.ndarray:
    """Fraction of the (run, target) pairs in ``runtime`` reached within each of ``budgets`` evaluations."""
    pooled = np.asarray(runtime, dtype=float).ravel()
    return (pooled[:, None] <= np.asarray(budgets, dtype=float)[None, :]).mean(axis=0)
