"""The canonical data of an experiment: everything its report is built from, small enough to keep in git.

A report is always built from a :class:`Dataset`. With a store, the dataset is taken from the store's
runs (:func:`from_store`); without one, it is read from ``results/NAME/`` (:func:`read`), where
:func:`write` puts it. Both paths give the same dataset, so the same report, byte for byte.

``results/NAME/``:

- ``meta.json``: the experiment (its TOML text, seeds, budget, population), each algorithm's label,
  registered name, implementation, code version and parameters, each problem's label, dim and f*, the
  package versions the runs recorded, the machine, the trace grid, the target ladder and what the runtimes
  count (``runtimes``: ``"first hit"``; absent in data made before first hits were recorded);
- ``runs.csv``: one row per run: algorithm, function, seed, status, best value found (full precision),
  evaluations used, wall time, non-finite values met, and the run's key in the store;
- ``traces.parquet``: each run's best-so-far and evaluations used on a fixed grid of iterations,
  log-spaced (as COCO's budget-triggered records) plus evenly spaced points for linear axes;
- ``runtimes.parquet``: the evaluations each run needed to reach each target f* + Δ of the ladder
  (:mod:`harness.report.fixed_target`): the evaluation at which it first reached it, as the run
  recorded it (the store's ``first_hits``), or, for a run stored before first hits were recorded, the
  evaluations at the end of the first iteration that reached it in the full trace (not the grid);
- ``positions.parquet``, only for an experiment with a problem that declares ``records_positions``
  (f0, :mod:`problems.noise`, whose final positions the structural-bias test reads): each finished run's
  final best point on those problems, long (run, coordinate 1..D, x), with the problem's box in its
  ``meta.json`` entry (``lower``, ``upper``). Folders without it read as before (``positions`` None).
"""

from __future__ import annotations

import dataclasses
import json
import os
import platform
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from harness.report import fixed_target
from harness.run.experiment import Experiment, not_run_line, run_key, run_spec
from harness.run.numerics import cpu_model
from harness.run.store import Store, StoreError

FORMAT = "beetlebench-canonical-1"
POSITIONS = "positions.parquet"  # optional: only experiments whose problems record positions
DEFAULT_ROOT = Path("results")

#: Columns of runs.csv and their dtypes (the same whether the dataset comes from a store or a file).
RUN_COLUMNS = {
    "algorithm": "str", "function": "str", "seed": "int64", "status": "str", "best_f": "float64",
    "evals_used": "float64", "wall_s": "float64", "nonfinite": "float64", "key": "str",
}
TRACE_COLUMNS = {"run": "int64", "iteration": "int64", "evals": "int64", "best_f": "float64"}
POSITION_COLUMNS = {"run": "int64", "coordinate": "int64", "x": "float64"}


class CanonicalError(LookupError):
    """No canonical data where it was looked for, or data of another format."""


def grid(T: int, n_log: int = 30, n_even: int = 11) -> np.ndarray:
    """Iterations 0..T kept in the canonical traces: ``n_log`` log-spaced points from 1 to T, ``n_even``
    evenly spaced points from 0 to T, rounded and merged."""
    points = np.concatenate([[0.0], np.geomspace(1, max(T, 1), n_log), np.linspace(0, T, n_even)])
    return np.unique(np.round(points).astype(np.int64))


@dataclasses.dataclass(frozen=True)
class Dataset:
    """An experiment's runs in compact form (see the module docstring)."""

    meta: dict
    runs: pd.DataFrame  # index: run number
    traces: pd.DataFrame  # long: run, iteration, evals, best_f
    runtimes: pd.DataFrame  # index: run number (known optimum only); one column per ladder target
    positions: pd.DataFrame | None = None  # long: run, coordinate, x (problems that record positions only)

    @property
    def name(self) -> str:
        return self.meta["experiment"]["name"]

    @property
    def algorithms(self) -> list[str]:
        """Labels of the algorithms that have runs, in the experiment's order."""
        return [a["label"] for a in self.meta["algorithms"]]

    @property
    def not_run(self) -> dict[str, dict[str, str]]:
        """``{algorithm: {problem: why}}`` of the algorithms that do not run some problems, their optimizer not
        supporting them (:meth:`harness.run.experiment.Experiment.not_run`): not run there, not failed."""
        return {a["label"]: a["not run"] for a in self.meta["algorithms"] if a.get("not run")}

    def not_run_lines(self) -> list[str]:
        """One line per algorithm of :attr:`not_run`: which problems it does not run and why."""
        dims = {label: p["dim"] for label, p in self.problems.items()}
        return [not_run_line(alg, problems, dims) for alg, problems in self.not_run.items()]

    @property
    def readings(self) -> dict[str, str]:
        """Each algorithm's label and the published column it is compared with (its ``paper``, else its label)."""
        return {a["label"]: a.get("paper", a["label"]) for a in self.meta["algorithms"]}

    @property
    def functions(self) -> list[str]:
        return [p["label"] for p in self.meta["problems"]]

    @property
    def problems(self) -> dict[str, dict]:
        return {p["label"]: p for p in self.meta["problems"]}

    @property
    def ladder(self) -> np.ndarray:
        return np.asarray(self.meta["ladder"], dtype=float)

    @property
    def runtime_kind(self) -> str:
        """What its runtimes count (a key of :data:`harness.report.fixed_target.DEFINITIONS`): ``"first hit"``
        when every run recorded its first hits, ``"iteration end"`` for data made before they were."""
        return self.meta.get("runtimes", "iteration end")

    def ok(self) -> pd.DataFrame:
        """The runs that finished."""
        return self.runs[self.runs["status"] == "ok"]

    def curves(self) -> dict[tuple[str, str], tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """``{(algorithm, function): (iterations (G,), evals (R, G), best_f (R, G))}`` from the grid traces."""
        labels = self.runs[["algorithm", "function"]]
        joined = self.traces.join(labels, on="run")
        out = {}
        for (alg, fn), group in joined.groupby(["algorithm", "function"], sort=False):
            iterations = np.unique(group["iteration"].to_numpy())
            shape = (-1, len(iterations))
            out[alg, fn] = (iterations, group["evals"].to_numpy().reshape(shape), group["best_f"].to_numpy().reshape(shape))
        return out

    def select_seeds(self, seeds) -> Dataset:
        """The same dataset restricted to ``seeds`` (each must be present)."""
        seeds = set(seeds)
        absent = sorted(seeds - set(self.runs["seed"]))
        if absent:
            raise CanonicalError(f"{self.name}: the canonical data has no runs for seeds {absent[:5]}")
        keep = self.runs.index[self.runs["seed"].isin(seeds)]
        meta = json.loads(json.dumps(self.meta))
        meta["experiment"]["seeds"] = sorted(seeds)
        positions = None if self.positions is None else self.positions[self.positions["run"].isin(keep)]
        return Dataset(meta, self.runs.loc[keep], self.traces[self.traces["run"].isin(keep)],
                       self.runtimes[self.runtimes.index.isin(keep)], positions)


# -- from a store ----------------------------------------------------------------------------------------


def collect(exp: Experiment, store, *, traces: bool = False) -> pd.DataFrame:
    """One row per planned run of ``exp`` that is in the store, labelled as in the experiment."""
    index = []
    for alg in exp.algorithms:
        for prob in exp.problems_for(alg):
            for seed in exp.seeds_for(alg):
                index.append((run_key(run_spec(alg, prob, exp, seed)), alg.label, prob.label))
    labels = pd.DataFrame(index, columns=["key", "algorithm", "function"])
    runs = store.runs(labels["key"], traces=traces)
    return labels.merge(runs, on="key", how="inner")


def from_store(exp: Experiment, store) -> Dataset:
    """The dataset of ``exp``'s runs in ``store`` (runs not stored yet are simply absent)."""
    stored = collect(exp, store, traces=True)
    problems = {p.label: _problem_meta(p) for p in exp.problems}
    ladder = fixed_target.LADDERS[exp.targets]
    columns = target_columns(len(ladder))
    runs = stored[list(RUN_COLUMNS)].astype(RUN_COLUMNS)
    trace_parts, runtime_parts = [], []
    ok = stored[stored["status"] == "ok"]
    for (alg, fn), group in ok.groupby(["algorithm", "function"], sort=False):
        trace, evals = np.stack(group["trace"].to_list()), np.stack(group["trace_evals"].to_list())
        at = grid(trace.shape[1] - 1)
        trace_parts.append(pd.DataFrame({
            "run": np.repeat(group.index.to_numpy(), len(at)),
            "iteration": np.tile(at, len(group)),
            "evals": evals[:, at].ravel(),
            "best_f": trace[:, at].ravel(),
        }))
        optimum = problems[fn]["optimum"]
        if optimum is not None:
            hit = fixed_target.runtimes(trace, evals, fixed_target.targets(optimum, ladder),
                                        first_hits(group["first_hits"]), fixed_target.targets(optimum, fixed_target.RECORDED))
            runtime_parts.append(pd.DataFrame(hit, index=group.index, columns=columns))
    traces = pd.concat(trace_parts, ignore_index=True) if trace_parts else pd.DataFrame(columns=list(TRACE_COLUMNS))
    traces = traces.astype(TRACE_COLUMNS)
    runtimes = pd.concat(runtime_parts).sort_index() if runtime_parts else pd.DataFrame(columns=columns, dtype=float)
    runtimes.index.name = runs.index.name = "run"
    recorded = [label for label, p in problems.items() if "lower" in p]
    positions = _positions(ok[ok["function"].isin(recorded)]) if recorded else None
    meta = {
        "format": FORMAT,
        "experiment": {
            "name": exp.name, "description": exp.description, "seeds": list(exp.seeds), "pop_size": exp.pop_size,
            "iterations": exp.iterations, "max_evals": exp.max_evals, "reference": exp.reference, "source": exp.source,
            **({"evals_per_dim": exp.evals_per_dim} if exp.evals_per_dim is not None else {}),
        },
        "algorithms": [_algorithm_meta(a, exp) for a in exp.algorithms],
        "missing": [a.label for a in exp.missing],
        "problems": list(problems.values()),
        "versions": sorted({v for v in stored["versions"].dropna()}),
        "machine": machine(),
        "grid": {"n_log": 30, "n_even": 11},
        "ladder": ladder.tolist(),
        **({"runtimes": _runtime_kind(ok, problems)} if len(runtimes) else {}),
    }
    return Dataset(meta, runs, traces, runtimes, positions)


def _runtime_kind(ok: pd.DataFrame, problems: dict) -> str:
    """``"first hit"`` when every finished run with runtimes recorded its first hits, ``"iteration end"``
    when none did (stored before they were recorded), else ``"mixed"``."""
    recorded = [h is not None for h, fn in zip(ok["first_hits"], ok["function"]) if problems[fn]["optimum"] is not None]
    return "first hit" if all(recorded) else "iteration end" if not any(recorded) else "mixed"


def first_hits(column: pd.Series) -> np.ndarray:
    """The stored first hits of a group of runs as ``(R, M)``, a row of -1 for a run stored without them
    (before they were recorded): what :func:`harness.report.fixed_target.runtimes` takes."""
    absent = np.full(len(fixed_target.RECORDED), -1, dtype=np.int64)
    return np.stack([absent if h is None else h for h in column]) if len(column) else np.empty((0, len(absent)), np.int64)


def recorded_hits(dataset: Dataset) -> dict:
    """``{run: (M,) first hits against harness.run.targets.RECORDED}`` from a dataset's runtimes: a
    ladder's runtime where the ladder has that Δ (0: never reached), -1 where it has not."""
    ladder = {float(d): j for j, d in enumerate(dataset.meta["ladder"])}
    column = np.array([ladder.get(float(d), -1) for d in fixed_target.RECORDED])
    runtimes = dataset.runtimes.to_numpy(dtype=float)
    hits = np.where(np.isfinite(runtimes), runtimes, 0).astype(np.int64)[:, np.maximum(column, 0)]
    hits[:, column < 0] = -1
    return dict(zip(dataset.runtimes.index, hits))


def _positions(ok: pd.DataFrame) -> pd.DataFrame:
    """The long positions table of the finished runs ``ok`` (their ``best_x``), in run order."""
    ok = ok.sort_index()
    points = [np.asarray(x, dtype=np.float64) for x in ok["best_x"]]
    dims = np.array([len(x) for x in points], dtype=np.int64)
    frame = pd.DataFrame({
        "run": np.repeat(ok.index.to_numpy(), dims),
        "coordinate": np.concatenate([np.arange(1, d + 1) for d in dims]) if len(dims) else np.array([], np.int64),
        "x": np.concatenate(points) if points else np.array([]),
    })
    return frame.astype(POSITION_COLUMNS)


def machine() -> dict:
    """The machine the dataset was taken on: OS, CPU model and count."""
    return {"platform": platform.platform(), "cpu": cpu_model(), "cpus": os.cpu_count()}


def _algorithm_meta(spec, exp) -> dict:
    opt = spec.build()
    own = {} if spec.seeds is None else {"seeds": list(exp.seeds_for(spec))}  # fewer seeds than the experiment
    own.update({} if spec.paper is None else {"paper": spec.paper})  # the published column it is a reading of
    own.update({"not run": exp.not_run(spec)} if exp.not_run(spec) else {})  # problems it does not support: why
    return {"label": spec.label, "name": spec.name, "implementation": type(opt).implementation,
            "version": type(opt).version, "params": opt.params(), **own}


def _problem_meta(spec) -> dict:
    problem = spec.build()
    group = getattr(problem, "group", None)  # a suite's function group (BBOB's five), for aggregated views
    box = {"lower": problem.lower.tolist(), "upper": problem.upper.tolist()}  # positions are read against it
    return {"label": spec.label, "name": spec.name, "dim": problem.dim, "optimum": problem.optimum,
            "title": getattr(problem, "title", ""), "base": getattr(problem, "base", None),
            **({"group": group} if group is not None else {}),
            **(box if getattr(problem, "records_positions", False) else {})}


def target_columns(n: int) -> list[str]:
    """The runtimes table's columns for a ladder of ``n`` targets."""
    return [f"t{i}" for i in range(n)]


# -- on disk -------------------------------------------------------------------------------------------


def folder(name: str, root: Path = DEFAULT_ROOT) -> Path:
    return Path(root) / name


def write(dataset: Dataset, path: Path) -> list[Path]:
    """Write ``dataset`` into the folder ``path``; returns the files written."""
    path.mkdir(parents=True, exist_ok=True)
    files = [path / "meta.json", path / "runs.csv", path / "traces.parquet", path / "runtimes.parquet"]
    files[0].write_text(json.dumps(dataset.meta, indent=1, sort_keys=True) + "\n")
    dataset.runs.to_csv(files[1], index_label="run", lineterminator="\n")
    parquet(pa.Table.from_pandas(dataset.traces, preserve_index=False), files[2])
    parquet(pa.Table.from_pandas(dataset.runtimes, preserve_index=True), files[3])
    if dataset.positions is not None:
        files.append(path / POSITIONS)
        parquet(pa.Table.from_pandas(dataset.positions, preserve_index=False), files[-1])
    return files


def parquet(table, path: Path) -> None:
    """Parquet as small as it gets without loss: zstd, floats split by byte, integers delta-coded."""
    encodings = {name: ("BYTE_STREAM_SPLIT" if pa.types.is_floating(field.type) else "DELTA_BINARY_PACKED")
                 for name, field in zip(table.column_names, table.schema)}
    pq.write_table(table, path, compression="zstd", compression_level=19, use_dictionary=False,
                   column_encoding=encodings)


def read_meta(path: Path, format: str, files: tuple[str, ...]) -> dict:
    """``path/meta.json`` of canonical data of ``format`` whose ``files`` are all there, or a
    :class:`CanonicalError` naming what is wrong (no data, not JSON, another format, a missing file)."""
    path = Path(path)
    meta_file = path / "meta.json"
    if not meta_file.is_file():
        raise CanonicalError(f"no canonical data at {path} (expected {meta_file})")
    try:
        meta = json.loads(meta_file.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise CanonicalError(f"{meta_file} is not JSON ({exc}); rewrite it with `beetlebench report NAME --canonical`") from None
    if not isinstance(meta, dict) or meta.get("format") != format:
        found = meta.get("format") if isinstance(meta, dict) else None
        raise CanonicalError(f"{path} holds canonical data of format {found!r}; this beetlebench reads {format!r}")
    absent = [name for name in files if not (path / name).is_file()]
    if absent:
        raise CanonicalError(f"{path} lacks {', '.join(absent)}; rewrite it with `beetlebench report NAME --canonical`")
    return meta


def format_of(path: Path) -> str | None:
    """The ``format`` recorded in ``path/meta.json`` (None if it cannot be read)."""
    try:
        return json.loads((Path(path) / "meta.json").read_text()).get("format")
    except (OSError, ValueError, AttributeError):
        return None


def read(path: Path) -> Dataset:
    """The dataset written into the folder ``path``."""
    meta = read_meta(path, FORMAT, ("runs.csv", "traces.parquet", "runtimes.parquet"))
    runs = pd.read_csv(path / "runs.csv", index_col="run", dtype=RUN_COLUMNS, keep_default_na=False, na_values={"best_f": [""], "evals_used": [""], "wall_s": [""], "nonfinite": [""]})
    runs.index = runs.index.astype("int64")
    traces = pd.read_parquet(path / "traces.parquet").astype(TRACE_COLUMNS)
    runtimes = pd.read_parquet(path / "runtimes.parquet")
    positions = pd.read_parquet(path / POSITIONS).astype(POSITION_COLUMNS) if (path / POSITIONS).is_file() else None
    return Dataset(meta, runs, traces, runtimes, positions)


# -- where a report's data come from ----------------------------------------------------------------------


SOURCES = ("auto", "store", "canonical")


def choose(name: str, store_path: Path, from_store, read_folder, *, source: str = "auto",
           root: Path = DEFAULT_ROOT):
    """``(dataset, where it came from)`` of experiment ``name``: ``from_store(store)`` if the store has
    runs of it (or with ``source="store"``), else ``read_folder(root/NAME)``, its canonical data
    (``source="canonical"``: always). Shared by benchmark and trajectory datasets (``.runs`` each)."""
    if source not in SOURCES:
        raise ValueError(f"source must be one of {', '.join(SOURCES)}, got {source!r}")
    store_path = Path(store_path)
    if source != "canonical" and store_path.exists():
        with Store(store_path) as store:
            dataset = from_store(store)
        if len(dataset.runs) or source == "store":
            return dataset, f"store {store_path}"
    elif source == "store":
        raise StoreError(f"no store at {store_path}; run the experiment first or pass --store")
    path = folder(name, root)
    try:
        return read_folder(path), f"canonical data {path}"
    except CanonicalError as exc:
        where = f"{store_path} has no runs of {name}" if store_path.exists() else f"no store at {store_path}"
        raise CanonicalError(f"{where}, and {exc}; run the experiment first or pass --store") from None


def load(exp: Experiment, store_path: Path, *, source: str = "auto", root: Path = DEFAULT_ROOT,
         seeds: bool = False) -> tuple[Dataset, str]:
    """:func:`choose` for a benchmark experiment; ``seeds``: ``exp`` names other seeds than its file, so
    the canonical data are narrowed to them."""
    dataset, origin = choose(exp.name, store_path, lambda store: from_store(exp, store), read, source=source,
                             root=root)
    if seeds and origin.startswith("canonical"):
        dataset = dataset.select_seeds(exp.seeds)
    return dataset, origin


def mean_wall(name: str, by: tuple[str, ...] = (), root: Path | None = None) -> dict[tuple, float]:
    """The mean wall time per run of experiment ``name``'s committed canonical data (``root/NAME/runs.csv``,
    default :data:`DEFAULT_ROOT`), per value of its columns ``by`` (with none, of all its runs, under the
    key ``()``); empty without them."""
    path = Path(DEFAULT_ROOT if root is None else root) / name / "runs.csv"
    if not path.is_file():
        return {}
    runs = pd.read_csv(path, usecols=["wall_s", *by]).dropna(subset=["wall_s"])
    if not by:
        return {(): float(runs["wall_s"].mean())} if len(runs) else {}
    return {key: float(wall) for key, wall in runs.groupby(list(by))["wall_s"].mean().items()}
