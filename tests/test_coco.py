"""Our COCO export read back by cocopp gives our aRT and runtime ECDFs, bit for bit.

A small BBOB experiment (two algorithms, three functions at D = 2 and 3, instances 1-5, COCO's targets) is
exported (:mod:`harness.report.coco`) from the store and from the canonical data, and read with cocopp's
own reader: per (algorithm, function, dim) its ``detERT`` at cocopp's targets is
``fixed_target.ert`` of our runtimes, and its ``detEvals`` are our runtimes (so every ECDF, which is the
fraction of them within a budget, is ours). Our runtimes are first hits (the evaluation in a request,
not the iteration's end), so the comparison would fail on iteration-end counts: the test checks that
they differ there too.
"""

from __future__ import annotations

import numpy as np
import pytest

from harness.report import archive, canonical, coco, fixed_target, iohprofiler
from harness.run import execute, experiment
from harness.run.store import Store

cocopp = pytest.importorskip("cocopp")

EXPERIMENT = """name = "coco-check"
description = "our COCO export read by cocopp"
seeds = { start = 1, count = 5 }
pop_size = 10
targets = "coco"
problems = [{ name = "bbob_f001", dim = 2 }, { name = "bbob_f008", dim = 3 }, { name = "bbob_f021", dim = 2 }]

[budget]
evals_per_dim = 300

[[algorithms]]
name = "PSO"

[[algorithms]]
name = "RandomSearch"
"""
LADDER = fixed_target.COCO_LADDER


@pytest.fixture(scope="module")
def stored(tmp_path_factory):
    root = tmp_path_factory.mktemp("coco-check")
    (root / "coco-check.toml").write_text(EXPERIMENT)
    exp = experiment.load(str(root / "coco-check.toml"))
    with Store(root / "runs.sqlite") as store:
        execute.run(exp, store, workers=1, progress=False)
        dataset = canonical.from_store(exp, store)
    return root, exp, dataset


def read_back(runs, dataset, folder):
    """cocopp's DataSetList of our export of ``runs``, by (algorithm, function label)."""
    written = coco.write(runs, dataset.meta, folder)
    sets = cocopp.pproc.DataSetList([str(p) for p in written])
    return {(ds.algId, f"bbob_f{ds.funcId:03d}@{ds.dim}"): ds for ds in sets}


@pytest.mark.parametrize("source", ["store", "canonical"])
def test_cocopp_reads_our_art_and_runtimes_from_our_export(stored, source):
    root, exp, dataset = stored
    runs = iohprofiler.runs_of(exp, dataset, root / "runs.sqlite" if source == "store" else None)
    sets = read_back(runs, dataset, root / f"export-{source}")
    ok = dataset.ok()
    assert len(sets) == 6
    grid = list(archive.grid(LADDER))  # cocopp's own values of our targets (test_archive.py: why)
    finite = 0
    for (alg, function), ds in sets.items():
        of = ok[(ok["algorithm"] == alg) & (ok["function"] == function)].sort_values("seed")
        assert ds.instancenumbers == of["seed"].tolist()
        runtime = dataset.runtimes.loc[of.index].to_numpy()
        used = of["evals_used"].to_numpy()
        ours, theirs = fixed_target.ert(runtime, used), np.array(ds.detERT(grid), dtype=float)
        assert np.array_equal(ours, theirs), (alg, function, ours, theirs)
        evals = np.nan_to_num(np.array(ds.detEvals(grid), dtype=float), nan=np.inf)  # (K, R)
        assert np.array_equal(evals, runtime.T), (alg, function)
        finite += int(np.isfinite(ours).sum())
    assert 0.2 < finite / (len(sets) * len(LADDER)) < 1  # reached and unreached targets compared


def test_the_runtimes_are_first_hits_not_the_iterations_ends(stored):
    root, exp, dataset = stored
    with Store(root / "runs.sqlite") as store:
        runs = canonical.collect(exp, store, traces=True)
    ok = runs[runs["status"] == "ok"]
    for_trace = np.stack([fixed_target.runtimes(t[None], e[None], LADDER)[0] for t, e in zip(ok["trace"], ok["trace_evals"])])
    first = np.stack([fixed_target.runtimes(t[None], e[None], LADDER, h[None], fixed_target.RECORDED)[0]
                      for t, e, h in zip(ok["trace"], ok["trace_evals"], ok["first_hits"])])
    assert np.array_equal(np.isfinite(first), np.isfinite(for_trace))
    reached = np.isfinite(first)
    assert np.all(first[reached] <= for_trace[reached]) and np.any(first[reached] < for_trace[reached])
    assert np.all(for_trace[reached] - first[reached] < exp.pop_size)  # within one population of PSO
