"""Running a trajectory experiment: plan closed-loop tasks, run them in worker processes, commit.

One task is one controller x scenario x batch of seeds, run as one lockstep ``closed_loop`` call (an
exact solver's seeds each get their own task: they do not batch). Only the parent process writes
to the store; each finished task is committed in one transaction as it arrives, so a killed
experiment loses at most the tasks in flight and running it again skips every stored key. CasADi
solvers are not thread-safe and are large to pickle, so workers are processes (a spawned local pool
or a Dask cluster's single-threaded workers: :mod:`harness.run.executors`, as for benchmark runs) and
each builds its own solvers.
"""

from __future__ import annotations

import dataclasses
import datetime
import time
import traceback

from harness.report.canonical import mean_wall
from harness.trajectory.loop import closed_loop
from harness.run.execute import Summary, drive, require_libraries
from harness.run.execute import versions
from harness.trajectory.experiment import ControllerSpec, LoopSettings, ScenarioSpec, TrajectoryExperiment, all_runs
from harness.trajectory.summary import run_summary


@dataclasses.dataclass(frozen=True)
class Task:
    """One lockstep batch: a controller on a scenario for some seeds."""

    controller: ControllerSpec
    scenario: ScenarioSpec
    settings: LoopSettings
    seeds: tuple[int, ...]
    keys: tuple[str, ...]
    specs: tuple[dict, ...]


def plan(exp: TrajectoryExperiment, done: set[str], batch_size: int = 20, expected: dict | None = None
         ) -> tuple[list[Task], int]:
    """Tasks for the runs of ``exp`` whose keys are not in ``done``, longest first (:func:`_longest_first`,
    with ``expected``: seconds per run by (controller label, scenario label)), and how many were skipped."""
    groups: dict[tuple[str, str], tuple] = {}
    skipped = 0
    for ctrl, sc, seed, key, spec in all_runs(exp):
        if key in done:
            skipped += 1
        else:
            groups.setdefault((ctrl.label, sc.label), (ctrl, sc, []))[2].append((seed, key, spec))
    tasks = []
    for ctrl, sc, todo in groups.values():
        size = 1 if ctrl.kind == "exact" else batch_size
        for i in range(0, len(todo), size):
            chunk = todo[i : i + size]
            tasks.append(Task(ctrl, sc, exp.settings, tuple(c[0] for c in chunk), tuple(c[1] for c in chunk),
                              tuple(c[2] for c in chunk)))
    return sorted(tasks, key=lambda task: _longest_first(task, expected or {})), skipped


def _longest_first(task: Task, expected: dict) -> tuple:
    """Tasks in the order that keeps every worker busy to the end: the long ones first, so the short ones
    fill the tail (LPT, Graham 1969). A task's length is its runs' ``expected`` seconds where known (the
    committed wall times: :func:`expected_seconds`), those first; else it is guessed: a lockstep batch of a
    metaheuristic before an exact solver's single seed, more seeds before fewer, more zones, whose
    reference solves take IPOPT more iterations, before fewer."""
    known = expected.get((task.controller.label, task.scenario.label))
    guess = (task.controller.kind == "exact", -len(task.seeds), -len(task.scenario.build().hazards))
    return (known is None, -(known or 0.0) * len(task.seeds), *guess)


def expected_seconds(name: str, root=None) -> dict[tuple[str, str], float]:
    """Seconds per run by (controller label, scenario label): the mean wall time of the committed runs of
    experiment ``name`` (``results/NAME/runs.csv``); empty without them."""
    return mean_wall(name, ("label", "scenario_label"), root)


def _records(task: Task) -> list[dict]:
    """The identity part of a task's records, one per seed (``implementation`` and ``problem`` name
    the controller and the scenario for the shared :class:`~harness.run.execute.Summary`)."""
    stamp = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
    return [dict(key=key, controller=task.controller.label, scenario=task.scenario.label, seed=seed, spec=spec,
                 versions=versions("casadi", "cvxpy", "clarabel"), created=stamp, implementation=task.controller.label,
                 problem=task.scenario.label) for seed, key, spec in zip(task.seeds, task.keys, task.specs)]


def execute(task: Task) -> list[dict]:
    """Run one task; one record per seed (status ok with series and summary, or failed)."""
    s = task.settings
    try:
        opt = task.controller.build()
        result = closed_loop(opt, task.scenario.build(), task.seeds, s.duration, iterations=s.iterations,
                             pop_size=s.pop_size, horizon=s.horizon, model=s.model_instance(),
                             cost=s.cost_instance(), reference=s.reference, segment_samples=s.segment_samples,
                             warm_start=s.warm_start, reference_every=s.reference_every)
    except Exception:
        return failed_records(task, traceback.format_exc(limit=20))
    scenario = task.scenario.build()
    wall = result.wall_s / len(task.seeds)
    return [dict(rec, kind=type(opt).kind, status="ok", error=None, series=result.run(i), wall_s=wall,
                 summary=run_summary(result.run(i), scenario)) for i, rec in enumerate(_records(task))]


def failed_records(task: Task, error: str) -> list[dict]:
    """Records of a task that raised or was lost (its worker died), one per seed."""
    return [dict(rec, kind=task.controller.kind, status="failed", error=error) for rec in _records(task)]


def run(exp: TrajectoryExperiment, store, *, executor=None, workers: int | None = None, batch_size: int = 20,
        progress=True) -> Summary:
    """Run every closed loop of ``exp`` not yet in ``store`` (a TrajectoryStore); commit as they finish.

    ``executor`` is one of :mod:`harness.run.executors` (default: a local process pool of ``workers``
    spawned processes, or this process for one worker). ``progress`` as for
    :func:`harness.run.execute.run`.
    """
    start = time.perf_counter()
    keys = [run[3] for run in all_runs(exp)]
    tasks, skipped = plan(exp, store.done(keys), batch_size, expected_seconds(exp.name))
    require_libraries(t.controller for t in tasks)
    summary = Summary(planned=len(keys), skipped=skipped, missing=tuple(c.label for c in exp.missing))
    return drive(tasks, execute, failed_records, store, summary, name=exp.name, executor=executor, workers=workers,
                 progress=progress, start=start)
