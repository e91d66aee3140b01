"""scipy's global optimisers as yardsticks: DIRECT, DIRECT-L, SHGO, dual annealing, differential evolution.

What runs is scipy's own function with scipy's defaults, one call per run, each a coroutine whose
objective hands one point at a time to the harness (:class:`optimizers.adapters.scipy.Coroutine`, the
machinery L-BFGS-B uses): every step evaluates each run's pending point, all runs in one
``ctx.evaluate`` call. Library: SciPy (``scipy.optimize``), a dependency of beetlebench, and greenlet.

- ``DIRECT`` — ``scipy.optimize.direct(locally_biased=False)``: Jones' original DIRECT (Jones, D. R.,
  Perttunen, C. D. & Stuckman, B. E. "Lipschitzian optimization without the Lipschitz constant."
  J. Optim. Theory Appl. 79(1), 157-181, 1993). ``DIRECT-L`` — ``locally_biased=True`` (scipy's
  default): Gablonsky, J. M. & Kelley, C. T. "A locally-biased form of the DIRECT algorithm."
  J. Global Optim. 21, 27-37 (2001). scipy's code is Gablonsky's DIRECT 2.0.4 Fortran, through f2c and
  NLopt's C (docs.scipy.org/doc/scipy/reference/generated/scipy.optimize.direct.html).
- ``SHGO`` — ``scipy.optimize.shgo`` (simplicial sampling, SLSQP local searches): Endres, S. C.,
  Sandrock, C. & Focke, W. W. "A simplicial homology algorithm for Lipschitz optimisation."
  J. Global Optim. 72, 181-217 (2018) (docs.scipy.org/.../scipy.optimize.shgo.html).
- ``dual-annealing`` — ``scipy.optimize.dual_annealing``: generalized simulated annealing (Tsallis, C.
  & Stariolo, D. A. "Generalized simulated annealing." Physica A 233, 395-406, 1996; Xiang, Y., Sun,
  D. Y., Fan, W. & Gong, X. G. Physics Letters A 233, 216-220, 1997) with L-BFGS-B local searches
  (docs.scipy.org/.../scipy.optimize.dual_annealing.html).
- ``scipy-DE`` — ``scipy.optimize.differential_evolution``: Storn, R. & Price, K. "Differential
  evolution - a simple and efficient heuristic for global optimization over continuous spaces."
  J. Global Optim. 11, 341-359 (1997); scipy's defaults are DE/best/1/bin with dithered F in [0.5, 1),
  CR = 0.7, a Latin-hypercube population of 15·D, ``updating='immediate'`` and a final L-BFGS-B polish
  (docs.scipy.org/.../scipy.optimize.differential_evolution.html). Nevergrad's ``DE`` is another
  variant (current-to-best, population 30).

Deterministic. DIRECT, DIRECT-L and SHGO (simplicial sampling) draw no random numbers: every seed of a
run on one problem gives the same run, bit for bit (on BBOB a seed is an instance, so the runs differ
by their instance). dual annealing and differential evolution take scipy's ``rng`` as the run's own
``numpy.random.Generator`` (PCG64 from the run's first library seed).

The budget. The harness's context charges every point and cuts at ``max_evals``; scipy's own limit is
set so that scipy stops near it: ``direct(maxfun=B)`` (checked once per iteration, so scipy may ask for
a few more; the context cuts them), ``dual_annealing(maxfun=B)``, ``shgo(options={"maxfev": B})``
(counted over its sampling points; its local searches add to them) and, for differential evolution,
which has no evaluation limit, ``maxiter = B // (popsize·D) - 1`` generations, so that its
``(maxiter + 1)·popsize·D`` evaluations stay within B and the polish spends what is left. Without an
evaluation budget scipy's own defaults stand (``direct``: ``maxfun = 1000·D``; DE ``maxiter = 1000``).
When scipy returns before the budget is spent (DIRECT's ``vol_tol``/``len_tol``, DE's ``tol``, SHGO's
end), the run is over: it asks nothing more and is charged nothing (no restart: a deterministic method
would repeat itself). With scipy's default ``vol_tol = 1e-16`` that happens early in DIRECT and
DIRECT-L (on BBOB D = 20, DIRECT-L returns after 460-850 of 20,000 evaluations); pass
``vol_tol=0, len_tol=0`` to spend the whole budget.

Not vectorised. scipy evaluates one point at a time in all five with their defaults: differential
evolution's ``vectorized=True`` (and ``workers``) force ``updating='deferred'``, another algorithm than
scipy's default, so they are not used. The batch is over runs, as for L-BFGS-B.

Bad input: a parameter scipy would refuse is refused when the adapter is built (one line naming it).
SHGO with simplicial sampling does not support a dimension above :data:`SHGO_MAX_DIM` (its start, the
``2**D + 1`` vertices of the hypercube's triangulation): ``SHGO.unsupported_reason`` says so, an
experiment leaves those problems out of its plan (and says so), ``minimize`` refuses them in one line.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from optimizers.adapters.scipy import Coroutine, _Run
from optimizers.registry import register

#: The largest dimension SHGO's simplicial sampling is run at (its start triangulates the hypercube:
#: ``2**D + 1`` vertices, each a Python object of scipy's ``Complex``; at D = 20 that is a million
#: vertices before the first evaluation counts against ``maxfev``).
SHGO_MAX_DIM = 10

#: differential_evolution's strategies by name (scipy's documentation of ``strategy``).
DE_STRATEGIES = ("best1bin", "best1exp", "rand1bin", "rand1exp", "rand2bin", "rand2exp", "randtobest1bin",
                 "randtobest1exp", "currenttobest1bin", "currenttobest1exp", "best2exp", "best2bin")


@dataclasses.dataclass(frozen=True)
class Global(Coroutine):
    """One scipy call per run, which ends the run when it returns (no restart)."""

    ends_by_itself = True


def _objective(run: _Run):
    """scipy's objective of one run: one point to the harness, its value back as a float."""
    return lambda x: float(run.ask(np.asarray(x, dtype=float)[None])[0])


def _check(name: str, value, *, integer: bool = False, low: float = 0.0, high: float = math.inf,
           open_low: bool = False) -> None:
    """A one-line ValueError unless ``value`` is a number (an integer with ``integer``) in its range."""
    number = (isinstance(value, int) if integer else isinstance(value, (int, float))) and not isinstance(value, bool)
    if not number or not (value > low if open_low else value >= low) or not value <= high:
        what = "an integer" if integer else "a number"
        side = "(" if open_low else "["
        raise ValueError(f"{name} must be {what} in {side}{low}, {high}], got {value!r}")


@dataclasses.dataclass(frozen=True)
class Direct(Global):
    """DIRECT (Jones et al. 1993) or DIRECT-L (Gablonsky & Kelley 2001): ``scipy.optimize.direct``.

    Parameters (scipy's, with scipy's defaults; see the module docstring for the budget)
    ----------
    locally_biased : bool
        False: Jones' original DIRECT (registered as ``DIRECT``); True: DIRECT-L (``DIRECT-L``, scipy's
        default).
    eps : float
        The ε of the potentially optimal hyperrectangles (1e-4, Jones' value).
    maxiter : int
        Iterations (1000).
    vol_tol : float
        Stop once the hyperrectangle of the best point has at most this fraction of the box's volume
        (1e-16).
    len_tol : float
        Stop once half its normalised diagonal (DIRECT) or longest side (DIRECT-L) is below this (1e-6).
    """

    locally_biased: bool = True
    eps: float = 1e-4
    maxiter: int = 1000
    vol_tol: float = 1e-16
    len_tol: float = 1e-6

    def __post_init__(self):
        if not isinstance(self.locally_biased, bool):
            raise ValueError(f"locally_biased must be true or false, got {self.locally_biased!r}")
        _check("eps", self.eps)
        _check("maxiter", self.maxiter, integer=True, low=1)
        _check("vol_tol", self.vol_tol, high=1.0)
        _check("len_tol", self.len_tol, high=1.0)

    def _work(self, run, *, rng, lower, upper, budget, starts) -> None:
        from scipy.optimize import Bounds, direct

        direct(_objective(run), Bounds(lower, upper), eps=self.eps, maxfun=budget, maxiter=self.maxiter,
               locally_biased=self.locally_biased, vol_tol=self.vol_tol, len_tol=self.len_tol)


@dataclasses.dataclass(frozen=True)
class SHGO(Global):
    """SHGO (Endres, Sandrock & Focke 2018): ``scipy.optimize.shgo`` with simplicial sampling.

    Parameters (scipy's, with scipy's defaults)
    ----------
    n : int
        Sampling points per iteration (100, which scipy's simplicial sampling replaces by ``2**D + 1``).
    sampling_method : str
        ``"simplicial"`` (scipy's default) or ``"halton"``/``"sobol"`` (quasi-random sequences that
        scipy seeds with 0 itself: deterministic too).
    """

    n: int = 100
    sampling_method: str = "simplicial"

    def __post_init__(self):
        _check("n", self.n, integer=True, low=1)
        if self.sampling_method not in ("simplicial", "halton", "sobol"):
            raise ValueError(f"sampling_method must be 'simplicial', 'halton' or 'sobol', got {self.sampling_method!r}")

    def unsupported_reason(self, problem) -> str | None:
        """Simplicial sampling above :data:`SHGO_MAX_DIM`: its start is the ``2**D + 1`` vertices of the
        hypercube's triangulation (an experiment plans no such run; ``minimize`` refuses it)."""
        if self.sampling_method == "simplicial" and problem.dim > SHGO_MAX_DIM:
            return (f"its simplicial sampling starts from the 2**D + 1 = {2**problem.dim + 1:,} vertices of the "
                    f"hypercube at D = {problem.dim}; SHGO runs at D <= {SHGO_MAX_DIM} (or sampling_method = 'sobol')")
        return None

    def _work(self, run, *, rng, lower, upper, budget, starts) -> None:
        from scipy.optimize import Bounds, shgo

        options = {} if budget is None else {"maxfev": budget}
        shgo(_objective(run), Bounds(lower, upper), n=self.n, options=options,
             sampling_method=self.sampling_method)


@dataclasses.dataclass(frozen=True)
class DualAnnealing(Global):
    """Dual annealing (generalized simulated annealing, Tsallis & Stariolo 1996; Xiang et al. 1997, with
    L-BFGS-B local searches): ``scipy.optimize.dual_annealing``.

    Parameters (scipy's, with scipy's defaults)
    ----------
    maxiter : int
        Global iterations (1000).
    initial_temp : float
        Initial temperature (5230).
    restart_temp_ratio : float
        Re-anneal when the temperature falls to ``initial_temp * restart_temp_ratio`` (2e-5).
    visit : float
        The visiting distribution's q_v (2.62).
    accept : float
        The acceptance distribution's q_a (-5).
    no_local_search : bool
        True: generalized simulated annealing without local searches (False).
    """

    maxiter: int = 1000
    initial_temp: float = 5230.0
    restart_temp_ratio: float = 2e-5
    visit: float = 2.62
    accept: float = -5.0
    no_local_search: bool = False

    def __post_init__(self):
        _check("maxiter", self.maxiter, integer=True, low=1)
        _check("initial_temp", self.initial_temp, low=0.01, high=5e4)
        _check("restart_temp_ratio", self.restart_temp_ratio, high=1.0, open_low=True)
        _check("visit", self.visit, low=1.0, high=3.0, open_low=True)
        _check("accept", self.accept, low=-1e4, high=-5.0)
        if not isinstance(self.no_local_search, bool):
            raise ValueError(f"no_local_search must be true or false, got {self.no_local_search!r}")

    def _work(self, run, *, rng, lower, upper, budget, starts) -> None:
        from scipy.optimize import Bounds, dual_annealing

        dual_annealing(_objective(run), Bounds(lower, upper), maxiter=self.maxiter, initial_temp=self.initial_temp,
                       restart_temp_ratio=self.restart_temp_ratio, visit=self.visit, accept=self.accept,
                       maxfun=1e7 if budget is None else budget, rng=rng, no_local_search=self.no_local_search)


@dataclasses.dataclass(frozen=True)
class DifferentialEvolution(Global):
    """Differential evolution (Storn & Price 1997): ``scipy.optimize.differential_evolution``.

    Parameters (scipy's, with scipy's defaults)
    ----------
    strategy : str
        scipy's strategy name ("best1bin").
    popsize : int
        Population multiplier: ``popsize * D`` individuals (15).
    tol, atol : float
        Stop when the population's energies have ``std <= atol + tol * |mean|`` (0.01, 0).
    mutation : float or [low, high]
        F, or dithering: F uniform in [low, high) per generation ([0.5, 1]).
    recombination : float
        CR (0.7).
    population_init : str
        scipy's ``init``, the initial population: "latinhypercube" (default), "sobol", "halton" or "random".
    polish : bool
        Polish the best with L-BFGS-B at the end (True).
    """

    strategy: str = "best1bin"
    popsize: int = 15
    tol: float = 0.01
    atol: float = 0.0
    mutation: float | tuple = (0.5, 1.0)
    recombination: float = 0.7
    population_init: str = "latinhypercube"
    polish: bool = True

    def __post_init__(self):
        if self.strategy not in DE_STRATEGIES:
            raise ValueError(f"strategy must be one of scipy's {', '.join(DE_STRATEGIES)}, got {self.strategy!r}")
        _check("popsize", self.popsize, integer=True, low=1)
        _check("tol", self.tol)
        _check("atol", self.atol)
        mutation = self.mutation
        if isinstance(mutation, (list, tuple)):
            if len(mutation) != 2:
                raise ValueError(f"mutation must be F or [low, high], got {mutation!r}")
            for m in mutation:
                _check("mutation", m, high=2.0)
            object.__setattr__(self, "mutation", tuple(float(m) for m in mutation))
        else:
            _check("mutation", mutation, high=2.0)
        _check("recombination", self.recombination, high=1.0)
        if self.population_init not in ("latinhypercube", "sobol", "halton", "random"):
            raise ValueError(f"population_init must be 'latinhypercube', 'sobol', 'halton' or 'random', got {self.population_init!r}")
        if not isinstance(self.polish, bool):
            raise ValueError(f"polish must be true or false, got {self.polish!r}")

    def generations(self, dim: int, budget: int | None) -> int:
        """scipy's ``maxiter`` for a run: the generations after the first that fit in the budget."""
        return 1000 if budget is None else max(budget // (self.popsize * dim) - 1, 0)

    def _work(self, run, *, rng, lower, upper, budget, starts) -> None:
        from scipy.optimize import Bounds, differential_evolution

        differential_evolution(_objective(run), Bounds(lower, upper), strategy=self.strategy,
                               maxiter=self.generations(len(lower), budget), popsize=self.popsize, tol=self.tol,
                               mutation=self.mutation, recombination=self.recombination, rng=rng,
                               polish=self.polish, init=self.population_init, atol=self.atol)


register("DIRECT", Direct, locally_biased=False)
register("DIRECT-L", Direct, locally_biased=True)
register("SHGO", SHGO)
register("dual-annealing", DualAnnealing)
register("scipy-DE", DifferentialEvolution)
