r"""The controller as it runs on a computer: blocks discretized at a sample time ``Ts``.

:func:`discretize` turns a continuous :class:`control.NonlinearIOSystem` into a
discrete-time one (``dt = Ts``): over one sample its inputs are held (zero-order hold)
and its states are advanced by ``substeps`` steps of a fixed-step Runge-Kutta method of
:mod:`rovctl.engine.solvers` (the same Butcher tables and the same step function,
:func:`rovctl.engine.solvers.rk_step`). Its outputs are the continuous system's outputs at the
sample instants.

- A **plant** (or the plant with its reference and disturbance, the continuous world a
  digital controller samples) is discretized with a fine method: ``'ode4'`` with
  ``substeps = Ts / dt`` integrates it at the solver step ``dt`` between samples.
- A **controller** is discretized the way a digital implementation advances its
  internal integrators (integral surface, adaptive gain, integrated reaching law): by
  default one forward-Euler step per sample (``method='ode1'``, ``substeps=1``),
  :math:`z_{k+1} = z_k + T_s f(z_k, y_k)` with the measurements :math:`y_k` of the
  sample; its output :math:`u_k` is computed from the same samples and held until the
  next one.

:func:`sampled_loop` connects the two by name with :func:`control.interconnect` into a
discrete-time loop that :func:`control.input_output_response` simulates on the sample
grid.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import control as ct
import numpy as np

from ..blocks import hardware
from ..blocks.block import Block
from ..blocks.loops import assemble_by_name
from ..blocks.plants import rov_pitch_plant
from ..blocks.signals import thesis_reference
from ..core import validation as V
from .compiled_sampled import SampledStructure, Static
from .discrete import Discretized
from .evaluation import combination
from .plan import loop_plan
from .settings import fixed_step_tableau
from .simulation import default_initial_state
from .solvers import rk_step

__all__ = ["METHOD_ALIASES", "Sampling", "discretize", "sampled_loop"]

METHOD_ALIASES = {"euler": "ode1", "heun": "ode2", "rk4": "ode4"}
"""Common names of the fixed-step methods (:mod:`rovctl.engine.solvers` names also work)."""


def _method(method):
    if isinstance(method, str):
        method = METHOD_ALIASES.get(method.lower(), method)
    return fixed_step_tableau(method)


def discretize(
    system: ct.NonlinearIOSystem,
    Ts: float,
    *,
    method: str | type = "ode4",
    substeps: int = 1,
    name: str | None = None,
    states: Sequence[str] | None = None,
    inputs: Sequence[str] | None = None,
    outputs: Sequence[str] | None = None,
) -> Discretized:
    r"""Return the sampled-data version of a continuous system, with ``dt = Ts``.

    The update holds the inputs over the sample and takes ``substeps`` steps of
    ``method`` with :math:`h = T_s/m`:

    .. math::

        x_{k+1} = \Phi_h^m(t_k, x_k; u_k), \qquad y_k = g(t_k, x_k, u_k)

    where :math:`\Phi_h` is one step of the Runge-Kutta method on
    :math:`\dot x = f(t, x, u_k)`. With ``method='rk4'`` (``'ode4'``) and
    ``substeps=m``, one update equals m classic RK4 steps of the continuous system with
    the input held.

    Parameters
    ----------
    system : control.NonlinearIOSystem
        A continuous-time system (``dt = 0``), a rovctl block, a user's ``ct.nlsys`` or
        an interconnection; a static system (no states) is sampled.
    Ts : float
        Sample time, s; finite and > 0.
    method : str or type, default 'ode4'
        ``'ode1'`` ... ``'ode5'``, ``'euler'``, ``'heun'``, ``'rk4'`` or a
        :class:`rovctl.engine.solvers.FixedStepSolver` subclass.
    substeps : int, default 1
        Steps per sample, >= 1.
    name : str, optional
        Name of the result (default: the system's).
    states, inputs, outputs : list of str, optional
        Signal names of the result (default: the system's).

    Returns
    -------
    rovctl.engine.discrete.Discretized
        A :class:`control.NonlinearIOSystem` in discrete time, ``dt = Ts``, with the
        system's inputs, outputs and parameters (overridable through
        ``input_output_response(..., params=...)``); its ``initial_state`` is the
        system's default initial state (a rovctl block's ``x0``), which
        :func:`rovctl.simulate` starts from.

    Raises
    ------
    ValueError
        If ``Ts`` is not finite and > 0, ``substeps < 1``, the method is unknown or the
        system is already discrete-time.

    Examples
    --------
    One sample of :math:`\dot x = -x + u` with Euler and Ts = 0.1:
    :math:`x_1 = x_0 + 0.1(-x_0 + u_0)`.

    >>> import control as ct
    >>> from rovctl.engine.sampled import discretize
    >>> lag = ct.nlsys(lambda t, x, u, p: -x + u, lambda t, x, u, p: x, inputs=1,
    ...                outputs=1, states=1, name="lag")
    >>> d = discretize(lag, 0.1, method="euler")
    >>> d.dt, float(d.dynamics(0.0, [1.0], [3.0])[0])
    (0.1, 1.2)
    """
    if not isinstance(system, ct.NonlinearIOSystem):
        raise ValueError(
            f"system must be a control.NonlinearIOSystem, got {type(system).__name__}"
        )
    if system.dt not in (0, None):
        raise ValueError(f"system {system.name!r} is already discrete-time (dt = {system.dt})")
    Ts = V.positive("Ts", Ts)
    substeps = V.integer("substeps", substeps, minimum=1)
    tableau = _method(method)
    n = system.nstates
    sampling = Sampling(system, Ts, tableau, substeps)
    K = np.empty((tableau.n_stages, n))  # stage buffers, reused by every update
    stage, tmp = np.empty(n), np.empty(n)

    def update(t, x, u, params):
        u = np.asarray(u, dtype=float)
        y = np.array(x, dtype=float)
        if n == 0:
            return y

        def f(tt, xx, k_out):
            k_out[...] = system.dynamics(tt, xx, u, params)

        return sampling.advance(f, t, y, K, stage, np.empty(n), tmp)

    def output(t, x, u, params):
        return system.output(t, x, u, params)

    return Discretized(
        update,
        output,
        initial_state=default_initial_state(system),
        sampling=sampling,
        inputs=list(system.input_labels) if inputs is None else list(inputs),
        outputs=list(system.output_labels) if outputs is None else list(outputs),
        states=list(system.state_labels) if states is None else list(states),
        params=dict(system.params),
        dt=Ts,
        name=system.name if name is None else name,
    )


class Sampling:
    """How a discretized system advances over one sample: one definition for every path.

    :func:`discretize`'s update (one run, python-control's arrays) and the batch engine
    (:func:`rovctl.simulate_batch`, arrays of shape ``(nstates, n_runs)``) both call
    :meth:`advance`; only the right-hand side differs (the continuous system's own
    ``dynamics``, or its loop plan's array evaluation).

    Parameters
    ----------
    system : control.NonlinearIOSystem
        The continuous system.
    Ts : float
        Sample time, s.
    tableau : rovctl.engine.solvers.Tableau
        The Runge-Kutta method.
    substeps : int
        Steps per sample.
    """

    def __init__(self, system: ct.NonlinearIOSystem, Ts: float, tableau, substeps: int) -> None:
        self.system = system
        self.Ts = Ts
        self.tableau = tableau
        self.substeps = substeps
        self.h = Ts / substeps

    def advance(self, f, t: float, y, K, stage, out, tmp):
        """Advance the state over the sample ``[t, t + Ts]`` with the inputs held.

        Parameters
        ----------
        f : callable ``f(t, y, k_out)``
            The continuous right-hand side with the inputs held, writing into ``k_out``.
        t : float
            Sample instant, s.
        y, out : numpy.ndarray, shape (nstates,) or (nstates, n_runs)
            The state at `t` and a buffer like it; both are overwritten.
        K : numpy.ndarray, shape (n_stages, ...) like `y`
            Stage buffer.
        stage, tmp : numpy.ndarray, shaped like `y`
            Buffers.

        Returns
        -------
        numpy.ndarray
            The state at ``t + Ts`` (`y` or `out`).
        """
        h = self.h
        for i in range(self.substeps):
            t0 = t + i * h
            f(t0, y, K[0])
            rk_step(f, t0, t + (i + 1) * h, y, K, self.tableau, stage, out, tmp)
            y, out = out, y
        return y

    def resolve(self, p: dict, *, validate: bool = True) -> tuple:
        """Return the continuous system's plan and its blocks' parameters for ``p``.

        The values of ``p`` that differ from the continuous system's defaults are
        resolved by its loop plan (:meth:`rovctl.engine.plan.LoopPlan.resolve_params`, with
        python-control's rule: each block's own, the system's, then these), and its
        blocks' validators check them, as python-control's path does.

        Parameters
        ----------
        p : dict
            The discretized system's parameters (arrays of per-run values allowed).
        validate : bool, default True
            Run the blocks' validators (False: the caller has, or takes responsibility,
            as with ``run_batch(validate=False)``).

        Returns
        -------
        tuple
            ``(plan, resolved)``.

        Raises
        ------
        TypeError, ValueError
            For values the blocks' validators reject.
        """
        plan = loop_plan(self.system)
        defaults = self.system.params
        over = {k: v for k, v in p.items() if k in defaults and not V.same_param(v, defaults[k])}
        return plan, plan.resolve_params(over or None, batch=True, validate=validate)

    def array_kernels(self, p: dict, X0: np.ndarray, ctx, where: str, keys=()) -> tuple:
        """Return the batch kernels ``(output, dynamics, None)`` of the discretized system.

        The continuous system runs through its own loop plan's array evaluation
        (:meth:`rovctl.engine.plan.LoopPlan.array_evaluator`); the update is :meth:`advance`.
        The parameters are not validated again here: the outer loop plan's
        :meth:`~rovctl.engine.plan.LoopPlan.resolve_params` has run this system's validators
        (:meth:`resolve`), unless its caller asked it not to.

        Parameters
        ----------
        p : dict
            The discretized system's parameters (arrays of per-run values allowed).
        X0 : numpy.ndarray, shape (nstates, n_runs)
            Its initial states.
        ctx : rovctl.engine.evaluation.BatchContext
            The batch size.
        where : str
            Caller name for messages.
        keys : collection of str, optional
            The per-run arrays of `p` (unused: the arrays themselves are passed on).

        Returns
        -------
        tuple
            Kernels in the convention of ``rovctl.engine.evaluation.array_kernels``.
        """
        system = self.system
        plan, res = self.resolve(p, validate=False)
        plan.refresh(res.params, res.per_run)
        rhs, _ = plan.array_evaluator(res.params, X0, where=where, per_run=res.per_run)
        outputs_of = rhs.outputs
        getters = [combination(terms) for terms in plan.outputs]
        nx = system.nstates
        n_stages = self.tableau.n_stages
        buffers: dict = {}

        def states(x):
            X = np.empty((nx, ctx.n))
            for j, v in enumerate(x):
                X[j] = v
            return X

        def output(t, x, u, pp, m):
            E = list(u)
            Y = outputs_of(t, states(x), E)
            return [g(Y, E) for g in getters]

        def dynamics(t, x, u, pp, m):
            E = list(u)

            def f(tt, yy, k_out):
                rhs(tt, yy, k_out, E)

            n = ctx.n
            if n not in buffers:
                buffers[n] = (np.empty((n_stages, nx, n)), np.empty((nx, n)), np.empty((nx, n)))
            K, stage, tmp = buffers[n]
            y = states(x)
            return list(self.advance(f, t, y, K, stage, np.empty_like(y), tmp))

        return output, dynamics, None


def sampled_loop(
    controller: ct.NonlinearIOSystem,
    plant: ct.NonlinearIOSystem | None = None,
    Ts: float = 1e-2,
    *,
    reference: ct.NonlinearIOSystem | None = None,
    disturbance: ct.NonlinearIOSystem | None = None,
    dt: float = 1e-3,
    method: str | type = "ode4",
    controller_method: str | type = "ode1",
    u_max: float | None = None,
    delay: int = 0,
    rate_limit: float | None = None,
    actuator_tau: float | None = None,
    noise_std: float | None = None,
    q_noise_std: float | None = None,
    noise_bandwidth: float | None = None,
    noise_seed: int = 0,
    quantization: float | None = None,
    qdot: str | None = None,
    outputs: Sequence[str] | None = None,
    name: str = "sampled_loop",
) -> ct.InterconnectedSystem:
    r"""Build the sampled-data tracking loop: a digital controller on a continuous plant.

    The plant, reference and disturbance form the continuous world, connected by name
    and discretized as one system (:func:`discretize` with ``method`` and
    ``substeps = Ts / dt``, so the disturbance varies within the sample as the plant's
    state does); the controller is discretized with ``controller_method`` and one step
    per sample (a digital implementation's integrators). Both are connected by name with
    :func:`control.interconnect`; the result has ``dt = Ts`` and is simulated with
    :func:`control.input_output_response` (or :func:`rovctl.simulate` with
    ``dt=Ts``) on the sample grid. The plant's and the controller's state names match
    :func:`rovctl.tracking_loop`'s (``plant_theta``, ``controller_z1``, ...); a stateful
    reference or disturbance is named inside the plant's (``plant_disturbance_w``). The
    sensor chain quantises, then adds the noise. The actuator chain, from the
    controller's command ``u_c``: the delay, the saturation, the rate limit (each held
    over the sample), then the first-order lag, which responds between samples and is
    therefore integrated with the plant (its state ``plant_actuator_y``; the plant's
    input ``u`` is then the lag's output and the held command is ``u_a``).

    Parameters
    ----------
    controller : control.NonlinearIOSystem
        A continuous controller with the signal names of :func:`rovctl.tracking_loop`
        (a ``qdot`` input only with `qdot` given: a sampled controller cannot read the
        acceleration of the same instant).
    plant : control.NonlinearIOSystem, optional
        Default :func:`rovctl.rov_pitch_plant`.
    Ts : float, default 0.01
        Sample time, s; a whole multiple of `dt`.
    reference : control.NonlinearIOSystem, optional
        Default :func:`rovctl.thesis_reference`.
    disturbance : control.NonlinearIOSystem, optional
        A block with output ``d``; default none (``d`` is then a loop input).
    dt : float, default 1e-3
        Integration step of the continuous world, s; > 0.
    method : str or type, default 'ode4'
        Method for the continuous world.
    controller_method : str or type, default 'ode1'
        Method for the controller's states (one step per sample).
    u_max : float, optional
        Actuator saturation :math:`|u| \le u_{max}` (:func:`rovctl.blocks.saturation`),
        in the control input's unit; > 0. Parameter ``saturation.u_max``.
    delay : int, default 0
        Whole samples of delay between the controller's output and the actuator
        (:func:`rovctl.blocks.sample_delay`), >= 0.
    rate_limit : float, optional
        Largest rate of the actuator command, control unit per s; > 0
        (:func:`rovctl.blocks.rate_limiter`, parameter ``rate_limit.rate``).
    actuator_tau : float, optional
        Time constant of a first-order actuator lag, s; > 0
        (:func:`rovctl.blocks.actuator_lag`, parameter ``plant.tau_a``).
    noise_std : float, optional
        Standard deviation of the pitch-angle measurement noise, rad; >= 0
        (:func:`rovctl.blocks.sensor_noise`, seeded by `noise_seed`, band-limited to
        `noise_bandwidth` Hz when given; block ``noise``, measured signal ``theta_m``).
    q_noise_std : float, optional
        Standard deviation of the pitch-rate measurement noise, rad/s; >= 0 (seeded by
        ``noise_seed + 1``, same bandwidth; block ``noise_q``, measured signal ``q_m``).
        The bare key ``noise_std`` sets both noise blocks' parameter; ``'noise.noise_std'``
        and ``'noise_q.noise_std'`` one each.
    noise_bandwidth : float, optional
        Noise cut-off, Hz; > 0.
    noise_seed : int, default 0
        Noise seed, >= 0.
    quantization : float, optional
        Resolution of the pitch-angle measurement, rad; > 0
        (:func:`rovctl.blocks.quantizer`).
    qdot : {None, 'difference'}, optional
        What a controller with a ``qdot`` input (NTSMC2, ANTSMC2) reads: None refuses
        such a controller; ``'difference'`` gives it the backward difference of the
        measured pitch rate, :math:`(q_{m,k} - q_{m,k-1})/T_s` (0 at the first sample;
        block ``difference``, signal ``qdot_m``), as a digital implementation
        without an acceleration sensor computes it.
    outputs : list of str, optional
        Loop outputs; default every signal of the world, then the controller's and the
        actuator and sensor chain's (``u_c``: the controller's command before delay and
        saturation; ``theta_m``: the measured angle).
    name : str, default 'sampled_loop'
        System name.

    Returns
    -------
    control.InterconnectedSystem
        The discrete-time loop; its blocks hold their default initial states
        (the plant's ``x0``, an adaptive gain's initial value). Its
        ``sampled_structure`` (:class:`rovctl.engine.compiled_sampled.SampledStructure`)
        is equal for loops built from the same systems (the same objects) and options
        at different sample times: on the compiled engine they run one program, the
        sample time an input of it.

    Raises
    ------
    ValueError
        If ``Ts`` or ``dt`` is not finite and > 0, ``Ts`` is not a whole multiple of
        ``dt``, the controller reads ``qdot`` and `qdot` is None, or an option is out of
        its range (``u_max``, ``rate_limit``, ``actuator_tau``, ``noise_bandwidth``,
        ``quantization`` <= 0; ``noise_std``, ``q_noise_std`` < 0; ``delay``,
        ``noise_seed`` < 0); the message names it.
    TypeError
        If an option is not a number (an integer for ``delay`` and ``noise_seed``).
    """
    Ts = V.positive("Ts", Ts)
    dt = V.positive("dt", dt)
    opt = {
        name: None if value is None else check(name, value)
        for name, value, check in (
            ("u_max", u_max, V.positive),
            ("rate_limit", rate_limit, V.positive),
            ("actuator_tau", actuator_tau, V.positive),
            ("noise_std", noise_std, V.nonnegative),
            ("q_noise_std", q_noise_std, V.nonnegative),
            ("noise_bandwidth", noise_bandwidth, V.positive),
            ("quantization", quantization, V.positive),
        )
    }
    delay = V.integer("delay", delay, minimum=0)
    noise_seed = V.integer("noise_seed", noise_seed, minimum=0)
    if qdot is not None:
        V.one_of("qdot", qdot, ("difference",))
    ratio = Ts / dt
    substeps = round(ratio)
    if substeps < 1 or not math.isclose(ratio, substeps, rel_tol=1e-9):
        raise ValueError(
            f"Ts = {Ts:g} s must be a whole multiple of the integration step dt = {dt:g} s"
        )
    reads_qdot = "qdot" in controller.input_labels
    if reads_qdot and qdot is None:
        raise ValueError(
            f"controller {controller.name!r} reads 'qdot' (the acceleration of the same "
            "instant); a sampled loop gives it the measured theta and q only, or with "
            "qdot='difference' the backward difference of q"
        )
    given = tuple(None if s is None else Static(s) for s in (plant, reference, disturbance))
    plant = rov_pitch_plant() if plant is None else plant
    reference = thesis_reference() if reference is None else reference
    lagged = opt["actuator_tau"] is not None
    # with a lag, the discrete chain ends at the held command u_a that the lag reads
    actuator = _actuator_chain(
        Ts, opt["u_max"], delay, opt["rate_limit"], "u_a" if lagged else "u"
    )
    lag = []
    if lagged:
        lag = [hardware.actuator_lag(opt["actuator_tau"], input="u_a" if actuator else "u_c")]
    parts = [plant, reference, *lag] + ([] if disturbance is None else [disturbance])
    world = assemble_by_name(parts, None, None, parts, "world")
    prefix = f"{plant.name}_"
    states = [s[len(prefix) :] if s.startswith(prefix) else s for s in world.state_labels]
    world_d = discretize(
        world, Ts, method=method, substeps=substeps, name=plant.name, states=states
    )
    bw, seed = opt["noise_bandwidth"], noise_seed
    sensor = _sensor_chain(Ts, opt["noise_std"], bw, seed, opt["quantization"])
    sensor_q = _sensor_chain(Ts, opt["q_noise_std"], bw, seed + 1, None, "q", "noise_q")
    if reads_qdot:
        sensor_q.append(_difference(Ts, "q_m" if sensor_q else "q", "qdot_m"))
    ctrl_out = list(controller.output_labels)
    if (actuator or lag) and "u" in ctrl_out:
        ctrl_out[ctrl_out.index("u")] = "u_c"
    ctrl_d = discretize(controller, Ts, method=controller_method, substeps=1, outputs=ctrl_out)
    blocks = [world_d, ctrl_d, *actuator, *sensor, *sensor_q]
    rename = {f"{ctrl_d.name}.theta": "theta_m"} if sensor else {}
    if opt["q_noise_std"] is not None:
        rename[f"{ctrl_d.name}.q"] = "q_m"
    if reads_qdot:
        rename[f"{ctrl_d.name}.qdot"] = "qdot_m"
    loop = assemble_by_name(blocks, rename, outputs, blocks, name)
    # python-control lays an interconnection's params (the union of its blocks') over
    # every block; cleared, each block keeps its own (the two noise blocks' noise_std)
    loop.params = {}
    # everything it is built from but the sample time (the systems by identity)
    options = (Static(controller), given, method, controller_method, tuple(opt.items()))
    options += (delay, noise_seed, qdot, None if outputs is None else tuple(outputs), name)
    loop.sampled_structure = SampledStructure(("sampled_loop", *options, dt), dt)
    return loop


def _chain(stages, first: str, last: str) -> list:
    """Build ``stages`` (factories of (input, output)) in series from `first` to `last`."""
    blocks = []
    for i, make in enumerate(stages):
        src = first if i == 0 else f"{first}_{i}"
        dst = last if i == len(stages) - 1 else f"{first}_{i + 1}"
        blocks.append(make(src, dst))
    return blocks


def _actuator_chain(Ts, u_max, delay, rate=None, last="u") -> list:
    """Delay, saturation, rate limit, from the controller's ``u_c`` to ``last``."""
    stages = []
    if delay:
        stages.append(lambda i, o: hardware.sample_delay(delay, Ts, input=i, output=o))
    if u_max is not None:
        stages.append(
            lambda i, o: discretize(
                hardware.saturation(u_max, input=i, output=o), Ts, name="saturation"
            )
        )
    if rate is not None:
        stages.append(lambda i, o: hardware.rate_limiter(rate, Ts, input=i, output=o))
    return _chain(stages, "u_c", last)


def _sensor_chain(Ts, std, bandwidth, seed, step, signal="theta", noise="noise") -> list:
    """Quantisation, then noise, from the plant's `signal` to the measured ``<signal>_m``."""
    stages = []
    if step is not None:
        stages.append(
            lambda i, o: discretize(
                hardware.quantizer(step, input=i, output=o), Ts, name="quantizer"
            )
        )
    if std is not None:
        stages.append(
            lambda i, o: hardware.sensor_noise(
                std, Ts, bandwidth=bandwidth, seed=seed, input=i, output=o, name=noise
            )
        )
    return _chain(stages, signal, f"{signal}_m")


def _difference(Ts: float, input: str, output: str) -> Block:
    """Return the backward difference ``(u_k - u_{k-1}) / Ts`` (0 at the first sample)."""

    def upd(t, x, u, p, m):  # states: the previous input, and 1 once it holds one
        return [u[0], m.number(1.0)]

    def out(t, x, u, p, m):
        return [x[1] * (u[0] - x[0]) / m.time.period(Ts)]

    return Block(
        upd,
        out,
        params={},
        inputs=[input],
        outputs=[output],
        states=["u_prev", "started"],
        name="difference",
        dt=Ts,
    )
