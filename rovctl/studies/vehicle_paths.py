r"""Reference paths for the 6-DOF vehicle study: a helix and a lawnmower survey, in closed form.

Each path is a :class:`VehiclePath`: the pose :math:`\eta_d(t)` (NED position, m; ZYX
Euler angles, rad; roll and pitch zero) and its first two time derivatives, written by
hand, so :func:`rovctl.blocks.vehicles.vehicle_reference` gets exact
:math:`\dot\eta_d, \ddot\eta_d` (no finite differences). The functions take a time or an
array of times.

- :func:`rovctl.studies.helix`: a circle of radius :math:`R` traversed once in
  :math:`T`, descending :math:`h` meanwhile, heading along the horizontal tangent:
  :math:`x_d = R\sin\omega t`, :math:`y_d = R(1 - \cos\omega t)`, :math:`z_d = ht/T`,
  :math:`\psi_d = \omega t`, :math:`\omega = 2\pi/T` (horizontal speed :math:`R\omega`).
- :func:`rovctl.studies.lawnmower`: a survey of parallel legs along north at speed
  :math:`V`, joined by turns, every piece twice continuously differentiable (position,
  velocity and acceleration continuous at the joints):

  * a start from rest, :math:`\dot x_d = V c(\tau/T_r)` with the cycloidal profile
    :math:`c(s) = s - \sin(2\pi s)/(2\pi)` (:math:`c' = 1 - \cos 2\pi s` vanishes at both
    ends, so the acceleration starts and ends at zero);
  * legs at constant speed :math:`V`;
  * a turn of duration :math:`T_t = 2W/V` to the next leg :math:`W` to starboard (east):
    the along-leg velocity :math:`V\cos(\pi\tau/T_t)` reverses smoothly while the
    cross-leg position follows :math:`W c(\tau/T_t)` (speed :math:`V` at the turn's
    middle, zero acceleration at its ends); the heading follows
    :math:`\psi_d = \psi_0 \pm \pi c(\tau/T_t)`, from north to south on the first turn
    and back on the second (never wrapped).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..core import validation as V

__all__ = ["VehiclePath", "helix", "lawnmower"]

_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class VehiclePath:
    r"""A reference pose and its first two derivatives, as functions of time.

    Attributes
    ----------
    name : str
        Short name.
    pose, rate, acceleration : callable ``f(t) -> numpy.ndarray``
        :math:`\eta_d(t)`, :math:`\dot\eta_d(t)`, :math:`\ddot\eta_d(t)`: for a float
        ``t`` (s) shape (6,), for an array of times shape (6, len(t)); order
        ``x, y, z, phi, theta, psi`` (m, rad and their rates).
    duration : float
        The time the path takes, s.
    """

    name: str
    pose: Callable
    rate: Callable
    acceleration: Callable
    duration: float

    def initial_state(self) -> list[float]:
        r"""Return the vehicle state on the path at t = 0, at its velocity.

        Returns
        -------
        list of 12 floats
            ``(x, y, z, phi, theta, psi, u, v, w, p, q, r)`` with :math:`\nu =
            J^{-1}\dot\eta_d(0)` (roll and pitch are zero on these paths, so
            :math:`v = R_z(\psi)^\top\dot p`, :math:`(p, q, r) = (0, 0, \dot\psi)`).
        """
        eta = [float(v) for v in self.pose(0.0)]
        d = [float(v) for v in self.rate(0.0)]
        c, s = math.cos(eta[5]), math.sin(eta[5])
        body = [c * d[0] + s * d[1], -s * d[0] + c * d[1], d[2]]
        return eta + body + [d[3], d[4], d[5]]


def _stack(t, columns) -> np.ndarray:
    scalar = np.ndim(t) == 0
    arr = np.array(np.broadcast_arrays(*columns), dtype=float)
    return arr.reshape(6) if scalar else arr


def helix(radius: float = 2.0, period: float = 60.0, depth: float = 1.0) -> VehiclePath:
    r"""Return a helix: one turn of radius `radius` in `period`, descending `depth`.

    :math:`x_d = R\sin\omega t`, :math:`y_d = R(1 - \cos\omega t)`, :math:`z_d = ht/T`,
    :math:`\psi_d = \omega t`, :math:`\omega = 2\pi/T`, roll and pitch zero: the circle's
    centre is :math:`(0, R)`, it starts at the origin heading north and turns to
    starboard (clockwise seen from above, NED).

    Parameters
    ----------
    radius : float, default 2
        :math:`R`, m; > 0.
    period : float, default 60
        :math:`T`, the time of one turn, s; > 0.
    depth : float, default 1
        :math:`h`, the depth gained over one turn, m (positive down); finite.

    Returns
    -------
    VehiclePath
        Its ``duration`` is `period`.

    Raises
    ------
    ValueError
        For a radius or period that is not finite and > 0, or a non-finite depth.

    Examples
    --------
    >>> p = helix()
    >>> [round(float(v), 9) + 0.0 for v in p.pose(30.0)]  # half a turn
    [0.0, 4.0, 0.5, 0.0, 0.0, 3.141592654]
    """
    r = V.positive("radius", radius)
    T = V.positive("period", period)
    h = V.finite("depth", depth)
    w = _TWO_PI / T

    def pose(t):
        a = w * np.asarray(t, dtype=float)
        return _stack(t, (r * np.sin(a), r * (1 - np.cos(a)), h * a / _TWO_PI, 0, 0, a))

    def rate(t):
        a = w * np.asarray(t, dtype=float)
        return _stack(t, (r * w * np.cos(a), r * w * np.sin(a), h / T, 0, 0, w + 0 * a))

    def acceleration(t):
        a = w * np.asarray(t, dtype=float)
        return _stack(t, (-r * w * w * np.sin(a), r * w * w * np.cos(a), 0 * a, 0, 0, 0))

    return VehiclePath("helix", pose, rate, acceleration, T)


def _cyc(s):
    """Return the cycloidal profile c(s) and its first two derivatives (module text)."""
    return (
        s - np.sin(_TWO_PI * s) / _TWO_PI,
        1 - np.cos(_TWO_PI * s),
        _TWO_PI * np.sin(_TWO_PI * s),
    )


def lawnmower(
    speed: float = 0.3,
    leg: float = 5.0,
    spacing: float = 2.0,
    legs: int = 3,
    ramp: float = 4.0,
) -> VehiclePath:
    r"""Return a lawnmower survey: `legs` legs along north joined by smooth turns.

    The pieces (module text): a start from rest over `ramp` seconds (covering
    :math:`V T_r/2`), then leg 1 north until `leg` metres from the start, a turn of
    :math:`T_t = 2W/V` seconds to a leg `spacing` metres to the east heading south, and so
    on; legs alternate north and south, turns alternate starboard and port in heading
    (the heading goes :math:`0 \to \pi \to 0 \dots`). Position, velocity and
    acceleration are continuous everywhere; depth, roll and pitch stay zero. After the
    last leg the path holds its speed along that leg.

    Parameters
    ----------
    speed : float, default 0.3
        :math:`V`, survey speed along the legs, m/s; > 0.
    leg : float, default 5
        Length of each leg, m (the first one counts its ramp); > ``speed * ramp / 2``.
    spacing : float, default 2
        :math:`W`, distance between legs, m; > 0.
    legs : int, default 3
        Number of legs, >= 1.
    ramp : float, default 4
        :math:`T_r`, duration of the start from rest, s; > 0.

    Returns
    -------
    VehiclePath
        ``duration``: the time to the end of the last leg, s.

    Raises
    ------
    ValueError
        For a value out of its range (the message names it).

    Examples
    --------
    >>> p = lawnmower()
    >>> round(p.duration, 6)  # 15 m at 0.3 m/s, 2 s more for the ramp, 2 turns of 13.3 s
    78.666667
    >>> [round(float(v), 9) + 0.0 for v in p.rate(p.duration)]  # leg 3: north, at speed
    [0.3, 0.0, 0.0, 0.0, 0.0, 0.0]
    """
    v = V.positive("speed", speed)
    length = V.positive("leg", leg)
    w = V.positive("spacing", spacing)
    n = V.integer("legs", legs, minimum=1)
    tr = V.positive("ramp", ramp)
    if length <= v * tr / 2:
        raise ValueError(
            f"leg must be longer than the ramp's distance speed * ramp / 2 = {v * tr / 2:g} m, "
            f"got {length!r}"
        )
    tt = 2.0 * w / v  # turn duration
    t_leg = length / v
    # piece boundaries: ramp, leg 1 (rest of it), turn, leg, turn, ...
    starts = [0.0, tr]
    t = tr + t_leg - tr / 2  # the ramp covers V tr / 2 of the first leg
    for _ in range(n - 1):
        starts += [t, t + tt]
        t += tt + t_leg
    duration = t
    vt = v * tt / math.pi  # half-axis of the along-leg motion in a turn

    def piece(tq):
        """Return (x, y, psi) and their first two derivatives at one time (float)."""
        if tq < tr:
            s = tq / tr
            c, c1, c2 = _cyc(s)
            x = v * tr * (s * s / 2 + (np.cos(_TWO_PI * s) - 1) / (4 * math.pi**2))
            return (x, 0.0, 0.0), (v * c, 0.0, 0.0), (v * c1 / tr, 0.0, 0.0)
        x0, y0, direction, psi0 = v * tr / 2, 0.0, 1.0, 0.0
        t0 = tr
        for k in range(n - 1):
            t_turn = starts[2 + 2 * k]
            if tq < t_turn:
                break
            x_end = x0 + direction * v * (t_turn - t0)
            if tq < t_turn + tt:
                tau = tq - t_turn
                a = math.pi * tau / tt
                c, c1, c2 = _cyc(tau / tt)
                turn = 1.0 if k % 2 == 0 else -1.0  # heading up, then down
                return (
                    (x_end + direction * vt * math.sin(a), y0 + w * c, psi0 + turn * math.pi * c),
                    (direction * v * math.cos(a), w * c1 / tt, turn * math.pi * c1 / tt),
                    (
                        -direction * v * math.pi / tt * math.sin(a),
                        w * c2 / tt**2,
                        turn * math.pi * c2 / tt**2,
                    ),
                )
            x0, y0 = x_end, y0 + w
            direction, psi0 = -direction, psi0 + (math.pi if k % 2 == 0 else -math.pi)
            t0 = t_turn + tt
        return (x0 + direction * v * (tq - t0), y0, psi0), (direction * v, 0.0, 0.0), (0, 0, 0)

    def at(t, which):
        ts = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.zeros((6, ts.size))
        for j, tq in enumerate(ts):
            x, y, psi = piece(float(tq))[which]
            out[0, j], out[1, j], out[5, j] = x, y, psi
        return out[:, 0] if np.ndim(t) == 0 else out

    return VehiclePath(
        "lawnmower",
        lambda t: at(t, 0),
        lambda t: at(t, 1),
        lambda t: at(t, 2),
        duration,
    )
