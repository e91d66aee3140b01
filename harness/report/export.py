"""Stored runs as tidy tables (Parquet or CSV): one row per run, and optionally one per trace point."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

FORMATS = ("parquet", "csv")


def finals(runs: pd.DataFrame) -> pd.DataFrame:
    """One row per run: the store's columns without the arrays (best_x and the traces)."""
    return runs.drop(columns=[c for c in ("best_x", "trace", "trace_evals") if c in runs])


def traces(runs: pd.DataFrame) -> pd.DataFrame:
    """One row per recorded iteration of each run: key, iteration, evals, best_so_far."""
    long = runs[["key", "trace", "trace_evals"]].explode(["trace", "trace_evals"])
    long["iteration"] = long.groupby("key").cumcount()
    long = long.rename(columns={"trace": "best_so_far", "trace_evals": "evals"})
    return long[["key", "iteration", "evals", "best_so_far"]].astype({"evals": "int64", "best_so_far": "float64"})


def write(frame: pd.DataFrame, path: Path, fmt: str) -> Path:
    """``frame`` into ``path`` as ``fmt`` (parquet or csv); the folder is made if needed."""
    if fmt not in FORMATS:
        raise ValueError(f"format must be one of {', '.join(FORMATS)}, got {fmt!r}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if fmt == "csv":
        frame.to_csv(path, index=False)
    else:
        frame.to_parquet(path, index=False)
    return path


def traces_path(path: Path) -> Path:
    """Where the traces go beside the runs' table ``path``: ``NAME-traces.EXT``."""
    path = Path(path)
    return path.with_name(path.stem + "-traces" + path.suffix)
