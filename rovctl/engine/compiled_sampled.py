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

from types import SimpleNamespace
from typing import NamedTuple

import numpy as np

from ..core import validation as V
from .compiled_tables import stage_times, time_only
from .discrete import Discretized
from .evaluation import combination, evaluator
from .plan import LoopPlan, loop_plan
from .solvers import rk_step_values

__all__ = [
    "PER_RUN",
    "SCALAR_PARAM",
    "Flat",
    "Static",
    "callable_tables",
    "discretized_kernels",
    "flatten",
    "not_a_block",
    "param_layout",
    "param_values",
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
    jax, part, iplan: LoopPlan, kernels, iparams, m, rows, extra=None
) -> tuple:
    """Return the traced kernels ``(output, update, None)`` of a discretized subsystem.

    The output is the continuous plan's outputs at the sample; the update the substeps of
    :meth:`rovctl.engine.sampled.Sampling.advance` (stage times ``t + i h`` and
    ``t + (i + 1) h``, the inputs held), in a loop of the program for more than one.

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
    tableau, h, steps = sampling.tableau, sampling.h, sampling.substeps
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
        y = substep(0, y) if steps == 1 else jax.lax.fori_loop(0, steps, substep, y)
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


def sequence_namespace(m, seqs, tables, jnp) -> SimpleNamespace:
    """Return the compiled namespace ``m`` whose ``sequence(seq, t)`` reads the tables.

    The index is :meth:`rovctl.core.backend.SampledSequence.index`, the rule of every path.
    """
    ns = SimpleNamespace(**vars(m))
    ns.time = ns
    where = {id(s): j for j, s in enumerate(seqs)}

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
