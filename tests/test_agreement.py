"""The regime-agreement rule, on cells worked out by hand."""

import pandas as pd
import pytest

from harness.cli import main
from harness.report import canonical, tables
from harness.report.agreement import agrees
from harness.run import experiment as experiments
from harness.run.store import Store
from tests.conftest import write_experiment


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


def test_a_reading_is_compared_with_the_published_algorithm_it_reads_in_each_table(tmp_path):
    path = write_experiment(tmp_path / "r.toml", ["DBO"], ["f1", "f6", "f10"], seeds=range(3), iterations=30)
    text = path.read_text().replace('problems =', 'reference = ["paper_table2.csv", "paper_table3.csv"]\nproblems =')
    path.write_text(text + '\n[[algorithms]]\nname = "DBO"\nlabel = "DBO-again"\npaper = "DBO"\n'
                    '\n[[algorithms]]\nname = "DBO4"\nlabel = "DBO4-shared"\nparams = { mutation_variates = "shared" }\n'
                    'paper = "DBO4"\n')
    store, out = tmp_path / "s.sqlite", tmp_path / "report"
    assert main(["run", str(path), "--store", str(store), "--workers", "1", "--no-progress"]) == 0
    assert main(["report", str(path), "--store", str(store), "--out", str(out)]) == 0
    page = (out / "index.md").read_text()
    exp = experiments.load(str(path))
    with Store(store) as opened:
        runs = canonical.from_store(exp, opened).runs
    means = runs.groupby(["algorithm", "function"])["best_f"].mean()  # "DBO-again" shares DBO's runs (same key)
    optima = {"f1": 0.0, "f6": 0.0, "f10": 3.0}

    def count(label, column, table):
        published = tables.reference_table(table)
        rows = published[published["algorithm"] == column].set_index("function")
        if rows.empty:
            return "—"
        ok = [agrees(means[label, f], rows.at[f, "mean"], rows.at[f, "std"], optima[f])[0] for f in optima]
        return f"{sum(ok)}/{len(ok)}"

    expected = pd.DataFrame({"reads": ["DBO", "DBO", "DBO4"],
                             "paper_table2": [count(l, c, "paper_table2.csv") for l, c in
                                              [("DBO", "DBO"), ("DBO-again", "DBO"), ("DBO4-shared", "DBO4")]],
                             "paper_table3": [count(l, c, "paper_table3.csv") for l, c in
                                              [("DBO", "DBO"), ("DBO-again", "DBO"), ("DBO4-shared", "DBO4")]]},
                            index=pd.Index(["DBO", "DBO-again", "DBO4-shared"], name="algorithm"))
    assert expected.at["DBO4-shared", "paper_table2"] == "—"  # Table 2 has no DBO4
    section = page[page.index("### Agreement per reading"):]
    for label, row in expected.iterrows():
        assert f"| {label} | {row['reads']} | {row['paper_table2']} | {row['paper_table3']} |" in section
    assert "| DBO4-shared |" in page.split("### Agreement per reading")[0]  # the reading has cells in the main table
