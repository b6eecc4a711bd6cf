r"""The vehicle's tracking loop: reference, observer, and the loop with explicit connections.

- :func:`vehicle_reference`: a pose to hold or a trajectory :math:`\eta_d(t)` with its
  first two derivatives, the signals a :func:`rovctl.blocks.vehicles.vehicle_controller`
  reads.
- :func:`vehicle_observer`: the thesis's observer (eqs. 4.6-4.9) or the super-twisting
  observer with n = 6, estimating :math:`\dot\eta` from the measured pose. After computed
  torque the vehicle is the chain of double integrators of eq. 4.4 with :math:`f = 0`,
  :math:`g = 1` and input the controller's virtual acceleration :math:`a`:
  :math:`\ddot\eta = a + d`, where :math:`d` lumps the model error, the current and the
  controller's use of the estimate instead of the true velocity
  (:func:`rovctl.blocks.vehicles.inverse_dynamics.lumped_disturbance` with ``nu_model``).
  The observer's bounds of Assumptions 2-4 are then :math:`\kappa \ge \|\dot\eta\|`,
  :math:`\gamma \ge \|d\|` and :math:`\theta_1 = \theta_2 = 0` (the model part
  :math:`f = 0` has no Lipschitz term).
- :func:`vehicle_loop`: vehicle, reference and controller (and observer, allocation,
  thruster lag) joined by :func:`control.interconnect` with an explicit connection list.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence

import control as ct
import numpy as np

from ...core import validation as V
from ..block import Block
from ..differentiators import levant_differentiator
from ..loops import OUTPUT_FEEDBACK_L
from ..observers import super_twisting_observer, thesis_observer
from ..signals import central_derivative
from .bluerov2 import PITCH_WARNING_DEG, bluerov2_heavy
from .control import COORDINATES
from .thrusters import T200_LAG_S, ThrusterAllocation, thrust_allocator, thruster_lag

__all__ = ["VEHICLE_LEVANT_L", "vehicle_loop", "vehicle_observer", "vehicle_reference"]

VEHICLE_LEVANT_L = OUTPUT_FEEDBACK_L
"""Default Lipschitz constant of the output-feedback differentiators, m/s^3 and rad/s^3.

The 1-DOF output-feedback loop's (:data:`rovctl.blocks.loops.OUTPUT_FEEDBACK_L`).
"""

_BODY = ("u", "v", "w", "p", "q", "r")
_WRENCH = tuple(f"tau_{w}" for w in "XYZKMN")
_REFERENCE = [f"{c}{s}_d" for s in ("", "dot", "ddot") for c in COORDINATES]


def _six(name: str, value) -> list[float]:
    vals = list(np.asarray(value, dtype=float).reshape(-1))
    if len(vals) != 6:
        raise ValueError(f"{name} must give 6 values ({', '.join(COORDINATES)}), got {len(vals)}")
    return [V.finite(f"{name}[{i}]", v) for i, v in enumerate(vals)]


def vehicle_reference(
    pose: Sequence[float] | None = None,
    *,
    trajectory: Callable[[float], Sequence[float]] | None = None,
    rate: Callable[[float], Sequence[float]] | None = None,
    acceleration: Callable[[float], Sequence[float]] | None = None,
    fd_dt: float = 1e-3,
    name: str = "reference",
) -> Block:
    r"""Create the 6-DOF reference :math:`\eta_d, \dot\eta_d, \ddot\eta_d` for a vehicle loop.

    Outputs ``x_d ... psi_d`` (m, rad), ``xdot_d ... psidot_d``, ``xddot_d ... psiddot_d``
    (NED, ZYX Euler angles), the reference of the error :math:`e = \eta - \eta_d` the
    per-DOF designs act on (the thesis's :math:`x_{1d}, x_{2d}, \dot x_{2d}` of 3.4, per
    DOF). Angles are not wrapped: a yaw reference must be continuous.

    Parameters
    ----------
    pose : sequence of 6 floats, optional
        A pose to hold (station keeping): constant, zero derivatives. Default the origin
        when no `trajectory` is given.
    trajectory : callable ``trajectory(t) -> 6 floats``, optional
        :math:`\eta_d(t)`, t in s.
    rate, acceleration : callable ``(t) -> 6 floats``, optional
        Its first and second derivatives; when omitted, five-point central differences of
        step `fd_dt` (error :math:`O(h^4)`, as :func:`rovctl.blocks.reference`).
    fd_dt : float, default 1e-3
        Difference step, s; > 0.
    name : str, default 'reference'
        System name.

    Returns
    -------
    Block
        Static, no inputs.

    Raises
    ------
    ValueError
        For both or neither of `pose` and `trajectory` given wrongly, a pose or a value at
        t = 0 that is not 6 finite numbers, or a non-callable trajectory.

    Warns
    -----
    RuntimeWarning
        For a pitch reference (at t = 0) within :data:`PITCH_WARNING_DEG` of
        :math:`\pm 90^\circ`, where :math:`J^{-1}` does not exist.

    Examples
    --------
    >>> ref = vehicle_reference(trajectory=lambda t: [t, 0, 0, 0, 0, 0.5 * t * t])
    >>> [round(float(v), 9) for v in ref.output(2.0, [], [])[[0, 5, 11, 17]]]
    [2.0, 2.0, 2.0, 1.0]
    """
    if pose is not None and trajectory is not None:
        raise ValueError("give a pose to hold or a trajectory, not both")
    h = V.positive("fd_dt", fd_dt)
    if trajectory is None:
        p0 = _six("pose", [0.0] * 6 if pose is None else pose)
        if rate is not None or acceleration is not None:
            raise ValueError("rate and acceleration belong to a trajectory, not to a pose")
        values = p0 + [0.0] * 12

        def output(t, x, u, p, m):
            return list(values)

    else:
        if not callable(trajectory):
            raise ValueError(f"trajectory must be callable trajectory(t), got {trajectory!r}")

        def as_array(f):
            return lambda t: np.asarray(f(t), dtype=float).reshape(6)

        eta_d = as_array(trajectory)
        d1 = as_array(rate) if rate is not None else central_derivative(eta_d, h)
        d2 = as_array(acceleration) if acceleration is not None else central_derivative(d1, h)
        for what, f in (("trajectory", eta_d), ("rate", d1), ("acceleration", d2)):
            _six(f"{what}(0)", f(0.0))
        p0 = list(eta_d(0.0))

        def output(t, x, u, p, m):
            return [float(v) for v in (*eta_d(t), *d1(t), *d2(t))]

    if abs(math.cos(p0[4])) < math.cos(math.radians(PITCH_WARNING_DEG)):
        warnings.warn(
            f"pitch reference theta_d = {math.degrees(p0[4]):.4g} deg is within "
            f"{90.0 - PITCH_WARNING_DEG:g} deg of +-90 deg, where J^-1 (computed torque) "
            "does not exist",
            RuntimeWarning,
            stacklevel=V.user_stacklevel(),
        )
    return Block(
        None,
        output,
        params={},
        inputs=[],
        outputs=_REFERENCE,
        states=[],
        name=name,
        depends={y: () for y in _REFERENCE},
    )


def _zero_drift(x, v, m):
    return [0.0] * 6


def _unit_gain(x, m):
    return [1.0] * 6


def vehicle_observer(
    kind: str = "thesis",
    *,
    xhat0: Sequence[float] | None = None,
    vhat0: Sequence[float] | None = None,
    name: str = "observer",
    **gains,
) -> Block:
    r"""Create the thesis's observer (or the super-twisting one) for the 6-DOF vehicle.

    The chain (4.4) with n = 6, :math:`f = 0`, :math:`g = 1` and input the virtual
    acceleration :math:`a` (module text): inputs the measured pose ``x ... psi`` and
    ``a_x ... a_psi``; outputs the estimates ``x_hat ... psi_hat`` and
    ``xdot_hat ... psidot_hat`` (:math:`\hat{\dot\eta}`, m/s and rad/s), which feed a
    :func:`rovctl.blocks.vehicles.vehicle_controller` built with ``velocity='ned'`` (it
    converts them to :math:`\hat\nu = J^{-1}\hat{\dot\eta}`).

    Parameters
    ----------
    kind : {'thesis', 'super_twisting'}, default 'thesis'
        :func:`rovctl.thesis_observer` (eqs. 4.6-4.9; :math:`h` uses the norm of all six
        rate estimates, so the chains are coupled through it) or
        :func:`rovctl.super_twisting_observer` (one per DOF, decoupled).
    xhat0, vhat0 : sequence of 6 floats, optional
        Initial estimates of the pose and of :math:`\dot\eta`; zeros if omitted (start
        the pose estimate at the vehicle's pose).
    name : str, default 'observer'
        System name.
    **gains
        The observer's gains: ``eta0``, ``eta2``, ``eta3``, ``eta5``, ``alpha``, ``beta``,
        ``kappa``, ``gamma``, ``theta1``, ``theta2`` (thesis; :math:`\kappa` bounds
        :math:`\|\dot\eta\|`, :math:`\gamma` bounds :math:`\|d\|`; defaults those of
        :func:`rovctl.thesis_observer` but :math:`\theta_1 = \theta_2 = 0`, as
        :math:`f = 0`) or ``f_plus``, ``k1``, ``k2`` (super-twisting; ``f_plus`` bounds
        each :math:`|d_i|`).

    Returns
    -------
    Block
        A :class:`control.NonlinearIOSystem` with 12 states.

    Raises
    ------
    ValueError
        For an unknown kind, a gain the observer refuses, or estimates not of 6 values.
    TypeError
        For an unknown gain name.

    Examples
    --------
    >>> obs = vehicle_observer(xhat0=[1.0, 0, 0, 0, 0, 0])
    >>> obs.input_labels[5:8], obs.output_labels[6]
    (['psi', 'a_x', 'a_y'], 'xdot_hat')
    """
    V.one_of("kind", kind, ["thesis", "super_twisting"])
    inputs = list(COORDINATES) + [f"a_{c}" for c in COORDINATES]
    outputs = [f"{c}_hat" for c in COORDINATES] + [f"{c}dot_hat" for c in COORDINATES]
    x0 = None if xhat0 is None else _six("xhat0", xhat0)
    v0 = None if vhat0 is None else _six("vhat0", vhat0)
    if kind == "thesis":
        make = thesis_observer
        gains = {"theta1": 0.0, "theta2": 0.0, **gains}  # f = 0: no Lipschitz term
    else:
        make = super_twisting_observer
    return make(
        _zero_drift,
        _unit_gain,
        6,
        xhat0=x0,
        vhat0=v0,
        name=name,
        inputs=inputs,
        outputs=outputs,
        **gains,
    )


def vehicle_loop(
    controller: ct.NonlinearIOSystem,
    plant: ct.NonlinearIOSystem | None = None,
    reference: ct.NonlinearIOSystem | None = None,
    *,
    observer: ct.NonlinearIOSystem | None = None,
    acceleration: str | None = None,
    levant_L: float = VEHICLE_LEVANT_L,
    allocation: ThrusterAllocation | None = None,
    lag: float | None = T200_LAG_S,
    outputs: Sequence[str] | None = None,
    name: str = "vehicle_loop",
) -> ct.InterconnectedSystem:
    r"""Close the vehicle's tracking loop: vehicle, reference, controller [observer, thrusters].

    Connections (explicit, :func:`control.interconnect`):

    - controller pose inputs ``x ... psi`` from the vehicle;
    - its rates from the vehicle's ``u ... r`` (``velocity='body'``) or the observer's
      ``xdot_hat ... psidot_hat`` (``velocity='ned'``: output feedback, no velocity
      sensor); a derivative-surface design's ``xddot ... psiddot`` from the vehicle's
      acceleration outputs;
    - a derivative-surface design's acceleration inputs from the vehicle's acceleration
      outputs (``acceleration='plant'``, an acceleration sensor) or, for output feedback,
      from six first-order Levant differentiators (:func:`rovctl.blocks.levant_differentiator`,
      blocks ``differentiator_x`` ...) of the observer's ``xdot_hat ... psidot_hat``,
      whose ``xddot_hat ... psiddot_hat`` are the acceleration estimates
      (``acceleration='levant'``, as :func:`rovctl.output_feedback_loop` does for one DOF);
    - its reference inputs from the reference;
    - the wrench ``tau_X ... tau_N`` to the vehicle, or with `allocation` to the
      allocator (:func:`rovctl.blocks.thrust_allocator`), whose force commands go through
      the thruster lag (:func:`rovctl.blocks.thruster_lag`, time constant `lag`, the
      allocation's limits) to the eight thruster inputs;
    - the observer's pose inputs from the vehicle, its ``a_x ... a_psi`` from the
      controller.

    The vehicle's ``current_N``, ``current_E``, ``current_D`` and ``tau_ext_X`` ...
    ``tau_ext_N`` stay inputs of the loop (zero unless driven).

    Parameters
    ----------
    controller : control.NonlinearIOSystem
        A :func:`rovctl.blocks.vehicles.vehicle_controller` (or a system with its signal
        names).
    plant : control.NonlinearIOSystem, optional
        Default :func:`rovctl.bluerov2_heavy` with ``accelerations=True`` (and
        ``actuation='thrusters'`` with `allocation`); a given plant must have the
        accelerations when the controller reads them.
    reference : control.NonlinearIOSystem, optional
        Default :func:`vehicle_reference` ``()``: hold the origin.
    observer : control.NonlinearIOSystem, optional
        A :func:`vehicle_observer`; required by, and only used with, a controller built
        with ``velocity='ned'``.
    acceleration : {'plant', 'levant'}, optional
        Where a derivative-surface design (NTSMC2, ANTSMC2) reads :math:`\ddot\eta`:
        default ``'levant'`` with an observer (output feedback: no sensor but the pose),
        ``'plant'`` without one. Ignored for the other designs.
    levant_L : float, default ``VEHICLE_LEVANT_L``
        The differentiators' Lipschitz constant, a bound of :math:`|\dddot\eta_i|`
        (m/s^3, rad/s^3); > 0.
    allocation : ThrusterAllocation, optional
        Thruster layout, limits and failures; default none (the wrench drives the vehicle
        directly, no limits).
    lag : float or None, default :data:`rovctl.blocks.vehicles.T200_LAG_S`
        Thruster time constant, s (with `allocation`); None: no lag, the allocated forces
        act at once.
    outputs : list of str, optional
        Loop outputs; default every output of the vehicle, reference, controller,
        observer, allocator and thrusters.
    name : str, default 'vehicle_loop'
        System name.

    Returns
    -------
    control.InterconnectedSystem
        States named ``block_state`` (``vehicle_x``, ``controller_z1_x``, ...).

    Raises
    ------
    ValueError
        For a controller without the vehicle controller's signals, an observer missing or
        given where not used, a plant without the signals needed, or `outputs` naming a
        signal that is not in the loop.

    Examples
    --------
    >>> import rovctl
    >>> from rovctl.blocks.vehicles import vehicle_controller, vehicle_loop
    >>> loop = vehicle_loop(vehicle_controller("lqr"))
    >>> loop.nstates, loop.input_labels[:3]
    (12, ['current_N', 'current_E', 'current_D'])
    """
    cin = list(controller.input_labels)
    if cin[:6] != list(COORDINATES) or "tau_X" not in controller.output_labels:
        raise ValueError(
            "controller must have the inputs and outputs of vehicle_controller (pose inputs "
            f"{list(COORDINATES)}, wrench outputs tau_X ... tau_N); got inputs {cin[:6]}"
        )
    ned = cin[6] == "xdot"
    if ned and observer is None:
        raise ValueError("a controller with velocity='ned' needs an observer (vehicle_observer)")
    if observer is not None and not ned:
        raise ValueError(
            "observer given, but the controller reads body velocities: build it "
            "with velocity='ned' for output feedback"
        )
    if observer is not None and "a_x" not in controller.output_labels:
        raise ValueError(
            "the observer's input is the virtual acceleration a_x ...: a model-based "
            "design (not the PID) is needed for output feedback"
        )
    thrusters = allocation is not None
    if plant is None:
        plant = bluerov2_heavy(
            actuation="thrusters" if thrusters else "wrench", accelerations=True
        )
    reference = vehicle_reference() if reference is None else reference
    blocks = [plant, reference, controller]
    conn = []

    def link(dst_blk, dst, src_blk, src):
        for blk, sig, kind in ((dst_blk, dst, "input"), (src_blk, src, "output")):
            labels = blk.input_labels if kind == "input" else blk.output_labels
            if sig not in labels:
                raise ValueError(f"{blk.name!r} has no {kind} {sig!r} (needed by the loop)")
        conn.append([f"{dst_blk.name}.{dst}", f"{src_blk.name}.{src}"])

    for c in COORDINATES:
        link(controller, c, plant, c)
    rates = [f"{c}dot" for c in COORDINATES] if ned else list(_BODY)
    for i, r in enumerate(rates):
        if ned:
            link(controller, r, observer, f"{COORDINATES[i]}dot_hat")
        else:
            link(controller, r, plant, r)
    for r in _REFERENCE:
        link(controller, r, reference, r)
    derivative = "xddot" in cin
    if acceleration is None:
        acceleration = "levant" if observer is not None else "plant"
    V.one_of("acceleration", acceleration, ["plant", "levant"])
    if derivative and acceleration == "levant":
        if observer is None:
            raise ValueError(
                "acceleration='levant' differentiates an observer's estimate: give one"
            )
        L = V.positive("levant_L", levant_L)
        for c in COORDINATES:
            red = levant_differentiator(
                1,
                L,
                name=f"differentiator_{c}",
                inputs=[f"{c}dot_hat"],
                outputs=[f"{c}dot_red", f"{c}ddot_hat"],
            )
            blocks.append(red)
            link(red, f"{c}dot_hat", observer, f"{c}dot_hat")
            link(controller, f"{c}ddot", red, f"{c}ddot_hat")
    elif derivative:
        for c in COORDINATES:
            link(controller, f"{c}ddot", plant, f"{c}ddot")
    if observer is not None:
        blocks.append(observer)
        for c in COORDINATES:
            link(observer, c, plant, c)
            link(observer, f"a_{c}", controller, f"a_{c}")
    if thrusters:
        alloc = thrust_allocator(allocation)
        blocks.append(alloc)
        for w in _WRENCH:
            link(alloc, w, controller, w)
        n = allocation.matrix.shape[1]
        src = alloc
        if lag is not None:
            src = thruster_lag(lag, n=n, f_min=allocation.f_min, f_max=allocation.f_max)
            blocks.append(src)
            for i in range(n):
                link(src, f"f{i + 1}_c", alloc, f"f{i + 1}_c")
        for i in range(n):
            link(plant, f"f{i + 1}", src, src.output_labels[i])
    else:
        for w in _WRENCH:
            link(plant, w, controller, w)
    fed = {c[0] for c in conn}
    free = [f"{plant.name}.{u}" for u in plant.input_labels if f"{plant.name}.{u}" not in fed]
    names = [b.name for b in blocks]
    if len(set(names)) != len(names):
        raise ValueError(f"block names must differ, got {names}")
    if outputs is None:
        outputs = []
        for b in blocks:
            outputs += [y for y in b.output_labels if y not in outputs]
    where = {}
    for b in blocks:
        for y in b.output_labels:
            where.setdefault(y, f"{b.name}.{y}")
    missing = [y for y in outputs if y not in where]
    if missing:
        raise ValueError(f"outputs {missing} are not signals of the loop")
    return ct.interconnect(
        blocks,
        connections=conn,
        inplist=free,
        inputs=[f.split(".", 1)[1] for f in free],
        outlist=[where[y] for y in outputs],
        outputs=list(outputs),
        name=name,
        check_unused=False,
    )
