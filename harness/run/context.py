"""The context an optimizer runs in: evaluation, budget, random streams, bounds.

The context owns evaluation. It counts evaluations per run, cuts a run at its
evaluation budget (points beyond it are never charged, and come back as
``+inf`` so no selection ever accepts them), treats NaN or infinite
objective values as ``+inf`` (and counts them), and keeps each run's best point
so the record of what was found never depends on an optimizer's bookkeeping.

Points are charged in evaluation order: a request ``(R, ..., D)`` is evaluated, per run, in the C order
of its point axes. That order decides which points a budget cut or a target stop leaves uncharged,
and at which evaluation a target was first hit (COCO's runtime).
"""

from __future__ import annotations

import numpy as np

from harness.run.streams import Streams


class ObjectiveError(ValueError):
    """The objective returned something other than one value per point."""


class Context:
    """What the harness hands an optimizer for one batch of runs.

    Parameters
    ----------
    problem : problems.Problem
        Maps ``(R, ..., D)`` to ``(R, ...)``.
    seeds : sequence of int
        One run per seed; ``rng`` draws carry a leading axis of ``len(seeds)``.
    pop_size : int
        Population size N.
    T : int
        The iteration budget (the schedule length optimizers see as ``ctx.T``).
    max_evals : int or None
        Per-run evaluation budget; None for no limit.
    check_bounds : bool
        Record only points inside the box (for optimizers that evaluate outside it,
        such as HHO's unclipped dives: what they find there is not a solution).
    stop_at : float, optional
        Stop a run at the first point whose value is ``<= stop_at`` (an experiment's final target,
        COCO's f* + 10^-8, when it asks for it): that point is charged and recorded, and the points
        after it in evaluation order, in its request and later, are neither charged nor recorded and
        come back ``+inf``, as points beyond an evaluation budget (so a run's evaluations used are
        COCO's runtime to the target). With ``check_bounds`` a point outside the box does not stop it.
    targets : array (K,), optional
        Target values, largest first (:func:`harness.run.targets.recorded`): ``first_hits`` (R, K)
        records per run the evaluation (counted from 1, in evaluation order) at which its record first
        went ``<= targets[k]``, 0 while it has not. The record is the one ``best_f`` keeps, so a point
        outside the box under ``check_bounds`` hits nothing.
    initial : array (k, D) or (R, k, D), optional
        Starting points to place in the initial population (the same k for every
        run, or k per run; k <= pop_size, inside the box): an optimizer that
        declares ``accepts_initial`` puts them in its first k individuals through
        :meth:`initial_population`, and the harness evaluates them before ``init``
        for one that does not (:func:`harness.run.loop.initialise`).
    """

    def __init__(self, problem, seeds, pop_size: int, T: int, max_evals: int | None = None,
                 check_bounds: bool = False, initial=None, stop_at: float | None = None, targets=None):
        self.problem = problem
        self.rng = Streams(seeds)
        self.pop_size = int(pop_size)
        self.T = int(T)
        self.t = 0
        self.max_evals = max_evals
        self.stop_at = stop_at
        self.check_bounds = check_bounds
        self.lower = np.asarray(problem.lower, dtype=float)
        self.upper = np.asarray(problem.upper, dtype=float)
        R, D = self.n_runs, problem.dim
        self._shape = (R, D)  # cached for evaluate(), the hot path
        self._rows = np.arange(R)
        self._first = np.zeros(R, dtype=np.intp)  # the index of a run's only point
        self._pointwise = bool(getattr(problem, "pointwise", False))
        self._deterministic = bool(getattr(problem, "deterministic", True))
        self.evals = np.zeros(R, dtype=np.int64)
        self.nonfinite = np.zeros(R, dtype=np.int64)
        self.best_f = np.full(R, np.inf)
        self.best_x = np.full((R, D), np.nan)  # stays NaN until a finite value is found
        self.initial = None if initial is None else self._starting_points(initial)
        self.targets = None if targets is None else np.asarray(targets, dtype=float)
        if self.targets is not None and (self.targets.ndim != 1 or np.any(np.diff(self.targets) >= 0)):
            raise ValueError(f"targets must be one strictly decreasing array of target values, got {targets!r}")
        K = 0 if self.targets is None else len(self.targets)
        self.first_hits = np.zeros((R, K), dtype=np.int64)
        self._hits = np.zeros(R, dtype=np.int64)  # targets hit so far per run: a prefix of the decreasing targets

    def _starting_points(self, initial) -> np.ndarray:
        """``initial`` as (R, k, D), checked: finite, inside the box, at most pop_size per run."""
        R, D = self._shape
        X = np.asarray(initial, dtype=float)
        if X.ndim == 2:
            X = np.broadcast_to(X, (R, *X.shape))
        if X.ndim != 3 or X.shape[0] != R or X.shape[2] != D or not 1 <= X.shape[1] <= self.pop_size:
            raise ValueError(f"initial points must be shaped (k, D={D}) or (R={R}, k, D={D}) with 1 <= k <= "
                             f"pop_size={self.pop_size}, got {np.shape(initial)}")
        if not np.isfinite(X).all():
            raise ValueError("initial points must be finite (no NaN or inf)")
        if not np.all((X >= self.lower) & (X <= self.upper)):
            raise ValueError("initial points must lie inside the problem's box [lower, upper]; clip them first")
        return X

    def initial_population(self, x) -> np.ndarray:
        """The initial population ``x`` (R, N, D) with its first k individuals replaced by the
        starting points handed to the context (``initial``); ``x`` itself when there are none, so
        an optimizer draws its population exactly as without them."""
        if self.initial is None:
            return x
        x = np.array(x, dtype=float)
        x[:, : self.initial.shape[1]] = self.initial
        return x

    @property
    def n_runs(self) -> int:
        return self.rng.n_runs

    @property
    def dim(self) -> int:
        return self.problem.dim

    @property
    def budgeted(self) -> bool:
        """True when a run may be cut (an evaluation budget, or a target to stop at): every charge is then
        counted in order, never deferred."""
        return self.max_evals is not None or self.stop_at is not None

    @property
    def exhausted(self) -> np.ndarray:
        """``(R,)`` True where a run has spent its evaluation budget or reached the target it stops at."""
        spent = np.zeros(self.n_runs, dtype=bool) if self.max_evals is None else self.evals >= self.max_evals
        return spent if self.stop_at is None else spent | (self.best_f <= self.stop_at)

    def clip(self, X, lower=None, upper=None, out=None) -> np.ndarray:
        """Clamp to ``[lower, upper]`` (default: the problem's box), lower first.

        ``min(max(X, lower), upper)`` as MATLAB's ``Bounds``: where a box is
        inverted (lower > upper) the result is the upper value. ``out`` (for
        instance ``X`` itself) receives the result; it must have the shape of
        ``X`` broadcast with the bounds.
        """
        lo = self.lower if lower is None else lower
        hi = self.upper if upper is None else upper
        if out is not None:
            np.maximum(X, lo, out=out)
            return np.minimum(out, hi, out=out)
        out = np.maximum(X, lo)
        try:
            return np.minimum(out, hi, out=out)  # in place: one array less to allocate and fill
        except (ValueError, TypeError):  # hi broadcasts out to a larger shape or another dtype
            return np.minimum(out, hi)

    def evaluate(self, X, where=None) -> np.ndarray:
        """Objective values of ``X`` ``(R, ..., D)`` as ``(R, ...)``, charged per run.

        ``where`` (boolean, broadcastable to ``X.shape[:-1]``) selects the points
        that are really evaluated: only they are charged and recorded, the others
        come back as ``+inf`` — so an algorithm whose cost varies per run (HHO's
        dives) is charged exactly what it spends, whatever else is in the batch.
        With an evaluation budget, a run's selected points are charged in order
        until the budget is spent; later ones come back as ``+inf``. With ``stop_at``,
        so do the points after a run's first point at the target. For a
        :attr:`~problems.base.Problem.pointwise` problem only the charged points
        are computed; otherwise the problem sees all of ``X``.
        """
        X = np.asarray(X, dtype=float)
        R, D = self._shape
        shape = X.shape
        if len(shape) < 2 or shape[0] != R or shape[-1] != D:
            raise ObjectiveError(f"evaluate() needs points shaped (R={R}, ..., D={D}), got {shape}")
        points = X.reshape(R, -1, D)
        n = points.shape[1]
        active = self._in_budget(None if where is None else _mask(where, shape[:-1]).reshape(R, n), n)
        if active is None and self.stop_at is None:
            F = self._values(points)
            charged = n  # every point of every run
            finite = np.isfinite(F)
            if not finite.all():
                self.nonfinite += n - finite.sum(axis=1)
                F = np.where(finite, F, np.inf)
        else:
            if active is None:
                active = np.ones((R, n), dtype=bool)
            clean = False
            if self._pointwise:  # compute the points that may be charged alone
                F = np.full((R, n), np.inf)
                selected = points[active]
                if len(selected):
                    values = self._values(selected[None])[0]
                    F[active] = values
                    clean = bool(np.isfinite(values).all())
                else:
                    clean = True
            else:
                F = self._values(points)
            F, active, charged = self._charge(points, F, active, clean)
        self.evals += charged
        self._record(points, F, active, charged)
        return F.reshape(shape[:-1])

    def _charge(self, points: np.ndarray, F: np.ndarray, active: np.ndarray, clean: bool = False):
        """``(F, active, charged)`` of a request whose points ``active`` (R, n) may be charged: cut after
        each run's first point at ``stop_at``, non-finite charged values counted, every value not charged
        (or not finite) +inf. ``clean``: F is that already (its active values finite, the others +inf),
        unless ``stop_at`` cuts."""
        if self.stop_at is not None:
            active, clean = self._to_target(points, F, active), False
        if not clean:
            finite = np.isfinite(F)
            bad = active & ~finite
            if bad.any():
                self.nonfinite += bad.sum(axis=1)
            F = np.where(active & finite, F, np.inf)
        return F, active, np.add.reduce(active, axis=1)

    def _to_target(self, points: np.ndarray, F: np.ndarray, active: np.ndarray) -> np.ndarray:
        """``active`` (R, n) without the points after each run's first active point whose value reaches
        ``stop_at`` (finite and, with ``check_bounds``, inside the box): that point is the run's last."""
        with np.errstate(invalid="ignore"):
            reach = active & np.isfinite(F) & (F <= self.stop_at)
        if not reach.any():
            return active
        if self.check_bounds:
            runs, cols = np.nonzero(reach)
            outside = ~np.all((points[runs, cols] >= self.lower) & (points[runs, cols] <= self.upper), axis=-1)
            reach[runs[outside], cols[outside]] = False
        stopped = reach.any(axis=1)
        after = np.arange(F.shape[1]) > np.argmax(reach, axis=1)[:, None]
        return active & ~(after & stopped[:, None])

    def reevaluate(self, X, F, where=None) -> np.ndarray:
        """Evaluate again points ``X`` (R, ..., D) that :meth:`evaluate` gave the values ``F`` (R, ...).

        Charged, cut at the budget and counted (non-finite values) exactly as a fresh
        :meth:`evaluate` of ``X``, which is what an algorithm that re-evaluates its own
        positions pays (HHO.m's ``fobj(X(i,:))``); for a deterministic problem (the
        default, :attr:`~problems.base.Problem.deterministic`) the value is the one it had,
        so the objective is not called again. The record cannot change: these points were
        recorded when first evaluated.
        """
        if not self._deterministic:
            return self.evaluate(X, where)
        F = np.asarray(F, dtype=float)
        if np.shape(X)[:-1] != F.shape:
            raise ObjectiveError(f"reevaluate() needs one value per point: points {np.shape(X)}, values {F.shape}")
        values = F.reshape(self.n_runs, -1)
        active = self._in_budget(None if where is None else _mask(where, F.shape).reshape(values.shape),
                                 values.shape[1])
        nonfinite = values == np.inf  # evaluate() returned the non-finite values as +inf
        if active is None:
            self.evals += values.shape[1]
        else:
            self.evals += np.add.reduce(active, axis=1)
            nonfinite &= active
            F = np.where(active, values, np.inf).reshape(F.shape)
        if nonfinite.any():
            self.nonfinite += nonfinite.sum(axis=1)
        return F

    def _in_budget(self, active, n: int):
        """``active`` (R, n) or None (all points) limited to each run's remaining evaluation budget, in order,
        and to the runs that have not reached the target they stop at."""
        if self.stop_at is not None and (self.best_f <= self.stop_at).any():
            going = np.broadcast_to((self.best_f > self.stop_at)[:, None], (self.n_runs, n))
            active = going if active is None else active & going
        if self.max_evals is None or self.max_evals - self.evals.max() >= n:  # every point fits
            return active
        rank = np.arange(1, n + 1) if active is None else np.cumsum(active, axis=1)
        in_budget = rank <= (self.max_evals - self.evals)[:, None]
        return in_budget if active is None else active & in_budget

    def _values(self, points: np.ndarray) -> np.ndarray:
        """The problem's values of ``points`` (R', n, D), one per point (checked). Overflow and invalid
        operations are not warned about: their inf and NaN values are counted (``nonfinite``) and read
        as +inf, which is how the harness handles them."""
        with np.errstate(over="ignore", invalid="ignore"):
            F = np.asarray(self.problem(points), dtype=float)
        if F.shape != points.shape[:2]:
            raise ObjectiveError(
                f"problem {self.problem.name!r} returned shape {F.shape} for points {points.shape}; "
                f"expected one value per point, {points.shape[:2]}"
            )
        return F

    def _record(self, points: np.ndarray, F: np.ndarray, active: np.ndarray | None, charged) -> None:
        """Keep each run's best charged point of ``points`` (R, n, D) with values ``F`` (R, n), and the
        evaluations at which it first reached each target.

        The first point of least value per run replaces the record if strictly better. With
        ``check_bounds`` points outside the box do not count; only points below the record could
        change it, so the (costly) box test is made for those alone. ``active`` (R, n) are the points
        charged (None: all), ``charged`` (R,) how many (an int, the same for every run, with ``active``
        None): they number the points for ``first_hits``.
        """
        candidate = F < self.best_f[:, None]
        if not candidate.any():
            return
        if self.check_bounds:
            runs, cols = np.nonzero(candidate)
            outside = ~np.all((points[runs, cols] >= self.lower) & (points[runs, cols] <= self.upper), axis=-1)
            if outside.any():
                F = F.copy()
                F[runs[outside], cols[outside]] = np.inf
        if F.shape[1] == 1:  # one point per run (HHO's dives, scipy's requests)
            i, f = self._first, F[:, 0]
        else:
            i = np.argmin(F, axis=1)
            f = F[self._rows, i]
        better = f < self.best_f
        if better.any():
            if self.targets is not None:
                self._first_hits(F, f, better, active, charged)
            self.best_f[better] = f[better]
            self.best_x[better] = points[self._rows[better], i[better]]

    def _first_hits(self, F, f, better, active, charged) -> None:
        """Record the evaluations at which the runs whose record improves to ``f`` (R,) in this request
        (values ``F`` (R, n) as the record sees them) first reach targets they had not reached."""
        t, K = self.targets, len(self.targets)
        hit = better & (self._hits < K)
        hit[hit] = f[hit] <= t[self._hits[hit]]  # reaches at least the next target
        if not hit.any():
            return
        rows = np.nonzero(hit)[0]
        running = np.minimum.accumulate(F[rows], axis=1)  # (m, n) the record after each point
        first = (running[:, :, None] > t).sum(axis=1)  # (m, K) the point that first reaches each target
        n = F.shape[1]
        before = self.evals[rows] - (charged if active is None else charged[rows])
        if active is None:
            number = before[:, None] + first + 1
        else:
            number = before[:, None] + np.take_along_axis(np.cumsum(active[rows], axis=1), np.minimum(first, n - 1), 1)
        new = (first < n) & (np.arange(K) >= self._hits[rows][:, None])
        self.first_hits[rows] = np.where(new, number, self.first_hits[rows])
        self._hits[rows] = (t >= f[rows][:, None]).sum(axis=1)


def _mask(where, shape) -> np.ndarray:
    """``where`` as a boolean array of ``shape`` (broadcast; cheaper than ``np.broadcast_to`` for small masks)."""
    if isinstance(where, np.ndarray) and where.shape == shape:
        return where
    out = np.empty(shape, dtype=bool)
    out[...] = where
    return out
