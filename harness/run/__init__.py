"""The run wing: everything between an optimizer and a stored run.

It owns the :class:`~harness.run.context.Context` an optimizer runs in (evaluation, budget, record,
box), the per-run random streams and their compiled normal fill, the batched loop (:func:`minimize`),
experiments as data (TOML; the built-in ones are in ``experiments/``), run keys, planning and
execution over executors (in process, local processes, Dask) and the SQLite results store.

It also owns the numerics profile (:mod:`harness.run.numerics`), applied here before anything of
the harness imports NumPy.

May import: :mod:`problems`, :mod:`optimizers`. Never :mod:`harness.report`,
:mod:`harness.trajectory`, :mod:`harness.bench` or :mod:`harness.cli`.
"""

from harness.run import numerics

numerics.apply()  # before NumPy is imported: its dispatch is fixed at import

from harness.run.context import Context, ObjectiveError  # noqa: E402
from harness.run.loop import BudgetError, OptimizerFailure, Result, minimize  # noqa: E402
from harness.run.streams import Streams  # noqa: E402

__all__ = ["BudgetError", "Context", "ObjectiveError", "OptimizerFailure", "Result", "Streams", "minimize"]
