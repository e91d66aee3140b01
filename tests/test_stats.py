"""The statistics of harness/stats.py and harness/fixed_target.py against independent values.

The expected numbers are R's (as scipy's own test suite records them), Demšar's published ones, or
worked out by hand below; none is computed by the code under test.
"""

import math

import numpy as np
import pandas as pd
import pytest

from harness.report import fixed_target, stats, tables
from harness.run.experiment import TARGET_LADDERS

# Hollander & Wolfe's example in R's ?wilcox.test, as scipy's test_hypotests.py records R's answers (gh-9184).
HW_X = [0.80, 0.83, 1.89, 1.04, 1.45, 1.38, 1.91, 1.64, 0.73, 1.46]
HW_Y = [1.15, 0.88, 0.90, 0.74, 1.21]

# Demšar (2006), Table 6: AUC of C4.5, C4.5+m, C4.5+cf, C4.5+m+cf on 14 data sets, with the 0.9751 that
# scipy's test_stats.py uses for voting/C4.5+cf so that the ranks come out as Demšar printed them.
DEMSAR = pd.DataFrame(
    [[0.763, 0.768, 0.771, 0.798], [0.599, 0.591, 0.590, 0.569], [0.954, 0.971, 0.968, 0.967],
     [0.628, 0.661, 0.654, 0.657], [0.882, 0.888, 0.886, 0.898], [0.936, 0.931, 0.916, 0.931],
     [0.661, 0.668, 0.609, 0.685], [0.583, 0.583, 0.563, 0.625], [0.775, 0.838, 0.866, 0.875],
     [1.000, 1.000, 1.000, 1.000], [0.940, 0.962, 0.965, 0.962], [0.619, 0.666, 0.614, 0.669],
     [0.972, 0.981, 0.9751, 0.975], [0.957, 0.978, 0.946, 0.970]],
    columns=["C4.5", "C4.5+m", "C4.5+cf", "C4.5+m+cf"],
)


def test_rank_sum_gives_r_wilcox_test_p_value():
    # R: wilcox.test(x, y, exact=TRUE) -> p = 0.2544122544123 (small samples without ties: the exact test, as R's default)
    p, _ = stats.rank_sum(HW_X, HW_Y)
    assert p == pytest.approx(0.2544122544123, rel=1e-9)
    assert stats.rank_sum(HW_Y, HW_X)[0] == pytest.approx(p, rel=1e-12)


def test_rank_sum_with_ties_gives_r_tie_corrected_p_value():
    # R: wilcox.test(c(1, 2, 3, 4), c(1, 2, 3, 4, 5), exact=FALSE) -> p = 0.7086240584439
    p, a = stats.rank_sum([1.0, 2, 3, 4], [1.0, 2, 3, 4, 5])
    assert p == pytest.approx(0.7086240584439, rel=1e-9)
    # by hand: 10 of the 20 pairs have x < y and 4 are tied: A = (10 + 4 / 2) / 20
    assert a == pytest.approx(0.6, abs=1e-15)


def test_vargha_delaney_a_counts_the_pairs_a_run_wins():
    _, a = stats.rank_sum(HW_X, HW_Y)
    wins = sum(x < y for x in HW_X for y in HW_Y)  # 15 of the 50 pairs, no ties
    assert wins == 15 and a == pytest.approx(0.3, abs=1e-15)
    assert stats.rank_sum(HW_Y, HW_X)[1] == pytest.approx(0.7, abs=1e-15)


def test_identical_samples_are_not_significant():
    p, a = stats.rank_sum([0.0] * 5, [0.0] * 7)
    assert p == 1.0 and a == 0.5


def test_holm_by_hand():
    # sorted 0.005, 0.01, 0.03, 0.04 times 4, 3, 2, 1 = 0.02, 0.03, 0.06, 0.04; running maximum 0.02, 0.03, 0.06, 0.06
    np.testing.assert_allclose(stats.holm([0.01, 0.04, 0.03, 0.005]), [0.03, 0.06, 0.06, 0.02], rtol=1e-12)
    np.testing.assert_allclose(stats.holm([0.5, 0.9]), [1.0, 1.0], rtol=1e-12)  # 0.5 * 2 caps at 1; 0.9 may not fall below it


@pytest.mark.parametrize("a, label", [(0.5, "negligible"), (0.555, "negligible"), (0.56, "small"), (0.64, "medium"),
                                      (0.71, "large"), (0.29, "large"), (0.40, "small"), (0.0, "large")])
def test_effect_sizes_use_vargha_and_delaney_thresholds(a, label):
    assert stats.effect_size(a) == label


def _finals(samples: dict) -> pd.DataFrame:
    rows = [(fn, alg, v) for (fn, alg), values in samples.items() for v in values]
    return pd.DataFrame(rows, columns=["function", "algorithm", "best_f"])


def test_against_reference_marks_better_worse_and_equal_and_tallies_them():
    ref = np.arange(1.0, 21.0)
    finals = _finals({
        ("f1", "REF"): ref, ("f1", "low"): ref - 100, ("f1", "high"): ref + 100, ("f1", "close"): ref + 0.5,
        ("f2", "REF"): ref, ("f2", "low"): ref + 100, ("f2", "high"): ref + 100, ("f2", "close"): ref[::-1],
    })
    table = stats.against_reference(finals, "REF").set_index(["function", "algorithm"])
    assert table.at[("f1", "low"), "outcome"] == "+" and table.at[("f1", "low"), "A"] == 1.0
    assert table.at[("f1", "high"), "outcome"] == "−" and table.at[("f1", "high"), "A"] == 0.0
    assert table.at[("f1", "close"), "outcome"] == "=" and table.at[("f2", "close"), "A"] == 0.5
    assert (table["p_holm"] >= table["p"]).all()
    counts = stats.tally(table.reset_index())
    assert counts.loc["low"].tolist() == [1, 0, 1] and counts.loc["high"].tolist() == [0, 0, 2]
    assert counts.loc["close"].tolist() == [0, 2, 0]


def test_ranks_by_hand_with_ties():
    table = pd.DataFrame({"A": [1.0, 3.0, 0.0], "B": [2.0, 1.0, 0.0], "C": [2.0, 2.0, 0.0]}, index=["f1", "f2", "f3"])
    expected = pd.DataFrame({"A": [1.0, 3.0, 2.0], "B": [2.5, 1.0, 2.0], "C": [2.5, 2.0, 2.0]}, index=table.index)
    pd.testing.assert_frame_equal(stats.ranks(table), expected)
    np.testing.assert_allclose(stats.ranks(table).mean().to_numpy(), [2.0, 5.5 / 3, 6.5 / 3])


def test_friedman_on_demsar_table_gives_scipy_reference_and_demsar_ranks():
    result = stats.friedman(-DEMSAR)  # AUC is maximised; ranks of -AUC put the best first
    # scipy's test_stats.py TestFriedmanChiSquare ref1 ("verified with matlab and R")
    assert result.statistic == pytest.approx(10.2283464566929, rel=1e-10)
    assert result.pvalue == pytest.approx(0.0167215803284414, rel=1e-10)
    # Demšar (2006), Sec. 3.2.4: average ranks 3.143, 2.000, 2.893, 1.964
    published = {"C4.5": 3.143, "C4.5+m": 2.000, "C4.5+cf": 2.893, "C4.5+m+cf": 1.964}
    for alg, rank in published.items():
        assert result.mean_ranks[alg] == pytest.approx(rank, abs=5e-4)
    assert list(result.mean_ranks.index) == ["C4.5+m+cf", "C4.5+m", "C4.5+cf", "C4.5"]


def test_nemenyi_critical_difference_is_demsars():
    # Demšar (2006), Sec. 3.2.4: CD = 2.569 sqrt(4 * 5 / (6 * 14)) = 1.25 for k = 4, N = 14 at alpha 0.05
    assert stats.critical_difference(4, 14) == pytest.approx(1.25, abs=5e-3)
    # his Table 5(a): q_0.05 for k = 2 .. 10, and Table 5(a) q_0.10 for k = 4 (2.291)
    for k, q in zip(range(2, 11), [1.960, 2.343, 2.569, 2.728, 2.850, 2.949, 3.031, 3.102, 3.164]):
        assert stats.critical_difference(k, 10) / math.sqrt(k * (k + 1) / 60) == pytest.approx(q, abs=1e-3)
    assert stats.critical_difference(4, 14, alpha=0.10) / math.sqrt(20 / 84) == pytest.approx(2.291, abs=1e-3)


def test_nemenyi_p_values_agree_with_the_critical_difference():
    result = stats.friedman(-DEMSAR)
    ranks = result.mean_ranks
    for a in ranks.index:
        for b in ranks.index:
            if a != b:
                significant = result.nemenyi.at[a, b] < 0.05
                assert significant == (abs(ranks[a] - ranks[b]) > result.critical_difference)
    # with CD = 1.25 no pair of Demšar's four differs (his largest difference is 3.143 - 1.964 = 1.179)
    assert (result.nemenyi.to_numpy() >= 0.05).all()


def test_friedman_refuses_fewer_than_three_algorithms():
    with pytest.raises(ValueError, match="3 algorithms"):
        stats.friedman(DEMSAR.iloc[:, :2])


def test_summary_statistics_by_hand():
    runs = pd.DataFrame({"function": "f1", "algorithm": "A", "status": "ok", "best_f": [1.0, 2.0, 3.0, 4.0],
                         "evals_used": [10.0, 10.0, 20.0, 20.0]})
    row = tables.summarise(runs).loc[("f1", "A")]
    assert row["mean"] == 2.5 and row["median"] == 2.5 and row["best"] == 1.0 and row["evals"] == 15.0
    assert row["std"] == pytest.approx(math.sqrt(5 / 3), rel=1e-15)  # ddof 1: sum of squares 5 over 3


def test_log_ratio_and_number_format():
    assert tables.log_ratio(1e-100, 1e-103) == pytest.approx(3.0)
    assert tables.log_ratio(-12569.0, -12569.0) == 0.0
    assert math.isnan(tables.log_ratio(0.0, 1.0)) and math.isnan(tables.log_ratio(-1.0, 1.0))
    assert [tables.fmt(v) for v in (0.0, 1.21e-106, 630.1029, -12568.3969, math.inf)] == [
        "0", "1.21e-106", "630.1029", "-12568.3969", "∞"]


# -- fixed-target views ----------------------------------------------------------------------------


def test_runtimes_are_the_evaluations_at_the_first_iteration_that_reaches_a_target():
    trace = np.array([[10.0, 5.0, 1.0, 0.5, 0.5]])
    evals = np.array([[30, 60, 90, 120, 150]])
    np.testing.assert_array_equal(fixed_target.runtimes(trace, evals, [20.0, 5.0, 0.7, 0.1]), [[30, 60, 120, np.inf]])


def test_expected_running_time_by_hand():
    # run 1 reaches target 0 after 30 evaluations and never target 1 (stops at 150);
    # run 2 reaches them after 90 and 100. ERT_0 = (30 + 90) / 2; ERT_1 = (150 + 100) / 1.
    runtime = np.array([[30.0, np.inf], [90.0, 100.0]])
    np.testing.assert_allclose(fixed_target.ert(runtime, [150, 120]), [60.0, 250.0])
    assert np.isinf(fixed_target.ert(np.array([[np.inf]]), [10]))[0]


def test_ecdf_pools_runs_and_targets():
    runtime = np.array([[30.0, np.inf], [90.0, 100.0]])
    np.testing.assert_allclose(fixed_target.ecdf(runtime, [10, 30, 95, 1000]), [0.0, 0.25, 0.5, 0.75])


def test_ladder_runs_from_a_hundred_to_1e_8_in_half_decades():
    assert tuple(fixed_target.LADDERS) == TARGET_LADDERS
    coco = fixed_target.LADDERS["coco"]
    assert len(coco) == 51 and coco[0] == pytest.approx(100.0) and coco[-1] == pytest.approx(1e-8)
    np.testing.assert_allclose(np.diff(np.log10(coco)), -0.2)
    assert len(fixed_target.LADDER) == 21
    assert fixed_target.LADDER[0] == pytest.approx(100.0) and fixed_target.LADDER[-1] == pytest.approx(1e-8)
    np.testing.assert_allclose(np.diff(np.log10(fixed_target.LADDER)), -0.5)
