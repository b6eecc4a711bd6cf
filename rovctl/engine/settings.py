"""Run settings shared by every engine: horizon and step, memory, the solver's tableau."""

from __future__ import annotations

import os

from ..core import validation as V
from .solvers import FixedStepSolver, Tableau, get_solver

__all__ = [
    "MEMORY_FRACTION",
    "available_memory",
    "check_horizon",
    "check_memory",
    "check_sample_time",
    "fixed_step_tableau",
]


def check_horizon(t_final, dt) -> tuple[float, float]:
    """Check a horizon and step; return them as floats.

    Parameters
    ----------
    t_final : float
        Horizon, s; finite and > 0.
    dt : float
        Step, s; in ``(0, t_final]``.

    Returns
    -------
    tuple of float
        ``(t_final, dt)``.

    Raises
    ------
    TypeError
        If either is not a real number.
    ValueError
        If either is out of range.
    """
    tf = V.positive("t_final", t_final)
    h = V.positive("dt", dt)
    if h > tf * (1 + 1e-12):
        raise ValueError(f"dt must lie in (0, t_final] = (0, {tf:g}] s, got {dt!r}")
    return tf, h


def check_sample_time(system, dt) -> float:
    """Return the step of a discrete-time system's run: its sample time.

    Parameters
    ----------
    system : control.InputOutputSystem
        A discrete-time system (``system.dt`` > 0, e.g. a :func:`rovctl.sampled_loop`).
    dt : float or None
        The step asked for, s: None, or the sample time itself.

    Returns
    -------
    float
        ``system.dt``, s.

    Raises
    ------
    TypeError
        If `dt` is not a number.
    ValueError
        If `dt` differs from the sample time.
    """
    import math

    step = float(system.dt)
    if dt is not None and not math.isclose(V.number("dt", dt), step, rel_tol=1e-12):
        raise ValueError(
            f"dt = {dt!r} s differs from the sample time of discrete-time system "
            f"{system.name!r}, {step:g} s; leave dt out or give the sample time"
        )
    return step


def available_memory() -> int | None:
    """Return the memory available to this process, bytes (None if unknown)."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, ValueError, OSError):
        return None


MEMORY_FRACTION = 0.8
"""Share of the available memory a run may plan to use before it is refused."""


def check_memory(nbytes: float, what: str, *, t_final: float, dt: float) -> None:
    """Refuse, before allocating, a run whose arrays would not fit in memory.

    Parameters
    ----------
    nbytes : float
        Estimated size of the arrays, bytes.
    what : str
        What they are, for the message (e.g. "the time series of 12 outputs").
    t_final, dt : float
        Horizon and step, s, named in the message.

    Raises
    ------
    ValueError
        Naming ``t_final`` and ``dt`` with the estimate, when it exceeds
        :data:`MEMORY_FRACTION` of the available memory.
    """
    avail = available_memory()
    if avail is None or nbytes <= MEMORY_FRACTION * avail:
        return
    raise ValueError(
        f"t_final = {t_final:g} s with dt = {dt:g} s gives {t_final / dt:.3g} steps; "
        f"{what} would need about {nbytes / 2**30:.3g} GiB, more than the "
        f"{MEMORY_FRACTION * avail / 2**30:.3g} GiB available; shorten t_final, raise dt, "
        "keep fewer outputs, decimate or run fewer runs at a time (simulate_batch with "
        "metrics_only=True keeps memory independent of the horizon)"
    )


def fixed_step_tableau(solver) -> Tableau:
    """Return the `Tableau` of a fixed-step solver given by name or class.

    Parameters
    ----------
    solver : str or type
        ``'ode1'`` ... ``'ode5'`` or any :class:`rovctl.engine.solvers.FixedStepSolver`
        subclass (a user's own Butcher tableau included).

    Returns
    -------
    Tableau
        Its coefficients.

    Raises
    ------
    ValueError
        For an unknown name, or an adaptive solver (such as scipy's ``RK45``): a batch
        steps every run on one grid.
    """
    cls = get_solver(solver)
    if not (isinstance(cls, type) and issubclass(cls, FixedStepSolver)) or cls.tableau is None:
        raise ValueError(
            f"solver must be a fixed-step method ('ode1' ... 'ode5' or a FixedStepSolver "
            f"subclass) for batch runs, got {getattr(cls, '__name__', cls)!r}: an adaptive "
            "solver chooses its own steps for each run (rovctl.simulate accepts it)"
        )
    return cls.tableau
