r"""Parameter and initial-state sweeps over many runs: :func:`sweep`.

A sweep draws (or lays out on a grid) the values of some initial states and parameters
of a loop, splits the runs into chunks, and runs each chunk with
:func:`rovctl.simulate_batch` on a :class:`concurrent.futures.Executor`: a local process
pool by default, in-process with ``executor='serial'``, or a ``dask.distributed``
cluster through ``client.get_executor()``. All random draws are made up front from
``numpy.random.default_rng(seed)``, and every run of a batch is computed independently
of the others, so the same seed gives the same numbers whatever the chunk size or the
executor.

A process pool that loses a worker is replaced (:class:`~rovctl.engine.pools.PoolRunner`,
the one retry rule of rovctl's long jobs), and with ``out=`` every finished chunk goes to a journal
(:mod:`rovctl.core.journal`) that ``resume=True`` reads back after a kill.
"""

from __future__ import annotations

import math
import os
import pickle
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field

import control as ct
import numpy as np

from ..blocks.cases import design_loop
from ..blocks.controllers.catalog import DESIGN_NAMES, design_key
from ..core import validation as V
from ..core.journal import array_digest, identity, open_journal, package_versions
from ..core.progress import progress_bar
from ..core.records import MetricTable, RunTable
from .batch import AUTO, BatchResult, check_settings, inputs_on_grid, run_batch, warn_nonfinite
from .compiled import engine_for
from .cost import PilotDone, check_max_seconds, job_guard
from .inputs import ExternalInputs
from .plan import loop_plan
from .pools import PoolRunner, is_dask, make_executor, worker_count

__all__ = [
    "SweepResult",
    "check_picklable",
    "loop_identity",
    "sweep",
]


@dataclass
class SweepResult(RunTable):
    """Result of :func:`sweep`: the inputs of every run, its metrics and finite flag.

    Attributes
    ----------
    inputs : dict of str to numpy.ndarray, shape (n_runs,)
        The value of every varied quantity in each run (the sweep's rows).
    metrics : dict of str to numpy.ndarray, shape (n_runs,)
        Per-run criteria as in :class:`rovctl.BatchResult` (NaN for non-finite runs).
    finite : numpy.ndarray of bool, shape (n_runs,)
        ``False`` for runs that went non-finite (excluded from their metrics).
    nonfinite_time : numpy.ndarray, shape (n_runs,)
        Time of the first non-finite value, s; NaN for finite runs.
    time : numpy.ndarray or None
        Sample times of ``outputs`` (None for a metrics-only sweep).
    outputs : numpy.ndarray, shape (n_runs, n_outputs, n_time), or None
        Time series (only with ``metrics_only=False``).
    output_labels : list of str
        Names along the second axis of ``outputs``.
    meta : dict
        The sweep's settings: loop, horizon, step, solver, backend (``'numpy'`` when the
        NumPy engine ran it), seed and what was varied;
        ``pool_restarts`` and ``retried_chunks``: process pools replaced after a lost
        worker and the chunks run again on them (0 when nothing was lost);
        ``resumed_chunks``: chunks read back from the journal `out` instead of run (0
        without ``resume``).

    Notes
    -----
    ``n_runs`` is the total number of runs (grid points x samples); ``as_dict()``,
    ``to_json(path=None)`` and ``to_csv(path=None)`` export the table as every result of
    many runs does (:class:`rovctl.core.RunTable`).
    """

    inputs: dict[str, np.ndarray]
    metrics: dict[str, np.ndarray]
    finite: np.ndarray
    nonfinite_time: np.ndarray
    time: np.ndarray | None = None
    outputs: np.ndarray | None = None
    output_labels: list[str] = field(default_factory=list)
    meta: dict = field(default_factory=dict)

    def _input_columns(self) -> dict[str, np.ndarray]:
        return dict(self.inputs)

    def _meta(self) -> dict:
        return dict(self.meta)


# --- building loops inside workers --------------------------------------------------------


def _build_loop(loop_spec):
    if isinstance(loop_spec, str):
        return design_loop(loop_spec)
    if isinstance(loop_spec, ct.InputOutputSystem):
        return loop_spec
    loop = loop_spec()
    if not isinstance(loop, ct.NonlinearIOSystem):
        raise TypeError(
            f"loop_spec() must return a control.NonlinearIOSystem, got {type(loop).__name__}"
        )
    return loop


def _check_spec(loop_spec):

    if isinstance(loop_spec, str):
        key = design_key(loop_spec)
        if key not in DESIGN_NAMES:
            raise ValueError(
                f"loop_spec must be a design name {list(DESIGN_NAMES)}, a loop, or a "
                f"zero-argument callable returning a loop, got {loop_spec!r}"
            )
        return key
    if isinstance(loop_spec, ct.InputOutputSystem):
        return loop_spec
    if not callable(loop_spec):
        raise TypeError(
            "loop_spec must be a design name, a loop (control.NonlinearIOSystem) or a "
            f"zero-argument callable returning a loop, got {type(loop_spec).__name__}"
        )
    return loop_spec


def check_picklable(spec, executor, what: str = "loop_spec") -> None:
    """Check that a process pool can send the loop factory (or inputs) to its workers.

    Parameters
    ----------
    spec : str, control.NonlinearIOSystem or callable
        A design name, a loop, a loop factory, or external inputs.
    executor : concurrent.futures.Executor or None
        Where the work runs; only a ``ProcessPoolExecutor`` is checked.
    what : str, default 'loop_spec'
        The argument's name, for the message (``'loop_spec'``, ``'loop_or_design'``:
        a loop factory; anything else: a callable).

    Raises
    ------
    TypeError
        For a loop object, or a callable that cannot be pickled, with a process pool.
    """
    if not isinstance(executor, ProcessPoolExecutor) or isinstance(spec, str):
        return  # in-process, threads, or an executor (dask) that pickles closures itself
    if isinstance(spec, ct.InputOutputSystem):
        raise TypeError(
            f"{what}: a loop object cannot be sent to a process pool (python-control "
            "interconnections and rovctl's blocks hold closures, which pickle cannot send); "
            "pass a module-level function that builds the loop, or use executor='serial', a "
            "ThreadPoolExecutor or a dask.distributed executor"
        )
    try:
        pickle.dumps(spec)
    except Exception as exc:
        kind = "loop factory" if what in ("loop_spec", "loop_or_design") else "callable"
        raise TypeError(
            f"{what}: the {kind} cannot be sent to a process pool ({type(exc).__name__}: "
            f"{str(exc).splitlines()[0]}); define it (and the functions of its systems) at "
            "module level, or use executor='serial', threads or a dask.distributed executor"
        ) from None


_LOOPS: dict = {}
"""Loops built from a spec in this (worker) process, by spec: a compiled program is kept
on its loop's plan, so a worker that built the loop again for every chunk would compile
it again for every chunk."""


def _kept_loop(loop_spec):
    """Return the loop of a spec, built once per process (a loop object is itself)."""
    if isinstance(loop_spec, ct.InputOutputSystem):
        return loop_spec
    try:
        return _LOOPS[loop_spec]
    except (KeyError, TypeError):
        loop = _build_loop(loop_spec)
    try:
        if len(_LOOPS) >= 8:
            _LOOPS.pop(next(iter(_LOOPS)))
        _LOOPS[loop_spec] = loop
    except TypeError:  # an unhashable spec: built every time
        pass
    return loop


def _run_chunk(loop_spec, x0, params, settings):
    """Run one chunk (executed in a worker); values were validated by :func:`sweep`.

    It changes no warning filter (a thread pool shares them): validation warnings were
    issued once by the sweep, and the chunk runs without validating. ``settings['guard']``
    (in-process only) times it: a pilot (:mod:`rovctl.engine.cost`).
    """
    compiled = settings["backend"] != "numpy"
    return run_batch(
        _kept_loop(loop_spec) if compiled else _build_loop(loop_spec),
        settings["t_final"],
        n_runs=None,
        x0=x0 or None,
        params=params or None,
        dt=settings["dt"],
        solver=settings["solver"],
        inputs=settings["inputs"],
        outputs=None,
        decimate=1,
        metrics_only=settings["metrics_only"],
        errors=settings["errors"],
        control=settings["control"],
        settling=settings["settling"],
        progress=False,
        validate=False,
        where="sweep",
        guard=settings.get("guard"),
        backend=settings["backend"],
    )


# --- the sweep ----------------------------------------------------------------------------


def _parse_vary(vary):
    """Return [(name, values)] grid entries and [(name, (low, high))] draws, in order."""
    if not isinstance(vary, Mapping):
        raise TypeError(f"vary must be a dict name -> values, got {type(vary).__name__}")
    if not vary:
        raise ValueError("vary is empty: name at least one state or parameter to vary")
    grid, rand = [], []
    for name, spec in vary.items():
        if not isinstance(name, str):
            raise TypeError(f"vary: keys must be state or parameter names (str), got {name!r}")
        if isinstance(spec, tuple):
            if len(spec) != 2:
                raise ValueError(
                    f"vary[{name!r}]: a tuple means a uniform draw (low, high), got {spec!r}"
                )
            rand.append((name, V.range_pair(f"vary[{name!r}]", spec)))
        else:
            if np.size(spec) == 0:
                raise ValueError(f"vary[{name!r}]: the grid is empty")
            grid.append((name, V.number_array(f"vary[{name!r}]", spec).reshape(-1)))
    return grid, rand


def _samples(n_samples, n_runs) -> int | None:
    name = V.given_name("n_samples", n_samples, "n_runs", n_runs)
    n_samples = V.renamed(
        "sweep",
        "n_samples",
        n_samples,
        "n_runs",
        n_runs,
        why=" (it counts random samples per grid point; SweepResult.n_runs is the total)",
    )
    if n_samples is None:
        return None
    return V.integer(name, n_samples, minimum=1)


def sweep(
    loop_spec: str | Callable | ct.NonlinearIOSystem,
    *,
    vary: Mapping,
    n_samples: int | None = None,
    seed: int | None = None,
    t_final: float = 20.0,
    dt: float = 1e-3,
    solver="ode4",
    inputs=0.0,
    chunk_size: int = 250,
    executor=None,
    progress: bool | None = None,
    metrics_only: bool = True,
    errors: Sequence[str] | str | None = AUTO,
    control: str | None = AUTO,
    settling: Mapping[str, float] | None = None,
    n_runs: int | None = None,
    out: str | os.PathLike | None = None,
    resume: bool = False,
    max_seconds: float | None = None,
    backend: str | None = None,
) -> SweepResult:
    r"""Run many closed-loop runs over a grid or random draws, in chunks on an executor.

    Parameters
    ----------
    loop_spec : str, callable or control.NonlinearIOSystem
        A design name (``'ntsmc1'``, ``'ntsmc2'``, ``'antsmc1'``, ``'antsmc2'``: the
        thesis case :func:`rovctl.blocks.cases.design_loop`, built inside each worker), a loop
        (any system :func:`rovctl.simulate_batch` accepts, a user's own included), or a
        zero-argument callable returning one. A process pool (the default `executor`
        when there is more than one chunk) sends it to its workers by pickling: a loop
        factory must then be a module-level function (a ``TypeError`` says so before
        any run), and a loop object is refused with a ``TypeError`` before any run
        (python-control's systems hold closures); run a loop object with
        ``executor='serial'``, threads or a dask.distributed executor, or pass a
        module-level function that builds it.
    vary : dict
        What varies, by name: an initial state label (``'plant_theta'``), a parameter
        (``'b'``) or a block's parameter (``'controller.k'``, see
        :func:`rovctl.simulate_batch`). A value is either a list/array of values (a grid;
        several grid entries form their Cartesian product, the first varying slowest) or
        a ``(low, high)`` tuple: a uniform draw on [low, high] for each of `n_samples`
        samples, crossed with the grid (every grid point sees the same samples).
    n_samples : int, optional
        Number of random samples per grid point, >= 1; required with ``(low, high)``
        entries and not allowed without them. Total runs = grid size x `n_samples`.
    seed : int, optional
        Seed of ``numpy.random.default_rng``, >= 0; required with ``(low, high)`` entries.
        All draws are made before chunking, in the order of `vary`.
    t_final : float, default 20
        Horizon, s.
    dt : float, default 1e-3
        Step, s.
    solver : str or FixedStepSolver subclass, default 'ode4'
        Fixed-step method ``'ode1'`` ... ``'ode5'``.
    inputs : float, array_like, callable or dict, default 0
        External inputs of the loop, as in :func:`rovctl.simulate_batch`.
    chunk_size : int, default 250
        Runs per task, >= 1.
    executor : None, 'process', 'serial', 'dask-local' or concurrent.futures.Executor
        Where chunks run. None / ``'process'``: a local
        :class:`~concurrent.futures.ProcessPoolExecutor` with ``os.cpu_count()`` workers
        (a sweep of one chunk runs in-process); ``'serial'``: in-process, one chunk after
        the other; ``'dask-local'``: a ``dask.distributed.LocalCluster`` started and
        stopped for this sweep (needs the ``dask`` extra); or any Executor, e.g. a
        ``dask.distributed`` client's ``client.get_executor()`` to use a cluster.
    progress : bool, optional
        Show a tqdm progress bar on stderr. Default: only when stderr is a terminal and
        the sweep lasts more than a second; False silences it.
    metrics_only : bool, default True
        Keep only per-run metrics; False also returns every run's time series (memory
        grows with runs x outputs x samples).
    errors : sequence of str, 'auto' or None, default 'auto'
        Error signals of the metrics, as in :func:`rovctl.simulate_batch` (``'auto'``:
        the loop's ``e1``, ``e2``).
    control : str, 'auto' or None, default 'auto'
        Control signal of the metrics (``'auto'``: the loop's ``u``).
    settling : dict of str to float, optional
        ``{signal: tol}`` settling times, as in :func:`rovctl.simulate_batch`.
    n_runs : int, optional
        Deprecated alias of `n_samples`.
    out : str or path-like, optional
        Journal file (:mod:`rovctl.core.journal`): each chunk's result is appended to it
        as the chunk finishes (flushed and fsync-ed), so a sweep whose process is killed
        loses at most the chunks in flight. An existing non-empty file is refused unless
        `resume` is True: it is never overwritten.
    resume : bool, default False
        Continue the journal `out`: its chunks are read back, not run again, and only
        the others run; the result is bit-identical to an uninterrupted sweep's. The
        journal must have been written for the same loop, rows, settings, `chunk_size`
        and package versions (else a ``ValueError`` names what differs); a torn last
        record (the process killed while writing it) is dropped and run again; a missing
        file starts a new journal. The executor may differ.
    max_seconds : float, optional
        Limit of the estimated wall time, s (> 0; ``math.inf``: none); default
        :data:`rovctl.engine.cost.MAX_ESTIMATED_SECONDS` (one hour). Unless the sweep is
        obviously short, a pilot (the first chunk's first steps, in this process)
        times a step; the estimate is that times the steps and the chunks each worker
        runs in turn (one core per worker assumed). A longer sweep is refused before
        any chunk runs; the progress bar shows the estimate.
    backend : {'numpy', 'jax', 'auto'}, optional
        The engine of every chunk, as in :func:`rovctl.simulate_batch`; default None:
        the configured default (``rovctl.config.defaults['backend']``, ``'auto'``
        unless set). Chosen once, before the first chunk (``'auto'`` warns once when
        the loop cannot be compiled). A compiled sweep runs its chunks in this process
        unless `executor` is given (the compiled engine spreads each chunk over the
        cores itself, and each worker process would compile the loop again).

    Returns
    -------
    SweepResult
        Inputs, metrics, finite flags (and series), with ``table()``, ``to_json()`` and
        ``to_csv()``.

    Raises
    ------
    ValueError
        For unknown names, bad values or shapes, an empty `vary`, ``n_samples < 1``,
        ``low > high``, a random entry without `n_samples` or `seed`, a negative seed;
        an existing `out` without `resume`, or a journal written for other settings
        (:class:`rovctl.core.journal.JournalError`); a sweep estimated to take longer
        than `max_seconds` (naming ``t_final``, ``dt``, ``n_runs``, the estimate and the
        limit).
    TypeError
        For values that are not numbers, an `executor` that is not an Executor (or one
        of the names), a `loop_spec` that is neither a name, a loop nor callable, or one
        a process pool cannot receive.
    rovctl.engine.pools.WorkerLostError
        When the process pool lost a worker more than
        :data:`~rovctl.engine.pools.MAX_POOL_RESTARTS` times.

    Examples
    --------
    >>> import rovctl
    >>> res = rovctl.sweep("ntsmc1", vary={"plant_theta": [4.0, 5.0], "b": [1.8, 2.2]},
    ...                    t_final=0.5, dt=1e-2, executor="serial")
    >>> res.n_runs, res.inputs["b"].tolist()
    (4, [1.8, 2.2, 1.8, 2.2])
    """
    spec = _check_spec(loop_spec)
    grid, rand = _parse_vary(vary)
    samples, seed = _check_draws(rand, _samples(n_samples, n_runs), seed)
    chunk_size = V.integer("chunk_size", chunk_size, minimum=1)
    limit = check_max_seconds(max_seconds)
    cols = _rows(vary, grid, rand, samples, seed)
    total = next(iter(cols.values())).size

    # Validate everything once, here: names, shapes, parameter values (warnings once).
    loop = _build_loop(spec)
    plan = loop_plan(loop)
    plan.require_order("sweep")
    x0, params = _split(plan, cols)
    st = check_settings(
        plan, t_final, dt, solver, None, 1, metrics_only, errors, control, settling, total
    )
    T = st.grid.array() if inputs_on_grid(inputs) else None
    engine = engine_for(backend, plan, ExternalInputs(plan.input_labels, inputs, T), "sweep")
    if executor is None and engine != "numpy":
        executor = "serial"
    settings = {
        "t_final": st.t_final,
        "dt": st.dt,
        "solver": solver,
        "inputs": inputs,
        "metrics_only": bool(metrics_only),
        "errors": st.errors,
        "control": st.control,
        "settling": dict(st.settling),
        "backend": engine,
    }
    bounds = [(a, min(a + chunk_size, total)) for a in range(0, total, chunk_size)]
    tasks = [
        (spec, {k: v[a:b] for k, v in x0.items()}, {k: v[a:b] for k, v in params.items()})
        for a, b in bounds
    ]
    fingerprint = {
        "loop": loop_identity(spec, plan),
        "seed": seed,
        "vary": {
            **{n: {"grid": identity(v)} for n, v in grid},
            **{n: {"uniform": list(lh)} for n, lh in rand},
        },
        "rows": array_digest(cols),
        "n_runs": total,
        "chunk_size": chunk_size,
        **{k: identity(v) for k, v in settings.items()},
        "versions": package_versions(),
    }
    with open_journal(out, resume=resume, kind="sweep", fingerprint=fingerprint) as journal:
        done = {r["chunk"]: r for r in journal.records}
        todo = [i for i in range(len(tasks)) if i not in done]
        bar = progress_bar(progress, total, "sweep", "run")
        runner = close = None
        try:
            if todo:
                left = sum(bounds[i][1] - bounds[i][0] for i in todo)
                _pilot(loop, tasks[todo[0]], settings, limit, executor, len(todo), left, st, bar)
            pool, close = make_executor(executor, len(todo))
            if not isinstance(pool, ProcessPoolExecutor) and not is_dask(pool):
                # in-process or threads: the loop built above, not a new one per chunk
                tasks = [(loop, *task[1:]) for task in tasks]
            runner = PoolRunner(pool)
            check_picklable(spec, pool)
            if callable(inputs):
                check_picklable(inputs, pool, "inputs")
            if bar is not None:
                bar.update(sum(bounds[i][1] - bounds[i][0] for i in done))

            def finished(j, res):
                i = todo[j]
                done[i] = _record(i, bounds[i], res)
                journal.append(done[i])
                if bar is not None:
                    bar.update(bounds[i][1] - bounds[i][0])

            runner.run(_run_chunk, [(*tasks[i], settings) for i in todo], finished)
        finally:
            if runner is not None:
                runner.close()
            if bar is not None:
                bar.close()
            if close is not None:
                close()
    meta = {
        "loop": _loop_name(spec),
        "t_final": st.t_final,
        "dt": st.dt,
        "solver": st.solver,
        "backend": "numpy" if engine == "numpy" else "jax",
        "seed": seed,
        "vary": {
            **{n: {"grid": v.tolist()} for n, v in grid},
            **{n: {"uniform": list(lh)} for n, lh in rand},
        },
        "pool_restarts": runner.restarts,
        "retried_chunks": runner.retried,
        "resumed_chunks": len(tasks) - len(todo),
    }
    result = _assemble(cols, [done[i] for i in range(len(tasks))], metrics_only, meta)
    warn_nonfinite(result.finite, result.nonfinite_time, "sweep", stacklevel=2)
    return result


def _pilot(loop, task, settings, limit, executor, n_chunks, n_runs, st, bar) -> None:
    """Time a chunk's first steps in this process; refuse a sweep estimated past `limit`.

    The estimate (:mod:`rovctl.engine.cost`) is the timed step times the steps and the
    chunks each worker runs in turn; nothing is timed for an obviously short sweep.
    """
    rounds = math.ceil(n_chunks / worker_count(executor, n_chunks))
    guard = job_guard(
        limit, "sweep", t_final=st.t_final, dt=st.dt, n_runs=n_runs, rounds=rounds, bar=bar
    )
    if guard is None:
        return
    try:
        _run_chunk(loop, *task[1:], {**settings, "guard": guard})
    except PilotDone:
        pass


def _check_draws(rand, samples, seed):
    """Check that random entries have a sample count and a seed, and grids have neither."""
    if seed is not None:
        seed = V.integer("seed", seed, minimum=0)
    if rand:
        if samples is None:
            raise ValueError(
                f"n_samples is required with random (low, high) entries {[r[0] for r in rand]}"
            )
        if seed is None:
            raise ValueError("seed is required with random (low, high) entries")
    elif samples is not None:
        raise ValueError(
            "n_samples applies to random (low, high) entries of vary; a grid alone sets "
            "the number of runs"
        )
    return samples, seed


def _rows(vary, grid, rand, samples, seed) -> dict[str, np.ndarray]:
    """Return the runs: the Cartesian product of the grid entries and the random samples."""
    per_point = samples if rand else 1
    shape = [v.size for _, v in grid] + [per_point]
    idx = np.indices(shape).reshape(len(shape), -1)
    cols: dict[str, np.ndarray] = {}
    for k, (name, vals) in enumerate(grid):
        cols[name] = vals[idx[k]]
    rng = np.random.default_rng(seed)
    for name, (low, high) in rand:  # drawn up front, in the order of vary
        cols[name] = rng.uniform(low, high, per_point)[idx[-1]]
    return {k: cols[k] for k in vary}


def _split(plan, cols):
    """Split the varied columns into initial states and parameters, checking them."""
    x0 = {k: v for k, v in cols.items() if k in plan.state_labels}
    params = {k: v for k, v in cols.items() if k not in plan.state_labels}
    try:
        plan.resolve_params(params or None, batch=True, where="vary")
    except V.UnknownNameError as exc:
        raise ValueError(
            f"vary: {exc.name!r} is neither a state {plan.state_labels} nor a parameter of "
            "the loop (name or 'block.parameter')"
        ) from None
    return x0, params


def _loop_name(spec) -> str:
    if isinstance(spec, str):
        return spec
    if isinstance(spec, ct.InputOutputSystem):
        return spec.name
    return getattr(spec, "__qualname__", repr(spec))


def _record(i: int, rows: tuple[int, int], res: BatchResult) -> dict:
    """Return one chunk's result as a journal record (exactly what :func:`_assemble` reads)."""
    return {
        "chunk": i,
        "rows": list(rows),
        "metrics": dict(res.metrics),
        "finite": res.finite,
        "nonfinite_time": res.nonfinite_time,
        "time": res.time,
        "outputs": res.outputs,
        "output_labels": list(res.output_labels),
    }


def loop_identity(spec, plan) -> dict:
    """Return what a journal's fingerprint records of a loop: its spec, signals, defaults.

    Parameters
    ----------
    spec : str, control.NonlinearIOSystem or callable
        A design name, a loop or a loop factory.
    plan : rovctl.engine.plan.LoopPlan
        The loop's plan.

    Returns
    -------
    dict
        ``spec`` (the name, ``'module.qualname'`` of a factory or ``'loop <name>'``),
        the loop's states, outputs, default initial state and every block's default
        parameters (callables by name). The code of a user's functions is not seen.
    """
    if isinstance(spec, ct.InputOutputSystem):
        spec = f"loop {spec.name}"
    return {
        "spec": identity(spec),
        "states": list(plan.state_labels),
        "outputs": list(plan.output_labels),
        "x0": identity(plan.x0_default),
        "params": {f"{p.name}.{k}": identity(v) for p in plan.parts for k, v in p.params.items()},
    }


def _assemble(cols, records, metrics_only, meta) -> SweepResult:
    """Return one result from the chunks' records, rows in order."""
    first = records[0]
    metrics = {k: np.concatenate([r["metrics"][k] for r in records]) for k in first["metrics"]}
    return SweepResult(
        inputs=cols,
        metrics=MetricTable(metrics),
        finite=np.concatenate([r["finite"] for r in records]),
        nonfinite_time=np.concatenate([r["nonfinite_time"] for r in records]),
        time=None if metrics_only else first["time"],
        outputs=None if metrics_only else np.concatenate([r["outputs"] for r in records], axis=0),
        output_labels=list(first["output_labels"]),
        meta=meta,
    )
