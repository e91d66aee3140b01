"""Adaptive Enhanced Dung Beetle Optimization (AEDBO) and its ablations DBO1-DBO4.

"Observation optimization for marine target tracking by airborne and maritime
unmanned platforms cooperation using adaptive enhanced dung beetle
optimization", Sci. Rep. (2025), section "Adaptive enhanced dung beetle
optimization", Eqs. (58)-(75) and its Algorithm. No code was published; the
base algorithm is :class:`~optimizers.metaheuristics.dbo.DBO` (the authors'
``Matlab/DBO.m``), and each strategy is a switch on top of it:

- ``initialization`` (DBO1): improved Tent chaotic map (Eq. 59, ζ = 1, κ = 0.5,
  N = population size) mapped to the box (Eq. 60), then centroid
  opposition-based learning with dynamic bounds (Eqs. 61-66), keeping the best
  N of the 2N points (2N evaluations at initialisation).
- ``convergence`` (DBO2): the adaptive convergence factor R of Eq. (67) in
  place of DBO's 1 - t/T in the spawning and foraging boxes (Eqs. 3, 5).
- ``population`` (DBO3): the nonlinear rolling-beetle proportion P of
  Eqs. (68)-(70) (P_initial 0.4, P_end 0.2, q = 1) and thieves 0.6 - P (Eq. 71).
- ``mutation`` (DBO4): adaptive Cauchy-Gaussian mutation of the best
  (Eqs. 72-75) with greedy acceptance, after the other phases (Algorithm line
  22): one extra evaluation per iteration.

With all four off the algorithm is DBO, bit for bit (same draws, same order).

Deliberate choices (the paper leaves them open), each exposed as a parameter:

- ``tent_branch``: Eq. (59) prints the middle branch as ``1 - x/κ``; the
  standard Tent map (the paper's own Eq. 58) has ``x/κ``. Default
  ``"standard"``: Eq. (59) is introduced as an improved version of Eq. (58)
  whose improvements are additive (the x = 0 re-seed branch and the rand/N
  term) while its third branch is Eq. (58)'s verbatim; the map is called and
  compared (Fig. 3) as a *Tent* map, and ``1 - x/κ`` makes both branches
  decreasing (a reversed Bernoulli shift, not a tent); the improved-Tent
  lineage it belongs to (chaotic sparrow search, ``2z + rand/N``) uses x/κ; and
  along the dimension index the printed form makes neighbouring coordinates of
  a beetle anti-correlated (lag-1 autocorrelation about -0.45, against about 0;
  dbo-canonical.md §4.1), a structured population where the section asks for
  diversity. ``"printed"`` gives the paper's text literally.
- ``tent_wrap``: the rand/N term pushes values above 1 (probability about
  1/(2N) per step), outside the map's domain, where the next step would turn
  them negative. ``"mod"`` (default) wraps with mod 1, the only wrap that keeps
  the histogram flat at N = 30 (dbo-canonical.md §4.1) and the Bernoulli-shift
  form ``(2x) mod 1 + rand/N`` of the same lineage; ``"clip"`` and
  ``"reflect"`` (2 - x) are the alternatives.
- ``tent_axis``: the chaotic sequence runs along the dimension index of each
  beetle (default ``"dimension"``, the MATLAB idiom
  ``TentX(i,j) = f(TentX(i,j-1))``), starting from U(0, 1); ``"population"``
  runs one sequence per coordinate along the beetles. ``"diagonal"`` takes
  Eq. (60), ``x_ij = lb + (ub - lb) xtm_i``, literally: one value per beetle
  for every coordinate, so the Tent points all lie on the main diagonal of the
  box. It is not the default: a population on a line has no diversity across
  coordinates, the opposite of the section's aim, and it favours exactly the
  functions whose optimum lies on the diagonal (it is, though, the reading that
  reproduces the paper's DBO1 gains on f5, f8, f9, f13-f15 and its loss on
  f4). The sequence is inherently sequential (each value is a nonlinear
  function of the previous plus noise): a Python loop over its length (D, or
  N), vectorised over everything else.
- The best N of the Tent points and their opposites are taken in order of
  fitness (a stable sort, as ``X = All_X(index(1:N),:)`` in the public PCOBL
  code, tapasaiml/PCOBL ``SCAPCOBL.m``), so at t = 1 the fittest beetles are
  the rollers (roles are by row, as in DBO.m).
- Role counts (``population``): the breeders and foragers share the rest,
  1 - 0.6 = 0.4, in DBO's 6:7 ratio (``roles``); the cumulative shares P,
  P + 0.4·6/13, P + 0.4 are scaled to N and rounded half away from zero, as DBO
  does, so the four counts are >= 0 and sum to N for every N and t. They depend
  on t only.
- ``sigma``: Eq. (73) evaluated at the best individual itself gives σ = 1
  (f(X_best) < f(X_best) is false and exp(0) = 1), so σ = 1, used as the scale
  of both distributions (where σ = 1 scale and variance coincide).
- ``mutant_joins_population``: an accepted mutant replaces the global best X^b
  and, by default, the personal best of the beetle holding it (the first beetle
  of least personal-best fitness; the paper "selects the better position for
  the next iteration", and in DBO X^b is a copy of that beetle's position).
  False replaces X^b alone. Acceptance is strict (f(U) < f(X^b)), like DBO's
  selection; the trial arrays (which feed the next worst and X*) are untouched.
  The mutant is clamped to the box before it is evaluated.
- ``mutation_variates``: Eq. (72) does not say whether Cauchy(0, σ²) and
  Gauss(0, σ²) are drawn per coordinate or once per mutation. ``"coordinate"``
  (default) draws D of each: the equation updates a vector, and a mutation
  that perturbs each coordinate on its own is what its stated aim (escaping
  local optima around X^b) needs. ``"shared"`` draws
  one of each and scales the whole best vector by one random factor: what
  MATLAB's ``randn`` without arguments, or ``tan(pi*(rand-0.5))`` on a scalar,
  gives. It is a jump along the ray from the origin through X^b, so it favours
  functions whose optimum is at the origin: measured at pop 30 x 500, 30
  seeds, f1 mean 1.2e-161 (median 1.1e-200) against 2.0e-97 per coordinate and
  the paper's 6.29e-200, f3 2.6e-141 against 3.7e-18 (paper 9.43e-166), but
  f1 with its optimum moved to 0.1 ub 0.068 against 0.17 (DBO 2.5). The
  ``aedbo-readings`` experiment measures it at 100 seeds.

Evaluations per run: N (2N with ``initialization``) at initialisation and N
(N + 1 with ``mutation``) per iteration: 15,560 for AEDBO at 30 x 500.

Tiny populations work: at N = 1 the centroid is the beetle itself, so its
opposite is the same point (evaluated twice), and the rounded role counts may
leave a group empty at some iterations (an empty group draws nothing).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from optimizers.base import KEYED_WHEN_SET
from optimizers.metaheuristics.common import matlab_round
from optimizers.metaheuristics.dbo import DBO, DBOState
from optimizers.registry import register

TENT_BRANCHES = ("standard", "printed")
TENT_WRAPS = ("mod", "clip", "reflect")
TENT_AXES = ("dimension", "population", "diagonal")
MUTATION_VARIATES = ("coordinate", "shared")


def wrap_unit(z, how: str):
    """Bring values of the chaotic sequence back to the map's domain [0, 1]."""
    if how == "mod":
        return np.mod(z, 1.0)
    if how == "clip":
        return np.minimum(z, 1.0)
    return np.where(z > 1.0, 2.0 - z, z)


def improved_tent(z, reseed, noise, N: int, zeta: float, kappa: float, branch: str):
    """Eq. (59): one step of the improved Tent map (before wrapping).

    ``1 - ζ rand + rand/N`` at 0; ``x/κ + rand/N`` (``branch="standard"``) or
    ``1 - x/κ + rand/N`` (``"printed"``) below κ; ``(1 - x)/(1 - κ) + rand/N`` above.
    """
    rising = z / kappa if branch == "standard" else 1.0 - z / kappa
    stepped = np.where(z < kappa, rising, (1.0 - z) / (1.0 - kappa))
    return np.where(z == 0.0, 1.0 - zeta * reseed, stepped) + noise / N


def tent_sequence(start, reseed, noise, N: int, zeta: float, kappa: float, branch: str, wrap: str):
    """Chaotic values in [0, 1], iterated along the last axis from ``start``.

    ``start`` is (..., 1); ``reseed`` and ``noise`` are (..., D - 1) uniforms.
    """
    z = [start[..., 0]]
    for j in range(reseed.shape[-1]):
        z.append(wrap_unit(improved_tent(z[-1], reseed[..., j], noise[..., j], N, zeta, kappa, branch), wrap))
    return np.stack(z, axis=-1)


def chaotic_population(rng, N: int, D: int, zeta: float, kappa: float, branch: str, wrap: str, axis: str):
    """Eq. (59) values for N beetles x D coordinates, (R, N, D), from the streams ``rng``.

    ``axis="dimension"``: one sequence per beetle along its coordinates;
    ``"population"``: one sequence per coordinate along the beetles;
    ``"diagonal"``: one sequence along the beetles, the same value for every
    coordinate (Eq. 60's ``x_ij = lb + (ub - lb) xtm_i`` taken literally).
    """
    chains, length = {"dimension": (N, D), "population": (D, N), "diagonal": (1, N)}[axis]
    start = rng.random(chains, 1)
    reseed, noise = rng.random(chains, length - 1), rng.random(chains, length - 1)
    z = tent_sequence(start, reseed, noise, N, zeta, kappa, branch, wrap)
    if axis == "dimension":
        return z
    return np.broadcast_to(np.swapaxes(z, 1, 2), (z.shape[0], N, D))


def centroid_opposition(X, r):
    """Eqs. (61)-(66): opposites 2C - X_i about the centroid C, inside the dynamic box.

    ``X`` is (R, N, D); ``r`` (R, N, D) uniforms. A coordinate below
    ``a_j = min_i x_ij`` becomes ``a_j + r (C_j - a_j)``, one above
    ``b_j = max_i x_ij`` becomes ``C_j + r (b_j - C_j)``.
    """
    C = X.mean(axis=1, keepdims=True)
    a, b = X.min(axis=1, keepdims=True), X.max(axis=1, keepdims=True)
    opposite = 2.0 * C - X
    opposite = np.where(opposite < a, a + r * (C - a), opposite)
    return np.where(opposite > b, C + r * (b - C), opposite)


def fittest(X, fit, n: int):
    """The ``n`` best rows of ``X`` by ``fit`` (stable, so ties keep their order)."""
    order = np.argsort(fit, axis=1, kind="stable")[:, :n]
    return np.take_along_axis(X, order[..., None], axis=1), np.take_along_axis(fit, order, axis=1)


def adaptive_convergence_factor(t, T):
    """Eq. (67): R falls slowly then fast to 1/2 at T/2, then fast then slowly to 0 at T."""
    t = np.asarray(t, dtype=float)
    early = 1.0 - (np.exp(2.0 * t / T) - 1.0) / (2.0 * (np.e - 1.0))
    late = (np.exp(2.0 * (1.0 - t / T)) - 1.0) / (2.0 * (np.e - 1.0))
    return np.where(t <= T / 2, early, late)


def rolling_proportion(t, T, P_initial: float, P_end: float, q: float):
    """Eqs. (68)-(70): P = P1 ± P2 |cos(π t / T)|^q, from P_initial at 0 to P_end at T."""
    t = np.asarray(t, dtype=float)
    P1, P2 = (P_initial + P_end) / 2, (P_initial - P_end) / 2
    c = np.cos(np.pi * t / T)
    return np.where(t <= T / 2, P1 + P2 * np.maximum(c, 0.0) ** q, P1 - P2 * np.maximum(-c, 0.0) ** q)


def adaptive_role_bounds(pop_size: int, P: float, P_sum: float, breed_share: float) -> tuple[int, int, int]:
    """Ends of the rolling, breeding and foraging rows for rolling proportion P.

    Thieves are ``P_sum - P`` (Eq. 71); breeders and foragers split the rest,
    ``1 - P_sum``, as ``breed_share : 1 - breed_share``. The cumulative shares are
    rounded (half away from zero), so the counts are >= 0 and sum to N.
    """
    rest = 1.0 - P_sum
    share = np.array([P, P + rest * breed_share, P + rest])
    n1, n2, n3 = matlab_round(pop_size * share)
    return int(n1), int(n2), int(n3)


def cauchy_gaussian_mutant(best, cauchy, gauss, t: int, T: int, sigma: float):
    """Eqs. (72), (74), (75): U = X_best (1 + λ1 Cauchy(0, σ) + λ2 Gauss(0, σ)), λ2 = t²/T² = 1 - λ1."""
    lam2 = t**2 / T**2
    return best * (1.0 + (1.0 - lam2) * sigma * cauchy + lam2 * sigma * gauss)


@dataclasses.dataclass(frozen=True)
class AEDBO(DBO):
    """AEDBO (Sci. Rep. 2025): DBO plus four switchable strategies.

    Parameters (besides DBO's)
    --------------------------
    initialization, convergence, population, mutation : the four strategies
        (all on for AEDBO; one each for DBO1-DBO4). The first is not called
        ``init``: a field of that name would hide the ``init(ctx)`` method.
    zeta, kappa : Eq. (59)'s adjustment (1) and chaos (0.5) factors.
    tent_branch, tent_wrap, tent_axis : see the module docstring ("standard",
        "mod", "dimension").
    P_initial, P_end, q : Eqs. (68)-(70), 0.4, 0.2, 1.
    P_sum : rolling plus stealing proportion, 0.6 (Eq. 71: P_t = 0.6 - P).
    sigma : scale of the Cauchy and Gauss variates of Eq. (72), 1 (Eq. 73 at the best).
    mutant_joins_population : an accepted mutant also becomes the best beetle's
        personal best (True), or only X^b (False).
    mutation_variates : Eq. (72)'s Cauchy and Gauss variates drawn per
        coordinate ("coordinate", default) or once per mutation and shared by
        every coordinate ("shared"); see the module docstring.
    """

    version = "1"

    initialization: bool = True
    convergence: bool = True
    population: bool = True
    mutation: bool = True
    zeta: float = 1.0
    kappa: float = 0.5
    tent_branch: str = "standard"
    tent_wrap: str = "mod"
    tent_axis: str = "dimension"
    P_initial: float = 0.4
    P_end: float = 0.2
    q: float = 1.0
    P_sum: float = 0.6
    sigma: float = 1.0
    mutant_joins_population: bool = True
    mutation_variates: str = dataclasses.field(default="coordinate", metadata=KEYED_WHEN_SET)  # keys stay

    def __post_init__(self):
        super().__post_init__()
        if self.tent_branch not in TENT_BRANCHES:
            raise ValueError(f"tent_branch must be one of {TENT_BRANCHES}, got {self.tent_branch!r}")
        if self.tent_wrap not in TENT_WRAPS:
            raise ValueError(f"tent_wrap must be one of {TENT_WRAPS}, got {self.tent_wrap!r}")
        if self.tent_axis not in TENT_AXES:
            raise ValueError(f"tent_axis must be one of {TENT_AXES}, got {self.tent_axis!r}")
        if self.mutation_variates not in MUTATION_VARIATES:
            raise ValueError(f"mutation_variates must be one of {MUTATION_VARIATES}, got {self.mutation_variates!r}")
        if not 0 < self.kappa < 1:
            raise ValueError(f"kappa must be in (0, 1) (the map divides by kappa and 1 - kappa), got {self.kappa}")
        if not (0 <= min(self.P_initial, self.P_end) and max(self.P_initial, self.P_end) <= self.P_sum <= 1):
            raise ValueError(
                f"need 0 <= P_initial, P_end <= P_sum <= 1, got {self.P_initial}, {self.P_end}, {self.P_sum}"
            )
        if not self.q > 0:
            raise ValueError(f"q must be positive, got {self.q}")

    def evaluations(self, pop_size: int) -> tuple[int, int]:
        return (2 if self.initialization else 1) * pop_size, pop_size + (1 if self.mutation else 0)

    # -- the hooks of DBO -----------------------------------------------------

    def convergence_factor(self, t: int, T: int) -> float:
        if not self.convergence:
            return super().convergence_factor(t, T)
        return float(adaptive_convergence_factor(t, T))

    def role_bounds(self, ctx) -> tuple[int, int, int]:
        if not self.population:
            return super().role_bounds(ctx)
        P = float(rolling_proportion(ctx.t, ctx.T, self.P_initial, self.P_end, self.q))
        breed, forage = self.roles[1], self.roles[2]
        return adaptive_role_bounds(ctx.pop_size, P, self.P_sum, breed / (breed + forage) if breed + forage else 0.0)

    # -- the algorithm --------------------------------------------------------

    def init(self, ctx) -> DBOState:
        if not self.initialization:
            return super().init(ctx)
        N, D = ctx.pop_size, ctx.dim
        z = chaotic_population(ctx.rng, N, D, self.zeta, self.kappa, self.tent_branch, self.tent_wrap, self.tent_axis)
        X = ctx.initial_population(ctx.lower + (ctx.upper - ctx.lower) * z)  # Eq. (60)
        opposite = centroid_opposition(X, ctx.rng.random(N, D))
        both = np.concatenate([X, opposite], axis=1)
        fit = np.concatenate([ctx.evaluate(X), ctx.evaluate(opposite)], axis=1)
        return self.start(*fittest(both, fit, N))

    def step(self, ctx, s: DBOState) -> DBOState:
        s = super().step(ctx, s)
        return self.mutate(ctx, s) if self.mutation else s

    def mutate(self, ctx, s: DBOState) -> DBOState:
        """Algorithm line 22: Cauchy-Gaussian mutant of X^b (Eq. 72), kept only if strictly better."""
        n = ctx.dim if self.mutation_variates == "coordinate" else 1  # "shared": one factor for every coordinate
        cauchy, gauss = ctx.rng.cauchy(n), ctx.rng.normal(n)
        U = ctx.clip(cauchy_gaussian_mutant(s.bestX, cauchy, gauss, ctx.t, ctx.T, self.sigma))
        fU = ctx.evaluate(U)
        better = fU < s.fMin
        bestX = np.where(better[:, None], U, s.bestX)
        fMin = np.where(better, fU, s.fMin)
        pX, pFit = s.pX, s.pFit
        if self.mutant_joins_population:
            # The mutant overwrites one row per accepting run: the first beetle of least personal-best fitness.
            runs = np.flatnonzero(better)
            holder = np.argmin(pFit[runs], axis=1)
            pX, pFit = pX.copy(), pFit.copy()
            pX[runs, holder] = U[runs]
            pFit[runs, holder] = fU[runs]
        return dataclasses.replace(s, pX=pX, pFit=pFit, bestX=bestX, fMin=fMin)


register("AEDBO", AEDBO)
register("DBO1", AEDBO, initialization=True, convergence=False, population=False, mutation=False)
register("DBO2", AEDBO, initialization=False, convergence=True, population=False, mutation=False)
register("DBO3", AEDBO, initialization=False, convergence=False, population=True, mutation=False)
register("DBO4", AEDBO, initialization=False, convergence=False, population=False, mutation=True)
