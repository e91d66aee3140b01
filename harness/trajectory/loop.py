"""Closed-loop receding-horizon control: one controller on one scenario for many seeds, in lockstep.

At every step k (Ts apart) each seed's current state, the target's position and the previous plan
shifted by one stage (the warm start) become the per-run parameters of one
:class:`~problems.trajectory.HorizonProblem`; the controller plans the next Np controls for all
seeds at once, the first control is applied (Eq. 4), and the loop moves on (the paper's Steps 1-4).

Two kinds of controller share one small interface (``spec``, ``supports``, ``start``, ``plan``):

- a registered metaheuristic runs through the harness's own :class:`~harness.run.context.Context`, so
  evaluation counting, the best-so-far record and the per-run random streams are the harness's (and,
  as in :func:`~harness.run.loop.minimize`, only points inside the box count for one that evaluates
  outside it, HHO: the plan applied is always a feasible one).
  All seeds form one vectorised batch; step k of seed s draws from the streams of the derived seed
  ``s * 2**32 + k``, so seed s gives the same trajectory alone or in any batch. The warm start
  (``warm_start``) is either evaluated (and charged) first, ``"evaluate"`` (the default, as every
  stored run): it joins the harness's record, so the plan applied is the best of the warm start and
  everything the optimizer evaluated, but the optimizer's population never holds it; or injected,
  ``"inject"``: it is the first individual of the optimizer's initial population
  (``Context(initial=...)``), so the search starts from it, and it is charged once, as part of
  ``init`` (an optimizer that cannot take starting points, FOA, has it evaluated first instead).
- an exact solver (``kind = "exact"``) runs through its session (built once, warm-started per run).

Every plan is scored with the problem's exact NumPy cost, so objectives compare like for like, and
with ``reference="IPOPT-NMPC"`` IPOPT also solves the states the controller visits, for the per-step
optimality gap: every state, or with ``reference_every=k`` those of steps 0, k, 2k, ... (the
reference's own warm start then shifted by k stages); the steps without a reference have NaN in
``reference_objective`` and ``reference_solve_s`` (and False in ``reference_success``). An exact
controller that is its own reference carries one at every step, for free.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

import optimizers
import optimizers.exact  # noqa: F401  (registers the exact solvers)
from harness.run.context import Context
from harness.run.loop import OptimizerFailure, check_seeds, initialise, resolve_optimizer
from problems.trajectory import Cost, HorizonProblem, line_of_sight_deg, shifted
from problems.trajectory import scenario as get_scenario
from problems.trajectory.namespace import NUMPY


class UnsupportedProblemError(ValueError):
    """The controller cannot solve the horizon problem."""


class LoopError(ValueError):
    """Bad closed-loop settings (duration, budget)."""


@dataclasses.dataclass
class StepPlan:
    """One controller step for R runs: the plans and what they cost."""

    controls: np.ndarray  # (R, D)
    objective: np.ndarray  # (R,) the exact cost of the plan
    evaluations: np.ndarray  # (R,) objective evaluations (metaheuristics) or 0
    iterations: np.ndarray  # (R,) optimizer iterations or solver iterations
    success: np.ndarray  # (R,) the solver's own verdict (always True for metaheuristics)
    solve_s: np.ndarray  # (R,) seconds per run (a lockstep batch's time divided by R)


WARM_STARTS = ("evaluate", "inject")


class MetaheuristicController:
    """A registered metaheuristic run for ``iterations`` x ``pop_size`` at each step, warm-started
    by ``warm_start`` (see the module docstring)."""

    kind = "metaheuristic"

    def __init__(self, optimizer, iterations: int, pop_size: int, warm_start: str = "evaluate"):
        self.name, self.optimizer = resolve_optimizer(optimizer)
        for label, value in (("iterations", iterations), ("pop_size", pop_size)):
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
                raise LoopError(f"{label} must be a positive integer, got {value!r}")
        if warm_start not in WARM_STARTS:
            raise LoopError(f"warm_start must be one of {', '.join(WARM_STARTS)}, got {warm_start!r}")
        self.iterations, self.pop_size, self.warm_start = int(iterations), int(pop_size), warm_start
        self.seeds: tuple[int, ...] = ()

    def spec(self) -> dict:
        spec = {"controller": self.name, "version": type(self.optimizer).version, "params": self.optimizer.key_params(),
                "iterations": self.iterations, "pop_size": self.pop_size}
        return spec if self.warm_start == "evaluate" else {**spec, "warm_start": self.warm_start}

    def supports(self, problem) -> bool:
        return self.optimizer.supports(problem)

    def start(self, problem, seeds) -> None:
        self.seeds = tuple(seeds)

    def plan(self, problem, step: int) -> StepPlan:
        warm = problem.warm_start()[:, None, :]
        inject = self.warm_start == "inject"
        ctx = Context(problem, step_seeds(self.seeds, step), self.pop_size, self.iterations,
                      check_bounds=not type(self.optimizer).in_bounds, initial=warm if inject else None)
        start = time.perf_counter()
        if not inject:
            ctx.evaluate(warm)
        state = self._call("init", initialise, self.optimizer, ctx)
        for t in range(1, self.iterations + 1):
            ctx.t = t
            state = self._call(f"step at iteration {t}", self.optimizer.step, ctx, state)
        wall = time.perf_counter() - start
        R = ctx.n_runs
        return StepPlan(ctx.best_x.copy(), ctx.best_f.copy(), ctx.evals.copy(), np.full(R, self.iterations),
                        np.ones(R, dtype=bool), np.full(R, wall / R))

    def _call(self, where: str, fn, *args):
        try:
            return fn(*args)
        except Exception as exc:
            raise OptimizerFailure(f"optimizer {self.name!r} failed in {where}: {type(exc).__name__}: {exc}") from exc


class ExactController:
    """A registered exact solver, through its session (built once, warm-started per run from its
    last solve, shifted by the steps since: one, unless it solves every k-th step only)."""

    kind = "exact"

    def __init__(self, optimizer):
        self.name, self.optimizer = resolve_optimizer(optimizer)
        self.session = None
        self.last_step: int | None = None

    def spec(self) -> dict:
        return {"controller": self.name, "version": type(self.optimizer).version, "params": self.optimizer.key_params()}

    def supports(self, problem) -> bool:
        return self.optimizer.supports(problem)

    def start(self, problem, seeds) -> None:
        self.session, self.last_step = self.optimizer.session(problem), None

    def plan(self, problem, step: int) -> StepPlan:
        stages = 1 if self.last_step is None else step - self.last_step
        self.last_step = step
        return self._scored(problem, self.session.solve(problem, stages=stages))

    def polish(self, problem, controls) -> StepPlan:
        """A one-off solve from ``controls`` (another controller's plan), leaving the memory alone."""
        return self._scored(problem, self.session.solve(problem.at(problem.state, problem.target, controls),
                                                        remember=False))

    @staticmethod
    def _scored(problem, plan) -> StepPlan:
        R = len(plan.controls)
        return StepPlan(plan.controls, problem(plan.controls), np.zeros(R, dtype=np.int64), plan.iterations,
                        plan.success, plan.solve_s)


def controller(optimizer, iterations: int = 50, pop_size: int = 30, warm_start: str = "evaluate"):
    """The controller for a registered name (or an optimizer instance), by its ``kind``."""
    name, instance = resolve_optimizer(optimizer)
    if instance.kind == "exact":
        return ExactController(instance)
    return MetaheuristicController(instance, iterations, pop_size, warm_start)


def step_seeds(seeds, step: int) -> tuple[int, ...]:
    """The seeds of step ``step``'s random streams: ``s * 2**32 + step`` for each seed s."""
    return tuple((int(s) << 32) + int(step) for s in seeds)


@dataclasses.dataclass
class Trajectory:
    """Per-step time series of R closed loops (leading seeds axis), K = duration / Ts steps.

    t_s (K+1,); state (R, K+1, 5) ``[x, y, psi, v, omega]`` (m, rad, m/s, rad/s); target (R, K+1, 3);
    delta_deg, abs_sin_delta, error_m, clearance_m (R, K+1) at each state (clearance: signed distance
    to the nearest zone, negative inside, +inf without zones); path_clearance_m (R, K) the least
    clearance along each step's straight segment; control (R, K, 2) ``[u_v (m/s), u_omega (rad/s)]``;
    solve_s, objective, evaluations, iterations, success (R, K); reference_objective,
    reference_solve_s, reference_success (R, K): the exact cost of the reference's (IPOPT's) best
    plan from the same state, the time of its own warm-started solve, and whether it converged
    (NaN / False at a step without one, :func:`~harness.trajectory.summary.referenced`; see
    :func:`_reference`).
    """

    controller: str
    scenario: str
    seeds: tuple[int, ...]
    spec: dict
    t_s: np.ndarray
    state: np.ndarray
    target: np.ndarray
    control: np.ndarray
    delta_deg: np.ndarray
    abs_sin_delta: np.ndarray
    error_m: np.ndarray
    clearance_m: np.ndarray
    path_clearance_m: np.ndarray
    solve_s: np.ndarray
    objective: np.ndarray
    evaluations: np.ndarray
    iterations: np.ndarray
    success: np.ndarray
    reference_objective: np.ndarray
    reference_solve_s: np.ndarray
    reference_success: np.ndarray
    wall_s: float

    SERIES = ("t_s", "state", "target", "control", "delta_deg", "abs_sin_delta", "error_m", "clearance_m",
              "path_clearance_m", "solve_s", "objective", "evaluations", "iterations", "success",
              "reference_objective", "reference_solve_s", "reference_success")

    @property
    def collisions(self) -> np.ndarray:
        """(R,) steps whose path enters a zone."""
        return (self.path_clearance_m <= 0).sum(axis=1)

    def run(self, i: int) -> dict:
        """The series of the i-th seed (no seeds axis), for storage."""
        return {name: (getattr(self, name) if name == "t_s" else getattr(self, name)[i]) for name in self.SERIES}


def _reference(shadow: ExactController, problem, step: int, controls) -> StepPlan:
    """The reference on a state another controller visits: the better of its own warm-started solve
    (what it would do in that controller's place) and a solve from that controller's plan (the local
    optimum the plan is nearest to), among those that converged. The time is the former's."""
    own, polished = shadow.plan(problem, step), shadow.polish(problem, controls)
    better = polished.success & (~own.success | (polished.objective < own.objective))
    return StepPlan(np.where(better[:, None], polished.controls, own.controls),
                    np.where(better, polished.objective, own.objective), own.evaluations,
                    own.iterations + polished.iterations, own.success | polished.success, own.solve_s)


def closed_loop(
    controller_or_name,
    scenario,
    seeds=(0,),
    duration: float = 300.0,
    *,
    iterations: int = 50,
    pop_size: int = 30,
    horizon: int = 10,
    model=None,
    cost: Cost = Cost(),
    reference: str | None = "IPOPT-NMPC",
    segment_samples: int = 10,
    warm_start: str = "evaluate",
    reference_every: int = 1,
) -> Trajectory:
    """Run ``controller`` on ``scenario`` for ``duration`` seconds, one closed loop per seed.

    Parameters
    ----------
    controller_or_name : registered name, optimizer instance or controller
        A metaheuristic (run for ``iterations`` x ``pop_size`` per step) or an exact solver.
    scenario : str or Scenario
        ``posture1`` ... ``posture4`` (or a Scenario, e.g. from ``scenario.with_start``).
    seeds : iterable of int
        One closed loop per seed, all in one lockstep batch.
    duration : seconds to simulate (the paper: 300), a whole number of steps Ts.
    horizon : Np (ours: 10). model, cost : of the horizon problem.
    reference : an exact solver that also solves the visited states (None: no gap).
    reference_every : k, the reference solves the states of steps 0, k, 2k, ... (1: every state).
    segment_samples : points per step at which the straight path between states is checked.
    warm_start : how a metaheuristic gets the previous plan shifted by one stage: ``"evaluate"``
        (evaluated first, into the record; the default) or ``"inject"`` (the first individual of its
        initial population). Exact solvers warm-start their own way.
    """
    sc = get_scenario(scenario)
    seeds = check_seeds(seeds)
    ctrl = controller_or_name
    if not hasattr(ctrl, "plan"):
        ctrl = controller(controller_or_name, iterations, pop_size, warm_start)
    problem = HorizonProblem(sc, horizon, model, cost)
    if not ctrl.supports(problem):
        raise UnsupportedProblemError(f"controller {ctrl.name!r} does not support the horizon problem {problem.name!r}")
    Ts = sc.uav.Ts
    K = int(round(duration / Ts))
    if not np.isfinite(duration) or K < 1 or abs(K * Ts - duration) > 1e-9 * max(1.0, duration):
        raise LoopError(f"duration must be a positive multiple of Ts = {Ts:g} s, got {duration!r}")
    for label, value in (("segment_samples", segment_samples), ("reference_every", reference_every)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            raise LoopError(f"{label} must be a positive integer, got {value!r}")
    own = reference is not None and ctrl.kind == "exact" and ctrl.optimizer == resolve_optimizer(reference)[1]
    shadow = None
    if reference is not None and not own:
        shadow = controller(reference)
        if not shadow.supports(problem):
            raise UnsupportedProblemError(f"reference {reference!r} does not support the horizon problem "
                                          f"{problem.name!r}")
        shadow.start(problem, seeds)
    ctrl.start(problem, seeds)

    R, D, nu = len(seeds), problem.dim, problem.n_control
    t_s = np.arange(K + 1) * Ts
    state = np.empty((R, K + 1, problem.n_state))
    target = np.broadcast_to(sc.target.position(t_s), (R, K + 1, 3)).copy()
    control = np.empty((R, K, nu))
    per_step = {name: np.full((R, K), np.nan) for name in ("solve_s", "objective", "reference_objective",
                                                            "reference_solve_s")}
    evaluations, iters = np.empty((R, K), dtype=np.int64), np.empty((R, K), dtype=np.int64)
    success, reference_success = np.empty((R, K), dtype=bool), np.zeros((R, K), dtype=bool)
    state[:, 0] = sc.initial_state()
    warm = np.zeros((R, D))
    start = time.perf_counter()
    for k in range(K):
        here = problem.at(state[:, k], target[:, k], warm)
        plan = ctrl.plan(here, k)
        per_step["solve_s"][:, k], per_step["objective"][:, k] = plan.solve_s, plan.objective
        evaluations[:, k], iters[:, k], success[:, k] = plan.evaluations, plan.iterations, plan.success
        if own:
            per_step["reference_objective"][:, k], per_step["reference_solve_s"][:, k] = plan.objective, plan.solve_s
            reference_success[:, k] = plan.success
        elif shadow is not None and k % reference_every == 0:
            ref = _reference(shadow, here, k, plan.controls)
            per_step["reference_objective"][:, k], per_step["reference_solve_s"][:, k] = ref.objective, ref.solve_s
            reference_success[:, k] = ref.success
        first = plan.controls[:, :nu]
        control[:, k] = np.stack(sc.uav.controls(first[:, 0], first[:, 1]), axis=1)
        current = tuple(state[:, k, i] for i in range(problem.n_state))
        state[:, k + 1] = np.stack(sc.uav.step(NUMPY, current, first[:, 0], first[:, 1]), axis=1)
        warm = shifted(plan.controls, nu)
    wall = time.perf_counter() - start

    final = problem.at(state.reshape(-1, problem.n_state), target.reshape(-1, 3), np.zeros(D))
    lam = np.linspace(0.0, 1.0, segment_samples + 1)
    xy = state[..., :2]
    path = xy[:, :-1, None, :] + lam[:, None] * (xy[:, 1:, None, :] - xy[:, :-1, None, :])
    delta = line_of_sight_deg(xy, sc.platform, target[..., :2])
    return Trajectory(
        controller=ctrl.name, scenario=sc.name, seeds=seeds, spec=ctrl.spec(), t_s=t_s, state=state, target=target,
        control=control, delta_deg=delta, abs_sin_delta=np.abs(np.sin(np.radians(delta))),
        error_m=final.tracking_error().reshape(R, K + 1), clearance_m=sc.hazards.clearance(xy),
        path_clearance_m=sc.hazards.clearance(path).min(axis=-1), solve_s=per_step["solve_s"],
        objective=per_step["objective"], evaluations=evaluations, iterations=iters, success=success,
        reference_objective=per_step["reference_objective"], reference_solve_s=per_step["reference_solve_s"],
        reference_success=reference_success, wall_s=wall,
    )
