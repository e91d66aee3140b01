"""How a suite (BBOB) experiment is ranked (harness.report.anytime): the ECDF area, ranks, CD and Friedman by
hand on a three-algorithm fixture; ties below the final precision; the instance-set rule; runs that end
early, in the table and in the figures; the report's headings and styles."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from harness import report
from harness.report import anytime, canonical, figures, groups, leaderboard, stats

INF = math.inf
D, BUDGET = 2, 200  # evals_per_dim 100: the x axis log10(evaluations / D) runs from 0 to L = 2
FUNCTIONS = {"f1@2": "separable", "f2@2": "multimodal", "f3@2": "multimodal"}

#: (algorithm, function) -> per instance (1, 2): runtimes to the two targets, evaluations used, final Δf.
#: A run's credit for a target reached at t is (L - max(0, log10(t / D))) / L: t = 1 or 2 -> 1, 20 -> 1/2,
#: 200 -> 0, never -> 0.
CELLS = {
    ("A", "f1@2"): ([[2, 20], [2, 20]], [200, 200], [1e-3, 1e-3]),          # (1 + .5 + 1 + .5) / 4 = 0.75
    ("B", "f1@2"): ([[20, INF], [20, 20]], [200, 200], [0.5, 1e-3]),       # (.5 + 0 + .5 + .5) / 4 = 0.375
    ("C", "f1@2"): ([[INF, INF], [INF, INF]], [50, 40], [5.0, 5.0]),       # 0, and both runs end early
    ("A", "f2@2"): ([[20, INF], [INF, INF]], [200, 200], [0.5, 5.0]),      # 0.125
    ("B", "f2@2"): ([[2, 2], [20, 200]], [200, 200], [1e-9, 1e-9]),        # (1 + 1 + .5 + 0) / 4 = 0.625
    ("C", "f2@2"): ([[2, INF], [INF, INF]], [200, 200], [0.5, 5.0]),       # 0.25
    ("A", "f3@2"): ([[1, 2], [2, 2]], [200, 200], [4.7e-22, 4.7e-22]),     # 1: every target within D evaluations
    ("B", "f3@2"): ([[2, 2], [2, 2]], [200, 200], [1.4e-14, 1.4e-14]),     # 1: tied with A below 1e-8
    ("C", "f3@2"): ([[20, 20], [20, 20]], [200, 200], [1e-9, 1e-9]),       # 0.5
}
AREAS = {"f1@2": {"A": 0.75, "B": 0.375, "C": 0.0}, "f2@2": {"A": 0.125, "B": 0.625, "C": 0.25},
         "f3@2": {"A": 1.0, "B": 1.0, "C": 0.5}}


def suite(cells=CELLS, instances=(1, 2), failed=(), extra=None) -> canonical.Dataset:
    """A made-up BBOB-like dataset: each run of ``cells`` on its instance, with traces that reach the final
    value at the run's last evaluation; ``extra`` adds an algorithm on instance 1 only; ``failed`` lists
    (algorithm, function, instance) stored as failed."""
    cells = dict(cells)
    algorithms = ["A", "B", "C"]
    if extra:
        algorithms.append(extra)
        for fn in FUNCTIONS:
            cells[extra, fn] = ([[2, 2]], [200], [1e-9])
    runs, traces, runtimes = [], [], []
    for (alg, fn), (rt, used, finals) in cells.items():
        for i, (r, u, f) in enumerate(zip(rt, used, finals)):
            seed = instances[i]
            status = "failed" if (alg, fn, seed) in failed else "ok"
            run = len(runs)
            runs.append((alg, fn, seed, status, f, float(u), 0.0, 0.0, f"{alg}/{fn}/{seed}"))
            traces.append((run, 0, u // 2, 10.0))
            traces.append((run, 1, u, f))
            runtimes.append(pd.Series(r, name=run, index=canonical.target_columns(2), dtype=float))
    runs = pd.DataFrame(runs, columns=list(canonical.RUN_COLUMNS)).astype(canonical.RUN_COLUMNS)
    runs.index.name = "run"
    meta = {
        "format": canonical.FORMAT,
        "experiment": {"name": "made-up-bbob", "description": "made up", "seeds": list(instances), "pop_size": 2,
                       "iterations": None, "max_evals": None, "evals_per_dim": BUDGET // D, "reference": None,
                       "source": 'name = "made-up-bbob"'},
        "algorithms": [{"label": a, "name": a, "implementation": a, "version": "1", "params": {}} for a in algorithms],
        "missing": [],
        "problems": [{"label": fn, "name": fn.split("@")[0], "dim": D, "optimum": 0.0, "title": fn, "base": None,
                      "group": g} for fn, g in FUNCTIONS.items()],
        "versions": [], "machine": {"platform": "p", "cpu": "c", "cpus": 1}, "grid": {"n_log": 30, "n_even": 11},
        "ladder": [1.0, 1e-8],
    }
    frame = pd.DataFrame(traces, columns=list(canonical.TRACE_COLUMNS)).astype(canonical.TRACE_COLUMNS)
    table = pd.DataFrame(runtimes)
    table.index.name = "run"
    ok = runs.index[runs["status"] == "ok"]
    return canonical.Dataset(meta, runs, frame[frame["run"].isin(ok)], table.loc[ok])


def assert_areas(table: pd.DataFrame) -> None:
    expected = pd.DataFrame(AREAS).T
    assert list(table.index) == list(expected.index) and list(table.columns) == ["A", "B", "C"]
    np.testing.assert_allclose(table.to_numpy(), expected[["A", "B", "C"]].to_numpy(), rtol=0, atol=1e-12)


def test_the_area_is_the_integral_of_the_step_ecdf_over_log_budget():
    runtime = np.array([[2.0, 20.0], [INF, 200.0]])  # credits 1, 1/2, 0, 0
    assert anytime.area(runtime.ravel(), D, BUDGET) == pytest.approx(0.375)
    assert anytime.area(runtime, D, BUDGET).tolist() == pytest.approx([0.75, 0.0])  # per run
    # the same number as a fine Riemann sum of the ECDF the report draws (x = log10(evaluations / D))
    x = np.linspace(0, 2, 200_001)
    riemann = (runtime.ravel()[:, None] <= D * 10.0 ** x).mean(axis=0).mean()  # mean over x = integral / L
    assert anytime.area(runtime.ravel(), D, BUDGET) == pytest.approx(riemann, abs=1e-4)
    assert anytime.area([1.0, 2.0], D, BUDGET) == 1.0  # within D evaluations: full credit
    assert anytime.area([1.0, 5.0, INF], D, D) == pytest.approx(1 / 3)  # a budget of D: the fraction within it


def test_ranks_friedman_and_cd_of_the_three_algorithm_fixture_are_the_hand_computed_ones():
    ds = suite()
    assert anytime.is_suite(ds) and anytime.fewer_instances(ds) == {}
    areas = anytime.areas(ds)
    assert_areas(areas)
    board = leaderboard.benchmark_board(ds)
    assert board.higher_is_better and board.off == {}
    # ranks (higher area first): f1 A 1, B 2, C 3; f2 B 1, C 2, A 3; f3 A and B tie at 1.5, C 3
    assert stats.ranks(board.minimised).to_dict(orient="index") == {
        "f1@2": {"A": 1.0, "B": 2.0, "C": 3.0}, "f2@2": {"A": 3.0, "B": 1.0, "C": 2.0},
        "f3@2": {"A": 1.5, "B": 1.5, "C": 3.0}}
    f = board.friedman
    assert f.mean_ranks.to_dict() == pytest.approx({"B": 4.5 / 3, "A": 5.5 / 3, "C": 8 / 3})
    assert list(f.mean_ranks.index) == ["B", "A", "C"] and board.first == "B"
    # Demšar (2006): q_0.05 = 2.343 for k = 3; CD = q sqrt(k (k + 1) / (6 N)), N = 3
    assert f.critical_difference == pytest.approx(2.343 * math.sqrt(3 * 4 / 18), abs=1e-3)
    # chi2_F = 12 / (N k (k + 1)) sum R_j^2 - 3 N (k + 1) = 114.5 / 3 - 36 = 13 / 6, over the tie correction
    # 1 - sum(t^3 - t) / (N k (k^2 - 1)) = 1 - 6 / 72 (one pair tied)
    assert f.statistic == pytest.approx((13 / 6) / (11 / 12))
    table = leaderboard.ranking(board)
    assert list(table["mean ECDF area"]) == [f"{(0.375 + 0.625 + 1) / 3:.3f}", f"{(0.75 + 0.125 + 1) / 3:.3f}",
                                               f"{0.75 / 3:.3f}"]
    assert leaderboard.best_per_group(board).loc["multimodal", "best"] == "B"  # f2 1 + f3 1.5 against A's 3 + 1.5


def test_below_the_final_precision_runs_are_tied_in_ranks_and_in_the_tests():
    ds = suite()
    ranks = stats.ranks(leaderboard.benchmark_board(ds).minimised)
    assert ranks.loc["f3@2", "A"] == ranks.loc["f3@2", "B"] == 1.5  # 4.7e-22 and 1.4e-14: the same runtimes
    # ten instances a side, A's Δf around 1e-20, B's around 1e-12: told apart as stored, tied once floored
    u = np.linspace(1.0, 2.0, 10)
    finals = pd.DataFrame({"function": "f3@2", "algorithm": ["A"] * 10 + ["B"] * 10,
                           "best_f": np.concatenate([1e-20 * u, 1e-12 * u]), "seed": list(range(1, 11)) * 2,
                           "status": "ok"})
    raw = stats.against_reference(finals, "B")
    assert raw.loc[0, "outcome"] == stats.BETTER
    many = suite({("A", "f3@2"): ([[2, 2]] * 10, [200] * 10, list(1e-20 * u)),
                  ("B", "f3@2"): ([[2, 2]] * 10, [200] * 10, list(1e-12 * u)),
                  ("C", "f3@2"): ([[20, 20]] * 10, [200] * 10, [1.0] * 10)}, instances=tuple(range(1, 11)))
    tested = anytime.tested_finals(many)
    assert (tested.loc[tested["algorithm"] != "C", "best_f"] == 1e-8).all()
    assert (tested.loc[tested["algorithm"] == "C", "best_f"] == 1.0).all()  # above the floor: as stored
    floored = stats.against_reference(tested, "B").set_index("algorithm")
    assert floored.loc["A", "outcome"] == stats.SAME and floored.loc["A", "p"] == 1.0
    assert report.analyse(many, "B").comparisons.set_index("algorithm").loc["A", "outcome"] == stats.SAME
    plain = canonical.Dataset({**many.meta, "problems": [{k: v for k, v in p.items() if k != "group"}
                                                         for p in many.meta["problems"]]},
                              many.runs, many.traces, many.runtimes)
    assert anytime.tested_finals(plain)["best_f"].tolist() == many.ok()["best_f"].tolist()  # not a suite: as stored


def test_an_algorithm_with_fewer_instances_is_kept_off_the_ranking_and_named():
    ds = suite(extra="NGOpt")
    assert anytime.fewer_instances(ds) == {"NGOpt": [1]}
    board = leaderboard.benchmark_board(ds)
    assert list(board.values.columns) == ["A", "B", "C"] and board.off == {"NGOpt": "1 of 2 instances (1)"}
    assert_areas(board.values)  # the others ranked as without it
    page = report.markdown(leaderboard.document([board]))
    assert "Not ranked (fewer instances or problems than the others): NGOpt on 1 of 2 instances (1)." in page
    text = report.markdown(report.document(report.analyse(ds, "A")))
    assert "Not ranked, because they ran fewer instances or problems than the others" in text and "NGOpt on 1 of 2 instances" in text
    # a ranked algorithm that lacks an instance on a block (a failed run): that block leaves the ranking
    gap = leaderboard.benchmark_board(suite(failed={("B", "f2@2", 2)}))
    assert list(gap.values.index) == ["f1@2", "f3@2"] and gap.off == {}


def test_runs_that_end_before_their_budget_are_counted_and_their_curves_stop():
    ds = suite()
    early = anytime.early_ends(ds)
    assert list(early.index) == ["C"]  # A and B spend their 200 evaluations on every run
    row = early.loc["C"]
    assert (row["budget"], row["runs"], row["ended before the budget"]) == ("200", 6, "2 (33%)")
    # C's six runs used 50, 40, 200, 200, 200, 200: median 200; the two that ended early 45
    assert (row["median evaluations used"], row["median of those that ended early"]) == ("200", "45")
    assert row.iloc[-1] == "2"  # neither reached f* + 1e-8: the library's own termination
    # the ECDF of C on f1 ends at its last evaluation (50 = 25·D), × at the median evaluations used (45 = 22.5·D)
    used = {("C", "f1@2"): np.array([50.0, 40.0])}
    aggs = groups.aggregate({("C", "f1@2"): np.array([[INF, INF], [INF, INF]])}, used,
                            {"f1@2": {"dim": D, "group": "separable"}}, ["C"])
    fig = figures.group_ecdfs([g for g in aggs if g.group == "separable"], ["C"])
    lines = fig.axes[0].get_lines()
    curve = next(line for line in lines if line.get_drawstyle() == "steps-post")
    cross = next(line for line in lines if line.get_marker() == "x")
    assert max(curve.get_xdata()) == pytest.approx(25.0) and list(cross.get_xdata()) == pytest.approx([22.5])
    assert [t.get_text() for t in fig.axes[0].texts] == ["C"]  # labelled at its right end
    # a convergence curve stops where the last of its runs stopped (its trace idles after)
    evals = np.array([[30, 60, 90, 90, 90], [30, 60, 90, 120, 120]])
    assert figures.run_ends(evals).tolist() == [2, 3]
    best = np.array([[5.0, 3.0, 1.0, 1.0, 1.0], [4.0, 2.0, 1.5, 0.5, 0.5]])
    fig = figures.convergence({("C", "f"): (np.arange(5), evals, best)}, ["f"], ["C"], {"f": None})
    median = next(line for line in fig.axes[0].get_lines() if line.get_marker() != "x")
    assert list(median.get_xdata()) == [0, 1, 2, 3]
    cross = next(line for line in fig.axes[0].get_lines() if line.get_marker() == "x")
    assert list(cross.get_xdata()) == [2]  # half the runs (the median end, index 2.5 -> 2) had ended by here


def test_styles_are_distinct_for_21_algorithms_and_highlight_greys_the_rest():
    names = [f"a{i}" for i in range(21)]
    styles = figures.palette(names)
    assert len({(tuple(s.colour), s.linestyle) for s in styles.values()}) == 21
    assert styles["a0"].colour != styles["a20"].colour or styles["a0"].linestyle != styles["a20"].linestyle
    lit = figures.palette(names, highlight=["a5", "CMA-ES", "a1"])
    assert [a for a, s in lit.items() if s.labelled] == ["a1", "a5"]
    assert lit["a5"].colour == figures.palette(["a5"])["a5"].colour  # the first colour, in the order named
    assert all(s.colour == figures.GREY for a, s in lit.items() if a not in ("a1", "a5"))


def test_the_paper_figure_numbers_are_only_in_the_paper_experiments_headings():
    ds = suite()
    text = report.markdown(report.document(report.analyse(ds, "A")))
    assert "## Rankings\n" in text and "Figs 7 and 9" not in text and "Figs 6 and 8" not in text
    assert "### Runs that end before their budget" in text and "COCO's final precision 1e-8 counts as 1e-8" in text
    paper = canonical.Dataset({**ds.meta, "experiment": {**ds.meta["experiment"], "reference": "paper_table2.csv"}},
                              ds.runs, ds.traces, ds.runtimes)
    assert "## Rankings (Figs 7 and 9)" in report.markdown(report.document(report.analyse(paper, "A")))
