"""Plant models: the ROV pitch model (equation 3.3) and the n-DOF double-integrator chain (4.4)."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from ..core import validation as V
from ..core.backend import SCALAR
from .block import Block, signal_names

ModelF = Callable[..., Sequence]
"""``f(x, v, m) -> list of n signals``: the drift of the chain (4.4)."""

ModelG = Callable[..., Sequence]
"""``g(x, m) -> list of n signals``: the input gains of the chain (4.4)."""


def pitch_acceleration(theta, q, u, d, a1, a2, b, m):
    """Right-hand side of the pitch-rate equation (equation 3.3, third line).

    ``qdot = a1 q + a2 sin(theta) + b u + d``; written once and used by the plant block,
    the batch engine and the tests' hand checks. ``m`` is the backend of
    :mod:`rovctl.core.backend`.
    """
    return a1 * q + a2 * m.sin(theta) + b * u + d


def _validate_plant(p) -> None:
    V.finite("a1", p["a1"])
    V.finite("a2", p["a2"])
    V.nonzero("b", p["b"])


def rov_pitch_plant(
    a1: float = 0.6,
    a2: float = 3.0,
    b: float = 2.0,
    *,
    name: str = "plant",
    inputs: Sequence[str] | None = None,
    outputs: Sequence[str] | None = None,
    states: Sequence[str] | None = None,
    x0: Sequence[float] = (0.0, 0.0),
) -> Block:
    r"""Create the 1-DOF ROV pitch model (equation 3.3, repeated as 5.6) as an I/O system.

    .. math::

        \dot\theta = q, \qquad \dot q = a_1 q + a_2 \sin\theta + b\,u + d

    with pitch angle :math:`\theta = x_1 = \psi` and pitch rate :math:`q = x_2`.
    The thesis states :math:`a_1, a_2, b > 0`; any finite values are accepted except
    :math:`b = 0`, which would make the plant uncontrollable.

    Parameters
    ----------
    a1 : float, default 0.6
        Rate coefficient :math:`a_1`, 1/s.
    a2 : float, default 3.0
        Restoring coefficient :math:`a_2`, rad/s^2 per unit of :math:`\sin\theta`.
    b : float, default 2.0
        Control effectiveness :math:`b`, (rad/s^2) per unit of input; nonzero.
    name : str, default 'plant'
        System name (state names in a loop are prefixed with it).
    inputs : list of str, optional
        Names of the two inputs, default ``['u', 'd']``: control input and additive
        disturbance (rad/s^2). Any block, array or user system can drive ``d``.
    outputs : list of str, optional
        Names of the three outputs, default ``['theta', 'q', 'qdot']``: pitch angle
        (rad), pitch rate (rad/s) and pitch acceleration (rad/s^2). The acceleration is
        a direct-feedthrough output (it depends on ``u`` and ``d``); derivative-surface
        controllers may read it.
    states : list of str, optional
        Names of the two states, default ``['theta', 'q']``.
    x0 : sequence of 2 floats, default (0, 0)
        Default initial state (rad, rad/s) used by :func:`rovctl.simulate` when no
        initial state is given.

    Returns
    -------
    Block
        A :class:`control.NonlinearIOSystem` with parameters ``a1``, ``a2``, ``b``,
        overridable through ``input_output_response(..., params=...)``.

    Raises
    ------
    TypeError
        If a coefficient or an entry of `x0` is not a real number.
    ValueError
        If a coefficient or an entry of `x0` is not finite, ``b = 0``, `x0` does not
        have 2 entries, or a name list has the wrong length.

    Examples
    --------
    >>> import numpy as np, control as ct, rovctl
    >>> plant = rovctl.rov_pitch_plant()
    >>> plant.dynamics(0.0, [np.pi / 2, 1.0], [0.5, 0.0])  # [q, a1 q + a2 + b u]
    array([1. , 4.6])
    """
    inputs = signal_names("inputs", inputs, ["u", "d"])
    outputs = signal_names("outputs", outputs, ["theta", "q", "qdot"])
    states = signal_names("states", states, ["theta", "q"])
    params = {"a1": a1, "a2": a2, "b": b}
    _validate_plant(params)
    if len(x0) != 2:
        raise ValueError(f"x0 must have 2 entries (theta, q), got {len(x0)}")

    def step(t, x, u, p, m):
        # dynamics and outputs from one evaluation of eq. 3.3
        theta, q = x
        qdot = pitch_acceleration(theta, q, u[0], u[1], p["a1"], p["a2"], p["b"], m)
        return [q, qdot], [theta, q, qdot]

    return Block(
        None,
        None,
        step=step,
        state_outputs={outputs[0]: 0, outputs[1]: 1},
        params=params,
        inputs=inputs,
        outputs=outputs,
        states=states,
        name=name,
        initial_state=[V.finite("x0[0]", x0[0]), V.finite("x0[1]", x0[1])],
        validator=_validate_plant,
        depends={outputs[0]: (), outputs[1]: (), outputs[2]: tuple(inputs)},
    )


# --- the n-DOF chain of double integrators (eq. 4.4) ------------------------------------


def check_chain_model(f, g, n: int, *, f_name: str = "f", g_name: str = "g") -> int:
    """Check ``f(x, v, m)`` and ``g(x, m)`` are callables returning ``n`` finite values each.

    Both are evaluated once with the scalar backend at a probe point (``x_i = 0.1 (i+1)``,
    ``v_i = -0.05 (i+1)``). Raises ``ValueError`` naming the callable on a mismatch.
    Returns ``n``.
    """
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(
            f"n (the number of degrees of freedom) must be an integer >= 1, got {n!r}"
        )
    xs = [0.1 * (i + 1) for i in range(n)]
    vs = [-0.05 * (i + 1) for i in range(n)]
    for name, fun, args, sig in (
        (f_name, f, (xs, vs, SCALAR), "f(x, v, m)"),
        (g_name, g, (xs, SCALAR), "g(x, m)"),
    ):
        if not callable(fun):
            raise ValueError(f"{name} must be a callable {sig} returning n values, got {fun!r}")
        try:
            out = list(fun(*args))
        except (TypeError, ValueError, IndexError) as exc:
            raise ValueError(
                f"{name} must be callable as {sig} with lists of n = {n} signals and return "
                f"a list of n values; calling it failed: {exc}"
            ) from None
        if len(out) != n:
            raise ValueError(
                f"{name} must return n = {n} value(s), one per degree of freedom, got {len(out)}"
            )
        for v in out:
            try:
                ok = math.isfinite(float(v))
            except (TypeError, ValueError):
                ok = False
            if not ok:
                raise ValueError(f"{name} must return finite real values, got {out!r}")
    return n


def chain_acceleration(x, v, u, d, f, g, m) -> list:
    """Right-hand side of the velocity equations of the chain (equation 4.4, second line).

    ``vdot_i = f_i(x, v) + g_i(x) u_i + d_i`` for ``i = 0 .. n-1``; ``x``, ``v``, ``u``,
    ``d`` are lists of ``n`` signals and ``m`` the backend of :mod:`rovctl.core.backend`. Written
    once and used by :func:`double_integrator_chain` and the tests' hand checks.
    """
    fv = f(x, v, m)
    gv = g(x, m)
    return [fv[i] + gv[i] * u[i] + d[i] for i in range(len(x))]


def rov_pitch_model(a1: float = 0.6, a2: float = 3.0, b: float = 2.0) -> tuple[ModelF, ModelG]:
    r"""Return ``(f, g)`` of the ROV pitch model (equation 3.3) as the n = 1 chain (4.4).

    :math:`f(x, v) = a_1 v + a_2 \sin x`, :math:`g(x) = b`: with these,
    :func:`double_integrator_chain` is the plant of :func:`rov_pitch_plant`, and
    :func:`rovctl.thesis_observer` / :func:`rovctl.super_twisting_observer` get the model
    the thesis's section 5.3 uses.

    Parameters
    ----------
    a1 : float, default 0.6
        Rate coefficient, 1/s.
    a2 : float, default 3.0
        Restoring coefficient, rad/s^2.
    b : float, default 2.0
        Control effectiveness; nonzero.

    Returns
    -------
    tuple of two callables
        ``f(x, v, m) -> [a1 v[0] + a2 sin x[0]]`` and ``g(x, m) -> [b]`` (lists of one
        signal; ``m`` is the backend namespace).

    Examples
    --------
    >>> import math, rovctl
    >>> from rovctl.core.backend import SCALAR
    >>> f, g = rovctl.blocks.rov_pitch_model()
    >>> f([math.pi / 2], [1.0], SCALAR), g([0.0], SCALAR)
    ([3.6], [2.0])
    """
    a1 = V.finite("a1", a1)
    a2 = V.finite("a2", a2)
    b = V.nonzero("b", b)

    def f(x, v, m):
        # eq. 3.3 without input and disturbance: the one definition, pitch_acceleration
        return [pitch_acceleration(x[0], v[0], 0.0, 0.0, a1, a2, 0.0, m)]

    def g(x, m):
        return [b]

    return f, g


def _indexed(pattern: str, n: int) -> list[str]:
    return [pattern.format(i=i) for i in range(n)]


def double_integrator_chain(
    f: ModelF,
    g: ModelG,
    n: int,
    *,
    x0: Sequence[float] | None = None,
    name: str = "plant",
    inputs: Sequence[str] | None = None,
    outputs: Sequence[str] | None = None,
    states: Sequence[str] | None = None,
) -> Block:
    r"""Create the n-DOF chain of double integrators (equation 4.4) as an I/O system.

    .. math::

        \dot x = v, \qquad \dot v = f(x, v) + g(x)\,u + d,
        \qquad x, v, u, d \in \mathbb{R}^n

    with :math:`g(x)\,u` read elementwise (:math:`g_i(x)\,u_i`), as the thesis writes
    :math:`g \in \mathbb{R}^n`. Coupling between the degrees of freedom enters through
    ``f`` and ``g``, which see the whole vectors. The ROV pitch plant is the n = 1
    instance with :func:`rov_pitch_model`.

    Parameters
    ----------
    f : callable ``f(x, v, m) -> list of n signals``
        Drift :math:`f(x, v)`, rad/s^2 (or the unit of the chain). ``x`` and ``v`` are
        lists of n signals (floats, or arrays in a batch); ``m`` is the backend namespace
        of :mod:`rovctl.core.backend` (use ``m.sin``, ``m.cos``, ``m.sign``, operators, ``abs``
        and ``**``; never branch on values).
    g : callable ``g(x, m) -> list of n signals``
        Input gains :math:`g(x)`.
    n : int
        Number of degrees of freedom, >= 1. ``f`` and ``g`` must return n values.
    x0 : sequence of 2n floats, optional
        Default initial state ``(x_0 .. x_{n-1}, v_0 .. v_{n-1})``; zeros if omitted.
    name : str, default 'plant'
        System name.
    inputs : list of 2n str, optional
        Default ``['u[0]', ..., 'u[n-1]', 'd[0]', ..., 'd[n-1]']``: control inputs and
        additive disturbances.
    outputs : list of 3n str, optional
        Default ``['x[0]', ..., 'v[0]', ..., 'vdot[0]', ...]``: positions, velocities and
        accelerations (the last are direct feedthrough of ``u`` and ``d``).
    states : list of 2n str, optional
        Default ``['x[0]', ..., 'v[0]', ...]``.

    Returns
    -------
    Block
        A :class:`control.NonlinearIOSystem` without parameters (the model lives in
        ``f`` and ``g``).

    Raises
    ------
    ValueError
        If ``f`` or ``g`` do not return n values, or a name list or ``x0`` has the wrong
        length.

    Examples
    --------
    Two masses joined by a spring (coupled through ``f``):

    >>> import rovctl
    >>> chain = rovctl.double_integrator_chain(
    ...     lambda x, v, m: [-(x[0] - x[1]), -(x[1] - x[0])], lambda x, m: [1.0, 1.0], 2
    ... )
    >>> chain.dynamics(0.0, [1.0, 0.0, 0.0, 0.0], [0.5, 0.0, 0.0, 0.0]).tolist()
    [0.0, 0.0, -0.5, 1.0]
    """
    n = check_chain_model(f, g, n)
    inputs = signal_names("inputs", inputs, _indexed("u[{i}]", n) + _indexed("d[{i}]", n))
    outputs = signal_names(
        "outputs",
        outputs,
        _indexed("x[{i}]", n) + _indexed("v[{i}]", n) + _indexed("vdot[{i}]", n),
    )
    states = signal_names("states", states, _indexed("x[{i}]", n) + _indexed("v[{i}]", n))
    if x0 is None:
        x0 = [0.0] * (2 * n)
    x0 = list(x0)
    if len(x0) != 2 * n:
        raise ValueError(
            f"x0 must have 2n = {2 * n} entries (positions, then velocities), got {len(x0)}"
        )
    init = [V.finite(f"x0[{i}]", v) for i, v in enumerate(x0)]

    def step(t, s, u, p, m):
        # dynamics and outputs from one evaluation of eq. 4.4
        x, v = s[:n], s[n:]
        acc = chain_acceleration(x, v, u[:n], u[n:], f, g, m)
        return list(v) + acc, list(x) + list(v) + acc

    depends = {y: () for y in outputs[: 2 * n]}
    for i in range(n):
        depends[outputs[2 * n + i]] = (inputs[i], inputs[n + i])
    return Block(
        None,
        None,
        step=step,
        state_outputs={y: j for j, y in enumerate(outputs[: 2 * n])},
        params={},
        inputs=inputs,
        outputs=outputs,
        states=states,
        name=name,
        initial_state=init,
        depends=depends,
    )
