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
import signal
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures.process import BrokenProcessPool
from multiprocessing import connection

from harness.run import numerics

THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "VECLIB_MAXIMUM_THREADS",
                    "NUMEXPR_NUM_THREADS")


#: What Dask's nanny puts in a worker's environment: one BLAS thread, the numerics profile, and *not*
#: Dask's default ``MALLOC_TRIM_THRESHOLD_=65536``, which switches off glibc's adaptive mmap threshold
#: so that every NumPy temporary above 128 KiB is mmapped and unmapped again (measured: 17 s of system
#: time in a 30 s run, 1.6x the local pool's wall time).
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


class WorkerLost(RuntimeError):
    """A task's worker process died under it (killed, or crashed in native code): the task is the cause."""


class ProcessPool:
    """A local pool of ``workers`` spawned processes (the default executor).

    A worker that dies (a plugin that kills its process, a crash in native code) breaks the pool and
    every task in flight with it. The pool then tells the cause from the bystanders: each task marks
    itself started in shared memory, so the tasks that had not started are resubmitted to a fresh
    pool, and each one that had is run again alone in a process of its own, where only the cause
    dies again (:class:`WorkerLost`, with its exit code); the rest end as they would have. Workers
    ignore Ctrl-C: the parent stops them, and says so once.
    """

    def __init__(self, workers: int):
        self.workers = workers
        self._context = multiprocessing.get_context("spawn")

    def __enter__(self):
        pin_threads()
        self._pool = None
        return self

    def __exit__(self, *exc):
        if self._pool is not None:
            interrupted = exc[0] is not None
            if interrupted:  # Ctrl-C or an error in the parent: stop the workers, do not wait for them
                for process in list(getattr(self._pool, "_processes", {}).values()):
                    process.terminate()
            self._pool.shutdown(wait=not interrupted, cancel_futures=True)
        return False

    def _fresh_pool(self, started):
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
        self._pool = cf.ProcessPoolExecutor(max_workers=self.workers, mp_context=self._context,
                                            initializer=_worker_start, initargs=(started,))

    def unordered(self, fn: Callable, tasks: Iterable) -> Iterator:
        tasks = list(tasks)
        started = self._context.RawArray("b", max(len(tasks), 1))  # started[i]: task i began in a worker
        todo = list(range(len(tasks)))
        while todo:
            self._fresh_pool(started)
            futures = {self._pool.submit(_tracked, fn, i, tasks[i]): i for i in todo}
            broken = []
            for future in cf.as_completed(futures):
                i = futures[future]
                try:
                    outcome = future.result()
                except BrokenProcessPool:
                    broken.append(i)
                    continue
                except Exception as exc:  # noqa: BLE001 - the worker, not the task, failed: recorded as failed
                    outcome = exc
                yield tasks[i], outcome
            suspects = [i for i in broken if started[i]]
            for i in suspects:  # alone, each: the one that kills its worker again is the cause
                yield tasks[i], self._alone(fn, tasks[i])
            todo = [i for i in broken if not started[i]]

    def _alone(self, fn: Callable, task):
        """``fn(task)`` in a process of its own: its outcome, or :class:`WorkerLost` if the process dies."""
        receive, send = self._context.Pipe(duplex=False)
        process = self._context.Process(target=_run_alone, args=(fn, task, send), daemon=True)
        process.start()
        send.close()
        try:
            connection.wait([receive])  # readable when the outcome arrives or the process is gone (EOF)
            try:
                return receive.recv()
            except EOFError:
                process.join()
                return WorkerLost(f"the task killed its worker process (exit code {process.exitcode}; a negative "
                                  "code is the signal): the other tasks in flight were run again")
        finally:
            receive.close()
            if process.is_alive():
                process.terminate()
            process.join()


_STARTED = None  # a worker's view of the pool's started flags


def _worker_start(started) -> None:
    """A pool worker's initializer: one BLAS thread, Ctrl-C left to the parent, the started flags."""
    global _STARTED
    pin_threads()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _STARTED = started


def _tracked(fn: Callable, i: int, task):
    """``fn(task)``, first marking task ``i`` started (shared memory: it survives the worker)."""
    _STARTED[i] = 1
    return fn(task)


def _run_alone(fn: Callable, task, send) -> None:
    pin_threads()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        outcome = fn(task)
    except Exception as exc:  # noqa: BLE001 - sent back as the outcome, as the pool would
        outcome = exc
    send.send(outcome)
    send.close()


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
