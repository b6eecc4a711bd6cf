r"""The 6-DOF vehicle's bounds per DOF, against one run's measured settling.

After computed torque (:mod:`rovctl.blocks.vehicles.inverse_dynamics`) each DOF's error obeys
the thesis's error system (3.4) with :math:`\hat a_1 = \hat a_2 = 0`, :math:`b = \hat b
= 1` and the lumped disturbance :math:`d_i = \ddot\eta_i - a_i`, which the model error,
the current, the thrusters (saturation, lag) and an observer's estimate make nonzero.
:func:`vehicle_bounds` reads one run and, for each DOF, measures :math:`d_i` (the vehicle's
acceleration output minus the controller's virtual acceleration), :math:`\sup|d_i|`,
:math:`\sup|\dot d_i|` (finite differences on the samples), the reaching time of
:math:`s_i` and the settling time of :math:`e_{1,i}`, and evaluates the design's bounds
(:func:`rovctl.controller_bounds`: Theorems 1-4 and FTSMC's fixed-time bound) with those
measured quantities. A bound whose hypothesis the run voids is marked not applicable,
with the quantity: the disturbance bound (:math:`\sup|d_i| \le \eta_1`, ... as the
records check it), or thruster saturation (the computed torque was not delivered: the
share of samples with a thruster at its limit, by the one rule of
:func:`rovctl.blocks.vehicles.saturated_share`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ..blocks.vehicles.control import COORDINATES, VehicleDesign
from ..blocks.vehicles.fossen import DOF_NAMES
from ..blocks.vehicles.thrusters import ThrusterAllocation, saturated_share
from ..core import validation as V
from ..core.records import jsonable
from .bounds.controllers import controller_bounds
from .metrics import settling_time

__all__ = ["DofBounds", "dof_bounds", "vehicle_bounds"]


@dataclass(frozen=True)
class DofBounds:
    r"""One DOF's bounds and what the run measured.

    Attributes
    ----------
    coordinate, dof : str
        ``'x'`` ... ``'psi'`` and ``'surge'`` ... ``'yaw'``.
    design : str
        The design's key.
    settling : float
        Measured settling time of :math:`e_1` into ``|e1| <= tol``, s (``inf``: not settled).
    reaching : float or None
        Measured reaching time of :math:`s` into ``|s| <= s_tol``, s (None: no surface).
    e0, e_ts : tuple of 2 floats or None
        Errors at t = 0 and at the reaching time.
    s0 : float or None
        :math:`s(0)`.
    d_sup, d_dot_sup : float or None
        Measured :math:`\sup|d|` (m/s^2 or rad/s^2) and :math:`\sup|\dot d|` (None for
        the PID, which commands forces, not accelerations).
    saturated : float or None
        Share of samples with a thruster at its limit (None: no thrusters in the run).
    bounds : dict of str to BoundRecord
        The design's records (``T_s``, ``T_r``, ``T``, FTSMC's ``T_max``); empty for
        LQR and PID, which have no finite-time bound.
    t_final : float
        The run's horizon, s.
    """

    coordinate: str
    dof: str
    design: str
    settling: float
    reaching: float | None
    e0: tuple
    e_ts: tuple | None
    s0: float | None
    d_sup: float | None
    d_dot_sup: float | None
    saturated: float | None
    bounds: dict = field(default_factory=dict)
    t_final: float = math.inf

    def holds(self) -> dict:
        """Return, for each applicable bound, whether the measured time is within it.

        ``T_s`` is compared with the reaching time, ``T_r`` with the time from reaching
        to settling, ``T`` and ``T_max`` with the settling time. A quantity that did not
        settle within the run is a violation when the run outlasts the bound, and
        undecided (``None``) when the run ends first.

        Returns
        -------
        dict of str to bool or None
            Only the applicable bounds.
        """
        out = {}
        for k, rec in self.bounds.items():
            if not rec.applicable:
                continue
            if k == "T_s":
                measured = self.reaching
            elif k == "T_r":
                measured = None if self.reaching is None else self.settling - self.reaching
            else:
                measured = self.settling
            if measured is None or math.isinf(measured):
                out[k] = False if self.t_final >= rec.value else None
            else:
                out[k] = measured <= rec.value
        return out

    def as_dict(self) -> dict:
        """Return the record as strict-JSON data."""
        return jsonable(
            {
                "coordinate": self.coordinate,
                "dof": self.dof,
                "design": self.design,
                "settling": self.settling,
                "reaching": self.reaching,
                "e0": self.e0,
                "e_ts": self.e_ts,
                "s0": self.s0,
                "d_sup": self.d_sup,
                "d_dot_sup": self.d_dot_sup,
                "saturated": self.saturated,
                "bounds": {k: v.as_dict() for k, v in self.bounds.items()},
                "t_final": self.t_final,
                "holds": self.holds(),
            }
        )


def _series(response, name: str) -> np.ndarray:
    labels = list(response.output_labels)
    if name not in labels:
        raise ValueError(f"the response has no output {name!r} (needed by vehicle_bounds)")
    y = np.asarray(response.outputs, dtype=float)
    return y[labels.index(name)]


def _saturation(response, allocation, f_max) -> float | None:
    """Return a run's saturated share (:func:`rovctl.blocks.vehicles.saturated_share`)."""
    if allocation is None and f_max is None:
        return None
    if allocation is not None and f_max is not None:
        raise ValueError("give allocation or f_max, not both (f_max: one box for all thrusters)")
    if allocation is not None and not isinstance(allocation, ThrusterAllocation):
        raise TypeError(f"allocation must be a ThrusterAllocation, got {allocation!r}")
    labels = list(response.output_labels)
    names = [y for y in labels if y.startswith("f") and y.endswith("_c") and y[1:-2].isdigit()]
    given = "allocation" if f_max is None else "f_max"
    if not names:  # the lagged forces f1 ... only approach the limits: the commands decide
        raise ValueError(
            f"{given} given, but the response has no thruster outputs f1_c ... (the "
            "allocation's commands; keep them with outputs=[..., 'f1_c', ...])"
        )
    forces = np.array([_series(response, y) for y in names])
    if allocation is not None:
        if len(names) != allocation.matrix.shape[1]:
            raise ValueError(
                f"allocation has {allocation.matrix.shape[1]} thrusters, the response "
                f"{len(names)} ({names[0]} ... {names[-1]})"
            )
        return allocation.saturated_share(forces)
    lim = V.positive("f_max", f_max)
    return saturated_share(forces, -lim, lim)


def vehicle_bounds(
    response,
    design: VehicleDesign,
    params: Mapping[str, float],
    *,
    tol: float = 1e-2,
    s_tol: float | None = None,
    allocation: ThrusterAllocation | None = None,
    f_max: float | None = None,
) -> list[DofBounds]:
    r"""Return each DOF's bounds and measured settling for one run of a vehicle loop.

    See the module text: :math:`d_i = \ddot\eta_i - a_i` is measured from the run, and
    :func:`rovctl.controller_bounds` (Theorems 1-4, eqs. 3.13-3.64; FTSMC's fixed-time
    bound) is evaluated per DOF with the DOF's gains, :math:`e(0)`, :math:`s(0)`, the
    errors at the measured reaching time, and :math:`\sup|d_i|`, :math:`\sup|\dot d_i|`
    (ANTSMC1/2 with the unit weight: :math:`h = \sup|d_i|`, :math:`h^* = \max\hat h`).
    A run with a thruster at its limit voids the computed torque's hypothesis: every
    bound is then marked not applicable, with the saturated share (the rule of
    :func:`rovctl.blocks.vehicles.saturated_share`, the one :func:`rovctl.studies.vehicle_audit`
    applies: each thruster against its own box, a failed thruster never counts).

    Parameters
    ----------
    response : control.TimeResponseData
        One run of a :func:`rovctl.blocks.vehicles.vehicle_loop` (from
        :func:`rovctl.simulate`) whose outputs include the vehicle's accelerations
        ``xddot ...``, the controller's ``a_c``, ``e1_c``, ``e2_c`` (and ``s_c``,
        ``h_hat_c`` where the design has them), and with `allocation` or `f_max` the
        thruster commands ``f1_c ...`` (required then: the lagged forces are not read).
    design : VehicleDesign
        The controller's ``design`` attribute.
    params : mapping
        The controller's parameters (its ``params``, with any overrides of the run).
    tol : float, default 1e-2
        Settling band of :math:`e_1`, in the DOF's unit (m or rad); > 0.
    s_tol : float, optional
        Reaching band of :math:`s`; default `tol`.
    allocation : ThrusterAllocation, optional
        The allocation the run was simulated with (``vehicle_loop(...,
        allocation=...)``): its per-thruster limits and failed thrusters decide which
        samples are saturated (:meth:`rovctl.blocks.ThrusterAllocation.saturated_share`),
        and the DOFs its failures leave uncontrollable (``lost_dofs``) have no applicable
        bound, as in the audit.
    f_max : float, optional
        A shortcut for one symmetric box :math:`[-f_{max}, f_{max}]` for every thruster,
        N, > 0, through the same rule (no failed thrusters); wrong for a box that is not
        symmetric, such as the T200's forward and reverse limits: give `allocation` then.
        Not with `allocation`.

    Returns
    -------
    list of DofBounds
        One per DOF, in the order ``x, y, z, phi, theta, psi``.

    Raises
    ------
    ValueError
        For a response without the signals needed, bands not > 0, ``f_max`` not > 0, or
        both `allocation` and `f_max`.
    TypeError
        For an `allocation` that is not a :class:`~rovctl.blocks.ThrusterAllocation`.

    Examples
    --------
    >>> import rovctl
    >>> from rovctl.blocks.vehicles import vehicle_controller, vehicle_loop
    >>> ctrl = vehicle_controller("ftsmc")
    >>> res = rovctl.simulate(vehicle_loop(ctrl), 1.5, dt=1e-2, x0={"vehicle_x": 0.5})
    >>> rep = vehicle_bounds(res, ctrl.design, ctrl.params)
    >>> rep[0].dof, round(rep[0].bounds["T_max"].value, 3), rep[0].holds()["T_max"]
    ('surge', 4.441, True)
    >>> rep[0].settling < 4.441 and rep[0].d_sup < 1e-9  # a right model: d = 0
    True
    """
    if not isinstance(design, VehicleDesign):
        raise ValueError(f"design must be a controller's VehicleDesign, got {design!r}")
    tol = V.positive("tol", tol)
    s_tol = tol if s_tol is None else V.positive("s_tol", s_tol)
    t = np.asarray(response.time, dtype=float)
    saturated = _saturation(response, allocation, f_max)
    lost = () if allocation is None else allocation.lost_dofs
    out = []
    for c, dof in zip(COORDINATES, DOF_NAMES, strict=True):
        e1, e2 = _series(response, f"e1_{c}"), _series(response, f"e2_{c}")
        d_sup = d_dot_sup = None
        if design.law_output == "a":  # the PID commands forces: it has no residual
            d = _series(response, f"{c}ddot") - _series(response, f"a_{c}")
            d_sup = float(np.max(np.abs(d)))
            d_dot_sup = float(np.max(np.abs(np.diff(d) / np.diff(t))))
        settle = float(settling_time(t, e1, tol))
        reach = None
        s = _series(response, f"s_{c}") if "s" in design.outputs else None
        if s is not None:
            reach = float(settling_time(t, s, s_tol))
        e_ts = None
        if reach is not None and math.isfinite(reach):
            k = int(np.searchsorted(t, reach))
            e_ts = (float(e1[k]), float(e2[k]))
        h = None
        if design.base is not None and design.base.adaptive:
            h = _series(response, f"h_hat_{c}")
        out.append(
            dof_bounds(
                design,
                params,
                c,
                e0=(float(e1[0]), float(e2[0])),
                s0=None if s is None else float(s[0]),
                settling=settle,
                reaching=reach,
                e_ts=e_ts,
                d_sup=d_sup,
                d_dot_sup=d_dot_sup,
                h_hat=None if h is None else (float(h[0]), float(np.max(h))),
                saturated=saturated,
                lost=dof in lost,
                t_final=float(t[-1] - t[0]),
            )
        )
    return out


def dof_bounds(
    design: VehicleDesign,
    params: Mapping[str, float],
    coordinate: str,
    *,
    e0: tuple[float, float],
    s0: float | None,
    settling: float,
    reaching: float | None,
    e_ts: tuple[float, float] | None,
    d_sup: float | None,
    d_dot_sup: float | None,
    h_hat: tuple[float, float] | None = None,
    saturated: float | None = None,
    lost: bool = False,
    t_final: float = math.inf,
) -> DofBounds:
    r"""Return one DOF's bounds for measured quantities: the rule of :func:`vehicle_bounds`.

    :func:`rovctl.controller_bounds` with the DOF's gains and the measured quantities; a
    saturated thruster (share > 0) or a DOF the thrusters cannot move (`lost`) voids
    every bound, which is then not applicable with the quantity named.

    Parameters
    ----------
    design : VehicleDesign
        The controller's design.
    params : mapping
        The controller's parameters (this run's values).
    coordinate : str
        One of ``x, y, z, phi, theta, psi``.
    e0 : tuple of 2 floats
        :math:`(e_1, e_2)` at t = 0, m and m/s (rad, rad/s).
    s0 : float or None
        :math:`s(0)` (None: the design has no surface).
    settling : float
        Settling time of :math:`e_1`, s (``inf``: not settled).
    reaching : float or None
        Reaching time of :math:`s`, s (None: no surface; ``inf``: not reached).
    e_ts : tuple of 2 floats or None
        :math:`(e_1, e_2)` at the reaching time.
    d_sup, d_dot_sup : float or None
        Measured :math:`\sup|d|` (m/s^2, rad/s^2) and :math:`\sup|\dot d|`.
    h_hat : tuple of 2 floats, optional
        ANTSMC1/2: the adaptive gain's initial and largest value.
    saturated : float, optional
        Share of samples with a thruster at its limit.
    lost : bool, default False
        The thrusters cannot produce this DOF's wrench (a failure,
        :attr:`rovctl.blocks.ThrusterAllocation.lost_dofs`).
    t_final : float, default inf
        The run's horizon, s.

    Returns
    -------
    DofBounds
    """
    c = coordinate
    dof = DOF_NAMES[COORDINATES.index(c)]
    rec = {}
    if "s" in design.outputs:
        extra = {}
        if h_hat is not None:
            extra = {"h_hat0": h_hat[0], "h_star": h_hat[1], "p_abs0": 1.0}
            if design.adaptive_weight == "unit":
                extra["h_sup"] = d_sup
        reached = reaching is not None and math.isfinite(reaching)
        rec = controller_bounds(
            design.key,
            design.dof_gains(params, c),
            e0,
            s0,
            e_ts=e_ts,
            t_s=reaching if reached else None,
            d_sup=d_sup,
            d_dot_sup=d_dot_sup,
            warn=False,
            **extra,
        )
        if lost:
            rec = {
                k: r.with_failure(
                    f"the thrusters can produce the {dof} wrench; measured: {dof} is lost "
                    "(failed thrusters)",
                    name="lost DOF",
                    value=1.0,
                    relation="==",
                    limit=0.0,
                )
                for k, r in rec.items()
            }
        if saturated:
            rec = {
                k: r.with_failure(
                    f"no thruster at its limit (the computed torque is delivered); "
                    f"measured: {100.0 * saturated:.3g} % of the samples saturated",
                    name="saturated share",
                    value=saturated,
                    relation="==",
                    limit=0.0,
                )
                for k, r in rec.items()
            }
    return DofBounds(
        c,
        dof,
        design.key,
        settling,
        reaching,
        e0,
        e_ts,
        s0,
        d_sup,
        d_dot_sup,
        saturated,
        rec,
        t_final,
    )
