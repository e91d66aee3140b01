"""The canonical data of a trajectory experiment: everything its report is built from, small enough for git.

As for benchmark experiments (:mod:`harness.report.canonical`), a trajectory report is always built
from a :class:`Dataset`: taken from the store (:func:`from_store`) or read from ``results/NAME/``
(:func:`read`), where :func:`write` puts it. Both give the same dataset, so the same report, byte for
byte: in a fresh clone without a store, ``beetlebench report paper-trajectory`` rebuilds the
committed one.

``results/NAME/``:

- ``meta.json``: the format, the experiment (name, description, its TOML text), the package versions
  and numerics profiles the runs recorded, and the machine the dataset was taken on;
- ``runs.csv``: one row per run: controller label, scenario label, seed, status, kind, wall time, the
  run's key in the store, and its metrics (:func:`~harness.trajectory.summary.run_summary`, computed
  from the full series, at full precision);
- ``series.parquet``: the series the figures draw, per run and step: t, the state (x, y, psi, v,
  omega), |delta|'s angle, the tracking error and the control applied (NaN after the last step).
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa

from harness.report.canonical import DEFAULT_ROOT, choose, machine, parquet, read_meta
from harness.trajectory.experiment import TrajectoryExperiment, all_runs
from harness.trajectory.store import TrajectoryStore
from harness.trajectory.summary import COUNTS, run_summary

FORMAT = "beetlebench-trajectory-canonical-1"
RUN_COLUMNS = {"label": "str", "scenario_label": "str", "seed": "int64", "status": "str", "kind": "str",
               "wall_s": "float64", "key": "str"}
STATE = ("x", "y", "psi", "v", "omega")
CONTROL = ("u_v", "u_omega")


@dataclasses.dataclass(frozen=True)
class Dataset:
    """The runs of a trajectory experiment as its report needs them.

    ``runs``: one row per run (:data:`RUN_COLUMNS`, and ``summary``: the metrics as a dict, None for a
    failed run); ``series``: per run (the row's index) the arrays the figures draw, ``t_s`` (K+1,),
    ``state`` (K+1, 5), ``control`` (K, 2), ``delta_deg`` and ``error_m`` (K+1,).
    """

    meta: dict
    runs: pd.DataFrame
    series: dict[int, dict[str, np.ndarray]]

    def ok(self) -> pd.DataFrame:
        return self.runs[self.runs["status"] == "ok"]

    def select(self, exp: TrajectoryExperiment) -> "Dataset":
        """The runs ``exp`` plans (by controller, scenario and seed: keys hold the numerics of a machine)."""
        planned = {(c.label, s.label, seed) for c, s, seed, _, _ in all_runs(exp)}
        keep = [i for i, row in self.runs.iterrows() if (row["label"], row["scenario_label"], row["seed"]) in planned]
        return Dataset(self.meta, self.runs.loc[keep], {i: self.series[i] for i in keep if i in self.series})


def _figure_series(series: dict) -> dict[str, np.ndarray]:
    return {name: np.asarray(series[name]) for name in ("t_s", "state", "control", "delta_deg", "error_m")}


def collect(exp: TrajectoryExperiment, store: TrajectoryStore, *, series: bool = False) -> pd.DataFrame:
    """One row per planned run of ``exp`` in the store, labelled as in ``exp`` (label, scenario_label)."""
    index = pd.DataFrame([(key, c.label, s.label) for c, s, _, key, _ in all_runs(exp)],
                         columns=["key", "label", "scenario_label"])
    return index.merge(store.runs(index["key"], series=series), on="key", how="inner").reset_index(drop=True)


def from_store(exp: TrajectoryExperiment, store: TrajectoryStore) -> Dataset:
    """The dataset of ``exp``'s runs in ``store`` (runs not stored yet are simply absent); each run's
    metrics are computed from its full series by this code."""
    stored = collect(exp, store, series=True)
    scenarios = {sc.label: sc.build() for sc in exp.scenarios}
    summaries, series = [], {}
    for i, row in stored.iterrows():
        if row["status"] == "ok":
            summaries.append(run_summary(row["series"], scenarios[row["scenario_label"]]))
            series[i] = _figure_series(row["series"])
        else:
            summaries.append(None)
    runs = stored[list(RUN_COLUMNS)].astype(RUN_COLUMNS).assign(summary=summaries)
    versions = sorted({json.dumps(v, sort_keys=True) for v in stored["versions"] if v})
    meta = {"format": FORMAT, "experiment": {"name": exp.name, "description": exp.description, "source": exp.source},
            "versions": versions, "machine": machine()}
    return Dataset(meta, runs, series)


# -- on disk -----------------------------------------------------------------------------------------


def write(dataset: Dataset, path: Path) -> list[Path]:
    """Write ``dataset`` into the folder ``path``; returns the files written."""
    path = Path(path)
    path.mkdir(parents=True, exist_ok=True)
    files = [path / "meta.json", path / "runs.csv", path / "series.parquet"]
    files[0].write_text(json.dumps(dataset.meta, indent=1, sort_keys=True) + "\n")
    metrics = pd.DataFrame([s or {} for s in dataset.runs["summary"]], index=dataset.runs.index)
    dataset.runs.drop(columns="summary").join(metrics).to_csv(files[1], index_label="run", lineterminator="\n")
    blocks = []
    for i, s in sorted(dataset.series.items()):
        K = len(s["t_s"])
        control = np.vstack([s["control"], np.full((1, len(CONTROL)), np.nan)])
        block = {"run": np.full(K, i, dtype=np.int64), "step": np.arange(K, dtype=np.int64), "t_s": s["t_s"],
                 **{name: s["state"][:, j] for j, name in enumerate(STATE)},
                 **{name: control[:, j] for j, name in enumerate(CONTROL)},
                 "delta_deg": s["delta_deg"], "error_m": s["error_m"]}
        blocks.append(pd.DataFrame(block))
    table = pd.concat(blocks, ignore_index=True) if blocks else pd.DataFrame(columns=["run", "step"])
    parquet(pa.Table.from_pandas(table, preserve_index=False), files[2])
    return files


def read(path: Path) -> Dataset:
    """The dataset written into the folder ``path``."""
    path = Path(path)
    meta = read_meta(path, FORMAT, ("runs.csv", "series.parquet"))
    table = pd.read_csv(path / "runs.csv", index_col="run", dtype=RUN_COLUMNS, keep_default_na=False,
                        na_values={name: [""] for name in ("wall_s",)})
    metric_columns = [c for c in table.columns if c not in RUN_COLUMNS]
    metrics = table[metric_columns].replace("", np.nan).astype("float64")
    summaries = [None if row["status"] != "ok" else {c: _plain(c, metrics.at[i, c]) for c in metric_columns}
                 for i, row in table.iterrows()]
    runs = table[list(RUN_COLUMNS)].assign(summary=summaries)
    long = pd.read_parquet(path / "series.parquet")
    series = {}
    for i, group in long.groupby("run", sort=True):
        series[int(i)] = {"t_s": group["t_s"].to_numpy(), "state": group[list(STATE)].to_numpy(),
                          "control": group[list(CONTROL)].to_numpy()[:-1], "delta_deg": group["delta_deg"].to_numpy(),
                          "error_m": group["error_m"].to_numpy()}
    return Dataset(meta, runs, series)


def _plain(name: str, value: float):
    """A metric as run_summary gives it: counts are ints, the rest floats."""
    return int(value) if name in COUNTS else float(value)


def load(exp: TrajectoryExperiment, store_path: Path, *, source: str = "auto", root: Path = DEFAULT_ROOT,
         ) -> tuple[Dataset, str]:
    """``(dataset, where it came from)`` of ``exp``: the store's runs if it has any (or with
    ``source="store"``), else the canonical data in ``root/NAME`` narrowed to the runs ``exp`` plans
    (:func:`harness.report.canonical.choose`)."""
    dataset, origin = choose(exp.name, store_path, lambda store: from_store(exp, TrajectoryStore(store)), read,
                             source=source, root=root)
    return (dataset.select(exp) if origin.startswith("canonical") else dataset), origin
