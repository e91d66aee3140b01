"""L-BFGS-B multistart, driven from scipy (``scipy.optimize.minimize(method="L-BFGS-B")``).

Byrd, R. H., Lu, P., Nocedal, J. & Zhu, C. "A limited memory algorithm for bound constrained
optimization." SIAM Journal on Scientific Computing 16(5), 1190-1208 (1995); Zhu, C., Byrd, R. H.,
Lu, P. & Nocedal, J. "Algorithm 778: L-BFGS-B." ACM TOMS 23(4), 550-560 (1997). Library: SciPy
(``scipy.optimize.minimize``, method ``"L-BFGS-B"``), a dependency of beetlebench.

What runs is scipy's own ``minimize`` with scipy's defaults (``maxcor=10``, ``ftol=2.22e-9``,
``gtol=1e-5``, ``maxls=20``, ``maxfun=maxiter=15000``) and its own gradient: ``jac=None``, scipy's
forward differences with the absolute step ``eps=1e-8`` (L-BFGS-B's option), turned inward at the
upper bound by scipy. The box is L-BFGS-B's own (``bounds=Bounds(lower, upper)``: projected
gradient, every iterate feasible, finite-difference steps kept in the box), so every point lies in
the box (``in_bounds``). Multistart: when ``minimize`` returns (converged, its ``maxfun``/``maxiter``,
or an abnormal line search, as on +inf values) the run starts again from a new point uniform in the
box, until its budget is spent; ``restarts`` counts them. The first starts are the harness's starting
points (``minimize(initial=...)``: ``accepts_initial``), the others are drawn from the run's own
generator.

Batching. ``minimize`` is a blocking loop that calls the objective, so each run's ``minimize`` runs as
a coroutine, a greenlet of its own (``greenlet``, the coroutines gevent runs on; they switch with
scipy's C and Fortran frames on the stack), and its objective hands its points to the harness and
waits (the design of Nevergrad's "recast" optimizers, without their threads; :class:`Coroutine` is
that machinery, which the global optimizers of :mod:`optimizers.adapters.scipy_global` share). Every
step, each run's latest request is served from one ``ctx.evaluate`` call over all runs: a function
value (1 point) or, through scipy's ``workers`` option (scipy >= 1.16: ``workers(fun, points)``
evaluates a finite-difference stencil), the D points of a gradient. Runs are resumed one after another
in the harness's own thread (a switch into the run's greenlet with its values, back at its next
request: a microsecond, where a hand-off between threads costs an OS thread switch each way), so the
numbers do not depend on any scheduling. Every point scipy evaluates is charged (scipy's own ``nfev``
counts the same points); points scipy caches are not evaluated again. With scipy < 1.16 each stencil
point is its own request (the same points and numbers, more steps).

Budget. ``evaluations()`` is ``(1, 1)``: ``init`` evaluates every run's ``f(x0)``; a step serves one
request (1 or D points), so the schedule's ``T`` is the evaluation budget and the loop ends when every
run is exhausted. A request larger than what the run has left is cut to what is left (the context
charges those points) and the run is over: its coroutine is ended. Values the context turns to +inf
(NaN objectives) are handed to scipy as +inf. What the adapter changes: when the current iterate's
value is +inf, scipy's finite differences give a NaN gradient and its line search then asks for
points with NaN coordinates until it gives up (``ABNORMAL`` after ``maxls`` tries); the adapter ends
that start at the first such request instead (it is not evaluated, nor charged) and restarts, so
every evaluated point is a finite point of the box.
"""

from __future__ import annotations

import dataclasses
import functools
import warnings
import weakref

import numpy as np

from optimizers.adapters.base import (AskTell, evaluate_requests, implementation_version, library_label, remaining,
                                      require, uniform_in_box)
from optimizers.registry import register


class _Stop(BaseException):
    """Thrown into a run's coroutine to end it (the run is over, or the state was dropped)."""


class _Broken(Exception):
    """Raised inside a run's objective when scipy asks for a point with a non-finite coordinate: that
    start is over (the run restarts), nothing is evaluated or charged."""


_RETURNED = "returned"  # the coroutine's last message when scipy's call returned (the run is over)


class _Run:
    """One run's coroutine: a greenlet running ``work(run)``, a blocking scipy call whose objective calls
    :meth:`ask`. :meth:`resume` runs it up to its next message: a request ``(start, X)``, ``None`` when
    scipy raised (``error`` holds it) or :data:`_RETURNED` when scipy's call returned by itself."""

    def __init__(self, work):
        import greenlet

        self.starts = 0  # starts the coroutine has made (it counts them)
        self.start = 0  # the start of the latest request the harness took
        self.error: BaseException | None = None
        self.over = False
        self.cut = False
        self.coroutine = greenlet.greenlet(functools.partial(_main, work, self))

    def ask(self, X: np.ndarray) -> np.ndarray:
        """In the coroutine: hand the points ``X`` (k >= 1, D), float, to the harness and wait for their
        values (a list of k floats)."""
        return self.coroutine.parent.switch((self.starts, X))

    def resume(self, values=None):
        """Run the coroutine to its next message, handing it ``values``, those of its latest request
        (None: it has made none)."""
        return self.coroutine.switch() if values is None else self.coroutine.switch(values)

    def stop(self) -> None:
        """End the coroutine (suspended in :meth:`ask`, or not started)."""
        import greenlet

        self.over = True
        if self.coroutine:  # started and not dead
            try:
                self.coroutine.throw(_Stop)
            except greenlet.error:  # dropped in another thread than its own: greenlet unwinds it there
                pass


def _main(work, run: _Run):
    try:
        work(run)
    except _Stop:
        return None
    except BaseException as exc:  # handed to the harness at its next resume
        run.error = exc
        return None
    return _RETURNED


def _stop_all(runs) -> None:
    for run in runs:
        run.stop()


@dataclasses.dataclass(frozen=True)
class Coroutine(AskTell):
    """Base of the scipy adapters: each run's blocking scipy call as a coroutine (see the module docstring).

    A subclass implements :meth:`_work`, the scipy call of one run, whose objective is ``run.ask``.
    ``evaluations()`` is ``(1, 1)``: ``init`` serves every run's first request, each step one request.
    """

    version = implementation_version("1", "scipy")
    library = library_label("scipy")
    evaluates_at_init = True

    def require_libraries(self) -> None:
        require("scipy.optimize", type(self).implementation, "scipy")
        require("greenlet", type(self).implementation, "greenlet")

    def evaluations(self, pop_size: int) -> tuple[int, int]:
        return 1, 1

    def _work(self, run: _Run, *, rng: np.random.Generator, lower: np.ndarray, upper: np.ndarray,
              budget: int | None, starts: list) -> None:
        """The run's scipy call (in its coroutine): ``rng`` its generator, ``budget`` the run's
        evaluations (None: no evaluation budget), ``starts`` the harness's starting points for it."""
        raise NotImplementedError

    def _start(self, ctx, r: int, seeds) -> _Run:
        work = functools.partial(self._work, rng=np.random.default_rng(int(seeds[0])), lower=ctx.lower.copy(),
                                 upper=ctx.upper.copy(),
                                 budget=None if ctx.max_evals is None else int(ctx.max_evals),
                                 starts=[] if ctx.initial is None else list(ctx.initial[r]))
        return _Run(work)

    def _closer(self, state):
        return weakref.finalize(state, _stop_all, list(state.runs))

    def init(self, ctx):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return super().init(ctx)

    def step(self, ctx, state):
        """One request of every run whose scipy call goes on (once all have returned the harness ends the
        schedule: :meth:`~optimizers.base.Optimizer.over`); scipy's warnings silenced once for the whole
        step, the runs' turns included."""
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self._generation(ctx, state)
        return state

    def _generation(self, ctx, state):
        """AskTell's generation with each run's turn inlined: one point per run and step is the usual
        request here, so what the harness adds to scipy's own loop is this per-run work. A run whose
        request was cut (the budget, or the target reached mid-request) or that has nothing left is
        ended (its coroutine is told nothing); every other run gets its values and runs to its next
        request."""
        asked = state.asked
        F, charged = evaluate_requests(ctx, asked)
        values = None if F is None else F.tolist()
        left = remaining(ctx).tolist()
        for r, run in enumerate(state.runs):
            if run.over:
                continue
            request = asked[r]
            if request is not None and (run.cut or charged[r] != len(request)) or left[r] == 0:
                run.stop()
                asked[r] = None
            else:
                asked[r] = self._ask(run, left[r], None if request is None else values[r][: len(request)])
                if run.start > 1:
                    state.restarts[r] = run.start - 1
            if run.over:
                state.finished[r] = True

    def _ask(self, run: _Run, left: int, values=None):
        """The run's next request (at most ``left`` points: a longer one is cut and the run is over), its
        coroutine resumed with ``values``; None once scipy's call has returned."""
        if run.over:
            return None
        message = run.resume(values)
        if message is None or message is _RETURNED:
            run.over = True
            if message is None:
                raise RuntimeError(f"scipy's {type(self).implementation} failed: {type(run.error).__name__}: "
                                   f"{run.error}") from run.error
            return None
        run.start, X = message
        if len(X) > left:
            X, run.cut = X[:left], True
        return X

    def _exhausted(self, run: _Run) -> None:
        run.stop()


def _batched_differences() -> bool:
    """scipy >= 1.16 takes ``workers`` for L-BFGS-B's finite differences."""
    import scipy

    major, minor = (int(p) for p in scipy.__version__.split(".")[:2])
    return (major, minor) >= (1, 16)


@dataclasses.dataclass(frozen=True)
class LBFGSB(Coroutine):
    """L-BFGS-B (Byrd, Lu, Nocedal & Zhu 1995) from scipy, restarted from uniform points until the budget
    is spent; one scipy ``minimize`` per run, each a coroutine (see the module docstring).

    Parameters (scipy's ``minimize(method="L-BFGS-B")`` options, with scipy's defaults)
    ----------
    maxcor : int
        Number of correction pairs of the limited-memory matrix (10).
    ftol : float
        Stop when the relative reduction of f is at most ``ftol`` (2.220446049250313e-09, i.e.
        ``factr = 1e7``).
    gtol : float
        Stop when the largest projected gradient component is at most ``gtol`` (1e-5).
    eps : float
        Absolute step of the forward-difference gradient (1e-8).
    maxfun, maxiter : int
        Per start (15000 each): a start that hits either ends and the run restarts.
    maxls : int
        Line-search steps per iteration (20).
    """

    maxcor: int = 10
    ftol: float = 2.2204460492503131e-09
    gtol: float = 1e-5
    eps: float = 1e-8
    maxfun: int = 15000
    maxiter: int = 15000
    maxls: int = 20

    accepts_initial = True

    def __post_init__(self):
        for name in ("maxcor", "maxfun", "maxiter", "maxls"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{name} must be a positive integer, got {value!r}")
        for name in ("ftol", "gtol", "eps"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not value > 0:
                raise ValueError(f"{name} must be positive, got {value!r}")

    def _work(self, run: _Run, *, rng, lower, upper, budget, starts) -> None:
        """scipy's L-BFGS-B from one start after another until the coroutine is ended."""
        from scipy.optimize import Bounds, minimize

        def ask(X):
            if not np.isfinite(X).all():
                raise _Broken
            return run.ask(X)

        def fun(x):
            return float(ask(np.array(x, dtype=float)[None])[0])

        options = dict(maxcor=self.maxcor, ftol=self.ftol, gtol=self.gtol, eps=self.eps, maxfun=self.maxfun,
                       maxiter=self.maxiter, maxls=self.maxls)
        if _batched_differences():
            options["workers"] = lambda _fun, points: ask(np.array(list(points), dtype=float))
        box = Bounds(lower, upper)
        while True:
            x0 = starts.pop(0) if starts else uniform_in_box(rng, lower, upper)
            run.starts += 1
            try:
                minimize(fun, x0, method="L-BFGS-B", bounds=box, options=options)
            except _Broken:
                pass


register("L-BFGS-B", LBFGSB)
