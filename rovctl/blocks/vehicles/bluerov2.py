r"""The BlueROV2 Heavy as a python-control block: Fossen's 6-DOF model, two parameter sets.

:func:`bluerov2_heavy` builds the model of :mod:`rovctl.blocks.vehicles.fossen` with the
Heavy's eight thrusters (:mod:`rovctl.blocks.vehicles.thrusters`) and every coefficient in
``params``.

Parameter sets (the sources list magnitudes; here :math:`M_A` has a positive diagonal,
:math:`M_{a,u} = -X_{\dot u}`, and the damping coefficients are positive, :math:`d_{l,u} =
-X_u`, :math:`d_{q,u} = -X_{|u|u}`; tests pin the convention):

``'von_benzon_2022'`` (default)
    von Benzon, Sørensen, Uth, Jouffroy, Liniger and Pedersen, "An Open-Source Benchmark
    Simulator: Control of a BlueROV2 Underwater Robot", J. Mar. Sci. Eng. 10(12) 1898,
    2022, Table A1: :math:`m` = 13.5 kg, :math:`V` = 0.0134 m^3, :math:`I_g` =
    diag(0.26, 0.23, 0.37) kg m^2, :math:`r_g = 0`, :math:`r_b = (0, 0, -0.01)` m (the CB
    1 cm above the CG), added mass (6.36, 7.12, 18.68, 0.189, 0.135, 0.222), linear damping
    (13.7, 0, 33.0, 0, 0.8, 0), quadratic damping (141, 217, 190, 1.19, 0.47, 1.5).
    :math:`W = mg`, :math:`B = \rho gV` with :math:`g` = 9.82 m/s^2 and :math:`\rho` = 1000
    kg/m^3, the values of two public reimplementations (ViktorNfa/bluerov2_dynamics
    ``fossen/BlueROV2.py``; a MATLAB script of the Heavy's specifications in the public
    corpus); a third (a YAML configuration) uses :math:`\rho` = 1028. Table A1 itself
    could not be read here. So :math:`W` = 132.57 N, :math:`B` = 131.588 N: 0.98 N heavy.
``'wu_2018'``
    C.-J. Wu, *6-DoF Modelling and Control of a Remotely Operated Vehicle*, Master's
    thesis, Flinders University, 2018, as in OsloMet-OceanLab/BlueROV2
    ``BlueRov_m_script.m``: :math:`m` = 11.5 kg, :math:`W` = 112.8 N, :math:`B` = 114.8 N
    (2 N buoyant), :math:`I_g` = diag(0.16, 0.16, 0.16) kg m^2, :math:`r_g = (0, 0, 0.02)`
    m (the CG 2 cm below the CB), :math:`r_b = 0`, added mass (5.5, 12.7, 14.57, 0.12, 0.12,
    0.12), linear damping (4.03, 6.22, 5.18, 0.07, 0.07, 0.07), quadratic damping (18.18,
    21.66, 36.99, 1.55, 1.55, 1.55). Another public model of the same set puts
    :math:`r_b = (0, 0, 0.02)` and :math:`r_g = 0` (the CB *below* the CG: statically
    unstable); the OsloMet script and Wu's own description (CG 2 cm below CB) agree with
    the set here.

Where the sources disagree on :math:`C_{RB}`: von Benzon et al.'s printed matrix has two
entries (roll-pitch, :math:`\pm I_z r`) whose signs ViktorNfa's reimplementation calls
wrong against Fossen's form; here :math:`C_{RB}` is not transcribed but built from
:math:`M_{RB}` by Fossen's parametrisation, and the tests check that it is skew-symmetric.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence

from ...core import validation as V
from ..block import Block, signal_names
from .fossen import (
    MassInverse,
    cross,
    euler_entries,
    euler_to_quaternion,
    matvec,
    matvec_t,
    quaternion_rate,
    quaternion_rotation_entries,
    quaternion_to_euler,
    relative_acceleration,
)
from .inverse_dynamics import ned_acceleration
from .thrusters import allocation_matrix

__all__ = [
    "BLUEROV2_PARAMETERS",
    "MODEL_KEYS",
    "PITCH_WARNING_DEG",
    "VON_BENZON_2022",
    "WU_2018",
    "bluerov2_heavy",
    "check_vehicle_parameters",
]

_G_VB, _RHO_VB, _V_VB, _M_VB = 9.82, 1000.0, 0.0134, 13.5  # von Benzon et al. 2022 (above)


def _coefficients(added, linear, quadratic) -> dict:
    out = {}
    for tag, values in (("Ma", added), ("Dl", linear), ("Dq", quadratic)):
        out.update({f"{tag}_{d}": float(v) for d, v in zip("uvwpqr", values, strict=True)})
    return out


VON_BENZON_2022 = {
    "m": _M_VB,
    "Ix": 0.26,
    "Iy": 0.23,
    "Iz": 0.37,
    "xg": 0.0,
    "yg": 0.0,
    "zg": 0.0,
    "xb": 0.0,
    "yb": 0.0,
    "zb": -0.01,
    "W": _M_VB * _G_VB,
    "B": _RHO_VB * _G_VB * _V_VB,
    **_coefficients(
        (6.36, 7.12, 18.68, 0.189, 0.135, 0.222),
        (13.7, 0.0, 33.0, 0.0, 0.8, 0.0),
        (141.0, 217.0, 190.0, 1.19, 0.47, 1.5),
    ),
}
"""The BlueROV2 Heavy of von Benzon et al. 2022, Table A1 (module text), SI units."""

WU_2018 = {
    "m": 11.5,
    "Ix": 0.16,
    "Iy": 0.16,
    "Iz": 0.16,
    "xg": 0.0,
    "yg": 0.0,
    "zg": 0.02,
    "xb": 0.0,
    "yb": 0.0,
    "zb": 0.0,
    "W": 112.8,
    "B": 114.8,
    **_coefficients(
        (5.5, 12.7, 14.57, 0.12, 0.12, 0.12),
        (4.03, 6.22, 5.18, 0.07, 0.07, 0.07),
        (18.18, 21.66, 36.99, 1.55, 1.55, 1.55),
    ),
}
"""The BlueROV2 Heavy of Wu 2018 (module text), SI units."""

BLUEROV2_PARAMETERS = {"von_benzon_2022": VON_BENZON_2022, "wu_2018": WU_2018}
"""The parameter sets by name (the factory copies them; change a vehicle through ``params``)."""

PITCH_WARNING_DEG = 85.0
"""An initial pitch beyond this many degrees warns (Euler angles are singular at 90)."""

_CURRENT = ("Vc_N", "Vc_E", "Vc_D")
_POSITIVE = ("m", "Ix", "Iy", "Iz", "W", "B")
_LEVERS = ("xg", "yg", "zg", "xb", "yb", "zb")
_MAGNITUDES = {
    "Ma": "the added mass -X_udot, -Y_vdot, ... (Fossen's derivatives are negative)",
    "Dl": "the linear damping -X_u, -Y_v, ... (damping removes energy)",
    "Dq": "the quadratic damping -X_|u|u, ... (damping removes energy)",
}
_STATES_EULER = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"]
_QUATERNION = ["quat_w", "quat_x", "quat_y", "quat_z"]
_STATES_QUAT = _STATES_EULER[:3] + _QUATERNION + _STATES_EULER[6:]
_WRENCH = [f"tau_{w}" for w in "XYZKMN"]


MODEL_KEYS = (
    *_POSITIVE,
    *_LEVERS,
    *(f"{tag}_{d}" for tag in _MAGNITUDES for d in "uvwpqr"),
)
"""The keys of a vehicle's model (mass, inertia, CG, CB, W, B, added mass, damping)."""


def check_vehicle_parameters(p: Mapping, n_thrusters: int = 0, suffix: str = "") -> None:
    """Check a vehicle's parameters: what :func:`bluerov2_heavy` refuses, by name.

    Parameters
    ----------
    p : mapping
        The parameters (:func:`bluerov2_heavy`'s keys, each followed by `suffix`).
    n_thrusters : int, default 0
        How many efficiencies ``eff_1`` ... to check (in [0, 1]).
    suffix : str, default ''
        Appended to every key: ``'_hat'`` checks a controller's model (``m_hat``, ...),
        without the current.

    Raises
    ------
    TypeError
        For a value that is not a real number.
    ValueError
        For a mass, inertia, weight or buoyancy not > 0, a negative added mass or
        damping, an efficiency outside [0, 1], or a non-finite value.
    """
    for k in _POSITIVE:
        V.positive(k + suffix, p[k + suffix])
    for k in _LEVERS + (() if suffix else _CURRENT):
        V.finite(k + suffix, p[k + suffix])
    for tag, what in _MAGNITUDES.items():
        for d in "uvwpqr":
            key = f"{tag}_{d}{suffix}"
            if V.finite(key, p[key]) < 0.0:
                raise ValueError(f"{key} must be >= 0: it is {what}; got {p[key]!r}")
    for i in range(n_thrusters):
        key = f"eff_{i + 1}"
        if not 0.0 <= V.finite(key, p[key]) <= 1.0:
            raise ValueError(
                f"{key} must lie in [0, 1] (share of thruster {i + 1}'s force delivered; "
                f"0 = failed), got {p[key]!r}"
            )


def _initial_state(x0, quaternion: bool) -> list[float]:
    if x0 is None:
        x0 = [0.0] * 12
    x0 = list(x0)
    if len(x0) != 12:
        raise ValueError(
            f"x0 must have 12 entries (x, y, z, phi, theta, psi, u, v, w, p, q, r), got {len(x0)}"
        )
    x0 = [V.finite(f"x0[{i}]", v) for i, v in enumerate(x0)]
    if not quaternion and abs(math.cos(x0[4])) < math.cos(math.radians(PITCH_WARNING_DEG)):
        warnings.warn(
            f"initial pitch theta = {math.degrees(x0[4]):.4g} deg is within "
            f"{90.0 - PITCH_WARNING_DEG:g} deg of the Euler-angle singularity at +-90 deg "
            "(T(Theta) divides by cos(theta)); use attitude='quaternion'",
            RuntimeWarning,
            stacklevel=V.user_stacklevel(),
        )
    if quaternion:
        return x0[:3] + list(euler_to_quaternion(*x0[3:6])) + x0[6:]
    return x0


def _actuation(actuation: str, positions, directions) -> tuple[list[str], object]:
    """Return the actuation inputs' names and ``wrench(u, p) -> 6 signals``."""
    if actuation == "wrench":
        return list(_WRENCH), lambda u, p: list(u[:6])
    b = allocation_matrix(positions, directions)
    n = b.shape[1]
    cols = [[float(v) for v in b[:, i]] for i in range(n)]

    def wrench(u, p):
        f = [p[f"eff_{i + 1}"] * u[i] for i in range(n)]
        return [sum(cols[i][j] * f[i] for i in range(n)) for j in range(6)]

    return [f"f{i + 1}" for i in range(n)], wrench


def bluerov2_heavy(
    source: str = "von_benzon_2022",
    *,
    params: Mapping[str, float] | None = None,
    actuation: str = "wrench",
    attitude: str = "euler",
    x0: Sequence[float] | None = None,
    thruster_positions: Sequence[Sequence[float]] | None = None,
    thruster_directions: Sequence[Sequence[float]] | None = None,
    accelerations: bool = False,
    name: str = "vehicle",
    inputs: Sequence[str] | None = None,
    outputs: Sequence[str] | None = None,
    states: Sequence[str] | None = None,
) -> Block:
    r"""Create the 6-DOF BlueROV2 Heavy (Fossen's model) as an I/O system.

    .. math::

       \dot\eta = J(\eta)\nu, \qquad
       M\dot\nu_r + C(\nu_r)\nu_r + D(\nu_r)\nu_r + g(\eta) = \tau + \tau_{ext},
       \qquad \nu_r = \nu - [R^\top v_c^n; 0]

    (Fossen 2021, Eqs. 6.111-6.116; every term and its source in
    :mod:`rovctl.blocks.vehicles.fossen`). States: NED position ``x, y, z`` (m, ``z``
    down), ZYX Euler angles ``phi, theta, psi`` (rad) and body velocities ``u, v, w, p,
    q, r`` (m/s, rad/s). The Euler kinematics divide by :math:`\cos\theta`: at pitch
    :math:`\pm 90^\circ` they do not exist, near it the angle rates grow without bound
    and a run through it stops with a :class:`rovctl.SimulationError` or returns
    meaningless angles. ``attitude='quaternion'`` has no such point.

    Parameters
    ----------
    source : {'von_benzon_2022', 'wu_2018'}, default 'von_benzon_2022'
        Parameter set (:data:`BLUEROV2_PARAMETERS`; sources in the module text).
    params : mapping, optional
        Values replacing the set's: ``m`` (kg), ``Ix``, ``Iy``, ``Iz`` (kg m^2, about the
        CG), ``xg``, ``yg``, ``zg``, ``xb``, ``yb``, ``zb`` (CG and CB from CO, m, body
        axes), ``W``, ``B`` (weight, buoyancy, N), ``Ma_u`` ... ``Ma_r`` (added mass >= 0,
        kg and kg m^2), ``Dl_u`` ... ``Dl_r`` (linear damping >= 0), ``Dq_u`` ... ``Dq_r``
        (quadratic damping >= 0), ``Vc_N``, ``Vc_E``, ``Vc_D`` (the current, m/s, NED,
        default 0) and, with ``actuation='thrusters'``, ``eff_1`` ... ``eff_8`` (share of
        each thruster's force delivered, in [0, 1], default 1; 0 = failed). All are
        parameters of the block.
    actuation : {'wrench', 'thrusters'}, default 'wrench'
        The first inputs: the wrench :math:`\tau` (``tau_X`` ... ``tau_N``, N and N m,
        body axes) or the eight thruster forces ``f1`` ... ``f8`` (N, mapped by
        :func:`rovctl.blocks.vehicles.allocation_matrix` of the thruster geometry).
    attitude : {'euler', 'quaternion'}, default 'euler'
        ``'quaternion'``: states ``quat_w, quat_x, quat_y, quat_z`` in place of the Euler
        angles (Fossen 2021, Section 2.2), and ``phi, theta, psi`` as extra outputs.
    x0 : sequence of 12 floats, optional
        Default initial state ``(x, y, z, phi, theta, psi, u, v, w, p, q, r)`` (converted to
        a quaternion for ``attitude='quaternion'``); zeros if omitted. A pitch within
        :data:`PITCH_WARNING_DEG` of 90 deg warns with Euler angles.
    thruster_positions, thruster_directions : array_like, shape (8, 3), optional
        Thruster layout for ``actuation='thrusters'``; default the Heavy's
        (:data:`rovctl.blocks.vehicles.HEAVY_THRUSTER_POSITIONS`, ...).
    accelerations : bool, default False
        Add the outputs ``xddot``, ``yddot``, ``zddot``, ``phiddot``, ``thetaddot``,
        ``psiddot``: :math:`\ddot\eta = J\dot\nu + \dot J\nu`
        (:func:`rovctl.blocks.vehicles.inverse_dynamics.ned_acceleration`; m/s^2, rad/s^2),
        direct feedthrough of every input (what a derivative-surface controller reads,
        and what the lumped disturbance :math:`d = \ddot\eta - a` is measured from).
    name : str, default 'vehicle'
        System name.
    inputs : list of str, optional
        Default: the actuation (6 or 8), then ``current_N``, ``current_E``,
        ``current_D`` (m/s, NED, added to ``Vc_N`` ...; a current that changes in time is
        treated as quasi-steady), then ``tau_ext_X`` ... ``tau_ext_N`` (external wrench, N
        and N m, body axes).
    outputs : list of str, optional
        Default the states (and ``phi, theta, psi`` with quaternions, then the
        accelerations when asked for); no feedthrough but the accelerations.
    states : list of str, optional
        Default ``['x', 'y', 'z', 'phi', 'theta', 'psi', 'u', 'v', 'w', 'p', 'q', 'r']``
        (quaternion: ``quat_w`` ... ``quat_z`` for the angles).

    Returns
    -------
    Block
        A :class:`control.NonlinearIOSystem` whose parameters override through
        ``input_output_response(..., params=...)`` and per run in
        :func:`rovctl.simulate_batch`.

    Raises
    ------
    TypeError
        For a value that is not a real number.
    ValueError
        For an unknown source, parameter or option; a mass, inertia, weight or buoyancy
        that is not > 0; a negative added mass or damping coefficient; an efficiency
        outside [0, 1]; a non-finite value; a bad thruster layout; wrong name-list or
        ``x0`` lengths.

    Warns
    -----
    RuntimeWarning
        For an initial pitch near 90 deg with Euler angles.

    Examples
    --------
    At rest and level the vehicle only sinks, with (W - B)/(m + Ma_w):

    >>> import rovctl
    >>> rov = rovctl.bluerov2_heavy()
    >>> dx = rov.dynamics(0.0, [0.0] * 12, [0.0] * 15)
    >>> round(float(dx[8]), 6), round((132.57 - 131.588) / (13.5 + 18.68), 6)
    (0.030516, 0.030516)
    """
    V.one_of("source", source, list(BLUEROV2_PARAMETERS))
    V.one_of("actuation", actuation, ["wrench", "thrusters"])
    V.one_of("attitude", attitude, ["euler", "quaternion"])
    quaternion = attitude == "quaternion"
    act_names, wrench = _actuation(actuation, thruster_positions, thruster_directions)
    n_thr = 0 if actuation == "wrench" else len(act_names)
    p = {**BLUEROV2_PARAMETERS[source], **dict.fromkeys(_CURRENT, 0.0)}
    p.update({f"eff_{i + 1}": 1.0 for i in range(n_thr)})
    if params:
        V.known_keys("bluerov2_heavy", params, p)
        p.update(params)
    check_vehicle_parameters(p, n_thr)
    base_states = _STATES_QUAT if quaternion else _STATES_EULER
    states = signal_names("states", states, base_states)
    out_default = list(states) + (["phi", "theta", "psi"] if quaternion else [])
    out_default += [f"{c}ddot" for c in _STATES_EULER[:6]] if accelerations else []
    outputs = signal_names("outputs", outputs, out_default)
    extra = ["current_N", "current_E", "current_D"] + [f"tau_ext_{w}" for w in "XYZKMN"]
    inputs = signal_names("inputs", inputs, act_names + extra)
    k = len(act_names)
    nx = len(states)
    inverse_mass = MassInverse()  # M^-1 once per parameter set

    def step(t, x, u, p, m):
        # Fossen 2021, Eqs. 6.111-6.116 (module fossen): kinematics and relative kinetics
        if quaternion:
            quat, nu = x[3:7], x[7:13]
            rot = quaternion_rotation_entries(quat)
        else:
            nu = x[6:12]
            rot, rates = euler_entries(x[3], x[4], x[5], m)
        w = nu[3:6]
        vc = matvec_t(rot, [p[c] + u[k + i] for i, c in enumerate(_CURRENT)])  # R^T v_c^n
        nu_r = [nu[i] - vc[i] for i in range(3)] + list(w)
        thrust = wrench(u, p)
        tau = [thrust[i] + u[k + 3 + i] for i in range(6)]
        acc = relative_acceleration(p, nu_r, rot[2], tau, inverse_mass(p, m))
        wxc = cross(w, vc)  # d/dt nu_c = (-w x v_c^b, 0)
        dnu = [acc[i] - wxc[i] for i in range(3)] + acc[3:]
        if quaternion:
            datt = quaternion_rate(quat, w)
            angles = list(quaternion_to_euler(quat, m))
            y = list(x) + angles
        else:
            datt = matvec(rates, w)
            angles = x[3:6]
            y = list(x)
        if accelerations:
            if quaternion:
                rates = euler_entries(*angles, m)[1]
            y += ned_acceleration(rot, rates, angles[1], nu, dnu, m)
        return matvec(rot, nu[0:3]) + datt + dnu, y

    return Block(
        None,
        None,
        step=step,
        state_outputs={outputs[j]: j for j in range(nx)},
        params=p,
        inputs=inputs,
        outputs=outputs,
        states=states,
        name=name,
        initial_state=_initial_state(x0, quaternion),
        validator=lambda q: check_vehicle_parameters(q, n_thr),
        depends={
            y: (tuple(inputs) if j >= len(out_default) - 6 * accelerations else ())
            for j, y in enumerate(outputs)
        },
    )
