"""COCO's aggregated view: runtime distributions pooled over the functions of a group, per dimension.

A suite's problems carry a *group* (BBOB's five: separable, low or moderate conditioning, high
conditioning and unimodal, multimodal with adequate global structure, multimodal with weak global
structure; :data:`problems.bbob.GROUPS`) and a dimension. For each dimension and group, and for all
functions of the dimension, the ECDF of the runtimes to the targets is the fraction of (run, target)
pairs reached within a budget, averaged over the functions so that each function weighs the same
(Hansen et al., "COCO: a platform for comparing continuous optimizers in a black-box setting", Optim.
Methods Softw. 36(1), 2021, section 5: runtime distributions aggregated over functions). Budgets are
in multiples of the dimension, as COCO draws them (x = evaluations / D).

The expected running time (ERT) of a group pools its functions the same way: the evaluations all their
runs spent until they reached a target or stopped, over the runs that reached it.

Unlike cocopp, no simulated restarts are drawn from the unsuccessful runs: a run's runtime to a target
it never reached is infinite, so the curves stop where the budget does.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from harness.report import fixed_target

ALL = "all functions"


@dataclasses.dataclass(frozen=True)
class Aggregate:
    """The pooled ECDF of one algorithm on one (dimension, group): ``y[i]`` at budget ``x[i] * dim``."""

    dim: int
    group: str
    algorithm: str
    functions: tuple[str, ...]
    runtimes: tuple[np.ndarray, ...]  # (R, K) per function
    evals_used: tuple[np.ndarray, ...]  # (R,) per function: what each run spent in all
    x: np.ndarray  # budgets / D, log-spaced up to the largest budget
    y: np.ndarray  # fraction(x)

    def fraction(self, budgets_per_dim) -> np.ndarray:
        """The fraction of (run, target) pairs reached within ``budgets_per_dim`` × D evaluations, each
        function weighing the same."""
        budgets = np.asarray(budgets_per_dim, dtype=float) * self.dim
        return np.mean([fixed_target.ecdf(r, budgets) for r in self.runtimes], axis=0)

    def ert(self) -> tuple[np.ndarray, np.ndarray, int]:
        """The expected running time to each target pooled over the group's functions — evaluations spent
        by all their runs until they reached it or stopped, divided by the runs that reached it (inf if
        none did) — with those successes per target and the number of runs."""
        spent = sum(np.where(np.isfinite(r), r, e[:, None]).sum(axis=0) for r, e in zip(self.runtimes, self.evals_used))
        successes = sum(np.isfinite(r).sum(axis=0) for r in self.runtimes)
        with np.errstate(divide="ignore", invalid="ignore"):
            ert = np.where(successes > 0, spent / np.maximum(successes, 1), np.inf)
        return ert, successes, sum(len(r) for r in self.runtimes)

    @property
    def final(self) -> float:
        """The fraction reached within the whole budget."""
        return float(self.y[-1])


def groups_of(problems: dict[str, dict]) -> dict[tuple[int, str], list[str]]:
    """``{(dim, group): [function labels]}`` in the order the problems come, then ``(dim, ALL)`` per dim;
    empty when some problem has no group."""
    if not problems or any("group" not in p for p in problems.values()):
        return {}
    out: dict[tuple[int, str], list[str]] = {}
    for label, p in problems.items():
        out.setdefault((p["dim"], p["group"]), []).append(label)
    for dim in dict.fromkeys(p["dim"] for p in problems.values()):
        out[dim, ALL] = [label for label, p in problems.items() if p["dim"] == dim]
    return dict(sorted(out.items(), key=lambda kv: kv[0][0]))


def aggregate(runtimes: dict, evals_used: dict, problems: dict[str, dict], algorithms, points: int = 120) -> list[Aggregate]:
    """The pooled ECDF of each algorithm on each (dimension, group) of ``problems``.

    ``runtimes`` maps ``(algorithm, function)`` to ``(R, K)`` evaluations to reach each target;
    ``evals_used`` maps it to ``(R,)`` evaluations each run used (the curve ends at the largest). Budgets
    are ``points`` log-spaced multiples of D from 1 to the largest budget of the dimension.
    """
    out = []
    for (dim, group), functions in groups_of(problems).items():
        for alg in algorithms:
            present = [f for f in functions if (alg, f) in runtimes]
            if len(present) < len(functions):
                continue  # an algorithm is pooled only over the whole group
            used = tuple(np.asarray(evals_used[alg, f], dtype=float) for f in present)
            end = max(float(u.max()) for u in used) / dim
            x = np.geomspace(1, max(end, 1), points)
            agg = Aggregate(dim, group, alg, tuple(present), tuple(runtimes[alg, f] for f in present), used, x, x)
            out.append(dataclasses.replace(agg, y=agg.fraction(x)))
    return out
