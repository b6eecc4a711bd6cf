r"""The envelope of a record and where it is read: the level reading of the convergence gauge.

Helpers of :func:`rovctl.analysis.convergence.classify_convergence` (its module documents
the method, step 3): the envelope :math:`E(t) = \max_{\tau \ge t}|x(\tau)|` is read
through its *corners*, the samples where the signal is its own future maximum, kept whole
along a monotone decay and reduced to the peak on an oscillation's flank; the times it
first drops to logarithmic levels; the level of a final flank that is no decay; and the
weighted least-squares slope the gauge fits to the times per decade.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["corners", "last_flank", "level_crossings", "runs", "weighted_slope"]

_TINY = 1e-300
"""Lower clip of the envelope before its logarithm."""


def level_crossings(t: np.ndarray, env: np.ndarray, levels: np.ndarray) -> np.ndarray:
    r"""Return the times a non-increasing envelope first drops to each level.

    Parameters
    ----------
    t : numpy.ndarray
        Sample times, s, increasing; shape (n,).
    env : numpy.ndarray
        The envelope at `t`, non-increasing, > 0; shape (n,).
    levels : numpy.ndarray
        Levels in the envelope's unit, > 0; shape (m,).

    Returns
    -------
    numpy.ndarray
        Shape (m,): the crossing time of each level, interpolated linearly in
        :math:`\log E` between the samples around it; ``t[0]`` for a level the envelope
        starts at or below, NaN for one it never reaches.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.array([0.0, 1.0, 2.0])
    >>> level_crossings(t, np.array([1.0, 0.1, 0.01]), np.array([10 ** -0.5, 1e-3]))
    array([0.5, nan])
    """
    neg = -env  # non-decreasing
    idx = np.searchsorted(neg, -levels, side="left")  # first j with env[j] <= level
    out = np.full(levels.size, np.nan)
    ok = (idx > 0) & (idx < env.size)
    j = idx[ok]
    hi = np.log(np.maximum(env[j - 1], _TINY))
    lo = np.log(np.maximum(env[j], _TINY))
    lv = np.log(levels[ok])
    frac = np.where(hi > lo, (hi - lv) / np.where(hi > lo, hi - lo, 1.0), 0.0)
    out[ok] = t[j - 1] + np.clip(frac, 0.0, 1.0) * (t[j] - t[j - 1])
    out[idx == 0] = t[0]
    return out


def runs(c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return the start and stop positions in ``c`` of its runs of consecutive indices.

    Parameters
    ----------
    c : numpy.ndarray
        Increasing sample indices, shape (k,), k >= 1.

    Returns
    -------
    tuple of numpy.ndarray
        ``(starts, stops)``: positions in `c` of each run's first and last index.

    Examples
    --------
    >>> import numpy as np
    >>> runs(np.array([2, 3, 4, 8, 9]))
    (array([0, 3]), array([2, 4]))
    """
    ends = np.flatnonzero(np.diff(c) > 1)
    return np.concatenate(([0], ends + 1)), np.concatenate((ends, [c.size - 1]))


def last_flank(a: np.ndarray, env: np.ndarray) -> float:
    r"""Return the last peak's level if the record ends on the flank after it, else 0.

    Below an oscillation's last peak the envelope follows the flank down to the record's
    end (the next peak is never seen): that stretch is no decay. A final run of the
    signal being its own future maximum that is shorter than the flat stretch before it
    is such a flank; a long final run is a monotone decay and is read to its end.

    Parameters
    ----------
    a : numpy.ndarray
        :math:`|x|` of the record, shape (n,).
    env : numpy.ndarray
        Its envelope (suffix maximum of `a`), shape (n,).

    Returns
    -------
    float
        The level (the signal's unit) below which the envelope is not read, or 0.
    """
    c = np.flatnonzero(a >= env)
    if c.size < 3:
        return 0.0
    starts, stops = runs(c)
    if starts.size < 2:
        return 0.0
    final = c[stops[-1]] - c[starts[-1]]
    flat_before = c[starts[-1]] - c[stops[-2]]
    return float(a[c[starts[-1]]]) if final < flat_before else 0.0


def corners(a: np.ndarray, env: np.ndarray, x: np.ndarray | None = None) -> np.ndarray:
    r"""Return the samples the envelope is read through: its peaks, and monotone stretches.

    The signal is its own future maximum (``a == env``) in runs: a monotone decay is one
    run; an oscillating decay has a run down each flank after a peak, then a flat stretch
    of the envelope until the next peak. A run followed by a flat stretch longer than
    itself keeps only its first sample (the peak), so the envelope runs from peak to peak;
    so does a run after which the signal ``x`` (when given, one component) has changed
    sign: that run is the flank of an oscillation towards its zero crossing.

    Parameters
    ----------
    a : numpy.ndarray
        :math:`|x|` of the record, shape (n,).
    env : numpy.ndarray
        Its envelope (suffix maximum of `a`), shape (n,).
    x : numpy.ndarray, optional
        The signed signal, shape (n,), to tell an oscillation's flanks by its sign.

    Returns
    -------
    numpy.ndarray
        Increasing sample indices (int).

    Examples
    --------
    >>> import numpy as np
    >>> a = np.array([1.0, 0.5, 0.25, 0.125])  # a monotone decay: every sample
    >>> corners(a, a)
    array([0, 1, 2, 3])
    """
    c = np.flatnonzero(a >= env)
    if c.size < 3:
        return c
    starts, stops = runs(c)
    length = c[stops] - c[starts]
    flat = np.concatenate((c[starts[1:]] - c[stops[:-1]], [0]))
    whole = flat <= length
    if x is not None and starts.size > 1:
        peaks = np.sign(x[c[starts]])
        whole[:-1] &= peaks[1:] == peaks[:-1]
    keep = np.repeat(whole, stops - starts + 1)  # each sample of a run kept whole
    keep[starts] = True
    return c[keep]


def weighted_slope(x: np.ndarray, y: np.ndarray, w: np.ndarray) -> tuple[float, float]:
    """Return the weighted least-squares slope of `y` on `x` and its standard error.

    Parameters
    ----------
    x, y : numpy.ndarray
        The points, shape (k,).
    w : numpy.ndarray
        Their weights, > 0, shape (k,).

    Returns
    -------
    tuple of float
        ``(slope, standard error)``; ``(0, inf)`` for fewer than two points or all `x`
        equal.

    Examples
    --------
    >>> import numpy as np
    >>> x = np.arange(4.0)
    >>> weighted_slope(x, 2.0 * x + 1.0, np.ones(4))
    (2.0, 0.0)
    """
    if x.size < 2:
        return 0.0, math.inf
    xm, ym = float(w @ x / w.sum()), float(w @ y / w.sum())
    sxx = float(w @ (x - xm) ** 2)
    if sxx <= 0.0:
        return 0.0, math.inf
    slope = float(w @ ((x - xm) * (y - ym)) / sxx)
    resid = y - ym - slope * (x - xm)
    s2 = float(w @ resid**2) / max(x.size - 2, 1)
    return slope, math.sqrt(s2 / sxx)
