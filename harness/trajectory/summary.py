"""The metrics of one closed-loop run (:func:`run_summary`), computed when it is stored and again
when it is reported:

- ``formation_s``: the first time |delta| is within 2 deg of 0 or 180 (|sin delta| <= sin 2 deg);
  ``optimum_s``: the first time it is within 2 deg of the posture's optimum (0 for postures 1 and 3,
  180 for 2 and 4, the paper's outcome; the cost has both zero-error branches, so a solver may
  form the other one);
- ``error_0``, ``error_77``, ``error_200``, ``error_end``: tracking error (m) at 0, 77 s, 200 s and
  the end, and the reduction factors ``error_0 / error_77`` and ``error_0 / error_200``;
- ``min_clearance_m``: the least signed distance to a zone along the whole path (straight segments
  between states, sampled); ``collisions``: steps whose segment enters a zone;
- ``solve_median_ms``, ``solve_p95_ms``: time per step (a lockstep batch's time divided by its seeds);
- ``objective_mean``: the exact horizon cost per step; ``gap_median``, ``gap_p95``: per-step
  optimality gap J - J_IPOPT against IPOPT solved on the same state (the better of its own
  warm-started solve and a solve from the controller's plan; negative: better than IPOPT's local
  optimum), over the steps that carry a reference (``reference_steps``: all, or every k-th with
  ``reference_every = k``) where IPOPT converged (``reference_success_rate``: the share of those
  steps); ``gap_share_1e-6``: the share of them within 1e-6 of IPOPT (J - J_IPOPT <= 1e-6);
  ``objective_ratio``: sum J / sum J_IPOPT over them; ``time_ratio``: median time per step
  over IPOPT's median on the same states;
- ``evaluations_median``, ``iterations_median``, ``success_rate``.

:func:`holding` is what the report adds from the series alone (so canonical data give it too): whether
the configuration is *held* once formed, not only reached.
"""

from __future__ import annotations

import math

import numpy as np

FORM_DEG = 2.0
CHECKPOINTS = (77.0, 200.0)
COUNTS = ("collisions", "reference_steps")  # the integer metrics; the rest are floats
TIGHT_GAP = 1e-6  # a step "within" IPOPT's local optimum: J - J_IPOPT <= TIGHT_GAP


def _first_time(mask: np.ndarray, t: np.ndarray) -> float:
    return float(t[np.argmax(mask)]) if mask.any() else math.nan


def _off(delta, target_deg) -> np.ndarray:
    """|δ - target| wrapped to [0, 180] degrees."""
    return np.abs(((delta - target_deg) + 180) % 360 - 180)


def holding(t: np.ndarray, delta: np.ndarray, optimum_deg: float | None) -> dict:
    """``held_share``: from the first time |δ| is within FORM_DEG of the posture's optimum to the end,
    the share of that time it stays there (time-weighted over the samples; NaN if never reached);
    ``end_branch_deg``: the configuration formed at the end, 0 or 180 (within FORM_DEG of either branch
    of the cost's zero error), else NaN."""
    end = float(delta[-1])
    branch = next((b for b in (0.0, 180.0) if _off(end, b) <= FORM_DEG), math.nan)
    if optimum_deg is None:
        return {"held_share": math.nan, "end_branch_deg": branch}
    near = _off(delta, optimum_deg) <= FORM_DEG
    if not near.any():
        return {"held_share": math.nan, "end_branch_deg": branch}
    first = int(np.argmax(near))
    dt = np.diff(t[first:])  # each sample holds until the next one
    share = float(np.sum(dt[near[first:-1]]) / np.sum(dt)) if dt.size and np.sum(dt) > 0 else 1.0
    return {"held_share": share, "end_branch_deg": branch}


def referenced(series: dict) -> np.ndarray:
    """The steps of a run's series that carry a reference solve: those whose ``reference_objective`` is a
    number (every step, or every k-th with ``reference_every = k``; none without a reference)."""
    return ~np.isnan(np.asarray(series["reference_objective"], dtype=float))


def run_summary(series: dict, scenario) -> dict:
    """The metrics of one run's series (see the module docstring)."""
    t, delta, error = series["t_s"], series["delta_deg"], series["error_m"]
    J, ref = series["objective"], series["reference_objective"]
    solve = series["solve_s"] * 1e3
    near = np.abs(np.sin(np.radians(delta))) <= math.sin(math.radians(FORM_DEG))
    out = {
        "formation_s": _first_time(near, t),
        "optimum_s": math.nan if scenario.optimum_deg is None else _first_time(
            _off(delta, scenario.optimum_deg) <= FORM_DEG, t),
        "error_0": float(error[0]),
        "error_end": float(error[-1]),
        "min_clearance_m": float(np.min(series["path_clearance_m"])),
        "collisions": int(np.sum(series["path_clearance_m"] <= 0)),
        "solve_median_ms": float(np.median(solve)),
        "solve_p95_ms": float(np.percentile(solve, 95)),
        "objective_mean": float(np.mean(J)),
        "evaluations_median": float(np.median(series["evaluations"])),
        "iterations_median": float(np.median(series["iterations"])),
        "success_rate": float(np.mean(series["success"])),
    }
    for c in CHECKPOINTS:
        e = float(np.interp(c, t, error)) if c <= t[-1] else math.nan
        out[f"error_{c:g}"] = e
        out[f"reduction_{c:g}"] = math.nan if math.isnan(e) else out["error_0"] / e if e > 0 else math.inf
    carried = referenced(series)
    solved = series["reference_success"].astype(bool) & carried
    gap = (J - ref)[solved]
    out["reference_steps"] = int(np.sum(carried))
    out["reference_success_rate"] = float(np.sum(solved) / np.sum(carried)) if carried.any() else math.nan
    out["gap_median"] = float(np.median(gap)) if gap.size else math.nan
    out["gap_p95"] = float(np.percentile(gap, 95)) if gap.size else math.nan
    out["gap_share_1e-6"] = float(np.mean(gap <= TIGHT_GAP)) if gap.size else math.nan
    out["objective_ratio"] = float(np.sum(J[solved]) / np.sum(ref[solved])) if gap.size and np.sum(ref[solved]) > 0 \
        else math.nan
    ref_time = series["reference_solve_s"][solved]
    out["time_ratio"] = float(np.median(series["solve_s"]) / np.median(ref_time)) if ref_time.size else math.nan
    return out
