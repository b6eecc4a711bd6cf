r"""Computed torque in NED coordinates: the 6-DOF vehicle made a chain of double integrators.

The kinematics :math:`\dot\eta = J(\eta)\nu` differentiate to

.. math::

   \ddot\eta = J(\eta)\dot\nu + \dot J(\eta, \nu)\,\nu ,

so with the vehicle's kinetics :math:`M\dot\nu + n(\eta, \nu) = \tau`,
:math:`n = C(\nu)\nu + D(\nu)\nu + g(\eta)` (:mod:`rovctl.blocks.vehicles.fossen`), the law

.. math::

   \tau = \hat M J^{-1}(\eta)\left(a - \dot J(\eta, \nu)\nu\right)
          + \hat C(\nu)\nu + \hat D(\nu)\nu + \hat g(\eta)

(the computed-torque, or feedback-linearising, law written in NED coordinates, as in
Fossen 2021's nonlinear motion control of marine craft; for manipulators, Slotine and
Li, *Applied Nonlinear Control*, 1991, Section 9.2, and Lynch and Park, *Modern
Robotics*, 2017, Section 11.4; the derivation is above) leaves :math:`\ddot\eta = a`
when the controller's model :math:`\hat M, \hat C, \hat D, \hat g` is the vehicle's
and there is no current: six decoupled double integrators, on each of which a 1-DOF
design (the thesis's, with :math:`\hat a_1 = \hat a_2 = 0`, :math:`\hat b = 1`)
chooses the virtual acceleration :math:`a_i`.

**The lumped disturbance.** With a model error and a current :math:`v_c^n` (constant in
NED, :math:`\nu_r = \nu - \nu_c`, :math:`\dot\nu = \dot\nu_r + \dot\nu_c`,
:math:`\dot\nu_c = (-\omega \times R^\top v_c^n, 0)`), the plant obeys
:math:`M\dot\nu_r + n(\eta, \nu_r) = \tau`, so

.. math::

   \ddot\eta = a + d, \qquad
   d = J\left(M^{-1}\hat M - I\right)J^{-1}\left(a - \dot J\nu\right)
       + J M^{-1}\left(\hat n(\eta, \nu) - n(\eta, \nu_r)\right) + J\dot\nu_c .

:math:`d` is the per-DOF disturbance of the thesis's error system (3.4) with
:math:`b = \hat b = 1`: the first term, a wrong inertia, scales the commanded
acceleration (in the thesis's terms :math:`b \ne \hat b`); the second is the wrong
Coriolis, damping and restoring terms, evaluated at :math:`\nu` where the vehicle has
:math:`\nu_r`; the third the current seen from a turning vehicle. :func:`lumped_disturbance`
evaluates it as :math:`\ddot\eta(\tau) - a`, with the plant's own equations.

**The pitch singularity.** :math:`J^{-1} = \mathrm{diag}(R^\top, T^{-1})` with
:math:`T^{-1} = [[1, 0, -s\theta], [0, c\phi, c\theta s\phi], [0, -s\phi, c\theta c\phi]]`,
whose determinant is :math:`\cos\theta`: at :math:`\theta = \pm 90^\circ` the body rates
cannot give every Euler-angle acceleration (roll and yaw act about one axis), and
:math:`\dot J\nu` contains :math:`1/\cos\theta`. The law is exact for
:math:`|\theta| < 90^\circ` and meaningless at it: keep the pitch reference away from
:math:`\pm 90^\circ` (:func:`rovctl.blocks.vehicles.vehicle_reference` warns within
:data:`rovctl.blocks.vehicles.PITCH_WARNING_DEG`).

Every function takes lists of signals (floats, or arrays over runs) and the backend
``m``; they are the one definition used by the controllers' blocks, the plant's
acceleration outputs and the analysis.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from types import SimpleNamespace

from .fossen import (
    added_mass_coriolis,
    cross,
    damping,
    euler_entries,
    mass_entries,
    matvec,
    matvec_t,
    relative_acceleration,
    restoring,
    rigid_body_coriolis,
)

__all__ = [
    "body_velocity",
    "computed_torque",
    "kinematics_rate_term",
    "lumped_disturbance",
    "ned_acceleration",
    "ned_velocity",
]


def ned_velocity(rot: Sequence, rates: Sequence, nu: Sequence) -> list:
    r"""Return :math:`\dot\eta = J(\eta)\nu` (Fossen 2021, Section 2.2).

    Parameters
    ----------
    rot, rates : list of 3 lists of 3 signals
        :math:`R(\Theta)` and :math:`T(\Theta)`
        (:func:`rovctl.blocks.vehicles.fossen.euler_entries`).
    nu : sequence of 6 signals
        Body velocities, m/s and rad/s.

    Returns
    -------
    list of 6 signals
        NED velocity (m/s) and Euler-angle rates (rad/s).
    """
    return matvec(rot, nu[0:3]) + matvec(rates, nu[3:6])


def body_velocity(rot: Sequence, phi, theta, eta_dot: Sequence, m: SimpleNamespace) -> list:
    r"""Return :math:`J^{-1}(\eta)\,w = (R^\top w_{1:3},\ T^{-1}w_{4:6})` for any 6-vector w.

    :math:`T^{-1} = [[1, 0, -\sin\theta], [0, \cos\phi, \cos\theta\sin\phi],
    [0, -\sin\phi, \cos\theta\cos\phi]]` (the inverse of Fossen 2021's :math:`T(\Theta)`,
    Section 2.2, checked by multiplication); singular at :math:`\theta = \pm 90^\circ`
    (determinant :math:`\cos\theta`). Applied to :math:`\dot\eta` it gives :math:`\nu`.

    Parameters
    ----------
    rot : list of 3 lists of 3 signals
        :math:`R(\Theta)`.
    phi, theta : float or numpy.ndarray
        Roll and pitch, rad.
    eta_dot : sequence of 6 signals
        The vector to map, in NED / Euler-angle coordinates.
    m : namespace
        Backend of :mod:`rovctl.core.backend`.

    Returns
    -------
    list of 6 signals
        In body axes.
    """
    cf, sf = m.cos(phi), m.sin(phi)
    ct, st = m.cos(theta), m.sin(theta)
    w = eta_dot[3:6]
    return [
        *matvec_t(rot, eta_dot[0:3]),
        w[0] - st * w[2],
        cf * w[1] + ct * sf * w[2],
        -sf * w[1] + ct * cf * w[2],
    ]


def kinematics_rate_term(rot: Sequence, rates: Sequence, theta, nu: Sequence, m) -> list:
    r"""Return :math:`\dot J(\eta, \nu)\,\nu`, the velocity part of :math:`\ddot\eta`.

    Translation: :math:`\frac{d}{dt}(Rv) = R(\omega \times v) + R\dot v`, so the term is
    :math:`R(\omega \times v)` (:math:`\dot R = RS(\omega)`, Fossen 2021, Section 2.2).
    Rotation: with :math:`\dot\Theta = T\omega = (\dot\phi, \dot\theta, \dot\psi)`,
    differentiating the entries of :math:`T` (derived by hand, checked by finite
    differences in the tests):

    .. math::

       \dot T\omega = \begin{bmatrix}
         \dot\phi\dot\theta\tan\theta + \dot\theta\dot\psi/\cos\theta \\
         -\dot\phi\dot\psi\cos\theta \\
         \dot\phi\dot\theta/\cos\theta + \dot\theta\dot\psi\tan\theta
       \end{bmatrix}

    Parameters
    ----------
    rot, rates : list of 3 lists of 3 signals
        :math:`R(\Theta)`, :math:`T(\Theta)`.
    theta : float or numpy.ndarray
        Pitch, rad.
    nu : sequence of 6 signals
        Body velocities.
    m : namespace
        Backend of :mod:`rovctl.core.backend`.

    Returns
    -------
    list of 6 signals
        m/s^2 and rad/s^2.
    """
    lin = matvec(rot, cross(nu[3:6], nu[0:3]))
    dphi, dtheta, dpsi = matvec(rates, nu[3:6])
    ct = m.cos(theta)
    tt = m.sin(theta) / ct
    return [
        *lin,
        dphi * dtheta * tt + dtheta * dpsi / ct,
        -dphi * dpsi * ct,
        dphi * dtheta / ct + dtheta * dpsi * tt,
    ]


def ned_acceleration(
    rot: Sequence, rates: Sequence, theta, nu: Sequence, nu_dot: Sequence, m
) -> list:
    r"""Return :math:`\ddot\eta = J(\eta)\dot\nu + \dot J(\eta, \nu)\nu`.

    Parameters
    ----------
    rot, rates : list of 3 lists of 3 signals
        :math:`R(\Theta)`, :math:`T(\Theta)`.
    theta : float or numpy.ndarray
        Pitch, rad.
    nu, nu_dot : sequence of 6 signals
        Body velocities and their time derivatives (of the body components).
    m : namespace
        Backend of :mod:`rovctl.core.backend`.

    Returns
    -------
    list of 6 signals
        NED acceleration (m/s^2) and Euler-angle accelerations (rad/s^2).
    """
    jn = ned_velocity(rot, rates, nu_dot)
    jd = kinematics_rate_term(rot, rates, theta, nu, m)
    return [jn[i] + jd[i] for i in range(6)]


def computed_torque(
    model: Mapping,
    eta: Sequence,
    nu: Sequence,
    a: Sequence,
    m: SimpleNamespace,
    mass: Sequence | None = None,
    kinematics: tuple | None = None,
) -> list:
    r"""Return the computed-torque wrench for the virtual acceleration a.

    :math:`\tau = \hat MJ^{-1}(a - \dot J\nu) + \hat C(\nu)\nu + \hat D(\nu)\nu
    + \hat g(\eta)`.

    The law of the module text: with the model right and no current the vehicle's
    :math:`\ddot\eta` equals `a`. :math:`\hat C = \hat C_{RB} + \hat C_A`,
    :math:`\hat D`, :math:`\hat g` and :math:`\hat M` are the plant's own equations
    (:mod:`rovctl.blocks.vehicles.fossen`) evaluated with the controller's parameters.

    Parameters
    ----------
    model : mapping
        The controller's vehicle parameters (the keys of :func:`rovctl.bluerov2_heavy`:
        ``m``, ``Ix`` ..., ``W``, ``B``, ``Ma_u`` ..., ``Dl_u`` ..., ``Dq_u`` ...).
    eta : sequence of 6 signals
        Pose :math:`(x, y, z, \phi, \theta, \psi)`, m and rad.
    nu : sequence of 6 signals
        Body velocities, m/s and rad/s (measured, or estimated).
    a : sequence of 6 signals
        The virtual acceleration :math:`a = \ddot\eta_{cmd}`, m/s^2 and rad/s^2.
    m : namespace
        Backend of :mod:`rovctl.core.backend`.
    mass : list of 6 lists of 6 signals, optional
        :math:`\hat M` (:func:`rovctl.blocks.vehicles.fossen.mass_entries` of `model`),
        when already computed.
    kinematics : tuple of two lists of 3 lists of 3 signals, optional
        :math:`(R(\Theta), T(\Theta))` of `eta`
        (:func:`rovctl.blocks.vehicles.fossen.euler_entries`), when already computed.

    Returns
    -------
    list of 6 signals
        The wrench, N and N m, body axes.

    Examples
    --------
    At rest and level, holding still needs only the net weight compensated:

    >>> import rovctl
    >>> from rovctl.core.backend import SCALAR
    >>> p = rovctl.bluerov2_heavy().params
    >>> tau = computed_torque(p, [0.0] * 6, [0.0] * 6, [0.0] * 6, SCALAR)
    >>> round(tau[2], 6), round(p["W"] - p["B"], 6)  # Z = -(B - W): push up by W - B
    (-0.982, 0.982)
    """
    if kinematics is None:
        kinematics = euler_entries(eta[3], eta[4], eta[5], m)
    rot, rates = kinematics
    jdot = kinematics_rate_term(rot, rates, eta[4], nu, m)
    nu_dot = body_velocity(rot, eta[3], eta[4], [a[i] - jdot[i] for i in range(6)], m)
    inertia = matvec(mass_entries(model) if mass is None else mass, nu_dot)
    crb = rigid_body_coriolis(model, nu, nu)
    ca = added_mass_coriolis(model, nu, nu)
    dn = damping(model, nu, nu)
    g = restoring(model, rot[2])
    return [inertia[i] + crb[i] + ca[i] + dn[i] + g[i] for i in range(6)]


def lumped_disturbance(
    vehicle: Mapping,
    model: Mapping,
    eta: Sequence,
    nu: Sequence,
    a: Sequence,
    m: SimpleNamespace,
    current: Sequence = (0.0, 0.0, 0.0),
    nu_model: Sequence | None = None,
) -> list:
    r"""Return the per-DOF residual :math:`d = \ddot\eta - a` after computed torque.

    The vehicle (parameters `vehicle`, current `current`) receives the wrench
    :func:`computed_torque` computes with the controller's `model` at `nu_model` (the
    velocity the controller uses; default the true `nu`); :math:`d` is its
    :math:`\ddot\eta` minus the commanded `a` (the closed form is in the module text).
    Zero, to rounding, for a right model, no current and ``nu_model = nu``.

    Parameters
    ----------
    vehicle, model : mapping
        The vehicle's and the controller's parameters (:func:`rovctl.bluerov2_heavy`'s
        keys).
    eta : sequence of 6 signals
        Pose, m and rad.
    nu : sequence of 6 signals
        True body velocities, m/s and rad/s.
    a : sequence of 6 signals
        Virtual acceleration, m/s^2 and rad/s^2.
    m : namespace
        Backend of :mod:`rovctl.core.backend`.
    current : sequence of 3 signals, default (0, 0, 0)
        The current :math:`v_c^n`, m/s, NED (constant in NED).
    nu_model : sequence of 6 signals, optional
        The velocity the controller feeds its law with (an observer's estimate).

    Returns
    -------
    list of 6 signals
        :math:`d`, m/s^2 and rad/s^2 (NED / Euler-angle coordinates).
    """
    tau = computed_torque(model, eta, nu if nu_model is None else nu_model, a, m)
    rot, rates = euler_entries(eta[3], eta[4], eta[5], m)
    w = nu[3:6]
    vc = matvec_t(rot, list(current))
    nu_r = [nu[i] - vc[i] for i in range(3)] + list(w)
    acc = relative_acceleration(vehicle, nu_r, rot[2], tau)
    wxc = cross(w, vc)
    nu_dot = [acc[i] - wxc[i] for i in range(3)] + acc[3:]
    eta_dd = ned_acceleration(rot, rates, eta[4], nu, nu_dot, m)
    return [eta_dd[i] - a[i] for i in range(6)]
