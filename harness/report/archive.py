"""COCO's data archive beside our runs: published BBOB data sets, read by cocopp, on our targets and budget.

COCO's data archive (``numbbo/data-archive``; ``cocopp.archives.bbob``) holds the BBOB runs of some 270
algorithms published since 2009, each as one ``.tgz`` of COCO's data format (``bbobexp_fN.info`` indexes,
``.dat``/``.tdat`` rows). :func:`read` takes such a file or folder, or an archive name that cocopp resolves
(``2009/DIRECT_posik``; cocopp downloads it into ``~/.cocopp``), and reads it with **cocopp's own reader**:
``cocopp.findfiles.main`` lists the index files, ``cocopp.pproc.DataSetList`` reads them, and every
runtime is ``DataSet.detEvals``'s. Nothing here parses COCO's files; a ``.tgz`` is only unpacked (Python's
``tarfile``, into a temporary folder, so a read-only file is read where it is).

What a report needs of it is what it needs of our runs (:class:`Archive.runs`): per (function, dimension)
each run's runtimes to our target ladder, ``(R, K)`` with ``inf`` where never reached, and each run's
evaluations used, ``(R,)`` — shaped as ``Analysis.runtimes`` and ``Analysis.evals_used``, so
:func:`harness.report.groups.aggregate`, the fraction and aRT tables and :func:`figures.group_ecdfs` take
them unchanged — **cut at the budget we ran**: a run longer than ours counts what it had reached by our
budget (a runtime beyond it is ``inf``, its evaluations used are our budget); a shorter one keeps its own
end, so its curve ends there and × marks it, as cocopp marks where runs end.

How the two sides' definitions meet (what ``tests/test_archive.py`` checks against cocopp):

- **Targets.** cocopp aligns a data set's runs at Δ = 10^(i/5) (``readalign.HMultiReader``:
  ``numpy.power(10, i / 5)``, the bbob testbed's ``number_of_points``) and ``detEvals(Δ)`` reads the
  first row whose Δ is not above the target. Our ladder, ``10 ** linspace(2, -8, 51)``, differs from that
  grid in the last bit at 26 of COCO's 51 targets, each time below it, so handing our Δ to ``detEvals``
  would read those targets a fifth of a decade too hard. :func:`grid` snaps a Δ of the grid to cocopp's
  own value (a Δ between grid points, as a half-decade ladder's 10^-0.5, is read at the next grid point
  below: the data hold nothing finer). cocopp's own ECDF targets (``10 ** arange(2, -8.2, -0.2)``) are
  above the grid, so they read the same rows as ours.
- **Runtime.** COCO's runtime to a target is the evaluation at which it was first reached (the ``.dat``
  row); so is ours, where the run recorded its first hits (:mod:`harness.report.fixed_target`; data
  made before they were count the end of the first *iteration* that reached it, up to a population
  minus one more, and the page says which). The archive's runtimes are COCO's, as cocopp reads them.
- **Evaluations used.** cocopp's ``maxevals``: the run's last evaluation, or for a run that reached the
  final target 1e-8, the evaluation that reached it (``DataSet._cut_data``). The info file may print one
  more (DIRECT on 2-D f1, instance 1: ``429`` in the index, 428 in the ``.dat`` and in cocopp).
- **aRT** (``DataSet.detERT``): the evaluations of all runs until they reached the target or stopped,
  over the runs that reached it — :func:`harness.report.fixed_target.ert` of the same runtimes and
  evaluations used, equal bit for bit (integer sums, one division).
- **ECDF.** Ours is the fraction of (run, target) pairs reached within a budget, each function weighing
  the same (:mod:`harness.report.groups`), from the runs as they are. cocopp's ``pprldmany`` (bbob's
  ``instances_are_uniform``) draws a bootstrap of **simulated restarts** (``toolsstats.drawSP``): an
  unsuccessful run is followed by randomly drawn runs until one succeeds. A simulated run that starts
  from a successful run is that run, and one that starts from an unsuccessful run is longer than it, so
  with a sample size that is a multiple of the runs (each run drawn first equally often, cocopp's
  derandomised first draw) the two ECDFs are equal below the shortest unsuccessful run's length and
  cocopp's is never lower above it; cocopp's per-target ``pprldistr`` ECDF (``detEvals``, no restarts) is
  ours at every budget.

An archive's runs are another experiment's: its instances (DIRECT's 1-5, R-SHADE's 1-5 and 31-40) are
other problems than ours (another optimum, rotation and f_opt), its algorithm another implementation. It
is therefore shown beside ours (curves, columns) and never ranked or tested with ours: :func:`section`
says so on the page.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import re
import tarfile
import tempfile
import warnings
import zipfile
from pathlib import Path

import numpy as np

from harness.report import anytime, figures, fixed_target, groups, tables
from harness.report.render import Figure, Heading, Table, Text
from problems.bbob import parse

SUITE = "bbob"
INSTALL = "pip install cocopp six"  # six: a dependency cocopp omits
_YEAR = re.compile(r"(?:19|20)\d\d(?=$|[-_])")  # a folder of the archive: 2009, 2015-CEC


class ArchiveError(ValueError):
    """A data set that cannot be shown: not COCO data, damaged, of another suite, or a name not resolved."""


@dataclasses.dataclass(frozen=True)
class Archive:
    """One published data set: one algorithm's cocopp ``DataSet`` per (function id, dimension)."""

    source: str  # what was given: a path, or an archive name
    file: str  # the file or folder read
    algorithm: str  # cocopp's algId
    label: str  # its name beside ours: "DIRECT (archive 2009)"
    comment: str  # the index's comment line (the authors' description)
    datasets: dict  # (function id, dim) -> cocopp.pproc.DataSet

    @property
    def instances(self) -> list[int]:
        """Every instance the data set ran, in increasing order."""
        return sorted({int(i) for ds in self.datasets.values() for i in ds.instancenumbers})

    @property
    def dims(self) -> list[int]:
        """The dimensions it has runs at."""
        return sorted({dim for _, dim in self.datasets})

    def runs(self, function: int, dim: int, ladder, budget: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """``(runtimes (R, K), evals_used (R,))`` of the runs on BBOB ``function`` in ``dim``: COCO's runtime
        to each Δ of ``ladder`` (``inf``: never reached) read by ``detEvals`` at :func:`grid`, and cocopp's
        ``maxevals``; with ``budget``, cut there (a runtime beyond it is ``inf``, evaluations used at most it)."""
        ds = self.datasets[function, dim]
        runtime = np.array(ds.detEvals(list(grid(ladder))), dtype=float).T
        runtime[np.isnan(runtime)] = np.inf
        used = np.asarray(ds.maxevals, dtype=float).copy()
        if budget is not None:
            runtime[runtime > budget] = np.inf
            used = np.minimum(used, budget)
        return runtime, used

    def evals_per_dim(self) -> tuple[float, float]:
        """The median and the largest evaluations a run used, / D, over the data set's runs."""
        per = np.concatenate([np.asarray(ds.maxevals, dtype=float) / dim for (_, dim), ds in self.datasets.items()])
        return float(np.median(per)), float(per.max())


def grid(ladder) -> np.ndarray:
    """Each Δ of ``ladder`` as cocopp's alignment writes it when it is on its grid 10^(i/5) (to a relative
    1e-9), else unchanged (``detEvals`` then reads the next grid point below)."""
    ladder = np.asarray(ladder, dtype=float)
    points = _points_per_decade()
    i = np.round(np.log10(ladder) * points)
    on = np.abs(np.log10(ladder) * points - i) < 1e-9 * points
    return np.where(on, np.power(10, i / points), ladder)


def _points_per_decade() -> int:
    from cocopp import testbedsettings

    return int(testbedsettings.GECCOBBOBTestbed.settings["number_of_points"])


# -- reading --------------------------------------------------------------------------------------------


def read(path_or_name, *, dims=None, functions=None) -> Archive:
    """The data set at ``path_or_name`` (a ``.tgz``, ``.tar``, ``.zip`` or folder of COCO's data, or a name in
    cocopp's ``bbob`` archive), its (function, dim) narrowed to ``dims`` and ``functions`` (BBOB ids).

    Raises :class:`ArchiveError`, one line naming the file and what is wrong, for anything that is not one
    algorithm's ``bbob`` data, and ``ImportError`` without cocopp."""
    source = str(path_or_name)
    cocopp = _cocopp()
    path, name = _locate(source, cocopp)
    if path.is_dir():
        datasets = _datasets(path, source, cocopp)
    else:
        with tempfile.TemporaryDirectory(prefix="beetlebench-archive-") as tmp:
            _unpack(path, Path(tmp))
            datasets = _datasets(Path(tmp), source, cocopp)
    algorithms = sorted({str(ds.algId) for ds in datasets})
    if len(algorithms) > 1:
        raise ArchiveError(f"{source}: holds {len(algorithms)} algorithms ({', '.join(algorithms)}); give one "
                           "algorithm's data set at a time")
    chosen = {(int(ds.funcId), int(ds.dim)): ds for ds in datasets
              if (dims is None or int(ds.dim) in set(dims)) and (functions is None or int(ds.funcId) in set(functions))}
    if not chosen:
        have = sorted({int(ds.dim) for ds in datasets})
        raise ArchiveError(f"{source}: no runs at dimensions {sorted(dims) if dims else 'any'} and functions "
                           f"{sorted(functions) if functions else 'any'} (it has dimensions {have})")
    folder = name.split("/")[0] if name else path.resolve().parent.name  # as the archive and ~/.cocopp file it
    year = m.group() if (m := _YEAR.match(folder)) else None
    label = f"{algorithms[0]} (archive{' ' + year if year else ''})"
    comment = " ".join(str(datasets[0].comment).lstrip("% ").split())
    return Archive(source, str(path), algorithms[0], label, comment, dict(sorted(chosen.items())))


def _cocopp():
    """cocopp, imported quietly (it tries the online archive on import and warns when it cannot)."""
    try:
        with contextlib.redirect_stdout(io.StringIO()), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            import cocopp
    except ImportError as exc:
        raise ImportError(f"reading COCO's data archive needs cocopp ({exc}); install it: {INSTALL}") from exc
    return cocopp


def _locate(source: str, cocopp) -> tuple[Path, str | None]:
    """The file or folder ``source`` names, with the archive name it was found under (None for a path)."""
    path = Path(source).expanduser()
    if path.exists():
        return path, None
    archive = cocopp.archives.bbob
    if not len(archive):
        raise ArchiveError(f"{source}: no such file or folder, and no network to resolve it as a name of COCO's "
                           "data archive (cocopp fetches the archive's list online and could not); give the path "
                           "of a downloaded .tgz or folder")
    with contextlib.redirect_stdout(io.StringIO()), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        found = archive.find(source)
    if not found:
        raise ArchiveError(f"{source}: no such file or folder, nor a data set of COCO's bbob archive "
                           "(list them with: python -c \"import cocopp; print(cocopp.archives.bbob)\")")
    if len(found) > 1 and source not in found:
        raise ArchiveError(f"{source}: names {len(found)} data sets of COCO's bbob archive ({', '.join(found[:4])}"
                           f"{', ...' if len(found) > 4 else ''}); give one")
    name = source if source in found else found[0]
    try:
        with contextlib.redirect_stdout(io.StringIO()), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            local = archive.get(name)
    except OSError as exc:
        raise ArchiveError(f"{source}: cannot download {name} from COCO's data archive (no network? {exc})") from exc
    except ValueError as exc:  # cocopp's hash check of a download
        raise ArchiveError(f"{source}: {' '.join(str(exc).split())}") from exc
    return Path(local), name


def _unpack(path: Path, into: Path) -> None:
    """Unpack the ``.tgz``/``.tar``/``.zip`` at ``path``, all of it, so a truncated file is found out."""
    try:
        if zipfile.is_zipfile(path):
            with zipfile.ZipFile(path) as z:
                z.extractall(into)
            return
        with tarfile.open(path) as tar:
            tar.extractall(into, filter="data")
    except (tarfile.TarError, zipfile.BadZipFile, EOFError, OSError) as exc:
        raise ArchiveError(f"{path}: not a complete .tgz, .tar or .zip of COCO data (truncated or damaged: "
                           f"{' '.join(str(exc).split()) or type(exc).__name__})") from exc


def _datasets(folder: Path, source: str, cocopp) -> list:
    """cocopp's DataSets of every index file under ``folder``: ``bbob`` suite, functions 1-24, runs present."""
    from cocopp import findfiles, pproc, testbedsettings

    testbedsettings.reset_current_testbed()  # cocopp keeps the suite of the last data it read: read this one's
    try:
        with contextlib.redirect_stdout(io.StringIO()), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            index = findfiles.main(str(folder))
            datasets = list(pproc.DataSetList(index)) if index else []
    except Exception as exc:  # cocopp's reader raises what its parsing meets
        testbedsettings.reset_current_testbed()
        raise ArchiveError(f"{source}: cocopp cannot read it as COCO data ({type(exc).__name__}: "
                           f"{' '.join(str(exc).split())})") from exc
    testbed = testbedsettings.current_testbed
    suites = sorted({str(getattr(ds, "suite_name", None) or "") for ds in datasets}
                    | ({str(testbed.name)} if testbed is not None else set()))
    if any(s != SUITE for s in suites) or any(ds.isBiobjective() for ds in datasets):
        testbedsettings.reset_current_testbed()
        raise ArchiveError(f"{source}: data of suite {', '.join(repr(s) for s in suites if s != SUITE)}, not "
                           f"{SUITE!r}: only single-objective, noiseless BBOB data sets go beside BBOB runs")
    if not index:
        raise ArchiveError(f"{source}: not COCO data (no bbobexp_fN.info index file in it)")
    if not datasets:
        raise ArchiveError(f"{source}: cocopp found index files but no runs in them (their data files missing?)")
    odd = sorted({int(ds.funcId) for ds in datasets if not 1 <= int(ds.funcId) <= 24})
    if odd:
        raise ArchiveError(f"{source}: functions {odd} are not of the noiseless bbob suite (f1-f24)")
    return datasets


# -- beside a dataset -----------------------------------------------------------------------------------


def _bbob_problems(dataset) -> dict[str, tuple[int, int]]:
    """Our function label -> (BBOB function id, dim), for the dataset's BBOB problems."""
    out = {}
    for label, p in dataset.problems.items():
        parsed = parse(p["name"])
        if parsed is not None:
            out[label] = (parsed[0], int(p["dim"]))
    return out


def _budget(dataset, label: str) -> float:
    """Our budget on a problem: the experiment's (``evals_per_dim`` · D or ``max_evals``), else the most
    evaluations one of our runs used on it (a budget of iterations)."""
    limit = anytime.budget(dataset, int(dataset.problems[label]["dim"]))
    if limit is not None:
        return limit
    ok = dataset.ok()
    return float(ok.loc[ok["function"] == label, "evals_used"].max())


def beside(sources, dataset) -> list[Archive]:
    """The data sets ``sources`` (paths or archive names) read for ``dataset``: narrowed to its BBOB functions
    and dimensions, and :func:`check`-ed, so nothing is written before every one is known to be good."""
    mine = _bbob_problems(dataset)
    _check_suite(dataset, mine)
    archives = [read(s, dims={d for _, d in mine.values()}, functions={f for f, _ in mine.values()}) for s in sources]
    check(archives, dataset)
    return archives


def _check_suite(dataset, mine) -> None:
    if not mine or len(mine) < len(dataset.problems):
        raise ArchiveError(f"--archive: {dataset.name} is not a BBOB experiment; archive data sets go beside BBOB "
                           "runs only")


def check(archives, dataset) -> None:
    """An :class:`ArchiveError` unless ``archives`` can be shown beside ``dataset``: BBOB problems, labels
    apart from ours and from each other, and each archive with data at one of our (function, dim)."""
    mine = _bbob_problems(dataset)
    _check_suite(dataset, mine)
    seen = set(dataset.algorithms)
    for a in archives:
        if a.label in seen:
            raise ArchiveError(f"{a.source}: its label {a.label!r} is already a column of {dataset.name}")
        seen.add(a.label)
        if not set(mine.values()) & set(a.datasets):
            raise ArchiveError(f"{a.source}: no runs at {dataset.name}'s dimensions "
                               f"{sorted({d for _, d in mine.values()})} (it has {a.dims})")


def placed(archives, dataset) -> tuple[dict, dict]:
    """``(runtimes, evals_used)`` of the archives on ``dataset``'s BBOB problems, keyed ``(archive label,
    our function label)`` as ``Analysis.runtimes``/``evals_used``: at the dataset's ladder, cut at its budget."""
    runtimes, used = {}, {}
    for label, key in _bbob_problems(dataset).items():
        for a in archives:
            if key in a.datasets:
                runtimes[a.label, label], used[a.label, label] = a.runs(*key, dataset.ladder, _budget(dataset, label))
    return runtimes, used


def aggregates(archives, dataset) -> list[groups.Aggregate]:
    """The archives' runtime ECDFs pooled per (dimension, function group) of ``dataset`` (an archive missing a
    function of a group has no curve there), cut at its budget: to go beside ``Analysis.aggregates``."""
    runtimes, used = placed(archives, dataset)
    return groups.aggregate(runtimes, used, dataset.problems, [a.label for a in archives])


def areas(archives, dataset):
    """Block (our function label) x archive label: the area under each archive's runtime ECDF on the block
    (:func:`harness.report.anytime.area` over its runs, at our budget), to show beside a board (never ranked
    with ours: other instances)."""
    import pandas as pd

    runtimes, _ = placed(archives, dataset)
    cells = {(fn, alg): float(anytime.area(r, dataset.problems[fn]["dim"], _budget(dataset, fn)).mean())
             for (alg, fn), r in runtimes.items()}
    table = pd.Series(cells, dtype=float).unstack() if cells else pd.DataFrame()
    table = table.reindex(index=[f for f in dataset.functions if f in table.index],
                          columns=[a.label for a in archives if a.label in table.columns])
    table.index.name = "function"
    return table


def _instances(instances) -> str:
    """1-5 and 31-40: consecutive runs joined."""
    runs, start = [], None
    for i, x in enumerate(instances):
        start = x if start is None else start
        if i + 1 == len(instances) or instances[i + 1] != x + 1:
            runs.append(f"{start}–{x}" if x > start else f"{x}")
            start = None
    return ", ".join(runs[:-1]) + (" and " if len(runs) > 1 else "") + runs[-1]


def describe(a: Archive, dataset) -> str:
    """One archive as the page states it: what it is, where from, its instances and budget and how it is cut."""
    median, most = a.evals_per_dim()
    keys = sorted(set(_bbob_problems(dataset).values()) & set(a.datasets))
    budgets = sorted({_budget(dataset, fn) / dataset.problems[fn]["dim"] for fn in _bbob_problems(dataset)})
    ours = " and ".join(f"{b:,.0f}·D" for b in budgets)
    runs = [a.runs(f, d, dataset.ladder) for f, d in keys]
    beyond = sum(int((u > _budget_at(dataset, d)).sum()) for (f, d), (_, u) in zip(keys, runs))
    short = sum(int(((u < _budget_at(dataset, d)) & ~np.isfinite(r[:, -1])).sum()) for (f, d), (r, u) in zip(keys, runs))
    total = sum(len(u) for _, u in runs)
    return (f"**{a.label}**: cocopp's algId {a.algorithm!r}, from {Path(a.source).name if Path(a.source).exists() else a.source}"
            f" ({a.comment}). Instances {_instances(a.instances)} (ours: {tables.seed_range(_our_instances(dataset))}); "
            f"its runs used a median {median:,.0f}·D and at most {most:,.0f}·D evaluations. At our budget ({ours}) "
            f"{beyond} of its {total} runs here had gone further and count what they had reached by then; {short} "
            f"ended earlier without reaching 1e-8, so its curves end where they did (×).")


def _budget_at(dataset, dim: int) -> float:
    labels = [fn for fn, p in dataset.problems.items() if p["dim"] == dim]
    return max(_budget(dataset, fn) for fn in labels)


def _our_instances(dataset) -> list[int]:
    return sorted({int(s) for s in dataset.ok()["seed"]})


def section(archives, analysis, *, budgets, ert_targets, highlight=None) -> list:
    """Report blocks showing ``archives`` beside ``analysis`` (a BBOB dataset's, joined or not): what each is,
    the runtime ECDFs per group and dimension with the archives' curves added, and the fractions reached
    within ``budgets`` × D and the budget and the aRT at ``ert_targets`` with the archives' columns added."""
    if not archives:
        return []
    ds = analysis.dataset
    mine = aggregates(archives, ds)
    labels = [a.label for a in archives]
    algs = analysis.algorithms + labels
    both = list(analysis.aggregates) + mine
    return [
        Heading("Beside COCO's data archive"),
        Text(f"Published BBOB runs from COCO's data archive, read with cocopp {_cocopp().__version__} (its DataSetList; each runtime its "
             "detEvals) and drawn beside ours, on our targets and cut at our budget. They are another experiment's "
             "runs: other instances, so other problems (another optimum, rotation and f_opt), and another "
             "implementation, so they are shown here only and are in no ranking or test above. A runtime of theirs "
             "is COCO's, the evaluation at which a target was first reached; ours is "
             f"{fixed_target.DEFINITIONS[analysis.dataset.runtime_kind]}. cocopp's own ECDFs add "
             "simulated restarts to unsuccessful runs; these do not, on either side."),
        *[Text(describe(a, ds)) for a in archives],
        Figure("ecdf-groups-archive", "Runtime ECDFs pooled per function group (columns) and dimension (rows), with "
               "the archive's curves: " + ", ".join(labels) + ".",
               lambda: figures.group_ecdfs(both, algs, highlight=highlight)),
        Text("Fraction of (run, target) pairs reached within " + ", ".join(f"{b}·D" for b in budgets)
             + " evaluations and within the budget, the archive's columns last; the best of each row in bold:"),
        Table(tables.group_fractions(both, algs, budgets)),
        Text("Expected running time pooled over each group's functions, in evaluations / D (runs that reached the "
             "target / runs), at " + " and ".join(f"Δ = {d:g}" for d in ert_targets) + ", the archive's columns last:"),
        Table(tables.group_erts(both, ds.ladder, ert_targets, algs)),
    ]

