"""Run keys are what the stored and committed runs were keyed by: moving code never orphans a store.

Keys hold the numerics profile of the process that computes them (``harness.run.numerics``); the
committed canonical data record theirs, so the keys are recomputed under it, on any machine.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from harness.run import execute, experiment, numerics
from harness.trajectory import canonical as trajectory_canonical
from harness.trajectory import experiment as trajectory_experiment
from harness.trajectory.loop import closed_loop

RESULTS = Path(__file__).resolve().parents[1] / "results"


def _format(folder: Path) -> str:
    return json.loads((folder / "meta.json").read_text())["format"]


COMMITTED = [p for p in sorted(RESULTS.iterdir()) if (p / "runs.csv").is_file()]
TRAJECTORIES = [p.name for p in COMMITTED if _format(p) == trajectory_canonical.FORMAT]
BENCHMARKS = [p.name for p in COMMITTED if p.name not in TRAJECTORIES]


def recorded_numerics(name: str) -> str:
    """The one numerics profile the runs of ``results/NAME`` recorded."""
    profiles = {json.loads(v).get("numerics") for v in json.loads((RESULTS / name / "meta.json").read_text())["versions"]}
    assert len(profiles) == 1, profiles
    return profiles.pop()


@pytest.mark.parametrize("name", BENCHMARKS)
def test_keys_of_each_committed_experiment_are_the_keys_its_canonical_data_hold(name, monkeypatch):
    monkeypatch.setattr(numerics, "fingerprint", lambda profile=None: recorded_numerics(name))
    committed = pd.read_csv(RESULTS / name / "runs.csv", usecols=["algorithm", "function", "seed", "key"])
    exp = experiment.load(name)
    assert sorted(execute.all_keys(exp)) == sorted(committed["key"])
    labelled = {(alg.label, prob.label, seed): experiment.run_key(experiment.run_spec(alg, prob, exp, seed))
                for alg in exp.algorithms[:1] for prob in exp.problems for seed in exp.seeds[:3]}
    rows = committed.set_index(["algorithm", "function", "seed"])["key"]
    assert all(rows[k] == key for k, key in labelled.items())  # each key sits on its own run


def test_the_committed_trajectory_experiments_are_paper_trajectory_and_its_fullgap_twin():
    assert TRAJECTORIES == ["paper-trajectory", "paper-trajectory-fullgap"]


@pytest.mark.parametrize("name", TRAJECTORIES)
def test_trajectory_keys_are_the_committed_ones_and_only_an_injected_warm_start_changes_them(name, monkeypatch):
    monkeypatch.setattr(numerics, "fingerprint", lambda profile=None: recorded_numerics(name))
    exp = trajectory_experiment.load(name)
    runs = trajectory_experiment.all_runs(exp)
    assert len(runs) == 4 * (4 * 20 + 2)
    committed = pd.read_csv(RESULTS / name / "runs.csv", usecols=["label", "scenario_label", "seed", "key"])
    keys = {(c.label, s.label, seed): key for c, s, seed, key, _ in runs}
    assert {tuple(r[:3]): r[3] for r in committed.itertuples(index=False)} == keys
    injected = {(c.label, s.label, seed): key for c, s, seed, key, _ in
                trajectory_experiment.all_runs(exp.with_settings(warm_start="inject"))}
    for where, key in keys.items():
        exact = where[0] in ("IPOPT-NMPC", "SCP-CVXPY")  # exact solvers warm-start their own way
        assert (injected[where] == key) == exact


def test_a_parameter_keyed_when_set_keeps_the_keys_at_its_default_and_changes_them_when_set():
    from optimizers.metaheuristics.aedbo import AEDBO

    assert AEDBO().params()["mutation_variates"] == "coordinate" and "mutation_variates" not in AEDBO().key_params()
    assert AEDBO(mutation_variates="shared").key_params()["mutation_variates"] == "shared"
    exp = experiment.load("paper-table2")
    problem = exp.problems[0]

    def key(**params):
        spec = experiment.AlgorithmSpec(label="AEDBO", name="AEDBO", params=params)
        return experiment.run_key(experiment.run_spec(spec, problem, exp, 0))

    assert key() == key(mutation_variates="coordinate") != key(mutation_variates="shared")
    assert key(sigma=2.0) != key()  # an ordinary parameter is in the key at any value


def test_the_numerics_change_every_key(monkeypatch):
    exp = experiment.load("smoke")
    before = execute.all_keys(exp)
    monkeypatch.setattr(numerics, "fingerprint", lambda profile=None: "another machine")
    assert not set(before) & set(execute.all_keys(exp))


@pytest.mark.parametrize("name", BENCHMARKS)
def test_a_sample_of_each_committed_experiment_recomputes_to_its_stored_bits(name):
    """Every algorithm of the experiment on one of its problems (cycling through them), two seeds, run
    again: the best values are the committed ones, bit for bit. A change to an optimizer or a problem
    that alters its numbers without a version bump (so without new keys) fails here."""
    if numerics.fingerprint() != recorded_numerics(name):
        pytest.skip(f"this process computes under {numerics.fingerprint()!r}, the data under "
                    f"{recorded_numerics(name)!r}: its bits are its own")
    committed = pd.read_csv(RESULTS / name / "runs.csv", usecols=["key", "best_f", "status"]).set_index("key")
    exp = experiment.load(name)
    for i, alg in enumerate(exp.algorithms):
        one = dataclasses.replace(exp, algorithms=(alg,), problems=(exp.problems[i % len(exp.problems)],),
                                  seeds=exp.seeds[:2])
        tasks, _ = execute.plan(one)
        for record in (r for task in tasks for r in execute.execute(task)):
            assert record["status"] == committed.at[record["key"], "status"] == "ok"
            assert record["best_f"] == committed.at[record["key"], "best_f"], (alg.label, record["problem"])


def test_a_sample_of_the_committed_trajectory_runs_recomputes_to_its_stored_bits():
    """Every controller on every scenario (two seeds of a metaheuristic, cycling through the seeds; an
    exact solver's one), its first 20 s run again with the experiment's settings: every stored series
    (time, states, controls, steering, tracking error) over those steps is the committed one, bit for
    bit. A run's key holds its whole duration, so the sample is the committed loops' first steps (a
    step depends only on the steps before it); the optimality-gap reference is left out, as it only
    watches the loop."""
    if numerics.fingerprint() != recorded_numerics("paper-trajectory"):
        pytest.skip(f"this process computes under {numerics.fingerprint()!r}, the data under "
                    f"{recorded_numerics('paper-trajectory')!r}: its bits are its own")
    data = trajectory_canonical.read(RESULTS / "paper-trajectory")
    rows = {(r.label, r.scenario_label, r.seed): i for i, r in enumerate(data.runs.itertuples(index=False))}
    exp, steps = trajectory_experiment.load("paper-trajectory"), 20
    s = exp.settings
    assert {c.label for c in exp.controllers} == {"AEDBO", "DBO", "PSO", "GWO", "IPOPT-NMPC", "SCP-CVXPY"}
    for i, ctrl in enumerate(exp.controllers):
        for j, scenario in enumerate(exp.scenarios):
            seeds = sorted({ctrl.seeds[(i + j) % len(ctrl.seeds)], ctrl.seeds[(i + j + 10) % len(ctrl.seeds)]})
            loop = closed_loop(ctrl.build(), scenario.build(), seeds, steps, iterations=s.iterations,
                               pop_size=s.pop_size, horizon=s.horizon, model=s.model_instance(),
                               cost=s.cost_instance(), reference=None, segment_samples=s.segment_samples,
                               warm_start=s.warm_start)
            for k, seed in enumerate(seeds):
                run, committed = loop.run(k), data.series[rows[ctrl.label, scenario.label, seed]]
                assert set(committed) <= set(run), (ctrl.label, sorted(committed))
                for name, series in committed.items():
                    assert len(run[name]) in (steps, steps + 1), (ctrl.label, name)
                    assert np.array_equal(run[name], series[: len(run[name])]), (ctrl.label, scenario.label, seed, name)
