"""Every committed report is rebuilt from its canonical data alone (``results/NAME``), byte for byte.

The report's own "Rebuild this report" line names the options it was built with; the rebuilt
``index.md`` (and ``timings.md``) must be the committed one. Figures are not drawn here: they are
drawn from the same dataset (``tests/test_report.py`` checks that store and canonical data give the
same dataset).
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from harness import report
from harness.cli import _parser
from harness.report import canonical
from harness.run import experiment
from harness.trajectory import canonical as trajectory_canonical
from harness.trajectory import experiment as trajectory_experiment
from harness.trajectory import report as trajectory_report

ROOT = Path(__file__).resolve().parents[1]
#: performance (the speed benchmark) and claims (tests/test_claims.py) are pages over other data
REPORTS = sorted(p.name for p in (ROOT / "reports").iterdir()
                 if (p / "index.md").is_file() and p.name not in ("performance", "claims"))


def test_every_committed_report_has_its_canonical_data():
    assert REPORTS and all((ROOT / "results" / name / "meta.json").is_file() for name in REPORTS)


@pytest.mark.slow
@pytest.mark.parametrize("name", REPORTS)
def test_the_committed_report_is_rebuilt_from_its_canonical_data(name):
    folder = ROOT / "reports" / name
    committed = (folder / "index.md").read_text()
    if experiment.kind(name) == "trajectory":
        exp = trajectory_experiment.load(name)
        dataset = trajectory_canonical.read(ROOT / "results" / name).select(exp)
        assert trajectory_report.markdown(exp, dataset, trajectory_report.full_gap(exp, ROOT / "results")) == committed
        assert trajectory_report.timings(exp, dataset) == (folder / "timings.md").read_text()
        return
    command = re.search(r"^Rebuild this report: (beetlebench report .*)$", committed, re.M).group(1)
    args = _parser().parse_args(command.split()[1:])
    dataset = canonical.read(ROOT / "results" / name)
    reference = args.reference or report.DEFAULT_REFERENCE
    against = args.against and report.analyse(canonical.read(ROOT / "results" / args.against), reference)
    built = report.document(report.analyse(dataset, reference), against=against or None, command=command)
    assert report.markdown(built) == committed
    assert report.markdown(report.timings_page(built)) == (folder / "timings.md").read_text()
