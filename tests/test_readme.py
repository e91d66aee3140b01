"""The README works as written: every Python snippet runs, and every TOML snippet parses."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import numpy as np
import pytest

from harness.run import experiment

README_PATH = Path(__file__).resolve().parents[1] / "README.md"
README = README_PATH.read_text()
BLOCKS = re.findall(r"^```(\w+)\n(.*?)^```$", README, flags=re.S | re.M)
PYTHON = [code for language, code in BLOCKS if language == "python"]
TOML = [code for language, code in BLOCKS if language == "toml"]


def test_the_readme_has_the_snippets_this_file_checks():
    assert len(PYTHON) == 3 and len(TOML) == 3
    assert "from harness import minimize" in PYTHON[0] and "bbob_f010" in PYTHON[1]
    assert "harness.closed_loop(" in PYTHON[2]


def run(code: str) -> dict:
    namespace: dict = {"__name__": "readme"}
    exec(compile(code, "README.md", "exec"), namespace)  # noqa: S102 - the README's own code
    return namespace


def test_the_python_api_snippet_runs_and_gives_what_its_comments_say():
    ns = run(PYTHON[0])
    res, start = ns["res"], ns["start"]
    assert res.best_f.shape == (100,) and res.best_x.shape == (100, 30)
    assert res.trace.shape == res.evals.shape == (100, 501)
    assert np.all(np.diff(res.trace, axis=1) <= 0) and res.wall_s > 0
    assert np.all(start.best_f <= 30 * 0.5**2)  # the handed point, f1(0.5, ..., 0.5) = 7.5, is a floor


def test_the_bbob_snippet_runs_on_instances_1_to_15():
    ns = run(PYTHON[1])
    res, one = ns["res"], ns["one"]
    assert res.best_f.shape == (15,) and np.all(res.best_f >= 0) and np.all(res.evals_used == 20_000)
    assert one.name == "bbob_f010_i03_d20" and one(one.minimiser[None])[0] == one.optimum


@pytest.mark.slow
def test_the_closed_loop_snippet_runs():
    ns = run(PYTHON[2])
    traj, injected = ns["traj"], ns["injected"]
    assert traj.error_m.shape == injected.error_m.shape == (4, 21)
    assert traj.objective.shape == traj.reference_objective.shape == (4, 20)
    assert np.isfinite(traj.objective).all() and np.isfinite(traj.reference_objective).all()
    assert not np.array_equal(traj.control, injected.control)  # the warm start is really handed over


def test_the_experiment_snippet_is_a_valid_experiment():
    exp = experiment.parse(TOML[0], "README.md")
    assert [a.name for a in exp.algorithms] == ["DBO", "CMA-ES"] and exp.algorithms[0].params == {"dance_exclusion": True}
    assert [p.label for p in exp.problems] == ["f1", "f5@10"] and exp.seeds == tuple(range(30))
    assert exp.seeds_for(exp.algorithms[0]) == tuple(range(30)) and exp.seeds_for(exp.algorithms[1]) == tuple(range(10))
    assert exp.iterations == 500 and exp.pop_size == 30


def test_the_plugin_snippet_names_an_entry_point():
    data = tomllib.loads(TOML[1])
    assert data["project"]["entry-points"]["beetlebench.optimizers"] == {"MyAlgo": "mypackage:MyAlgo"}


def test_the_install_commands_use_the_lock_and_it_pins_what_decides_numbers_and_reports():
    from importlib import metadata

    from harness.report.sections import REPORT_PACKAGES

    assert README.count("pip install -c constraints.txt -e") == 2
    lock = dict(line.split("==") for line in (README_PATH.parent / "constraints.txt").read_text().splitlines()
                if line and not line.startswith("#"))
    for package in ("numpy", "scipy", "numba", "llvmlite", "casadi", "cvxpy", "clarabel", *REPORT_PACKAGES):
        assert package in lock, f"{package} is not pinned in constraints.txt"
        assert metadata.version(package) == lock[package], f"{package} {metadata.version(package)} is not the lock's"


def test_the_problem_plugin_snippet_names_a_factory_and_a_suite():
    data = tomllib.loads(TOML[2])
    assert data["project"]["entry-points"]["beetlebench.problems"] == {"bowl": "mypackage:bowl",
                                                                        "mysuite": "mypackage:SUITE"}
