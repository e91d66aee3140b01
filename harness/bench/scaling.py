"""Part 2: time per run and peak memory of DBO and AEDBO as seeds R, population N and dimension D grow."""

from __future__ import annotations

import gc
import math
import statistics
import tracemalloc

import numpy as np

from harness.bench.measure import streaming_pass, timed
from harness.bench.settings import FULL, Settings
from harness.run.loop import minimize


def iterations_for(settings: Settings, R: int, N: int, D: int) -> int:
    T = settings.work / (R * N * D)
    return int(min(settings.max_iterations, max(settings.min_iterations, round(T))))


def peak_memory(algorithm: str, function: str, R: int, N: int, D: int, iterations: int) -> float:
    """Peak of traced memory (MB) during one batch, NumPy's buffers included."""
    gc.collect()
    tracemalloc.start()
    try:
        tracemalloc.reset_peak()
        minimize(algorithm, function, seeds=range(R), iterations=iterations, pop_size=N, dim=D)
        return tracemalloc.get_traced_memory()[1] / 1e6
    finally:
        tracemalloc.stop()


def growth_exponent(sizes, times) -> float:
    """The slope of log(time) against log(size), least squares."""
    x, y = np.log(np.asarray(sizes, float)), np.log(np.asarray(times, float))
    if len(x) < 2:
        return math.nan
    return float(np.polyfit(x, y, 1)[0])


def scaling(settings: Settings = FULL, log=None) -> dict:
    """Time per run per iteration and peak memory of the scaled algorithms on f1, one size at a time.

    Each configuration runs ``repeats`` times (median), with an iteration count that
    keeps R N D T about constant; the time of initialisation is included and is
    negligible against the iterations at these counts. The fitted exponents are of the
    batch's time per iteration (1 = linear); "local" is between the two largest sizes.
    """
    log = log or (lambda *_: None)
    R0, N0, D0 = settings.centre
    configs = []
    for axis, grid in (("R", settings.R_grid), ("N", settings.N_grid), ("D", settings.D_grid)):
        for v in grid:
            R, N, D = (v if axis == "R" else R0), (v if axis == "N" else N0), (v if axis == "D" else D0)
            configs.append((axis, R, N, D))
    rows = []
    streams = {}  # one streaming pass over (R, N, D), per size: the memory hierarchy's share of the growth
    for algorithm in settings.scaled:
        minimize(algorithm, "f1", seeds=range(2), iterations=2)  # warm-up
        measured = {}
        for axis, R, N, D in configs:
            if (R, N, D) not in measured:  # the centre is on every axis: measured once
                T = iterations_for(settings, R, N, D)
                walls, cpus = [], []
                for _ in range(settings.repeats):
                    _, wall, cpu = timed(minimize, algorithm, "f1", seeds=range(R), iterations=T, pop_size=N, dim=D)
                    walls.append(wall)
                    cpus.append(cpu)
                wall, cpu = statistics.median(walls), statistics.median(cpus)
                mem = peak_memory(algorithm, "f1", R, N, D, min(T, settings.memory_iterations))
                stream = streams.get((R, N, D)) or streams.setdefault((R, N, D), streaming_pass(R, N, D, 20))
                measured[(R, N, D)] = {"iterations": T, "batch_s": wall, "batch_cpu_s": cpu,
                                       "per_run_iteration_s": wall / (R * T), "per_run_iteration_cpu_s": cpu / (R * T),
                                       "batch_iteration_s": wall / T, "peak_mb": mem,
                                       "stream_ns_per_number": stream / (R * N * D) * 1e9}
                log(f"  {algorithm} R={R} N={N} D={D} T={T}: {wall / (R * T) * 1e6:.2f} us per run per iteration, "
                    f"peak {mem:.0f} MB")
            rows.append({"algorithm": algorithm, "axis": axis, "R": R, "N": N, "D": D, **measured[(R, N, D)]})
    exponents = {}
    for algorithm in settings.scaled:
        for axis in ("R", "N", "D"):
            pts = sorted((r[axis], r["batch_iteration_s"], r["peak_mb"]) for r in rows
                         if r["algorithm"] == algorithm and r["axis"] == axis)
            sizes, times, mems = zip(*pts)
            exponents[f"{algorithm}/{axis}"] = {
                "time": growth_exponent(sizes, times), "time_local": growth_exponent(sizes[-2:], times[-2:]),
                "memory": growth_exponent(sizes, mems), "memory_local": growth_exponent(sizes[-2:], mems[-2:])}
    centre = {a: next(r for r in rows if r["algorithm"] == a and (r["R"], r["N"], r["D"]) == (R0, N0, D0))
              for a in settings.scaled}
    singles = {a: next((r for r in rows if r["algorithm"] == a and r["axis"] == "R" and r["R"] == 1), None)
               for a in settings.scaled}
    batching = {a: (singles[a]["per_run_iteration_s"] / centre[a]["per_run_iteration_s"]) if singles[a] else None
                for a in settings.scaled}
    protocol = {}  # peak memory of one batch at the paper's protocol (R seeds at the centre, all iterations)
    for algorithm in settings.scaled:
        protocol[algorithm] = peak_memory(algorithm, "f1", R0, N0, D0, settings.iterations)
        log(f"  {algorithm} R={R0} N={N0} D={D0} T={settings.iterations}: peak {protocol[algorithm]:.0f} MB")
    return {"settings": {"centre": list(settings.centre), "work": settings.work, "iterations": settings.iterations},
            "rows": rows, "exponents": exponents, "batching_gain": batching, "protocol_peak_mb": protocol}
