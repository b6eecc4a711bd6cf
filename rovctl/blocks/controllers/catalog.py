"""The controller designs by name: one list, one factory each.

Every entry point that takes a design by name (``rovctl simulate``, ``sweep``, ``bounds``,
``audit``, ``tune``, the design registry of :mod:`rovctl.studies.registry`) reads
:data:`DESIGN_NAMES` and :func:`controller_factories`.
"""

from __future__ import annotations

from collections.abc import Callable

from .fixed_time import ftsmc
from .ism import toism
from .ntsmc import controller

__all__ = ["DESIGN_NAMES", "FINITE_TIME_EXPONENTS", "controller_factories", "design_key"]

DESIGN_NAMES = ("ntsmc1", "ntsmc2", "antsmc1", "antsmc2", "ntsmc1_ft", "toism", "ftsmc")
"""Every controller design rovctl builds by name, in report order: the thesis's four,
NTSMC1 with finite-time exponents, TOISM and FTSMC."""

FINITE_TIME_EXPONENTS = {"alpha2": 1.0 / 3.0, "alpha4": 0.5}
"""NTSMC1's surface exponents in the finite-time regime: alpha2 = alpha4 / (2 - alpha4)
with 0 < alpha4 < 1 (Bhat and Bernstein's homogeneous double integrator)."""


def controller_factories() -> dict[str, Callable]:
    """Return the factory of every controller design of :data:`DESIGN_NAMES`, by name.

    Each takes the design's keyword overrides (``a1_hat=...``) and builds the block
    without theorem warnings (the thesis's own gains raise them).

    Returns
    -------
    dict of str to callable
        ``{name: factory(**kwargs) -> Block}``, in :data:`DESIGN_NAMES`'s order.
    """

    def thesis(d):
        return lambda **kw: controller(d, **{"warn": False, **kw})

    out = {d: thesis(d) for d in ("ntsmc1", "ntsmc2", "antsmc1", "antsmc2")}
    out["ntsmc1_ft"] = lambda **kw: controller(
        "ntsmc1", **{"warn": False, **FINITE_TIME_EXPONENTS, **kw}
    )
    out["toism"] = toism
    out["ftsmc"] = ftsmc
    return out


def design_key(name: str) -> str:
    """Return a design's name as the lists hold it: lower case, ``-`` read as ``_``.

    Parameters
    ----------
    name : str
        A design name as a user writes it (``'NTSMC1'``, ``'ntsmc1-ft'``).

    Returns
    -------
    str
        The key (``'ntsmc1'``, ``'ntsmc1_ft'``); not checked against any list.

    Examples
    --------
    >>> design_key("NTSMC1-FT")
    'ntsmc1_ft'
    """
    return str(name).lower().replace("-", "_")
