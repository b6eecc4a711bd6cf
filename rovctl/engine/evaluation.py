"""Executing a loop plan: one evaluation code path for one run (floats) and a batch (arrays).

:func:`evaluator` turns a :class:`rovctl.engine.plan.LoopPlan` into the function that computes a
loop's signals and state derivative at one time, visiting the subsystems in the plan's
order. rovctl blocks run their own kernels with the backend of :mod:`rovctl.core.backend`;
other systems run through their ``updfcn`` / ``outfcn`` -- with 1-D arrays for one run,
and for a batch with states of shape ``(nstates, n_runs)`` when a probe shows that they
broadcast over that trailing axis (run by run otherwise, with a warning).
"""

from __future__ import annotations

import operator
import warnings
from collections.abc import Callable
from enum import Enum
from typing import NamedTuple

import numpy as np

from ..core import validation as V
from ..core.backend import SCALAR
from ..core.validation import FeedthroughError, PerRunFallbackWarning
from .discrete import Discretized

__all__ = [
    "EXT",
    "OUT",
    "BatchContext",
    "Source",
    "SourceKind",
    "array_kernels",
    "combination",
    "evaluator",
    "feedthrough_error",
    "scalar_kernels",
]


class SourceKind(str, Enum):
    """What a :class:`Source` term reads (a :class:`str`, its value)."""

    OUTPUT = "y"
    """A subsystem output, by its index in the loop's stacked outputs."""
    EXTERNAL = "e"
    """An external input of the loop, by its index."""


class Source(NamedTuple):
    """A term of a linear combination: ``coefficient * signal[index]``."""

    coef: float
    """The coefficient."""
    kind: SourceKind
    """Which signals `index` counts in."""
    index: int
    """Index of the signal."""


OUT, EXT = SourceKind.OUTPUT, SourceKind.EXTERNAL


class BatchContext:
    """Mutable batch size shared by the array kernels."""

    def __init__(self, n: int) -> None:
        self.n = n


def combination(terms) -> Callable:
    """Return ``g(Y, E)`` evaluating a linear combination of outputs and inputs."""
    if len(terms) == 1 and terms[0][0] == 1.0:
        _, kind, j = terms[0]
        return (lambda Y, E: Y[j]) if kind is OUT else (lambda Y, E: E[j])
    if not terms:
        return lambda Y, E: 0.0

    def combo(Y, E):
        v = 0.0
        for c, kind, j in terms:
            v = v + c * (Y[j] if kind is OUT else E[j])
        return v

    return combo


def _gatherer(part) -> Callable:
    """Return ``g(Y, E) -> the subsystem's inputs`` (a sequence, one entry per input)."""
    srcs = part.inputs
    if all(len(s) == 1 and s[0][0] == 1.0 and s[0][1] is OUT for s in srcs):
        idx = [s[0][2] for s in srcs]
        if not idx:
            return lambda Y, E: ()
        if len(idx) == 1:
            j = idx[0]
            return lambda Y, E: (Y[j],)
        pick = operator.itemgetter(*idx)
        return lambda Y, E: pick(Y)
    getters = [combination(s) for s in srcs]
    return lambda Y, E: [g(Y, E) for g in getters]


def feedthrough_error(part, k: int, t) -> FeedthroughError:
    """Return the error of output ``k`` of ``part``, changed at ``t`` by inputs it does not read.

    By its feedthrough map (``t`` in s); the one message of every engine.

    Parameters
    ----------
    part : rovctl.engine.plan.Part
        The subsystem.
    k : int
        Its output (local index).
    t : float
        Time, s.

    Returns
    -------
    rovctl.core.FeedthroughError
        The error.
    """
    y = part.system.output_labels[k]
    return FeedthroughError(
        f"output {y!r} of system {part.name!r} changed at t = {float(t):.6g} s when "
        f"inputs it does not read (by its {part.feedthrough.value} feedthrough map "
        f"{dict(part.depends)}) were updated: it reads one of them directly. "
        "Declare its feedthrough with rovctl.engine.declare_feedthrough, or simulate "
        "with fused=False (python-control's own iteration)"
    )


def evaluator(plan, kernels, blk_params, m, ctx, checker=None):
    """Build the evaluation of ``plan`` for backend ``m``.

    With a batch context ``ctx`` (NumPy arrays over the runs, ``m`` a batch memo):
    ``rhs(t, state, out, e) -> Y`` writing the derivative into ``out``. Without one
    (``ctx=None``: one run of floats with :data:`~rovctl.core.backend.SCALAR`, or a traced
    program with the compiled namespace): ``(rhs, out)`` over lists, ``rhs(t, x, e) -> dx``,
    ``out(t, x, e) -> Y`` and ``rhs.with_outputs(t, x, e) -> (dx, Y)``. ``checker(t, i,
    check, old, new)``, when given, replaces the check that a subsystem's earlier outputs
    did not change (a traced program records it instead of raising at once).
    """
    ny = plan.ny
    parts = plan.parts
    gathers = [_gatherer(p) for p in parts]
    steps = []
    stepped = set()
    for ev in plan.order:
        part = parts[ev.part]
        out_k, _, step_k = kernels[ev.part]
        fn = step_k if ev.combined else out_k
        if ev.combined:
            stepped.add(ev.part)
        kind = _COMBINED if ev.combined else (_CHECKED if ev.check else _OUTPUT)
        g, p = gathers[ev.part], blk_params[ev.part]
        if ev.from_states:
            # outputs that are states: Y[y] = x[s], no kernel call (and no inputs needed)
            kind = _STATES
            x0, y0 = part.xs[0], part.ys[0]
            fn = tuple((y0 + k, x0 + j) for k, j in ev.from_states)
        steps.append((kind, slice(*part.xs), slice(*part.ys), fn, g, p, ev.check, ev.part))
    steps = tuple(steps)
    dyns = tuple(
        (
            slice(*part.xs),
            kernels[part.index][1],
            gathers[part.index],
            blk_params[part.index],
            part.index,
        )
        for part in parts
        if part.system.nstates and part.index not in stepped
    )
    scalar = m is SCALAR
    lists = ctx is None  # one run of floats, or a traced program: the signals are lists
    clear = getattr(m, "clear", None)

    def stale(t, i, check, old, new):
        for k in check:
            if not V.same_value(old[k], new[k]):
                raise feedthrough_error(parts[i], k, t)

    verify = stale if checker is None else checker

    def evaluate(t, xl, E, DX, with_dynamics=True):
        Y = [0.0] * ny
        u = None
        i = -1  # the part being evaluated (for the except)
        try:
            for kind, xs, ys, fn, g, p, check, i in steps:
                if kind is _STATES:
                    for k, j in fn:
                        Y[k] = xl[j]
                    continue
                u = g(Y, E)
                if kind is _OUTPUT:
                    Y[ys] = fn(t, xl[xs], u, p, m)
                elif kind is _COMBINED:
                    DX[xs], Y[ys] = fn(t, xl[xs], u, p, m)
                else:
                    y = fn(t, xl[xs], u, p, m)
                    verify(t, i, check, Y[ys], y)
                    Y[ys] = y
            if with_dynamics:
                for xs, fn, g, p, i in dyns:  # noqa: B007 (i: for the except)
                    u = g(Y, E)
                    DX[xs] = fn(t, xl[xs], u, p, m)
        except V.NONFINITE_ERRORS as exc:
            if not scalar:
                raise
            part = parts[i] if i >= 0 else None
            xs = xl[part.xs[0] : part.xs[1]] if part is not None else xl
            err = V.nonfinite_error(exc, t, xs, u if u is not None else [])
            if err is None:
                raise
            raise V.SimulationError(
                f"non-finite state at t = {float(t):.6g} s (overflow) in {part.name!r}: "
                f"x = {list(xs)}, inputs {list(u or [])}",
                time=float(t),
            ) from None
        return Y

    if lists:
        nx = plan.nstates

        def rhs(t, xl, E):
            DX = [0.0] * nx
            evaluate(t, xl, E, DX)
            return DX

        def out(t, xl, E):
            return evaluate(t, xl, E, [0.0] * nx, False)

        def both(t, xl, E):
            DX = [0.0] * nx
            return DX, evaluate(t, xl, E, DX)

        rhs.with_outputs = both
        return rhs, out

    def rhs_array(t, state, out_arr, E):
        clear()
        xl = list(state)
        DX = _RowWriter(out_arr)
        return evaluate(t, xl, E, DX)

    def outputs_array(t, state, E):
        # the signals only (a combined kernel's dynamics are computed and dropped)
        clear()
        return evaluate(t, list(state), E, _DISCARD, False)

    rhs_array.outputs = outputs_array
    return rhs_array


_OUTPUT, _COMBINED, _CHECKED, _STATES = "output", "combined", "checked", "states"


class _RowWriter:
    """``DX[a:b] = values`` writes rows of the batch derivative array in place."""

    __slots__ = ("arr",)

    def __init__(self, arr) -> None:
        self.arr = arr

    def __setitem__(self, sl, values) -> None:
        a = sl.start
        arr = self.arr
        for j, v in enumerate(values):
            arr[a + j] = v


class _Discard:
    """``DX[a:b] = values`` that keeps nothing (an outputs-only evaluation)."""

    __slots__ = ()

    def __setitem__(self, sl, values) -> None:
        pass


_DISCARD = _Discard()


# --- kernels: rovctl blocks and other systems -------------------------------------------


def scalar_kernels(part):
    """Return ``(output, dynamics, step)`` in the kernel convention, for one run."""
    sub = part.system
    if part.block:
        return sub.kernel_output, sub.kernel_dynamics, sub.kernel_step
    upd, outf = sub.updfcn, sub.outfcn
    ny = sub.noutputs
    name = sub.name

    def output(t, x, u, p, m):
        if outf is None:
            return list(x[:ny])
        y = np.asarray(outf(t, np.array(x, dtype=float), np.array(u, dtype=float), p), float)
        y = y.reshape(-1)
        if y.size != ny:
            raise ValueError(f"system {name!r}: outfcn returned {y.size} values, expected {ny}")
        return y.tolist()

    nx = sub.nstates

    def dynamics(t, x, u, p, m):
        dx = np.asarray(upd(t, np.array(x, dtype=float), np.array(u, dtype=float), p), float)
        dx = dx.reshape(-1)
        if dx.size != nx:
            raise ValueError(f"system {name!r}: updfcn returned {dx.size} values, expected {nx}")
        return dx.tolist()

    return output, dynamics, None


def _rows(value, count: int, n: int, name: str, what: str) -> np.ndarray:
    """Return a function's result as an array of shape (count, n), broadcasting entries."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.dtype == object:
        items = list(value)
        arr = np.empty((count, n))
        if len(items) != count:
            raise ValueError(
                f"system {name!r}: {what} returned {len(items)} values, expected {count}"
            )
        for j, v in enumerate(items):
            arr[j] = v
        return arr
    if arr.shape == (count, n):
        return arr
    if arr.ndim == 1 and arr.size == count and n == 1:
        return arr.reshape(count, 1)
    if arr.ndim == 1 and arr.size == count:
        return np.repeat(arr[:, None], n, axis=1)  # constant entries (no batch axis)
    if arr.size == count * n:
        return arr.reshape(count, n)
    raise ValueError(
        f"system {name!r}: {what} returned shape {arr.shape}, expected ({count}, {n})"
    )


def _stack(values, count: int, n: int) -> np.ndarray:
    arr = np.empty((count, n))
    for j, v in enumerate(values):
        arr[j] = v
    return arr


def _run_params(p: dict, keys, runs) -> list[dict]:
    """One parameter dict per run: the per-run arrays (``keys``) at that run."""
    per = []
    for i in runs:
        d = dict(p)
        for k in keys:
            d[k] = float(p[k][i])
        per.append(d)
    return per


def array_kernels(part, p: dict, X0: np.ndarray, ctx: BatchContext, where: str, keys=()):
    """Return ``(output, dynamics, step)`` for a batch, broadcast if the functions allow it."""
    sub = part.system
    if part.block:
        return sub.kernel_output, sub.kernel_dynamics, sub.kernel_step
    if isinstance(sub, Discretized):  # a block of a sampled loop (rovctl.discretize)
        return sub.sampling.array_kernels(p, X0, ctx, where, keys)
    upd, outf = sub.updfcn, sub.outfcn
    nx, nu, ny = sub.nstates, sub.ninputs, sub.noutputs
    name = sub.name

    def call_out(t, X, U, pp, n):
        if outf is None:
            return X[:ny]
        return _rows(outf(t, X, U, pp), ny, n, name, "outfcn")

    def call_upd(t, X, U, pp, n):
        return _rows(upd(t, X, U, pp), nx, n, name, "updfcn")

    broadcasts, reason = _probe_broadcast(sub, p, X0, call_out, call_upd, keys)
    if broadcasts:

        def output(t, x, u, pp, m):
            n = ctx.n
            return list(call_out(t, _stack(x, nx, n), _stack(u, nu, n), pp, n))

        def dynamics(t, x, u, pp, m):
            n = ctx.n
            return list(call_upd(t, _stack(x, nx, n), _stack(u, nu, n), pp, n))

        return output, dynamics, None

    warnings.warn(
        f"{where}: system {name!r}: {reason}; it is evaluated run by run (the same "
        "numbers, more slowly). Written with NumPy operations on arrays of shape "
        "(n, n_runs) (np.sin, np.where instead of math.sin and if), it runs batched.",
        PerRunFallbackWarning,
        stacklevel=4,
    )

    def per_run(call, count):
        def fn(t, x, u, pp, m):
            n = ctx.n
            X, U = _stack(x, nx, n), _stack(u, nu, n)
            res = np.empty((count, n))
            for i, pi in enumerate(_run_params(pp, keys, range(n))):
                with np.errstate(all="ignore"):
                    try:
                        res[:, i] = call(t, X[:, i : i + 1], U[:, i : i + 1], pi, 1)[:, 0]
                    except V.NONFINITE_ERRORS as exc:
                        # an overflow, or a domain error at a non-finite point: this run
                        # is non-finite (the engine drops it); a finite-point error is a bug
                        if not isinstance(exc, OverflowError) and V.all_finite(X[:, i], U[:, i]):
                            raise
                        res[:, i] = np.nan
            return list(res)

        return fn

    def call_out1(t, X, U, pp, n):
        if outf is None:
            return X[:ny]
        return _rows(outf(t, X[:, 0], U[:, 0], pp), ny, 1, name, "outfcn")

    def call_upd1(t, X, U, pp, n):
        return _rows(upd(t, X[:, 0], U[:, 0], pp), nx, 1, name, "updfcn")

    return per_run(call_out1, ny), per_run(call_upd1, nx), None


def _probe_columns(X0: np.ndarray) -> list[int]:
    """Return the runs to probe: the first, and those at the extremes of every state."""
    cols = [0]
    for row in X0:
        cols += [int(np.argmin(row)), int(np.argmax(row))]
    cols = list(dict.fromkeys(cols))[:7]
    while len(cols) < 3:
        cols.append(cols[-1])
    return cols


def _probe_broadcast(sub, p, X0, call_out, call_upd, keys) -> tuple[bool, str]:
    """Check that the system evaluates a batch as it evaluates each run alone.

    The probe batch holds the first run and the runs at the extremes of each initial
    state (so that code branching on values sees different branches), each nudged to be
    distinct, with distinct inputs.
    """
    cols = _probe_columns(X0) if X0.size else [0, 0, 0]
    K = len(cols)
    X = X0[:, cols].astype(float).copy() if X0.size else np.zeros((sub.nstates, K))
    spread = np.arange(K) - (K - 1) / 2.0
    X += spread[None, :] * 0.01 * (1.0 + np.abs(X))
    U = spread[None, :] * 0.1 * np.ones((sub.ninputs, 1))
    pb = {k: (p[k][cols] if k in keys else v) for k, v in p.items()}
    singles = _run_params(pb, keys, range(K))
    for what, call, fn in (("output", call_out, sub.outfcn), ("update", call_upd, sub.updfcn)):
        if fn is None or (what == "update" and sub.nstates == 0):
            continue
        ref = []
        with np.errstate(all="ignore"):
            for j in range(K):
                try:
                    ref.append(
                        np.asarray(fn(0.0, X[:, j], U[:, j], singles[j]), float).reshape(-1)
                    )
                except Exception:
                    ref.append(None)
            try:
                got = call(0.0, X, U, pb, K)
            except Exception as exc:
                if all(r is None for r in ref):
                    continue  # fails at the probe points either way: the run will tell
                return False, f"its {what} function fails on arrays ({type(exc).__name__}: {exc})"
        for j, r in enumerate(ref):
            if r is None:
                continue
            g = got[:, j]
            scale = max(1.0, float(np.max(np.abs(r[np.isfinite(r)]), initial=0.0)))
            if r.shape != g.shape or not np.allclose(
                g, r, rtol=1e-10, atol=1e-12 * scale, equal_nan=True
            ):
                return False, (
                    f"its {what} function gives other values on a batch than run by run "
                    "(it does not broadcast over the trailing batch axis)"
                )
    return True, ""
