"""Run keys stay what the stored and committed runs were keyed by: moving code never orphans a store."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from harness.run import execute, experiment
from harness.trajectory import experiment as trajectory_experiment

RESULTS = Path(__file__).resolve().parents[1] / "results"


@pytest.mark.parametrize("name", sorted(p.name for p in RESULTS.iterdir() if (p / "runs.csv").is_file()))
def test_keys_of_each_committed_experiment_are_the_keys_its_canonical_data_hold(name):
    committed = pd.read_csv(RESULTS / name / "runs.csv", usecols=["algorithm", "function", "seed", "key"])
    exp = experiment.load(name)
    assert sorted(execute.all_keys(exp)) == sorted(committed["key"])
    labelled = {(alg.label, prob.label, seed): experiment.run_key(experiment.run_spec(alg, prob, exp, seed))
                for alg in exp.algorithms[:1] for prob in exp.problems for seed in exp.seeds[:3]}
    rows = committed.set_index(["algorithm", "function", "seed"])["key"]
    assert all(rows[k] == key for k, key in labelled.items())  # each key sits on its own run


#: Keys of ``paper-trajectory`` on posture1, seed 0, as the code that stored them (9864753) computed them.
TRAJECTORY_KEYS = {
    "AEDBO": "a5c578e8eaf9ed7fd9163bfa2c0bab37", "DBO": "7b3232fce54e62937e57b18185b0627a",
    "PSO": "8c9a2a3f7be0b9eb09b7ada0377a47bf", "GWO": "276e243e0e89c731c9fceef343be5ff7",
    "IPOPT-NMPC": "879162f7d8f22519fb9e9bac30d52c4a", "SCP-CVXPY": "93365a1f50ede40066d526682e48dc19",
}


def keys_of(exp) -> dict[str, str]:
    return {ctrl.label: key for ctrl, sc, seed, key, _ in trajectory_experiment.all_runs(exp)
            if sc.name == "posture1" and seed == 0}


def test_trajectory_keys_are_the_stored_ones_and_only_an_injected_warm_start_changes_them():
    exp = trajectory_experiment.load("paper-trajectory")
    assert len(trajectory_experiment.all_runs(exp)) == 4 * (4 * 20 + 2)
    assert keys_of(exp) == TRAJECTORY_KEYS
    injected = keys_of(exp.with_settings(warm_start="inject"))
    for label, key in TRAJECTORY_KEYS.items():
        exact = label in ("IPOPT-NMPC", "SCP-CVXPY")  # exact solvers warm-start their own way
        assert (injected[label] == key) == exact
