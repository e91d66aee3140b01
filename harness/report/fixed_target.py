"""Fixed-target views: how many evaluations a run needs to reach f* + Δ, as COCO and IOHprofiler count them.

- The target ladder: Δ = 10^2, 10^1.5, ..., 10^-8 above the known optimum f* (COCO's range of
  precisions, at half a decade instead of a fifth; Hansen et al., "COCO: a platform for comparing
  continuous optimizers in a black-box setting", Optim. Methods Softw. 36(1), 2021), or COCO's own
  51 targets at a fifth of a decade for an experiment that asks for them (``targets = "coco"``).
- The runtime of a run to a target: the evaluation at which its best-so-far first went <= the target,
  counted in evaluation order within an iteration (COCO's runtime, which cocopp reads from the ``.dat``
  rows; the context records it at the targets of :data:`harness.run.targets.RECORDED`); infinite if the
  run never reached it. A run stored before first hits were recorded has only its per-iteration trace:
  its runtime is the evaluation count at the end of the first iteration that reached the target, up
  to a population minus one more.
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

from harness.run.targets import COCO_LADDER, LADDER, LADDERS, RECORDED, targets

__all__ = ["COCO_LADDER", "LADDER", "LADDERS", "RECORDED", "targets", "runtimes", "ert", "ecdf", "DEFINITIONS"]

#: What a dataset's runtime to a target is (its meta's ``runtimes``), as a report says it: "A run's
#: runtime to a target is ...". Data made before first hits were recorded count iteration ends.
DEFINITIONS = {
    "first hit": "the evaluation at which it first reached it, counted point by point within an iteration "
                 "(COCO's runtime)",
    "iteration end": "the evaluations it had used at the end of the first iteration that reached it",
    "mixed": "the evaluation at which it first reached it where the run recorded it (COCO's runtime), else the "
             "evaluations it had used at the end of the first iteration that reached it (runs stored before "
             "first hits were recorded)",
}


def runtimes(trace, evals, target_values, first_hits=None, recorded=None) -> np.ndarray:
    """``(R, K)`` evaluations each run needed to reach each target (``inf`` if never).

    ``trace`` and ``evals`` are ``(R, T+1)`` best-so-far values and evaluation counts per iteration;
    ``first_hits`` ``(R, M)`` the evaluations at which each run first reached the targets ``recorded``
    ``(M,)`` (0: never; a row of -1: a run stored before they were recorded), among which every one of
    ``target_values`` must be. A run with first hits gets them (COCO's runtime); one without, the
    evaluations at the end of the first iteration that reached the target.
    """
    trace, evals = np.asarray(trace, dtype=float), np.asarray(evals)
    target_values = np.asarray(target_values, dtype=float)
    before = (trace[:, :, None] > target_values[None, None, :]).sum(axis=1)  # (R, K)
    reached = before < trace.shape[1]
    at = np.take_along_axis(evals, np.minimum(before, trace.shape[1] - 1), axis=1)
    out = np.where(reached, at, np.inf)
    if first_hits is None:
        return out
    first_hits = np.asarray(first_hits)
    column = {float(v): j for j, v in enumerate(np.asarray(recorded, dtype=float))}
    missing = [float(v) for v in target_values if float(v) not in column]
    if missing:
        raise ValueError(f"targets {missing[:3]} are not among the recorded ones; first hits are recorded at "
                         "f* + Δ for Δ of harness.run.targets.RECORDED")
    hits = first_hits[:, [column[float(v)] for v in target_values]]
    known = (first_hits >= 0).all(axis=1)
    return np.where(known[:, None], np.where(hits > 0, hits, np.inf), out)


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
