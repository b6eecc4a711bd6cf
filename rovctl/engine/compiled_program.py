r"""The compiled engine's program: a loop's plan traced into one jitted XLA function.

``build_program`` is what :func:`rovctl.engine.compiled.run_compiled` compiles: one
:func:`jax.lax.fori_loop` over the grid, the blocks' own kernels evaluated in the plan's
order, the Runge-Kutta step of :mod:`rovctl.engine.solvers`, the metrics accumulated with
the rules of :mod:`rovctl.core.measures`. :mod:`rovctl.engine.compiled` chooses the engine,
lays out the program's inputs, runs it over the cores and assembles the result.
"""

from __future__ import annotations

import threading

import numpy as np

from ..core.backend import jax_namespace
from ..core.measures import error_integrands, increment_measures, outside_band, running_peak
from .compiled_sampled import (
    PER_RUN,
    SCALAR_PARAM,
    Clock,
    discretized_kernels,
    sequence_namespace,
)
from .compiled_tables import PASSTHROUGH, sample_reader, wired
from .evaluation import evaluator
from .inputs import grid_value
from .replay import RATE_STEP, rate_point
from .solvers import rk_step_values

__all__ = ["LOCK", "CompileError", "Program", "block_kernels", "build_program", "traces"]


class CompileError(ValueError):
    """A loop cannot run on the compiled engine; the message names the block and why."""


LOCK = threading.Lock()
"""Guards the trace counter and the programs' caches (calls come from several threads)."""

_TRACES = [0]


def traces() -> int:
    """Return how many programs have been traced so far (see ``trace_count``)."""
    return _TRACES[0]


def _named(name: str, fn):
    """Wrap a block's kernel so that a failure to trace names the block."""
    if fn is None:
        return None

    def kernel(t, x, u, p, m):
        try:
            return fn(t, x, u, p, m)
        except CompileError:
            raise
        except Exception as exc:
            raise CompileError(
                f"block {name!r} does not compile: its equations must be written against "
                f"the namespace m (m.where instead of if on a value, no float(), no math or "
                f"numpy functions): {type(exc).__name__}: {exc}"
            ) from None

    return kernel


class Program:
    """A compiled program and the chunk sizes it has run (traced and compiled) with.

    The first call with inputs of new shapes traces and compiles; concurrent first calls
    of the same shapes (a program shared by batches run from threads) wait for it, trace
    once, and then run side by side.
    """

    def __init__(self, fn) -> None:
        self.fn = fn
        self.sizes: set = set()
        self._compiled: set = set()
        self._compiling: dict = {}

    def __call__(self, *args):
        """Run the compiled function on the program's inputs."""
        shapes = tuple(np.shape(a) for a in _leaves(args))
        if shapes in self._compiled:
            return self.fn(*args)
        with LOCK:
            lock = self._compiling.setdefault(shapes, threading.Lock())
        with lock:
            if shapes not in self._compiled:  # the first: traces and compiles
                out = self.fn(*args)
                self._compiled.add(shapes)
                return out
        return self.fn(*args)  # those that waited run at once, not one after another


def _leaves(tree) -> list:
    """Return the arrays of a program's inputs (tuples, lists and dicts of arrays)."""
    if isinstance(tree, (tuple, list)):
        return [leaf for v in tree for leaf in _leaves(v)]
    if isinstance(tree, dict):
        return [leaf for k in sorted(tree) for leaf in _leaves(tree[k])]
    return [tree]


def build_program(jax, plan, rec, st, layout, inputs, flat, seqs, capacity=None, tabbed=()):
    """Return the jitted program of a plan for one static layout.

    One loop over the grid points ``k = 0 .. n_points - 1``. A continuous-time loop: at
    ``k > 0`` one Runge-Kutta step, then the signals and derivative at the new point (the
    next step's first stage); at a kept sample the state is stored (row ``k // decimate``
    of a buffer, a scratch row otherwise) and the kept signals (and rates, by
    :func:`rovctl.engine.replay.rate_point`) are computed after the loop from the stored
    states, all samples at once (the same kernels, vectorised over time); a run whose kept
    signal is non-finite at a sample is non-finite from there, as in the NumPy engine. A
    discrete-time loop: at each sample the signals and every subsystem's next state (a
    discretized one's substeps, :mod:`rovctl.engine.compiled_sampled`), the kept signals
    stored as they are computed; its sample time, number of samples and substeps are
    inputs (``clock``, :func:`rovctl.engine.compiled_sampled.clock_inputs`), its buffers
    sized for ``capacity`` samples. Then, for both, the finiteness check and the sample's
    contribution to the metrics (a dead run's metrics are NaN whenever it died).

    The subsystems of time alone in `tabbed` (indices in ``flat.params``,
    :mod:`rovctl.engine.compiled_tables`) read their outputs from the host's tables: the
    loop's own as extra rows of ``G`` and ``S`` after the callable inputs', a discretized
    system's from its table in ``H``.
    """
    jnp = jax.numpy
    base = jax_namespace()
    lax = jax.lax
    tableau = st.tableau
    sampled = bool(plan.dt)
    # the samples the buffers hold: a sampled loop's own number of samples is an input
    size = capacity if sampled and capacity else st.grid.n_points

    def named(system):
        return tuple(_named(system.name, k) for k in block_kernels(system))

    kernels = [named(part.system) if part.block else None for part in plan.parts]
    top = [i for i in tabbed if i < len(plan.parts)]
    for i in top:
        kernels[i] = PASSTHROUGH
    eplan = wired(plan, top, len(inputs))
    ntab = sum(plan.parts[i].system.noutputs for i in top)
    inner, iwired = {}, {}
    for i, (start, ip) in flat.inner.items():
        mine = [j for j in range(len(ip.parts)) if start + j in tabbed]
        inner[i] = [PASSTHROUGH if j in mine else named(q.system) for j, q in enumerate(ip.parts)]
        iwired[i] = (wired(ip, mine, ip.ne), bool(mine))
    keep = st.keep is not None
    d = st.decimate
    nt = (size - 1) // d + 1
    u_get, err_get, nint = rec.u_get, rec.err_get, len(rec.names)
    settle = tuple(g for _, g, _ in rec.settle)
    caps = [[g for _, g in c] for c in rec.cap]
    out_get = rec.out_get if keep else []
    rate_get = rec.rate_get
    checks = [(ev.part, k) for ev in plan.order for k in ev.check]
    on_grid = [i for i, kind in enumerate(inputs) if kind == "grid"]
    funs = [i for i, kind in enumerate(inputs) if kind == "fun"]

    def program(X0, P, tol, consts, U, T, G, S, tables, clock, H):
        with LOCK:
            _TRACES[0] += 1
        n = X0.shape[1]
        if sampled:  # the sample time and the number of samples are inputs
            grid = Clock(st.grid, clock["dt"], clock["n"])
            npts = clock["n"]
            m = sequence_namespace(base, seqs, tables, jnp, (st.grid.dt, clock["dt"]))
        else:
            grid, npts = st.grid, st.grid.n_points
            m = sequence_namespace(base, seqs, tables, jnp) if seqs else base
        numbers, per_run = iter(P[0]), iter(P[1])

        def value(kind):
            if kind == SCALAR_PARAM:
                return next(numbers)
            return next(per_run) if kind == PER_RUN else kind.value

        params = [{k: value(kind) for k, kind in part} for part in layout]

        def rows(values):
            if not values:
                return jnp.zeros((0, n))
            return jnp.stack([jnp.broadcast_to(v, (n,)) for v in values])

        ks = list(kernels)
        tabs = iter(H)
        for j, (i, (start, ip)) in enumerate(flat.inner.items()):
            own = params[start : start + len(ip.parts)]
            ipl, mine = iwired[i]
            # a program with tabulated blocks is the loop's own (not shared): its grid
            extra = sample_reader(jnp, next(tabs), st.grid) if mine else None
            h, steps = clock["h"][j], clock["steps"][j]
            ks[i] = discretized_kernels(
                jax, plan.parts[i], ipl, inner[i], own, m, rows, h, steps, extra
            )
        found = []  # per checked output: the runs where it changed (the plan's check)

        def checker(t, i, check, old, new):
            for k in check:
                a, b = old[k], new[k]
                found.append(jnp.broadcast_to(~((a == b) | ((a != a) & (b != b))), (n,)))

        rhs, outputs = evaluator(
            eplan, ks, params[: len(plan.parts)], m, None, checker if checks else None
        )
        both = rhs.with_outputs

        def at(t, k, stage=None):
            # the inputs at grid point k, or at a stage of the step from point k
            E = []
            for i, kind in enumerate(inputs):
                if kind == "grid":
                    E.append(grid_value(T, U[on_grid.index(i)], t, jnp))
                elif kind == "fun":  # tabulated on the host (compiled_sampled)
                    j = funs.index(i)
                    E.append(G[j, k] if stage is None else S[j, k, stage])
                else:
                    E.append(consts[i])
            for r in range(len(funs), len(funs) + ntab):  # the tabulated blocks' outputs
                E.append(G[r, k] if stage is None else S[r, k, stage])
            return E

        def measure(c, k, t, Y, E, ok):
            F = []
            for g in err_get:
                F += error_integrands(g(Y, E), t)
            u = None if u_get is None else jnp.broadcast_to(u_get(Y, E), (n,))
            if u is not None:
                F.append(u * u)
            F = rows(F)
            ok = ok & jnp.isfinite(F).all(0)
            c["dead_at"] = jnp.where((c["dead_at"] == npts) & ~ok, k, c["dead_at"])
            c["acc"] = c["acc"] + F * grid.weight(k, m)
            if u is not None:
                moved = k > 0
                tv, rev, last_sign, u_prev, peak = c["chattering"]
                dv, rv, ls = increment_measures(u - u_prev, last_sign, m)
                c["chattering"] = (
                    jnp.where(moved, tv + dv, tv),
                    jnp.where(moved, rev + rv, rev),
                    jnp.where(moved, ls, last_sign),
                    u,
                    running_peak(peak, u, m),
                )
            if settle:
                out = rows([outside_band(g(Y, E), tol[j]) for j, g in enumerate(settle)])
                c["last_out"] = jnp.where(out, k, c["last_out"])
                # the settling sample: inside now, outside at k - 1 (or never outside)
                c["cap"] = tuple(
                    jnp.where(c["last_out"][j] == k - 1, rows([g(Y, E) for g in cap]), old)
                    if cap
                    else old
                    for j, (cap, old) in enumerate(zip(caps, c["cap"], strict=True))
                )
            c["final"] = rows([g(Y, E) for g in err_get])
            return c

        def body(k, c):
            t = grid.times(k, m)
            stages = iter(range(tableau.n_stages - 1))  # the step's stages, in order

            def deriv(tt, yy):
                return rows(both(tt, list(yy), at(tt, k - 1, next(stages)))[0])

            stepped = rk_step_values(deriv, grid.times(k - 1, m), t, c["y"], c["k0"], tableau)
            y = jnp.where(k > 0, stepped, c["y"])
            E = at(t, k)
            dx, Y = both(t, list(y), E)
            k0 = rows(dx)
            ok = jnp.isfinite(y).all(0) & jnp.isfinite(k0).all(0)
            c = measure(dict(c, y=y, k0=k0), k, t, Y, E, ok)
            if keep:
                # row k // d of a kept sample, the scratch row nt otherwise
                row = k if d == 1 else jnp.where(k % d == 0, k // d, nt)
                c["states"] = lax.dynamic_update_slice(c["states"], y[None], (row, 0, 0))
            return c

        def sample(k, c):
            t = grid.times(k, m)
            E = at(t, k)
            found.clear()
            nxt, Y = both(t, list(c["y"]), E)
            ok = jnp.isfinite(c["y"]).all(0)
            if keep:
                slab = rows([g(Y, E) for g in out_get])
                here = k % d == 0
                ok = ok & (~here | jnp.isfinite(slab).all(0))
                row = k if d == 1 else jnp.where(here, k // d, nt)
                c["series"] = lax.dynamic_update_slice(c["series"], slab[None], (row, 0, 0))
            if checks:
                c["stale"] = jnp.where((c["stale"] == npts) & rows(found), k, c["stale"])
            c = measure(c, k, t, Y, E, ok)
            c["y"] = rows(nxt)
            return c

        zeros = jnp.zeros((n,))
        c = {
            "y": X0,
            "dead_at": jnp.full((n,), npts),
            "acc": jnp.zeros((nint, n)),
            "final": jnp.zeros((len(err_get), n)),
            "last_out": jnp.full((len(settle), n), -1, dtype=jnp.int64),
            "cap": tuple(jnp.full((len(cap), n), jnp.nan) for cap in caps),
        }
        if not sampled:
            c["k0"] = jnp.zeros_like(X0)
        if u_get is not None:
            c["chattering"] = (zeros, zeros, zeros, zeros, zeros)
        if checks:
            c["stale"] = jnp.full((len(checks), n), npts)
        if keep:
            shape = (nt + 1, len(out_get), n) if sampled else (nt + 1, *X0.shape)
            c["series" if sampled else "states"] = jnp.zeros(shape)
        c = lax.fori_loop(0, npts, sample if sampled else body, c)
        out = {k: c[k] for k in ("acc", "final", "last_out", "cap")}
        if checks:
            out["stale"] = c["stale"]
        dead_at = c["dead_at"]
        if keep:
            kept_at = jnp.arange(nt) * d
            if sampled:
                series = c["series"][:nt]
            else:

                def kept(t, k, y):
                    E = at(t, k)
                    if not rate_get:
                        Y = outputs(t, list(y), E)
                        return rows([g(Y, E) for g in out_get])
                    dx, Y = both(t, list(y), E)
                    Yp = outputs(t, list(rate_point(y, rows(dx))), E)
                    rates = [(g(Yp, E) - g(Y, E)) / RATE_STEP for g in rate_get]
                    return rows([g(Y, E) for g in out_get] + rates)

                kept_t = grid.times(kept_at, m)
                series = jax.vmap(kept)(kept_t, kept_at, c["states"][:nt])
                bad = ~jnp.isfinite(series).all(1)
                dead_at = jnp.minimum(dead_at, jnp.where(bad, kept_at[:, None], npts).min(0))
                out["states"] = c["states"][:nt]
            out["series"] = jnp.where(kept_at[:, None, None] >= dead_at, jnp.nan, series)
        out["live"] = dead_at == npts
        out["ntime"] = jnp.where(out["live"], jnp.nan, grid.times(dead_at, m))
        if u_get is not None:
            tv, rev, _, _, peak = c["chattering"]
            out["chattering"] = (tv, rev, peak)
        return out

    return Program(jax.jit(program))


def block_kernels(block) -> tuple:
    """Return a block's kernels ``(output, dynamics, step)``."""
    return block.kernel_output, block.kernel_dynamics, block.kernel_step
