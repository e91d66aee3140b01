"""The main job run twice gives the same store: `run` of a small trajectory and a small benchmark
experiment, the store removed, `run` again, and every table holds the same keys with the same results,
row for row (each table's own ``differs``: what the runs measured of the clock left out).

This is `beetlebench reproduce`'s promise after `rm results/runs.sqlite`, on experiments small enough
for a test: every kind of controller (metaheuristic, IPOPT, SCP) with the reference sampled every 2nd
step, and benchmark runs of two algorithms, all in this process (the second run after the first).
"""

import sqlite3

from harness.cli import main
from harness.run.store import TABLES

TRAJECTORY = """
kind = "trajectory"
name = "rerun-trajectory"
scenarios = ["posture4", "posture2"]
seeds = [0, 1]
duration = 4
reference = "IPOPT-NMPC"
reference_every = 2
[budget]
iterations = 3
pop_size = 6
[[controllers]]
name = "DBO"
[[controllers]]
name = "IPOPT-NMPC"
[[controllers]]
name = "SCP-CVXPY"
"""

BENCHMARK = """
name = "rerun-benchmark"
seeds = [0, 1, 2]
pop_size = 10
problems = ["f1", "f5", "f10"]
[budget]
iterations = 20
[[algorithms]]
name = "HHO"
[[algorithms]]
name = "AEDBO"
"""


def rows(path) -> dict[str, dict[str, tuple]]:
    """Every registered table's rows by key."""
    with sqlite3.connect(path) as db:
        present = {name for (name,) in db.execute("SELECT name FROM sqlite_master WHERE type='table'")}
        return {name: {row[0]: row for row in db.execute(f"SELECT {', '.join(t.columns)} FROM {name}")}
                for name, t in TABLES.items() if name in present}


def test_a_second_run_after_removing_the_store_gives_the_same_store_row_for_row(tmp_path):
    files = []
    for name, text in (("trajectory.toml", TRAJECTORY), ("benchmark.toml", BENCHMARK)):
        files.append(tmp_path / name)
        files[-1].write_text(text)
    store = tmp_path / "runs.sqlite"
    stores = []
    for _ in range(2):
        for file in files:
            assert main(["run", str(file), "--store", str(store), "--workers", "1", "--no-progress"]) == 0
        stores.append(rows(store))
        store.unlink()
    first, second = stores
    assert first.keys() == second.keys() == {"runs", "trajectory_runs"}
    assert len(first["runs"]) == 2 * 3 * 3 and len(first["trajectory_runs"]) == 2 * (2 + 1 + 1)
    for name, table in TABLES.items():
        assert first[name].keys() == second[name].keys(), name
        status = table.columns.index("status")
        for key, row in first[name].items():
            assert row[status] == second[name][key][status] == "ok"
            assert table.differs(row, second[name][key]) is None, (name, row[1:5])
