"""The 15 benchmark functions of the AEDBO paper's Table 1 ("Benchmark function"), plus ``f12-authors``.

Formulas follow Yao, Liu & Lin, "Evolutionary programming made faster", IEEE TEVC 3(2), 1999 (their
f1-f4, f8, f10, f11, f14, f15, f18-f23) and Jamil & Yang, IJMMNO 4(2), 2013, with two typos of the
printed Table corrected: f3 sums x_j for j <= i, and f9 sums *squared* residuals (the Table prints
^-1).  Domains are exactly the ones Table 1 prints; where they differ from the classical suite (Yao et
al.; Mirjalili's ``Get_Functions_details.m``) the last column says so.

====  =================  ==  ==================  =====================  =========================
row   function           D   Table 1 domain      classical domain       f* (full precision)
====  =================  ==  ==================  =====================  =========================
f1    Sphere             30  [-100, 100]         same                   0
f2    Schwefel 2.22      30  [-10, 10]           same                   0
f3    Schwefel 1.2       30  [-100, 100]         same                   0
f4    Schwefel 2.21      30  [-100, 100]         same                   0
f5    Schwefel 2.26      30  [-500, 500]         same                   -418.9828872724337 * D
f6    Ackley             30  [-32, 32]           same                   0 (Table: 8.8818e-16)
f7    Griewank           30  [-600, 600]         same                   0
f8    Shekel's foxholes  2   [-65.53, 65.53]     [-65.536, 65.536]      0.9980038377944502
f9    Kowalik            4   [-5, 5]             same                   3.0748598780560606e-4
f10   Goldstein-Price    2   [-5, 5]             [-2, 2]                3
f11   Hartman 3          3   [0, 1]              same                   -3.8627821478207554
f12   Hartman 6          6   [0, 1]              same                   -3.3223680114155147
f13   Shekel 5           4   [0, 10]             same                   -10.153199679058227
f14   Shekel 7           4   [0, 10]             same                   -10.40294056681866
f15   Shekel 10          4   [0, 10]             same                   -10.536409816692043
====  =================  ==  ==================  =====================  =========================

f1-f7 accept any D >= 1; f8-f15 are defined only for the D shown. All are registered with their
compiled twins (:mod:`problems.classical_kernels`: the same bits, without NumPy's per-call cost on
the few points an optimizer evaluates at a time; f1-f7 up to D = 128, their NumPy forms above).  The different domains of f8 and
f10 do not move their minima (f10 >= 3 on all of R^2, with equality only at (0, -1)).

The optima and minimisers were computed once, offline: multi-start L-BFGS-B over the box, then a
Newton polish in 60-digit decimal arithmetic on an independent scalar transcription of each
formula (|grad f(x*)| < 1e-57); f* is f at that x*, correctly rounded to float64.  The published
minimisers are rounded to 4-6 digits, and some published f* are float evaluations 1-2 ulp off.

Constant variants (see Surjanovic & Bingham's SFU library for the alternatives):

- Hartman 3, p[4,1] = 0.03815 (Mirjalili's code, Jamil & Yang; SFU writes 0.0381).
- Hartman 6, p[3,2] = 0.1451 for ``f12`` (Hartman 1973, SFU); ``f12-authors`` uses the 0.1415 of
  Mirjalili's, Heidari's and Xue's ``Get_Functions_details.m``, whose optimum is -3.321995171584242.
- Shekel, a_7 = (5, 5, 3, 3) (Dixon-Szegő, Yao et al., Mirjalili's code; SFU writes (5, 3, 5, 3)).
"""

from __future__ import annotations

import numpy as np

from . import classical_kernels as kernels
from .base import Function, frozen_array
from .registry import register

YAO = "Yao, Liu & Lin, IEEE TEVC 3(2), 1999"

#: The paper's three classes of its Table 1 (Sec. 4.1): f1-f4 single-peak, f5-f7 multi-peak, f8-f15
#: fixed-dimension multi-peak. The leaderboard's function groups (a variant, e.g. ``f1-shifted``, is
#: in the group of its base).
TABLE1_GROUPS = {
    **{f"f{i}": "unimodal f1-f4" for i in range(1, 5)},
    **{f"f{i}": "multimodal f5-f7" for i in range(5, 8)},
    **{f"f{i}": "fixed-dimension multimodal f8-f15" for i in range(8, 16)},
}
JAMIL_YANG = "Jamil & Yang, IJMMNO 4(2), 2013"


# ---------------------------------------------------------------------------------------------
# Constants
# ---------------------------------------------------------------------------------------------

_FOXHOLE_GRID = np.array([-32.0, -16.0, 0.0, 16.0, 32.0])
#: Shekel's foxholes centres a_{ij}, shape (2, 25): column j runs over the 5x5 grid, x1 fastest.
FOXHOLES_A = frozen_array([np.tile(_FOXHOLE_GRID, 5), np.repeat(_FOXHOLE_GRID, 5)])
#: The weights j = 1..25 of the foxholes.
FOXHOLES_J = frozen_array(np.arange(1, 26))

#: Kowalik's observations a_i and abscissae b_i = 1 / (0.25, 0.5, 1, 2, 4, ..., 16).
KOWALIK_A = frozen_array(
    [0.1957, 0.1947, 0.1735, 0.1600, 0.0844, 0.0627, 0.0456, 0.0342, 0.0323, 0.0235, 0.0246]
)
KOWALIK_B = frozen_array(1.0 / np.array([0.25, 0.5, 1, 2, 4, 6, 8, 10, 12, 14, 16]))

#: Hartman weights c_i, shared by the 3- and 6-dimensional functions.
HARTMAN_C = frozen_array([1.0, 1.2, 3.0, 3.2])
HARTMAN3_A = frozen_array([[3, 10, 30], [0.1, 10, 35], [3, 10, 30], [0.1, 10, 35]])
HARTMAN3_P = frozen_array(
    [[0.3689, 0.1170, 0.2673], [0.4699, 0.4387, 0.7470], [0.1091, 0.8732, 0.5547], [0.03815, 0.5743, 0.8828]]
)
HARTMAN6_A = frozen_array(
    [
        [10, 3, 17, 3.5, 1.7, 8],
        [0.05, 10, 17, 0.1, 8, 14],
        [3, 3.5, 1.7, 10, 17, 8],
        [17, 8, 0.05, 10, 0.1, 14],
    ]
)
HARTMAN6_P = frozen_array(
    [
        [0.1312, 0.1696, 0.5569, 0.0124, 0.8283, 0.5886],
        [0.2329, 0.4135, 0.8307, 0.3736, 0.1004, 0.9991],
        [0.2348, 0.1451, 0.3522, 0.2883, 0.3047, 0.6650],
        [0.4047, 0.8828, 0.8732, 0.5743, 0.1091, 0.0381],
    ]
)


def _replaced(array, index, value):
    """A read-only copy of ``array`` with the entry at ``index`` set to ``value``."""
    copy = np.array(array)
    copy[index] = value
    return frozen_array(copy)


#: HARTMAN6_P with p[3,2] = 0.1415, as written in the GWO/WOA/HHO/DBO ``Get_Functions_details.m``.
HARTMAN6_P_AUTHORS = _replaced(HARTMAN6_P, (2, 1), 0.1415)

#: Shekel centres a_i (10, 4) and widths c_i; Shekel m uses the first m rows.
SHEKEL_A = frozen_array(
    [
        [4, 4, 4, 4],
        [1, 1, 1, 1],
        [8, 8, 8, 8],
        [6, 6, 6, 6],
        [3, 7, 3, 7],
        [2, 9, 2, 9],
        [5, 5, 3, 3],
        [8, 1, 8, 1],
        [6, 2, 6, 2],
        [7, 3.6, 7, 3.6],
    ]
)
SHEKEL_C = frozen_array([0.1, 0.2, 0.2, 0.4, 0.4, 0.6, 0.3, 0.7, 0.5, 0.5])

#: Schwefel 2.26: the root of tan(sqrt(x)) = -sqrt(x)/2 and the value of -x sin(sqrt|x|) there.
#: (420.9687463225732, often quoted, is off in the 9th digit; its f agrees to float precision.)
SCHWEFEL_2_26_ARGMIN = 420.96874635998205
SCHWEFEL_2_26_MIN = -418.9828872724337


# ---------------------------------------------------------------------------------------------
# Functions: pure, vectorised, (..., D) -> (...)
# ---------------------------------------------------------------------------------------------


def sphere(X):
    """Sphere, Table 1 f1 (Yao f1): sum_i x_i^2."""
    return np.sum(X**2, axis=-1)


def schwefel_2_22(X):
    """Schwefel 2.22, Table 1 f2 (Yao f2): sum_i |x_i| + prod_i |x_i|."""
    magnitude = np.abs(X)
    return np.sum(magnitude, axis=-1) + np.prod(magnitude, axis=-1)


def schwefel_1_2(X):
    """Schwefel 1.2, Table 1 f3 (Yao f3): sum_i (sum_{j<=i} x_j)^2.

    Table 1 prints the inner sum as sum_{j=1}^{D} x_i, a typo.
    """
    return np.sum(np.cumsum(X, axis=-1) ** 2, axis=-1)


def schwefel_2_21(X):
    """Schwefel 2.21, Table 1 f4 (Yao f4): max_i |x_i|."""
    return np.max(np.abs(X), axis=-1)


def schwefel_2_26(X):
    """Schwefel 2.26, Table 1 f5 (Yao f8): sum_i -x_i sin(sqrt|x_i|).

    f* = -418.9828872724337 D at x_i = 420.96874635998205 (some papers add 418.9829 D to make f* = 0;
    Table 1 does not).
    """
    return np.sum(-X * np.sin(np.sqrt(np.abs(X))), axis=-1)


def ackley(X):
    """Ackley, Table 1 f6 (Yao f10).

    -20 exp(-0.2 sqrt(sum_i x_i^2 / D)) - exp(sum_i cos(2 pi x_i) / D) + 20 + e.

    f* = 0 at 0.  Table 1's 8.8818e-16 is a float artefact; in this summation order (Mirjalili's code)
    the float value at 0 is 4.44e-16, whereas the order the Table prints, 20 + e - ..., gives -4.44e-16,
    below f*.
    """
    dim = X.shape[-1]
    return (
        -20.0 * np.exp(-0.2 * np.sqrt(np.sum(X**2, axis=-1) / dim))
        - np.exp(np.sum(np.cos(2.0 * np.pi * X), axis=-1) / dim)
        + 20.0
        + np.e
    )


def griewank(X):
    """Griewank, Table 1 f7 (Yao f11): sum_i x_i^2 / 4000 - prod_i cos(x_i / sqrt(i)) + 1."""
    i = np.arange(1, X.shape[-1] + 1)
    return np.sum(X**2, axis=-1) / 4000.0 - np.prod(np.cos(X / np.sqrt(i)), axis=-1) + 1.0


def shekel_foxholes(X):
    """Shekel's foxholes, Table 1 f8 (Yao f14): [1/500 + sum_j 1 / (j + sum_i (x_i - a_ij)^6)]^-1.

    Table 1's domain is [-65.53, 65.53]^2; Yao et al. and Mirjalili's code use [-65.536, 65.536]^2.
    f* = 0.9980038377944502 near (-31.978, -31.978).
    """
    squared = (X[..., None, :] - FOXHOLES_A.T) ** 2
    sixth_powers = np.sum(squared * squared * squared, axis=-1)  # several times faster than ** 6
    return 1.0 / (1.0 / 500.0 + np.sum(1.0 / (FOXHOLES_J + sixth_powers), axis=-1))


def kowalik(X):
    """Kowalik, Table 1 f9 (Yao f15): sum_i [a_i - x1 (b_i^2 + b_i x2) / (b_i^2 + b_i x3 + x4)]^2.

    The residuals are squared; Table 1's exponent -1 is a typo.  Domain [-5, 5]^4 as in Yao et al.
    """
    x1, x2, x3, x4 = (X[..., k, None] for k in range(4))
    b = KOWALIK_B
    model = x1 * (b**2 + b * x2) / (b**2 + b * x3 + x4)
    return np.sum((KOWALIK_A - model) ** 2, axis=-1)


def goldstein_price(X):
    """Goldstein-Price, Table 1 f10 (Yao f18).

    [1 + (x1 + x2 + 1)^2 (19 - 14 x1 + 3 x1^2 - 14 x2 + 6 x1 x2 + 3 x2^2)]
    * [30 + (2 x1 - 3 x2)^2 (18 - 32 x1 + 12 x1^2 + 48 x2 - 36 x1 x2 + 27 x2^2)].

    Table 1's domain is [-5, 5]^2; Yao et al. and Mirjalili's code use [-2, 2]^2.  f* = 3 at (0, -1)
    on either; local minimum 84 at (1.8, 0.2).
    """
    x1, x2 = X[..., 0], X[..., 1]
    first = 1 + (x1 + x2 + 1) ** 2 * (19 - 14 * x1 + 3 * x1**2 - 14 * x2 + 6 * x1 * x2 + 3 * x2**2)
    second = 30 + (2 * x1 - 3 * x2) ** 2 * (18 - 32 * x1 + 12 * x1**2 + 48 * x2 - 36 * x1 * x2 + 27 * x2**2)
    return first * second


def hartman(X, c, a, p):
    """Hartman family, Table 1 f11/f12 (Yao f19/f20): -sum_i c_i exp(-sum_j a_ij (x_j - p_ij)^2)."""
    return -np.sum(c * np.exp(-np.sum(a * (X[..., None, :] - p) ** 2, axis=-1)), axis=-1)


def shekel(X, m):
    """Shekel m, Table 1 f13-f15 (Yao f21-f23): -sum_{i<=m} [(x - a_i)(x - a_i)^T + c_i]^-1."""
    squared_distance = np.sum((X[..., None, :] - SHEKEL_A[:m]) ** 2, axis=-1)
    return -np.sum(1.0 / (squared_distance + SHEKEL_C[:m]), axis=-1)


# ---------------------------------------------------------------------------------------------
# Registration
# ---------------------------------------------------------------------------------------------


def _scalable(name, fn, title, bound, *, optimum_per_coordinate=0.0, argmin_coordinate=0.0, source=YAO):
    """Register a Table 1 row defined for any D (default 30) on [-bound, bound]^D.

    Its x* repeats one coordinate and its f* is D times a per-coordinate value.
    """

    def factory(dim):
        return Function(
            fn,
            name=name,
            dim=dim,
            lower=-bound,
            upper=bound,
            optimum=dim * optimum_per_coordinate,
            minimiser=np.full(dim, argmin_coordinate),
            title=title,
            source=f"AEDBO Table 1 {name}; {source}",
        )

    register(name, factory, default_dim=30, fixed_dim=False, title=title)


def _fixed(name, fn, title, lower, upper, optimum, minimiser, *, row=None, source=YAO):
    """Register a fixed-dimension Table 1 row; D is the length of its minimiser."""

    def factory(dim):
        return Function(
            fn,
            name=name,
            dim=dim,
            lower=lower,
            upper=upper,
            optimum=optimum,
            minimiser=minimiser,
            title=title,
            source=f"AEDBO Table 1 {row or name}; {source}",
        )

    register(name, factory, default_dim=len(minimiser), fixed_dim=True, title=title)


_scalable("f1", kernels.sphere(sphere), "Sphere", 100.0)
_scalable("f2", kernels.schwefel_2_22(schwefel_2_22), "Schwefel 2.22", 10.0)
_scalable("f3", kernels.schwefel_1_2(schwefel_1_2), "Schwefel 1.2", 100.0)
_scalable("f4", kernels.schwefel_2_21(schwefel_2_21), "Schwefel 2.21", 100.0)
_scalable(
    "f5",
    kernels.schwefel_2_26(schwefel_2_26),
    "Schwefel 2.26",
    500.0,
    optimum_per_coordinate=SCHWEFEL_2_26_MIN,
    argmin_coordinate=SCHWEFEL_2_26_ARGMIN,
)
_scalable("f6", kernels.ackley(ackley), "Ackley", 32.0)
_scalable("f7", kernels.griewank(griewank), "Griewank", 600.0)

_fixed(
    "f8",
    kernels.foxholes(FOXHOLES_A, FOXHOLES_J),
    "Shekel's foxholes",
    -65.53,
    65.53,
    0.9980038377944502,
    [-31.97833483565697, -31.978334837300796],
)
_fixed(
    "f9",
    kernels.kowalik(KOWALIK_A, KOWALIK_B),
    "Kowalik",
    -5.0,
    5.0,
    3.0748598780560606e-4,
    [0.1928334529825086, 0.19083623878262915, 0.12311729627785713, 0.13576598998153702],
)
_fixed("f10", kernels.goldstein_price(), "Goldstein-Price", -5.0, 5.0, 3.0, [0.0, -1.0])
_fixed(
    "f11",
    kernels.hartman(HARTMAN_C, HARTMAN3_A, HARTMAN3_P),
    "Hartman 3",
    0.0,
    1.0,
    -3.8627821478207554,
    [0.11461433858967197, 0.5556488499718569, 0.8525469535208657],
    source=JAMIL_YANG,
)
_fixed(
    "f12",
    kernels.hartman(HARTMAN_C, HARTMAN6_A, HARTMAN6_P),
    "Hartman 6",
    0.0,
    1.0,
    -3.3223680114155147,
    [0.20168951100670543, 0.15001069182345797, 0.476873974221897,
     0.2753324304940561, 0.31165161660011326, 0.6573005340656203],
    source=f"{JAMIL_YANG}; p[3,2] = 0.1451 (Hartman 1973, SFU library)",
)
_fixed(
    "f12-authors",
    kernels.hartman(HARTMAN_C, HARTMAN6_A, HARTMAN6_P_AUTHORS),
    "Hartman 6 (p[3,2] = 0.1415)",
    0.0,
    1.0,
    -3.321995171584242,
    [0.2017076178851548, 0.14678094565327277, 0.47674485123221866,
     0.27534239096212715, 0.3116518752995117, 0.6572751642210496],
    row="f12",
    source="p[3,2] = 0.1415 as in Get_Functions_details.m of alimirjalili/GWO, alimirjalili/WOA, "
    "Heidari's HHO and Lancephil/Dung-Beetle-Optimizer",
)
_fixed(
    "f13",
    kernels.shekel(SHEKEL_A, SHEKEL_C, 5),
    "Shekel 5",
    0.0,
    10.0,
    -10.153199679058227,
    [4.000037152819676, 4.00013327659156, 4.000037152819676, 4.00013327659156],
)
_fixed(
    "f14",
    kernels.shekel(SHEKEL_A, SHEKEL_C, 7),
    "Shekel 7",
    0.0,
    10.0,
    -10.40294056681866,
    [4.000572916185823, 4.000689366185305, 3.9994897088591506, 3.9996061588586316],
)
_fixed(
    "f15",
    kernels.shekel(SHEKEL_A, SHEKEL_C, 10),
    "Shekel 10",
    0.0,
    10.0,
    -10.536409816692043,
    [4.000746531592046, 4.000592934138532, 3.9996633980403224, 3.9995098005868077],
)
