r"""What the compiled engine takes from the host: sampled loops, sequences, callable inputs.

:mod:`rovctl.engine.compiled` traces a loop's plan into one program. This module holds what
that program needs beyond the blocks' own kernels, all computed with the NumPy engine's
own rules before the run:

* **Sampled loops** (:func:`rovctl.sampled_loop`). A :class:`~rovctl.engine.discrete.Discretized`
  subsystem is its continuous system's plan (every part a rovctl
  :class:`~rovctl.blocks.block.Block`), its parameters resolved by
  ``Sampling.resolve`` as the NumPy engine resolves them
  (:func:`flatten`), its update the Runge-Kutta substeps of
  :meth:`~rovctl.engine.sampled.Sampling.advance` with the inputs held
  (:func:`discretized_kernels`, the same stage times ``t + i h`` and tableau).
* **The sample time, an input.** A sampled loop's program takes its sample time, its
  number of samples and each discretized system's substeps and step as inputs
  (:func:`clock_inputs`; the grid's rule evaluated on them, :class:`Clock`), and the
  discrete blocks read their sample time as ``m.time.period(Ts)``
  (:func:`sequence_namespace`). Loops of one :class:`SampledStructure` (those
  :func:`rovctl.sampled_loop` builds from the same blocks and options at different sample
  times) therefore share one program: its kept series and tables hold as many samples as
  the structure's finest sample time gives (:func:`sample_capacity`), the rows past a
  loop's own samples unused.
* **Sequences** (:class:`rovctl.core.backend.SampledSequence`: the seeded noise of
  :func:`rovctl.blocks.sensor_noise`): tabulated on the host with the block's own
  generator (:func:`sequence_tables`) and read in the program from that table by the same
  index rule (:func:`sequence_namespace`); no second random number generator.
* **Callable inputs** ``f(t)``: they do not depend on the state, so
  :class:`~rovctl.engine.inputs.ExternalInputs` evaluates them on the host at every time
  the NumPy engine would (the grid points and each step's stage times,
  :func:`rovctl.engine.solvers.stage_time`) and the program reads the tables
  (:func:`callable_tables`).
"""

from __future__ import annotations

import math
from types import SimpleNamespace
from typing import NamedTuple

import numpy as np

from ..core import validation as V
from .compiled_tables import stage_times, time_only
from .discrete import Discretized
from .evaluation import combination, evaluator
from .grid import FixedGrid
from .plan import LoopPlan, loop_plan
from .solvers import rk_step_values

__all__ = [
    "PER_RUN",
    "SCALAR_PARAM",
    "SERIES_BYTES_SHARED",
    "Clock",
    "Flat",
    "SampledStructure",
    "Static",
    "callable_tables",
    "clock_inputs",
    "discretized_kernels",
    "flatten",
    "not_a_block",
    "pad_samples",
    "param_layout",
    "param_values",
    "sample_capacity",
    "sampled_obstacle",
    "sequence_namespace",
    "sequence_tables",
    "sequences_of",
]


class Static:
    """A value compiled into a program (a callable parameter), compared by identity.

    Parameters
    ----------
    value : object
        The value.
    """

    __slots__ = ("value",)

    def __init__(self, value) -> None:
        self.value = value

    def __hash__(self) -> int:
        """Hash by the value's identity."""
        return id(self.value)

    def __eq__(self, other) -> bool:
        """Equal when holding the identical value."""
        return isinstance(other, Static) and other.value is self.value


class SampledStructure(NamedTuple):
    """What a sampled loop is apart from its sample time (:func:`rovctl.sampled_loop` sets it).

    Two discrete-time loops whose ``sampled_structure`` attributes are equal differ only
    in their sample time: the same subsystems in the same wiring, the Ts-dependent values
    (the substeps, the discrete blocks' ``m.time.period``, the sequences' tables) all
    inputs of the compiled program. They share its program.

    Attributes
    ----------
    key : tuple
        Hashable; the user's systems compared by identity (``Static``).
    dt : float
        The step every sample time of the structure is a whole multiple of, s: the
        program's series and tables hold the samples of this step
        (:func:`sample_capacity`).
    """

    key: tuple
    dt: float


SERIES_BYTES_SHARED = 64 * 2**20
"""Largest kept-series buffer (bytes) for which a sampled program is sized to be shared.

A program shared across sample times holds the kept series of its finest one (the step
of its :class:`SampledStructure`); past this size (many runs, many kept signals, a long
horizon) it is sized to the loop's own samples, one program per sample time."""


class Clock(FixedGrid):
    """A sampled loop's grid with its step and number of points given as program inputs.

    :meth:`~rovctl.engine.grid.FixedGrid.times` and
    :meth:`~rovctl.engine.grid.FixedGrid.weight`, the rule of every path, evaluated on
    traced values of ``dt`` and ``n_points`` (the start, end and direction compiled in).

    Parameters
    ----------
    grid : rovctl.engine.grid.FixedGrid
        The loop's grid (its start, end and direction).
    dt : object
        The step, s (a traced number).
    n_points : object
        The number of points (a traced integer).
    """

    def __init__(self, grid: FixedGrid, dt, n_points) -> None:
        self.t0, self.t_bound, self.direction = grid.t0, grid.t_bound, grid.direction
        self.dt, self.n_points = dt, n_points


def sample_capacity(plan: LoopPlan, grid: FixedGrid, row_bytes: int) -> tuple[int, bool]:
    """Return how many samples a discrete-time loop's program holds, and if it is shared.

    The points of the grid at its :class:`SampledStructure`'s step (every sample time of
    the structure a multiple of it: one program for all) when a kept series of that
    length fits in :data:`SERIES_BYTES_SHARED`; else the loop's own (its program its own).

    Parameters
    ----------
    plan : rovctl.engine.plan.LoopPlan
        The loop's plan.
    grid : rovctl.engine.grid.FixedGrid
        Its grid (step: the sample time).
    row_bytes : int
        Bytes of one kept sample (0 for metrics only).

    Returns
    -------
    tuple
        ``(capacity, shared)``: at least ``grid.n_points``; whether the program is the
        structure's.
    """
    structure = getattr(plan.system, "sampled_structure", None)
    if not isinstance(structure, SampledStructure) or structure.dt > grid.dt * (1 + 1e-9):
        return grid.n_points, False
    fine = FixedGrid(grid.t0, grid.t_bound, structure.dt).n_points
    if fine < grid.n_points or fine * row_bytes > SERIES_BYTES_SHARED:
        return grid.n_points, False
    return fine, True


def clock_inputs(plan: LoopPlan, grid: FixedGrid, flat) -> dict:
    """Return a sampled loop's program inputs that depend on its sample time.

    Parameters
    ----------
    plan : rovctl.engine.plan.LoopPlan
        The loop's plan.
    grid : rovctl.engine.grid.FixedGrid
        Its grid (step: the sample time).
    flat : Flat
        Its flattened parameters (:func:`flatten`: which subsystems are discretized).

    Returns
    -------
    dict
        ``n`` (points), ``dt`` (the sample time, s), and per discretized subsystem (in
        the order of ``flat.inner``) its step ``h`` (s) and ``steps`` per sample.
    """
    parts = [plan.parts[i].system.sampling for i in flat.inner]
    return {
        "n": np.int64(grid.n_points),
        "dt": np.float64(grid.dt),
        "h": np.array([s.h for s in parts], dtype=float),
        "steps": np.array([s.substeps for s in parts], dtype=np.int64),
    }


def pad_samples(table: np.ndarray, capacity: int) -> np.ndarray:
    """Return a table over the samples (last axis) padded to `capacity` with its last value.

    The program never reads past the loop's own samples; the padding keeps every loop of
    a structure at one shape.
    """
    extra = capacity - table.shape[-1]
    if extra <= 0 or table.shape[-1] == 0:
        return table
    return np.concatenate([table, np.repeat(table[..., -1:], extra, axis=-1)], axis=-1)


SCALAR_PARAM, PER_RUN = "scalar", "per run"
"""How :func:`param_layout` marks a number, and a per-run array, among the parameters."""


def param_layout(blk_params: list[dict], per_run) -> tuple:
    """Split the parameters into program inputs (numbers, per-run arrays) and constants.

    Numbers stay numbers (a power with a scalar exponent is the cheaper one), the per-run
    arrays (``per_run``: ``(subsystem index, name)`` pairs) are rows; anything else (a
    callable gain, an array-valued constant) is compiled in.
    """
    rows = set(per_run)

    def kind(i, k, v):
        if (i, k) in rows:
            return PER_RUN
        return SCALAR_PARAM if V.is_number(v) else Static(v)

    return tuple(
        tuple((k, kind(i, k, v)) for k, v in sorted(p.items())) for i, p in enumerate(blk_params)
    )


def param_values(blk_params: list[dict], layout: tuple, n: int) -> tuple:
    """Return the program's parameter inputs: the numbers and the per-run rows."""
    scalars, rows = [], []
    for p, part in zip(blk_params, layout, strict=True):
        for k, kind in part:
            if kind == SCALAR_PARAM:
                scalars.append(float(p[k]))
            elif kind == PER_RUN:
                rows.append(np.asarray(p[k], dtype=float))
    return np.array(scalars, dtype=float), np.array(rows, dtype=float).reshape(len(rows), n)


def not_a_block(name: str, system, inside: str | None = None) -> str:
    """Return why subsystem ``name`` (not a rovctl Block) does not compile."""
    where = "" if inside is None else f" (inside {inside!r})"
    return (
        f"system {name!r}{where} is a {type(system).__name__}, not a rovctl Block: its "
        "functions call NumPy, which cannot be compiled (a rovctl.Block whose kernels are "
        "written against the namespace m compiles)"
    )


def sampled_obstacle(plan: LoopPlan) -> str | None:
    """Return why a discrete-time loop cannot run compiled, or None.

    Every subsystem must be a rovctl Block (a discrete one: a delay, a rate limiter, the
    noise) or a discretized system whose continuous system's parts all are, or a system
    of time alone (:func:`rovctl.engine.compiled_tables.time_only`: tabulated on the host).

    Parameters
    ----------
    plan : rovctl.engine.plan.LoopPlan
        The plan of a discrete-time loop.

    Returns
    -------
    str or None
        The reason, naming the system, or None.
    """
    for part in plan.parts:
        sub = part.system
        if isinstance(sub, Discretized):
            inner = loop_plan(sub.sampling.system)
            for q in inner.parts:
                if not q.block and not time_only(q.system):
                    return not_a_block(q.name, q.system, part.name)
            if inner.order is None:
                return f"the signals inside {part.name!r} form an algebraic loop {inner.cycle}"
        elif not part.block and not time_only(sub):
            return not_a_block(part.name, sub)
    return None


class Flat(NamedTuple):
    """The parameters of a loop's blocks, its discretized systems' inner blocks appended.

    Attributes
    ----------
    params : list of dict
        One dict per subsystem of the loop (empty for a discretized one), then one per
        block of each discretized system's continuous plan.
    per_run : list of (int, str)
        The per-run arrays, by index in `params`.
    inner : dict of int to (int, LoopPlan)
        For each discretized subsystem (by its index in the loop): the index of its first
        inner block in `params` and its continuous system's plan.
    """

    params: list
    per_run: list
    inner: dict


def flatten(plan: LoopPlan, blk_params: list[dict], per_run) -> Flat:
    """Return the parameters of every block the program evaluates, the inner ones included.

    A discretized subsystem's parameters are resolved into its continuous plan's blocks by
    ``Sampling.resolve``, the NumPy engine's own rule (not
    validated again: the loop's resolution has run the validators).

    Parameters
    ----------
    plan : rovctl.engine.plan.LoopPlan
        The loop's plan.
    blk_params : list of dict
        Its subsystems' parameters (:meth:`~rovctl.engine.plan.LoopPlan.resolve_params`).
    per_run : sequence of (int, str)
        Their per-run arrays.

    Returns
    -------
    Flat
        The flattened parameters.
    """
    params = [dict(p) for p in blk_params]
    inner: dict = {}
    runs = []
    for part in plan.parts:
        if isinstance(part.system, Discretized):
            iplan, res = part.system.sampling.resolve(blk_params[part.index], validate=False)
            iplan.refresh(res.params, res.per_run)
            start = len(params)
            inner[part.index] = (start, iplan)
            params[part.index] = {}
            params += [dict(p) for p in res.params]
            runs += [(start + j, k) for j, k in res.per_run]
    runs = [(i, k) for i, k in per_run if i not in inner] + runs
    return Flat(params, runs, inner)


def discretized_kernels(
    jax, part, iplan: LoopPlan, kernels, iparams, m, rows, h, steps, extra=None
) -> tuple:
    """Return the traced kernels ``(output, update, None)`` of a discretized subsystem.

    The output is the continuous plan's outputs at the sample; the update the substeps of
    :meth:`rovctl.engine.sampled.Sampling.advance` (stage times ``t + i h`` and
    ``t + (i + 1) h``, the inputs held), in a loop of the program whose trip count
    `steps` and step `h` are inputs (:func:`clock_inputs`).

    Parameters
    ----------
    jax : module
        JAX.
    part : rovctl.engine.plan.Part
        The discretized subsystem.
    iplan : rovctl.engine.plan.LoopPlan
        Its continuous system's plan.
    kernels : list of tuple
        The inner blocks' kernels ``(output, dynamics, step)``.
    iparams : list of dict
        The inner blocks' parameters (traced values).
    m : types.SimpleNamespace
        The compiled namespace.
    rows : callable
        Stacks a list of signals into an array ``(count, n_runs)``.
    h, steps : object
        The substeps' step, s, and their number per sample (traced values).
    extra : callable, optional
        ``extra(t, i, j) -> list``: values appended to the inputs at stage ``j`` of
        substep ``i`` after sample ``t`` (the tabulated outputs of inner blocks of time
        alone, :func:`rovctl.engine.compiled_tables.sample_reader`).

    Returns
    -------
    tuple
        Kernels in the convention of ``rovctl.engine.evaluation``.
    """
    sampling = part.system.sampling
    rhs, outputs = evaluator(iplan, kernels, iparams, m, None)
    getters = [combination(terms) for terms in iplan.outputs]
    tableau = sampling.tableau
    stateless = part.system.nstates == 0
    more = extra if extra is not None else (lambda t, i, j: [])

    def output(t, x, u, p, mm):
        E = list(u) + more(t, 0, 0)
        Y = outputs(t, list(x), E)
        return [g(Y, E) for g in getters]

    def update(t, x, u, p, mm):
        E = list(u)

        def substep(i, y):
            stages = iter(range(tableau.n_stages))  # the substep's stages, in order

            def f(tt, yy):
                return rows(rhs(tt, list(yy), E + more(t, i, next(stages))))

            t0 = t + i * h
            return rk_step_values(f, t0, t + (i + 1) * h, y, f(t0, y), tableau)

        y = rows(list(x))
        if not stateless:  # a static system (saturation, quantiser) has nothing to step
            y = jax.lax.fori_loop(0, steps, substep, y)
        return list(y)

    return output, update, None


def sequences_of(plan: LoopPlan, flat: Flat) -> list:
    """Return the sequences the blocks of a loop read (its discretized systems' too), once each."""
    seqs: dict = {}
    plans = [plan] + [iplan for _, iplan in flat.inner.values()]
    for p in plans:
        for q in p.parts:
            for seq in getattr(q.system, "sequences", ()) if q.block else ():
                seqs.setdefault(id(seq), seq)
    return list(seqs.values())


def sequence_tables(seqs, t_last: float) -> tuple:
    """Return each sequence's values at samples 0 to ``index(t_last)`` (the host's own)."""
    return tuple(seq.table(t_last) for seq in seqs)


def sequence_namespace(m, seqs, tables, jnp, period=None) -> SimpleNamespace:
    """Return the compiled namespace ``m`` whose ``sequence(seq, t)`` reads the tables.

    The index is :meth:`rovctl.core.backend.SampledSequence.index`, the rule of every path.
    With ``period = (Ts, dt)`` (a sampled loop: its sample time compiled in, and as the
    program's input), ``period(Ts)`` returns the input: a discrete block's sample time
    is its loop's (python-control's rule), and a different one is refused.
    """
    ns = SimpleNamespace(**vars(m))
    ns.time = ns
    where = {id(s): j for j, s in enumerate(seqs)}
    if period is not None:
        loop_ts, dt = period

        def sample_time(Ts):
            if not math.isclose(Ts, loop_ts, rel_tol=1e-12):
                raise ValueError(f"a sample time of {Ts!r} s in a loop sampled at {loop_ts!r} s")
            return dt

        ns.period = sample_time

    def sequence(seq, t):
        table = tables[where[id(seq)]]
        k = seq.index(t, ns).astype(jnp.int64)
        return table[jnp.minimum(k, table.shape[0] - 1)]

    ns.sequence = sequence
    return ns


def callable_tables(ext, grid, tableau, continuous: bool) -> tuple:
    """Return the callable inputs at the grid points and at every step's stages.

    :meth:`rovctl.engine.inputs.ExternalInputs.at` evaluates them, at the times the NumPy
    engine does: grid point ``k`` (``G[:, k]``) and, for a continuous loop, the stages of
    the step from point ``k - 1`` to ``k`` (``S[:, k - 1, j]`` for stage ``j + 1`` of the
    tableau, at :func:`rovctl.engine.solvers.stage_time`).

    Parameters
    ----------
    ext : rovctl.engine.inputs.ExternalInputs
        The inputs.
    grid : rovctl.engine.grid.FixedGrid
        The time grid.
    tableau : rovctl.engine.solvers.Tableau
        The solver's tableau.
    continuous : bool
        Tabulate the stage times too.

    Returns
    -------
    tuple of numpy.ndarray
        ``(G, S)`` of shapes ``(n_fun, n_points)`` and ``(n_fun, n_points, n_stages - 1)``
        (``n_fun`` the callable inputs, in the order of the loop's inputs).
    """
    funs = [i for i, src in enumerate(ext.sources) if src[0] == "fun"]
    npts, ns = grid.n_points, tableau.n_stages - 1
    G = np.zeros((len(funs), npts if funs else 0))
    S = np.zeros((len(funs), npts if funs and continuous else 0, ns))
    if not funs:
        return G, S
    tg, ts = stage_times(grid, tableau, continuous)
    for k, t in enumerate(tg):
        vals = ext.at(float(t))
        G[:, k] = [vals[i] for i in funs]
    for (k, j), t in np.ndenumerate(ts[: npts - 1]):
        vals = ext.at(float(t))
        S[:, k, j] = [vals[i] for i in funs]
    return G, S
