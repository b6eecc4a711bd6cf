r"""Realisable differentiators as python-control blocks.

A derivative-surface controller (NTSMC2, ANTSMC2) needs :math:`\dot e_2`, i.e. the pitch
acceleration. The plant can expose it (:func:`rovctl.rov_pitch_plant` output ``qdot``),
but a real loop measures only the rate; these blocks turn the measured rate into an
acceleration estimate: a linear filtered derivative (:func:`filtered_derivative`) and
Levant's robust exact differentiator (:func:`levant_differentiator`).
"""

from __future__ import annotations

from collections.abc import Sequence

from ..core import validation as V
from ..core.backend import sigpow
from .block import Block, signal_names

__all__ = ["LEVANT_LAMBDAS", "derivative_names", "filtered_derivative", "levant_differentiator"]

LEVANT_LAMBDAS = (1.1, 1.5, 2.0, 3.0, 5.0, 8.0)
r"""Levant's gains :math:`\lambda_0, \lambda_1, \ldots, \lambda_5`, valid for orders k <= 5.

Order 1 uses (1.1, 1.5) (Levant 1998), order 2 uses (1.1, 1.5, 2) (Levant 2003, 2005).
"""


def filtered_derivative(
    tau: float = 1e-2,
    *,
    x0: float = 0.0,
    name: str = "differentiator",
    inputs: Sequence[str] | None = None,
    outputs: Sequence[str] | None = None,
    states: Sequence[str] | None = None,
) -> Block:
    r"""Create a first-order filtered derivative :math:`s/(\tau s + 1)`.

    .. math::

        \dot w = (v - w)/\tau, \qquad y = (v - w)/\tau \approx \dot v

    The estimate lags the true derivative by about :math:`\tau`; a smaller :math:`\tau`
    tracks better and amplifies noise more.

    Parameters
    ----------
    tau : float, default 1e-2
        Filter time constant, s; > 0 (parameter ``fd_tau``; ``tau``, its former name,
        is a deprecated alias in ``params``). With a fixed-step solver keep ``tau`` well
        above the step (RK4 is stable for ``dt / tau`` up to about 2.78).
    x0 : float, default 0
        Default initial filter state :math:`w(0)`, in the input's unit. Set it to the
        initial value of the differentiated signal (e.g. the initial pitch rate) to
        avoid an initial spike of :math:`v(0)/\tau`.
    name : str, default 'differentiator'
        System name.
    inputs : list of str, optional
        Name of the input, default ``['q']`` (the measured rate, rad/s).
    outputs : list of str, optional
        Name of the output, default ``['qdot_hat']`` (rad/s^2), the name every rovctl
        differentiator gives the rate's derivative; :func:`rovctl.tracking_loop` feeds it
        to the controller's ``qdot`` input.
    states : list of str, optional
        Name of the state, default ``['w']``.

    Returns
    -------
    Block
        A :class:`control.NonlinearIOSystem` with parameter ``fd_tau``.

    Raises
    ------
    TypeError
        If `tau` or `x0` is not a number.
    ValueError
        If `tau` is not > 0 or a name list has the wrong length.

    Examples
    --------
    >>> import rovctl
    >>> d = rovctl.blocks.filtered_derivative(0.5)
    >>> d.output(0.0, [1.0], [2.0])  # (2 - 1) / 0.5
    array([2.])
    """
    tau = V.positive("tau", tau)
    inputs = signal_names("inputs", inputs, ["q"])
    outputs = signal_names("outputs", outputs, ["qdot_hat"])
    states = signal_names("states", states, ["w"])

    def _validate(p):
        V.positive("fd_tau", p["fd_tau"])

    def rate(t, x, u, p, m):
        # w' and y are the same expression: (v - w) / tau.
        return [(u[0] - x[0]) / p["fd_tau"]]

    return Block(
        rate,
        rate,
        params={"fd_tau": tau},
        param_aliases={"tau": "fd_tau"},
        inputs=inputs,
        outputs=outputs,
        states=states,
        name=name,
        initial_state=[V.finite("x0", x0)],
        validator=_validate,
    )


def derivative_names(signal: str, order: int) -> list[str]:
    """Return the default names of the estimates of a signal and its derivatives.

    ``signal_hat``, ``signaldot_hat``, ``signalddot_hat``, then ``signal_d3_hat``, ...:
    for the rate ``q`` the acceleration estimate is ``qdot_hat`` whichever differentiator
    gives it.

    Parameters
    ----------
    signal : str
        The differentiated signal's name.
    order : int
        Highest derivative.

    Returns
    -------
    list of str
        ``order + 1`` names.

    Examples
    --------
    >>> from rovctl.blocks.differentiators import derivative_names
    >>> derivative_names("q", 2)
    ['q_hat', 'qdot_hat', 'qddot_hat']
    """
    marks = ["", "dot", "ddot"]
    return [f"{signal}{marks[i]}_hat" if i < 3 else f"{signal}_d{i}_hat" for i in range(order + 1)]


def levant_rates(z, f, L, lambdas, m) -> list:
    r"""Right-hand side of Levant's k-th order robust exact differentiator (recursive form).

    With :math:`k = len(z) - 1` and :math:`v_{-1} = f`:

    .. math::

        \dot z_i &= v_i = -\lambda_{k-i} L^{1/(k-i+1)}
            |z_i - v_{i-1}|^{(k-i)/(k-i+1)}\,\mathrm{sgn}(z_i - v_{i-1}) + z_{i+1},
            \quad i = 0, \ldots, k-1 \\
        \dot z_k &= -\lambda_0 L\,\mathrm{sgn}(z_k - v_{k-1})

    (A. Levant, "Higher-order sliding modes, differentiation and output-feedback
    control", Int. J. Control 76(9/10):924-941, 2003; k = 1 is the differentiator of
    Levant, Automatica 34(3):379-384, 1998). ``lambdas[j]`` is :math:`\lambda_j`.
    """
    k = len(z) - 1
    rates = []
    prev = f
    for i in range(k):
        j = k - i
        vi = -lambdas[j] * L ** (1.0 / (j + 1)) * sigpow(z[i] - prev, j / (j + 1), m) + z[i + 1]
        rates.append(vi)
        prev = vi
    rates.append(-lambdas[0] * L * m.sign(z[k] - prev))
    return rates


def levant_differentiator(
    order: int = 1,
    L: float = 1.0,
    *,
    lambdas: Sequence[float] | None = None,
    x0: Sequence[float] | None = None,
    name: str = "differentiator",
    inputs: Sequence[str] | None = None,
    outputs: Sequence[str] | None = None,
    states: Sequence[str] | None = None,
) -> Block:
    r"""Create Levant's robust exact differentiator of order k as a block.

    First order (Levant 1998), with input :math:`f`:

    .. math::

        \dot z_0 = -\lambda_1 L^{1/2} |z_0 - f|^{1/2}\,\mathrm{sgn}(z_0 - f) + z_1,
        \qquad \dot z_1 = -\lambda_0 L\,\mathrm{sgn}(z_0 - f)

    and order k in the recursive form of :func:`levant_rates` (Levant 2003). If the
    input's k-th derivative has Lipschitz constant :math:`L` (:math:`|f^{(k+1)}| \le L`),
    :math:`z_i = f^{(i)}` exactly after a finite time. Simulated with a fixed step
    :math:`\tau` (sampling the input at the solver's stages), the errors stay of order
    :math:`L\tau^{k+1-i}` (Levant 2003, discrete sampling; with a bounded noise
    :math:`\epsilon` instead of order :math:`L^{i/(k+1)}\epsilon^{(k+1-i)/(k+1)}`):
    first order, :math:`z_0 \sim \tau^2`, :math:`z_1 \sim \tau`; second order,
    :math:`z_0 \sim \tau^3`, :math:`z_1 \sim \tau^2`, :math:`z_2 \sim \tau`.

    As the realisable derivative of the measured rate for NTSMC2/ANTSMC2, feed it the
    rate (input ``q``); its output ``qdot_hat`` (the name every rovctl differentiator
    gives the rate's derivative) feeds the controller's ``qdot``:
    ``rovctl.tracking_loop(ctrl, derivative=levant_differentiator(1, L))``.

    Parameters
    ----------
    order : int, default 1
        Differentiation order k, >= 1 (outputs :math:`z_0 \ldots z_k`).
    L : float, default 1
        Lipschitz constant of the input's k-th derivative, > 0, in the input's unit per
        s^(k+1) (parameter ``red_L``).
    lambdas : sequence of k+1 floats, optional
        Gains :math:`\lambda_0, \ldots, \lambda_k`, > 0 (parameters ``red_lambda0``
        ...). Default :data:`LEVANT_LAMBDAS` ``[:k+1]`` (1.1, 1.5 for k = 1; 1.1, 1.5, 2
        for k = 2); required for k > 5.
    x0 : sequence of k+1 floats, optional
        Default initial state :math:`z(0)`; zeros if omitted. Setting :math:`z_0(0)` to
        the input's initial value shortens the transient.
    name : str, default 'differentiator'
        System name.
    inputs : list of str, optional
        Name of the input, default ``['q']``.
    outputs : list of k+1 str, optional
        The estimates of :math:`f, \dot f, \ldots`; default named after the input
        ``f``: ``f_hat``, ``fdot_hat``, ``fddot_hat``, then ``f_d3_hat``, ... (for the
        default input ``q``: ``['q_hat', 'qdot_hat']`` at order 1).
    states : list of k+1 str, optional
        Default ``['z0', 'z1', ...]`` (Levant's notation).

    Returns
    -------
    Block
        A :class:`control.NonlinearIOSystem` with parameters ``red_L`` and
        ``red_lambda0`` ... ``red_lambda{k}``.

    Raises
    ------
    TypeError
        If `order` is not an integer or a gain is not a number.
    ValueError
        If `order` < 1, a gain is not > 0, `lambdas` or `x0` has the wrong length, or
        `lambdas` is missing for an order above 5.

    Examples
    --------
    >>> import rovctl
    >>> red = rovctl.blocks.levant_differentiator(1, 4.0)
    >>> red.output_labels
    ['q_hat', 'qdot_hat']
    >>> # z = (0, 1), f = 1: z0' = -1.5 * 4**0.5 * sig^(1/2)(0 - 1) + 1 = 4,
    >>> # z1' = -1.1 * 4 * sgn(z1 - z0') = -4.4 * sgn(-3) = 4.4
    >>> [round(v, 12) for v in red.dynamics(0.0, [0.0, 1.0], [1.0]).tolist()]
    [4.0, 4.4]
    """
    order = V.integer("order", order, minimum=1)
    L = V.positive("L", L)
    if lambdas is None:
        if order >= len(LEVANT_LAMBDAS):
            raise ValueError(
                f"lambdas must be given for order > {len(LEVANT_LAMBDAS) - 1}, got order {order}"
            )
        lambdas = LEVANT_LAMBDAS[: order + 1]
    lambdas = list(lambdas)
    if len(lambdas) != order + 1:
        raise ValueError(f"lambdas must have order + 1 = {order + 1} entries, got {len(lambdas)}")
    keys = [f"red_lambda{j}" for j in range(order + 1)]
    lambdas = [V.positive(k, v) for k, v in zip(keys, lambdas, strict=True)]
    params = {"red_L": L, **dict(zip(keys, lambdas, strict=True))}

    def _validate(p):
        V.positive("red_L", p["red_L"])
        for key in keys:
            V.positive(key, p[key])

    _validate(params)
    default = [f"z{i}" for i in range(order + 1)]
    inputs = signal_names("inputs", inputs, ["q"])
    outputs = signal_names("outputs", outputs, derivative_names(inputs[0], order))
    states = signal_names("states", states, default)
    if x0 is None:
        x0 = [0.0] * (order + 1)
    x0 = list(x0)
    if len(x0) != order + 1:
        raise ValueError(f"x0 must have order + 1 = {order + 1} entries, got {len(x0)}")
    init = [V.finite(f"x0[{i}]", v) for i, v in enumerate(x0)]

    def dynamics(t, z, u, p, m):
        return levant_rates(z, u[0], p["red_L"], [p[key] for key in keys], m)

    return Block(
        dynamics,
        None,
        params=params,
        inputs=inputs,
        outputs=outputs,
        states=states,
        name=name,
        initial_state=init,
        validator=_validate,
    )
