r"""The compiled engine: a loop's plan traced once into an XLA program (JAX, float64).

``simulate_batch(..., backend='jax')`` runs the batch engine's computation as one compiled
program:

* the loop's plan (:mod:`rovctl.engine.plan`), evaluated in its order by
  :func:`rovctl.engine.evaluation.evaluator` with the blocks' **own kernels**, written
  once against the namespace ``m`` and traced with
  :func:`rovctl.core.backend.jax_namespace`;
* the Runge-Kutta step of :mod:`rovctl.engine.solvers`
  (:func:`~rovctl.engine.solvers.rk_step_values`, any fixed-step tableau) inside one
  :func:`jax.lax.fori_loop` over the grid;
* the metrics accumulated inside that loop with the rules of :mod:`rovctl.core.measures`
  (metrics-only memory does not grow with the horizon); the kept series decimated; the
  result assembled by the NumPy engine's own :class:`~rovctl.engine.recorder.Recorder`.

**Inputs, not constants.** The initial states, every numeric parameter (a number, or one
value per run), the settling tolerances and the external inputs are arguments of the
compiled program: a second call with other gains, initial states or per-run values of the
same shapes runs the same program (:func:`trace_count` counts the traces). What is
compiled in is the structure: the loop, the grid (horizon and step), the solver, the kept
signals and metrics, which parameters vary per run, the batch size, and parameters that
are callables (an observer's :math:`\gamma(t)`). A sampled loop's sample time is an input
too: the loops :func:`rovctl.sampled_loop` builds from the same systems at other sample
times run its program (:mod:`rovctl.engine.compiled_sampled`).

**Float64, scoped.** The program is traced and run inside ``jax.enable_x64(True)``
(:func:`x64_scope`), a context manager: the user's own JAX configuration is left as it was.

**Non-finite runs.** A run whose state, state derivative, integrand or kept signal becomes
non-finite is flagged at that sample with its time, as the NumPy engine decides it; it
keeps its column of the arrays (every operation is elementwise over the runs) but is
masked out of the metrics (NaN) and its kept series are NaN from that sample on.

**Sampled loops.** A discrete-time loop (:func:`rovctl.sampled_loop`) runs as the NumPy
engine iterates it: at each sample the signals in the plan's order and every subsystem's
next state; a :func:`rovctl.discretize`'d system is its continuous plan traced with the
same kernels, advanced by the Runge-Kutta substeps of
:meth:`rovctl.engine.sampled.Sampling.advance` (a loop of the program). The discrete
hardware blocks (delay, rate limiter, quantiser, saturation, actuator lag, the
differenced rate) are rovctl blocks; the seeded noise of
:func:`rovctl.blocks.sensor_noise` is tabulated on the host by its own generator and read
from that table (:mod:`rovctl.engine.compiled_sampled`), so the sequence is the NumPy
engine's. The plan's check that a probed subsystem's earlier outputs did not change is
made at every sample and raised after the run (:class:`rovctl.core.FeedthroughError`).

**Callable inputs, rates, values at settling.** A callable input ``f(t)`` is evaluated on
the host before the run at every time the NumPy engine evaluates it (grid points and
stage times) and read from those tables. The rates (``run_batch(..., rates=...)``) are
the forward difference of :mod:`rovctl.engine.replay`, computed with the kept signals
after the loop; the values at a settling sample (``at_settle=``) are captured in the loop
by the recorder's rule.

**Blocks of time alone.** A subsystem with no inputs and no states that does not
compile (a :func:`rovctl.blocks.vehicles.vehicle_reference` of a Python trajectory, a
user's ``control.nlsys`` of t) is tabulated on the host like a callable input, at the
same times, and read from its table, an input of the program
(:mod:`rovctl.engine.compiled_tables`); a parameter of it that varies per run is
refused (:class:`CompileError` naming the block and the parameter).

**What compiles.** A loop whose subsystems are all rovctl
:class:`~rovctl.blocks.block.Block` objects (a user's own ``Block`` with kernels too),
systems of time alone, or discretized systems of such, with external inputs that are
numbers, arrays on the grid or callables of t. A plain ``control.nlsys`` with inputs or
states (its functions call NumPy), alone or inside a discretized system, or a kernel of
a block with inputs or states that branches on values or calls ``float()`` cannot:
``backend='jax'`` raises :class:`CompileError` naming the block and why,
``backend='auto'`` runs the NumPy engine with one
:class:`rovctl.core.BackendFallbackWarning`.
"""

from __future__ import annotations

import contextlib
import dataclasses
import warnings
from collections import OrderedDict
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from time import perf_counter

import numpy as np

from ..core import validation as V
from ..core.backend import JAX_EXTRA, jax_available, load_jax
from ..core.config import BACKENDS, check_backend, resolve_backend
from ..core.validation import BackendFallbackWarning
from .compiled_program import LOCK, CompileError, Program, build_program, traces
from .compiled_sampled import (
    callable_tables,
    clock_inputs,
    flatten,
    not_a_block,
    pad_samples,
    param_layout,
    param_values,
    sample_capacity,
    sampled_obstacle,
    sequence_tables,
    sequences_of,
)
from .compiled_tables import (
    check_table_memory,
    loop_tables,
    refuse_per_run,
    tabulated,
    time_only,
)
from .cost import COMPILE_SECONDS_MAX, COMPILED_PILOT_RUN_STEPS, PilotDone, obviously_short
from .evaluation import feedthrough_error
from .grid import FixedGrid
from .inputs import ExternalInputs
from .parallel import cores
from .plan import LoopPlan
from .recorder import Recorder

__all__ = [
    "BACKENDS",
    "CompileError",
    "check_backend",
    "check_cost",
    "compile_obstacle",
    "engine_for",
    "run_compiled",
    "run_if_compiled",
    "trace_count",
    "x64_scope",
]


def trace_count() -> int:
    """Return how many times a compiled program has been traced (and compiled) so far.

    A call with new values of the program's inputs (parameters, initial states, settling
    tolerances, external inputs) of the same shapes reuses the program: the count does
    not move.

    Returns
    -------
    int
        Traces since the module was imported.
    """
    return traces()


def x64_scope() -> contextlib.AbstractContextManager:
    """Return a context manager in which JAX computes in float64 (scoped, not global).

    Returns
    -------
    contextlib.AbstractContextManager
        ``jax.enable_x64(True)``; the global setting is restored on exit.

    Raises
    ------
    ImportError
        When JAX is not installed (the message names the extra).
    """
    jax, _ = load_jax()
    return jax.enable_x64(True)


def compile_obstacle(
    plan: LoopPlan, ext: ExternalInputs, rates: Sequence[str] = (), at_settle=None
) -> str | None:
    """Return why a loop cannot run compiled (before tracing), or None.

    Parameters
    ----------
    plan : rovctl.engine.plan.LoopPlan
        The loop's plan.
    ext : rovctl.engine.inputs.ExternalInputs
        Its external inputs (numbers, arrays on the grid and callables of t all compile).
    rates : sequence of str, optional
        Rates asked for (they compile).
    at_settle : dict, optional
        Values at settling samples asked for (they compile).

    Returns
    -------
    str or None
        The reason, naming the system, or None.
    """
    if plan.dt:
        return sampled_obstacle(plan)
    for part in plan.parts:
        if not part.block and not time_only(part.system):
            return not_a_block(part.name, part.system)
    return None


def _choose(backend: str | None, plan, ext, rates, where: str, at_settle=None) -> bool:
    """Return whether to run compiled; raise or warn (once) when the loop cannot be.

    Parameters
    ----------
    backend : str or None
        One of :data:`BACKENDS` (checked); None: the configured default
        (:func:`rovctl.core.config.default_backend`).
    plan : rovctl.engine.plan.LoopPlan
        The loop's plan.
    ext : rovctl.engine.inputs.ExternalInputs
        Its external inputs.
    rates : sequence of str
        Rates asked for.
    where : str
        Caller name for messages.
    at_settle : dict, optional
        Values at settling samples asked for.

    Returns
    -------
    bool
        True to run on the compiled engine.

    Raises
    ------
    ImportError
        For ``'jax'`` without JAX installed (naming the extra).
    CompileError
        For ``'jax'`` and a loop that cannot be compiled.

    Warns
    -----
    BackendFallbackWarning
        For ``'auto'`` and a loop that cannot be compiled (each call); without JAX, once
        per process (:func:`_fallback_no_jax`).
    """
    backend = resolve_backend(backend)
    if backend == "numpy":
        return False
    if not jax_available():
        if backend == "jax":
            load_jax()  # raises, naming the extra
        return _fallback_no_jax(where)
    why = compile_obstacle(plan, ext, rates, at_settle)
    if why is None:
        return True
    if backend == "jax":
        raise CompileError(f"{where}: backend='jax': {why}")
    return fallback(where, why)


def engine_for(backend: str | None, plan, ext, where: str, rates=(), at_settle=None) -> str:
    """Return the backend a job's batches are to run with, the choice made once, here.

    A job of many batches (a sweep) decides before its first batch: ``'numpy'`` when the
    NumPy engine is to run them (``'auto'`` warns once, here, saying why), else the
    backend itself (a kernel that fails to trace is found by the first batch).

    Parameters
    ----------
    backend : str or None
        One of :data:`BACKENDS`, or None for the configured default.
    plan, ext, where, rates, at_settle
        The loop's plan, its external inputs, the caller's name for messages, the
        rates and the values at a settling sample asked for.

    Returns
    -------
    str
        ``'numpy'``, ``'jax'`` or ``'auto'``.
    """
    backend = resolve_backend(backend)
    return backend if _choose(backend, plan, ext, rates, where, at_settle) else "numpy"


def fallback(where: str, why: str) -> bool:
    """Warn that ``backend='auto'`` runs the NumPy engine, and why; return False."""
    warnings.warn(
        f"{where}: backend='auto' runs the NumPy engine: {why}",
        BackendFallbackWarning,
        stacklevel=V.user_stacklevel(),
    )
    return False


_NO_JAX_SAID = [False]  # whether the missing extra has been named in this process


def _fallback_no_jax(where: str) -> bool:
    """Fall back for want of JAX: one warning per process naming the extra; return False.

    ``'auto'`` is the default of every batch job, so a user without the optional extra
    would otherwise be told at every call; the NumPy engine is complete without it.
    """
    with LOCK:
        said, _NO_JAX_SAID[0] = _NO_JAX_SAID[0], True
    if said:
        return False
    return fallback(where, f"JAX is not installed ({JAX_EXTRA}; said once per process)")


# --- the program ---------------------------------------------------------------------------


def _input_layout(ext) -> tuple:
    return tuple(src[0] for src in ext.sources)


def run_if_compiled(
    backend: str | None,
    plan: LoopPlan,
    blk_params: list[dict],
    per_run: Sequence[tuple],
    X0: np.ndarray,
    st,
    ext: ExternalInputs,
    rates: Sequence[str],
    where: str,
    at_settle=None,
    guard=None,
    states: bool = False,
) -> tuple | None:
    """Run a batch compiled when `backend` asks for it and the loop allows; else None.

    Parameters
    ----------
    backend : str or None
        One of :data:`BACKENDS`; None for the configured default.
    plan, blk_params, per_run, X0, st, ext
        As :func:`run_compiled` takes them.
    rates : sequence of str
        Rates asked for (the compiled engine keeps none).
    where : str
        Caller name for messages.
    at_settle : dict, optional
        Values at settling samples asked for (the compiled engine keeps none).
    guard : rovctl.engine.cost.CostGuard, optional
        The job's cost guard: the compiled job's cost is estimated (:func:`check_cost`)
        and refused past its limit before it runs.
    states : bool, default False
        Also return the kept samples of the state (:func:`run_compiled`).

    Returns
    -------
    tuple or None
        :func:`run_compiled`'s result; None when the NumPy engine is to run the batch
        (``'numpy'``, or ``'auto'`` and a loop that cannot be compiled, with one
        :class:`~rovctl.core.BackendFallbackWarning`).

    Raises
    ------
    ImportError, CompileError
        For ``'jax'`` without JAX, or with a loop that cannot be compiled.
    ValueError
        When `guard` refuses the job's estimated cost.
    rovctl.engine.cost.PilotDone
        When `guard` is a pilot's and the job passed.
    """
    backend = resolve_backend(backend)
    if not _choose(backend, plan, ext, rates, where, at_settle):
        return None
    try:
        if guard is not None:
            check_cost(guard, plan, blk_params, per_run, X0, st, ext)
        return run_compiled(
            plan, blk_params, per_run, X0, st, ext, rates, at_settle, states=states
        )
    except CompileError as exc:
        if backend == "jax":
            raise CompileError(f"{where}: backend='jax': {exc}") from None
        fallback(where, str(exc))
        return None


def check_cost(guard, plan, blk_params, per_run, X0, st, ext) -> None:
    r"""Estimate a compiled job's wall time on a short compiled pilot; refuse it past the limit.

    The estimate is :math:`T \approx T_c + \tau (n_\text{points} - 1) r`: the compile
    time :math:`T_c` and the step time :math:`\tau` of a pilot -- the same program (the
    same loop, solver, parameters, batch size and chunking over the cores) on a grid of
    about :data:`~rovctl.engine.cost.COMPILED_PILOT_RUN_STEPS` run-steps (50 to
    2000 steps, never more than the job's), metrics only, run twice: the first call traces and
    compiles (its time less the second's is :math:`T_c`; the job's own program, the same
    structure on a longer grid, compiles in about the same time), the second is timed
    alone -- and :math:`r` the batches one worker runs in turn (``guard.rounds``). The
    pilot is skipped when the job is short even at the pessimistic costs of
    :func:`rovctl.engine.cost.obviously_short` plus
    :data:`~rovctl.engine.cost.COMPILE_SECONDS_MAX` (the
    compiled engine's step costs a fraction of the NumPy engine's). The message is the
    NumPy path's (:func:`rovctl.engine.cost.check_estimate`).

    Parameters
    ----------
    guard : rovctl.engine.cost.CostGuard
        The job's guard (its limit, runs, rounds, horizon).
    plan, blk_params, per_run, X0, st, ext
        As :func:`run_compiled` takes them.

    Raises
    ------
    ValueError
        When the estimate exceeds the limit.
    rovctl.engine.cost.PilotDone
        For a pilot's guard, once estimated within the limit.
    """
    n = X0.shape[1]
    npts = st.grid.n_points
    guard.watch(npts, n, st.t_final, st.dt, None)
    runs = guard.n_runs if guard.n_runs is not None else n
    pts = guard.n_points
    if obviously_short(guard.limit - COMPILE_SECONDS_MAX, pts, runs, guard.rounds):
        if guard.pilot:
            raise PilotDone
        return
    steps = min(npts - 1, max(50, min(2000, COMPILED_PILOT_RUN_STEPS // n)))
    tf = st.grid.t0 + steps * st.dt
    pilot = dataclasses.replace(
        st, t_final=tf, keep=None, decimate=1, grid=FixedGrid(st.grid.t0, tf, st.dt)
    )
    t0 = perf_counter()
    run_compiled(plan, blk_params, per_run, X0, pilot, ext)
    t1 = perf_counter()
    run_compiled(plan, blk_params, per_run, X0, pilot, ext)
    t2 = perf_counter()
    compile_s = max(0.0, (t1 - t0) - (t2 - t1))
    guard.conclude(
        (t2 - t1) / steps,
        steps,
        extra=compile_s,
        basis=f"compiled in {compile_s:.3g} s, then",
    )


SHARED_PROGRAMS = 64
"""How many programs shared by the loops of a sampled structure are kept (least recent out).

Each holds its compiled code and, through its closures, the first loop's plan and blocks
(the user's systems among them) until it leaves the table or the process ends."""

_SHARED: OrderedDict = OrderedDict()  # key -> Program or CompileError, across loops


def _program(plan, key, build, shared=None):
    """Return the plan's program for ``key`` (built once; a failure to trace is kept too).

    With a `shared` key (a sampled loop's structure and layout, the sample time left out)
    the program is also looked up among, and kept with, those of every loop.
    """
    with LOCK:
        prog = plan.programs.get(key)
        if prog is None and shared is not None:
            prog = _SHARED.get(shared)
        if prog is None:
            prog = build()
        plan.programs[key] = prog
        if shared is not None:
            _SHARED[shared] = prog
            _SHARED.move_to_end(shared)
            while len(_SHARED) > SHARED_PROGRAMS:
                _SHARED.popitem(last=False)
    if isinstance(prog, CompileError):
        raise prog
    return prog


def run_compiled(
    plan: LoopPlan,
    blk_params: list[dict],
    per_run: Sequence[tuple],
    X0: np.ndarray,
    st,
    ext: ExternalInputs,
    rates: Sequence[str] = (),
    at_settle=None,
    *,
    states: bool = False,
) -> tuple:
    """Run a batch on the compiled engine; return what the NumPy engine returns.

    Parameters
    ----------
    plan : rovctl.engine.plan.LoopPlan
        The loop's plan (:func:`compile_obstacle` found nothing against it).
    blk_params : list of dict
        The parameters of each subsystem (:meth:`~rovctl.engine.plan.LoopPlan.resolve_params`),
        numbers or arrays of shape (n_runs,).
    per_run : sequence of (int, str)
        The per-run arrays of `blk_params` (:meth:`~rovctl.engine.plan.LoopPlan.resolve_params`).
    X0 : numpy.ndarray, shape (nstates, n_runs)
        Initial states.
    st : rovctl.engine.batch.Settings
        The checked settings.
    ext : rovctl.engine.inputs.ExternalInputs
        The external inputs (numbers, arrays on the grid, callables of t).
    rates : sequence of str, optional
        Signals whose rate (:mod:`rovctl.engine.replay`) to keep after the kept outputs
        (a continuous-time loop with kept series).
    at_settle : dict of str to list of str, optional
        The checked ``{settling signal: signals}`` whose values at the settling sample
        to keep.
    states : bool, default False
        Also return the state at the kept samples (with kept series, continuous-time
        loops only).

    Returns
    -------
    tuple
        ``(time, outputs, metrics, finite, nonfinite_time)`` as
        :class:`rovctl.engine.batch.BatchResult` holds them; with `states`, followed by
        the states, shape ``(n_runs, nstates, n_time)`` (NaN from a run's first
        non-finite sample on, as its outputs).

    Raises
    ------
    CompileError
        When a block's kernels do not trace (naming the block).
    rovctl.core.FeedthroughError
        When an output of a subsystem changed with inputs it does not read (the NumPy
        engine's check, made at every sample and reported after the run).
    """
    if states and st.keep is None:
        raise ValueError("states are kept with the time series (not with metrics_only=True)")
    if states and plan.dt:  # refused before anything is compiled or run
        raise CompileError(
            f"{plan.system.name!r} is a discrete-time (sampled) loop: the compiled engine "
            "keeps its signals, not its states"
        )
    jax, _ = load_jax()
    n = X0.shape[1]
    grid = st.grid
    rec = Recorder.of(plan, st, n, rates=rates, at_settle=at_settle, series=False)
    flat = flatten(plan, blk_params, per_run)
    tabbed = tabulated(jax, plan, flat)
    refuse_per_run(tabbed, flat.per_run, CompileError)
    try:
        check_table_memory(plan, flat, tabbed, grid, st.tableau)
    except ValueError as exc:  # the NumPy engine needs no table: 'auto' falls back
        raise CompileError(str(exc)) from None
    Gt, St, H = loop_tables(plan, flat, tabbed, grid, st.tableau)
    # the tables carry the tabulated blocks' parameters: not in the program's layout
    flat = flat._replace(params=[{} if i in tabbed else p for i, p in enumerate(flat.params)])
    tabs = tuple(tabbed)
    layout = param_layout(flat.params, flat.per_run)
    inputs = _input_layout(ext)
    seqs = sequences_of(plan, flat)
    structure = (
        st.tableau,
        None if st.keep is None else tuple(st.keep),
        st.decimate,
        st.errors,
        st.control,
        tuple(st.settling),
        layout,
        inputs,
        tuple(rates),
        tuple((s, tuple(v)) for s, v in (at_settle or {}).items()),
        tabs,
    )
    key = (tuple(plan.order), (grid.t0, grid.t_bound, grid.dt, grid.n_points), *structure)
    key += (tuple(map(id, seqs)),)
    capacity, shared = grid.n_points, None
    if plan.dt:  # a sampled loop: its sample time is an input (compiled_sampled)
        row_bytes = 0 if st.keep is None else 8 * n * len(st.keep)
        capacity, share = sample_capacity(plan, grid, row_bytes)
        if share and not tabs:  # tabulated blocks' tables are the loop's own grid's
            span = (grid.t0, grid.t_bound, capacity)
            shared = (plan.system.sampled_structure.key, span, len(seqs), *structure)
        elif tabs:
            capacity = grid.n_points
    key += (capacity,)  # the buffers' size: a program of another size is another program
    build = lambda: build_program(  # noqa: E731
        jax, plan, rec, st, layout, inputs, flat, seqs, capacity, tabs
    )
    program = _program(plan, key, build, shared)
    P = param_values(flat.params, layout, n)
    tol = np.array([tol for _, _, tol in rec.settle], dtype=float)
    consts = np.array([src[1] if src[0] == "const" else 0.0 for src in ext.sources], float)
    on_grid = [src[1] for src in ext.sources if src[0] == "grid"]
    U = np.array(on_grid, dtype=float).reshape(len(on_grid), grid.n_points)
    T = grid.array() if on_grid else np.zeros(0)
    G, S = callable_tables(ext, grid, st.tableau, continuous=not plan.dt)
    G, S = _rows_after(G, Gt), _rows_after(S, St)
    tables = sequence_tables(seqs, grid.t_bound)
    clock = {}
    if plan.dt:  # one shape for every sample time of a shared program
        G, U = pad_samples(G, capacity), pad_samples(U, capacity)  # T: the loop's own
        tables = tuple(pad_samples(tab, capacity) for tab in tables)
        clock = clock_inputs(plan, grid, flat)
    rest = (tol, consts, U, T, G, S, tables, clock, H)
    try:
        out = _execute(jax, program, np.asarray(X0, dtype=float), P, rest)
    except CompileError as exc:
        with LOCK:
            plan.programs[key] = exc  # the same loop fails the same way: no second trace
            if shared is not None:
                _SHARED[shared] = exc
        raise
    if "stale" in out and (out["stale"] < grid.n_points).any():
        j, _ = np.unravel_index(np.argmin(out["stale"]), out["stale"].shape)
        i, k = [(ev.part, k) for ev in plan.order for k in ev.check][j]
        raise feedthrough_error(plan.parts[i], k, grid.time(int(out["stale"].min())))
    if "series" in out:  # the loop's own samples of a program's buffer
        out["series"] = out["series"][: (grid.n_points - 1) // st.decimate + 1]
    rec.restore(
        live=out["live"],
        nonfinite_time=out["ntime"],
        acc=out["acc"],
        final=out["final"],
        last_out=out["last_out"],
        chattering=out.get("chattering"),
        series=out.get("series"),
        cap_val=out["cap"],
    )
    time = grid.array()[:: st.decimate] if st.keep is not None else None
    outputs, metrics = rec.result(time)
    done = (time, outputs, metrics, rec.finite, rec.nonfinite_time)
    if not states:
        return done
    X = np.transpose(out["states"], (2, 1, 0))  # (n_time, nstates, n) -> (n, nstates, n_time)
    bad = time[None, :] >= np.where(rec.finite, np.inf, rec.nonfinite_time)[:, None]
    return (*done, np.where(bad[:, None, :], np.nan, X))


def _rows_after(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Return the rows of `b` after those of `a` (either may have none, of any shape)."""
    if not len(b):
        return a
    return b if not len(a) else np.concatenate([a, b])


MIN_RUNS_PER_CHUNK = 8
"""A batch is split over the cores (or accelerators) in chunks of at least this many runs."""


def _devices(jax) -> list:
    """Return where the chunks of a batch run: one per CPU core, or each accelerator.

    On the CPU, concurrent calls of a compiled program run on XLA's threads in parallel
    (each call releases the GIL), so every core this process may use takes a chunk; the
    chunks go round the CPU devices (one, unless ``XLA_FLAGS`` asks for more).
    """
    devices = list(jax.local_devices())
    if devices[0].platform != "cpu":
        return devices
    return [devices[i % len(devices)] for i in range(cores())]


def _execute(jax, program: Program, X0, P, rest) -> dict:
    """Run the program; a batch of many runs in equal chunks, one per core or device.

    Each chunk is one call of the same compiled program on its share of the runs, from
    its own thread, the last chunk padded with copies of the last run so that every
    chunk has one shape. Every quantity is per run, so the chunks' results join along
    the run axis (the last).
    """
    devices = _devices(jax)
    n = X0.shape[1]
    parts = max(1, min(len(devices), n // MIN_RUNS_PER_CHUNK))

    def one(job):
        cols, device = job
        with x64_scope():
            args = (X0, P, *rest) if cols is None else (X0[:, cols], (P[0], P[1][:, cols]), *rest)
            if device is not None:
                args = jax.device_put(args, device)
            return jax.tree_util.tree_map(np.asarray, program(*args))

    if parts == 1:
        return one((None, None))
    size = -(-n // parts)
    chunks = np.minimum(np.arange(parts * size), n - 1).reshape(parts, size)
    jobs = list(zip(chunks, devices, strict=False))
    with LOCK:
        first = size not in program.sizes
        program.sizes.add(size)
    # the first call of a chunk size traces and compiles it, once: alone, then the others
    outs = [one(jobs.pop(0))] if first else []
    with ThreadPoolExecutor(len(jobs)) as pool:
        outs += list(pool.map(one, jobs))
    return jax.tree_util.tree_map(lambda *leaves: np.concatenate(leaves, axis=-1)[..., :n], *outs)
