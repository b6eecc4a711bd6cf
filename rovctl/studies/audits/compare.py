r"""Bounds against measured settling: one run (:func:`bounds_report`) and audits (:func:`audit`).

An audit draws N initial conditions (and, optionally, parameters) uniformly from
documented ranges, simulates them with the batch engine (:func:`rovctl.simulate_batch`),
evaluates every bound that belongs to the design for each run's own initial state,
measures each run's settling times and convergence type, and reports per run bound vs
measured and overall: the share of runs where each bound holds, the worst
measured/bound ratio and the convergence-type counts.

It is four steps, each in its own module: the design registry
(:mod:`rovctl.studies.registry`: which loop, draws, bands and bounds), the simulation (the batch
engine, here), the analysis of each run (:mod:`rovctl.analysis`) and the report
(:mod:`rovctl.studies.audits.reports`). A user's own loop holding one of rovctl's controllers is
audited like the thesis's designs. The arguments and draws are checked in
:mod:`rovctl.studies.audits.draws`; with ``out=`` each chunk of runs goes to a journal
(:mod:`rovctl.core.journal`) that ``resume=True`` reads back after a kill.
"""

from __future__ import annotations

import builtins
import math
import os
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field

import control as ct
import numpy as np

from ...analysis.convergence import KINDS, classify_convergence
from ...analysis.metrics import settling_time
from ...blocks.cases import THESIS_X0
from ...blocks.reference_systems import sig_half_system, super_twisting_error_system
from ...core import validation as V
from ...core.journal import array_digest, identity, open_journal, package_versions
from ...core.progress import progress_bar
from ...core.records import Exportable, jsonable
from ...core.validation import TheoremConditionWarning
from ...engine.compiled import engine_for
from ...engine.cost import CostGuard, check_max_seconds
from ...engine.inputs import ExternalInputs
from ...engine.plan import LoopPlan, loop_plan
from ...engine.replay import rated_signal, response_signals
from ...engine.settings import check_horizon
from ...engine.simulation import simulate
from ...engine.sweeps import loop_identity
from ..registry import (
    AUDIT_DESIGNS,
    CATALOG,
    CONTROLLER_RANGES,
    CONTROLLER_TOL,
    OBSERVER_RANGES,
    AuditDesign,
    AuditKind,
    audit_design,
    loop_design,
)
from .chunks import journaled_chunks
from .draws import audit_spec, check_ranges, check_tol, draw_runs
from .reports import format_audit, format_bounds_report, format_bounds_table
from .runs import (
    ANALYZERS,
    Chunk,
    error_envelope_signal,
    error_signals,
    kept_signals,
    reaching_capture,
    reaching_values,
    simulate_chunk,
)

__all__ = [
    "AUDIT_DESIGNS",
    "CONTROLLER_RANGES",
    "CONTROLLER_TOL",
    "LOOSE_RATIO",
    "OBSERVER_RANGES",
    "AuditResult",
    "audit",
    "bound_holds",
    "bounds_report",
    "format_bounds_report",
    "format_bounds_table",
    "sig_half_system",
    "super_twisting_error_system",
]


@dataclass
class AuditResult(Exportable):
    """Result of :func:`audit`.

    Attributes
    ----------
    design : str
        Audited design.
    summary : dict
        Overall numbers: per bound key ``applicable_runs``, ``holds_share`` (share of the
        applicable runs whose measured settling time is at most the bound),
        ``worst_ratio`` (largest measured/bound), ``median_ratio`` (its tightness),
        ``loose`` (median ratio at most :data:`LOOSE_RATIO`: the bound is 1000 times the
        measured time or more), and the same for the printed formula
        where it does not apply (``formula_*``); ``convergence_counts`` (of the primary
        error: ``e1``, or the position estimate's error) and
        ``convergence_counts_by_error`` (each error classified on its own); the ranges,
        seed, tolerances, horizon and step; warnings raised while building and running;
        ``resumed_chunks``, the chunks read back from the journal `out` (0 without
        ``resume``).
    runs : list of dict
        Per run: drawn values, bound records (value, evaluates_to, applicable), their
        failed conditions (as data), measured times, whether each bound held, the
        convergence type of each error (``convergence``: the primary error's, with
        ``by_error``) and its rate / exponent.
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

    @property
    def n_runs(self) -> int:
        """Number of runs."""
        return len(self.runs)

    def as_dict(self) -> dict:
        """Return summary and runs as strict-JSON-ready data (non-finite -> None)."""
        return jsonable({"design": self.design, "summary": self.summary, "runs": self.runs})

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
        return format_audit(self, max_runs)


# --- the runs --------------------------------------------------------------------------


def _block_params(plan: LoopPlan, blk_params: list[dict], per_run, spec: AuditDesign):
    """Parameters of the analysed block and of the plant (``{}`` without one).

    Returns ``((own, own_keys), (plant, plant_keys))``: the parameter dicts and the
    names among them that are per-run arrays.
    """

    def part(name):
        if name not in plan.names:
            return {}, set()
        i = plan.names.index(name)
        return blk_params[i], {k for j, k in per_run if j == i}

    return part(spec.block or plan.names[0]), part(spec.plant)


def bound_holds(measured: float, bound: float | None, t_final: float) -> bool | None:
    """Return whether a measured settling time is within its bound.

    Parameters
    ----------
    measured : float
        Measured settling time, s (``inf``: not settled; NaN: undecidable).
    bound : float or None
        The bound's value, s (None: no value).
    t_final : float
        The run's horizon, s.

    Returns
    -------
    bool or None
        None when undecidable: no bound, a NaN measure, or a run that has not settled
        while the bound lies at or beyond the horizon.
    """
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


def _convergence_entry(conv: dict) -> dict:
    """Return the primary error's convergence, with every error's beside it (``by_error``)."""

    def one(c):
        return {
            "kind": c.kind,
            "rate": c.rate,
            "exponent": c.exponent,
            "settle_time": c.settle_time,
            "floor": c.floor,
            "reason": c.reason,
        }

    first = next(iter(conv.values()))
    return one(first) | {"by_error": {name: one(c) for name, c in conv.items()}}


def _run_entry(glob, drawn, ana, conv, spec, tf) -> dict:
    entry = {
        "run": glob,
        "drawn": {k: float(v[glob]) for k, v in drawn.items()},
        "finite": True,
        "inputs": ana.inputs,
        "bounds": {
            k: {
                "value": ana.bounds[k].value,
                "evaluates_to": ana.bounds[k].evaluates_to,
                "applicable": ana.bounds[k].applicable,
            }
            for k in spec.bound_keys
        },
        "failed_conditions": {
            k: [c.as_dict() for c in ana.bounds[k].failed] for k in spec.bound_keys
        },
        "measured": {k: float(ana.measured[k]) for k in spec.bound_keys},
        "convergence": _convergence_entry(conv),
        "holds": {},
        "formula_holds": {},
        "ratio": {},
    }
    for k in spec.bound_keys:
        rec, m = ana.bounds[k], float(ana.measured[k])
        v = rec.shown()
        held = bound_holds(m, v, tf)
        (entry["holds"] if rec.applicable else entry["formula_holds"])[k] = held
        entry["ratio"][k] = _ratio(m, v) if held is not None else None
    entry |= ana.extra
    return entry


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
        finite = [q for q in ratios if math.isfinite(q)]
        median = float(np.median(finite)) if finite else None
        out[key] = {
            "applicable_runs": len(app),
            "decided_runs": len(holds),
            "holds_share": (sum(holds) / len(holds)) if holds else None,
            "worst_ratio": max(ratios) if ratios else None,
            "median_ratio": median,
            # a bound that holds because it is 1000 times the measured time says so
            "loose": median is not None and median <= LOOSE_RATIO,
            "formula_evaluated_runs": len(na),
            "formula_decided_runs": len(fh),
            "formula_holds_share": (sum(fh) / len(fh)) if fh else None,
            "formula_worst_ratio": max(fr) if fr else None,
        }
    return out


LOOSE_RATIO = 1e-3
"""A bound whose median measured/bound ratio is at most this is reported ``loose``."""


# --- the audit -------------------------------------------------------------------------


def audit(
    design: str | ct.NonlinearIOSystem,
    n_runs: int | None = None,
    seed: int | None = None,
    *,
    ranges: Mapping[str, tuple[float, float]] | None = None,
    t_final: float | None = None,
    dt: float | None = None,
    tol: float | Mapping[str, float] | None = None,
    decimate: int = 10,
    chunk_size: int = 1000,
    progress: bool | None = None,
    runs: int | None = None,
    chunk: int | None = None,
    out: str | os.PathLike | None = None,
    resume: bool = False,
    max_seconds: float | None = None,
    backend: str | None = None,
) -> AuditResult:
    r"""Audit a design's settling-time bounds against N simulated runs.

    Parameters
    ----------
    design : str or control.NonlinearIOSystem
        One of :data:`AUDIT_DESIGNS` (case-insensitive, ``-`` or ``_``), or a user's own
        loop holding one of rovctl's four controllers (then `ranges` is required).
    n_runs : int
        Number of runs N, >= 1.
    seed : int
        Seed of ``numpy.random.default_rng``, >= 0; the draws are made once, up front, so
        the result does not depend on `chunk_size`.
    ranges : dict of str to (low, high), optional
        Uniform draws, each replacing the design's default draw of the same state or
        parameter; the other default draws stay (:data:`CONTROLLER_RANGES`,
        :data:`OBSERVER_RANGES`; ``sig_half``: ``x`` in (-4, 4); ``super_twisting_errors``:
        ``e1``, ``e2`` in (-2, 2), ``phase`` in (0, 2 pi)). Keys are state labels
        (``plant_theta``, ``observer_q_hat``, ...), parameters (``a1``, ``c1``, ``k``:
        every block that has it) or ``block.parameter``; low <= high.
    t_final : float, optional
        Horizon, s (default 20 for the thesis loops, 30 for the thesis observer, 6 for
        ``sig_half``, 15 for ``super_twisting_errors``).
    dt : float, optional
        Step, s (default 1e-3; 1e-4 for ``super_twisting_errors``, whose switching term
        leaves a chattering floor of about k2 dt on e2).
    tol : float or dict, optional
        Settling bands per signal (default: :data:`CONTROLLER_TOL` for ``e1``, ``e2``,
        ``s``; :data:`rovctl.studies.observer.OBSERVER_TOL` for the observers' ``x``, ``v``
        errors; 1e-3 for ``sig_half``; 1e-4 / 1e-2 for the super-twisting errors); > 0.
    decimate : int, default 10
        Keep every `decimate`-th sample of the time series for the per-run analysis
        (the settling times of the batch use the full grid); >= 1.
    chunk_size : int, default 1000
        Runs per :func:`rovctl.simulate_batch` call, >= 1: larger chunks cost less per
        run (the engine's per-step overhead is shared), smaller ones bound the memory of
        the kept series (about 8 signals x 2000 samples x 8 bytes per run).
    progress : bool, optional
        Show a tqdm progress bar on stderr; default only when stderr is a terminal.
    runs : int, optional
        Deprecated alias of `n_runs`.
    chunk : int, optional
        Deprecated alias of `chunk_size`.
    out : str or path-like, optional
        Journal file (:mod:`rovctl.core.journal`): each chunk of runs (its per-run
        entries, envelopes and warnings) is appended to it as it finishes, flushed and
        fsync-ed. An existing non-empty file is refused unless `resume` is True: it is
        never overwritten.
    resume : bool, default False
        Continue the journal `out`: its chunks are read back, not simulated again, so an
        audit whose process was killed loses at most the chunk in flight, and the result
        is bit-identical to an uninterrupted audit's. The journal must have been written
        for the same design, draws, settings, `chunk_size` and package versions (else a
        ``ValueError`` names what differs); a torn last record is dropped and run
        again; a missing file starts a new journal.
    max_seconds : float, optional
        Limit of the estimated wall time, s (> 0; ``math.inf``: none); default
        :data:`rovctl.engine.cost.MAX_ESTIMATED_SECONDS` (one hour). The estimate is the
        time of the first chunk's first steps (for at least 25 ms) times the steps and
        the chunks (the per-run analysis, a few per cent of an audit, is not counted);
        a longer audit is refused after those steps. The progress bar shows it.
    backend : {'numpy', 'jax', 'auto'}, optional
        The engine of the batches, as in :func:`rovctl.simulate_batch`; default None: the
        configured default (``rovctl.config.defaults['backend']``, ``'auto'`` unless
        set). Chosen once, before the first chunk: ``'auto'`` warns once when the loop
        cannot be compiled (the compiled engine does not keep rates nor values at a
        settling sample yet, which every design's audit reads).

    Returns
    -------
    AuditResult
        Per-run and overall results; ``as_dict()`` / ``to_json()`` for JSON,
        ``format_text()`` for a report.

    Raises
    ------
    TypeError
        For arguments that are not numbers or names.
    ValueError
        For an unknown design, ``n_runs < 1``, a negative seed, ranges with low > high
        or an unknown key, or a tolerance <= 0; an existing `out` without `resume`, or
        a journal written for another audit (:class:`rovctl.core.journal.JournalError`);
        an audit estimated to take longer than `max_seconds` (naming ``t_final``,
        ``dt``, ``n_runs``, the estimate, the limit).

    Examples
    --------
    >>> from rovctl.studies.audits.compare import audit
    >>> res = audit("sig_half", 20, 1)
    >>> res.summary["bounds"]["lemma_3_1"]["holds_share"]
    1.0
    """
    n_runs = V.renamed("audit", "n_runs", n_runs, "runs", runs)
    chunk_size = V.renamed(
        "audit", "chunk_size", chunk_size if chunk is None else None, "chunk", chunk
    )
    spec = audit_spec(design, ranges)
    if n_runs is None or seed is None:
        raise TypeError("audit needs n_runs and seed")
    n = V.integer("n_runs", n_runs, minimum=1)
    seed = V.integer("seed", seed, minimum=0)
    decimate = V.integer("decimate", decimate, minimum=1)
    chunk_size = V.integer("chunk_size", chunk_size, minimum=1)
    limit = check_max_seconds(max_seconds)
    base = check_ranges(spec.ranges)
    given = check_ranges(ranges) if ranges is not None else {}
    tol_used = check_tol(spec, tol)
    tf, step = check_horizon(
        spec.t_final if t_final is None else t_final, spec.dt if dt is None else dt
    )
    if round(tf / step) // decimate < 2:
        raise ValueError(
            f"decimate = {decimate} keeps fewer than 3 samples of t_final = {tf:g} s at dt = "
            f"{step:g} s; the analysis needs a series (lower decimate or lengthen t_final)"
        )

    caught: list[str] = []
    rates = kept_signals(spec)[1]
    with warnings.catch_warnings(record=True) as wlist:
        warnings.simplefilter("always", TheoremConditionWarning)
        loop = spec.build()
        plan = loop_plan(loop)
        where, rng_used, drawn = draw_runs(plan, base, given, n, seed)
        x0 = {where[k][1]: v for k, v in drawn.items() if where[k][0] == "x0"}
        pdraw = {where[k][1]: v for k, v in drawn.items() if where[k][0] == "param"}
        plan.resolve_params(pdraw or None, batch=True, where="ranges")  # every draw, once
    ext = ExternalInputs(plan.input_labels, 0.0, None)
    engine = engine_for(backend, plan, ext, "audit", rates, reaching_capture(spec))
    with warnings.catch_warnings(record=True) as more:
        warnings.simplefilter("always", TheoremConditionWarning)
        fingerprint = {
            "design": loop_identity(
                design if isinstance(design, ct.InputOutputSystem) else spec.name, plan
            ),
            "n_runs": n,
            "seed": seed,
            "chunk_size": chunk_size,
            "ranges": identity(rng_used),
            "where": identity(where),
            "draws": array_digest(drawn),
            "tol": tol_used,
            "t_final": tf,
            "dt": step,
            "decimate": decimate,
            "backend": "numpy" if engine == "numpy" else "jax",
            "versions": package_versions(),
        }
        with open_journal(out, resume=resume, kind="audit", fingerprint=fingerprint) as journal:
            runs_out, env_rows, time, chunk_warnings, resumed = _audit_runs(
                spec,
                loop,
                plan,
                n,
                chunk_size,
                tf,
                step,
                decimate,
                x0,
                pdraw,
                drawn,
                tol_used,
                progress,
                (journal, limit, engine),
            )
    replayed = [
        (getattr(builtins, name, DeprecationWarning) if dep else Warning, message)
        for name, dep, message in chunk_warnings
    ]
    for category, message in [(w.category, w.message) for w in wlist + more] + replayed:
        if issubclass(category, DeprecationWarning):
            warnings.warn(message, category, stacklevel=2)
            continue
        msg = str(message).splitlines()[0]
        if msg not in caught:
            caught.append(msg)
    good = [r for r in runs_out if r["finite"]]
    counts = dict.fromkeys(KINDS, 0)
    by_error: dict[str, dict[str, int]] = {}
    for r in good:
        counts[r["convergence"]["kind"]] += 1
        for name, c in r["convergence"]["by_error"].items():
            by_error.setdefault(name, dict.fromkeys(KINDS, 0))[c["kind"]] += 1
    summary = {
        "n_runs": n,
        "n_finite": len(good),
        "seed": seed,
        "ranges": {k: list(v) for k, v in rng_used.items()},
        "tol": tol_used,
        "t_final": tf,
        "dt": step,
        "decimate": decimate,
        "bounds": _summarize(spec, good),
        "convergence_counts": counts,
        "convergence_counts_by_error": by_error,
        "warnings": caught,
        "resumed_chunks": resumed,
    }
    if spec.controller is not None:
        summary["controller"] = {"block": spec.block, "design": spec.controller.name}
    if spec.kind is AuditKind.THESIS_OBSERVER and good:
        ex = [r["comparison_4_28"] for r in good]
        summary["comparison_4_28"] = {
            "holds_share": sum(c["holds"] for c in ex) / len(ex),
            "worst_excess": max(c["max_excess"] for c in ex),
            "slack": tol_used["x"] + tol_used["v"],
        }
    return AuditResult(spec.name, summary, runs_out, np.asarray(time), np.vstack(env_rows))


def _audit_runs(
    spec, loop, plan, n, chunk_size, tf, step, decimate, x0, pdraw, drawn, tol, progress, jl
):
    """Simulate and analyse the runs chunk by chunk, or read them back from the journal.

    ``jl`` is ``(journal, limit, backend)``: the chunks go through
    :func:`rovctl.studies.audits.chunks.journaled_chunks` (the first chunk simulated carries
    the cost guard; on the compiled engine the next chunk is simulated while this one is
    analysed); every chunk runs on `backend`.

    Returns ``(entries, envelopes, time, warnings, resumed)``: the per-run entries, the
    envelope rows, the sample times, the warnings the chunks raised (``[category name,
    is a DeprecationWarning, message]``, in order; a chunk read back gives the ones it
    raised when it ran) and the number of chunks read back.
    """
    journal, limit, backend = jl
    resumed = len(journal.records)
    bar = progress_bar(progress, n, "audit", "run")

    def sim(sl, guard):
        cx0 = {k: v[sl] for k, v in x0.items()}
        cpar = {k: v[sl] for k, v in pdraw.items()}
        return cpar, simulate_chunk(loop, spec, tf, step, decimate, cx0, cpar, tol, guard, backend)

    def analyse(sl, raw):
        return _audit_chunk(spec, plan, sl.start, tf, drawn, tol, *raw)

    try:
        records = list(
            journaled_chunks(
                journal,
                n,
                chunk_size,
                simulate=sim,
                analyse=analyse,
                guard=lambda rounds: CostGuard(limit, "audit", n_runs=n, rounds=rounds, bar=bar),
                bar=bar,
                overlap=backend != "numpy",
                record_warnings=True,
            )
        )
    finally:
        if bar is not None:
            bar.close()
    runs_out = [e for r in records for e in r["runs"]]
    env_rows = [row for r in records for row in r["envelopes"]]
    chunk_warnings = [w for r in records for w in r["warnings"]]
    return runs_out, env_rows, records[-1]["time"], chunk_warnings, resumed


def _audit_chunk(spec, plan, start, tf, drawn, tol, cpar, simulated) -> dict:
    """Analyse the simulated runs of one chunk (from run `start`); return its journal record."""
    analyze = ANALYZERS[spec.kind]
    res, Y, settle = simulated
    time = res.time
    blk, _, per_run = plan.resolve_params(cpar or None, batch=True, validate=False)
    (own, own_keys), (plant, plant_keys) = _block_params(plan, blk, per_run, spec)
    alive = np.flatnonzero(res.finite)
    at = reaching_values(spec, res)
    if alive.size == res.n_runs:  # every run finite: no copies
        chunk = Chunk(time, Y, settle, own, plant, tol, at)
    else:
        chunk = Chunk(
            t=time,
            Y={r: y[alive] for r, y in Y.items()},
            settle={r: s[alive] for r, s in settle.items()},
            params=_take(own, alive, own_keys),
            plant=_take(plant, alive, plant_keys),
            tol=tol,
            at_reaching=None if at is None else {r: v[alive] for r, v in at.items()},
        )
    analyses = iter(analyze(spec, chunk) if alive.size else [])
    errs = error_signals(spec.kind, Y)
    err = error_envelope_signal(spec.kind, Y)
    runs_out, env_rows = [], []
    for i in range(res.n_runs):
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
        conv = {name: classify_convergence(time, e[i]) for name, e in errs.items()}
        runs_out.append(_run_entry(glob, drawn, next(analyses), conv, spec, tf))
        env_rows.append(err[i])
    return {"runs": runs_out, "envelopes": np.array(env_rows), "time": time}


def _take(p: dict, idx: np.ndarray, keys) -> dict:
    return {k: (v[idx] if k in keys else v) for k, v in p.items()}


# --- one run -------------------------------------------------------------------------------


def bounds_report(
    design: str | ct.NonlinearIOSystem,
    *,
    x0=None,
    params: Mapping[str, float] | None = None,
    t_final: float = 20.0,
    dt: float = 1e-3,
    tol: float = CONTROLLER_TOL,
    response=None,
    warn: bool = True,
    max_seconds: float | None = None,
) -> dict:
    r"""Every bound of a controller design for one run, beside the run's measured settling.

    Simulates the design's loop (:func:`rovctl.blocks.thesis_loop` for a design name, or
    the given loop) from ``x0`` with :func:`rovctl.simulate` (or uses a given response of
    that loop), measures the reaching time of ``s`` and the settling times of ``e1``,
    ``e2`` into the band ``tol``, the convergence type of the errors, and the quantities
    the hypotheses need (sup of the lumped disturbance and of its rate, adaptive-gain
    extremes), then evaluates :func:`rovctl.controller_bounds` for that run.

    Parameters
    ----------
    design : str or control.NonlinearIOSystem
        ``'ntsmc1'``, ``'ntsmc2'``, ``'antsmc1'``, ``'antsmc2'`` (case-insensitive), or a
        loop holding one of rovctl's controllers.
    x0 : (float, float), array_like or dict, optional
        Initial state. For a design name: the pitch angle (rad) and rate (rad/s),
        default the thesis's (5, -2). For a loop: anything :func:`rovctl.simulate`
        accepts.
    params : dict, optional
        Parameter overrides for :func:`rovctl.simulate` (plant ``a1``, ``a2``, ``b``,
        controller ``k``, ``eta1``, ..., disturbance ``c1``, ``c2``, or
        ``block.parameter``).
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
    max_seconds : float, optional
        Limit of the run's estimated wall time, s, as in :func:`rovctl.simulate`.

    Returns
    -------
    dict
        ``{"design", "x0", "params", "tol", "bounds": {"T_s": rec, "T_r": rec, "T": rec},
        "measured": {"reaching_time_s", "settle_e1", "settle_e2", "T"},
        "hypotheses": {...}, "convergence": {...}}``; bound records in their strict-JSON
        form (:meth:`rovctl.analysis.bounds.record.BoundRecord.as_dict`), non-finite numbers as
        ``None``.

    Raises
    ------
    TypeError, ValueError
        For an unknown design, a loop without a rovctl controller, bad values.
    """
    if isinstance(design, ct.NonlinearIOSystem):
        spec = loop_design(design)
        loop = design
    else:
        spec = audit_design(design)
        if spec.kind is not AuditKind.CONTROLLER:
            names = [e["name"] for e in CATALOG]
            raise ValueError(
                f"design must be one of {names} or a loop with a rovctl controller, got {design!r}"
            )
        loop = spec.build()
    tol = V.positive("tol", tol)
    params = dict(params or {})
    xx = None
    if response is None:
        if isinstance(design, ct.NonlinearIOSystem):
            start = x0
        else:
            xx = THESIS_X0 if x0 is None else tuple(V.finite("x0", v) for v in x0)
            if len(xx) != 2:
                raise ValueError(f"x0 must give 2 values (theta, q), got {len(xx)}")
            start = {"plant_theta": xx[0], "plant_q": xx[1]}
        opts = {"dt": dt, "params": params or None, "max_seconds": max_seconds}
        response = simulate(loop, t_final, x0=start, **opts)
    plan = loop_plan(loop)
    t = response.time
    Y = {r: y[None, :] for r, y in _role_signals(loop, plan, response, spec, params).items()}

    settle = {r: np.array([settling_time(t, Y[r][0], tol)]) for r in ("e1", "e2", "s")}
    blk = plan.resolve_params(params or None, validate=False)
    (own, _), _ = _block_params(plan, blk.params, blk.per_run, spec)
    chunk = Chunk(t, Y, settle, own, {}, dict.fromkeys(spec.tol, tol))
    ana = ANALYZERS[AuditKind.CONTROLLER](spec, chunk)[0]
    b = ana.bounds
    if warn:
        for k, rec in b.items():
            if rec.failed and k != "T":
                warnings.warn(
                    f"{rec.name} ({rec.equation}) does not apply: "
                    + "; ".join(c.text for c in rec.failed),
                    TheoremConditionWarning,
                    stacklevel=2,
                )
    conv = {}
    for sname in ("e1", "e2"):
        c = classify_convergence(t, Y[sname][0])
        conv[sname] = {"kind": c.kind, "rate": c.rate, "exponent": c.exponent}
        conv[sname] |= {"settle_time": c.settle_time, "floor": c.floor, "evidence": c.evidence}
    x_shown = list(xx) if xx is not None else [float(Y["theta"][0][0]), float(Y["q"][0][0])]
    out = {
        "design": spec.controller.name if isinstance(design, str) else spec.name,
        "x0": x_shown,
        "params": params,
        "tol": tol,
        "bounds": {k: rec.as_dict() for k, rec in b.items()},
        "measured": {
            "reaching_time_s": ana.measured["T_s"],
            "settle_e1": float(settle["e1"][0]),
            "settle_e2": float(settle["e2"][0]),
            "T": ana.measured["T"],
        },
        "hypotheses": ana.inputs,
        "convergence": conv,
    }
    return jsonable(out)


def _role_signals(loop, plan: LoopPlan, response, spec: AuditDesign, params) -> dict:
    """Return each role's samples in a response: a loop output carrying it, or recomputed.

    A signal the loop does not output (and every rate) is recomputed from the response's
    states with the blocks' kernels (:func:`rovctl.engine.replay.response_signals`).
    """
    labels = list(response.output_labels)
    outputs = np.asarray(response.outputs).reshape(len(labels), -1)
    found, missing = {}, []
    for role, name in spec.signals.items():
        if rated_signal(name) is None:
            want = sorted(plan.signal(name))
            hits = [i for i, lab in enumerate(labels) if sorted(plan.signal(lab)) == want]
            if hits:
                found[role] = outputs[hits[0]]
                continue
        missing.append(role)
    names = [spec.signals[r] for r in missing]
    if names:
        values = response_signals(loop, response, names, params=params or None)
        found |= {r: values[spec.signals[r]] for r in missing}
    return {r: found[r] for r in spec.signals}
