"""The ask/tell machinery the library adapters share: one library instance per run, one evaluation per step.

A library optimizer (pycma's ``CMAEvolutionStrategy``, a Nevergrad optimizer, scipy's L-BFGS-B) runs
one instance per run of the batch. Every step of the harness loop

1. evaluates what each run's instance asked for at the end of the previous step, all runs together in
   one ``ctx.evaluate`` call of shape ``(R, n, D)`` (``n`` the largest request; the shorter requests
   are masked with ``where``, so each run is charged what it asked and nothing else);
2. for each run in turn, tells its instance the values (when every asked point was charged) and asks
   it for the next points: at most what the run has left of its evaluation budget
   (``ctx.max_evals - ctx.evals``); a run with nothing left, or whose instance has finished, asks
   nothing and is charged nothing.

Telling and asking one run happen back to back inside :meth:`AskTell._window`, so a library that
keeps global state (NumPy's global random stream: Nevergrad), computes in a background thread
(Nevergrad's recast optimizers) or in a coroutine (scipy's optimisers: L-BFGS-B, DIRECT and the other
global ones, :mod:`optimizers.adapters.scipy`) does all of that run's work there, before the next run's.

Seeding. ``init`` draws two integers in ``[0, 2**32)`` per run from ``ctx.rng`` (the same for every
run, whatever else is in the batch): the seed of the run's library random stream, and a seed for a
private copy of NumPy's global stream where a library uses that. Seed 17 therefore gives the same
bits alone or in a batch of 100.

Budget. An adapter's :meth:`~optimizers.base.Optimizer.evaluations` declares ``(at init, the least
per step)``; the per-step figure is a lower bound (pycma's default population depends on the
dimension, which :func:`harness.run.loop.schedule` does not see, and restarts grow it), so
``variable_cost`` is set and the schedule ``T`` is long enough for the whole budget: the loop ends
when every run is exhausted, the trace is padded after that. A point the context refuses (a run that
reached ``stop_at`` mid-request) is withheld from the library, and that run is over.

Libraries are imported by :meth:`~optimizers.base.Optimizer.require_libraries`, which the harness calls
before it runs an adapter (and ``init`` calls again), never when :mod:`optimizers` is imported or an
adapter is built: an experiment that names CMA-ES loads, and its committed runs are read and reported,
without pycma. A missing library is a :class:`MissingLibraryError` with the install hint.
"""

from __future__ import annotations

import contextlib
import dataclasses
import importlib
import warnings
from importlib import metadata
from typing import Any, ClassVar

import numpy as np

from optimizers.base import Optimizer

INSTALL_HINT = "pip install 'beetlebench[baselines]'"
SEED_BOUND = 2**32  # library seeds are drawn in [0, 2**32): what numpy.random.RandomState accepts


class MissingLibraryError(ImportError):
    """A baseline's library is not installed (the message carries the install hint)."""


def require(module: str, who: str, distribution: str | None = None):
    """``import module``, or a one-line :class:`MissingLibraryError` naming ``who`` and the install hint.

    NumPy's global random stream is left as it was (importing nevergrad draws from it)."""
    state = np.random.get_state()
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise MissingLibraryError(f"{who} needs {distribution or module}, which is not installed: "
                                  f"{INSTALL_HINT}") from exc
    finally:
        np.random.set_state(state)


def library_version(distribution: str) -> str | None:
    """The installed version of ``distribution`` (from its metadata, without importing it), or None."""
    try:
        return metadata.version(distribution)
    except metadata.PackageNotFoundError:
        return None


def library_label(distribution: str) -> str:
    """``"cma 4.6.0"``, or ``"cma (not installed)"``: what ``beetlebench list`` shows."""
    version = library_version(distribution)
    return f"{distribution} {version}" if version else f"{distribution} (not installed)"


def implementation_version(own: str, *distributions: str) -> str:
    """The ``version`` of an adapter (part of every run key): ours and the libraries', so stored runs of
    one library version are never reused for another (``"1+cma-4.6.0"``)."""
    return "+".join([own, *(f"{d}-{library_version(d) or 'missing'}" for d in distributions)])


@dataclasses.dataclass
class AskTellState:
    """The batch of library instances, one per run, and what each asked for last.

    ``runs[r]`` is the adapter's handle of run r; ``asked[r]`` the points ``(k, D)`` it asked for (None:
    nothing); ``restarts`` (R,) the restarts each run has made (IPOP-CMA-ES, L-BFGS-B multistart);
    ``finished`` (R,) the runs whose instance is over (stopped without a restart left, or cut).
    """

    runs: list
    asked: list
    restarts: np.ndarray
    finished: np.ndarray
    closer: Any = None  # ends the runs' coroutines when the state is dropped (scipy's optimisers)


@dataclasses.dataclass(frozen=True)
class AskTell(Optimizer):
    """Base of the library adapters: subclasses build one handle per run and ask and tell it.

    Subclasses implement :meth:`~optimizers.base.Optimizer.require_libraries` (import the library with
    :func:`require`, or raise the install hint), :meth:`_start` (a run's handle from its two seeds),
    :meth:`_ask` and :meth:`_tell`; they may wrap each run's turn in :meth:`_window`.
    """

    kind: ClassVar[str] = "baseline"
    variable_cost: ClassVar[bool] = True
    #: The library behind it, as ``beetlebench list`` shows it ("cma 4.6.0").
    library: ClassVar[str] = ""
    #: init evaluates the first request (its size is fixed and declared by ``evaluations``).
    evaluates_at_init: ClassVar[bool] = False

    # -- what a subclass provides ------------------------------------------------------------------

    def _start(self, ctx, r: int, seeds: np.ndarray) -> Any:
        """The handle of run ``r`` (a library instance and its bookkeeping), from its seeds (2,)."""
        raise NotImplementedError

    def _ask(self, handle, left: int) -> np.ndarray | None:
        """At most ``left`` points ``(k, D)`` for run ``handle`` to evaluate next, or None (nothing)."""
        raise NotImplementedError

    def _tell(self, handle, X: np.ndarray, F: np.ndarray, complete: bool) -> None:
        """The values ``F`` (k,) of the points ``X`` it asked for; ``complete`` is False when the context
        refused some (the run is then over: the library is told nothing)."""
        raise NotImplementedError

    def _exhausted(self, handle) -> None:
        """Run ``handle`` has nothing left to spend (its budget, or the target reached): it asks nothing more."""

    def _restarts(self, handle) -> int:
        return 0

    def _finished(self, handle) -> bool:
        return False

    @contextlib.contextmanager
    def _window(self, state: AskTellState, r: int):
        """Wraps run ``r``'s turn (tell, then ask); the library's warnings are silenced there (they would
        repeat once per run: pycma's non-finite values, Nevergrad's converged sub-optimizers)."""
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            yield

    def _closer(self, state: AskTellState):
        """Something that ends the runs' background work (coroutines) when ``state`` is dropped (a ``weakref.finalize``)."""
        return None

    # -- the loop ------------------------------------------------------------------------------------

    def init(self, ctx) -> AskTellState:
        self.require_libraries()  # the handles import the library: a missing one is the install hint here too
        seeds = ctx.rng.integers(0, SEED_BOUND, 2)  # (R, 2), per run and batch-independent
        runs = [self._start(ctx, r, seeds[r]) for r in range(ctx.n_runs)]
        R = ctx.n_runs
        state = AskTellState(runs, [None] * R, np.zeros(R, dtype=np.int64), np.zeros(R, dtype=bool))
        state.closer = self._closer(state)
        left = remaining(ctx)
        for r in range(R):
            with self._window(state, r):
                state.asked[r] = self._checked(ctx, self._next(runs[r], int(left[r])))
        if self.evaluates_at_init:
            self._generation(ctx, state)
        return state

    def step(self, ctx, state: AskTellState) -> AskTellState:
        self._generation(ctx, state)
        return state

    def over(self, state: AskTellState) -> bool:
        """Every instance has finished and nothing it asked for is pending (pycma's final mean is asked
        by an instance that has just finished: it is evaluated first)."""
        return bool(state.finished.all()) and all(a is None for a in state.asked)

    def _generation(self, ctx, state: AskTellState) -> None:
        """Evaluate every run's request in one call, then tell each run and ask it again."""
        asked = state.asked
        F, charged = evaluate_requests(ctx, asked)
        left = remaining(ctx).tolist()
        for r, handle in enumerate(state.runs):
            with self._window(state, r):
                if asked[r] is not None:
                    k = len(asked[r])
                    self._tell(handle, asked[r], F[r, :k], complete=charged[r] == k)
                nxt = self._next(handle, left[r])
            asked[r] = self._checked(ctx, nxt)
            state.restarts[r] = self._restarts(handle)
            state.finished[r] = self._finished(handle)

    def _next(self, handle, left: int):
        if left > 0:
            return self._ask(handle, left)
        self._exhausted(handle)
        return None

    @staticmethod
    def _checked(ctx, points) -> np.ndarray | None:
        if points is None:
            return None
        points = np.asarray(points, dtype=float).reshape(-1, ctx.dim)
        return points if len(points) else None


def remaining(ctx) -> np.ndarray:
    """(R,) evaluations each run may still be charged: its budget left (0 once exhausted or at the
    target it stops at); a large number when there is no evaluation budget."""
    if ctx.max_evals is None:
        left = np.full(ctx.n_runs, np.iinfo(np.int64).max // 4, dtype=np.int64)
    else:
        left = np.maximum(ctx.max_evals - ctx.evals, 0)
    return left if ctx.stop_at is None else np.where(ctx.best_f <= ctx.stop_at, 0, left)


def evaluate_requests(ctx, asked: list) -> tuple[np.ndarray | None, list]:
    """Every run's request ``asked[r]`` (k_r, D), or None, evaluated in one ``ctx.evaluate`` call of shape
    ``(R, max k_r, D)``: ``(F (R, n) or None when nobody asked, charged: the points charged per run)``.

    The rows nobody asked for hold the box's centre and are masked (never charged; a problem that is
    not pointwise still sees them)."""
    sizes = [0 if a is None else len(a) for a in asked]
    n = max(sizes, default=0)
    if not n:
        return None, [0] * len(asked)
    if min(sizes) == n:  # every run asked for n points (the usual case): one copy, no mask
        X, where = np.concatenate(asked, dtype=float).reshape(len(asked), n, ctx.dim), None
    else:
        X, where = np.empty((len(asked), n, ctx.dim)), np.arange(n) < np.array(sizes)[:, None]
        X[...] = ctx.clip(0.5 * (ctx.lower + ctx.upper))
        for a, k, row in zip(asked, sizes, X):
            if k:
                row[:k] = a
    before = ctx.evals.copy()
    F = ctx.evaluate(X, where=where)
    return F, (ctx.evals - before).tolist()


def uniform_in_box(rng: np.random.Generator, lower, upper) -> np.ndarray:
    """A point uniform in the box ``[lower, upper)`` from a run's own generator."""
    return lower + (upper - lower) * rng.random(np.shape(lower))


class GlobalStream:
    """A private NumPy global random stream for one run, for libraries that draw from ``np.random`` directly
    (Nevergrad in places, the pycma ``fmin`` it drives).

    :meth:`inside` points ``numpy.random``'s functions (``np.random.randn``, ``np.random.seed``, ...,
    bound methods of the global ``RandomState``) and ``numpy.random.mtrand._rand`` (what
    ``check_random_state(None)`` returns, as in scikit-learn and scipy) at the run's own ``RandomState``,
    and back after. Swapping the references is cheap (a few microseconds); copying the Mersenne Twister's
    state in and out (``np.random.set_state``) costs some 50 µs a call. Code that bound a function at
    import (``from numpy.random import randn``) would still reach the real global stream: the tests check
    that it is never touched.
    """

    def __init__(self, seed: int):
        self.random_state = np.random.RandomState(int(seed))
        self._mine = {name: getattr(self.random_state, name) for name in _GLOBAL_FUNCTIONS}

    @contextlib.contextmanager
    def inside(self):
        modules = (np.random, np.random.mtrand)
        outer = [{name: getattr(m, name) for name in _GLOBAL_FUNCTIONS} for m in modules]
        outer_rand = np.random.mtrand._rand
        for module in modules:
            for name, fn in self._mine.items():
                setattr(module, name, fn)
        np.random.mtrand._rand = self.random_state
        try:
            yield
        finally:
            for module, saved in zip(modules, outer):
                for name, fn in saved.items():
                    setattr(module, name, fn)
            np.random.mtrand._rand = outer_rand


#: numpy.random's functions that draw from (or reseed) the global RandomState.
_GLOBAL_FUNCTIONS = tuple(name for name, fn in vars(np.random).items()
                          if getattr(fn, "__self__", None) is np.random.mtrand._rand)
