r"""State observers for the n-DOF chain of double integrators (equation 4.4).

Two observers estimate the velocities :math:`v` of :math:`\dot x = v,\ \dot v = f(x, v)
+ g(x) u + d` from the measured positions :math:`x` and the known input :math:`u`:

* :func:`thesis_observer`: the thesis's finite-time observer, eqs. 4.6-4.9, exactly as
  published except where 4.9 needs the unknown :math:`\|v\|` (see below);
* :func:`super_twisting_observer`: the second-order sliding-mode (super-twisting)
  observer for mechanical systems of Davila, Fridman and Levant (IEEE TAC 50(11), 2005).

The equations are written once, as the module-level functions below, for the backend
namespace ``m`` of :mod:`rovctl.core.backend`; the blocks evaluate these same functions.
Vectors are lists of per-DOF signals and norms are computed as ``(sum of squares) **
0.5``, so the same code runs for one simulation (floats) and a batch (arrays).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence

from ..core import validation as V
from ..core.backend import SCALAR, sigpow
from ..core.records import AliasDict
from .block import Block, signal_names
from .plants import ModelF, ModelG, check_chain_model

__all__ = [
    "super_twisting_conditions",
    "super_twisting_observer",
    "thesis_observer",
]

Scalar = float | Callable[..., float]


# --- the equations, one definition each --------------------------------------------------


def euclidean_norm(values: Sequence) -> object:
    """Return the Euclidean norm ``(sum v_i^2) ** 0.5`` of a list of signals."""
    total = 0.0
    for v in values:
        total = total + v * v
    return total**0.5


def thesis_gain_h(vhat_norm, gamma, kappa, theta1, theta2, eta2, eta3, eta4, alpha, beta, n):
    r"""Return the switching gain :math:`h(x, \hat v)` of equation 4.9, with :math:`\|\hat v\|`.

    .. math::

        h = \theta_1 + \gamma(t) + \eta_4\kappa + (\|\hat v\| + \kappa)\theta_2
            + \eta_2 (\|\hat v\| + \kappa)^\alpha
            + \frac{\eta_3}{n^\beta} (\|\hat v\| + \kappa)^\beta

    Eq. 4.9 prints :math:`\|v\|`, which the observer cannot know (Assumption 1); the proof
    (its :math:`h_2` below 4.25, used in 4.26) has :math:`\|\hat v\|`, which is used here.
    ``gamma``, ``theta1``, ``theta2`` are the values at the current time and state.
    """
    w = vhat_norm + kappa
    return theta1 + gamma + eta4 * kappa + w * theta2 + eta2 * w**alpha + eta3 / n**beta * w**beta


def thesis_xhat_rate(vhat_i, e_i, h, eta1, eta2, eta3, alpha, beta, m):
    r"""Return :math:`\dot{\hat x}_i` of equation 4.6 (first line), with ``e_i = xhat_i - x_i``.

    .. math::

        \dot{\hat x}_i = \hat v_i - h\,\mathrm{sgn}(e_i) - \eta_1 \mathrm{sig}(e_i)
                         - \eta_2 \mathrm{sig}^\alpha(e_i) - \eta_3 \mathrm{sig}^\beta(e_i)

    (sig, sig^alpha, sgn elementwise: eqs. 4.7, 4.8).
    """
    return (
        vhat_i
        - h * m.sign(e_i)
        - eta1 * sigpow(e_i, 1.0, m)
        - eta2 * sigpow(e_i, alpha, m)
        - eta3 * sigpow(e_i, beta, m)
    )


def thesis_vhat_rate(vhat_i, e_i, f_i, g_i, u_i, eta4, eta5):
    r"""Return :math:`\dot{\hat v}_i` of equation 4.6 (second line), with ``e_i = xhat_i - x_i``.

    .. math::

        \dot{\hat v}_i = -\eta_4 \hat v_i - \eta_5 |e_i| + f_i(x, \hat v) + g_i(x) u_i

    The published form has the absolute value :math:`|\hat x - x|` (4.7), not sig.
    """
    return -eta4 * vhat_i - eta5 * abs(e_i) + f_i + g_i * u_i


def super_twisting_xhat_rate(vhat_i, e_i, k1, m):
    r"""Return :math:`\dot{\hat x}_i` of the super-twisting observer, ``e_i = xhat_i - x_i``.

    .. math:: \dot{\hat x}_i = \hat v_i - k_1 |e_i|^{1/2}\,\mathrm{sgn}(e_i)

    (Davila, Fridman & Levant 2005, observer (3), with their :math:`\lambda` as ``k1``
    and their error :math:`x - \hat x` written as :math:`-e_i`: every rovctl observer
    reports the estimation error as estimate minus truth.)
    """
    return vhat_i - k1 * sigpow(e_i, 0.5, m)


def super_twisting_vhat_rate(f_i, g_i, u_i, e_i, k2, m):
    r"""Return :math:`\dot{\hat v}_i` of the super-twisting observer, ``e_i = xhat_i - x_i``.

    .. math:: \dot{\hat v}_i = f_i(x, \hat v) + g_i(x) u_i - k_2\,\mathrm{sgn}(e_i)

    (Davila, Fridman & Levant 2005, observer (3); their :math:`\alpha` is ``k2``.)
    """
    return f_i + g_i * u_i - k2 * m.sign(e_i)


def super_twisting_conditions(
    k1: float | None = None,
    k2: float | None = None,
    f_plus: float | None = None,
    *,
    alpha1: float | None = None,
    alpha2: float | None = None,
) -> dict:
    r"""Check the super-twisting observer's gains against the perturbation bound.

    Davila, Fridman & Levant (2005, Theorem 1) prove finite-time convergence of
    :func:`super_twisting_observer` when the perturbation
    :math:`F_i = f_i(x, v) - f_i(x, \hat v) + d_i` satisfies :math:`|F_i| < f^+` and

    .. math::

        k_2 > f^+, \qquad
        k_1 > \sqrt{\frac{2}{k_2 - f^+}}\;\frac{(k_2 + f^+)(1 + p)}{1 - p}

    for some :math:`0 < p < 1` (their :math:`\lambda = k_1`, :math:`\alpha = k_2`).
    Since :math:`(1+p)/(1-p) \downarrow 1` as :math:`p \downarrow 0`, such a ``p`` exists
    exactly when :math:`k_1 > k_{1,\min} = \sqrt{2/(k_2 - f^+)}\,(k_2 + f^+)`; the
    admissible ``p`` are then :math:`0 < p < p_{\max} = (r - 1)/(r + 1)`,
    :math:`r = k_1 / k_{1,\min}`. The condition is sufficient, not necessary: the gains
    Levant (1998) recommends for his differentiator, whose error equation is the same,
    :math:`k_1 = 1.5\sqrt{f^+}`, :math:`k_2 = 1.1 f^+` (also those of the example in
    Davila et al.), do not satisfy it.

    Parameters
    ----------
    k1 : float
        Gain of the square-root injection (the paper's :math:`\lambda`), > 0.
    k2 : float
        Gain of the sign injection (the paper's :math:`\alpha`), > 0.
    f_plus : float
        Bound :math:`f^+` on each :math:`|F_i|`, >= 0, in the unit of the acceleration.
    alpha1, alpha2 : float, optional
        Deprecated aliases of `k1`, `k2`.

    Returns
    -------
    dict
        ``{'k2_above_f_plus': bool, 'k1_min': float or None, 'k1_condition': bool,
        'p_max': float or None, 'holds': bool}``; ``k1_min`` and ``p_max`` are ``None``
        when ``k2 <= f_plus``. (The former keys ``alpha2_above_f_plus``, ``alpha1_min``,
        ``alpha1_condition`` still answer, with a deprecation warning.)

    Examples
    --------
    >>> from rovctl.blocks import super_twisting_conditions
    >>> c = super_twisting_conditions(60.0, 20.0, 10.0)  # k1_min = sqrt(2/10) * 30
    >>> round(c["k1_min"], 4), c["holds"]
    (13.4164, True)
    """
    k1 = V.renamed("super_twisting_conditions", "k1", k1, "alpha1", alpha1)
    k2 = V.renamed("super_twisting_conditions", "k2", k2, "alpha2", alpha2)
    if k1 is None or k2 is None or f_plus is None:
        raise TypeError("super_twisting_conditions needs k1, k2 and f_plus")
    a1 = V.positive("k1", k1)
    a2 = V.positive("k2", k2)
    fp = V.positive("f_plus", f_plus, strict=False)
    out = {"k2_above_f_plus": a2 > fp, "k1_min": None, "k1_condition": False}
    out |= {"p_max": None, "holds": False}
    if a2 > fp:
        a1min = math.sqrt(2.0 / (a2 - fp)) * (a2 + fp)
        ok = a1 > a1min
        r = a1 / a1min
        out |= {"k1_min": a1min, "k1_condition": ok, "holds": ok}
        out["p_max"] = (r - 1.0) / (r + 1.0) if ok else None
    return AliasDict(out, _CONDITION_ALIASES)


_CONDITION_ALIASES = {
    "alpha2_above_f_plus": "k2_above_f_plus",
    "alpha1_min": "k1_min",
    "alpha1_condition": "k1_condition",
}


# --- helpers --------------------------------------------------------------------------------


def _value(c, *args):
    # A parameter that is a constant or a callable of (t) or (x, vhat, m).
    return c(*args) if callable(c) else c


def _indexed(pattern: str, n: int) -> list[str]:
    return [pattern.format(i=i) for i in range(n)]


def _initial(name: str, value, n: int) -> list[float]:
    if value is None:
        return [0.0] * n
    if isinstance(value, int | float):
        vals = [value]
    else:
        vals = list(value)
    if len(vals) != n:
        raise ValueError(
            f"{name} must have n = {n} entries (one per degree of freedom), got {len(vals)}"
        )
    return [V.finite(f"{name}[{i}]", v) for i, v in enumerate(vals)]


def _scalar_or_callable(name: str, value, *, strict: bool, probe) -> None:
    # Constants are checked directly; a callable is checked at one probe point.
    if callable(value):
        try:
            v = float(probe(value))
        except Exception as exc:  # any failure of a user callable is a bad argument
            raise ValueError(f"{name}: calling it failed: {exc}") from None
        rng = "> 0" if strict else ">= 0"
        if not math.isfinite(v) or (v <= 0.0 if strict else v < 0.0):
            raise ValueError(f"{name} must return values {rng}, got {v!r}")
    else:
        V.positive(name, value, strict=strict)


def _defaultsignal_names(n: int, one: list[str], many: list[str]) -> list[str]:
    if n == 1:
        return one
    return [name for pattern in many for name in _indexed(pattern, n)]


# --- the thesis observer (eqs. 4.6-4.9) -----------------------------------------------------

_THESIS_KEYS = (
    "obs_eta0",
    "obs_eta2",
    "obs_eta3",
    "obs_eta5",
    "obs_alpha",
    "obs_beta",
    "obs_kappa",
    "obs_gamma",
    "obs_theta1",
    "obs_theta2",
    "obs_n",
)


def _observer_signals(n, inputs, outputs, states, xhat0, vhat0):
    """Signal names (defaults or overrides) and initial estimates shared by the observers."""
    inputs = signal_names(
        "inputs", inputs, _defaultsignal_names(n, ["theta", "u"], ["x[{i}]", "u[{i}]"])
    )
    default_out = _defaultsignal_names(n, ["theta_hat", "q_hat"], ["xhat[{i}]", "vhat[{i}]"])
    outputs = signal_names("outputs", outputs, default_out)
    states = signal_names("states", states, outputs)
    return inputs, outputs, states, _initial("xhat0", xhat0, n) + _initial("vhat0", vhat0, n)


def _validate_thesis(p: Mapping, n_dof: int, probe_state) -> None:
    for key in ("obs_eta0", "obs_eta2", "obs_eta3", "obs_eta5"):
        V.positive(key, p[key])
    V.open_interval("obs_alpha", p["obs_alpha"], 0.0, 1.0)
    beta = V.finite("obs_beta", p["obs_beta"])
    if beta < 1.0:
        raise ValueError(f"obs_beta must be >= 1 (eq. 4.6: 1 <= beta), got {p['obs_beta']!r}")
    V.positive("obs_kappa", p["obs_kappa"])
    _scalar_or_callable("obs_gamma", p["obs_gamma"], strict=True, probe=lambda c: c(0.0))
    x, vh, m = probe_state
    for key in ("obs_theta1", "obs_theta2"):
        _scalar_or_callable(key, p[key], strict=False, probe=lambda c: c(x, vh, m))
    nn = V.finite("obs_n", p["obs_n"])
    if nn < 1.0:
        raise ValueError(f"obs_n (the n of eqs. 4.9, 4.10) must be >= 1, got {p['obs_n']!r}")
    V.theorem(
        nn == n_dof,
        f"thesis_observer: obs_n = {nn:g} but the observer has {n_dof} degree(s) of freedom; "
        "eqs. 4.9 and 4.10 use n = the number of DOF (eq. 5.7 prints n = 2 for the 1-DOF "
        "ROV, an erratum).",
        stacklevel=5,
    )


def thesis_observer(
    f: ModelF,
    g: ModelG,
    n: int,
    *,
    eta0: float = 0.1,
    eta2: float = 1.0,
    eta3: float = 1.0,
    eta5: float = 1.0,
    alpha: float = 0.9,
    beta: float = 1.3,
    kappa: float = 11.0,
    gamma: Scalar = 0.15,
    theta1: Scalar = 0.0,
    theta2: Scalar = 0.6,
    eta1: float | None = None,
    eta4: float | None = None,
    n_formula: float | None = None,
    xhat0: Sequence[float] | float | None = None,
    vhat0: Sequence[float] | float | None = None,
    name: str = "observer",
    inputs: Sequence[str] | None = None,
    outputs: Sequence[str] | None = None,
    states: Sequence[str] | None = None,
) -> Block:
    r"""Create the thesis's finite-time observer (equations 4.6-4.9) for an n-DOF chain.

    For the chain :math:`\dot x = v,\ \dot v = f(x, v) + g(x) u + d` (4.4), with
    :math:`\tilde e_x = \hat x - x`:

    .. math::

        \dot{\hat x} &= \hat v - h(x, \hat v)\,\mathrm{sgn}(\tilde e_x)
            - \eta_1 \mathrm{sig}(\tilde e_x) - \eta_2 \mathrm{sig}^\alpha(\tilde e_x)
            - \eta_3 \mathrm{sig}^\beta(\tilde e_x) \\
        \dot{\hat v} &= -\eta_4 \hat v - \eta_5 |\tilde e_x| + f(x, \hat v) + g(x)\,u \\
        h &= \theta_1 + \gamma(t) + \eta_4\kappa + (\|\hat v\| + \kappa)\theta_2
             + \eta_2(\|\hat v\| + \kappa)^\alpha
             + \tfrac{\eta_3}{n^\beta}(\|\hat v\| + \kappa)^\beta

    with sgn, sig, sig^a and :math:`|\cdot|` elementwise (4.7, 4.8), :math:`\eta_1 =
    \eta_5 + \eta_0` and :math:`\eta_4 = 1 + \eta_0` (enforced: they are computed from
    ``eta0`` and ``eta5``, never free parameters).

    Published form and what is used instead: eq. 4.9 writes :math:`\|v\|` in :math:`h`,
    which the observer cannot know (Assumption 1: only :math:`x` is measured); the proof
    uses :math:`\|\hat v\|` (its :math:`h_2`, 4.25-4.26), and so does this block. Besides
    ``f``, ``g`` and ``u``, the observer needs the bounds of Assumptions 2-4 as numbers:
    :math:`\kappa \ge \|v\|` for all t (Assumption 2, a bound on the unknown velocity),
    :math:`\gamma(t) \ge \|d\|` (Assumption 3) and the Lipschitz functions
    :math:`\theta_1, \theta_2` of 4.5 (Assumption 4). Nothing checks them during a run;
    :func:`rovctl.studies.reproduce_observer` measures them on the thesis case.

    Parameters
    ----------
    f : callable ``f(x, v, m) -> list of n signals``
        The chain's drift, evaluated at the measured ``x`` and the estimate ``vhat``
        (:func:`rovctl.blocks.rov_pitch_model` gives the ROV's
        :math:`a_1 v + a_2 \sin x`). ``m`` is the backend namespace of
        :mod:`rovctl.core.backend`: use ``m.sin``, ``m.cos``, ``m.sign``, operators, ``abs``,
        ``**``.
    g : callable ``g(x, m) -> list of n signals``
        The input gains (ROV: ``[b]``); :math:`g(x)u` is elementwise.
    n : int
        Number of degrees of freedom, >= 1.
    eta0, eta2, eta3, eta5 : float
        Gains, > 0. Defaults: eq. 5.7's 0.1, 1, 1, 1. Block parameters ``obs_eta0``,
        ``obs_eta2``, ``obs_eta3``, ``obs_eta5``.
    alpha : float, default 0.9
        Exponent :math:`\alpha`, in (0, 1) (parameter ``obs_alpha``).
    beta : float, default 1.3
        Exponent :math:`\beta`, >= 1 (parameter ``obs_beta``).
    kappa : float, default 11
        Velocity bound :math:`\kappa` of Assumption 2, > 0 (``obs_kappa``), in the
        velocity's unit. Section 5.3 uses 11.
    gamma : float or callable ``gamma(t)``, default 0.15
        Disturbance bound :math:`\gamma(t)` of Assumption 3, > 0 (``obs_gamma``). A
        callable is checked at t = 0 only.
    theta1, theta2 : float or callable ``theta(x, vhat, m)``, defaults 0 and 0.6
        Lipschitz functions of Assumption 4 (4.5), >= 0 (``obs_theta1``,
        ``obs_theta2``). For the ROV, :math:`\|f(x, \hat v) - f(x, v)\| = a_1 \|\hat v -
        v\|`, so :math:`\theta_1 = 0`, :math:`\theta_2 = a_1 = 0.6` (section 5.3).
    eta1, eta4 : float, optional
        Accepted only to be checked: ``ValueError`` unless they equal ``eta5 + eta0`` and
        ``1 + eta0`` (to rounding).
    n_formula : float, optional
        The n of eqs. 4.9 and 4.10 (parameter ``obs_n``), >= 1; default ``n``. Eq. 5.7
        prints n = 2 for the 1-DOF ROV; passing 2 reproduces that (and warns).
    xhat0, vhat0 : sequence of n floats (or a float for n = 1), optional
        Initial estimates :math:`\hat x(0)`, :math:`\hat v(0)`; zeros if omitted.
    name : str, default 'observer'
        System name.
    inputs : list of 2n str, optional
        Measured positions, then control inputs. Default ``['theta', 'u']`` for n = 1
        (the signals of the ROV loop) and ``['x[0]', ..., 'u[0]', ...]`` otherwise.
    outputs : list of 2n str, optional
        Position then velocity estimates. Default ``['theta_hat', 'q_hat']`` for n = 1
        and ``['xhat[0]', ..., 'vhat[0]', ...]`` otherwise.
    states : list of 2n str, optional
        Default: the output names.

    Returns
    -------
    Block
        A :class:`control.NonlinearIOSystem` with the parameters ``obs_*`` listed above
        (overridable through ``input_output_response(..., params=...)``; ``obs_eta1`` and
        ``obs_eta4`` do not exist, they follow ``obs_eta0``, ``obs_eta5``).

    Raises
    ------
    ValueError
        For ``f``/``g``/initial estimates/name lists of a dimension other than n,
        non-positive ``kappa`` or ``gamma``, ``alpha`` outside (0, 1), ``beta < 1``,
        non-positive etas, negative thetas, or ``eta1``/``eta4`` breaking the relations.

    Examples
    --------
    >>> import rovctl
    >>> obs = rovctl.thesis_observer(*rovctl.blocks.rov_pitch_model(), 1)
    >>> obs.input_labels, obs.output_labels
    (['theta', 'u'], ['theta_hat', 'q_hat'])
    >>> # at xhat = x (no error): xhat' = vhat, vhat' = -1.1 vhat + 0.6 vhat + 3 sin 0 + 2 u
    >>> [round(v, 12) + 0.0 for v in obs.dynamics(0.0, [0.0, 2.0], [0.0, 0.5]).tolist()]
    [2.0, 0.0]
    """
    n = check_chain_model(f, g, n)
    e0 = V.positive("eta0", eta0)
    e5 = V.positive("eta5", eta5)
    if eta1 is not None and not math.isclose(V.finite("eta1", eta1), e5 + e0, rel_tol=1e-12):
        raise ValueError(
            f"eta1 must equal eta5 + eta0 = {e5 + e0:g} (eqs. 4.6, 4.24), got {eta1!r}"
        )
    if eta4 is not None and not math.isclose(V.finite("eta4", eta4), 1.0 + e0, rel_tol=1e-12):
        raise ValueError(f"eta4 must equal 1 + eta0 = {1.0 + e0:g} (eqs. 4.6, 4.24), got {eta4!r}")
    params = {
        "obs_eta0": eta0,
        "obs_eta2": eta2,
        "obs_eta3": eta3,
        "obs_eta5": eta5,
        "obs_alpha": alpha,
        "obs_beta": beta,
        "obs_kappa": kappa,
        "obs_gamma": gamma,
        "obs_theta1": theta1,
        "obs_theta2": theta2,
        "obs_n": float(n) if n_formula is None else n_formula,
    }
    probe = ([0.1 * (i + 1) for i in range(n)], [-0.05 * (i + 1) for i in range(n)], SCALAR)

    def validate(p):
        _validate_thesis(p, n, probe)

    validate(params)
    inputs, outputs, states, init = _observer_signals(n, inputs, outputs, states, xhat0, vhat0)

    def dynamics(t, s, u, p, m):
        xh, vh = s[:n], s[n:]
        x, uu = u[:n], u[n:]
        e = [xh[i] - x[i] for i in range(n)]
        eta0_, eta5_ = p["obs_eta0"], p["obs_eta5"]
        eta1_ = eta5_ + eta0_
        eta4_ = 1.0 + eta0_
        h = thesis_gain_h(
            euclidean_norm(vh),
            _value(p["obs_gamma"], t),
            p["obs_kappa"],
            _value(p["obs_theta1"], x, vh, m),
            _value(p["obs_theta2"], x, vh, m),
            p["obs_eta2"],
            p["obs_eta3"],
            eta4_,
            p["obs_alpha"],
            p["obs_beta"],
            p["obs_n"],
        )
        fv = f(x, vh, m)
        gv = g(x, m)
        a, b, e2, e3 = p["obs_alpha"], p["obs_beta"], p["obs_eta2"], p["obs_eta3"]
        dx = [thesis_xhat_rate(vh[i], e[i], h, eta1_, e2, e3, a, b, m) for i in range(n)]
        dv = [thesis_vhat_rate(vh[i], e[i], fv[i], gv[i], uu[i], eta4_, eta5_) for i in range(n)]
        return dx + dv

    return Block(
        dynamics,
        None,
        params=params,
        inputs=inputs,
        outputs=outputs,
        states=states,
        name=name,
        initial_state=init,
        validator=validate,
        design="thesis_observer",
    )


# --- the super-twisting observer (Davila, Fridman & Levant 2005) ----------------------------


_ST_NAMES = {"st_f_plus": "st_f_plus", "st_k1": "st_k1", "st_k2": "st_k2"}


def _validate_st(p: Mapping, names: Mapping = _ST_NAMES) -> None:
    # `names`: how the user called each parameter (the factory's keywords, or the keys)
    fp = V.positive(names["st_f_plus"], p["st_f_plus"], strict=False)
    k1 = V.positive(names["st_k1"], p["st_k1"])
    k2 = V.positive(names["st_k2"], p["st_k2"])
    if not k2 > fp:
        raise ValueError(
            f"{names['st_k2']} must exceed the perturbation bound {names['st_f_plus']} = "
            f"{fp:g} (Davila, Fridman & Levant 2005, Theorem 1: k2 > f+), got {p['st_k2']!r}"
        )
    c = super_twisting_conditions(k1, k2, fp)
    V.theorem(
        c["holds"],
        f"super_twisting_observer: k1 = {k1:g} <= sqrt(2/(k2 - f+)) (k2 + f+) = "
        f"{c['k1_min']:g}; the sufficient condition of Davila, Fridman & Levant (2005, "
        "Theorem 1) does not hold. The run proceeds; its convergence is measured, not "
        "guaranteed by that theorem.",
        stacklevel=5,
    )


def super_twisting_observer(
    f: ModelF,
    g: ModelG,
    n: int,
    *,
    f_plus: float,
    k1: float | None = None,
    k2: float | None = None,
    xhat0: Sequence[float] | float | None = None,
    vhat0: Sequence[float] | float | None = None,
    name: str = "observer",
    inputs: Sequence[str] | None = None,
    outputs: Sequence[str] | None = None,
    states: Sequence[str] | None = None,
    alpha1: float | None = None,
    alpha2: float | None = None,
) -> Block:
    r"""Create the super-twisting observer for mechanical systems (Davila, Fridman, Levant).

    For each degree of freedom of the chain (4.4), with the estimation error
    :math:`e_i = \hat x_i - x_i` (estimate minus truth, as for every rovctl observer):

    .. math::

        \dot{\hat x}_i &= \hat v_i - k_1 |e_i|^{1/2}\,\mathrm{sgn}(e_i) \\
        \dot{\hat v}_i &= f_i(x, \hat v) + g_i(x)\,u_i - k_2\,\mathrm{sgn}(e_i)

    (J. Davila, L. Fridman, A. Levant, "Second-order sliding-mode observer for
    mechanical systems", IEEE Trans. Automatic Control 50(11):1785-1789, 2005; their
    :math:`\lambda`, :math:`\alpha` are ``k1``, ``k2`` and their error is :math:`-e_i`;
    the vector form applies their scalar observer to each DOF). The velocity error obeys
    :math:`\dot{\tilde e}_{v,i} = -F_i - k_2 \mathrm{sgn}(e_i)` with the perturbation
    :math:`F_i = f_i(x, v) - f_i(x, \hat v) + d_i`. If :math:`|F_i| < f^+` along the run
    (the paper assumes bounded states and :math:`|\hat v| \le 2\sup|v|`), then
    :math:`k_2 > f^+` and :math:`k_1 > \sqrt{2/(k_2 - f^+)}\,(k_2 + f^+)(1+p)/(1-p)` for
    some :math:`0 < p < 1` give :math:`\hat x = x`, :math:`\hat v = v` after a finite
    time (their Theorem 1; see :func:`super_twisting_conditions`).

    ``k2 > f_plus`` is required (``ValueError`` otherwise: below it a perturbation within
    the bound can hold the error away from zero). The condition on ``k1`` is only
    sufficient, and the default gains, Levant's (1998) :math:`k_1 = 1.5\sqrt{f^+}`,
    :math:`k_2 = 1.1 f^+` used in the paper's own example, violate it: a
    :class:`rovctl.TheoremConditionWarning` says so.

    Parameters
    ----------
    f : callable ``f(x, v, m) -> list of n signals``
        The chain's drift, evaluated at the measured ``x`` and ``vhat``.
    g : callable ``g(x, m) -> list of n signals``
        Input gains; :math:`g(x)u` is elementwise.
    n : int
        Number of degrees of freedom, >= 1.
    f_plus : float
        The user's bound :math:`f^+` on every :math:`|F_i|`, >= 0, in the unit of the
        acceleration (parameter ``st_f_plus``).
    k1 : float, optional
        Square-root injection gain, > 0 (parameter ``st_k1``); default
        :math:`1.5\sqrt{f^+}`.
    k2 : float, optional
        Sign injection gain, > ``f_plus`` (parameter ``st_k2``); default
        :math:`1.1 f^+`.
    xhat0, vhat0 : sequence of n floats (or a float for n = 1), optional
        Initial estimates; zeros if omitted.
    name : str, default 'observer'
        System name.
    inputs, outputs, states : list of 2n str, optional
        As in :func:`thesis_observer`: defaults ``['theta', 'u']``, ``['theta_hat',
        'q_hat']`` for n = 1 and ``x[i]``/``u[i]``, ``xhat[i]``/``vhat[i]`` otherwise.
    alpha1, alpha2 : float, optional
        Deprecated aliases of `k1`, `k2` (and ``st_alpha1``, ``st_alpha2`` of the
        parameters ``st_k1``, ``st_k2`` in ``params`` dicts).

    Returns
    -------
    Block
        A :class:`control.NonlinearIOSystem` with parameters ``st_k1``, ``st_k2``,
        ``st_f_plus``.

    Raises
    ------
    TypeError
        For gains that are not numbers.
    ValueError
        For dimension mismatches, ``f_plus < 0``, non-positive gains or
        ``k2 <= f_plus``.

    Warns
    -----
    TheoremConditionWarning
        When `k1` does not satisfy the sufficient condition of Davila et al.

    Examples
    --------
    >>> import warnings, rovctl
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("ignore", rovctl.TheoremConditionWarning)
    ...     obs = rovctl.super_twisting_observer(*rovctl.blocks.rov_pitch_model(), 1, f_plus=4.0)
    >>> obs.params["st_k1"], round(obs.params["st_k2"], 12)
    (3.0, 4.4)
    >>> # xhat - x = -1: xhat' = 0 + 3 * 1, vhat' = 0.6 * 0 + 3 sin 1 + 2 * 0 + 4.4
    >>> [round(v, 6) for v in obs.dynamics(0.0, [0.0, 0.0], [1.0, 0.0]).tolist()]
    [3.0, 6.924413]
    """
    names = {
        "st_f_plus": "f_plus",
        "st_k1": V.given_name("k1", k1, "alpha1", alpha1),
        "st_k2": V.given_name("k2", k2, "alpha2", alpha2),
    }
    k1 = V.renamed("super_twisting_observer", "k1", k1, "alpha1", alpha1)
    k2 = V.renamed("super_twisting_observer", "k2", k2, "alpha2", alpha2)
    n = check_chain_model(f, g, n)
    fp = V.positive("f_plus", f_plus, strict=False)
    params = {
        "st_k1": 1.5 * math.sqrt(fp) if k1 is None else V.finite(names["st_k1"], k1),
        "st_k2": 1.1 * fp if k2 is None else V.finite(names["st_k2"], k2),
        "st_f_plus": fp,
    }
    if params["st_k1"] == 0.0:
        raise ValueError("k1 must be > 0 (with f_plus = 0 give k1 and k2)")
    _validate_st(params, names)
    inputs, outputs, states, init = _observer_signals(n, inputs, outputs, states, xhat0, vhat0)

    def dynamics(t, s, u, p, m):
        xh, vh = s[:n], s[n:]
        x, uu = u[:n], u[n:]
        e = [xh[i] - x[i] for i in range(n)]
        fv = f(x, vh, m)
        gv = g(x, m)
        a1, a2 = p["st_k1"], p["st_k2"]
        dx = [super_twisting_xhat_rate(vh[i], e[i], a1, m) for i in range(n)]
        dv = [super_twisting_vhat_rate(fv[i], gv[i], uu[i], e[i], a2, m) for i in range(n)]
        return dx + dv

    return Block(
        dynamics,
        None,
        params=params,
        inputs=inputs,
        outputs=outputs,
        states=states,
        name=name,
        initial_state=init,
        validator=_validate_st,
        param_aliases={"st_alpha1": "st_k1", "st_alpha2": "st_k2"},
        design="super_twisting_observer",
    )
