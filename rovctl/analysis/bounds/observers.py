r"""Settling-time bounds of the observers: the thesis's theorem (equation 4.10) and super-twisting.

:func:`observer_theorem_bounds` applies the lemmas of :mod:`rovctl.analysis.bounds.lemmas` to the
proof's last inequality (4.28) as the thesis does, checking each hypothesis;
:func:`super_twisting_bound` is the quadratic-Lyapunov bound of Moreno & Osorio for the
super-twisting error dynamics. Each returns :class:`rovctl.analysis.BoundRecord`
objects.
"""

from __future__ import annotations

import dataclasses
import math
from functools import cache

import numpy as np

from ...core import validation as V
from .lemmas import lemma_3_1_value, lemma_4_2_value, lemma_4_3_value
from .record import BoundRecord, Checks, safe_value

__all__ = [
    "coef_4_28",
    "observer_theorem_bounds",
    "super_twisting_bound",
    "super_twisting_optimized_bound",
    "with_assumptions",
]


def coef_4_28(eta3, n, beta):
    """Return the coefficient eta3 n^-beta 2^(1-beta) of the V^beta term of inequality 4.28."""
    return eta3 * n ** (-beta) * 2.0 ** (1.0 - beta)


# --- the observer theorem (4.10) --------------------------------------------------------


def observer_theorem_bounds(
    ex0_norm: float,
    ev0_norm: float,
    *,
    eta0: float,
    eta2: float,
    eta3: float,
    alpha: float,
    beta: float,
    n: int,
    warn: bool = True,
) -> dict:
    r"""Return the observer theorem's three settling-time bounds (equation 4.10), checked.

    The proof ends (eq. 4.28) with, for :math:`V = \|\tilde e_x\| + \|\tilde e_v\|`,

    .. math::

        \dot V \le -\eta_0 V - \eta_2 V^\alpha - c\,V^\beta, \qquad
        c = \eta_3\, n^{-\beta}\, 2^{1-\beta}.

    Each bound of 4.10 is one of the lemmas applied to 4.28. What is valid *given 4.28*
    (whether 4.28 follows from 4.24-4.27 is a separate claim, questioned at step 4.21;
    it is listed as ``assumed:`` here and measured by the audit):

    - ``lemma_4_1``, :math:`T \le (\eta_2(1-\alpha))^{-1} V_0^{1-\alpha}`.
      The proof identifies :math:`\eta_0 = 0`, :math:`\eta_3 = 0`. Those are not
      needed: with :math:`\eta_0, \eta_3 \ge 0` the terms :math:`-\eta_0 V` and
      :math:`-cV^\beta` are :math:`\le 0`, so 4.28 implies
      :math:`\dot V \le -\eta_2 V^\alpha` and Lemma 4.1 applies with
      :math:`\rho_1 = \eta_2`, :math:`\rho_2 = \alpha`. Applicable whenever
      :math:`\eta_2 > 0`, :math:`0 < \alpha < 1`, :math:`\eta_0, \eta_3 \ge 0`.
    - ``lemma_4_2``, :math:`T \le (\eta_0(1-\alpha))^{-1}
      (\ln(\eta_0 V_0^{1-\alpha} + \eta_2) - \ln\eta_2)`.
      Lemma 4.2's statement (:math:`\dot V \le -\rho_2 V^{\rho_3} - \rho_1 V`) matches
      4.28 with :math:`\rho_1 = \eta_0` (linear term), :math:`\rho_2 = \eta_2`,
      :math:`\rho_3 = \alpha`, the :math:`V^\beta` term dropped as above; the printed
      formula of 4.10 is exactly that instance (both forms are evaluated and returned in
      ``inputs``). The proof's text names the identification differently
      (":math:`\eta_2 = \rho_1`, :math:`\alpha = \rho_2`, :math:`\eta_0 = \rho_3`"),
      which does not match the lemma's lettering; the formula, not that sentence, is
      what is implemented. Needs :math:`\eta_0 > 0`, :math:`\eta_2 > 0`,
      :math:`0 < \alpha < 1`, :math:`\eta_3 \ge 0`.
    - ``lemma_4_3``, :math:`T \le \pi\rho_3(\sqrt{2^{1-\beta}n^{-\beta}\eta_2\eta_3})^{-1}`.
      Lemma 4.3 with :math:`\rho_1 = \eta_2`, :math:`\rho_2 = c`, :math:`\rho_4 = \alpha
      = 1 - 1/(2\rho_3)`, :math:`\rho_5 = \beta = 1 + 1/(2\rho_3)`, :math:`\rho_3 > 1`.
      That forces :math:`\alpha + \beta = 2` and :math:`\alpha > 1/2`; the proof also sets
      :math:`\eta_0 = 0`, which again is not needed (the term is dropped). With the
      thesis's :math:`\alpha = 0.9`, :math:`\beta = 1.3` (eq. 5.7),
      :math:`\alpha + \beta = 2.2`: not applicable. The formula is still evaluated with
      :math:`\rho_3` taken from :math:`\alpha` and from :math:`\beta` (``inputs``), and a
      valid substitute for any :math:`0 < \alpha < 1 < \beta` is returned under
      ``substitute``: splitting at :math:`V^*` (drop the :math:`V^\beta` term below it,
      the :math:`V^\alpha` term above it),
      :math:`T \le V^{*\,1-\alpha}/(\eta_2(1-\alpha)) + V^{*\,1-\beta}/(c(\beta-1))`,
      minimised at :math:`V^* = (\eta_2/c)^{1/(\beta-\alpha)}`; a fixed-time bound.

    Parameters
    ----------
    ex0_norm : float
        :math:`\|\tilde e_x(0)\| = \|\hat x(0) - x(0)\| \ge 0`.
    ev0_norm : float
        :math:`\|\tilde e_v(0)\| = \|\hat v(0) - v(0)\| \ge 0`.
    eta0 : float
        :math:`\eta_0` of 4.24 (:math:`\eta_1 = \eta_5 + \eta_0`, :math:`\eta_4 = 1 + \eta_0`).
    eta2 : float
        Gain :math:`\eta_2` of the :math:`\mathrm{sig}^\alpha` term of 4.6.
    eta3 : float
        Gain :math:`\eta_3` of the :math:`\mathrm{sig}^\beta` term of 4.6.
    alpha : float
        Exponent :math:`\alpha`, the observer asks :math:`0 < \alpha < 1`.
    beta : float
        Exponent :math:`\beta \ge 1`.
    n : int
        Number of degrees of freedom (length of x); >= 1. (The thesis's eq. 5.7 uses
        n = 2 for its 1-DOF case.)
    warn : bool, default True
        Emit a :class:`~rovctl.TheoremConditionWarning` for each bound that does not apply.

    Returns
    -------
    dict of str to BoundRecord
        ``{"lemma_4_3": rec, "lemma_4_1": rec, "lemma_4_2": rec}``; ``lemma_4_3`` also
        carries ``extra["substitute"]`` (a record).

    Raises
    ------
    ValueError
        For negative or non-finite initial-error norms, or non-finite gains.

    Warns
    -----
    TheoremConditionWarning
        With ``warn=True``, for each bound whose checked hypotheses fail.

    Examples
    --------
    The thesis's case (eq. 5.7) with :math:`\hat x(0) = \hat v(0) = 0`, x(0) = 20,
    v(0) = -60:

    >>> import warnings
    >>> from rovctl.analysis.bounds.observers import observer_theorem_bounds
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("ignore")
    ...     b = observer_theorem_bounds(
    ...         20.0, 60.0, eta0=0.1, eta2=1.0, eta3=1.0, alpha=0.9, beta=1.3, n=2
    ...     )
    >>> b["lemma_4_3"].applicable, round(b["lemma_4_1"].value, 3)
    (False, 15.499)
    >>> round(b["lemma_4_2"].value, 3)
    14.409
    """
    ex0 = V.nonnegative("ex0_norm", ex0_norm)
    ev0 = V.nonnegative("ev0_norm", ev0_norm)
    eta0, eta2, eta3 = V.finite("eta0", eta0), V.finite("eta2", eta2), V.finite("eta3", eta3)
    alpha, beta = V.finite("alpha", alpha), V.finite("beta", beta)
    if isinstance(n, bool) or not float(V.finite("n", n)).is_integer() or int(n) < 1:
        raise ValueError(f"n must be an integer >= 1, got {n!r}")
    n = int(n)
    v0 = ex0 + ev0
    cpow = coef_4_28(eta3, n, beta)
    ineq = (
        "inequality 4.28, V' <= -eta0 V - eta2 V^alpha - eta3 n^-beta 2^(1-beta) V^beta, "
        "holds along the error trajectories (not checked here; the proof's step 4.21 is "
        "questioned, see the audit)"
    )
    base = {"V0": v0, "ex0_norm": ex0, "ev0_norm": ev0, "eta0": eta0, "eta2": eta2}
    base |= {"eta3": eta3, "alpha": alpha, "beta": beta, "n": n}

    q = (eta0, eta2, eta3, alpha, beta, v0, cpow, ineq, base, warn)
    r43 = _bound_4_3(*q)
    substitute = _substitute(*q)
    r43 = dataclasses.replace(r43, extra={"substitute": substitute})
    return {"lemma_4_3": r43, "lemma_4_1": _bound_4_1(*q), "lemma_4_2": _bound_4_2(*q)}


def _bound_4_1(eta0, eta2, eta3, alpha, beta, v0, cpow, ineq, base, warn) -> BoundRecord:
    """Return the 2nd bound of 4.10: Lemma 4.1 with rho1 = eta2, rho2 = alpha."""
    c1 = Checks()
    c1.compare("eta2", eta2, ">", 0.0, f"rho1 = eta2 > 0 (eta2 = {eta2:g})")
    c1.compare("alpha", alpha, "in", (0.0, 1.0), f"rho2 = alpha in (0, 1) (alpha = {alpha:g})")
    c1.compare(
        "eta0",
        eta0,
        ">=",
        0.0,
        f"eta0 >= 0, so the dropped term -eta0 V is <= 0 (eta0 = {eta0:g})",
    )
    c1.compare(
        "eta3",
        eta3,
        ">=",
        0.0,
        f"eta3 >= 0, so the dropped term -eta3 n^-beta 2^(1-beta) V^beta is <= 0 "
        f"(eta3 = {eta3:g})",
    )
    c1.assume(ineq)
    c1.note(
        "the proof identifies eta0 = 0 and eta3 = 0; not required, the dropped terms are "
        f"non-positive (here eta0 = {eta0:g}, eta3 = {eta3:g})"
    )
    v41 = safe_value(lambda: lemma_3_1_value(v0, eta2, alpha))
    r41 = BoundRecord.build(
        "Observer theorem, 2nd bound of 4.10 (Lemma 4.1)",
        "eq. 4.10 (ii), Lemma 4.1 with rho1 = eta2, rho2 = alpha",
        "(eta2 (1-alpha))^-1 (||e_x(0)|| + ||e_v(0)||)^(1-alpha)",
        c1,
        v41,
        base,
        warn=warn,
    )
    return r41


def _bound_4_2(eta0, eta2, eta3, alpha, beta, v0, cpow, ineq, base, warn) -> BoundRecord:
    """Return the 3rd bound of 4.10: Lemma 4.2 with rho1 = eta0, rho2 = eta2, rho3 = alpha."""
    c2 = Checks()
    c2.compare("eta0", eta0, ">", 0.0, f"rho1 = eta0 > 0 (eta0 = {eta0:g})")
    c2.compare("eta2", eta2, ">", 0.0, f"rho2 = eta2 > 0 (eta2 = {eta2:g})")
    c2.compare("alpha", alpha, "in", (0.0, 1.0), f"rho3 = alpha in (0, 1) (alpha = {alpha:g})")
    c2.compare(
        "eta3",
        eta3,
        ">=",
        0.0,
        f"eta3 >= 0, so the dropped term -eta3 n^-beta 2^(1-beta) V^beta is <= 0 "
        f"(eta3 = {eta3:g})",
    )
    c2.assume(ineq)
    c2.note(
        "Lemma 4.2 matched to 4.28 as rho1 = eta0, rho2 = eta2, rho3 = alpha; the printed "
        "4.10 formula is this instance. The proof's sentence 'eta2 = rho1, alpha = rho2, "
        "eta0 = rho3' does not match the lemma's lettering; eta3 = 0 is not required"
    )
    general = safe_value(lambda: lemma_4_2_value(v0, eta0, eta2, alpha))
    printed = safe_value(
        lambda: (
            (math.log(eta0 * v0 ** (1.0 - alpha) + eta2) - math.log(eta2)) / (eta0 * (1.0 - alpha))
        )
    )
    r42 = BoundRecord.build(
        "Observer theorem, 3rd bound of 4.10 (Lemma 4.2)",
        "eq. 4.10 (iii), Lemma 4.2 with rho1 = eta0, rho2 = eta2, rho3 = alpha",
        "(eta0 (1-alpha))^-1 (ln(eta0 (||e_x(0)|| + ||e_v(0)||)^(1-alpha) + eta2) - ln eta2)",
        c2,
        general,
        base | {"printed_form": printed, "lemma_form": general},
        warn=warn,
    )
    return r42


def _bound_4_3(eta0, eta2, eta3, alpha, beta, v0, cpow, ineq, base, warn) -> BoundRecord:
    """Return the 1st bound of 4.10: Lemma 4.3, which needs alpha + beta = 2."""
    c3 = Checks()
    c3.compare("eta2", eta2, ">", 0.0, f"rho1 = eta2 > 0 (eta2 = {eta2:g})")
    c3.compare("eta3", eta3, ">", 0.0, f"rho2 = eta3 n^-beta 2^(1-beta) > 0 (eta3 = {eta3:g})")
    c3.compare(
        "alpha + beta",
        alpha + beta,
        "==",
        2.0,
        "alpha + beta = 2, as alpha = rho4 = 1 - 1/(2 rho3) and beta = rho5 = "
        f"1 + 1/(2 rho3) require (alpha + beta = {alpha + beta:g})",
    )
    rho3_a = safe_value(lambda: 1.0 / (2.0 * (1.0 - alpha)))
    rho3_b = safe_value(lambda: 1.0 / (2.0 * (beta - 1.0)))
    rho3 = rho3_a if rho3_a is not None else rho3_b
    c3.check(
        rho3 is not None and rho3 > 1.0,
        "rho3 = 1/(2 (1 - alpha)) > 1, i.e. alpha > 1/2"
        + (f" (rho3 = {rho3:g})" if rho3 is not None else " (rho3 undefined)"),
        name="rho3",
        value=rho3,
        relation=">",
        limit=1.0,
    )
    c3.compare(
        "eta0",
        eta0,
        ">=",
        0.0,
        f"eta0 >= 0, so the dropped term -eta0 V is <= 0 (eta0 = {eta0:g})",
    )
    c3.assume(ineq)
    c3.note(
        "the proof sets eta0 = 0; not required, the term -eta0 V is non-positive "
        f"(here eta0 = {eta0:g})"
    )

    def _pr(r):
        return safe_value(lambda: lemma_4_3_value(eta2, cpow, r))

    v43 = _pr(rho3) if rho3 is not None else None
    r43 = BoundRecord.build(
        "Observer theorem, 1st bound of 4.10 (Lemma 4.3)",
        "eq. 4.10 (i), Lemma 4.3 with rho1 = eta2, rho2 = eta3 n^-beta 2^(1-beta), "
        "rho4 = alpha, rho5 = beta",
        "pi rho3 (sqrt(2^(1-beta) n^-beta eta2 eta3))^-1",
        c3,
        v43,
        base
        | {
            "rho2": cpow,
            "rho3_from_alpha": rho3_a,
            "rho3_from_beta": rho3_b,
            "evaluates_to_with_rho3_from_alpha": _pr(rho3_a) if rho3_a is not None else None,
            "evaluates_to_with_rho3_from_beta": _pr(rho3_b) if rho3_b is not None else None,
        },
        warn=warn,
    )
    return r43


def _substitute(eta0, eta2, eta3, alpha, beta, v0, cpow, ineq, base, warn) -> BoundRecord:
    """Return a fixed-time bound from 4.28 valid for any 0 < alpha < 1 < beta."""
    cs = Checks()
    cs.compare("eta2", eta2, ">", 0.0, f"eta2 > 0 (eta2 = {eta2:g})")
    cs.compare("eta3", eta3, ">", 0.0, f"eta3 > 0 (eta3 = {eta3:g})")
    cs.compare("alpha", alpha, "in", (0.0, 1.0), f"0 < alpha < 1 (alpha = {alpha:g})")
    cs.compare("beta", beta, ">", 1.0, f"beta > 1 (beta = {beta:g})")
    cs.compare("eta0", eta0, ">=", 0.0, f"eta0 >= 0 (eta0 = {eta0:g})")
    cs.assume(ineq)

    def _sub():
        vstar = (eta2 / cpow) ** (1.0 / (beta - alpha))
        return vstar ** (1.0 - alpha) / (eta2 * (1.0 - alpha)) + vstar ** (1.0 - beta) / (
            cpow * (beta - 1.0)
        )

    substitute = BoundRecord.build(
        "fixed-time substitute for the 1st bound of 4.10",
        "4.28 split at V* = (eta2/c)^(1/(beta-alpha)), c = eta3 n^-beta 2^(1-beta)",
        "V*^(1-alpha)/(eta2 (1-alpha)) + V*^(1-beta)/(c (beta-1))",
        cs,
        safe_value(_sub),
        {"eta2": eta2, "c": cpow, "alpha": alpha, "beta": beta},
        note="derived here, not in the thesis; independent of the initial errors",
        warn=False,
    )
    return substitute


# --- super-twisting ---------------------------------------------------------------------


def _sta_matrices(k1: float, k2: float, f: float):
    p = 0.5 * np.array([[4.0 * k2 + k1 * k1, -k1], [-k1, 2.0]])

    def q(c):
        return np.array(
            [[k1 * k2 + 0.5 * k1**3 + c * k1, -0.5 * k1 * k1 - c], [-0.5 * k1 * k1 - c, 0.5 * k1]]
        )

    return p, q(f), q(-f)


def super_twisting_bound(
    e10: float, e20: float, *, k1: float, k2: float, f_plus: float, warn: bool = True
) -> dict:
    r"""Return a finite-time bound for the super-twisting error dynamics (quadratic Lyapunov).

    Error dynamics of the super-twisting observer of Davila, Fridman & Levant
    ("Second-order sliding-mode observer for mechanical systems", IEEE Trans. Automatic
    Control 50(11), 2005), with :math:`k_1 = \lambda`, :math:`k_2 = \alpha` in their
    notation:

    .. math::

        \dot e_1 = -k_1 |e_1|^{1/2}\mathrm{sgn}(e_1) + e_2, \qquad
        \dot e_2 = -k_2\,\mathrm{sgn}(e_1) + \rho(t), \qquad |\rho(t)| \le f^+ .

    The bound uses the quadratic-form Lyapunov function of Moreno & Osorio ("A Lyapunov
    approach to second-order sliding mode controllers and observers", Proc. 47th IEEE
    CDC, 2008; "Strict Lyapunov functions for the super-twisting algorithm", IEEE Trans.
    Automatic Control 57(4):1035-1040, 2012):
    :math:`V = \zeta^T P \zeta`, :math:`\zeta = (|e_1|^{1/2}\mathrm{sgn}(e_1), e_2)`,
    :math:`P = \tfrac12\begin{pmatrix}4k_2 + k_1^2 & -k_1\\ -k_1 & 2\end{pmatrix}`, and
    their convergence-time estimate :math:`T \le 2V^{1/2}(\zeta_0)/\gamma`,
    :math:`\gamma = \lambda_{\min}^{1/2}(P)\,q/\lambda_{\max}(P)`. (The papers' text was not
    available while writing this; every step below was re-derived, and the test suite
    checks the bound against simulations.)

    Derivation. Away from :math:`e_1 = 0`,
    :math:`\dot\zeta = |\zeta_1|^{-1}(A + cE)\zeta` with
    :math:`A = \begin{pmatrix}-k_1/2 & 1/2\\ -k_2 & 0\end{pmatrix}`,
    :math:`E = \begin{pmatrix}0 & 0\\ 1 & 0\end{pmatrix}` and
    :math:`c = \rho\,\mathrm{sgn}(e_1) \in [-f^+, f^+]`; so
    :math:`\dot V = -|\zeta_1|^{-1}\zeta^T Q(c)\zeta` with
    :math:`Q(c) = \begin{pmatrix}k_1k_2 + k_1^3/2 + ck_1 & -k_1^2/2 - c\\
    -k_1^2/2 - c & k_1/2\end{pmatrix}`. :math:`Q` is affine in :math:`c` and
    :math:`\lambda_{\min}` is concave, so :math:`q = \min(\lambda_{\min}Q(f^+),
    \lambda_{\min}Q(-f^+))` bounds :math:`\zeta^TQ(c)\zeta/\|\zeta\|^2` for every
    admissible perturbation. :math:`\det Q(c) = k_1^2(k_2 - c)/2 - c^2`, hence
    :math:`q > 0` exactly when :math:`k_1 > 0` and :math:`k_2 > f^+ + 2(f^+)^2/k_1^2`
    (derived here for this P). With :math:`|\zeta_1| \le \|\zeta\| \le
    (V/\lambda_{\min}(P))^{1/2}` and :math:`\|\zeta\|^2 \ge V/\lambda_{\max}(P)`:
    :math:`\dot V \le -\gamma V^{1/2}`, and Lemma 3.1 with :math:`\rho_2 = 1/2` gives
    the bound. Both :math:`e_1` and :math:`e_2` are zero from then on. The last step
    loses a factor :math:`(\lambda_{\max}/\lambda_{\min})^{1/2}(P)`; using
    :math:`\|\zeta\|^2/|\zeta_1| \ge \|\zeta\| \ge (V/\lambda_{\max}(P))^{1/2}`
    instead gives the tighter, equally valid
    :math:`T \le 2(\lambda_{\max}(P) V_0)^{1/2}/q`, returned as
    ``inputs["tight_value"]``.

    Parameters
    ----------
    e10 : float
        Initial output error :math:`e_1(0)`.
    e20 : float
        Initial velocity error :math:`e_2(0)`.
    k1 : float
        Gain of the :math:`|e_1|^{1/2}` term (DFL's :math:`\lambda`); > 0 for the bound.
    k2 : float
        Gain of the switching term (DFL's :math:`\alpha`); must exceed
        :math:`f^+(1 + 2f^+/k_1^2)`.
    f_plus : float
        Bound :math:`f^+ \ge 0` on :math:`|\rho(t)|` (DFL's :math:`f^+`).
    warn : bool, default True
        Emit a :class:`~rovctl.TheoremConditionWarning` when a gain condition fails.

    Returns
    -------
    BoundRecord
        The bound; ``value`` in s, ``inputs`` with ``V0``, ``gamma``, ``q``,
        ``lambda_min_P``, ``lambda_max_P``.

    Raises
    ------
    ValueError
        For non-finite errors or gains, or a negative ``f_plus``.

    Warns
    -----
    TheoremConditionWarning
        With ``warn=True``, when a gain condition fails.

    Examples
    --------
    >>> from rovctl.analysis.bounds.observers import super_twisting_bound
    >>> b = super_twisting_bound(1.0, 0.0, k1=2.0, k2=2.0, f_plus=0.5)
    >>> b.applicable, round(b.value, 2), round(b.inputs["tight_value"], 2)
    (True, 119.3, 43.08)
    """
    e10, e20 = V.finite("e10", e10), V.finite("e20", e20)
    k1, k2 = V.finite("k1", k1), V.finite("k2", k2)
    f = V.nonnegative("f_plus", f_plus)
    c = Checks()
    c.compare("k1", k1, ">", 0.0, f"k1 > 0 (k1 = {k1:g})")
    k2min = f + 2.0 * f * f / (k1 * k1) if k1 != 0 else math.inf
    c.compare(
        "k2", k2, ">", k2min, f"k2 > f_plus (1 + 2 f_plus / k1^2) (k2 = {k2:g}, needs > {k2min:g})"
    )
    inputs: dict = {"e10": e10, "e20": e20, "k1": k1, "k2": k2, "f_plus": f}
    val = None
    if k1 > 0.0 and k2 > 0.0:
        p, qp, qm = _sta_matrices(k1, k2, f)
        lp = np.linalg.eigvalsh(p)
        q = float(min(np.linalg.eigvalsh(qp)[0], np.linalg.eigvalsh(qm)[0]))
        c.compare(
            "q", q, ">", 0.0, f"Q(+f_plus) > 0 and Q(-f_plus) > 0 (min eigenvalue q = {q:.6g})"
        )
        zeta = np.array([math.sqrt(abs(e10)) * math.copysign(1.0, e10) * (e10 != 0), e20])
        v0 = float(zeta @ p @ zeta)
        gamma = math.sqrt(lp[0]) * q / lp[-1]
        inputs |= {"V0": v0, "q": q, "gamma": gamma}
        # Tighter, same derivation: ||zeta||^2/|zeta1| >= ||zeta|| >= (V/lambda_max)^(1/2).
        inputs["tight_value"] = 2.0 * math.sqrt(v0 * lp[-1]) / q if q > 0 else None
        inputs |= {"lambda_min_P": float(lp[0]), "lambda_max_P": float(lp[-1])}
        if gamma > 0:
            val = 2.0 * math.sqrt(v0) / gamma
    c.assume("|rho(t)| <= f_plus for all t")
    return BoundRecord.build(
        "super-twisting (Moreno-Osorio quadratic Lyapunov function)",
        "T <= 2 V^(1/2)(zeta0) / gamma",
        "2 sqrt(zeta0' P zeta0) / (lambda_min(P)^(1/2) q / lambda_max(P))",
        c,
        val,
        inputs,
        warn=warn,
    )


def _sta_q(P: np.ndarray, k1: float, k2: float, f: float) -> float:
    """Least eigenvalue of Q_P(c) = -((A + cE)^T P + P (A + cE)) over c = +-f (see below)."""
    A = np.array([[-0.5 * k1, 0.5], [-k2, 0.0]])
    E = np.array([[0.0, 0.0], [1.0, 0.0]])
    return float(
        min(np.linalg.eigvalsh(-((A + c * E).T @ P + P @ (A + c * E)))[0] for c in (f, -f))
    )


@cache
def _optimal_p(k1: float, k2: float, f: float) -> tuple | None:
    """P = [[a, b], [b, 1]] > 0 minimising lambda_max(P) / q_P (None: none found)."""
    from scipy.optimize import minimize

    def ratio(z):
        a, b = math.exp(z[0]), z[1]
        if b * b >= a:
            return 1e300  # not positive definite (a finite penalty keeps Nelder-Mead exact)
        P = np.array([[a, b], [b, 1.0]])
        q = _sta_q(P, k1, k2, f)
        return float(np.linalg.eigvalsh(P)[-1]) / q if q > 0 else 1e300

    p_mo = _sta_matrices(k1, k2, f)[0]
    starts = [[math.log(p_mo[0, 0] / p_mo[1, 1]), p_mo[0, 1] / p_mo[1, 1]]]
    starts += [[la, b] for la in np.linspace(-2.0, 12.0, 8) for b in (-30.0, -3.0, 0.0, 3.0)]
    best = (math.inf, None)
    for z0 in starts:
        r = minimize(ratio, z0, method="Nelder-Mead", options={"xatol": 1e-9, "fatol": 1e-12})
        if r.fun < best[0]:
            best = (float(r.fun), r.x)
    if not best[0] < 1e300:
        return None
    a, b = math.exp(best[1][0]), float(best[1][1])
    return ((a, b), (b, 1.0))


def super_twisting_optimized_bound(
    e10: float, e20: float, *, k1: float, k2: float, f_plus: float, warn: bool = True
) -> BoundRecord:
    r"""Return the super-twisting bound of the quadratic Lyapunov argument with P optimised.

    The argument of :func:`super_twisting_bound` uses nothing of Moreno and Osorio's
    particular :math:`P` but :math:`P > 0` and :math:`Q_P(c) = -((A + cE)^TP + P(A + cE))
    > 0` at :math:`c = \pm f^+` (:math:`Q_P` is affine in :math:`c`, so the endpoints
    cover every admissible perturbation). For any such :math:`P`,
    :math:`\dot V \le -q_P\|\zeta\| \le -q_P(V/\lambda_{\max}(P))^{1/2}` and
    :math:`T \le 2(\lambda_{\max}(P)V_0)^{1/2}/q_P`. rovctl minimises the
    direction-free factor :math:`\lambda_{\max}(P)/q_P` over
    :math:`P = \begin{pmatrix}a & b \\ b & 1\end{pmatrix}` (the bound is invariant under
    scaling :math:`P`; Nelder-Mead from Moreno-Osorio's :math:`P` and a grid of starts,
    cached per gain set) and evaluates the bound with that :math:`P`. The minimiser only
    chooses :math:`P`; the record holds whenever the found :math:`P` passes the checks,
    which are repeated on it.

    Parameters
    ----------
    e10 : float
        Initial output error :math:`e_1(0)`.
    e20 : float
        Initial velocity error :math:`e_2(0)`.
    k1 : float
        Gain of the :math:`|e_1|^{1/2}` term; > 0.
    k2 : float
        Gain of the switching term; > 0.
    f_plus : float
        Bound :math:`f^+ \ge 0` on the perturbation.
    warn : bool, default True
        Emit a :class:`~rovctl.TheoremConditionWarning` when no admissible P is found.

    Returns
    -------
    BoundRecord
        ``value`` in s; ``inputs`` with ``P``, ``q``, ``lambda_max_P``, ``V0``.

    Raises
    ------
    ValueError
        For non-finite inputs or a negative ``f_plus``.

    Examples
    --------
    >>> from rovctl.analysis.bounds.observers import super_twisting_optimized_bound
    >>> b = super_twisting_optimized_bound(1.0, 0.0, k1=2.0, k2=2.0, f_plus=0.5)
    >>> b.applicable, round(b.value, 1)  # Moreno-Osorio's P gives 119.3 s
    (True, 9.0)
    """
    e10, e20 = V.finite("e10", e10), V.finite("e20", e20)
    k1, k2 = V.finite("k1", k1), V.finite("k2", k2)
    f = V.nonnegative("f_plus", f_plus)
    c = Checks()
    c.compare("k1", k1, ">", 0.0, f"k1 > 0 (k1 = {k1:g})")
    c.compare("k2", k2, ">", 0.0, f"k2 > 0 (k2 = {k2:g})")
    inputs: dict = {"e10": e10, "e20": e20, "k1": k1, "k2": k2, "f_plus": f}
    val = None
    P = _optimal_p(k1, k2, f) if k1 > 0.0 and k2 > 0.0 else None
    c.check(P is not None, "some P > 0 has Q_P(+f_plus) > 0 and Q_P(-f_plus) > 0")
    if P is not None:
        Pm = np.array(P)
        lp = np.linalg.eigvalsh(Pm)
        q = _sta_q(Pm, k1, k2, f)
        c.compare("q", q, ">", 0.0, f"Q_P(+-f_plus) > 0 (min eigenvalue q = {q:.6g})")
        c.compare("lambda_min_P", float(lp[0]), ">", 0.0, "P > 0")
        zeta = np.array([math.sqrt(abs(e10)) * math.copysign(1.0, e10) * (e10 != 0), e20])
        v0 = float(zeta @ Pm @ zeta)
        inputs |= {"P": [list(r) for r in P], "q": q, "lambda_max_P": float(lp[-1]), "V0": v0}
        if q > 0 and lp[0] > 0:
            val = 2.0 * math.sqrt(lp[-1] * v0) / q
    c.assume("|rho(t)| <= f_plus for all t")
    return BoundRecord.build(
        "super-twisting (quadratic Lyapunov function, P optimised)",
        "T <= 2 (lambda_max(P) V(zeta0))^(1/2) / q_P, any P > 0 with Q_P(+-f_plus) > 0",
        "2 sqrt(lambda_max(P) zeta0' P zeta0) / q_P",
        c,
        val,
        inputs,
        warn=warn,
    )


def with_assumptions(bounds: dict, v_sup: float, d_sup: float, kappa: float, gamma: float) -> dict:
    r"""Return the observer theorem's records with Assumptions 2-3 checked on a run.

    Parameters
    ----------
    bounds : dict of str to BoundRecord
        Records of :func:`observer_theorem_bounds` (and its substitute).
    v_sup : float
        Measured :math:`\max_t\|v\|` on the run, rad/s.
    d_sup : float
        Measured :math:`\max_t|d|` on the run, rad/s^2.
    kappa, gamma : float
        The observer's :math:`\kappa` (Assumption 2, :math:`\|v\| \le \kappa`) and
        :math:`\gamma` (Assumption 3, :math:`|d| \le \gamma`).

    Returns
    -------
    dict of str to BoundRecord
        The same keys; a record whose assumption fails on the run carries that failed
        condition and is no longer applicable.
    """
    checks = (
        ("Assumption 2", "max |v|", float(v_sup), "kappa", float(kappa)),
        ("Assumption 3", "max |d|", float(d_sup), "gamma", float(gamma)),
    )

    def checked(rec):
        for label, what, value, lim_name, limit in checks:
            if value > limit:
                rec = rec.with_failure(
                    f"{label}: {what} = {value:.4g} <= {lim_name} = {limit:g}",
                    name=what,
                    value=value,
                    relation="<=",
                    limit=limit,
                )
        sub = rec.extra.get("substitute")
        if sub is not None:  # a record carried inside another is checked too
            rec.extra["substitute"] = checked(sub)
        return rec

    return {k: checked(rec) for k, rec in bounds.items()}
