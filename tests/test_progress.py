"""The overall progress line of a job of several parts: its time-left estimate, worked by hand."""

from __future__ import annotations

import pytest

from harness.run.progress import Overall, Part, expected_seconds, time_left


def test_expected_seconds_share_the_runs_among_the_workers():
    assert expected_seconds(100, 0.5, 2) == 25.0
    assert expected_seconds(100, None, 2) is None


def test_time_left_scales_what_is_left_by_how_this_machine_compares():
    parts = [Part("a", 10, 10.0), Part("b", 10, 30.0)]
    assert time_left(parts, [0, 0], 0.0) is None  # nothing done: no ratio yet
    # All of a (expected 10 s) took 20 s: this machine is twice as slow, so b's 30 s become 60 s.
    assert time_left(parts, [10, 0], 20.0) == pytest.approx(60.0)
    # Half of b done too after 50 s: expected so far 10 + 15 = 25 s, ratio 2, left 15 s expected -> 30 s.
    assert time_left(parts, [10, 5], 50.0) == pytest.approx(30.0)
    assert time_left(parts, [10, 10], 80.0) == 0.0
    # A part with runs left and no expectation (no canonical data): unknown; done already: no matter.
    assert time_left([Part("a", 10, 10.0), Part("c", 5, None)], [10, 0], 20.0) is None
    assert time_left([Part("c", 0, None), Part("a", 10, 10.0)], [0, 5], 10.0) == pytest.approx(10.0)


def test_the_overall_line_follows_its_parts_bars(capsys):
    now = [0.0]
    overall = Overall([Part("a", 4, 4.0), Part("b", 2, 8.0)], clock=lambda: now[0])
    bar = overall.part(4, "a")
    now[0] = 2.0
    bar.update(2)  # half of a in 2 s: as expected, so a's other 2 s and b's 8 s are left
    assert overall.line() == "part 1/2 a · 0:02 elapsed · about 0:10 left"
    bar.update(2)
    bar.close()
    bar = overall.part(2, "b")
    assert overall.done == [4, 0] and overall.bar.n == 4 and overall.line().startswith("part 2/2 b")
    bar.update(2)
    bar.close()
    overall.close()
    assert overall.done == [4, 2] and "reproduce" in capsys.readouterr().err
