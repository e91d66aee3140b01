"""The leaderboard of every committed experiment: ``reports/index.md`` and ``reports/index.html``.

One page over the canonical data in ``results/`` (nothing is run): for each experiment, the Friedman
mean ranks of its algorithms over its problems with Nemenyi's critical difference (Demšar 2006), the
algorithms whose mean rank is within the critical difference of the first (not significantly worse
than it at α = 0.05), and the best algorithm of each function group, by mean rank over that group's
problems. What is ranked is what the experiment's own report ranks:

- a benchmark experiment of the paper's kind: each algorithm's mean best value per problem; the
  groups are the paper's three classes of Table 1 (:data:`problems.classical.TABLE1_GROUPS`; a variant
  such as ``f1-shifted`` joins its base's);
- a suite (BBOB) experiment: the area under each algorithm's runtime ECDF per (function, dimension)
  (:mod:`harness.report.anytime`: COCO's anytime measure, higher is better), an algorithm with fewer
  instances than the others kept off the ranking and named; the groups are BBOB's five, pooled over
  dimensions;
- a trajectory experiment: each controller's median over seeds of its mean receding-horizon
  objective per scenario (the cost every controller minimises); a block is a scenario, and each
  scenario is its own group.

``beetlebench leaderboard`` writes it (:func:`document` rendered); :func:`build` is the same page as data (:class:`Board` per
experiment), and the rebuilt page is the committed one byte for byte (``tests/test_leaderboard.py``).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pandas as pd

from harness.report import anytime, archive, canonical, stats, tables
from harness.report.render import Heading, Report, Table, Text
from problems.classical import TABLE1_GROUPS

RESULTS = canonical.DEFAULT_ROOT
ALL = "all problems"  # the group of a problem that belongs to none


@dataclasses.dataclass(frozen=True)
class Board:
    """One experiment's leaderboard: a block x algorithm table of values and its Friedman test."""

    name: str
    description: str
    kind: str  # "benchmark" or "trajectory"
    measure: str  # what a cell of ``values`` is, in words
    values: pd.DataFrame  # block x algorithm, complete rows only
    groups: dict[str, list[str]]  # group -> its blocks, in the table's order
    friedman: stats.Friedman | None  # None with fewer than 3 algorithms or 2 blocks
    higher_is_better: bool = False  # True for a score (the ECDF area), False for a value to minimise
    off: dict[str, str] = dataclasses.field(default_factory=dict)  # algorithm kept off the ranking -> why
    column: str | None = None  # the page's name of each algorithm's mean value (None: values of unlike scales)

    @property
    def minimised(self) -> pd.DataFrame:
        """``values`` oriented so that lower is better (what the ranks are of)."""
        return -self.values if self.higher_is_better else self.values

    @property
    def first(self) -> str:
        """The algorithm with the lowest mean rank (ties: the experiment's order)."""
        return self.friedman.mean_ranks.index[0] if self.friedman else self.minimised.mean().idxmin()


def group_of(problem: dict) -> str:
    """A problem's group on the leaderboard: its suite's (BBOB's five), else its Table 1 class."""
    return problem.get("group") or TABLE1_GROUPS.get(problem.get("base") or problem["name"], ALL)


def _groups(blocks, group) -> dict[str, list[str]]:
    out: dict[str, list[str]] = {}
    for block in blocks:
        out.setdefault(group(block), []).append(block)
    return out


def make(name, description, kind, measure, values, groups, *, higher_is_better=False, off=None, column=None) -> Board:
    """A board of a block x algorithm table (rows with a gap dropped; values to minimise unless
    ``higher_is_better``), its groups, the algorithms kept ``off`` it (algorithm -> why) and the name of the
    page's column of mean values (``column``; none by default)."""
    values = values.dropna(axis=0, how="any")
    groups = {g: [b for b in blocks if b in values.index] for g, blocks in groups.items()}
    ranked = -values if higher_is_better else values
    friedman = stats.friedman(ranked) if values.shape[1] >= 3 and values.shape[0] >= 2 else None
    return Board(name, description, kind, measure, values, {g: b for g, b in groups.items() if b}, friedman,
                 higher_is_better, dict(off or {}), column)


#: What a suite's board ranks, in words (the page and the reports say it).
AREA = ("area under the runtime ECDF per (function, dimension), over log10(evaluations / D) from 0 to "
        "log10(budget / D), normalised (1 = every target within D evaluations; higher is better)")


def benchmark_board(dataset: canonical.Dataset) -> Board:
    """The leaderboard of a benchmark experiment's dataset: a suite's (BBOB) by the ECDF area
    (:func:`harness.report.anytime.areas`, algorithms with fewer instances off it), any other's by the
    mean best value per problem (:func:`harness.report.tables.mean_table`)."""
    problems = dataset.problems
    description = dataset.meta["experiment"]["description"]
    off = not_run(dataset)
    if anytime.is_suite(dataset):
        areas = anytime.areas(dataset)
        every = len(set().union(*anytime.instances(dataset).values()))
        fewer = {alg: f"{len(seeds)} of {every} instances ({tables.seed_range(seeds)})"
                 for alg, seeds in anytime.fewer_instances(dataset).items()}
        off = {alg: " and ".join(why[alg] for why in (fewer, off) if alg in why) for alg in {**fewer, **off}}
        groups = _groups(areas.index, lambda label: group_of(problems[label]))
        return make(dataset.name, description, "benchmark", AREA, areas, groups, higher_is_better=True, off=off,
                    column="mean ECDF area")
    summary = tables.summarise(dataset.runs)
    present = set(summary.index.get_level_values("algorithm")[summary["runs"] > 0])
    means = tables.mean_table(summary, dataset.functions, [a for a in dataset.algorithms if a in present and a not in off])
    groups = _groups(means.index, lambda label: group_of(problems[label]))
    return make(dataset.name, description, "benchmark", "mean best value per problem", means, groups, off=off)


def not_run(dataset: canonical.Dataset) -> dict[str, str]:
    """``{algorithm: why it is off the board}`` of those that do not run some problems (``Dataset.not_run``):
    the board ranks the blocks every ranked algorithm ran, so one of them would take the others' blocks
    away; kept off, as an algorithm with fewer instances is on a suite."""
    lines = dict(zip(dataset.not_run, dataset.not_run_lines()))
    return {alg: f"{len(dataset.functions) - len(problems)} of {len(dataset.functions)} problems "
                 f"({lines[alg].removeprefix(f'{alg} ')})"
            for alg, problems in dataset.not_run.items()}


def read(folder: Path) -> Board:
    """The leaderboard of the benchmark canonical data in ``folder``."""
    return benchmark_board(canonical.read(folder))


#: The leaderboard reader of each kind of canonical data, by the format its meta.json records. The
#: trajectory wing adds its own (:data:`harness.trajectory.report.READERS`: the report wing does not
#: import the trajectory wing).
READERS = {canonical.FORMAT: read}


def build(results: Path = RESULTS, readers=None) -> list[Board]:
    """Every experiment with canonical data under ``results``, by name, each read by the reader of its
    format (``readers``, default :data:`READERS`)."""
    readers = READERS if readers is None else readers
    boards = []
    for folder in folders(results):
        reader = readers.get(canonical.format_of(folder), read)  # an unknown format: the benchmark reader names it
        boards.append(reader(folder))
    return boards


def folders(results: Path = RESULTS) -> list[Path]:
    """The folders of canonical data under ``results`` that are ranked, by name (the boards' order)."""
    found = sorted(p for p in Path(results).iterdir() if (p / "meta.json").is_file())
    if not found:
        raise canonical.CanonicalError(f"no canonical data under {results} (expected results/NAME/meta.json)")
    return [p for p in found if p.name not in unranked(results)]


def unranked(results: Path = RESULTS) -> list[str]:
    """Experiments under ``results`` that are not ranked: those whose runs are final positions on noise
    (``positions.parquet``: the structural-bias test reads them; their values rank nothing)."""
    return sorted(p.name for p in Path(results).iterdir() if (p / canonical.POSITIONS).is_file())


# -- the page ------------------------------------------------------------------------------------------


def ranking(board: Board) -> pd.DataFrame:
    """Place, mean rank and whether each algorithm is within the critical difference of the first."""
    f = board.friedman
    if f is None:
        return pd.DataFrame({"mean value": board.values.mean().map(lambda v: f"{v:.4g}")})
    best = f.mean_ranks.iloc[0]
    frame = pd.DataFrame({
        "place": range(1, len(f.mean_ranks) + 1),
        "algorithm": f.mean_ranks.index,
        "mean rank": [f"{r:.2f}" for r in f.mean_ranks],
        "within CD of the first": ["yes" if r - best <= f.critical_difference else "" for r in f.mean_ranks],
    })
    if board.column:
        frame[board.column] = [f"{board.values[a].mean():.3f}" for a in f.mean_ranks.index]
    return frame.set_index("place")


def best_per_group(board: Board) -> pd.DataFrame:
    """Per group: its size, the algorithm(s) with the lowest mean rank over its blocks, and that rank."""
    rows = []
    for group, blocks in board.groups.items():
        mean_ranks = stats.ranks(board.minimised.loc[blocks]).mean(axis=0)
        low = mean_ranks.min()
        rows.append({"group": group, "problems": len(blocks),
                     "best": ", ".join(a for a in mean_ranks.index if mean_ranks[a] == low),
                     "its mean rank": f"{low:.2f}"})
    return pd.DataFrame(rows).set_index("group")


def _summary(boards: list[Board]) -> pd.DataFrame:
    rows = []
    for b in boards:
        f = b.friedman
        rows.append({"experiment": f"[{b.name}]({b.name}/index.md)", "kind": b.kind,
                     "algorithms": b.values.shape[1], "blocks": b.values.shape[0], "first": b.first,
                     "its mean rank": f"{f.mean_ranks.iloc[0]:.2f}" if f else "—",
                     "CD": f"{f.critical_difference:.2f}" if f else "—",
                     "Friedman p": f"{f.pvalue:.1e}" if f else "—"})
    return pd.DataFrame(rows).set_index("experiment")


def repeats(boards: list[Board]) -> dict[str, str]:
    """The boards that rank exactly an earlier board's numbers (the same algorithms, blocks and values: the
    same runs, as ``paper-trajectory-fullgap``'s closed loops are ``paper-trajectory``'s), by name -> the
    earlier board's name."""
    out: dict[str, str] = {}
    for i, b in enumerate(boards):
        for a in boards[:i]:
            if a.name not in out and a.kind == b.kind and a.values.equals(b.values):
                out[b.name] = a.name
                break
    return out


def document(boards: list[Board], command: str = "beetlebench leaderboard", unranked=(), notes=(),
             beside=()) -> Report:
    """The page: a summary line per experiment, then each experiment's ranking and best per group; a board
    that repeats an earlier one's numbers (:func:`repeats`) named once instead, the experiments not
    ranked (:func:`unranked`) named, ``notes`` (where guests from a store joined) and ``beside``
    (COCO's published data sets beside the BBOB boards: :func:`archive_lines`)."""
    same = repeats(boards)
    boards = [b for b in boards if b.name not in same]
    blocks = [
        Text("Every committed experiment (its canonical data in `results/`), ranked as its own report ranks it: "
             "Friedman mean ranks over the experiment's problems (1 = best; ties averaged) with Nemenyi's critical "
             f"difference (CD, α = {stats.ALPHA}): an algorithm whose mean rank is within CD of the first is not "
             "significantly worse than it. A benchmark of the paper's kind ranks each algorithm's mean best value per "
             "problem. A BBOB experiment ranks, per (function, dimension), the area under each algorithm's runtime "
             "ECDF over log-budget (COCO's anytime measure: the fraction of (run, target) pairs reached, integrated "
             "over log₁₀(evaluations / D) up to the budget; 1 = every target within D evaluations), not its mean Δf, "
             "which one outlier instance decides and which orders runs below the final precision 1e-8 by noise; "
             "an algorithm that ran fewer instances is kept off its ranking and named (an instance is another "
             "problem). A trajectory experiment "
             "ranks each controller's median objective per scenario. The best of a group is the lowest mean rank "
             "over that group's problems alone (no test). Each experiment's report has the per-problem tests "
             "(Wilcoxon rank-sum with Holm's correction and the A effect size)."),
        Table(_summary(boards)),
    ]
    for b in boards:
        blocks.append(Heading(b.name))
        f = b.friedman
        description = b.description.rstrip(". ")
        text = f"{description}. Ranked: {b.measure}, over {b.values.shape[0]} blocks. "
        text += (f"Friedman χ² = {f.statistic:.1f}, p = {f.pvalue:.1e}; CD = {f.critical_difference:.2f}. "
                 if f else "Too few algorithms or problems for the Friedman test; mean values shown. ")
        if b.off:
            text += ("Not ranked (fewer instances or problems than the others): "
                     + "; ".join(f"{alg} on {why}" for alg, why in b.off.items()) + ". ")
        blocks += [Text(text + f"Report: [{b.name}/index.md]({b.name}/index.md)."), Table(ranking(b))]
        if len(b.groups) > 1 or ALL not in b.groups:
            blocks.append(Table(best_per_group(b)))
    if same:
        blocks.append(Text("Not repeated: " + "; ".join(f"[{n}]({n}/index.md) ranks the numbers of {first} (the same "
                                                        f"runs; its report has what differs)" for n, first in same.items())
                           + "."))
    if unranked:
        blocks.append(Text(f"Not ranked: {', '.join(f'[{n}]({n}/index.md)' for n in unranked)} (final positions on "
                           "a noise objective, for the structural-bias test of its report; their values rank nothing)."))
    if notes:
        blocks += [Heading("From the store"), Text("; ".join(notes) + ".")]
    if beside:
        blocks += [Heading("Beside COCO's data archive"),
                   Text("Published data sets read with cocopp, cut at each experiment's budget, each one's mean ECDF "
                        "area over the board's blocks (the column the BBOB rankings show). Not ranked: other "
                        "instances and another implementation. " + "; ".join(beside) + ".")]
    blocks.append(Text(f"Rebuild this page: `{command}` (from `results/`; nothing is run)."))
    return Report("beetlebench: the leaderboard of every committed experiment", blocks, {})


def archive_lines(boards: list[Board], results: Path, sources) -> list[str]:
    """For each BBOB board, each of COCO's data sets ``sources`` (:func:`harness.report.archive.beside`,
    every one read and checked first) with its mean ECDF area over the board's blocks."""
    lines = []
    for board in boards:
        folder = Path(results) / board.name
        if not board.higher_is_better or not (folder / "meta.json").is_file():
            continue
        dataset = canonical.read(folder)
        areas = archive.areas(archive.beside(sources, dataset), dataset).reindex(board.values.index)
        lines += [f"{board.name}: {label} {areas[label].mean():.3f} over {int(areas[label].notna().sum())} of "
                  f"{len(areas)} blocks (the first, {board.first}, {board.values[board.first].mean():.3f})"
                  for label in areas.columns]
    if not lines:
        raise archive.ArchiveError("--archive puts COCO's data beside a BBOB board, and no committed experiment is one")
    return lines
