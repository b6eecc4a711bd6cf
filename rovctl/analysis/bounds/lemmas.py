r"""Settling-time lemmas of the thesis (chapters 3 and 4), with their hypotheses checked.

- Lemma 3.1 (= 4.1): :math:`\dot V \le -\rho_1 V^{\rho_2}`, :math:`\rho_1 > 0`,
  :math:`0 < \rho_2 < 1` gives :math:`T \le V_0^{1-\rho_2}/(\rho_1(1-\rho_2))`.
- Lemma 4.2: :math:`\dot V \le -\rho_2 V^{\rho_3} - \rho_1 V` gives
  :math:`T \le (\rho_1(1-\rho_3))^{-1}\ln((\rho_1 V_0^{1-\rho_3} + \rho_2)/\rho_2)`.
- Lemma 4.3: :math:`\dot V \le -\rho_1 V^{\rho_4} - \rho_2 V^{\rho_5}` with
  :math:`\rho_4 = 1 - 1/(2\rho_3)`, :math:`\rho_5 = 1 + 1/(2\rho_3)`, :math:`\rho_3 > 1`
  gives :math:`T \le \pi\rho_3/\sqrt{\rho_1\rho_2}`.
- The fixed-time lemma (Polyakov 2012, Lemma 1, with :math:`k = 1`):
  :math:`\dot V \le -aV^p - bV^q`, :math:`0 < p < 1 < q`, gives a bound independent of
  :math:`V_0` (:func:`fixed_time_lemma_bound`, with the exact comparison time and its
  least upper bound).

All three were re-derived here (comparison lemma on :math:`W = V^{1-\rho}` or
:math:`W = V^{1/(2\rho_3)}`); the derivations are in each function's notes. Each returns
a :class:`rovctl.analysis.BoundRecord`; impossible inputs (a negative or non-finite
:math:`V_0`, ...) raise ``ValueError`` (``TypeError`` for values that are not numbers),
and inputs outside a hypothesis warn with :class:`~rovctl.TheoremConditionWarning`.
"""

from __future__ import annotations

import math

from ...core import validation as V
from .record import BoundRecord, Checks, safe_value

__all__ = [
    "fixed_time_lemma_bound",
    "fixed_time_value",
    "lemma_3_1_bound",
    "lemma_3_1_value",
    "lemma_4_1_bound",
    "lemma_4_2_bound",
    "lemma_4_2_value",
    "lemma_4_3_bound",
    "lemma_4_3_value",
]


def lemma_3_1_value(v0, rho1, rho2):
    """Return Lemma 3.1's (= 4.1's) bound V0^(1-rho2) / (rho1 (1-rho2)), unguarded."""
    return v0 ** (1.0 - rho2) / (rho1 * (1.0 - rho2))


def lemma_4_2_value(v0, rho1, rho2, rho3):
    """Return Lemma 4.2's bound ln((rho1 V0^(1-rho3) + rho2)/rho2) / (rho1 (1-rho3)), unguarded."""
    return math.log((rho1 * v0 ** (1.0 - rho3) + rho2) / rho2) / (rho1 * (1.0 - rho3))


def lemma_4_3_value(rho1, rho2, rho3):
    """Return Lemma 4.3's bound pi rho3 / sqrt(rho1 rho2), unguarded."""
    return math.pi * rho3 / math.sqrt(rho1 * rho2)


def lemma_3_1_bound(v0: float, rho1: float, rho2: float, *, warn: bool = True) -> dict:
    r"""Return Lemma 3.1's (= Lemma 4.1's) bound :math:`V_0^{1-\rho_2}/(\rho_1(1-\rho_2))`.

    Hypothesis: :math:`\dot V \le -\rho_1 V^{\rho_2}` with :math:`\rho_1 > 0` and
    :math:`0 < \rho_2 < 1`. Derivation: :math:`W = V^{1-\rho_2}` obeys
    :math:`\dot W = (1-\rho_2) V^{-\rho_2}\dot V \le -(1-\rho_2)\rho_1`, so :math:`W`
    reaches 0 no later than :math:`W_0/((1-\rho_2)\rho_1)`.

    Parameters
    ----------
    v0 : float
        :math:`V(x_0) \ge 0`, in the Lyapunov function's unit.
    rho1 : float
        Gain :math:`\rho_1`, must be > 0 for the lemma (unit of V^(1-rho2) per s).
    rho2 : float
        Exponent :math:`\rho_2`, must lie in (0, 1) for the lemma.
    warn : bool, default True
        Emit a :class:`~rovctl.TheoremConditionWarning` when a hypothesis fails.

    Returns
    -------
    BoundRecord
        The bound (see :mod:`rovctl.analysis.bounds.record`); ``value`` in s.

    Raises
    ------
    TypeError
        If an argument is not a real number.
    ValueError
        For a negative or non-finite ``v0``, or non-finite gains or exponents.

    Warns
    -----
    TheoremConditionWarning
        When a hypothesis of the lemma fails (with ``warn=True``); the record is then
        not applicable and its ``value`` is ``None``.

    Examples
    --------
    >>> from rovctl.analysis.bounds.lemmas import lemma_3_1_bound
    >>> lemma_3_1_bound(4.0, 2.0, 0.5).value  # 4^0.5 / (2 * 0.5)
    2.0
    """
    v0 = V.nonnegative("v0", v0)
    rho1 = V.finite("rho1", rho1)
    rho2 = V.finite("rho2", rho2)
    c = Checks()
    c.compare("rho1", rho1, ">", 0.0, f"rho1 > 0 (rho1 = {rho1:g})")
    c.compare("rho2", rho2, "in", (0.0, 1.0), f"0 < rho2 < 1 (rho2 = {rho2:g})")
    c.assume("V is positive definite and V' <= -rho1 V^rho2 along trajectories")
    val = safe_value(lambda: lemma_3_1_value(v0, rho1, rho2))
    return BoundRecord.build(
        "Lemma 3.1",
        "Lemma 3.1 = Lemma 4.1",
        "V0^(1-rho2) / (rho1 (1-rho2))",
        c,
        val,
        {"V0": v0, "rho1": rho1, "rho2": rho2},
        warn=warn,
    )


def fixed_time_value(v0, a, b, p, q):
    """Return the time of V' = -a V^p - b V^q from V0 to 0 (``v0 = inf``: the supremum).

    Unguarded: needs a, b > 0 and 0 < p < 1 < q. See :func:`fixed_time_lemma_bound`.
    """
    from scipy.special import betainc

    r = q - p
    mp = (1.0 - p) / r
    scale = (a / b) ** mp * math.pi / (a * r * math.sin(math.pi * mp))
    if v0 == 0.0:
        return 0.0
    if math.isinf(v0):
        return scale
    # x0 = w0^r / (1 + w0^r) with w0 = (b/a)^(1/r) V0, written to stay finite for large V0
    x0 = 1.0 / (1.0 + (a / b) / v0**r)
    return scale * float(betainc(mp, 1.0 - mp, x0))


def fixed_time_lemma_bound(
    v0: float, a: float, b: float, p: float, q: float, *, warn: bool = True
) -> BoundRecord:
    r"""Return the fixed-time lemma's settling bound for :math:`\dot V \le -aV^p - bV^q`.

    Hypothesis (Polyakov, "Nonlinear feedback design for fixed-time stabilization of
    linear control systems", IEEE TAC 57(8), 2012, Lemma 1 with :math:`k = 1`):
    :math:`V` positive definite, :math:`\dot V \le -aV^p - bV^q` with :math:`a, b > 0`,
    :math:`0 < p < 1 < q`. By the comparison lemma the settling time is at most that of
    :math:`\dot W = -aW^p - bW^q`, :math:`W(0) = V_0`:

    .. math::

        T(V_0) = \int_0^{V_0}\frac{dV}{aV^p + bV^q}
               = \frac{(a/b)^{m}}{a(q-p)}\,B(m, 1-m)\,I_{x_0}(m, 1-m),
        \qquad m = \frac{1-p}{q-p}, \quad
        x_0 = \frac{w_0^{q-p}}{1 + w_0^{q-p}}, \quad w_0 = (b/a)^{1/(q-p)}V_0,

    (substitute :math:`V = (a/b)^{1/(q-p)}w`, then :math:`x = w^{q-p}/(1+w^{q-p})`;
    :math:`I` is the regularised incomplete beta function and
    :math:`B(m, 1-m) = \pi/\sin(\pi m)`). It increases to

    .. math::

        T_{\max} = \frac{(a/b)^{m}\,\pi}{a(q-p)\sin(\pi m)}

    as :math:`V_0 \to \infty`: a bound independent of the initial state, the least one
    for this class (Aldana-López et al., "Enhancing the settling time estimation of a
    class of fixed-time stable systems", Int. J. Robust Nonlinear Control, 2019), below
    Polyakov's own estimate :math:`1/(a(1-p)) + 1/(b(q-1))` (recorded in the inputs).

    Parameters
    ----------
    v0 : float
        :math:`V_0 \ge 0`; ``math.inf`` gives :math:`T_{\max}`.
    a, b : float
        Gains, > 0 (units of V^(1-p) and V^(1-q) per s).
    p, q : float
        Exponents, :math:`0 < p < 1 < q`.
    warn : bool, default True
        Emit a :class:`~rovctl.TheoremConditionWarning` when a hypothesis fails.

    Returns
    -------
    BoundRecord
        ``value`` :math:`T(V_0)` in s; inputs hold ``T_max`` and Polyakov's estimate.

    Raises
    ------
    ValueError
        For a negative or NaN ``v0``, or non-finite gains or exponents.

    Examples
    --------
    With :math:`a = b = 1`, :math:`p = 1/2`, :math:`q = 3/2`,
    :math:`T(V_0) = 2\arctan\sqrt{V_0}` (substitute :math:`V = u^2`) and
    :math:`T_{\max} = \pi`:

    >>> import math
    >>> from rovctl.analysis.bounds.lemmas import fixed_time_lemma_bound
    >>> round(fixed_time_lemma_bound(3.0, 1.0, 1.0, 0.5, 1.5).value, 12)  # 2 pi / 3
    2.094395102393
    >>> fixed_time_lemma_bound(math.inf, 1.0, 1.0, 0.5, 1.5).value == math.pi
    True
    """
    if isinstance(v0, (int, float)) and math.isinf(v0) and v0 > 0:
        v0 = math.inf
    else:
        v0 = V.nonnegative("v0", v0)
    a, b, p, q = (V.finite(n, x) for n, x in (("a", a), ("b", b), ("p", p), ("q", q)))
    c = Checks()
    c.compare("a", a, ">", 0.0, f"a > 0 (a = {a:g})")
    c.compare("b", b, ">", 0.0, f"b > 0 (b = {b:g})")
    c.compare("p", p, "in", (0.0, 1.0), f"0 < p < 1 (p = {p:g})")
    c.compare("q", q, ">", 1.0, f"q > 1 (q = {q:g})")
    c.assume("V is positive definite and V' <= -a V^p - b V^q along trajectories")
    ok = a > 0.0 and b > 0.0 and 0.0 < p < 1.0 < q
    val = safe_value(lambda: fixed_time_value(v0, a, b, p, q)) if ok else None
    inputs = {"V0": "sup over V0" if math.isinf(v0) else v0, "a": a, "b": b, "p": p, "q": q}
    if ok:
        inputs["T_max"] = fixed_time_value(math.inf, a, b, p, q)
        inputs["polyakov_estimate"] = 1.0 / (a * (1.0 - p)) + 1.0 / (b * (q - 1.0))
    return BoundRecord.build(
        "fixed-time lemma",
        "Polyakov (2012) Lemma 1; least upper bound: Aldana-Lopez et al. (2019)",
        "int_0^V0 dV / (a V^p + b V^q) <= (a/b)^m pi / (a (q-p) sin(pi m)), m = (1-p)/(q-p)",
        c,
        val,
        inputs,
        warn=warn,
    )


lemma_4_1_bound = lemma_3_1_bound
"""Lemma 4.1 is Lemma 3.1 restated in chapter 4; same function."""


def lemma_4_2_bound(
    v0: float, rho1: float, rho2: float, rho3: float, *, warn: bool = True
) -> dict:
    r"""Return the settling-time bound of Lemma 4.2.

    Hypothesis: :math:`\dot V \le -\rho_2 V^{\rho_3} - \rho_1 V`, :math:`\rho_1, \rho_2 > 0`,
    :math:`0 < \rho_3 < 1`. Bound:
    :math:`T \le (\rho_1(1-\rho_3))^{-1}\,\ln\big((\rho_1 V_0^{1-\rho_3} + \rho_2)/\rho_2\big)`.
    Derivation: :math:`W = V^{1-\rho_3}` obeys
    :math:`\dot W \le -(1-\rho_3)(\rho_1 W + \rho_2)`; integrating
    :math:`dW/(\rho_1 W + \rho_2)` from :math:`W_0` to 0 gives the bound. It is never
    larger than Lemma 3.1's bound with :math:`(\rho_2, \rho_3)` (since
    :math:`\ln(1+x) \le x`), and tends to it as :math:`\rho_1 \to 0`.

    Parameters
    ----------
    v0 : float
        :math:`V(x_0) \ge 0`.
    rho1 : float
        Coefficient of the linear term, > 0 for the lemma, 1/s.
    rho2 : float
        Coefficient of the power term, > 0 for the lemma.
    rho3 : float
        Exponent of the power term, in (0, 1) for the lemma.
    warn : bool, default True
        Emit a :class:`~rovctl.TheoremConditionWarning` when a hypothesis fails.

    Returns
    -------
    BoundRecord
        The bound; ``value`` in s.

    Raises
    ------
    TypeError
        If an argument is not a real number.
    ValueError
        For a negative or non-finite ``v0``, or non-finite gains or exponents.

    Warns
    -----
    TheoremConditionWarning
        When a hypothesis of the lemma fails (with ``warn=True``); the record is then
        not applicable and its ``value`` is ``None``.

    Examples
    --------
    >>> import math
    >>> from rovctl.analysis.bounds.lemmas import lemma_4_2_bound
    >>> b = lemma_4_2_bound(1.0, 1.0, 1.0, 0.5)  # 2 ln 2
    >>> round(b.value, 12) == round(2 * math.log(2.0), 12)
    True
    """
    v0 = V.nonnegative("v0", v0)
    rho1, rho2, rho3 = V.finite("rho1", rho1), V.finite("rho2", rho2), V.finite("rho3", rho3)
    c = Checks()
    c.compare("rho1", rho1, ">", 0.0, f"rho1 > 0 (rho1 = {rho1:g})")
    c.compare("rho2", rho2, ">", 0.0, f"rho2 > 0 (rho2 = {rho2:g})")
    c.compare("rho3", rho3, "in", (0.0, 1.0), f"0 < rho3 < 1 (rho3 = {rho3:g})")
    c.assume("V is positive definite and V' <= -rho2 V^rho3 - rho1 V along trajectories")
    val = safe_value(lambda: lemma_4_2_value(v0, rho1, rho2, rho3))
    return BoundRecord.build(
        "Lemma 4.2",
        "Lemma 4.2",
        "(rho1 (1-rho3))^-1 ln((rho1 V0^(1-rho3) + rho2) / rho2)",
        c,
        val,
        {"V0": v0, "rho1": rho1, "rho2": rho2, "rho3": rho3},
        warn=warn,
    )


def lemma_4_3_bound(
    rho1: float, rho2: float, rho3: float, *, v0: float | None = None, warn: bool = True
) -> dict:
    r"""Return Lemma 4.3's bound :math:`T \le \pi\rho_3/\sqrt{\rho_1\rho_2}`.

    Hypothesis: :math:`\dot V \le -\rho_1 V^{\rho_4} - \rho_2 V^{\rho_5}` with
    :math:`\rho_4 = 1 - 1/(2\rho_3)`, :math:`\rho_5 = 1 + 1/(2\rho_3)`,
    :math:`\rho_1, \rho_2 > 0`, :math:`\rho_3 > 1`. The bound does not depend on
    :math:`V_0` (fixed-time). Derivation: with :math:`p = 1/(2\rho_3)`,
    :math:`W = V^p` obeys :math:`\dot W \le -p(\rho_1 + \rho_2 W^2)`, so the time to
    reach 0 is at most :math:`(p\sqrt{\rho_1\rho_2})^{-1}\arctan(W_0\sqrt{\rho_2/\rho_1})
    < \pi\rho_3/\sqrt{\rho_1\rho_2}`. (The derivation needs only :math:`\rho_3 > 1/2`;
    the lemma is checked as stated, :math:`\rho_3 > 1`.)

    Parameters
    ----------
    rho1, rho2 : float
        Gains of the two power terms, > 0 for the lemma.
    rho3 : float
        The lemma's :math:`\rho_3`, > 1; it fixes both exponents.
    v0 : float, optional
        :math:`V(x_0) \ge 0`; if given, the record's ``inputs`` also hold the tighter
        initial-state bound ``tight_value`` = :math:`2\rho_3\arctan(V_0^{1/(2\rho_3)}
        \sqrt{\rho_2/\rho_1})/\sqrt{\rho_1\rho_2}` from the same derivation.
    warn : bool, default True
        Emit a :class:`~rovctl.TheoremConditionWarning` when a hypothesis fails.

    Returns
    -------
    BoundRecord
        The bound; ``value`` in s.

    Raises
    ------
    TypeError
        If an argument is not a real number.
    ValueError
        For a negative or non-finite ``v0``, or non-finite gains or exponents.

    Warns
    -----
    TheoremConditionWarning
        When a hypothesis of the lemma fails (with ``warn=True``); the record is then
        not applicable and its ``value`` is ``None``.

    Examples
    --------
    >>> import math
    >>> from rovctl.analysis.bounds.lemmas import lemma_4_3_bound
    >>> lemma_4_3_bound(1.0, 4.0, 2.0).value == math.pi  # pi * 2 / sqrt(4)
    True
    """
    rho1, rho2, rho3 = V.finite("rho1", rho1), V.finite("rho2", rho2), V.finite("rho3", rho3)
    c = Checks()
    c.compare("rho1", rho1, ">", 0.0, f"rho1 > 0 (rho1 = {rho1:g})")
    c.compare("rho2", rho2, ">", 0.0, f"rho2 > 0 (rho2 = {rho2:g})")
    c.compare("rho3", rho3, ">", 1.0, f"rho3 > 1 (rho3 = {rho3:g})")
    c.assume("V' <= -rho1 V^(1 - 1/(2 rho3)) - rho2 V^(1 + 1/(2 rho3)) along trajectories")
    inputs: dict = {"rho1": rho1, "rho2": rho2, "rho3": rho3}
    if rho3 != 0:
        inputs["rho4"] = 1.0 - 1.0 / (2.0 * rho3)
        inputs["rho5"] = 1.0 + 1.0 / (2.0 * rho3)
    if v0 is not None:
        v0 = V.nonnegative("v0", v0)
        inputs["V0"] = v0
        inputs["tight_value"] = safe_value(
            lambda: (
                2.0
                * rho3
                * math.atan(v0 ** (1.0 / (2.0 * rho3)) * math.sqrt(rho2 / rho1))
                / math.sqrt(rho1 * rho2)
            )
        )
    val = safe_value(lambda: lemma_4_3_value(rho1, rho2, rho3))
    return BoundRecord.build(
        "Lemma 4.3",
        "Lemma 4.3",
        "pi rho3 / sqrt(rho1 rho2)",
        c,
        val,
        inputs,
        warn=warn,
    )
