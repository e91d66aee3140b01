"""The closed loop: lockstep = alone, the paper's outcomes with IPOPT, bad input, store, CLI, report."""

import dataclasses
import sqlite3

import numpy as np
import pandas as pd
import pytest

from harness.cli import main
from harness.trajectory import execute as trajectory_execute
from harness.trajectory import canonical as trajectory_canonical
from harness.trajectory import report as trajectory_report
from harness.trajectory.loop import closed_loop, step_seeds
from harness.run.store import Store
from harness.trajectory.experiment import load, parse
from harness.trajectory.store import TrajectoryStore
from harness.trajectory.summary import holding
from optimizers.base import Optimizer
from problems import trajectory as tr

QUICK = dict(iterations=4, pop_size=8, reference=None)
METAHEURISTICS = ["DBO", "AEDBO", "PSO", "GWO"]


@pytest.mark.parametrize("name", METAHEURISTICS)
def test_seed_gives_the_same_trajectory_alone_or_in_a_lockstep_batch(name):
    batch = closed_loop(name, "posture3", seeds=[3, 5, 8], duration=6, **QUICK)
    alone = closed_loop(name, "posture3", seeds=[5], duration=6, **QUICK)
    for series in ("state", "control", "objective", "evaluations", "error_m"):
        assert np.array_equal(getattr(batch, series)[1], getattr(alone, series)[0]), series
    assert not np.array_equal(batch.state[0], batch.state[1])


def test_step_seeds_are_distinct_per_seed_and_step():
    seeds = {s for k in range(300) for s in step_seeds(range(20), k)}
    assert len(seeds) == 20 * 300


def first_time(trajectory, optimum_deg):
    near = np.abs(((trajectory.delta_deg[0] - optimum_deg) + 180) % 360 - 180) <= 2.0
    return trajectory.t_s[np.argmax(near)] if near.any() else np.inf


@pytest.mark.parametrize("name, factor", [("posture1", 4), ("posture2", 10), ("posture3", 4), ("posture4", 10)])
def test_ipopt_forms_the_configuration_without_a_collision(name, factor):
    sc = tr.scenario(name)
    run = closed_loop("IPOPT-NMPC", name, seeds=[0], duration=300)
    assert run.collisions[0] == 0 and run.path_clearance_m.min() > 0
    assert first_time(run, sc.optimum_deg) < 200
    assert run.error_m[0, 0] / max(run.error_m[0, 200], 1e-12) >= factor
    assert np.all(run.success) and np.array_equal(run.objective, run.reference_objective)
    assert run.t_s.shape == (301,) and run.state.shape == (1, 301, 5) and run.control.shape == (1, 300, 2)


def test_a_metaheuristic_step_records_evaluations_and_the_reference_gap():
    run = closed_loop("DBO", "posture1", seeds=[0, 1], duration=4, iterations=5, pop_size=10)
    assert np.all(run.evaluations == 1 + 10 + 5 * 10)  # the warm start, the population, 5 iterations
    assert np.all(np.isfinite(run.reference_objective)) and np.all(run.reference_success)
    assert np.all(run.objective >= run.reference_objective - 1.0)  # IPOPT's local optimum is hard to beat


@dataclasses.dataclass(frozen=True)
class Picky(Optimizer):
    """An exact solver for some other kind of problem."""

    kind = "exact"

    def supports(self, problem):
        return False


@pytest.mark.parametrize("call, error, text", [
    (lambda: closed_loop("DBO", "posture9", duration=2), LookupError, "unknown scenario 'posture9'"),
    (lambda: closed_loop("DBO", tr.scenario("posture3").with_start(-2700, -12000), duration=2), ValueError,
     "inside a hazard"),
    (lambda: closed_loop("DBO", "posture1", horizon=0, duration=2), ValueError, "horizon Np must be an integer >= 1"),
    (lambda: closed_loop(Picky(), "posture1", duration=2), ValueError, "does not support the horizon problem"),
    (lambda: closed_loop("NotAnOptimizer", "posture1", duration=2), LookupError, "unknown optimizer"),
    (lambda: closed_loop("DBO", "posture1", duration=2.5), ValueError, "multiple of Ts"),
    (lambda: closed_loop("DBO", "posture1", duration=2, iterations=0), ValueError, "iterations must be a positive"),
])
def test_bad_input_is_a_one_line_error(call, error, text):
    with pytest.raises(error, match=text) as info:
        call()
    assert "\n" not in str(info.value)


EXPERIMENT = """
kind = "trajectory"
name = "tiny"
scenarios = ["posture1", {name = "posture3", start = [-3000, -10000]}]
seeds = [0, 1]
duration = 4
reference = "IPOPT-NMPC"
[budget]
iterations = 3
pop_size = 6
[[controllers]]
name = "DBO"
[[controllers]]
name = "IPOPT-NMPC"
[[controllers]]
name = "NotRegisteredYet"
"""


def test_experiment_runs_are_stored_and_resume(tmp_path):
    exp = parse(EXPERIMENT, "tiny")
    assert [c.label for c in exp.controllers] == ["DBO", "IPOPT-NMPC"] and exp.missing[0].name == "NotRegisteredYet"
    assert exp.controllers[1].seeds == (0,)
    path = tmp_path / "runs.sqlite"
    with Store(path) as store:
        runs = TrajectoryStore(store)
        first = trajectory_execute.run(exp, runs, workers=1, progress=False)
        assert (first.planned, first.ok, first.failed, first.skipped) == (6, 6, 0, 0)
        again = trajectory_execute.run(exp, runs, workers=1, progress=False)
        assert (again.ok, again.skipped) == (0, 6)
        stored = runs.runs(series=True)
        one = stored[(stored["controller"] == "DBO") & (stored["seed"] == 1) & (stored["scenario"] == "posture1")]
        key = one["key"].iloc[0]
        with sqlite3.connect(path) as other:  # another process losing one row
            other.execute("DELETE FROM trajectory_runs WHERE key = ?", (key,))
        resumed = trajectory_execute.run(exp, runs, workers=1, progress=False)
        assert (resumed.ok, resumed.skipped) == (1, 5)
        fresh = runs.runs([key], series=True)["series"].iloc[0]
        direct = closed_loop("DBO", "posture1", seeds=[1], duration=4, iterations=3, pop_size=6)
        assert np.array_equal(fresh["state"], direct.state[0]) and np.array_equal(fresh["t_s"], direct.t_s)
        assert len(store) == 0  # the benchmark table is untouched
        out = tmp_path / "report"
        dataset = trajectory_canonical.from_store(exp, runs)
        trajectory_report.write(exp, dataset, out)
    text = (out / "index.md").read_text()
    assert (out / "posture1.png").exists() and (out / "posture1.svg").exists() and (out / "timings.md").exists()
    assert "| DBO | 2 |" in text and "| IPOPT-NMPC | 1 |" in text and "NotRegisteredYet" in text
    assert "solve median ms" not in text and "solve median ms" in (out / "timings.md").read_text()
    trajectory_canonical.write(dataset, tmp_path / "canonical")
    back = trajectory_canonical.read(tmp_path / "canonical")
    assert trajectory_report.markdown(exp, back) == text  # the canonical data rebuild the same report
    assert back.runs.drop(columns="summary").equals(dataset.runs.drop(columns="summary"))
    assert pd.DataFrame(list(back.runs["summary"])).equals(pd.DataFrame(list(dataset.runs["summary"])))  # NaN-aware
    for i, series in dataset.series.items():
        assert all(np.array_equal(series[k], back.series[i][k]) for k in series)


def test_paper_trajectory_experiment_loads():
    exp = load("paper-trajectory")
    assert [s.name for s in exp.scenarios] == ["posture1", "posture2", "posture3", "posture4"]
    assert exp.settings.duration == 300 and exp.settings.horizon == 10 and exp.settings.iterations == 50
    labels = [c.label for c in exp.controllers + exp.missing]
    assert labels == ["AEDBO", "DBO", "PSO", "GWO", "IPOPT-NMPC", "SCP-CVXPY"]
    for c in exp.controllers:
        assert len(c.seeds) == (1 if c.kind == "exact" else 20)


def test_paper_trajectory_tasks_run_longest_first():
    """Lockstep batches before single exact seeds, the postures with zones before those without, every run once."""
    exp = load("paper-trajectory")
    tasks, skipped = trajectory_execute.plan(exp, set())
    kinds = [t.controller.kind for t in tasks]
    assert skipped == 0 and kinds == sorted(kinds, key=lambda k: k == "exact") and kinds.count("exact") == 8
    zones = [len(t.scenario.build().hazards) for t in tasks if t.controller.kind != "exact"]
    assert zones == sorted(zones, reverse=True) and zones[0] > zones[-1]
    assert sorted(k for t in tasks for k in t.keys) == sorted(run[3] for run in trajectory_execute.all_runs(exp))


def test_trajectory_tasks_run_longest_expected_first_and_the_unknown_after():
    """With expected seconds per run (the committed wall times), the longest expected task first (an exact
    solver's long single seed before a short lockstep batch), the tasks without an expectation after."""
    exp = load("paper-trajectory")
    expected = {(c.label, s.label): (100.0 if c.label == "SCP-CVXPY" and s.label == "posture4" else 1.0)
                for c in exp.controllers for s in exp.scenarios if c.label != "PSO"}
    tasks, _ = trajectory_execute.plan(exp, set(), expected=expected)
    lengths = [expected.get((t.controller.label, t.scenario.label)) for t in tasks]
    assert (tasks[0].controller.label, tasks[0].scenario.label) == ("SCP-CVXPY", "posture4")
    known = [x * len(t.seeds) for x, t in zip(lengths, tasks) if x is not None]
    assert known == sorted(known, reverse=True) and lengths[len(known):] == [None] * 4
    assert {t.controller.label for t in tasks[len(known):]} == {"PSO"}
    committed = trajectory_execute.expected_seconds("paper-trajectory")
    assert set(committed) == {(c.label, s.label) for c in exp.controllers for s in exp.scenarios}


@pytest.mark.parametrize("change, text", [
    ("horizon = 0", "horizon Np must be an integer >= 1"),
    ('scenarios = ["posture7"]', "unknown scenario"),
    ('scenarios = [{name = "posture4", start = [-500, 15000]}]', "inside a hazard"),
    ("colour = 3", "unknown key"),
])
def test_bad_experiment_files(change, text):
    key = change.split(" = ")[0]
    lines = [line for line in EXPERIMENT.splitlines() if not line.startswith(key + " ")]
    with pytest.raises(ValueError, match=text):
        parse("\n".join([lines[1], change, *lines[2:]]), "bad")


def cli(*argv):
    """The command line with --debug: a user error raises instead of becoming exit code 2."""
    return main(["--debug", *map(str, argv)])


@pytest.mark.parametrize("argv, error, text", [
    (["trajectory", "posture9"], LookupError, "unknown scenario or trajectory experiment 'posture9'"),
    (["trajectory", "posture3", "--start=-2700,-12000"], ValueError, "inside a hazard"),
    (["trajectory", "posture1", "--horizon", "0"], ValueError, "horizon Np must be an integer >= 1"),
    (["trajectory", "posture1", "--controllers", "NotAnOptimizer"], LookupError, "unknown optimizer"),
    (["trajectory", "posture1", "--workers", "0"], ValueError, "--workers"),
])
def test_cli_bad_input_raises_one_line_user_errors(tmp_path, argv, error, text):
    with pytest.raises(error, match=text) as info:
        cli(*argv, "--store", tmp_path / "s.sqlite", "--no-progress", "--duration", "2")
    assert "\n" not in str(info.value)


def test_cli_runs_a_scenario_and_resumes(tmp_path, capsys):
    argv = ["trajectory", "posture2", "--controllers", "IPOPT-NMPC", "--duration", "5", "--store",
            tmp_path / "s.sqlite", "--workers", "1", "--no-progress"]
    assert cli(*argv) == 0
    assert "1 runs: 1 ok" in capsys.readouterr().out
    assert cli(*argv) == 0
    assert "1 already stored" in capsys.readouterr().out


def test_holding_is_the_share_of_time_at_the_optimum_after_it_first_forms_and_the_branch_at_the_end():
    t = np.array([0.0, 1.0, 2.0, 4.0, 5.0])
    # Within 2° of 0 from t = 1 to the sample at t = 2 (held until t = 4), then away, ending near 180.
    out = holding(t, np.array([10.0, 1.0, -1.5, 90.0, 179.0]), 0.0)
    assert out == {"held_share": pytest.approx(3.0 / 4.0), "end_branch_deg": 180.0}
    # Posture optimum 180: -179° is 1° from it (wrapped); held to the end; ends at the 180° branch.
    assert holding(t, np.array([0.0, 170.0, -179.0, 179.5, 180.0]), 180.0) == {"held_share": 1.0,
                                                                             "end_branch_deg": 180.0}
    never = holding(t, np.array([10.0, 20.0, 30.0, 40.0, 50.0]), 0.0)
    assert np.isnan(never["held_share"]) and np.isnan(never["end_branch_deg"])
    assert holding(t, np.array([10.0, 20.0, 30.0, 40.0, 0.5]), 0.0) == {"held_share": 1.0, "end_branch_deg": 0.0}


def test_the_trajectory_table_counts_the_branches_the_seeds_end_on():
    runs = pd.DataFrame({"scenario_label": ["p"] * 3, "label": ["A"] * 3, "status": ["ok"] * 3,
                         "summary": [{"collisions": 0, "held_share": h, "end_branch_deg": b}
                                     for h, b in ((1.0, 0.0), (0.4, 180.0), (0.5, 180.0))]})
    table = trajectory_report.summary_table(runs)
    assert table.loc[0, "end_branch"] == "0°: 1, 180°: 2" and table.loc[0, "held_share"] == 0.5
