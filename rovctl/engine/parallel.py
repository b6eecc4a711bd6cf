"""Independent compiled jobs at once: one thread per core, results in order.

A study made of many small, independent simulations (the runs of ``rovctl reproduce``,
the batches of the digital study) spends most of its time compiling them
(:mod:`rovctl.engine.compiled`): XLA's compiler and a compiled program both release the
interpreter, so jobs run from threads keep every core busy. The NumPy engine and
python-control's path hold the interpreter, so they gain nothing from threads: for them
:func:`workers_for` is 1 and :func:`in_order` runs the jobs one after the other.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ThreadPoolExecutor

from ..core.backend import jax_available
from ..core.config import resolve_backend

__all__ = ["cores", "in_order", "workers_for"]


def cores() -> int:
    """Return the number of CPU cores this process may use (its affinity on Linux).

    Returns
    -------
    int
        At least 1.
    """
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def workers_for(backend: str | None, limit: int | None = None) -> int:
    """Return how many independent jobs to run at once on `backend`.

    Parameters
    ----------
    backend : {'numpy', 'jax', 'auto'} or None
        The jobs' engine (None: the configured default,
        :func:`rovctl.core.config.resolve_backend`).
    limit : int, optional
        At most this many (>= 1); default one per core.

    Returns
    -------
    int
        1 on the NumPy engine or without JAX; else ``min(cores(), limit)``.

    Examples
    --------
    >>> workers_for("numpy")
    1
    """
    if resolve_backend(backend) == "numpy" or not jax_available():
        return 1
    n = cores()
    return n if limit is None else max(1, min(n, int(limit)))


def in_order(fn: Callable, items: Iterable, workers: int) -> Iterator:
    """Yield ``fn(item)`` for each item, in the items' order, computed by `workers` threads.

    Parameters
    ----------
    fn : callable
        The job; it must not depend on another job's result.
    items : iterable
        The jobs' arguments.
    workers : int
        Threads; 1 (or less) runs the jobs one after the other in this thread.

    Yields
    ------
    object
        The results in order; an exception of a job is raised when its result is due
        (the jobs not started yet are cancelled).

    Examples
    --------
    >>> list(in_order(lambda v: v * v, [1, 2, 3], workers=2))
    [1, 4, 9]
    """
    if workers <= 1:
        yield from map(fn, items)
        return
    pool = ThreadPoolExecutor(workers)
    try:
        yield from pool.map(fn, items)
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
