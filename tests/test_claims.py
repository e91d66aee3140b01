"""The claims page: its rules on hand-made cases, its counts against the committed reports, and the page itself."""

from __future__ import annotations

import re
from pathlib import Path

import pandas as pd
import pytest

from harness.report import claims, render
from harness.report.claims import NOT_REPRODUCED, ONLY_UNDER_A_READING, REPRODUCED

ROOT = Path(__file__).resolve().parents[1]


def test_the_verdict_rule():
    assert claims._verdict(True, [], []) == REPRODUCED
    assert claims._verdict(True, ["r"], ["r"]) == REPRODUCED  # the default decides first
    assert claims._verdict(False, ["AEDBO-shared"], []) == ONLY_UNDER_A_READING
    assert claims._verdict(False, ["AEDBO-shared"], ["AEDBO-shared"]) == NOT_REPRODUCED  # it holds off the origin too
    assert claims._verdict(False, [], []) == NOT_REPRODUCED


def test_better_on_the_functions_means_significantly_better_on_a_majority():
    assert claims._majority(pd.Series({"+": 8, "=": 7, "−": 0}), 15)
    assert not claims._majority(pd.Series({"+": 7, "=": 8, "−": 0}), 15)  # 7 of 15 is not a majority
    assert not claims._majority(pd.Series({"+": 24, "=": 0, "−": 24}), 48)


def test_place_counts_the_algorithms_with_a_lower_mean_rank():
    # ranks per row: A 1, 1, 3; B 2, 3, 1; C 3, 2, 2 -> mean ranks A 5/3, B 2, C 7/3
    means = pd.DataFrame({"A": [1.0, 1.0, 3.0], "B": [2.0, 3.0, 1.0], "C": [3.0, 2.0, 2.0]})
    assert claims._place(means, "A") == (1, pytest.approx(5 / 3))
    assert claims._place(means, "C") == (3, pytest.approx(7 / 3))


@pytest.fixture(scope="module")
def evidence():
    return claims.Evidence.read(ROOT / "results")


@pytest.mark.slow
def test_the_tallies_against_dbo_are_the_committed_aedbo_readings_reports(evidence):
    page = (ROOT / "reports" / "aedbo-readings" / "index.md").read_text()
    section = page[page.index("## Significance against DBO"):page.index("## Rankings")]
    header = next(line for line in section.splitlines() if line.startswith("| function |"))
    row = next(line for line in section.splitlines() if line.startswith("| + / = / − |"))
    committed = dict(zip([c.strip() for c in header.split("|")[2:-1]], [c.strip() for c in row.split("|")[2:-1]]))
    counts = evidence.versus_dbo("aedbo-readings")
    assert committed == {label: claims._tally(counts, label) for label in committed}


@pytest.mark.slow
def test_the_committed_claims_page_is_rebuilt_from_the_committed_canonical_data(evidence):
    built = render.markdown(claims.document(evidence))
    assert built == (ROOT / "reports" / "claims" / "index.md").read_text()
    verdicts = re.findall(r"^\| (.+?) \| .+? \| (.+?) \|$", built.split("## The numbers")[0], re.M)[1:]
    assert len(verdicts) == 8 and {v for _, v in verdicts} <= {REPRODUCED, ONLY_UNDER_A_READING, NOT_REPRODUCED}


def test_missing_evidence_is_named(tmp_path):
    with pytest.raises(claims.canonical.CanonicalError, match="paper-table2, paper-table3, aedbo-readings"):
        claims.Evidence.read(tmp_path)
