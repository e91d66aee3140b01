"""Baselines: yardsticks driven from their own libraries under the harness's contract.

``CMA-ES`` and ``IPOP-CMA-ES`` (pycma), ``NGOpt`` and ``DE`` (Nevergrad), ``L-BFGS-B`` multistart
and the global optimisers ``DIRECT``, ``DIRECT-L``, ``SHGO``, ``dual-annealing`` and ``scipy-DE``
(scipy) and ``RandomSearch`` (ours). Each library runs one instance per run of the batch, all runs'
points are evaluated in one ``ctx.evaluate`` call per step (:mod:`optimizers.adapters.base`), each
run's library is seeded from its own stream, budgets are cut exactly and bounds are the library's
own. Their ``kind`` is ``"baseline"``; ``library`` names the library and its version.

The libraries are optional (``pip install 'beetlebench[baselines]'``; scipy is a dependency): they
are imported only to run an adapter (:meth:`~optimizers.base.Optimizer.require_libraries`, which the
harness calls before any run is made), so importing :mod:`optimizers`, building an adapter, loading an
experiment that names one and reporting its committed runs never need them; running one without its
library raises :class:`MissingLibraryError` with the install hint.
"""

from optimizers.adapters import cma, nevergrad, scipy, scipy_global, random_search  # noqa: F401,I001  (register themselves, in this order)
from optimizers.adapters.base import INSTALL_HINT, AskTell, MissingLibraryError

__all__ = ["INSTALL_HINT", "AskTell", "MissingLibraryError"]
