"""The report of a benchmark experiment, section by section, as blocks.

:func:`document` lays an :class:`~harness.report.analysis.Analysis` out as the leaderboard a
reviewer wants: the paper-form table with the published values, agreement per cell and the
findings behind the misses, significance against a reference, rankings, convergence, fixed-target
views, a comparison with another experiment, per-function details and a reproducibility block.
"""

from __future__ import annotations

import json
import math
import platform
import tomllib
from importlib import metadata, resources

import numpy as np
import pandas as pd

import problems
from harness.report import agreement, anytime, archive, figures, fixed_target, stats, tables
from harness.report.analysis import Analysis
from harness.report.canonical import Dataset
from harness.report.render import Code, Figure, Heading, Report, Table, Text
from harness.report import structural_bias

ERT_TARGETS = (1e-2, 1e-8)  # the target distances tabulated (the figures show the whole ladder)
REPORT_PACKAGES = ("numpy", "scipy", "pandas", "statsmodels", "scikit-posthocs", "matplotlib", "seaborn", "pyarrow")


def document(analysis: Analysis, *, against: Analysis | None = None, command: str = "", archives=()) -> Report:
    """The report of ``analysis`` (and its comparison with ``against``; for a suite, beside the published
    data sets ``archives``, :class:`harness.report.archive.Archive`), as blocks."""
    ds = analysis.dataset
    blocks: list = [Text(ds.meta["experiment"]["description"]), Text(_setup(ds))]
    if ds.meta["missing"]:
        blocks.append(Text(f"Missing (named by the experiment but not registered when the data were taken): "
                           f"{', '.join(ds.meta['missing'])}."))
    if analysis.aggregates:  # a suite: pooled views first, then the per-function statistics in one table each
        blocks += _cma_start(ds) + _direct_note(ds)
        blocks += _suite(analysis) + _archive(analysis, archives) + _significance(analysis) + _rankings(analysis)
        blocks += _early_ends(analysis)
        blocks += _results(analysis)
    else:
        blocks += _direct_centre(ds)
        blocks += _results(analysis) + _agreement(analysis) + _significance(analysis) + _rankings(analysis)
        blocks += _early_ends(analysis) + _convergence(analysis) + _fixed_target(analysis)
    if against is not None:
        blocks += _against(analysis, against)
    if not analysis.aggregates:
        blocks += _details(analysis)
    if ds.positions is not None:  # final positions on f0: the structural-bias test
        blocks += _structural_bias(analysis)
    blocks += _reproducibility(analysis, command)
    latex = {"paper-table.tex": tables.latex(_paper_form(analysis), f"{ds.name}: statistics of the best value found",
                                             f"tab:{ds.name}")}
    return Report(ds.name, blocks, latex, timings(analysis))


def _setup(ds: Dataset) -> str:
    e = ds.meta["experiment"]
    budget = "; ".join(f"{k.replace('_', ' ')} {v:,}" for k, v in (("iterations", e["iterations"]), ("max_evals", e["max_evals"]),
                                                                    ("evaluations per dimension", e.get("evals_per_dim"))) if v)
    ok = len(ds.ok())
    fewer = [f"{a['label']} on {len(a['seeds'])} seed{'s' if len(a['seeds']) != 1 else ''} ({tables.seed_range(a['seeds'])})"
             for a in ds.meta["algorithms"] if "seeds" in a]
    fewer = f" Fewer seeds (each run costs more): {'; '.join(fewer)}." if fewer else ""
    fewer += "".join(f" Not run (the optimizer does not support it; not planned, not failed): {line}."
                     for line in ds.not_run_lines())
    return (f"Seeds: {len(e['seeds'])} ({tables.seed_range(e['seeds'])}); population {e['pop_size']}; {budget}.{fewer} "
            f"{ok:,} runs finished, {len(ds.runs) - ok:,} failed. Statistics are over the seeds, of the best value "
            f"each run found.")


#: Where CMA-ES starts on BBOB, ours against COCO's convention (measured: docs/bbob.md, "CMA-ES's start").
CMA_START = (
    "{who} (pycma) start each run, and each restart, from x0 uniform in the box with σ0 = 2.5, a quarter of its "
    "width. COCO's example experiment starts from the box centre (cocoex's initial_solution_proposal, and at a "
    "restart a point triangular about it) with σ0 = 2, which on the classical functions (optimum at the origin) "
    "would be a centre bias. Measured on instances 1–5 of bbob-quick's setup (docs/bbob.md), COCO's setting "
    "raises plain CMA-ES's mean ECDF area from 0.155 to 0.167 (ahead on 38 of the 48 (function, dimension) "
    "blocks) and IPOP-CMA-ES's from 0.160 to 0.171 (37 of 48): read our CMA-ES columns as a little below what "
    "COCO's convention gives.")


def _cma_start(ds: Dataset) -> list:
    """The note on CMA-ES's start for a BBOB suite with a CMA-ES started as ours starts it (x0 uniform)."""
    labels = [a["label"] for a in ds.meta["algorithms"]
              if a["implementation"] == "CMA-ES" and a["params"].get("x0", "uniform") == "uniform"
              and a["params"].get("sigma0") == 0.25]
    bbob = all(p["name"].startswith("bbob_") for p in ds.meta["problems"])
    if not labels or not bbob:
        return []
    return [Text(CMA_START.format(who=" and ".join(labels)))]


#: scipy's DIRECT against the archive's (measured: docs/bbob.md, "scipy's DIRECT beside the archive's DIRECT").
DIRECT_NOTE = (
    "{who} scipy's (Gablonsky's DIRECT 2.0.4) with scipy's defaults, on BBOB's [−5, 5]^D and handed f − f_opt; "
    "its vol_tol = 1e-16 ends most runs well before the budget. The archive's DIRECT (Pošík 2009) is Finkel's "
    "MATLAB DIRECT.m on [−6, 6]^D, which divides fewer rectangles per iteration and ran to the target or 1e5 "
    "evaluations: on 5-D f1 it reaches 1e-8 at 1,897–2,718 evaluations, where scipy's DIRECT stops at 2,397–2,797 "
    "short of it (and with vol_tol = 0 gets there at 4,575–6,564); on 2-D f1 both within 373–495.")


def _direct_note(ds: Dataset) -> list:
    """The note on scipy's DIRECT against the archive's for a BBOB suite that ran it."""
    labels = [a["label"] for a in ds.meta["algorithms"] if a["implementation"] == "DIRECT"]
    if not labels or not all(p["name"].startswith("bbob_") for p in ds.meta["problems"]):
        return []
    return [Text(DIRECT_NOTE.format(who=" and ".join(labels) + (" are" if len(labels) > 1 else " is")))]


def _direct_centre(ds: Dataset) -> list:
    """For scipy's DIRECT on problems whose minimiser is the centre of the box: the note that its first
    evaluation, the centre (the first rectangle's), is their optimum."""
    labels = [a["label"] for a in ds.meta["algorithms"] if a["implementation"] == "DIRECT"]
    at = [p["label"] for p in ds.meta["problems"] if _minimiser_at_centre(p)] if labels else []
    if not at:
        return []
    who = " and ".join(labels)
    plural = len(labels) > 1
    return [Text(f"{who} evaluate{'' if plural else 's'} the centre of the box first (the centre of DIRECT's first "
                 f"rectangle), and on {', '.join(at)} the centre is the minimiser: {'their' if plural else 'its'} "
                 f"first evaluation is the optimum. {'Their' if plural else 'Its'} ranks there, and the mean ranks "
                 f"they enter, say nothing of {'their' if plural else 'its'} search; read "
                 f"{'them' if plural else 'it'} on the other problems.")]


def _minimiser_at_centre(problem: dict) -> bool:
    """Whether the minimiser of a problem of a dataset's meta is the centre of its box (False when unknown)."""
    try:
        built = problems.get(problem["name"], dim=int(problem["dim"]))
    except (LookupError, ValueError):
        return False
    lower, upper = (np.broadcast_to(problem.get(k, getattr(built, k)), built.dim) for k in ("lower", "upper"))
    return built.minimiser is not None and bool(np.array_equal(built.minimiser, 0.5 * (lower + upper)))


def _of_the_paper(ds: Dataset) -> bool:
    """An experiment of the paper's (it has a published table): its report names the paper's figures."""
    return bool(tables.reference_names(ds.meta["experiment"]["reference"]))


def _paper_form(a: Analysis) -> pd.DataFrame:
    return tables.paper_form(a.summary, a.paper, a.dataset.functions, a.algorithms, with_paper=len(a.paper) > 0)


def _results(a: Analysis) -> list:
    blocks = [Heading("Results per function" if a.aggregates else "Results in the paper's form")]
    text = "Mean, std (ddof 1), median and best of the best value found, per function and algorithm."
    if a.aggregates:
        text += (" A BBOB function's value is its precision Δf = f − f_opt of each run's own instance (the run's "
                 "seed), so the statistics are over instances.")
    if len(a.paper):
        text += (" Under our Mean and Std, the published value and log₁₀(ours / paper): 0 is agreement, "
                 "+3 means ours is a thousand times larger; — where the signs differ or a value is 0.")
    blocks += [Text(text + " LaTeX: paper-table.tex."), Table(_paper_form(a))]
    return blocks


def findings() -> list[dict]:
    """What we found behind the cells that disagree with the paper (``harness/report/data/findings.toml``)."""
    with (resources.files("harness.report") / "data" / "findings.toml").open("rb") as fh:
        return tomllib.load(fh)["finding"]


def verdicts(a: Analysis, paper: pd.DataFrame | None = None) -> dict[tuple[str, str], bool]:
    """``(function, algorithm) -> agrees`` for every cell that has a published value in ``paper`` (default:
    the analysis's; see :mod:`harness.report.agreement`)."""
    published = (a.paper if paper is None else paper).set_index(["function", "algorithm"])
    optima = _optima(a.dataset)
    out = {}
    for fn in a.dataset.functions:
        for alg in a.algorithms:
            if (fn, alg) in published.index and (fn, alg) in a.summary.index and a.summary.loc[(fn, alg), "runs"] > 0:
                row = published.loc[(fn, alg)]
                out[fn, alg] = agreement.agrees(a.summary.loc[(fn, alg), "mean"], row["mean"], row["std"], optima.get(fn))[0]
    return out


def _agreement(a: Analysis) -> list:
    if not len(a.paper):
        return []
    cells = verdicts(a)
    if not cells:
        return []
    blocks = [Heading("Agreement with the paper"), Text(
        "✓ where our mean agrees in regime with the published one: below 1e-10 (optimum 0), log₁₀(ours) within a "
        "factor of two of log₁₀(paper), since such means are ruled by the worst seed; elsewhere |ours − paper| within "
        "the larger of the published std and 10 % of |paper − f*| (a factor of 10 either way where f* = 0), never "
        "tighter than the 4 decimals the paper printed. ✗ marks a miss; each is explained below where we found why.")]
    algorithms = [alg for alg in a.algorithms if any(k[1] == alg for k in cells)]
    functions = [fn for fn in a.dataset.functions if any(k[0] == fn for k in cells)]
    rows = [[("✓" if cells[fn, alg] else "✗") if (fn, alg) in cells else tables.MISSING for alg in algorithms]
            for fn in functions]
    rows.append([f"{sum(cells[k] for k in cells if k[1] == alg)}/{sum(1 for k in cells if k[1] == alg)}"
                 for alg in algorithms])
    blocks.append(Table(pd.DataFrame(rows, index=pd.Index(functions + ["agree"], name="function"), columns=algorithms)))
    misses = {k for k, ok in cells.items() if not ok}
    explained = set()
    for finding in findings():
        if a.dataset.name not in finding["experiments"]:
            continue
        mine = sorted((k for k in misses - explained if k[0] in finding["functions"]
                       and ("*" in finding["algorithms"] or k[1] in finding["algorithms"]
                            or a.dataset.readings[k[1]] in finding["algorithms"])),
                      key=lambda k: (a.dataset.functions.index(k[0]), algorithms.index(k[1])))
        if not mine:
            continue
        explained.update(mine)
        where = ", ".join(f"{fn} {alg}" for fn, alg in mine)
        blocks += [Heading(finding["title"], level=3),
                   Text(" ".join(finding["text"].split()) + f" Cells: {where}. Evidence: `beetlebench report "
                        f"{finding['evidence']}`.")]
    rest = sorted(misses - explained, key=lambda k: (a.dataset.functions.index(k[0]), algorithms.index(k[1])))
    if rest:
        blocks.append(Text("Misses not explained yet: " + ", ".join(f"{fn} {alg}" for fn, alg in rest) + "."))
    return blocks + _agreement_per_reading(a)


def _agreement_per_reading(a: Analysis) -> list:
    """With several published tables, or columns that are readings of a published algorithm: how many
    functions each of ours agrees on with that algorithm in each table."""
    names = tables.reference_names(a.dataset.meta["experiment"]["reference"])
    readings = a.dataset.readings
    if len(names) < 2 and all(label == column for label, column in readings.items()):
        return []
    per_table = [verdicts(a, tables.published(name, readings)) for name in names]
    rows = {}
    for label in a.algorithms:
        cells = [readings[label]]
        for cells_of_table in per_table:
            mine = [ok for (_, alg), ok in cells_of_table.items() if alg == label]
            cells.append(f"{sum(mine)}/{len(mine)}" if mine else tables.MISSING)
        rows[label] = cells
    frame = pd.DataFrame.from_dict(rows, orient="index", columns=["reads"] + [n.removesuffix(".csv") for n in names])
    frame.index.name = "algorithm"
    return [Heading("Agreement per reading", level=3), Text(
        "Functions on which each column's mean agrees with the published algorithm it reads (the same rule), in "
        "each published table."), Table(frame)]


def _significance(a: Analysis) -> list:
    blocks = [Heading(f"Significance against {a.reference}")]
    if a.comparisons.empty:
        if a.reference in a.algorithms:
            return blocks + [Text(f"No test: {a.reference} is the only algorithm with runs here (to test it against "
                                  "committed algorithms, `beetlebench assess` runs it on a committed experiment's setup "
                                  "and joins their runs).")]
        return blocks + [Text(f"No test: {a.reference} has no runs here (choose another with --reference).")]
    floor = (f" A Δf below COCO's final precision {anytime.FINAL} counts as {anytime.FINAL}: "
             "below the final target runs are tied." if anytime.is_suite(a.dataset) else "")
    blocks.append(Text(
        f"Per function, each algorithm's final values against {a.reference}'s: two-sided Wilcoxon rank-sum test "
        f"(independent seeds), Holm-corrected over the algorithms of that function, at α = {stats.ALPHA}. "
        f"+ : significantly better than {a.reference} (lower values), − : significantly worse, = : no significant "
        f"difference. The number is Vargha and Delaney's A, the probability that a run of the algorithm ends "
        f"lower than a run of {a.reference} (0.5: even; Cliff's δ = 2A − 1). The last row counts +/=/− over functions."
        + floor))
    return blocks + [Table(tables.significance(a.comparisons, a.dataset.functions, a.algorithms))]


def _rankings(a: Analysis) -> list:
    paper = _of_the_paper(a.dataset)
    board = a.board
    blocks = [Heading("Rankings (Figs 7 and 9)" if paper else "Rankings")]
    if board.values.empty:
        return blocks + [Text("No function has runs of every algorithm.")]
    dropped = [f for f in a.dataset.functions if f not in board.values.index]
    if board.higher_is_better:
        text = (f"Each (function, dimension) ranks the algorithms by the area under their runtime ECDF (1 = best, ties "
                f"share the average rank), COCO's anytime measure: the fraction of (run, target) pairs reached, "
                f"integrated over log₁₀(evaluations / D) from 0 to log₁₀(budget / D) and divided by that length (1 = "
                f"every target within D evaluations, 0 = none ever), so every target and every budget counts and a "
                f"run that stops early reaches nothing more. Not the mean Δf: one outlier instance decides it, and "
                f"below the final precision {anytime.FINAL} it orders runs by noise (here they tie). "
                f"{len(board.values)} problems.")
        if board.off:
            text += (" Not ranked, because they ran fewer instances or problems than the others (on BBOB an instance "
                     "is another problem: another optimum, rotation and f_opt, so a mean over fewer instances is over "
                     "other problems; their runs are in the ECDFs and the per-function statistics): "
                     + "; ".join(f"{alg} on {why}" for alg, why in board.off.items()) + ".")
        if dropped:
            text += f" Left out (a ranked algorithm lacks an instance there): {', '.join(dropped)}."
    else:
        text = (f"Each function ranks the algorithms by their mean best value (1 = best, ties share the average rank); "
                f"{len(board.values)} functions.")
        if board.off:
            text += (" Not ranked, because they do not run every function (the ranking is over the functions every "
                     "ranked algorithm ran; their runs are in the per-function statistics): "
                     + "; ".join(f"{alg} on {why}" for alg, why in board.off.items()) + ".")
        if dropped:
            text += f" Left out (not every algorithm has runs): {', '.join(dropped)}."
    blocks.append(Text(text))
    ranked = [alg for alg in a.algorithms if alg in board.values.columns]
    mean_rank = a.rank_table.mean(axis=0).sort_values(kind="stable")
    if a.friedman is not None:
        f = a.friedman
        blocks.append(Text(
            f"Friedman test (Demšar 2006): χ²_F = {f.statistic:.2f}, p = {f.pvalue:.3g} over N = {f.n_functions} "
            f"functions and k = {len(f.mean_ranks)} algorithms. Nemenyi post-hoc: mean ranks closer than the critical "
            f"difference CD = {f.critical_difference:.2f} (α = {f.alpha}) are not significantly different."))
        blocks.append(Table(tables.mean_ranks(f, board.values.mean() if board.column else None, board.column)))
    else:
        blocks.append(Text("The Friedman test needs at least 3 algorithms and 2 functions; mean ranks only."))
    caption = "Mean rank per algorithm over the functions" + (" (the paper's Figs 7 and 9)." if paper else ".")
    blocks.append(Figure("ranks", caption, lambda: figures.mean_ranks(mean_rank, ranked, a.dataset.name)))
    blocks.append(Figure("rank-map", "Rank of every algorithm on every function.", lambda: figures.rank_map(a.rank_table)))
    if a.friedman is not None:
        blocks.append(Figure("critical-difference", "Critical-difference diagram: algorithms joined by a bar are not "
                             "significantly different (Nemenyi).", lambda: figures.critical_differences(a.friedman, ranked)))
        pairs = tables.nemenyi_pairs(a.friedman)
        blocks.append(Text("Pairs Nemenyi's test tells apart at α = " + f"{a.friedman.alpha}: "
                           + ("; ".join(pairs) if pairs else "none") + "."))
    return blocks


def _early_ends(a: Analysis) -> list:
    """Where runs end before their budget: how many, their evaluations, and why as far as the data tell."""
    if a.early.empty:
        return []
    return [Heading("Runs that end before their budget", 3), Text(
        "These algorithms' runs stop before spending the evaluations they were given (the other algorithms' runs "
        f"spend them all). A run that ended early without reaching the final target f* + {anytime.FINAL} ended by "
        "the library's own termination (pycma's, for CMA-ES: the store keeps no stop reason, so this is read from "
        "the run's evaluations used and its best value); one that had reached it may have been stopped there too. "
        "Every ranking and test here compares what the runs reached: a run that stopped early reaches nothing "
        "more, so no algorithm is credited with the budget it did not use. Its curves stop where its runs stop "
        "(× where half of them had)."), Table(a.early)]


def _optima(ds: Dataset) -> dict:
    return {label: p["optimum"] for label, p in ds.problems.items()}


def _convergence(a: Analysis) -> list:
    ds, algs = a.dataset, a.algorithms
    heading = "Convergence (Figs 6 and 8)" if _of_the_paper(ds) else "Convergence"
    if not a.curves:
        return [Heading(heading), Text("No finished runs.")]
    common = ("Median best-so-far over the seeds with the interquartile band, minus f* where f* is known; log scale "
              "where the values span more than two decades, values of 0 drawn on the bottom edge. A curve stops where "
              "the last of its runs stopped (× where half of them had, when earlier).")
    return [
        Heading(heading),
        Figure("convergence-iterations", f"Against iterations, as the paper draws them. {common}",
               lambda: figures.convergence(a.curves, ds.functions, algs, _optima(ds), axis="iterations")),
        Figure("convergence-evaluations", f"Against evaluations, the fair axis when algorithms spend different "
               f"evaluations per iteration (median evaluations per run in the legend). {common}",
               lambda: figures.convergence(a.curves, ds.functions, algs, _optima(ds), axis="evaluations",
                                           evals_used=a.evals_median)),
        Text("Evaluations per run, over all functions (the wall times, which change from machine to machine and "
             "run to run, are in [timings.md](timings.md)):"),
        Table(tables.evaluations(ds.runs, algs)),
    ]


def _fixed_target(a: Analysis) -> list:
    blocks = [Heading("Fixed-target views")]
    if not a.runtimes:
        return blocks + [Text("No function with a known f* has runs.")]
    ladder = a.dataset.ladder
    ds, algs = a.dataset, a.algorithms
    blocks.append(Text(
        f"Targets f* + Δ for Δ = 10^{math.log10(ladder[0]):g} … 10^{math.log10(ladder[-1]):g} ({len(ladder)} targets, "
        f"half a decade apart). A run's runtime to a target is {fixed_target.DEFINITIONS[ds.runtime_kind]}. ECDF: the fraction of (run, target) pairs reached within a budget (x: where "
        f"an algorithm's runs stop, × at the median of their evaluations used, as cocopp marks it; each curve is "
        f"labelled at its right end). ERT: evaluations spent by all runs until they reached the target or stopped, "
        f"divided by the runs that reached it (Hansen et al., COCO)."))
    blocks.append(Figure("ecdf", "Empirical cumulative distribution of the runtimes to the targets, per function and "
                         "pooled over all functions.",
                         lambda: figures.runtime_ecdf(a.runtimes, a.evals_used, ds.functions, algs)))
    blocks.append(Figure("ert", "Expected running time to each target; targets no run reached are left out.",
                         lambda: figures.expected_runtimes(a.erts, ladder, ds.functions, algs)))
    blocks.append(Text("ERT in evaluations (successful runs / runs) at two targets:"))
    blocks.append(Table(tables.expected_runtimes(a.erts, a.successes, a.run_counts, ladder, ERT_TARGETS, ds.functions, algs)))
    return blocks


SUITE_BUDGETS = (10, 100)  # budgets × D tabulated beside the whole budget
SUITE_ERT_TARGETS = (1.0, 1e-5)  # target distances of the pooled ERT table


def _suite(a: Analysis) -> list:
    """COCO's view of a suite: runtime ECDFs pooled per dimension and function group (:mod:`harness.report.groups`)."""
    ladder, algs = a.dataset.ladder, a.algorithms
    return [
        Heading("Runtime distributions per function group"),
        Text(f"COCO's aggregated view: for each dimension and function group, the fraction of (run, target) pairs "
             f"reached within a budget of evaluations, x = evaluations / D, each function of the group weighing the "
             f"same. Targets f_opt + Δ for Δ = 10^{math.log10(ladder[0]):g} … 10^{math.log10(ladder[-1]):g} "
             f"({len(ladder)} targets); a run's runtime to a target is {fixed_target.DEFINITIONS[a.dataset.runtime_kind]}. Unlike cocopp, no restarts are simulated from unsuccessful runs, so "
             f"a curve ends where the last of its runs stopped; × marks the median of its runs' evaluations used "
             f"(cocopp's marker), left of the end where runs stop early. Each curve is labelled at its right end, "
             f"the labels in the order of the curves' final heights. Per-function convergence plots are left out for a suite; the "
             f"per-function statistics follow, and the full traces are in the canonical data."),
        Figure("ecdf-groups", "Runtime ECDFs pooled per function group (columns) and dimension (rows).",
               lambda: figures.group_ecdfs(a.aggregates, algs)),
        Text("Fraction of (run, target) pairs reached within " + ", ".join(f"{b}·D" for b in SUITE_BUDGETS)
             + " evaluations and within the whole budget; the best of each row in bold:"),
        Table(tables.group_fractions(a.aggregates, algs, SUITE_BUDGETS)),
        Text("Expected running time pooled over each group's functions, in evaluations / D (runs that reached the "
             "target / runs), at " + " and ".join(f"Δ = {d:g}" for d in SUITE_ERT_TARGETS) + ":"),
        Table(tables.group_erts(a.aggregates, ladder, SUITE_ERT_TARGETS, algs)),
    ]


def _archive(a: Analysis, archives) -> list:
    """COCO's published data sets beside the suite's runs (:mod:`harness.report.archive`); nothing without them."""
    return archive.section(archives, a, budgets=SUITE_BUDGETS, ert_targets=SUITE_ERT_TARGETS)


def _against(a: Analysis, b: Analysis) -> list:
    """How this experiment's results compare with ``b``'s, function by function (a variant to its base)."""
    here, there = a.dataset, b.dataset
    pairs = {fn: (p["base"] or fn) for fn, p in here.problems.items() if (p["base"] or fn) in there.problems}
    algs = [x for x in a.algorithms if x in b.algorithms]
    blocks = [Heading(f"Against {there.name}")]
    if not pairs or not algs:
        missing = " and ".join(w for w, empty in (("function", not pairs), ("algorithm", not algs)) if empty)
        return blocks + [Text(f"No {missing} in common with {there.name}"
                              + (" (to place a new algorithm among its algorithms, `beetlebench assess`)." if pairs
                                 else "."))]
    blocks.append(Text(
        f"Each function here beside its counterpart in {there.name} ({there.meta['experiment']['description']}): "
        f"our Mean and Std, theirs, and log₁₀(here / there)."))
    theirs = b.summary.reset_index()
    theirs = theirs[theirs["function"].isin(pairs.values())]
    theirs = theirs.assign(function=theirs["function"].map({v: k for k, v in pairs.items()}))
    form = tables.paper_form(a.summary, theirs, list(pairs), algs, with_paper=True, source=there.name)
    blocks.append(Table(form.loc[form.index.get_level_values("statistic").str.contains("Mean|Std|log", regex=True)]))
    mine = a.means.reindex(columns=algs).loc[lambda t: t.index.isin(list(pairs))].dropna()
    other = b.means.reindex(columns=algs).loc[lambda t: t.index.isin(list(pairs.values()))].dropna()
    if len(mine) and len(other):
        ranks = pd.DataFrame({f"mean rank here ({len(mine)} functions)": stats.ranks(mine).mean(),
                              f"mean rank in {there.name} ({len(other)} functions)": stats.ranks(other).mean()})
        ranks = ranks.sort_values(ranks.columns[0], kind="stable").map(lambda v: f"{v:.2f}")
        ranks.index.name = "algorithm"
        blocks += [Text("Mean ranks (by mean best value) over the functions the two have in common:"), Table(ranks)]
    if not a.comparisons.empty and not b.comparisons.empty:
        counts = pd.DataFrame({"here": _tally_text(a.comparisons[a.comparisons["function"].isin(list(pairs))]),
                               there.name: _tally_text(b.comparisons[b.comparisons["function"].isin(list(pairs.values()))])})
        counts.index.name = f"+ / = / − against {a.reference}"
        blocks += [Table(counts.dropna())]
    return blocks


def _tally_text(comparisons: pd.DataFrame) -> pd.Series:
    counts = stats.tally(comparisons)
    return pd.Series({alg: "/".join(str(int(v)) for v in row) for alg, row in counts.iterrows()}, dtype="object")


def _details(a: Analysis) -> list:
    ds = a.dataset
    labels = ds.algorithms + ds.meta["missing"]
    blocks = [Heading("Per function")]
    for fn in ds.functions:
        p = ds.problems[fn]
        title = f"{fn} — {p['title']}" if p["title"] else fn
        optimum = f"f* = {p['optimum']!r}" if p["optimum"] is not None else "f* unknown"
        blocks += [Heading(title, 3), Text(f"Dimension {p['dim']}; {optimum}."),
                   Table(tables.details(a.summary, a.paper, a.comparisons, fn, labels, set(ds.meta["missing"])))]
    return blocks


def _reproducibility(a: Analysis, command: str) -> list:
    ds = a.dataset
    e = ds.meta["experiment"]
    algorithms = pd.DataFrame(
        [[x["name"], x["implementation"], x["version"], json.dumps(x["params"], sort_keys=True, separators=(",", ":"))]
         for x in ds.meta["algorithms"]],
        index=pd.Index([x["label"] for x in ds.meta["algorithms"]], name="algorithm"),
        columns=["registered as", "implementation", "code version", "parameters"])
    recorded = pd.DataFrame([json.loads(v) for v in ds.meta["versions"]]) if ds.meta["versions"] else pd.DataFrame()
    blocks = [
        Heading("Reproducibility"),
        Text(f"Experiment {e['name']!r}; seeds {tables.seed_range(e['seeds'])}; population {e['pop_size']}; "
             f"iterations {e['iterations']}; max_evals {e['max_evals']}"
             + (f" (evals_per_dim {e['evals_per_dim']})" if e.get("evals_per_dim") else "")
             + f"; published values: {e['reference'] or 'none'}."),
        Text("Algorithms as run (the code version is part of every run's key in the store):"),
        Table(algorithms),
        Text("Package versions the runs recorded:"),
        Table(recorded.rename_axis("record").astype(str)) if len(recorded) else Text("none recorded"),
        Text("The machine the data were taken on and the run times: [timings.md](timings.md). The numbers do not "
             "depend on them: the numerics profile each run recorded (above) is part of its key."),
        Text("Report built with: " + ", ".join(f"{p} {v}" for p, v in _report_versions().items()) + "."),
    ]
    if command:
        blocks.append(Text(f"Rebuild this report: {command}"))
    blocks += [Text("The experiment file:"), Code(e["source"].strip(), "toml")]
    return blocks


def timings(a: Analysis) -> list:
    """What the run of the data measured, kept apart from the report: it changes with every run."""
    ds = a.dataset
    machine = ds.meta["machine"]
    return [Text("The wall times of the runs behind the report: they change from machine to machine and run to run, "
                 "so they are kept out of index.md (whose content is the same bits on any machine of the numerics "
                 "profile)."),
            Text(f"Machine: {machine['platform']}; {machine['cpu']}; {machine['cpus']} CPUs. "
                 f"Total run time {ds.ok()['wall_s'].sum():,.1f} s."),
            Table(tables.wall_times(ds.runs, a.algorithms))]


def _report_versions() -> dict[str, str]:
    out = {"python": platform.python_version()}
    for package in REPORT_PACKAGES:
        try:
            out[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            out[package] = "not installed"
    return out


def _structural_bias(a: Analysis) -> list:
    """The BIAS toolbox's per-coordinate test of the final positions on f0 (:mod:`harness.report.structural_bias`)."""
    return structural_bias.section(a.dataset)
