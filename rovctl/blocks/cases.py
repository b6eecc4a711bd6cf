r"""The thesis's simulation cases as loops, built once for every study that runs them.

The controller case (eqs. 5.1-5.2), the observer case of section 5.3 (eqs. 5.6-5.7) and
output feedback (section 6.2).

What the thesis leaves open is decided here once (see the docs' interpretations and
observers pages): horizon 20 s, step 1e-3 s, Simulink's ode4; the observers' initial
estimates; the observer gains of each case. The reproductions that run these loops are in
:mod:`rovctl.studies.thesis` and :mod:`rovctl.studies.observer`.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import control as ct

from ..core import validation as V
from ..core.validation import TheoremConditionWarning
from .block import Block, signal_names
from .controllers.catalog import DESIGN_NAMES, controller_factories, design_key
from .controllers.ntsmc import CONTROLLERS, controller
from .loops import connect_by_name, output_feedback_loop, tracking_loop
from .observers import super_twisting_conditions, super_twisting_observer, thesis_observer
from .plants import rov_pitch_model, rov_pitch_plant
from .signals import observer_test_disturbance, state_disturbance, thesis_reference

__all__ = [
    "CASE_OBSERVERS",
    "DESIGNS",
    "MODEL",
    "OBSERVER_CASE_DT",
    "OBSERVER_CASE_T_FINAL",
    "OBSERVER_CASE_X0",
    "OBSERVER_TOL",
    "OF_KAPPA",
    "OF_OBSERVERS",
    "OF_ST_F_PLUS",
    "ST_F_PLUS",
    "THESIS_DT",
    "THESIS_T_FINAL",
    "THESIS_X0",
    "case_loop",
    "case_observer",
    "design_loop",
    "observer_case_loop",
    "observer_test_input",
    "output_feedback_observer",
    "thesis_loop",
    "thesis_output_feedback_loop",
]


# --- the controller case (section 5.2) ----------------------------------------------------

DESIGNS = ("NTSMC1", "NTSMC2", "ANTSMC1", "ANTSMC2")
"""The four designs in Table 5.1's column order."""

THESIS_X0 = (5.0, -2.0)
"""Initial pitch angle (rad) and rate (rad/s) of equation 5.2."""

THESIS_T_FINAL = 20.0
"""Horizon, s: not stated in the thesis; 20 s reproduces Table 5.1."""

THESIS_DT = 1e-3
"""Step of Simulink's ode4 in the thesis, s."""


def thesis_loop(design: str, **controller_kwargs) -> ct.InterconnectedSystem:
    """Build the thesis's closed loop for one design (equations 5.1-5.2).

    Plant a1 = 0.6, a2 = 3, b = 2 starting at ``THESIS_X0``; reference
    ``sin 2t + cos 3t``; disturbance ``0.1 cos x1 + 0.1 sin x2``; the controller with
    eq. 5.1's gains. The thesis's own alpha_(2i-1) = 0.6 violates Theorems 1 and 3; the
    :class:`~rovctl.TheoremConditionWarning` that it raises is suppressed here, since
    reproducing the thesis is the point; build the loop yourself to see it.

    Parameters
    ----------
    design : {'NTSMC1', 'NTSMC2', 'ANTSMC1', 'ANTSMC2'}
        Design name, case-insensitive.
    **controller_kwargs
        Overrides passed to :func:`rovctl.controller`.

    Returns
    -------
    control.InterconnectedSystem
        The loop from :func:`rovctl.tracking_loop`, plant initial state set.
    """
    return case_loop(controller(design, **{"warn": False, **controller_kwargs}))


def case_loop(ctrl: ct.NonlinearIOSystem) -> ct.InterconnectedSystem:
    """Build the thesis's case (equations 5.1-5.2) around any controller block.

    Plant a1 = 0.6, a2 = 3, b = 2 starting at ``THESIS_X0``; reference
    ``sin 2t + cos 3t``; disturbance ``0.1 cos x1 + 0.1 sin x2``.

    Parameters
    ----------
    ctrl : control.NonlinearIOSystem
        A controller with the signal names of :func:`rovctl.tracking_loop` (one of the
        thesis's four, :func:`rovctl.toism`, or a user's).

    Returns
    -------
    control.InterconnectedSystem
        The loop from :func:`rovctl.tracking_loop`, plant initial state set.
    """
    return tracking_loop(
        ctrl,
        plant=rov_pitch_plant(0.6, 3.0, 2.0, x0=THESIS_X0),
        reference=thesis_reference(),
        disturbance=state_disturbance(0.1, 0.1),
    )


def design_loop(design: str, **overrides) -> ct.InterconnectedSystem:
    """Build the thesis's case (equations 5.1-5.2) around any controller design, by name.

    The loop every command that takes a design by name runs (``rovctl simulate``,
    ``sweep``, ``bounds``, ``audit``, ``tune``): :func:`case_loop` around the block of
    :func:`rovctl.blocks.controller_factories`. For the thesis's four designs it is
    :func:`thesis_loop`.

    Parameters
    ----------
    design : str
        One of :data:`rovctl.blocks.DESIGN_NAMES`, case-insensitive (``-`` reads as
        ``_``).
    **overrides
        Keyword arguments of the design's factory (its gains, ``a1_hat=...``).

    Returns
    -------
    control.InterconnectedSystem
        The loop, plant initial state :data:`THESIS_X0`.

    Raises
    ------
    ValueError
        If `design` is not a design name.

    Examples
    --------
    >>> from rovctl.blocks.cases import design_loop
    >>> design_loop("ftsmc").name
    'tracking_loop'
    """
    key = design_key(design)
    if key not in DESIGN_NAMES:
        raise ValueError(f"design must be one of {list(DESIGN_NAMES)}, got {design!r}")
    return case_loop(controller_factories()[key](**overrides))


# --- the observer case (section 5.3) ------------------------------------------------------

OBSERVER_CASE_X0 = (20.0, -60.0)
"""Initial pitch angle (rad) and rate (rad/s) of section 5.3."""

OBSERVER_CASE_T_FINAL = 20.0
"""Horizon of the section 5.3 run, s: not stated by the thesis; covers its ~7 s claim."""

OBSERVER_CASE_DT = 1e-3
"""Step of Simulink's ode4 in the thesis, s."""

OBSERVER_TOL = {"x": 1e-2, "v": 1e-1}
"""Tolerance bands of the settling times: 1e-2 rad and 1e-1 rad/s.

About 0.1 % of the amplitudes of the steady test motion (7 rad and 73 rad/s),
and above the error the super-twisting observer keeps at the thesis's step (it chatters
at ~4e-5 rad and ~7e-2 rad/s with ode4, 1 ms): an error outside the band is an estimation
error, not the integration step.
"""

ST_F_PLUS = 160.0
r"""Perturbation bound :math:`f^+` for the super-twisting observer in section 5.3.

:math:`F = a_1(v - \hat v) + d`; with the paper's :math:`|\hat v| \le 2\sup|v|` and
:math:`|d| \le 0.4` (the amplitudes' sum) it is at most :math:`3 a_1 \sup|v| + 0.4 =
155.2` for the test motion's :math:`\sup|v| = 86` rad/s; rounded up. The reproduction
measures :math:`\sup|F|` along the run and reports whether the bound held.
"""

CASE_OBSERVERS = (
    "thesis_observer",
    "thesis_observer_n1",
    "super_twisting",
    "super_twisting_theorem_gains",
)
"""The observers of :func:`reproduce_observer`, in report order."""

OF_KAPPA = 6.0
"""Velocity bound :math:`\\kappa` of the thesis observer on the controller case, rad/s.

The state-feedback runs of Table 5.1 peak at :math:`|q| = 5.04` rad/s; rounded up.
"""

OF_ST_F_PLUS = 10.0
"""Perturbation bound of the super-twisting observer on the controller case, rad/s^2.

:math:`3 a_1 \\sup|q| + \\sup|d| = 3 \\cdot 0.6 \\cdot 5.04 + 0.2 = 9.3`; rounded up.
"""

OF_OBSERVERS = ("thesis_observer", "super_twisting")
"""The observers of :func:`reproduce_output_feedback`."""

MODEL = (0.6, 3.0, 2.0)
"""The plant coefficients a1 (1/s), a2 (rad/s^2), b of equations 5.1 and 5.6."""


# --- section 5.3 -----------------------------------------------------------------------------


def observer_test_input(
    b: float = 2.0,
    *,
    name: str = "test_input",
    inputs: Sequence[str] | None = None,
    outputs: Sequence[str] | None = None,
) -> Block:
    r"""Create the test input of section 5.3: :math:`u = (1/b)(-0.1x - 10v - 1000\sin 10t)`.

    It feeds back the *true* pitch angle and rate (the thesis's choice: the observer is
    tested in open loop, the input is only there to excite the plant), so the plant's
    motion does not depend on any observer.

    Parameters
    ----------
    b : float, default 2.0
        Control effectiveness of eq. 5.6; nonzero. A constant of the block, not a
        parameter (so that it does not merge with the plant's ``b``).
    name : str, default 'test_input'
        System name.
    inputs : list of str, optional
        Default ``['theta', 'q']`` (rad, rad/s).
    outputs : list of str, optional
        Default ``['u']``.

    Returns
    -------
    Block
        A static :class:`control.NonlinearIOSystem`.

    Examples
    --------
    >>> from rovctl.blocks.cases import observer_test_input
    >>> observer_test_input().output(0.0, [], [20.0, -60.0])  # (-2 + 600) / 2
    array([299.])
    """
    bb = V.nonzero("b", b)
    inputs = signal_names("inputs", inputs, ["theta", "q"])
    outputs = signal_names("outputs", outputs, ["u"])

    def output(t, x, u, p, m):
        return [(-0.1 * u[0] - 10.0 * u[1] - 1000.0 * m.sin(10.0 * t)) / bb]

    return Block(None, output, params={}, inputs=inputs, outputs=outputs, states=[], name=name)


def _theorem_gains(f_plus: float) -> tuple[float, float]:
    # alpha2 = 2 f+ and alpha1 = 1.1 x the least value of Davila et al.'s condition.
    a2 = 2.0 * f_plus
    return 1.1 * super_twisting_conditions(1.0, a2, f_plus)["k1_min"], a2


def case_observer(kind: str, *, name: str = "observer") -> Block:
    r"""Create one of the observers of the section 5.3 case, by name.

    Parameters
    ----------
    kind : str
        One of :data:`CASE_OBSERVERS`.
        ``thesis_observer``: eqs. 4.6-4.9 with eq. 5.7's gains as printed (n = 2 in 4.9);
        ``thesis_observer_n1``: the same with n = 1, the number of DOF;
        ``super_twisting``: :func:`rovctl.super_twisting_observer` with :data:`ST_F_PLUS`
        and Levant's gains :math:`1.5\sqrt{f^+}`, :math:`1.1 f^+`;
        ``super_twisting_theorem_gains``: :math:`\alpha_2 = 2f^+` and ``alpha1`` 1.1
        times the least value of Davila et al.'s sufficient condition. All start from
        zero estimates. Theorem-condition warnings are suppressed (the choices are
        documented; the reproduction reports the conditions).
    name : str, default 'observer'
        System name.

    Returns
    -------
    Block
        The observer, inputs ``theta``, ``u``, outputs ``theta_hat``, ``q_hat``.
    """
    f, g = rov_pitch_model(*MODEL)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TheoremConditionWarning)
        if kind in ("thesis_observer", "thesis_observer_n1"):
            return thesis_observer(
                f,
                g,
                1,
                eta0=0.1,
                eta2=1.0,
                eta3=1.0,
                eta5=1.0,
                alpha=0.9,
                beta=1.3,
                kappa=11.0,
                gamma=0.15,
                theta1=0.0,
                theta2=0.6,
                n_formula=2.0 if kind == "thesis_observer" else 1.0,
                name=name,
            )
        if kind == "super_twisting":
            return super_twisting_observer(f, g, 1, f_plus=ST_F_PLUS, name=name)
        if kind == "super_twisting_theorem_gains":
            a1, a2 = _theorem_gains(ST_F_PLUS)
            return super_twisting_observer(f, g, 1, f_plus=ST_F_PLUS, k1=a1, k2=a2, name=name)
    raise ValueError(f"kind must be one of {list(CASE_OBSERVERS)}, got {kind!r}")


def observer_case_loop(
    observer: ct.NonlinearIOSystem, *, name: str = "observer_case"
) -> ct.InterconnectedSystem:
    """Build the section 5.3 loop: plant 5.6 under the test input, observed by ``observer``.

    Plant :func:`rovctl.rov_pitch_plant` (a1 = 0.6, a2 = 3, b = 2, x(0) = (20, -60)),
    :func:`observer_test_input`, :func:`rovctl.blocks.observer_test_disturbance`, and the
    observer (inputs ``theta``, ``u``), joined by name with :func:`control.interconnect`.

    Parameters
    ----------
    observer : control.NonlinearIOSystem
        Any observer with inputs ``theta`` and ``u`` and outputs ``theta_hat``,
        ``q_hat`` (e.g. :func:`case_observer`).
    name : str, default 'observer_case'
        System name.

    Returns
    -------
    control.InterconnectedSystem
        Outputs ``theta``, ``q``, ``qdot``, ``u``, ``d``, ``theta_hat``, ``q_hat``.
    """
    plant = rov_pitch_plant(*MODEL, x0=OBSERVER_CASE_X0)
    blocks = [plant, observer_test_input(MODEL[2]), observer_test_disturbance(), observer]
    connections, unmatched = connect_by_name(blocks)
    if unmatched:
        raise ValueError(f"observer inputs {unmatched} are not signals of the loop")
    outputs = ["theta", "q", "qdot", "u", "d", "theta_hat", "q_hat"]
    return ct.interconnect(
        blocks,
        connections=connections,
        inplist=[],
        inputs=[],
        outlist=outputs,
        outputs=outputs,
        name=name,
        check_unused=False,
    )


# --- output feedback (section 6.2) -----------------------------------------------------------


def output_feedback_observer(kind: str, *, name: str = "observer") -> Block:
    r"""Create an observer for the thesis's controller case (equations 5.1, 5.2).

    Parameters
    ----------
    kind : {'thesis_observer', 'super_twisting'}
        ``thesis_observer``: eqs. 4.6-4.9 with eq. 5.7's gains, n = 1,
        :math:`\kappa` = :data:`OF_KAPPA`, :math:`\gamma = 0.2` (the bound of
        :math:`0.1\cos x_1 + 0.1\sin x_2`), :math:`\theta_1 = 0`,
        :math:`\theta_2 = 0.6`; ``super_twisting``: :func:`rovctl.super_twisting_observer`
        with :data:`OF_ST_F_PLUS` and Levant's gains. Both start at
        :math:`\hat x(0) = \theta(0) = 5` (the measured angle) and :math:`\hat v(0) = 0`.
    name : str, default 'observer'
        System name.

    Returns
    -------
    Block
        Inputs ``theta``, ``u``; outputs ``theta_hat``, ``q_hat``.
    """
    f, g = rov_pitch_model(*MODEL)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TheoremConditionWarning)
        if kind == "thesis_observer":
            return thesis_observer(
                f,
                g,
                1,
                kappa=OF_KAPPA,
                gamma=0.2,
                theta1=0.0,
                theta2=0.6,
                xhat0=THESIS_X0[0],
                vhat0=0.0,
                name=name,
            )
        if kind == "super_twisting":
            return super_twisting_observer(
                f, g, 1, f_plus=OF_ST_F_PLUS, xhat0=THESIS_X0[0], vhat0=0.0, name=name
            )
    raise ValueError(f"kind must be one of {list(OF_OBSERVERS)}, got {kind!r}")


def thesis_output_feedback_loop(design: str, observer: str | ct.NonlinearIOSystem):
    r"""Build the thesis's controller case (equations 5.1, 5.2) closed through an observer.

    As :func:`rovctl.blocks.thesis_loop` (plant from (5, -2), reference
    ``sin 2t + cos 3t``, disturbance ``0.1 cos x1 + 0.1 sin x2``, eq. 5.1's gains), but
    the controller's rate is the observer's estimate ``q_hat``; the derivative designs'
    acceleration is Levant's first-order differentiator of ``q_hat``
    (:func:`rovctl.output_feedback_loop`'s default).

    Parameters
    ----------
    design : {'NTSMC1', 'NTSMC2', 'ANTSMC1', 'ANTSMC2'}
        Controller, case-insensitive.
    observer : str or control.NonlinearIOSystem
        A name for :func:`output_feedback_observer` or an observer block.

    Returns
    -------
    control.InterconnectedSystem
        The loop, with outputs of the plant (``theta``, ``q``, ...), reference,
        controller (``u``, ``e1``, ``e2`` of the *estimated* rate, ...) and observer.
    """
    if design.lower() not in CONTROLLERS:
        raise ValueError(f"design must be one of {sorted(CONTROLLERS)}, got {design!r}")
    obs = output_feedback_observer(observer) if isinstance(observer, str) else observer
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TheoremConditionWarning)
        ctrl = controller(design)
    return output_feedback_loop(
        ctrl,
        obs,
        plant=rov_pitch_plant(*MODEL, x0=THESIS_X0),
        reference=thesis_reference(),
        disturbance=state_disturbance(0.1, 0.1),
    )
