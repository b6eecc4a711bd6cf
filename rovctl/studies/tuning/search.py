r"""Robust tuning: the gains that minimise a criterion over many scenarios, :func:`tune`.

The thesis picks its gains by hand. :func:`tune` searches them: it minimises one of the
recorded criteria (IAE, ITAE, ISE of an error, ISV, total variation and peak of the
control, settling time) taken over the worst case, or a chosen quantile, of a set of
scenarios (initial states, model mismatch, disturbance amplitudes drawn uniformly from
stated ranges), subject to constraints on the same criteria and, optionally, on a
settling-time bound of the controller's theorem (``T <= T_max``, only where the bound
applies).

The search is SciPy's :func:`scipy.optimize.differential_evolution` with
``vectorized=True`` and ``updating='deferred'``: each generation proposes a whole
population at once, and the population is evaluated as **one** batch of
``popsize x scenarios`` runs of :func:`rovctl.simulate_batch` (metrics only), the gains
varying along the batch axis as parameter arrays. Constraints are SciPy's (Lampinen's
rule): a feasible member beats an infeasible one, infeasible members compare by their
total violation, so an infeasible problem ends on the least-violating gains and is
reported as infeasible. The scenarios can be split across an executor (a process pool,
threads or a ``dask.distributed`` cluster), as :func:`rovctl.sweep` splits runs.

Every random draw comes from the seed: the tuning scenarios from ``seed``, the initial
population (a Latin hypercube) and the evolution from a stream derived from it, and the
validation scenarios from ``validation_seed`` (default ``seed + 1``), so the same seed
gives the same result whatever the executor. With ``out=`` each simulated batch is
journaled, and ``resume=True`` replays the journal instead of simulating
(:mod:`rovctl.studies.tuning.generations`).
"""

from __future__ import annotations

import inspect
import math
import os
import time
import warnings
from collections.abc import Callable, Mapping, Sequence

import control as ct
import numpy as np

from ...core import validation as V
from ...core.journal import Journal, array_digest, identity, open_journal, package_versions
from ...core.progress import progress_bar
from ...engine.batch import AUTO
from ...engine.cost import check_max_seconds, job_guard
from ...engine.plan import loop_plan
from ...engine.pools import PoolRunner, make_executor, worker_count
from ...engine.sweeps import check_picklable, loop_identity
from .evaluator import (
    BOUND_KEYS,
    FINITE_VIOLATION_MAX,
    METRICS,
    NONFINITE_VIOLATION,
    PENALTY,
    Evaluator,
    check_param,
    check_spec,
    check_vary,
    default_value,
    draw,
    loop_of,
    mismatch_ranges,
    parse_constraint,
    report,
    setup,
)
from .generations import Generations, JournaledEvaluator
from .result import TuneResult

__all__ = [
    "BOUND_KEYS",
    "FINITE_VIOLATION_MAX",
    "METRICS",
    "NONFINITE_VIOLATION",
    "PENALTY",
    "evaluate_gains",
    "mismatch_ranges",
    "parse_constraint",
    "tune",
]

# --- the tuning ---------------------------------------------------------------------


def _lhs(rng, n: int, lows, highs) -> np.ndarray:
    d = len(lows)
    u = np.empty((n, d))
    for i in range(d):
        u[:, i] = (rng.permutation(n) + rng.uniform(size=n)) / n
    return lows + u * (highs - lows)


def tune(
    loop_or_design: str | ct.NonlinearIOSystem | Callable,
    vary: Mapping[str, tuple[float, float]],
    *,
    objective: str = "itae",
    constraints: Sequence | Mapping | str | None = None,
    scenarios: int = 50,
    ranges: Mapping[str, tuple[float, float]] | None = None,
    seed: int = 0,
    quantile: float | None = None,
    generations: int = 30,
    popsize: int = 15,
    params: Mapping[str, float] | None = None,
    t_final: float | None = None,
    dt: float | None = None,
    solver="ode4",
    tol: float = 1e-3,
    validation: int | None = None,
    validation_seed: int | None = None,
    executor=None,
    parts: int | None = None,
    rtol: float = 0.01,
    mutation: float | tuple[float, float] = (0.5, 1.0),
    recombination: float = 0.7,
    errors: Sequence[str] | str | None = AUTO,
    control: str | None = AUTO,
    include_current: bool = True,
    progress: bool | None = None,
    out: str | os.PathLike | None = None,
    resume: bool = False,
    max_seconds: float | None = None,
    backend: str | None = None,
) -> TuneResult:
    r"""Tune gains for the best worst-case (or quantile) criterion over many scenarios.

    Minimises ``objective`` over the box ``vary`` with
    :func:`scipy.optimize.differential_evolution` (``vectorized=True``,
    ``updating='deferred'``), each population evaluated as one metrics-only batch of
    ``popsize x scenarios`` runs (:func:`rovctl.simulate_batch`). A member's criterion
    is its worst value over the scenarios (``quantile=None``) or the given quantile;
    constraints are taken the same way, and a feasible member always beats an
    infeasible one.

    Parameters
    ----------
    loop_or_design : str, control.NonlinearIOSystem or callable
        A controller design of :data:`rovctl.blocks.DESIGN_NAMES` (``'ntsmc1'``, ...,
        ``'toism'``, ``'ftsmc'``: the thesis case of eqs. 5.1-5.2 around it,
        :func:`rovctl.blocks.cases.design_loop`), a loop (any system
        :func:`rovctl.simulate_batch` runs, a user's ``control.nlsys`` included), or a
        zero-argument callable returning one (what a process pool can send).
    vary : dict of str to (float, float)
        The gains to tune and their search ranges, low < high: parameter keys as in
        :func:`rovctl.simulate_batch` (``'controller.k'``; a bare ``'k'`` sets every
        block that has it). Must not be empty.
    objective : str, default 'itae'
        The criterion to minimise, a key of :data:`rovctl.studies.tuning.evaluator.METRICS`
        (``'iae'``, ``'itae'``, ``'ise'`` of ``e1`` or ``'itae_e2'`` of another signal;
        ``'isv'``; ``'tv'``; ``'settle'``; ``'peak_u'``), case-insensitive.
    constraints : str, sequence or dict, optional
        ``'METRIC<=VALUE'`` / ``'METRIC>=VALUE'`` strings (or ``(metric, op, value)``
        tuples, or a dict metric -> upper limit), on the criteria of
        :data:`rovctl.studies.tuning.evaluator.METRICS` and on the settling-time bounds
        :data:`rovctl.studies.tuning.evaluator.BOUND_KEYS` (``'T<=5'``: the total bound of
        :func:`rovctl.controller_bounds`, evaluated per run from its initial errors and
        the candidate's gains; a bound that does not apply counts as violated). Each
        is taken over the scenarios as the objective is.
    scenarios : int, default 50
        Number of tuning scenarios S, >= 1, drawn uniformly from `ranges` with `seed`.
    ranges : dict of str to (float, float), optional
        What a scenario draws, low <= high: initial states (``'plant_theta'``, rad;
        ``'plant_q'``, rad/s), model mismatch (``'plant.b'``, ...; see
        :func:`rovctl.studies.tuning.mismatch_ranges`), disturbance amplitudes
        (``'disturbance.c1'``), any parameter key not tuned. Default for a design name
        :data:`rovctl.studies.registry.CONTROLLER_RANGES` (initial angle and rate in (-6, 6)),
        for a loop none (every scenario is the nominal run). Given ranges are all that is
        drawn (``ranges=mismatch_ranges(0.2)`` runs from the design's initial state).
    seed : int, default 0
        Seed of the tuning scenarios (``numpy.random.default_rng(seed)``, drawn in the
        order of `ranges`) and, through ``default_rng([seed, 1])``, of the initial
        population and the evolution; >= 0.
    quantile : float, optional
        Take this quantile of each criterion over the scenarios (in (0, 1]; the
        scenarios' value at or just above it, NumPy's ``method='higher'``; for a
        ``>=`` constraint the mirrored lower quantile) instead of the worst case.
    generations : int, default 30
        Generations of the evolution after the initial population (SciPy's
        ``maxiter``), >= 1.
    popsize : int, default 15
        Members of the population (total, not per gain as in SciPy), >= 5: one batch
        is ``popsize x scenarios`` runs.
    params : dict of str to float, optional
        Fixed parameter overrides for every run (``{'controller.beta': 0.6}``).
    t_final : float, optional
        Horizon, s; default 20 (the thesis's) for a design name and 10 for a loop.
    dt : float, optional
        Fixed step, s; default 1e-3.
    solver : str or FixedStepSolver subclass, default 'ode4'
        Fixed-step method, as in :func:`rovctl.simulate_batch`.
    tol : float, default 1e-3
        Band of the settling criteria (``settle``: ``|e1| <= tol`` from then on), > 0,
        in the signal's unit (rad for ``e1``).
    validation : int, optional
        Number of validation scenarios, >= 1; default `scenarios`.
    validation_seed : int, optional
        Seed of the validation scenarios, >= 0; default ``seed + 1``.
    executor : None, 'serial', 'process', 'dask-local' or concurrent.futures.Executor
        Where the parts of each batch run: None / ``'serial'`` in-process (one batch per
        population); ``'process'`` a local process pool; ``'dask-local'`` a local Dask
        cluster; or any Executor (``client.get_executor()`` of a ``dask.distributed``
        client). The pool is made once and used for every generation.
    parts : int, optional
        Split the scenarios of each batch into this many parts, one task each (>= 1);
        default 1 in-process and ``os.cpu_count()`` on an executor.
    rtol : float, default 0.01
        Stop before `generations` once the population's objectives agree within this
        relative spread (SciPy's ``tol``), >= 0; 0 runs every generation.
    mutation : float or (float, float), default (0.5, 1.0)
        Differential weight (dithered between the two values), as in SciPy.
    recombination : float, default 0.7
        Crossover probability, in [0, 1].
    errors : sequence of str, 'auto' or None, default 'auto'
        Extra error signals to record (the criteria named in `objective` and
        `constraints` are always recorded).
    control : str, 'auto' or None, default 'auto'
        Control signal of ``isv``, ``tv``, ``peak_u`` (``'auto'``: the loop's ``u``).
    include_current : bool, default True
        Put the loop's own gains (for a thesis design, eq. 5.1's) into the initial
        population when they lie in the ranges, so the search starts from them and the
        result is never worse than them on the tuning scenarios.
    progress : bool, optional
        Show a progress bar (one step per generation) on stderr; default only when
        stderr is a terminal.
    out : str or path-like, optional
        Journal file (:mod:`rovctl.core.journal`): every batch simulated (a generation's
        new members, then the final evaluations) is appended to it with its members and
        their criteria per scenario as it finishes, flushed and fsync-ed. An existing
        non-empty file is refused unless `resume` is True: it is never overwritten.
    resume : bool, default False
        Continue the journal `out`: the search runs again from the seed and every member
        the journal holds is answered from it, not simulated, so a tuning whose process
        was killed loses at most the generation in flight and the result equals an
        uninterrupted tuning's bit for bit (wall times aside). The journal must have been
        written for the same problem, search settings, scenario draws and package
        versions (else a ``ValueError`` names what differs); a torn last record is
        dropped; a missing file starts a new journal. The executor and `parts` may
        differ.
    max_seconds : float, optional
        Limit of the estimated wall time, s (> 0; ``math.inf``: none); default
        :data:`rovctl.engine.cost.MAX_ESTIMATED_SECONDS`. Unless the tuning is obviously
        short, a pilot (the first steps of a part of a population's batch) times a step;
        the estimate counts every generation and the validation as one batch each (an
        upper bound: the search may stop early). Longer is refused before any batch.
    backend : {'numpy', 'jax', 'auto'}, optional
        The engine of the batches, as in :func:`rovctl.simulate_batch`; default None: the
        configured default (``rovctl.config.defaults['backend']``, ``'auto'`` unless
        set), chosen once before the first batch (``'auto'`` warns once when the loop
        cannot be compiled). The compiled engine compiles once per batch shape: the
        generations' batches, then the best member's and the validation's.

    Returns
    -------
    TuneResult
        Best gains, their criteria on the tuning and the validation scenarios (and the
        loop's own gains beside them), history per generation, feasibility.

    Raises
    ------
    ValueError
        For an empty `vary`, a range with low >= high, an unknown parameter (the message
        lists the loop's parameters), an unknown metric in `objective` or `constraints`
        (the message lists the metrics), bad counts, seeds, quantile, horizon or step;
        an existing `out` without `resume`, or a journal written for another tuning
        (:class:`rovctl.core.journal.JournalError`).
    TypeError
        For values that are not numbers or a `loop_or_design` of the wrong kind.
    rovctl.engine.pools.WorkerLostError
        When the process pool lost a worker more than
        :data:`~rovctl.engine.pools.MAX_POOL_RESTARTS` times.

    Examples
    --------
    >>> import rovctl
    >>> res = rovctl.tune(
    ...     "ntsmc1", {"controller.k": (0.5, 3.0)}, objective="iae", scenarios=2,
    ...     generations=1, popsize=5, t_final=0.5, dt=1e-2, seed=0,
    ... )
    >>> res.success, sorted(res.gains)
    (True, ['controller.k'])
    """
    start = time.perf_counter()
    spec, loop, plan, bounds = _problem(loop_or_design, vary)
    names = list(bounds)
    S, nv, seed, vseed, generations, popsize, rtol, recombination = _check_search(
        scenarios, validation, seed, validation_seed, generations, popsize, rtol, recombination
    )
    ctx, scen_ranges, st = setup(
        spec,
        loop,
        plan,
        names,
        objective=objective,
        constraints=constraints,
        ranges=ranges,
        params=params,
        quantile=quantile,
        t_final=t_final,
        dt=dt,
        solver=solver,
        tol=tol,
        errors=errors,
        control=control,
        n_batch=popsize * S,
        executor=executor,
        parts=parts,
        backend=backend,
    )
    obj, cons, fixed, tol = ctx.objective, ctx.constraints, ctx.fixed, ctx.settings["tol"]
    draws, vdraws = draw(scen_ranges, S, seed), draw(scen_ranges, nv, vseed)
    limit = check_max_seconds(max_seconds)
    lows = np.array([b[0] for b in bounds.values()])
    highs = np.array([b[1] for b in bounds.values()])
    base_gains = {k: default_value(plan, k) for k in names}
    has_base = all(v is not None for v in base_gains.values())
    current = np.array([base_gains[k] for k in names]) if include_current and has_base else None
    kwargs = _de_options(seed, popsize, lows, highs, current, generations, rtol)
    kwargs.update(mutation=mutation, recombination=recombination)
    fingerprint = {
        "loop": loop_identity(spec, plan),
        "vary": identity(bounds),
        "objective": obj.name,
        "constraints": [c.text for c in cons],
        "quantile": quantile,
        "params": identity(fixed),
        "settings": identity(ctx.settings),
        "scenarios": {"ranges": identity(scen_ranges), "n": S, "seed": seed},
        "validation": {"n": nv, "seed": vseed},
        "draws": array_digest(draws) + " " + array_digest(vdraws),
        "search": {"generations": generations, "popsize": popsize, "rtol": rtol}
        | {"mutation": identity(mutation), "recombination": recombination},
        "initial_population": array_digest({"init": kwargs["init"]}),
        "versions": package_versions(),
    }
    journal = open_journal(out, resume=resume, kind="tune", fingerprint=fingerprint)
    close = _open_pool(ctx, executor, spec, journal)
    ev = JournaledEvaluator(ctx, draws, S, journal, "tuning")
    bar = progress_bar(progress, generations + 1, "tune", "gen")
    gens = Generations(ev, bar, start)
    history = gens.history
    func = gens.problem(cons, kwargs)
    try:
        _pilot(ctx, ev, (lows + highs) / 2, popsize, generations, executor, limit, bar)
        with warnings.catch_warnings():
            # Candidate gains lie outside theorems' hypotheses all the time.
            warnings.simplefilter("ignore", V.TheoremConditionWarning)
            de = _de()(func, list(zip(lows, highs, strict=True)), **kwargs)
            x = np.clip(np.asarray(de.x, dtype=float), lows, highs)
            s_tune = ev.evaluate(x[None, :])[0]
            vev = JournaledEvaluator(ctx, vdraws, nv, journal, "validation")
            X_val = np.array([x, [base_gains[k] for k in names]]) if has_base else x[None, :]
            s_val = vev.evaluate(X_val)
            s_base = ev.evaluate(X_val[1:])[0] if has_base else None
    finally:
        if bar is not None:
            bar.close()
        close()

    feasible = bool(s_tune["feasible"])
    success = feasible and math.isfinite(s_tune["objective"])
    message = _message(s_tune, cons, obj.name, feasible, success, de)
    name = spec if isinstance(spec, str) else getattr(loop, "name", "loop")
    return TuneResult(
        design=name,
        gains={k: float(v) for k, v in zip(names, x, strict=True)},
        bounds={k: tuple(v) for k, v in bounds.items()},
        objective=obj.name,
        constraints=[c.text for c in cons],
        quantile=quantile,
        tuning=report(s_tune, S, seed),
        validation=report(s_val[0], nv, vseed),
        baseline=(
            {"gains": base_gains, "tuning": report(s_base, S, seed)}
            | {"validation": report(s_val[1], nv, vseed)}
            if has_base
            else None
        ),
        history=history,
        feasible=feasible,
        success=success,
        message=message,
        n_runs=int(ev.runs + vev.runs),
        elapsed_s=time.perf_counter() - start,
        meta={
            **_settings_meta(st, tol, scen_ranges, fixed),
            **{"seed": seed, "validation_seed": vseed, "popsize": popsize},
            **{"generations": generations, "parts": ctx.n_parts, "nit": int(de.nit)},
            "optimizer": "scipy.optimize.differential_evolution",
            "pool_restarts": ctx.runner.restarts,
            "retried_parts": ctx.runner.retried,
            "resumed_members": ev.replayed + vev.replayed,
        },
    )


def evaluate_gains(
    loop_or_design: str | ct.NonlinearIOSystem | Callable,
    gains: Mapping[str, float] | Sequence[Mapping[str, float]],
    *,
    objective: str = "itae",
    constraints: Sequence | Mapping | str | None = None,
    scenarios: int = 50,
    ranges: Mapping[str, tuple[float, float]] | None = None,
    seed: int = 0,
    quantile: float | None = None,
    params: Mapping[str, float] | None = None,
    t_final: float | None = None,
    dt: float | None = None,
    solver="ode4",
    tol: float = 1e-3,
    executor=None,
    parts: int | None = None,
    backend: str | None = None,
) -> dict | list[dict]:
    r"""Evaluate given gains over scenarios as :func:`tune` does, in one batch.

    One evaluation of :func:`tune`'s objective: each gain vector is simulated on the
    same `scenarios` draws, and each criterion is taken over them (worst case or
    `quantile`). Several gain vectors are evaluated together, as one batch of
    ``len(gains) x scenarios`` runs (e.g. the thesis's gains beside tuned ones on a
    validation set).

    Parameters
    ----------
    loop_or_design : str, control.NonlinearIOSystem or callable
        As in :func:`tune`.
    gains : dict of str to float, or sequence of such dicts
        Parameter values (the same keys in every dict), as :func:`tune`'s `vary` keys.
    objective : str, default 'itae'
        Criterion, a key of :data:`~rovctl.studies.tuning.evaluator.METRICS`.
    constraints : str, sequence or dict, optional
        Constraints, as in :func:`tune`.
    scenarios : int, default 50
        Number of scenarios S, >= 1.
    ranges : dict of str to (float, float), optional
        Scenario draws, as in :func:`tune`.
    seed : int, default 0
        Seed of the draws, >= 0 (the same draws as :func:`tune` with this seed).
    quantile : float, optional
        Quantile in (0, 1] instead of the worst case.
    params : dict of str to float, optional
        Fixed parameter overrides.
    t_final : float, optional
        Horizon, s (default 20 for a design name, 10 for a loop).
    dt : float, optional
        Step, s (default 1e-3).
    solver : str or FixedStepSolver subclass, default 'ode4'
        Fixed-step method.
    tol : float, default 1e-3
        Band of the settling criteria, > 0.
    executor : None, 'serial', 'process', 'dask-local' or concurrent.futures.Executor
        Where the parts run, as in :func:`tune`.
    parts : int, optional
        Split the scenarios into this many tasks, >= 1.
    backend : {'numpy', 'jax', 'auto'}, optional
        The engine, as in :func:`tune`.

    Returns
    -------
    dict or list of dict
        Per gain vector: ``objective``, ``constraints`` (value of each), ``violation``,
        ``feasible``, ``n_scenarios``, ``seed``; a list when `gains` is a sequence.

    Raises
    ------
    ValueError
        As :func:`tune` for unknown names, metrics, bad counts or values.

    Examples
    --------
    >>> from rovctl.studies.tuning.search import evaluate_gains
    >>> r = evaluate_gains("ntsmc1", {"controller.k": 1.0}, objective="iae",
    ...                    scenarios=2, t_final=0.5, dt=1e-2)
    >>> sorted(r)
    ['constraints', 'feasible', 'n_scenarios', 'objective', 'seed', 'violation']
    """
    single = isinstance(gains, Mapping)
    rows = [gains] if single else list(gains)
    if not rows or not all(isinstance(g, Mapping) for g in rows):
        raise ValueError("gains must be a dict name -> value or a non-empty list of them")
    names = list(rows[0])
    if not names or any(list(g) != names for g in rows):
        raise ValueError(f"gains: every dict must name the same parameters, got {rows!r}")
    X = np.array([[V.finite(f"gains[{k!r}]", g[k]) for k in names] for g in rows])
    spec = check_spec(loop_or_design)
    loop = loop_of(spec)
    plan = loop_plan(loop)
    plan.require_order("evaluate_gains")
    for i, k in enumerate(names):
        check_param(plan, k, X[:, i], "gains")
    S = V.integer("scenarios", scenarios, minimum=1)
    seed = V.integer("seed", seed, minimum=0)
    ctx, scen_ranges, _ = setup(
        spec,
        loop,
        plan,
        names,
        objective=objective,
        constraints=constraints,
        ranges=ranges,
        params=params,
        quantile=quantile,
        t_final=t_final,
        dt=dt,
        solver=solver,
        tol=tol,
        errors=None,
        control=AUTO,
        n_batch=len(rows) * S,
        executor=executor,
        parts=parts,
        backend=backend,
    )
    close = _open_pool(ctx, executor, spec)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", V.TheoremConditionWarning)
            out = Evaluator(ctx, draw(scen_ranges, S, seed), S).evaluate(X)
    finally:
        close()
    reports = [report(r, S, seed) for r in out]
    return reports[0] if single else reports


def _de():
    from scipy.optimize import differential_evolution

    return differential_evolution


def _check_search(scenarios, validation, seed, validation_seed, generations, popsize, rtol, rec):
    """Check the search's sizes, seeds and DE settings; return them as numbers."""
    S = V.integer("scenarios", scenarios, minimum=1)
    nv = S if validation is None else V.integer("validation", validation, minimum=1)
    seed = V.integer("seed", seed, minimum=0)
    vseed = (
        seed + 1
        if validation_seed is None
        else V.integer("validation_seed", validation_seed, minimum=0)
    )
    generations = V.integer("generations", generations, minimum=1)
    popsize = V.integer("popsize", popsize, minimum=5)
    rtol = V.nonnegative("rtol", rtol)
    rec = V.finite("recombination", rec)
    if not 0.0 <= rec <= 1.0:
        raise ValueError(f"recombination must lie in [0, 1], got {rec!r}")
    return S, nv, seed, vseed, generations, popsize, rtol, rec


def _de_options(seed, popsize, lows, highs, current, generations, rtol) -> dict:
    """Return differential_evolution's options for one vectorized call per generation.

    A seeded Latin hypercube start (the current gains its first member when they lie in
    the ranges), deferred updating, no polishing.
    """
    rng = np.random.default_rng([seed, 1])
    init = _lhs(rng, popsize, lows, highs)
    if current is not None and np.all((current >= lows) & (current <= highs)):
        init[0] = current
    kwargs = {
        "maxiter": generations,
        "init": init,
        "tol": rtol,
        "atol": 0.0,
        "polish": False,
        "vectorized": True,
        "updating": "deferred",
    }
    sig = inspect.signature(_de()).parameters
    kwargs["rng" if "rng" in sig else "seed"] = rng
    return kwargs


def _message(s_tune, cons, objective: str, feasible: bool, success: bool, de) -> str:
    """Say what happened, in words that agree with `feasible` and `success`."""
    if not feasible:
        worst = ", ".join(
            f"{c.text} (got {s_tune['constraints'][c.text]:.6g})"
            for c, gi in zip(cons, s_tune["g"], strict=True)
            if gi > 0.0
        )
        return (
            "infeasible: no gains found in the ranges meet the constraints on the tuning "
            f"scenarios; the least-violating gains are reported, violating {worst} (total "
            f"relative violation {s_tune['violation']:.4g})"
        )
    if not success:
        return (
            f"feasible, but the objective {objective} is not finite for the best gains "
            "(not settled?)"
        )
    gens = f"{int(de.nit)} generation{'' if int(de.nit) == 1 else 's'}"
    return "feasible: the tuned gains meet every constraint on the tuning scenarios; " + (
        f"the search converged in {gens}"
        if de.success
        else f"the search stopped at its limit of {gens}, not converged"
    )


def _pilot(ctx, ev, mid, popsize, generations, executor, limit, bar) -> None:
    """Time a part of a batch of `popsize` members at `mid` gains; refuse a long tuning."""
    parts = min(ctx.n_parts, ev.n)
    rounds = (generations + 2) * math.ceil(parts / worker_count(executor, parts, default="serial"))
    tf, dt, n = ctx.settings["t_final"], ctx.settings["dt"], popsize * ev.n * (generations + 2)
    guard = job_guard(limit, "tune", t_final=tf, dt=dt, n_runs=n, rounds=rounds, bar=bar)
    if guard is not None:
        ev.pilot(np.tile(mid, (popsize, 1)), guard)


def _settings_meta(st, tol, ranges, fixed) -> dict:
    """Return the run settings a tuning result reports."""
    return {
        "t_final": st.t_final,
        "dt": st.dt,
        "solver": st.solver,
        "tol": tol,
        "ranges": {k: list(v) for k, v in ranges.items()},
        "params": fixed,
    }


def _problem(loop_or_design, vary):
    """Return the spec, its loop, the loop's plan and the checked search ranges."""
    spec = check_spec(loop_or_design)
    loop = loop_of(spec)
    plan = loop_plan(loop)
    plan.require_order("tune")
    return spec, loop, plan, check_vary(plan, vary)


def _open_pool(ctx, executor, spec, journal: Journal | None = None):
    """Make the executor once for every generation, check the spec can travel; return close.

    The batches' parts run through a :class:`~rovctl.engine.pools.PoolRunner`: a process
    pool that loses a worker is replaced as a sweep's is. ``close`` also closes the
    `journal`.
    """
    pool, close_pool = make_executor(executor, ctx.n_parts, default="serial")
    ctx.runner = PoolRunner(pool, workers=ctx.n_parts)

    def close():
        try:
            ctx.runner.close()
            close_pool()
        finally:
            if journal is not None:
                journal.close()

    try:
        check_picklable(spec, pool, "loop_or_design")
    except TypeError:
        close()
        raise
    return close
