"""Which inputs each output of a system reads directly (its feedthrough map).

rovctl's blocks declare theirs (``Block.depends``, checked against the
equations by a test). For any other system -- a user's ``control.nlsys``, a linear
``control.ss`` -- :func:`probe_feedthrough` finds it by evaluating the output function,
and :func:`declare_feedthrough` lets the user state it.
"""

from __future__ import annotations

import weakref
from collections.abc import Mapping, Sequence

import control as ct
import numpy as np

from ..core import validation as V

__all__ = [
    "declarations_version",
    "declare_feedthrough",
    "declared_feedthrough",
    "probe_feedthrough",
]


_DECLARED: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
_VERSION = [0]  # bumped by every declaration, so that plans built before it are rebuilt


def declarations_version() -> int:
    """Return a counter that changes whenever :func:`declare_feedthrough` is called."""
    return _VERSION[0]


def declare_feedthrough(
    system: ct.NonlinearIOSystem, depends: Mapping[str, Sequence[str]]
) -> ct.NonlinearIOSystem:
    """Declare which inputs each output of a user's system reads directly.

    rovctl probes the output function of a system it does not know
    (:func:`probe_feedthrough`); a declaration replaces the probe. Use it when the probe
    cannot see a dependence (for example an output that reads an input only inside a
    dead zone) -- the one-pass evaluation raises :class:`rovctl.core.FeedthroughError` when it
    meets such a case.

    Parameters
    ----------
    system : control.NonlinearIOSystem
        The system (not copied).
    depends : mapping of str to sequence of str
        ``{output name: [input names it reads directly]}``; outputs not listed read
        none.

    Returns
    -------
    control.NonlinearIOSystem
        `system`, for chaining.

    Raises
    ------
    ValueError
        For names that are not outputs or inputs of the system.

    Examples
    --------
    >>> import control as ct, rovctl
    >>> sat = ct.nlsys(None, lambda t, x, u, p: [min(max(u[0], -1.0), 1.0)],
    ...                inputs=["v"], outputs=["u"], name="sat")
    >>> _ = rovctl.engine.declare_feedthrough(sat, {"u": ["v"]})
    """
    outs, ins = list(system.output_labels), list(system.input_labels)
    clean = {}
    for y, us in depends.items():
        if y not in outs:
            raise ValueError(f"depends: {y!r} is not an output of {system.name!r}; have {outs}")
        bad = [u for u in us if u not in ins]
        if bad:
            raise ValueError(f"depends[{y!r}]: {bad} are not inputs of {system.name!r}: {ins}")
        clean[y] = tuple(us)
    _DECLARED[system] = {y: clean.get(y, ()) for y in outs}
    _VERSION[0] += 1
    return system


def declared_feedthrough(system: ct.NonlinearIOSystem) -> dict[str, tuple[str, ...]] | None:
    """Return what :func:`declare_feedthrough` recorded for ``system``, or None.

    Parameters
    ----------
    system : control.NonlinearIOSystem
        The system.

    Returns
    -------
    dict or None
        ``{output: inputs it reads}``.
    """
    try:
        return _DECLARED.get(system)
    except TypeError:
        return None


def _call_output(system, t, x, u, params):
    if system.outfcn is None:
        return np.asarray(x, dtype=float).reshape(-1)[: system.noutputs]
    return np.asarray(system.outfcn(t, x, u, params), dtype=float).reshape(-1)


def probe_feedthrough(
    system: ct.NonlinearIOSystem, params: Mapping | None = None, *, seed: int = 0
) -> dict[str, tuple[str, ...]] | None:
    """Find which inputs each output of a system reads directly, by evaluating it.

    The output function is evaluated at several points (states and inputs drawn at
    scales from 1e-2 to 1e3, from a fixed seed) with each input changed in turn by
    amounts of both signs and several sizes; an output that changes reads that input.
    This is what python-control's repeated evaluation of an interconnection relies on
    implicitly; a dependence the probe cannot see (an input read only where no probe
    lands) is caught along the run by the one-pass evaluation
    (:class:`rovctl.core.FeedthroughError`) or can be declared with
    :func:`declare_feedthrough`.

    Parameters
    ----------
    system : control.NonlinearIOSystem
        The system; its ``outfcn`` is called with 1-D arrays, as python-control does.
    params : mapping, optional
        Parameter values passed to the output function; default ``system.params``.
    seed : int, default 0
        Seed of the probe points.

    Returns
    -------
    dict of str to tuple of str
        ``{output: inputs it reads}``.

    Raises
    ------
    FeedthroughError
        When the output function raised at every probe point (the origin, ones, and the
        drawn points): nothing is known of it, and the error names the system, its
        outputs and the user function's own exception (chained as ``__cause__``).
        Declare the map with :func:`declare_feedthrough` if the function is defined
        only where no probe lands.
    ValueError or TypeError
        The function's own, when it raised the same one at every probe point (a check
        of its parameters that fails wherever it is evaluated, as the run would).

    Examples
    --------
    >>> import control as ct
    >>> from rovctl.engine.feedthrough import probe_feedthrough
    >>> sys = ct.nlsys(lambda t, x, u, p: [u[0]], lambda t, x, u, p: [x[0], x[0] + u[1]],
    ...                inputs=2, outputs=2, states=1)
    >>> probe_feedthrough(sys)
    {'y[0]': (), 'y[1]': ('u[1]',)}
    """
    outs, ins = list(system.output_labels), list(system.input_labels)
    if system.outfcn is None or not ins:
        return {y: () for y in outs}
    p = dict(system.params if params is None else params)
    rng = np.random.default_rng(seed)
    ns, ni = system.nstates, system.ninputs
    reads = [set() for _ in outs]
    evaluated = 0
    failures = []
    points = [(0.0, np.zeros(ns), np.zeros(ni)), (0.0, np.ones(ns), np.ones(ni))]
    for scale in (1.0, 1e-2, 10.0, 0.3, 1e3, 3.0):
        x = rng.standard_normal(ns) * scale
        u = rng.standard_normal(ni) * scale
        points.append((float(rng.uniform(0.0, 10.0)), x, u))
    with np.errstate(all="ignore"):
        for t, x, u in points:
            try:
                y0 = _call_output(system, t, x, u, p)
            except Exception as exc:  # a probe point outside the function's domain
                failures.append(exc)
                continue
            evaluated += 1
            for j in range(ni):
                for delta in (1.0 + abs(u[j]), -(0.37 + 0.5 * abs(u[j])), 1e-3 * (1 + abs(u[j]))):
                    u2 = u.copy()
                    u2[j] += delta
                    try:
                        y2 = _call_output(system, t, x, u2, p)
                    except Exception:
                        reads_all = True
                    else:
                        reads_all = False
                    for k in range(len(outs)):
                        if reads_all or not V.same_value(y0[k], y2[k]):
                            reads[k].add(ins[j])
    if evaluated == 0:
        first = failures[0]
        if isinstance(first, (ValueError, TypeError)) and all(
            type(f) is type(first) and str(f) == str(first) for f in failures
        ):
            # the same check fails wherever the function is evaluated (its parameters are
            # refused): the run would raise it too, so it is the error to show
            raise first
        raise V.FeedthroughError(
            f"the output function of system {system.name!r} (outputs "
            f"{', '.join(outs)}) raised at every feedthrough probe point "
            f"({len(failures)} points, the origin among them): "
            f"{type(first).__name__}: {first}; fix it, or declare which inputs each output "
            "reads with rovctl.engine.declare_feedthrough"
        ) from first
    return {y: tuple(u for u in ins if u in reads[k]) for k, y in enumerate(outs)}
