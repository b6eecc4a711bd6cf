r"""Fossen's 6-DOF equations of a submerged vehicle, written once for floats and arrays.

The model (Fossen, *Handbook of Marine Craft Hydrodynamics and Motion Control*, 2nd ed.,
Wiley 2021; "Fossen 2021" below) in the relative-velocity form Fossen writes for a
craft in an irrotational current constant in NED (his Eqs. 6.111-6.116, as quoted by his
own MSS toolbox, ``osv.m``):

.. math::

   \dot\eta = J(\eta)\,\nu, \qquad
   M\dot\nu_r + C(\nu_r)\,\nu_r + D(\nu_r)\,\nu_r + g(\eta) = \tau, \qquad
   \dot\nu = \dot\nu_r + \dot\nu_c, \qquad
   \nu_c = \begin{bmatrix} R^\top(\Theta) v_c^n \\ 0 \end{bmatrix}, \quad
   \dot\nu_c = \begin{bmatrix} -\omega \times R^\top v_c^n \\ 0 \end{bmatrix}

with :math:`\eta = (x, y, z, \phi, \theta, \psi)` (NED position, ZYX Euler angles),
:math:`\nu = (u, v, w, p, q, r)` (body velocities), :math:`\nu_r = \nu - \nu_c`, and

* :math:`J = \mathrm{diag}(R(\Theta), T(\Theta))`: ZYX Euler angles (Fossen 2021,
  Section 2.2; MSS ``Rzyx.m``, ``Tzyx.m``); :math:`T` has :math:`1/\cos\theta`, singular at
  :math:`\theta = \pm 90^\circ`. Unit quaternions (same section) avoid it:
  :func:`quaternion_rotation_entries`, :func:`quaternion_rate`.
* :math:`M = M_{RB} + M_A`, :math:`M_{RB} = H^\top(r_g)\,\mathrm{diag}(mI_3, I_g)\,H(r_g)`
  (the CG's rigid body moved to the body origin CO by the screw transformation
  :math:`H(r) = [[I_3, S(r)^\top], [0, I_3]]`; Fossen 2021, Chapter 3; MSS ``rbody.m``,
  ``Hmtrx.m``), :math:`I_g = \mathrm{diag}(I_x, I_y, I_z)` about the CG, :math:`M_A`
  diagonal with positive entries (the added masses :math:`-X_{\dot u}, \dots`).
* :math:`C = C_{RB} + C_A`. :math:`C_{RB}(\nu) = H^\top\mathrm{diag}(mS(\omega),
  -S(I_g\omega))H`, the parametrisation independent of the linear velocity (MSS
  ``rbody.m``): only with it does :math:`M_{RB}\dot\nu + C_{RB}(\nu)\nu = M_{RB}\dot\nu_r +
  C_{RB}(\nu_r)\nu_r` hold for an irrotational current constant in NED, which is what lets
  the whole model be written in :math:`\nu_r`. :math:`C_A(\nu_r)` from :math:`M_A` by
  Fossen 2021, Theorem 3.2 (MSS ``m2c.m``). Both are skew-symmetric, so
  :math:`\nu^\top C(\nu)\,\nu = 0`: they do no work.
* :math:`D(\nu_r) = \mathrm{diag}(d_{l,i} + d_{q,i}|\nu_{r,i}|)`, linear plus quadratic,
  positive (semi)definite.
* :math:`g(\eta) = -[(W - B)\,k;\ (W r_g - B r_b) \times k]` with :math:`k = R^\top e_3`
  the NED down direction in body axes: weight :math:`W` at the CG :math:`r_g`, buoyancy
  :math:`B` at the CB :math:`r_b` (Fossen 2021, Section 4.1; MSS ``gvect.m``, the same
  six entries written out in Euler angles).

Simplifications, stated: a time-varying current is treated as quasi-steady (the term
:math:`M_{RB}[R^\top\dot v_c^n; 0]` of a current that changes in NED is left out; the
model is exact for a constant one); :math:`M_A` and :math:`D` are diagonal (the sources give
six terms each); :math:`I_g` is diagonal (the CG's principal axes along the body axes).

Each equation is one function of lists of signals and a backend ``m``
(:mod:`rovctl.core.backend`): a signal is a float in :func:`control.input_output_response`
and an array over runs in :func:`rovctl.simulate_batch`. A matrix is a list of rows; a
product :math:`C(\nu)x` is computed directly, and the public matrix functions
(:func:`coriolis_matrices`, ...) apply the same product to the unit vectors, so each
equation has one definition.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from types import SimpleNamespace

import numpy as np

from ...core.backend import SCALAR
from .algebra import mass_inverse_entries, product, total

__all__ = [
    "DOF_NAMES",
    "MassInverse",
    "added_mass_coriolis",
    "coriolis_matrices",
    "cross",
    "damping",
    "damping_matrix",
    "euler_entries",
    "euler_to_quaternion",
    "kinematics_matrix",
    "kinetic_energy",
    "mass_entries",
    "mass_matrix",
    "matvec",
    "matvec_t",
    "quaternion_rate",
    "quaternion_rotation_entries",
    "quaternion_to_euler",
    "relative_acceleration",
    "remembered",
    "restoring",
    "restoring_forces",
    "rigid_body_coriolis",
    "traced",
]

Signal = float | np.ndarray  # a float, or an array over the runs of a batch

DOF_NAMES = ("surge", "sway", "heave", "roll", "pitch", "yaw")
"""The six degrees of freedom, in the order of :math:`\\nu` and :math:`\\tau`."""

_MA = ("Ma_u", "Ma_v", "Ma_w", "Ma_p", "Ma_q", "Ma_r")
_DL = ("Dl_u", "Dl_v", "Dl_w", "Dl_p", "Dl_q", "Dl_r")
_DQ = ("Dq_u", "Dq_v", "Dq_w", "Dq_p", "Dq_q", "Dq_r")


def cross(a: Sequence, b: Sequence) -> list:
    r"""Return the cross product :math:`a \times b = S(a)\,b` of two 3-vectors.

    :math:`S(a)` is the skew-symmetric matrix of Fossen 2021, Section 2.2 (MSS
    ``Smtrx.m``). Entries may be floats or arrays over runs.

    Examples
    --------
    >>> cross([1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    [0.0, 0.0, 1.0]
    """
    return [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]


def matvec(rows: Sequence[Sequence], x: Sequence) -> list:
    """Return :math:`Ax` for a matrix given as a list of rows (entries floats or arrays).

    An entry that is the float 0.0 is left out and 1.0 multiplies by nothing (the
    same sums, without an array operation per structural zero: the vehicle's
    M^-1 and the Euler-rate matrix T have many); an all-zero row gives 0.0.

    Examples
    --------
    >>> matvec([[1.0, 2.0], [3.0, 4.0]], [1.0, 1.0])
    [3.0, 7.0]
    """
    out = []
    for row in rows:
        acc = None
        for a, xi in zip(row, x, strict=True):
            if a.__class__ is float:
                if a == 0.0:
                    continue
                term = xi if a == 1.0 else a * xi
            else:
                term = a * xi
            acc = term if acc is None else acc + term
        out.append(0.0 if acc is None else acc)
    return out


def matvec_t(rows: Sequence[Sequence], x: Sequence) -> list:
    r"""Return :math:`A^\top x` for a matrix given as a list of rows.

    Examples
    --------
    >>> matvec_t([[1.0, 2.0], [3.0, 4.0]], [1.0, 1.0])
    [4.0, 6.0]
    """
    if len(x) == 3:
        r0, r1, r2 = rows
        return [r0[j] * x[0] + r1[j] * x[1] + r2[j] * x[2] for j in range(3)]
    return [sum([rows[i][j] * x[i] for i in range(len(rows))]) for j in range(len(rows[0]))]


# --- kinematics ----------------------------------------------------------------------


def euler_entries(
    phi: Signal, theta: Signal, psi: Signal, m: SimpleNamespace
) -> tuple[list[list], list[list]]:
    r"""Return the rows of :math:`R(\Theta)` and of :math:`T(\Theta)` for ZYX Euler angles.

    :math:`R = R_z(\psi)R_y(\theta)R_x(\phi)` rotates BODY to NED (a vector with body
    components :math:`v^b` has NED components :math:`Rv^b`); :math:`T` maps the body rates
    to the angle rates, :math:`\dot\Theta = T\omega` (Fossen 2021, Section 2.2; MSS
    ``Rzyx.m``, ``Tzyx.m``). :math:`T` divides by :math:`\cos\theta`: at
    :math:`\theta = \pm 90^\circ` it does not exist (roll and yaw axes align, "gimbal
    lock"), and near it the angle rates grow without bound.

    Parameters
    ----------
    phi, theta, psi : float or numpy.ndarray
        Roll, pitch and yaw, rad (arrays over runs in a batch).
    m : namespace
        Backend of :mod:`rovctl.core.backend`.

    Returns
    -------
    tuple of two lists of 3 lists of 3 signals
        :math:`(R, T)`.
    """
    cf, sf = m.cos(phi), m.sin(phi)
    ct, st = m.cos(theta), m.sin(theta)
    cp, sp = m.cos(psi), m.sin(psi)
    rot = [
        [cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st],
        [sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf],
        [-st, ct * sf, ct * cf],
    ]
    rates = [
        [1.0, sf * st / ct, cf * st / ct],
        [0.0, cf, -sf],
        [0.0, sf / ct, cf / ct],
    ]
    return rot, rates


def quaternion_rotation_entries(quat: Sequence) -> list[list]:
    r"""Return the rows of the BODY-to-NED rotation of a quaternion :math:`(\eta, \varepsilon)`.

    :math:`R = I_3 + \frac{2}{|q|^2}\left(\eta S(\varepsilon) + S^2(\varepsilon)\right)`: for a
    unit quaternion the formula of Fossen 2021, Section 2.2; the division by
    :math:`|q|^2` makes :math:`R` orthogonal also when integration has let :math:`|q|` drift
    from 1 (a scaled quaternion is the same rotation).

    Parameters
    ----------
    quat : sequence of 4 signals
        :math:`(\eta, \varepsilon_1, \varepsilon_2, \varepsilon_3)`, scalar part first.

    Returns
    -------
    list of 3 lists of 3 signals
    """
    w, x, y, z = quat
    s = 2.0 / (w * w + x * x + y * y + z * z)
    return [
        [1.0 - s * (y * y + z * z), s * (x * y - z * w), s * (x * z + y * w)],
        [s * (x * y + z * w), 1.0 - s * (x * x + z * z), s * (y * z - x * w)],
        [s * (x * z - y * w), s * (y * z + x * w), 1.0 - s * (x * x + y * y)],
    ]


def quaternion_rate(quat: Sequence, omega: Sequence) -> list:
    r"""Return :math:`\dot q = T_q(q)\,\omega` for a quaternion and the body rates.

    :math:`\dot\eta = -\tfrac12\varepsilon^\top\omega`,
    :math:`\dot\varepsilon = \tfrac12(\eta\,\omega + \varepsilon \times \omega)` (Fossen 2021,
    Section 2.2): defined for every attitude, no singularity.

    Parameters
    ----------
    quat : sequence of 4 signals
        :math:`(\eta, \varepsilon_1, \varepsilon_2, \varepsilon_3)`.
    omega : sequence of 3 signals
        Body rates :math:`(p, q, r)`, rad/s.

    Returns
    -------
    list of 4 signals
        1/s.
    """
    w, e = quat[0], quat[1:]
    exw = cross(e, omega)
    return [
        -0.5 * (e[0] * omega[0] + e[1] * omega[1] + e[2] * omega[2]),
        *(0.5 * (w * omega[i] + exw[i]) for i in range(3)),
    ]


def euler_to_quaternion(phi: float, theta: float, psi: float) -> tuple[float, ...]:
    r"""Return the unit quaternion of ZYX Euler angles, :math:`q_z(\psi)\,q_y(\theta)\,q_x(\phi)`.

    Parameters
    ----------
    phi, theta, psi : float
        Roll, pitch, yaw, rad.

    Returns
    -------
    tuple of 4 floats
        :math:`(\eta, \varepsilon_1, \varepsilon_2, \varepsilon_3)`.

    Examples
    --------
    >>> [round(v, 12) for v in euler_to_quaternion(0.0, 0.0, math.pi)]
    [0.0, 0.0, 0.0, 1.0]
    """
    cf, sf = math.cos(phi / 2), math.sin(phi / 2)
    ct, st = math.cos(theta / 2), math.sin(theta / 2)
    cp, sp = math.cos(psi / 2), math.sin(psi / 2)
    return (
        cf * ct * cp + sf * st * sp,
        sf * ct * cp - cf * st * sp,
        cf * st * cp + sf * ct * sp,
        cf * ct * sp - sf * st * cp,
    )


def _atan2(y: Signal, x: Signal, m: SimpleNamespace) -> Signal:
    """Return ``atan2(y, x)`` for backend ``m``."""
    return math.atan2(y, x) if m is SCALAR else np.arctan2(y, x)


def quaternion_to_euler(quat: Sequence, m: SimpleNamespace) -> tuple:
    r"""Return the ZYX Euler angles :math:`(\phi, \theta, \psi)` of a quaternion's rotation.

    From the rotation's entries: :math:`\phi = \mathrm{atan2}(R_{32}, R_{33})`,
    :math:`\theta = \mathrm{atan2}(-R_{31}, \sqrt{R_{32}^2 + R_{33}^2})`,
    :math:`\psi = \mathrm{atan2}(R_{21}, R_{11})`; :math:`\theta` in
    :math:`[-90^\circ, 90^\circ]`, the others in :math:`(-180^\circ, 180^\circ]`.

    Parameters
    ----------
    quat : sequence of 4 signals
        :math:`(\eta, \varepsilon_1, \varepsilon_2, \varepsilon_3)`.
    m : namespace
        Backend of :mod:`rovctl.core.backend`.

    Returns
    -------
    tuple of 3 signals
        rad.
    """
    r = quaternion_rotation_entries(quat)
    phi = _atan2(r[2][1], r[2][2], m)
    theta = _atan2(-r[2][0], (r[2][1] ** 2 + r[2][2] ** 2) ** 0.5, m)
    return phi, theta, _atan2(r[1][0], r[0][0], m)


def kinematics_matrix(phi: float, theta: float, psi: float) -> np.ndarray:
    r"""Return :math:`J(\eta) = \mathrm{diag}(R(\Theta), T(\Theta))`, with :math:`\dot\eta = J\nu`.

    Parameters
    ----------
    phi, theta, psi : float
        Roll, pitch, yaw, rad.

    Returns
    -------
    numpy.ndarray, shape (6, 6)
        :math:`R` (BODY to NED) in the upper left block, :math:`T` in the lower right
        (:func:`euler_entries`).

    Examples
    --------
    >>> j = kinematics_matrix(0.0, 0.0, math.pi / 2)
    >>> j[:3, :3].round(12) @ [1.0, 0.0, 0.0]  # heading East: body x points East
    array([0., 1., 0.])
    """
    rot, rates = euler_entries(phi, theta, psi, SCALAR)
    j = np.zeros((6, 6))
    j[:3, :3] = rot
    j[3:, 3:] = rates
    return j


# --- kinetics ------------------------------------------------------------------------


def _rg(p: Mapping) -> list:
    return [p["xg"], p["yg"], p["zg"]]


def mass_entries(p: Mapping) -> list[list]:
    r"""Return the rows of :math:`M = M_{RB} + M_A` about the body origin CO.

    :math:`M_{RB} = H^\top(r_g)\,\mathrm{diag}(mI_3, I_g)\,H(r_g)
    = [[mI_3, -mS(r_g)], [mS(r_g), I_g - mS^2(r_g)]]` (Fossen 2021, Chapter 3; MSS
    ``rbody.m``) and :math:`M_A = \mathrm{diag}(M_{a,u}, \dots, M_{a,r})`. Symmetric and
    positive definite for :math:`m, I_x, I_y, I_z > 0` and :math:`M_A \ge 0`:
    :math:`H` is invertible and :math:`\mathrm{diag}(mI_3, I_g) > 0`.

    Parameters
    ----------
    p : mapping
        The vehicle's parameters (``m``, ``Ix``, ``Iy``, ``Iz``, ``xg``, ``yg``, ``zg``,
        ``Ma_u`` ... ``Ma_r``; see :func:`rovctl.bluerov2_heavy`), floats or arrays.

    Returns
    -------
    list of 6 lists of 6 signals
        kg, kg m, kg m^2.
    """
    mass = p["m"]
    r = _rg(p)
    rr = total([product(v, v) for v in r])
    ig = [p["Ix"], p["Iy"], p["Iz"]]
    s = [[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]]  # S(r_g)
    rows = [[0.0] * 6 for _ in range(6)]
    for i in range(3):
        rows[i][i] = mass + p[_MA[i]]
        for j in range(3):
            rows[i][3 + j] = product(-1.0, product(mass, s[i][j]))
            rows[3 + i][j] = product(mass, s[i][j])
            # I_g - m S^2(r) = I_g + m (|r|^2 I - r r^T); exact zeros stay floats
            rows[3 + i][3 + j] = product(
                mass, total([rr if i == j else 0.0, -product(r[i], r[j])])
            )
        rows[3 + i][3 + i] = rows[3 + i][3 + i] + ig[i] + p[_MA[3 + i]]
    return rows


def rigid_body_coriolis(p: Mapping, nu: Sequence, x: Sequence) -> list:
    r"""Return :math:`C_{RB}(\nu)\,x`, the rigid-body Coriolis-centripetal matrix applied to x.

    :math:`C_{RB}(\nu) = H^\top(r_g)\,\mathrm{diag}(mS(\omega), -S(I_g\omega))\,H(r_g)`,
    the parametrisation that depends on :math:`\omega = (p, q, r)` only (MSS ``rbody.m``,
    Fossen 2021, Chapter 3). With :math:`(y_1, y_2) = H x = (x_1 + x_2 \times r_g, x_2)`:
    :math:`C_{RB}x = (f,\ r_g \times f - (I_g\omega) \times x_2)`, :math:`f = m\,\omega
    \times y_1`. Skew-symmetric: :math:`x^\top C_{RB}(\nu)\,x = 0` for every :math:`x`.

    Parameters
    ----------
    p : mapping
        Vehicle parameters (``m``, ``Ix``, ``Iy``, ``Iz``, ``xg``, ``yg``, ``zg``).
    nu : sequence of 6 signals
        The velocity the matrix is evaluated at (only its rates are read).
    x : sequence of 6 signals
        The vector it multiplies.

    Returns
    -------
    list of 6 signals
        N and N m for velocities in m/s and rad/s.
    """
    w = nu[3:6]
    r = _rg(p)
    x2 = x[3:6]
    xr = cross(x2, r)
    y1 = [x[0] + xr[0], x[1] + xr[1], x[2] + xr[2]]
    mass = p["m"]
    f = [mass * c for c in cross(w, y1)]
    n = cross([p["Ix"] * w[0], p["Iy"] * w[1], p["Iz"] * w[2]], x2)
    rf = cross(r, f)
    return [f[0], f[1], f[2], rf[0] - n[0], rf[1] - n[1], rf[2] - n[2]]


def added_mass_coriolis(p: Mapping, nu: Sequence, x: Sequence) -> list:
    r"""Return :math:`C_A(\nu)\,x`, the added-mass Coriolis-centripetal matrix applied to x.

    :math:`C_A(\nu) = [[0, -S(a_1)], [-S(a_1), -S(a_2)]]` with :math:`a_1 = M_{A,11}\nu_1`,
    :math:`a_2 = M_{A,22}\nu_2` (Fossen 2021, Theorem 3.2, for the diagonal :math:`M_A`; MSS
    ``m2c.m``): :math:`C_A x = (-a_1 \times x_2,\ -a_1 \times x_1 - a_2 \times x_2)`.
    Skew-symmetric.

    Parameters
    ----------
    p : mapping
        Vehicle parameters (``Ma_u`` ... ``Ma_r``).
    nu : sequence of 6 signals
        The (relative) velocity the matrix is evaluated at.
    x : sequence of 6 signals
        The vector it multiplies.

    Returns
    -------
    list of 6 signals
    """
    a1 = [p["Ma_u"] * nu[0], p["Ma_v"] * nu[1], p["Ma_w"] * nu[2]]
    a2 = [p["Ma_p"] * nu[3], p["Ma_q"] * nu[4], p["Ma_r"] * nu[5]]
    x2 = x[3:6]
    f = cross(x2, a1)  # -a1 x x2
    t1, t2 = cross(x[0:3], a1), cross(x2, a2)
    return [f[0], f[1], f[2], t1[0] + t2[0], t1[1] + t2[1], t1[2] + t2[2]]


def damping(p: Mapping, nu: Sequence, x: Sequence) -> list:
    r"""Return :math:`D(\nu)\,x`, :math:`D(\nu) = \mathrm{diag}(d_{l,i} + d_{q,i}|\nu_i|)`.

    Linear plus quadratic damping with the coefficients as positive magnitudes
    (:math:`d_{l,u} = -X_u`, :math:`d_{q,u} = -X_{|u|u}`, ...): :math:`D \ge 0`, so
    :math:`x^\top D x \ge 0` -- damping only removes energy.

    Parameters
    ----------
    p : mapping
        Vehicle parameters (``Dl_u`` ... ``Dl_r``, ``Dq_u`` ... ``Dq_r``).
    nu : sequence of 6 signals
        The relative velocity :math:`\nu_r`.
    x : sequence of 6 signals
        The vector it multiplies.

    Returns
    -------
    list of 6 signals
    """
    return [(p[_DL[i]] + p[_DQ[i]] * abs(nu[i])) * x[i] for i in range(6)]


def restoring(p: Mapping, down: Sequence) -> list:
    r"""Return :math:`g(\eta) = -[(W - B)\,k;\ (W r_g - B r_b) \times k]`, weight and buoyancy.

    :math:`k = R^\top(\Theta)e_3` is the NED down direction in body axes (the third row of
    :math:`R`, :math:`(-\sin\theta, \cos\theta\sin\phi, \cos\theta\cos\phi)` in Euler angles):
    the gravity force :math:`Wk` acts at the CG, the buoyancy :math:`-Bk` at the CB. Written
    out in Euler angles these are the six entries of Fossen 2021, Section 4.1 (MSS
    ``gvect.m``). :math:`g` sits on the left-hand side of the equations of motion.

    Parameters
    ----------
    p : mapping
        Vehicle parameters (``W``, ``B``, ``xg`` ... ``zg``, ``xb`` ... ``zb``).
    down : sequence of 3 signals
        :math:`k`, dimensionless.

    Returns
    -------
    list of 6 signals
        N and N m.
    """
    net = p["W"] - p["B"]
    w, b = p["W"], p["B"]
    c = [w * p["xg"] - b * p["xb"], w * p["yg"] - b * p["yb"], w * p["zg"] - b * p["zb"]]
    ck = cross(c, down)
    return [-net * k for k in down] + [-v for v in ck]


_MASS_KEYS = ("m", "Ix", "Iy", "Iz", "xg", "yg", "zg", *_MA)


def remembered(entry: tuple | None, values: tuple) -> bool:
    """Return True when ``entry = (values', result)`` was computed for these ``values``.

    Numbers compare by value, anything else (a per-run array, a traced value of the
    compiled engine) by identity only (its owner keeps a reference, so the identity
    cannot be reused): the check of every cache of a result that depends on parameters
    only (:class:`MassInverse`, the vehicle controllers' gains). It never calls an
    array's ``==``, so it is valid for every backend.
    """
    if entry is None:
        return False
    for x, y in zip(entry[0], values, strict=True):
        if x is y:
            continue
        if not (isinstance(x, int | float) and isinstance(y, int | float) and x == y):
            return False
    return True


class MassInverse:
    r"""The entries of :math:`M^{-1}` (:func:`mass_inverse_entries`), once per parameter set.

    :math:`M` depends on the parameters only, so a simulation inverts it once: the
    object remembers the values it last inverted for (:func:`remembered`: numbers by
    value, a per-run array or a traced value by identity) and returns the same entries
    until they change.

    Examples
    --------
    >>> inv = MassInverse()
    >>> p = dict(m=2.0, Ix=1.0, Iy=1.0, Iz=1.0, xg=0.0, yg=0.0, zg=0.0,
    ...          Ma_u=2.0, Ma_v=0.0, Ma_w=0.0, Ma_p=0.0, Ma_q=0.0, Ma_r=1.0)
    >>> inv(p)[0][0], inv(p)[5][5], inv(p)[0][5]
    (0.25, 0.5, 0.0)
    """

    def __init__(self) -> None:
        self._entry: tuple | None = None  # (values, entries), replaced as one object

    def __call__(self, p: Mapping, m: SimpleNamespace | None = None) -> list[list]:
        """Return the rows of :math:`M^{-1}` for the parameters ``p``.

        Parameters
        ----------
        p : mapping
            Vehicle parameters (floats, per-run arrays of one length, or traced values).
        m : namespace, optional
            The kernel's backend: the compiled engine's (``m.name == 'jax'``) is never
            cached (its traced values must not outlive their trace).

        Returns
        -------
        list of 6 lists of 6 signals
        """
        values = tuple([p[k] for k in _MASS_KEYS])
        if remembered(self._entry, values):
            return self._entry[1]
        inv = mass_inverse_entries(mass_entries(dict(zip(_MASS_KEYS, values, strict=True))))
        if not traced(m):
            self._entry = (values, inv)
        return inv


def traced(m: SimpleNamespace | None) -> bool:
    """Return True for the compiled engine's backend, whose values no cache may keep.

    Parameters
    ----------
    m : namespace or None
        A backend of :mod:`rovctl.core.backend`.

    Returns
    -------
    bool
    """
    return m is not None and getattr(m, "name", "") == "jax"


def relative_acceleration(
    p: Mapping, nu_r: Sequence, down: Sequence, tau: Sequence, minv: Sequence | None = None
) -> list:
    r"""Return :math:`\dot\nu_r = M^{-1}(\tau - C(\nu_r)\nu_r - D(\nu_r)\nu_r - g(\eta))`.

    The kinetics of Fossen 2021, Eqs. 6.111-6.116 (relative velocity, current irrotational
    and constant in NED); :math:`C = C_{RB} + C_A` (:func:`rigid_body_coriolis`,
    :func:`added_mass_coriolis`), :math:`D` (:func:`damping`), :math:`g` (:func:`restoring`),
    :math:`M` (``mass_entries``).

    Parameters
    ----------
    p : mapping
        Vehicle parameters.
    nu_r : sequence of 6 signals
        Relative velocity :math:`\nu - \nu_c`, m/s and rad/s.
    down : sequence of 3 signals
        :math:`k = R^\top e_3`.
    tau : sequence of 6 signals
        Applied wrench (thrust plus external), N and N m, body axes.
    minv : list of 6 lists of 6 signals, optional
        :math:`M^{-1}` (a :class:`MassInverse` result); computed from ``p`` if omitted.

    Returns
    -------
    list of 6 signals
        m/s^2 and rad/s^2.
    """
    crb = rigid_body_coriolis(p, nu_r, nu_r)
    ca = added_mass_coriolis(p, nu_r, nu_r)
    dn = damping(p, nu_r, nu_r)
    g = restoring(p, down)
    rhs = [tau[i] - crb[i] - ca[i] - dn[i] - g[i] for i in range(6)]
    return matvec(MassInverse()(p) if minv is None else minv, rhs)


# --- the same as NumPy matrices, for analysis and tests -------------------------------


def _floats(params: Mapping) -> dict:
    return {k: float(v) for k, v in params.items() if np.ndim(v) == 0 and not callable(v)}


def _matrix_of(product, params: Mapping, nu: Sequence[float]) -> np.ndarray:
    """Return the matrix of the linear map ``x -> product(p, nu, x)`` (columns on unit vectors)."""
    p = _floats(params)
    nu = [float(v) for v in np.asarray(nu, dtype=float).reshape(6)]
    eye = np.eye(6)
    return np.column_stack([product(p, nu, list(eye[j])) for j in range(6)]).astype(float)


def mass_matrix(params: Mapping) -> np.ndarray:
    r"""Return :math:`M = M_{RB} + M_A` (``mass_entries``) as an array.

    Parameters
    ----------
    params : mapping
        Vehicle parameters, e.g. ``rovctl.bluerov2_heavy().params``.

    Returns
    -------
    numpy.ndarray, shape (6, 6)
        Symmetric positive definite.
    """
    return np.array(mass_entries(_floats(params)), dtype=float)


def coriolis_matrices(params: Mapping, nu: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    r"""Return :math:`C_{RB}(\nu)` and :math:`C_A(\nu)` as arrays; their sum is :math:`C(\nu)`.

    The matrices of :func:`rigid_body_coriolis` (the rate-only parametrisation) and
    :func:`added_mass_coriolis` (Theorem 3.2 of :math:`M_A`), both skew-symmetric.

    Parameters
    ----------
    params : mapping
        Vehicle parameters.
    nu : sequence of 6 floats
        The (relative) velocity they are evaluated at, m/s and rad/s.

    Returns
    -------
    tuple of two numpy.ndarray, shape (6, 6)
        :math:`(C_{RB}, C_A)`.
    """
    return (
        _matrix_of(rigid_body_coriolis, params, nu),
        _matrix_of(added_mass_coriolis, params, nu),
    )


def damping_matrix(params: Mapping, nu: Sequence[float]) -> np.ndarray:
    r"""Return :math:`D(\nu)` (:func:`damping`) as an array.

    Parameters
    ----------
    params : mapping
        Vehicle parameters.
    nu : sequence of 6 floats
        Relative velocity, m/s and rad/s.

    Returns
    -------
    numpy.ndarray, shape (6, 6)
        Diagonal, positive semidefinite.
    """
    return _matrix_of(damping, params, nu)


def restoring_forces(params: Mapping, phi: float, theta: float) -> np.ndarray:
    r"""Return :math:`g(\eta)` (:func:`restoring`) for roll and pitch angles.

    Parameters
    ----------
    params : mapping
        Vehicle parameters.
    phi, theta : float
        Roll and pitch, rad (yaw does not enter).

    Returns
    -------
    numpy.ndarray, shape (6,)
        N and N m.
    """
    down = euler_entries(phi, theta, 0.0, SCALAR)[0][2]
    return np.array(restoring(_floats(params), down), dtype=float)


def kinetic_energy(params: Mapping, nu: Sequence[float] | np.ndarray) -> float | np.ndarray:
    r"""Return :math:`\tfrac12\nu^\top M\nu`, the kinetic energy of vehicle and added fluid.

    Parameters
    ----------
    params : mapping
        Vehicle parameters.
    nu : array_like, shape (6,) or (6, n)
        Velocities (columns for several instants).

    Returns
    -------
    float or numpy.ndarray of shape (n,)
        J.
    """
    m6 = mass_matrix(params)
    nu = np.asarray(nu, dtype=float)
    return 0.5 * np.einsum("i...,ij,j...->...", nu, m6, nu)
