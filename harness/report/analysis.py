"""The analysis of a benchmark experiment: every statistic its report shows, computed once.

:func:`analyse` turns a :class:`~harness.report.canonical.Dataset` (from a store or from
``results/``) into an :class:`Analysis`: the summary per (function, algorithm), the published
values beside it, the ranks and Friedman test, the tests against a reference, the convergence
curves, the fixed-target runtimes and, for a suite's problems, the runtime distributions pooled per
dimension and function group. What it ranks is the experiment's leaderboard board
(:func:`harness.report.leaderboard.benchmark_board`: the mean best value per function, or for a suite
(BBOB) the area under each runtime ECDF, :mod:`harness.report.anytime`), so the report and
``reports/index.md`` never disagree; a suite's per-problem tests count a Δf below 1e-8 as 1e-8.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd

from harness.report import anytime, fixed_target, groups, leaderboard, stats, tables
from harness.report.canonical import Dataset

DEFAULT_REFERENCE = "AEDBO"


@dataclasses.dataclass(frozen=True)
class Analysis:
    """Everything a report shows, computed once."""

    dataset: Dataset
    reference: str
    summary: pd.DataFrame  # (function, algorithm) -> runs, failed, mean, std, median, best, evals
    paper: pd.DataFrame  # the published table (function, algorithm, mean, std), maybe empty
    means: pd.DataFrame  # function x algorithm mean best values, the functions every algorithm ran
    board: leaderboard.Board  # what is ranked: ``means``, or a suite's ECDF areas (anytime.areas)
    rank_table: pd.DataFrame  # ranks of the board's values (1 = best)
    friedman: stats.Friedman | None  # the board's
    comparisons: pd.DataFrame  # stats.against_reference on anytime.tested_finals
    curves: dict
    runtimes: dict  # (algorithm, function) -> (R, K) evaluations to reach the ladder's targets
    erts: dict  # (algorithm, function) -> (K,)
    successes: dict  # (algorithm, function) -> (K,) runs that reached each target
    run_counts: dict  # (algorithm, function) -> runs
    max_evals: dict  # (algorithm, function) -> most evaluations a run used
    evals_used: dict  # (algorithm, function) -> (R,) evaluations each run used
    evals_median: dict  # algorithm -> median evaluations per run
    aggregates: list  # groups.Aggregate per (dimension, group, algorithm) of a suite's problems; else empty
    early: pd.DataFrame  # anytime.early_ends: runs that end before their budget, per algorithm and budget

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
    means = tables.mean_table(summary, dataset.functions, [a for a in algorithms if a not in dataset.not_run])
    board = leaderboard.benchmark_board(dataset)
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
        board=board,
        rank_table=stats.ranks(board.minimised),
        friedman=board.friedman,
        comparisons=stats.against_reference(anytime.tested_finals(dataset), reference),
        curves=dataset.curves(),
        runtimes=runtimes,
        erts=erts,
        successes=successes,
        run_counts=counts,
        max_evals=top,
        evals_used=used,
        evals_median={a: float(g.median()) for a, g in ok.groupby("algorithm", sort=False)["evals_used"]},
        aggregates=groups.aggregate(runtimes, used, dataset.problems, algorithms),
        early=anytime.early_ends(dataset),
    )
