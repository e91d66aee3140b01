"""How fast beetlebench is, measured in one process: against mealpy, as sizes grow, beyond the objective.

``beetlebench bench`` runs three measurements and ``--report`` writes them into
``reports/performance/`` (``index.md``, ``bench.json`` and a scaling plot):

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
"""

from __future__ import annotations

import copy
import dataclasses
import datetime
import gc
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc
from importlib import metadata
from pathlib import Path

import numpy as np

import optimizers
import problems
from harness.loop import minimize

#: The algorithms mealpy 3.0.2 also has, and its classes for them.
MEALPY_CLASSES = {
    "PSO": ("PSO", "OriginalPSO"),
    "FOA": ("FOA", "OriginalFOA"),
    "GWO": ("GWO", "OriginalGWO"),
    "WOA": ("WOA", "OriginalWOA"),
    "HHO": ("HHO", "OriginalHHO"),
    "SSA": ("SSA", "OriginalSSA"),
}
MEALPY_VERSION = "3.0.2"
MEALPY_MISSING = (f"mealpy is not installed, so the comparison with mealpy is skipped: install the extra with "
                  f"pip install 'beetlebench[compare]' (mealpy=={MEALPY_VERSION})")
DEFAULT_OUT = Path("reports") / "performance"
PAPER_EXPERIMENTS = ("paper-table2", "paper-table3")
PARTS = ("mealpy", "scaling", "overhead")


@dataclasses.dataclass(frozen=True)
class Settings:
    """What to measure; :data:`FULL` is the issue's protocol, :data:`QUICK` a smoke test."""

    algorithms: tuple[str, ...] = tuple(MEALPY_CLASSES)
    functions: tuple[str, ...] = ("f1", "f5", "f12")
    seeds: int = 100
    iterations: int = 500
    pop_size: int = 30
    repeats: int = 3
    # scaling: one size varies, the others stay at the centre
    scaled: tuple[str, ...] = ("DBO", "AEDBO")
    centre: tuple[int, int, int] = (100, 30, 30)
    R_grid: tuple[int, ...] = (1, 10, 100, 1000)
    N_grid: tuple[int, ...] = (30, 100, 1000)
    D_grid: tuple[int, ...] = (10, 30, 100, 1000)
    work: float = 2e8  # R N D T per scaling measurement (T = iterations, between the bounds below)
    min_iterations: int = 5
    max_iterations: int = 200
    memory_iterations: int = 5
    # overhead
    overhead_iterations: int = 200


FULL = Settings()
QUICK = Settings(algorithms=("PSO", "HHO"), functions=("f1",), seeds=10, iterations=20, repeats=1,
                 R_grid=(1, 10), N_grid=(30, 60), D_grid=(10, 30), centre=(10, 30, 30), work=2e6,
                 min_iterations=2, max_iterations=10, memory_iterations=2, overhead_iterations=5)


# -- machine ----------------------------------------------------------------------------------------


def machine() -> dict:
    """The machine and versions a measurement was made on."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    memory = None
    try:
        pages, size = os.sysconf("SC_PHYS_PAGES"), os.sysconf("SC_PAGE_SIZE")
        memory = round(pages * size / 2**30, 1)
    except (ValueError, OSError, AttributeError):
        pass
    versions = {"python": platform.python_version()}
    for name in ("numpy", "scipy", "mealpy", "beetlebench"):
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    versions["numpy"] = np.__version__
    if versions["beetlebench"] is None:  # run from a checkout, not installed: the version in pyproject.toml
        try:
            import tomllib

            pyproject = Path(__file__).resolve().parents[1] / "pyproject.toml"
            versions["beetlebench"] = tomllib.loads(pyproject.read_text())["project"]["version"] + " (checkout)"
        except (OSError, KeyError, ValueError):
            pass
    return {
        "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
        "platform": platform.platform(),
        "cpu": cpu,
        "cores": os.cpu_count(),
        "memory_gib": memory,
        "load_average": _load(),
        "versions": versions,
        "commit": _commit(),
    }


def _load():
    try:
        return [round(v, 2) for v in os.getloadavg()]
    except OSError:
        return None


def _commit():
    try:
        here = Path(__file__).resolve().parent
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, timeout=10,
                             cwd=here, check=False)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True, text=True,
                               timeout=10, cwd=here, check=False)
        return out.stdout.strip() + ("+changes" if dirty.stdout.strip() else "") if out.returncode == 0 else None
    except (OSError, subprocess.SubprocessError):
        return None


def _timed(fn, *args, **kwargs):
    """``(result, wall seconds, CPU seconds)`` of one call, after a garbage collection."""
    gc.collect()
    wall, cpu = time.perf_counter(), time.process_time()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - wall, time.process_time() - cpu


# -- 1. against mealpy ------------------------------------------------------------------------------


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
    best, wall, cpu = _timed(model.solve, spec, seed=seed)
    return {"wall_s": wall, "cpu_s": cpu, "evals": calls, "best_f": float(best.target.fitness)}


def ours_run(algorithm: str, function: str, iterations: int, pop_size: int, seeds: int) -> dict:
    """One batch of ``seeds`` runs: wall and CPU seconds per run, evaluations per run."""
    result, wall, cpu = _timed(minimize, algorithm, function, seeds=range(seeds), iterations=iterations,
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


# -- 2. scaling -------------------------------------------------------------------------------------


def _iterations_for(settings: Settings, R: int, N: int, D: int) -> int:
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
                T = _iterations_for(settings, R, N, D)
                walls, cpus = [], []
                for _ in range(settings.repeats):
                    _, wall, cpu = _timed(minimize, algorithm, "f1", seeds=range(R), iterations=T, pop_size=N, dim=D)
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


# -- 3. overhead beyond the objective --------------------------------------------------------------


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


def streaming_pass(R: int, N: int, D: int, repeats: int = 50) -> float:
    """Seconds of one streaming pass over (R, N, D): ``c = a + b``, two arrays read, one written."""
    a, b = np.random.default_rng(0).random((2, R, N, D))
    c = np.empty_like(a)
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        np.add(a, b, out=c)
        best = min(best, time.perf_counter() - start)
    return best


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
            result, wall, _ = _timed(minimize, name, problem, seeds=range(R), iterations=T, pop_size=N)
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


# -- 4. the paper's experiments -------------------------------------------------------------------


def paper_timings(names=PAPER_EXPERIMENTS, workers: int | None = None, log=None) -> list[dict]:
    """Wall time of ``beetlebench run NAME`` on a fresh store, default local executor, in a subprocess."""
    log = log or (lambda *_: None)
    rows = []
    root = Path(__file__).resolve().parents[1]
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(root)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            store = Path(tmp) / f"{name}.sqlite"
            cmd = [sys.executable, "-m", "harness.cli", "run", name, "--store", str(store), "--no-progress"]
            if workers:
                cmd += ["--workers", str(workers)]
            load = _load()
            start = time.perf_counter()
            proc = subprocess.run(cmd, capture_output=True, text=True, env=env, check=False)
            wall = time.perf_counter() - start
            line = (proc.stdout.strip().splitlines() or [""])[-1]
            rows.append({"experiment": name, "wall_s": wall, "status": proc.returncode, "summary": line,
                         "command": "beetlebench run " + name + " --store FRESH.sqlite --no-progress",
                         "load_before": load, "load_after": _load()})
            log(f"  {name}: {wall:.1f} s ({line})")
    return rows


# -- the whole bench --------------------------------------------------------------------------------


def run(settings: Settings = FULL, parts=PARTS, paper: bool = False, log=print) -> dict:
    """Every requested part; a part that cannot run (mealpy missing) says why instead."""
    results = {"machine": machine(), "quick": settings != FULL, "parts": list(parts)}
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
    results["machine"]["load_average_end"] = _load()
    return results


# -- the report -------------------------------------------------------------------------------------


def _ms(seconds: float) -> str:
    return f"{seconds * 1e3:.1f} ms" if seconds < 1 else f"{seconds:.2f} s"


def _us(seconds: float) -> str:
    return f"{seconds * 1e6:.2f}"


def render(results: dict, figure: str | None = None) -> str:
    """The performance report as Markdown."""
    m = results["machine"]
    v = m["versions"]
    lines = ["# Performance", ""]
    lines.append("Regenerated by `beetlebench bench --report" + (" --paper" if "paper" in results else "")
                 + (" --quick" if results.get("quick") else "") + "`.")
    if results.get("quick"):
        lines.append("")
        lines.append("**Quick mode**: a smoke test with tiny budgets; these are not the published figures.")
    lines += ["", "## Machine", "",
              f"- {m['cpu']}, {m['cores']} cores, {m['memory_gib']} GiB; {m['platform']}",
              f"- Python {v['python']}, NumPy {v['numpy']}, SciPy {v.get('scipy')}, mealpy {v.get('mealpy')}, "
              f"beetlebench {v.get('beetlebench')} (commit {m.get('commit')})",
              f"- measured {m['date']}; load average {m.get('load_average')} at the start, "
              f"{m.get('load_average_end')} at the end (the machine was shared: compare within this report)", ""]
    if "mealpy" in results:
        lines += _render_mealpy(results["mealpy"])
    if "scaling" in results:
        lines += _render_scaling(results["scaling"], figure)
    if "overhead" in results:
        lines += _render_overhead(results["overhead"])
    if "paper" in results:
        lines += _render_paper(results["paper"])
    lines += NOTES
    return "\n".join(lines).rstrip() + "\n"


NOTES = ["## Reading these numbers", "",
         "What sets the cost, from the profiles behind issue 6 (cProfile and line_profiler; the fixes kept every "
         "transcription test bit for bit):", "",
         "- **Random numbers.** Every draw comes from each run's own PCG64 stream (so seed 17 is the same alone or "
         "in a batch): about 2.7 ns per uniform here. NumPy's ziggurat costs 10.5 ns per normal on this machine (a "
         "call into the bit generator and an unpredictable branch on the sign per number); the normal blocks are "
         "now filled by numba's port of the same ziggurat (`harness/normals.py`), which gives the same numbers and "
         "leaves the generator in the same state (tested on a million draws) at 5 ns. HHO draws its Lévy step's S, "
         "u, v for every hawk and coordinate each iteration (so that the draws never depend on the data); GWO draws "
         "six uniforms per coordinate: both are mostly random numbers at R = 100.",
         "- **HHO's in-place sweep** (HHO.m's hawk-by-hawk update, `in_place=True`, the default and exact) is a "
         "loop over the N hawks: hawk i reads X_m and X_rand after the hawks before it moved, and a diving hawk's "
         "move depends on evaluations made in between, so it cannot be vectorised over hawks. In NumPy each hawk "
         "cost about fifty calls on (R, D) arrays (about 150 µs at R = 100, with X_m re-summed over the hawks not "
         "yet moved); the profile pointed there and at the context, so: the sweep is two compiled calls per hawk "
         "(`optimizers/metaheuristics/hho_fused.py`, numba, tested bit for bit against the NumPy reference "
         "`HHO.in_place_reference`), in which each run computes only the move it makes; a masked evaluation of a "
         "pointwise problem computes only the charged points (before, all R runs, the rest thrown away: on f5 most "
         "of the sines); and HHO.m's re-evaluations `fobj(X(i,:))` are charged as the code makes them but, the "
         "objective being deterministic, not recomputed (`Context.reevaluate`). Before these changes HHO took "
         "42.9, 64.0 and 34.3 ms per run on f1, f5 and f12 (16x, 12x and 24x against mealpy). What remains per "
         "hawk is the context's bookkeeping of one or two masked evaluations; the rest is random numbers and, on "
         "f5, the sines of about 26,000 points per run (16 ns each: NumPy's float64 sine is scalar libm).",
         "- **The worst by overhead** (the table above: GWO and SSA, then PSO, FOA and WOA within a few tenths of "
         "each other, their order changing from run to run), profiled at R = 100 on f1. GWO: 44% random numbers (six uniforms per coordinate and iteration, the three r1 and r2 of Eqs. "
         "3.3-3.4), 27% its three encircling pulls, already computed in place in two arrays. SSA: 24% the "
         "scroungers' and scouts' rules (Eqs. 4, 5) on gathered (R, 24, D) and (R, 20, D) blocks, 16% random "
         "numbers, then clipping and the gathers. PSO: 34% the velocity update (nine operations in place, two of "
         "them against the broadcast global best), 30% random numbers (two per coordinate). FOA: 33% random numbers "
         "(two per coordinate), 21% the flight, 17% the smell judgement. What is left is the arithmetic of the equations in their floating-point order and "
         "the random numbers; compiled code went where the profile proved it pays (HHO's sweep, the normals).",
         "- **The objective.** f5 costs a square root and a sine per coordinate, f1 a square; mealpy's cost is "
         "per-point Python overhead and hardly depends on the function, so the f5 pairs have the lowest ratios and "
         "f12 (D = 6) the highest.",
         "- **Batching.** At R = 1 a run costs the per-call overhead of the NumPy calls of an iteration (about "
         "130 µs for DBO: some seventy calls of one to three microseconds); at R = 100 it costs the per-number "
         "work (about 16 µs per run for DBO: 3.6 µs of random numbers, 2.4 µs of objective and bookkeeping, 1.4 µs "
         "of the per-iteration calls shared by the batch, and 8 µs of array arithmetic, some twenty-five streaming "
         "passes' worth over (R, N, D), which the equations need in their floating-point order). Their ratio is the gain, and it is bounded by that split: "
         "fusing operations (fewer calls) lowers both sides, so it does not raise the ratio; only less work per "
         "number does. DBO stays under 10x (caching its role bounds, the same every iteration, took 12% off R = 1 "
         "and so lowered the ratio: the faster code was kept); every per-number saving left (avoiding the trial copy, "
         "writing clamps into the position array, computing the dance only for the runs that meet an obstacle) "
         "was measured and gives under 0.5 µs, or costs more calls at R = 1 than it saves. Larger batches do not "
         "raise the ratio further (the arrays leave the L2 cache).",
         "- **Growth.** The batch's time per iteration grows linearly in R, N and D once the overhead is amortised; "
         "the last step of each grid is a little worse than linear because the arrays outgrow the per-core L2 cache "
         "(2 MiB on this machine; 0.7 MB per array at the centre, 2.4 MB at 100 and 7 to 24 MB at the largest "
         "sizes): one streaming pass costs about twice as much per number out of L2 (last column), and DBO's time "
         "per number grows by much less, as the random numbers, a large share of it, do not depend on the cache. "
         "Memory grows linearly in R; in N and D it starts from a floor, the random-number buffers (4,096 numbers "
         "per run and stream, two streams, about 7 MB at R = 100, plus the next block while one is refilled). "
         "Nothing in DBO or AEDBO is quadratic in N or D.",
         ""]


def _render_mealpy(res: dict) -> list[str]:
    out = ["## Against mealpy", ""]
    if "skipped" in res:
        return out + [res["skipped"], ""]
    s = res["settings"]
    out += [f"Pop {s['pop_size']}, {s['iterations']} iterations. Ours: time per run amortised over one batch of "
            f"{s['seeds']} seeds; mealpy {MEALPY_VERSION}: one run of its `Original*` class on the same function "
            f"and budget (`mode=\"single\"`). Interleaved in one process, median of {s['repeats']} repeats. "
            "**mealpy's classes deviate from the original algorithms** (greedy selection added to PSO, GWO, WOA and "
            "HHO; a scalar X_m and a scalar Lévy step in HHO; no swarm centre in FOA; an expanding producer rule and "
            "27 scouts in SSA; resampled instead of clipped bounds; `shared/reference/peers.md` §3 lists them), so "
            "this compares cost, not results. Evaluations are counted on both sides (ours: mean per run, range over "
            "the seeds where it varies).", "",
            "| algorithm | function | ours per run | mealpy per run | ratio | ratio (CPU) | evals ours | evals mealpy |",
            "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for r in res["rows"]:
        lo, hi = r["ours_evals_range"]
        evals = f"{r['ours_evals']:,.0f}" + (f" ({lo:,}–{hi:,})" if lo != hi else "")
        out.append(f"| {r['algorithm']} | {r['function']} | {_ms(r['ours_s'])} | {_ms(r['mealpy_s'])} | "
                   f"{r['ratio']:.0f}× | {r['ratio_cpu']:.0f}× | {evals} | {r['mealpy_evals']:,.0f} |")
    out += ["", f"**Median ratio {res['median_ratio']:.0f}×, lowest {res['min_ratio']:.0f}×** "
            f"(CPU time: median {res['median_ratio_cpu']:.0f}×, lowest {res['min_ratio_cpu']:.0f}×). "
            "Targets: median ≥ 50×, no pair below 20×.", ""]
    return out


def _render_scaling(res: dict, figure: str | None) -> list[str]:
    R0, N0, D0 = res["settings"]["centre"]
    out = ["## Scaling with seeds, population and dimension", "",
           f"f1, one size varied at a time around R = {R0}, N = {N0}, D = {D0}; the iteration count keeps "
           "R·N·D·T about constant (fewer iterations for the large sizes), so times are per iteration. "
           "Peak memory is tracemalloc's peak over a short batch (NumPy's buffers included).", ""]
    if figure:
        out += [f"![scaling]({figure})", ""]
    out += ["| algorithm | varied | R | N | D | iterations | µs per run per iteration | ms per batch iteration | "
            "peak MB | ns per number of one streaming pass |",
            "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for r in res["rows"]:
        out.append(f"| {r['algorithm']} | {r['axis']} | {r['R']} | {r['N']} | {r['D']} | {r['iterations']} | "
                   f"{_us(r['per_run_iteration_s'])} | {r['batch_iteration_s'] * 1e3:.2f} | {r['peak_mb']:.1f} | "
                   f"{r['stream_ns_per_number']:.2f} |")
    out += ["", "Growth exponents of the batch's time per iteration and of peak memory (least squares on log-log "
            "axes over the grid, and between its two largest sizes); 1 is linear:", "",
            "| algorithm / size | time | time, largest step | memory | memory, largest step |",
            "| --- | ---: | ---: | ---: | ---: |"]
    for key, e in res["exponents"].items():
        out.append(f"| {key} | {e['time']:.2f} | {e['time_local']:.2f} | {e['memory']:.2f} | {e['memory_local']:.2f} |")
    gains = ", ".join(f"{a} {g:.1f}×" for a, g in res["batching_gain"].items() if g)
    if gains:
        out += ["", f"Batching: time per run at R = 1 over time per run at R = {R0}: {gains} (target ≥ 10×)."]
    memory = ", ".join(f"{a} {m:.0f} MB" for a, m in res.get("protocol_peak_mb", {}).items())
    if memory:
        out += ["", f"Peak memory of one batch of R = {R0} seeds at N = {N0}, D = {D0}, "
                f"{res['settings']['iterations']} iterations (traces included): {memory} (target < 500 MB)."]
    return out + [""]


def _render_overhead(res: dict) -> list[str]:
    s = res["settings"]
    out = ["## Overhead beyond the objective", "",
           f"f1 (sphere: one square and one sum per point), R = {s['R']}, N = {s['N']}, D = {s['D']}, "
           f"{s['iterations']} iterations. Objective time is the time inside the objective function itself; "
           "the rest (the optimizer's update, random numbers, the harness's bookkeeping) is the overhead. "
           f"One streaming pass over an (R, N, D) array (`c = a + b`) takes {res['streaming_pass_s'] * 1e6:.0f} µs "
           "here, the floor that memory traffic sets per array an iteration touches.", "",
           "| algorithm | ms per iteration | objective ms | overhead ms | overhead / objective | overhead in streaming "
           "passes | objective calls per iteration |",
           "| --- | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for r in sorted(res["rows"], key=lambda r: -r["multiple"]):
        out.append(f"| {r['algorithm']} | {r['iteration_s'] * 1e3:.2f} | {r['objective_iteration_s'] * 1e3:.3f} | "
                   f"{r['overhead_iteration_s'] * 1e3:.2f} | {r['multiple']:.1f}× | {r['passes']:.0f} | "
                   f"{r['calls_per_iteration']:.1f} |")
    return out + [""]


def _render_paper(rows: list[dict]) -> list[str]:
    out = ["## The paper's experiments", "",
           "`beetlebench run NAME --store FRESH.sqlite --no-progress` with the default local executor "
           "(a process pool over all cores, batches of 50 seeds), in a subprocess, on a fresh store.", "",
           "| experiment | wall time | result | load average before / after |", "| --- | ---: | --- | --- |"]
    for r in rows:
        out.append(f"| {r['experiment']} | {r['wall_s']:.1f} s | {r['summary']} | {r['load_before']} / "
                   f"{r['load_after']} |")
    return out + ["", "Targets: paper-table2 (12,000 runs) under 3 minutes, paper-table3 (9,000 runs) under 2.", ""]


def plot(res: dict, path: Path) -> Path:
    """Time per run per iteration and peak memory against each size, log-log, one line per algorithm."""
    import matplotlib
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 6.5), layout="constrained")
    axes = fig.subplots(2, 3)
    for col, axis in enumerate(("R", "N", "D")):
        for algorithm in dict.fromkeys(r["algorithm"] for r in res["rows"]):
            pts = sorted((r[axis], r["per_run_iteration_s"], r["peak_mb"]) for r in res["rows"]
                         if r["algorithm"] == algorithm and r["axis"] == axis)
            x, t, mem = zip(*pts)
            e = res["exponents"][f"{algorithm}/{axis}"]
            axes[0, col].loglog(x, np.asarray(t) * 1e6, "o-", label=f"{algorithm} (batch time ∝ {axis}^{e['time']:.2f})")
            axes[1, col].loglog(x, mem, "s--", label=f"{algorithm} (∝ {axis}^{e['memory']:.2f})")
        axes[0, col].set_title(f"varying {axis}")
        axes[0, col].set_ylabel("µs per run per iteration")
        axes[1, col].set_ylabel("peak MB")
        axes[1, col].set_xlabel(axis)
        for ax in axes[:, col]:
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=8)
    fig.suptitle("DBO and AEDBO on f1: time per run per iteration and peak memory")
    path.parent.mkdir(parents=True, exist_ok=True)
    with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": "beetlebench"}):
        fig.savefig(path, metadata={"Date": None} if path.suffix == ".svg" else None)
    return path


def write(results: dict, out: Path = DEFAULT_OUT) -> list[Path]:
    """``index.md``, ``bench.json`` and (with scaling) ``scaling.png`` + ``scaling.svg`` into ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    figure = None
    if "scaling" in results:
        try:
            for suffix in ("png", "svg"):
                written.append(plot(results["scaling"], out / f"scaling.{suffix}"))
            figure = "scaling.png"
        except ImportError:
            print("beetlebench bench: matplotlib is not installed, so the scaling plot is not drawn", file=sys.stderr)
    (out / "bench.json").write_text(json.dumps(results, indent=1, default=float) + "\n")
    (out / "index.md").write_text(render(results, figure))
    return [out / "index.md", out / "bench.json"] + written
