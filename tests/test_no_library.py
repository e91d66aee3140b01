"""Reading never needs a baseline's library: without pycma and Nevergrad installed, the committed experiments
load (their run keys too), their canonical data are read and analysed, and only running CMA-ES, NGOpt or DE
needs the library, refused with one line before any run is made.

The install without them is real, not a patched import: a folder of links to every entry of this
environment's site-packages except ``cma`` and ``nevergrad`` (their packages and their ``.dist-info``), and
Python started with ``-S`` (no site-packages of its own) on that folder and the checkout. So ``import cma``
fails and ``importlib.metadata`` does not find the distribution, as after the README's first install command.
"""

import os
import sqlite3
import subprocess
import sys
import sysconfig
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HIDDEN = ("cma", "nevergrad")
HINT = "pip install 'beetlebench[baselines]'"


def _hidden(entry: str) -> bool:
    """A package or distribution folder of a hidden library, or a ``.pth`` file (editable installs: the
    checkout is on the path instead)."""
    stem = entry.split("-")[0].lower()
    return stem in HIDDEN or entry.endswith(".pth") or entry.startswith("__editable__")


@pytest.fixture(scope="module")
def bare_site(tmp_path_factory) -> Path:
    """site-packages without pycma and Nevergrad, as links."""
    site = tmp_path_factory.mktemp("without-baselines")
    for folder in dict.fromkeys(Path(sysconfig.get_paths()[k]) for k in ("purelib", "platlib")):
        for entry in folder.iterdir():
            if not _hidden(entry.name) and not (site / entry.name).exists():
                (site / entry.name).symlink_to(entry)
    return site


def bare(site: Path, *args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    """``python -S ARGS`` with only ``site`` and the checkout on the path."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(site), str(ROOT)]))
    return subprocess.run([sys.executable, "-S", *args], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=600)


def bare_python(site: Path, code: str, cwd: Path = ROOT) -> str:
    proc = bare(site, "-c", textwrap.dedent(code), cwd=cwd)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


@pytest.mark.slow
def test_committed_experiments_load_and_are_analysed_without_the_libraries(bare_site):
    out = bare_python(bare_site, """
        import importlib.util
        from importlib import metadata
        from pathlib import Path

        import harness, optimizers
        from harness.report import analysis, canonical
        from harness.run import execute, experiment

        assert importlib.util.find_spec("cma") is None and importlib.util.find_spec("nevergrad") is None
        try:
            metadata.version("cma")
        except metadata.PackageNotFoundError:
            print("no cma distribution")
        print(optimizers.entry("CMA-ES").cls.library, "|", optimizers.entry("NGOpt").cls.library)
        quick, baselines = experiment.load("bbob-quick"), experiment.load("baselines")
        for exp in (quick, baselines):
            names = {a.name for a in exp.algorithms}
            print(exp.name, sorted(names & {"CMA-ES", "IPOP-CMA-ES", "NGOpt", "DE"}), len(exp.missing),
                  len(execute.all_keys(exp)))
        data = canonical.read(Path("results/bbob-quick"))
        result = analysis.analyse(data)
        runs = data.runs[(data.runs["algorithm"] == "CMA-ES") & (data.runs["function"] == "bbob_f001@5")]
        row = result.summary.loc[("bbob_f001@5", "CMA-ES")]
        print("CMA-ES" in result.algorithms, "NGOpt" in result.algorithms, int(row["runs"]), len(runs),
              row["mean"] == runs["best_f"].mean())
    """)
    lines = out.splitlines()
    assert lines[0] == "no cma distribution"
    assert lines[1] == "cma (not installed) | nevergrad (not installed)"  # what `beetlebench list` shows
    # every algorithm is registered (none missing); bbob-quick: 20 on all 720 runs, DIRECT on 240, DE and
    # scipy-DE on 96, NGOpt and dual-annealing on 48, SHGO on 24 (instance 1, D = 5 only)
    assert lines[2] == f"bbob-quick ['CMA-ES', 'DE', 'IPOP-CMA-ES', 'NGOpt'] 0 {20 * 720 + 240 + 2 * 96 + 2 * 48 + 24}"
    assert lines[3].startswith("baselines ['CMA-ES', 'DE', 'IPOP-CMA-ES'] 0 ")
    assert lines[4] == "True True 15 15 True"


def test_running_a_baseline_without_its_library_is_one_line_before_any_run(bare_site, tmp_path):
    line = f"CMA-ES needs pycma (cma), which is not installed: {HINT}"
    (tmp_path / "mine.toml").write_text(textwrap.dedent("""
        name = "mine"
        seeds = {start = 1, count = 2}
        problems = [{suite = "bbob", dims = [2]}]
        [budget]
        evals_per_dim = 20
        [[algorithms]]
        name = "PSO"
        [[algorithms]]
        name = "CMA-ES"
    """))
    out = bare_python(bare_site, f"""
        import harness
        from harness import minimize
        from harness.run import execute, experiment
        from harness.run.store import Store
        from optimizers.adapters import MissingLibraryError

        exp = experiment.load("mine.toml")
        with Store("mine.sqlite") as store:
            try:
                execute.run(exp, store, workers=1, progress=False)
            except MissingLibraryError as exc:
                print(exc)
        for name in ("IPOP-CMA-ES", "NGOpt"):
            try:
                minimize(name, "f1", seeds=[0], iterations=1, dim=2)
            except MissingLibraryError as exc:
                print(exc)
        print(minimize("L-BFGS-B", "f1", seeds=[0], max_evals=50, dim=2).evals_used.tolist())
    """, cwd=tmp_path)
    assert out.splitlines() == [
        line,  # PSO's 48 runs were planned first, and none was made
        line,  # IPOP-CMA-ES is CMA-ES with restarts
        f"NGOpt needs nevergrad, which is not installed: {HINT}",
        "[50]",  # scipy is a dependency: L-BFGS-B runs
    ]
    with sqlite3.connect(tmp_path / "mine.sqlite") as db:
        assert db.execute("select count(*) from runs").fetchone() == (0,)
    proc = bare(bare_site, "-m", "harness.cli", "run", "mine.toml", "--store", "cli.sqlite", "--no-progress",
                cwd=tmp_path)
    assert proc.returncode == 2 and proc.stderr.strip() == f"beetlebench: error: {line}", proc.stderr
    listing = bare(bare_site, "-m", "harness.cli", "list", "optimizers", cwd=tmp_path).stdout
    assert "cma (not installed)" in listing and "nevergrad (not installed)" in listing


def test_assessing_and_a_leaderboard_with_a_store_need_no_library(bare_site, tmp_path):
    """`assess` on committed data whose algorithms include CMA-ES, IPOP-CMA-ES and DE, and `leaderboard
    --with` its store, in an install without pycma and Nevergrad: only the candidate's runs are made."""
    store, page = tmp_path / "mine.sqlite", tmp_path / "page"
    proc = bare(bare_site, "-m", "harness.cli", "assess", "PSO", "--params", "c1=1.5", "--label", "RS", "--on", "baselines",
                "--seeds", "0..1", "--store", str(store), "--out", str(page), "--workers", "1", "--no-progress")
    assert proc.returncode == 0, proc.stderr
    text = (page / "index.md").read_text()
    assert "| CMA-ES |" in text and "**RS places" in text
    proc = bare(bare_site, "-m", "harness.cli", "leaderboard", "--with", str(store), "--out", str(tmp_path / "board"))
    assert proc.returncode == 0, proc.stderr
    assert "baselines: PSO [c1=1.5]: 30 of the 1,500 runs of the setup (not ranked)" in proc.stdout
