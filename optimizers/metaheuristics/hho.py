"""Harris Hawks Optimization (HHO), exactly as its authors' MATLAB code runs it.

Heidari, A. A., Mirjalili, S., Faris, H., Aljarah, I., Mafarja, M. & Chen, H.
"Harris hawks optimization: Algorithm and applications." Future Generation
Computer Systems 97, 849-872 (2019), doi:10.1016/j.future.2019.02.028.
Code: github.com/aliasgharheidaricom/Harris-Hawks-Optimization-Algorithm-and-
Applications, ``HHO.m`` (commit 8719aab, "demo version 1.0", 03-03-2019).

With the code's counter t = 0 .. T-1, ``E1 = 2 (1 - t/T)`` and every hawk draws
``E = E1 (2 rand - 1)`` (Eq. 3). The rabbit is the best point of the evaluation
sweeps (strict ``<``, starting at ``zeros(1, dim)`` with energy ``inf``). Then:

- |E| >= 1, exploration (Eq. 1), q = rand:
  q < 0.5: ``X = X_rand - r1 |X_rand - 2 r2 X|`` with X_rand a random hawk;
  q >= 0.5: ``X = (X_rabbit - X_m) - r3 ((ub - lb) r4 + lb)``, X_m the column mean
  of the hawks (Eq. 2); r1..r4 scalars per hawk;
- |E| < 1, r = rand, J = 2 (1 - rand):
  r >= 0.5, |E| >= 0.5, soft besiege (Eq. 4): ``X = (X_rabbit - X) - E |J X_rabbit - X|``;
  r >= 0.5, |E| < 0.5, hard besiege (Eq. 6): ``X = X_rabbit - E |X_rabbit - X|``;
  r < 0.5, soft besiege with progressive rapid dives (Eqs. 7-10): ``Y = X_rabbit -
  E |J X_rabbit - X|``, taken if f(Y) < f(X); else ``Z = Y + S ∘ LF(D)``
  (S ~ U(0, 1)^D), taken if f(Z) < f(X); else the hawk stays;
  r < 0.5, |E| < 0.5, hard besiege with dives (Eqs. 11-13): the same with X_m in
  place of X inside Y.
- ``LF(D) = u σ / |v|^{1/β}`` with u, v ~ N(0, 1)^D, β = 1.5 and
  ``σ = (Γ(1+β) sin(πβ/2) / (Γ((1+β)/2) β 2^{(β-1)/2}))^{1/β}`` (0.6966).

Faithful details of the code, with the other readings as parameters:

- ``levy_scale``: the code has no 0.01 factor in LF; the paper's Eq. (9) writes
  ``LF = 0.01 u σ / |v|^{1/β}``. Default 1.0 (the code); 0.01 is the paper.
- ``in_place``: HHO.m updates the hawks one by one in ``X`` itself, so X_m is the
  mean of the *partly updated* population (hawks before i have moved) and X_rand
  may be a hawk that has already moved. Hawk i's new position can depend on every
  earlier one (through X_m) and, in the dives, on evaluations of points built
  from that X_m; a dependency through objective values cannot be resolved by
  recomputing without paying the evaluations again, so the literal sweep is a
  loop over the hawks, vectorised over runs (``in_place=True``, exact, the
  code; :meth:`HHO.in_place_sweep` is its fast form, :meth:`HHO.in_place_reference`
  the plain one, and they give the same numbers). ``in_place=False`` is the
  paper's ``X_m(t)`` and ``X_rand(t)``: both from the positions at the start of
  the iteration, fully vectorised.
- ``reevaluate``: the code's comparisons ``fobj(X1) < fobj(X(i,:))`` call the
  objective again on the hawk's own position; True charges those calls as the
  code does (each dive hawk costs 2 or 4 calls), False compares with the fitness
  of the last sweep (1 or 2 calls; the same position, so the same value and the
  same numbers, except at an evaluation budget's edge).
- ``clip_dives``: the code evaluates Y and Z *unclipped* (outside the box where
  they fall outside) and only clips at the next sweep, so the rabbit never sees
  them. Points outside the box are not solutions: the harness records only
  evaluated points inside the box for this optimizer (``in_bounds = False``), so
  the record is the rabbit. True clips Y and Z before evaluating them.

Evaluations. HHO.m evaluates at the top of its loop, so, as in ``gwo.py``,
``init`` is the initial population plus the first sweep and step t is the move of
t - 1 followed by the next sweep; ``trace[:, :T]`` then holds the code's rabbit
energies ``CNVG`` and the final sweep is one the code never makes. The dives are
evaluated with ``ctx.evaluate(..., where=diving)``: each run is charged exactly
the calls HHO.m makes for it (N per sweep, plus 2 or 4 per diving hawk with
``reevaluate``, 1 or 2 without), about 30,100 to 37,500 per run at 30 x 500, so
the cost varies per run (``variable_cost``) and ``evaluations`` gives the
minimum, N per iteration. Within a run the points the code evaluates are
evaluated in the code's order.

Tiny populations: at N = 1 the random hawk and X_m are the hawk itself.
Random numbers are drawn in a fixed order with the code's distributions, every
hawk's full set whichever branch it takes.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from optimizers.base import Optimizer
from optimizers.metaheuristics import fused
from optimizers.metaheuristics.common import Leader, scan
from optimizers.registry import register


@dataclasses.dataclass
class HHOState:
    """Positions (R, N, D) as last evaluated, their fitness (R, N), and the rabbit."""

    x: np.ndarray
    fit: np.ndarray
    rabbit: Leader


@dataclasses.dataclass
class Plan:
    """One iteration's random choices per hawk: scalars (R, N, 1), the random hawk k (R, N), S ∘ LF (R, N, D)."""

    E: np.ndarray
    far: np.ndarray  # |E| >= 1: exploration
    near: np.ndarray  # |E| < 0.5: hard besiege
    family: np.ndarray  # q < 0.5: perch on a family member
    still: np.ndarray  # r >= 0.5: besiege without dives
    k: np.ndarray
    r1: np.ndarray
    r2: np.ndarray
    r3: np.ndarray
    r4: np.ndarray
    J: np.ndarray
    jump: np.ndarray  # S ∘ LF(D), Eq. (8), for the diving hawks (0 for the others)

    def hawk(self, i: int) -> "Plan":
        """The plan of hawk i alone (a hawk axis of length 1)."""
        return Plan(**{f.name: getattr(self, f.name)[:, i : i + 1] for f in dataclasses.fields(self)})


def energy_factor(t: int, T: int) -> float:
    """E1 = 2 (1 - t/T), HHO.m's decreasing energy, t = 0 .. T-1."""
    return 2 * (1 - (t / T))


def levy_sigma(beta: float) -> float:
    """σ of Mantegna's algorithm, Eq. (9): 0.6966 at β = 1.5."""
    num = math.gamma(1 + beta) * math.sin(math.pi * beta / 2)
    return (num / (math.gamma((1 + beta) / 2) * beta * 2 ** ((beta - 1) / 2))) ** (1 / beta)


def levy_flight(u, v, beta: float, scale: float):
    """Eq. (9): LF = scale u σ / |v|^{1/β}, HHO.m's ``Levy`` (scale 1 there, 0.01 in the paper)."""
    with np.errstate(divide="ignore"):
        step = np.abs(v) ** (1 / beta)
        np.divide(u * levy_sigma(beta), step, out=step)
    return step if scale == 1 else scale * step  # 1.0 x is x, bit for bit


def perch_on_family(X_rand, X, r1, r2):
    """Eq. (1), q < 0.5: X = X_rand - r1 |X_rand - 2 r2 X|."""
    return X_rand - r1 * np.abs(X_rand - 2 * r2 * X)


def perch_on_tree(rabbit, mean, r3, r4, lower, upper):
    """Eq. (1), q >= 0.5: X = (X_rabbit - X_m) - r3 (LB + r4 (UB - LB)), as HHO.m writes it."""
    return (rabbit - mean) - r3 * ((upper - lower) * r4 + lower)


def pull(jump_rabbit, target, E):
    """E |J X_rabbit - target|, given ``J X_rabbit``: the pull of Eqs. (4), (7) and (12)."""
    return E * np.abs(jump_rabbit - target)


def soft_besiege(rabbit, X, E, J):
    """Eq. (4): X = ΔX - E |J X_rabbit - X|, ΔX = X_rabbit - X."""
    return (rabbit - X) - pull(J * rabbit, X, E)


def hard_besiege(rabbit, X, E):
    """Eq. (6): X = X_rabbit - E |X_rabbit - X|."""
    return rabbit - E * np.abs(rabbit - X)


def dive(rabbit, target, E, J):
    """Eqs. (7)/(12): Y = X_rabbit - E |J X_rabbit - target|, target X (soft) or X_m (hard)."""
    return rabbit - pull(J * rabbit, target, E)


def rows(X, index):
    """Rows ``X[r, index[r, j]]``: (R, N, D), (R, n) -> (R, n, D)."""
    return X[np.arange(X.shape[0])[:, None], index]


@register("HHO")
@dataclasses.dataclass(frozen=True)
class HHO(Optimizer):
    """Harris Hawks Optimization (Heidari et al. 2019), faithful to ``HHO.m``.

    Parameters
    ----------
    beta : Lévy exponent of Eq. (9), 1.5.
    levy_scale : factor of the Lévy step, 1.0 as HHO.m (the paper's Eq. 9: 0.01).
    in_place : update the hawks one by one in X as HHO.m (True) or all from the
        iteration's start positions (False, the paper's X_m(t)).
    reevaluate : charge HHO.m's fresh ``fobj(X(i,:))`` calls in the dives (True) or
        compare with the fitness of the last sweep (False).
    clip_dives : evaluate Y and Z unclipped as HHO.m (False) or clipped (True).
    """

    version = "1"
    accepts_initial = True
    in_bounds = False  # HHO.m evaluates its dives Y, Z unclipped (``clip_dives=False``)
    variable_cost = True  # each diving hawk costs extra calls

    beta: float = 1.5
    levy_scale: float = 1.0
    in_place: bool = True
    reevaluate: bool = True
    clip_dives: bool = False

    def evaluations(self, pop_size: int) -> tuple[int, int]:
        return pop_size, pop_size  # plus the dives' calls, which vary

    def init(self, ctx) -> HHOState:
        x = ctx.initial_population(ctx.rng.uniform(ctx.lower, ctx.upper, ctx.pop_size, ctx.dim))
        return self.sweep(ctx, x, Leader.unset(ctx.n_runs, ctx.dim))

    def step(self, ctx, s: HHOState) -> HHOState:
        plan = self.plan(ctx, energy_factor(ctx.t - 1, ctx.T))
        if not self.in_place:
            x = self.move(ctx, s.x, s.fit, rows(s.x, plan.k), s.x.mean(axis=1, keepdims=True), s.rabbit, plan)
            return self.sweep(ctx, x, s.rabbit)
        if ctx.dim == 1:  # X_m is a pairwise sum there; the compiled hawk-by-hawk sum is not
            return self.sweep(ctx, self.in_place_reference(ctx, s, plan), s.rabbit)
        return self.sweep(ctx, self.in_place_sweep(ctx, s, plan), s.rabbit)

    def in_place_reference(self, ctx, s: HHOState, plan: Plan) -> np.ndarray:
        """HHO.m's in-place sweep, hawk by hawk with :meth:`move`: hawk i sees hawks < i moved."""
        x = s.x.copy()
        for i in range(ctx.pop_size):
            hawk = plan.hawk(i)
            x[:, i : i + 1] = self.move(ctx, s.x[:, i : i + 1], s.fit[:, i : i + 1], rows(x, hawk.k),
                                        x.mean(axis=1, keepdims=True), s.rabbit, hawk)
        return x

    def in_place_sweep(self, ctx, s: HHOState, p: Plan) -> np.ndarray:
        """The same sweep as :meth:`in_place_reference`, the same numbers, compiled (``hho_fused``).

        Per hawk: :func:`~optimizers.metaheuristics.hho_fused.begin` (X_m and the dive points
        for the runs that need them), the dive's evaluations (:meth:`dive_outcome`, charged to
        the diving runs), :func:`~optimizers.metaheuristics.hho_fused.finish` (the new position).
        Without an evaluation budget, and for a deterministic problem, the re-evaluations of X
        (``reevaluate``) are charged in one call at the end of the sweep: their values are the
        sweep's and they cannot change the record, so only a budget would make their order count.
        """
        from optimizers.metaheuristics import hho_fused as fused  # numba compiles on first use

        N, R, D = ctx.pop_size, ctx.n_runs, ctx.dim
        branch = fused.branches(*(m[..., 0] for m in (p.far, p.near, p.family, p.still)))
        scalars = np.concatenate([getattr(p, name) for name in fused.SCALARS], axis=2)
        diving = branch >= fused.SOFT_DIVE
        dive_any = diving.any(axis=0).tolist()
        begins = (diving | (branch == fused.PERCH_ON_TREE)).any(axis=0).tolist()  # X_m or a dive
        start = np.ascontiguousarray(s.x)
        current, prefix, mean = start.copy(), np.empty((R, D)), np.empty((R, D))
        trial_y, trial_z = np.empty((R, D)), np.empty((R, D))
        rabbit, jump, k = (np.ascontiguousarray(a) for a in (s.rabbit.pos, p.jump, p.k))
        lower, upper = (np.ascontiguousarray(np.broadcast_to(b, D), dtype=float) for b in (ctx.lower, ctx.upper))
        stays = np.zeros(R, dtype=bool)
        deferred = self.reevaluate and not ctx.budgeted and ctx.problem.deterministic
        again = np.zeros((R, N, 2), dtype=bool) if deferred else None  # X charged again for Y, for Z
        for i in range(N):
            if begins[i]:
                fused.begin(i, branch, scalars, start, prefix, rabbit, jump, lower, upper, self.clip_dives,
                            mean, trial_y, trial_z)
            take_y, take_z = self.dive_outcome(ctx, s.x[:, i], s.fit[:, i], trial_y, trial_z, diving[:, i],
                                               None if again is None else again[:, i]) \
                if dive_any[i] else (stays, stays)
            fused.finish(i, branch, scalars, k, start, current, prefix, rabbit, lower, upper, mean,
                         trial_y, trial_z, take_y, take_z)
        if deferred:
            ctx.reevaluate(np.broadcast_to(s.x[:, :, None], (R, N, 2, D)), np.broadcast_to(s.fit[..., None], (R, N, 2)),
                           where=again)
        return current

    def plan(self, ctx, E1: float) -> Plan:
        """Every hawk's random numbers for one iteration, in a fixed order, and its branch."""
        N, D = ctx.pop_size, ctx.dim
        E = E1 * (2 * ctx.rng.random(N, 1) - 1)
        q, k = ctx.rng.random(N, 1), ctx.rng.integers(0, N, N)
        r1, r2, r3, r4, r = (ctx.rng.random(N, 1) for _ in range(5))
        J = 2 * (1 - ctx.rng.random(N, 1))
        S, u, v = ctx.rng.random(N, D), ctx.rng.normal(N, D), ctx.rng.normal(N, D)
        far, still = np.abs(E) >= 1, r >= 0.5
        diving = (~far & ~still)[..., 0]
        # S ∘ LF is read by the diving hawks alone: S * levy_flight(u, v) is computed for them (compiled)
        jump = fused.hho_jumps(S, u, v, diving, self.beta, self.levy_scale, levy_sigma(self.beta))
        return Plan(E=E, far=far, near=np.abs(E) < 0.5, family=q < 0.5, still=still, k=k,
                    r1=r1, r2=r2, r3=r3, r4=r4, J=J, jump=jump)

    def move(self, ctx, X, fX, X_rand, mean, rabbit: Leader, p: Plan):
        """New positions of the hawks X (R, n, D) with fitness fX (R, n), each by its branch.

        ``X_rand`` and ``mean`` (X_m) are read from the population as the sweep
        has left it when the hawks' turn comes.
        """
        L = rabbit.pos[:, None]
        exploring = np.where(p.family, perch_on_family(X_rand, X, p.r1, p.r2),
                             perch_on_tree(L, mean, p.r3, p.r4, ctx.lower, ctx.upper))
        besieging = np.where(p.near, hard_besiege(L, X, p.E), soft_besiege(L, X, p.E, p.J))
        Y = np.where(p.near, dive(L, mean, p.E, p.J), dive(L, X, p.E, p.J))
        dived = self.rapid_dives(ctx, X, fX, Y, p.jump, (~p.far & ~p.still)[..., 0])
        return np.where(p.far, exploring, np.where(p.still, besieging, dived))

    def rapid_dives(self, ctx, X, fX, Y, jump, diving):
        """Eqs. (10)/(13): take Y if f(Y) < f(X), else Z = Y + S ∘ LF if f(Z) < f(X), else stay."""
        Z = Y + jump
        if self.clip_dives:
            Y, Z = ctx.clip(Y), ctx.clip(Z)
        take_y, take_z = self.dive_outcome(ctx, X, fX, Y, Z, diving)
        return np.where(take_y[..., None], Y, np.where(take_z[..., None], Z, X))

    def dive_outcome(self, ctx, X, fX, Y, Z, diving, again=None):
        """Which diving hawks take Y (f(Y) < f(X)) and which, failing that, take Z (f(Z) < f(X)).

        Hawks X (..., D) with fitness fX from the last sweep; only the ``diving`` hawks are
        evaluated and charged, Z only for those that failed with Y (the others' values come
        back +inf, so ``f < f(X)`` is False for them without a mask). ``again`` (..., 2), if
        given, collects the re-evaluations of X to charge later (see :meth:`compare`).
        """
        fY, fX_now = self.compare(ctx, Y, X, fX, diving, None if again is None else again[..., 0])
        take_y = fY < fX_now
        retry = diving & ~take_y
        if not retry.any():
            return take_y, retry
        fZ, fX_now = self.compare(ctx, Z, X, fX, retry, None if again is None else again[..., 1])
        return take_y, fZ < fX_now

    def compare(self, ctx, points, X, fX, active, again=None):
        """``f(points)`` and ``f(X)`` for the comparisons of Eqs. (10)/(13), for the ``active`` hawks only.

        Inactive hawks are neither evaluated nor charged (their values come back +inf). With
        ``reevaluate`` f(X) is charged again right after f(point), as HHO.m's
        ``fobj(X1) < fobj(X(i,:))`` (:meth:`Context.reevaluate`: the value it had in the sweep),
        or, if ``again`` is given, marked there to be charged later; without ``reevaluate`` it is
        the fitness of the last sweep, uncharged.
        """
        f = ctx.evaluate(points, where=active)
        if not self.reevaluate:
            return f, fX
        if again is not None:
            again[...] = active
            return f, fX
        return f, ctx.reevaluate(X, fX, where=active)

    @staticmethod
    def sweep(ctx, x, rabbit: Leader) -> HHOState:
        """The top of HHO.m's loop: clip, evaluate, update the rabbit."""
        x = ctx.clip(x)
        fit = ctx.evaluate(x)
        return HHOState(x, fit, scan(rabbit, fit, x))
