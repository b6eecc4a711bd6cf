r"""The vehicle audit: the designs' bounds per DOF on the 6-DOF BlueROV2, over many runs.

:func:`vehicle_audit` draws N station-keeping runs of the BlueROV2 Heavy (a random pose
to return from, a current, a model error of the controller's computed torque), simulates
them with the batch engine (:func:`rovctl.simulate_batch`), and for every run and DOF
evaluates the design's bounds with that run's measured quantities
(``rovctl.analysis.vehicle.dof_bounds``, the rule of
:func:`rovctl.analysis.vehicle_bounds`): the lumped disturbance :math:`d_i = \ddot\eta_i -
a_i` that the model error and the current make (its sup and the sup of its rate), the
reaching time of :math:`s_i`, the errors there, and the settling time of :math:`e_{1,i}`.
A bound applies on a run when its hypotheses hold there (:math:`\sup|d_i|` below the
design's margin, no thruster at its limit, the DOF controllable); an applicable bound
*holds* when the measured time is within it. A bound that does not apply is counted as
such, with the failed condition and the measured quantity.

The audit's rules are the 1-DOF audit's (:func:`rovctl.audit`): the draws
(:func:`rovctl.studies.audits.draws.draw_runs`, one seed, made up front), the journal and
``resume`` (:mod:`rovctl.core.journal`), the progress bar and the cost guard
(:mod:`rovctl.engine.cost`), the settling times and the state at reaching on the full
grid (the batch's streaming metrics).
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..analysis.vehicle import dof_bounds
from ..blocks.vehicles import (
    COORDINATES,
    DOF_NAMES,
    VEHICLE_DESIGNS,
    VON_BENZON_2022,
    ThrusterAllocation,
    vehicle_controller,
    vehicle_loop,
)
from ..core import validation as V
from ..core.config import resolve_backend
from ..core.journal import array_digest, identity, open_journal, package_versions
from ..core.progress import progress_bar
from ..core.records import Exportable, jsonable
from ..engine.batch import run_batch
from ..engine.compiled import engine_for
from ..engine.cost import CostGuard, check_max_seconds
from ..engine.inputs import ExternalInputs
from ..engine.plan import loop_plan
from ..engine.settings import check_horizon
from .audits.chunks import journaled_chunks
from .audits.compare import bound_holds
from .audits.draws import check_ranges, draw_runs
from .vehicle_gains import audit_gains

__all__ = ["VEHICLE_AUDIT_RANGES", "VehicleAuditResult", "vehicle_audit"]


def _around(key: str, share: float) -> tuple[float, float]:
    v = VON_BENZON_2022[key]
    return (v * (1.0 - share), v * (1.0 + share))


VEHICLE_AUDIT_RANGES: dict[str, tuple[float, float]] = {
    # the pose to return from (m, rad)
    "vehicle_x": (-1.0, 1.0),
    "vehicle_y": (-1.0, 1.0),
    "vehicle_z": (-0.5, 0.5),
    "vehicle_phi": (-0.3, 0.3),
    "vehicle_theta": (-0.3, 0.3),
    "vehicle_psi": (-0.6, 0.6),
    # the current, m/s NED
    "vehicle.Vc_N": (-0.05, 0.05),
    "vehicle.Vc_E": (-0.05, 0.05),
    # the controller's model error: +-5 % mass and inertia, +-20 % damping
    "controller.m_hat": _around("m", 0.05),
    "controller.Ix_hat": _around("Ix", 0.05),
    "controller.Iy_hat": _around("Iy", 0.05),
    "controller.Iz_hat": _around("Iz", 0.05),
    "controller.Dq_u_hat": _around("Dq_u", 0.2),
    "controller.Dq_v_hat": _around("Dq_v", 0.2),
    "controller.Dq_w_hat": _around("Dq_w", 0.2),
}
"""The default draws of :func:`vehicle_audit` (uniform): pose, current and model error."""

_DT = 5e-3
_TOL = 1e-2


@dataclass
class VehicleAuditResult(Exportable):
    r"""Result of :func:`vehicle_audit`.

    Attributes
    ----------
    design : str
        The audited design.
    summary : dict
        ``bounds``: per DOF (``'surge'`` ...) and bound (``'T_s'``, ``'T_r'``, ``'T'``,
        ``'T_max'``): ``applicable_runs``, ``decided_runs``, ``holds_share`` (of the
        decided applicable runs), ``worst_ratio`` (largest measured/bound),
        ``not_applicable_runs`` and ``not_applicable`` (per failed condition: runs and
        the largest measured quantity over its limit); ``d_sup_max`` per DOF (the
        largest measured :math:`\sup|d_i|`); ``lost_dofs``; the ranges, seed, horizon,
        step, bands; ``nonfinite`` (the runs that went non-finite, with the time: no
        bound is evaluated on them); ``resumed_chunks``.
    runs : list of dict
        Per run: ``drawn`` values, ``finite``, and per DOF the
        :meth:`rovctl.analysis.DofBounds.as_dict` record.
    """

    design: str
    summary: dict
    runs: list

    @property
    def n_runs(self) -> int:
        """Number of runs."""
        return len(self.runs)

    def as_dict(self) -> dict:
        """Return summary and runs as strict-JSON-ready data (non-finite -> None)."""
        return jsonable({"design": self.design, "summary": self.summary, "runs": self.runs})

    def table(self) -> list[dict]:
        """Return one row per DOF and bound: applicable runs, holds share, worst ratio.

        Returns
        -------
        list of dict
            Keys ``dof``, ``bound``, ``applicable_runs``, ``holds_share``,
            ``worst_ratio``, ``not_applicable_runs``, ``why_not`` (the failed
            conditions by name, with the largest measured value).
        """
        rows = []
        for dof, per in self.summary["bounds"].items():
            for key, s in per.items():
                why = {n: v["max_value"] for n, v in s["not_applicable"].items()}
                rows.append({"dof": dof, "bound": key, **{k: s[k] for k in _ROW}, "why_not": why})
        return rows

    def format_text(self) -> str:
        """Return the table as plain text.

        Returns
        -------
        str
        """
        head = f"vehicle audit of {self.design}: {self.summary['n_runs']} runs"
        lines = [head, f"{'dof':7} {'bound':6} {'appl.':>6} {'holds':>6} {'worst':>7} {'n/a':>5}"]
        for r in self.table():
            share = "-" if r["holds_share"] is None else f"{r['holds_share']:.3f}"
            worst = "-" if r["worst_ratio"] is None else f"{r['worst_ratio']:.3f}"
            why = ", ".join(
                f"{k}: max {v:.3g}" if v is not None and math.isfinite(v) else k
                for k, v in r["why_not"].items()
            )
            lines.append(
                f"{r['dof']:7} {r['bound']:6} {r['applicable_runs']:6d} {share:>6} "
                f"{worst:>7} {r['not_applicable_runs']:5d}  {why}"
            )
        for r in self.summary["nonfinite"]:
            lines.append(f"run {r['run']} went non-finite at t = {r['time']:.4g} s")
        if self.summary["lost_dofs"]:
            lines.append(f"lost DOFs (bounds not applicable): {self.summary['lost_dofs']}")
        return "\n".join(lines)


_ROW = ("applicable_runs", "holds_share", "worst_ratio", "not_applicable_runs")


def _measured(key: str, rec: dict) -> float | None:
    """Return the measured time a bound is compared with (:meth:`DofBounds.holds`' rule)."""

    def t(v):  # a time not reached is inf (None in the JSON form)
        return math.inf if v is None else v

    if key == "T_s":
        return t(rec["reaching"])
    if key == "T_r":
        return t(rec["settling"]) - t(rec["reaching"])
    return t(rec["settling"])


def _summarize(runs: list, tf: float) -> dict:
    out = {}
    for dof in DOF_NAMES:
        per: dict = {}
        for r in runs:
            if not r["finite"]:
                continue
            rec = r["dofs"][dof]
            for key, b in rec["bounds_raw"].items():
                s = per.setdefault(
                    key,
                    {"holds": [], "ratios": [], "applicable_runs": 0, "na": {}, "n_na": 0},
                )
                if b["applicable"]:
                    s["applicable_runs"] += 1
                    m = _measured(key, rec)
                    m = math.inf if math.isnan(m) else m
                    held = bound_holds(m, b["value"], tf)
                    if held is not None:
                        s["holds"].append(held)
                        s["ratios"].append(m / b["value"] if b["value"] > 0 else math.inf)
                    continue
                s["n_na"] += 1
                for c in b["failed"]:
                    name = c["name"] or c["text"]
                    e = s["na"].setdefault(name, {"runs": 0, "max_value": -math.inf})
                    e["runs"] += 1
                    if c["value"] is not None:
                        e["max_value"] = max(e["max_value"], c["value"])
        out[dof] = {
            key: {
                "applicable_runs": s["applicable_runs"],
                "decided_runs": len(s["holds"]),
                "holds_share": sum(s["holds"]) / len(s["holds"]) if s["holds"] else None,
                "worst_ratio": max(s["ratios"]) if s["ratios"] else None,
                "not_applicable_runs": s["n_na"],
                "not_applicable": s["na"],
            }
            for key, s in per.items()
        }
    return out


def _signals(design) -> list[str]:
    names = []
    if design.law_output == "a":  # the residual d = eta'' - a (the PID has none)
        names = [f"{c}ddot" for c in COORDINATES] + [f"a_{c}" for c in COORDINATES]
    for role in design.outputs:
        names += [f"{role}_{c}" for c in COORDINATES]
    return names


def vehicle_audit(
    design: str,
    n_runs: int = 1000,
    seed: int = 0,
    *,
    ranges: Mapping[str, tuple[float, float]] | None = None,
    gains: str | Mapping[str, float | Sequence[float]] | None = None,
    allocation: ThrusterAllocation | None = None,
    t_final: float = 30.0,
    dt: float = _DT,
    tol: float = _TOL,
    s_tol: float | None = None,
    decimate: int = 4,
    chunk_size: int = 1000,
    progress: bool | None = None,
    out: str | os.PathLike | None = None,
    resume: bool = False,
    max_seconds: float | None = None,
    backend: str | None = "numpy",
) -> VehicleAuditResult:
    r"""Audit a design's per-DOF bounds on the BlueROV2 Heavy over N station-keeping runs.

    Each run starts from a drawn pose and holds the origin (NED, level, heading north)
    under a drawn current with the controller's model drawn around the vehicle's
    (:data:`VEHICLE_AUDIT_RANGES`); the design's bounds are evaluated per DOF with the
    run's measured lumped disturbance (module text).

    Parameters
    ----------
    design : {'ntsmc1', 'ntsmc2', 'antsmc1', 'antsmc2', 'ftsmc', 'lqr', 'pid'}
        The per-DOF law (:func:`rovctl.blocks.vehicles.vehicle_controller`). LQR and PID
        have no finite-time bound: their runs are simulated and reported without bounds.
    n_runs : int, default 1000
        Number of runs, >= 1.
    seed : int, default 0
        Seed of ``numpy.random.default_rng``, >= 0 (draws made once, up front).
    ranges : dict of str to (low, high), optional
        Draws replacing the defaults of the same key (state labels ``vehicle_x`` ...,
        parameters ``vehicle.Vc_N``, ``controller.m_hat``, ...); low <= high.
    gains : mapping or 'margin', optional
        The design's per-DOF gains (:func:`rovctl.blocks.vehicles.vehicle_controller`);
        default the 1-DOF design's (the thesis's). ``'margin'`` (NTSMC1, NTSMC2, FTSMC):
        :data:`rovctl.studies.vehicle_gains.VEHICLE_AUDIT_GAINS`, switching gains set to
        cover these ranges' disturbance with a margin, so that the disturbance
        hypotheses can hold (:mod:`rovctl.studies.vehicle_gains`).
    allocation : ThrusterAllocation, optional
        Thrusters with their limits (and failures) between the controller and the
        vehicle, with the T200 lag; default none: the wrench acts directly. A run with a
        thruster at its limit
        (:meth:`rovctl.blocks.ThrusterAllocation.saturated_share`: each thruster against
        its own box, a failed one never) voids every bound of that run; a DOF the failures
        leave uncontrollable (``allocation.lost_dofs``) has no applicable bound.
    t_final : float, default 30
        Horizon, s.
    dt : float, default 5e-3
        Step of the fixed-step solver (ode4), s.
    tol : float, default 1e-2
        Band of :math:`e_1` (m or rad) and of :math:`s` for settling and reaching; > 0.
    s_tol : float, optional
        Band of :math:`s` for reaching alone, > 0; default `tol`. The sampled
        :math:`\mathrm{sgn}` term holds :math:`s` in a layer of about
        :math:`\eta_i\,dt/2` (docs: the audit with margin gains), which a band narrower
        than it never sees :math:`s` enter.
    decimate : int, default 4
        Keep every `decimate`-th sample for :math:`\sup|d|`, :math:`\sup|\dot d|` and
        the adaptive gains (the settling and reaching times use the full grid); >= 1.
    chunk_size : int, default 1000
        Runs per batch, >= 1 (memory: about 30 signals x t_final/(dt decimate) samples
        x 8 bytes per run).
    progress : bool, optional
        Show a progress bar on stderr; default only when stderr is a terminal.
    out : str or path-like, optional
        Journal file; each chunk's runs are appended as it finishes
        (:mod:`rovctl.core.journal`, as :func:`rovctl.audit`).
    resume : bool, default False
        Continue the journal `out`, reading its chunks back instead of simulating them.
    max_seconds : float, optional
        Limit of the estimated wall time, s (:func:`rovctl.engine.cost.check_max_seconds`;
        default one hour).
    backend : {'numpy', 'jax', 'auto'} or None, default 'numpy'
        The engine of the runs (:func:`rovctl.simulate_batch`'s `backend`; None: the
        configured default). NumPy by default: the vehicle loop compiles, but its program
        takes long to compile, and 1000 FTSMC runs (30 s, 5 ms) measured 51.4 s wall on
        the NumPy engine against 71.7 s compiled, compilation included (the same table).

    Returns
    -------
    VehicleAuditResult
        ``summary['bounds'][dof][bound]`` and the per-run records; ``format_text()``.

    Raises
    ------
    ValueError
        For an unknown design, gains the design refuses, ``n_runs < 1``, bad ranges,
        horizons or bands, a journal of another audit, or an audit estimated to take
        longer than `max_seconds`.

    Examples
    --------
    >>> from rovctl.studies import vehicle_audit
    >>> res = vehicle_audit("ftsmc", n_runs=2, seed=1, t_final=0.5, dt=1e-2)
    >>> sorted(res.summary["bounds"]["surge"]), res.summary["n_finite"]
    (['T', 'T_max', 'T_r', 'T_s'], 2)
    """
    key = V.one_of("design", str(design).lower(), list(VEHICLE_DESIGNS))
    n = V.integer("n_runs", n_runs, minimum=1)
    seed = V.integer("seed", seed, minimum=0)
    decimate = V.integer("decimate", decimate, minimum=1)
    chunk_size = V.integer("chunk_size", chunk_size, minimum=1)
    tol = V.positive("tol", tol)
    s_tol = tol if s_tol is None else V.positive("s_tol", s_tol)
    limit = check_max_seconds(max_seconds)
    tf, step = check_horizon(t_final, dt)
    if round(tf / step) // decimate < 2:
        raise ValueError(
            f"decimate = {decimate} keeps fewer than 3 samples of t_final = {tf:g} s at "
            f"dt = {step:g} s (lower decimate or lengthen t_final)"
        )
    if allocation is not None and not isinstance(allocation, ThrusterAllocation):
        raise TypeError(f"allocation must be a ThrusterAllocation, got {allocation!r}")
    base = check_ranges(VEHICLE_AUDIT_RANGES)
    given = check_ranges(ranges) if ranges is not None else {}
    ctrl = vehicle_controller(key, gains=audit_gains(key, gains), warn=False)
    d = ctrl.design
    names = _signals(d)
    if allocation is not None:
        names += [f"f{i + 1}_c" for i in range(allocation.matrix.shape[1])]
    loop = vehicle_loop(ctrl, allocation=allocation, outputs=names)
    plan = loop_plan(loop)
    where, rng_used, drawn = draw_runs(plan, base, given, n, seed)
    x0 = {where[k][1]: v for k, v in drawn.items() if where[k][0] == "x0"}
    pdraw = {where[k][1]: v for k, v in drawn.items() if where[k][0] == "param"}
    plan.resolve_params(pdraw or None, batch=True, where="ranges")  # every draw, once
    lost = () if allocation is None else tuple(allocation.lost_dofs)
    backend = resolve_backend(backend)
    ext = ExternalInputs(plan.input_labels, 0.0, None)
    engine = engine_for(backend, plan, ext, "vehicle_audit", (), _at_settle(d))
    fingerprint = {
        "design": key,
        "backend": backend,
        "gains": identity(dict(ctrl.params)),
        "allocation": None
        if allocation is None
        else identity(
            {
                "matrix": allocation.matrix.tolist(),
                "f_min": allocation.f_min.tolist(),
                "f_max": allocation.f_max.tolist(),
                "failed": allocation.failed.tolist(),
            }
        ),
        "n_runs": n,
        "seed": seed,
        "chunk_size": chunk_size,
        "ranges": identity(rng_used),
        "draws": array_digest(drawn),
        "tol": tol,
        "s_tol": s_tol,
        "t_final": tf,
        "dt": step,
        "decimate": decimate,
        "versions": package_versions(),
    }
    setup = (loop, d, ctrl.params, allocation, lost, tf, step, decimate, (tol, s_tol), engine)
    with open_journal(out, resume=resume, kind="vehicle_audit", fingerprint=fingerprint) as jl:
        resumed = len(jl.records)
        bar = progress_bar(progress, n, "vehicle audit", "run")
        try:
            records = list(
                journaled_chunks(
                    jl,
                    n,
                    chunk_size,
                    simulate=lambda sl, guard: _simulate(setup, sl, x0, pdraw, guard),
                    analyse=lambda sl, res: _chunk(setup, sl, res, drawn),
                    guard=lambda rounds: CostGuard(
                        limit, "vehicle_audit", n_runs=n, rounds=rounds, bar=bar
                    ),
                    bar=bar,
                    overlap=engine != "numpy",
                )
            )
        finally:
            if bar is not None:
                bar.close()
    runs = [e for r in records for e in r["runs"]]
    summary = {
        "n_runs": n,
        "n_finite": sum(r["finite"] for r in runs),
        "nonfinite": [
            {"run": r["run"], "time": r["nonfinite_time"]} for r in runs if not r["finite"]
        ],
        "seed": seed,
        "ranges": {k: list(v) for k, v in rng_used.items()},
        "tol": tol,
        "s_tol": s_tol,
        "t_final": tf,
        "dt": step,
        "decimate": decimate,
        "lost_dofs": list(lost),
        "bounds": _summarize(runs, tf),
        "d_sup_max": {
            dof: max(
                (r["dofs"][dof]["d_sup"] for r in runs if r["finite"]),
                default=None,
                key=lambda v: -math.inf if v is None else v,
            )
            for dof in DOF_NAMES
        },
        "resumed_chunks": resumed,
    }
    return VehicleAuditResult(key, summary, runs)


def _at_settle(d) -> dict | None:
    """Return the errors read at each DOF's reaching sample (designs with a surface)."""
    if "s" not in d.outputs:
        return None
    return {f"s_{c}": [f"e1_{c}", f"e2_{c}"] for c in COORDINATES}


def _simulate(setup, sl: slice, x0: dict, pdraw: dict, guard):
    """Simulate the runs `sl` (the batch engine's result)."""
    loop, d, _, _, _, tf, step, decimate, tol, backend = setup
    tol, s_tol = tol
    surface = "s" in d.outputs
    settling = {f"e1_{c}": tol for c in COORDINATES}
    if surface:
        settling |= {f"s_{c}": s_tol for c in COORDINATES}
    return run_batch(
        loop,
        tf,
        x0={k: v[sl] for k, v in x0.items()} or None,
        params={k: v[sl] for k, v in pdraw.items()} or None,
        dt=step,
        outputs=list(loop.output_labels),
        decimate=decimate,
        errors=(),
        control=None,
        settling=settling,
        at_settle=_at_settle(d),
        progress=False,
        validate=False,
        where="vehicle_audit",
        guard=guard,
        backend=backend,
    )


def _chunk(setup, sl: slice, res, drawn: dict) -> dict:
    """Analyse the simulated runs `sl`; return the journal record ``{'runs': [...]}``."""
    loop, d, params, allocation, lost, tf = setup[:6]
    surface = "s" in d.outputs
    t = res.time
    sig = {name: res.signal(name) for name in loop.output_labels}
    sat = None
    if allocation is not None:  # the one rule, on the finite runs (the others are skipped)
        forces = np.stack([sig[f"f{k + 1}_c"] for k in range(allocation.matrix.shape[1])])
        sat = np.full(res.n_runs, np.nan)
        finite = np.asarray(res.finite, dtype=bool)
        if finite.any():
            sat[finite] = allocation.saturated_share(forces[:, finite])
    dd = np.diff(t)
    per_dof = {}
    for c in COORDINATES:
        if d.law_output == "a":
            r = sig[f"{c}ddot"] - sig[f"a_{c}"]
            per_dof[c] = (
                np.max(np.abs(r), axis=1),
                np.max(np.abs(np.diff(r, axis=1)) / dd, axis=1),
            )
        else:
            per_dof[c] = (None, None)
    runs = []
    for i in range(res.n_runs):
        glob = sl.start + i
        entry = {"run": glob, "drawn": {k: float(v[glob]) for k, v in drawn.items()}}
        entry["finite"] = bool(res.finite[i])
        if not entry["finite"]:
            entry["nonfinite_time"] = float(res.nonfinite_time[i])
            runs.append(entry)
            continue
        dofs = {}
        for c, dof in zip(COORDINATES, DOF_NAMES, strict=True):
            reach = e_ts = h = None
            if surface:
                reach = float(res.metrics[f"settle_s_{c}"][i])
                if math.isfinite(reach):
                    e_ts = tuple(
                        float(res.metrics[f"{y}_at_settle_s_{c}"][i])
                        for y in (f"e1_{c}", f"e2_{c}")
                    )
            if d.base is not None and d.base.adaptive:
                hh = sig[f"h_hat_{c}"][i]
                h = (float(hh[0]), float(np.max(hh)))
            d_sup, d_dot = per_dof[c]
            rec = dof_bounds(
                d,
                params,
                c,
                e0=(float(sig[f"e1_{c}"][i, 0]), float(sig[f"e2_{c}"][i, 0])),
                s0=float(sig[f"s_{c}"][i, 0]) if surface else None,
                settling=float(res.metrics[f"settle_e1_{c}"][i]),
                reaching=reach,
                e_ts=e_ts,
                d_sup=None if d_sup is None else float(d_sup[i]),
                d_dot_sup=None if d_dot is None else float(d_dot[i]),
                h_hat=h,
                saturated=None if sat is None else float(sat[i]),
                lost=dof in lost,
                t_final=tf,
            )
            data = rec.as_dict()
            data.pop("bounds")  # the records in short, below
            data["bounds_raw"] = {
                k: {
                    "applicable": b.applicable,
                    "value": b.value,
                    "failed": [
                        {"name": f.name, "text": f.text, "value": f.value} for f in b.failed
                    ],
                }
                for k, b in rec.bounds.items()
            }
            dofs[dof] = data
        entry["dofs"] = dofs
        runs.append(entry)
    return {"runs": runs}
