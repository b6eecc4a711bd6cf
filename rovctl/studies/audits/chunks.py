"""The audits' chunk loop: runs simulated chunk by chunk, journaled, resumable, overlapped.

An audit (:func:`rovctl.audit`, :func:`rovctl.studies.vehicle_audit`) splits its N runs
into chunks of ``chunk_size``; :func:`journaled_chunks` is the one loop over them. A chunk
found in the journal (``resume``) is read back; any other is simulated, analysed and
appended to the journal before the next one is looked at, so a killed process loses at
most the chunks in flight. The first chunk simulated carries the job's cost guard
(:mod:`rovctl.engine.cost`), whose first steps estimate the remaining chunks.

With ``overlap=True`` (the audits ask for it on the compiled engine) the next chunk's
simulation runs on a second thread while this chunk is analysed: a compiled program
releases the interpreter while it runs on XLA's threads, so the audit's analysis in
Python (bounds, convergence gauge) no longer waits for the simulation, nor the other
way round. At most one chunk is simulated ahead; the records still come, and are
journaled, in chunk order.
"""

from __future__ import annotations

import threading
import warnings
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from contextlib import nullcontext

__all__ = ["journaled_chunks"]


def _warning_record(w: warnings.WarningMessage) -> list:
    """Return a warning as a journal keeps it: category name, deprecation or not, text."""
    return [w.category.__name__, issubclass(w.category, DeprecationWarning), str(w.message)]


def journaled_chunks(
    journal,
    n: int,
    chunk_size: int,
    *,
    simulate: Callable[[slice, object], object],
    analyse: Callable[[slice, object], dict],
    guard: Callable[[int], object] | None = None,
    bar=None,
    overlap: bool = False,
    record_warnings: bool = False,
) -> Iterator[dict]:
    """Yield every chunk's record in order: read back from `journal`, or made and appended.

    Parameters
    ----------
    journal : rovctl.core.journal.Journal
        The open journal; its ``records`` (each with a ``'chunk'`` index) are the chunks
        read back.
    n : int
        Number of runs, >= 1.
    chunk_size : int
        Runs per chunk, >= 1; chunk ``k`` holds runs ``k*chunk_size`` to
        ``min(n, (k+1)*chunk_size) - 1``.
    simulate : callable
        ``simulate(sl, guard) -> raw``: the runs of slice `sl`, with the cost guard (None
        after the first chunk simulated).
    analyse : callable
        ``analyse(sl, raw) -> dict``: the chunk's journal record (``'runs'`` ...), to which
        ``'chunk'`` (and with `record_warnings` ``'warnings'``) is added.
    guard : callable, optional
        ``guard(rounds) -> CostGuard``, called once with the number of chunks to simulate
        (when there is one); None: no guard.
    bar : progress bar, optional
        Advanced by each chunk's number of runs.
    overlap : bool, default False
        Simulate the next chunk on a second thread while this one is analysed (the first
        chunk simulated, which carries the guard, runs alone).
    record_warnings : bool, default False
        Keep the warnings a chunk raised in its record (``[category name, is a
        DeprecationWarning, message]``), so that a chunk read back gives them again: the
        warnings of each thread go to the chunk it works on (the simulation ahead's to its
        own chunk), those raised outside a chunk's work where they went before.

    Yields
    ------
    dict
        The records, chunk 0 first.
    """
    done = {r["chunk"]: r for r in journal.records}
    starts = list(range(0, n, chunk_size))
    todo = [k for k in range(len(starts)) if k not in done]
    g = guard(len(todo)) if guard is not None and todo else None

    def sl(k: int) -> slice:
        return slice(starts[k], min(n, starts[k] + chunk_size))

    sinks = threading.local()  # per thread: the warnings list of the chunk it works on

    def route(message, category, filename, lineno, file=None, line=None):
        msg = warnings.WarningMessage(message, category, filename, lineno, file, line)
        sink = getattr(sinks, "sink", None)
        if sink is not None:
            sink.append(msg)
        elif previous is not original:  # not a chunk's: where it went before
            previous(message, category, filename, lineno, file, line)
        else:  # the default display, or an enclosing catch_warnings(record=True)'s list
            previous_impl(msg)

    def simulate_into(k: int, sink: list, guard_):
        sinks.sink = sink
        try:
            return simulate(sl(k), guard_)
        finally:
            sinks.sink = None

    pool = ThreadPoolExecutor(1) if overlap and len(todo) > 1 else None
    ahead: dict = {}  # chunk -> (Future, the warnings its simulation raised)
    try:
        with warnings.catch_warnings() if record_warnings else nullcontext():
            # how a warning was shown before (CPython's warnings: showwarning, unless it is
            # the original, else _showwarnmsg_impl, which catch_warnings(record=True) sets)
            previous, previous_impl = warnings.showwarning, warnings._showwarnmsg_impl
            original = warnings._showwarning_orig
            if record_warnings:  # one router for both threads, for the whole loop
                warnings.showwarning = route
            for k in range(len(starts)):
                rec = done.get(k)
                if rec is None:
                    # a fresh context per chunk: the 'default'/'once' registries start over
                    with warnings.catch_warnings() if record_warnings else nullcontext():
                        if k in ahead:
                            fut, caught = ahead.pop(k)
                            raw = fut.result()
                        else:
                            caught = []
                            raw = simulate_into(k, caught, g)
                            g = None  # the first simulated chunk only
                        later = [j for j in todo if j > k]
                        if pool is not None and later and later[0] not in ahead:
                            sink: list = []
                            job = pool.submit(simulate_into, later[0], sink, None)
                            ahead[later[0]] = (job, sink)
                        sinks.sink = caught
                        try:
                            rec = analyse(sl(k), raw)
                        finally:
                            sinks.sink = None
                    rec["chunk"] = k
                    if record_warnings:
                        rec["warnings"] = [_warning_record(w) for w in caught]
                    journal.append(rec)
                if bar is not None:
                    bar.update(len(rec["runs"]))
                yield rec
    finally:
        for fut, _ in ahead.values():
            fut.cancel()
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)
