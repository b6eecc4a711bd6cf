r"""How a signal converges: finite time, exponentially or polynomially, read from a record.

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
:math:`-1/q`, 0 or :math:`1/p` (the offset c cancels in the gaps).

**Spirals.** An oscillating decay offers a second, sharper reading: its half-turns (the
times between successive zero crossings) and their peaks. Let :math:`\dot z = f(z)` be
homogeneous of degree :math:`d` with weights :math:`r_i > 0`: with the dilation
:math:`\Delta_\lambda z = (\lambda^{r_1} z_1, \dots, \lambda^{r_n} z_n)`,
:math:`f_i(\Delta_\lambda z) = \lambda^{d + r_i} f_i(z)`. Then with :math:`z(t)` also
:math:`\Delta_\lambda z(\lambda^{d} t)` is a solution: a trajectory scaled in amplitude
(:math:`z_1` by :math:`\lambda^{r_1}`) runs through the same turns in :math:`\lambda^{-d}`
times the time. The map from one zero crossing of :math:`z_1` to the next commutes with
the dilation, so (for a planar spiral exactly, in more dimensions asymptotically) every
half-turn multiplies the peak of :math:`|z_1|` by one ratio :math:`\rho < 1` and its
duration by :math:`g = \rho^{m}`, :math:`m = -d/r_1`:

* degree :math:`d < 0` (:math:`m > 0`): the half-turns shrink geometrically,
  :math:`h_{k+1} = g\,h_k`, and their sum converges: the spiral reaches the origin at
  :math:`T = t_k + h_k/(1 - g)` (from the start of half-turn k), a finite time, with
  :math:`|z_1| \propto (T - t)^{q}`, :math:`q = 1/m = r_1/(-d)`;
* degree 0 (linear): :math:`m = 0`, every half-turn lasts the same
  (:math:`\pi/\omega_d`), and the peaks fall by :math:`\rho = e^{-\lambda h}` each:
  exponential at the envelope's rate :math:`\lambda`;
* degree :math:`d > 0`: the half-turns grow (a polynomial decay).

Bhat and Bernstein's double integrator :math:`\ddot x = -k_1\mathrm{sig}^{a_1}(x) -
k_2\mathrm{sig}^{a_2}(\dot x)`, :math:`a_2 = 2a_1/(1 + a_1) < 1`, has :math:`d = a_2 - 1`,
:math:`r_x = 2 - a_2`, :math:`r_{\dot x} = 1`: :math:`q = (2 - a_2)/(1 - a_2)` for x (3 for
:math:`a_2 = 1/2`) and :math:`1/(1 - a_2)` for :math:`\dot x`. Terms of higher degree (the
sliding motion's linear :math:`-\dot e_1`) fade near the origin. Such a spiral may fall a
decade or two per half-turn and meet its floor after two or three of them, too few
corners of the envelope to fit a trend (step 3); the half-turns are the evidence then.

The gauge, step by step:

1. **The floor** is what limits the record, not where it happens to end: the level the
   caller states, the chattering amplitude, the noise riding on a tail that still
   decays, and the precision of a double (:math:`10^{-13}` of the start). Over the last
   10 % of the record the *step-scale part* of the signal (its distance from a cubic
   fitted over 9 samples, which passes a signal sampled at 10 or more samples per radian
   and removes white noise and chattering) tells who makes the band :math:`B` there:

   - noise or chattering, where that part reaches :math:`B/4`: a floor (twice the band,
     as the amplitude settles from above) if the record oscillates there (4 sign changes,
     or :math:`|x|` reversing at 10 % of the samples) and the band over the last 20 %
     is at most 3 times :math:`B`;
   - a smooth oscillation about zero (4 sign changes): a band (a limit cycle slower than
     the step, settling from above, its peaks wandering; twice the band as above) if the
     band over the last 20 % is at most 3 times :math:`B`, *unless* its peaks over the
     last 30 % still fall at one rate (by a factor 2 or more, within 25 % of a straight
     line in log scale, the rates over the two halves within 30 %): a damped
     oscillation, still decaying;
   - a smooth signal on one side of zero: stopped only if it shrinks over the last 20 %
     by less than its noise can hide (0.1 %, plus twice the step-scale part over
     :math:`B`): a band if :math:`|x|` ripples, a residual offset if not. Reversals of
     :math:`|x|` from the noise on a slow decay are no oscillation.

   A tail that is still decaying is never a floor, however slowly it decays: the floor
   is then its step-scale part (its noise; source ``"noise"``) or the precision. A band
   or a residual of 1 % of the start or more is "not converging" (a band once its peaks
   have stopped shrinking, within 10 %); a residual below that is "undetermined" (what
   the signal does below it the record cannot tell).
2. **The half-turns** of a signed record (one component): its lobes between zero
   crossings, read while their peak is at least twice the floor, they last 3 samples or
   more and they reach their end crossing from above the floor (a heavily damped lobe
   sinks into the noise first, and its "crossing" is the noise's); each crossing is the
   mean of the noise's crossings around it, resolved within a quarter of the half-turn;
   from the last run of lobes of alternating sign.

   - *A spiral into the origin* is finite time: the last half-turns each at most 0.8 of
     the one before, with falling peaks, the last at most half the first of them, four or
     more (or three, shrinking by half or more each); durations :math:`h \propto p^m`
     (:math:`p` the peak) with :math:`0 < m \le 2` and the m of each ratio within a
     factor 2.5 of the others (one degree: a transient between two time scales shrinks
     the half-turns too, but not in step with the peaks); the decay from the start spans
     ``min_decades``; and the envelope reaches the floor (and stays for the last 10 % of
     the record) no later than one half-turn after the half-turns' geometric series
     ends. Exponent :math:`q = 1/m`, settling time the floor's.
   - *A linear spiral* is exponential: the last four or more half-turns of one duration
     (within 20 %), their peaks spanning ``min_decades`` and falling on one line in log
     scale (the rates over its two halves within 20 %); the rate is that line's slope.
   - Anything else is left to the levels.
3. **The levels** run from the start down to one decade above the floor (25 times a
   chattering or noise floor, which adds to the decay near it), or to the end of the
   record if it ends higher; fewer than ``min_decades`` decades give "undetermined". The
   crossing times are read off the envelope through its corners (the peaks of an
   oscillating decay, every sample of a monotone one); levels inside one stair of the
   envelope count once; the last 5 % of the record (where the envelope is the maximum of
   too few samples) and a final flank after an oscillation's last peak are left out. A
   gap of less than one sample is not resolved: skipped at the start, counted as
   "unresolved decades" at the end; fewer than four resolved gaps give "undetermined" (a
   decay faster than the sampling is no evidence of its kind).
4. **The kind is the asymptotic one**, judged from the last half of those decades (the
   tail): the time per decade against the decade, fitted by weighted least squares,
   gives :math:`\kappa` and its standard error. If the tail's two quarters disagree (by
   more than 20 %, or than three standard errors), the trend is still changing: the
   transient is not over, the tail is shorter than it, and the answer is
   "undetermined". (Two accelerating quarters are one kind: the sampling bends the later
   one.) Exponents are read from the tail's first quarter, the
   farther from the floor.
5. **The decision**: :math:`\kappa > \max(3\,\mathrm{se}, 0.02)` is polynomial, *if*
   the gaps keep growing to the end (over the tail's last third of crossings the slope,
   plus three standard errors, is at least half of :math:`\kappa`: a fast exponential
   giving way to a slower one late in the record grows the gaps over the tail too, then
   spaces the last crossings evenly again);
   :math:`\kappa < -\max(3\,\mathrm{se}, 0.02)` is finite time, *if* the envelope also
   reaches the floor and stays there for the last 10 % of the record, no later than the
   accelerating decay puts its zero, and, if the signal crosses zero above twice the
   floor, it does so at least three times above the lowest level read, the last
   half-turn at most half the first, or its last two or more half-turns above the floor
   read as a spiral as in step 2 (the last at most half the first of them; two alone
   only with :math:`m \ge 0.2`), the envelope reaching the floor no later than one
   half-turn after their series ends (a spiral into the origin, not a damped
   oscillation's last flank);
   :math:`|\kappa| \le \max(3\,\mathrm{se}, 0.005)` with
   :math:`|\kappa| + 2\,\mathrm{se} \le 0.05` is exponential; anything else is
   "undetermined". A trend must also change the time per decade by a factor
   :math:`10^{0.25}` over the decades read (:math:`|\kappa| D \ge 0.25`). So a slow
   tail is never called exponential (a polynomial exponent would have to exceed 200),
   and a decay is called finite-time only when it accelerates *and* ends on the floor.
   *Limit*: a heavily damped oscillation (rate above about 1.5 times its frequency)
   crosses zero once; where that crossing lies on the floor, the record shows a decay
   that accelerates onto the floor and stays, and the gauge may call it finite-time.
   The tests generate families of each kind, with chattering floors, offsets and mixed
   transients (``tests/test_convergence_families.py``), and with Gaussian noise,
   quantisation, homogeneous and linear spirals (``tests/test_convergence_noise.py``).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from .envelope import corners, last_flank, level_crossings, weighted_slope
from .halfturns import half_turns, shrinking, steady_decay, step_scale, zero_crossings

__all__ = ["KINDS", "ConvergenceResult", "classify_convergence"]

KINDS = ("finite-time", "exponential", "polynomial", "not converging", "undetermined")
"""The possible values of ``kind`` of :class:`ConvergenceResult`."""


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
        The same as a code, for programs: ``'exponential'``, ``'exponential_spiral'``
        (read from the half-turns), ``'polynomial'``, ``'finite_time'``,
        ``'finite_time_spiral'`` (read from the half-turns), ``'no_decay'``,
        ``'band_floor'``, ``'residual'``, ``'too_short'``, ``'zero_signal'``,
        ``'too_few_decades'``, ``'too_few_crossings'``, ``'tail_unsettled'``,
        ``'ambiguous_trend'``, ``'no_floor'``, ``'floor_time_mismatch'``,
        ``'oscillation'``.
    details : dict
        Numbers behind the decision: decades of decay, level step, gap slope
        ``kappa`` per decade and its standard error, crossings used, the floor's source
        (``floor_source``: ``'stated'``, ``'chattering'``, ``'noise'``,
        ``'precision'``), the half-turns read and their peaks, ...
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


_PRECISION = 1e-13
"""Relative precision floor of a double-precision record."""
_MARGIN = 10.0
"""The levels stop this factor above the floor (the approach to a floor bends the gaps)."""
_MARGIN_CHATTER = 25.0
"""... and this factor above a chattering floor, which adds to the decay near it (at a
level L it lengthens the time per decade by about floor / L)."""
_KAPPA_MIN = 0.02
"""Smallest gap slope per decade the gauge calls a trend (exponents up to 50)."""
_TREND_MIN = 0.25
"""Least change of log10(time per decade) over the decades read that names a trend."""
_KAPPA_EXP = 0.05
"""Exponential: the tail's slope with two standard errors within this of 0, and ..."""
_KAPPA_FLAT = 0.005
"""... the slope itself within three standard errors, or this, of 0."""


def classify_convergence(
    t,
    x,
    *,
    floor: float | None = None,
    min_decades: float = 2.0,
) -> ConvergenceResult:
    r"""Classify how a sampled signal converges to zero (see the module for the method).

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing sample times, s.
    x : array_like, shape (n,) or (m, n)
        The signal; for several components (m, n) the largest absolute component at each
        time is used (an infinity norm). Classify errors one at a time where one of them
        may mask another (a chattering velocity error over a smooth position error).
    floor : float, optional
        Numerical floor, in the signal's unit (> 0): the signal counts as "at zero" once
        its envelope is at or below it. Default: what limits the record, measured from it
        (the chattering amplitude, the noise on a tail that still decays, else the
        precision of a double); a stated floor below that is raised to it.
    min_decades : float, default 2
        Decades of decay above the floor needed before a type is named; > 0.

    Returns
    -------
    ConvergenceResult
        Kind, rate / exponent / settling time, the floor used and the evidence.

    Raises
    ------
    ValueError
        If ``t`` is not 1-D, finite and strictly increasing, ``x`` does not match it or
        is not finite, or ``floor`` / ``min_decades`` is not a finite number > 0.

    Examples
    --------
    >>> import numpy as np
    >>> from rovctl.analysis.convergence import classify_convergence
    >>> t = np.linspace(0.0, 20.0, 2001)
    >>> r = classify_convergence(t, 3.0 * np.exp(-0.5 * t))
    >>> r.kind, round(r.rate, 3)
    ('exponential', 0.5)
    >>> r = classify_convergence(t, (1.0 + t) ** -2.0)
    >>> r.kind, round(r.exponent, 2)
    ('polynomial', 2.0)
    >>> classify_convergence(t, np.maximum(8.0 - t, 0.0) ** 2).kind
    'finite-time'
    >>> classify_convergence(t, np.sin(t)).kind
    'not converging'
    >>> classify_convergence(t[:5], np.exp(-t[:5])).kind
    'undetermined'
    """
    t, x, a = _validated(t, x, floor, min_decades)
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
    found = _record_floor(t, x, a, env, amp, floor, details)
    if isinstance(found, ConvergenceResult):
        return found
    level_floor = found
    i90 = int(0.9 * (n - 1))
    hit = np.flatnonzero(env <= level_floor)
    reached = bool(hit.size and hit[0] <= i90)
    t_floor = float(t[hit[0]]) if hit.size else None
    # The suffix max is biased low over the record's last stretch (the max of fewer
    # samples, e.g. between an oscillation's last peak and its unseen next one).
    margin = _MARGIN_CHATTER if details["floor_source"] in ("chattering", "noise") else _MARGIN
    low = max(margin * level_floor, float(env[int(0.95 * (n - 1))]), last_flank(a, env))
    details["floor_reached"] = reached
    if x is not None:
        # An oscillating decay is read by its half-turns first (step 2).
        thr = _TURN_MARGIN * level_floor
        ctx0 = _Context(
            t, env, None, amp, 0.0, level_floor, t_floor, reached, floor is not None, x
        )
        res = _spiral(ctx0, t_floor, thr, min_decades, details)
        if res is not None:
            return res
    decades = math.log10(amp / low) if low < amp else 0.0
    details["decades"] = decades
    if decades < min_decades:
        return ConvergenceResult(
            "undetermined",
            floor=level_floor,
            reason="too_few_decades",
            evidence=(
                f"only {decades:.2f} decades of decay above the floor of {level_floor:.3g} "
                f"(at least {min_decades:g} needed)"
            ),
            details=details,
        )
    # Read the envelope down to the lowest level only (below it, the floor's own peaks
    # would be corners). Clipped just below it, so that a sample under the lowest level
    # is a corner only where no later sample reaches that level.
    base = low * (1.0 - 1e-9)
    env_c = np.maximum(env, base)
    corner = corners(np.maximum(a, base), env_c, x)
    ctx = _Context(
        t,
        env_c,
        corner,
        amp,
        decades,
        level_floor,
        t_floor,
        reached,
        floor is not None,
        x,
        _TURN_MARGIN * level_floor,
    )
    res = _from_levels(ctx, 32, dict(details))
    if res.reason == "too_few_crossings":
        # Few resolved gaps (a fast drop): coarser levels, each spanning more samples.
        res = _from_levels(ctx, 12, dict(details))
    return res


def _validated(t, x, floor, min_decades):
    """Check the arguments; return (t, signed x or None, |x|)."""
    t = np.asarray(t, dtype=float)
    xa = np.asarray(x, dtype=float)
    if t.ndim != 1:
        raise ValueError(f"t must be 1-D, got shape {t.shape}")
    if xa.ndim == 2:
        if xa.shape[1] != t.size:
            raise ValueError(f"x must have {t.size} samples on its last axis, got {xa.shape}")
        a = np.max(np.abs(xa), axis=0) if xa.shape[0] else np.zeros(t.size)
        signed = xa[0] if xa.shape[0] == 1 else None
    elif xa.ndim == 1:
        if xa.size != t.size:
            raise ValueError(f"x must have {t.size} samples, got {xa.size}")
        a, signed = np.abs(xa), xa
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
    return t, signed, a


_ROUGH = 0.25
"""A tail whose step-scale part reaches this fraction of its band is rough: noise or
chattering make the band, not the signal."""
_TURN_MARGIN = 2.0
"""Half-turns are read while their peak is at least this factor above the floor."""
_TURN_SLOPE_TWO = 0.2
"""Two half-turns alone are read as a spiral only for m >= this (q <= 5): a heavily
damped oscillation's last lobe, sinking into the floor, shortens its half-turn too."""
_TURN_CONSTANT = 1.2
"""A linear spiral: the longest half-turn at most this factor longer than the shortest."""


def _oscillates(x, a) -> tuple[bool, dict]:
    """Whether a window of the record oscillates: sign changes or reversals of ``|x|``."""
    crossings = int(np.count_nonzero(x[:-1] * x[1:] < 0.0)) if x is not None else 0
    da = np.diff(a)
    reversals = float(np.mean(da[:-1] * da[1:] < 0.0)) if da.size > 1 else 0.0
    return crossings >= 4 or reversals >= 0.1, {
        "zero_crossings": crossings,
        "reversal_rate": reversals,
    }


def _record_floor(t, x, a, env, amp, floor, details):
    """Return the floor, or the result if the record ends in a band.

    See step 1 of the module's method: the stated floor, the chattering amplitude, the
    noise on a tail that still decays, the precision of a double; a non-shrinking tail
    that does not oscillate is a residual.
    """
    n = t.size
    i80, i90 = int(0.8 * (n - 1)), int(0.9 * (n - 1))
    window = slice(i90, n)
    osc, info = _oscillates(None if x is None else x[window], a[window])
    details |= info
    band = float(env[i90])
    sig = a if x is None else x
    rough = step_scale(sig[window])
    details["rough"] = rough
    precision = _PRECISION * amp
    stated = floor if floor is not None else 0.0
    if band > 0.0 and rough >= _ROUGH * band:
        # Noise or chattering make the band: a floor once it no longer shrinks much (its
        # amplitude may still settle from above); its peaks may wander by 10 %.
        chatter = osc and env[i80] <= 3.0 * band
        residual = (not osc) and env[i80] <= (1.0 + 1e-3) * float(env[-1])
        stopped = residual or float(a[i80:i90].max()) <= 1.1 * band
    elif info["zero_crossings"] >= 4:
        # A smooth oscillation about zero makes the band (a limit cycle slower than the
        # step, settling from above), unless its peaks still fall at one rate.
        i70 = int(0.7 * (n - 1))
        chatter = env[i80] <= 3.0 * band and not steady_decay(t[i70:], x[i70:], band)
        residual = False
        stopped = float(a[i80:i90].max()) <= 1.1 * band
    else:
        # The signal itself makes the band, on one side of zero (noise rides on it, far
        # below): a band or a residual only if it no longer shrinks beyond what that
        # noise can hide. A slow decay is no floor, however slow; reversals of |x| from
        # the noise on it are no oscillation.
        tol = 1e-3 + (2.0 * rough / band if band > 0.0 else 0.0)
        stopped = float(a[i80:i90].max()) <= (1.0 + tol) * band
        chatter = osc and stopped
        residual = (not osc) and env[i80] <= (1.0 + tol) * float(env[-1])
        stopped = stopped or residual
    if (chatter or residual) and band > max(stated, precision):
        if band >= 1e-2 * amp and stopped:
            details["residual"] = band
            return ConvergenceResult(
                "not converging",
                reason="band_floor",
                evidence=(
                    f"the envelope settles into a band of {band:.3g} ({100 * band / amp:.2g} "
                    "% of its start) and stays there"
                ),
                details=details,
            )
        if residual:
            details["residual"] = band
            return ConvergenceResult(
                "undetermined",
                reason="residual",
                evidence=(
                    f"the envelope stops decaying at {band:.3g} without oscillating (a "
                    "residual offset, not a numerical floor): what it does below that the "
                    "record cannot tell; state the floor if this level is one"
                ),
                details=details,
            )
    candidates = {"stated": stated, "precision": precision}
    if chatter:
        candidates["chattering"] = 2.0 * band  # its amplitude settles from above
    else:
        candidates["noise"] = rough  # riding on a tail that still decays
    source = max(candidates, key=candidates.get)
    details["floor_source"] = source
    return float(candidates[source])


@dataclass(frozen=True)
class _Context:
    t: np.ndarray
    env: np.ndarray
    corner: np.ndarray
    amp: float
    decades: float
    level_floor: float
    t_floor: float | None
    reached: bool
    stated: bool
    x: np.ndarray | None = None
    thr: float = 0.0


def _from_levels(ctx: _Context, nlev: int, details: dict) -> ConvergenceResult:
    """Classify from the crossing times of ``nlev`` logarithmic levels (steps 2-4)."""
    t, env = ctx.t, ctx.env
    delta = ctx.decades / nlev
    dec = delta * np.arange(1, nlev + 1)  # decades below the start
    levels = ctx.amp * 10.0**-dec
    # Crossings of the envelope through its corners (the samples where the signal is its
    # own future maximum): through an oscillation's peaks rather than along its stairs.
    corner = ctx.corner
    tc = level_crossings(t[corner], env[corner], levels)
    good = np.isfinite(tc)
    # Levels inside one stair (between two corners) share one interpolated segment: keep
    # the first of them, so that each point of the fit spans at least one stair.
    seg = np.searchsorted(-env[corner], -levels, side="left")
    first = np.concatenate(([True], seg[1:] != seg[:-1])) & good
    dec, tc = dec[first], tc[first]
    gaps, span = np.diff(tc), np.diff(dec)
    dt_loc = np.interp(tc[:-1], t[1:], np.diff(t)) if gaps.size else gaps
    # A gap under one sample is not resolved: skip such gaps at the start (a
    # transient faster than the sampling) and count those at the end (a decay that
    # accelerates past the sampling).
    resolved = gaps >= dt_loc
    ok = np.flatnonzero(resolved)
    stop = int(ok[-1]) + 1 if ok.size else 0
    use = ok
    unresolved = float(dec[-1] - dec[stop]) if dec.size else 0.0
    details |= {"delta": delta, "crossings": int(tc.size), "gaps_used": int(use.size)}
    details["unresolved_decades"] = unresolved

    def result(kind, reason, evidence, **kw):
        return ConvergenceResult(
            kind, floor=ctx.level_floor, reason=reason, evidence=evidence, details=details, **kw
        )

    if use.size < 4:
        # Too few resolved gaps to show a trend: a decay faster than the sampling is no
        # evidence of its kind (an exponential sampled coarsely falls as fast).
        return result(
            "undetermined",
            "too_few_crossings",
            f"only {use.size} resolved level crossings"
            + (
                f" ({unresolved:.1f} decades fall faster than the sampling resolves)"
                if unresolved > 0
                else ""
            ),
        )
    # Time per decade against the decade it is spent in; the tail is the last half of the
    # decades (at least four points), its two halves the quarters.
    x = 0.5 * (dec[use] + dec[use + 1])
    y = np.log10(gaps[use] / span[use])
    w = span[use]
    tail = min(int(np.searchsorted(x, 0.5 * x[-1] + 0.5 * x[0])), use.size - 4)
    xt, yt, wt = x[tail:], y[tail:], w[tail:]
    kappa, se = weighted_slope(xt, yt, wt)
    # The quarters are compared on the gaps of two samples or more where the tail has
    # four of them: sampling bends shorter ones (an accelerating decay's last levels).
    fine = gaps[use][tail:] >= 2.0 * dt_loc[use][tail:]
    if np.count_nonzero(fine) >= 4:
        xt, yt, wt = xt[fine], yt[fine], wt[fine]
    mid = max(2, min(xt.size - 2, int(np.searchsorted(xt, 0.5 * (xt[0] + xt[-1])))))
    k_3, se_3 = weighted_slope(xt[: mid + 1], yt[: mid + 1], wt[: mid + 1])
    k_4, se_4 = weighted_slope(xt[mid - 1 :], yt[mid - 1 :], wt[mid - 1 :])
    details |= {"kappa": kappa, "kappa_se": se, "kappa_quarters": [k_3, k_4]}
    k_h = weighted_slope(x[: tail + 1], y[: tail + 1], w[: tail + 1])[0]
    details["kappa_head"] = k_h
    # The exponent: from the tail's first quarter, the farther from the floor (which bends
    # the last one); the quarters agree within 20 % (below).
    k_exp = k_3
    details["kappa_exponent"] = k_exp
    hyp = math.hypot(se_3, se_4) if math.isfinite(se_3 + se_4) else 0.0
    # Both quarters accelerating is one kind: the sampling bends the later one, by more
    # the faster the decay (the levels it crosses within a sample or two).
    accelerating = max(k_3, k_4) < -max(3.0 * hyp, _KAPPA_MIN)
    if not accelerating and abs(k_4 - k_3) > max(
        _KAPPA_MIN, 0.2 * max(abs(k_3), abs(k_4)), 3.0 * hyp
    ):
        return result(
            "undetermined",
            "tail_unsettled",
            f"the tail's trend is still changing (kappa {k_3:.2f} then {k_4:.2f} per decade "
            "over its two quarters): the record is too short to show the asymptotic kind",
        )
    # A trend must also change the time per decade by a factor 10^0.25 (1.8) over the
    # decades read: a slope of 0.03/decade over 3 decades is no evidence of a kind.
    sig = max(3.0 * se, _KAPPA_MIN, _TREND_MIN / ctx.decades)
    flat = abs(kappa) <= max(3.0 * se, _KAPPA_FLAT) and abs(kappa) + 2.0 * se <= _KAPPA_EXP
    if kappa < -sig or (unresolved >= 1.0 and kappa < -max(2.0 * se, _KAPPA_MIN, sig / 2)):
        g_last = 10.0 ** (yt[-1] + kappa * (dec[stop] - xt[-1]))  # s per decade, at the end
        extrap = float(tc[stop] + g_last / (-kappa * math.log(10.0)))
        return _finite_time(ctx, result, kappa, k_exp, extrap, details)
    if kappa > sig:
        # Growing gaps of a polynomial grow geometrically to the end: log(gap) rises on a
        # straight line in the decade. A decay that slowed down within the record (a fast
        # exponential giving way to a slower one) shows growing gaps over the tail too,
        # but their growth stops: the last crossings are evenly spaced again.
        n_end = max(4, xt.size // 3)
        k_end, se_end = weighted_slope(xt[-n_end:], yt[-n_end:], wt[-n_end:])
        details |= {"kappa_end": k_end, "kappa_end_se": se_end}
        if k_end + 3.0 * se_end < 0.5 * kappa:
            return result(
                "undetermined",
                "tail_unsettled",
                f"the time per decade grows over the tail (kappa = {kappa:.2f}/decade) but "
                f"stops growing over its last {n_end} crossings (kappa = {k_end:.2f} ± "
                f"{se_end:.2f}): the decay slowed down within the record, too late to tell "
                "a polynomial tail from a slower exponential",
            )
        p = 1.0 / k_exp
        return result(
            "polynomial",
            "polynomial",
            f"the time per decade grows over the tail (kappa = {kappa:.2f}/decade): "
            f"|x| ~ t^-{p:.3g}",
            exponent=p,
        )
    if flat:
        sel = np.append(use[tail:], use[-1] + 1)
        lam = -np.polyfit(tc[sel], -dec[sel] * math.log(10.0), 1)[0]
        return result(
            "exponential",
            "exponential",
            f"constant time per decade over the tail (kappa = {kappa:.3f} ± {se:.3f}"
            f"/decade): |x| ~ e^-{lam:.4g} t"
            + (f", down to a floor of {ctx.level_floor:.3g}" if ctx.reached else ""),
            rate=float(lam),
        )
    return result(
        "undetermined",
        "ambiguous_trend",
        f"the trend of the level-crossing gaps is ambiguous (kappa = {kappa:.2f} ± "
        f"{se:.2f} per decade)",
    )


def _spiral(ctx: _Context, t_floor, thr, min_decades, details):
    """Classify an oscillating decay by its half-turns (step 2 of the method), or None.

    A spiral into the origin (three or more half-turns shrinking geometrically with the
    amplitude) is finite-time if the envelope reaches the floor no later than the
    geometric series of the half-turns ends; constant half-turns with a geometric fall of
    their peaks are a linear spiral, exponential. Either is read from the last half-turns
    (a transient may come first). Anything else is left to the level crossings.
    """
    if ctx.x is None:
        return None
    found = half_turns(ctx.t, ctx.x, thr)
    if found is None or found[0].size < 3:
        return None
    h, p, tp, z_end = found
    details |= {"half_turns": [float(v) for v in h], "half_turn_peaks": [float(v) for v in p]}

    def result(kind, reason, evidence, **kw):
        return ConvergenceResult(
            kind, floor=ctx.level_floor, reason=reason, evidence=evidence, details=details, **kw
        )

    spiral = shrinking(h, p, z_end, ctx.amp, min_decades)
    # three half-turns shrinking by half or more each, or four that shrink
    if spiral is not None and (spiral[0] >= 4 or (spiral[0] == 3 and spiral[2] <= 0.5)):
        count, m, g_mean, extrap = spiral
        details |= {"turn_degree_slope": m, "turn_ratio": g_mean, "extrapolated_T": extrap}
        if not ctx.reached or t_floor is None:
            return None
        if t_floor > extrap + h[-1]:
            return result(
                "undetermined",
                "floor_time_mismatch",
                f"the half-turns shrink (by {g_mean:.2f} each) but the floor is reached at "
                f"{t_floor:.3g} s, after their geometric series ends at {extrap:.3g} s",
            )
        return result(
            "finite-time",
            "finite_time_spiral",
            f"a spiral into the origin: {count} half-turns above the floor, each "
            f"{g_mean:.2f} of the one before as the peaks fall (duration ~ "
            f"amplitude^{m:.2f}, |x| ~ (T-t)^{1.0 / m:.2g}); their series ends at "
            f"{extrap:.3g} s, and the envelope reaches the floor of {ctx.level_floor:.3g} "
            f"at {t_floor:.3g} s and stays",
            exponent=1.0 / m,
            settle_time=t_floor,
        )
    # A linear spiral: the last half-turns of one duration, the peaks falling geometrically.
    i0 = 0
    while h.size - i0 >= 4 and h[i0:].max() > _TURN_CONSTANT * h[i0:].min():
        i0 += 1
    span = math.log10(p[i0] / p[-1]) if p[-1] > 0 else 0.0
    if h.size - i0 >= 4 and span >= min_decades:
        tq, lp = tp[i0:], np.log(p[i0:])
        half = tq.size // 2
        lam = -float(np.polyfit(tq, lp, 1)[0])
        l1 = -float(np.polyfit(tq[: half + 1], lp[: half + 1], 1)[0])
        l2 = -float(np.polyfit(tq[half:], lp[half:], 1)[0])
        details["turn_rates"] = [l1, l2]
        if lam > 0.0 and abs(l2 - l1) <= 0.2 * max(abs(l1), abs(l2)):
            return result(
                "exponential",
                "exponential_spiral",
                f"a linear spiral: {tq.size} half-turns of one duration "
                f"({float(np.mean(h[i0:])):.3g} s) whose peaks fall geometrically: "
                f"|x| ~ e^-{lam:.4g} t",
                rate=lam,
            )
    return None


def _finite_time(ctx, result, kappa, k_exp, extrap, details):
    """Name an accelerating tail finite-time if it ends on the floor when the decay says."""
    if not ctx.reached:
        return result(
            "undetermined",
            "no_floor",
            "accelerating decay, but the envelope does not reach the given floor"
            if ctx.stated
            else "accelerating decay, but the record ends before it reaches a floor",
        )
    turns = None if ctx.x is None else zero_crossings(ctx.t, ctx.x, ctx.env, ctx.thr)
    if turns is not None:
        details["zero_crossings_above_floor"] = turns[0]
        # two half-turns shrinking at least as fast as the envelope's decay say
        found = half_turns(ctx.t, ctx.x, ctx.thr)
        spiral = found and shrinking(*found[0:2], found[3], ctx.amp, 0.0)
        if (
            spiral
            and (spiral[0] >= 3 or spiral[1] >= _TURN_SLOPE_TWO)
            and spiral[3] + found[0][-1] >= (ctx.t_floor or math.inf)
        ):
            details |= {"turn_degree_slope": spiral[1], "turn_ratio": spiral[2]}
        elif turns[1] < 3 or turns[2] > 0.5:
            # A damped oscillation's last flank dives to a zero crossing: an oscillating
            # decay is finite-time only if its turns shrink (a spiral into the origin).
            return result(
                "undetermined",
                "oscillation",
                f"the decay oscillates ({turns[0]} zero crossings above the floor"
                + (f", last half-turn {turns[2]:.2f} of the first" if turns[1] >= 3 else "")
                + "): an accelerating flank, not shrinking turns",
            )
    details["extrapolated_T"] = extrap
    t_ref = ctx.t_floor if ctx.t_floor is not None else extrap
    span = extrap - float(ctx.t[0])
    if t_ref > extrap + 0.25 * span:
        # A transient (a plateau of the envelope, then a faster drop) can shrink the gaps
        # too; a finite-time decay must reach the floor no later than it puts its zero.
        return result(
            "undetermined",
            "floor_time_mismatch",
            f"accelerating decay (kappa = {kappa:.2f}/decade), but the floor is reached at "
            f"{t_ref:.3g} s, well after the extrapolated zero at {extrap:.3g} s",
        )
    qexp = -1.0 / k_exp if k_exp < 0 else -1.0 / kappa
    return result(
        "finite-time",
        "finite_time",
        f"the time per decade shrinks over the tail (kappa = {kappa:.2f}/decade, |x| ~ "
        f"(T-t)^{qexp:.2g}) and the envelope reaches the floor of {ctx.level_floor:.3g} "
        "and stays",
        exponent=qexp,
        settle_time=t_ref,
    )
