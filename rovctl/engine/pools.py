"""Where the parts of a long job run: in-process, a process pool, a dask cluster.

:func:`make_executor` makes the executor a job asked for (``'serial'``, ``'process'``,
``'dask-local'`` or the user's own :class:`concurrent.futures.Executor`);
:func:`worker_count` says how many parts run at once there; :class:`PoolRunner` is the
one retry rule of rovctl's long jobs (:func:`rovctl.sweep`, :func:`rovctl.tune`): a
process pool that loses a worker is replaced, at most :data:`MAX_POOL_RESTARTS` times,
then :class:`WorkerLostError`.
"""

from __future__ import annotations

import multiprocessing
import os
import sys
from collections.abc import Callable, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool

__all__ = [
    "MAX_POOL_RESTARTS",
    "PoolRunner",
    "WorkerLostError",
    "is_dask",
    "make_executor",
    "worker_count",
]


def make_executor(executor, n_parts: int, *, default: str = "process"):
    """Return ``(executor or None for in-process, close)`` for ``n_parts`` parts of work.

    Parameters
    ----------
    executor : None, 'serial', 'process', 'dask-local' or concurrent.futures.Executor
        Where the parts run; None means `default`. ``'process'`` is a process pool of
        ``min(cpu_count, n_parts)`` workers (in-process for one part), ``'dask-local'`` a
        ``dask.distributed`` LocalCluster of one single-threaded worker per core.
    n_parts : int
        Number of parts.
    default : {'process', 'serial'}, default 'process'
        What None means (:func:`rovctl.sweep`: a process pool; :func:`rovctl.tune`:
        in-process).

    Returns
    -------
    tuple
        The executor (None: run in-process) and a function that releases what was made.

    Raises
    ------
    ValueError
        For ``'dask-local'`` without dask.distributed installed.
    TypeError
        For anything else.
    """
    if executor is None:
        executor = default
    if executor == "serial":
        return None, lambda: None
    if executor == "process":
        if n_parts <= 1:
            return None, lambda: None
        pool = _new_process_pool(worker_count("process", n_parts))
        return pool, pool.shutdown
    if executor == "dask-local":
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise ValueError(
                "executor='dask-local' needs dask.distributed: pip install 'rovctl[dask]'"
            ) from None
        cluster = LocalCluster(
            n_workers=worker_count("dask-local", n_parts),
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
        )
        client = Client(cluster)

        def close():
            client.close()
            cluster.close()

        return client.get_executor(), close
    if isinstance(executor, Executor):
        return executor, lambda: None
    raise TypeError(
        "executor must be None, 'serial', 'process', 'dask-local' or a "
        f"concurrent.futures.Executor, got {executor!r}"
    )


def _new_process_pool(workers: int) -> ProcessPoolExecutor:
    """Return a process pool of `workers` workers, started safely for this process.

    Workers are forked (cheap: they inherit the loop), except once JAX is loaded (the
    compiled engine, :mod:`rovctl.engine.compiled`): JAX runs threads, and forking a
    process with threads can deadlock the child, so the pool then spawns fresh
    interpreters (``spawn``: each imports rovctl again, about a second, and sees the
    environment of the moment; a user's script that builds such a pool needs the
    ``if __name__ == "__main__":`` guard).

    Parameters
    ----------
    workers : int
        Number of worker processes, >= 1.

    Returns
    -------
    concurrent.futures.ProcessPoolExecutor
        The pool.
    """
    context = multiprocessing.get_context("spawn") if "jax" in sys.modules else None
    return ProcessPoolExecutor(max_workers=workers, mp_context=context)


def worker_count(executor, n_parts: int, *, default: str = "process") -> int:
    """Return how many parts run at once where :func:`make_executor` puts them.

    Parameters
    ----------
    executor : None, 'serial', 'process', 'dask-local' or concurrent.futures.Executor
        As in :func:`make_executor`.
    n_parts : int
        Number of parts.
    default : {'process', 'serial'}, default 'process'
        What None means.

    Returns
    -------
    int
        1 in-process; ``min(cpu_count, n_parts)`` for a process pool; ``cpu_count`` for
        ``'dask-local'``; an Executor's ``_max_workers`` (thread and process pools), 1 for
        one that does not say (a cost estimate is then an upper bound).
    """
    executor = default if executor is None else executor
    if executor == "serial" or (executor == "process" and n_parts <= 1):
        return 1
    if executor == "process":
        return min(os.cpu_count() or 1, n_parts)
    if executor == "dask-local":
        return os.cpu_count() or 1
    return max(1, int(getattr(executor, "_max_workers", 1)))


MAX_POOL_RESTARTS = 3
"""How many times a sweep replaces a process pool that lost a worker before it gives up."""


class WorkerLostError(RuntimeError):
    """A process pool kept losing workers: a failure of the machine, not of the input.

    Attributes
    ----------
    restarts : int
        Pools replaced before giving up.
    """

    def __init__(self, message: str, restarts: int) -> None:
        super().__init__(message)
        self.restarts = restarts


class PoolRunner:
    """Run tasks in-process or on an executor; replace a process pool that loses a worker.

    The one retry rule of rovctl's long jobs (:func:`rovctl.sweep`, :func:`rovctl.tune`): a
    process pool that loses a worker (killed, out of memory) breaks with every task in
    flight; the finished tasks are kept, the others run again on a fresh pool, at most
    :data:`MAX_POOL_RESTARTS` times per runner (over all its calls of :meth:`run`), then
    :class:`WorkerLostError`. A replacement pool serves the runner's later calls and is
    shut down by :meth:`close`.

    Parameters
    ----------
    pool : concurrent.futures.Executor or None
        Where tasks run; None: in-process, one after the other.
    workers : int, optional
        Workers of a replacement pool (at most ``os.cpu_count()``); default the number
        of unfinished tasks.

    Attributes
    ----------
    restarts : int
        Pools replaced so far.
    retried : int
        Tasks run again on them.
    """

    def __init__(self, pool: Executor | None, workers: int | None = None) -> None:
        self.pool = pool
        self.workers = workers
        self.restarts = 0
        self.retried = 0
        self._own: ProcessPoolExecutor | None = None

    def run(self, fn: Callable, tasks: Sequence[tuple], finished: Callable | None = None):
        """Return ``[fn(*task) for task in tasks]``, computed in-process or on the pool.

        Parameters
        ----------
        fn : callable
            A module-level function (a process pool pickles it).
        tasks : sequence of tuple
            The arguments of each call.
        finished : callable, optional
            ``finished(index, result)``, called in this process as each task finishes
            (in-process: in order; on a pool: in the order they finish).

        Returns
        -------
        list
            The results, in the order of `tasks`.

        Raises
        ------
        WorkerLostError
            When the pool lost a worker more than :data:`MAX_POOL_RESTARTS` times.
        """
        results: list = [None] * len(tasks)
        left = set(range(len(tasks)))
        if self.pool is None:
            for i, task in enumerate(tasks):
                results[i] = fn(*task)
                if finished is not None:
                    finished(i, results[i])
            return results
        while True:
            try:
                futures = {self.pool.submit(fn, *tasks[i]): i for i in sorted(left)}
                for fut in as_completed(futures):
                    i = futures[fut]
                    results[i] = fut.result()
                    left.discard(i)
                    if finished is not None:
                        finished(i, results[i])
                return results
            except BrokenProcessPool as exc:
                self._replace(exc, len(left), len(tasks))

    def _replace(self, exc: BrokenProcessPool, lost: int, n_tasks: int) -> None:
        """Give the unfinished tasks a fresh pool, or raise past the bound."""
        if self.restarts >= MAX_POOL_RESTARTS:
            raise WorkerLostError(
                f"the process pool lost a worker {self.restarts + 1} times ({lost} of "
                f"{n_tasks} tasks unfinished): {exc}",
                self.restarts,
            ) from exc
        self.restarts += 1
        self.retried += lost
        if self._own is not None:
            self._own.shutdown(wait=False, cancel_futures=True)
        size = worker_count("process", self.workers or lost)
        self._own = self.pool = _new_process_pool(size)

    def close(self) -> None:
        """Shut down the replacement pool this runner made (not the one it was given)."""
        if self._own is not None:
            self._own.shutdown()
            self._own = None


def is_dask(pool) -> bool:
    """Return True for an executor of a ``dask.distributed`` client.

    Parameters
    ----------
    pool : concurrent.futures.Executor or None
        An executor (None: in-process).

    Returns
    -------
    bool
    """
    return pool is not None and type(pool).__module__.split(".")[0] == "distributed"
