"""CMA-ES and IPOP-CMA-ES, driven from pycma (``cma.CMAEvolutionStrategy``) through ask/tell.

Hansen, N. & Ostermeier, A. "Completely derandomized self-adaptation in evolution strategies."
Evolutionary Computation 9(2), 159-195 (2001); Hansen, N. "The CMA Evolution Strategy: A Tutorial."
arXiv:1604.00772 (2016). IPOP: Auger, A. & Hansen, N. "A restart CMA evolution strategy with
increasing population size." IEEE CEC 2005, 1769-1776. Library: pycma (github.com/CMA-ES/pycma,
``pip install cma``), Hansen, Akimoto & Baudis.

What runs is pycma's own algorithm with pycma's own defaults (population ``4 + floor(3 ln D)``,
recombination weights, active covariance update, step-size adaptation, every stopping criterion:
``tolfun``, ``tolx``, ``tolstagnation``, ``maxiter``, ...), one ``CMAEvolutionStrategy`` per run, driven
as ``cma.fmin2`` drives it (``while not es.stop(): X = es.ask(); es.tell(X, f(X))``, then the final
mean evaluated, ``eval_final_mean``). IPOP-CMA-ES is ``cma.fmin2(..., restarts=9, incpopsize=2)``
with ``x0`` a callable: when a run stops, it restarts from a new uniform point with its population
doubled (``popsize = incpopsize * es.sp.popsize``, as fmin2 does), at most ``restarts`` times.

What the adapter chooses (pycma leaves it to the caller):

- ``x0`` (``x0 = "uniform"``, the default): uniform in the box, drawn from the run's own generator, at
  the start and at each restart (pycma's fmin2: "to restart from different points (recommended), pass
  x0 as a callable"). ``x0 = "centre"`` is COCO's convention (its example experiment calls
  ``cma.fmin2(problem, problem.initial_solution_proposal, 2, ...)``; cocoex's
  ``Problem.initial_solution_proposal``): the box centre at the start, and at each restart a point
  drawn coordinate-wise as the mean of two uniforms in the box (a triangular law peaked at the
  centre). On the classical functions, whose optimum is the origin, a centre start is a centre bias,
  so it is not the default; docs/bbob.md gives its measured difference on BBOB. When the harness
  hands starting points (``minimize(initial=...)``), the first is the first run's ``x0`` (the harness
  evaluates it before ``init``: CMA-ES never evaluates its mean before it stops).
- ``sigma0``: ``sigma0 * (upper - lower)``, default a quarter of the box width (pycma's fmin2
  docstring: "sigma0 should be about 1/4th of the search domain width"; 2.5 on BBOB's [-5, 5], where
  COCO's example takes 2, ``sigma0 = 0.2``). A box with unequal widths passes ``sigma0`` with pycma's
  ``CMA_stds = upper - lower`` (per-coordinate multipliers).
- Bounds: pycma's ``bounds=[lower, upper]`` option with its default ``BoundaryHandler``,
  ``BoundTransform`` (a piecewise quadratic-linear map of the search space into the box): every point
  ``ask`` returns lies in the box (``in_bounds``), and ``tell`` takes it back.
- Seeding: pycma's ``randn`` option (the documented way to give an instance its own normals) is the
  run's ``numpy.random.Generator`` (PCG64, seeded from ``ctx.rng``), with ``seed=nan`` ("do
  nothing"): pycma never touches NumPy's global stream.
- Quiet: ``verbose=-9``, ``verb_log=0`` (no ``outcmaes/`` files), ``verb_disp=0``; pycma's warnings
  (non-finite values told) are silenced.

The budget. A run is never asked more than it has left: the last generation is ``es.ask(left)``,
evaluated, and the run is then exhausted (its partial generation is not told). Points the context
turns to +inf (NaN objectives) are told as +inf, which pycma ranks last. ``evaluations()`` declares
``(0, popsize or 4)``: nothing at ``init`` (pycma evaluates nothing before its first generation),
and at least 4 per step (pycma's smallest default population, D = 1); the schedule's ``T`` is then
long enough for any budget. Plain CMA-ES that stops before its budget is spent evaluates its final
mean and then idles (charged nothing): the budget is spent exactly only with restarts left.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from optimizers.adapters.base import AskTell, implementation_version, library_label, require, uniform_in_box
from optimizers.base import KEYED_WHEN_SET
from optimizers.registry import register

#: Where a run starts (and restarts): ``x0``'s values.
STARTS = ("uniform", "centre")
#: Options the adapter sets itself (bounds, seeding, quiet); ``options`` may not override them.
OWN_OPTIONS = frozenset({"bounds", "randn", "seed", "popsize", "verbose", "verb_log", "verb_disp", "CMA_stds"})


class _Run:
    """One run's pycma instance and its restart bookkeeping."""

    def __init__(self, rng, lower, upper):
        self.rng, self.lower, self.upper = rng, lower, upper
        self.es = None
        self.popsize = None  # λ of the current instance
        self.irun = 0  # restarts made
        self.pending = None  # the asked list of the current instance (pycma wants these very arrays back)
        self.full = False  # the pending ask is a whole generation
        self.mean = None  # the final mean of a stopped instance, to be evaluated first in the next request
        self.mean_asked = False
        self.stops: list[dict] = []  # pycma's stop() of every instance that stopped


@dataclasses.dataclass(frozen=True)
class CMAES(AskTell):
    """CMA-ES (Hansen & Ostermeier 2001; the 2016 tutorial's defaults) from pycma, one instance per run.

    Parameters
    ----------
    popsize : int or None
        λ, pycma's ``popsize`` option; None (default) is pycma's ``4 + floor(3 ln D)``. The harness's
        ``pop_size`` is not used (an experiment's ``pop_size = 30`` is the swarms' N, not CMA-ES's λ):
        set ``popsize`` in the algorithm's ``params`` to change λ.
    sigma0 : float
        Initial step size as a fraction of the box width (0.25: pycma's fmin2 recommendation; COCO's
        example experiment on BBOB's [-5, 5]: 0.2).
    restarts : int
        IPOP restarts when an instance stops (0: plain CMA-ES; IPOP-CMA-ES: 9, pycma's
        ``restarts=True`` default); each doubles the population (``incpopsize``).
    incpopsize : float
        Population multiplier per restart (2, pycma's fmin2 default; Auger & Hansen 2005).
    eval_final_mean : bool
        Evaluate the final mean when an instance stops (True, pycma's option default, as fmin2 does).
    options : dict or None
        Further pycma options (``{"CMA_active": False}``), passed as given; the ones listed in
        ``OWN_OPTIONS`` are the adapter's.
    x0 : str
        Where a run starts and restarts: ``"uniform"`` (default) uniform in the box; ``"centre"``
        COCO's ``initial_solution_proposal``, the box centre, then at each restart the mean of two
        uniform points per coordinate. In a run's key only when not the default.
    """

    popsize: int | None = None
    sigma0: float = 0.25
    restarts: int = 0
    incpopsize: float = 2.0
    eval_final_mean: bool = True
    options: dict | None = None
    x0: str = dataclasses.field(default="uniform", metadata=KEYED_WHEN_SET)

    version = implementation_version("1", "cma")
    library = library_label("cma")

    def __post_init__(self):
        if self.popsize is not None and (isinstance(self.popsize, bool) or not isinstance(self.popsize, int)
                                         or self.popsize < 2):
            raise ValueError(f"popsize must be None (pycma's default) or an integer >= 2, got {self.popsize!r}")
        if not (isinstance(self.sigma0, (int, float)) and self.sigma0 > 0 and math.isfinite(self.sigma0)):
            raise ValueError(f"sigma0 (a fraction of the box width) must be positive, got {self.sigma0!r}")
        if isinstance(self.restarts, bool) or not isinstance(self.restarts, int) or self.restarts < 0:
            raise ValueError(f"restarts must be a non-negative integer, got {self.restarts!r}")
        if not (isinstance(self.incpopsize, (int, float)) and self.incpopsize >= 1):
            raise ValueError(f"incpopsize must be >= 1, got {self.incpopsize!r}")
        if self.x0 not in STARTS:
            raise ValueError(f"x0 must be one of {', '.join(map(repr, STARTS))}, got {self.x0!r}")
        if self.options is not None:
            if not isinstance(self.options, dict):
                raise ValueError(f"options must be a dict of pycma options, got {self.options!r}")
            own = sorted(OWN_OPTIONS & set(self.options))
            if own:
                raise ValueError(f"options {', '.join(own)} are set by the adapter (bounds, seeding, popsize)")

    def require_libraries(self) -> None:
        require("cma", type(self).implementation, "pycma (cma)")

    def evaluations(self, pop_size: int) -> tuple[int, int]:
        return 0, self.popsize or 4

    # -- a run ----------------------------------------------------------------------------------------

    def _start(self, ctx, r: int, seeds) -> _Run:
        run = _Run(np.random.Generator(np.random.PCG64(int(seeds[0]))), ctx.lower, ctx.upper)
        x0 = ctx.initial[r, 0] if ctx.initial is not None else self._x0(run, restart=False)
        self._new_instance(run, x0, self.popsize)
        return run

    def _x0(self, run: _Run, restart: bool) -> np.ndarray:
        """Where a run's instance starts: uniform in the box, or COCO's proposal (the centre first, then
        coordinate-wise the mean of two uniform points: cocoex's ``initial_solution_proposal``)."""
        if self.x0 == "uniform":
            return uniform_in_box(run.rng, run.lower, run.upper)
        if not restart:
            return 0.5 * (run.lower + run.upper)
        return 0.5 * (uniform_in_box(run.rng, run.lower, run.upper) + uniform_in_box(run.rng, run.lower, run.upper))

    def _new_instance(self, run: _Run, x0, popsize) -> None:
        import cma

        widths = run.upper - run.lower
        opts: dict[str, Any] = dict(self.options or {})
        opts.update(bounds=[run.lower, run.upper], randn=lambda *shape: run.rng.standard_normal(shape),
                    seed=np.nan, verbose=-9, verb_log=0, verb_disp=0)
        if popsize is not None:
            opts["popsize"] = popsize
        if np.all(widths == widths.flat[0]):
            sigma0 = self.sigma0 * float(widths.flat[0])
        else:
            sigma0 = self.sigma0
            opts["CMA_stds"] = widths
        run.es = cma.CMAEvolutionStrategy(np.asarray(x0, dtype=float), sigma0, opts)
        run.popsize = run.es.popsize

    def _ask(self, run: _Run, left: int):
        out = []
        run.mean_asked = False
        if run.mean is not None:
            out.append(run.mean)
            run.mean, run.mean_asked = None, True
            left -= 1
        run.pending = None
        if run.es is not None and left > 0:
            k = min(run.popsize, left)
            run.pending, run.full = run.es.ask(k), k == run.popsize
            out.extend(run.pending)
        return np.array(out) if out else None

    def _tell(self, run: _Run, X, F, complete: bool) -> None:
        if run.mean_asked:
            F = F[1:]
        if run.pending is None:
            return
        if not (complete and run.full):  # the budget (or the target) cut this generation: the run is over
            run.es, run.pending = None, None
            return
        es = run.es
        es.tell(run.pending, F.tolist())
        run.pending = None
        stop = es.stop()
        if not stop:
            return
        run.stops.append(dict(stop))
        if self.eval_final_mean:  # as fmin2: the mean, into the box as its candidates
            run.mean = es.to_phenotype(es.mean, copy=True, into_bounds=es.boundary_handler.repair,
                                       archive=es.sent_solutions)
        if run.irun < self.restarts:
            run.irun += 1
            popsize = int(self.incpopsize * es.sp.popsize)  # fmin2: opts['popsize'] = incpopsize * es.sp.popsize
            self._new_instance(run, self._x0(run, restart=True), popsize)
        else:
            run.es = None

    def _restarts(self, run: _Run) -> int:
        return run.irun

    def _finished(self, run: _Run) -> bool:
        return run.es is None and run.mean is None


register("CMA-ES", CMAES)
register("IPOP-CMA-ES", CMAES, restarts=9)
