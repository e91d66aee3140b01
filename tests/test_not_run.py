"""An algorithm x problem pair its optimizer does not support is not a run of the experiment.

SHGO's simplicial sampling does not run above D = 10 (``SHGO.unsupported_reason``). In an experiment
with SHGO at D = 5 and D = 20 (and on the classical f1 and f7 at D = 30 beside f14 at D = 4) the plan, the keys
and the data leave SHGO's D = 20 (D = 30) problems out; the summary, the report's setup and the boards
say so, one line per algorithm; the boards rank the others on every block (SHGO kept off, as an
algorithm with fewer instances is), and the ECDFs per dimension have SHGO at D = 5 only.
"""

from __future__ import annotations

import pandas as pd
import pytest

import optimizers
import problems
from harness import report
from harness.cli import main
from harness.report import canonical, leaderboard
from harness.run import execute, experiment
from harness.run.store import Store

BBOB = """name = "not-run-bbob"
description = "SHGO beside two others on BBOB f1, f8 at D = 5 and 20"
seeds = { start = 1, count = 3 }
pop_size = 10
targets = "coco"
problems = [{ suite = "bbob", dims = [5, 20] }]

[budget]
evals_per_dim = 20

[[algorithms]]
name = "RandomSearch"

[[algorithms]]
name = "PSO"

[[algorithms]]
name = "SHGO"

[[algorithms]]
name = "DIRECT-L"
"""

CLASSICAL = """name = "not-run-classical"
description = "SHGO beside two others on f1 and f7 (D = 30) and f14 (D = 4)"
seeds = { start = 0, count = 3 }
pop_size = 10
problems = ["f1", "f7", "f14"]

[budget]
max_evals = 200

[[algorithms]]
name = "RandomSearch"

[[algorithms]]
name = "PSO"

[[algorithms]]
name = "SHGO"
seeds = { start = 0, count = 1 }

[[algorithms]]
name = "DIRECT-L"
seeds = { start = 0, count = 1 }
"""


@pytest.fixture(scope="module")
def suites(monkeypatch_module):
    """The BBOB experiment on two functions only (f1, f8 at D = 5 and 20): quick, and still a suite."""
    monkeypatch_module.setattr(problems, "suite", lambda name: ["bbob_f001", "bbob_f008"])
    return experiment.parse(BBOB, "not-run-bbob.toml")


@pytest.fixture(scope="module")
def monkeypatch_module():
    with pytest.MonkeyPatch.context() as mp:
        yield mp


@pytest.fixture(scope="module")
def stored(suites, tmp_path_factory):
    """Both experiments run into one store, and their datasets from it."""
    root = tmp_path_factory.mktemp("not-run")
    classical = experiment.parse(CLASSICAL, "not-run-classical.toml")
    with Store(root / "runs.sqlite") as store:
        summaries = [execute.run(exp, store, workers=1, progress=False) for exp in (suites, classical)]
        datasets = [canonical.from_store(exp, store) for exp in (suites, classical)]
    return root, (suites, classical), summaries, datasets


def test_shgo_gives_its_reason_above_ten_dimensions_and_supports_the_rest():
    shgo = optimizers.get("SHGO")
    assert shgo.supports(problems.get("bbob_f001", dim=10)) and shgo.unsupported_reason(problems.get("f14")) is None
    reason = shgo.unsupported_reason(problems.get("bbob_f001", dim=11))
    assert "2**D + 1 = 2,049 vertices" in reason and "D = 11" in reason and "\n" not in reason
    assert not shgo.supports(problems.get("f1", dim=30))
    assert optimizers.get("SHGO", sampling_method="sobol").supports(problems.get("f1", dim=30))
    assert optimizers.get("PSO").unsupported_reason(problems.get("f1", dim=30)) is None


def test_the_plan_and_the_keys_leave_the_unsupported_pairs_out(suites):
    shgo = next(a for a in suites.algorithms if a.name == "SHGO")
    assert [p.label for p in suites.problems_for(shgo)] == ["bbob_f001@5", "bbob_f008@5"]
    assert list(suites.not_run(shgo)) == ["bbob_f001@20", "bbob_f008@20"]
    tasks, skipped = execute.plan(suites)
    planned = {(t.algorithm.label, t.problem.label) for t in tasks}
    assert len(planned) == 4 * 4 - 2 and skipped == 0
    assert ("SHGO", "bbob_f001@20") not in planned and ("SHGO", "bbob_f001@5") in planned
    assert len(execute.all_keys(suites)) == (4 * 4 - 2) * 3 == sum(len(t.seeds) for t in tasks)


def test_the_summary_says_which_problems_an_algorithm_does_not_run_and_none_failed(stored):
    _, exps, summaries, _ = stored
    bbob, classical = summaries
    assert bbob.failed == 0 and bbob.ok == bbob.planned == 14 * 3
    assert classical.failed == 0 and classical.ok == classical.planned == 2 * 3 * 3 + 1 + 3
    assert bbob.not_run == ("SHGO does not run the problems at D = 20 (bbob_f001@20, bbob_f008@20): its simplicial sampling starts from the "
                            "2**D + 1 = 1,048,577 vertices of the hypercube at D = 20; SHGO runs at D <= 10 (or "
                            "sampling_method = 'sobol')",)
    assert classical.not_run[0].startswith("SHGO does not run the problems at D = 30 (f1, f7): its simplicial sampling "
                                           "starts from the "
                                           "2**D + 1 = 1,073,741,825 vertices")


def test_the_cli_prints_the_line_and_exits_zero(tmp_path, capsys):
    path = tmp_path / "small.toml"
    path.write_text(CLASSICAL.replace('["f1", "f7", "f14"]', '["f1", "f14"]'))
    assert main(["run", str(path), "--store", str(tmp_path / "s.sqlite"), "--workers", "1", "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "0 failed" in out and "  not planned: SHGO does not run f1: its simplicial sampling" in out


def test_the_data_and_the_report_say_it_and_the_boards_rank_every_block(stored):
    root, _, _, (bbob, classical) = stored
    for ds in (bbob, classical):
        canonical.write(ds, root / ds.name)
        again = canonical.read(root / ds.name)
        assert again.not_run == ds.not_run and list(ds.not_run) == ["SHGO"]
        assert "SHGO" not in set(ds.runs.loc[ds.runs["function"].isin(ds.not_run["SHGO"]), "algorithm"])
        board = leaderboard.benchmark_board(again)
        assert list(board.values.index) == ds.functions  # no block lost to SHGO's gaps
        assert "SHGO" not in board.values.columns and "SHGO" in board.off
        assert board.friedman is not None
        analysis = report.analyse(again, reference="PSO")
        doc = report.document(analysis)
        text = "\n".join(getattr(b, "text", "") for b in doc.blocks)
        assert f"Not run (the optimizer does not support it; not planned, not failed): {ds.not_run_lines()[0]}" in text
        assert "SHGO on " in text  # named where the ranking leaves it out
    assert board.off["SHGO"].startswith("1 of 3 problems (does not run the problems at D = 30 (f1, f7): its")
    assert leaderboard.not_run(bbob)["SHGO"].startswith("2 of 4 problems (does not run the problems at D = 20 (bbob_f001@20, ")


def test_the_ecdfs_per_dimension_lack_it_where_it_does_not_run(stored):
    _, _, _, (bbob, _) = stored
    analysis = report.analyse(bbob, reference="PSO")
    where = {(g.dim, g.algorithm) for g in analysis.aggregates}
    assert (5, "SHGO") in where and (20, "SHGO") not in where
    assert (20, "PSO") in where and (5, "PSO") in where


def test_a_guest_in_a_store_covers_the_setup_with_the_runs_it_can_make(stored):
    """The leaderboard's guest rule (a store's algorithm covering the whole setup) counts only the pairs its
    optimizer supports: SHGO with other parameters, run on the D = 5 problems alone, is complete."""
    import dataclasses

    from harness.report import guests

    root, (suites, _), _, (bbob, _) = stored
    folder = root / "committed"
    canonical.write(bbob, folder)
    guest = experiment.AlgorithmSpec(label="SHGO-n50", name="SHGO", params={"n": 50})
    with Store(root / "guest.sqlite") as store:
        execute.run(dataclasses.replace(suites, algorithms=(guest,)), store, workers=1, progress=False)
        found, partial = guests.guests(canonical.read(folder), folder, store)
    assert [(g.label, g.runs) for g in found] == [("SHGO [n=50]", 2 * 3)] and not partial


def test_assess_places_a_candidate_that_does_not_run_some_problems_off_the_board(stored):
    """``assess`` of SHGO (other parameters) on the committed small suite: runs the D = 5 problems only,
    none failed, the page says where it does not run and keeps it off the ranking; nothing crashes."""
    from harness.report import assess

    root, _, _, (bbob, _) = stored
    results = root / "committed-results"
    canonical.write(bbob, results / bbob.name)
    candidate = experiment.AlgorithmSpec(label="SHGO-n50", name="SHGO", params={"n": 50})
    setups = assess.prepare([bbob.name], candidate, results=results)
    with Store(root / "assess.sqlite") as store:
        (summary,) = assess.run(setups, store, workers=1, progress=False)
        (assessed,) = assess.assess(setups, store, root / "assess.sqlite", "SHGO-n50")
    assert summary.failed == 0 and summary.ok == 2 * 3 and summary.not_run[0].startswith("SHGO-n50 does not run the problems at")
    board = assessed.board
    assert {"SHGO", "SHGO-n50"} <= set(board.off) and list(board.values.index) == bbob.functions
    page = assess.document([assessed], "SHGO-n50", candidate, "beetlebench assess SHGO", [summary])
    text = "\n".join(str(getattr(b, "text", "")) for b in page.blocks) + "\n".join(
        getattr(b, "frame", pd.DataFrame()).to_string() for b in page.blocks)
    assert "off the ranking: 2 of 4 problems (does not run the problems at D = 20" in text
