"""How fast beetlebench is, measured in one process: against mealpy, as sizes grow, beyond the objective.

``beetlebench bench`` runs four measurements and ``--report`` writes them into
``reports/performance/`` (``index.md``, ``bench.json`` and a scaling plot):

0. **The named costs** (:func:`costs`): per number, this machine's uniforms, normals, a streaming
   pass, an add and the libm transcendentals, and HHO's sweep per iteration; the prose that explains
   the other parts by them is ``docs/performance-notes.md``, which names the machine of its figures.
1. **Against mealpy** (:func:`versus_mealpy`). For PSO, FOA, GWO, WOA, HHO and SSA on
   f1, f5 and f12 at the paper's protocol (pop 30, 500 iterations): our time per run,
   amortised over one batch of 100 seeds, against one run of mealpy 3.0.2's
   ``Original*`` class on the same function and budget. The two are interleaved
   (ours then mealpy's for a pair, the other way round on the next repeat) so that
   drift of a shared machine hits both, and each figure is the median of the
   repeats. mealpy's classes deviate from the original algorithms (greedy selection
   added, scalar means, resampled bounds; ``shared/reference/peers.md`` §3 lists
   how): this compares cost, not results. Evaluations are counted on both sides.
2. **Scaling** (:func:`scaling`): time per run and per iteration, and peak memory
   (tracemalloc, which sees NumPy's buffers), of DBO and AEDBO on f1 as seeds R,
   population N and dimension D grow one at a time around R = 100, N = 30, D = 30,
   with the growth exponent of the batch's time per iteration fitted on log-log axes.
3. **Overhead** (:func:`overhead`): per iteration, the time every registered
   metaheuristic spends beyond its objective evaluations, as a multiple of the time
   of those evaluations, on f1 (cheap, so the overhead shows), beside the time of
   one streaming pass over an (R, N, D) array: the memory-traffic floor.

Timings are wall clock (``perf_counter``) with CPU time (``process_time``) beside
them: on a shared machine the CPU time is the steadier of the two.

The bench wing owns these measurements, one module per part (``costs``: the named costs of this
machine, measured first; ``versus_mealpy``, ``scaling``, ``overhead``, ``paper``), their settings, the machine record and timers (``measure``) and the
report (``render``). May import: :mod:`harness.run`, :mod:`problems`, :mod:`optimizers` (and mealpy,
optionally). Never :mod:`harness.report`, :mod:`harness.trajectory` or :mod:`harness.cli`.
"""

from __future__ import annotations

from harness.bench.costs import costs
from harness.bench.measure import load_average, machine
from harness.bench.overhead import overhead
from harness.bench.paper import paper_timings
from harness.bench.render import plot, render, write
from harness.bench.scaling import growth_exponent, iterations_for, peak_memory, scaling
from harness.bench.settings import (
    FULL,
    MEALPY_CLASSES,
    MEALPY_MISSING,
    PARTS,
    QUICK,
    Settings,
    choose,
    parts,
)
from harness.bench.versus_mealpy import mealpy_available, mealpy_run, versus_mealpy

__all__ = ["FULL", "MEALPY_CLASSES", "MEALPY_MISSING", "PARTS", "QUICK", "Settings", "choose", "costs",
           "growth_exponent", "iterations_for", "machine", "mealpy_available", "mealpy_run", "overhead",
           "paper_timings", "parts", "peak_memory", "plot", "render", "run", "scaling", "versus_mealpy",
           "write"]


def run(settings: Settings = FULL, parts=PARTS, paper: bool = False, log=print) -> dict:
    """Every requested part; a part that cannot run (mealpy missing) says why instead."""
    results = {"machine": machine(), "quick": settings != FULL, "parts": list(parts)}
    if "costs" in parts:
        log("the named costs on this machine:")
        results["costs"] = costs(settings, log)
    if "mealpy" in parts:
        if mealpy_available():
            log("against mealpy (interleaved; ours per run in a batch of "
                f"{settings.seeds} seeds, mealpy one run each):")
            results["mealpy"] = versus_mealpy(settings, log)
        else:
            log(MEALPY_MISSING)
            results["mealpy"] = {"skipped": MEALPY_MISSING}
    if "scaling" in parts:
        log("scaling (f1, one size at a time):")
        results["scaling"] = scaling(settings, log)
    if "overhead" in parts:
        log("overhead beyond the objective (f1):")
        results["overhead"] = overhead(settings, log)
    if paper:
        log("paper experiments (fresh store, default local executor):")
        results["paper"] = paper_timings(log=log)
    results["machine"]["load_average_end"] = load_average()
    return results
