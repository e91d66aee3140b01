"""Running an experiment: plan tasks, execute them in worker processes, commit results.

One task is one algorithm x problem x batch of seeds, executed as one vectorised
``minimize`` call. Only the parent process writes to the store: each finished
task's records are committed in one transaction as they arrive. A task that
raises is recorded as failed (with its traceback) and the others go on.
"""

from __future__ import annotations

import dataclasses
import datetime
import functools
import platform
import time
import traceback
from importlib import metadata

from harness.run import executors, numerics
from harness.run.progress import progress_bar
from harness.run.experiment import AlgorithmSpec, Experiment, ProblemSpec, run_key, run_spec
from harness.run.loop import minimize


@dataclasses.dataclass(frozen=True)
class Task:
    """One vectorised batch: an algorithm on a problem for some seeds."""

    algorithm: AlgorithmSpec
    problem: ProblemSpec
    seeds: tuple[int, ...]
    keys: tuple[str, ...]
    specs: tuple[dict, ...]
    pop_size: int
    iterations: int | None
    max_evals: int | None
    stop_at: float | None = None


@dataclasses.dataclass
class Summary:
    """What one ``run`` did."""

    planned: int = 0
    skipped: int = 0
    ok: int = 0
    failed: int = 0
    wall_s: float = 0.0
    missing: tuple[str, ...] = ()
    errors: list[str] = dataclasses.field(default_factory=list)
    not_run: tuple[str, ...] = ()  # one line per algorithm that does not run some problems (not planned, not failed)

    def count(self, records: list[dict]) -> None:
        """Tally a committed batch; keep the last line of the first failure's error."""
        failed = [r for r in records if r["status"] != "ok"]
        self.ok += len(records) - len(failed)
        self.failed += len(failed)
        if failed:
            last = failed[0]["error"].strip().splitlines()[-1]
            self.errors.append(f"{failed[0]['implementation']} on {failed[0]['problem']}: {last}")

    def line(self) -> str:
        text = (
            f"{self.planned} runs: {self.ok} ok, {self.failed} failed, {self.skipped} already stored, "
            f"in {self.wall_s:.1f} s"
        )
        if self.missing:
            text += f"; missing (not registered): {', '.join(self.missing)}"
        return text


def plan(exp: Experiment, done: set[str] | None = None, batch_size: int = 100) -> tuple[list[Task], int]:
    """Tasks for the runs of ``exp`` whose keys are not in ``done``, and how many were skipped. A pair of
    an algorithm and a problem its optimizer does not support is not a run of ``exp``
    (:meth:`~harness.run.experiment.Experiment.problems_for`): never planned, never failed."""
    tasks, skipped = [], 0
    done = done or set()
    for alg in exp.algorithms:
        for prob in exp.problems_for(alg):
            problem = prob.build()
            max_evals, stop_at = exp.max_evals_for(problem.dim), exp.stop_at(problem)
            todo = []
            for seed in exp.seeds_for(alg):
                spec = run_spec(alg, prob, exp, seed)
                key = run_key(spec)
                if key in done:
                    skipped += 1
                else:
                    todo.append((seed, key, spec))
            for i in range(0, len(todo), batch_size):
                chunk = todo[i : i + batch_size]
                tasks.append(Task(alg, prob, tuple(c[0] for c in chunk), tuple(c[1] for c in chunk),
                                  tuple(c[2] for c in chunk), exp.pop_size, exp.iterations, max_evals, stop_at))
    return tasks, skipped


def require_libraries(specs) -> None:
    """The libraries of every algorithm in ``specs`` (specs with ``label`` and ``build()``: those of the
    tasks about to run) are importable, or one :class:`~optimizers.adapters.MissingLibraryError` line
    before anything runs, not a failed task in a worker. Loading and reporting never call it."""
    for spec in {s.label: s for s in specs}.values():
        spec.build().require_libraries()


def all_keys(exp: Experiment) -> list[str]:
    """Every run key of ``exp`` (registered algorithms, on the problems each runs)."""
    return [run_key(run_spec(a, p, exp, s)) for a in exp.algorithms for p in exp.problems_for(a)
            for s in exp.seeds_for(a)]


@functools.lru_cache(maxsize=4)
def versions(*extra: str) -> dict[str, str]:
    """Versions of what decides the numbers (and of the ``extra`` packages), recorded with every run,
    with the numerics profile (:func:`harness.run.numerics.fingerprint`) the store checks."""
    out = {"python": platform.python_version(), "machine": platform.machine(), "numerics": numerics.fingerprint()}
    for package in ("beetlebench", "numpy", "scipy", *extra):
        try:
            out[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            out[package] = "not installed"
    return out


def _records(task: Task) -> list[dict]:
    """The identity part of a task's records, one per seed."""
    stamp = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
    return [dict(spec, key=key, versions=versions(), created=stamp) for key, spec in zip(task.keys, task.specs)]


def failed_records(task: Task, error: str) -> list[dict]:
    """Records of a task that raised or was lost (its worker died), one per seed."""
    return [dict(rec, status="failed", error=error) for rec in _records(task)]


def execute(task: Task) -> list[dict]:
    """Run one task; return one record per seed (status ok, or failed with the traceback)."""
    try:
        result = minimize(task.algorithm.build(), task.problem.build(), task.seeds, iterations=task.iterations,
                          max_evals=task.max_evals, pop_size=task.pop_size, stop_at=task.stop_at)
    except Exception:
        return failed_records(task, traceback.format_exc(limit=20))
    wall = result.wall_s / len(task.seeds)
    return [
        dict(rec, status="ok", error=None, best_f=float(result.best_f[i]), best_x=result.best_x[i],
             evals_used=int(result.evals_used[i]), nonfinite=int(result.nonfinite[i]), wall_s=wall,
             trace=result.trace[i], trace_evals=result.evals[i],
             first_hits=None if result.first_hits is None else result.first_hits[i])
        for i, rec in enumerate(_records(task))
    ]


def run(exp: Experiment, store, *, executor=None, workers: int | None = None, batch_size: int = 100,
        progress=True) -> Summary:
    """Run every run of ``exp`` not yet in ``store``; commit each task's records as it finishes.

    ``executor`` is one of :mod:`harness.run.executors` (default: a local process pool
    of ``workers`` processes, or this process for one worker). Only this process
    writes to the store. ``progress``: a bar (True), none (False), or the
    :class:`~harness.run.progress.Overall` line this experiment is a part of.
    """
    start = time.perf_counter()
    keys = all_keys(exp)
    tasks, skipped = plan(exp, store.done(keys), batch_size)
    require_libraries(t.algorithm for t in tasks)  # only what is left to run needs its library
    summary = Summary(planned=len(keys), skipped=skipped, missing=tuple(a.label for a in exp.missing),
                      not_run=exp.not_run_lines())
    return drive(tasks, execute, failed_records, store, summary, name=exp.name, executor=executor, workers=workers,
                 progress=progress, start=start)


def drive(tasks, execute_task, failed, store, summary: Summary, *, name: str, executor=None,
          workers: int | None = None, progress=True, start: float | None = None) -> Summary:
    """Execute ``tasks`` and commit each one's records (``execute_task(task)``) to ``store`` as it finishes.

    A task whose worker was lost is recorded with ``failed(task, error)``; ``summary`` tallies what was
    committed and its ``wall_s`` counts from ``start`` (default: now).
    """
    start = time.perf_counter() if start is None else start
    executor = executor or executors.choose(workers, len(tasks))
    bar = progress_bar(sum(len(t.seeds) for t in tasks), name, progress)
    try:
        with executor:
            for task, outcome in executor.unordered(execute_task, tasks):
                if isinstance(outcome, BaseException):
                    outcome = failed(task, f"worker failed: {type(outcome).__name__}: {outcome}")
                store.put(outcome)
                summary.count(outcome)
                bar.update(len(outcome))
    finally:
        bar.close()
        summary.wall_s = time.perf_counter() - start
    return summary
