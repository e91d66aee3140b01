"""SCP-CVXPY: sequential convex programming on the horizon problem, each subproblem a cvxpy SOCP.

From a reference plan (the warm start) and its predicted states, every iteration solves

    min  sum_j ||E_j s_j + f_j|| + sum_j,z [ O'_jz d_jz + 1/2 O''_jz d_jz^2 ] + rho * sum(slack)
    s.t. s_{j+1} = A_j s_j + B_j u_j + c_j                     (linearised dynamics, Eq. 4)
         G_jz s_j + h_jz + slack_jz >= s_min,  slack >= 0       (keep-out half-spaces)
         |u - u_ref| <= Delta,  -1 <= u <= 1                    (trust region, Eqs. 2-3)

with ``s`` the scaled states, ``d = G s + h - s_bar`` the linearised change of clearance, the
residual and the clearances linearised at the reference, and O', O'' the penalty's slope and
curvature there (O is convex, so this model is too). The slack keeps every subproblem feasible
(an exact L1 penalty). The step is accepted if the problem's (smoothed) cost decreases; the trust
region doubles after a good step and halves after a rejected one. All linearisations come from the
problem's own formulas through CasADi; the cvxpy problem is parametrised (DPP) and compiled once
per problem structure, then only its parameters change, and every one of them is set before each
subproblem. Clarabel solves it (OSQP's warm-start path in cvxpy reuses stale data when only bound
vectors change, cvxpy issue 2235), a new Clarabel solver for every subproblem: cvxpy's default
``warm_start=True`` would keep the last one and ``update`` its data, and Clarabel's update scales the
new data by the Ruiz equilibration computed from the data it was built with, so a solve's bits
would depend on the solve before it (in another closed loop, too: the compiled subproblem is shared).
Without that history every step depends on its state, target and warm start only; the new solver
costs about 4% of a subproblem's time.

Reference: Mao, Szmuk & Acikmese, "Successive convexification of non-convex optimal control
problems and its convergence properties", IEEE CDC 2016.
"""

from __future__ import annotations

import dataclasses
import time
import warnings

import numpy as np

from optimizers.exact.protocol import ExactController, Plan
from optimizers.exact.transcription import cached, casadi, cost_function, rollout
from optimizers.registry import register


@dataclasses.dataclass(frozen=True)
class _Linearisation:
    """CasADi functions of one stage, in scaled states ``s = x / state_scale``."""

    dynamics: object  # (s, u, p) -> (s_next, A, B)
    residual: object  # (s, stage, p) -> (r, E)
    clearance: object  # (s, stage, p) -> (d, G)
    penalty: object  # (d) -> (O, O', O'')
    cost: object  # (p, U) -> (the smoothed horizon cost, its gradient)
    n_residual: int
    n_zones: int


def _linearise(problem) -> _Linearisation:
    ca = casadi()
    xp = problem.namespace("casadi")
    nx, nu, scale = problem.n_state, problem.n_control, np.asarray(problem.state_scale, dtype=float)
    s, u = ca.SX.sym("s", nx), ca.SX.sym("u", nu)
    stage, p, d = ca.SX.sym("stage"), ca.SX.sym("p", problem.n_parameters), ca.SX.sym("d")
    x = tuple(s[i] * scale[i] for i in range(nx))
    nxt = ca.vertcat(*problem.dynamics(xp, x, tuple(u[i] for i in range(nu)), p)) / scale
    r = ca.vertcat(*problem.residual(xp, x, stage, p))
    clear = problem.clearances(xp, x, stage, p)
    c = ca.vertcat(*clear) if clear else ca.SX(0, 1)
    penalty = problem.penalty(xp, d)
    return _Linearisation(
        dynamics=ca.Function("dyn", [s, u, p], [nxt, ca.jacobian(nxt, s), ca.jacobian(nxt, u)]),
        residual=ca.Function("res", [s, stage, p], [r, ca.jacobian(r, s)]),
        clearance=ca.Function("clr", [s, stage, p], [c, ca.jacobian(c, s)]),
        penalty=ca.Function("pen", [d], [penalty, ca.gradient(penalty, d), ca.hessian(penalty, d)[0]]),
        cost=cost_function(problem),
        n_residual=int(r.shape[0]),
        n_zones=int(c.shape[0]),
    )


@dataclasses.dataclass
class _Subproblem:
    """The parametrised convex subproblem and its parameters."""

    problem: object
    U: object
    S: object
    params: dict


def _subproblem(n_state: int, n_control: int, horizon: int, n_residual: int, n_zones: int, s_min: float,
                rho: float) -> _Subproblem:
    import cvxpy as cp

    nx, nu, Np, Z = n_state, n_control, horizon, n_zones
    U, S = cp.Variable((Np, nu)), cp.Variable((Np, nx))
    P = {
        "A": [cp.Parameter((nx, nx)) for _ in range(Np)], "B": [cp.Parameter((nx, nu)) for _ in range(Np)],
        "c": [cp.Parameter(nx) for _ in range(Np)], "E": [cp.Parameter((n_residual, nx)) for _ in range(Np)],
        "f": [cp.Parameter(n_residual) for _ in range(Np)], "U_ref": cp.Parameter((Np, nu)),
        "Delta": cp.Parameter(nonneg=True),
    }
    constraints = [U >= -1, U <= 1, cp.abs(U - P["U_ref"]) <= P["Delta"]]
    objective = 0
    if Z:
        P.update({name: [cp.Parameter((Z, nx)) for _ in range(Np)] for name in ("G", "W", "Q")})
        P.update({name: [cp.Parameter(Z) for _ in range(Np)] for name in ("h", "w", "q")})
        slack = cp.Variable((Np, Z), nonneg=True)
        objective += rho * cp.sum(slack)
    for j in range(Np):
        previous = P["c"][0] if j == 0 else P["A"][j] @ S[j - 1] + P["c"][j]
        constraints.append(S[j] == previous + P["B"][j] @ U[j])
        objective += cp.norm(P["E"][j] @ S[j] + P["f"][j], 2)
        if Z:
            constraints.append(P["G"][j] @ S[j] + P["h"][j] + slack[j] >= s_min)
            objective += cp.sum(P["W"][j] @ S[j] + P["w"][j]) + cp.sum_squares(P["Q"][j] @ S[j] + P["q"][j])
    problem = cp.Problem(cp.Minimize(objective), constraints)
    assert problem.is_dcp(dpp=True)
    return _Subproblem(problem, U, S, P)


@register("SCP-CVXPY")
@dataclasses.dataclass(frozen=True)
class SCPCvxpy(ExactController):
    """Sequential convex programming with cvxpy + Clarabel (trust region, keep-out half-spaces).

    Parameters
    ----------
    s_min : safety distance to every zone, m (the half-spaces' offset and the smoothed penalty's
        floor; ours: 50, as IPOPT-NMPC).
    abs_eps, distance_eps : smoothing of ||e|| and of the rectangles' outside norm, m (ours: 1).
    max_iter : convex subproblems per step at most.
    trust_init, trust_min, trust_max : trust-region radius on the unit controls.
    rtol : stop when a step improves the cost by less than rtol * (1 + cost).
    rho : weight of the keep-out slack (exact L1 penalty).
    """

    version = "2"  # 2: a new Clarabel solver per subproblem (1 reused the last one's equilibration)

    s_min: float = 50.0
    abs_eps: float = 1.0
    distance_eps: float = 1.0
    max_iter: int = 8
    trust_init: float = 0.5
    trust_min: float = 1e-3
    trust_max: float = 2.0
    rtol: float = 1e-6
    rho: float = 1e4

    def session(self, problem) -> "SCPSession":
        return SCPSession(self, problem)


class SCPSession:
    """SCP-CVXPY for one problem structure: the linearisations and the compiled subproblem."""

    def __init__(self, solver: SCPCvxpy, problem):
        self.solver = solver
        smooth = problem.smoothed(abs_eps=solver.abs_eps, distance_eps=solver.distance_eps, penalty_floor=solver.s_min)
        self.lin = cached(("scp-lin", smooth.structure()), lambda: _linearise(smooth))
        self.sub = cached(("scp-sub", smooth.structure(), solver), lambda: _subproblem(
            problem.n_state, problem.n_control, problem.horizon, self.lin.n_residual, self.lin.n_zones,
            solver.s_min, solver.rho))

    def solve(self, problem, remember: bool = True, stages: int = 1) -> Plan:
        """Solve every run of ``problem`` from its warm start (SCP keeps no memory between solves, so
        ``remember`` and ``stages``, the steps since the last solve, change nothing)."""
        P, W = problem.parameters(), problem.warm_start()
        R, D = len(P), problem.dim
        controls, iterations = np.empty((R, D)), np.zeros(R, dtype=np.int64)
        success, solve_s, status = np.zeros(R, dtype=bool), np.zeros(R), []
        for r in range(R):
            start = time.perf_counter()
            controls[r], iterations[r], success[r], text = self._solve_run(problem, P[r], W[r])
            solve_s[r] = time.perf_counter() - start
            status.append(text)
        return Plan(controls, iterations, success, solve_s, status)

    def _set(self, problem, p: np.ndarray, plan: np.ndarray, delta: float) -> None:
        lin, par = self.lin, self.sub.params
        scale = np.asarray(problem.state_scale, dtype=float)
        Np, nu = problem.horizon, problem.n_control
        z = plan.reshape(Np, nu)
        states = rollout(problem, p, plan) / scale  # (Np + 1, nx), scaled
        for j in range(Np):
            nxt, A, B = (np.array(v) for v in lin.dynamics(states[j], z[j], p))
            c = nxt.ravel() - A @ states[j] - B @ z[j]
            par["A"][j].value, par["B"][j].value = A, B
            par["c"][j].value = c + A @ states[j] if j == 0 else c
            s_bar = states[j + 1]
            r, E = (np.array(v) for v in lin.residual(s_bar, j + 1, p))
            par["E"][j].value, par["f"][j].value = E, r.ravel() - E @ s_bar
            if lin.n_zones:
                d, G = (np.array(v) for v in lin.clearance(s_bar, j + 1, p))
                d = d.ravel()
                h = d - G @ s_bar
                terms = np.array([[float(v) for v in lin.penalty(di)] for di in d])  # (Z, 3): O, O', O''
                root = np.sqrt(0.5 * np.maximum(terms[:, 2], 0.0))
                par["G"][j].value, par["h"][j].value = G, h
                par["W"][j].value, par["w"][j].value = terms[:, 1:2] * G, terms[:, 1] * (h - d)
                par["Q"][j].value, par["q"][j].value = root[:, None] * G, root * (h - d)
        par["U_ref"].value, par["Delta"].value = z, delta

    def _solve_run(self, problem, p: np.ndarray, warm: np.ndarray):
        solver, sub = self.solver, self.sub
        plan = np.clip(np.asarray(warm, dtype=float), -1.0, 1.0)
        cost = float(self.lin.cost(p, plan)[0])
        delta, text, iterations = solver.trust_init, "max_iter", 0
        for iterations in range(1, solver.max_iter + 1):
            self._set(problem, p, plan, delta)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)  # "optimal_inaccurate": judged by the true cost below
                sub.problem.solve(solver="CLARABEL", warm_start=False)  # a new solver: see the module docstring
            if sub.U.value is None:
                text = f"subproblem {sub.problem.status}"
                break
            candidate = np.clip(sub.U.value.ravel(), -1.0, 1.0)
            new = float(self.lin.cost(p, candidate)[0])
            if new < cost:
                improvement = cost - new
                plan, cost = candidate, new
                delta = min(2 * delta, solver.trust_max)
                if improvement < solver.rtol * (1 + abs(cost)):
                    text = "converged"
                    break
            else:
                delta /= 2
                if delta < solver.trust_min:
                    text = "converged"
                    break
        return plan, iterations, text in ("converged", "max_iter"), text
