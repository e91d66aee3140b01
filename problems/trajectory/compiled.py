"""A compiled twin of the horizon cost (Eqs. 54-57) under Eq. 53: NumPy's bits without NumPy's per-call cost.

:meth:`problems.trajectory.horizon.HorizonProblem.evaluate` on NumPy rolls R x N points forward
through some 40 small array operations per stage and as many again per zone kind, each a NumPy call
over a (R, N, Np) or (R, N, Np, Z) temporary. The kernel here does, point by point and stage by
stage, the same IEEE operations in the same order as the NumPy formulas of
:mod:`problems.trajectory.uav` (``step``), :mod:`problems.trajectory.errors`
(``ConfigurationError.components``), :mod:`problems.trajectory.namespace` (``magnitude``) and
:mod:`problems.trajectory.hazards` (``ellipse_distance``, ``rectangle_distance``, ``avoidance``):
products and quotients associate as the Python expressions do, ``x ** 2`` on arrays is ``x * x``
(NumPy's square), the constants the formulas compute in Python are computed here in Python the same
way, ``fmax``/``fmin`` are NumPy's ``maximum``/``minimum`` (NaN-propagating), the sums over the zones
and over the stages are :func:`~problems.numpy_order.numpy_column_sums` (NumPy's pairwise order),
and ``sin``/``cos``/``sqrt`` are the C library's, which NumPy's float64 ufuncs call under the numerics
profile (:mod:`harness.run.numerics`). (LLVM pairs the ``sin`` and ``cos`` of one heading into one
call of glibc's ``sincos``, which computes both with the routines of ``sin`` and ``cos``: the same
bits.) So every point has the same value on either path, bit for bit
(``tests/test_trajectory_compiled.py``); the NumPy path stays the definition.

The points of one run go through each stage together, one loop per formula over the run's N points,
so the divisions and square roots run as vector instructions (the same IEEE operations, four at a
time).

It serves the default error model (:class:`~problems.trajectory.errors.ConfigurationError`) with
any :class:`~problems.trajectory.horizon.Cost`, any number of ellipses and rectangles and horizons up
to :data:`~problems.numpy_order.NUMPY_SUM_MAX` (:func:`applies`); other problems keep NumPy.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from problems.numpy_order import NUMPY_SUM_MAX, numpy_column_sums
from problems.trajectory.errors import ConfigurationError, _rad
from problems.trajectory.hazards import _TINY, avoidance_expansion
from problems.trajectory.uav import UAV

_jit = numba.njit(cache=True, error_model="numpy", nogil=True)


@_jit
def _maximum(a, b):
    """``np.maximum`` on two floats (NaN propagates)."""
    return a if (a >= b or math.isnan(a)) else b


@_jit
def _minimum(a, b):
    """``np.minimum`` on two floats (NaN propagates)."""
    return a if (a <= b or math.isnan(a)) else b


@numba.njit(inline="always", error_model="numpy")
def _avoidance(s, m, f, slope, half_curvature):
    """``hazards.avoidance`` of one distance ``s``."""
    t = m / _minimum(_maximum(s, f), m)
    g = t * t - 1.0
    below = _minimum(s - f, 0.0)
    return g * g + slope * below + half_curvature * below * below


@_jit
def _stage_cost(x, y, T, p, q, Ze, Zr, err, pen, tiny_axes, penalties, zone_sum, acc, cost):
    """``cost[i]`` = the stage cost at predicted positions ``(x[i], y[i])``, target time ``T``."""
    N = x.size
    alpha, over2, abs_eps, abs_eps2, dist_eps, dist_eps2, tiny2 = err[0], err[1], err[2], err[3], err[4], err[5], err[6]
    m, f, slope, half_curvature = pen[0], pen[1], pen[2], pen[3]
    # ConfigurationError.components at the target's position at time T, and magnitude
    tx = p[q, 5] + p[q, 8] * T
    ty = p[q, 6] + p[q, 9] * T
    cx, cy = p[q, 11], p[q, 12]
    for i in range(N):
        ax, ay = cx - x[i], cy - y[i]
        bx, by = tx - x[i], ty - y[i]
        a = math.sqrt(ax * ax + ay * ay + over2)
        c = alpha * (ax * by - ay * bx) / a
        square = 0.0 + c * c
        if abs_eps == 0.0:
            cost[i] = math.sqrt(square)
        else:
            cost[i] = math.sqrt(square + abs_eps2) - abs_eps
    if Ze:  # ellipse_distance, avoidance, sum_zones
        for z in range(Ze):
            ex, ey = p[q, 14 + 2 * Ze + z], p[q, 14 + 3 * Ze + z]
            ox, oy, tz, out = p[q, 14 + z], p[q, 14 + Ze + z], tiny_axes[z], penalties[z]
            for i in range(N):
                qx = (x[i] - ox) / ex
                qy = (y[i] - oy) / ey
                k0 = math.sqrt(qx * qx + qy * qy + tiny2)
                sx, sy = qx / ex, qy / ey
                k1 = math.sqrt(sx * sx + sy * sy + tz)
                out[i] = _avoidance(k0 * (k0 - 1.0) / k1, m, f, slope, half_curvature)
        numpy_column_sums(penalties, Ze, zone_sum, acc)
        for i in range(N):
            cost[i] = cost[i] + zone_sum[i]
    if Zr:  # rectangle_distance, avoidance, sum_zones
        at = 14 + 4 * Ze
        for z in range(Zr):
            ox, oy, hx, hy = p[q, at + z], p[q, at + Zr + z], p[q, at + 2 * Zr + z], p[q, at + 3 * Zr + z]
            out = penalties[z]
            for i in range(N):
                qx = abs(x[i] - ox) - hx
                qy = abs(y[i] - oy) - hy
                px, py = _maximum(qx, 0.0), _maximum(qy, 0.0)
                outside = math.sqrt(px * px + py * py + dist_eps2) - dist_eps
                out[i] = _avoidance(outside + _minimum(_maximum(qx, qy), 0.0), m, f, slope, half_curvature)
        numpy_column_sums(penalties, Zr, zone_sum, acc)
        for i in range(N):
            cost[i] = cost[i] + zone_sum[i]


@_jit
def _horizon_cost(X, p, Np, Ze, Zr, dyn, err, pen, out):
    """The horizon cost of points ``X`` (R, N, 2 Np) at parameters ``p`` (R or 1, P): ``out`` (R, N).

    ``dyn`` = (v0, v_max, omega_max, Ts, Ts / tau_v, Ts / tau_omega);
    ``err`` = (radians(alpha_se), overflight^2, abs_eps, abs_eps^2, distance_eps, distance_eps^2, _TINY^2);
    ``pen`` = (margin, floor, slope, 0.5 * curvature). Run by run, stage by stage, over the run's
    points at once (the state of point i in ``x[i]``...; the stage costs in ``stage_cost[j, i]``).
    """
    v_0, v_max, omega_max, Ts, cv, comega = dyn[0], dyn[1], dyn[2], dyn[3], dyn[4], dyn[5]
    R, N = X.shape[0], X.shape[1]
    x, y, psi, v, omega = np.empty(N), np.empty(N), np.empty(N), np.empty(N), np.empty(N)
    cos_psi, sin_psi = np.empty(N), np.empty(N)
    stage_cost = np.empty((Np, N))
    penalties = np.empty((max(Ze, Zr, 1), N))
    zone_sum, total = np.empty(N), np.empty(N)
    acc = np.empty((8, N))
    tiny_axes = np.empty(max(Ze, 1))  # (_TINY / fmin(ax, ay)) ** 2, per ellipse
    for r in range(R):
        q = 0 if p.shape[0] == 1 else r
        for z in range(Ze):
            t = _TINY / _minimum(p[q, 14 + 2 * Ze + z], p[q, 14 + 3 * Ze + z])
            tiny_axes[z] = t * t
        # uav.step from the current state (the same for every point, but for the controls)
        x0, y0, psi0, v0, omega0 = p[q, 0], p[q, 1], p[q, 2], p[q, 3], p[q, 4]
        flown = Ts * v0
        x1, y1, psi1 = x0 + flown * math.cos(psi0), y0 + flown * math.sin(psi0), psi0 + Ts * omega0
        for i in range(N):
            x[i], y[i], psi[i] = x1, y1, psi1
            v[i] = v0 + cv * (v_0 + v_max * X[r, i, 0] - v0)
            omega[i] = omega0 + comega * (omega_max * X[r, i, 1] - omega0)
        _stage_cost(x, y, Ts * 1.0, p, q, Ze, Zr, err, pen, tiny_axes, penalties, zone_sum, acc, stage_cost[0])
        for j in range(1, Np):
            for i in range(N):  # a loop of its own: LLVM pairs the two calls into one sincos
                cos_psi[i] = math.cos(psi[i])
                sin_psi[i] = math.sin(psi[i])
            for i in range(N):  # uav.step
                flown = Ts * v[i]
                x[i] = x[i] + flown * cos_psi[i]
                y[i] = y[i] + flown * sin_psi[i]
                psi[i] = psi[i] + Ts * omega[i]
                v[i] = v[i] + cv * (v_0 + v_max * X[r, i, 2 * j] - v[i])
                omega[i] = omega[i] + comega * (omega_max * X[r, i, 2 * j + 1] - omega[i])
            _stage_cost(x, y, Ts * float(j + 1), p, q, Ze, Zr, err, pen, tiny_axes, penalties, zone_sum, acc,
                        stage_cost[j])
        numpy_column_sums(stage_cost, Np, total, acc)
        for i in range(N):
            out[r, i] = total[i]


#: The methods of HorizonProblem whose formulas the kernel reproduces (a subclass overriding one keeps NumPy).
_FORMULAS = ("parameters", "rollout", "initial_state", "dynamics", "_target", "_platform", "residual", "clearances",
             "penalty", "stage_cost", "_evaluate_numpy")


def applies(problem, X: np.ndarray) -> bool:
    """Whether the kernel computes ``problem``'s NumPy cost of ``X`` (R, N, D) (else: the NumPy path)."""
    # imported here: horizon imports this module
    from problems.trajectory.horizon import HorizonProblem

    cls = type(problem)
    return ((cls is HorizonProblem or all(getattr(cls, name) is getattr(HorizonProblem, name) for name in _FORMULAS))
            and type(problem.model) is ConfigurationError and type(problem.scenario.uav) is UAV
            and X.dtype == np.float64 and 1 <= problem.horizon <= NUMPY_SUM_MAX
            and problem.n_ellipses <= NUMPY_SUM_MAX and problem.n_rectangles <= NUMPY_SUM_MAX)


def _constants(problem) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The Python-float constants of the NumPy formulas, computed as they compute them."""
    uav, model, cost = problem.scenario.uav, problem.model, problem.cost
    dyn = (uav.v0, uav.v_max, uav.omega_max, uav.Ts, uav.Ts / uav.tau_v, uav.Ts / uav.tau_omega)  # UAV.step
    eps, deps = cost.abs_eps, cost.distance_eps
    err = (_rad(model.alpha_se_deg), model.overflight_m**2,  # ConfigurationError.components
           eps, eps * eps, deps, deps * deps, _TINY**2)  # magnitude, rectangle_distance, ellipse_distance
    m, f, slope, curvature = avoidance_expansion(cost.margin, cost.penalty_floor)  # hazards.avoidance
    pen = (m, f, slope, 0.5 * curvature)
    return tuple(np.array(c, dtype=np.float64) for c in (dyn, err, pen))


def horizon_cost(problem, X: np.ndarray, p: np.ndarray) -> np.ndarray:
    """The cost ``(R, N)`` of ``X`` (R, N, D) float64 at ``problem``'s parameters ``p`` (R or 1, P)."""
    X = np.require(X, np.float64, "CW")  # contiguous and writable: one compiled signature
    p = np.require(p, np.float64, "CW")
    out = np.empty(X.shape[:2])
    _horizon_cost(X, p, problem.horizon, problem.n_ellipses, problem.n_rectangles, *_constants(problem), out)
    return out
