"""Part 1: our time per run, batched, against one run of mealpy 3.0.2's ``Original*`` class."""

from __future__ import annotations

import statistics
import sys

import numpy as np

import problems
from harness.bench.measure import timed
from harness.bench.settings import (
    FULL,
    MEALPY_CLASSES,
    MEALPY_MISSING,
    MEALPY_VERSION,
    Settings,
)
from harness.run.loop import minimize


def mealpy_available() -> bool:
    try:
        import mealpy  # noqa: F401
    except ImportError:
        return False
    return True


def require_mealpy():
    """The mealpy module, or an ImportError that says how to install the ``compare`` extra."""
    try:
        import mealpy
    except ImportError:
        raise ImportError(MEALPY_MISSING) from None
    version = getattr(mealpy, "__version__", None)
    if version != MEALPY_VERSION and not _warned:
        _warned.append(version)
        print(f"beetlebench bench: mealpy {version} is installed; the comparison was written for {MEALPY_VERSION}",
              file=sys.stderr)
    return mealpy


_warned: list = []


def mealpy_run(algorithm: str, function: str, iterations: int, pop_size: int, seed: int) -> dict:
    """One run of mealpy's ``Original*`` class: wall and CPU seconds, objective calls, best value.

    The objective is the problem's own vectorised function applied to one point, as
    cheap as it can be made on mealpy's side; calls are counted by a wrapper (mealpy's
    ``nfe_counter`` is off by one, peers.md §3.1).
    """
    mealpy = require_mealpy()
    import importlib

    module, cls = MEALPY_CLASSES[algorithm]
    model_cls = getattr(importlib.import_module(f"mealpy.swarm_based.{module}"), cls)
    problem = problems.get(function)
    fn = getattr(problem, "fn", problem)
    calls = 0

    def objective(x):
        nonlocal calls
        calls += 1
        return float(fn(x))

    spec = {"bounds": mealpy.FloatVar(lb=tuple(problem.lower), ub=tuple(problem.upper), name="x"),
            "obj_func": objective, "minmax": "min", "log_to": None}
    model = model_cls(epoch=iterations, pop_size=pop_size)
    best, wall, cpu = timed(model.solve, spec, seed=seed)
    return {"wall_s": wall, "cpu_s": cpu, "evals": calls, "best_f": float(best.target.fitness)}


def ours_run(algorithm: str, function: str, iterations: int, pop_size: int, seeds: int) -> dict:
    """One batch of ``seeds`` runs: wall and CPU seconds per run, evaluations per run."""
    result, wall, cpu = timed(minimize, algorithm, function, seeds=range(seeds), iterations=iterations,
                               pop_size=pop_size)
    used = result.evals_used
    return {"wall_s": wall / seeds, "cpu_s": cpu / seeds, "evals": float(used.mean()), "evals_min": int(used.min()),
            "evals_max": int(used.max()), "best_f_median": float(np.median(result.best_f))}


def versus_mealpy(settings: Settings = FULL, log=None) -> dict:
    """Our time per run (batch of ``settings.seeds``) against one mealpy run, per (algorithm, function).

    Interleaved: within each repeat every pair runs both sides back to back, ours
    first on even repeats and mealpy's first on odd ones, and the pairs go in
    reverse order on odd repeats. Ratios are mealpy's median time over ours.
    """
    require_mealpy()
    log = log or (lambda *_: None)
    pairs = [(a, f) for a in settings.algorithms for f in settings.functions]
    for a, f in pairs:  # warm-up: imports, first calls, caches
        ours_run(a, f, 2, settings.pop_size, 2)
        mealpy_run(a, f, 2, settings.pop_size, 0)
    samples = {pair: {"ours": [], "mealpy": []} for pair in pairs}
    for rep in range(settings.repeats):
        order = pairs if rep % 2 == 0 else pairs[::-1]
        for a, f in order:
            sides = ("ours", "mealpy") if rep % 2 == 0 else ("mealpy", "ours")
            for side in sides:
                if side == "ours":
                    out = ours_run(a, f, settings.iterations, settings.pop_size, settings.seeds)
                else:
                    out = mealpy_run(a, f, settings.iterations, settings.pop_size, seed=rep)
                samples[(a, f)][side].append(out)
            o, m = samples[(a, f)]["ours"][-1], samples[(a, f)]["mealpy"][-1]
            log(f"  {a} {f} repeat {rep + 1}: ours {o['wall_s'] * 1e3:.1f} ms/run, mealpy {m['wall_s']:.2f} s/run "
                f"({m['wall_s'] / o['wall_s']:.0f}x)")
    rows = []
    for (a, f), s in samples.items():
        ours_wall = statistics.median(x["wall_s"] for x in s["ours"])
        ours_cpu = statistics.median(x["cpu_s"] for x in s["ours"])
        mp_wall = statistics.median(x["wall_s"] for x in s["mealpy"])
        mp_cpu = statistics.median(x["cpu_s"] for x in s["mealpy"])
        rows.append({
            "algorithm": a, "function": f, "mealpy_class": MEALPY_CLASSES[a][1],
            "ours_s": ours_wall, "ours_cpu_s": ours_cpu, "mealpy_s": mp_wall, "mealpy_cpu_s": mp_cpu,
            "ratio": mp_wall / ours_wall, "ratio_cpu": mp_cpu / ours_cpu,
            "ours_evals": statistics.mean(x["evals"] for x in s["ours"]),
            "ours_evals_range": [min(x["evals_min"] for x in s["ours"]), max(x["evals_max"] for x in s["ours"])],
            "mealpy_evals": statistics.mean(x["evals"] for x in s["mealpy"]),
            "ours_best_f_median": s["ours"][-1]["best_f_median"],
            "mealpy_best_f": [x["best_f"] for x in s["mealpy"]],
            "repeats": len(s["ours"]),
        })
    ratios = [r["ratio"] for r in rows]
    return {
        "settings": {"seeds": settings.seeds, "iterations": settings.iterations, "pop_size": settings.pop_size,
                     "repeats": settings.repeats},
        "rows": rows,
        "median_ratio": statistics.median(ratios),
        "min_ratio": min(ratios),
        "median_ratio_cpu": statistics.median(r["ratio_cpu"] for r in rows),
        "min_ratio_cpu": min(r["ratio_cpu"] for r in rows),
    }
