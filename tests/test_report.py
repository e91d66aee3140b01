"""Reports end to end: from a store and from the canonical data, byte-identical Markdown, valid figures,
the paper's published values, LaTeX, HTML, the comparison with another experiment, IOHprofiler export."""

import json
import re
import xml.etree.ElementTree as ET

import numpy as np
import pandas as pd
import pytest
from PIL import Image

from harness import report
from harness.report import canonical, iohprofiler
from harness.run import execute, experiment
from harness.cli import main
from harness.run.store import Store

ALGORITHMS = """
[[algorithms]]
name = "DBO"

[[algorithms]]
name = "DBO"
label = "DBO-S0.1"
params = { S = 0.1 }

[[algorithms]]
name = "DBO"
label = "DBO-b0.9"
params = { b = 0.9 }
"""

FIGURES = ["ranks", "rank-map", "critical-difference", "convergence-iterations", "convergence-evaluations", "ecdf", "ert"]


def _experiment(path, name, problems, reference=""):
    path.write_text(f'name = "{name}"\ndescription = "test {name}"\nseeds = {{ start = 0, count = 6 }}\npop_size = 12\n'
                    f"problems = {problems}\n{reference}\n[budget]\niterations = 40\n{ALGORITHMS}")
    return path


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """A store with two small experiments: f1 and f8 (with the paper's Table 2 beside), and f1 shifted."""
    root = tmp_path_factory.mktemp("report")
    base = _experiment(root / "base.toml", "base", '["f1", "f8"]', 'reference = "paper_table2.csv"')
    moved = _experiment(root / "moved.toml", "moved", '["f1-shifted"]')
    store = root / "runs.sqlite"
    with Store(store) as s:
        for path in (base, moved):
            execute.run(experiment.load(str(path)), s, workers=1, progress=False)
    return root, base, moved, store


@pytest.fixture(scope="module")
def built(runs):
    """The base report from the store, its canonical data, and the moved report against base."""
    root, base, moved, store = runs
    results, out = root / "results", root / "reports"
    assert main(["report", str(base), "--store", str(store), "--canonical", "--results", str(results),
                 "--reference", "DBO", "--out", str(out / "base"), "--iohprofiler", str(root / "ioh")]) == 0
    assert main(["report", str(moved), "--store", str(store), "--results", str(results), "--reference", "DBO",
                 "--against", str(base), "--out", str(out / "moved")]) == 0
    return root, results, out


def test_every_file_is_written_and_every_figure_is_a_real_image(built):
    _, _, out = built
    folder = out / "base"
    for name in ["index.md", "index.html", "paper-table.tex"]:
        assert (folder / name).stat().st_size > 500
    for stem in FIGURES:
        png, svg = folder / f"{stem}.png", folder / f"{stem}.svg"
        with Image.open(png) as image:
            image.verify()
        with Image.open(png) as image:
            assert image.format == "PNG" and min(image.size) > 200
            colours = image.convert("RGB").getcolors(maxcolors=1 << 20)
            assert len(colours) > 20, f"{png} looks blank"
            assert max(n for n, _ in colours) < 0.98 * image.size[0] * image.size[1], f"{png} is nearly one colour"
        tree = ET.parse(svg)
        assert tree.getroot().tag.endswith("svg")
        assert len([e for e in tree.iter() if e.tag.endswith("path")]) > 10, f"{svg} draws nothing"
        assert f"({stem}.png)" in (folder / "index.md").read_text()


def test_same_data_give_byte_identical_markdown_from_the_store_and_from_the_canonical_data(built, runs):
    root, base, _, store = runs
    _, results, out = built
    first = (out / "base" / "index.md").read_bytes()
    assert main(["report", str(base), "--store", str(store), "--results", str(results), "--reference", "DBO",
                 "--out", str(root / "again")]) == 0
    assert (root / "again" / "index.md").read_bytes() == first
    # a fresh clone: no store at all, only results/
    assert main(["report", str(base), "--store", str(root / "no-such-store.sqlite"), "--results", str(results),
                 "--reference", "DBO", "--out", str(root / "clone")]) == 0
    assert (root / "clone" / "index.md").read_bytes() == first
    assert (root / "clone" / "index.html").read_bytes() == (out / "base" / "index.html").read_bytes()


def test_canonical_data_round_trip_exactly(runs, tmp_path):
    _, base, _, store = runs
    with Store(store) as s:
        dataset = canonical.from_store(experiment.load(str(base)), s)
    canonical.write(dataset, tmp_path / "base")
    back = canonical.read(tmp_path / "base")
    assert back.meta == dataset.meta
    for name in ("runs", "traces", "runtimes"):
        pd.testing.assert_frame_equal(getattr(back, name), getattr(dataset, name), check_exact=True)
    assert len(dataset.runs) == 3 * 2 * 6 and set(dataset.traces["iteration"]) == set(canonical.grid(40))
    with Store(store) as s:
        full = canonical.collect(experiment.load(str(base)), s, traces=True).set_index("key")
    row = dataset.runs.iloc[0]
    assert row["best_f"] == full.at[row["key"], "best_f"]  # finals at full precision
    assert row["best_f"] == full.at[row["key"], "trace"][-1]


def test_tables_show_the_published_values_and_the_tests(built):
    _, _, out = built
    text = (out / "base" / "index.md").read_text()
    dbo_f1 = next(line for line in text.split("### f8")[0].split("### f1")[1].splitlines() if line.startswith("| DBO |"))
    assert "1.21e-106" in dbo_f1  # the paper's DBO mean on f1, from the shipped reference table
    assert "| f1 | Mean |" in text and "| | Mean (paper) |" in text.replace("|  |", "| |")
    assert "## Significance against DBO" in text and "| + / = / − |" in text
    assert re.search(r"Friedman test \(Demšar 2006\): χ²_F = [0-9.]+, p = ", text)
    assert "Rebuild this report: beetlebench report base --reference DBO" in text


def test_latex_and_html(built):
    _, _, out = built
    tex = (out / "base" / "paper-table.tex").read_text()
    assert r"\begin{tabular}{ll" in tex and r"\toprule" in tex and r"\bottomrule" in tex
    assert "log$_{10}$ ours/paper" in tex and "1.21e-106" in tex and "−" not in tex
    page = (out / "base" / "index.html").read_text()
    assert page.startswith("<!DOCTYPE html>") and page.count("<table>") >= 5 and '<img src="ecdf.png"' in page


def test_against_another_experiment_pairs_a_variant_with_its_base(built):
    _, _, out = built
    text = (out / "moved" / "index.md").read_text()
    assert "## Against base" in text
    assert "| f1-shifted | Mean |" in text and "Mean (base)" in text and "log₁₀ ours/base" in text
    assert "mean rank here (1 functions)" in text


def test_the_report_command_exports_iohprofiler_data(built, runs):
    """`report --iohprofiler DIR` writes ioh's JSON index beside the .dat files (their content is checked
    against iohinspector in tests/test_iohprofiler.py)."""
    root, _, _, _ = runs
    index = json.loads((root / "ioh" / "DBO-S0_1" / "IOHprofiler_f1_f1.json").read_text())
    assert index["suite"] == "beetlebench" and index["function_id"] == 1 and index["algorithm"]["name"] == "DBO-S0.1"
    (scenario,) = index["scenarios"]
    assert scenario["dimension"] == 30 and len(scenario["runs"]) == 6
    assert (root / "ioh" / "DBO-S0_1" / scenario["path"]).is_file()


def test_a_report_needs_runs_from_somewhere(runs, tmp_path, capsys):
    _, base, _, _ = runs
    assert main(["report", str(base), "--store", str(tmp_path / "none.sqlite"), "--results", str(tmp_path)]) == 2
    assert "no canonical data" in capsys.readouterr().err


def test_improvements_keep_the_first_point_each_improvement_and_the_last_evaluation():
    rows = iohprofiler.improvements(np.array([30, 60, 90, 120]), np.array([5.0, 5.0, 2.0, 2.0]), 130)
    assert rows == [(30, 5.0), (90, 2.0), (130, 2.0)]


def test_analysis_without_the_reference_or_enough_algorithms_still_reports(runs):
    _, base, _, store = runs
    with Store(store) as s:
        dataset = canonical.from_store(experiment.load(str(base)), s)
    text = report.markdown(report.document(report.analyse(dataset.select_seeds([0, 1]), reference="AEDBO")))
    assert "No test: AEDBO has no runs here" in text and "Seeds: 2 (0..1)" in text


def test_agreement_marks_each_published_cell_and_prints_the_findings_that_explain_misses(runs, monkeypatch):
    from harness.report import agreement

    _, base, _, store = runs
    with Store(store) as s:
        dataset = canonical.from_store(experiment.load(str(base)), s)
    analysis = report.analyse(dataset, reference="DBO")
    cells = report.verdicts(analysis)
    assert set(cells) == {("f1", "DBO"), ("f8", "DBO")}  # the variants have no published column
    for fn, optimum, (mean, std) in (("f1", 0.0, (1.21e-106, 8.57e-106)), ("f8", 0.998004, (1.3940, 1.0377))):
        ours = dataset.runs.query("algorithm == 'DBO' and function == @fn")["best_f"].mean()
        assert cells[fn, "DBO"] == agreement.agrees(ours, mean, std, optimum)[0]
    assert not cells["f1", "DBO"]  # 40 iterations at pop 12 are far from the paper's 1e-106
    finding = {"experiments": ["base"], "functions": ["f1"], "algorithms": ["*"], "title": "Too few iterations",
               "text": "Forty  iterations\n are not five hundred.", "evidence": "base"}
    monkeypatch.setattr(report.sections, "findings", lambda: [finding])
    text = report.markdown(report.document(analysis))
    section = text.split("## Agreement with the paper")[1].split("## Significance")[0]
    assert "| f1 | ✗ |" in section and "| agree |" in section
    assert "### Too few iterations" in section
    assert "Forty iterations are not five hundred. Cells: f1 DBO. Evidence: `beetlebench report base`." in section


def test_the_shipped_findings_are_well_formed():
    import optimizers
    import problems

    names = set(problems.available())
    for finding in report.findings():
        assert set(finding) == {"experiments", "functions", "algorithms", "title", "text", "evidence"}
        assert set(finding["functions"]) <= names
        assert finding["evidence"] in experiment.builtin_names()
        assert all(experiment.load(e) for e in finding["experiments"])
        assert all(a == "*" or a in optimizers.available() for a in finding["algorithms"])
