r"""Bounds against measured settling: one run (:func:`bounds_report`) and audits (:func:`audit`).

An audit draws N initial conditions (and, optionally, parameter and disturbance
amplitudes) uniformly from documented ranges, simulates them all with the batch engine
(:func:`rovctl.simulate_batch`), evaluates every bound of :mod:`rovctl.bounds` that
belongs to the design for each run's own initial state, measures each run's settling
times and convergence type (:mod:`rovctl.convergence`), and reports per run bound vs
measured and overall: the share of runs where each bound holds, the worst
measured/bound ratio and the convergence-type counts.

Designs (:data:`AUDIT_DESIGNS`):

- ``ntsmc1``, ``ntsmc2``, ``antsmc1``, ``antsmc2``: the thesis's loops
  (:func:`rovctl.thesis.thesis_loop`); bounds ``T_s``, ``T_r``, ``T`` of
  :func:`rovctl.bounds.controller_bounds`; measured: reaching time of ``s``, settling of
  the errors (``T = max`` of the settling times of ``e1`` and ``e2``) and
  ``T - t_s`` for ``T_r``. Default ranges :data:`CONTROLLER_RANGES`.
- ``thesis_observer``, ``thesis_observer_n1``, ``super_twisting``,
  ``super_twisting_theorem_gains``: the observers of the section 5.3 case
  (:func:`rovctl.observer_cases.case_observer`); bounds of eq. 4.10
  (:func:`rovctl.bounds.observer_theorem_bounds`) or the super-twisting bound
  (:func:`rovctl.bounds.super_twisting_bound`); measured: settling of both estimation
  errors. For the thesis observer the audit also checks the consequence of 4.28 itself:
  by the comparison lemma 4.28 implies :math:`V(t) \le W(t)` for the solution :math:`W`
  of :math:`\dot W = -\eta_0 W - \eta_2 W^\alpha - cW^\beta`, :math:`W(0) = V(0)`.
  Default ranges :data:`OBSERVER_RANGES`.
- ``sig_half``: :math:`\dot x = -k\,\mathrm{sig}^{1/2}(x)`, whose Lemma 3.1 bound
  :math:`2\sqrt{|x_0|}/k` is its exact settling time (a design whose bound is known to
  hold); ``super_twisting_errors``: the super-twisting error system with
  :math:`\rho(t) = f^+\sin(\omega t + \phi)`, bound of
  :func:`rovctl.bounds.super_twisting_bound`.

A bound *holds* on a run when the measured settling time into the tolerance band is at
most the bound (a run that never settles within the horizon does not hold). Reaching the
band is implied by reaching zero, so a true finite-time bound must hold for any band;
whether the signal reaches zero at all is what the convergence type answers.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import cache

import numpy as np

from ._block import Block
from ._math import ARRAY, sigpow
from ._validation import TheoremConditionWarning
from .bounds import (
    _coef_4_28,
    controller_bounds,
    lemma_3_1_bound,
    observer_theorem_bounds,
    super_twisting_bound,
)
from .convergence import classify_convergence
from .metrics import settling_time

__all__ = [
    "AUDIT_DESIGNS",
    "CONTROLLER_RANGES",
    "CONTROLLER_TOL",
    "OBSERVER_RANGES",
    "AuditResult",
    "audit",
    "bounds_report",
    "format_bounds_report",
    "format_bounds_table",
    "sig_half_system",
    "super_twisting_error_system",
]

CONTROLLER_RANGES = {"theta": (-6.0, 6.0), "q": (-6.0, 6.0)}
"""Default draws for the controller audits: initial pitch angle (rad) and rate (rad/s).

The thesis's x(0) = (5, -2) lies inside. Optional extra keys: plant parameters ``a1``,
``a2``, ``b`` (the controller keeps its model: mismatch), disturbance amplitudes ``c1``,
``c2`` and controller parameters (``k``, ``eta1``, ...), or any ``block.parameter``.
"""

CONTROLLER_TOL = 1e-3
"""Default band for the controller audits and :func:`bounds_report`: 1e-3 for ``e1``
(rad), ``e2`` (rad/s) and ``s``. Above the residual the thesis case leaves at the 1 ms
step on ``e1`` for NTSMC1/ANTSMC1 (1e-5...1e-4), below the one of the derivative designs
(NTSMC2 ends at ~3e-3: its errors then do not settle into the band)."""

OBSERVER_RANGES = {
    "theta": (10.0, 30.0),
    "q": (-80.0, -40.0),
    "theta_hat": (-5.0, 5.0),
    "q_hat": (-5.0, 5.0),
}
"""Default draws for the observer audits: plant initial angle/rate and the observer's
initial estimates (the section 5.3 case is x(0) = (20, -60), estimates 0)."""

_SIG_HALF_RANGES = {"x": (-4.0, 4.0)}
_STA_RANGES = {"e1": (-2.0, 2.0), "e2": (-2.0, 2.0), "phase": (0.0, 2.0 * math.pi)}


# --- reference systems -------------------------------------------------------------------


def sig_half_system(k: float = 1.0, *, name: str = "sig_half") -> Block:
    r"""Create :math:`\dot x = -k\,\mathrm{sig}^{1/2}(x)`, a system with a known settling time.

    From :math:`x_0`, :math:`\sqrt{|x|} = \sqrt{|x_0|} - kt/2`: zero at
    :math:`T = 2\sqrt{|x_0|}/k`, which is also Lemma 3.1's bound for
    :math:`V = x^2/2` (:math:`\dot V = -k 2^{3/4} V^{3/4}`).

    Parameters
    ----------
    k : float, default 1
        Gain, > 0 (parameter ``k``).
    name : str, default 'sig_half'
        System name.

    Returns
    -------
    Block
        One state and output ``x``; no inputs.
    """
    from . import _validation as V

    V.positive("k", k)

    def dynamics(t, x, u, p, m):
        return [-p["k"] * sigpow(x[0], 0.5, m)]

    def output(t, x, u, p, m):
        return [x[0]]

    return Block(
        dynamics,
        output,
        params={"k": float(k)},
        inputs=[],
        outputs=["x"],
        states=["x"],
        name=name,
        validator=lambda p: V.positive("k", p["k"]),
        depends={"x": ()},
    )


def super_twisting_error_system(
    k1: float = 1.5,
    k2: float = 2.0,
    f_plus: float = 0.5,
    omega: float = 3.0,
    *,
    name: str = "sta",
) -> Block:
    r"""Create the super-twisting error system with a bounded perturbation.

    .. math::

        \dot e_1 = -k_1\,\mathrm{sig}^{1/2}(e_1) + e_2, \qquad
        \dot e_2 = -k_2\,\mathrm{sgn}(e_1) + f^+\sin(\omega t + \phi)

    (the error equations of the observer of Davila, Fridman & Levant 2005;
    :func:`rovctl.bounds.super_twisting_bound` bounds its settling time). The defaults
    satisfy :math:`k_2 > f^+(1 + 2f^+/k_1^2)`.

    Parameters
    ----------
    k1, k2 : float
        Gains, > 0 (parameters ``k1``, ``k2``).
    f_plus : float, default 0.5
        Perturbation amplitude, >= 0 (parameter ``f_plus``).
    omega : float, default 3
        Perturbation frequency, rad/s (parameter ``omega``); the phase is parameter
        ``phase`` (default 0).
    name : str, default 'sta'
        System name.

    Returns
    -------
    Block
        States and outputs ``e1``, ``e2``; no inputs.
    """
    from . import _validation as V

    def validate(p):
        V.positive("k1", p["k1"])
        V.positive("k2", p["k2"])
        V.positive("f_plus", p["f_plus"], strict=False)
        V.finite("omega", p["omega"])
        V.finite("phase", p["phase"])

    params = {"k1": k1, "k2": k2, "f_plus": f_plus, "omega": omega, "phase": 0.0}
    validate(params)

    def dynamics(t, x, u, p, m):
        rho = p["f_plus"] * m.sin(p["omega"] * t + p["phase"])
        return [-p["k1"] * sigpow(x[0], 0.5, m) + x[1], -p["k2"] * m.sign(x[0]) + rho]

    def output(t, x, u, p, m):
        return [x[0], x[1]]

    return Block(
        dynamics,
        output,
        params={k: float(v) for k, v in params.items()},
        inputs=[],
        outputs=["e1", "e2"],
        states=["e1", "e2"],
        name=name,
        validator=validate,
        depends={"e1": (), "e2": ()},
    )


# --- design specifications ---------------------------------------------------------------


@dataclass(frozen=True)
class _Spec:
    name: str
    kind: str  # controller | thesis_observer | st_observer | sig_half | sta
    build: Callable
    ranges: dict
    t_final: float
    dt: float
    tol: dict
    outputs: tuple
    bound_keys: tuple


def _controller_loop(design):
    def build():
        from .thesis import thesis_loop

        return thesis_loop(design)

    return build


def _observer_loop(kind):
    def build():
        from .observer_cases import case_observer, observer_case_loop

        return observer_case_loop(case_observer(kind))

    return build


_CTRL_OUT = ("e1", "e2", "s", "u_r", "d", "theta", "q", "qdot", "qdot_d")
_OBS_OUT = ("theta", "q", "theta_hat", "q_hat", "d")


def _specs() -> dict[str, _Spec]:
    out = {}
    for d in ("ntsmc1", "ntsmc2", "antsmc1", "antsmc2"):
        extra = ("h_hat",) if d.startswith("antsmc") else ()
        out[d] = _Spec(
            d,
            "controller",
            _controller_loop(d),
            dict(CONTROLLER_RANGES),
            20.0,
            1e-3,
            {"e1": CONTROLLER_TOL, "e2": CONTROLLER_TOL, "s": CONTROLLER_TOL},
            _CTRL_OUT + extra,
            ("T_s", "T_r", "T"),
        )
    from .observer_cases import OBSERVER_TOLERANCE

    for o in ("thesis_observer", "thesis_observer_n1"):
        out[o] = _Spec(
            o,
            "thesis_observer",
            _observer_loop(o),
            dict(OBSERVER_RANGES),
            30.0,
            1e-3,
            dict(OBSERVER_TOLERANCE),
            _OBS_OUT,
            ("lemma_4_3", "lemma_4_1", "lemma_4_2", "lemma_4_3_substitute"),
        )
    for o in ("super_twisting", "super_twisting_theorem_gains"):
        out[o] = _Spec(
            o,
            "st_observer",
            _observer_loop(o),
            dict(OBSERVER_RANGES),
            20.0,
            1e-3,
            dict(OBSERVER_TOLERANCE),
            _OBS_OUT,
            ("super_twisting",),
        )
    out["sig_half"] = _Spec(
        "sig_half",
        "sig_half",
        sig_half_system,
        dict(_SIG_HALF_RANGES),
        6.0,
        1e-3,
        {"x": 1e-3},
        ("x",),
        ("lemma_3_1",),
    )
    out["super_twisting_errors"] = _Spec(
        "super_twisting_errors",
        "sta",
        super_twisting_error_system,
        dict(_STA_RANGES),
        15.0,
        1e-4,
        {"e1": 1e-4, "e2": 1e-2},
        ("e1", "e2"),
        ("super_twisting",),
    )
    return out


AUDIT_DESIGNS = (
    "ntsmc1",
    "ntsmc2",
    "antsmc1",
    "antsmc2",
    "thesis_observer",
    "thesis_observer_n1",
    "super_twisting",
    "super_twisting_theorem_gains",
    "sig_half",
    "super_twisting_errors",
)
"""Designs :func:`audit` accepts."""


@cache
def _spec(design: str) -> _Spec:
    key = str(design).lower().replace("-", "_")
    specs = _specs()
    if key not in specs:
        raise ValueError(f"design must be one of {list(AUDIT_DESIGNS)}, got {design!r}")
    return specs[key]


# --- drawing the runs --------------------------------------------------------------------


def _resolve_key(loop, key: str) -> tuple[str, str]:
    """Map a range key to ('x0', state label) or ('param', 'block.param')."""
    states = list(loop.state_labels)
    if key in states:
        return "x0", key
    hits = [s for s in states if s.endswith("_" + key)]
    if len(hits) == 1:
        return "x0", hits[0]
    blocks = list(loop.syslist) if hasattr(loop, "syslist") else [loop]
    if "." in key:
        b, p = key.split(".", 1)
        for blk in blocks:
            if blk.name == b and p in blk.params:
                return "param", key
        raise ValueError(f"ranges: {key!r} names no block parameter")
    owners = [blk.name for blk in blocks if key in blk.params]
    if len(owners) == 1:
        return "param", (f"{owners[0]}.{key}" if hasattr(loop, "syslist") else key)
    if len(owners) > 1:
        raise ValueError(f"ranges: {key!r} is a parameter of {owners}; use 'block.{key}'")
    allowed = [s.split("_", 1)[-1] for s in states]
    raise ValueError(
        f"ranges: unknown key {key!r}; states {allowed} or parameters of blocks "
        f"{[b.name for b in blocks]}"
    )


def _check_ranges(ranges: Mapping) -> dict[str, tuple[float, float]]:
    if not isinstance(ranges, Mapping):
        raise ValueError(f"ranges must be a dict of NAME: (low, high), got {ranges!r}")
    out = {}
    for key, rng in ranges.items():
        try:
            lo, hi = (float(v) for v in rng)
        except (TypeError, ValueError):
            raise ValueError(f"ranges[{key!r}] must be a pair (low, high), got {rng!r}") from None
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise ValueError(f"ranges[{key!r}] must be finite, got {rng!r}")
        if lo > hi:
            raise ValueError(f"ranges[{key!r}]: low {lo:g} > high {hi:g}")
        out[str(key)] = (lo, hi)
    return out


def _check_tol(spec: _Spec, tol) -> dict[str, float]:
    if tol is None:
        return dict(spec.tol)
    if isinstance(tol, Mapping):
        out = dict(spec.tol)
        for k, v in tol.items():
            if k not in out:
                raise ValueError(f"tol: unknown signal {k!r}; signals are {sorted(out)}")
            out[k] = v
    else:
        out = dict.fromkeys(spec.tol, tol)
    for k, v in out.items():
        try:
            f = float(v)
        except (TypeError, ValueError):
            raise ValueError(f"tol[{k!r}] must be a number > 0, got {v!r}") from None
        if not (math.isfinite(f) and f > 0):
            raise ValueError(f"tol must be a finite number > 0, got {v!r} for {k!r}")
        out[k] = f
    return out


# --- per-run analysis --------------------------------------------------------------------


def _rec(rec: dict) -> dict:
    return {
        "value": rec["value"],
        "evaluates_to": rec["evaluates_to"],
        "applicable": rec["applicable"],
    }


def _fail(rec: dict, text: str) -> dict:
    rec = dict(rec)
    rec["applicable"] = False
    rec["value"] = None
    rec["conditions"] = [*rec.get("conditions", []), "fail: " + text]
    return rec


def _settle(t, y, tol):
    return settling_time(t, y, tol)


def _d_eff(design: str, Y: dict, p: dict):
    """Lumped disturbance of s' = u_r + d_eff (integral) / s = u_r + d_eff (derivative)."""
    from .controllers import derivative_surface, surface_terms

    if design.endswith("1"):
        terms = surface_terms(
            Y["e1"], Y["e2"], p["alpha1"], p["alpha2"], p["alpha3"], p["alpha4"], ARRAY
        )
        # s' of the integral surface 3.6 is the derivative surface 3.16 of (e2, e2').
        return derivative_surface(Y["e2"], Y["qdot"] - Y["qdot_d"], terms) - Y["u_r"]
    return Y["s"] - Y["u_r"]


def _analyze_controller(spec, t, Y, meas, cparams, i):
    """Bounds and measurements of run i of a controller batch."""
    from .controllers import p_abs_position, p_abs_rate

    design = spec.name
    p = {k: (float(v[i]) if np.ndim(v) else float(v)) for k, v in cparams.items()}
    y = {k: v[i] for k, v in Y.items()}
    d_eff = _d_eff(design, y, p)
    e0 = (float(y["e1"][0]), float(y["e2"][0]))
    s0 = float(y["s"][0])
    ts = float(meas["settle_s"][i])
    if math.isfinite(ts):
        e_ts = (float(np.interp(ts, t, y["e1"])), float(np.interp(ts, t, y["e2"])))
    else:
        e_ts = None
    kw = {"d_sup": float(np.abs(d_eff).max())}
    kw["d_dot_sup"] = float(np.abs(np.diff(d_eff) / np.diff(t)).max())
    if design.startswith("antsmc"):
        pa = (p_abs_position if design == "antsmc1" else p_abs_rate)(
            y["theta"], y["q"], y["qdot"], ARRAY
        )
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(pa > 0, np.abs(d_eff) / pa, np.where(d_eff != 0, np.inf, 0.0))
        kw |= {
            "h_hat0": float(y["h_hat"][0]),
            "h_star": float(y["h_hat"].max()),
            "h_sup": float(ratio.max()),
            "p_abs0": float(pa[0]),
        }
    b = controller_bounds(
        design, p, e0, s0, e_ts=e_ts, t_s=ts if math.isfinite(ts) else None, warn=False, **kw
    )
    t_set = max(float(meas["settle_e1"][i]), float(meas["settle_e2"][i]))
    # Sliding phase: from the reaching time to the errors' settling. Undecidable (NaN) when
    # the errors settle before s reaches its band: the run has no sliding phase to time.
    if not math.isfinite(ts):
        t_r = math.inf
    else:
        t_r = t_set - ts if t_set >= ts else math.nan
    measured = {"T_s": ts, "T_r": t_r, "T": t_set}
    inputs = {"e0": list(e0), "s0": s0} | {k: v for k, v in kw.items()}
    return b, measured, inputs


def _analyze_thesis_observer(spec, t, Y, meas, oparams, i):
    p = oparams
    ex = Y["theta_hat"][i] - Y["theta"][i]
    ev = Y["q_hat"][i] - Y["q"][i]
    b = observer_theorem_bounds(
        abs(float(ex[0])),
        abs(float(ev[0])),
        eta0=p["obs_eta0"],
        eta2=p["obs_eta2"],
        eta3=p["obs_eta3"],
        alpha=p["obs_alpha"],
        beta=p["obs_beta"],
        n=int(p["obs_n"]),
        warn=False,
    )
    b["lemma_4_3_substitute"] = b["lemma_4_3"].pop("substitute")
    vmax = float(np.abs(Y["q"][i]).max())
    dmax = float(np.abs(Y["d"][i]).max())
    a2 = vmax <= p["obs_kappa"]
    a3 = dmax <= p["obs_gamma"]
    for k in b:
        if not a2:
            b[k] = _fail(b[k], f"Assumption 2: max |v| = {vmax:.4g} <= kappa = {p['obs_kappa']:g}")
        if not a3:
            b[k] = _fail(b[k], f"Assumption 3: max |d| = {dmax:.4g} <= gamma = {p['obs_gamma']:g}")
    tx = float(_settle(t, ex, spec.tol_used["x"]))
    tv = float(_settle(t, ev, spec.tol_used["v"]))
    t_set = max(tx, tv)
    measured = dict.fromkeys(b, t_set)
    inputs = {"ex0": float(ex[0]), "ev0": float(ev[0]), "max_abs_v": vmax, "max_abs_d": dmax}
    return b, measured, inputs


def _comparison_4_28(t, v0, p, n_sub: int = 10):
    """Solution W of W' = -eta0 W - eta2 W^a - c W^b on t (RK4 with n_sub substeps)."""
    eta0, eta2, a, bb = p["obs_eta0"], p["obs_eta2"], p["obs_alpha"], p["obs_beta"]
    c = _coef_4_28(p["obs_eta3"], p["obs_n"], bb)

    def f(w):
        w = np.maximum(w, 0.0)
        return -eta0 * w - eta2 * w**a - c * w**bb

    w = np.array(v0, dtype=float)
    out = np.empty((w.size, t.size))
    out[:, 0] = w
    for j in range(1, t.size):
        h = (t[j] - t[j - 1]) / n_sub
        for _ in range(n_sub):
            k1 = f(w)
            k2 = f(w + 0.5 * h * k1)
            k3 = f(w + 0.5 * h * k2)
            k4 = f(w + h * k3)
            w = np.maximum(w + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4), 0.0)
        out[:, j] = w
    return out


def _analyze_st_observer(spec, t, Y, meas, oparams, i):
    p = oparams
    e1 = Y["theta"][i] - Y["theta_hat"][i]  # Davila et al.'s e1 = x - x_hat
    e2 = Y["q"][i] - Y["q_hat"][i]
    rec = super_twisting_bound(
        float(e1[0]),
        float(e2[0]),
        k1=p["st_alpha1"],
        k2=p["st_alpha2"],
        f_plus=p["st_f_plus"],
        warn=False,
    )
    from .observer_cases import _MODEL

    a1 = p.get("plant_a1", _MODEL[0])
    a1 = float(a1[i]) if np.ndim(a1) else float(a1)
    big_f = a1 * e2 + Y["d"][i]
    fmax = float(np.abs(big_f).max())
    if fmax > p["st_f_plus"]:
        rec = _fail(rec, f"|F| <= f_plus along the run (max |F| = {fmax:.4g})")
    tx = float(_settle(t, e1, spec.tol_used["x"]))
    tv = float(_settle(t, e2, spec.tol_used["v"]))
    b = {"super_twisting": rec}
    return b, {"super_twisting": max(tx, tv)}, {"e10": float(e1[0]), "e20": float(e2[0])}


def _analyze_sig_half(spec, t, Y, meas, params, i):
    k = float(params["k"][i]) if np.ndim(params["k"]) else float(params["k"])
    x0 = float(Y["x"][i][0])
    rec = lemma_3_1_bound(0.5 * x0 * x0, k * 2.0**0.75, 0.75, warn=False)
    ts = float(meas["settle_x"][i])
    return {"lemma_3_1": rec}, {"lemma_3_1": ts}, {"x0": x0, "k": k}


def _analyze_sta(spec, t, Y, meas, params, i):
    def pv(name):
        v = params[name]
        return float(v[i]) if np.ndim(v) else float(v)

    e10, e20 = float(Y["e1"][i][0]), float(Y["e2"][i][0])
    rec = super_twisting_bound(
        e10, e20, k1=pv("k1"), k2=pv("k2"), f_plus=abs(pv("f_plus")), warn=False
    )
    ts = max(float(meas["settle_e1"][i]), float(meas["settle_e2"][i]))
    return {"super_twisting": rec}, {"super_twisting": ts}, {"e10": e10, "e20": e20}


_ANALYZE = {
    "controller": _analyze_controller,
    "thesis_observer": _analyze_thesis_observer,
    "st_observer": _analyze_st_observer,
    "sig_half": _analyze_sig_half,
    "sta": _analyze_sta,
}


def _error_signal(spec: _Spec, Y: dict):
    if spec.kind == "controller" or spec.kind == "sta":
        return np.maximum(np.abs(Y["e1"]), np.abs(Y["e2"]))
    if spec.kind in ("thesis_observer", "st_observer"):
        return np.maximum(np.abs(Y["theta_hat"] - Y["theta"]), np.abs(Y["q_hat"] - Y["q"]))
    return np.abs(Y["x"])


# --- results -----------------------------------------------------------------------------


def _finite_or_none(v):
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def _holds(measured: float, bound: float | None, t_final: float):
    """True/False, or None when undecidable: not settled, bound beyond the horizon."""
    if bound is None or math.isnan(measured):
        return None
    if math.isfinite(measured):
        return measured <= bound
    return None if bound >= t_final else False


def _ratio(measured: float, bound: float | None):
    if bound is None:
        return None
    if measured == 0.0:
        return 0.0
    if bound <= 0.0 or not math.isfinite(measured):
        return math.inf
    return measured / bound


@dataclass
class AuditResult:
    """Result of :func:`audit`.

    Attributes
    ----------
    design : str
        Audited design.
    summary : dict
        Overall numbers: per bound key ``applicable_runs``, ``holds_share`` (share of the
        applicable runs whose measured settling time is at most the bound),
        ``worst_ratio`` (largest measured/bound), and the same for the printed formula
        where it does not apply (``formula_*``); ``convergence_counts``; the ranges,
        seed, tolerances, horizon and step; warnings raised while building and running.
    runs : list of dict
        Per run: drawn values, bound records (value, evaluates_to, applicable), measured
        times, whether each bound held, the convergence type and its rate / exponent.
    time : numpy.ndarray
        Sample times of `envelopes`, s.
    envelopes : numpy.ndarray, shape (n_runs, n_time)
        The classified error signal of each run (max of the absolute errors).
    """

    design: str
    summary: dict
    runs: list[dict]
    time: np.ndarray
    envelopes: np.ndarray = field(repr=False)

    def as_dict(self) -> dict:
        """Return summary and runs as strict-JSON-ready data (non-finite -> None)."""
        return _jsonable({"design": self.design, "summary": self.summary, "runs": self.runs})

    def format_text(self, max_runs: int = 10) -> str:
        """Return a plain-text report: overall table and the first `max_runs` runs.

        Parameters
        ----------
        max_runs : int, default 10
            Number of per-run rows to print.

        Returns
        -------
        str
            The report.
        """
        s = self.summary
        lines = [
            f"Audit of {self.design}: {s['n_runs']} runs (seed {s['seed']}), "
            f"t_final {s['t_final']:g} s, dt {s['dt']:g} s, bands {s['tol']}",
            f"ranges: {s['ranges']}",
            "",
            f"{'bound':<22}{'applies':>8}{'decided':>8}{'holds':>8}{'worst':>10}"
            f"  | {'formula only':>12}{'decided':>8}{'holds':>8}{'worst':>10}",
        ]
        for key, b in s["bounds"].items():
            lines.append(
                f"{key:<22}{b['applicable_runs']:>8d}{b['decided_runs']:>8d}"
                f"{_pct(b['holds_share']):>8}{_num(b['worst_ratio']):>10}"
                f"  | {b['formula_evaluated_runs']:>12d}{b['formula_decided_runs']:>8d}"
                f"{_pct(b['formula_holds_share']):>8}{_num(b['formula_worst_ratio']):>10}"
            )
        lines.append(
            "applies: runs whose hypotheses hold; decided: settled, or not settled with the "
            "bound inside the horizon; holds: measured <= bound; worst: measured / bound"
        )
        lines.append("")
        counts = ", ".join(f"{k}: {v}" for k, v in s["convergence_counts"].items() if v)
        lines.append(f"convergence of the errors: {counts}")
        if s.get("comparison_4_28"):
            c = s["comparison_4_28"]
            lines.append(
                f"consequence of 4.28 (V <= W of the comparison ODE): holds on "
                f"{_pct(c['holds_share'])} of runs, worst excess {_num(c['worst_excess'])}"
            )
        lines.append("")
        keys = list(s["bounds"])
        w = max(12, *(len(k) + 2 for k in keys))
        lines.append("per run: bound [s] / measured [s]")
        head = f"{'run':>5}" + "".join(f"{k:>{w}}{'':>10}" for k in keys)
        lines.append(head + f"  {'convergence'}")
        for r in self.runs[:max_runs]:
            row = f"{r['run']:>5}"
            if not r["finite"]:
                lines.append(row + f"  non-finite at t = {r['nonfinite_time']:.4g} s")
                continue
            for k in keys:
                bd = r["bounds"][k]
                v = bd["value"] if bd["applicable"] else bd["evaluates_to"]
                tag = "" if bd["applicable"] else "*"
                row += f"{_num(v) + tag:>{w}}{_num(r['measured'][k]):>10}"
            lines.append(row + f"  {r['convergence']['kind']}")
        lines.append("* not applicable: the printed formula's value, not a bound")
        if s["warnings"]:
            lines.append("")
            lines += [f"warning: {w}" for w in s["warnings"]]
        return "\n".join(lines)


def _pct(v):
    return "-" if v is None else f"{100 * v:.1f}%"


def _num(v):
    if v is None:
        return "-"
    if not math.isfinite(v):
        return "inf"
    return f"{v:.4g}"


def _meas(v):
    return "n.s." if v is None or not math.isfinite(v) else f"{v:.4g}"


def _jsonable(value):
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if value is None or isinstance(value, str):
        return value
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        v = float(value)
        return v if math.isfinite(v) else None
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    return str(value)


def _summarize(spec, runs):
    out = {}
    for key in spec.bound_keys:
        app = [r for r in runs if r["bounds"][key]["applicable"]]
        holds = [r["holds"][key] for r in app if r["holds"][key] is not None]
        ratios = [r["ratio"][key] for r in app if r["ratio"][key] is not None]
        na = [
            r
            for r in runs
            if not r["bounds"][key]["applicable"] and r["bounds"][key]["evaluates_to"] is not None
        ]
        fh = [r["formula_holds"][key] for r in na if r["formula_holds"][key] is not None]
        fr = [r["ratio"][key] for r in na if r["ratio"][key] is not None]
        out[key] = {
            "applicable_runs": len(app),
            "decided_runs": len(holds),
            "holds_share": (sum(holds) / len(holds)) if holds else None,
            "worst_ratio": max(ratios) if ratios else None,
            "formula_evaluated_runs": len(na),
            "formula_decided_runs": len(fh),
            "formula_holds_share": (sum(fh) / len(fh)) if fh else None,
            "formula_worst_ratio": max(fr) if fr else None,
        }
    return out


# --- the audit ---------------------------------------------------------------------------


def _draw(ranges, n, seed):
    rng = np.random.default_rng(seed)
    return {k: rng.uniform(lo, hi, n) for k, (lo, hi) in ranges.items()}


def _run_params(spec, loop, drawn_params):
    """Per-run parameter values (arrays or scalars) of the block the bounds need."""
    blocks = list(loop.syslist) if hasattr(loop, "syslist") else [loop]
    if spec.kind == "controller":
        blk = next(b for b in blocks if b.name == "controller")
    elif spec.kind in ("thesis_observer", "st_observer"):
        blk = next(b for b in blocks if b.name == "observer")
    else:
        blk = blocks[0]
    p = dict(blk.params)
    for key, val in drawn_params.items():
        name = key.split(".", 1)[-1]
        owner = key.split(".", 1)[0] if "." in key else blk.name
        if owner == blk.name and name in p:
            p[name] = val
        elif spec.kind == "st_observer" and name == "a1" and owner != blk.name:
            p["plant_a1"] = val  # the plant's a1 of F = a1 e2 + d, when the audit varies it
    return p


def audit(
    design: str,
    runs: int,
    seed: int,
    *,
    ranges: Mapping[str, tuple[float, float]] | None = None,
    t_final: float | None = None,
    dt: float | None = None,
    tol: float | Mapping[str, float] | None = None,
    decimate: int = 10,
    chunk: int = 250,
) -> AuditResult:
    r"""Audit a design's settling-time bounds against N simulated runs.

    Parameters
    ----------
    design : str
        One of :data:`AUDIT_DESIGNS` (case-insensitive, ``-`` or ``_``).
    runs : int
        Number of runs N, >= 1.
    seed : int
        Seed of ``numpy.random.default_rng``, >= 0; the draws are made once, up front, so
        the result does not depend on `chunk`.
    ranges : dict of str to (low, high), optional
        Uniform draws, replacing the design's default ranges (:data:`CONTROLLER_RANGES`,
        :data:`OBSERVER_RANGES`; ``sig_half``: ``x`` in (-4, 4); ``super_twisting_errors``:
        ``e1``, ``e2`` in (-2, 2), ``phase`` in (0, 2 pi)). Keys are state names
        (``theta``, ``q``, ``theta_hat``, ...), parameters (``a1``, ``c1``, ``k``, ...) or
        ``block.parameter``; low <= high.
    t_final : float, optional
        Horizon, s (default 20 for the thesis loops, 6 for ``sig_half``, 15 for
        ``super_twisting_errors``).
    dt : float, optional
        Step, s (default 1e-3; 1e-4 for ``super_twisting_errors``, whose switching term
        leaves a chattering floor of about k2 dt on e2).
    tol : float or dict, optional
        Settling bands per signal (default: :data:`CONTROLLER_TOL` for ``e1``, ``e2``,
        ``s``; :data:`rovctl.observer_cases.OBSERVER_TOLERANCE` for the observers'
        ``x``, ``v`` errors; 1e-3 for ``sig_half``; 1e-4 / 1e-2 for the super-twisting
        errors); > 0.
    decimate : int, default 10
        Keep every `decimate`-th sample of the time series for the per-run analysis
        (the controllers' settling times use the full grid); >= 1.
    chunk : int, default 250
        Runs per :func:`rovctl.simulate_batch` call (bounds memory); >= 1.

    Returns
    -------
    AuditResult
        Per-run and overall results; ``as_dict()`` for JSON, ``format_text()`` for a
        report.

    Raises
    ------
    ValueError
        For an unknown design, ``runs < 1``, a bad seed, ranges with low > high or an
        unknown key, or a tolerance <= 0.

    Examples
    --------
    >>> from rovctl.audit import audit
    >>> res = audit("sig_half", 20, 1)
    >>> res.summary["bounds"]["lemma_3_1"]["holds_share"]
    1.0
    """
    from .batch import simulate_batch

    spec = _spec(design)
    if isinstance(runs, bool) or not isinstance(runs, (int, np.integer)) or runs < 1:
        raise ValueError(f"runs must be an integer >= 1, got {runs!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    for name, v in (("decimate", decimate), ("chunk", chunk)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
            raise ValueError(f"{name} must be an integer >= 1, got {v!r}")
    rng_used = _check_ranges(spec.ranges if ranges is None else ranges)
    tol_used = _check_tol(spec, tol)
    tf = spec.t_final if t_final is None else float(t_final)
    step = spec.dt if dt is None else float(dt)
    if not (math.isfinite(tf) and tf > 0):
        raise ValueError(f"t_final must be a finite number > 0, got {t_final!r}")
    if not (math.isfinite(step) and 0 < step <= tf):
        raise ValueError(f"dt must lie in (0, t_final], got {dt!r}")
    spec_run = _SpecRun(spec, tol_used)

    caught: list[str] = []
    with warnings.catch_warnings(record=True) as wlist:
        warnings.simplefilter("always", TheoremConditionWarning)
        loop = spec.build()
        where = {k: _resolve_key(loop, k) for k in rng_used}
        drawn = _draw(rng_used, int(runs), int(seed))
        x0 = {where[k][1]: v for k, v in drawn.items() if where[k][0] == "x0"}
        pdraw = {where[k][1]: v for k, v in drawn.items() if where[k][0] == "param"}
        settling = None
        if spec.kind in ("controller", "sig_half", "sta"):
            settling = dict(tol_used)
        runs_out: list[dict] = []
        env_rows = []
        time = None
        n = int(runs)
        for start in range(0, n, int(chunk)):
            stop = min(n, start + int(chunk))
            sl = slice(start, stop)
            with warnings.catch_warnings():
                # Non-finite runs are reported per run below (chunk-local indices otherwise).
                warnings.filterwarnings(
                    "ignore", "simulate_batch: .* went non-finite", RuntimeWarning
                )
                res = simulate_batch(
                    loop,
                    tf,
                    x0={k: v[sl] for k, v in x0.items()} or None,
                    params={k: v[sl] for k, v in pdraw.items()} or None,
                    dt=step,
                    outputs=list(spec.outputs),
                    decimate=int(decimate),
                    errors=("e1", "e2") if spec.kind == "controller" else (),
                    control="u" if spec.kind == "controller" else None,
                    settling=settling,
                    n_runs=stop - start,
                )
            time = res.time
            Y = {lab: res.outputs[:, j, :] for j, lab in enumerate(res.output_labels)}
            params = _run_params(spec, loop, {k: v[sl] for k, v in pdraw.items()})
            err = _error_signal(spec, Y)
            comp = None
            if spec.kind == "thesis_observer":
                vnow = np.abs(Y["theta_hat"] - Y["theta"]) + np.abs(Y["q_hat"] - Y["q"])
                comp = vnow - _comparison_4_28(time, vnow[:, 0], params)
            for i in range(stop - start):
                glob = start + i
                if not res.finite[i]:
                    runs_out.append(
                        {
                            "run": glob,
                            "drawn": {k: float(v[glob]) for k, v in drawn.items()},
                            "finite": False,
                            "nonfinite_time": float(res.nonfinite_time[i]),
                        }
                    )
                    env_rows.append(np.full(time.size, np.nan))
                    continue
                b, measured, inputs = _ANALYZE[spec.kind](
                    spec_run, time, Y, res.metrics, params, i
                )
                conv = classify_convergence(time, err[i])
                entry = {
                    "run": glob,
                    "drawn": {k: float(v[glob]) for k, v in drawn.items()},
                    "finite": True,
                    "inputs": inputs,
                    "bounds": {k: _rec(b[k]) for k in spec.bound_keys},
                    "failed_conditions": {
                        k: [c[6:] for c in b[k]["conditions"] if c.startswith("fail: ")]
                        for k in spec.bound_keys
                    },
                    "measured": {k: float(measured[k]) for k in spec.bound_keys},
                    "convergence": {
                        "kind": conv.kind,
                        "rate": conv.rate,
                        "exponent": conv.exponent,
                        "settle_time": conv.settle_time,
                        "floor": conv.floor,
                    },
                }
                entry["holds"], entry["formula_holds"], entry["ratio"] = {}, {}, {}
                for k in spec.bound_keys:
                    rec, m = b[k], float(measured[k])
                    v = rec["value"] if rec["applicable"] else rec["evaluates_to"]
                    (entry["holds"] if rec["applicable"] else entry["formula_holds"])[k] = _holds(
                        m, v, tf
                    )
                    entry["ratio"][k] = _ratio(m, v) if _holds(m, v, tf) is not None else None
                if comp is not None:
                    excess = float(np.max(comp[i]))
                    entry["comparison_4_28"] = {
                        "max_excess": excess,
                        "holds": excess <= tol_used["x"] + tol_used["v"],
                    }
                runs_out.append(entry)
                env_rows.append(err[i])
    for w in wlist:
        msg = str(w.message).splitlines()[0]
        if msg not in caught:
            caught.append(msg)
    good = [r for r in runs_out if r["finite"]]
    from .convergence import KINDS

    counts = dict.fromkeys(KINDS, 0)
    for r in good:
        counts[r["convergence"]["kind"]] += 1
    summary = {
        "n_runs": int(runs),
        "n_finite": len(good),
        "seed": int(seed),
        "ranges": {k: list(v) for k, v in rng_used.items()},
        "tol": tol_used,
        "t_final": tf,
        "dt": step,
        "decimate": int(decimate),
        "bounds": _summarize(spec, good),
        "convergence_counts": counts,
        "warnings": caught,
    }
    if spec.kind == "thesis_observer" and good:
        ex = [r["comparison_4_28"] for r in good]
        summary["comparison_4_28"] = {
            "holds_share": sum(c["holds"] for c in ex) / len(ex),
            "worst_excess": max(c["max_excess"] for c in ex),
            "slack": tol_used["x"] + tol_used["v"],
        }
    return AuditResult(spec.name, summary, runs_out, np.asarray(time), np.vstack(env_rows))


@dataclass(frozen=True)
class _SpecRun:
    spec: _Spec
    tol_used: dict

    def __getattr__(self, name):
        return getattr(self.spec, name)


# --- one run -----------------------------------------------------------------------------


def bounds_report(
    design: str,
    *,
    x0: tuple[float, float] | None = None,
    params: Mapping[str, float] | None = None,
    t_final: float = 20.0,
    dt: float = 1e-3,
    tol: float = CONTROLLER_TOL,
    response=None,
    warn: bool = True,
) -> dict:
    r"""Every bound of a controller design for one run, beside the run's measured settling.

    Simulates :func:`rovctl.thesis.thesis_loop` (``design``) from ``x0`` with
    :func:`rovctl.simulate` (or uses a given response of that loop), measures the
    reaching time of ``s`` and the settling times of ``e1``, ``e2`` into the band
    ``tol``, the convergence type of the errors, and the quantities the hypotheses need
    (sup of the lumped disturbance and of its rate, adaptive-gain extremes), then
    evaluates :func:`rovctl.bounds.controller_bounds` for that run.

    Parameters
    ----------
    design : {'ntsmc1', 'ntsmc2', 'antsmc1', 'antsmc2'}
        Design name, case-insensitive.
    x0 : (float, float), optional
        Initial pitch angle (rad) and rate (rad/s); default the thesis's (5, -2).
    params : dict, optional
        Parameter overrides for :func:`rovctl.simulate` (plant ``a1``, ``a2``, ``b``,
        controller ``k``, ``eta1``, ..., disturbance ``c1``, ``c2``).
    t_final : float, default 20
        Horizon, s.
    dt : float, default 1e-3
        Step, s.
    tol : float, default :data:`CONTROLLER_TOL`
        Band for ``e1``, ``e2`` and ``s``; > 0.
    response : control.TimeResponseData, optional
        A response of the design's thesis loop to use instead of simulating (then `x0`,
        `t_final`, `dt` are ignored).
    warn : bool, default True
        Emit a :class:`~rovctl.TheoremConditionWarning` for each bound that does not apply,
        naming its failed conditions.

    Returns
    -------
    dict
        ``{"design", "x0", "params", "tol", "bounds": {"T_s": rec, "T_r": rec, "T": rec},
        "measured": {"reaching_time_s", "settle_e1", "settle_e2", "T"},
        "hypotheses": {...}, "convergence": {...}}``; non-finite numbers as ``None``.
    """
    from .controllers import CONTROLLERS
    from .simulation import simulate
    from .thesis import THESIS_X0, thesis_loop

    key = str(design).lower()
    if key not in CONTROLLERS:
        raise ValueError(f"design must be one of {sorted(CONTROLLERS)}, got {design!r}")
    if not (isinstance(tol, (int, float)) and math.isfinite(tol) and tol > 0):
        raise ValueError(f"tol must be a finite number > 0, got {tol!r}")
    spec = _spec(key)
    params = dict(params or {})
    if response is None:
        loop = thesis_loop(key)
        xx = THESIS_X0 if x0 is None else tuple(float(v) for v in x0)
        if len(xx) != 2:
            raise ValueError(f"x0 must give 2 values (theta, q), got {len(xx)}")
        response = simulate(
            loop,
            t_final,
            x0={"plant_theta": xx[0], "plant_q": xx[1]},
            dt=dt,
            params=params or None,
        )
    else:
        xx = None
    t = response.time
    labels = list(response.output_labels)
    Y = {lab: response.outputs[labels.index(lab)][None, :] for lab in spec.outputs}
    meas = {f"settle_{s}": np.array([settling_time(t, Y[s][0], tol)]) for s in ("e1", "e2", "s")}
    _, cp = _design_params_quiet(key, params)
    b, measured, inputs = _analyze_controller(
        _SpecRun(spec, dict.fromkeys(spec.tol, tol)), t, Y, meas, cp, 0
    )
    if warn:
        for k, rec in b.items():
            failed = [c[6:] for c in rec["conditions"] if c.startswith("fail: ")]
            if failed and k != "T":
                warnings.warn(
                    f"{rec['name']} ({rec['equation']}) does not apply: " + "; ".join(failed),
                    TheoremConditionWarning,
                    stacklevel=2,
                )
    conv = {}
    for sname in ("e1", "e2"):
        c = classify_convergence(t, Y[sname][0])
        conv[sname] = {"kind": c.kind, "rate": c.rate, "exponent": c.exponent}
        conv[sname] |= {"settle_time": c.settle_time, "floor": c.floor, "evidence": c.evidence}
    out = {
        "design": key.upper(),
        "x0": list(xx) if xx is not None else [float(Y["theta"][0][0]), float(Y["q"][0][0])],
        "params": params,
        "tol": tol,
        "bounds": b,
        "measured": {
            "reaching_time_s": measured["T_s"],
            "settle_e1": float(meas["settle_e1"][0]),
            "settle_e2": float(meas["settle_e2"][0]),
            "T": measured["T"],
        },
        "hypotheses": inputs,
        "convergence": conv,
    }
    return _jsonable(out)


def _design_params_quiet(key, params):
    from .bounds import _design_params

    return _design_params(key, params)


def format_bounds_report(report: dict) -> str:
    """Return the plain-text form of a :func:`bounds_report` result.

    Parameters
    ----------
    report : dict
        The result of :func:`bounds_report`.

    Returns
    -------
    str
        Bounds with their inputs and checked conditions, then the measured settling.
    """
    m = report["measured"]
    lines = [
        f"{report['design']} from x0 = {report['x0']}, band {report['tol']:g} for e1, e2, s",
        "",
    ]
    for rec in report["bounds"].values():
        v = rec["value"]
        head = f"{rec['name']} ({rec['equation']}): "
        if rec["applicable"]:
            head += f"{_num(v)} s"
        else:
            head += "not applicable"
            if rec["evaluates_to"] is not None:
                head += f" (the formula evaluates to {_num(rec['evaluates_to'])} s)"
        lines.append(head)
        lines.append(f"    formula: {rec['formula']}")
        ins = ", ".join(
            f"{k} = {_num(v) if isinstance(v, (int, float)) else v}"
            for k, v in rec["inputs"].items()
            if v is not None
        )
        lines.append(f"    inputs: {ins}")
        lines += [f"    {c}" for c in rec["conditions"]]
    lines.append("")
    lines.append(
        f"measured: reaching time of s {_meas(m['reaching_time_s'])} s, e1 settles at "
        f"{_meas(m['settle_e1'])} s, e2 at {_meas(m['settle_e2'])} s (T = {_meas(m['T'])} s; "
        "n.s. = not settled)"
    )
    for sname, c in report["convergence"].items():
        lines.append(f"convergence of {sname}: {c['kind']}: {c['evidence']}")
    h = report["hypotheses"]
    lines.append(
        "measured on the run: "
        + ", ".join(
            f"{k} = {_num(v) if isinstance(v, (int, float)) else v}"
            for k, v in h.items()
            if v is not None
        )
    )
    return "\n".join(lines)


def format_bounds_table(reports: Mapping[str, dict]) -> str:
    """Return a one-row-per-design table of bounds against measured settling.

    Parameters
    ----------
    reports : mapping of str to dict
        Design -> :func:`bounds_report` result.

    Returns
    -------
    str
        The table; a bound that does not apply is shown as the formula's value with ``*``.
    """
    lines = [
        "Settling-time bounds vs measured (thesis cases, band "
        + ", ".join(sorted({f"{r['tol']:g}" for r in reports.values()}))
        + ")",
        "",
        f"{'design':<9}{'T_s bound':>11}{'t_s meas':>10}{'T_r bound':>11}{'T bound':>10}"
        f"{'T meas':>9}  convergence of e1",
    ]

    def cell(rec):
        v = rec["value"] if rec["applicable"] else rec["evaluates_to"]
        return _num(v) + ("" if rec["applicable"] else "*")

    for d, r in reports.items():
        b, m = r["bounds"], r["measured"]
        c = r["convergence"]["e1"]
        conv = c["kind"] + (f", rate {c['rate']:.3f}/s" if c.get("rate") else "")
        lines.append(
            f"{d:<9}{cell(b['T_s']):>11}{_meas(m['reaching_time_s']):>10}{cell(b['T_r']):>11}"
            f"{cell(b['T']):>10}{_meas(m['T']):>9}  {conv}"
        )
    lines.append("* not applicable (a hypothesis fails): the printed formula's value, not a bound")
    lines.append("-: the formula cannot be evaluated (e.g. Delta_m = 0); n.s.: not settled")
    return "\n".join(lines)
