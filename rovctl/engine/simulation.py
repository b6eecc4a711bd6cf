"""Fixed-step simulation of any python-control system: :func:`simulate`."""

from __future__ import annotations

import copy
from collections.abc import Callable, Mapping

import control as ct
import numpy as np

from ..core import pycontrol
from ..core.config import resolve_backend
from ..core.validation import SimulationError, guard_nonfinite
from .batch import check_settings
from .compiled import fallback, run_if_compiled
from .cost import CostGuard, check_estimate, check_max_seconds, simulate_estimate
from .evaluation import OUT
from .grid import FixedGrid
from .inputs import ExternalInputs
from .plan import LoopPlan, loop_plan
from .settings import check_horizon, check_memory, check_sample_time
from .solvers import FixedStepSolver, get_solver

__all__ = ["default_initial_state", "simulate"]


def default_initial_state(system: ct.InputOutputSystem) -> np.ndarray:
    r"""Return the initial state a system starts from when none is given.

    Each rovctl block carries a default (zeros, except for instance an adaptive
    controller's :math:`\hat h(0)` or the plant's ``x0``); an interconnection
    concatenates its blocks' defaults; states of other systems default to 0.

    Parameters
    ----------
    system : control.InputOutputSystem
        A block or a loop of blocks.

    Returns
    -------
    numpy.ndarray, shape (nstates,)
        Default initial state, in the units of each state.
    """
    return loop_plan(system).x0_default.copy()


def _check_cost(path: str, n_points: int, limit: float, t_final: float, dt: float) -> None:
    """Refuse a run estimated (from its steps alone) to take longer than the limit."""
    check_estimate(
        simulate_estimate(n_points - 1, path),
        limit,
        where="simulate",
        n_runs=None,
        t_final=t_final,
        dt=dt,
        basis=f"{1e3 * simulate_estimate(1, path):g} ms per step on the {path} path",
    )


def _simulate_compiled(plan, tf, step, method, solver, params, blk_params, x0, inputs, limit, be):
    """Run one run of a loop on the compiled engine; None when it falls back (warned).

    The batch engine's compiled path with one run, every output and the state kept on
    the full grid (:func:`rovctl.engine.compiled.run_if_compiled`), returned as
    python-control's :class:`~control.TimeResponseData` with the loop's labels. Its
    memory is that of the python-control path's response (checked by the batch
    engine's settings).
    """
    if not (isinstance(method, type) and issubclass(method, FixedStepSolver)):
        why = f"the solver {solver!r} is adaptive; the compiled engine steps on a fixed grid"
        if be == "jax":
            raise ValueError(f"simulate: backend='jax': {why}")
        fallback("simulate", why)
        return None
    parsed, _ = plan.initial_states(x0, batch=True)
    X0 = plan.stack_states(parsed, 1)
    st = check_settings(plan, tf, step, method, None, 1, False, None, None, None, 1)
    T = st.grid.array()
    ext = ExternalInputs(plan.input_labels, inputs, T)
    guard = CostGuard(limit, "simulate")
    args = (X0, st, ext, (), "simulate", None, guard)
    done = run_if_compiled(be, plan, blk_params, (), *args, states=True)
    if done is None:
        return None
    time, outs, _, finite, nonfinite_time, X = done
    if not finite[0]:
        t = float(nonfinite_time[0])
        raise SimulationError(
            f"non-finite state, derivative or output at t = {t:.6g} s (compiled engine); "
            f"states {plan.state_labels}",
            time=t,
        )
    system = plan.system
    return ct.TimeResponseData(
        time,
        outs[0],
        X[0],
        np.asarray(ext.on_grid(T), dtype=float).reshape(len(plan.input_labels), T.size),
        params=dict(params or {}),
        issiso=system.issiso(),
        output_labels=plan.output_labels,
        input_labels=plan.input_labels,
        state_labels=plan.state_labels,
        sysname=system.name,
        title="Input/output response for " + system.name,
        success=True,
        message="compiled engine (rovctl.engine.compiled)",
    )


def _simulate_sampled(system, t_final, x0, dt, params, inputs, limit) -> ct.TimeResponseData:
    """Simulate a discrete-time system (a sampled loop) on its sample grid.

    Its initial state and parameters are resolved by its loop plan, by the same rules as
    a continuous loop's (:meth:`LoopPlan.initial_states`, :meth:`LoopPlan.resolve_params`).
    """
    tf, step = check_horizon(t_final, system.dt)
    check_sample_time(system, dt)
    plan = loop_plan(system)
    X0 = plan.single_state(plan.initial_states(x0)[0])
    grid = FixedGrid(0.0, tf, step)
    _check_cost("sampled", grid.n_points, limit, tf, step)
    T = grid.array()
    ext = ExternalInputs(list(system.input_labels), inputs, T)
    return ct.input_output_response(_with_params(plan, params), T, ext.on_grid(T), X0)


def _with_params(plan: LoopPlan, params):
    """Return a copy of a discrete-time loop whose blocks hold the resolved ``params``.

    python-control's own ``params`` would reach every block and ignore scoped keys; each
    block gets instead its dict from :meth:`LoopPlan.resolve_params` (``'name'`` for
    every block that has it, ``'block.name'`` for one, unknown keys refused).
    """
    system = plan.system
    if not params:
        return system
    blk_params = plan.resolve_params(params).params
    system = copy.deepcopy(system)
    if isinstance(system, ct.InterconnectedSystem):
        # python-control lays the interconnection's own params (the union of its blocks'
        # defaults) over each block's: clear them so that each block keeps its own.
        system.params = {}
        subs = system.syslist
    else:
        subs = [system]
    for sub, p in zip(subs, blk_params, strict=True):
        sub.params = {k: v for k, v in p.items() if k in sub.params}
    return system


def _one_pass_system(plan: LoopPlan, blk_params: list[dict], ext: ExternalInputs):
    """Return a NonlinearIOSystem evaluating ``plan`` in one ordered pass per call.

    Parameter values are frozen into it (python-control's ``params`` are not used). The
    external inputs come from python-control's ``U`` (interpolated by it) unless one of
    them is a callable, which is then evaluated at the exact stage times.
    """
    rhs, out = plan.scalar_evaluator(blk_params)
    outputs = plan.outputs
    if all(len(t) == 1 and t[0][0] == 1.0 and t[0][1] is OUT for t in outputs):
        sel = [t[0][2] for t in outputs]

        def select(Y, E):
            return [Y[j] for j in sel]

    else:
        getters = [plan.getter(name) for name in plan.output_labels]

        def select(Y, E):
            return [g(Y, E) for g in getters]

    at = ext.at if ext.callable else None

    def updfcn(t, x, u, _):
        return rhs(t, x.tolist(), at(t) if at else u.tolist())

    def outfcn(t, x, u, _):
        E = at(t) if at else np.asarray(u, dtype=float).tolist()
        return select(out(t, np.asarray(x, dtype=float).tolist(), E), E)

    return _loop_system(plan, updfcn, outfcn)


def _loop_system(plan: LoopPlan, updfcn, outfcn) -> ct.NonlinearIOSystem:
    """Return ``updfcn``/``outfcn`` as one system with the loop's signal names."""
    return ct.nlsys(
        updfcn,
        outfcn,
        inputs=plan.input_labels,
        outputs=plan.output_labels,
        states=plan.state_labels,
        name=plan.system.name,
    )


def _python_control_system(plan: LoopPlan, blk_params: list[dict], ext: ExternalInputs):
    """Return the system itself, with the resolved parameters as its blocks' defaults.

    python-control's own evaluation (its repeated passes over the interconnection) runs
    unchanged; only the parameter values differ: every block gets exactly the dict
    :meth:`LoopPlan.resolve_params` gave it (so ``'block.name'`` keys work too).
    """
    system = plan.system
    if isinstance(system, ct.InterconnectedSystem):
        run = copy.copy(system)
        run.syslist = []
        run.nonfinite = {}  # subsystem name -> (t, outputs) of its last non-finite output
        for part, p in zip(plan.parts, blk_params, strict=True):
            sub = copy.copy(part.system)
            sub.params = dict(p)
            if not part.block:
                _guard_overflow(sub)
            _note_nonfinite_outputs(sub, run.nonfinite)
            run.syslist.append(sub)
        run.params = {}
    else:
        run = copy.copy(system)
        run.params = dict(blk_params[0])
        if not plan.parts[0].block:
            _guard_overflow(run)
    if not ext.callable:
        return run
    # A callable input, evaluated at the exact stage times around python-control's path.
    pycontrol.bind_parameters(run)
    at = ext.at

    def updfcn(t, x, u, _):
        return pycontrol.state_derivative(run, t, x, np.asarray(at(t)))

    def outfcn(t, x, u, _):
        return pycontrol.output_value(run, t, x, np.asarray(at(t)))

    wrapper = _loop_system(plan, updfcn, outfcn)
    wrapper.nonfinite = getattr(run, "nonfinite", {})
    return wrapper


def _first_step_failure(run, plan: LoopPlan, X0, ext: ExternalInputs, T) -> str:
    """Say why the first step failed: the non-finite signals at t = 0, or the state."""
    u0 = np.asarray(ext.at(0.0) if ext.callable else ext.on_grid(T)[..., 0], dtype=float)
    with np.errstate(all="ignore"):
        y0 = np.asarray(run.output(0.0, X0, u0.reshape(-1)), dtype=float).reshape(-1)
        dx = np.asarray(run.dynamics(0.0, X0, u0.reshape(-1)), dtype=float).reshape(-1)
    bad = [plan.output_labels[i] for i in np.flatnonzero(~np.isfinite(y0))]
    if bad:
        return f"non-finite output {bad} at t = 0 s (the first step could not be taken)"
    bad = [plan.state_labels[i] for i in np.flatnonzero(~np.isfinite(dx))]
    return f"non-finite derivative of {bad or plan.state_labels} at t = 0 s (the first step)"


def _note_nonfinite_outputs(sub, seen: dict) -> None:
    """Keep in ``seen`` which outputs of ``sub`` its last evaluation left non-finite.

    python-control's iteration of an interconnection reports a NaN signal as an
    "algebraic loop" (NaN never settles); this says which signal it was. Nothing is
    raised here: an intermediate pass may see a non-finite value that the next one fixes.
    """
    fn = sub.outfcn
    if fn is None:
        return
    labels = list(sub.output_labels)

    def noted(t, x, u, params):
        y = fn(t, x, u, params)
        with np.errstate(all="ignore"):
            ok = np.isfinite(np.asarray(y, dtype=float).reshape(-1))
        if ok.all():
            seen.pop(sub.name, None)
        else:
            seen[sub.name] = (float(t), [labels[i] for i in np.flatnonzero(~ok)])
        return y

    sub.outfcn = noted


def _nonfinite_signal_error(run, exc) -> SimulationError | None:
    """Return the SimulationError behind python-control's "algebraic loop" on NaN, or None."""
    seen = getattr(run, "nonfinite", None)
    if not seen or not pycontrol.is_algebraic_loop_error(exc):
        return None
    name, (t, labels) = next(iter(seen.items()))
    return SimulationError(
        f"non-finite output {labels} of {name!r} at t = {t:.6g} s (python-control's "
        "iteration of the loop's signals cannot settle on NaN)",
        time=t,
    )


def _guard_overflow(sub) -> None:
    """Make a user system's overflow a SimulationError, as on the one-pass path."""
    for attr in ("updfcn", "outfcn"):
        fn = getattr(sub, attr)
        if fn is not None:
            setattr(sub, attr, guard_nonfinite(fn))


# Bytes per time point held by input_output_response and the solver: the grid, states
# (solve_ivp's list and its stacked copy), inputs, outputs, plus per-step array objects.
def _series_bytes(plan: LoopPlan, n_points: int) -> float:
    per_point = 8 * (3 + 3 * plan.nstates + 2 * plan.ne + 2 * len(plan.output_labels)) + 250
    return float(per_point) * n_points


def simulate(
    system: ct.InputOutputSystem,
    t_final: float,
    *,
    x0=None,
    dt: float | None = None,
    solver="ode4",
    params: Mapping[str, object] | None = None,
    inputs: float | np.ndarray | Callable | Mapping = 0.0,
    fused: bool = True,
    max_seconds: float | None = None,
    backend: str | None = "numpy",
) -> ct.TimeResponseData:
    r"""Simulate a system on a fixed time grid with a fixed-step solver.

    A convenience wrapper of :func:`control.input_output_response` with
    ``solve_ivp_method=<fixed-step solver>`` and ``t_eval`` the solver's own grid
    (:func:`rovctl.engine.fixed_grid`), so the response is sampled exactly at the
    steps, as Simulink's fixed-step solvers do.

    The system's loop plan (:mod:`rovctl.engine.plan`) evaluates its signals in one ordered
    pass instead of python-control's repeated passes over the interconnection, for
    rovctl blocks and for a user's own systems alike (their feedthrough is probed; see
    :func:`rovctl.engine.plan.probe_feedthrough`); the equations are the same functions and the
    results equal ``input_output_response`` on the interconnection to rounding.
    ``fused=False``, or a loop whose signals form an algebraic loop, runs
    python-control's own evaluation.

    Parameters
    ----------
    system : control.InputOutputSystem
        Any continuous-time python-control system, typically a loop from
        :func:`rovctl.tracking_loop`, or a discrete-time one from
        :func:`rovctl.sampled_loop`.
    t_final : float
        Horizon, s; finite and > 0. The run covers [0, t_final].
    x0 : array_like of shape (nstates,) or dict, optional
        Initial state. A dict maps state labels (``system.state_labels``, e.g.
        ``{'plant_theta': 5, 'plant_q': -2}``) to values and leaves the others at their
        defaults; ``None`` uses :func:`default_initial_state`.
    dt : float, optional
        Step size, s; > 0 and at most `t_final`; default 1e-3, the thesis's. For an
        adaptive `solver`, the output sampling. A discrete-time system (a
        :func:`rovctl.sampled_loop`) runs on its own sample grid (``dt`` may only repeat
        its sample time; `solver` and `fused` do not apply).
    solver : str or scipy.integrate.OdeSolver subclass, default 'ode4'
        ``'ode1'`` ... ``'ode5'`` (Simulink's fixed-step solvers, see
        :mod:`rovctl.engine.solvers`), any :class:`rovctl.engine.solvers.FixedStepSolver`
        subclass, or
        another OdeSolver class (adaptive; `dt` is then the output grid only).
    params : dict, optional
        Parameter overrides: ``'name'`` sets that parameter in every block that has it
        (python-control's rule), ``'block.name'`` (e.g. ``'plant.b'``) in that block only
        and wins. Every key must be a parameter of some block; values are validated as
        the factories validate them (``TypeError`` for a value that is not a number).
    inputs : float, array_like, callable or dict, default 0
        External inputs of the system (e.g. the loop's ``d`` when no disturbance block is
        connected): a number; an array of shape (n_time,) or (ninputs, n_time) on the
        grid (interpolated linearly at the solver's stages, as python-control does); a
        callable ``f(t)`` returning one number or ninputs numbers (evaluated at the exact
        stage times); or a dict ``{input name: any of these}``.
    fused : bool, default True
        Use the one-pass evaluation.
    max_seconds : float, optional
        Limit of the estimated wall time, s (> 0; ``math.inf``: none); default
        :data:`rovctl.engine.cost.MAX_ESTIMATED_SECONDS` (one hour). The estimate is the
        number of steps times :data:`rovctl.engine.cost.SIMULATE_STEP_SECONDS` of the
        path taken (compiled: its compile time and the step time of a short compiled
        pilot, :func:`rovctl.engine.compiled.check_cost`); a longer run is refused before
        it starts.
    backend : {'numpy', 'jax', 'auto'} or None, default 'numpy'
        ``'numpy'``: through :func:`control.input_output_response`, as described above.
        ``'jax'``: the loop runs compiled (:mod:`rovctl.engine.compiled`: the batch
        engine's compiled program with one run, every output and the state kept), for a
        continuous-time loop of rovctl blocks with a fixed-step `solver` and inputs that
        are numbers or arrays on the grid; the response has the same labels and agrees
        with the python-control path to rounding (the same solver on the same grid).
        ``'auto'``: compiled when JAX is installed and the loop compiles, else the
        python-control path with one :class:`rovctl.core.BackendFallbackWarning`. None:
        the configured default (``rovctl.config.defaults['backend']``). `fused` does not
        apply to the compiled engine; a discrete-time loop is compiled once the compiled
        engine runs sampled loops (until then ``'auto'`` falls back).

    Returns
    -------
    control.TimeResponseData
        Time, outputs (``response.outputs``, shape (noutputs, n)), states and inputs,
        with signal labels; indexing by label works as in python-control.

    Raises
    ------
    TypeError
        For a horizon, step, gain or initial state that is not a number.
    ValueError
        For a bad horizon, step, solver name, initial state or parameter, a run whose
        series would not fit in memory, or one estimated to take longer than
        `max_seconds` (naming ``t_final``, ``dt``, the estimate and the limit).
    SimulationError
        When a state or output becomes non-finite; the message names the time and the
        state. Any other exception raised inside a user's system propagates as itself.
    FeedthroughError
        When a user's system reads an input its probed feedthrough map missed.
    ImportError
        With ``backend='jax'`` when JAX is not installed (naming the extra).

    Warns
    -----
    BackendFallbackWarning
        With ``backend='auto'``, once, when the loop runs on the python-control path.

    Examples
    --------
    >>> import warnings, rovctl
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("ignore", rovctl.TheoremConditionWarning)
    ...     loop = rovctl.tracking_loop(rovctl.ntsmc1(), disturbance=rovctl.state_disturbance())
    >>> resp = rovctl.simulate(loop, 1.0, x0={"plant_theta": 5.0, "plant_q": -2.0}, dt=1e-2)
    >>> resp.time.shape, resp.outputs.shape
    ((101,), (12, 101))
    """
    limit = check_max_seconds(max_seconds)
    be = resolve_backend(backend)
    if ct.isdtime(system, strict=True):
        if be != "numpy":
            tf, step = check_horizon(t_final, system.dt)
            check_sample_time(system, dt)
            plan = loop_plan(system)
            blk_params = plan.resolve_params(params).params
            args = (tf, step, get_solver("ode4"), "ode4", params, blk_params, x0, inputs)
            resp = _simulate_compiled(plan, *args, limit, be)
            if resp is not None:
                return resp
        return _simulate_sampled(system, t_final, x0, dt, params, inputs, limit)
    tf, step = check_horizon(t_final, 1e-3 if dt is None else dt)
    method = get_solver(solver)
    plan = loop_plan(system)
    blk_params = plan.resolve_params(params).params
    plan.refresh(blk_params)
    if be != "numpy":
        resp = _simulate_compiled(
            plan, tf, step, method, solver, params, blk_params, x0, inputs, limit, be
        )
        if resp is not None:
            return resp
    parsed, _ = plan.initial_states(x0)
    X0 = plan.single_state(parsed)
    grid = FixedGrid(0.0, tf, step)
    check_memory(_series_bytes(plan, len(grid)), "the response's time series", t_final=tf, dt=step)
    one_pass = fused and plan.schedulable
    _check_cost("one-pass" if one_pass else "python-control", len(grid), limit, tf, step)
    T = grid.array()
    ext = ExternalInputs(plan.input_labels, inputs, T)
    if one_pass:
        run = _one_pass_system(plan, blk_params, ext)
    else:
        run = _python_control_system(plan, blk_params, ext)
    U = 0.0 if ext.callable else ext.on_grid(T)
    fixed = isinstance(method, type) and issubclass(method, FixedStepSolver)
    try:
        resp = ct.input_output_response(
            run,
            T,
            U,
            X0,
            solve_ivp_method=method,
            solve_ivp_kwargs={"dt": step} if fixed else {},
            ignore_errors=True,
        )
    except ValueError as exc:
        if not pycontrol.is_one_point_response_error(exc):
            raise
        raise SimulationError(_first_step_failure(run, plan, X0, ext, T), time=0.0) from exc
    except RuntimeError as exc:
        err = _nonfinite_signal_error(run, exc)
        if err is None:
            raise
        raise err from exc
    if not resp.success:
        # The solver stopped at the first step it could not complete (a non-finite
        # state): the response holds the steps before it.
        k = min(resp.time.size, T.size - 1)
        raise SimulationError(
            f"{resp.message}; states {plan.state_labels}".replace("solve_ivp failed: ", ""),
            time=float(T[k]),
        )
    if ext.callable:
        resp.u = ext.on_grid(T)
    bad = ~np.isfinite(resp.outputs.reshape(resp.noutputs, -1))
    if bad.any():
        j = int(np.argmax(bad.any(axis=0)))
        names = [plan.output_labels[i] for i in np.flatnonzero(bad[:, j])]
        raise SimulationError(
            f"non-finite output {names} at t = {resp.time[j]:.6g} s", time=float(resp.time[j])
        )
    return resp
