"""A response read by its named outputs: settling and reaching times, convergence type.

The readers of a :class:`control.TimeResponseData` (or a batch result's kept outputs) by
output name: :func:`measured_settling` (the settling rule of
:func:`rovctl.analysis.settling_time`), :func:`reaching_time` (the same for the sliding
variable) and :func:`classify_response` (the gauge of
:func:`rovctl.analysis.convergence.classify_convergence`).
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from .convergence import ConvergenceResult, classify_convergence
from .metrics import settling_time

__all__ = ["classify_response", "measured_settling", "reaching_time"]


def _signal(response, signal: str):
    if getattr(response, "outputs", None) is None:
        raise ValueError(
            "response has no time series (a metrics-only batch); pass settling={signal: tol} "
            "to rovctl.simulate_batch and read metrics['settle_<signal>']"
        )
    labels = list(getattr(response, "output_labels", []) or [])
    if signal not in labels:
        raise ValueError(f"signal {signal!r} is not an output of the response; have {labels}")
    y = np.asarray(response.outputs, dtype=float)
    i = labels.index(signal)
    if y.ndim == 1:  # a squeezed single-output response
        return np.asarray(response.time, dtype=float), y
    return np.asarray(response.time, dtype=float), (y[i] if y.ndim == 2 else y[:, i, :])


def measured_settling(response, signal: str, tol: float):
    """Settling time of a named output of a response to the band ``|y| <= tol``.

    Wraps :func:`rovctl.analysis.settling_time`: the first sample time after which the
    signal stays inside the band until the end of the run (``inf`` if it ends outside).

    Parameters
    ----------
    response : control.TimeResponseData or batch result
        A response with ``time``, ``outputs`` and ``output_labels`` (as from
        :func:`rovctl.simulate`), or a batch result whose ``outputs`` have shape
        (n_runs, n_outputs, n_times).
    signal : str
        Output name, e.g. ``'e1'``, ``'e2'``, ``'s'``.
    tol : float
        Half-width of the band, in the signal's unit; > 0.

    Returns
    -------
    float or numpy.ndarray
        Settling time in s; shape (n_runs,) for a batch result.

    Examples
    --------
    >>> import numpy as np, control as ct
    >>> from rovctl.analysis.responses import measured_settling
    >>> t = np.linspace(0.0, 10.0, 1001)
    >>> resp = ct.TimeResponseData(t, np.exp(-t)[None], output_labels=["e1"], issiso=False)
    >>> round(measured_settling(resp, "e1", 1e-2), 2)  # ln(100) = 4.605...
    4.61
    """
    if not (isinstance(tol, (int, float, np.floating)) and math.isfinite(tol) and tol > 0):
        raise ValueError(f"tol must be a finite number > 0, got {tol!r}")
    if not isinstance(signal, str):
        raise ValueError(f"signal must be an output name (str), got {signal!r}")
    t, y = _signal(response, signal)
    return settling_time(t, y, float(tol))


def reaching_time(response, signal: str = "s", tol: float | None = None):
    """Reaching time of the sliding variable: settling time of ``s`` to ``|s| <= tol``.

    The same call as :func:`measured_settling` with the sliding variable as the default
    signal.

    Parameters
    ----------
    response : control.TimeResponseData or batch result
        As for :func:`measured_settling`.
    signal : str, default 's'
        Name of the sliding-variable output.
    tol : float
        Band half-width for ``s``; > 0. (Passing it second, ``reaching_time(resp,
        1e-3)``, the former order, still works with a deprecation warning.)

    Returns
    -------
    float or numpy.ndarray
        Reaching time in s (``inf`` if ``s`` ends outside the band).
    """
    if not isinstance(signal, str):
        warnings.warn(
            "reaching_time(response, tol) is deprecated; use reaching_time(response, "
            "signal, tol) (the order of measured_settling)",
            DeprecationWarning,
            stacklevel=2,
        )
        signal, tol = ("s" if tol is None else tol), signal
    if tol is None:
        raise TypeError("reaching_time: tol (the band half-width) is required")
    return measured_settling(response, signal, tol)


def classify_response(
    response, signal: str, *, floor: float | None = None, min_decades: float = 2.0
) -> ConvergenceResult | list[ConvergenceResult]:
    """Apply :func:`classify_convergence` to a named output of a response.

    Parameters
    ----------
    response : control.TimeResponseData or batch result
        As for :func:`measured_settling`.
    signal : str
        Output name.
    floor : float, optional
        Numerical floor, see :func:`classify_convergence`.
    min_decades : float, default 2
        See :func:`classify_convergence`.

    Returns
    -------
    ConvergenceResult or list of ConvergenceResult
        One result, or one per run for a batch result.
    """
    t, y = _signal(response, signal)
    if y.ndim == 1:
        return classify_convergence(t, y, floor=floor, min_decades=min_decades)
    return [classify_convergence(t, row, floor=floor, min_decades=min_decades) for row in y]
