"""How a suite (BBOB) experiment is ranked: COCO's anytime, runtime-based view instead of a mean final value.

A BBOB problem's mean Δf over instances is decided by its worst instance, and below COCO's final
precision it orders algorithms by rounding noise (4.7e-22 "beats" 1.4e-14). COCO assesses runtimes
instead: the evaluations a run needs to reach each target f_opt + Δ, pooled into an empirical
cumulative distribution over (run, target) pairs (Hansen, Auger, Ros, Mersmann, Tušar & Brockhoff,
"COCO: a platform for comparing continuous optimizers in a black-box setting", Optim. Methods Softw.
36(1), 2021, Sec. 5; Hansen, Auger, Brockhoff & Tušar, "Anytime performance assessment in blackbox
optimization benchmarking", IEEE TEVC 26(6), 2022: the runtime ECDF aggregated over targets is the
anytime measure, and a runtime is the only measure with a quantitative meaning).

The ranked value of an algorithm on a (function, dimension) is the **area under its runtime ECDF**
over x = log10(evaluations / D) from 0 to log10(budget / D), normalised by that length:

    area = (1 / L) ∫_0^L F(x) dx = mean over (run, target) pairs of max(0, L − max(0, log10(t / D))) / L

with L = log10(budget / D), F(x) the fraction of pairs reached within 10^x · D evaluations and t a
pair's runtime (infinite, contributing 0, when never reached). It is 1 when every target is reached
within D evaluations, 0 when none is reached at all; the integral of the step function is exact (no
sampling). Why the area and not the average runtime (aRT) at stated targets: aRT is infinite on every
block where no run reached the stated target (most of f15-f24 here), needs a target chosen per
block, and divides the evaluations spent by the successes, so a run that stops early without
restarting (pycma's own termination) costs less than one that searches on; the area is defined on
every block, weighs all 51 targets and all budgets (the anytime view) and counts a run that stopped as
reaching nothing more. Values below the final target cannot change it, so algorithms that all reach
Δ = 1e-8 at the same evaluation tie.

Two rules of the suite's comparisons, both COCO's reading of BBOB:

- **Instances.** A BBOB run's instance is its seed, and an instance is another problem (another
  optimum, rotation and f_opt). An algorithm that ran fewer instances than the others is kept off the
  ranking (:func:`fewer_instances` names them with their instance count), and a block is ranked only
  where every ranked algorithm has every instance: a mean over other problems is not comparable.
  So is an algorithm that does not run some problems, its optimizer not supporting them
  (``Dataset.not_run``: SHGO above D = 10): kept off the ranking, its runs in the ECDFs of the
  dimensions it ran.
  (In the classical experiments a seed is only a repetition, so fewer seeds are a smaller sample of
  the same thing and stay ranked.)
- **Final precision.** In the per-problem tests of a suite's report a Δf below COCO's final
  precision 1e-8 counts as 1e-8 (:func:`tested_finals`): below the final target runs are tied.

And what the data say of runs that end before their budget (:func:`early_ends`): the store keeps no
library's stop reason, so a run that used fewer evaluations than its budget and did not reach the
final target is reported as ended by the library's own termination (pycma's, for CMA-ES).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from harness.report.canonical import Dataset

#: COCO's final precision: the last target Δ of both ladders, below which runs are tied (and as pages write it).
FINAL_PRECISION = 1e-8
FINAL = "1e-8"


def is_suite(dataset: Dataset) -> bool:
    """True when every problem carries a suite group (BBOB's): the dataset is ranked by :func:`areas`."""
    problems = dataset.meta["problems"]
    return bool(problems) and all("group" in p for p in problems)


def budget(dataset: Dataset, dim: int) -> float | None:
    """The evaluations a run at dimension ``dim`` may spend: ``evals_per_dim`` · D, else ``max_evals``, else
    None (a budget of iterations only)."""
    e = dataset.meta["experiment"]
    if e.get("evals_per_dim"):
        return float(e["evals_per_dim"] * dim)
    return float(e["max_evals"]) if e.get("max_evals") else None


def area(runtime, dim, budget) -> np.ndarray:
    """The normalised area under the runtime ECDF of each run's runtimes to the K targets (``(..., K)``) over
    log10(evaluations / D) from 0 to log10(budget / D): the module's formula, averaged over the targets,
    one value per run (a block's area is the mean over its runs: every run has the same K targets).
    ``dim`` and ``budget`` broadcast against the leading axes; with a budget of D or less, the fraction
    of targets reached."""
    t = np.asarray(runtime, dtype=float)
    dim, budget = np.asarray(dim, dtype=float)[..., None], np.asarray(budget, dtype=float)[..., None]
    span = np.log10(budget / dim)
    reached = np.isfinite(t) & (t <= budget)
    x = np.maximum(np.log10(np.where(reached, t, dim) / dim), 0.0)
    credit = np.where(span > 0, (span - x) / np.where(span > 0, span, 1.0), 1.0)
    return np.where(reached, credit, 0.0).mean(axis=-1)


def instances(dataset: Dataset) -> dict[str, list[int]]:
    """Each algorithm's instances (the seeds of its finished runs), in the experiment's order of algorithms."""
    ok = dataset.ok()
    seeds = {alg: sorted(set(group["seed"])) for alg, group in ok.groupby("algorithm", sort=False)}
    return {alg: seeds[alg] for alg in dataset.algorithms if alg in seeds}


def fewer_instances(dataset: Dataset) -> dict[str, list[int]]:
    """The algorithms kept off the ranking: those whose instances are fewer than all the others' together."""
    mine = instances(dataset)
    every = set().union(*mine.values()) if mine else set()
    return {alg: seeds for alg, seeds in mine.items() if set(seeds) != every}


def areas(dataset: Dataset) -> pd.DataFrame:
    """Block (function label) x ranked algorithm: the area under each one's runtime ECDF over its runs.
    Ranked: every algorithm but those with fewer instances and those that do not run some problems.

    A cell is NaN where the algorithm lacks one of the instances the ranked algorithms share (a failed
    run), so the block drops out of a ranking of complete rows; the budget of a block given in iterations
    is the most evaluations any of its runs used.
    """
    off = fewer_instances(dataset)
    ranked = [a for a in instances(dataset) if a not in off and a not in dataset.not_run]
    ok = dataset.ok()
    ok = ok[ok["algorithm"].isin(ranked) & ok.index.isin(dataset.runtimes.index)]
    every = set(ok["seed"])
    dims = ok["function"].map({label: p["dim"] for label, p in dataset.problems.items()}).to_numpy(dtype=float)
    limits = np.array([budget(dataset, d) or np.nan for d in dims], dtype=float)
    most = ok.groupby("function")["evals_used"].transform("max").to_numpy(dtype=float)
    limits = np.where(np.isnan(limits), most, limits)
    per_run = area(dataset.runtimes.loc[ok.index].to_numpy(), dims, limits)
    cells = ok.assign(area=per_run).groupby(["function", "algorithm"], sort=False)
    complete = cells["seed"].agg(lambda s: set(s) == every)
    table = cells["area"].mean().where(complete).unstack("algorithm")
    table = table.reindex(index=[f for f in dataset.functions if f in table.index], columns=ranked)
    table.index.name = "function"
    table.columns.name = None
    return table


def tested_finals(dataset: Dataset) -> pd.DataFrame:
    """The finished runs as the per-problem tests compare them: for a suite, a Δf below the final precision
    counts as the final precision (best_f raised to f* + 1e-8); otherwise the values as stored."""
    ok = dataset.ok()
    if not is_suite(dataset):
        return ok
    floor = ok["function"].map({label: p["optimum"] for label, p in dataset.problems.items()}) + FINAL_PRECISION
    return ok.assign(best_f=np.maximum(ok["best_f"].to_numpy(), floor.to_numpy()))


EARLY_COLUMNS = ["budget", "runs", "ended before the budget", "median evaluations used",
                 "median of those that ended early", f"of those, Δf above {FINAL}: the library's own termination"]


def early_ends(dataset: Dataset) -> pd.DataFrame:
    """Per algorithm and budget (per D for a budget per dimension), where some runs used fewer evaluations
    than their budget: the runs, how many ended early (and their share), the median evaluations used by all
    and by those, and how many of those ended without reaching the final target f* + 1e-8 (the library's
    own termination: the store keeps no stop reason). Empty when no run ends early or the budget is in
    iterations (a variable-cost algorithm may then spend less without stopping early)."""
    ok = dataset.ok()
    problems = dataset.problems
    dims = ok["function"].map({label: p["dim"] for label, p in problems.items()})
    optimum = pd.to_numeric(ok["function"].map({label: p["optimum"] for label, p in problems.items()}), errors="coerce")
    limits = pd.to_numeric(dims.map(lambda d: budget(dataset, d)), errors="coerce")
    if limits.isna().any() or not len(ok):
        return pd.DataFrame(columns=EARLY_COLUMNS)
    early = ok["evals_used"] < limits
    unreached = ~(ok["best_f"] <= optimum + FINAL_PRECISION)
    frame = ok.assign(budget=limits, early=early, own=early & unreached)
    rows = []
    for (alg, limit), group in frame.groupby(["algorithm", "budget"], sort=False):
        n_early = int(group["early"].sum())
        if not n_early:
            continue
        rows.append((alg, f"{limit:,.0f}", len(group), f"{n_early} ({n_early / len(group):.0%})",
                     f"{group['evals_used'].median():,.0f}", f"{group.loc[group['early'], 'evals_used'].median():,.0f}",
                     str(int(group["own"].sum()))))
    table = pd.DataFrame([r[1:] for r in rows], columns=EARLY_COLUMNS, index=pd.Index([r[0] for r in rows], name="algorithm"))
    return table
