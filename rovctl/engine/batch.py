r"""Batch simulation: many closed-loop runs of one loop at once, :func:`simulate_batch`.

The batch engine executes the loop's plan (:mod:`rovctl.engine.plan`) with every signal a NumPy
array over the runs: states of shape ``(nstates, n_runs)``, initial states and parameters
(the plant's and the controller's separately, so model mismatch can be drawn) varying
along that batch axis. rovctl blocks run their own kernels (written once in
:mod:`rovctl.blocks.controllers.ntsmc`, :mod:`rovctl.blocks.plants`, ...) with the array backend;
a user's
own systems run through their ``updfcn`` / ``outfcn``, batched when they broadcast over
the trailing axis and run by run otherwise (:class:`rovctl.PerRunFallbackWarning`).

There is no second copy of any equation or of the stepping: the engine steps with
:func:`rovctl.engine.solvers.rk_step` and the Butcher tableau of the same solver class on the
same grid, reusing the end-of-step derivative as the next step's first stage, as
:class:`rovctl.engine.solvers.FixedStepSolver` does. A run of the batch therefore agrees with
:func:`control.input_output_response` on the same loop to rounding (the tests require
1e-9 relative on every signal).

The performance criteria (eqs. 5.3-5.5, ISE, the chattering index, final errors,
settling times) are accumulated while stepping (:class:`rovctl.engine.recorder.Recorder`), so a
metrics-only batch keeps no time series and its memory does not grow with the horizon.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import control as ct
import numpy as np

from ..core import validation as V
from ..core.config import resolve_backend
from ..core.progress import progress_bar
from ..core.records import RunTable
from .compiled import run_if_compiled
from .cost import CostGuard, check_max_seconds
from .grid import FixedGrid
from .inputs import ExternalInputs
from .plan import LoopPlan, loop_plan
from .recorder import Recorder
from .replay import rate_label, rate_point
from .settings import check_horizon, check_memory, check_sample_time, fixed_step_tableau
from .solvers import rk_step

__all__ = ["AUTO", "BatchResult", "Settings", "run_batch", "simulate_batch", "warn_nonfinite"]

AUTO = "auto"
"""Default of ``errors`` / ``control``: the loop's ``e1``, ``e2`` / ``u`` where it has them."""


@dataclass
class BatchResult(RunTable):
    r"""Result of :func:`simulate_batch`: time series and per-run metrics.

    Attributes
    ----------
    time : numpy.ndarray, shape (n_time,), or None
        Sample times, s: the solver grid ``fixed_grid(0, t_final, dt)`` taken every
        `decimate`-th point; None for a metrics-only batch.
    outputs : numpy.ndarray, shape (n_runs, n_outputs, n_time), or None
        The kept signals at ``time`` (``None`` with ``metrics_only=True``). A run that
        went non-finite holds NaN from its first non-finite sample on.
    output_labels : list of str
        Names of the kept signals, in the order of the second axis of `outputs`.
    metrics : dict of str to numpy.ndarray, shape (n_runs,)
        Per-run criteria, accumulated on the full (undecimated) grid with the trapezoidal
        rule as :mod:`rovctl.analysis.metrics` computes them: ``IAE_<e>``, ``ITAE_<e>``,
        ``ISE_<e>`` for each error signal, ``ISV`` of the control signal (eqs. 5.3-5.5),
        ``total_variation_rate``, ``reversals_per_second`` and ``peak_u`` (the largest
        ``|u|`` on the grid) of the control signal
        (:func:`rovctl.chattering_index`), ``hf_power_fraction`` (only when the full,
        undecimated control series is kept on a uniform grid), ``final_<e>`` (the error
        at ``t_final``), ``settle_<signal>`` (:func:`rovctl.analysis.settling_time`, ``inf``
        when not settled) and, with `at_settle`, ``<y>_at_settle_<signal>`` (signal ``y``
        at that settling sample). NaN for runs that went non-finite.
    finite : numpy.ndarray of bool, shape (n_runs,)
        ``False`` for a run whose state, state derivative, a kept signal or an integrand of
        its metrics (e.g. ``e1**2``) became non-finite; such a run is frozen at that step
        and excluded from its metrics.
    nonfinite_time : numpy.ndarray, shape (n_runs,)
        Time of the first non-finite value, s; NaN for finite runs.
    meta : dict
        The settings: ``t_final``, ``dt``, ``solver``, ``errors``, ``control``.
    """

    time: np.ndarray | None
    outputs: np.ndarray | None
    output_labels: list[str]
    metrics: dict[str, np.ndarray]
    finite: np.ndarray
    nonfinite_time: np.ndarray
    meta: dict = field(default_factory=dict)

    def _meta(self) -> dict:
        return dict(self.meta)

    def signal(self, label: str) -> np.ndarray:
        """Return one kept signal for every run, shape (n_runs, n_time).

        Parameters
        ----------
        label : str
            Name of a kept signal.

        Returns
        -------
        numpy.ndarray
            Its samples.
        """
        if self.outputs is None:
            raise ValueError("no time series were kept (metrics_only=True)")
        if label not in self.output_labels:
            raise ValueError(f"label: {label!r} is not a kept output; have {self.output_labels}")
        return self.outputs[:, self.output_labels.index(label), :]


# --- settings -------------------------------------------------------------------------------


@dataclass(frozen=True)
class Settings:
    """Checked settings of a batch run (:func:`check_settings`)."""

    t_final: float
    dt: float
    solver: str
    tableau: object
    keep: list[str] | None
    decimate: int
    errors: tuple[str, ...]
    control: str | None
    settling: dict[str, float]
    grid: FixedGrid


def _names(plan: LoopPlan, names, what: str) -> list[str]:
    if isinstance(names, str):
        names = [names]
    out = []
    for name in names:
        if not isinstance(name, str):
            raise TypeError(f"{what} must name signals (str), got {name!r}")
        try:
            plan.signal(name)
        except ValueError as exc:
            raise ValueError(f"{what}: {exc}") from None
        out.append(name)
    return out


def check_settings(
    plan: LoopPlan,
    t_final,
    dt,
    solver,
    outputs,
    decimate,
    metrics_only,
    errors,
    control,
    settling,
    n_runs: int,
) -> Settings:
    """Validate the settings of a batch run; refuse runs that would not fit in memory.

    Parameters
    ----------
    plan : LoopPlan
        The loop's plan.
    t_final, dt, solver, outputs, decimate, metrics_only, errors, control, settling
        As in :func:`simulate_batch`.
    n_runs : int
        Batch size (for the memory estimate).

    Returns
    -------
    Settings
        The checked settings.
    """
    tf, step = check_horizon(t_final, dt)
    tableau = fixed_step_tableau(solver)
    decimate = V.integer("decimate", decimate, minimum=1)
    labels = plan.output_labels
    if isinstance(errors, str) and errors == AUTO:
        errors = [e for e in ("e1", "e2") if e in labels]
    elif errors is None:
        errors = []
    errors = tuple(_names(plan, errors, "errors"))
    if isinstance(control, str) and control == AUTO:
        control = "u" if "u" in labels else None
    if control is not None:
        control = _names(plan, [control], "control")[0]
    if settling is not None and not isinstance(settling, Mapping):
        raise TypeError(f"settling must be a dict signal -> tol, got {settling!r}")
    checked = {}
    for s, tol in (settling or {}).items():
        _names(plan, [s], "settling")
        v = V.number(f"settling[{s!r}]", tol)
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"settling[{s!r}] must be a finite tolerance > 0, got {tol!r}")
        checked[s] = v
    if metrics_only:
        keep = None
    else:
        keep = list(labels) if outputs is None else _names(plan, outputs, "outputs")
    grid = FixedGrid(0.0, tf, step)
    # Whatever is kept: states, stages and buffers, every signal and a few temporaries
    # per signal, the recorder's accumulators -- per run.
    per_run = plan.nstates * (tableau.n_stages + 4) + 4 * (plan.ny + plan.nu_sub) + 64
    if keep is not None:
        nt = (len(grid) - 1) // decimate + 1
        what = f"the time series of {len(keep)} signals x {n_runs} runs"
        check_memory(
            8.0 * (nt * (len(keep) * n_runs + 1) + per_run * n_runs),
            what,
            t_final=tf,
            dt=step,
        )
    else:
        check_memory(8.0 * per_run * n_runs, f"the arrays of {n_runs} runs", t_final=tf, dt=step)
    name = solver if isinstance(solver, str) else getattr(solver, "__name__", str(solver))
    return Settings(tf, step, str(name), tableau, keep, decimate, errors, control, checked, grid)


def _batch_size(n_runs, lengths: dict[str, int]) -> int:
    if n_runs is not None:
        n = V.integer("n_runs", n_runs, minimum=1)
        for name, m in lengths.items():
            if m != n:
                raise ValueError(f"{name} has {m} runs along its batch axis, n_runs = {n}")
        return n
    sizes = set(lengths.values())
    if len(sizes) > 1:
        desc = ", ".join(f"{k} has {v}" for k, v in lengths.items())
        raise ValueError(f"batch axes of different lengths: {desc}")
    return sizes.pop() if sizes else 1


# --- the engine ---------------------------------------------------------------------------


def _compact(good, y, K, Y, blk_params, arrays):
    """Keep only the live runs in every per-run array (states, stages, params, signals)."""
    y = np.ascontiguousarray(y[:, good])
    K = np.ascontiguousarray(K[:, :, good])
    for i, k in arrays:
        blk_params[i][k] = blk_params[i][k][good]
    Y = [v[good] if isinstance(v, np.ndarray) and v.ndim else v for v in Y]
    return y, K, np.empty_like(y), np.empty_like(y), np.empty_like(y), Y


def _integrate(rhs, ctx, X0, blk_params, per_run, grid, tableau, ext, rec, bar, guard) -> None:
    ns, n = X0.shape
    arrays = list(per_run)  # the per-run parameter arrays, compacted with the runs
    if ext.constant:
        E0 = ext.at(0.0)

        def at(t):
            return E0

    else:
        at = ext.at

    def f(t, yy, k):
        rhs(t, yy, k, at(t))

    K = np.zeros((tableau.n_stages, ns, n))
    y = X0.copy()
    y_new, stage, tmp = np.empty_like(y), np.empty_like(y), np.empty_like(y)
    npts = grid.n_points
    every = max(1, npts // 200)
    lap = -1 if guard is None else 1  # the step at which the cost guard times next
    t = grid.time(0)
    E = at(t)
    Y = rhs(t, y, K[0], E)

    def moved():  # the signals at the state moved along its derivative (the rates)
        return rhs.outputs(t, rate_point(y, K[0]), E)

    for k in range(npts):
        if k:
            t_old, t = t, grid.time(k)
            rk_step(f, t_old, t, y, K, tableau, stage, y_new, tmp)
            E = at(t)
            Y = rhs(t, y_new, K[0], E)
            y, y_new = y_new, y
        check = float(y.sum()) + float(K[0].sum()) + rec.fill(k, Y, E, moved)
        if not math.isfinite(check):
            good = np.isfinite(y).all(axis=0) & np.isfinite(K[0]).all(axis=0) & ~rec.bad_runs()
            if not good.all():
                rec.kill(good, t)
                if not good.any():
                    return
                y, K, y_new, stage, tmp, Y = _compact(good, y, K, Y, blk_params, arrays)
                ctx.n = y.shape[1]
        rec.accumulate(k, Y, E)
        if bar is not None and (k % every == 0 or k == npts - 1):
            bar.update(k + 1 - bar.n)
        if k == lap:
            lap = guard.lap(k)


def _take(values, live):
    """Return the live runs' entries of a list of signals (arrays over runs, or numbers)."""
    return [v[live] if isinstance(v, np.ndarray) and v.ndim else v for v in values]


def _iterate(rhs, X0, grid, ext, rec, bar, guard) -> None:
    """Iterate a discrete-time loop on its sample grid: ``x[k+1] = f(t[k], x[k], u[k])``.

    The plan's evaluation gives the signals at sample ``k`` and writes the next states
    (each subsystem's update, for a :func:`rovctl.discretize`'d one its Runge-Kutta
    substeps) into ``y_new``. A run that goes non-finite is dropped from the recorder
    and left running on (its NaN stays in its own column: the kernels are elementwise).
    """
    at = ext.at
    y = X0.copy()
    y_new = np.empty_like(y)
    npts = grid.n_points
    every = max(1, npts // 200)
    live = None  # indices of the live runs once some went non-finite
    lap = -1 if guard is None else 1  # the step at which the cost guard times next
    for k in range(npts):
        t = grid.time(k)
        E = at(t)
        Y = rhs(t, y, y_new, E)
        if live is not None:
            Y, E, state = _take(Y, live), _take(E, live), y[:, live]
        else:
            state = y
        check = float(state.sum()) + rec.fill(k, Y, E)
        if not math.isfinite(check):
            good = np.isfinite(state).all(axis=0) & ~rec.bad_runs()
            if not good.all():
                rec.kill(good, t)
                live = np.flatnonzero(good) if live is None else live[good]
                if live.size == 0:
                    return
                Y, E = _take(Y, np.flatnonzero(good)), _take(E, np.flatnonzero(good))
        rec.accumulate(k, Y, E)
        y, y_new = y_new, y
        if bar is not None and (k % every == 0 or k == npts - 1):
            bar.update(k + 1 - bar.n)
        if k == lap:
            lap = guard.lap(k)


def run_batch(
    loop,
    t_final,
    *,
    n_runs=None,
    x0=None,
    params=None,
    dt=None,
    solver="ode4",
    inputs=0.0,
    outputs=None,
    decimate=1,
    metrics_only=False,
    errors=AUTO,
    control=AUTO,
    settling=None,
    progress=None,
    validate=True,
    where="simulate_batch",
    rates=(),
    guard: CostGuard | None = None,
    at_settle=None,
    backend=None,
) -> BatchResult:
    """Run :func:`simulate_batch` with optional validation (sweeps validate once, up front).

    Parameters
    ----------
    loop, t_final, n_runs, x0, params, dt, solver, inputs, outputs, decimate, metrics_only
        As in :func:`simulate_batch`.
    errors, control, settling, progress, at_settle
        As in :func:`simulate_batch`.
    validate : bool, default True
        Run the blocks' validators on the parameters.
    where : str, default 'simulate_batch'
        Caller name for warnings and messages.
    rates : sequence of str, default ()
        Signals whose rate along the state motion (:mod:`rovctl.engine.replay`) to keep
        after the kept outputs, labelled :func:`rovctl.engine.replay.rate_label`; needs
        kept series and a continuous-time loop.
    guard : CostGuard, optional
        Times the first steps, estimates the job's wall time and refuses it past its
        limit (:mod:`rovctl.engine.cost`); None: no estimate.
    backend : {'numpy', 'jax', 'auto'}, optional
        As in :func:`simulate_batch` (None: the configured default).

    Returns
    -------
    BatchResult
        The result (no non-finite warning is issued here).
    """
    backend = resolve_backend(backend)
    plan = loop_plan(loop)
    blk_params, plengths, per_run = plan.resolve_params(params, batch=True, validate=validate)
    plan.refresh(blk_params, per_run)
    plan.require_order(where)
    parsed, xlengths = plan.initial_states(x0, batch=True)
    n = _batch_size(n_runs, {**xlengths, **plengths})
    if plan.dt:  # a discrete-time loop runs on its sample grid, as in rovctl.simulate
        dt = check_sample_time(loop, dt)
        solver = "ode4"  # not used (nor checked, as in rovctl.simulate)
    elif dt is None:
        dt = 1e-3
    st = check_settings(
        plan,
        t_final,
        dt,
        solver,
        outputs,
        decimate,
        metrics_only,
        errors,
        control,
        settling,
        n,
    )
    rates = _names(plan, rates, "rates")
    if rates and (st.keep is None or plan.dt):
        raise ValueError(
            "rates: a rate is kept with the time series of a continuous-time loop "
            "(not with metrics_only=True, nor for a discrete-time loop)"
        )
    X0 = plan.stack_states(parsed, n)
    grid = st.grid
    needs_array = st.keep is not None or inputs_on_grid(inputs)
    T = grid.array() if needs_array else None
    ext = ExternalInputs(plan.input_labels, inputs, T)
    at_settle = _check_at_settle(plan, at_settle, st.settling)
    done = run_if_compiled(
        backend, plan, blk_params, per_run, X0, st, ext, rates, where, at_settle, guard
    )
    if done is not None:
        return _result(plan, st, rates, *done)
    rhs, ctx = plan.array_evaluator(blk_params, X0, where=where, per_run=per_run)
    rec = Recorder.of(plan, st, n, rates=rates, at_settle=at_settle)
    bar = progress_bar(progress, grid.n_points, where, "step", delay=2.0)
    if guard is not None and not guard.watch(grid.n_points, n, st.t_final, st.dt, bar):
        guard = None
    try:
        with np.errstate(all="ignore"):
            if plan.dt:
                _iterate(rhs, X0, grid, ext, rec, bar, guard)
            else:
                args = (grid, st.tableau, ext, rec, bar, guard)
                _integrate(rhs, ctx, X0, blk_params, per_run, *args)
            time = T[:: st.decimate] if st.keep is not None else None
            outs, metrics = rec.result(time)
    finally:
        if bar is not None:
            bar.close()
    return _result(plan, st, rates, time, outs, metrics, rec.finite, rec.nonfinite_time)


def _result(plan, st, rates, time, outs, metrics, finite, nonfinite_time) -> BatchResult:
    return BatchResult(
        time=time,
        outputs=outs,
        output_labels=[] if st.keep is None else [*st.keep, *map(rate_label, rates)],
        metrics=metrics,
        finite=finite,
        nonfinite_time=nonfinite_time,
        meta={
            "t_final": st.t_final,
            "dt": st.dt,
            "solver": "discrete" if plan.dt else st.solver,
            "errors": list(st.errors),
            "control": st.control,
        },
    )


def _check_at_settle(plan: LoopPlan, at_settle, settling) -> dict[str, list[str]]:
    """Check ``{settling signal: signals}``: each key among `settling`, names known."""
    if at_settle is None:
        return {}
    if not isinstance(at_settle, Mapping):
        raise TypeError(f"at_settle must be a dict signal -> signals, got {at_settle!r}")
    out = {}
    for s, names in at_settle.items():
        if s not in settling:
            raise ValueError(
                f"at_settle: {s!r} has no settling band; give it in settling (have "
                f"{sorted(settling)})"
            )
        out[s] = _names(plan, names, f"at_settle[{s!r}]")
    return out


def inputs_on_grid(inputs) -> bool:
    """Return True when some external input is given as an array on the time grid."""
    if isinstance(inputs, Mapping):
        return any(inputs_on_grid(v) for v in inputs.values())
    return not (inputs is None or callable(inputs) or np.ndim(inputs) == 0)


def simulate_batch(
    loop: ct.NonlinearIOSystem,
    t_final: float,
    *,
    n_runs: int | None = None,
    x0=None,
    params: Mapping | None = None,
    dt: float | None = None,
    solver="ode4",
    inputs: float | np.ndarray | Callable | Mapping = 0.0,
    outputs: Sequence[str] | None = None,
    decimate: int = 1,
    metrics_only: bool = False,
    errors: Sequence[str] | str | None = AUTO,
    control: str | None = AUTO,
    settling: Mapping[str, float] | None = None,
    progress: bool | None = None,
    max_seconds: float | None = None,
    at_settle: Mapping[str, Sequence[str]] | None = None,
    backend: str | None = None,
) -> BatchResult:
    r"""Simulate a batch of runs of a loop at once.

    Every signal of the loop is evaluated for all runs together (NumPy arrays of shape
    ``(n_runs,)``) in the order of the loop's plan (:mod:`rovctl.engine.plan`) and integrated
    with the same fixed-step Runge-Kutta method and grid as :func:`rovctl.simulate`. Each
    run equals the corresponding :func:`control.input_output_response` run to rounding.
    The loop may hold any :class:`control.NonlinearIOSystem`: rovctl's blocks, a user's
    ``control.nlsys`` written with NumPy operations (called with states of shape
    ``(nstates, n_runs)``; one whose functions do not broadcast is called run by run,
    with a :class:`rovctl.PerRunFallbackWarning`), linear ``control.ss`` systems.

    Parameters
    ----------
    loop : control.NonlinearIOSystem
        An interconnection (e.g. :func:`rovctl.tracking_loop`,
        ``rovctl.blocks.thesis_loop("ntsmc1")``, or a user's ``control.interconnect``)
        or a single system.
    t_final : float
        Horizon, s; finite and > 0.
    n_runs : int, optional
        Batch size, >= 1. Default: the length of the array-valued entries of `x0` and
        `params` (all must agree), or 1 when every value is a scalar.
    x0 : array_like of shape (n_runs, nstates) or (nstates,), or dict, optional
        Initial states. A dict maps state labels (``loop.state_labels``, e.g.
        ``'plant_theta'``) to a scalar or an array of shape (n_runs,); other states
        keep their defaults (:func:`rovctl.default_initial_state`), as does every state
        when `x0` is None.
    params : dict, optional
        Parameter overrides: a key ``'name'`` applies to every block with that parameter
        (python-control's semantics), a key ``'block.name'`` (e.g. ``'controller.k'``,
        ``'plant.b'``) to that block only and wins over ``'name'``. Values are numbers or
        arrays of shape (n_runs,). Each rovctl block's validator checks the values (for
        an array: its minimum, maximum and smallest-magnitude entry, which covers the
        validators' range checks); theorem-condition warnings are issued once each.
    dt : float, optional
        Step, s; in (0, t_final]; default 1e-3. A discrete-time loop (a
        :func:`rovctl.sampled_loop`) runs on its own sample grid, as in
        :func:`rovctl.simulate` (``dt`` may only repeat its sample time; `solver` does
        not apply): each sample evaluates the loop's signals in the plan's order and
        applies every block's update, a discretized block's being the same Runge-Kutta
        substeps (:class:`rovctl.engine.sampled.Sampling`) on its continuous system's batched
        equations.
    solver : str or FixedStepSolver subclass, default 'ode4'
        Fixed-step method ``'ode1'`` ... ``'ode5'`` or a
        :class:`rovctl.engine.solvers.FixedStepSolver` subclass.
    inputs : float, array_like, callable or dict, default 0
        External inputs of the loop, the same for every run, as in
        :func:`rovctl.simulate`: a number, an array on the grid (shape (n_time,) or
        (ninputs, n_time)), a callable ``f(t)``, or a dict by input name.
    outputs : sequence of str, optional
        Signals to keep as time series: loop outputs or any block's signal as
        ``'block.signal'``; default all of ``loop.output_labels``.
    decimate : int, default 1
        Keep every `decimate`-th grid point in the time series (metrics always use the
        full grid); >= 1.
    metrics_only : bool, default False
        Keep no time series (``BatchResult.outputs`` is None); memory is then
        independent of the horizon.
    errors : sequence of str, 'auto' or None, default 'auto'
        Signals treated as errors: IAE, ITAE, ISE (eqs. 5.3, 5.4) and final value.
        ``'auto'``: the loop's ``e1`` and ``e2`` outputs, those it has.
    control : str, 'auto' or None, default 'auto'
        Signal treated as the control input: ISV (eq. 5.5) and the chattering index
        (total variation rate, reversals per second; the high-frequency power fraction
        only when its full undecimated series is kept). ``'auto'``: the loop's ``u``
        output if it has one; None skips these.
    settling : dict of str to float, optional
        ``{signal: tol}``: settling time of ``|signal|`` into the band ``tol`` (> 0), as
        :func:`rovctl.analysis.settling_time` defines it (``inf`` if outside at ``t_final``).
    progress : bool, optional
        Show a tqdm progress bar on stderr; default only when stderr is a terminal and
        the run lasts more than two seconds (the NumPy engine only). Its postfix shows the
        estimated wall time.
    max_seconds : float, optional
        Limit of the estimated wall time, s (> 0; ``math.inf``: none); default
        :data:`rovctl.engine.cost.MAX_ESTIMATED_SECONDS` (one hour). The estimate is the
        time of this run's first steps (from the second, for at least 25 ms)
        extrapolated to its horizon (:mod:`rovctl.engine.cost`): a longer job is refused
        after those steps. On the compiled engine: its compile time plus the step time of
        a short compiled pilot, taken only when the job is not obviously short
        (:func:`rovctl.engine.compiled.check_cost`); a longer job is refused before it runs.
    at_settle : dict of str to sequence of str, optional
        ``{settling signal: signals}``: the signals' values at that signal's settling
        time, read on the full grid (the settling sample itself, not an interpolation
        of a decimated series); metrics ``<signal>_at_settle_<settling signal>``, NaN
        when it has not settled. Each key must be a key of `settling`.
    backend : {'numpy', 'jax', 'auto'}, optional
        The engine: ``'numpy'`` (every loop), ``'jax'`` (the compiled engine of
        :mod:`rovctl.engine.compiled`, the same numbers to 1e-9: a loop of rovctl blocks,
        continuous or sampled, any external inputs; needs the
        optional extra, ``pip install 'rovctl[jax]'``) or ``'auto'`` (compiled when JAX
        is installed and the loop compiles, else NumPy with a
        :class:`rovctl.core.BackendFallbackWarning` saying why; without JAX, said once
        per process). Default None: the configured default,
        ``rovctl.config.defaults['backend']`` (:func:`rovctl.set_defaults`, the
        environment variable ``ROVCTL_BACKEND``), ``'auto'`` unless set. See the docs'
        performance page.

    Returns
    -------
    BatchResult
        Time, outputs ``(n_runs, n_outputs, n_time)`` (or None), metrics per run, and the
        ``finite`` / ``nonfinite_time`` flags. A run whose state or signals become
        non-finite is frozen at that step (the others continue), flagged, and its metrics
        are NaN: it is never averaged in.

    Raises
    ------
    TypeError
        For values that are not numbers (horizon, step, parameters, initial states).
    ValueError
        For a bad horizon, step, solver (an adaptive one included), names, shapes,
        batch axes of different lengths, parameter values, an algebraic loop, series
        that would not fit in memory (the message names ``t_final`` and ``dt``), or a job
        estimated to take longer than `max_seconds` (the message names ``t_final``,
        ``dt``, ``n_runs``, the estimate and the limit), an unknown ``backend``, or with
        ``backend='jax'`` a loop that cannot be compiled
        (:class:`rovctl.engine.compiled.CompileError`, naming the block and why).
    ImportError
        With ``backend='jax'`` when JAX is not installed (naming the extra).

    Warns
    -----
    RuntimeWarning
        Once, at the end, when any run went non-finite: their count, the first run
        indices and the earliest non-finite time.
    PerRunFallbackWarning
        For a system whose functions do not broadcast over the batch axis.
    BackendFallbackWarning
        With ``backend='auto'``, once, when the loop runs on the NumPy engine (for want
        of JAX: once per process).

    Examples
    --------
    >>> import numpy as np, rovctl
    >>> from rovctl.studies.thesis import thesis_loop
    >>> res = rovctl.simulate_batch(
    ...     thesis_loop("ntsmc1"), 0.5, dt=1e-2, metrics_only=True,
    ...     x0={"plant_theta": [5.0, 4.0, 3.0]}, params={"plant.b": 2.2},
    ... )
    >>> res.metrics["IAE_e1"].shape, bool(res.finite.all())
    ((3,), True)
    """
    res = run_batch(
        loop,
        t_final,
        n_runs=n_runs,
        x0=x0,
        params=params,
        dt=dt,
        solver=solver,
        inputs=inputs,
        outputs=outputs,
        decimate=decimate,
        metrics_only=metrics_only,
        errors=errors,
        control=control,
        settling=settling,
        progress=progress,
        validate=True,
        guard=CostGuard(check_max_seconds(max_seconds), "simulate_batch"),
        at_settle=at_settle,
        backend=backend,
    )
    warn_nonfinite(res.finite, res.nonfinite_time, "simulate_batch", stacklevel=3)
    return res


def warn_nonfinite(finite, nonfinite_time, where: str, *, stacklevel: int = 2) -> None:
    """Issue one RuntimeWarning naming the runs that went non-finite (none: no warning).

    Parameters
    ----------
    finite : array_like of bool
        Per-run finite flags.
    nonfinite_time : array_like
        Per-run times of the first non-finite value, s.
    where : str
        Caller name for the message.
    stacklevel : int, default 2
        As for :func:`warnings.warn`.
    """
    bad = np.flatnonzero(~np.asarray(finite, dtype=bool))
    if bad.size == 0:
        return
    shown = ", ".join(str(int(i)) for i in bad[:5]) + (", ..." if bad.size > 5 else "")
    t_first = float(np.nanmin(np.asarray(nonfinite_time, dtype=float)[bad]))
    warnings.warn(
        f"{where}: {bad.size} of {np.size(finite)} runs went non-finite (runs {shown}); "
        f"first non-finite value at t = {t_first:.6g} s. Their metrics are NaN and "
        "flagged False in `finite`.",
        RuntimeWarning,
        stacklevel=stacklevel,
    )
