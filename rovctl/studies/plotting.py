"""Figures (the only module that imports matplotlib).

Figures are built on :class:`matplotlib.figure.Figure` directly, without pyplot, so they
render headless (no display, no backend selection needed).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import control as ct
import numpy as np
from matplotlib.figure import Figure

from .digital import METRICS

__all__ = [
    "FIGURES_5_1_TO_5_5",
    "FIGURES_5_9_5_10",
    "plot_audit",
    "plot_bluerov2",
    "plot_digital",
    "plot_figures_5_1_to_5_5",
    "plot_figures_5_9_5_10",
    "plot_response",
    "plot_tuning",
    "save_figures",
]

FIGURES_5_1_TO_5_5 = {
    "figure_5_1": ("theta", "theta_d", "State variable x1 (pitch angle)", "x1 [rad]"),
    "figure_5_2": ("q", "q_d", "State variable x2 (pitch rate)", "x2 [rad/s]"),
    "figure_5_3": ("u", None, "Control inputs", "u"),
    "figure_5_4": ("e1", None, "Tracking error e1", "e1 [rad]"),
    "figure_5_5": ("e2", None, "Tracking error e2", "e2 [rad/s]"),
}
"""Figure name -> (signal, reference signal or None, title, y label), as in the thesis."""


def _signal(resp: ct.TimeResponseData, name: str):
    labels = list(resp.output_labels)
    if name not in labels:
        raise ValueError(f"signal {name!r} is not an output of the response; have {labels}")
    return resp.outputs[labels.index(name)]


def plot_figures_5_1_to_5_5(
    responses: Mapping[str, ct.TimeResponseData],
) -> dict[str, Figure]:
    """Draw the thesis's Figures 5.1-5.5 from simulated tracking loops.

    Parameters
    ----------
    responses : mapping of str to control.TimeResponseData
        Design name -> response of its tracking loop (outputs ``theta``, ``q``, ``u``,
        ``e1``, ``e2``, ``theta_d``, ``q_d``), e.g. from
        :func:`rovctl.studies.reproduce_table_5_1`.

    Returns
    -------
    dict of str to matplotlib.figure.Figure
        Keys ``figure_5_1`` ... ``figure_5_5``.
    """
    figs = {}
    for key, (sig, ref, title, ylabel) in FIGURES_5_1_TO_5_5.items():
        if key == "figure_5_3" and responses:
            figs[key] = _control_inputs(responses, sig, title, ylabel)
            continue
        fig = Figure(figsize=(7.0, 3.6), layout="constrained")
        ax = fig.add_subplot()
        for design, resp in responses.items():
            ax.plot(resp.time, _signal(resp, sig), lw=1.0, label=design)
        if ref is not None and responses:
            first = next(iter(responses.values()))
            ax.plot(first.time, _signal(first, ref), "k--", lw=0.8, label="reference")
        ax.set(title=f"{title} ({key.replace('figure_', 'Fig. ').replace('_', '.')})")
        ax.set(xlabel="t [s]", ylabel=ylabel)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
        figs[key] = fig
    return figs


CHATTER_WINDOW = (10.0, 10.2)
"""The window of Figure 5.3's zoomed panels, s: 0.2 s at mid-run, 200 steps at 1 ms."""


def _control_inputs(responses, sig: str, title: str, ylabel: str) -> Figure:
    """Figure 5.3: one row per design, the whole run and a zoom on CHATTER_WINDOW.

    Drawn on one axis the four inputs overlap (their ranges differ tenfold at the start)
    and NTSMC1's chattering, which the thesis's text points to, cannot be seen.
    """
    n = len(responses)
    fig = Figure(figsize=(9.0, 1.9 * n + 0.6), layout="constrained")
    axes = fig.subplots(n, 2, squeeze=False, sharex="col", width_ratios=(2.2, 1.0))
    lo, hi = CHATTER_WINDOW
    for row, (design, resp) in zip(axes, responses.items(), strict=True):
        t, u = resp.time, _signal(resp, sig)
        row[0].plot(t, u, lw=0.8, color="C0")
        row[0].axvspan(lo, hi, color="C1", alpha=0.25, lw=0)
        row[0].set(ylabel=f"{design}\n{ylabel}")
        inside = (t >= lo) & (t <= hi)
        row[1].plot(t[inside], u[inside], lw=0.8, color="C1", marker=".", ms=2)
        row[1].set(xlim=(lo, hi))
        for ax in row:
            ax.grid(True, alpha=0.3)
    axes[0, 0].set_title(f"{title} (Fig. 5.3)")
    axes[0, 1].set_title(f"zoom: {lo:g}-{hi:g} s")
    axes[-1, 0].set(xlabel="t [s]")
    axes[-1, 1].set(xlabel="t [s]")
    return fig


FIGURES_5_9_5_10 = {
    "figure_5_9": ("theta", "theta_hat", "x1 (pitch angle) and its estimates", "x1 [rad]"),
    "figure_5_10": ("q", "q_hat", "x2 (pitch rate) and its estimates", "x2 [rad/s]"),
}
"""Figure name -> (true signal, estimate, title, y label) of the observer case (section 5.3)."""


def plot_figures_5_9_5_10(
    responses: Mapping[str, ct.TimeResponseData],
) -> dict[str, Figure]:
    """Draw the thesis's Figures 5.9 and 5.10: true and estimated pitch angle and rate.

    Each figure has the true signal and every observer's estimate (top panel) and the
    estimation errors on a logarithmic scale (bottom panel), where convergence to
    zero, or its absence, is visible.

    Parameters
    ----------
    responses : mapping of str to control.TimeResponseData
        Observer name -> response of the section 5.3 loop (outputs ``theta``, ``q``,
        ``theta_hat``, ``q_hat``), e.g. from
        :func:`rovctl.studies.reproduce_observer`.

    Returns
    -------
    dict of str to matplotlib.figure.Figure
        Keys ``figure_5_9`` and ``figure_5_10``.
    """
    figs = {}
    for key, (true, est, title, ylabel) in FIGURES_5_9_5_10.items():
        fig = Figure(figsize=(7.0, 5.4), layout="constrained")
        top, bottom = fig.subplots(2, 1, sharex=True)
        first = True
        for obs, resp in responses.items():
            y = _signal(resp, true)
            if first:
                top.plot(resp.time, y, "k", lw=1.4, label="system (5.6)")
                first = False
            yh = _signal(resp, est)
            top.plot(resp.time, yh, "--", lw=0.9, label=obs)
            err = abs(yh - y)
            bottom.semilogy(resp.time, err + 1e-16, lw=0.8, label=obs)
        number = key.replace("figure_", "Fig. ").replace("_", ".")
        top.set(title=f"{title} ({number})", ylabel=ylabel)
        bottom.set(xlabel="t [s]", ylabel=f"|{est} - {true}|")
        for ax in (top, bottom):
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=7)
        figs[key] = fig
    return figs


def plot_response(resp: ct.TimeResponseData, signals=("theta", "u", "e1", "e2")) -> Figure:
    """Plot chosen output signals of a response, one panel each.

    Parameters
    ----------
    resp : control.TimeResponseData
        A simulated response.
    signals : sequence of str, default ('theta', 'u', 'e1', 'e2')
        Output names to plot.

    Returns
    -------
    matplotlib.figure.Figure
        The figure, one row per signal.
    """
    fig = Figure(figsize=(7.0, 1.8 * len(signals)), layout="constrained")
    axes = fig.subplots(len(signals), 1, sharex=True, squeeze=False)[:, 0]
    for ax, name in zip(axes, signals, strict=True):
        ax.plot(resp.time, _signal(resp, name), lw=1.0)
        ax.set_ylabel(name)
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("t [s]")
    return fig


def plot_audit(result, max_envelopes: int = 200) -> dict[str, Figure]:
    r"""Draw an audit's measured-vs-bound scatter and its error envelopes (log scales).

    Parameters
    ----------
    result : rovctl.AuditResult
        The result of :func:`rovctl.audit`.
    max_envelopes : int, default 200
        At most this many runs' envelopes are drawn (the first ones), >= 1.

    Returns
    -------
    dict of str to matplotlib.figure.Figure
        ``audit_<design>_scatter``: one panel per bound, measured settling time against
        the bound (filled: the bound's hypotheses hold; open: the printed formula where
        they do not), log-log with the line measured = bound, runs that never settled at
        the top edge; ``audit_<design>_envelopes``: :math:`\max_{\tau \ge t}|e(\tau)|`
        of each run's classified error on a log scale, coloured by convergence type.
    """
    import math

    import numpy as np

    if int(max_envelopes) < 1:
        raise ValueError(f"max_envelopes must be >= 1, got {max_envelopes!r}")
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    runs = [r for r in result.runs if r.get("finite")]
    keys = list(result.summary["bounds"])
    ctrl = result.summary.get("controller")
    what = result.design
    if ctrl and ctrl["design"] != result.design:
        what = f"{ctrl['design'].upper()} ({ctrl['block']} of {result.design})"
    elif ctrl:
        what = ctrl["design"].upper()
    figs = {}
    fig = Figure(figsize=(4.2 * len(keys), 4.4), layout="constrained")
    fig.suptitle(f"Bounds against measured settling, {what}")
    axes = fig.subplots(1, len(keys), squeeze=False)[0]
    for ax, key in zip(axes, keys, strict=True):
        pts = {True: ([], []), False: ([], [])}
        for r in runs:
            b = r["bounds"][key]
            v = b["value"] if b["applicable"] else b["evaluates_to"]
            if v is None or not math.isfinite(v) or v <= 0:
                continue
            pts[bool(b["applicable"])][0].append(v)
            pts[bool(b["applicable"])][1].append(r["measured"][key])
        allv = [x for xs, _ in pts.values() for x in xs]
        allm = [m for _, ms in pts.values() for m in ms if math.isfinite(m) and m > 0]
        top = max([*allm, *allv, 1.0]) * 2.0
        for applicable, (xs, ms) in pts.items():
            if not xs:
                continue
            ys = np.array([m if math.isfinite(m) and m > 0 else top for m in ms])
            ax.scatter(
                xs,
                ys,
                s=10,
                facecolors="C0" if applicable else "none",
                edgecolors="C0" if applicable else "C3",
                label="bound (hypotheses hold)" if applicable else "formula (not applicable)",
            )
        if allv:
            lo = min([*allv, *allm]) / 2.0
            ax.plot([lo, top], [lo, top], "k--", lw=0.8, label="measured = bound")
            ax.axhline(top, color="0.5", lw=0.6, ls=":")
            ax.set(xscale="log", yscale="log", xlim=(lo, top), ylim=(lo, top * 1.3))
            ax.set_aspect("equal", adjustable="box")
            for axis in (ax.xaxis, ax.yaxis):  # 1-2-5 labels in plain numbers, no overlap
                axis.set_major_locator(LogLocator(base=10.0, subs=(1.0, 2.0, 5.0), numticks=12))
                axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
                axis.set_minor_formatter(NullFormatter())
            ax.legend(fontsize=7, loc="upper left")
        ax.set(title=key, xlabel="bound [s]", ylabel="measured settling [s]")
        ax.grid(True, alpha=0.3, which="both")
    figs[f"audit_{result.design}_scatter"] = fig

    fig = Figure(figsize=(8.0, 4.4), layout="constrained")
    ax = fig.add_subplot()
    colors = {"finite-time": "C2", "exponential": "C0", "polynomial": "C1"}
    seen = set()
    t = result.time
    for r, row in list(zip(result.runs, result.envelopes, strict=True))[: int(max_envelopes)]:
        if not r.get("finite"):
            continue
        env = np.maximum.accumulate(np.abs(row)[::-1])[::-1]
        kind = r["convergence"]["kind"]
        ax.semilogy(
            t,
            np.maximum(env, 1e-300),
            lw=0.6,
            alpha=0.6,
            color=colors.get(kind, "C7"),
            label=None if kind in seen else kind,
        )
        seen.add(kind)
    ax.set(
        title=f"Error envelopes, {what}",
        xlabel="t [s]",
        ylabel="max over later times of |error|",
    )
    ax.grid(True, alpha=0.3, which="both")
    if seen:
        ax.legend(fontsize=8)
    figs[f"audit_{result.design}_envelopes"] = fig
    return figs


def plot_digital(result: Mapping) -> dict[str, Figure]:
    """Draw the digital study: responses at two sample rates, each metric against Ts.

    Parameters
    ----------
    result : dict
        The result of :func:`rovctl.studies.digital_study` (its ``"series"`` for the
        responses).

    Returns
    -------
    dict of str to matplotlib.figure.Figure
        ``digital_responses``: tracking error :math:`|e_1|` (log scale) and control input
        :math:`u` (rows; its axis spans what the designs do after the first second) of
        every design in the ``ideal`` variant at the kept sample times (columns);
        ``digital_<metric>``: each metric of :data:`rovctl.studies.digital.METRICS`
        against :math:`T_s` on log-log axes (points that are not finite and positive left
        out), one panel per variant, one line per design.
    """
    import math

    figs: dict[str, Figure] = {}
    series = result.get("series") or {}
    rates = sorted({ts for by_ts in series.values() for ts in by_ts})
    if rates:
        fig = Figure(figsize=(5.0 * len(rates), 6.0), layout="constrained")
        axes = fig.subplots(2, len(rates), sharex=True, squeeze=False)
        for c, ts in enumerate(rates):
            late = 0.0
            for d, by_ts in series.items():
                if ts in by_ts:
                    run = by_ts[ts]
                    t, e1, u = run["time"], np.abs(run["e1"]), run["u"]
                    axes[0, c].plot(t, np.where(e1 > 0, e1, np.nan), lw=0.7, label=d)
                    axes[1, c].plot(t, u, lw=0.6, label=d)
                    tail = np.abs(u[t >= 1.0])
                    if tail.size and np.all(np.isfinite(tail)) and np.max(tail) < 1e3:
                        late = max(late, float(np.max(tail)))
            axes[0, c].set_title(f"Ts = {ts * 1e3:g} ms (ideal)")
            axes[0, c].set_yscale("log")
            axes[0, c].set_ylabel("|e1| [rad]")
            if late > 0:  # the initial transients (the PID's 156) would hide the rest
                axes[1, c].set_ylim(-1.2 * late, 1.2 * late)
            axes[1, c].set_ylabel("u")
            axes[1, c].set_xlabel("t [s]")
            for ax in axes[:, c]:
                ax.grid(True, alpha=0.3)
        axes[0, 0].legend(fontsize=7, ncol=2)
        figs["digital_responses"] = fig
    ts = [1e3 * t for t in result["settings"]["Ts"]]
    variants = list(result["settings"]["variants"])

    for metric in METRICS:
        fig = Figure(figsize=(3.2 * len(variants), 3.4), layout="constrained")
        axes = fig.subplots(1, len(variants), sharey=True, squeeze=False)[0]
        drawn = False
        for ax, v in zip(axes, variants, strict=True):
            for d, by_variant in result["runs"].items():
                y = [r[metric] for r in by_variant[v]]
                ok = [val is not None and math.isfinite(val) and val > 0 for val in y]
                drawn |= any(ok)
                ax.plot(
                    [t for t, k in zip(ts, ok, strict=True) if k],
                    [val for val, k in zip(y, ok, strict=True) if k],
                    marker="o",
                    ms=3,
                    lw=1.0,
                    label=d,
                )
            ax.set_xscale("log")
            ax.set_title(v)
            ax.set_xlabel("Ts [ms]")
            ax.grid(True, alpha=0.3, which="both")
        if drawn:
            axes[0].set_yscale("log")
        axes[0].set_ylabel(metric)
        axes[0].legend(fontsize=6, ncol=2)
        figs[f"digital_{metric}"] = fig
    return figs


def plot_tuning(result) -> dict[str, Figure]:
    """Draw the convergence of a tuning: best objective and violation per generation.

    Parameters
    ----------
    result : rovctl.TuneResult
        From :func:`rovctl.tune`.

    Returns
    -------
    dict of str to matplotlib.figure.Figure
        ``{'tuning_convergence': fig}``: the best feasible objective so far against the
        generation (top; none while no member is feasible), the smallest total
        constraint violation so far and the feasible share of each generation (bottom).
    """
    hist = result.history
    gen = [h["generation"] for h in hist]
    fig = Figure(figsize=(7.0, 5.0), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    best = [h["best_objective"] for h in hist]
    pts = [(g, b) for g, b in zip(gen, best, strict=True) if b is not None]
    if pts:
        top.plot(*zip(*pts, strict=True), "o-", ms=3, lw=1.2, label="tuned (best so far)")
    else:
        top.text(0.5, 0.5, "no feasible member", transform=top.transAxes, ha="center")
    base = getattr(result, "baseline", None)
    if base is not None and math.isfinite(base["tuning"]["objective"] or math.inf):
        top.axhline(base["tuning"]["objective"], color="k", ls="--", lw=0.8, label="baseline")
    q = "worst case" if result.quantile is None else f"quantile {result.quantile:g}"
    top.set(ylabel=f"{result.objective} ({q})", title=f"Tuning {result.design}")
    top.grid(True, alpha=0.3)
    top.legend(fontsize=8)
    share = [h["feasible"] / h["evaluated"] for h in hist]
    bottom.plot(gen, share, "o-", ms=3, color="C2", lw=1.0, label="feasible share")
    bottom.set(xlabel="generation", ylabel="feasible members", ylim=(-0.05, 1.05))
    bottom.xaxis.get_major_locator().set_params(integer=True)
    bottom.grid(True, alpha=0.3)
    viol = [(g, h["best_violation"]) for g, h in zip(gen, hist, strict=True)]
    viol = [(g, v) for g, v in viol if v > 0.0]
    if viol:  # before the first feasible member: the least violation so far
        twin = bottom.twinx()
        twin.semilogy(*zip(*viol, strict=True), "s-", ms=3, lw=1.0, color="C3")
        twin.set_ylabel("least total violation", color="C3")
    return {"tuning_convergence": fig}


_DOF_LABELS = ("x [m]", "y [m]", "z [m]", "roll [deg]", "pitch [deg]", "yaw [deg]")


def plot_bluerov2(
    result: Mapping,
    *,
    scenarios: tuple[str, ...] | None = None,
    variants: tuple[str, ...] | None = None,
) -> dict[str, Figure]:
    r"""Draw the BlueROV2 study: the 3-D paths, the per-DOF errors, the thruster forces.

    Parameters
    ----------
    result : dict
        The result of :func:`rovctl.studies.reproduce_bluerov2` with its
        ``"series"``.
    scenarios, variants : tuple of str, optional
        Which of the result's scenarios and variants; default all.

    Returns
    -------
    dict of str to matplotlib.figure.Figure
        Per variant and scenario: ``bluerov2_<variant>_<scenario>_path`` (the vehicle's
        path of every design in 3-D, NED with depth down, and the reference dashed),
        ``..._errors`` (:math:`e = \eta - \eta_d` per DOF against time, angles in
        degrees) and ``..._thrusters`` (the eight thrusters' forces, one panel each, every
        design; the limits dotted).

    Raises
    ------
    ValueError
        If the result holds no time series (``keep_series=False``).
    """
    series = result.get("series")
    if not series:
        raise ValueError("the result holds no time series: run with keep_series=True")
    f_max = result["settings"]["f_max"]
    figs: dict[str, Figure] = {}
    for v, by_scenario in series.items():
        if variants is not None and v not in variants:
            continue
        for s, by_design in by_scenario.items():
            if (scenarios is not None and s not in scenarios) or not by_design:
                continue
            key = f"bluerov2_{v}_{s}"
            title = f"{s} ({v})"
            fig = Figure(figsize=(6.5, 5.5), layout="constrained")
            ax = fig.add_subplot(projection="3d")
            first = next(iter(by_design.values()))
            for d, rec in by_design.items():
                ax.plot(rec["eta"][0], rec["eta"][1], rec["eta"][2], lw=1.0, label=d)
            ref = first["eta_d"]
            ax.plot(ref[0], ref[1], ref[2], "k--", lw=0.9, label="reference")
            ax.set(xlabel="x (north) [m]", ylabel="y (east) [m]", zlabel="z (down) [m]")
            ax.invert_zaxis()
            ax.set_title(f"BlueROV2 Heavy path: {title}")
            ax.legend(fontsize=7)
            figs[f"{key}_path"] = fig
            fig = Figure(figsize=(9.0, 6.0), layout="constrained")
            axes = fig.subplots(3, 2, sharex=True).T.reshape(-1)
            for d, rec in by_design.items():
                e = rec["eta"] - rec["eta_d"]
                for i, a in enumerate(axes):
                    a.plot(rec["time"], e[i] if i < 3 else np.degrees(e[i]), lw=0.8, label=d)
            for i, a in enumerate(axes):
                a.set_ylabel(f"e {_DOF_LABELS[i]}")
                a.grid(True, alpha=0.3)
            for a in (axes[2], axes[5]):
                a.set_xlabel("t [s]")
            axes[0].legend(fontsize=7, ncol=2)
            fig.suptitle(f"Tracking errors per DOF: {title}")
            figs[f"{key}_errors"] = fig
            fig = Figure(figsize=(9.0, 7.0), layout="constrained")
            axes = fig.subplots(4, 2, sharex=True, sharey=True).T.reshape(-1)
            for d, rec in by_design.items():
                for i, a in enumerate(axes[: rec["f"].shape[0]]):
                    a.plot(rec["time"], rec["f"][i], lw=0.6, label=d)
            for i, a in enumerate(axes):
                a.axhline(f_max, color="k", ls=":", lw=0.7)
                a.axhline(-f_max, color="k", ls=":", lw=0.7)
                a.set_ylabel(f"f{i + 1} [N]")
                a.grid(True, alpha=0.3)
            for a in (axes[3], axes[7]):
                a.set_xlabel("t [s]")
            axes[0].legend(fontsize=6, ncol=2)
            fig.suptitle(f"Thruster forces (T1-T4 horizontal, T5-T8 vertical): {title}")
            figs[f"{key}_thrusters"] = fig
    return figs


def save_figures(figures: Mapping[str, Figure], directory: str | Path) -> list[Path]:
    """Write figures as PNG files named after their keys.

    Parameters
    ----------
    figures : mapping of str to matplotlib.figure.Figure
        Name -> figure.
    directory : str or pathlib.Path
        Output folder, created if missing.

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, fig in figures.items():
        path = out / f"{name}.png"
        fig.savefig(path, dpi=110)
        paths.append(path)
    return paths
