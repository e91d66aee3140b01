"""The results store: one SQLite file (WAL), one row per run, keyed by its spec hash.

Each batch of finished runs is committed in one transaction, so a killed run
loses at most the batches in flight and ``run`` again resumes by skipping the
keys already stored with status ``ok``. A key stored as ``failed`` is tried
again and replaced by the new attempt. Traces are stored as zlib-compressed
little-endian arrays.
"""

from __future__ import annotations

import dataclasses
import json
import sqlite3
import zlib
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd

from harness.run.numerics import NumericsError, check_same

SCHEMA_VERSION = "beetlebench-store-1"
DEFAULT_PATH = Path("results") / "runs.sqlite"

COLUMNS = (
    "key", "implementation", "version", "params", "problem", "dim", "pop_size", "iterations",
    "max_evals", "seed", "status", "error", "best_f", "best_x", "evals_used", "nonfinite", "wall_s",
    "trace", "trace_evals", "versions", "created", "first_hits",
)
_BLOBS = ("best_x", "trace", "trace_evals", "first_hits")  # stored packed
FINALS = tuple(c for c in COLUMNS if c not in _BLOBS)

_SCHEMA = f"""
CREATE TABLE IF NOT EXISTS meta (name TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS runs (
    key TEXT PRIMARY KEY,
    implementation TEXT NOT NULL, version TEXT NOT NULL, params TEXT NOT NULL,
    problem TEXT NOT NULL, dim INTEGER NOT NULL, pop_size INTEGER NOT NULL,
    iterations INTEGER, max_evals INTEGER, seed INTEGER NOT NULL,
    status TEXT NOT NULL CHECK (status IN ('ok', 'failed')), error TEXT,
    best_f REAL, best_x BLOB, evals_used INTEGER, nonfinite INTEGER, wall_s REAL,
    trace BLOB, trace_evals BLOB, versions TEXT, created TEXT NOT NULL, first_hits BLOB
);
INSERT OR IGNORE INTO meta VALUES ('schema', '{SCHEMA_VERSION}');
"""


class StoreError(RuntimeError):
    """The store file cannot be used (not SQLite, not a beetlebench store, unwritable)."""


def pack(array) -> bytes:
    """A 1-D float64/int64 array as compressed little-endian bytes."""
    array = np.asarray(array)
    code = b"f" if array.dtype.kind == "f" else b"i"
    return code + zlib.compress(array.astype("<f8" if code == b"f" else "<i8").tobytes(), 6)


def unpack(blob: bytes | None) -> np.ndarray | None:
    if blob is None:
        return None
    dtype = "<f8" if blob[:1] == b"f" else "<i8"
    return np.frombuffer(zlib.decompress(blob[1:]), dtype=dtype)


class Store:
    """A results store at ``path`` (created on first use)."""

    def __init__(self, path: str | Path = DEFAULT_PATH):
        self.path = Path(path)
        self._check_file()
        self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            self._db = sqlite3.connect(self.path, timeout=30)
            self._check_schema()
            self._db.execute("PRAGMA journal_mode=WAL")
            self.ensure(_SCHEMA)
            self._add_columns()
        except sqlite3.DatabaseError as exc:
            raise StoreError(f"{self.path} is not a usable SQLite store ({exc}); choose another --store path") from None

    def _check_file(self) -> None:
        if self.path.is_dir():
            raise StoreError(f"{self.path} is a directory; --store takes a file path such as results/runs.sqlite")
        if self.path.exists() and self.path.stat().st_size > 0:
            with open(self.path, "rb") as fh:
                if fh.read(16) != b"SQLite format 3\x00":
                    raise StoreError(
                        f"{self.path} is not an SQLite database; refusing to touch it "
                        "(choose another --store path or move the file away)"
                    )

    def _check_schema(self) -> None:
        tables = {row[0] for row in self._db.execute("SELECT name FROM sqlite_master WHERE type='table'")}
        if not tables:
            return
        if "meta" not in tables or "runs" not in tables:
            raise StoreError(f"{self.path} is an SQLite database but not a beetlebench store (tables: {', '.join(sorted(tables))})")
        row = self._db.execute("SELECT value FROM meta WHERE name='schema'").fetchone()
        if row is None or row[0] != SCHEMA_VERSION:
            raise StoreError(f"{self.path} has store schema {row and row[0]!r}; this beetlebench reads {SCHEMA_VERSION!r}")

    def _add_columns(self) -> None:
        """Give a store made before a column of ``runs`` existed that column (NULL in its old rows):
        ``first_hits``, the evaluations at which a run first reached each recorded target."""
        have = {row[1] for row in self._db.execute("PRAGMA table_info(runs)")}
        for name in (c for c in COLUMNS if c not in have):
            try:
                self.ensure(f"ALTER TABLE runs ADD COLUMN {name} BLOB;")
            except sqlite3.OperationalError:  # another process added it meanwhile
                if name not in {row[1] for row in self._db.execute("PRAGMA table_info(runs)")}:
                    raise

    # -- shared by every table of the file (harness.trajectory.store keeps its own) -----------

    def ensure(self, schema: str) -> None:
        """Create a module's own tables in this store file (``CREATE TABLE IF NOT EXISTS ...``), all in one
        transaction: another process opening the file meanwhile sees all of them or none."""
        try:
            self._db.executescript(f"BEGIN IMMEDIATE;\n{schema}\nCOMMIT;")
        except sqlite3.Error:
            if self._db.in_transaction:
                self._db.rollback()
            raise

    def replace_rows(self, table: str, columns, rows) -> None:
        """``INSERT OR REPLACE`` of ``rows`` into ``table``, in one transaction (all or nothing)."""
        with self._db:
            self._db.executemany(_insert(table, columns), rows)

    def select_keys(self, sql: str, keys) -> list:
        """Rows of ``sql`` (whose ``{}`` is the key list of an ``IN``), for any number of keys."""
        keys = list(keys)
        out = []
        for i in range(0, len(keys), 900):  # SQLite's bound-parameter limit
            chunk = keys[i : i + 900]
            out.extend(self._db.execute(sql.format(", ".join("?" * len(chunk))), chunk))
        return out

    def count(self, table: str) -> int:
        return self._db.execute(f"SELECT COUNT(*) FROM {table}").fetchone()[0]

    def rows(self, sql: str) -> list:
        return list(self._db.execute(sql))

    def close(self) -> None:
        self._db.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # -- the numerics of its runs (harness.run.numerics) ----------------------

    @property
    def numerics(self) -> str | None:
        """The numerics profile every run of this store was made under (None before the first)."""
        row = self._db.execute("SELECT value FROM meta WHERE name='numerics'").fetchone()
        return row and row[0]

    def admit(self, records: list[dict]) -> None:
        """Refuse ``records`` made under other numerics than this store's runs (:class:`NumericsError`);
        the first records admitted set the store's."""
        found = sorted({str((rec.get("versions") or {}).get("numerics")) for rec in records})
        if found == ["None"]:
            raise NumericsError("these runs carry no numerics profile (versions['numerics']); records come from "
                                "harness.run.execute, which records it")
        if len(found) > 1:
            raise NumericsError(f"one batch of runs holds several numerics profiles: {'; '.join(found)}")
        ours = self.numerics
        if ours is None:
            self._set_numerics(found[0])
        else:
            check_same(found[0], ours, "these runs were made", f"the runs of {self.path}")

    def _set_numerics(self, fingerprint: str) -> None:
        with self._db:
            self._db.execute("INSERT OR IGNORE INTO meta (name, value) VALUES ('numerics', ?)", (fingerprint,))

    # -- writing ---------------------------------------------------------------

    def put(self, records: list[dict]) -> None:
        """Commit a batch of run records atomically (all or nothing), if their numerics are the store's."""
        if not records:
            return
        self.admit(records)
        self.replace_rows("runs", COLUMNS, [tuple(_encode(name, rec.get(name)) for name in COLUMNS) for rec in records])

    def merge(self, sources) -> dict[str, int]:
        """Copy the runs of other stores into this one, every table of :data:`TABLES` (the benchmark runs,
        and the closed loops once :mod:`harness.trajectory.store` is imported), in one transaction.

        A key present on both sides must hold the same results (each table's ``differs``: timings and
        dates may differ); a failed run is replaced by an ok one, never the other way round. Two
        different ok results under one key, in any table, refuse the whole merge: nothing is written.
        A source holding rows of a table not in :data:`TABLES` is refused too, rather than merged in part.
        """
        incoming: dict[str, dict[str, tuple]] = {name: {} for name in TABLES}
        profile = self.numerics
        for source in sources:
            if Path(source).resolve() == self.path.resolve():
                raise StoreError(f"cannot merge {source} into itself")
            with Store(source) as other:
                present = other._tables()
                unknown = sorted(name for name in present - set(TABLES) - {"meta"} if other.count(name))
                if unknown:
                    raise StoreError(f"{source} holds rows of {', '.join(unknown)}, which this merge does not know; "
                                     "import the module that owns the table first (trajectory_runs: "
                                     "harness.trajectory.store), or merge with `beetlebench merge`")
                held = sum(other.count(name) for name in present & set(TABLES))
                theirs = other.numerics
                if theirs is None and held:
                    raise NumericsError(f"{source} holds runs without a numerics profile (made before profiles were "
                                        "recorded); run them again rather than merge them")
                if theirs is not None:
                    if profile is not None:
                        check_same(theirs, profile, f"the runs of {source} were made", "the others")
                    profile = theirs
                for table in TABLES.values():
                    if table.name not in present:
                        continue
                    rows = incoming[table.name]
                    for row in other._db.execute(f"SELECT {', '.join(table.columns)} FROM {table.name}"):
                        rows.setdefault(row[0], row)
                        table.check(row, rows[row[0]], f"{source} and an earlier source")
        added = replaced = kept = 0
        writes = []
        for table in TABLES.values():
            rows = incoming[table.name]
            if not rows:
                continue
            existing = {}
            if table.name in self._tables():
                existing = {row[0]: row for row in self.select_keys(
                    f"SELECT {', '.join(table.columns)} FROM {table.name} WHERE key IN ({{}})", rows)}
            status = table.columns.index("status")
            new = []
            for key, row in rows.items():
                old = existing.get(key)
                if old is None:
                    added += 1
                elif old[status] == "ok" and row[status] == "ok":
                    table.check(row, old, f"{self.path} and a source")
                    kept += 1
                    continue
                elif row[status] == "ok":
                    replaced += 1
                else:
                    kept += 1
                    continue
                new.append(row)
            writes.append((table, new))
        for table, _ in writes:  # every check passed: now the tables, then all rows in one transaction
            self.ensure(table.schema)
        if profile is not None and self.numerics is None:
            self._set_numerics(profile)
        with self._db:
            for table, rows in writes:
                self._db.executemany(_insert(table.name, table.columns), rows)
        return {"added": added, "replaced": replaced, "kept": kept}

    def _tables(self) -> set[str]:
        return {row[0] for row in self._db.execute("SELECT name FROM sqlite_master WHERE type='table'")}

    # -- reading ---------------------------------------------------------------

    def done(self, keys) -> set[str]:
        """Those of ``keys`` stored with status ok."""
        return {row[0] for row in self.select_keys("SELECT key FROM runs WHERE status='ok' AND key IN ({})", keys)}

    def __len__(self) -> int:
        return self.count("runs")

    def runs(self, keys=None, *, traces: bool = False) -> pd.DataFrame:
        """Run records as a DataFrame (all runs, or those of ``keys``), one row per run."""
        columns = COLUMNS if traces else FINALS
        sql = f"SELECT {', '.join(columns)} FROM runs"
        cursor = self._db.execute(sql + " ORDER BY key") if keys is None else self.select_keys(sql + " WHERE key IN ({})", keys)
        frame = pd.DataFrame(list(cursor), columns=list(columns))
        for name in _BLOBS:
            if name in frame:
                frame[name] = [unpack(b) for b in frame[name]]
        return frame



_RESULTS = ("status", "best_f", "best_x", "evals_used", "nonfinite", "trace", "trace_evals", "first_hits")


def _differs(a: tuple, b: tuple) -> str | None:
    """The first result (column) in which two ok benchmark rows of one key differ, or None: timings,
    versions and dates may differ, and a run stored before first hits were recorded (``first_hits``
    NULL) is the same result as one with them."""
    for name in _RESULTS:
        i = COLUMNS.index(name)
        if name == "first_hits" and (a[i] is None or b[i] is None):
            continue
        if name in _BLOBS:
            same = np.array_equal(unpack(a[i]), unpack(b[i]), equal_nan=True)
        else:
            same = a[i] == b[i]
        if not same:
            return name
    return None


@dataclasses.dataclass(frozen=True)
class Table:
    """A table of runs that :meth:`Store.merge` copies: its ``name``, ``schema`` (``CREATE TABLE IF NOT
    EXISTS``), ``columns`` (``key`` first, ``status`` among them) and ``differs(a, b)``, the first result
    in which two ok rows of one key differ (None: the same result)."""

    name: str
    schema: str
    columns: tuple[str, ...]
    differs: Callable[[tuple, tuple], str | None]

    def check(self, a: tuple, b: tuple, where: str) -> None:
        """Two rows of one key must hold the same result when both are ok (:class:`StoreError` if not)."""
        status = self.columns.index("status")
        if a[status] == b[status] == "ok":
            what = self.differs(a, b)
            if what is not None:
                raise StoreError(f"run {a[0]} ({self.name}) has different {what} in {where}; refusing to merge")


#: The tables :meth:`Store.merge` copies, by name; a wing with a table of its own adds it (:func:`register`).
TABLES: dict[str, Table] = {}


def register(table: Table) -> Table:
    """Add ``table`` to those :meth:`Store.merge` copies."""
    TABLES[table.name] = table
    return table


register(Table("runs", _SCHEMA, COLUMNS, _differs))


def _insert(table: str, columns) -> str:
    return f"INSERT OR REPLACE INTO {table} ({', '.join(columns)}) VALUES ({', '.join('?' * len(columns))})"


def _encode(name: str, value):
    if value is None:
        return None
    if name in _BLOBS:
        return pack(value)
    if name in ("params", "versions"):
        return json.dumps(value, sort_keys=True)
    if isinstance(value, np.generic):
        return value.item()
    return value
