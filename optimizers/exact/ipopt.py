"""IPOPT-NMPC: the horizon problem solved to local optimality by CasADi + IPOPT at every step.

Multiple shooting with stage-wise variable order ``w = [z_0, x_1, z_1, x_2, ..., z_{Np-1}, x_Np]``
(unit controls, states divided by the problem's ``state_scale``: km, v/v0, omega/omega_max), the
dynamics as equality constraints, the clearances as hard constraints ``s >= s_min``, and the cost
of the problem itself made gradient-friendly with ``problem.smoothed``: ``||e||`` as
sqrt(||e||^2 + abs_eps^2) - abs_eps and the hazard barrier continued below s_min (so it is smooth
and finite everywhere, and no iterate is trapped inside a zone by the barrier's singularity).
Exact Hessian (IPOPT's limited-memory approximation fails on most steps of this problem), MUMPS.
The NLP's functions run as compiled C where the machine has a compiler (:mod:`optimizers.exact.codegen`:
the same bits as CasADi's virtual machine, up to 1.3x faster).

The NLP is built once per problem structure, with the current state, the target and the zones as
parameters. Each run keeps its previous solution: the next solve starts from it shifted by one
stage (controls shifted, the last repeated; states rolled out from the new state) with the
multipliers shifted alike and ``warm_start_init_point`` (by as many stages as steps have passed, for
a reference solved every k-th step only). The first solve of a run starts cold from
the problem's warm start, and so does a run whose warm-started solve fails (IPOPT reports
neither success nor an acceptable level). If that fails too, the shifted previous plan is
returned (the receding-horizon fallback) with ``success`` False, and the run starts cold next time.

Reference: Andersson et al., "CasADi: a software framework for nonlinear optimization and optimal
control", Math. Prog. Comp. 11 (2019); Wachter & Biegler, "On the implementation of an
interior-point filter line-search algorithm", Math. Prog. 106 (2006).
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from optimizers.exact import codegen
from optimizers.exact.protocol import ExactController, Plan
from optimizers.exact.transcription import cached, casadi, rollout
from optimizers.registry import register

SUCCESS = ("Solve_Succeeded", "Solved_To_Acceptable_Level")


@dataclasses.dataclass(frozen=True)
class _NLP:
    """The built solvers (cold and warm) and the layout of their variables and constraints."""

    cold: object
    warm: object
    lbw: np.ndarray
    ubw: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    stage_w: int  # variables per stage (n_control + n_state)
    stage_g: int  # constraints per stage (n_state + zones)


def _transcribe(problem, s_min: float):
    """The multiple-shooting NLP of ``problem`` (already smoothed) as CasADi expressions."""
    ca = casadi()
    xp = problem.namespace("casadi")
    nx, nu, scale = problem.n_state, problem.n_control, np.asarray(problem.state_scale, dtype=float)
    p = ca.SX.sym("p", problem.n_parameters)
    state = problem.initial_state(xp, p)
    w, g, lbw, ubw, lbg, ubg, cost = [], [], [], [], [], [], 0
    for j in range(problem.horizon):
        z = ca.SX.sym(f"z{j}", nu)
        predicted = problem.dynamics(xp, state, tuple(z[i] for i in range(nu)), p)
        xs = ca.SX.sym(f"x{j + 1}", nx)
        state = tuple(xs[i] * scale[i] for i in range(nx))
        w += [z, xs]
        lbw += [problem.control_lower, np.full(nx, -np.inf)]
        ubw += [problem.control_upper, np.full(nx, np.inf)]
        g.append(ca.vertcat(*[(predicted[i] - state[i]) / scale[i] for i in range(nx)]))
        lbg.append(np.zeros(nx))
        ubg.append(np.zeros(nx))
        for clearance in problem.clearances(xp, state, j + 1, p):
            g.append(clearance - s_min)
            lbg.append(np.zeros(clearance.shape[0]))
            ubg.append(np.full(clearance.shape[0], np.inf))
        cost = cost + problem.stage_cost(xp, state, j + 1, p)
    nlp = {"x": ca.vertcat(*w), "p": p, "f": cost, "g": ca.vertcat(*g)}
    bounds = [np.concatenate(b) for b in (lbw, ubw, lbg, ubg)]
    return nlp, bounds, nu + nx, int(bounds[2].size // problem.horizon)


@register("IPOPT-NMPC")
@dataclasses.dataclass(frozen=True)
class IpoptNMPC(ExactController):
    """Nonlinear MPC by CasADi/IPOPT (multiple shooting, exact Hessian, primal-dual warm start).

    Parameters
    ----------
    s_min : safety distance to every zone, m: the hard constraint s >= s_min and the floor of the
        smoothed penalty (ours: 50, a tenth of the 500 m margin).
    abs_eps : smoothing of ||e||, m (ours: 1).
    distance_eps : smoothing of the rectangles' outside norm, m (ours: 1).
    tol, acceptable_tol, max_iter : IPOPT's termination settings.
    mu_init_warm : the barrier parameter a warm-started solve begins with.
    dual_warm_start : start from the shifted multipliers too (without them a step takes about twice
        as long).
    """

    version = "1"

    s_min: float = 50.0
    abs_eps: float = 1.0
    distance_eps: float = 1.0
    tol: float = 1e-6
    acceptable_tol: float = 1e-4
    max_iter: int = 200
    mu_init_warm: float = 1e-6
    dual_warm_start: bool = True

    def session(self, problem) -> "IpoptSession":
        """A solver for ``problem``'s structure that remembers each run's last solution."""
        return IpoptSession(self, problem)

    def options(self, warm: bool) -> dict:
        ipopt = {"print_level": 0, "sb": "yes", "tol": self.tol, "acceptable_tol": self.acceptable_tol,
                 "max_iter": self.max_iter, "hessian_approximation": "exact", "linear_solver": "mumps"}
        if warm:
            push = 1e-9
            ipopt.update({"warm_start_init_point": "yes", "mu_init": self.mu_init_warm,
                          "warm_start_bound_push": push, "warm_start_bound_frac": push,
                          "warm_start_slack_bound_push": push, "warm_start_slack_bound_frac": push,
                          "warm_start_mult_bound_push": push})
        return {"ipopt": ipopt, "print_time": False, "error_on_fail": False}

    def build(self, problem) -> _NLP:
        def make():
            ca = casadi()
            smooth = problem.smoothed(abs_eps=self.abs_eps, distance_eps=self.distance_eps, penalty_floor=self.s_min)
            nlp, (lbw, ubw, lbg, ubg), stage_w, stage_g = _transcribe(smooth, self.s_min)
            cold = ca.nlpsol("nmpc_cold", "ipopt", nlp, self.options(False))
            compiled = codegen.library(cold, "nmpc")
            if compiled is not None:  # the same functions as machine code: the same bits, faster
                nlp, cold = compiled, ca.nlpsol("nmpc_cold", "ipopt", compiled, self.options(False))
            return _NLP(cold, ca.nlpsol("nmpc_warm", "ipopt", nlp, self.options(True)), lbw, ubw, lbg, ubg,
                        stage_w, stage_g)

        return cached(("ipopt", problem.structure(), self), make)


def _interleave(controls: np.ndarray, states: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """``w`` from controls (Np, nu) and predicted states (Np, nx), states scaled."""
    return np.concatenate([controls, states / scale], axis=1).ravel()


def _shift(values: np.ndarray, block: int, stages: int = 1) -> np.ndarray:
    """Drop the first ``stages`` stage blocks, repeat the last (all of them the last, past the horizon)."""
    kept = values[min(stages * block, len(values) - block):]
    return np.concatenate([kept, np.tile(values[-block:], (len(values) - len(kept)) // block)])


class IpoptSession:
    """IPOPT-NMPC for one problem structure and R runs, each warm-started from its last solve."""

    def __init__(self, solver: IpoptNMPC, problem):
        self.solver = solver
        self.nlp = solver.build(problem)
        self.memory: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}

    def solve(self, problem, remember: bool = True, stages: int = 1) -> Plan:
        """Solve every run of ``problem`` at its current parameters.

        A run with a remembered solution starts from it shifted by ``stages`` (the steps since it was
        solved), primal and dual; if that solve fails, or without one, it starts cold from the
        problem's warm start. ``remember=False`` ignores and keeps the memory: a one-off solve from
        the problem's warm start (to polish another controller's plan, say).
        """
        P, W = problem.parameters(), problem.warm_start()
        R, D = len(P), problem.dim
        controls, iterations = np.empty((R, D)), np.zeros(R, dtype=np.int64)
        success, solve_s, status = np.zeros(R, dtype=bool), np.zeros(R), []
        for r in range(R):
            start = time.perf_counter()
            controls[r], iterations[r], success[r], text = self._solve_run(problem, r, P[r], W[r], remember, stages)
            solve_s[r] = time.perf_counter() - start
            status.append(text)
        return Plan(controls, iterations, success, solve_s, status)

    def _attempts(self, problem, r: int, warm: np.ndarray, remember: bool, stages: int):
        """``(plan, multipliers or None)`` to start from, in order: the shifted memory, the warm start."""
        nlp, nu = self.nlp, problem.n_control
        remembered = self.memory.get(r) if remember else None
        if remembered is not None:
            w, lam_x, lam_g = remembered
            plan = _shift(w.reshape(problem.horizon, nlp.stage_w)[:, :nu].ravel(), nu, stages)
            yield plan, (_shift(lam_x, nlp.stage_w, stages), _shift(lam_g, nlp.stage_g, stages))
        yield np.asarray(warm, dtype=float), None

    def _solve_run(self, problem, r: int, p: np.ndarray, warm: np.ndarray, remember: bool, stages: int):
        nlp, nu, scale = self.nlp, problem.n_control, np.asarray(problem.state_scale, dtype=float)
        iterations, text, fallback = 0, "no attempt", None
        for plan, multipliers in self._attempts(problem, r, warm, remember, stages):
            fallback = plan if fallback is None else fallback
            w0 = _interleave(plan.reshape(problem.horizon, nu), rollout(problem, p, plan)[1:], scale)
            solver = nlp.cold if multipliers is None else nlp.warm
            args = dict(x0=w0, p=p, lbx=nlp.lbw, ubx=nlp.ubw, lbg=nlp.lbg, ubg=nlp.ubg)
            if multipliers is not None and self.solver.dual_warm_start:
                args.update(lam_x0=multipliers[0], lam_g0=multipliers[1])
            result = solver(**args)
            stats = solver.stats()
            iterations += stats.get("iter_count", 0)
            text = stats.get("return_status", "unknown")
            if text in SUCCESS:
                w = np.array(result["x"]).ravel()
                if remember:
                    self.memory[r] = (w, np.array(result["lam_x"]).ravel(), np.array(result["lam_g"]).ravel())
                solution = w.reshape(problem.horizon, nlp.stage_w)[:, :nu].ravel()
                box = np.tile(problem.control_lower, problem.horizon), np.tile(problem.control_upper, problem.horizon)
                return np.clip(solution, *box), iterations, True, text
        if remember:
            self.memory.pop(r, None)
        return fallback, iterations, False, text
