r"""Per-DOF gains for the vehicle audit that meet the disturbance hypotheses (issue 21).

With the thesis's 1-DOF gains (eq. 5.1) on the BlueROV2, the reaching-time bounds of
NTSMC1/2 and FTSMC's fixed-time bound often do not apply in
:func:`rovctl.studies.vehicle_audit`:
their hypotheses ask the lumped disturbance :math:`d_i = \ddot\eta_i - a_i` to stay
within the switching gain (NTSMC1: :math:`\sup|d_i| \le \eta_1`, eq. 3.5; NTSMC2:
:math:`\sup|\dot d_i| \le \eta_2`, eq. 3.5 for the derivative surface; FTSMC:
:math:`\sup|d_i| \le \eta`, :mod:`rovctl.blocks.controllers.fixed_time`), and the audit's
model error and current make :math:`d` larger than the thesis's 0.3.
:data:`VEHICLE_AUDIT_GAINS` raises the switching gain of each DOF to cover its
disturbance with a stated margin. NTSMC1 and NTSMC2 keep the thesis's other gains;
FTSMC's defaults are made four times gentler (:math:`l_1 = l_2 = k_1 = k_2 = 0.5`),
because with them the disturbance grows faster than the gain meant to cover it (with
:math:`\eta` at twice a pilot's :math:`\sup|d_i|`, the next pilot's surge sup was 16.4
against :math:`\eta` = 16.1: commanded accelerations up to 36 m/s^2). Pass it as
``vehicle_audit(design, gains="margin")`` (or the mapping itself). The audit's default
stays the thesis's gains: they are what the thesis designed, and what its own audit
reports on.

**Why no a-priori bound.** After computed torque (:mod:`rovctl.blocks.vehicles.inverse_dynamics`)

.. math::

   d = JM^{-1}\left[(\hat M - M)J^{-1}(a - \dot J\nu) + \hat n(\eta, \nu) - n(\eta, \nu_r)\right]
       + J\dot\nu_c, \qquad n = C\nu + D\nu + g .

Over the audit's ranges (:data:`rovctl.studies.vehicle_audit.VEHICLE_AUDIT_RANGES`) the
first term is at most :math:`|\hat m - m|/(m + X_{\dot u})` = 0.034 (surge; sway 0.033,
heave 0.021, the angles 0.029 to 0.032 with the inertias) times the commanded
acceleration, which contains the switching gain itself; the second holds the damping
error, up to :math:`0.2\,d_{q,v}|v|v/(m + Y_{\dot v})` = 2.1 :math:`v|v|` m/s^2 in sway,
and the current's terms, about :math:`1.05|v|` there at 0.05 m/s. Both grow with the
velocities and accelerations the closed loop visits, which depend on the gains: a
constant a-priori bound of :math:`d` needs a bound of the visited states first, and
there is none over these ranges. With the thesis's gains two NTSMC1 runs escape in
finite time (the over-estimated sway damping feeds :math:`\dot v \sim v^2` once
:math:`|d| > \eta_1`), so no constant bounds :math:`d` on every run. The gains here are
therefore set by a **design rule on a pilot**, not by an a-priori bound:

1. run a pilot audit on independent draws of the same ranges (``seed=1``, 200 runs: the
   audit of record uses seed 2024) with candidate gains;
2. per DOF, take the largest measured hypothesis quantity over the pilot's runs,
   :math:`S_i` (:func:`pilot_sups`: :math:`\sup|d_i|` for NTSMC1 and FTSMC,
   :math:`\sup|\dot d_i|` for NTSMC2);
3. set the switching gain to :func:`margin_gains`: :math:`\eta_i = \lceil m S_i\rceil`
   (the margin :math:`m` = :data:`MARGIN` = 2, rounded up to two significant digits);
4. since :math:`d` grows with :math:`\eta` (above), repeat from 1 with the new gains
   until the pilot measured with the gains themselves satisfies
   :math:`m S_i \le \eta_i` on every DOF (:data:`VEHICLE_AUDIT_PILOT` is that last
   pilot; two to four rounds, a few gains set above the rule's value to pre-empt the
   growth).

The audit checks the hypothesis on every run with the run's own measured sup, so the
result is honest either way: a run beyond the margin is reported not applicable with its
measured value. The margin is for the tail the pilot's 200 runs do not see: with the
thesis's gains the largest sway :math:`\sup|d|` of 1000 runs (seed 2024) was 2.0
(NTSMC1) and 3.5 (FTSMC) times the largest of 100 (seed 1); with these gains 1.27 and
1.33 times the pilot's, within the margin.

**What the audit of record found** (seed 2024, docs/vehicles.rst): with these gains
the reaching-time hypotheses hold on every DOF of every run, and the bounds hold where
the sampled sign's layer, about :math:`\eta_i\,dt/2`, is narrower than the audit's
reaching band; where it is not (NTSMC1 surge and sway, FTSMC sway, NTSMC2 everywhere at
5 ms), :math:`s` enters the band late or never and the bound is reported violated.
``vehicle_audit(..., s_tol=...)`` widens the band (a weaker check, stated in the docs);
at a 1 ms step NTSMC1's and FTSMC's bounds hold on every DOF, NTSMC2's at 0.2 ms.

**The price.** The switching term :math:`\eta\,\mathrm{sgn}(s)` is in the commanded
acceleration of NTSMC1 and FTSMC: a larger :math:`\eta` chatters the wrench by
:math:`\pm\eta_iM_{ii}` at the sampled sign's rate (no thrusters in the default audit,
so no saturation; the peak wrench is reported in the docs). NTSMC2 integrates its
switching term (:math:`\dot u_r`), so its wrench stays continuous.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from ..blocks.vehicles import DOF_NAMES
from ..core import validation as V

__all__ = [
    "MARGIN",
    "VEHICLE_AUDIT_GAINS",
    "VEHICLE_AUDIT_PILOT",
    "audit_gains",
    "margin_gains",
    "pilot_sups",
]

MARGIN = 2.0
"""The design rule's margin: each switching gain at least twice its pilot's measured sup."""

_HYPOTHESIS = {
    # design: (switching gain, the measured quantity its hypothesis bounds)
    "ntsmc1": ("eta1", "d_sup"),
    "ntsmc2": ("eta2", "d_dot_sup"),
    "ftsmc": ("eta", "d_sup"),
}

_GENTLE_FTSMC = {"l1": 0.5, "l2": 0.5, "k1": 0.5, "k2": 0.5}

VEHICLE_AUDIT_PILOT: dict[str, dict] = {
    # measured 2026-12-22 (NumPy engine, 30 s, ode4 at 5 ms, sups on every 4th sample, as
    # the audit); pilot_sups(vehicle_audit(design, 200, seed=1, gains="margin"))
    "ntsmc1": {
        "seed": 1,
        "n_runs": 200,
        "gains": {"eta1": [4.4, 5.0, 1.1, 1.8, 2.0, 0.42]},
        "sup": {
            "surge": 1.797,
            "sway": 2.296,
            "heave": 0.541,
            "roll": 0.873,
            "pitch": 0.988,
            "yaw": 0.21,
        },
    },
    "ntsmc2": {
        "seed": 1,
        "n_runs": 200,
        "gains": {"eta2": [26.0, 26.0, 6.5, 18.0, 23.0, 4.6]},
        "sup": {
            "surge": 11.917,
            "sway": 12.317,
            "heave": 3.018,
            "roll": 8.127,
            "pitch": 9.821,
            "yaw": 2.295,
        },
    },
    "ftsmc": {
        "seed": 1,
        "n_runs": 200,
        "gains": _GENTLE_FTSMC | {"eta": [3.4, 4.4, 1.0, 1.7, 1.8, 0.4]},
        "sup": {
            "surge": 1.555,
            "sway": 1.953,
            "heave": 0.437,
            "roll": 0.745,
            "pitch": 0.878,
            "yaw": 0.177,
        },
    },
}
r"""The last pilot of each design (module text, step 4): seed, runs, gains, per-DOF sups.

``sup`` is :math:`\sup|d_i|` (m/s^2, rad/s^2) for NTSMC1 and FTSMC and
:math:`\sup|\dot d_i|` (m/s^3, rad/s^3) for NTSMC2, the largest over the pilot's runs
(all finite), each rounded up to 3 decimals (the rule is applied to these values).
"""

VEHICLE_AUDIT_GAINS: dict[str, dict] = {k: v["gains"] for k, v in VEHICLE_AUDIT_PILOT.items()}
"""Per-DOF gains (``x, y, z, phi, theta, psi``) by the design rule, per design.

NTSMC1 and NTSMC2 keep the thesis's other gains (eq. 5.1); FTSMC's defaults are 4 times
gentler (:math:`l_1 = l_2 = k_1 = k_2 = 0.5`; module text), which stretches its
fixed-time bound from 4.44 s to 17.8 s.
"""


def _round_up(x: float) -> float:
    """Round `x` > 0 up to two significant digits (3.01 -> 3.1, 25.1 -> 26)."""
    e = math.floor(math.log10(x)) - 1
    q = 10.0**e
    return round(math.ceil(round(x / q, 9)) * q, 12)


def margin_gains(
    design: str,
    sup: Mapping[str, float],
    *,
    margin: float = MARGIN,
    gains: Mapping[str, float | Sequence[float]] | None = None,
) -> dict:
    r"""Return the switching gains the design rule sets from measured sups (module text).

    :math:`\eta_i = m S_i` rounded up to two significant digits, for each DOF :math:`i`,
    where :math:`S_i` is the largest measured quantity of the design's hypothesis:
    :math:`\sup|d_i|` (NTSMC1's :math:`\eta_1`, eq. 3.5; FTSMC's :math:`\eta`) or
    :math:`\sup|\dot d_i|` (NTSMC2's :math:`\eta_2`, eq. 3.5).

    Parameters
    ----------
    design : {'ntsmc1', 'ntsmc2', 'ftsmc'}
        The design (case-insensitive).
    sup : mapping of str to float
        :math:`S_i` per DOF, keyed by DOF name (``'surge'`` ... ``'yaw'``), m/s^2 or
        rad/s^2 (m/s^3, rad/s^3 for NTSMC2); each finite and > 0.
    margin : float, default 2
        :math:`m`, >= 1.
    gains : mapping, optional
        The pilot's other gains (the sups hold for them only), carried into the result;
        a switching gain among them is replaced.

    Returns
    -------
    dict
        `gains` with the switching gain ``{eta: [6 floats]}`` (order ``x, y, z, phi,
        theta, psi``): a ``gains=`` value of :func:`rovctl.studies.vehicle_audit` and
        :func:`rovctl.blocks.vehicles.vehicle_controller` (gains not given keep the
        design's defaults).

    Raises
    ------
    ValueError
        For another design, a DOF missing from `sup` or unknown, a sup not finite and
        > 0, or a margin below 1.

    Examples
    --------
    >>> from rovctl.studies.vehicle_gains import margin_gains
    >>> sups = dict(surge=1.2, sway=2.01, heave=0.3, roll=0.5, pitch=0.4, yaw=0.12)
    >>> margin_gains("ntsmc1", sups)
    {'eta1': [2.4, 4.1, 0.6, 1.0, 0.8, 0.24]}
    """
    key = V.one_of("design", str(design).lower(), list(_HYPOTHESIS))
    m = V.finite("margin", margin)
    if m < 1.0:
        raise ValueError(f"margin must be >= 1 (a gain below the measured sup), got {margin!r}")
    V.known_keys("sup", sup, DOF_NAMES)
    missing = [dof for dof in DOF_NAMES if dof not in sup]
    if missing:
        raise ValueError(f"sup lacks the DOFs {missing}; give one value per DOF {DOF_NAMES}")
    vals = [V.positive(f"sup[{dof!r}]", sup[dof]) for dof in DOF_NAMES]
    return dict(gains or {}) | {_HYPOTHESIS[key][0]: [_round_up(m * v) for v in vals]}


def pilot_sups(result) -> dict[str, float]:
    r"""Return, per DOF, the largest measured hypothesis quantity of an audit's finite runs.

    The quantity of :func:`margin_gains`: :math:`\sup|d_i|` (NTSMC1, FTSMC) or
    :math:`\sup|\dot d_i|` (NTSMC2), as the audit measured it on each run.

    Parameters
    ----------
    result : VehicleAuditResult
        A :func:`rovctl.studies.vehicle_audit` result of NTSMC1, NTSMC2 or FTSMC.

    Returns
    -------
    dict of str to float
        ``{'surge': S, ...}``.

    Raises
    ------
    ValueError
        For another design, or a pilot with a run that went non-finite (its sup is
        unbounded: the gains do not hold the disturbance; change them, not the rule).
    """
    key = V.one_of("design", str(getattr(result, "design", None)), list(_HYPOTHESIS))
    bad = [r["run"] for r in result.runs if not r["finite"]]
    if bad:
        raise ValueError(
            f"the pilot's runs {bad} went non-finite: sup |d| is unbounded there, no "
            "margin covers it"
        )
    q = _HYPOTHESIS[key][1]
    return {dof: max(r["dofs"][dof][q] for r in result.runs) for dof in DOF_NAMES}


def audit_gains(design: str, gains: str | Mapping | None):
    """Return the ``gains=`` of :func:`rovctl.studies.vehicle_audit` as a mapping (or None).

    Parameters
    ----------
    design : str
        The audited design's key.
    gains : 'margin', mapping or None
        ``'margin'``: :data:`VEHICLE_AUDIT_GAINS` of `design`; a mapping or None as given.

    Returns
    -------
    mapping or None

    Raises
    ------
    ValueError
        For another string, or ``'margin'`` for a design without such gains.
    """
    if not isinstance(gains, str):
        return gains
    V.one_of("gains", gains, ["margin"])
    if design not in VEHICLE_AUDIT_GAINS:
        raise ValueError(
            f"gains='margin' exists for {sorted(VEHICLE_AUDIT_GAINS)}, not for {design!r} "
            "(ANTSMC1/2's reaching bound never applies: Delta_m is not a constant)"
        )
    return VEHICLE_AUDIT_GAINS[design]
