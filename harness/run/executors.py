"""Where tasks run: in this process, in a local process pool, or on a Dask cluster.

Every executor has one method, ``unordered(fn, tasks)``, yielding ``(task, outcome)``
as tasks finish, in any order; ``outcome`` is ``fn(task)``'s return value or the
exception that lost it (a worker process that died, say). The caller — the
only writer of the store — commits each outcome as it arrives, so the results
do not depend on the executor, the number of workers or the order of completion.
"""

from __future__ import annotations

import concurrent.futures as cf
import logging
import multiprocessing
import os
from collections.abc import Callable, Iterable, Iterator

from harness.run import numerics

THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "VECLIB_MAXIMUM_THREADS",
                    "NUMEXPR_NUM_THREADS")


#: What Dask's nanny puts in a worker's environment: one BLAS thread, the numerics profile, and *not*
#: Dask's default ``MALLOC_TRIM_THRESHOLD_=65536``, which switches off glibc's adaptive mmap threshold
#: so that every NumPy temporary above 128 KiB is mmapped and unmapped again (measured: 17 s of system time in a 30 s
#: run, 1.6x the local pool's wall time).
WORKER_ENVIRONMENT = {**{name: 1 for name in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS")},
                      **{name: os.environ.get(name, value) for name, value in numerics.ENVIRONMENT.items()}}


def pin_threads() -> None:
    """One BLAS/OpenMP thread per worker: set before a worker imports numpy (it inherits the environment)."""
    os.environ.update({name: "1" for name in THREAD_VARIABLES})


class InProcess:
    """Run the tasks one after another in this process (``--workers 1``)."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def unordered(self, fn: Callable, tasks: Iterable) -> Iterator:
        for task in tasks:
            yield task, fn(task)


class ProcessPool:
    """A local pool of ``workers`` spawned processes (the default executor)."""

    def __init__(self, workers: int):
        self.workers = workers

    def __enter__(self):
        pin_threads()
        self._pool = cf.ProcessPoolExecutor(max_workers=self.workers, mp_context=multiprocessing.get_context("spawn"),
                                            initializer=pin_threads)
        return self

    def __exit__(self, *exc):
        self._pool.shutdown(wait=exc[0] is None, cancel_futures=True)
        return False

    def unordered(self, fn: Callable, tasks: Iterable) -> Iterator:
        futures = {self._pool.submit(fn, task): task for task in tasks}
        for future in cf.as_completed(futures):
            yield futures[future], _outcome(future)


class DaskCluster:
    """Tasks submitted to a Dask distributed cluster: an existing scheduler, or a LocalCluster.

    ``address`` is a scheduler such as ``tcp://10.0.0.5:8786``; ``local_workers``
    starts a ``LocalCluster`` of that many single-threaded worker processes.
    A task whose worker dies is rescheduled by Dask (up to its ``allowed-failures``)
    and retried ``retries`` times more if it raises outside the harness's own handling.
    Before anything is submitted, every connected worker's numerics profile must be this
    process's (:func:`check_workers`): start remote workers with :data:`numerics.ENVIRONMENT`.
    """

    def __init__(self, address: str | None = None, local_workers: int | None = None, retries: int = 2):
        try:
            import distributed
        except ImportError:
            raise ImportError(
                "the Dask executor needs the 'dask' extra: pip install 'beetlebench[dask]'"
            ) from None
        self._distributed = distributed
        self.address, self.local_workers, self.retries = address, local_workers, retries

    def __enter__(self):
        import dask

        distributed = self._distributed
        self._cluster = None
        if self.address is None:
            pin_threads()
            with dask.config.set({"distributed.nanny.pre-spawn-environ": WORKER_ENVIRONMENT}):
                self._cluster = distributed.LocalCluster(n_workers=self.local_workers or os.cpu_count() or 1,
                                                         threads_per_worker=1, processes=True,
                                                         dashboard_address=None, silence_logs=logging.CRITICAL)
            self.client = distributed.Client(self._cluster)
        else:
            try:
                self.client = distributed.Client(self.address, timeout="10s")
            except OSError as exc:
                raise ConnectionError(f"cannot reach the Dask scheduler at {self.address}: {exc}") from None
        try:
            check_workers(self.client.run(numerics.fingerprint))
        except BaseException:
            self.__exit__(None, None, None)
            raise
        return self

    def __exit__(self, *exc):
        self.client.close()
        if self._cluster is not None:
            self._cluster.close()
        return False

    def unordered(self, fn: Callable, tasks: Iterable) -> Iterator:
        tasks = list(tasks)
        futures = [self.client.submit(fn, task, pure=False, retries=self.retries) for task in tasks]
        owner = {future.key: task for future, task in zip(futures, tasks)}
        try:
            for future in self._distributed.as_completed(futures):
                yield owner[future.key], _outcome(future)
        finally:
            self.client.cancel(futures)


def check_workers(fingerprints: dict) -> None:
    """Refuse a cluster whose workers (``{address: fingerprint}``) compute under other numerics than
    this process, which keys the runs: their numbers would be stored under keys that are not theirs."""
    ours = numerics.fingerprint()
    for address, theirs in sorted(fingerprints.items()):
        numerics.check_same(theirs, ours, f"Dask worker {address} runs", "this process")


def _outcome(future):
    try:
        return future.result()
    except Exception as exc:  # the worker, not the task, failed: the caller records it as failed
        return exc


def choose(workers: int | None, n_tasks: int, scheduler: str | None = None, dask_local: int | None = None):
    """The executor the command line asks for."""
    if scheduler is not None or dask_local is not None:
        return DaskCluster(address=scheduler, local_workers=dask_local)
    workers = max(1, min(workers or os.cpu_count() or 1, n_tasks or 1))
    return InProcess() if workers == 1 else ProcessPool(workers)
