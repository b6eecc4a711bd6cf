r"""The observer case of section 5.3 and output feedback (section 6.2): loops and reproductions.

What the thesis leaves open is decided here once, with the reasons in the docs'
observers page:

* section 5.3 (eqs. 5.6, 5.7): horizon 20 s, ode4 with a 1 ms step (as the thesis),
  observer initial estimates :math:`\hat x(0) = \hat v(0) = 0` (not stated), the
  thesis observer run both with eq. 5.7's printed n = 2 (``thesis_observer``) and with
  n = 1, the number of DOF (``thesis_observer_n1``); the super-twisting observer with
  the perturbation bound :data:`ST_F_PLUS` and either Levant's gains
  (``super_twisting``) or gains satisfying the sufficient condition of Davila et al.
  (``super_twisting_theorem_gains``);
* output feedback: the observers on the thesis's controller case (eqs. 5.1, 5.2), the
  derivative designs' acceleration from Levant's differentiator of the velocity
  estimate (:func:`rovctl.output_feedback_loop`).

Every number the reproductions report is measured on the simulated response.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from ..analysis.bounds.observers import (
    observer_theorem_bounds,
    super_twisting_bound,
    super_twisting_optimized_bound,
    with_assumptions,
)
from ..analysis.metrics import chattering_index, iae, isv, itae, settling_time
from ..blocks.block import Block
from ..blocks.cases import (
    CASE_OBSERVERS,
    MODEL,
    OBSERVER_CASE_DT,
    OBSERVER_CASE_T_FINAL,
    OBSERVER_TOL,
    OF_OBSERVERS,
    THESIS_DT,
    THESIS_T_FINAL,
    case_observer,
    observer_case_loop,
    thesis_loop,
    thesis_output_feedback_loop,
)
from ..blocks.controllers.ntsmc import CONTROLLERS
from ..blocks.observers import super_twisting_conditions
from ..core import validation as V
from ..core.progress import progress_bar
from ..core.records import jsonable
from ..core.validation import SimulationError
from ..engine.parallel import in_order, workers_for
from ..engine.simulation import simulate

__all__ = [
    "reproduce_observer",
    "reproduce_output_feedback",
]


def _signal(resp, name):
    return resp.outputs[list(resp.output_labels).index(name)]


def _band(t, err, tol: float) -> dict:
    ts = settling_time(t, err, tol)
    tail = np.abs(err[t >= t[-1] / 2.0])
    return {
        "settled_at": None if not math.isfinite(ts) else float(ts),
        "tail_max_abs_error": float(tail.max()),
    }


def _thesis_bounds(obs: Block, ex0: float, ev0: float) -> dict:

    p = obs.params
    return observer_theorem_bounds(
        ex0,
        ev0,
        eta0=p["obs_eta0"],
        eta2=p["obs_eta2"],
        eta3=p["obs_eta3"],
        alpha=p["obs_alpha"],
        beta=p["obs_beta"],
        n=p["obs_n"],
        warn=False,
    )


def _st_bounds(obs: Block, e10: float, e20: float) -> dict:

    p = obs.params
    kw = {"k1": p["st_k1"], "k2": p["st_k2"], "f_plus": p["st_f_plus"], "warn": False}
    return {
        "super_twisting_bound": super_twisting_bound(e10, e20, **kw),
        "super_twisting_optimized_bound": super_twisting_optimized_bound(e10, e20, **kw),
    }


def reproduce_observer(
    observers: Sequence[str] = CASE_OBSERVERS,
    *,
    t_final: float = OBSERVER_CASE_T_FINAL,
    dt: float = OBSERVER_CASE_DT,
    solver: str = "ode4",
    tol: Mapping[str, float] | None = None,
    progress: bool | None = None,
    backend: str | None = None,
    tolerance: Mapping[str, float] | None = None,
) -> dict:
    r"""Run the section 5.3 observer case for each observer and measure its estimation errors.

    For each observer: the settling time of :math:`\tilde e_x = \hat x - x` and
    :math:`\tilde e_v = \hat v - v` into the tolerance band (the time after which the
    error stays inside it, :func:`rovctl.analysis.settling_time`; ``None`` = not settled), the
    largest :math:`|\tilde e|` over the last half of the run, and the theorem's
    finite-time bounds (eq. 4.10 for the thesis observer, from
    :func:`rovctl.observer_theorem_bounds`; the super-twisting Lyapunov bound of
    :func:`rovctl.analysis.super_twisting_bound`) for the initial errors of the run.
    Assumptions 2-4 (thesis observer) and the perturbation bound (super-twisting) are
    checked on the simulated signals.

    Parameters
    ----------
    observers : sequence of str, default :data:`CASE_OBSERVERS`
        Names accepted by :func:`case_observer`.
    t_final : float, default 20
        Horizon, s.
    dt : float, default 1e-3
        Step, s.
    solver : str, default 'ode4'
        Fixed-step solver name.
    tol : dict, optional
        ``{'x': rad, 'v': rad/s}`` bands; default :data:`OBSERVER_TOL`.
    progress : bool, optional
        Show a progress bar on stderr (default: when stderr is a terminal).
    backend : {'numpy', 'jax', 'auto'}, optional
        The engine of the runs (:func:`rovctl.simulate`'s, :func:`rovctl.simulate_batch`'s
        `backend`); default None: the configured default
        (``rovctl.config.defaults['backend']``, ``'auto'`` unless set): compiled where the
        loop compiles, else the python-control path or the NumPy batch engine.
    tolerance : dict, optional
        Deprecated alias of `tol`.

    Returns
    -------
    dict
        ``{observer: {'x': {'settled_at': float or None, 'tail_max_abs_error': float},
        'v': {...}, 'bounds_s': {...}, 'tol': {...}, 'checks': {...},
        'params': {...}, 'response': TimeResponseData}}``. ``x``, ``v`` and
        ``bounds_s`` are JSON-ready (non-finite numbers as ``None``).
    """
    tol = V.renamed("reproduce_observer", "tol", tol, "tolerance", tolerance)
    tol = dict(OBSERVER_TOL if tol is None else tol)
    out = {}
    bar = progress_bar(progress, len(observers), "observer case", "run")

    built = []  # in this thread: building a block sets the warnings filters for a moment
    for kind in observers:
        obs = case_observer(kind)
        built.append((obs, observer_case_loop(obs)))

    def run(job):
        return simulate(job[1], t_final, dt=dt, solver=solver, backend=backend)

    runs = in_order(run, built, workers_for(backend))
    for kind, (obs, _), resp in zip(observers, built, runs, strict=True):
        if bar is not None:
            bar.update()
        t = resp.time
        x, v = _signal(resp, "theta"), _signal(resp, "q")
        xh, vh = _signal(resp, "theta_hat"), _signal(resp, "q_hat")
        d = _signal(resp, "d")
        ex, ev = xh - x, vh - v
        entry = {"x": _band(t, ex, tol["x"]), "v": _band(t, ev, tol["v"])}
        p = obs.params
        if kind.startswith("thesis"):
            kappa, gamma = p["obs_kappa"], p["obs_gamma"]
            # the assumptions are checked on this run, as the audit does
            entry["bounds_s"] = jsonable(
                with_assumptions(
                    _thesis_bounds(obs, abs(ex[0]), abs(ev[0])),
                    np.abs(v).max(),
                    np.abs(d).max(),
                    kappa,
                    gamma,
                )
            )
            lip = np.abs(MODEL[0] * ev) - (p["obs_theta1"] + p["obs_theta2"] * np.abs(ev))
            checks = {
                "assumption_2": {
                    "kappa": kappa,
                    "max_norm_v": float(np.abs(v).max()),
                    "holds": bool(np.abs(v).max() <= kappa),
                    "fraction_of_time_violated": float(np.mean(np.abs(v) > kappa)),
                },
                "assumption_3": {
                    "gamma": gamma,
                    "max_norm_d": float(np.abs(d).max()),
                    "holds": bool(np.abs(d).max() <= gamma),
                    "fraction_of_time_violated": float(np.mean(np.abs(d) > gamma)),
                },
                "assumption_4": {
                    "theta1": p["obs_theta1"],
                    "theta2": p["obs_theta2"],
                    "max_excess": float(lip.max()),
                    "holds": bool(lip.max() <= 1e-12),
                },
            }
        else:
            entry["bounds_s"] = jsonable(_st_bounds(obs, -ex[0], -ev[0]))
            big_f = MODEL[0] * (v - vh) + d
            fp = p["st_f_plus"]
            checks = {
                "perturbation_bound": {
                    "f_plus": fp,
                    "max_abs_F": float(np.abs(big_f).max()),
                    "holds": bool(np.abs(big_f).max() < fp),
                },
                "vhat_within_2_sup_v": bool(np.abs(vh).max() <= 2 * np.abs(v).max()),
                "gain_condition": dict(super_twisting_conditions(p["st_k1"], p["st_k2"], fp)),
            }
        entry.update(
            {
                "tol": dict(tol),
                "checks": jsonable(checks),
                "params": jsonable(dict(p)),
                "response": resp,
            }
        )
        out[kind] = entry
    if bar is not None:
        bar.close()
    return out


def _criteria(resp) -> dict:
    t = resp.time
    e1 = _signal(resp, "theta") - _signal(resp, "theta_d")
    e2 = _signal(resp, "q") - _signal(resp, "q_d")  # the true rate error
    u = _signal(resp, "u")
    return {
        "IAE_e1": float(iae(t, e1)),
        "IAE_e2": float(iae(t, e2)),
        "ITAE_e1": float(itae(t, e1)),
        "ITAE_e2": float(itae(t, e2)),
        "ISV": float(isv(t, u)),
        "chattering": chattering_index(t, u).as_dict(),
    }


def reproduce_output_feedback(
    designs: Sequence[str] = ("NTSMC1", "NTSMC2", "ANTSMC1", "ANTSMC2"),
    observers: Sequence[str] = OF_OBSERVERS,
    *,
    t_final: float | None = None,
    dt: float | None = None,
    solver: str = "ode4",
    state_feedback: Mapping | None = None,
    progress: bool | None = None,
    backend: str | None = None,
) -> dict:
    r"""Run each controller with each observer on the thesis case; compare with state feedback.

    IAE and ITAE of the *true* tracking errors :math:`e_1 = x_1 - x_{1d}`,
    :math:`e_2 = x_2 - x_{2d}` (the plant's rate, not the estimate the controller sees),
    ISV of u (eqs. 5.3-5.5, trapezoidal rule) and the chattering index of u
    (:func:`rovctl.chattering_index`), for the output-feedback loop
    (:func:`thesis_output_feedback_loop`) beside the state-feedback loop
    (:func:`rovctl.blocks.thesis_loop`, derivative designs reading the plant's
    acceleration). A loop whose state becomes non-finite is reported, with the time, as
    ``{'diverged_at': t, 'error': message}``.

    Parameters
    ----------
    designs : sequence of str, default all four
        Controllers.
    observers : sequence of str, default ('thesis_observer', 'super_twisting')
        Names for :func:`rovctl.blocks.cases.output_feedback_observer`.
    t_final : float, optional
        Horizon, s; default the thesis's 20 s.
    dt : float, optional
        Step, s; default 1e-3.
    solver : str, default 'ode4'
        Fixed-step solver name.
    state_feedback : mapping, optional
        Results of :func:`rovctl.studies.reproduce_table_5_1` to reuse (their responses
        give the state-feedback numbers); computed when omitted.
    progress : bool, optional
        Show a progress bar on stderr (default: when stderr is a terminal).
    backend : {'numpy', 'jax', 'auto'}, optional
        The engine of the runs (:func:`rovctl.simulate`'s, :func:`rovctl.simulate_batch`'s
        `backend`); default None: the configured default
        (``rovctl.config.defaults['backend']``, ``'auto'`` unless set): compiled where the
        loop compiles, else the python-control path or the NumPy batch engine.

    Returns
    -------
    dict
        ``{design: {'state_feedback': {...}, observer: {...}}}``; each entry has
        ``IAE_e1``, ``IAE_e2``, ``ITAE_e1``, ``ITAE_e2``, ``ISV`` and ``chattering``
        (a dict), or ``diverged_at`` and ``error``.
    """
    tf = THESIS_T_FINAL if t_final is None else t_final
    step = THESIS_DT if dt is None else dt
    out = {}
    for design in designs:
        if str(design).lower() not in CONTROLLERS:
            raise ValueError(f"design must be one of {sorted(CONTROLLERS)}, got {design!r}")
    jobs = []  # (design, None: state feedback | observer kind)
    for design in designs:
        reuse = state_feedback.get(design.upper()) if state_feedback else None
        if reuse is None or tf != THESIS_T_FINAL or step != THESIS_DT:
            jobs.append((design, None))
        jobs += [(design, kind) for kind in observers]
    bar = progress_bar(progress, len(jobs), "output feedback", "run")  # Table 5.1's reused

    # the loops built in this thread (building a block sets the warnings filters for a
    # moment, process-wide); the threads only simulate
    loops = [
        (
            kind,
            thesis_loop(d.upper())
            if kind is None
            else thesis_output_feedback_loop(d.upper(), kind),
        )
        for d, kind in jobs
    ]

    def run(job):
        kind, loop = job
        try:
            return simulate(loop, tf, dt=step, solver=solver, backend=backend)
        except SimulationError as exc:
            if kind is None:
                raise
            return exc

    done = {}
    for job, resp in zip(jobs, in_order(run, loops, workers_for(backend)), strict=True):
        done[job] = resp
        if bar is not None:  # as each result arrives, in order
            bar.update()
    for design in designs:
        key = design.upper()
        row = {}
        if (design, None) in done:
            row["state_feedback"] = _criteria(done[(design, None)])
        else:  # Table 5.1's run, reused
            row["state_feedback"] = _criteria(state_feedback[key]["response"])
        for kind in observers:
            resp = done[(design, kind)]
            if isinstance(resp, SimulationError):
                row[kind] = {"diverged_at": resp.time, "error": str(resp)}
            else:
                row[kind] = _criteria(resp)
        out[key] = row
    if bar is not None:
        bar.close()
    return out


# Deprecated module attributes (documented under their former names).
__getattr__ = V.deprecated_attributes(
    __name__, {"OBSERVER_TOLERANCE": ("OBSERVER_TOL", OBSERVER_TOL)}
)
