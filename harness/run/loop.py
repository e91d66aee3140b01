"""The batched run loop: ``minimize`` runs one optimizer on one problem for many seeds.

The loop owns the budget (iterations as in the paper, evaluations for fair
comparison), the convergence trace, timing and failures; the optimizer owns
only its update rules.
"""

from __future__ import annotations

import dataclasses
import math
import operator
import time

import numpy as np

import optimizers
import problems
from harness.run import targets
from harness.run.context import Context
from optimizers.base import Optimizer


class BudgetError(ValueError):
    """The budget (iterations, evaluations, population) is missing or invalid."""


class OptimizerFailure(RuntimeError):
    """The optimizer raised; the message says which one, where, and why."""


@dataclasses.dataclass
class Result:
    """What a batch of runs found (one row per seed), like scipy's OptimizeResult.

    Attributes
    ----------
    best_f : (R,) best objective value found per seed (``+inf`` if none finite).
    best_x : (R, D) where it was found.
    trace : (R, T+1) best-so-far after initialisation and after each iteration.
    evals : (R, T+1) evaluations used at those points.
    first_hits : (R, K) the evaluation at which each run's best-so-far first went <= each of
        ``hit_targets`` (0: never), COCO's runtimes; None for a problem without a known optimum.
    hit_targets : (K,) those targets, f* + Δ for Δ of :data:`harness.run.targets.RECORDED`, or None.
    nonfinite : (R,) objective values that were NaN or inf (treated as ``+inf``).
    wall_s : seconds for the whole batch.
    seeds, algorithm, params, problem, dim, pop_size, iterations, max_evals :
        the specification of the batch.
    """

    best_f: np.ndarray
    best_x: np.ndarray
    trace: np.ndarray
    evals: np.ndarray
    nonfinite: np.ndarray
    wall_s: float
    seeds: tuple[int, ...]
    algorithm: str
    params: dict
    problem: str
    dim: int
    pop_size: int
    iterations: int
    max_evals: int | None
    first_hits: np.ndarray | None = None
    hit_targets: np.ndarray | None = None

    @property
    def evals_used(self) -> np.ndarray:
        """(R,) evaluations each run was charged in all."""
        return self.evals[:, -1]


def resolve_optimizer(optimizer, params: dict | None = None) -> tuple[str, Optimizer]:
    """``(name, instance)`` from a registered name or an optimizer instance."""
    params = params or {}
    if isinstance(optimizer, str):
        return optimizer, optimizers.get(optimizer, **params)
    if isinstance(optimizer, Optimizer):
        if params:
            optimizers.registry._check_params(type(optimizer).__name__, type(optimizer), params)
            optimizer = dataclasses.replace(optimizer, **params)
        return getattr(type(optimizer), "implementation", type(optimizer).__name__), optimizer
    raise TypeError(f"optimizer must be a registered name or an Optimizer instance, got {optimizer!r}")


def resolve_problem(problem, dim: int | None = None):
    """A ``Problem`` from a registered name (with optional dim) or an instance."""
    if isinstance(problem, str):
        return problems.get(problem, dim=dim)
    if dim is not None and dim != problem.dim:
        raise ValueError(f"problem {problem.name!r} has dim {problem.dim}; dim={dim} was also given")
    return problem


def check_seeds(seeds) -> tuple[int, ...]:
    """Seeds as a tuple of distinct non-negative ints, or a clear error."""
    if isinstance(seeds, (int, np.integer)):
        seeds = [seeds]
    out = []
    for s in seeds:
        if isinstance(s, (bool, np.bool_)) or not isinstance(s, (int, np.integer)):
            try:
                s = operator.index(s)
            except TypeError:
                raise ValueError(f"seeds must be non-negative integers, got {s!r}") from None
        if s < 0:
            raise ValueError(f"seeds must be non-negative integers, got {s}")
        out.append(int(s))
    if not out:
        raise ValueError("seeds is empty: give at least one seed, e.g. seeds=range(10)")
    if len(set(out)) != len(out):
        raise ValueError("seeds contain duplicates; each seed is one independent run")
    return tuple(out)


def schedule(optimizer: Optimizer, pop_size: int, iterations: int | None, max_evals: int | None) -> int:
    """The iteration budget T the optimizer sees.

    With ``iterations`` it is that number. With only ``max_evals`` it is the
    number of iterations the budget pays for at the optimizer's declared cost,
    rounded up so the whole budget can be spent (the last iteration is cut at the
    evaluation boundary); algorithms whose cost varies run out earlier.
    """
    if iterations is None and max_evals is None:
        raise BudgetError("give a budget: iterations=... (the paper uses 500) or max_evals=...")
    for name, value in (("iterations", iterations), ("max_evals", max_evals), ("pop_size", pop_size)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1):
            raise BudgetError(f"{name} must be a positive integer, got {value!r}")
    if iterations is not None:
        return int(iterations)
    init, per_iteration = optimizer.evaluations(pop_size)
    return max(1, math.ceil((max_evals - init) / max(per_iteration, 1)))


def minimize(
    optimizer,
    problem,
    seeds=(0,),
    *,
    iterations: int | None = None,
    max_evals: int | None = None,
    pop_size: int = 30,
    dim: int | None = None,
    initial=None,
    stop_at: float | None = None,
    **params,
) -> Result:
    """Run ``optimizer`` on ``problem`` once per seed, all seeds in one batch.

    A seed the problem refuses (:meth:`problems.base.Problem.check_seeds`: seed 0 of a BBOB family, which
    has no instance 0) and a baseline whose library is not installed
    (:meth:`optimizers.base.Optimizer.require_libraries`) are errors before anything runs.

    Parameters
    ----------
    optimizer : str or Optimizer
        A registered name (``"DBO"``) or an instance (``optimizers.get("DBO")``).
    problem : str or Problem
        A registered name (``"f1"``) or an instance.
    seeds : iterable of int
        One independent run per seed; results per seed do not depend on the rest.
    iterations : int, optional
        Iteration budget (the paper: 500).
    max_evals : int, optional
        Evaluation budget per run; no run is charged more. With both, both apply.
    pop_size : int
        Population size (the paper: 30).
    dim : int, optional
        Dimension for a named problem that accepts any (f1-f7).
    initial : array (k, D) or (R, k, D), optional
        Starting points for the initial population (see :func:`initialise`).
    stop_at : float, optional
        Stop a run at its first point whose value reaches ``stop_at`` (e.g. f* + 1e-8): it is charged
        that point and nothing after it (:class:`~harness.run.context.Context`); the batch ends when
        every run has stopped or spent its budget.
    **params
        Optimizer parameters overriding the defaults (``mutation=False``).
    """
    name, opt = resolve_optimizer(optimizer, params)
    prob = resolve_problem(problem, dim)
    seeds = check_seeds(seeds)
    prob.check_seeds(seeds)
    opt.require_libraries()
    prob = prob.for_runs(seeds)
    T = schedule(opt, pop_size, iterations, max_evals)
    reason = opt.unsupported_reason(prob)
    if reason is not None:
        raise ValueError(f"optimizer {name!r} does not support problem {prob.name!r}: {reason}")

    hit_targets = targets.recorded(prob.optimum)
    ctx = Context(prob, seeds, pop_size, T, max_evals, check_bounds=not type(opt).in_bounds, initial=initial,
                  stop_at=stop_at, targets=hit_targets)
    R = len(seeds)
    trace = np.empty((R, T + 1))
    evals = np.empty((R, T + 1), dtype=np.int64)
    start = time.perf_counter()
    state = _call(name, "init", initialise, opt, ctx)
    trace[:, 0], evals[:, 0] = ctx.best_f, ctx.evals
    done = T
    for t in range(1, T + 1):
        if ctx.exhausted.all() or opt.over(state):
            done = t - 1
            break
        ctx.t = t
        state = _call(name, f"step at iteration {t}", opt.step, ctx, state)
        trace[:, t], evals[:, t] = ctx.best_f, ctx.evals
    trace[:, done + 1 :] = trace[:, done : done + 1]
    evals[:, done + 1 :] = evals[:, done : done + 1]
    return Result(
        best_f=ctx.best_f.copy(),
        best_x=ctx.best_x.copy(),
        trace=trace,
        evals=evals,
        nonfinite=ctx.nonfinite.copy(),
        wall_s=time.perf_counter() - start,
        seeds=seeds,
        algorithm=name,
        params=opt.params(),
        problem=prob.name,
        dim=prob.dim,
        pop_size=int(pop_size),
        iterations=T,
        max_evals=max_evals,
        first_hits=None if hit_targets is None else ctx.first_hits.copy(),
        hit_targets=hit_targets,
    )


def initialise(optimizer: Optimizer, ctx: Context):
    """``optimizer.init(ctx)`` with the context's starting points: placed in the initial population by
    an optimizer that ``accepts_initial``, else evaluated (and charged) before its ``init``, so they
    join the record either way. Without starting points, just ``init``."""
    if ctx.initial is not None and not type(optimizer).accepts_initial:
        ctx.evaluate(ctx.initial)
    return optimizer.init(ctx)


def _call(name, where, fn, *args):
    try:
        return fn(*args)
    except (OptimizerFailure, KeyboardInterrupt):
        raise
    except Exception as exc:
        raise OptimizerFailure(f"optimizer {name!r} failed in {where}: {type(exc).__name__}: {exc}") from exc
