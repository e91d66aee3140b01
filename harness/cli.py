"""The ``beetlebench`` command line: the one place that wires the wings into commands.

Every command parses its arguments, calls the wing that does the work and prints what it did; none
holds logic of its own. ``run`` and ``report`` take any kind of experiment (benchmark or trajectory)
and dispatch on its kind; ``trajectory`` and ``trajectory-report`` are their aliases for closed loops,
which also take a single scenario (``posture1``..``posture4``).

Bad input (an unknown name, a malformed experiment, a store that is not one) gets one line on stderr
naming the problem, and exit code 2.
"""

from __future__ import annotations

import argparse
import os
import shlex
import sqlite3
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import pandas as pd

import optimizers
import problems
from harness import bench, report
from harness.report import archive, assess, canonical, claims, coco, export, guests, iohprofiler, leaderboard, render
from harness.run import execute, executors, numerics, progress
from harness.run import experiment as experiments
from harness.run.numerics import NumericsError
from harness.run.store import DEFAULT_PATH, Store, StoreError
from harness.trajectory import canonical as trajectory_canonical
from harness.trajectory import execute as trajectory_execute
from harness.trajectory import experiment as trajectory_experiments
from harness.trajectory import report as trajectory_report
from harness.trajectory.loop import WARM_STARTS
from harness.trajectory.store import TrajectoryStore
from problems import trajectory as scenarios

USER_ERRORS = (ValueError, LookupError, TypeError, StoreError, sqlite3.DatabaseError, optimizers.PluginError,
               ImportError, ConnectionError, NumericsError)

DESCRIPTION = """\
beetlebench: benchmark swarm metaheuristics against each other and against exact solvers, with many
seeds, a durable results store, significance tests and reports beside the published numbers.

Start with `beetlebench reproduce` (the AEDBO paper's experiments), `beetlebench list`, or
`beetlebench run smoke`. `beetlebench COMMAND --help` shows a command's options."""

PAPER_EXPERIMENTS = ("paper-table2", "paper-table3", "paper-trajectory")
BATCH_SIZE = {"benchmark": 100, "trajectory": 20}  # seeds per task; a trajectory batch runs in lockstep

# Options that belong to one kind of experiment (dest -> flag); given for the other kind, they are an error.
TRAJECTORY_ONLY = {"controllers": "--controllers", "duration": "--duration", "iterations": "--iterations",
                   "pop_size": "--pop-size", "horizon": "--horizon", "start": "--start",
                   "no_reference": "--no-reference", "reference_every": "--reference-every",
                   "warm_start": "--warm-start"}
BENCHMARK_REPORT_ONLY = {"reference": "--reference", "against": "--against", "iohprofiler": "--iohprofiler", "coco": "--coco",
                         "archive": "--archive"}


def main(argv=None) -> int:
    return _call(_parser().parse_args(argv))


def _call(args) -> int:
    """``args.command(args)``, with bad input as one line and exit code 2, and Ctrl-C as exit code 130."""
    try:
        return args.command(args)
    except USER_ERRORS as exc:
        if args.debug:
            raise
        message = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        print(f"beetlebench: error: {message}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("beetlebench: interrupted; committed runs are kept, `run` again resumes", file=sys.stderr)
        return 130


# -- the parser -----------------------------------------------------------------------------------------


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="beetlebench", description=DESCRIPTION,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--debug", action="store_true", help="show tracebacks instead of one-line errors")
    sub = parser.add_subparsers(required=True, metavar="COMMAND")

    p = sub.add_parser("list", help="list optimizers, problems and experiments")
    p.add_argument("what", nargs="?", choices=["optimizers", "problems", "experiments"], help="only this section")
    p.set_defaults(command=cmd_list)

    p = sub.add_parser("run", help="run an experiment of either kind (built-in name or FILE.toml); resumes where "
                                   "it stopped")
    p.add_argument("experiment")
    _run_options(p)
    _distributed_options(p)
    _trajectory_options(p, group=True)
    p.set_defaults(command=cmd_run)

    p = sub.add_parser("report", help="the report of an experiment of either kind: from the store or, for a "
                                      "benchmark without one, from its canonical data in results/NAME")
    p.add_argument("experiment")
    p.add_argument("--seeds", help="override the seeds, as for run")
    p.add_argument("--out", type=Path, help="folder to write the report into (default reports/NAME)")
    _store_option(p)
    _data_options(p)
    _benchmark_report_options(p)
    _trajectory_options(p, group=True)
    p.set_defaults(command=cmd_report)

    p = sub.add_parser("trajectory", help="closed-loop UAV runs on a scenario or a trajectory experiment "
                                          "(as `run`); resumable")
    p.add_argument("experiment", metavar="SCENARIO",
                   help=f"{', '.join(scenarios.available())}, or a trajectory experiment (name or FILE.toml)")
    _run_options(p)
    _distributed_options(p)
    _trajectory_options(p)
    p.set_defaults(command=cmd_trajectory)

    p = sub.add_parser("trajectory-report", help="the report of a scenario run before, or of a trajectory "
                                                 "experiment (as `report`)")
    p.add_argument("experiment", metavar="SCENARIO",
                   help="a trajectory experiment (name or FILE.toml), or a scenario run before (with the options it "
                        "was run with)")
    p.add_argument("--seeds", help="the metaheuristics' seeds, as for run")
    p.add_argument("--out", type=Path, help="folder for index.md and the figures (default reports/NAME)")
    _store_option(p)
    _data_options(p)
    _trajectory_options(p)
    p.set_defaults(command=cmd_trajectory_report)

    p = sub.add_parser("reproduce", help="the paper's experiments (Tables 2 and 3, Figs 10-13) and their reports, "
                       "resumable")
    p.add_argument("--workers", type=int, help="worker processes (default: all cores)")
    p.add_argument("--batch-size", type=int, help="seeds per task (default 100; 20 for closed loops)")
    _store_option(p)
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(command=cmd_reproduce)

    p = sub.add_parser("assess", help="is my algorithm good? its runs on committed experiments' exact setups, placed "
                                      "among every committed algorithm, with a centre-bias verdict (only its runs "
                                      "are made)")
    p.add_argument("algorithm", help="a registered optimizer (a plugin's entry-point name, or a built-in)")
    p.add_argument("--params", help="its parameters, K=V,K=V (values as TOML: F=0.8,axis=\"diagonal\")")
    p.add_argument("--label", help="its column in the report (default: its name; must differ from every committed "
                                   "label)")
    p.add_argument("--on", default=",".join(assess.DEFAULT_ON),
                   help="committed experiments, or experiment files with a committed setup, comma-separated "
                        f"(default {','.join(assess.DEFAULT_ON)})")
    p.add_argument("--out", type=Path, help="folder of the page (default assessments/LABEL; nothing is written into "
                                            "results/ or reports/)")
    p.add_argument("--results", type=Path, default=canonical.DEFAULT_ROOT,
                   help=f"folder of the committed canonical data (default {canonical.DEFAULT_ROOT})")
    p.add_argument("--archive", action="append", metavar="PATH|NAME",
                   help="a published data set of COCO's data archive shown beside each BBOB experiment (repeatable)")
    _run_options(p)
    _distributed_options(p)
    p.set_defaults(command=cmd_assess)

    p = sub.add_parser("leaderboard", help="reports/index.md and index.html: the leaderboard of every committed "
                                           "experiment, from its canonical data (nothing is run)")
    p.add_argument("--results", type=Path, default=canonical.DEFAULT_ROOT,
                   help=f"folder of the canonical data (default {canonical.DEFAULT_ROOT})")
    p.add_argument("--out", type=Path, help="folder of index.md and index.html (default reports; with --with, "
                                            "assessments/leaderboard: nothing is written into results/ or reports/)")
    p.add_argument("--archive", action="append", metavar="PATH|NAME",
                   help="a published data set of COCO's data archive beside the BBOB boards (repeatable; written to "
                        "assessments/leaderboard unless --out)")
    p.add_argument("--with", dest="with_store", type=Path, metavar="STORE",
                   help="also place the store's algorithms that ran a committed experiment's whole setup (e.g. by "
                        "`assess`) on its board")
    p.set_defaults(command=cmd_leaderboard)

    p = sub.add_parser("claims", help="reports/claims/index.md: what the committed evidence says about each claim "
                                      "of the AEDBO paper's results section (nothing is run)")
    p.add_argument("--results", type=Path, default=canonical.DEFAULT_ROOT,
                   help=f"folder of the canonical data (default {canonical.DEFAULT_ROOT})")
    p.add_argument("--out", type=Path, default=Path("reports") / "claims",
                   help="folder of index.md and index.html (default reports/claims)")
    p.set_defaults(command=cmd_claims)

    p = sub.add_parser("merge", help="combine stores (e.g. from --shard runs) into --store")
    p.add_argument("sources", nargs="+", type=Path, metavar="STORE")
    _store_option(p)
    p.set_defaults(command=cmd_merge)

    p = sub.add_parser("export", help="write the stored runs as a tidy table")
    p.add_argument("experiment", nargs="?", help="only this experiment's runs (default: everything stored)")
    p.add_argument("--format", choices=export.FORMATS, default="parquet")
    p.add_argument("--out", type=Path, help="output file (default results/EXPERIMENT.FORMAT)")
    p.add_argument("--traces", action="store_true", help="also write the convergence traces (long format)")
    _store_option(p)
    p.set_defaults(command=cmd_export)

    p = sub.add_parser("numerics", help="the numerics profile this process computes under (part of every run key)")
    p.add_argument("--env", action="store_true",
                   help="print the profile's environment as shell exports, for workers started by hand")
    p.set_defaults(command=cmd_numerics)

    p = sub.add_parser("bench", help="speed: against mealpy, scaling with seeds/population/dimension, overhead "
                       "beyond the objective; --report writes reports/performance")
    p.add_argument("--report", action="store_true", help="write index.md, bench.json and the scaling plot into --out")
    p.add_argument("--out", type=Path, default=bench.settings.DEFAULT_OUT,
                   help=f"folder of the report (default {bench.settings.DEFAULT_OUT})")
    p.add_argument("--quick", action="store_true", help="a small subset with tiny budgets (a smoke test)")
    p.add_argument("--only", metavar="PARTS", help=f"comma-separated parts: {', '.join(bench.PARTS)} (default all)")
    p.add_argument("--repeats", type=int, help="repeats per measurement (default 3; 1 with --quick)")
    p.add_argument("--paper", action="store_true",
                   help="also time `run paper-table2` and `run paper-table3` on a fresh store (minutes)")
    p.set_defaults(command=cmd_bench)
    return parser


def _store_option(p) -> None:
    p.add_argument("--store", type=Path, default=DEFAULT_PATH, help=f"SQLite results store (default {DEFAULT_PATH})")


def _run_options(p) -> None:
    p.add_argument("--seeds", help="override the seeds: 0..99, 3,5,8 or 17")
    p.add_argument("--workers", type=int, help="worker processes (default: all cores)")
    p.add_argument("--batch-size", type=int, help="seeds per task (default 100; 20 for closed loops, in lockstep)")
    _store_option(p)
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def _distributed_options(p) -> None:
    g = p.add_argument_group("beyond one machine (docs/distributed.md)")
    g.add_argument("--scheduler", metavar="ADDRESS", help="run on a Dask cluster, e.g. tcp://10.0.0.5:8786")
    g.add_argument("--dask-local", type=int, metavar="N", help="run on a Dask LocalCluster of N workers")
    g.add_argument("--shard", metavar="I/N", help="only the I-th of N disjoint slices of the seeds (1-based)")


def _data_options(p) -> None:
    p.add_argument("--data", choices=canonical.SOURCES, default="auto",
                   help="read the runs from the store, or from the canonical data (default auto: the store when it "
                        "has runs of the experiment, else the canonical data)")
    p.add_argument("--results", type=Path, default=canonical.DEFAULT_ROOT,
                   help=f"folder of the canonical data (default {canonical.DEFAULT_ROOT})")
    p.add_argument("--canonical", action="store_true",
                   help="also write the canonical data (RESULTS/NAME) from the store, to commit beside the report")


def _benchmark_report_options(p) -> None:
    g = p.add_argument_group("benchmark experiments only")
    g.add_argument("--reference",
                   help=f"the algorithm the others are tested against (default {report.DEFAULT_REFERENCE})")
    g.add_argument("--against", metavar="EXPERIMENT",
                   help="compare with another experiment's results, function by function (e.g. paper-table2)")
    g.add_argument("--iohprofiler", type=Path, metavar="DIR",
                   help="also export the runs in IOHprofiler's format into DIR, for IOHanalyzer and iohinspector")
    g.add_argument("--coco", type=Path, metavar="DIR",
                   help="also export the runs in COCO's data format into DIR, for cocopp (BBOB problems only)")
    g.add_argument("--archive", action="append", metavar="PATH|NAME",
                   help="a published data set of COCO's data archive (a .tgz or folder, or a name cocopp fetches, e.g. "
                        "2009/DIRECT_posik) beside the runs of a BBOB experiment, cut at its budget; repeatable")


def _trajectory_options(p, group: bool = False) -> None:
    """What selects closed-loop runs: the same for running them and for reporting them."""
    g = p.add_argument_group("trajectory experiments only") if group else p
    default = ",".join(trajectory_experiments.DEFAULT_CONTROLLERS)
    g.add_argument("--controllers", help=f"comma-separated registered optimizers (scenario default: {default})")
    g.add_argument("--duration", type=float, help="seconds of closed loop (default 300)")
    g.add_argument("--iterations", type=int, help="metaheuristic iterations per step (default 50)")
    g.add_argument("--pop-size", type=int, help="metaheuristic population (default 30)")
    g.add_argument("--horizon", type=int, help="Np, predicted steps (default 10)")
    g.add_argument("--start", help="another UAV start for a scenario: --start=X,Y in metres")
    g.add_argument("--no-reference", action="store_true", help="do not solve the visited states with IPOPT")
    g.add_argument("--reference-every", type=int, metavar="K",
                   help="IPOPT solves the visited states of every K-th step only, for the optimality gap (default: "
                        "the experiment's, 1 for a scenario)")
    g.add_argument("--warm-start", choices=WARM_STARTS,
                   help="the previous plan, shifted: evaluated first (default) or injected into the metaheuristics' "
                        "initial population")


# -- argument helpers -----------------------------------------------------------------------------------


def _given(args, options: dict) -> list[str]:
    return [flag for dest, flag in options.items() if getattr(args, dest, None) not in (None, False)]


def _only_for(args, kind: str, options: dict, other: str) -> None:
    """An error if options of the ``other`` kind of experiment were given for one of ``kind``."""
    given = _given(args, options)
    if given:
        raise ValueError(f"{', '.join(given)} applies to {other} experiments, and {args.experiment!r} is a {kind} "
                         "experiment")


def _seeds(args) -> tuple[int, ...] | None:
    return experiments.parse_seeds(args.seeds) if getattr(args, "seeds", None) else None


def _positive(args, *names) -> None:
    for name in names:
        value = getattr(args, name, None)
        if value is not None and value < 1:
            raise ValueError(f"--{name.replace('_', '-')} must be at least 1, got {value}")


def _kind(args) -> str:
    """The kind of ``args.experiment``: a scenario name counts as a trajectory experiment."""
    if args.experiment in scenarios.available():
        return "trajectory"
    return experiments.kind(args.experiment)


def _experiment(args) -> experiments.Experiment:
    exp = experiments.load(args.experiment)
    seeds = _seeds(args)
    return exp.with_seeds(seeds) if seeds else exp


def _trajectory_experiment(args) -> trajectory_experiments.TrajectoryExperiment:
    start = None
    if args.start is not None:
        try:
            start = tuple(float(v) for v in args.start.split(","))
            if len(start) != 2:
                raise ValueError
        except ValueError:
            raise experiments.ExperimentError(f"--start takes X,Y in metres, got {args.start!r}") from None
    controllers = args.controllers.split(",") if args.controllers else None
    return trajectory_experiments.select(args.experiment, controllers=controllers, seeds=_seeds(args), start=start,
                                         no_reference=args.no_reference, duration=args.duration,
                                         iterations=args.iterations, pop_size=args.pop_size, horizon=args.horizon,
                                         warm_start=args.warm_start, reference_every=args.reference_every)


def _open_store(path: Path, *, must_exist: bool = False) -> Store:
    if must_exist and not path.exists():
        raise StoreError(f"no store at {path}; run an experiment first or pass --store")
    return Store(path)


def _print_summary(summary) -> int:
    print(summary.line())
    for line in summary.not_run:
        print(f"  not planned: {line}")
    for line in summary.errors[:10]:
        print(f"  failed: {line}")
    return 1 if summary.failed else 0


# -- the commands ---------------------------------------------------------------------------------------


def cmd_list(args) -> int:
    sections = [args.what] if args.what else ["optimizers", "problems", "experiments"]
    if "optimizers" in sections:
        print("optimizers:")
        for name in optimizers.available():
            entry = optimizers.entry(name)
            preset = ", ".join(f"{k}={v}" for k, v in entry.preset.items())
            library = f", {entry.cls.library}" if getattr(entry.cls, "library", "") else ""
            print(f"  {name:<12} {entry.cls.__name__}({preset})  [{entry.cls.kind}, {entry.origin}{library}]")
        for name, why in optimizers.broken_plugins().items():
            print(f"  {name:<12} BROKEN PLUGIN: {why}")
        for name, sources in optimizers.clashes().items():
            runs = ("runs the built-in" if sources[0].startswith("builtin")
                    else "runs none of them: register all but one under another name")
            print(f"  {name:<12} CLASH: {' vs '.join(sources)}; {runs}")
    if "problems" in sections:
        print("problems:")
        in_suite = {name: suite for suite, members in problems.suites().items() for name in members}
        for info in problems.describe():
            if info.name not in in_suite:
                dim = f"{info.default_dim}" + ("" if info.fixed_dim else " (any)")
                print(f"  {info.name:<12} {info.title:<28} dim {dim:<9} {info.domain:<22} f* = {info.optimum}")
        for suite, members in problems.suites().items():
            first = problems.get(members[0])
            print(f"  suite {suite}: {problems.registry.summary(list(members))} ({len(members)} problems, "
                  f"default dim {first.dim}; in an experiment: {{suite = \"{suite}\", dims = [...]}})")
        for pattern in problems.registry.patterns():
            print(f"  {pattern.example:<12} {pattern.title}")
        for name, why in problems.broken_plugins().items():
            print(f"  {name:<12} BROKEN PLUGIN: {why}")
        print(f"  scenarios of the trajectory problem: {', '.join(scenarios.available())} "
              "(beetlebench trajectory SCENARIO)")
    if "experiments" in sections:
        print("experiments (beetlebench run NAME):")
        for name in experiments.builtin_names():
            print(f"  {name:<18} {experiments.load(name).description}")
        for name in trajectory_experiments.builtin_names():
            print(f"  {name:<18} [trajectory] {trajectory_experiments.load(name).description}")
    return 0


def cmd_run(args) -> int:
    kind = _kind(args)
    if kind == "trajectory":
        return cmd_trajectory(args)
    _only_for(args, kind, TRAJECTORY_ONLY, "trajectory")
    exp = _experiment(args)
    if not exp.algorithms:
        names = ", ".join(a.name for a in exp.missing)
        raise LookupError(f"experiment {exp.name!r} has no registered algorithm to run: {names} not registered "
                          f"(available: {', '.join(optimizers.available())})")
    _positive(args, "workers", "batch_size")
    if args.shard:
        i, n = _shard(args)
        exp = exp.with_seeds(experiments.shard(exp.seeds, i, n))
    executor = _executor(args, sum(len(exp.problems_for(a)) * len(exp.seeds_for(a)) for a in exp.algorithms))
    with _open_store(args.store) as store:
        if exp.missing:
            names = ", ".join(a.name for a in exp.missing)
            print(f"beetlebench: missing (not registered, reported as missing): {names}; "
                  f"available: {', '.join(optimizers.available())}", file=sys.stderr)
        summary = execute.run(exp, store, executor=executor, batch_size=args.batch_size or BATCH_SIZE["benchmark"],
                              progress=_progress(args))
    return _print_summary(summary)


def cmd_trajectory(args) -> int:
    exp = _trajectory_experiment(args)
    if not exp.controllers:
        raise LookupError(f"experiment {exp.name!r} has no registered controller to run "
                          f"(available: {', '.join(optimizers.available())})")
    _positive(args, "workers", "batch_size")
    if args.shard:
        exp = exp.shard(*_shard(args))
    executor = _executor(args, len(trajectory_experiments.all_runs(exp)))
    with _open_store(args.store) as store:
        runs = TrajectoryStore(store)
        if exp.missing:
            print(f"beetlebench: missing (not registered): {', '.join(c.label for c in exp.missing)}", file=sys.stderr)
        summary = trajectory_execute.run(exp, runs, executor=executor,
                                         batch_size=args.batch_size or BATCH_SIZE["trajectory"],
                                         progress=_progress(args))
        table = trajectory_report.summary_table(trajectory_canonical.collect(exp, runs))
    status = _print_summary(summary)
    for sc in exp.scenarios:
        print(f"\n{sc.label}\n" + trajectory_report.markdown_table(table, sc.label))
    return status


def _shard(args) -> tuple[int, int]:
    """``--shard I/N`` as ``(I, N)``."""
    try:
        i, n = (int(v) for v in args.shard.split("/"))
    except ValueError:
        raise ValueError(f"--shard takes I/N such as 2/4, got {args.shard!r}") from None
    return i, n


def _executor(args, runs: int):
    """The executor of ``run``'s options (``--workers``, ``--scheduler``, ``--dask-local``) for ``runs`` runs."""
    if args.scheduler and args.dask_local:
        raise ValueError("give either --scheduler or --dask-local, not both")
    return executors.choose(args.workers, runs, scheduler=args.scheduler, dask_local=args.dask_local)


def cmd_report(args) -> int:
    kind = _kind(args)
    if kind == "trajectory":
        _only_for(args, kind, BENCHMARK_REPORT_ONLY, "benchmark")
        return cmd_trajectory_report(args)
    _only_for(args, kind, TRAJECTORY_ONLY, "trajectory")
    exp = _experiment(args)
    dataset, origin = canonical.load(exp, args.store, source=args.data, root=args.results, seeds=bool(args.seeds))
    from_store = origin.startswith("store")
    if args.coco:
        coco.check(dataset.meta)  # before anything is written: COCO's format holds BBOB problems only
    archives = archive.beside(args.archive, dataset) if args.archive else []  # read and checked before writing
    _write_canonical(args, exp.name, dataset, origin, canonical.write)
    other = None
    if args.against:
        other_exp = experiments.load(args.against)
        other_exp = other_exp.with_seeds(exp.seeds) if args.seeds else other_exp
        other = canonical.load(other_exp, args.store, source=args.data, root=args.results, seeds=bool(args.seeds))[0]
    reference = args.reference or report.DEFAULT_REFERENCE
    command = " ".join(["beetlebench report", exp.name] + (["--seeds", args.seeds] if args.seeds else [])
                       + (["--reference", reference] if reference != report.DEFAULT_REFERENCE else [])
                       + (["--against", args.against] if args.against else [])
                       + [x for source in args.archive or () for x in ("--archive", shlex.quote(source))])
    document = report.document(report.analyse(dataset, reference),
                               against=report.analyse(other, reference) if other else None, command=command,
                               archives=archives)
    out = args.out or Path("reports") / exp.name
    written = report.write(document, out)
    print(f"{exp.name}: {len(dataset.runs)} runs from {origin}; {len(written)} files written to {out}", file=sys.stderr)
    if args.iohprofiler or args.coco:
        runs = iohprofiler.runs_of(exp, dataset, args.store if from_store else None)
    for folder, exporter, what in ((args.iohprofiler, iohprofiler, "IOHprofiler"), (args.coco, coco, "COCO")):
        if folder:
            files = exporter.write(runs, dataset.meta, folder)
            print(f"{what} data of {len(runs)} runs ({len(files)} index files) written to {folder}", file=sys.stderr)
    return 0


def cmd_trajectory_report(args) -> int:
    exp = _trajectory_experiment(args)
    dataset, origin = trajectory_canonical.load(exp, args.store, source=args.data, root=args.results)
    _write_canonical(args, exp.name, dataset, origin, trajectory_canonical.write)
    out = args.out or Path("reports") / exp.name
    paths = trajectory_report.write(exp, dataset, out, trajectory_report.full_gap(exp, args.results))
    print(paths[0].read_text())
    print(f"{exp.name}: {len(dataset.runs)} runs from {origin}; written to {', '.join(map(str, paths))}",
          file=sys.stderr)
    return 0


def _write_canonical(args, name: str, dataset, origin: str, write) -> None:
    """With --canonical, ``write(dataset, RESULTS/NAME)`` of a dataset taken from the store."""
    if not args.canonical:
        return
    if not origin.startswith("store"):
        raise StoreError(f"--canonical writes the canonical data from a store, and {args.store} has no runs of {name}")
    files = write(dataset, canonical.folder(name, args.results))
    print(f"canonical data written to {files[0].parent} ({sum(f.stat().st_size for f in files) / 1e6:.1f} MB)",
          file=sys.stderr)


def cmd_reproduce(args) -> int:
    """``run`` then ``report`` for each of the paper's experiments: Tables 2 and 3, then Figs 10-13, with an
    overall progress line above the parts' bars, and the time of each part at the end.

    Each part's report is written by a process of its own while the next part runs (a report is one
    process: alone after the runs it would leave the other cores idle); its output is printed when
    every part is done.
    """
    common = ["--store", str(args.store), *(["--workers", str(args.workers)] if args.workers else []),
              *(["--batch-size", str(args.batch_size)] if args.batch_size else [])]
    overall = None if args.no_progress else progress.Overall(_reproduce_parts(args))
    status, times, reports, begin = 0, [], [], time.perf_counter()
    try:
        for name in PAPER_EXPERIMENTS:
            start = time.perf_counter()
            run_args = _parser().parse_args(["run", name, *common, *(["--no-progress"] if args.no_progress else [])])
            run_args.overall = overall
            status = max(status, _call(run_args))
            times.append((name, time.perf_counter() - start))
            reports.append(_Background(["report", name, "--store", str(args.store)]))
    finally:
        if overall is not None:
            overall.close()
        for job in reports:
            status = max(status, job.wait())
    for job in reports:
        print(job.output, end="")
    print("\nreproduce: the time of each part (its runs; its report, written while the next part ran)")
    for (name, ran), job in zip(times, reports):
        print(f"  {name:<20} {ran:8.1f} s   {job.seconds:6.1f} s")
    print(f"  {'total':<20} {time.perf_counter() - begin:8.1f} s")
    return status


class _Background:
    """``beetlebench ARGV`` in a process of its own; its output kept in a file until :meth:`wait`."""

    def __init__(self, argv: list[str]):
        self._log = tempfile.TemporaryFile(mode="w+")
        self._start = time.perf_counter()
        self._proc = subprocess.Popen([sys.executable, "-m", "harness.cli", *argv], stdout=self._log,
                                      stderr=subprocess.STDOUT, text=True)
        self._ended = threading.Thread(target=self._watch, daemon=True)
        self._ended.start()
        self.seconds, self.output = float("nan"), ""

    def _watch(self) -> None:
        self._proc.wait()
        self.seconds = time.perf_counter() - self._start

    def wait(self) -> int:
        """Its exit status, once it has ended (its output is then in ``output``)."""
        self._proc.wait()
        self._ended.join()
        self._log.seek(0)
        self.output = self._log.read()
        self._log.close()
        return self._proc.returncode


def _reproduce_parts(args) -> list[progress.Part]:
    """Each paper experiment's runs still to do in the store, and what they are expected to cost on this
    many workers from the wall times of its committed runs (``results/NAME/runs.csv``): a benchmark
    experiment's runs at their mean, a trajectory experiment's tasks as planned, each at its runs'
    mean per controller x scenario, scheduled on the workers (:func:`harness.run.progress.scheduled`)."""
    workers = args.workers or os.cpu_count() or 1
    parts = []
    with _open_store(args.store) as store:
        for name in PAPER_EXPERIMENTS:
            if experiments.kind(name) == "trajectory":
                exp = trajectory_experiments.load(name)
                keys = [run[3] for run in trajectory_experiments.all_runs(exp)]
                wall = trajectory_execute.expected_seconds(name)
                tasks, _ = trajectory_execute.plan(exp, TrajectoryStore(store).done(keys),
                                                   args.batch_size or BATCH_SIZE["trajectory"], wall)
                parts.append(progress.scheduled(name, [
                    (len(t.seeds), wall[t.controller.label, t.scenario.label] * len(t.seeds)
                     if (t.controller.label, t.scenario.label) in wall else None) for t in tasks], workers))
            else:
                keys = execute.all_keys(experiments.load(name))
                todo = len(keys) - len(store.done(keys))
                parts.append(progress.Part(name, todo, progress.expected_seconds(todo, canonical.mean_wall(name).get(()), workers)))
    return parts


def _progress(args):
    """What a run shows: the reproduce line this run is a part of, else its own bar unless --no-progress."""
    return getattr(args, "overall", None) or not args.no_progress


def cmd_assess(args) -> int:
    _positive(args, "workers", "batch_size")
    if args.shard:
        raise ValueError("--shard does not apply to assess: run shards with `beetlebench run` and `merge` them")
    if args.scheduler and args.dask_local:
        raise ValueError("give either --scheduler or --dask-local, not both")
    label = args.label or args.algorithm
    spec = experiments.AlgorithmSpec(label=label, name=args.algorithm, params=assess.parse_params(args.params))
    on = [item.strip() for item in args.on.split(",") if item.strip()]
    if not on:
        raise ValueError("--on names at least one committed experiment")
    setups = assess.prepare(on, spec, results=args.results, seeds=_seeds(args))
    archives = assess.archives(setups, args.archive or ())  # read and checked before any run
    runs = sum(len(s.experiment.problems_for(a)) * len(s.experiment.seeds_for(a)) for s in setups
               for a in s.experiment.algorithms)
    executor = executors.choose(args.workers, runs, scheduler=args.scheduler, dask_local=args.dask_local)
    with _open_store(args.store) as store:
        summaries = assess.run(setups, store, executor=executor, batch_size=args.batch_size or BATCH_SIZE["benchmark"],
                               progress=not args.no_progress)
        assessed = assess.assess(setups, store, args.store, label)
    command = " ".join(["beetlebench assess", args.algorithm]
                       + [f"{flag} {shlex.quote(str(value))}" for flag, value in
                          (("--params", args.params), ("--label", args.label), ("--on", args.on), ("--seeds", args.seeds))
                          if value]
                       + [f"--archive {shlex.quote(source)}" for source in args.archive or ()])
    out = args.out or Path("assessments") / label
    written = render.write(assess.document(assessed, label, spec, command, summaries, archives), out)
    for setup, summary in zip(setups, summaries):
        print(f"{setup.name}: {summary.line()}")
        for line in summary.not_run:
            print(f"  not planned: {line}")
        for line in summary.errors[:5]:
            print(f"  failed: {line}")
    print(f"assessment of {label}: {written[0]} ({len(written)} files)")
    return 1 if any(s.failed for s in summaries) else 0


def cmd_leaderboard(args) -> int:
    unranked = leaderboard.unranked(args.results)
    if args.with_store is None:
        boards, notes, command = leaderboard.build(args.results, trajectory_report.READERS), (), "beetlebench leaderboard"
        out = args.out or Path("reports")
    else:
        with _open_store(args.with_store, must_exist=True) as store:
            boards, notes = guests.boards(args.results, store, args.with_store, trajectory_report.READERS)
        command = f"beetlebench leaderboard --with {shlex.quote(str(args.with_store))}"
        out = args.out or Path("assessments") / "leaderboard"
    beside = leaderboard.archive_lines(boards, args.results, args.archive) if args.archive else ()
    if args.archive:
        command += "".join(f" --archive {shlex.quote(source)}" for source in args.archive)
        out = args.out or Path("assessments") / "leaderboard"
    written = render.write(leaderboard.document(boards, command, unranked, notes, beside), out)
    print(f"leaderboard of {len(boards)} experiments: {', '.join(map(str, written))}")
    for line in notes:
        print(f"  {line}")
    return 0


def cmd_claims(args) -> int:
    evidence = claims.Evidence.read(args.results)
    written = render.write(claims.document(evidence), args.out)
    print(f"claims of the paper, from {', '.join(claims.EXPERIMENTS)}: {', '.join(map(str, written))}")
    return 0


def cmd_merge(args) -> int:
    for source in args.sources:
        if not source.exists():
            raise StoreError(f"no store at {source}")
    with _open_store(args.store) as store:
        counts = store.merge(args.sources)  # the benchmark and the closed-loop runs (TrajectoryStore's table)
    print(f"merged {len(args.sources)} store(s) into {args.store}: {counts['added']} added, "
          f"{counts['replaced']} failed runs replaced, {counts['kept']} already there")
    return 0


def cmd_export(args) -> int:
    with _open_store(args.store, must_exist=True) as store:
        if args.experiment:
            exp = _experiment(args)
            runs = canonical.collect(exp, store, traces=args.traces)
            name = exp.name
        else:
            runs = store.runs(traces=args.traces)
            name = "runs"
    out = args.out or Path("results") / f"{name}.{args.format}"
    finals = export.finals(runs)
    export.write(finals, out, args.format)
    print(f"{len(finals)} runs written to {out}")
    if args.traces:
        long = export.traces(runs)
        path = export.write(long, export.traces_path(out), args.format)
        print(f"{len(long)} trace points written to {path}")
    return 0


def cmd_numerics(args) -> int:
    if args.env:
        for name, value in numerics.ENVIRONMENT.items():
            print(f"export {name}={shlex.quote(os.environ.get(name, value))}")
        return 0
    print(numerics.fingerprint())
    for name, value in numerics.current().items():
        print(f"  {name}: {' '.join(value) if isinstance(value, list) else value}")
    return 0


def cmd_bench(args) -> int:
    settings = bench.choose(args.quick, args.repeats)
    parts = bench.parts(args.only)
    if parts == ("mealpy",) and not bench.mealpy_available():
        raise ImportError(bench.MEALPY_MISSING)
    results = bench.run(settings, parts, paper=args.paper, log=lambda line: print(line, file=sys.stderr, flush=True))
    if args.report:
        written = bench.write(results, args.out)
        print(written[0].read_text(), end="")
        print(f"performance report written to {args.out} ({', '.join(p.name for p in written)})", file=sys.stderr)
    else:
        print(bench.render(results), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
