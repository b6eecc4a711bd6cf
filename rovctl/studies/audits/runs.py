r"""The analysis of audited runs: each run's bounds, measured settling and hypotheses.

For a chunk of runs simulated by the batch engine, each analysis evaluates the bounds
that belong to the design for every run's own initial state, checks on the run the
hypotheses that only a run can check (disturbance bounds, the observers' assumptions),
and measures the settling times the bounds are compared with. The numerical work is
done on the whole chunk at once (arrays of shape ``(n_runs, n_time)``); only the bound
formulas, which are a few arithmetic operations, run per run.

A bound *holds* on a run when the measured settling time into the tolerance band is at
most the bound (a run that never settles within the horizon does not hold). Reaching the
band is implied by reaching zero, so a true finite-time bound must hold for any band;
whether the signal reaches zero at all is what the convergence type answers. Measured
times are grid samples, never interpolated (the first sample of the final stay in the
band), and a sliding-phase bound starts from the state at the reaching time's sample,
read on the full grid, in its sampled-data form: over the band's layer of surface
states (:mod:`rovctl.analysis.bounds.controllers`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...analysis.bounds.controllers import controller_bounds
from ...analysis.bounds.lemmas import lemma_3_1_bound
from ...analysis.bounds.observers import (
    coef_4_28,
    observer_theorem_bounds,
    super_twisting_bound,
    super_twisting_optimized_bound,
    with_assumptions,
)
from ...analysis.metrics import settling_time
from ...blocks.controllers.fixed_time import surface_slope_term
from ...blocks.controllers.ism import nominal_law
from ...blocks.controllers.ntsmc import (
    derivative_surface,
    p_abs_position,
    p_abs_rate,
    surface_terms,
)
from ...core.backend import ARRAY
from ...engine.batch import run_batch
from ...engine.replay import rated_signal
from ...engine.solvers import ODE4, rk_step
from ..registry import AuditDesign, AuditKind

__all__ = [
    "ANALYZERS",
    "COMPARISON_STEP",
    "Chunk",
    "RunAnalysis",
    "comparison_4_28",
    "error_envelope_signal",
    "error_signals",
]


@dataclass
class Chunk:
    """What the analyses read about a chunk of runs.

    Attributes
    ----------
    t : numpy.ndarray, shape (n_time,)
        Sample times of the series, s.
    Y : dict of str to numpy.ndarray, shape (n, n_time)
        Series by role (``'e1'``, ``'s'``, ``'x_hat'``, ...).
    settle : dict of str to numpy.ndarray, shape (n,)
        Settling times on the full grid by role (from the batch's streaming metrics).
    params : dict of str to numpy.ndarray or float
        The analysed block's parameters per run (arrays of shape (n,) or numbers).
    plant : dict
        The plant's parameters per run (observer analyses).
    tol : dict of str to float
        Bands.
    at_reaching : dict of str to numpy.ndarray, shape (n,), optional
        Controllers: ``'e1'``, ``'e2'`` and ``'s'`` at the reaching time (the settling
        sample of ``s``), read on the full grid by the batch (``at_settle``); NaN where
        ``s`` has not settled. Without it they are read from `Y`, whose grid must then
        hold the reaching time.
    """

    t: np.ndarray
    Y: dict
    settle: dict
    params: dict
    plant: dict
    tol: dict
    at_reaching: dict | None = None

    @property
    def n(self) -> int:
        """Number of runs."""
        return next(iter(self.Y.values())).shape[0]

    def param(self, name: str, i: int) -> float:
        """Return parameter ``name`` of run ``i``."""
        return _at(self.params[name], i)

    def column(self, name: str) -> np.ndarray | float:
        """Return parameter ``name`` shaped to broadcast against (n, n_time) series."""
        v = self.params[name]
        return v[:, None] if isinstance(v, np.ndarray) and v.ndim == 1 else v


@dataclass
class RunAnalysis:
    """The analysis of one run: bound records, measured times, hypotheses' inputs."""

    bounds: dict
    measured: dict
    inputs: dict
    extra: dict


def _at(v, i: int) -> float:
    return float(v[i]) if isinstance(v, np.ndarray) and v.ndim == 1 else float(v)


def _settle(t, y, tol) -> np.ndarray:
    return np.asarray(settling_time(t, y, tol), dtype=float)


# --- controllers -------------------------------------------------------------------------


def _d_eff(design, c: Chunk):
    """Lumped disturbance of s' = u_r + d_eff (integral) or s = u_r + d_eff (derivative).

    None for an integral design when the loop does not expose the plant's acceleration.
    """
    Y = c.Y
    if design.surface == "derivative":
        return Y["s"] - Y["u_r"]
    if "qdot" not in Y:
        return None
    if design.key == "toism":
        # s = e2 - z with z' = v: s' = e2' - v
        v = nominal_law(Y["e1"], Y["e2"], c.column("U"), c.column("U_c"), ARRAY)
        return (Y["qdot"] - Y["qdot_d"]) - v - Y["u_r"]
    if design.key == "ftsmc":
        # s = e2 + phi(e1): s' = e2' + phi'(e1) e2
        col = {k: c.column(k) for k in ("l1", "l2", "p1", "q1")}
        slope = surface_slope_term(Y["e1"], Y["e2"], col["l1"], col["l2"], col["p1"], col["q1"])
        return (Y["qdot"] - Y["qdot_d"]) + slope - Y["u_r"]
    terms = surface_terms(
        Y["e1"],
        Y["e2"],
        c.column("alpha1"),
        c.column("alpha2"),
        c.column("alpha3"),
        c.column("alpha4"),
        ARRAY,
    )
    # s' of the integral surface 3.6 is the derivative surface 3.16 of (e2, e2').
    return derivative_surface(Y["e2"], Y["qdot"] - Y["qdot_d"], terms) - Y["u_r"]


def _at_reaching(c: Chunk, i: int, ts: float) -> tuple[float, float, float] | None:
    """Return ``(e1, e2, s)`` of run ``i`` at its reaching time: the sample, not a line.

    A sliding-phase bound is evaluated at the state at the reaching time, and a line
    between the samples of a decimated record is not that state (issue 19: on TOISM's
    cusped nominal time it moved the bound by 5 ms).
    """
    if not math.isfinite(ts):
        return None
    if c.at_reaching is not None:
        return tuple(float(c.at_reaching[r][i]) for r in ("e1", "e2", "s"))
    k = int(np.searchsorted(c.t, ts))
    if k >= c.t.size or c.t[k] != ts:
        raise ValueError(
            f"the reaching time {ts!r} s is not a sample of the series; give the values "
            "at reaching (Chunk.at_reaching) or the full grid"
        )
    return tuple(float(c.Y[r][i, k]) for r in ("e1", "e2", "s"))


def analyze_controller(design, c: Chunk) -> list[RunAnalysis]:
    """Bounds of Theorems 1-4 (:func:`rovctl.controller_bounds`) for every run of a chunk.

    Parameters
    ----------
    design : rovctl.blocks.ControllerDesign
        The controller design.
    c : Chunk
        The runs.

    Returns
    -------
    list of RunAnalysis
        One per run: records ``T_s``, ``T_r``, ``T`` (``T_r`` from the errors and ``s``
        at the reaching time's sample, over the band's layer of ``s``); measured
        reaching time of ``s``, ``T - t_s`` and ``T`` = the later settling of ``e1`` and
        ``e2``.
    """
    t, Y = c.t, c.Y
    d_eff = _d_eff(design, c)
    hyp = {}
    if d_eff is not None:
        hyp["d_sup"] = np.abs(d_eff).max(axis=1)
        hyp["d_dot_sup"] = np.abs(np.diff(d_eff, axis=1) / np.diff(t)).max(axis=1)
    if design.adaptive:
        p_abs = p_abs_position if design.surface == "integral" else p_abs_rate
        pa = p_abs(Y["theta"], Y["q"], Y.get("qdot"), ARRAY)
        if d_eff is not None:
            with np.errstate(divide="ignore", invalid="ignore"):
                ratio = np.where(pa > 0, np.abs(d_eff) / pa, np.where(d_eff != 0, np.inf, 0.0))
            hyp["h_sup"] = ratio.max(axis=1)
        hyp["h_hat0"] = Y["h_hat"][:, 0]
        hyp["h_star"] = Y["h_hat"].max(axis=1)
        hyp["p_abs0"] = pa[:, 0]
    ts_all = c.settle["s"]
    t_set_all = np.maximum(c.settle["e1"], c.settle["e2"])
    names = [k for k in c.params if k in _CONTROLLER_PARAMS]
    out = []
    for i in range(c.n):
        p = {k: c.param(k, i) for k in names}
        e0 = (float(Y["e1"][i, 0]), float(Y["e2"][i, 0]))
        ts = float(ts_all[i])
        at = _at_reaching(c, i, ts)
        kw = {k: float(v[i]) for k, v in hyp.items()}
        b = controller_bounds(
            design.key,
            p,
            e0,
            float(Y["s"][i, 0]),
            e_ts=None if at is None else at[:2],
            t_s=ts if math.isfinite(ts) else None,
            s_ts=None if at is None else at[2],
            s_tol=c.tol["s"],
            warn=False,
            **kw,
        )
        t_set = float(t_set_all[i])
        # Sliding phase: from the reaching time to the errors' settling; undecidable (NaN)
        # when the errors settle before s reaches its band (no sliding phase to time).
        if not math.isfinite(ts):
            t_r = math.inf
        else:
            t_r = t_set - ts if t_set >= ts else math.nan
        inputs = {"e0": list(e0), "s0": float(Y["s"][i, 0])} | kw
        if d_eff is None:
            inputs["d_eff"] = "not measured: the loop has no output 'qdot' (plant acceleration)"
        measured = {"T_s": ts, "T_r": t_r, "T": t_set}
        if "T_max" in b:
            measured["T_max"] = t_set
        out.append(RunAnalysis(b, measured, inputs, {}))
    return out


_CONTROLLER_PARAMS = (
    "a1_hat",
    "a2_hat",
    "b_hat",
    "k",
    "beta",
    "alpha1",
    "alpha2",
    "alpha3",
    "alpha4",
    "eta1",
    "eta2",
    "r",
    "U",
    "U_c",
    "l1",
    "l2",
    "p1",
    "q1",
    "k1",
    "k2",
    "p2",
    "q2",
    "eta",
)


# --- observers ---------------------------------------------------------------------------


COMPARISON_STEP = 1e-2
"""Largest RK4 substep of :func:`comparison_4_28`, s. On the thesis case its result differs
from that of 1 ms substeps by less than 1e-7 (W is smooth; the audit's slack is 0.11)."""


def comparison_4_28(t, v0, p, n_sub: int | None = None) -> np.ndarray:
    r"""Solve W' = -eta0 W - eta2 W^alpha - c W^beta, W(0) = V(0), on ``t`` (RK4 substeps).

    By the comparison lemma, inequality 4.28 implies :math:`V(t) \le W(t)`; the thesis
    observer's audit checks that consequence on each run. Stepped with
    :func:`rovctl.engine.solvers.rk_step` (ODE4) for all runs at once, `n_sub` substeps per
    sample, W clipped at 0.

    Parameters
    ----------
    t : numpy.ndarray, shape (n_time,)
        Times, s.
    v0 : numpy.ndarray, shape (n,)
        Initial values :math:`V(0)` of the runs, >= 0.
    p : dict
        Observer parameters ``obs_eta0``, ``obs_eta2``, ``obs_eta3``, ``obs_alpha``,
        ``obs_beta``, ``obs_n`` (numbers or arrays of shape (n,)).
    n_sub : int, optional
        Substeps per sample; default the fewest that keep them within
        :data:`COMPARISON_STEP`.

    Returns
    -------
    numpy.ndarray, shape (n, n_time)
        :math:`W` at ``t``.
    """
    eta0, eta2, a, bb = p["obs_eta0"], p["obs_eta2"], p["obs_alpha"], p["obs_beta"]
    c = coef_4_28(p["obs_eta3"], p["obs_n"], bb)

    def f(tt, w, k):
        w = np.maximum(w, 0.0)
        k[...] = -eta0 * w - eta2 * w**a - c * w**bb

    if n_sub is None:
        spacing = float(np.max(np.diff(t))) if t.size > 1 else 0.0
        n_sub = max(1, math.ceil(spacing / COMPARISON_STEP - 1e-9))
    w = np.array(v0, dtype=float)
    out = np.empty((w.size, t.size))
    out[:, 0] = w
    K = np.empty((4, w.size))
    stage, tmp, new = np.empty_like(w), np.empty_like(w), np.empty_like(w)
    tl = t.tolist()
    for j in range(1, t.size):
        h = (tl[j] - tl[j - 1]) / n_sub
        for m in range(n_sub):
            t0 = tl[j - 1] + m * h
            f(t0, w, K[0])
            rk_step(f, t0, t0 + h, w, K, ODE4.tableau, stage, new, tmp)
            np.maximum(new, 0.0, out=w)
        out[:, j] = w
    return out


def analyze_thesis_observer(design, c: Chunk) -> list[RunAnalysis]:
    """Bounds of equation 4.10 for each run, with Assumptions 2 and 3 checked on the run.

    Parameters
    ----------
    design : AuditDesign
        Unused (the observer's parameters are in the chunk).
    c : Chunk
        The runs (roles ``x``, ``v``, ``x_hat``, ``v_hat``, ``d``).

    Returns
    -------
    list of RunAnalysis
        Records ``lemma_4_3``, ``lemma_4_1``, ``lemma_4_2``, ``lemma_4_3_substitute``;
        measured: the later settling of both estimation errors; ``extra`` holds the
        4.28 comparison.
    """
    t, Y = c.t, c.Y
    ex = Y["x_hat"] - Y["x"]  # estimation errors, estimate minus truth
    ev = Y["v_hat"] - Y["v"]
    vmax = np.abs(Y["v"]).max(axis=1)
    dmax = np.abs(Y["d"]).max(axis=1)
    t_set = np.maximum(_settle(t, ex, c.tol["x"]), _settle(t, ev, c.tol["v"]))
    vnow = np.abs(ex) + np.abs(ev)
    excess = (vnow - comparison_4_28(t, vnow[:, 0], c.params)).max(axis=1)
    slack = c.tol["x"] + c.tol["v"]
    out = []
    for i in range(c.n):
        kappa, gamma = c.param("obs_kappa", i), c.param("obs_gamma", i)
        b = observer_theorem_bounds(
            abs(float(ex[i, 0])),
            abs(float(ev[i, 0])),
            eta0=c.param("obs_eta0", i),
            eta2=c.param("obs_eta2", i),
            eta3=c.param("obs_eta3", i),
            alpha=c.param("obs_alpha", i),
            beta=c.param("obs_beta", i),
            n=int(c.param("obs_n", i)),
            warn=False,
        )
        b["lemma_4_3_substitute"] = b["lemma_4_3"].extra["substitute"]
        b = with_assumptions(b, vmax[i], dmax[i], kappa, gamma)
        inputs = {"ex0": float(ex[i, 0]), "ev0": float(ev[i, 0])}
        inputs |= {"max_abs_v": float(vmax[i]), "max_abs_d": float(dmax[i])}
        extra = {
            "comparison_4_28": {
                "max_excess": float(excess[i]),
                "holds": bool(excess[i] <= slack),
            }
        }
        out.append(RunAnalysis(b, dict.fromkeys(b, float(t_set[i])), inputs, extra))
    return out


def analyze_st_observer(design, c: Chunk) -> list[RunAnalysis]:
    """Return the super-twisting bound of each run, with :math:`|F| < f^+` checked on it.

    Parameters
    ----------
    design : AuditDesign
        Unused.
    c : Chunk
        The runs (roles ``x``, ``v``, ``x_hat``, ``v_hat``, ``d``; the plant's ``a1``).

    Returns
    -------
    list of RunAnalysis
        Records ``super_twisting`` (Moreno-Osorio's P) and ``super_twisting_opt`` (P
        optimised); measured: the later settling of both errors.
    """
    t, Y = c.t, c.Y
    e1 = Y["x_hat"] - Y["x"]  # estimate minus truth; the bound is symmetric in the sign
    e2 = Y["v_hat"] - Y["v"]
    a1 = c.plant["a1"]
    a1 = a1[:, None] if isinstance(a1, np.ndarray) and a1.ndim == 1 else a1
    # F = f(x, v) - f(x, v_hat) + d = a1 (v - v_hat) + d for the pitch model
    fmax = np.abs(-a1 * e2 + Y["d"]).max(axis=1)
    t_set = np.maximum(_settle(t, e1, c.tol["x"]), _settle(t, e2, c.tol["v"]))
    out = []
    for i in range(c.n):
        fp = c.param("st_f_plus", i)
        recs = _sta_records(float(e1[i, 0]), float(e2[i, 0]), c, i, "st_", fp)
        if fmax[i] > fp:
            recs = {
                k: r.with_failure(
                    f"|F| <= f_plus along the run (max |F| = {fmax[i]:.4g})",
                    name="max |F|",
                    value=float(fmax[i]),
                    relation="<=",
                    limit=fp,
                )
                for k, r in recs.items()
            }
        inputs = {"e10": float(e1[i, 0]), "e20": float(e2[i, 0]), "max_abs_F": float(fmax[i])}
        out.append(RunAnalysis(recs, dict.fromkeys(recs, float(t_set[i])), inputs, {}))
    return out


# --- reference systems -------------------------------------------------------------------


def analyze_sig_half(design, c: Chunk) -> list[RunAnalysis]:
    r"""Return Lemma 3.1 for :math:`\dot x = -k\,\mathrm{sig}^{1/2}(x)`, whose bound is exact."""
    out = []
    for i in range(c.n):
        k, x0 = c.param("k", i), float(c.Y["x"][i, 0])
        rec = lemma_3_1_bound(0.5 * x0 * x0, k * 2.0**0.75, 0.75, warn=False)
        ts = float(c.settle["x"][i])
        out.append(RunAnalysis({"lemma_3_1": rec}, {"lemma_3_1": ts}, {"x0": x0, "k": k}, {}))
    return out


def analyze_sta(design, c: Chunk) -> list[RunAnalysis]:
    """Return the super-twisting bound for the error system, sinusoidal perturbation."""
    out = []
    for i in range(c.n):
        e10, e20 = float(c.Y["e1"][i, 0]), float(c.Y["e2"][i, 0])
        recs = _sta_records(e10, e20, c, i, "", abs(c.param("f_plus", i)))
        ts = max(float(c.settle["e1"][i]), float(c.settle["e2"][i]))
        out.append(RunAnalysis(recs, dict.fromkeys(recs, ts), {"e10": e10, "e20": e20}, {}))
    return out


def _sta_records(e10: float, e20: float, c: Chunk, i: int, prefix: str, f_plus: float) -> dict:
    """Both super-twisting records of run ``i``: Moreno-Osorio's P, and P optimised."""
    kw = {"k1": c.param(prefix + "k1", i), "k2": c.param(prefix + "k2", i), "f_plus": f_plus}
    return {
        "super_twisting": super_twisting_bound(e10, e20, **kw, warn=False),
        "super_twisting_opt": super_twisting_optimized_bound(e10, e20, **kw, warn=False),
    }


ANALYZERS = {
    AuditKind.CONTROLLER: lambda spec, c: analyze_controller(spec.controller, c),
    AuditKind.THESIS_OBSERVER: analyze_thesis_observer,
    AuditKind.ST_OBSERVER: analyze_st_observer,
    AuditKind.SIG_HALF: analyze_sig_half,
    AuditKind.STA: analyze_sta,
}
"""Analysis by design kind (:data:`rovctl.studies.registry.KINDS`)."""


def error_signals(kind: str, Y: dict) -> dict[str, np.ndarray]:
    """Return the errors a design's convergence is judged on, each shape (n, n_time).

    Parameters
    ----------
    kind : str
        Design kind.
    Y : dict
        Series by role.

    Returns
    -------
    dict of str to numpy.ndarray
        The first entry is the primary error (its convergence is the audit's headline
        count): ``e1``, ``e2`` (controllers, super-twisting errors), ``x``, ``v``
        (observers: ``x_hat - x``, ``v_hat - v``) or ``x``. Each is classified on its
        own, so that one error's chattering floor cannot mask another's decay.
    """
    if kind in (AuditKind.CONTROLLER, AuditKind.STA):
        return {"e1": Y["e1"], "e2": Y["e2"]}
    if kind in (AuditKind.THESIS_OBSERVER, AuditKind.ST_OBSERVER):
        return {"x": Y["x_hat"] - Y["x"], "v": Y["v_hat"] - Y["v"]}
    return {"x": Y["x"]}


def error_envelope_signal(kind: str, Y: dict) -> np.ndarray:
    """Return the largest absolute error of :func:`error_signals`, shape (n, n_time).

    Parameters
    ----------
    kind : str
        Design kind.
    Y : dict
        Series by role.

    Returns
    -------
    numpy.ndarray
        ``max(|e1|, |e2|)`` (controllers, super-twisting errors), ``max(|x_hat - x|,
        |v_hat - v|)`` (observers) or ``|x|``: what an audit's envelope plot shows.
    """
    errs = list(error_signals(kind, Y).values())
    out = np.abs(errs[0])
    for e in errs[1:]:
        out = np.maximum(out, np.abs(e))
    return out


# --- simulating a chunk of runs ------------------------------------------------------


def kept_signals(spec: AuditDesign) -> tuple[list[str], list[str]]:
    """Return the signals an audit keeps: ``(outputs, rates)``."""
    names = list(dict.fromkeys(spec.signals.values()))
    outputs = [n for n in names if rated_signal(n) is None]
    return outputs, [rated_signal(n) for n in names if rated_signal(n) is not None]


def simulate_chunk(loop, spec, tf, step, decimate, x0, pdraw, tol, guard=None, backend=None):
    """Simulate one chunk of an audit's runs and read its roles' signals and settling times.

    Parameters
    ----------
    loop : control.InterconnectedSystem
        The audited loop.
    spec : rovctl.studies.registry.AuditDesign
        The design's roles, settling roles and kind.
    tf, step : float
        Horizon and step, s.
    decimate : int
        Keep every `decimate`-th sample of the series.
    x0, pdraw : dict
        Drawn initial states and parameters, arrays of shape (n_runs,).
    tol : dict of str to float
        Settling band of each settling role.
    guard : rovctl.engine.cost.CostGuard, optional
        The job's cost guard.
    backend : str, optional
        The engine (:func:`rovctl.simulate_batch`'s `backend`).

    Returns
    -------
    tuple
        ``(result, {role: series (n_runs, n_time)}, {role: settling times (n_runs,)})``.
    """
    sig = spec.signals
    outputs, rates = kept_signals(spec)
    res = run_batch(
        loop,
        tf,
        x0=x0 or None,
        params=pdraw or None,
        dt=step,
        outputs=outputs,
        rates=rates,
        decimate=decimate,
        errors=(),
        control=None,
        settling={sig[r]: tol[r] for r in spec.settle},
        at_settle=reaching_capture(spec),
        progress=False,
        validate=False,
        where="audit",
        guard=guard,
        backend=backend,
    )
    Y = {r: res.signal(name) for r, name in sig.items()}
    settle = {r: res.metrics[f"settle_{sig[r]}"] for r in spec.settle}
    return res, Y, settle


def reaching_capture(spec: AuditDesign) -> dict | None:
    """Return what a controller's bounds read at the reaching time: e1, e2 and s."""
    if spec.kind is not AuditKind.CONTROLLER:
        return None
    sig = spec.signals
    return {sig["s"]: [sig["e1"], sig["e2"], sig["s"]]}


def reaching_values(spec: AuditDesign, res) -> dict | None:
    """Return ``{'e1', 'e2', 's'}`` at the reaching time, per run, from the metrics."""
    at = reaching_capture(spec)
    if at is None:
        return None
    ((s, names),) = at.items()
    return {
        r: res.metrics[f"{y}_at_settle_{s}"] for r, y in zip(("e1", "e2", "s"), names, strict=True)
    }
