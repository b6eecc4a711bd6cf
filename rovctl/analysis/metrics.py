r"""Performance criteria of section 5.2.1.1 and a measured chattering index.

IAE, ITAE and ISV are eqs. 5.3-5.5, computed with the trapezoidal rule on the
simulated grid (the thesis uses MATLAB's ``trapz(t, X)``); ISE is the usual
:math:`\int e^2\,dt`. The chattering index turns Table 5.2's qualitative "chattering"
row into numbers.
"""

from __future__ import annotations

import warnings
from dataclasses import asdict, dataclass

import control as ct
import numpy as np

from ..core.measures import (
    DEFAULT_CUTOFF_HZ,
    hf_power_fraction,
    is_reversal,
    outside_band,
    settle_from_last_outside,
    trapezoid_weights,
    variation,
)

__all__ = [
    "ChatteringIndex",
    "chattering_index",
    "iae",
    "ise",
    "isv",
    "itae",
    "performance",
    "settling_time",
]


def _trapezoid(f, t):
    """Trapezoidal integral of ``f`` (shape (..., n)) on ``t`` via the shared weights."""
    return f @ trapezoid_weights(t)


def _pair(t, x, name: str):
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"t must be a 1-D array of at least 2 times, got shape {t.shape}")
    if x.shape[-1] != t.size:
        raise ValueError(f"{name} must have {t.size} samples on its last axis, got {x.shape}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(x))):
        raise ValueError(f"t and {name} must be finite")
    if np.any(np.diff(t) <= 0):
        raise ValueError("t must be strictly increasing")
    return t, x


def iae(t, e):
    """Integral of the absolute error, equation 5.3: ``trapz(|e|, t)``.

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing times, s.
    e : array_like, shape (..., n)
        Error samples on `t` (any leading batch shape), in the error's unit.

    Returns
    -------
    float or numpy.ndarray
        IAE in unit·s, shape ``e.shape[:-1]``.

    Raises
    ------
    ValueError
        If `t` is not a strictly increasing 1-D array of at least 2 times, the signal
        does not have ``len(t)`` samples on its last axis, or either holds non-finite or
        non-numeric values.

    Examples
    --------
    >>> import numpy as np, rovctl.analysis.metrics as rm
    >>> t = np.linspace(0.0, 2.0, 3)
    >>> float(rm.iae(t, [1.0, -1.0, 1.0]))
    2.0
    """
    t, e = _pair(t, e, "e")
    return _trapezoid(np.abs(e), t)


def itae(t, e):
    """Integral of time times absolute error, equation 5.4: ``trapz(t |e|, t)``.

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing times, s.
    e : array_like, shape (..., n)
        Error samples on `t`.

    Returns
    -------
    float or numpy.ndarray
        ITAE in unit·s^2, shape ``e.shape[:-1]``.

    Raises
    ------
    ValueError
        If `t` is not a strictly increasing 1-D array of at least 2 times, the signal
        does not have ``len(t)`` samples on its last axis, or either holds non-finite or
        non-numeric values.

    Examples
    --------
    >>> import numpy as np, rovctl.analysis.metrics as rm
    >>> float(rm.itae([0.0, 1.0, 2.0], [1.0, 1.0, 1.0]))
    2.0
    """
    t, e = _pair(t, e, "e")
    return _trapezoid(t * np.abs(e), t)


def ise(t, e):
    """Integral of the squared error, ``trapz(e^2, t)``.

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing times, s.
    e : array_like, shape (..., n)
        Error samples on `t`.

    Returns
    -------
    float or numpy.ndarray
        ISE in unit^2·s, shape ``e.shape[:-1]``.

    Raises
    ------
    ValueError
        If `t` is not a strictly increasing 1-D array of at least 2 times, the signal
        does not have ``len(t)`` samples on its last axis, or either holds non-finite or
        non-numeric values.

    Examples
    --------
    >>> import rovctl.analysis.metrics as rm
    >>> float(rm.ise([0.0, 1.0], [2.0, 2.0]))
    4.0
    """
    t, e = _pair(t, e, "e")
    return _trapezoid(e * e, t)


def isv(t, u):
    """Integral of the squared control input, equation 5.5: ``trapz(u^2, t)``.

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing times, s.
    u : array_like, shape (..., n)
        Control input samples on `t`.

    Returns
    -------
    float or numpy.ndarray
        ISV in unit^2·s, shape ``u.shape[:-1]``.

    Raises
    ------
    ValueError
        If `t` is not a strictly increasing 1-D array of at least 2 times, the signal
        does not have ``len(t)`` samples on its last axis, or either holds non-finite or
        non-numeric values.

    Examples
    --------
    >>> import rovctl.analysis.metrics as rm
    >>> float(rm.isv([0.0, 1.0], [3.0, 3.0]))
    9.0
    """
    t, u = _pair(t, u, "u")
    return _trapezoid(u * u, t)


def settling_time(t, x, tol: float):
    r"""Return the time after which ``|x|`` stays within a tolerance band until the end of the run.

    The settling time is the first sample time :math:`t_k` such that
    :math:`|x(t_j)| \le` `tol` for every :math:`j \ge k`. A signal that is outside the
    band at the last sample has not settled: the result is ``inf``.

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing times, s.
    x : array_like, shape (..., n)
        Signal samples (an error, the sliding variable, ...), any leading batch shape.
    tol : float
        Half-width of the band, in the signal's unit; > 0.

    Returns
    -------
    float or numpy.ndarray
        Settling time in s (``t[0]`` if the signal starts and stays inside), ``inf`` if
        not settled; shape ``x.shape[:-1]``.

    Raises
    ------
    TypeError
        If `tol` is not a number.
    ValueError
        If `tol` is not finite and > 0, `t` is not a strictly increasing 1-D array of at
        least 2 times, or `x` does not have ``len(t)`` finite samples on its last axis.

    Examples
    --------
    >>> import rovctl.analysis.metrics as rm
    >>> float(rm.settling_time([0.0, 1.0, 2.0, 3.0], [5.0, 0.5, 0.01, 0.0], 0.1))
    2.0
    >>> float(rm.settling_time([0.0, 1.0, 2.0], [0.0, 0.0, 1.0], 0.1))
    inf
    """
    t, x = _pair(t, x, "x")
    if not (np.isfinite(tol) and tol > 0):
        raise ValueError(f"tol must be a finite number > 0, got {tol!r}")
    outside = outside_band(x, tol)
    n = t.size
    # index of the last sample outside the band (-1 if none)
    last = np.where(outside.any(axis=-1), n - 1 - np.argmax(outside[..., ::-1], axis=-1), -1)
    res = settle_from_last_outside(t, last)
    return res if res.ndim else float(res)


@dataclass(frozen=True)
class ChatteringIndex:
    r"""Measured chattering of a control signal.

    Attributes
    ----------
    total_variation_rate : float
        :math:`\sum |u_{k+1} - u_k| / (t_n - t_0)`, unit/s. A smooth signal has the
        total variation of its slow motion; switching adds about twice the switching
        amplitude per switch.
    hf_power_fraction : float
        Share of the signal's power (mean removed) above `cutoff_hz`, in [0, 1].
    cutoff_hz : float
        Frequency separating "slow" from "high-frequency", Hz.
    reversals_per_second : float
        Sign changes of the increment :math:`u_{k+1} - u_k` per second: direction
        reversals, which a chattering signal has at up to the sample rate. (Formerly
        ``switches_per_second``, a deprecated alias.)
    """

    total_variation_rate: float
    hf_power_fraction: float
    cutoff_hz: float
    reversals_per_second: float

    @property
    def switches_per_second(self) -> float:
        """Deprecated alias of ``reversals_per_second``."""
        warnings.warn(
            "ChatteringIndex.switches_per_second is deprecated; use reversals_per_second",
            DeprecationWarning,
            stacklevel=2,
        )
        return self.reversals_per_second

    def as_dict(self) -> dict:
        """Return the fields as a plain dict (for JSON)."""
        return asdict(self)


def chattering_index(t, u, cutoff_hz: float = DEFAULT_CUTOFF_HZ) -> ChatteringIndex:
    """Measure chattering of a control input sampled on a uniform grid.

    Parameters
    ----------
    t : array_like, shape (n,)
        Uniformly spaced times, s (as produced by :func:`rovctl.simulate`).
    u : array_like, shape (n,)
        Control input samples.
    cutoff_hz : float, default 10
        Frequency above which power counts as high-frequency, Hz; must lie in
        (0, Nyquist). The thesis's references move at 2 and 3 rad/s (< 0.5 Hz).

    Returns
    -------
    ChatteringIndex
        Total variation per second, high-frequency power fraction, reversals per second.

    Raises
    ------
    ValueError
        If `u` is not 1-D with ``len(t)`` finite samples, `t` is not a strictly
        increasing, uniformly spaced grid of at least 2 times, or `cutoff_hz` is not
        inside (0, Nyquist).

    Examples
    --------
    >>> import numpy as np, rovctl.analysis.metrics as rm
    >>> t = np.linspace(0.0, 1.0, 1001)
    >>> ci = rm.chattering_index(t, np.sin(2 * np.pi * t))  # one period: TV = 4
    >>> round(ci.total_variation_rate, 6), round(ci.hf_power_fraction, 6)
    (4.0, 0.0)
    """
    t, u = _pair(t, u, "u")
    if u.ndim != 1:
        raise ValueError(f"u must be 1-D, got shape {u.shape}")
    dt = np.diff(t)
    if not np.allclose(dt, dt[0], rtol=1e-6, atol=0.0):
        raise ValueError("t must be uniformly spaced for the spectral part of the index")
    nyquist = 0.5 / dt[0]
    if not 0.0 < cutoff_hz < nyquist:
        raise ValueError(f"cutoff_hz must lie in (0, {nyquist:g}) Hz, got {cutoff_hz!r}")
    span = t[-1] - t[0]
    du = np.diff(u)
    tv = float(np.sum(variation(du)) / span)
    sgn = np.sign(du[du != 0.0])  # zero increments keep the last direction
    reversals = float(np.count_nonzero(is_reversal(sgn[1:], sgn[:-1])) / span)
    frac = hf_power_fraction(u, dt[0], cutoff_hz)
    return ChatteringIndex(tv, frac, float(cutoff_hz), reversals)


def performance(response: ct.TimeResponseData, *, errors=("e1", "e2"), control="u") -> dict:
    """Table 5.1's criteria (and ISE) of a simulated response.

    Parameters
    ----------
    response : control.TimeResponseData
        A response with outputs named by `errors` and `control` (as from a
        :func:`rovctl.tracking_loop` simulated by :func:`rovctl.simulate`).
    errors : sequence of str, default ('e1', 'e2')
        Output names of the tracking errors (rad, rad/s).
    control : str, default 'u'
        Output name of the control input.

    Returns
    -------
    dict
        ``{'IAE_e1', 'IAE_e2', 'ITAE_e1', 'ITAE_e2', 'ISE_e1', 'ISE_e2', 'ISV'}`` as floats
        (keys follow the names in `errors`).

    Raises
    ------
    ValueError
        If a signal of `errors` or `control` is not an output of the response, or the
        response's time series is not finite (a diverged run) or has fewer than 2
        samples.
    """
    labels = list(response.output_labels)
    for name in (*errors, control):
        if name not in labels:
            raise ValueError(f"signal {name!r} is not an output of the response; have {labels}")
    t = response.time
    y = response.outputs
    out = {}
    for kind, fun in (("IAE", iae), ("ITAE", itae), ("ISE", ise)):
        for e in errors:
            out[f"{kind}_{e}"] = float(fun(t, y[labels.index(e)]))
    out["ISV"] = float(isv(t, y[labels.index(control)]))
    return out
