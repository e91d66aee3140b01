"""COCO's aggregated runtime distributions (harness.report.groups) on hand-made runtimes."""

import numpy as np
import pytest

from harness.report import groups, tables

PROBLEMS = {
    "a@2": {"dim": 2, "group": "separable"},
    "b@2": {"dim": 2, "group": "separable"},
    "c@2": {"dim": 2, "group": "multimodal"},
    "a@4": {"dim": 4, "group": "separable"},
}


def test_groups_are_per_dimension_with_all_functions_last():
    assert groups.groups_of(PROBLEMS) == {
        (2, "separable"): ["a@2", "b@2"], (2, "multimodal"): ["c@2"], (2, groups.ALL): ["a@2", "b@2", "c@2"],
        (4, "separable"): ["a@4"], (4, groups.ALL): ["a@4"]}
    assert groups.groups_of({"f1": {"dim": 2}}) == {}  # no group: no suite view


def test_each_function_weighs_the_same_in_its_group():
    inf = np.inf
    # a@2: 2 runs x 2 targets, 3 of 4 pairs reached by 10 evaluations (5·D); b@2: 1 run, 1 of 2 pairs by 40.
    runtimes = {("X", "a@2"): np.array([[4.0, 10.0], [6.0, inf]]), ("X", "b@2"): np.array([[40.0, inf]]),
                ("X", "c@2"): np.array([[inf, inf]]), ("X", "a@4"): np.array([[8.0, 8.0]])}
    used = {("X", "a@2"): np.array([10.0, 100.0]), ("X", "b@2"): np.array([100.0]), ("X", "c@2"): np.array([100.0]),
            ("X", "a@4"): np.array([8.0])}
    aggs = {(g.dim, g.group): g for g in groups.aggregate(runtimes, used, PROBLEMS, ["X"])}
    sep = aggs[2, "separable"]
    assert sep.fraction([1.0, 2.0, 5.0, 20.0]).tolist() == pytest.approx([0.0, (1 / 4 + 0) / 2, (3 / 4) / 2,
                                                                          (3 / 4 + 1 / 2) / 2])
    assert sep.final == pytest.approx((3 / 4 + 1 / 2) / 2) and sep.x[-1] == pytest.approx(50.0)
    assert aggs[2, groups.ALL].final == pytest.approx((3 / 4 + 1 / 2 + 0) / 3)
    assert aggs[4, "separable"].fraction([1.9, 2.0]).tolist() == [0.0, 1.0]  # 8 evaluations = 2·D at D = 4
    table = tables.group_fractions(list(aggs.values()), ["X"], at=(5,))
    assert table.loc[(2, "separable", "5·D"), "X"] == "**0.38**"  # the best (only) one of its row is bold
    ert, successes, runs = sep.ert()
    # target 1: a@2's runs reached it at 4 and 6, b@2's at 40: 50 / 3; target 2: 10 + 100 (a@2's second
    # run spent its 100 without reaching it) + 100 (b@2's) over 1 success.
    assert ert.tolist() == pytest.approx([50 / 3, 210.0]) and successes.tolist() == [3, 1] and runs == 3
    erts = tables.group_erts(list(aggs.values()), [10.0, 0.1], [0.1], ["X"])
    assert erts.loc[(2, "separable", "1e-01"), "X"] == "105 (1/3)" and erts.loc[(2, "multimodal", "1e-01"), "X"] == "∞ (0/1)"


def test_an_algorithm_missing_a_function_is_not_pooled_over_its_group():
    runtimes = {("X", "a@2"): np.array([[1.0]])}
    used = {("X", "a@2"): np.array([1.0])}
    assert all(g.group != "separable" or g.dim != 2 for g in groups.aggregate(runtimes, used, PROBLEMS, ["X"]))
