"""The regime-agreement rule, on cells worked out by hand."""

import pytest

from harness.report.agreement import agrees


@pytest.mark.parametrize("ours, theirs, std, fstar, expected", [
    (1e-134, 1.21e-106, 8.57e-106, 0.0, True),     # log10 ratio 1.26
    (1e-30, 1.21e-106, 8.57e-106, 0.0, False),     # ratio 0.28: different regime
    (1e-250, 1e-100, 1e-99, 0.0, False),           # ratio 2.5
    (0.0, 0.0, 0.0, 0.0, True),                    # both exactly at the optimum
    (1e-3, 0.0, 0.0, 0.0, False),
    (-12560.0, -12550.7, 124.7, -12569.49, True),  # within the published std
    (-8578.0, -2593.9, 346.4, -12569.49, False),   # 5984 away, tol max(346, 997.6)
    (3.0000000000000004, 3.0, 1.37e-15, 3.0, True),  # the paper printed 3.0000
    (3.27, 3.0, 0.0, 3.0, False),
    (0.675, 630.1, 316.7, 0.0, False),             # ratio 0.001
    (2.22, 8.1367, 2.07, 0.0, True),               # ratio 0.27, within 10x
])
def test_agreement_cells(ours, theirs, std, fstar, expected):
    assert agrees(ours, theirs, std, fstar)[0] is expected
