"""Problems from other packages (the ``beetlebench.problems`` entry points), suites, and the experiment
features of suites: budgets per dimension, COCO's targets, stopping at the final target."""

import subprocess
import sys

import numpy as np
import pytest

import problems
from harness.run import experiment
from harness.run.loop import minimize
from tests.conftest import cli_env, run_cli


def test_a_problem_plugin_and_a_suite_run_in_an_experiment_file(tmp_path, plugin_site):
    listing = run_cli("list", "problems", cwd=tmp_path, extra_path=plugin_site, check=0).stdout
    assert "bowl" in listing and "a bowl centred at 0.5" in listing
    assert "suite tinysuite: tiny_f1, tiny_f2" in listing
    assert "Shattered" in listing and "tinyplug_missing_module" in listing  # reported, not fatal
    assert "junksuite" in listing and "BROKEN PLUGIN" in listing and "not a problems.Problem" in listing
    toml = tmp_path / "plug.toml"
    toml.write_text('name = "plug"\nseeds = [0, 1]\npop_size = 10\n'
                    'problems = ["bowl", {suite = "tinysuite", dims = [2, 4]}]\n'
                    '[budget]\nevals_per_dim = 50\n[[algorithms]]\nname = "PSO"\n[[algorithms]]\nname = "PluginRandom"\n')
    store = tmp_path / "plug.sqlite"
    proc = run_cli("run", toml, "--store", store, "--no-progress", cwd=tmp_path, extra_path=plugin_site, check=0)
    assert "20 runs: 20 ok, 0 failed" in proc.stdout
    code = ("import harness, sqlite3; rows = sqlite3.connect('plug.sqlite').execute("
            "'select problem, dim, max_evals, evals_used from runs').fetchall(); print(sorted(set(rows)))")
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=cli_env(plugin_site), capture_output=True,
                         text=True, check=True).stdout
    assert "('bowl', 3, 150, 150)" in out and "('tiny_f2', 4, 200, 200)" in out and "('tiny_f1', 2, 100, 100)" in out
    shattered = tmp_path / "s.toml"
    shattered.write_text('name = "s"\nproblems = ["Shattered"]\n[budget]\niterations = 5\n[[algorithms]]\nname = "PSO"\n')
    proc = run_cli("run", shattered, "--store", store, cwd=tmp_path, extra_path=plugin_site, check=2)
    assert "Shattered" in proc.stderr and "failed to load" in proc.stderr


def test_suite_entries_expand_to_each_member_at_each_dim():
    exp = experiment.parse('name = "x"\nseeds = [1]\nproblems = [{suite = "bbob", dims = [2, 5]}]\n'
                           '[budget]\nevals_per_dim = 100\n[[algorithms]]\nname = "PSO"\n')
    labels = [p.label for p in exp.problems]
    assert labels[:2] == ["bbob_f001@2", "bbob_f002@2"] and labels[24] == "bbob_f001@5" and len(labels) == 48
    specs = [experiment.run_spec(exp.algorithms[0], p, exp, 1) for p in (exp.problems[0], exp.problems[24])]
    assert [s["max_evals"] for s in specs] == [200, 500]
    assert "stop_at" not in specs[0]  # keys of experiments that do not stop at the target are unchanged


@pytest.mark.parametrize("text, message", [
    ('problems = [{suite = "nope", dims = [2]}]', "unknown suite 'nope'"),
    ('problems = [{suite = "bbob"}]', "suite entry takes suite and dims"),
    ('problems = ["f1", "f1"]', "problems listed twice: f1"),
    ('problems = ["f1"]\ntargets = "fifths"', "not a target ladder"),
])
def test_bad_suite_entries_say_what_is_wrong(text, message):
    with pytest.raises(experiment.ExperimentError, match=message):
        experiment.parse(f'name = "x"\n{text}\n[budget]\niterations = 5\n[[algorithms]]\nname = "PSO"\n')


def test_budget_per_dimension_excludes_a_total_budget():
    with pytest.raises(experiment.ExperimentError, match="not both"):
        experiment.parse('name = "x"\nproblems = ["f1"]\n[budget]\nmax_evals = 100\nevals_per_dim = 10\n'
                         '[[algorithms]]\nname = "PSO"\n')


def test_stopping_at_the_target_cuts_only_the_runs_that_reached_it():
    free = minimize("PSO", "f1", seeds=range(6), max_evals=6000, pop_size=20, dim=2)
    stopped = minimize("PSO", "f1", seeds=range(6), max_evals=6000, pop_size=20, dim=2, stop_at=1e-8)
    reached = free.best_f <= 1e-8
    assert reached.any()
    for i in range(6):
        if not reached[i]:
            np.testing.assert_array_equal(stopped.trace[i], free.trace[i])
            continue
        first = int(np.argmax(free.trace[i] <= 1e-8))  # the iteration that first reached the target
        np.testing.assert_array_equal(stopped.trace[i, :first], free.trace[i, :first])
        # charged through the point that reached it (its first hit), nothing after it
        assert free.evals[i, first - 1] < stopped.evals_used[i] == free.first_hits[i, -1] <= free.evals[i, first]
        assert stopped.trace[i, first] <= 1e-8 and np.all(stopped.trace[i, first:] == stopped.trace[i, first])


def test_an_experiment_that_stops_at_the_target_keys_its_runs_by_it():
    exp = experiment.parse('name = "x"\nseeds = [1]\nproblems = [{name = "bbob_f001", dim = 2}]\n'
                           '[budget]\nevals_per_dim = 100\nstop_at_target = true\n[[algorithms]]\nname = "PSO"\n')
    assert experiment.run_spec(exp.algorithms[0], exp.problems[0], exp, 1)["stop_at"] == 1e-8
    with pytest.raises(experiment.ExperimentError, match="needs a known optimum"):
        experiment.parse('name = "x"\nproblems = [{name = "f1", lower = 1, upper = 2, dim = 2}]\n'
                         '[budget]\nmax_evals = 100\nstop_at_target = true\n[[algorithms]]\nname = "PSO"\n')


BBOB_EXPERIMENT = ('name = "x"\nseeds = {seeds}\nproblems = [{problems}]\n[budget]\nevals_per_dim = 10\n'
                   '[[algorithms]]\nname = "PSO"\n')
NO_INSTANCE_0 = ("bbob_f001@5 has no instance 0 (COCO's instances start at 1); use seeds from 1, e.g. "
                 "seeds = {start = 1, count = 15}")


def test_seed_0_of_a_bbob_family_is_refused_when_the_experiment_loads_naming_it():
    """A BBOB family's run with seed s is on instance s, and there is no instance 0: refused at load, naming
    the seed and the problem, not a task failing at run time with instances 1 and 2 in it."""
    suite = '{suite = "bbob", dims = [5]}'
    with pytest.raises(experiment.ExperimentError) as err:
        experiment.parse(BBOB_EXPERIMENT.format(seeds="{start = 0, count = 3}", problems=suite), "x.toml")
    assert str(err.value) == f"x.toml: {NO_INSTANCE_0}"
    default = BBOB_EXPERIMENT.format(seeds="[0]", problems=suite).replace("seeds = [0]\n", "")
    with pytest.raises(experiment.ExperimentError, match="bbob_f001@5 has no instance 0"):
        experiment.parse(default)  # no seeds: the default, one run with seed 0
    # only the seeds an algorithm runs count; a named instance and the classical functions take seed 0
    only = BBOB_EXPERIMENT.format(seeds="[0, 1, 2]", problems=f'"f1", "bbob_f001_i01_d05", {suite}')
    only = only.replace('name = "PSO"\n', 'name = "PSO"\nseeds = [1, 2]\n')
    exp = experiment.parse(only)
    assert exp.seeds == (0, 1, 2) and exp.seeds_for(exp.algorithms[0]) == (1, 2)
    experiment.parse(BBOB_EXPERIMENT.format(seeds="[0]", problems='"f1", "bbob_f001_i01_d05"'))


def test_seeds_from_the_command_line_and_minimize_refuse_seed_0_of_a_bbob_family():
    quick = experiment.load("bbob-quick")
    with pytest.raises(experiment.ExperimentError) as err:
        quick.with_seeds(experiment.parse_seeds("0..3"))  # `beetlebench run bbob-quick --seeds 0..3`
    assert str(err.value) == f"bbob-quick: {NO_INSTANCE_0}"
    assert quick.with_seeds(experiment.parse_seeds("1..3")).seeds == (1, 2, 3)
    with pytest.raises(ValueError) as err:
        minimize("PSO", "bbob_f001", seeds=[1, 0, 2], dim=5, iterations=1)
    assert str(err.value) == NO_INSTANCE_0
    assert minimize("PSO", "bbob_f001_i01_d05", seeds=[0], iterations=1, pop_size=4).evals_used.tolist() == [8]


def test_unknown_problem_names_the_families_compactly():
    with pytest.raises(problems.UnknownProblemError) as err:
        problems.get("bbob_f099")
    message = str(err.value)
    assert "bbob_f001 ... bbob_f024" in message and "bbob_f010_i03_d20" in message
