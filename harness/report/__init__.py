"""The report wing: from stored or canonical runs to the leaderboard a reviewer reads.

It owns the canonical data (``results/NAME``: compact, committed, rebuildable reports), the
statistics (Wilcoxon–Holm, Vargha–Delaney A, Friedman–Nemenyi), the tables, the figures, the
fixed-target views (ECDF, ERT) and COCO's views pooled per function group, the agreement with published
values, the exporters (tidy tables; IOHprofiler's JSON-indexed format for IOHanalyzer and iohinspector;
COCO's data format for cocopp) and the report builder (:func:`analyse` → :func:`document` → :func:`write`).

May import: :mod:`harness.run` (the store and the experiment types), :mod:`problems`,
:mod:`optimizers`. Never :mod:`harness.trajectory`, :mod:`harness.bench` or :mod:`harness.cli`.
"""

from harness.report.analysis import DEFAULT_REFERENCE, Analysis, analyse
from harness.report.canonical import collect
from harness.report.render import Report, markdown, timings_page, to_html, write
from harness.report.sections import document, findings, verdicts

__all__ = ["DEFAULT_REFERENCE", "Analysis", "Report", "analyse", "collect", "document", "findings", "markdown",
           "timings_page", "to_html", "verdicts", "write"]
