"""HHO.m's in-place hawk sweep as compiled loops (numba): the same numbers as the NumPy reference.

HHO.m moves its hawks one at a time inside ``X``, so hawk i reads X_m and X_rand after the hawks
before it have moved, and a dive's outcome depends on evaluations made in between. The sweep is
therefore a loop over the hawks, vectorised over runs. In NumPy each hawk costs some fifty calls on
(R, D) arrays, computed for every run whichever branch it takes; here each hawk is two compiled
calls, :func:`begin` (X_m and the dive's trial points) and :func:`finish` (the hawk's new position),
around the context's evaluations, and each run computes only the move it makes.
:meth:`~optimizers.metaheuristics.hho.HHO.in_place_reference` is the reference these loops are
tested against bit for bit: every expression below is evaluated in the order of the NumPy
functions it mirrors (named at each line), without fused multiply-adds or reassociation (numba's
default, ``fastmath=False``), and X_m is summed hawk by hawk in index order as NumPy's
``mean(axis=1)`` sums for D >= 2.

Branch codes, one per run and hawk (:func:`branches`): the move HHO.m makes.
"""

from __future__ import annotations

import numba
import numpy as np

from optimizers.metaheuristics.fused import _maximum, _minimum

PERCH_ON_FAMILY, PERCH_ON_TREE, SOFT_BESIEGE, HARD_BESIEGE, SOFT_DIVE, HARD_DIVE = range(6)

#: Column order of the per-hawk scalars handed to the loops: E, J, r1, r2, r3, r4.
SCALARS = ("E", "J", "r1", "r2", "r3", "r4")

_compiled = numba.njit(cache=True, error_model="numpy", nogil=True)


def branches(far, near, family, still) -> np.ndarray:
    """The move of every run and hawk, (R, N) int8, from the plan's masks (|E| >= 1, |E| < 0.5, q < 0.5, r >= 0.5)."""
    besiege = np.where(near, HARD_BESIEGE, SOFT_BESIEGE)
    dive = np.where(near, HARD_DIVE, SOFT_DIVE)
    explore = np.where(family, PERCH_ON_FAMILY, PERCH_ON_TREE)
    return np.where(far, explore, np.where(still, besiege, dive)).astype(np.int8)


@_compiled
def _clamp(x, lo, hi):
    """``Context.clip`` of one number: NumPy's ``minimum(maximum(x, lo), hi)``, NaN kept, the bound where
    ``x`` equals it (-0.0 and 0.0 as NumPy gives them)."""
    return _minimum(_maximum(x, lo), hi)


@_compiled
def begin(i, branch, scalars, start, prefix, rabbit, jump, lower, upper, clip, mean, trial_y, trial_z):
    """Hawk i's X_m (where its move reads it) and its dive's trial points Y, Z (where it dives).

    ``start`` (R, N, D) holds the positions at the start of the sweep, ``prefix`` (R, D) the running
    sum of the hawks before i as they have moved. X_m = (((prefix + x_i) + x_{i+1}) + ...) / N.
    Y is Eq. (7) (soft) or Eq. (12) (hard), Z = Y + S ∘ LF(D) (Eqs. 8, 11), both clamped first with
    ``clip`` (``clip_dives``), into ``trial_y`` and ``trial_z`` (R, D).
    """
    R, N, D = start.shape
    for r in range(R):
        b = branch[r, i]
        if b == PERCH_ON_TREE or b == HARD_DIVE:
            if i == 0:
                for d in range(D):
                    mean[r, d] = start[r, 0, d]
            else:
                for d in range(D):
                    mean[r, d] = prefix[r, d]
            for j in range(max(i, 1), N):
                for d in range(D):
                    mean[r, d] += start[r, j, d]
            for d in range(D):
                mean[r, d] = mean[r, d] / N
        if b == SOFT_DIVE or b == HARD_DIVE:
            E, J = scalars[r, i, 0], scalars[r, i, 1]
            for d in range(D):
                L, X = rabbit[r, d], start[r, i, d]
                target = mean[r, d] if b == HARD_DIVE else X
                Y = L - E * abs(J * L - target)  # dive(): X_rabbit - pull(J X_rabbit, target, E)
                Z = Y + jump[r, i, d]
                if clip:
                    Y, Z = _clamp(Y, lower[d], upper[d]), _clamp(Z, lower[d], upper[d])
                trial_y[r, d], trial_z[r, d] = Y, Z


@_compiled
def finish(i, branch, scalars, k, start, current, prefix, rabbit, lower, upper, mean, trial_y, trial_z,
           take_y, take_z):
    """Hawk i's new position in ``current`` (R, N, D) by its branch, and the running sum ``prefix``.

    ``current`` holds the hawks before i as moved and the others at their start; X_rand is
    ``current[k]``. A diving run takes Y where ``take_y``, else Z where ``take_z``, else stays.
    """
    R, N, D = start.shape
    for r in range(R):
        b = branch[r, i]
        E, J = scalars[r, i, 0], scalars[r, i, 1]
        L, X, x = rabbit[r], start[r, i], current[r, i]
        if b == PERCH_ON_FAMILY:  # perch_on_family(), Eq. (1)
            r1, twice_r2, X_rand = scalars[r, i, 2], 2 * scalars[r, i, 3], current[r, k[r, i]]
            for d in range(D):
                x[d] = X_rand[d] - r1 * abs(X_rand[d] - twice_r2 * X[d])
        elif b == PERCH_ON_TREE:  # perch_on_tree(): (X_rabbit - X_m) - r3 ((UB - LB) r4 + LB), Eq. (1)
            r3, r4 = scalars[r, i, 4], scalars[r, i, 5]
            for d in range(D):
                x[d] = (L[d] - mean[r, d]) - r3 * ((upper[d] - lower[d]) * r4 + lower[d])
        elif b == SOFT_BESIEGE:  # soft_besiege(), Eq. (4)
            for d in range(D):
                x[d] = (L[d] - X[d]) - E * abs(J * L[d] - X[d])
        elif b == HARD_BESIEGE:  # hard_besiege(), Eq. (6)
            for d in range(D):
                x[d] = L[d] - E * abs(L[d] - X[d])
        elif take_y[r]:  # rapid dives, Eqs. (10)/(13)
            x[:] = trial_y[r]
        elif take_z[r]:
            x[:] = trial_z[r]
        # else the diving hawk stays: current[r, i] is still its start
        if i == 0:
            prefix[r] = x
        else:
            for d in range(D):
                prefix[r, d] += x[d]
