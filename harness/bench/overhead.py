"""Part 3: per iteration, each metaheuristic's time beyond its objective, as a multiple of it."""

from __future__ import annotations

import copy
import time

import optimizers
import problems
from harness.bench.measure import streaming_pass, timed
from harness.bench.settings import FULL, Settings
from harness.run.loop import minimize


class _Stopwatch:
    """The objective function of a problem, timed: seconds and calls accumulate."""

    def __init__(self, fn):
        self.fn, self.seconds, self.calls = fn, 0.0, 0

    def __call__(self, X):
        start = time.perf_counter()
        try:
            return self.fn(X)
        finally:
            self.seconds += time.perf_counter() - start
            self.calls += 1


def overhead(settings: Settings = FULL, log=None) -> dict:
    """Per iteration, every registered metaheuristic's time beyond its objective, as a multiple of it (f1)."""
    log = log or (lambda *_: None)
    R, N, D = settings.centre
    T = settings.overhead_iterations
    names = [n for n in optimizers.available() if optimizers.entry(n).cls.kind == "metaheuristic"]
    rows = []
    for name in names:
        minimize(name, "f1", seeds=range(2), iterations=2)  # warm-up
        samples = []
        for _ in range(settings.repeats):
            problem = copy.copy(problems.get("f1", dim=D))
            watch = problem.fn = _Stopwatch(problem.fn)
            result, wall, _ = timed(minimize, name, problem, seeds=range(R), iterations=T, pop_size=N)
            samples.append((wall, watch.seconds, watch.calls, float(result.evals_used.mean())))
        wall, objective, calls, evals = min(samples, key=lambda s: s[0])  # the least disturbed repeat
        per_it = wall / T
        rows.append({"algorithm": name, "iteration_s": per_it, "objective_iteration_s": objective / T,
                     "overhead_iteration_s": (wall - objective) / T, "multiple": (wall - objective) / objective,
                     "calls_per_iteration": calls / T, "evals_per_run_iteration": evals / T})
        log(f"  {name}: {per_it * 1e3:.2f} ms per iteration, objective {objective / T * 1e3:.3f} ms, "
            f"overhead {(wall - objective) / objective:.1f}x the objective")
    floor = streaming_pass(R, N, D)
    for r in rows:
        r["passes"] = r["overhead_iteration_s"] / floor
    return {"settings": {"R": R, "N": N, "D": D, "iterations": T}, "rows": rows, "streaming_pass_s": floor}
