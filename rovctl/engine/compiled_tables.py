r"""Blocks of time alone, tabulated on the host for the compiled engine.

A subsystem with no inputs and no states computes its outputs from ``t`` only: a
:func:`rovctl.blocks.vehicles.vehicle_reference` flying a Python trajectory, a
:func:`rovctl.blocks.reference` of a user's ``np.sin``, a user's ``control.nlsys`` whose
output function calls NumPy. Its outputs do not depend on the loop, so the compiled
engine does with it what it does with a callable input ``f(t)``: it evaluates it on the
host, with the NumPy engine's own kernel (``rovctl.engine.evaluation.scalar_kernels``),
at every time the NumPy engine evaluates it, and the program reads the table
(:func:`time_tables`), an input of the program like the parameters. Inside the program
the block is a pass-through of extra external inputs (:func:`wired`).

**Which blocks.** Those with no inputs, no states and no host-side sequences
(:func:`time_only`) that do not compile: a system that is not a rovctl
:class:`~rovctl.blocks.block.Block`, or a ``Block`` whose output kernel does not trace
(:func:`traceable`, one trace of the kernel alone, remembered per block). A ``Block`` of
time alone written against ``m`` (:func:`rovctl.thesis_reference`) is traced as before.
A block with inputs or states that calls NumPy still does not compile (the
:class:`~rovctl.engine.compiled_program.CompileError` naming it, or ``'auto'``'s one
warning and the NumPy engine).

**When.** A continuous-time loop: at every grid point and at every Runge-Kutta stage of
every step (:func:`rovctl.engine.solvers.stage_time`), the times of
:func:`rovctl.engine.compiled_sampled.callable_tables`. A sampled loop
(:func:`rovctl.sampled_loop`): at every sample; inside a :func:`rovctl.discretize`'d
system at every substep's stages ``t_k + i h`` ... of
:meth:`rovctl.engine.sampled.Sampling.advance` (the output at the sample is the first
substep's first stage).

**Memory.** One table per batch, not per run: ``n_points x n_stages x n_outputs``
floats for a continuous loop (a 20 s run at 1 ms by RK4 of the thesis's 3-output
reference: 20001 x 4 x 3 x 8 B = 1.9 MB); ``n_points x substeps x n_stages x n_outputs``
inside a discretized system (the BlueROV2 study's 18-output reference, 60 s at 50 Hz, two
RK4 substeps: 3001 x 2 x 4 x 18 x 8 B = 3.5 MB). Tables that would not fit are refused
before they are made (:func:`check_table_memory`), a
:class:`~rovctl.engine.compiled_program.CompileError` naming the blocks, the horizon and
the step (``'auto'``: the NumPy engine, which needs no table).

**Parameters.** The block's parameters are those of the batch, fixed when the table is
made: another value of a number, or another function of t given as a parameter, makes
another table, not another program -- the table is an input, and the block's own
parameters are not part of the program's layout. (A new loop object, with a new
reference block, is a new plan and compiles a program of its own.) A parameter that
varies per run would need a table per run (the memory above times ``n_runs``: 1000 runs
of the thesis loop, 1.9 GB), so it is refused (:func:`refuse_per_run`) with a
:class:`~rovctl.engine.compiled_program.CompileError` naming the block and the
parameter; ``backend='auto'`` then runs the NumPy engine with one warning.
"""

from __future__ import annotations

import copy
import dataclasses
import threading
import weakref

import numpy as np

from ..core import validation as V
from ..core.backend import SCALAR, jax_namespace
from .evaluation import EXT, Source, scalar_kernels
from .settings import check_memory
from .solvers import stage_time

__all__ = [
    "PASSTHROUGH",
    "check_table_memory",
    "loop_tables",
    "refuse_per_run",
    "sample_reader",
    "stage_times",
    "substep_times",
    "tabulated",
    "time_only",
    "time_tables",
    "traceable",
    "wired",
]


def time_only(system) -> bool:
    """Return whether a subsystem's outputs depend on time alone (no inputs, no states).

    Parameters
    ----------
    system : control.NonlinearIOSystem
        A subsystem of a loop.

    Returns
    -------
    bool
        True for no inputs, no states, at least one output and no host-side sequences
        (those compile through :func:`rovctl.engine.compiled_sampled.sequence_tables`).
    """
    return (
        system.ninputs == 0
        and system.nstates == 0
        and system.noutputs > 0
        and not getattr(system, "sequences", ())
    )


_TRACEABLE: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
_TRACEABLE_LOCK = threading.Lock()  # batches may run from several threads


def _traced(v):
    """Return a parameter as the probe traces it (float, float array) or None."""
    if V.is_number(v):
        return float(v)
    if isinstance(v, np.ndarray) and v.ndim and v.dtype.kind in "iuf":
        return np.asarray(v, dtype=float)
    return None


def traceable(jax, block, params: dict) -> bool:
    """Return whether a time-only block's output kernel traces (remembered).

    Remembered per block, per value of its parameters that are neither numbers nor
    numeric arrays (a function of t given as a parameter may trace where another does
    not) and per shape of its numeric arrays. The kernel is traced alone, with ``t``, its
    numbers and its numeric arrays traced as the program traces them
    (:func:`jax.eval_shape`, float64), the rest as given: ``float()``, ``math`` or NumPy
    functions of ``t``, or a Python ``if`` on a value, do not trace.

    Parameters
    ----------
    jax : module
        JAX.
    block : rovctl.blocks.block.Block
        A block of time alone (:func:`time_only`).
    params : dict
        Its parameters (numbers, per-run arrays, callables).

    Returns
    -------
    bool
        True when it traces.
    """
    # numbers and numeric arrays (a per-run row) are traced, as the program traces them;
    # the answer may depend on the other values (a function of t given as a parameter):
    # remembered per block and those values (held, so their ids stay theirs), and the
    # traced arrays' shapes (not their ids: a sweep's fresh arrays would each add one)
    traced = {k: tv for k, v in params.items() if (tv := _traced(v)) is not None}
    others = tuple(sorted((k, v) for k, v in params.items() if k not in traced))
    sig = tuple((k, id(v)) for k, v in others) + tuple(
        (k, np.shape(v)) for k, v in sorted(traced.items())
    )
    try:
        with _TRACEABLE_LOCK:
            return _TRACEABLE[block][sig][0]
    except (KeyError, TypeError):
        pass
    ns = jax_namespace()

    def probe(t, values):
        p = dict(params)
        p.update(values)
        return block.kernel_output(t, [], [], p, ns)

    try:
        with jax.enable_x64(True):
            jax.eval_shape(probe, 0.0, traced)
        ok = True
    except Exception:  # any failure to trace: the host evaluates it
        ok = False
    try:
        with _TRACEABLE_LOCK:
            _TRACEABLE.setdefault(block, {})[sig] = (ok, others)
    except TypeError:  # not weak-referenceable: probed again next time
        pass
    return ok


def tabulated(jax, plan, flat) -> dict:
    """Return the subsystems the host tabulates, by their index in ``flat.params``.

    Parameters
    ----------
    jax : module
        JAX.
    plan : rovctl.engine.plan.LoopPlan
        The loop's plan.
    flat : rovctl.engine.compiled_sampled.Flat
        Its parameters, discretized systems' inner blocks appended.

    Returns
    -------
    dict of int to rovctl.engine.plan.Part
        In the order of ``flat.params``: the loop's own parts, then each discretized
        system's inner parts.
    """
    found = {}
    parts = [(p.index, p) for p in plan.parts]
    for start, iplan in flat.inner.values():
        parts += [(start + j, q) for j, q in enumerate(iplan.parts)]
    for i, part in parts:
        sub = part.system
        if not time_only(sub) or i in flat.inner:
            continue
        if not part.block or not traceable(jax, sub, flat.params[i]):
            found[i] = part
    return dict(sorted(found.items()))


def refuse_per_run(found: dict, per_run, error) -> None:
    """Raise ``error`` (a message naming the block and parameter) for a per-run parameter.

    Parameters
    ----------
    found : dict of int to rovctl.engine.plan.Part
        :func:`tabulated`'s subsystems.
    per_run : sequence of (int, str)
        The per-run arrays of the parameters, by index in ``flat.params``.
    error : type
        The exception class (the compiled engine's ``CompileError``).

    Raises
    ------
    Exception
        Of class `error`, when a tabulated subsystem has a per-run parameter.
    """
    for i, k in per_run:
        if i in found:
            raise error(
                f"system {found[i].name!r} has no inputs and no states and does not "
                f"compile, so the compiled engine tabulates it on the host once per batch; "
                f"its parameter {k!r} varies per run, which would need a table per run: "
                "give it one value for the batch, or run backend='numpy'"
            )


def stage_times(grid, tableau, continuous: bool) -> tuple:
    """Return the times the NumPy engine evaluates a loop's functions of t at, s.

    Parameters
    ----------
    grid : rovctl.engine.grid.FixedGrid
        The time grid.
    tableau : rovctl.engine.solvers.Tableau
        The solver's tableau.
    continuous : bool
        Also the stage times of every step (a continuous-time loop).

    Returns
    -------
    tuple of numpy.ndarray
        ``(tg, ts)``: grid point ``k`` at ``tg[k]``, shape ``(n_points,)``; stage
        ``j + 1`` of the step from point ``k - 1`` to ``k`` at ``ts[k - 1, j]``
        (:func:`rovctl.engine.solvers.stage_time`), shape ``(n_points, n_stages - 1)``
        (the last row unused), or ``(0, n_stages - 1)`` when not `continuous`.
    """
    npts, ns = grid.n_points, tableau.n_stages - 1
    tg = grid.array()
    ts = np.zeros((npts if continuous else 0, ns))
    if continuous:
        t_old, t = tg[:-1], tg[1:]  # every step at once, the same operations as one step
        for j, (_, _, c) in enumerate(tableau.stages):
            ts[:-1, j] = stage_time(t_old, t, t - t_old, c)
    return tg, ts


def substep_times(grid, sampling) -> np.ndarray:
    """Return the stage times of a discretized system's substeps at every sample, s.

    Parameters
    ----------
    grid : rovctl.engine.grid.FixedGrid
        The sample grid.
    sampling : rovctl.engine.sampled.Sampling
        The discretized system's sampling (substep ``h``, count and tableau).

    Returns
    -------
    numpy.ndarray, shape (n_points, substeps, n_stages)
        Stage ``j`` of substep ``i`` after sample ``k``: ``t_k + i h`` for ``j = 0``,
        else :func:`rovctl.engine.solvers.stage_time` on ``[t_k + i h, t_k + (i + 1) h]``
        (:meth:`rovctl.engine.sampled.Sampling.advance`).
    """
    h, tableau = sampling.h, sampling.tableau
    out = np.zeros((grid.n_points, sampling.substeps, tableau.n_stages))
    t, i = grid.array()[:, None], np.arange(sampling.substeps)
    t0, t1 = t + i * h, t + (i + 1) * h  # every sample and substep at once
    out[:, :, 0] = t0
    for j, (_, _, c) in enumerate(tableau.stages):
        out[:, :, j + 1] = stage_time(t0, t1, t1 - t0, c)
    return out


def time_tables(parts, params: list, times: np.ndarray) -> np.ndarray:
    """Return the outputs of time-only subsystems at given times, evaluated on the host.

    Each by its one-run kernel (``rovctl.engine.evaluation.scalar_kernels``: a
    block's own, a ``control.nlsys``'s ``outfcn``) with :data:`rovctl.core.backend.SCALAR`.

    Parameters
    ----------
    parts : sequence of (int, rovctl.engine.plan.Part)
        The subsystems, with the index of their parameters in `params`.
    params : list of dict
        Parameters (one value each, not per run).
    times : numpy.ndarray
        Times, s, any shape.

    Returns
    -------
    numpy.ndarray, shape (n_outputs, ...)
        The outputs stacked in the order of `parts`.
    """
    rows = []
    for i, part in parts:
        out = scalar_kernels(part)[0]
        p = params[i]
        ny = part.system.noutputs
        vals = np.empty((ny, times.size))
        for n, t in enumerate(times.reshape(-1)):
            vals[:, n] = [float(v) for v in out(float(t), [], [], p, SCALAR)]
        rows.append(vals.reshape(ny, *times.shape))
    return np.concatenate(rows) if rows else np.zeros((0, *times.shape))


def _passthrough(t, x, u, p, m):
    return list(u)


def _passthrough_step(t, x, u, p, m):
    return [], list(u)


PASSTHROUGH = (_passthrough, None, _passthrough_step)
"""The kernels of a tabulated subsystem in a program: its "inputs" are its outputs."""


def wired(plan, indices, first: int):
    """Return a copy of a plan whose tabulated parts read their outputs from the inputs.

    Output ``j`` of the tabulated parts (stacked in the order of `indices`) becomes
    external input ``first + j`` of the evaluation: the program appends the tables'
    values at the current time to the loop's external inputs.

    Parameters
    ----------
    plan : rovctl.engine.plan.LoopPlan
        The plan.
    indices : sequence of int
        The tabulated parts, by their index in ``plan.parts``.
    first : int
        The index of the first extra external input (the plan's own count).

    Returns
    -------
    rovctl.engine.plan.LoopPlan
        A shallow copy (the same order and outputs) with those parts rewired.
    """
    out = copy.copy(plan)
    parts = list(plan.parts)
    j = first
    for i in indices:
        ny = parts[i].system.noutputs
        sources = [[Source(1.0, EXT, j + r)] for r in range(ny)]
        parts[i] = dataclasses.replace(parts[i], inputs=sources)
        j += ny
    out.parts = parts
    return out


def loop_tables(plan, flat, found: dict, grid, tableau) -> tuple:
    """Return the tables of a loop's tabulated subsystems, the program's inputs.

    Parameters
    ----------
    plan : rovctl.engine.plan.LoopPlan
        The loop's plan.
    flat : rovctl.engine.compiled_sampled.Flat
        Its parameters (the tabulated subsystems' still in place).
    found : dict of int to rovctl.engine.plan.Part
        :func:`tabulated`'s subsystems.
    grid : rovctl.engine.grid.FixedGrid
        The time (or sample) grid.
    tableau : rovctl.engine.solvers.Tableau
        The solver's tableau (a continuous-time loop).

    Returns
    -------
    tuple
        ``(G, S, H)``: the loop's own tabulated outputs at the grid points, shape
        ``(n_out, n_points)``, and at the stages (:func:`stage_times`), shape ``(n_out,
        n_points, n_stages - 1)`` (``(n_out, 0, n_stages - 1)`` for a sampled loop); and
        for each discretized system with tabulated inner parts (in the order of
        ``flat.inner``) their outputs at :func:`substep_times`, shape ``(n_out, n_points,
        substeps, n_stages)``. With nothing tabulated at the loop's level, ``G`` and ``S``
        have no rows (shapes ``(0, 0)``, ``(0, 0, 0)``) and no time is computed.
    """
    top = [(i, p) for i, p in found.items() if i < len(plan.parts)]
    G, S = np.zeros((0, 0)), np.zeros((0, 0, 0))  # no rows: nothing to tabulate
    if top:  # the stage times are a Python loop over the grid: only when needed
        tg, ts = stage_times(grid, tableau, continuous=not plan.dt)
        G, S = time_tables(top, flat.params, tg), time_tables(top, flat.params, ts)
    H = []
    for i, (start, iplan) in flat.inner.items():
        inner = [(start + j, q) for j, q in enumerate(iplan.parts) if start + j in found]
        if inner:
            times = substep_times(grid, plan.parts[i].system.sampling)
            H.append(time_tables(inner, flat.params, times))
    return G, S, tuple(H)


def check_table_memory(plan, flat, found: dict, grid, tableau) -> None:
    """Refuse, before they are made, tables that would not fit in memory.

    Parameters
    ----------
    plan, flat, found, grid, tableau
        As :func:`loop_tables` takes them.

    Raises
    ------
    ValueError
        :func:`rovctl.engine.settings.check_memory`'s, naming the blocks, the horizon
        and the step.
    """
    if not found:
        return
    top = sum(p.system.noutputs for i, p in found.items() if i < len(plan.parts))
    floats = top * grid.n_points * (1 if plan.dt else tableau.n_stages)
    for i, (start, iplan) in flat.inner.items():
        ny = sum(q.system.noutputs for j, q in enumerate(iplan.parts) if start + j in found)
        sampling = plan.parts[i].system.sampling
        floats += ny * grid.n_points * sampling.substeps * sampling.tableau.n_stages
    names = ", ".join(repr(p.name) for p in found.values())
    check_memory(
        8.0 * floats,
        f"the tables of {names} (tabulated on the host for the compiled engine)",
        t_final=grid.t_bound - grid.t0,
        dt=grid.dt,
    )


def sample_reader(jnp, table, grid):
    """Return ``read(t, i, j)``: a discretized system's tabulated outputs at sample time t.

    The sample is ``k = round((t - t_0) / dt)`` (the grid's own points, so exact; the
    last one, ``t_bound``, by equality), the
    substep ``i`` and stage ``j`` those of :func:`substep_times`.

    Parameters
    ----------
    jnp : module
        ``jax.numpy``.
    table : array, shape (n_out, n_points, substeps, n_stages)
        From :func:`loop_tables`.
    grid : rovctl.engine.grid.FixedGrid
        The sample grid.

    Returns
    -------
    callable
        ``read(t, i, j) -> list`` of ``n_out`` traced values.
    """
    last = grid.n_points - 1
    step = grid.direction * grid.dt

    def read(t, i, j):
        k = jnp.clip(jnp.round((t - grid.t0) / step), 0, last)
        k = jnp.where(t == grid.t_bound, last, k).astype(jnp.int64)  # a shortened last step
        return list(table[:, k, i, j])

    return read
