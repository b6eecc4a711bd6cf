r"""The 6-DOF BlueROV2 Heavy as a computer flies it: every design, sampled, limited, delayed.

:func:`rovctl.studies.reproduce_bluerov2` (``rovctl reproduce bluerov2``) runs each design of
:data:`rovctl.blocks.vehicles.VEHICLE_DESIGNS` (computed torque with the controller's own
model, then the design per DOF, :func:`rovctl.blocks.vehicles.vehicle_controller` with its
default gains) in the sampled loop of :func:`rovctl.studies.sampled_vehicle_loop`:

- the controller discretized at :data:`TS` = 20 ms (50 Hz; its states advanced by forward
  Euler once per sample, its outputs held: zero-order hold), :func:`rovctl.discretize`;
- one sample of computation delay (:data:`DELAY`) on the wrench, then the allocation
  (:class:`rovctl.blocks.ThrusterAllocation`, sampled with the controller) to the eight
  T200s with their limits :math:`\pm` :data:`rovctl.blocks.vehicles.T200_REVERSE_N`;
- the continuous world -- the vehicle (:func:`rovctl.bluerov2_heavy`, von Benzon et al.
  2022's parameters), the thrusters' first-order lag
  (:func:`rovctl.blocks.thruster_lag`) and the reference -- integrated by RK4 at
  :data:`DT` = 10 ms between samples with the commands held;
- a constant current :data:`CURRENT` (NED) that the controller's model does not know;
- the derivative-surface designs (NTSMC2, ANTSMC2) read the vehicle's acceleration
  :math:`\ddot\eta` at the sample instant (an ideal acceleration measurement; with the
  thruster lag the acceleration does not depend on the command of the same instant).

The scenarios (:data:`SCENARIOS`): station keeping from the issue's offset, a depth step,
a heading step (the three hold the origin from an initial pose: a step to a target is the
response from the old pose, and the model does not depend on position), a helix
(:func:`rovctl.studies.helix`: radius 2 m, one turn in 60 s, 1 m of depth,
the vehicle starting on it at its velocity) and a lawnmower survey at 0.3 m/s
(:func:`rovctl.studies.lawnmower`, from rest). Each runs healthy and with
thruster :data:`FAILED_THRUSTER` failed (its force zero in the vehicle, ``eff_1 = 0``,
and the others reallocated, ``ThrusterAllocation(failed=...)``).

The metrics of one run (:data:`METRICS`), on the sample grid :math:`t_k = kT_s`, with the
error :math:`e = \eta - \eta_d` per DOF (NED position m, Euler angles rad) and the thrust
:math:`f_i` the thrusters deliver (the lag's output):

- ``IAE``: :math:`\int_0^T |e_i|\,dt` per DOF (trapezoid rule), m s or rad s;
- ``RMS``: :math:`\sqrt{\frac{1}{N}\sum_k e_i(t_k)^2}` per DOF, m or rad;
- ``settle``: per DOF the settling time of :math:`|e_i|` into :data:`SETTLE_BAND`
  (:func:`rovctl.analysis.settling_time`; ``inf``: not settled), and ``settle_all``, the
  largest of the six (every DOF inside its band from then on);
- ``energy``: the thrust effort :math:`E = \int_0^T \sum_i |f_i|\,dt`, N s (trapezoid
  rule): what the thrusters' electrical energy grows with (not the energy itself, whose
  map from thrust is not part of the model);
- ``saturated``: the share of samples at which at least one healthy thruster's command
  (the allocation's output) is at either end of its own box
  (:meth:`rovctl.blocks.ThrusterAllocation.saturated_share`, the rule the audit and
  :func:`rovctl.analysis.vehicle_bounds` use; a failed thruster never counts);
- ``peak``: :math:`\max_{i,k}|f_i(t_k)|`, N.

The result, also the JSON of ``rovctl reproduce bluerov2 --format json`` (non-finite
numbers as null, no time series)::

    {"settings": {"Ts", "dt", "delay", "current", "f_max", "failed_thruster",
                  "settle_band", "designs", "variants", "scenarios": {name: {"t_final",
                  "description"}}},
     "allocation": {variant: {"failed", "rank", "lost_dofs"}},
     "runs": {variant: {scenario: {design: {"IAE": {x, ..., psi}, "RMS": {...},
              "settle": {...}, "settle_all", "energy", "saturated", "peak"}}}},
     "seconds": wall time}
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Mapping, Sequence

import control as ct
import numpy as np

from ..analysis.metrics import settling_time
from ..blocks import hardware
from ..blocks.loops import assemble_by_name
from ..blocks.vehicles import (
    COORDINATES,
    T200_LAG_S,
    T200_REVERSE_N,
    VEHICLE_DESIGNS,
    ThrusterAllocation,
    bluerov2_heavy,
    thrust_allocator,
    thruster_lag,
    vehicle_controller,
    vehicle_reference,
)
from ..core import validation as V
from ..core.progress import progress_bar
from ..engine.batch import simulate_batch
from ..engine.sampled import discretize
from .vehicle_paths import helix, lawnmower

__all__ = [
    "CURRENT",
    "DELAY",
    "DT",
    "FAILED_THRUSTER",
    "METRICS",
    "SCENARIOS",
    "SETTLE_BAND",
    "TS",
    "VARIANTS",
    "format_bluerov2",
    "reproduce_bluerov2",
    "run_metrics",
    "sampled_vehicle_loop",
    "scenario_setup",
]

TS = 0.02
"""Sample time of the controller, s (50 Hz)."""

DT = 0.01
"""Integration step of the vehicle and thrusters between samples, s (RK4)."""

DELAY = 1
"""Computation delay, samples."""

CURRENT = (0.1, 0.1, 0.0)
"""The current (north, east, down), m/s: 0.14 m/s towards north-east."""

FAILED_THRUSTER = 1
"""The thruster of the failed variant (1-based: T1, front right, horizontal)."""

VARIANTS = ("healthy", "failed")
"""All thrusters working; thruster :data:`FAILED_THRUSTER` failed."""

SETTLE_BAND = {"position": 0.05, "angle": math.radians(2.0)}
"""Settling bands: 5 cm for x, y, z; 2 degrees for roll, pitch, yaw."""

METRICS = ("IAE", "RMS", "settle", "settle_all", "energy", "saturated", "peak")
"""The per-run metrics (module text)."""

_STEPS_T = 20.0
SCENARIOS = {
    "station": (
        _STEPS_T,
        "station keeping at the origin from the offset (1 m, -1 m, 0.5 m, 30 deg yaw)",
    ),
    "depth_step": (_STEPS_T, "depth step: the target 1 m below the start"),
    "heading_step": (_STEPS_T, "heading step: the target heading 90 deg to starboard"),
    "helix": (60.0, "helix: radius 2 m, one turn in 60 s, 1 m of depth, started on it"),
    "lawnmower": (
        lawnmower().duration,
        "lawnmower: 3 legs of 5 m, 2 m apart, at 0.3 m/s, from rest",
    ),
}
"""Scenario name -> (horizon s, description)."""

_POSE_X0 = {
    "station": [1.0, -1.0, 0.5, 0.0, 0.0, math.radians(30.0)],
    "depth_step": [0.0, 0.0, -1.0, 0.0, 0.0, 0.0],
    "heading_step": [0.0, 0.0, 0.0, 0.0, 0.0, -math.pi / 2],
}
_WRENCH = tuple(f"tau_{w}" for w in "XYZKMN")
_REF = tuple(f"{c}_d" for c in COORDINATES)


def scenario_setup(scenario: str) -> tuple:
    """Return a scenario's reference block, the vehicle's initial state and the path.

    Parameters
    ----------
    scenario : str
        One of :data:`SCENARIOS`.

    Returns
    -------
    tuple
        ``(reference, x0, path)``: a :func:`rovctl.blocks.vehicles.vehicle_reference`, the
        12 initial states ``(x ... psi, u ... r)`` and the
        :class:`~rovctl.studies.vehicle_paths.VehiclePath` (None for the pose-holding
        scenarios).

    Raises
    ------
    ValueError
        For an unknown scenario.
    """
    V.one_of("scenario", scenario, tuple(SCENARIOS))
    if scenario in _POSE_X0:
        return vehicle_reference(), list(_POSE_X0[scenario]) + [0.0] * 6, None
    path = helix() if scenario == "helix" else lawnmower()
    ref = vehicle_reference(trajectory=path.pose, rate=path.rate, acceleration=path.acceleration)
    return ref, path.initial_state(), path


def sampled_vehicle_loop(
    controller: ct.NonlinearIOSystem,
    reference: ct.NonlinearIOSystem | None = None,
    *,
    x0: Sequence[float] | None = None,
    Ts: float = TS,
    dt: float = DT,
    delay: int = DELAY,
    allocation: ThrusterAllocation | None = None,
    current: Sequence[float] = CURRENT,
    lag: float = T200_LAG_S,
    name: str = "bluerov2_loop",
) -> ct.InterconnectedSystem:
    r"""Build the vehicle's sampled-data loop: a digital controller flying the BlueROV2 Heavy.

    Discrete time, ``dt = Ts`` (module text): the world -- vehicle
    (:func:`rovctl.bluerov2_heavy`, thruster actuation, accelerations), thruster lag and
    reference -- discretized by RK4 with ``Ts / dt`` substeps; the controller by forward
    Euler, one step per sample; its wrench ``tau_X_c ... tau_N_c`` delayed `delay`
    samples (:func:`rovctl.blocks.sample_delay`, outputs ``tau_X ... tau_N``) and
    allocated (``f1_c ... f8_c``); the thrusters' forces ``f1 ... f8``. A failed thruster
    of `allocation` also gives no force in the vehicle (its ``eff_i = 0``). Blocks
    ``world``, ``controller``, ``delay_X`` ... ``delay_N``, ``allocator``.

    Parameters
    ----------
    controller : control.NonlinearIOSystem
        A :func:`rovctl.blocks.vehicles.vehicle_controller` (``velocity='body'``).
    reference : control.NonlinearIOSystem, optional
        A :func:`rovctl.blocks.vehicles.vehicle_reference`; default: hold the origin.
    x0 : sequence of 12 floats, optional
        The vehicle's initial state; default at rest at the origin.
    Ts : float, default :data:`TS`
        Sample time, s; > 0 and a whole multiple of `dt`.
    dt : float, default :data:`DT`
        Integration step of the world, s; > 0.
    delay : int, default :data:`DELAY`
        Whole samples of delay, >= 1 (a sampled controller cannot act on the sample it
        reads; the acceleration it reads depends on the thrusters' state only).
    allocation : ThrusterAllocation, optional
        Layout, limits, failures; default the healthy Heavy, T200 limits.
    current : sequence of 3 floats, default :data:`CURRENT`
        Constant current (north, east, down), m/s; finite.
    lag : float, default :data:`rovctl.blocks.vehicles.T200_LAG_S`
        Thruster time constant, s; > 0.
    name : str, default 'bluerov2_loop'
        System name.

    Returns
    -------
    control.InterconnectedSystem
        Discrete time, inputs the vehicle's free inputs (``current_N`` ..., ``tau_ext_X``
        ...), outputs every signal of its blocks.

    Raises
    ------
    ValueError
        For a `Ts` that is not a whole multiple of `dt`, ``delay < 1``, a current that is
        not 3 finite numbers, or a controller without the wrench outputs.
    """
    Ts, dt = V.positive("Ts", Ts), V.positive("dt", dt)
    delay = V.integer("delay", delay, minimum=1)
    substeps = round(Ts / dt)
    if substeps < 1 or not math.isclose(Ts / dt, substeps, rel_tol=1e-9):
        raise ValueError(f"Ts = {Ts:g} s must be a whole multiple of dt = {dt:g} s")
    vc = list(np.asarray(current, dtype=float).reshape(-1))
    if len(vc) != 3:
        raise ValueError(f"current must give 3 values (north, east, down), got {len(vc)}")
    vc = [V.finite(f"current[{i}]", v) for i, v in enumerate(vc)]
    outs = list(controller.output_labels)
    if any(w not in outs for w in _WRENCH):
        raise ValueError(f"controller must have the wrench outputs {list(_WRENCH)}")
    alloc = ThrusterAllocation() if allocation is None else allocation
    n = alloc.matrix.shape[1]
    params = {"Vc_N": vc[0], "Vc_E": vc[1], "Vc_D": vc[2]}
    params |= {f"eff_{i + 1}": 0.0 for i in np.flatnonzero(alloc.failed)}
    vehicle = bluerov2_heavy(actuation="thrusters", accelerations=True, x0=x0, params=params)
    parts = [vehicle, thruster_lag(lag, n=n, f_min=alloc.f_min, f_max=alloc.f_max)]
    parts.append(vehicle_reference() if reference is None else reference)
    world = assemble_by_name(parts, None, None, parts, "world")
    world_d = discretize(world, Ts, method="ode4", substeps=substeps, name="world")
    for w in _WRENCH:
        outs[outs.index(w)] = f"{w}_c"
    ctrl_d = discretize(controller, Ts, method="ode1", outputs=outs, name="controller")
    delays = [
        hardware.sample_delay(delay, Ts, input=f"{w}_c", output=w, name=f"delay_{w[-1]}")
        for w in _WRENCH
    ]
    alloc_d = discretize(thrust_allocator(alloc), Ts, name="allocator")
    blocks = [world_d, ctrl_d, *delays, alloc_d]
    loop = assemble_by_name(blocks, None, None, blocks, name)
    loop.params = {}  # each block keeps its own (python-control lays their union over all)
    return loop


def _kept(n: int) -> list[str]:
    return (
        list(COORDINATES)
        + list(_REF)
        + [f"f{i + 1}" for i in range(n)]
        + [f"f{i + 1}_c" for i in range(n)]
        + [f"{w}_c" for w in _WRENCH]
        + list(_WRENCH)
    )


def run_metrics(time, eta, eta_d, force, command, allocation: ThrusterAllocation) -> dict:
    """Return the metrics of one run (module text) from its sampled series.

    Parameters
    ----------
    time : numpy.ndarray, shape (N,)
        Sample times, s.
    eta, eta_d : numpy.ndarray, shape (6, N)
        Pose and reference.
    force, command : numpy.ndarray, shape (n, N)
        Thrust delivered and commanded, N.
    allocation : ThrusterAllocation
        The run's allocation: its limits and failed thrusters for ``saturated``.

    Returns
    -------
    dict
        :data:`METRICS`.
    """
    e = eta - eta_d
    bands = [SETTLE_BAND["position"]] * 3 + [SETTLE_BAND["angle"]] * 3
    settle = {c: float(settling_time(time, e[i], bands[i])) for i, c in enumerate(COORDINATES)}
    return {
        "IAE": {c: float(np.trapezoid(np.abs(e[i]), time)) for i, c in enumerate(COORDINATES)},
        "RMS": {c: float(np.sqrt(np.mean(e[i] ** 2))) for i, c in enumerate(COORDINATES)},
        "settle": settle,
        "settle_all": max(settle.values()),
        "energy": float(np.trapezoid(np.sum(np.abs(force), axis=0), time)),
        # a run that went non-finite (simulate_batch warned) has NaN metrics, null in JSON
        "saturated": allocation.saturated_share(command)
        if np.isfinite(command).all()
        else math.nan,
        "peak": float(np.max(np.abs(force))),
    }


def reproduce_bluerov2(
    designs: Sequence[str] = VEHICLE_DESIGNS,
    scenarios: Sequence[str] = tuple(SCENARIOS),
    *,
    variants: Sequence[str] = VARIANTS,
    horizon: float | None = None,
    current: Sequence[float] = CURRENT,
    Ts: float = TS,
    dt: float = DT,
    keep_series: bool = True,
    progress: bool | None = None,
    backend: str | None = "numpy",
) -> dict:
    """Run every design in every scenario, healthy and with a failed thruster (module text).

    The three pose-holding scenarios run as one batch of three runs
    (:func:`rovctl.simulate_batch` on the sample grid); the helix and the lawnmower one
    run each.

    Parameters
    ----------
    designs : sequence of str, default :data:`rovctl.blocks.vehicles.VEHICLE_DESIGNS`
        Which designs.
    scenarios : sequence of str, default every one of :data:`SCENARIOS`
        Which scenarios.
    variants : sequence of str, default :data:`VARIANTS`
        ``'healthy'``, ``'failed'`` (thruster :data:`FAILED_THRUSTER`).
    horizon : float, optional
        Cut every scenario to this horizon, s (> 0; a quick look, or a test); default each
        scenario's own (:data:`SCENARIOS`).
    current : sequence of 3 floats, default :data:`CURRENT`
        The current (north, east, down), m/s.
    Ts, dt : float, default :data:`TS`, :data:`DT`
        Sample time and integration step, s.
    keep_series : bool, default True
        Keep the time series (``"series"``: per variant, scenario and design ``time``,
        ``eta``, ``eta_d``, ``f``, ``f_c``, ``tau_c``, ``tau``) for the figures.
    progress : bool, optional
        Progress bar on stderr (default: when stderr is a terminal).
    backend : {'numpy', 'jax', 'auto'} or None, default 'numpy'
        The engine of the runs (:func:`rovctl.simulate_batch`'s `backend`; None: the
        configured default). Every loop of the study compiles (the references
        tabulated on the host, :mod:`rovctl.engine.compiled_tables`; the lag; the
        allocation, :class:`~rovctl.blocks.ThrusterAllocation`'s one kernel), but NumPy
        stays the default, as measured (docs/vehicles.rst): on one design's subset the
        compiled engine, its compilation included, cost about as much CPU as NumPy.

    Returns
    -------
    dict
        As in the module text, plus ``"series"`` with `keep_series`.

    Raises
    ------
    ValueError
        For an unknown design, scenario or variant, an empty list, a horizon not > 0, or
        a sample time that is not a whole multiple of `dt`.
    """
    designs = [V.one_of("design", str(d).lower(), VEHICLE_DESIGNS) for d in designs]
    scenarios = [V.one_of("scenario", s, tuple(SCENARIOS)) for s in scenarios]
    variants = [V.one_of("variant", v, VARIANTS) for v in variants]
    for what, seq in (("designs", designs), ("scenarios", scenarios), ("variants", variants)):
        if not seq:
            raise ValueError(f"{what} must not be empty")
    if horizon is not None:
        horizon = V.positive("horizon", horizon)
    horizons = {s: SCENARIOS[s][0] if horizon is None else horizon for s in scenarios}
    start = _time.perf_counter()
    allocations = {
        "healthy": ThrusterAllocation(),
        "failed": ThrusterAllocation(failed=[i == FAILED_THRUSTER - 1 for i in range(8)]),
    }
    groups = [[s for s in scenarios if s in _POSE_X0]]
    groups += [[s] for s in scenarios if s not in _POSE_X0]
    groups = [g for g in groups if g]
    runs: dict = {v: {s: {} for s in scenarios} for v in variants}
    series: dict = {v: {s: {} for s in scenarios} for v in variants}
    bar = progress_bar(progress, len(variants) * len(designs) * len(groups), "bluerov2", "batch")
    try:
        for v in variants:
            alloc = allocations[v]
            kept = _kept(alloc.matrix.shape[1])
            for d in designs:
                for group in groups:
                    ref, x0, _ = scenario_setup(group[0])
                    loop = sampled_vehicle_loop(
                        vehicle_controller(d, warn=False),
                        ref,
                        x0=x0,
                        Ts=Ts,
                        dt=dt,
                        allocation=alloc,
                        current=current,
                    )
                    X0 = None
                    if len(group) > 1:
                        X0 = {
                            f"world_vehicle_{s}": np.array(
                                [scenario_setup(g)[1][i] for g in group]
                            )
                            for i, s in enumerate(_STATE_NAMES)
                        }
                    res = simulate_batch(
                        loop,
                        horizons[group[0]],
                        n_runs=len(group),
                        x0=X0,
                        outputs=kept,
                        errors=None,
                        control=None,
                        progress=False,
                        backend=backend,
                    )
                    for i, s in enumerate(group):
                        sig = {name: res.signal(name)[i] for name in kept}
                        rec = _series(res.time, sig, alloc.matrix.shape[1])
                        runs[v][s][d] = run_metrics(
                            rec["time"],
                            rec["eta"],
                            rec["eta_d"],
                            rec["f"],
                            rec["f_c"],
                            alloc,
                        )
                        if keep_series:
                            series[v][s][d] = rec
                    if bar is not None:
                        bar.update()
    finally:
        if bar is not None:
            bar.close()
    result = {
        "settings": {
            "Ts": Ts,
            "dt": dt,
            "delay": DELAY,
            "current": [float(c) for c in current],
            "f_max": float(T200_REVERSE_N),
            "failed_thruster": FAILED_THRUSTER,
            "settle_band": dict(SETTLE_BAND),
            "designs": designs,
            "variants": variants,
            "scenarios": {
                s: {"t_final": horizons[s], "description": SCENARIOS[s][1]} for s in scenarios
            },
        },
        "allocation": {
            v: {
                "failed": [int(i) + 1 for i in np.flatnonzero(allocations[v].failed)],
                "rank": allocations[v].rank,
                "lost_dofs": list(allocations[v].lost_dofs),
            }
            for v in variants
        },
        "runs": runs,
    }
    if keep_series:
        result["series"] = series
    result["seconds"] = _time.perf_counter() - start
    return result


_STATE_NAMES = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")


def _series(time, sig: Mapping, n: int) -> dict:
    return {
        "time": np.asarray(time),
        "eta": np.array([sig[c] for c in COORDINATES]),
        "eta_d": np.array([sig[c] for c in _REF]),
        "f": np.array([sig[f"f{i + 1}"] for i in range(n)]),
        "f_c": np.array([sig[f"f{i + 1}_c"] for i in range(n)]),
        "tau_c": np.array([sig[f"{w}_c"] for w in _WRENCH]),
        "tau": np.array([sig[w] for w in _WRENCH]),
    }


def format_bluerov2(result: Mapping) -> str:
    """Return :func:`rovctl.studies.reproduce_bluerov2`'s result as text tables.

    Parameters
    ----------
    result : dict
        As returned by :func:`rovctl.studies.reproduce_bluerov2` (or its JSON, read back).

    Returns
    -------
    str
        Per variant and scenario one table: a row per design with IAE per DOF, RMS per
        DOF, the settling of every DOF, the thrust effort, the saturated share and the
        peak thrust; then the settings and the definitions.
    """
    st = result["settings"]
    dofs = "".join(f"{c:>9}" for c in COORDINATES)
    head = f"{'':<9}{'IAE':<54}RMS"
    cols = f"{'design':<9}{dofs}{dofs}{'settle':>8}{'E [Ns]':>9}{'sat':>7}{'peak':>7}"
    lines = []
    for v, by_scenario in result["runs"].items():
        a = result["allocation"][v]
        what = "all thrusters" if not a["failed"] else f"T{a['failed'][0]} failed, reallocated"
        lost = f", lost DOFs: {', '.join(a['lost_dofs'])}" if a["lost_dofs"] else ""
        for s, by_design in by_scenario.items():
            sc = st["scenarios"][s]
            title = f"{s} ({v}: {what}, rank {a['rank']}{lost}; {sc['t_final']:g} s):"
            lines += [title, head, cols]
            for d, r in by_design.items():
                iae = "".join(f"{_cell(r['IAE'][c], 3):>9}" for c in COORDINATES)
                rms = "".join(f"{_cell(r['RMS'][c], 3):>9}" for c in COORDINATES)
                lines.append(
                    f"{d:<9}{iae}{rms}{_cell(_never(r['settle_all']), 3):>8}"
                    f"{_cell(r['energy'], 4):>9}{100 * r['saturated']:>6.1f}%"
                    f"{_cell(r['peak'], 3):>7}"
                )
            lines.append("")
    vc = st["current"]
    band = st["settle_band"]
    lines += [
        f"Ts = {1e3 * st['Ts']:g} ms (controller, forward Euler, zero-order hold), delay "
        f"{st['delay']} sample, vehicle and thrusters by RK4 at {1e3 * st['dt']:g} ms; "
        f"current ({vc[0]:g}, {vc[1]:g}, {vc[2]:g}) m/s NED; |f_i| <= {st['f_max']:.4g} N",
        "IAE [m s | rad s] and RMS [m | rad] of e = eta - eta_d per DOF; settle: every DOF "
        f"within {band['position']:g} m / {math.degrees(band['angle']):g} deg from then on "
        "[s]; E = int sum |f_i| dt [N s]; sat: share of samples with a thruster command at "
        "its limit; peak: max |f_i| [N]",
    ]
    return "\n".join(lines)


def _never(v):
    """Return a settling time read back from JSON as a number (null: not settled)."""
    return math.inf if v is None else v


def _cell(v, digits: int = 4) -> str:
    if v is None:
        return "-"
    if not math.isfinite(v):
        return "never" if v > 0 else "-"
    return f"{v:.{digits}g}"
