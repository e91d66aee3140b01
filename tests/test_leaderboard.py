"""The leaderboard page (``reports/index.md``): ranks against hand-computed ones, groups, and the committed page."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from harness.report import leaderboard, render
from harness.trajectory import report as trajectory_report
from harness.report.leaderboard import ALL, Board, best_per_group, group_of, ranking
from tests.conftest import run_cli

ROOT = Path(__file__).resolve().parents[1]


def hand_board(values: pd.DataFrame, groups: dict) -> Board:
    return leaderboard.make("hand", "A hand-made table", "benchmark", "values", values, groups)


def test_ranking_places_mean_ranks_and_the_critical_difference_are_the_hand_computed_ones():
    # Four problems, three algorithms; ranks per row: A 1,1,2,1  B 2,3,1,2  C 3,2,3,3 (ties none)
    values = pd.DataFrame({"A": [1.0, 0.1, 5.0, 2.0], "B": [2.0, 0.9, 4.0, 3.0], "C": [3.0, 0.5, 6.0, 4.0]},
                          index=["p1", "p2", "p3", "p4"])
    board = hand_board(values, {ALL: list(values.index)})
    table = ranking(board)
    assert list(table["algorithm"]) == ["A", "B", "C"]
    assert list(table["mean rank"]) == ["1.25", "2.00", "2.75"]
    # Demšar (2006), Table 5: q_0.05 = 2.343 for k = 3; CD = q sqrt(k (k + 1) / (6 N)) with N = 4
    assert board.friedman.critical_difference == pytest.approx(2.343 * np.sqrt(3 * 4 / 24), abs=1e-3)
    assert list(table["within CD of the first"]) == ["yes", "yes", "yes"]  # 2.75 - 1.25 = 1.5 < CD 1.66
    assert board.first == "A"


def test_a_score_board_ranks_the_highest_first_and_shows_its_mean():
    # 10 minus the table of the first test, as a score (higher is better): the same ranks and CD
    values = 10 - pd.DataFrame({"A": [1.0, 0.1, 5.0, 2.0], "B": [2.0, 0.9, 4.0, 3.0], "C": [3.0, 0.5, 6.0, 4.0]},
                               index=["p1", "p2", "p3", "p4"])
    board = leaderboard.make("hand", "scores", "benchmark", "a score", values, {ALL: list(values.index)},
                             higher_is_better=True, off={"D": "1 of 15 instances (1)"}, column="mean score")
    table = ranking(board)
    assert list(table["algorithm"]) == ["A", "B", "C"] and list(table["mean rank"]) == ["1.25", "2.00", "2.75"]
    assert list(table["mean score"]) == ["7.975", "7.525", "6.625"]  # 10 - (1 + .1 + 5 + 2) / 4, ...
    assert board.friedman.critical_difference == pytest.approx(2.343 * np.sqrt(3 * 4 / 24), abs=1e-3)
    page = render.markdown(leaderboard.document([board]))
    assert "Not ranked (fewer instances or problems than the others): D on 1 of 15 instances (1)." in page


def test_best_per_group_ranks_within_the_group_and_lists_ties():
    values = pd.DataFrame({"A": [1.0, 1.0, 9.0], "B": [2.0, 2.0, 1.0], "C": [3.0, 0.5, 5.0]}, index=["u1", "u2", "m1"])
    board = hand_board(values, {"unimodal": ["u1", "u2"], "multimodal": ["m1"], "empty": ["gone"]})
    table = best_per_group(board)
    assert list(table.index) == ["unimodal", "multimodal"]  # a group with no complete problem is dropped
    # unimodal: A ranks 1, 2 -> 1.5; B 2, 3 -> 2.5; C 3, 1 -> 2.0
    assert table.loc["unimodal", "best"] == "A" and table.loc["unimodal", "its mean rank"] == "1.50"
    assert table.loc["multimodal", "best"] == "B" and table.loc["multimodal", "problems"] == 1
    tied = hand_board(pd.DataFrame({"A": [1.0, 2.0], "B": [2.0, 1.0], "C": [3.0, 3.0]}, index=["p", "q"]),
                      {"g": ["p", "q"]})
    assert best_per_group(tied).loc["g", "best"] == "A, B"


def test_a_problem_is_in_its_suite_group_else_its_table1_class_else_all():
    assert group_of({"name": "bbob_f001", "group": "separable"}) == "separable"
    assert group_of({"name": "f6"}) == "multimodal f5-f7"
    assert group_of({"name": "f1-shifted", "base": "f1"}) == "unimodal f1-f4"
    assert group_of({"name": "f12"}) == "fixed-dimension multimodal f8-f15"
    assert group_of({"name": "bowl", "base": None}) == ALL


def test_with_fewer_than_three_algorithms_there_is_no_friedman_test_and_the_means_are_shown():
    board = hand_board(pd.DataFrame({"A": [1.0, 2.0], "B": [3.0, 4.0]}, index=["p", "q"]), {ALL: ["p", "q"]})
    assert board.friedman is None and board.first == "A"
    assert list(ranking(board)["mean value"]) == ["1.5", "3.5"]


def test_a_board_that_ranks_an_earlier_ones_numbers_is_named_once_not_repeated():
    values = pd.DataFrame({"A": [1.0, 0.1, 5.0], "B": [2.0, 0.9, 4.0], "C": [3.0, 0.5, 6.0]}, index=["p1", "p2", "p3"])
    first, twin = (leaderboard.make(n, "a table", "trajectory", "values", values.copy(), {ALL: list(values.index)})
                   for n in ("first", "twin"))
    other = leaderboard.make("other", "a table", "trajectory", "values", values + 1e-12, {ALL: list(values.index)})
    assert leaderboard.repeats([first, twin, other]) == {"twin": "first"}  # a last bit apart is another board
    page = render.markdown(leaderboard.document([first, twin, other]))
    assert page.count("## twin") == 0 and page.count("## first") == page.count("## other") == 1
    assert "Not repeated: [twin](twin/index.md) ranks the numbers of first (the same runs" in page


@pytest.mark.slow
def test_the_committed_leaderboard_is_rebuilt_from_the_committed_canonical_data():
    boards = leaderboard.build(ROOT / "results", trajectory_report.READERS)
    names = sorted(p.name for p in (ROOT / "results").iterdir() if (p / "meta.json").is_file())
    unranked = leaderboard.unranked(ROOT / "results")
    assert unranked == ["structural-bias"]  # final positions on noise: named on the page, not ranked
    assert [b.name for b in boards] == [n for n in names if n not in unranked]
    assert leaderboard.repeats(boards) == {"paper-trajectory-fullgap": "paper-trajectory"}  # the same closed loops
    page = leaderboard.document(boards, unranked=unranked)
    assert render.markdown(page) == (ROOT / "reports" / "index.md").read_text()


def test_the_command_writes_both_pages_with_links_and_an_empty_results_folder_is_one_line(tmp_path):
    results = tmp_path / "results"
    for name in ("pso-settings", "paper-trajectory"):
        shutil.copytree(ROOT / "results" / name, results / name)
    out = tmp_path / "pages"
    run_cli("leaderboard", "--results", results, "--out", out, cwd=tmp_path, check=0)
    page = (out / "index.md").read_text()
    assert "[pso-settings](pso-settings/index.md)" in page and "| 1 | IPOPT-NMPC |" in page
    assert '<a href="paper-trajectory/index.html">' in (out / "index.html").read_text()
    (tmp_path / "none").mkdir()
    proc = run_cli("leaderboard", "--results", tmp_path / "none", "--out", out, cwd=tmp_path, check=2)
    assert "no canonical data under" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    (results / "pso-settings" / "traces.parquet").unlink()  # a damaged folder: named, one line, exit 2
    proc = run_cli("leaderboard", "--results", results, "--out", out, cwd=tmp_path, check=2)
    assert "pso-settings lacks traces.parquet" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    (results / "pso-settings" / "meta.json").write_text("{not json")
    proc = run_cli("leaderboard", "--results", results, "--out", out, cwd=tmp_path, check=2)
    assert "meta.json is not JSON" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1


ARCHIVE = Path("/work/shared/coco-archive/DIRECT_posik_noiseless.tgz")


@pytest.mark.skipif(not ARCHIVE.is_file(), reason="the shared COCO archive data are not on this machine")
def test_an_archive_data_set_beside_the_bbob_boards_and_none_without_one(tmp_path):
    run_cli("leaderboard", "--archive", ARCHIVE, "--out", tmp_path / "page", cwd=ROOT, check=0)
    text = (tmp_path / "page" / "index.md").read_text()
    assert "bbob-quick: DIRECT (archive) 0." in text and "over 48 of 48 blocks" in text
    results = tmp_path / "results"
    results.mkdir()
    shutil.copytree(ROOT / "results" / "pso-settings", results / "pso-settings")
    proc = run_cli("leaderboard", "--archive", ARCHIVE, "--results", results, "--out", tmp_path / "no", cwd=tmp_path,
                   check=2)
    assert "no committed experiment is one" in proc.stderr and not (tmp_path / "no").exists()
