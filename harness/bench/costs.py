"""Part 0: the named costs on this machine, which the notes explain the other parts by.

Per number (best of ``repeats`` calls, after a warm-up; the stream draws over enough calls to include
their block fills): a uniform and a normal from the per-run streams (the normals filled by the compiled ziggurat, beside NumPy's own ``standard_normal``), one
streaming pass ``c = a + b`` over an (R, N, D) array, an add, and the float64 transcendentals the
algorithms and functions call (exp, log, sin, cos, tan, pow: scalar libm below AVX512); and per
iteration, HHO's compiled in-place sweep at the centre size. Measured on every ``bench`` run, so the
report states this machine's figures, not another's.
"""

from __future__ import annotations

import math
import time

import numpy as np

import problems
from harness.bench.measure import streaming_pass
from harness.bench.settings import FULL, Settings
from harness.run.context import Context
from harness.run.streams import Streams
from optimizers.metaheuristics.hho import HHO, energy_factor

TRANSCENDENTALS = {"exp": np.exp, "log": np.log, "sin": np.sin, "cos": np.cos, "tan": np.tan,
                   "pow": lambda x: np.power(x, 1.5)}


def best_seconds(fn, repeats: int) -> float:
    """The least wall time of ``repeats`` calls of ``fn()``, after one call to warm it up."""
    fn()
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def hho_mid_run(R: int = 100, N: int = 30, D: int = 30, t: int = 250, T: int = 500):
    """``(hho, ctx, state, plan)``: HHO on f1 after ``t - 1`` iterations, with iteration t's plan, for a
    sweep to be timed on."""
    hho = HHO()
    ctx = Context(problems.get("f1", dim=D), range(R), N, T, check_bounds=True)
    state = hho.init(ctx)
    for ctx.t in range(1, t):
        state = hho.step(ctx, state)
    return hho, ctx, state, hho.plan(ctx, energy_factor(t - 1, T))


def hho_sweep_seconds(R: int, N: int, D: int, repeats: int) -> float:
    """One in-place HHO sweep (the compiled hawk-by-hawk update) from a mid-run state on f1."""
    hho, ctx, state, plan = hho_mid_run(R, N, D)
    return best_seconds(lambda: hho.in_place_sweep(ctx, state, plan), repeats)


def costs(settings: Settings = FULL, log=None) -> dict:
    """Nanoseconds per number of each named cost, and HHO's sweep in ms per iteration."""
    log = log or (lambda *_: None)
    R, N, D = settings.centre
    n = R * N * D
    repeats = max(3, settings.repeats * 3)
    streams = Streams(range(R))
    generator = np.random.default_rng(0)
    x = np.random.default_rng(1).uniform(0.1, 10.0, n)
    out = np.empty_like(x)
    calls = 50  # the streams fill blocks of 4,096 numbers per run: time enough calls to include the fills

    def drawn(draw):
        return best_seconds(lambda: [draw(N, D) for _ in range(calls)], repeats) / (calls * n)

    ns = {
        "uniform, per-run stream": drawn(streams.random),
        "normal, per-run stream (compiled ziggurat)": drawn(streams.normal),
        "normal, NumPy's Generator.standard_normal": best_seconds(lambda: generator.standard_normal(n), repeats) / n,
        "streaming pass c = a + b over (R, N, D)": streaming_pass(R, N, D, repeats) / n,
        "add": best_seconds(lambda: np.add(x, x, out=out), repeats) / n,
        **{name: best_seconds(lambda f=f: f(x), repeats) / n for name, f in TRANSCENDENTALS.items()},
    }
    ns = {name: seconds * 1e9 for name, seconds in ns.items()}
    for name, value in ns.items():
        log(f"  {name}: {value:.2f} ns per number")
    sweep = hho_sweep_seconds(R, N, D, repeats)
    log(f"  HHO's in-place sweep at R={R} N={N} D={D}: {sweep * 1e3:.2f} ms per iteration")
    return {"settings": {"R": R, "N": N, "D": D, "numbers": n, "repeats": repeats}, "ns_per_number": ns,
            "hho_sweep_ms": sweep * 1e3}
