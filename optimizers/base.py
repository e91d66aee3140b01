"""The optimizer contract: a small frozen dataclass with ``init`` and ``step``.

An optimizer never loops over runs or individuals: it works on arrays shaped
``(R, N, D)`` (runs, population, dimension) and talks to the outside world only
through the context the harness hands it (``harness.run.context.Context``):

- ``ctx.evaluate(X)`` — the only way to evaluate; ``X`` is ``(R, ..., D)``;
  returns ``(R, ...)``; counts evaluations per run and keeps the record of the
  best point found, so the harness never depends on an optimizer's bookkeeping.
  Points beyond a run's evaluation budget come back as ``+inf`` (never accepted).
- ``ctx.rng`` — per-run random streams: ``ctx.rng.random(n, d)`` is ``(R, n, d)``.
- ``ctx.clip(X)``, ``ctx.lower``, ``ctx.upper`` — the box, clamped lower then upper
  (MATLAB's ``Bounds``), so inverted boxes resolve to the upper value.
- ``ctx.t`` (1-based iteration inside ``step``), ``ctx.T`` (the iteration budget),
  ``ctx.pop_size``, ``ctx.n_runs``, ``ctx.dim``.
- ``ctx.initial_population(x)`` — the drawn initial population with the caller's
  starting points (``minimize(initial=...)``, a warm-started controller) in its first
  rows; ``x`` itself without them. An optimizer that calls it sets ``accepts_initial``.

Parameters are dataclass fields whose defaults are the original paper's. The
state between iterations is whatever the optimizer returns from ``init`` and
``step`` (usually a small dataclass of arrays), explicit as in evosax/optax.
"""

from __future__ import annotations

import dataclasses
from typing import Any, ClassVar

#: Field metadata of a parameter added after runs were stored under keys without it: it enters a run's
#: key only when set to another value than its default (which gives the numbers of the runs before it),
#: so adding it orphans no store. ``dataclasses.field(default=..., metadata=KEYED_WHEN_SET)``.
KEYED_WHEN_SET = {"keyed": "when set"}


@dataclasses.dataclass(frozen=True)
class Optimizer:
    """Base class of every solver the harness can run.

    Subclasses set ``version`` (bumped whenever the numbers it produces change:
    it is part of the key of every stored run) and ``kind``
    (``"metaheuristic"``, ``"baseline"`` for a library yardstick, or ``"exact"``), and implement :meth:`init`,
    :meth:`step` and :meth:`evaluations`.
    """

    kind: ClassVar[str] = "metaheuristic"
    version: ClassVar[str] = "1"
    #: Every point it evaluates lies in the box (False for HHO's unclipped dives).
    in_bounds: ClassVar[bool] = True
    #: Evaluations per iteration vary from run to run (HHO's dives); ``evaluations`` gives the minimum.
    variable_cost: ClassVar[bool] = False
    #: Its own stopping rules may end a run before the budget is spent (scipy's DIRECT, DE, ... with scipy's
    #: defaults); the run is then over and charged nothing more.
    ends_by_itself: ClassVar[bool] = False
    #: ``init`` places the context's starting points in its population (``ctx.initial_population``);
    #: for an optimizer that does not, the harness evaluates them before ``init`` instead.
    accepts_initial: ClassVar[bool] = False

    def init(self, ctx) -> Any:
        """Create and evaluate the initial population; return the state."""
        raise NotImplementedError

    def step(self, ctx, state) -> Any:
        """One iteration (``ctx.t`` = 1, 2, ..., ``ctx.T``); return the new state."""
        raise NotImplementedError

    def evaluations(self, pop_size: int) -> tuple[int, int]:
        """Evaluations per run ``(at initialisation, per iteration)``.

        For an algorithm whose cost per iteration varies (HHO's dives), the
        per-iteration figure is the minimum. The harness uses it to turn an
        evaluation budget into an iteration schedule ``T`` and the test suite
        checks it against what ``ctx.evaluate`` counted.
        """
        return pop_size, pop_size

    def unsupported_reason(self, problem) -> str | None:
        """Why this solver cannot run on ``problem``, in a few words (a clause the harness puts after the
        algorithm's and problem's names), or None when it can. Override this, not :meth:`supports`: the
        reason is what an experiment's summary and report print for a pair it does not plan (an exact solver
        on a problem without the optimal-control protocol, SHGO's simplicial sampling above D = 10), and
        what ``minimize`` raises on such a pair. None here: a metaheuristic runs on any box."""
        return None

    def supports(self, problem) -> bool:
        """Whether this solver can run on ``problem``: :meth:`unsupported_reason` gives no reason."""
        return self.unsupported_reason(problem) is None

    def over(self, state) -> bool:
        """Whether every run has ended by its own stopping rules (:attr:`ends_by_itself`): nothing more will be
        evaluated, so the harness ends the schedule there and the trace keeps the final record to its end,
        exactly what idling through the remaining iterations would leave. False here: a metaheuristic runs
        its whole schedule."""
        return False

    def require_libraries(self) -> None:
        """Import the libraries it runs on, or raise one line saying which is missing and how to install it.

        Building an optimizer never needs its library (parsing an experiment, its run keys, reports and
        leaderboards work without it); the harness calls this where runs are about to be made
        (``minimize``, ``harness.run.execute.run`` for every algorithm before it plans). Nothing here: the
        library adapters (:mod:`optimizers.adapters`) override it.
        """

    def params(self) -> dict[str, Any]:
        """The parameter values, as plain data (for reports and results)."""
        return {f.name: _plain(getattr(self, f.name)) for f in dataclasses.fields(self)}

    def key_params(self) -> dict[str, Any]:
        """The parameters in a run's key: :meth:`params` without a :data:`KEYED_WHEN_SET` one at its default."""
        return {f.name: _plain(getattr(self, f.name)) for f in dataclasses.fields(self)
                if not (f.metadata.get("keyed") == KEYED_WHEN_SET["keyed"] and getattr(self, f.name) == f.default)}


def _plain(value):
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    return value
