"""Sparrow Search Algorithm (SSA), exactly as its authors' MATLAB code runs it.

Xue, J. & Shen, B. "A novel swarm intelligence optimization approach: sparrow
search algorithm." Systems Science & Control Engineering 8(1), 22-34 (2020),
doi:10.1080/21642583.2019.1708830. Code: Xue's release as circulated, read here
as VG-TechCenter/Optimizers ``28种优化算法/SSA.m`` (commit 7bf99b7, a commented
copy); abcdvvvv/MetaheuristicsAlgorithms.jl ``src/algo/SparrowSA.jl`` has the
same structure. (Not the salp swarm algorithm: see peers.md §0.1.)

Every sparrow keeps a personal best ``pX``/``pFit`` and every move starts from
it. One iteration, in the code's order:

1. rank the sparrows by ``pFit`` (a stable sort); the worst position ``X^w`` is
   the *trial* position ``x`` of the sparrow with the largest ``pFit``;
2. one alarm value R2 per iteration; the ``pNum = round(PD N)`` best-ranked
   sparrows are producers (Eq. 3): if R2 < ST,
   ``x = pX exp(-i / (α T))`` with α ~ U(0, 1) per sparrow and i its rank,
   else ``x = pX + Q L`` with Q ~ N(0, 1) per sparrow;
3. ``X_P`` = the trial position with the lowest *trial* fitness ``fit`` (the
   producers just evaluated, the others as they were last evaluated);
4. scroungers, rank i > pNum (Eq. 4): if i > N/2,
   ``x = Q exp((X^w - pX) / i^2)``, else ``x = X_P + |pX - X_P| A⁺ L`` with
   A ∈ {-1, 1}^D and ``A⁺ = Aᵀ (A Aᵀ)⁻¹``: one scalar ``Σ_j |pX_j - X_P_j| A_j / D``
   added to every coordinate;
5. scouts, the danger-aware sparrows (Eq. 5): if ``pFit > f_g`` (the global best
   at the start of the iteration) ``x = X_best + β |pX - X_best|`` with β ~ N(0, 1)
   per coordinate, else ``x = pX + K |pX - X^w| / (pFit - f_w + 1e-50)`` with
   K ~ U(-1, 1) per sparrow and f_w the largest ``pFit``;
6. greedy personal bests (strict ``<``), then the global best.

Every move is clipped (lower then upper, the code's ``Bounds``) and evaluated
right away, producers then scroungers (in rank order) then scouts, so an
evaluation budget cuts where the code would. Within a role no sparrow reads
another's new position (they all read ``pX``, ``X^w``, ``X_P``, the old global
best), so each role is one vectorised step and the result is the code's
sequential one exactly.

Deliberate choices, each the code's behaviour with the paper's reading as a
parameter:

- ``n_scouts``: the code hard-codes 20 scouts (``c(1:20)``), whatever N; the
  paper says SD = 10-20 % of the population. ``n_scouts=None`` takes
  ``round(SD N)``. The count is capped at N (the code fails for N < 20).
- The scouts are ``sortIndex(sortIndex(c(1:n)))`` for a random permutation c:
  the code maps the permutation through the ranking *twice* (``b = sortIndex(c)``,
  then ``x(sortIndex(b(j)), :)``). A permutation of a uniformly random subset
  is still one, so the distribution is the paper's; we do the same mapping so
  the numbers are the code's.
- A scout that has already moved as a producer or scrounger this iteration moves
  again from ``pX`` and only its scout move counts for the personal best (the
  code overwrites ``x`` and ``fit``), but both evaluations are charged. At
  N = 30, 20 of the 30 sparrows are scouts, so about two thirds of the producer
  and scrounger moves are evaluated and then thrown away. The context records
  every evaluated point, so the harness's best can lie below SSA.m's ``fMin``
  (the state's ``fMin`` is the code's curve): on f3, 3.6e-29 against 3.7e-23
  (means of 100 seeds).

Where a run has found no finite value (``pFit`` and ``f_w`` both ``+inf``) the
scout step of Eq. 5 is ``K·|...|/NaN``; we take it as zero, so the sparrow
stays at ``pX`` instead of producing NaN coordinates. This never happens while
any finite value exists.

Evaluations: N at initialisation and ``N + n_scouts`` per iteration (25,030 for
30 x 500). Tiny populations: pNum = round(0.2 N) is 0 for N <= 2 (no producers;
X_P is then the best trial position), and scroungers with rank i > N/2 use the
exponential rule, so at N = 1 the only sparrow forages by
``Q exp(X^w - pX)`` (which may overflow to the bounds) and then scouts.
Random numbers are drawn in a fixed order with the code's distributions (both
producer variants' numbers are drawn whatever R2 says).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from optimizers.base import Optimizer
from optimizers.metaheuristics import fused
from optimizers.metaheuristics.common import Leader, greedy, matlab_round, pick
from optimizers.registry import register


@dataclasses.dataclass
class SSAState:
    """Arrays shaped (R, N, D) / (R, N) / (R, D) / (R,)."""

    x: np.ndarray  # trial positions (feed X^w and X_P)
    fit: np.ndarray  # trial fitness
    pX: np.ndarray  # personal bests
    pFit: np.ndarray
    bestX: np.ndarray  # global best X_best
    fMin: np.ndarray


def rows(X, index):
    """Rows ``X[r, index[r, j]]``: (R, N, ...), (R, n) -> (R, n, ...)."""
    return X[np.arange(X.shape[0])[:, None], index]


def producing(pX, rank, alpha, Q, alarm, T: int):
    """Eq. (3): ``pX exp(-i / (α T))`` where R2 < ST (no predator), else ``pX + Q L``."""
    with np.errstate(divide="ignore"):
        contraction = pX * np.exp(-rank / (alpha * T))
    return np.where(alarm, pX + Q * np.ones(pX.shape[-1]), contraction)


def scrounging(pX, rank, worst, producer, A, Q, N: int):
    """Eq. (4): hungry scroungers (i > N/2) fly elsewhere, the others compete at X_P.

    ``|pX - X_P| A⁺ L``: A⁺ = Aᵀ (A Aᵀ)⁻¹ = Aᵀ / D, so the shift is the scalar
    ``Σ_j |pX_j - X_P_j| A_j / D`` on every coordinate.
    """
    # The ranks are in order along axis 1, so the two groups are two blocks: each rule on its own block.
    split = int(np.count_nonzero(rank.reshape(-1) <= N / 2))
    out = np.empty(np.broadcast_shapes(pX.shape, producer.shape, A.shape))
    with np.errstate(over="ignore"):
        hungry = np.subtract(worst, pX[:, split:])
        np.divide(hungry, rank[:, split:] ** 2, out=hungry)
        np.exp(hungry, out=hungry)
        np.multiply(Q[:, split:], hungry, out=out[:, split:])
    gap = np.abs(pX[:, :split] - producer)
    np.multiply(gap, A[:, :split] / pX.shape[-1], out=gap)
    shift = np.sum(gap, axis=-1, keepdims=True)
    np.add(producer, shift * np.ones(pX.shape[-1]), out=out[:, :split])
    return out


def scouting(pX, pFit, bestX, fMin, worst, fWorst, beta, K):
    """Eq. (5): sparrows at the edge move towards X_best, those at the centre step away from X^w.

    The definition; :meth:`SSA.step` runs its compiled form, ``fused.ssa_scouting`` (the same numbers).
    """
    towards_best = bestX + beta * np.abs(pX - bestX)
    with np.errstate(invalid="ignore"):
        gap = pFit - fWorst + 1e-50
    gap = np.where(np.isnan(gap), -np.inf, gap)  # no finite value yet: a zero step
    away_from_worst = pX + K * np.abs(pX - worst) / gap
    return np.where(pFit > fMin, towards_best, away_from_worst)


def scout_count(pop_size: int, n_scouts, SD: float) -> int:
    """The number of danger-aware sparrows: the code's fixed count or round(SD N), at most N."""
    n = matlab_round(SD * pop_size) if n_scouts is None else n_scouts
    return int(min(int(n), pop_size))


@register("SSA")
@dataclasses.dataclass(frozen=True)
class SSA(Optimizer):
    """Sparrow Search Algorithm (Xue & Shen 2020), faithful to the released ``SSA.m``.

    Parameters
    ----------
    PD : share of producers, 0.2 (the code's ``P_percent``; pNum = round(PD N)).
    ST : safety threshold, 0.8 (R2 < ST: no predator, producers search widely).
    n_scouts : danger-aware sparrows per iteration, 20 as the code (capped at N);
        None takes round(SD N) as the paper describes.
    SD : share of danger-aware sparrows when ``n_scouts`` is None, 0.1.
    """

    version = "1"
    accepts_initial = True

    PD: float = 0.2
    ST: float = 0.8
    n_scouts: int | None = 20
    SD: float = 0.1

    def __post_init__(self):
        if self.n_scouts is not None and (isinstance(self.n_scouts, bool) or int(self.n_scouts) != self.n_scouts
                                          or self.n_scouts < 0):
            raise ValueError(f"n_scouts must be a non-negative integer or None, got {self.n_scouts!r}")
        if not 0 <= self.PD <= 1 or not 0 <= self.SD <= 1:
            raise ValueError(f"PD and SD are shares of the population in [0, 1], got PD={self.PD}, SD={self.SD}")

    def evaluations(self, pop_size: int) -> tuple[int, int]:
        return pop_size, pop_size + scout_count(pop_size, self.n_scouts, self.SD)

    def init(self, ctx) -> SSAState:
        x = ctx.initial_population(ctx.rng.uniform(ctx.lower, ctx.upper, ctx.pop_size, ctx.dim))
        fit = ctx.evaluate(x)
        best = np.argmin(fit, axis=1)
        return SSAState(x=x, fit=fit, pX=x.copy(), pFit=fit.copy(), bestX=pick(x, best),
                        fMin=fit[np.arange(len(best)), best])

    def step(self, ctx, s: SSAState) -> SSAState:
        N, D = ctx.pop_size, ctx.dim
        n_p = int(matlab_round(N * self.PD))
        n_s = scout_count(N, self.n_scouts, self.SD)
        x, fit = s.x.copy(), s.fit.copy()
        order = np.argsort(s.pFit, axis=1, kind="stable")  # sortIndex
        rank = np.arange(1, N + 1)[None, :, None]
        w = np.argmax(s.pFit, axis=1)
        worst, fWorst = pick(s.x, w)[:, None], s.pFit[np.arange(len(w)), w][:, None]

        runs = np.arange(ctx.n_runs)[:, None]

        def move(index, X):
            """Clip the new positions of the sparrows ``index`` (R, n), evaluate, write back."""
            X = ctx.clip(X)
            x[runs, index] = X
            if index.shape[1]:
                fit[runs, index] = ctx.evaluate(X)

        # Producers (Eq. 3), ranks 1 .. pNum.
        alarm = ctx.rng.random(1, 1) >= self.ST
        alpha, Q = ctx.rng.random(n_p, 1), ctx.rng.normal(n_p, 1)
        index = order[:, :n_p]
        move(index, producing(rows(s.pX, index), rank[:, :n_p], alpha, Q, alarm, ctx.T))

        # Scroungers (Eq. 4), ranks pNum+1 .. N, around the best trial position X_P.
        producer = pick(x, np.argmin(fit, axis=1))[:, None]
        A = ctx.rng.random(N - n_p, D) * 2  # floor(2 rand) 2 - 1: -1 or 1
        np.floor(A, out=A)
        np.multiply(A, 2, out=A)
        np.subtract(A, 1, out=A)
        Q = ctx.rng.normal(N - n_p, 1)
        index = order[:, n_p:]
        move(index, scrounging(rows(s.pX, index), rank[:, n_p:], worst, producer, A, Q, N))

        # Scouts (Eq. 5), picked as the code does: sortIndex(sortIndex(c(1:n))).
        c = ctx.rng.permutation(N)[:, :n_s]
        index = np.take_along_axis(order, np.take_along_axis(order, c, axis=1), axis=1)
        beta, K = ctx.rng.normal(n_s, D), 2 * ctx.rng.random(n_s, 1) - 1
        pFit = np.take_along_axis(s.pFit, index, axis=1)
        move(index, fused.ssa_scouting(s.pX, index, pFit, s.bestX, s.fMin, worst[:, 0], fWorst[:, 0], beta, K))

        return self.select(x, fit, s)

    @staticmethod
    def select(x, fit, s: SSAState) -> SSAState:
        """Greedy personal bests (strict ``<``), then the global best (end of SSA.m's loop)."""
        pX, pFit, best = greedy(x, fit, s.pX, s.pFit, Leader(s.bestX, s.fMin))
        return SSAState(x=x, fit=fit, pX=pX, pFit=pFit, bestX=best.pos, fMin=best.score)
