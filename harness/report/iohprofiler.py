"""Runs exported in IOHprofiler's text format, so that IOHanalyzer can load them.

The layout IOHexperimenter writes (IOHanalyzer's data-format documentation, "IOHprofiler" format;
https://iohprofiler.github.io/IOHanalyzer/data/), one folder per algorithm::

    ALG/IOHprofiler_f<id>_<name>.info         meta-data: one block per dimension
    ALG/data_f<id>_<name>/IOHprofiler_f<id>_DIM<d>.dat

An ``.info`` block is three lines: ``suite = ..., funcId = ..., funcName = ..., DIM = ...,
maximization = "F", algId = ..., algInfo = ...``; a comment line starting with ``%``; and the data file
followed by one ``instance:evaluations|best value`` entry per run. A ``.dat`` file holds one block per run,
each opened by its header line, with a row whenever the best-so-far improved, in the two-column form
IOHanalyzer reads (``"function evaluation" "best-so-far f(x)"``): the harness records the best-so-far
once per iteration, not each evaluation's own value, so the columns that would need it are not written.
Function ids are the problems' positions in the experiment (1-based); every run is instance 1 (the seeds
vary the algorithm, not the problem).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd

from harness.report.canonical import collect
from harness.report.tables import seed_range
from harness.run.store import Store

HEADER = '"function evaluation" "best-so-far f(x)"'
SUITE = "beetlebench"


def _name(label: str) -> str:
    """A label usable in IOHprofiler's file names."""
    return re.sub(r"[^A-Za-z0-9-]+", "_", label).strip("_")


def improvements(evals: np.ndarray, best: np.ndarray, evals_used: int) -> list[tuple[int, float]]:
    """``(evaluations, best-so-far)`` where the best-so-far improved, the first point, and the last evaluation."""
    keep = np.concatenate([[True], best[1:] < best[:-1]])
    rows = [(int(e), float(b)) for e, b in zip(evals[keep], best[keep])]
    if rows[-1][0] != evals_used:
        rows.append((int(evals_used), float(best[-1])))
    return rows


def write(runs: pd.DataFrame, meta: dict, folder: Path) -> list[Path]:
    """Export ``runs`` (columns algorithm, function, seed, evals_used, best_f, trace, trace_evals: arrays of
    best-so-far and evaluations per recorded iteration) of the experiment described by ``meta`` (a canonical
    dataset's). Returns the ``.info`` files written."""
    ids = {p["label"]: i + 1 for i, p in enumerate(meta["problems"])}
    dims = {p["label"]: p["dim"] for p in meta["problems"]}
    algorithms = {a["label"]: a for a in meta["algorithms"]}
    seeds = seed_range(meta["experiment"]["seeds"])
    written = []
    for (alg, fn), group in runs[runs["status"] == "ok"].groupby(["algorithm", "function"], sort=False):
        fid, name, dim = ids[fn], _name(fn), dims[fn]
        base = folder / _name(alg)
        data = Path(f"data_f{fid}_{name}") / f"IOHprofiler_f{fid}_DIM{dim}.dat"
        (base / data).parent.mkdir(parents=True, exist_ok=True)
        blocks = []
        for run in group.itertuples():
            rows = improvements(np.asarray(run.trace_evals), np.asarray(run.trace), int(run.evals_used))
            blocks.append("\n".join([HEADER] + [f"{e} {b!r}" for e, b in rows]))
        (base / data).write_text("\n".join(blocks) + "\n")
        info = algorithms[alg]
        record = ", ".join(f"1:{int(r.evals_used)}|{float(r.best_f)!r}" for r in group.itertuples())
        text = (f'suite = "{SUITE}", funcId = {fid}, funcName = "{name}", DIM = {dim}, maximization = "F", '
                f'algId = "{alg}", algInfo = "{info["implementation"]} version {info["version"]}"\n'
                f"% experiment {meta['experiment']['name']}; seeds {seeds} ({len(group)} runs); "
                f"best-so-far recorded once per iteration\n{data.as_posix()}, {record}\n")
        path = base / f"IOHprofiler_f{fid}_{name}.info"
        path.write_text(text)
        written.append(path)
    return written


def grid_runs(dataset) -> pd.DataFrame:
    """A canonical dataset's finished runs with their grid traces as the arrays :func:`write` takes."""
    traces = dataset.traces.groupby("run", sort=False)
    ok = dataset.ok()
    return ok.assign(trace=[traces.get_group(i)["best_f"].to_numpy() for i in ok.index],
                     trace_evals=[traces.get_group(i)["evals"].to_numpy() for i in ok.index])


def runs_of(exp, dataset, store_path: Path | None = None) -> pd.DataFrame:
    """The runs to export: with the store ``dataset`` came from, its full traces; without one (the
    canonical data), the canonical grid, which is coarser than the store's traces."""
    if store_path is None:
        return grid_runs(dataset)
    with Store(store_path) as store:
        return collect(exp, store, traces=True)
