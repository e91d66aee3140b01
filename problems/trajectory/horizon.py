"""The receding-horizon observation problem (Eqs. 54-57) as a ``Problem``.

At step k the decision is the control sequence ``u_k ... u_{k+Np-1}`` as unit controls (see
:mod:`problems.trajectory.uav`), flattened stage-wise: ``X = [z_v,0, z_omega,0, z_v,1, ...]``,
``D = 2 Np``, box [-1, 1] (Eqs. 2-3, the constraints L_v, L_omega of Eq. 57). The model is rolled
forward from the current state (Eq. 4, the equality constraint of Eq. 57) and the cost is

    I_o + J_h = sum_{j=1}^{Np} ( ||e(x_{k+j})|| + sum_zones O(s_zone(x_{k+j})) )      (Eqs. 54-56)

with the target moved to its position at each predicted time. The terms at j = 0 (the current
state) do not depend on the decision and are left out, so I_o and J_h run over the same Np
predicted states (the paper's sums, k..k+Np and k..k+Np-1, differ by one term and include that
constant).

Per-run parameters carry a leading runs axis R (``state`` (R, 5), ``target`` (R, 3), ``warm`` (R, D)),
so one call ``problem(X)`` with X ``(R, N, D)`` evaluates R independent closed loops in lockstep.

The cost is written once over an array namespace (:mod:`problems.trajectory.namespace`): the
methods ``initial_state``, ``dynamics``, ``residual``, ``clearances``, ``penalty`` and ``stage_cost``
take ``xp`` and a parameter vector ``p`` (NumPy: ``(R, P)``; CasADi: a symbol of length P), which is
the protocol the exact solvers build from (``optimizers.exact.protocol.OptimalControlProblem``).
Parameter layout: ``[state (5), target position (3), target velocity (3), platform (3), ellipses
(4 x Ze: cx, cy, ax, ay), rectangles (4 x Zr: cx, cy, half width, half height)]``.

``problem(X)`` under the default error model (Eq. 53) runs a compiled twin of this NumPy cost with
the same bits (:mod:`problems.trajectory.compiled`); other models evaluate the formulas on NumPy.
"""

from __future__ import annotations

import copy
import dataclasses

import numpy as np

from problems.base import Problem
from problems.trajectory import compiled
from problems.trajectory.errors import ConfigurationError
from problems.trajectory.hazards import avoidance, ellipse_distance, rectangle_distance
from problems.trajectory.namespace import NUMPY, casadi_namespace, magnitude
from problems.trajectory.scenarios import Scenario
from problems.trajectory.scenarios import scenario as get_scenario
from problems.trajectory.uav import CONTROL, STATE


class HorizonError(ValueError):
    """Bad horizon-problem input (Np < 1, parameters of the wrong shape)."""


@dataclasses.dataclass(frozen=True)
class Cost:
    """How the hazards and the error enter the cost.

    margin : avoidance distance m of the penalty, m (Eq. 6's R_a on the boundary distance; ours 500).
    penalty_floor : below this distance the barrier continues as its Taylor expansion, m (5 for the
        metaheuristics: O = 1e8 there; a gradient solver uses its safety distance).
    abs_eps : smoothing of ||e|| as sqrt(||e||^2 + eps^2) - eps, m (0: exact).
    distance_eps : smoothing of the rectangles' outside norm, m (0: exact).
    """

    margin: float = 500.0
    penalty_floor: float = 5.0
    abs_eps: float = 0.0
    distance_eps: float = 0.0


def _per_run(values, width: int, label: str) -> np.ndarray:
    array = np.asarray(values, dtype=float)
    if array.ndim == 1:
        array = array[None, :]
    if array.ndim != 2 or array.shape[1] != width:
        raise HorizonError(f"{label} must be shaped (R, {width}) (a leading runs axis), got {np.shape(values)}")
    return array


class HorizonProblem(Problem):
    """Eqs. (54)-(57) at the current state of R closed loops.

    Parameters
    ----------
    scenario : Scenario or str
        The posture (platform, target, zones, UAV).
    horizon : int
        Np, the number of predicted steps (ours: 10).
    model : tracking-error model
        :class:`~problems.trajectory.errors.ConfigurationError` (Eq. 53) by default.
    cost : Cost
        Penalty margin and floor, smoothing.
    state, target, warm : arrays with a leading runs axis, optional
        Current UAV states (R, 5), target positions (R, 3), warm starts (R, 2 Np); default: the
        scenario's start, one run, the cruise plan (z = 0).
    """

    n_state = len(STATE)
    n_control = len(CONTROL)

    def __init__(self, scenario, horizon: int = 10, model=None, cost: Cost = Cost(), *, state=None, target=None,
                 warm=None):
        if isinstance(horizon, bool) or not isinstance(horizon, (int, np.integer)) or horizon < 1:
            raise HorizonError(f"the horizon Np must be an integer >= 1, got {horizon!r}")
        self.scenario: Scenario = get_scenario(scenario)
        self.horizon = int(horizon)
        self.model = model if model is not None else ConfigurationError()
        self.cost = cost
        super().__init__(f"trajectory-{self.scenario.name}", self.n_control * self.horizon, -1.0, 1.0)
        self.control_lower = np.full(self.n_control, -1.0)
        self.control_upper = np.full(self.n_control, 1.0)
        self.state_scale = self.scenario.uav.state_scale
        self._layout(self.scenario.hazards)
        start = self.scenario.initial_state() if state is None else state
        self._set(start, self.scenario.target.position(0.0) if target is None else target,
                  np.zeros(self.dim) if warm is None else warm)

    def _layout(self, hazards) -> None:
        """The parameter layout for the zones of ``hazards``."""
        self.n_ellipses, self.n_rectangles = len(hazards.ellipses), len(hazards.rectangles)
        zones = np.concatenate([hazards.ellipse_parameters.ravel(), hazards.rectangle_parameters.ravel()])
        self._fixed = np.concatenate([self.scenario.target.velocity, self.scenario.platform, zones])
        self.n_parameters = 8 + self._fixed.size
        self._in_reach = None

    def in_reach(self) -> "HorizonProblem":
        """This problem without the zones no run can come within the margin of over the horizon.

        Their penalty is exactly 0 (every clearance above the margin, by the bounds of
        :meth:`~problems.trajectory.hazards.HazardField.within` and the UAV's reach), so the NumPy
        cost is unchanged, bit for bit; the exact solvers keep the full layout (one build serves
        every state).
        """
        if self._in_reach is None:
            hazards = self.scenario.hazards
            reach = self.scenario.uav.reach(np.abs(self.state[:, 3]), self.horizon)
            near = hazards.within(self.state[:, :2], reach, self.cost.margin + self.cost.distance_eps)
            if len(near) == len(hazards):
                self._in_reach = self
            else:
                self._in_reach = copy.copy(self)
                self._in_reach._layout(near)
                self._in_reach._in_reach = self._in_reach
        return self._in_reach

    def _set(self, state, target, warm) -> None:
        self.state = _per_run(state, self.n_state, "state")
        self.target = _per_run(target, 3, "target")
        self.warm = _per_run(warm, self.dim, "warm")
        self._in_reach = None
        runs = {len(self.state), len(self.target), len(self.warm)} - {1}
        if len(runs) > 1:
            raise HorizonError(f"state, target and warm have different numbers of runs: {sorted(runs)}")

    def at(self, state, target, warm) -> "HorizonProblem":
        """The same problem at other current states, target positions and warm starts (R runs)."""
        other = copy.copy(self)
        other._set(state, target, warm)
        return other

    def smoothed(self, **cost) -> "HorizonProblem":
        """The same problem with other cost settings (``abs_eps``, ``distance_eps``, ``penalty_floor``...)."""
        other = copy.copy(self)
        other.cost = dataclasses.replace(self.cost, **cost)
        other._in_reach = None
        return other

    @property
    def n_runs(self) -> int:
        return max(len(self.state), len(self.target), len(self.warm))

    def structure(self) -> tuple:
        """What a solver built from this problem depends on (everything else is a parameter)."""
        return (type(self).__name__, self.horizon, self.n_ellipses, self.n_rectangles, self.model,
                self.scenario.uav, self.cost)

    def spec(self) -> dict:
        return {"problem": self.name, "dim": self.dim, "horizon": self.horizon, "model": self.model.name,
                "model_params": dataclasses.asdict(self.model), "cost": dataclasses.asdict(self.cost)}

    def namespace(self, name: str):
        """The array namespace the formulas are written against: ``"numpy"`` or ``"casadi"``."""
        return {"numpy": lambda: NUMPY, "casadi": casadi_namespace}[name]()

    # -- per-run parameters -------------------------------------------------------------------

    def parameters(self) -> np.ndarray:
        """The numeric parameter vectors, one per run: ``(R, P)`` (layout in the module docstring)."""
        R = self.n_runs
        return np.concatenate([np.broadcast_to(self.state, (R, 5)), np.broadcast_to(self.target, (R, 3)),
                               np.broadcast_to(self._fixed, (R, self._fixed.size))], axis=1)

    def warm_start(self) -> np.ndarray:
        """The warm starts ``(R, D)`` (the previous plan shifted by one step)."""
        return np.broadcast_to(self.warm, (self.n_runs, self.dim))

    # -- the model, over an array namespace ------------------------------------------------------

    def initial_state(self, xp, p):
        return tuple(xp.scalar(p, i) for i in range(self.n_state))

    def dynamics(self, xp, state, control, p):
        """Eq. (4) under unit controls ``control = (z_v, z_omega)``."""
        return self.scenario.uav.step(xp, state, *control)

    def _target(self, xp, stage, p):
        Ts = self.scenario.uav.Ts
        return tuple(xp.scalar(p, 5 + i) + xp.scalar(p, 8 + i) * (Ts * stage) for i in range(3))

    def _platform(self, xp, p):
        return tuple(xp.scalar(p, 11 + i) for i in range(3))

    def residual(self, xp, state, stage, p):
        """The tracking-error vector of the model at predicted stage ``stage`` (Eqs. 48/53/28)."""
        uav = (state[0], state[1], self.scenario.uav.altitude)
        return self.model.components(xp, uav, state[2], self._platform(xp, p), self._target(xp, stage, p))

    def clearances(self, xp, state, stage, p) -> list:
        """Signed distances to the zones (ellipses, then rectangles), each over the zone axis."""
        px, py = xp.zone_axis(state[0]), xp.zone_axis(state[1])
        out, at, Ze, Zr = [], 14, self.n_ellipses, self.n_rectangles
        if Ze:
            out.append(ellipse_distance(xp, px, py, *(xp.block(p, at + i * Ze, at + (i + 1) * Ze) for i in range(4))))
        at += 4 * Ze
        if Zr:
            rect = (xp.block(p, at + i * Zr, at + (i + 1) * Zr) for i in range(4))
            out.append(rectangle_distance(xp, px, py, *rect, eps=self.cost.distance_eps))
        return out

    def penalty(self, xp, s):
        """O(s) of Eq. (56) on the boundary distance (see :func:`problems.trajectory.hazards.avoidance`)."""
        return avoidance(xp, s, self.cost.margin, self.cost.penalty_floor)

    def stage_cost(self, xp, state, stage, p):
        """||e_m|| + sum_zones O_n at one predicted stage (or at all of them, broadcast)."""
        cost = magnitude(xp, self.residual(xp, state, stage, p), self.cost.abs_eps)
        for s in self.clearances(xp, state, stage, p):
            cost = cost + xp.sum_zones(self.penalty(xp, s))
        return cost

    # -- the Problem contract -------------------------------------------------------------------

    def rollout(self, X) -> tuple:
        """Predicted states ``(x, y, psi, v, omega)`` for controls ``X`` ``(R, n, D)``: each ``(R, n, Np)``."""
        p = self.parameters()
        z = X.reshape(X.shape[:-1] + (self.horizon, self.n_control))
        shape = (max(len(p), X.shape[0]),) + X.shape[1:-1] + (self.horizon,)
        stages = tuple(np.empty(shape) for _ in range(self.n_state))
        state = self.initial_state(NUMPY, p)
        for j in range(self.horizon):
            state = self.dynamics(NUMPY, state, (z[..., j, 0:1], z[..., j, 1:2]), p)
            for out, value in zip(stages, state):
                out[..., j : j + 1] = value
        return stages

    def evaluate(self, X: np.ndarray) -> np.ndarray:
        lead = X.shape[:-1]
        X = X.reshape((1, 1) + X.shape) if X.ndim == 1 else X[:, None, :] if X.ndim == 2 else X
        R = X.shape[0]
        if self.n_runs not in (1, R):
            raise HorizonError(f"{self.name}: X has {R} runs along its first axis; the problem has {self.n_runs} "
                               "(points are (R, ..., D) with one leading entry per run)")
        X = X.reshape(R, -1, self.dim)
        near = self.in_reach()
        if compiled.applies(near, X):
            return compiled.horizon_cost(near, X, near.parameters()).reshape(lead)
        return near._evaluate_numpy(X).reshape(lead)

    def _evaluate_numpy(self, X: np.ndarray) -> np.ndarray:
        """The cost ``(R, N)`` of ``X`` ``(R, N, D)`` on NumPy: the definition the compiled twin reproduces."""
        states = self.rollout(X)
        stages = np.arange(1, self.horizon + 1, dtype=float)
        return self.stage_cost(NUMPY, states, stages, self.parameters()).sum(axis=-1)

    # -- measurements at the current state (for the closed loop and the reports) --------------

    def tracking_error(self) -> np.ndarray:
        """||e|| at the current state of each run ``(R,)`` (the model's exact error, no smoothing)."""
        state = tuple(np.broadcast_to(self.state, (self.n_runs, 5))[:, i, None, None] for i in range(5))
        e = magnitude(NUMPY, self.residual(NUMPY, state, 0.0, self.parameters()))
        return np.asarray(e).reshape(self.n_runs)


def shifted(plan: np.ndarray, n_control: int = 2) -> np.ndarray:
    """The previous plan shifted by one stage, its last stage repeated: the next warm start."""
    return np.concatenate([plan[..., n_control:], plan[..., -n_control:]], axis=-1)
