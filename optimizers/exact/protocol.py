"""What an exact solver needs from a problem: an optimal-control problem over an array namespace.

The exact solvers depend on this protocol, never on a particular problem module, so the floors stay
``problems`` <- ``optimizers`` <- ``harness``. A problem offers it by having these members (it need
not import this module; the check is structural):

- ``horizon`` (Np), ``n_state``, ``n_control``, ``n_parameters`` (P), ``dim`` (= Np * n_control);
- ``control_lower``, ``control_upper`` ``(n_control,)``: the box of every stage's control;
- ``state_scale`` ``(n_state,)``: typical magnitudes, for scaling the solver's variables;
- ``parameters() -> (R, P)`` and ``warm_start() -> (R, D)``: the numeric per-run parameters and the
  initial guesses (the previous plan shifted);
- ``initial_state(xp, p)``, ``dynamics(xp, state, control, p)``: the model, ``state`` a tuple of
  ``n_state`` expressions, ``control`` of ``n_control``;
- ``stage_cost(xp, state, stage, p)``: the cost of predicted stage ``stage`` (1..Np);
- ``residual(xp, state, stage, p)`` and ``clearances(xp, state, stage, p)``: the stage cost's parts,
  ``||residual|| + sum penalty(clearance)``, for solvers that convexify it;
- ``penalty(xp, s)``: the penalty of a clearance;
- ``smoothed(**cost)``: the same problem with gradient-friendly cost settings (``abs_eps``,
  ``distance_eps``, ``penalty_floor``);
- ``namespace(name)``: the array namespace its formulas are written against, for ``"numpy"`` and
  ``"casadi"`` (elementwise maths plus how to read a parameter);
- ``structure()``: a hashable identity of everything that is not a parameter, so a solver built
  for one problem is reused for every problem with the same structure;
- ``__call__(X)``: the exact objective of the decision ``X`` ``(R, ..., D)`` (the ``Problem``
  contract), used to score every solver's plan on the same scale.

Clearances must stay at or above the solver's safety distance (a hard constraint).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from optimizers.base import Optimizer

MEMBERS = (
    "horizon", "n_state", "n_control", "n_parameters", "dim", "control_lower", "control_upper", "state_scale",
    "parameters", "warm_start", "initial_state", "dynamics", "stage_cost", "residual", "clearances", "penalty",
    "smoothed", "structure", "namespace",
)


def offers_optimal_control(problem) -> bool:
    """Whether ``problem`` offers the protocol (has every member of :data:`MEMBERS`)."""
    return all(hasattr(problem, name) for name in MEMBERS)


@dataclasses.dataclass
class Plan:
    """What an exact solver returns for R runs at one state each.

    controls : (R, D) the optimal control sequence (the decision of the problem).
    iterations : (R,) solver iterations (IPOPT iterations; SCP convex subproblems).
    success : (R,) whether the solver reported convergence.
    solve_s : (R,) wall time of each run's solve.
    status : per-run solver status text.
    """

    controls: np.ndarray
    iterations: np.ndarray
    success: np.ndarray
    solve_s: np.ndarray
    status: list[str]


@dataclasses.dataclass(frozen=True)
class ExactController(Optimizer):
    """An exact solver of the protocol, also runnable through ``minimize``.

    Subclasses provide ``session(problem)``, a solver built once for the problem's structure whose
    ``solve(problem) -> Plan`` solves every run's state. Through ``minimize`` the whole solve is the
    initialisation (its plan is evaluated once, so the record is the plan's objective) and an
    iteration does nothing.
    """

    kind = "exact"

    def unsupported_reason(self, problem) -> str | None:
        if offers_optimal_control(problem):
            return None
        return "the problem does not offer the optimal-control protocol (optimizers.exact.protocol.MEMBERS)"

    def evaluations(self, pop_size: int) -> tuple[int, int]:
        return 1, 0

    def session(self, problem):
        raise NotImplementedError

    def init(self, ctx) -> Plan:
        plan = self.session(ctx.problem).solve(ctx.problem)
        ctx.evaluate(plan.controls[:, None, :])
        return plan

    def step(self, ctx, state: Plan) -> Plan:
        return state
