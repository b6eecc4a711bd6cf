r"""What an audit draws: its checked arguments, the keys resolved on the loop, the draws.

The first step of :func:`rovctl.audit`: the design (:func:`audit_spec`), the ranges and
bands (:func:`check_ranges`, :func:`check_tol`), and the draws of every run
(:func:`draw_runs`): a given range replaces the design's default draw of the same state
or parameter, the other defaults stay, and every draw is made up front from one seed.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping

import control as ct
import numpy as np

from ...core import validation as V
from ...engine.plan import LoopPlan
from ..registry import AuditDesign, audit_design, loop_design

__all__ = ["audit_spec", "check_ranges", "check_tol", "draw_runs", "resolve_key"]


def resolve_key(plan: LoopPlan, key: str) -> tuple[str, str]:
    """Map a range key to ``('x0', state label)`` or ``('param', parameter key)``.

    Parameters
    ----------
    plan : rovctl.engine.plan.LoopPlan
        The audited loop's plan.
    key : str
        A state label, a parameter (``'name'`` or ``'block.name'``), or the deprecated
        short state name (``'theta'`` for ``'plant_theta'``, with a DeprecationWarning).

    Returns
    -------
    tuple of str
        What the key draws and its target.

    Raises
    ------
    ValueError
        For a key that is neither a state nor a parameter of the loop.
    """
    states = plan.state_labels
    if key in states:
        return "x0", key
    hits = [s for s in states if s.endswith("_" + key)]
    if len(hits) == 1 and "." not in key:
        warnings.warn(
            f"ranges: the key {key!r} is deprecated; name the state by its label "
            f"{hits[0]!r} (one key dialect for states and parameters everywhere)",
            DeprecationWarning,
            stacklevel=5,
        )
        return "x0", hits[0]
    try:
        plan.resolve_params({key: 1.0}, validate=False, where="ranges")
    except ValueError:
        raise ValueError(
            f"ranges: unknown key {key!r}; keys are state labels {states}, parameters "
            "('name' for every block that has it) or 'block.parameter'"
        ) from None
    except TypeError:
        pass  # a parameter whose value cannot be 1.0 is still a parameter
    return "param", key


def check_ranges(ranges: Mapping) -> dict[str, tuple[float, float]]:
    """Return the checked ranges ``{key: (low, high)}``, low <= high, finite.

    Parameters
    ----------
    ranges : mapping of str to (float, float)
        The uniform draws.

    Returns
    -------
    dict of str to (float, float)
        The ranges as floats.

    Raises
    ------
    TypeError
        For `ranges` that is not a mapping, or a bound that is not a number.
    ValueError
        For an entry that is not a pair, a non-finite bound or low > high.
    """
    if not isinstance(ranges, Mapping):
        raise TypeError(f"ranges must be a dict of NAME: (low, high), got {ranges!r}")
    out = {}
    for key, rng in ranges.items():
        lo, hi = V.range_pair(f"ranges[{key!r}]", rng)
        out[str(key)] = (lo, hi)
    return out


def check_tol(spec: AuditDesign, tol) -> dict[str, float]:
    """Return the settling bands per signal: the design's, overridden by `tol`.

    Parameters
    ----------
    spec : AuditDesign
        The audited design (its default bands ``spec.tol``).
    tol : float, mapping of str to float, or None
        One band for every signal, bands by signal, or None (the defaults).

    Returns
    -------
    dict of str to float
        The band of each signal, > 0.

    Raises
    ------
    ValueError
        For an unknown signal or a band <= 0.
    """
    if tol is None:
        return dict(spec.tol)
    if isinstance(tol, Mapping):
        out = dict(spec.tol)
        for k, v in tol.items():
            if k not in out:
                raise ValueError(f"tol: unknown signal {k!r}; signals are {sorted(out)}")
            out[k] = v
    else:
        out = dict.fromkeys(spec.tol, tol)
    return {k: V.positive(f"tol[{k!r}]", v) for k, v in out.items()}


def audit_spec(design, ranges) -> AuditDesign:
    """Return the audit's design: a registered name, or a user's loop with its ranges.

    Parameters
    ----------
    design : str or control.NonlinearIOSystem
        A name of :data:`rovctl.studies.registry.AUDIT_DESIGNS` or a loop holding one of
        rovctl's controllers.
    ranges : mapping or None
        The given draws (required for a loop).

    Returns
    -------
    AuditDesign
        The design.

    Raises
    ------
    ValueError
        For an unknown name, or a loop without `ranges`.
    """
    if not isinstance(design, ct.NonlinearIOSystem):
        return audit_design(design)
    spec = loop_design(design, ranges)
    if not spec.ranges:
        raise ValueError(
            f"ranges: give the draws for loop {design.name!r} (state labels "
            f"{list(design.state_labels)} or parameters), e.g. {{'plant_theta': (-1, 1)}}"
        )
    return spec


def draw_runs(plan: LoopPlan, base: dict, given: dict, n: int, seed: int):
    """Return where each range draws, the ranges used and the draws of `n` runs.

    Parameters
    ----------
    plan : rovctl.engine.plan.LoopPlan
        The audited loop's plan.
    base : dict of str to (float, float)
        The design's default ranges.
    given : dict of str to (float, float)
        The user's ranges; each replaces the default draw of the same state or
        parameter (overriding a gain must not pin the initial state).
    n : int
        Number of runs.
    seed : int
        Seed of ``numpy.random.default_rng``; the draws are made in the order of the
        ranges used (the defaults kept, then the given ones).

    Returns
    -------
    tuple
        ``(where, ranges, drawn)``: key -> ``('x0' or 'param', target)``, the ranges
        used, and key -> draws of shape (n,).
    """
    where = {k: resolve_key(plan, k) for k in given}
    targets = set(where.values())
    for k in base:
        if k not in given and resolve_key(plan, k) not in targets:
            where[k] = resolve_key(plan, k)
    rng_used = {k: base[k] for k in base if k in where and k not in given} | given
    gen = np.random.default_rng(seed)
    drawn = {k: gen.uniform(lo, hi, n) for k, (lo, hi) in rng_used.items()}
    return where, rng_used, drawn
