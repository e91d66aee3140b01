"""History-free controllers: a closed loop's bits depend on its inputs, never on what the process ran before.

Issue 23 found SCP-CVXPY's numbers depending on the previous solve in the process (cvxpy kept its
last Clarabel solver and updated its data, under the first data's equilibration). Here every
registered controller, exact, metaheuristic or baseline, runs on a scenario with zones and one
without, in the order zones, none, none, zones: each scenario twice, once right after itself and
once with the other between, after and before the other; each pair must agree in every series bit
for bit but the wall times. Then a small trajectory experiment runs in this process (after all of
that) and in two spawned workers with its tasks shuffled, and the two stores must agree run for
run; an exact solver's seed enters none of its numbers, so its seeds 0 and 1, run in different
tasks, must agree too.
"""

import json
import random

import numpy as np
import pytest

import optimizers
import optimizers.exact  # noqa: F401  (registers the exact solvers)
from harness.run.execute import Summary, drive
from harness.run.store import Store
from harness.trajectory import execute as trajectory_execute
from harness.trajectory.experiment import parse
from harness.trajectory.loop import Trajectory, closed_loop
from harness.trajectory.store import TrajectoryStore

#: What a run measures of the clock, not of its inputs.
CLOCK_SERIES = ("solve_s", "reference_solve_s")
CLOCK_SUMMARY = ("solve_median_ms", "solve_p95_ms", "time_ratio")
SETTINGS = dict(seeds=[0], duration=3, iterations=3, pop_size=6, reference="IPOPT-NMPC")


def same_bits(a, b) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def differing(first: dict, second: dict) -> list[str]:
    """The series (by name) in which two runs' records differ, the clock's left out."""
    assert first.keys() == second.keys()
    return [name for name in first if name not in CLOCK_SERIES and not same_bits(first[name], second[name])]


def measured(summary: dict) -> str:
    """A run's summary without what it measured of the clock, as exact text (NaN equals NaN)."""
    return json.dumps({k: v for k, v in summary.items() if k not in CLOCK_SUMMARY}, sort_keys=True)


def series(result: Trajectory) -> dict:
    return {name: getattr(result, name) for name in Trajectory.SERIES}


#: Every registered optimizer that can plan the horizon (D = Np x 2 = 20): SHGO's simplicial start has
#: 2**D + 1 vertices and refuses D > 10 (tests/test_scipy_global.py).
CONTROLLERS = [name for name in optimizers.available() if name != "SHGO"]


@pytest.mark.parametrize("name", CONTROLLERS)
def test_a_controller_gives_the_same_bits_whatever_ran_before_in_the_process(name):
    order = ("posture4", "posture1", "posture1", "posture4")
    runs = [closed_loop(name, scenario, **SETTINGS) for scenario in order]
    for i, j in ((0, 3), (1, 2)):
        assert runs[i].spec == runs[j].spec
        assert differing(series(runs[i]), series(runs[j])) == [], f"{name} on {order[i]}: run {i + 1} vs {j + 1}"


EXPERIMENT = """
kind = "trajectory"
scenarios = ["posture4", "posture1"]
seeds = [0, 1]
duration = 3
reference = "IPOPT-NMPC"
[budget]
iterations = 3
pop_size = 6
[[controllers]]
name = "AEDBO"
[[controllers]]
name = "PSO"
[[controllers]]
name = "IPOPT-NMPC"
seeds = [0, 1]
[[controllers]]
name = "SCP-CVXPY"
seeds = [0, 1]
"""


def run_tasks(exp, path, workers: int, shuffle: int | None) -> dict:
    """``exp`` run into a new store at ``path`` as one task per seed (the order shuffled by the seed
    ``shuffle``, or as planned), by ``workers`` workers; its ok runs by key."""
    tasks, _ = trajectory_execute.plan(exp, set(), batch_size=1)
    if shuffle is not None:
        random.Random(shuffle).shuffle(tasks)
    with Store(path) as store:
        runs = TrajectoryStore(store)
        summary = drive(tasks, trajectory_execute.execute, trajectory_execute.failed_records, runs,
                        Summary(planned=len(tasks), skipped=0), name=exp.name, workers=workers, progress=False)
        assert summary.failed == 0 and summary.ok == len(tasks), summary.errors
        return {row.key: row for row in runs.runs(series=True).itertuples()}


def test_a_trajectory_experiment_stores_the_same_bits_with_one_or_two_workers_in_any_task_order(tmp_path):
    exp = parse(EXPERIMENT, "history-free")
    one = run_tasks(exp, tmp_path / "one.sqlite", workers=1, shuffle=None)
    two = run_tasks(exp, tmp_path / "two.sqlite", workers=2, shuffle=23)
    assert one.keys() == two.keys() and len(one) == 2 * 2 * 4
    for key, a in one.items():
        b = two[key]
        assert differing(a.series, b.series) == [], f"{a.controller} on {a.scenario}, seed {a.seed}"
        assert measured(a.summary) == measured(b.summary)
    exact = {}
    for a in one.values():
        if a.kind == "exact":
            exact.setdefault((a.controller, a.scenario), []).append(a.series)
    assert len(exact) == 4 and all(differing(*pair) == [] for pair in exact.values())
