"""The IOHprofiler export as iohinspector reads it, and the COCO export as cocopp reads it: the same runs,
evaluations and best values as the store; the COCO triggers as cocoex's logger writes them."""

import json
import re
import warnings

import numpy as np
import pytest

from harness.report import canonical, coco, fixed_target, iohprofiler
from harness.run import execute, experiment
from harness.run.store import Store
from problems.bbob import instance_data

iohinspector = pytest.importorskip("iohinspector")
cocoex = pytest.importorskip("cocoex")

BBOB = '{name = "bbob_f001", dim = 5}, "bbob_f010_i03_d05"'

EXPERIMENT = """name = "exports"
description = "test exports"
seeds = {{ start = 1, count = 4 }}  # COCO's instances, which a BBOB family's seeds are, start at 1
pop_size = 8
problems = [{problems}]

[budget]
iterations = 25

[[algorithms]]
name = "DBO"

[[algorithms]]
name = "PSO"
"""


def _experiment(path, problems):
    path.write_text(EXPERIMENT.format(problems=problems))
    return experiment.load(str(path))


@pytest.fixture(scope="module")
def stored(tmp_path_factory):
    """Two algorithms, four seeds, on f1, f5 in 5-D, BBOB's f1 (the family) and f10 (instance 3)."""
    root = tmp_path_factory.mktemp("exports")
    exp = _experiment(root / "exports.toml", '"f1", {name = "f5", dim = 5}, ' + BBOB)
    store = root / "runs.sqlite"
    with Store(store) as s:
        execute.run(exp, s, workers=1, progress=False)
        dataset = canonical.from_store(exp, s)
    return root, exp, store, dataset


@pytest.fixture(scope="module")
def bbob_stored(tmp_path_factory):
    """The BBOB problems alone: what the COCO export takes."""
    root = tmp_path_factory.mktemp("coco")
    exp = _experiment(root / "bbob.toml", BBOB)
    store = root / "runs.sqlite"
    with Store(store) as s:
        execute.run(exp, s, workers=1, progress=False)
        dataset = canonical.from_store(exp, s)
    return root, exp, store, dataset


def _ours(runs, meta):
    """Per run ``(algorithm, function id, dim, instance) -> (evaluations used, exported best value,
    per-iteration evaluations, exported best-so-far)``, in the store's order."""
    problems = iohprofiler.exported(meta)
    out = {}
    for run in runs[runs["status"] == "ok"].itertuples():
        p = problems[run.function]
        key = (run.algorithm, p.fid, p.dim, p.instance_of(run.seed))
        out.setdefault(key, []).append((int(run.evals_used), float(p.values(run.best_f)),
                                        np.asarray(run.trace_evals), p.values(run.trace)))
    return out


def _load(folder):
    """iohinspector's DataManager over ``folder``; any of its warnings (a file it failed to parse) fails."""
    manager = iohinspector.DataManager()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        manager.add_folder(str(folder))
    return manager


def test_iohinspector_reads_every_run_with_our_evaluations_and_best_values(stored):
    root, exp, store, dataset = stored
    runs = iohprofiler.runs_of(exp, dataset, store)
    written = iohprofiler.write(runs, dataset.meta, root / "ioh")
    assert sorted({p.name for p in written}) == ["IOHprofiler_f10_Ellipsoid.json", "IOHprofiler_f1_Sphere.json",
                                                 "IOHprofiler_f1_f1.json", "IOHprofiler_f2_f5_5.json"]
    manager = _load(root / "ioh")
    overview = manager.overview.sort("data_id")
    ours = _ours(runs, dataset.meta)
    assert len(overview) == len(runs) == sum(map(len, ours.values()))
    loaded = {}
    for row in overview.iter_rows(named=True):
        key = (row["algorithm_name"], row["function_id"], row["dimension"], row["instance"])
        loaded.setdefault(key, []).append((row["evals"], row["best_y"], row["data_id"]))
    assert loaded.keys() == ours.keys()
    curves = manager.load(monotonic=False)
    for key, mine in ours.items():
        assert [(e, y) for e, y, _ in loaded[key]] == [(e, y) for e, y, _, _ in mine]
        for (_, _, data_id), (used, best, evals, trace) in zip(loaded[key], mine):
            curve = curves.filter(curves["data_id"] == data_id)
            x, y = curve["evaluations"].to_numpy(), curve["raw_y"].to_numpy()
            assert x[0] == 1 and y[0] == np.inf  # nothing is recorded before the first iteration
            assert x[-1] == used and y[-1] == best
            # a row for the first iteration and each improving one, then the last evaluation if later
            kept = np.concatenate([[0], np.flatnonzero(trace[1:] < trace[:-1]) + 1])
            assert np.array_equal(x[1:len(kept) + 1], evals[kept]) and np.array_equal(y[1:len(kept) + 1], trace[kept])
            assert len(x) == len(kept) + 1 + (evals[kept[-1]] != used)
    instances = {}
    for row in overview.iter_rows(named=True):
        instances.setdefault((row["suite"], row["function_id"]), set()).add(row["instance"])
    assert instances == {("beetlebench", 1): {1}, ("beetlebench", 2): {1}, ("BBOB", 1): {1, 2, 3, 4}, ("BBOB", 10): {3}}
    # BBOB values are f - f_opt: a fixed instance's stored f less its optimum
    fixed = runs[runs["function"] == "bbob_f010_i03_d05"].sort_values(["algorithm", "seed"])
    loaded_fixed = overview.filter(overview["function_id"] == 10).sort(["algorithm_name", "run_id"])["best_y"]
    assert np.allclose(loaded_fixed, fixed["best_f"] - instance_data(10, 3, 5).optimum, rtol=1e-12, atol=0)


def test_the_index_is_the_one_ioh_writes(stored):
    root, exp, store, dataset = stored
    folder = root / "ioh-index"
    iohprofiler.write(iohprofiler.runs_of(exp, dataset, store), dataset.meta, folder)
    index = json.loads((folder / "DBO" / "IOHprofiler_f1_f1.json").read_text())
    assert list(index) == ["version", "suite", "function_id", "function_name", "maximization", "algorithm",
                           "experiment_attributes", "run_attributes", "attributes", "scenarios"]
    assert index["attributes"] == ["evaluations", "raw_y"] and index["maximization"] is False
    assert index["algorithm"] == {"name": "DBO", "info": "DBO version 1"}
    (scenario,) = index["scenarios"]
    assert scenario["dimension"] == 30 and scenario["path"] == "data_f1_f1/IOHprofiler_f1_DIM30.dat"
    assert [r["seed"] for r in scenario["runs"]] == [1, 2, 3, 4] and {r["instance"] for r in scenario["runs"]} == {1}
    assert all(len(r["best"]["x"]) == 30 for r in scenario["runs"])
    blocks = (folder / "DBO" / scenario["path"]).read_text().split("evaluations raw_y\n")
    assert blocks[0] == "" and len(blocks) == 5 and all(b.startswith("1 inf\n") for b in blocks[1:])


def test_without_a_store_the_canonical_grid_is_exported(stored):
    root, _, _, dataset = stored
    runs = iohprofiler.runs_of(None, dataset)
    iohprofiler.write(runs, dataset.meta, root / "ioh-grid")
    overview = _load(root / "ioh-grid").overview
    assert len(overview) == len(dataset.ok())
    assert sorted(overview["evals"]) == sorted(dataset.ok()["evals_used"].astype(int))


def test_improvements_open_at_the_first_evaluation():
    rows = iohprofiler.improvements(np.array([8, 16, 24]), np.array([3.0, 3.0, 1.0]), 24)
    assert iohprofiler.opened(rows, np.inf) == [(1, np.inf), (8, 3.0), (24, 1.0)]
    assert iohprofiler.opened([(1, 2.0), (5, 1.0)], np.inf) == [(1, 2.0), (5, 1.0)]


def test_bbob_names_give_the_function_and_instance():
    meta = {"problems": [{"label": "f1", "name": "f1", "dim": 30, "optimum": 0.0},
                         {"label": "bbob_f010-5", "name": "bbob_f010", "dim": 5, "optimum": 0.0},
                         {"label": "bbob_f010_i03_d05", "name": "bbob_f010_i03_d05", "dim": 5, "optimum": 57.2}]}
    plain, family, fixed = iohprofiler.exported(meta).values()
    assert (plain.fid, plain.suite, plain.instance_of(7), float(plain.values(3.5))) == (1, "beetlebench", 1, 3.5)
    assert (family.fid, family.suite, family.instance_of(7), float(family.values(3.5))) == (10, "BBOB", 7, 3.5)
    assert family.name == fixed.name == "Ellipsoid" and plain.name == "f1"
    assert (fixed.fid, fixed.instance_of(7), float(fixed.values(57.7))) == (10, 3, pytest.approx(0.5))
    assert float(fixed.values(57.2 - 1e-13)) == 0.0  # never below the optimum, as COCO's logger


# -- COCO ---------------------------------------------------------------------------------------------


def test_a_problem_other_than_bbob_is_refused(stored, tmp_path):
    _, exp, store, dataset = stored
    with pytest.raises(ValueError, match=r"BBOB problems only.*f1, f5@5 are not"):
        coco.write(iohprofiler.runs_of(exp, dataset, store), dataset.meta, tmp_path)
    assert not any(tmp_path.iterdir())


def _cocoex_log(tmp_path, monkeypatch, dim, n):
    """Points ever closer to the optimum of cocoex's bbob f1 (a sphere), a third of them farther off, its
    bbob logger attached: the f of every evaluation, f_opt, and the ``(evaluations, Δf)`` of the logger's
    .dat and .tdat rows."""
    monkeypatch.chdir(tmp_path)
    suite = cocoex.Suite("bbob", "instances: 1", f"function_indices: 1 dimensions: {dim}")
    observer = cocoex.Observer("bbob", "result_folder: ref algorithm_name: ref")
    problem = suite.get_problem(0, observer)  # the suite and observer outlive the problem (cocoex needs it)
    f = [problem(np.zeros(dim))] + [problem(e) for e in np.eye(dim)]
    xopt = (1 - (np.array(f[1:]) - f[0])) / 2  # f = |x - x*|^2 + f*
    rng = np.random.default_rng(5)
    for i in range(n - 1 - dim):
        u = rng.standard_normal(dim)
        f.append(problem(xopt + 10 ** (1 - 0.01 * i) * (4 if rng.uniform() < 0.3 else 1) * u / np.linalg.norm(u)))
    problem.free()
    text = {ext: next((tmp_path / "exdata").glob(f"*/data_f1/*{ext}")).read_text() for ext in (".dat", ".tdat")}
    fopt = float(re.search(r"Fopt \(([^)]+)\)", text[".dat"])[1])
    rows = {ext: [(int(line.split()[0]), float(line.split()[2])) for line in t.splitlines() if line[0] != "%"]
            for ext, t in text.items()}
    return np.array(f), fopt, rows


def test_the_rows_are_the_ones_cocoex_logger_writes(tmp_path, monkeypatch):
    """One evaluation per iteration: the rows kept are exactly the logger's, target- and budget-triggered."""
    dim, n = 3, 700
    f, fopt, logged = _cocoex_log(tmp_path, monkeypatch, dim, n)
    evals, best = np.arange(1, n + 1), np.minimum.accumulate(np.maximum(f - fopt, 0.0))
    ours = {".dat": coco.target_rows(iohprofiler.improvements(evals, best, n)),
            ".tdat": coco.budget_rows(evals, best, n, dim)}
    for ext, rows in ours.items():
        assert [e for e, _ in rows] == [e for e, _ in logged[ext]], ext
        assert np.allclose([v for _, v in rows], [v for _, v in logged[ext]], rtol=1e-9, atol=0), ext
    assert len(logged[".dat"]) > 100 and logged[".dat"][-2][1] < 1e-8  # many targets, down past the precision


def _first_hits(runs, meta, targets):
    """Per run, as :func:`_ours` orders them, the evaluations at which it first reached each target (Δ of
    ``targets``, among those it recorded; nan: never)."""
    problems = iohprofiler.exported(meta)
    column = [int(np.flatnonzero(fixed_target.RECORDED == t)[0]) for t in targets]
    out = {}
    for run in runs[runs["status"] == "ok"].itertuples():
        p = problems[run.function]
        hits = np.asarray(run.first_hits)[column].astype(float)
        out.setdefault((run.algorithm, p.fid, p.dim), []).append(np.where(hits > 0, hits, np.nan))
    return out


def check_cocopp_reads(runs, meta, folder):
    """Export into ``folder``, read with cocopp's DataSetList and compare with ``runs``: instances,
    evaluations used, final Δf, the evaluations each target was first reached at (the runs' first hits,
    in the .dat) and the Δf at each budget (.tdat). Returns the DataSetList."""
    import cocopp  # tries the online data archive on import; without network it warns and goes on

    written = coco.write(runs, meta, folder)
    # the .info files themselves, not their folder: with a folder, cocopp looks its name up in the archive
    sets = cocopp.pproc.DataSetList([str(p) for p in written])
    ours = _ours(runs, meta)
    by_set = {}
    for (alg, fid, dim, instance), of_instance in ours.items():
        by_set.setdefault((alg, fid, dim), []).extend((instance, *run) for run in of_instance)
    assert sorted((ds.algId, ds.funcId, ds.dim) for ds in sets) == sorted(by_set)
    targets = 10.0 ** np.arange(2, -9, -1)
    hits = _first_hits(runs, meta, targets)
    for ds in sets:
        mine = by_set[ds.algId, ds.funcId, ds.dim]
        assert ds.instancenumbers == [m[0] for m in mine]
        assert ds.readmaxevals == [m[1] for m in mine]
        assert np.array_equal(ds.finalfunvals, [m[2] for m in mine])
        expected = np.array(hits[ds.algId, ds.funcId, ds.dim]).T
        assert np.array_equal(ds.detEvals(targets), expected, equal_nan=True)
        rows = [np.array(coco.budget_rows(m[3], m[4], m[1], ds.dim)) for m in mine]  # as cocoex's (above)
        for budget, *values in ds.funvals:  # before the first iteration's record: the opening row
            known = [r[r[:, 0] <= budget, 1] for r in rows]
            assert values == [k[-1] if len(k) else coco.OPENING for k in known]
    return sets


def test_cocopp_reads_the_runs_evaluations_and_delta_f(bbob_stored):
    root, exp, store, dataset = bbob_stored
    sets = check_cocopp_reads(iohprofiler.runs_of(exp, dataset, store), dataset.meta, root / "coco")
    assert len(sets) == 4  # two algorithms x two functions, all in 5-D


@pytest.mark.slow
def test_cocopp_main_processes_the_export(bbob_stored):
    """The whole post-processing (figures, tables, HTML) of one algorithm, offline: about 15 s."""
    import cocopp

    root, exp, store, dataset = bbob_stored
    runs = iohprofiler.runs_of(exp, dataset, store)
    coco.write(runs[runs["algorithm"] == "DBO"], dataset.meta, root / "coco-main")
    cocopp.main(["-o", str(root / "pp"), str(root / "coco-main" / "DBO")])
    (page,) = (root / "pp").glob("DBO_*/index1.html")  # the folder is named by the algorithm and the time
    assert page.parent.name in (root / "pp" / "index.html").read_text()
    assert {"ppfigdim_f001.svg", "ppfigdim_f010.svg", "pptable.html"} <= {p.name for p in page.parent.iterdir()}
