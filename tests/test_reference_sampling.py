"""The optimality-gap reference at a stated sampling: IPOPT on every k-th visited state only.

The reference never acts on the loop, so the closed loop is the same bits at any k; the steps that
carry a reference are 0, k, 2k, ... and say so in the series (NaN elsewhere); the summary's gap
statistics are taken over them; a key records k only where it changes a run's numbers.
"""

import math

import numpy as np
import pytest

from harness.cli import main
from harness.run.experiment import ExperimentError
from harness.trajectory import canonical as trajectory_canonical
from harness.trajectory import report as trajectory_report
from harness.trajectory.experiment import all_runs, load, parse
from harness.trajectory.loop import closed_loop
from harness.trajectory.summary import TIGHT_GAP, referenced, run_summary
from optimizers.exact.ipopt import _shift
from problems import trajectory as tr

LOOP = dict(iterations=4, pop_size=8, duration=7)
LOOP_SERIES = ("state", "control", "objective", "evaluations", "iterations", "success", "error_m")


@pytest.fixture(scope="module")
def every_step_and_every_third():
    return (closed_loop("DBO", "posture3", seeds=[2, 5], reference_every=1, **LOOP),
            closed_loop("DBO", "posture3", seeds=[2, 5], reference_every=3, **LOOP))


def test_the_closed_loop_is_the_same_bits_at_any_sampling(every_step_and_every_third):
    full, third = every_step_and_every_third
    for name in LOOP_SERIES:
        assert np.array_equal(getattr(full, name), getattr(third, name)), name


def test_only_steps_0_k_2k_carry_a_reference_and_the_first_is_the_same_solve(every_step_and_every_third):
    full, third = every_step_and_every_third
    for i in range(2):
        assert np.array_equal(np.nonzero(referenced(third.run(i)))[0], [0, 3, 6])
        assert np.all(referenced(full.run(i)))
    assert np.all(np.isnan(third.reference_objective[:, [1, 2, 4, 5]]))
    assert not third.reference_success[:, [1, 2, 4, 5]].any() and third.reference_success[:, [0, 3, 6]].all()
    # step 0 is a cold solve at both samplings: the same reference
    assert np.array_equal(full.reference_objective[:, 0], third.reference_objective[:, 0])


def test_the_summary_takes_the_gap_over_the_referenced_steps_only(every_step_and_every_third):
    _, third = every_step_and_every_third
    series = third.run(0)
    s = run_summary(series, tr.scenario("posture3"))
    gap = (series["objective"] - series["reference_objective"])[[0, 3, 6]]  # all three converged
    assert s["reference_steps"] == 3 and s["reference_success_rate"] == 1.0
    assert s["gap_median"] == np.median(gap) and s["gap_p95"] == np.percentile(gap, 95)
    assert s["gap_share_1e-6"] == np.mean(gap <= TIGHT_GAP)
    none = closed_loop("DBO", "posture3", seeds=[2], reference=None, **LOOP).run(0)
    empty = run_summary(none, tr.scenario("posture3"))
    assert empty["reference_steps"] == 0 and math.isnan(empty["reference_success_rate"])
    assert math.isnan(empty["gap_median"]) and math.isnan(empty["gap_share_1e-6"])


def test_the_share_within_1e_6_counts_steps_by_hand():
    K = 6
    series = {"t_s": np.arange(K + 1.0), "delta_deg": np.full(K + 1, 90.0), "error_m": np.ones(K + 1),
              "path_clearance_m": np.full(K, np.inf), "solve_s": np.full(K, 1e-3), "evaluations": np.zeros(K),
              "iterations": np.zeros(K), "success": np.ones(K, bool),
              "objective": np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]),
              "reference_objective": np.array([1.0, np.nan, 3.0 - 1e-7, np.nan, 4.0, np.nan]),
              "reference_success": np.array([True, False, True, False, False, False]),
              "reference_solve_s": np.array([1e-3, np.nan, 1e-3, np.nan, 1e-3, np.nan])}
    s = run_summary(series, tr.scenario("posture1"))
    # steps 0, 2, 4 carry a reference; 4 did not converge; gaps 0 and 1e-7 are both within 1e-6
    assert s["reference_steps"] == 3 and s["reference_success_rate"] == 2 / 3 and s["gap_share_1e-6"] == 1.0


def test_ipopt_shifts_its_memory_by_the_steps_since_it_last_solved():
    stages = np.arange(8.0)  # four stages of two
    assert np.array_equal(_shift(stages, 2), [2, 3, 4, 5, 6, 7, 6, 7])
    assert np.array_equal(_shift(stages, 2, 2), [4, 5, 6, 7, 6, 7, 6, 7])
    for past in (4, 9):  # at or beyond the horizon: the last stage throughout
        assert np.array_equal(_shift(stages, 2, past), [6, 7] * 4)


TINY = """
kind = "trajectory"
name = "tiny"
scenarios = ["posture1"]
seeds = [0, 1]
duration = 4
reference = "IPOPT-NMPC"
{every}
[budget]
iterations = 3
pop_size = 6
[[controllers]]
name = "DBO"
[[controllers]]
name = "IPOPT-NMPC"
"""


def test_a_key_records_the_sampling_only_where_it_changes_the_numbers():
    keys = {every: {(c.label, seed): key for c, _, seed, key, _ in all_runs(parse(TINY.format(every=every), "t"))}
            for every in ("", "reference_every = 1", "reference_every = 5")}
    assert keys[""] == keys["reference_every = 1"]  # the default is in no key: every stored key stays
    assert keys[""][("DBO", 0)] != keys["reference_every = 5"][("DBO", 0)]
    assert keys[""][("IPOPT-NMPC", 0)] == keys["reference_every = 5"][("IPOPT-NMPC", 0)]  # its own reference


@pytest.mark.parametrize("value", ["0", "-2", "2.5", "true", '"10"'])
def test_a_bad_sampling_is_a_one_line_error(value):
    with pytest.raises(ExperimentError, match="reference_every must be a positive integer") as info:
        parse(TINY.format(every=f"reference_every = {value}"), "bad")
    assert "\n" not in str(info.value)


def test_the_cli_refuses_a_bad_sampling(tmp_path):
    with pytest.raises(ExperimentError, match="reference_every must be a positive integer"):
        main(["--debug", "trajectory", "posture1", "--reference-every", "0", "--store", str(tmp_path / "s.sqlite"),
              "--no-progress", "--duration", "2"])


def test_paper_trajectory_samples_every_10th_step_and_its_fullgap_twin_every_step():
    sampled, full = load("paper-trajectory"), load("paper-trajectory-fullgap")
    assert sampled.settings.reference_every == 10 and full.settings.reference_every == 1
    assert sampled.controllers == full.controllers and sampled.scenarios == full.scenarios
    assert full.settings == sampled.settings.__class__(**{**sampled.settings.__dict__, "reference_every": 1})
    same = {c.label for c, *_ in all_runs(sampled)} & {c.label for c, *_ in all_runs(full)}
    shared = {key for *_, key, _ in all_runs(sampled)} & {key for *_, key, _ in all_runs(full)}
    assert same and {c.label for c, *_, key, _ in all_runs(full) if key in shared} == {"IPOPT-NMPC"}


def test_the_report_compares_the_gap_with_the_committed_every_step_runs():
    exp = load("paper-trajectory")
    found = trajectory_report.full_gap(exp)
    if found is None:
        pytest.fail("results/paper-trajectory-fullgap is committed and is paper-trajectory on every step")
    name, full = found
    dataset = trajectory_canonical.read(trajectory_canonical.DEFAULT_ROOT / "paper-trajectory").select(exp)
    text = trajectory_report.markdown(exp, dataset, found)
    assert name == "paper-trajectory-fullgap" and "## The gap on every 10th step against every step" in text
    # the closed loops are the same: every figure series of every run agrees bit for bit
    where = {(r.label, r.scenario_label, r.seed): i for i, r in full.runs.iterrows()}
    assert len(where) == len(dataset.runs) == 328
    for i, r in dataset.runs.iterrows():
        other = full.series[where[(r.label, r.scenario_label, r.seed)]]
        assert all(np.array_equal(dataset.series[i][name], other[name]) for name in other), (r.label, r.scenario_label)
    assert trajectory_report.full_gap(load("paper-trajectory-fullgap")) is None
