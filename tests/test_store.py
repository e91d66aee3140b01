"""The SQLite results store: round trips, atomic batches, refusing files that are not stores."""

import sqlite3

import numpy as np
import pytest

from harness.run.numerics import fingerprint
from harness.run.store import Store, StoreError, pack, unpack


def record(key, status="ok", **extra):
    rec = dict(key=key, implementation="DBO", version="1", params={"b": 0.3}, problem="f1", dim=3, pop_size=30,
               iterations=10, max_evals=None, seed=int(key[-1]), status=status, error=None,
               best_f=1.5e-300, best_x=np.array([1e-160, -2.0, np.pi]), evals_used=330, nonfinite=0, wall_s=0.01,
               trace=np.geomspace(1e4, 1.5e-300, 11), trace_evals=np.arange(30, 331, 30), versions={"numpy": "x", "numerics": fingerprint()},
               created="2026-01-01T00:00:00+00:00")
    rec.update(extra)
    return rec


def test_pack_round_trips_exactly():
    for array in (np.array([0.0, -0.0, 1e-320, np.inf, 5e300]), np.arange(5, dtype=np.int64) * 10**12):
        back = unpack(pack(array))
        assert back.dtype.kind == array.dtype.kind and np.array_equal(back, array)


def test_records_round_trip_bit_for_bit(tmp_path):
    with Store(tmp_path / "runs.sqlite") as store:
        store.put([record("k0"), record("k1")])
        frame = store.runs(traces=True)
    assert list(frame["key"]) == ["k0", "k1"]
    row = frame.iloc[0]
    assert row["best_f"] == 1.5e-300
    assert np.array_equal(row["best_x"], record("k0")["best_x"])
    assert np.array_equal(row["trace"], record("k0")["trace"])
    assert np.array_equal(row["trace_evals"], np.arange(30, 331, 30))


def test_done_lists_only_ok_keys_and_failed_runs_are_replaced(tmp_path):
    with Store(tmp_path / "s.sqlite") as store:
        store.put([record("k0"), record("k1", status="failed", error="Traceback ...", best_f=None)])
        assert store.done(["k0", "k1", "k2"]) == {"k0"}
        store.put([record("k1")])
        assert store.done(["k0", "k1"]) == {"k0", "k1"}
        assert len(store) == 2


def test_a_batch_is_all_or_nothing(tmp_path):
    with Store(tmp_path / "s.sqlite") as store:
        store.put([record("k0")])
        with pytest.raises(sqlite3.IntegrityError):
            store.put([record("k1"), record("k2", status="not-a-status")])
        assert store.done(["k0", "k1", "k2"]) == {"k0"}


def test_tables_are_created_all_or_none(tmp_path):
    """A schema is one transaction: a reader never sees a store with some of its tables (a half-made store
    is 'not a beetlebench store'), and a failing schema leaves nothing behind."""
    path = tmp_path / "s.sqlite"
    with Store(path) as store:
        with pytest.raises(sqlite3.OperationalError):
            store.ensure("CREATE TABLE first (a INTEGER);\nCREATE TABLE broken (;")
        tables = {row[0] for row in store.rows("SELECT name FROM sqlite_master WHERE type='table'")}
        assert tables == {"meta", "runs"}
        store.put([record("k0")])  # the connection is usable after the failure
    with Store(path) as again:
        assert again.done(["k0"]) == {"k0"}


def test_reopening_keeps_everything(tmp_path):
    path = tmp_path / "s.sqlite"
    with Store(path) as store:
        store.put([record(f"k{i}") for i in range(5)])
    with Store(path) as store:
        assert len(store) == 5


def test_a_file_that_is_not_sqlite_is_refused_and_left_untouched(tmp_path):
    path = tmp_path / "notes.sqlite"
    path.write_bytes(b"these are my notes, not a database\n" * 10)
    before = path.read_bytes()
    with pytest.raises(StoreError, match="is not an SQLite database"):
        Store(path)
    assert path.read_bytes() == before


def test_an_sqlite_database_of_another_program_is_refused_and_left_untouched(tmp_path):
    path = tmp_path / "other.sqlite"
    db = sqlite3.connect(path)
    db.execute("CREATE TABLE accounts (id INTEGER, owner TEXT)")
    db.execute("INSERT INTO accounts VALUES (1, 'ada')")
    db.commit()
    db.close()
    before = path.read_bytes()
    with pytest.raises(StoreError, match="not a beetlebench store"):
        Store(path)
    assert path.read_bytes() == before


def test_a_directory_is_refused(tmp_path):
    with pytest.raises(StoreError, match="is a directory"):
        Store(tmp_path)
