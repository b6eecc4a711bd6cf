r"""How a signal converges, measured: settling to a band, reaching time, convergence type.

:func:`classify_convergence` tells finite-time, exponential and polynomial convergence
apart from a sampled record, or says it cannot. It works on the *envelope*
:math:`E(t) = \max_{\tau \ge t}|x(\tau)|` (the smallest band the signal stays in from t
on; non-increasing, and the quantity a settling time is defined by) and on the times
:math:`t_i` at which :math:`E` crosses equally spaced logarithmic levels
:math:`L_i = A\,10^{-i\delta}`:

============  ===============================  ========================================
convergence   envelope                         gaps :math:`t_{i+1}-t_i`
============  ===============================  ========================================
finite time   :math:`\propto (T - t)^q`        shrink, ratio :math:`10^{-\delta/q}`
exponential   :math:`\propto e^{-\lambda t}`   constant, :math:`\delta\ln 10/\lambda`
polynomial    :math:`\propto (t + c)^{-p}`     grow, ratio :math:`10^{\delta/p}`
============  ===============================  ========================================

So the slope :math:`\kappa` of :math:`\log_{10}(\text{gap})` per decade of decay is
:math:`-1/q`, 0 or :math:`1/p` (the offset c cancels in the gaps). Finite time also
requires that the envelope reaches the numerical floor (machine precision, or the
chattering floor a fixed step leaves) at a finite time and stays there; exponential and
polynomial decays may or may not end on a floor (a disturbance or a step size can set
one). Records with less than ``min_decades`` of decay above the floor, inconsistent gaps
or an accelerating decay that never reaches a floor are "undetermined".
"""

from __future__ import annotations

import math
import warnings
from dataclasses import asdict, dataclass, field

import numpy as np

from .metrics import settling_time

__all__ = [
    "KINDS",
    "ConvergenceResult",
    "classify_convergence",
    "classify_response",
    "measured_settling",
    "reaching_time",
]

KINDS = ("finite-time", "exponential", "polynomial", "not converging", "undetermined")
"""The possible values of :attr:`ConvergenceResult.kind`."""

_TINY = 1e-300


@dataclass(frozen=True)
class ConvergenceResult:
    r"""Result of :func:`classify_convergence`.

    Attributes
    ----------
    kind : str
        One of :data:`KINDS`.
    rate : float or None
        Exponential rate :math:`\lambda` (1/s) in :math:`|x| \propto e^{-\lambda t}`
        (kind "exponential").
    exponent : float or None
        Polynomial exponent :math:`p` in :math:`|x| \propto t^{-p}` (kind "polynomial"),
        or the exponent :math:`q` in :math:`|x| \propto (T - t)^q` (kind "finite-time").
    settle_time : float or None
        Kind "finite-time": the time (s) the envelope reaches the floor band.
    floor : float or None
        The floor level used (given, or estimated), in the signal's unit.
    evidence : str
        One sentence saying why.
    reason : str
        The same as a code, for programs: ``'exponential'``, ``'polynomial'``,
        ``'finite_time'``, ``'finite_time_unresolved'``, ``'no_decay'``,
        ``'band_floor'``, ``'too_short'``, ``'zero_signal'``, ``'too_few_decades'``,
        ``'too_few_crossings'``, ``'ambiguous_trend'``, ``'no_floor'``,
        ``'floor_time_mismatch'``.
    details : dict
        Numbers behind the decision: decades of decay, level step, gap slope
        ``kappa`` per decade and its standard error, crossings used, ...
    """

    kind: str
    rate: float | None = None
    exponent: float | None = None
    settle_time: float | None = None
    floor: float | None = None
    evidence: str = ""
    details: dict = field(default_factory=dict)
    reason: str = ""

    def as_dict(self) -> dict:
        """Return the fields as a plain dict (for JSON)."""
        return asdict(self)


def _crossings(t, env, levels):
    """Return the times the non-increasing ``env`` first drops to each level (log-interp)."""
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


def classify_convergence(
    t,
    x,
    *,
    floor: float | None = None,
    min_decades: float = 2.0,
) -> ConvergenceResult:
    r"""Classify how a sampled signal converges to zero.

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing sample times, s.
    x : array_like, shape (n,) or (m, n)
        The signal; for several components (m, n) the largest absolute component at each
        time is used (an infinity norm).
    floor : float, optional
        Numerical floor, in the signal's unit (> 0): the signal counts as "at zero" once
        its envelope is at or below it. Default: estimated from the record (the largest
        :math:`|x|` over its last 10 %, if the envelope reached within a decade of that
        level by 80 % of the record and at least 3 decades below its start).
    min_decades : float, default 2
        Decades of decay above the floor needed before a type is named; > 0.

    Returns
    -------
    ConvergenceResult
        Kind, rate / exponent / settling time, the floor used and the evidence.

    Examples
    --------
    >>> import numpy as np
    >>> from rovctl.convergence import classify_convergence
    >>> t = np.linspace(0.0, 20.0, 2001)
    >>> r = classify_convergence(t, 3.0 * np.exp(-0.5 * t))
    >>> r.kind, round(r.rate, 3)
    ('exponential', 0.5)
    >>> classify_convergence(t, np.sin(t)).kind
    'not converging'
    >>> classify_convergence(t[:5], np.exp(-t[:5])).kind
    'undetermined'
    """
    t = np.asarray(t, dtype=float)
    xa = np.asarray(x, dtype=float)
    if t.ndim != 1:
        raise ValueError(f"t must be 1-D, got shape {t.shape}")
    if xa.ndim == 2:
        if xa.shape[1] != t.size:
            raise ValueError(f"x must have {t.size} samples on its last axis, got {xa.shape}")
        a = np.max(np.abs(xa), axis=0) if xa.shape[0] else np.zeros(t.size)
    elif xa.ndim == 1:
        if xa.size != t.size:
            raise ValueError(f"x must have {t.size} samples, got {xa.size}")
        a = np.abs(xa)
    else:
        raise ValueError(f"x must be 1-D or 2-D, got shape {xa.shape}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(a))):
        raise ValueError("t and x must be finite")
    if t.size >= 2 and np.any(np.diff(t) <= 0):
        raise ValueError("t must be strictly increasing")
    if floor is not None:
        floor = float(floor)
        if not (math.isfinite(floor) and floor > 0):
            raise ValueError(f"floor must be a finite number > 0, got {floor!r}")
    if not (math.isfinite(min_decades) and min_decades > 0):
        raise ValueError(f"min_decades must be > 0, got {min_decades!r}")

    n = t.size
    if n < 16:
        return ConvergenceResult(
            "undetermined",
            reason="too_short",
            evidence=f"too short a record ({n} samples; at least 16 needed)",
        )
    env = np.maximum.accumulate(a[::-1])[::-1]
    amp = float(env[0])
    if amp == 0.0:
        return ConvergenceResult(
            "undetermined", reason="zero_signal", evidence="the signal is identically zero"
        )
    q = max(1, n // 4)
    head, tail = float(a[:q].max()), float(a[-q:].max())
    details: dict = {"amplitude": amp, "tail_to_head": tail / head if head > 0 else math.inf}
    if head == 0.0 or tail >= 0.9 * head:
        return ConvergenceResult(
            "not converging",
            reason="no_decay",
            evidence=(
                f"the largest |x| over the last quarter ({tail:.3g}) is "
                f"{tail / head if head else math.inf:.2f} times that over the first quarter"
            ),
            details=details,
        )

    # Floor: given, or estimated from the end of the record.
    i90 = int(0.9 * (n - 1))
    i70 = int(0.7 * (n - 1))
    resid = float(env[int(0.95 * (n - 1))])
    flat = env[i70] <= 2.0 * resid and (
        math.log(env[i70] / resid) <= 0.1 * math.log(amp / env[i70]) if resid > 0 else False
    )
    if flat and resid >= 1e-2 * amp and (floor is None or resid > floor):
        details["residual"] = resid
        return ConvergenceResult(
            "not converging",
            reason="band_floor",
            evidence=(
                f"the envelope settles into a band of {resid:.3g} ({100 * resid / amp:.2g} % "
                "of its start) and stays there"
            ),
            details=details,
        )
    reached = False
    if floor is not None:
        level_floor = floor
        hit = np.flatnonzero(env <= floor)
        reached = hit.size > 0 and hit[0] <= i90
        t_floor = float(t[hit[0]]) if hit.size else None
        low = floor
    else:
        f_end = float(env[i90])
        band = 10.0 * f_end
        hit = np.flatnonzero(env <= band)
        reached = hit[0] <= int(0.8 * (n - 1)) and f_end <= 1e-3 * amp
        level_floor = f_end if reached else None
        t_floor = float(t[hit[0]]) if reached else None
        low = band if reached else max(f_end, _TINY)
    low = max(low, amp * 1e-14)
    details["floor_reached"] = bool(reached)
    decades = math.log10(amp / low) if low < amp else 0.0
    details["decades"] = decades
    if decades < min_decades:
        return ConvergenceResult(
            "undetermined",
            floor=level_floor,
            reason="too_few_decades",
            evidence=(
                f"only {decades:.2f} decades of decay above the floor "
                f"(at least {min_decades:g} needed)"
            ),
            details=details,
        )

    res = _from_levels(
        t, env, amp, decades, 16, level_floor, t_floor, reached, floor, dict(details)
    )
    if res.kind == "undetermined" and res.reason == "ambiguous_trend":
        # A staircase envelope (oscillating decay) makes fine level steps noisy: retry with
        # coarser steps, each spanning several of its stairs.
        coarse = _from_levels(
            t, env, amp, decades, 8, level_floor, t_floor, reached, floor, dict(details)
        )
        if coarse.kind != "undetermined":
            res = coarse
    return res


def _from_levels(t, env, amp, decades, nlev, level_floor, t_floor, reached, floor, details):
    """Classify from the crossing times of ``nlev`` logarithmic levels (see the module)."""
    delta = decades / nlev
    levels = amp * 10.0 ** (-delta * np.arange(1, nlev + 1))
    tc = _crossings(t, env, levels)
    good = np.isfinite(tc)
    levels, tc = levels[good], tc[good]
    gaps = np.diff(tc)
    dt_loc = np.interp(tc[:-1], t[1:], np.diff(t)) if gaps.size else gaps
    resolved = gaps >= 0.5 * dt_loc
    # Use gaps until the first one the sampling cannot resolve.
    stop = int(np.argmin(resolved)) if not resolved.all() else gaps.size
    unresolved_decades = (gaps.size - stop) * delta
    gaps_used = gaps[:stop]
    details |= {"delta": delta, "crossings": int(tc.size), "gaps_used": int(gaps_used.size)}
    details["unresolved_decades"] = unresolved_decades
    if gaps_used.size >= 8:
        gaps_used = gaps_used[gaps_used.size // 3 :]  # the asymptotic part
    if gaps_used.size < 3:
        if unresolved_decades >= 1.0 and reached:
            return ConvergenceResult(
                "finite-time",
                settle_time=t_floor if t_floor is not None else float(tc[-1]),
                floor=level_floor,
                reason="finite_time_unresolved",
                evidence=(
                    f"the envelope falls {unresolved_decades:.1f} decades faster than the "
                    "sampling resolves and stays at the floor"
                ),
                details=details,
            )
        return ConvergenceResult(
            "undetermined",
            floor=level_floor,
            reason="too_few_crossings",
            evidence=f"only {gaps_used.size} resolved level crossings",
            details=details,
        )
    k = np.arange(gaps_used.size, dtype=float)
    y = np.log10(gaps_used)
    slope, icpt = np.polyfit(k, y, 1)
    resid = y - (slope * k + icpt)
    m = k.size
    se = math.sqrt(float(resid @ resid) / max(m - 2, 1) / float(((k - k.mean()) ** 2).sum()))
    kappa, se_k = float(slope / delta), float(se / delta)
    details |= {"kappa": kappa, "kappa_se": se_k}
    tol_k = max(0.1, 2.0 * se_k)
    clear = abs(kappa) >= tol_k
    if not clear and not (abs(kappa) <= 0.1 and se_k <= 0.05):
        return ConvergenceResult(
            "undetermined",
            floor=level_floor,
            reason="ambiguous_trend",
            evidence=(
                f"the trend of the level-crossing gaps is ambiguous (kappa = {kappa:.2f} "
                f"± {se_k:.2f} per decade)"
            ),
            details=details,
        )
    if (clear and kappa < 0) or (unresolved_decades >= 1.0 and kappa < 0):
        if not reached:
            return ConvergenceResult(
                "undetermined",
                floor=level_floor,
                reason="no_floor",
                evidence=(
                    "accelerating decay, but the envelope does not reach the given floor"
                    if floor is not None
                    else "accelerating decay, but the record ends before it reaches a floor"
                ),
                details=details,
            )
        r = 10.0 ** (kappa * delta)
        last = int(tc.size - 1)
        extrap = float(tc[min(last, stop)] + (gaps[stop - 1] * r / (1 - r) if r < 1 else 0.0))
        details["extrapolated_T"] = extrap
        t_ref = t_floor if t_floor is not None else float(tc[-1])
        span = t_ref - float(tc[0])
        if abs(extrap - t_ref) > 0.25 * span:
            # A transient (a plateau of the envelope, then a faster drop) can shrink the
            # gaps too; a finite-time decay must also point at the time it reaches the floor.
            return ConvergenceResult(
                "undetermined",
                floor=level_floor,
                reason="floor_time_mismatch",
                evidence=(
                    f"accelerating decay (kappa = {kappa:.2f}/decade), but the extrapolated "
                    f"settling time {extrap:.3g} s disagrees with the time the floor is "
                    f"reached, {t_ref:.3g} s"
                ),
                details=details,
            )
        qexp = -1.0 / kappa if kappa < 0 else math.inf
        return ConvergenceResult(
            "finite-time",
            exponent=qexp,
            settle_time=t_floor if t_floor is not None else float(tc[-1]),
            floor=level_floor,
            reason="finite_time",
            evidence=(
                f"the time per decade shrinks (kappa = {kappa:.2f}/decade, |x| ~ (T-t)^"
                f"{qexp:.2g}) and the envelope reaches the floor and stays"
            ),
            details=details,
        )
    if clear and kappa > 0:
        p = 1.0 / kappa
        return ConvergenceResult(
            "polynomial",
            exponent=p,
            floor=level_floor,
            reason="polynomial",
            evidence=(f"the time per decade grows (kappa = {kappa:.2f}/decade): |x| ~ t^-{p:.3g}"),
            details=details,
        )
    sel = np.isfinite(tc)
    lam = -np.polyfit(tc[sel], np.log(levels[sel]), 1)[0]
    return ConvergenceResult(
        "exponential",
        rate=float(lam),
        floor=level_floor,
        reason="exponential",
        evidence=(
            f"constant time per decade (kappa = {kappa:.3f}/decade): |x| ~ e^-{lam:.4g} t"
            + (f", down to a floor of {level_floor:.3g}" if reached else "")
        ),
        details=details,
    )


# --- measured settling of responses -----------------------------------------------------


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

    Wraps :func:`rovctl.metrics.settling_time`: the first sample time after which the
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
    >>> from rovctl.convergence import measured_settling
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
