r"""Blocks for what a real loop has: actuator limits and lag, sensor noise, delay, quantisation.

Each is a :class:`control.NonlinearIOSystem` with its parameters in ``params`` (so
``input_output_response(..., params=...)`` overrides them), one input and one output
named by keyword:

==================== ============= =========================================================
block                time          output
==================== ============= =========================================================
:func:`saturation`   static        :math:`\mathrm{clip}(u, -u_{max}, u_{max})`
:func:`quantizer`    static        :math:`q\,\mathrm{round}(u/q)`
:func:`actuator_lag` continuous    :math:`\tau\dot y = u - y`
:func:`rate_limiter` discrete      :math:`y_k = y_{k-1} + \mathrm{clip}(u_k - y_{k-1},
                                   \pm r T_s)`
:func:`sample_delay` discrete      :math:`y_k = u_{k-n}` (zero before the first n samples)
:func:`sensor_noise` discrete      :math:`y_k = u_k + w_k`, :math:`w` seeded first-order
                                   band-limited noise of standard deviation :math:`\sigma`
==================== ============= =========================================================

The static blocks work in continuous and in discrete loops (:func:`rovctl.discretize`
samples them); the discrete ones have ``dt = Ts``. :func:`rovctl.sampled_loop` places
them between controller and plant.
"""

from __future__ import annotations

import math

import control as ct
import numpy as np

from ..core import validation as V
from ..core.backend import SampledSequence
from .block import Block

__all__ = [
    "actuator_lag",
    "quantizer",
    "rate_limiter",
    "sample_delay",
    "saturation",
    "sensor_noise",
]


def _names(input: str, output: str) -> tuple[str, str]:
    for what, v in (("input", input), ("output", output)):
        if not isinstance(v, str) or not v:
            raise ValueError(f"{what} must be a signal name (str), got {v!r}")
    if input == output:
        raise ValueError(f"input and output must differ, got {input!r} for both")
    return input, output


def saturation(
    u_max: float, *, input: str = "u_c", output: str = "u", name: str = "saturation"
) -> ct.NonlinearIOSystem:
    r"""Return an actuator saturation :math:`y = \mathrm{clip}(u, -u_{max}, u_{max})`.

    Parameters
    ----------
    u_max : float
        Limit, in the signal's unit (the thesis's control input: N m per unit of b);
        finite and > 0. Parameter ``u_max``.
    input, output : str, default 'u_c', 'u'
        Signal names.
    name : str, default 'saturation'
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        Static, no states.

    Raises
    ------
    ValueError
        If ``u_max`` is not finite and > 0, or the names are bad.

    Examples
    --------
    >>> from rovctl.blocks.hardware import saturation
    >>> s = saturation(2.0)
    >>> [float(s.output(0.0, [], [v])[0]) for v in (-5.0, 1.5, 3.0)]
    [-2.0, 1.5, 2.0]
    """
    u_max = V.positive("u_max", u_max)
    return _static(_clip, "u_max", u_max, input, output, name)


def _clip(v, lim, m):
    """Return ``clip(v, -lim, lim)`` for backend ``m`` (floats stay Python floats)."""
    return m.clip(v, -lim, lim)


def _round(v, m):
    """Return ``v`` rounded to the nearest integer, halves to even, for backend ``m``."""
    return m.round(v)  # NaN stays NaN


def _validator(check, param: str):
    """Return a block validator applying ``check(param, value)`` to the one parameter.

    The loop plan calls it where the parameters are resolved (per-run arrays at their
    extremes), python-control's path once per simulation: never in the step.
    """

    def validate(p) -> None:
        check(param, p[param])

    return validate


def _static(fn, param: str, value: float, input: str, output: str, name: str):
    """Return a static one-signal block ``y = fn(u, params[param], m)`` (parameter > 0)."""
    input, output = _names(input, output)

    def out(t, x, u, p, m):
        return [fn(u[0], p[param], m)]

    return Block(
        None,
        out,
        params={param: value},
        inputs=[input],
        outputs=[output],
        states=[],
        name=name,
        validator=_validator(V.positive, param),
    )


def quantizer(
    step: float, *, input: str = "theta", output: str = "theta_m", name: str = "quantizer"
) -> ct.NonlinearIOSystem:
    r"""Return a quantizer :math:`y = q\,\mathrm{round}(u/q)` (an encoder's resolution).

    Parameters
    ----------
    step : float
        Quantisation step :math:`q`, in the signal's unit (rad for the pitch angle);
        finite and > 0. Parameter ``q_step``.
    input, output : str, default 'theta', 'theta_m'
        Signal names.
    name : str, default 'quantizer'
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        Static, no states.

    Raises
    ------
    ValueError
        If ``step`` is not finite and > 0.

    Examples
    --------
    >>> from rovctl.blocks.hardware import quantizer
    >>> float(quantizer(0.01).output(0.0, [], [0.12345])[0])
    0.12
    """
    step = V.positive("step", step)
    return _static(lambda u, q, m: q * _round(u / q, m), "q_step", step, input, output, name)


def actuator_lag(
    tau: float, *, input: str = "u_c", output: str = "u", name: str = "actuator"
) -> ct.NonlinearIOSystem:
    r"""Return a first-order actuator lag :math:`\tau\dot y = u - y` (a thruster's response).

    Parameters
    ----------
    tau : float
        Time constant, s; finite and > 0. Parameter ``tau_a``.
    input, output : str, default 'u_c', 'u'
        Signal names.
    name : str, default 'actuator'
        System name; its state is ``y`` (``actuator_y`` in a loop), starting at 0.

    Returns
    -------
    control.NonlinearIOSystem
        Continuous time, one state.

    Raises
    ------
    ValueError
        If ``tau`` is not finite and > 0.
    """
    tau = V.positive("tau", tau)
    input, output = _names(input, output)

    def dynamics(t, x, u, p, m):
        return [(u[0] - x[0]) / p["tau_a"]]

    return Block(
        dynamics,
        None,  # the output is the state
        params={"tau_a": tau},
        inputs=[input],
        outputs=[output],
        states=["y"],
        name=name,
        validator=_validator(V.positive, "tau_a"),
    )


def rate_limiter(
    rate: float, Ts: float, *, input: str = "u_c", output: str = "u", name: str = "rate_limit"
) -> ct.NonlinearIOSystem:
    r"""Return a discrete rate limiter: the output moves at most :math:`r T_s` per sample.

    :math:`y_k = y_{k-1} + \mathrm{clip}(u_k - y_{k-1}, -rT_s, rT_s)`, with the state
    :math:`y_{k-1}` (``y_prev``) starting at 0.

    Parameters
    ----------
    rate : float
        Largest rate :math:`r`, signal unit per s; finite and > 0. Parameter ``rate``.
    Ts : float
        Sample time, s; finite and > 0.
    input, output : str, default 'u_c', 'u'
        Signal names.
    name : str, default 'rate_limit'
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        Discrete time, ``dt = Ts``, one state.

    Raises
    ------
    ValueError
        If ``rate`` or ``Ts`` is not finite and > 0.
    """
    rate = V.positive("rate", rate)
    Ts = V.positive("Ts", Ts)
    input, output = _names(input, output)

    def out(t, x, u, p, m):
        lim = p["rate"] * m.time.period(Ts)  # the sample time, an input when compiled
        return [x[0] + _clip(u[0] - x[0], lim, m)]

    return Block(
        out,  # the update: the new output is the next state
        out,
        params={"rate": rate},
        inputs=[input],
        outputs=[output],
        states=["y_prev"],
        name=name,
        validator=_validator(V.positive, "rate"),
        dt=Ts,
    )


def sample_delay(
    n: int, Ts: float, *, input: str = "u_c", output: str = "u", name: str = "delay"
) -> ct.NonlinearIOSystem:
    r"""Return a delay of ``n`` whole samples: :math:`y_k = u_{k-n}`, 0 for :math:`k < n`.

    Parameters
    ----------
    n : int
        Delay in samples, >= 1 (the computation delay of a digital controller is one).
    Ts : float
        Sample time, s; finite and > 0.
    input, output : str, default 'u_c', 'u'
        Signal names.
    name : str, default 'delay'
        System name; states ``z1`` ... ``zn`` (``z1`` the most recent input).

    Returns
    -------
    control.NonlinearIOSystem
        Discrete time, ``dt = Ts``, ``n`` states.

    Raises
    ------
    ValueError
        If ``n < 1`` or ``Ts`` is not finite and > 0.
    """
    n = V.integer("n", n, minimum=1)
    Ts = V.positive("Ts", Ts)
    input, output = _names(input, output)

    def upd(t, x, u, p, m):
        return [u[0], *x[:-1]]

    def out(t, x, u, p, m):
        return [x[-1]]

    return Block(
        upd,
        out,
        params={},
        inputs=[input],
        outputs=[output],
        states=[f"z{i + 1}" for i in range(n)],
        name=name,
        depends={output: ()},
        state_outputs={output: n - 1},
        dt=Ts,
    )


def sensor_noise(
    std: float,
    Ts: float,
    *,
    bandwidth: float | None = None,
    seed: int = 0,
    input: str = "theta",
    output: str = "theta_m",
    name: str = "noise",
) -> ct.NonlinearIOSystem:
    r"""Return additive measurement noise: :math:`y_k = u_k + w_k`, seeded, band-limited.

    :math:`w_k = a\,w_{k-1} + \sigma\sqrt{1 - a^2}\,n_k`, :math:`n_k` standard normal
    from ``numpy.random.default_rng(seed)``, :math:`a = e^{-2\pi f_c T_s}`: first-order
    band-limited noise of stationary standard deviation :math:`\sigma` (it starts in its
    stationary distribution, :math:`w_0 = \sigma n_0`). The sequence is a function of the
    sample index :math:`k = \mathrm{round}(t/T_s)` only
    (:class:`rovctl.core.backend.SampledSequence`), so a run is reproducible from the seed
    and the compiled engine reads the same values from a table; white noise when
    ``bandwidth`` is None (:math:`a = 0`).

    Parameters
    ----------
    std : float
        Standard deviation :math:`\sigma`, in the signal's unit (rad for the pitch
        angle); finite and >= 0.
    Ts : float
        Sample time, s; finite and > 0.
    bandwidth : float, optional
        Cut-off :math:`f_c`, Hz; finite and > 0. Default: white at the sample rate.
    seed : int, default 0
        Seed, >= 0.
    input, output : str, default 'theta', 'theta_m'
        Signal names.
    name : str, default 'noise'
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        Discrete time, ``dt = Ts``, no states; parameter ``noise_std`` scales the
        sequence.

    Raises
    ------
    ValueError
        If ``std < 0``, ``Ts`` or ``bandwidth`` is not finite and > 0, or ``seed < 0``.
    """
    std = V.nonnegative("std", std)
    Ts = V.positive("Ts", Ts)
    seed = V.integer("seed", seed, minimum=0)
    a = (
        0.0
        if bandwidth is None
        else math.exp(-2.0 * math.pi * V.positive("bandwidth", bandwidth) * Ts)
    )
    input, output = _names(input, output)
    rng = np.random.default_rng(seed)
    seq: list[float] = []  # unit-variance samples, extended in order

    def unit(k: int) -> float:
        while len(seq) <= k:
            chunk = rng.standard_normal(4096)
            prev = seq[-1] if seq else None
            for z in chunk:
                prev = z if prev is None else a * prev + math.sqrt(1.0 - a * a) * z
                seq.append(prev)
        return seq[k]

    noise = SampledSequence(Ts, unit)

    def out(t, x, u, p, m):
        return [u[0] + p["noise_std"] * m.time.sequence(noise, t)]

    return Block(
        None,
        out,
        params={"noise_std": std},
        inputs=[input],
        outputs=[output],
        states=[],
        name=name,
        validator=_validator(V.nonnegative, "noise_std"),
        dt=Ts,
        sequences=(noise,),
    )
