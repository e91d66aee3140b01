"""The analysis of a benchmark experiment: every statistic its report shows, computed once.

:func:`analyse` turns a :class:`~harness.report.canonical.Dataset` (from a store or from
``results/``) into an :class:`Analysis`: the summary per (function, algorithm), the published
values beside it, the ranks and Friedman test, the tests against a reference, the convergence
curves, the fixed-target runtimes and, for a suite's problems, the runtime distributions pooled per
dimension and function group.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd

from harness.report import fixed_target, groups, stats, tables
from harness.report.canonical import Dataset

DEFAULT_REFERENCE = "AEDBO"


@dataclasses.dataclass(frozen=True)
class Analysis:
    """Everything a report shows, computed once."""

    dataset: Dataset
    reference: str
    summary: pd.DataFrame  # (function, algorithm) -> runs, failed, mean, std, median, best, evals
    paper: pd.DataFrame  # the published table (function, algorithm, mean, std), maybe empty
    means: pd.DataFrame  # function x algorithm, the functions every algorithm ran
    rank_table: pd.DataFrame  # ranks of ``means``
    friedman: stats.Friedman | None
    comparisons: pd.DataFrame  # stats.against_reference
    curves: dict
    runtimes: dict  # (algorithm, function) -> (R, K) evaluations to reach the ladder's targets
    erts: dict  # (algorithm, function) -> (K,)
    successes: dict  # (algorithm, function) -> (K,) runs that reached each target
    run_counts: dict  # (algorithm, function) -> runs
    max_evals: dict  # (algorithm, function) -> most evaluations a run used
    evals_median: dict  # algorithm -> median evaluations per run
    aggregates: list  # groups.Aggregate per (dimension, group, algorithm) of a suite's problems; else empty

    @property
    def algorithms(self) -> list[str]:
        """Algorithms with at least one finished run, in the experiment's order."""
        present = set(self.summary.index.get_level_values("algorithm")[self.summary["runs"] > 0])
        return [a for a in self.dataset.algorithms if a in present]


def analyse(dataset: Dataset, reference: str = DEFAULT_REFERENCE) -> Analysis:
    """The statistics of ``dataset`` (significance against ``reference``)."""
    ok = dataset.ok()
    summary = tables.summarise(dataset.runs)
    algorithms = [a for a in dataset.algorithms if a in set(ok["algorithm"])]
    means = tables.mean_table(summary, dataset.functions, algorithms)
    friedman = stats.friedman(means) if means.shape[1] >= 3 and means.shape[0] >= 2 else None
    runtimes, erts, successes, counts, top, used = {}, {}, {}, {}, {}, {}
    for (alg, fn), group in ok.groupby(["algorithm", "function"], sort=False):
        counts[alg, fn] = len(group)
        top[alg, fn] = float(group["evals_used"].max())
        used[alg, fn] = group["evals_used"].to_numpy()
        if group.index.isin(dataset.runtimes.index).all() and len(dataset.runtimes.columns):
            runtime = dataset.runtimes.loc[group.index].to_numpy()
            runtimes[alg, fn] = runtime
            erts[alg, fn] = fixed_target.ert(runtime, group["evals_used"].to_numpy())
            successes[alg, fn] = np.isfinite(runtime).sum(axis=0)
    return Analysis(
        dataset=dataset,
        reference=reference,
        summary=summary,
        paper=tables.published(dataset.meta["experiment"]["reference"], dataset.readings),
        means=means,
        rank_table=stats.ranks(means),
        friedman=friedman,
        comparisons=stats.against_reference(ok, reference),
        curves=dataset.curves(),
        runtimes=runtimes,
        erts=erts,
        successes=successes,
        run_counts=counts,
        max_evals=top,
        evals_median={a: float(g.median()) for a, g in ok.groupby("algorithm", sort=False)["evals_used"]},
        aggregates=groups.aggregate(runtimes, used, dataset.problems, algorithms),
    )
