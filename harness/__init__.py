"""The harness: the batched run loop, experiments, execution, the store, reports, closed loops, the CLI.

>>> from harness import minimize
>>> res = minimize("DBO", "f1", seeds=range(10), iterations=500, pop_size=30)
>>> res.best_f.shape, res.trace.shape
((10,), (10, 501))

Its wings, each a package whose docstring says what it owns and what it may import (arrows only
downward; ``tests/test_layout.py`` keeps them so):

- :mod:`harness.run` — context, streams, the batched loop, experiments, execution, the store;
- :mod:`harness.report` — canonical data, statistics, tables, figures, exporters, the report builder;
- :mod:`harness.trajectory` — the closed loop, its experiments, execution, store table and report;
- :mod:`harness.bench` — the speed benchmark;
- :mod:`harness.cli` — the ``beetlebench`` command, which wires them.
"""

from harness.run import BudgetError, Context, ObjectiveError, OptimizerFailure, Result, Streams, minimize
from harness.trajectory import Trajectory, closed_loop

__all__ = ["BudgetError", "Context", "ObjectiveError", "OptimizerFailure", "Result", "Streams", "Trajectory",
           "closed_loop", "minimize"]
