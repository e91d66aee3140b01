"""Runs exported in the format IOHexperimenter writes (``ioh`` >= 0.3), for IOHanalyzer and iohinspector.

The layout is what ``ioh.logger.Analyzer`` writes (ioh 0.4.2; IOHanalyzer's data-format documentation,
https://iohprofiler.github.io/IOHanalyzer/data/), read by ``iohinspector.DataManager().add_folder``. One
folder per algorithm::

    ALG/IOHprofiler_f<id>_<name>.json                   the index: one scenario per dimension
    ALG/data_f<id>_<name>/IOHprofiler_f<id>_DIM<d>.dat  one block per run, in the index's order

The index holds the format version, suite, function id and name, ``"maximization": false``, the
algorithm's name and info, the experiment (an experiment attribute), the seed (a run attribute, as
``Analyzer.add_run_attributes`` writes it), the columns, and per dimension the data file and one entry per
run: instance, evaluations used, and the best point (evaluations when first reached, value, x).

A ``.dat`` block is the header ``evaluations raw_y`` and rows of the best-so-far. ioh writes a row per
improving *evaluation*; the harness records the best-so-far once per iteration, so the rows here are per
improving *iteration*, at the evaluation count that iteration ended on, plus the run's last evaluation.
Readers take the row at evaluation 1 as the start of a run (iohinspector numbers the runs of a file by it)
and nothing is recorded before the initial population is evaluated: a run opens with ``1 inf``, the value
iohinspector's alignment itself gives a budget before a run's first row.

Values and ids, as ioh writes them:

- BBOB problems (``bbob_fFFF``: the instance is each run's seed; ``bbob_fFFF_iII_dDD``: a fixed
  instance; :func:`problems.bbob.parse`): suite ``BBOB``, the BBOB function id and COCO's name of it
  (``IOHprofiler_f10_Ellipsoid.json``), the run's instance, and ``raw_y`` = f − f_opt (ioh's BBOB
  problems log the value before f_opt is added). The family stores f − f_opt already (its optimum is 0);
  a fixed instance stores f, and its optimum f_opt is subtracted.
- Other problems: suite ``beetlebench``, the problem's position in the experiment (1-based), instance 1
  (the seeds vary the algorithm, not the problem), and the value itself.

:mod:`harness.report.coco` writes the same runs in COCO's format, from the same pieces (:func:`exported`,
:func:`improvements`, :func:`runs_of`).
"""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import numpy as np
import pandas as pd

from harness.report.canonical import collect, recorded_hits
from harness.run.store import Store
from problems.bbob import FUNCTIONS, parse

VERSION = "0.4.2"  # the ioh whose output this mirrors
COLUMNS = ("evaluations", "raw_y")
SUITE, BBOB_SUITE = "beetlebench", "BBOB"
OPENING = float("inf")  # the value before the first iteration's record (see the module docstring)


@dataclasses.dataclass(frozen=True)
class Exported:
    """How one problem of the experiment is exported: function id and name, suite, dimension, instance
    (``None``: each run's seed), and the optimum subtracted from its values (a BBOB problem's, else 0)."""

    fid: int
    name: str
    suite: str
    dim: int
    instance: int | None
    offset: float
    bbob: bool

    def instance_of(self, seed: int) -> int:
        return int(seed) if self.instance is None else self.instance

    def values(self, best) -> np.ndarray:
        """Best-so-far values as exported: f − f_opt (never below 0, as COCO's logger) for BBOB, else f."""
        best = np.asarray(best, dtype=float)
        return np.maximum(best - self.offset, 0.0) if self.bbob else best


def exported(meta: dict) -> dict[str, Exported]:
    """``{problem label: Exported}`` for the problems of a canonical dataset's ``meta``."""
    out = {}
    for position, p in enumerate(meta["problems"], start=1):
        parsed = parse(p["name"])
        if parsed is None:
            out[p["label"]] = Exported(position, file_name(p["label"]), SUITE, p["dim"], 1, 0.0, False)
        else:
            function, instance, _ = parsed
            out[p["label"]] = Exported(function, file_name(FUNCTIONS[function]), BBOB_SUITE, p["dim"], instance,
                                       float(p["optimum"]), True)
    return out


def file_name(label: str) -> str:
    """A label usable in file names."""
    return re.sub(r"[^A-Za-z0-9-]+", "_", label).strip("_")


def improvements(evals: np.ndarray, best: np.ndarray, evals_used: int) -> list[tuple[int, float]]:
    """``(evaluations, best-so-far)`` where the best-so-far improved, the first point, and the last evaluation."""
    keep = np.concatenate([[True], best[1:] < best[:-1]])
    rows = [(int(e), float(b)) for e, b in zip(evals[keep], best[keep])]
    if rows[-1][0] != evals_used:
        rows.append((int(evals_used), float(best[-1])))
    return rows


def opened(rows: list[tuple[int, float]], value: float) -> list[tuple[int, float]]:
    """``rows`` preceded by ``(1, value)`` unless they start at evaluation 1: both formats' readers take
    evaluation 1 as a run's start, and the harness records nothing before the first iteration ends."""
    return rows if rows[0][0] == 1 else [(1, value)] + rows


def groups(runs: pd.DataFrame, meta: dict):
    """``(algorithm label, Exported, [(dim, [(Exported, run), ...]), ...])`` per algorithm and exported
    function (id and name), the finished runs in the experiment's order: what one index file describes."""
    problems = exported(meta)
    ok = runs[runs["status"] == "ok"]
    for alg, of_alg in ok.groupby("algorithm", sort=False):
        by_function: dict[tuple[int, str], dict[int, list]] = {}
        for run in of_alg.itertuples():
            problem = problems[run.function]
            by_function.setdefault((problem.fid, problem.name), {}).setdefault(problem.dim, []).append((problem, run))
        for by_dim in by_function.values():
            first = next(iter(by_dim.values()))[0][0]
            yield alg, first, list(by_dim.items())


def write(runs: pd.DataFrame, meta: dict, folder: Path) -> list[Path]:
    """Export ``runs`` (columns algorithm, function, seed, status, evals_used, best_f, trace, trace_evals:
    arrays of best-so-far and evaluations per recorded iteration; best_x when known) of the experiment
    described by ``meta`` (a canonical dataset's) into ``folder``. Returns the index (``.json``) files."""
    algorithms = {a["label"]: a for a in meta["algorithms"]}
    written = []
    for alg, function, by_dim in groups(runs, meta):
        fid, name = function.fid, function.name
        base = folder / file_name(alg)
        scenarios = []
        for dim, members in by_dim:
            data = Path(f"data_f{fid}_{name}") / f"IOHprofiler_f{fid}_DIM{dim}.dat"
            (base / data).parent.mkdir(parents=True, exist_ok=True)
            blocks, entries = [], []
            for problem, run in members:
                rows = improvements(np.asarray(run.trace_evals), problem.values(run.trace), int(run.evals_used))
                blocks.append("\n".join([" ".join(COLUMNS)] + [f"{e} {v!r}" for e, v in opened(rows, OPENING)]))
                x = getattr(run, "best_x", None)
                entries.append({"instance": problem.instance_of(run.seed), "evals": int(run.evals_used),
                                "best": {"evals": _first_at(rows),
                                         "y": float(problem.values(run.best_f)),
                                         "x": [] if x is None else np.asarray(x, dtype=float).tolist()},
                                "seed": int(run.seed)})
            (base / data).write_text("\n".join(blocks) + "\n")
            scenarios.append({"dimension": int(dim), "path": data.as_posix(), "runs": entries})
        info = algorithms[alg]
        index = {
            "version": VERSION, "suite": function.suite, "function_id": int(fid), "function_name": name,
            "maximization": False,
            "algorithm": {"name": alg, "info": f"{info['implementation']} version {info['version']}"},
            "experiment_attributes": [{"experiment": meta["experiment"]["name"]}],
            "run_attributes": ["seed"],
            "attributes": list(COLUMNS),
            "scenarios": scenarios,
        }
        path = base / f"IOHprofiler_f{fid}_{name}.json"
        path.write_text(json.dumps(index) + "\n")
        written.append(path)
    return written


def _first_at(rows: list[tuple[int, float]]) -> int:
    """The evaluations at which the final best-so-far was first recorded."""
    final = rows[-1][1]
    return next(e for e, v in rows if v == final)


def grid_runs(dataset) -> pd.DataFrame:
    """A canonical dataset's finished runs with their grid traces as the arrays :func:`write` takes, and
    their runtimes as the first hits the COCO export writes (:func:`harness.report.canonical.recorded_hits`)."""
    traces = dataset.traces.groupby("run", sort=False)
    ok = dataset.ok()
    hits = recorded_hits(dataset)
    return ok.assign(trace=[traces.get_group(i)["best_f"].to_numpy() for i in ok.index],
                     trace_evals=[traces.get_group(i)["evals"].to_numpy() for i in ok.index],
                     first_hits=[hits.get(i) for i in ok.index])


def runs_of(exp, dataset, store_path: Path | None = None) -> pd.DataFrame:
    """The runs to export: with the store ``dataset`` came from, its full traces; without one (the
    canonical data), the canonical grid, which is coarser than the store's traces."""
    if store_path is None:
        return grid_runs(dataset)
    with Store(store_path) as store:
        return collect(exp, store, traces=True)
