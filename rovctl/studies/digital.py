r"""What survives sampling: every design on the thesis case as a computer runs it.

:func:`digital_study` (``rovctl reproduce digital``) runs each design of
:data:`rovctl.studies.comparison.COMPARED_DESIGNS` -- the thesis's four, NTSMC1-FT, TOISM, FTSMC
and the
baselines -- on the thesis case (eqs. 5.1-5.2, 20 s, plant integrated by RK4 at 1 ms
between samples) in a :func:`rovctl.sampled_loop` at each sample time of
:data:`DIGITAL_TS` (the controller advanced by forward Euler once per sample), in the
variants of :data:`VARIANTS`:

- ``ideal``: no saturation, no noise, no delay;
- ``saturation``: :math:`|u| \le` :data:`U_MAX`;
- ``noise``: white measurement noise of standard deviation :data:`THETA_NOISE` on the
  pitch angle and :data:`Q_NOISE` on the pitch rate (seed :data:`NOISE_SEED`);
- ``delay``: one sample of computation delay;
- ``combined``: all three at once.

NTSMC2 and ANTSMC2 read the pitch acceleration; sampled, they read the backward
difference of the measured rate (``sampled_loop(..., qdot='difference')``).

The PID's anti-windup is told the actuator limit in the saturated variants (it is built
with ``u_max=U_MAX`` there, as an engineer would); the other designs have no such input.

The runs go through the batch engine (:func:`rovctl.simulate_batch`): per design and
sample time one batch holds ``ideal``, ``saturation`` and ``noise`` (the same loop with
per-run saturation limits and noise levels; a limit of :data:`NO_LIMIT` and a noise of 0
reproduce the ideal loop exactly) and one the two delayed variants (the PID: one batch
per delay and limit). Each design's loops are built from the same controller, plant and
disturbance objects at every sample time, so on the compiled engine (``backend='jax'``)
the loops of a design and delay share one program, the sample time an input of it
(:class:`rovctl.engine.compiled_sampled.SampledStructure`), and ``COMPILED_WORKERS``
batches are compiled and run at once, from threads.

The result, also the JSON of ``rovctl reproduce digital --format json`` (non-finite
numbers as null, no time series)::

    {"settings": {"Ts": [s, ...], "variants": [...], "t_final", "dt", "u_max",
                  "theta_noise", "q_noise", "noise_seed", "steady_window",
                  "settle_band"},
     "runs": {design: {variant: [one dict per Ts: {"IAE_e1", "ITAE_e1", "ISV",
              "TV_per_s", "steady_e1", "settle_e1", "peak_u",
              "bounds": null | {"T_s" | "T": {"value", "measured", "applicable",
                                               "holds"}}}]}},
     "slopes": {design: {variant: {"all": p, "small": p}}},
     "seconds": wall time}

Each run gives IAE and ITAE of :math:`e_1`, ISV, the total variation of :math:`u` per
second, the steady tracking error (the largest :math:`|e_1|` over the last
:data:`STEADY_WINDOW` seconds), the settling time of :math:`e_1` into
1e-2 rad (``rovctl.studies.comparison.SETTLE_BAND``), the largest :math:`|u|` and, for the
controller
designs, each bound of :func:`rovctl.bounds_report` on the sampled response beside its
measure. :func:`steady_error_slopes` fits the steady error against :math:`T_s` on
log-log axes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import control as ct
import numpy as np

from ..blocks.cases import THESIS_X0, case_loop
from ..blocks.controllers.catalog import controller_factories
from ..blocks.plants import rov_pitch_plant
from ..blocks.signals import state_disturbance
from ..core import validation as V
from ..core.config import resolve_backend
from ..core.progress import progress_bar
from ..engine.batch import simulate_batch
from ..engine.parallel import in_order, workers_for
from ..engine.sampled import sampled_loop
from .audits.compare import bound_holds, bounds_report
from .comparison import COMPARED_DESIGNS, SETTLE_BAND, design_factories

__all__ = [
    "COMPILED_WORKERS",
    "DIGITAL_TS",
    "METRICS",
    "NOISE_SEED",
    "NO_LIMIT",
    "Q_NOISE",
    "STEADY_WINDOW",
    "THETA_NOISE",
    "U_MAX",
    "VARIANTS",
    "digital_study",
    "format_digital",
    "steady_error_slopes",
]

DIGITAL_TS = (1e-3, 2e-3, 5e-3, 1e-2, 2e-2, 5e-2)
"""Sample times of the study, s."""

VARIANTS = ("ideal", "saturation", "noise", "delay", "combined")
"""The hardware variants (see the module)."""

U_MAX = 10.0
r"""Actuator limit of the ``saturation`` and ``combined`` variants, :math:`|u| \le 10`.

Above what tracking the reference needs (the sliding-mode designs and the baselines on
s = e2 + c e1 stay below :math:`|u| = 8.7` on this case up to Ts = 20 ms, so their
saturated runs equal the ideal ones there), below the unsaturated peaks of TOISM (18.7),
the LQR loop (13.3) and the PID (156)."""

NO_LIMIT = 1e12
"""The saturation limit of the unsaturated runs of a batch (never reached)."""

THETA_NOISE = 1e-3
"""Pitch-angle measurement noise, standard deviation, rad (white at the sample rate)."""

Q_NOISE = 5e-3
"""Pitch-rate measurement noise, standard deviation, rad/s (white at the sample rate)."""

NOISE_SEED = 0
"""Seed of the angle noise (the rate's: seed + 1)."""

STEADY_WINDOW = 5.0
r"""The steady tracking error is the largest :math:`|e_1|` over the last this many seconds, s."""

METRICS = ("IAE_e1", "ITAE_e1", "ISV", "TV_per_s", "steady_e1", "settle_e1", "peak_u")
"""The per-run metrics, in the order of :func:`format_digital`."""

_BOUND_MEASURE = {"T_s": "reaching_time_s", "T": "T"}

_KEPT = ("theta", "q", "qdot", "qdot_d", "e1", "e2", "s", "u_r", "h_hat", "u")
"""The signals kept as time series: the metrics' and :func:`rovctl.bounds_report`'s."""


def _variant_runs(variants, aware: bool = False):
    """Split the variants into batches ``(delay, limit known, names, params)``.

    One batch per delay; with ``aware`` (a controller whose anti-windup takes the
    actuator limit, the PID's ``u_max``) the saturated variants get batches of their own,
    their controller built with ``u_max=U_MAX``.
    """
    table = {
        "ideal": (0, NO_LIMIT, 0.0),
        "saturation": (0, U_MAX, 0.0),
        "noise": (0, NO_LIMIT, 1.0),
        "delay": (1, NO_LIMIT, 0.0),
        "combined": (1, U_MAX, 1.0),
    }
    groups: dict[tuple, list] = {}
    for v in variants:
        delay, lim = table[v][:2]
        groups.setdefault((delay, aware and lim == U_MAX), []).append(v)
    out = []
    for (delay, knows), names in groups.items():
        lim = np.array([table[v][1] for v in names])
        on = np.array([table[v][2] for v in names])
        params = {
            "saturation.u_max": lim,
            "noise.noise_std": on * THETA_NOISE,
            "noise_q.noise_std": on * Q_NOISE,
        }
        out.append((delay, knows, names, params))
    return out


def _bounds(report: dict, t_final: float) -> dict:
    """Return each bound of a bounds report: value, measure, applicable, holds."""
    out = {}
    for key, rec in report["bounds"].items():
        measure = _BOUND_MEASURE.get(key)
        if measure is None:
            continue
        m = report["measured"].get(measure)
        m = math.inf if m is None else float(m)
        value = rec.get("value")
        applicable = bool(rec.get("applicable"))
        out[key] = {
            "value": value,
            "measured": m,
            "applicable": applicable,
            "holds": bound_holds(m, value, t_final) if applicable else None,
        }
    return out


def _run_metrics(time, series: dict, metrics: dict, i: int, t_final: float) -> dict:
    e1 = series["e1"][i]
    tail = time >= t_final - STEADY_WINDOW - 1e-9
    return {
        "IAE_e1": float(metrics["IAE_e1"][i]),
        "ITAE_e1": float(metrics["ITAE_e1"][i]),
        "ISV": float(metrics["ISV"][i]),
        "TV_per_s": float(metrics["total_variation_rate"][i]),
        "steady_e1": float(np.max(np.abs(e1[tail]))),
        "settle_e1": float(metrics["settle_e1"][i]),
        "peak_u": float(metrics["peak_u"][i]),
    }


def digital_study(
    designs: Sequence[str] = COMPARED_DESIGNS,
    Ts: Sequence[float] = DIGITAL_TS,
    *,
    variants: Sequence[str] = VARIANTS,
    t_final: float = 20.0,
    dt: float = 1e-3,
    figure_ts: Sequence[float] | None = None,
    progress: bool | None = None,
    backend: str | None = None,
) -> dict:
    """Run every design at every sample time in every variant (see the module).

    Parameters
    ----------
    designs : sequence of str, default :data:`rovctl.studies.comparison.COMPARED_DESIGNS`
        Which designs.
    Ts : sequence of float, default :data:`DIGITAL_TS`
        Sample times, s; each > 0 and a whole multiple of `dt`.
    variants : sequence of str, default :data:`VARIANTS`
        Which variants, from :data:`VARIANTS`.
    t_final : float, default 20
        Horizon, s; > :data:`STEADY_WINDOW`.
    dt : float, default 1e-3
        Integration step of the plant between samples, s; > 0.
    figure_ts : sequence of float, optional
        Sample times (among `Ts`) whose ``ideal`` time series of ``e1`` and ``u`` are
        kept for the figures; default the smallest and the fourth smallest (1 and
        10 ms), or every one when fewer.
    progress : bool, optional
        Progress bar on stderr (default: when stderr is a terminal).
    backend : {'numpy', 'jax', 'auto'}, optional
        The batch engine (:func:`rovctl.simulate_batch`'s `backend`); default None: the
        configured default (``rovctl.config.defaults['backend']``, ``'auto'`` unless
        set): every sampled loop compiled (:mod:`rovctl.engine.compiled`, the optional
        extra) where it compiles, else the NumPy batch engine.

    Returns
    -------
    dict
        ``{"settings": {...}, "runs": {design: {variant: [metrics per Ts]}}, "slopes":
        steady_error_slopes(...), "series": {design: {Ts: {"time", "e1", "u"}}},
        "seconds": wall time}``. Each metrics dict holds :data:`METRICS` (times in s,
        ``inf`` when not settled) and ``"bounds"``: for the controller designs
        ``{"T_s" | "T": {"value", "measured", "applicable", "holds"}}`` (``holds`` None
        when not applicable or undecidable within the horizon), None for the
        baselines. ``"settings"`` records the sample times, variants, ``u_max``, noise
        levels, horizon and step.

    Raises
    ------
    ValueError
        For an unknown design or variant, an empty list, a bad horizon, step or
        sample time (not a whole multiple of `dt`).
    """
    import time as _time

    table = design_factories()
    controllers = controller_factories()
    designs = [V.one_of("design", d, tuple(table)) for d in designs]
    variants = [V.one_of("variant", v, VARIANTS) for v in variants]
    sample_times = [V.positive("Ts", v) for v in Ts]
    for what, seq in (("designs", designs), ("Ts", sample_times), ("variants", variants)):
        if not seq:
            raise ValueError(f"{what} must not be empty")
    t_final = V.positive("t_final", t_final)
    if t_final <= STEADY_WINDOW:
        raise ValueError(f"t_final must be > {STEADY_WINDOW:g} s, got {t_final!r}")
    dt = V.positive("dt", dt)
    backend = resolve_backend(backend)
    for v in sample_times:
        k = round(v / dt)
        if k < 1 or not math.isclose(v / dt, k, rel_tol=1e-9):
            raise ValueError(f"Ts = {v:g} s must be a whole multiple of dt = {dt:g} s")
    if figure_ts is None:
        ordered = sorted(sample_times)
        figure_ts = ordered if len(ordered) < 4 else [ordered[0], ordered[3]]
    figure_ts = [float(v) for v in figure_ts]
    start = _time.perf_counter()
    runs: dict = {}
    series: dict = {}
    bar = progress_bar(progress, len(designs) * len(sample_times), "digital", "design x Ts")
    jobs = []  # one batch each: (design, Ts index, Ts, variant names, the bounds' loop)
    loops = []
    for d in designs:
        make = table[d]
        probe = make()
        qdot = "difference" if "qdot" in probe.input_labels else None
        continuous = case_loop(make()) if d in controllers else None
        runs[d] = {v: [None] * len(sample_times) for v in variants}
        # the same systems at every sample time: one compiled program for all of them
        plant = rov_pitch_plant(0.6, 3.0, 2.0, x0=THESIS_X0)
        wind = state_disturbance(0.1, 0.1)
        built = {False: probe}
        for j, ts in enumerate(sample_times):
            for delay, knows, names, params in _variant_runs(variants, "u_max" in probe.params):
                if knows not in built:
                    built[knows] = make(u_max=U_MAX)
                loop = sampled_loop(
                    built[knows],
                    plant,
                    ts,
                    disturbance=wind,
                    dt=dt,
                    u_max=U_MAX,
                    delay=delay,
                    noise_std=THETA_NOISE,
                    q_noise_std=Q_NOISE,
                    noise_seed=NOISE_SEED,
                    qdot=qdot,
                )
                jobs.append((d, j, ts, names, continuous))
                loops.append((loop, names, params))

    def batch(job):
        loop, names, params = job
        return simulate_batch(
            loop,
            t_final,
            n_runs=len(names),
            params=params,
            outputs=[y for y in _KEPT if y in loop.output_labels],
            settling={"e1": SETTLE_BAND},
            progress=False,
            backend=backend,
        )

    try:
        for k, res in enumerate(in_order(batch, loops, _workers(backend))):
            d, j, ts, names, continuous = jobs[k]
            sig = {name: res.signal(name) for name in ("e1", "u")}
            for i, v in enumerate(names):
                m = _run_metrics(res.time, sig, res.metrics, i, t_final)
                m["bounds"] = None
                if continuous is not None:
                    resp = ct.TimeResponseData(
                        res.time,
                        res.outputs[i],
                        output_labels=res.output_labels,
                        issiso=False,
                    )
                    rep = bounds_report(continuous, response=resp, warn=False)
                    m["bounds"] = _bounds(rep, t_final)
                runs[d][v][j] = m
                if v == "ideal" and any(math.isclose(ts, f) for f in figure_ts):
                    series.setdefault(d, {})[ts] = {
                        "time": res.time,
                        "e1": sig["e1"][i].copy(),
                        "u": sig["u"][i].copy(),
                    }
            last = k + 1 == len(jobs) or jobs[k + 1][:2] != (d, j)
            if bar is not None and last:  # one (design, Ts): every variant of it is done
                bar.update()
    finally:
        if bar is not None:
            bar.close()
    result = {
        "settings": {
            "Ts": sample_times,
            "variants": variants,
            "t_final": t_final,
            "dt": dt,
            "u_max": U_MAX,
            "theta_noise": THETA_NOISE,
            "q_noise": Q_NOISE,
            "noise_seed": NOISE_SEED,
            "steady_window": STEADY_WINDOW,
            "settle_band": SETTLE_BAND,
        },
        "runs": runs,
    }
    result["slopes"] = steady_error_slopes(result)
    result["series"] = series
    result["seconds"] = _time.perf_counter() - start
    return result


COMPILED_WORKERS: int | None = None
"""Batches run at once on the compiled engine (None: one per core this process may use).

The batches of a design and delay share a compiled program (the sample time is an input
of it); compiling and running one releases the interpreter, so the batches are compiled
and run on every core, from threads, while the NumPy engine runs them one after the
other."""


def _workers(backend: str | None) -> int:
    """Return how many batches run at once: one with NumPy, one per core when compiled."""
    return workers_for(backend, COMPILED_WORKERS)


def steady_error_slopes(result: dict, *, max_ts: float | None = None) -> dict:
    r"""Fit the steady error against the sample time on log-log axes.

    For each design and variant, the least-squares slope :math:`p` of
    :math:`\log e_{ss}` against :math:`\log T_s` (:math:`e_{ss} \propto T_s^p`; first-order
    sliding's accuracy is :math:`O(T_s)`, :math:`p = 1`, second-order sliding's
    :math:`O(T_s^2)`), over the sample times with a finite positive steady error.

    Parameters
    ----------
    result : dict
        As returned by :func:`digital_study` (``"settings"`` and ``"runs"`` are used).
    max_ts : float, optional
        Use only the sample times up to this one, s; default all.

    Returns
    -------
    dict
        ``{design: {variant: {"all": slope, "small": slope over Ts <= 10 ms}}}`` (or
        only ``"all"`` with `max_ts`, over those); None where fewer than two points.
    """
    ts = np.asarray(result["settings"]["Ts"], dtype=float)

    def fit(err, upto):
        err = np.asarray(err, dtype=float)
        ok = np.isfinite(err) & (err > 0) & (ts <= upto * (1 + 1e-9))
        if ok.sum() < 2:
            return None
        return float(np.polyfit(np.log(ts[ok]), np.log(err[ok]), 1)[0])

    out: dict = {}
    for d, by_variant in result["runs"].items():
        out[d] = {}
        for v, rows in by_variant.items():
            err = [r["steady_e1"] for r in rows]
            if max_ts is None:
                out[d][v] = {"all": fit(err, math.inf), "small": fit(err, 1e-2)}
            else:
                out[d][v] = {"all": fit(err, max_ts)}
    return out


def format_digital(
    result: dict, *, metrics: Sequence[str] = ("IAE_e1", "TV_per_s", "steady_e1")
) -> str:
    """Return :func:`digital_study`'s result as a text table.

    Parameters
    ----------
    result : dict
        As returned by :func:`digital_study`.
    metrics : sequence of str, default ('IAE_e1', 'TV_per_s', 'steady_e1')
        Which metrics (of :data:`METRICS`), one block of rows each.

    Returns
    -------
    str
        Per metric, one line per design and variant with the value at each sample time,
        then the log-log slopes of the steady error and the bounds that no longer hold.
    """
    st = result["settings"]
    ts = st["Ts"]
    head = f"{'design':<15}{'variant':<11}" + "".join(f"{f'{t * 1e3:g} ms':>11}" for t in ts)
    lines = []
    for metric in metrics:
        lines += [f"{metric}:", head]
        for d, by_variant in result["runs"].items():
            for v, rows in by_variant.items():
                cells = "".join(f"{_cell(r[metric]):>11}" for r in rows)
                lines.append(f"{d:<15}{v:<11}{cells}")
        lines.append("")
    lines.append("log-log slope of the steady error vs Ts (all Ts / Ts <= 10 ms):")
    for d, by_variant in result["slopes"].items():
        parts = [
            f"{v} {_cell(s['all'], 2)} / {_cell(s.get('small'), 2)}" for v, s in by_variant.items()
        ]
        lines.append(f"{d:<15}" + "; ".join(parts))
    broken = []
    for d, by_variant in result["runs"].items():
        for v, rows in by_variant.items():
            for t, r in zip(ts, rows, strict=True):
                for key, b in (r.get("bounds") or {}).items():
                    if b["applicable"] and b["holds"] is False:
                        broken.append(f"{d} {v} {t * 1e3:g} ms {key}")
    lines.append("")
    lines.append("applicable bounds that fail: " + (", ".join(broken) if broken else "none"))
    lines.append(
        f"steady_e1: max |e1| over the last {st['steady_window']:g} s; settle into "
        f"{st['settle_band']:g} rad; saturation |u| <= {st['u_max']:g}; noise "
        f"{st['theta_noise']:g} rad, {st['q_noise']:g} rad/s; delay one sample"
    )
    return "\n".join(lines)


def _cell(v, digits: int = 4) -> str:
    if v is None:
        return "-"
    if not math.isfinite(v):
        return "never" if v > 0 else "-"
    return f"{v:.{digits}g}"
