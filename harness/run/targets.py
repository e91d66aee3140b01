"""The target ladders, and the targets at which a run's first hits are recorded.

A target is f* + Δ above a problem's known optimum f*. An experiment chooses the ladder its fixed-target
views read (``targets = ...`` in its TOML; :mod:`harness.report.fixed_target` computes with them):

- ``"half-decades"``: Δ = 10^2, 10^1.5, ..., 10^-8 (21 targets; COCO's range of precisions at half a
  decade, Hansen et al., "COCO: a platform for comparing continuous optimizers in a black-box setting",
  Optim. Methods Softw. 36(1), 2021);
- ``"coco"``: COCO's 51 targets, Δ = 10^k, k = 2, 1.8, ..., -8 (cocopp's default).

Every run on a problem with a known optimum records, per target of :data:`RECORDED` (the union of the
ladders, 61 values), the evaluation at which its best-so-far first went <= f* + Δ
(:class:`harness.run.context.Context` ``targets``): what COCO calls a runtime. The recorded set does not
depend on the experiment's ladder, so the record is a function of the run's key alone; changing
:data:`RECORDED` changes what every run stores, which would need new keys.
"""

from __future__ import annotations

import numpy as np

#: Δ above f*: 10^2 down to 10^-8 in half decades (21 targets).
LADDER = 10.0 ** np.linspace(2, -8, 21)
#: COCO's 51 targets: Δ = 10^k, k = 2, 1.8, ..., -8 (Hansen et al. 2021, section 4; cocopp's default).
COCO_LADDER = 10.0 ** np.linspace(2, -8, 51)
#: The ladders an experiment may choose, by the name its TOML gives.
LADDERS = {"half-decades": LADDER, "coco": COCO_LADDER}
#: The Δ of every ladder, largest first: where each run's first hits are recorded.
RECORDED = np.union1d(LADDER, COCO_LADDER)[::-1].copy()


def targets(optimum: float, ladder=LADDER) -> np.ndarray:
    """The target values f* + Δ of the ladder."""
    return optimum + np.asarray(ladder, dtype=float)


def recorded(optimum: float | None) -> np.ndarray | None:
    """The target values at which a run on a problem with optimum ``optimum`` records its first hits,
    largest first; None for a problem without a known optimum."""
    return None if optimum is None else targets(float(optimum), RECORDED)
