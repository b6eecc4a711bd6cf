"""Plain-text reports of bounds and audits (what ``rovctl bounds`` and ``rovctl audit`` print)."""

from __future__ import annotations

import math
from collections.abc import Mapping

__all__ = ["format_audit", "format_bounds_report", "format_bounds_table"]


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


def format_audit(result, max_runs: int = 10) -> str:
    """Return the plain-text report of an audit: overall table and the first runs.

    Parameters
    ----------
    result : rovctl.AuditResult
        The audit.
    max_runs : int, default 10
        Number of per-run rows to print.

    Returns
    -------
    str
        The report.
    """
    s = result.summary
    lines = [
        f"Audit of {result.design}: {s['n_runs']} runs (seed {s['seed']}), "
        f"t_final {s['t_final']:g} s, dt {s['dt']:g} s, bands {s['tol']}",
        f"ranges: {s['ranges']}",
        "",
        f"{'bound':<22}{'applies':>8}{'decided':>8}{'holds':>8}{'median':>10}{'worst':>10}"
        f"  | {'formula only':>12}{'decided':>8}{'holds':>8}{'worst':>10}",
    ]
    for key, b in s["bounds"].items():
        lines.append(
            f"{key:<22}{b['applicable_runs']:>8d}{b['decided_runs']:>8d}"
            f"{_pct(b['holds_share']):>8}{_num(b['median_ratio']):>10}"
            f"{_num(b['worst_ratio']):>10}"
            f"  | {b['formula_evaluated_runs']:>12d}{b['formula_decided_runs']:>8d}"
            f"{_pct(b['formula_holds_share']):>8}{_num(b['formula_worst_ratio']):>10}"
            + ("  LOOSE: the bound is 1000x the measured time or more" if b["loose"] else "")
        )
    lines.append(
        "applies: runs whose hypotheses hold; decided: settled, or not settled with the "
        "bound inside the horizon; holds: measured <= bound; median, worst: measured / "
        "bound (tightness)"
    )
    lines.append("")
    for name, cnt in s["convergence_counts_by_error"].items():
        counts = ", ".join(f"{k}: {v}" for k, v in cnt.items() if v)
        lines.append(f"convergence of {name}: {counts}")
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
    for r in result.runs[:max_runs]:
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
        lines += [f"    {c['status']}: {c['text']}" for c in rec["conditions"]]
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
