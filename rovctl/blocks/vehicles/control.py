r"""The thesis's designs on the 6-DOF vehicle: computed torque, then one 1-DOF law per DOF.

:func:`vehicle_controller` builds one block: the error :math:`e = \eta - \eta_d` of each
degree of freedom (NED position :math:`x, y, z`; ZYX Euler angles :math:`\phi, \theta,
\psi`) goes through a 1-DOF design with its own gains, whose output is the virtual
acceleration :math:`a_i = \ddot\eta_{cmd,i}`; the wrench is the computed torque
:math:`\tau = \hat MJ^{-1}(a - \dot J\nu) + \hat C(\nu)\nu + \hat D(\nu)\nu + \hat g(\eta)`
with the controller's own model (:mod:`rovctl.blocks.vehicles.inverse_dynamics`).

Each per-DOF law is the 1-DOF design's own kernel, with the plant model of the thesis's
error system set to the double integrator (:math:`\hat a_1 = \hat a_2 = 0`,
:math:`\hat b = 1`): its equivalent control (3.7) is then
:math:`u_{eq} = -e_2 - \alpha_1\mathrm{sig}^{\alpha_2}(e_1)
- \alpha_3\mathrm{sig}^{\alpha_4}(e_2) + \ddot\eta_{d,i}` and its input
:math:`u = u_r + u_{eq}` is exactly the virtual acceleration of
:math:`\ddot e_i = a_i - \ddot\eta_{d,i} + d_i`:

============  ===========================================================================
design        per-DOF law (its kernel)
============  ===========================================================================
ntsmc1/2      :func:`rovctl.blocks.controllers.ntsmc.design_step` (Theorems 1, 2)
antsmc1/2     the same, adaptive (Theorems 3, 4); weight :math:`|p|` = 1 by default
ftsmc         :func:`rovctl.blocks.controllers.fixed_time.ftsmc_law`
lqr           :func:`rovctl.blocks.controllers.baselines.lqr_law`, :math:`K` from
              :func:`control.lqr` of the error double integrator (feedback linearisation)
pid           :func:`rovctl.blocks.controllers.baselines.pid_law` on each DOF, no model:
              :math:`\tau = J^{-1}(\eta)F`, :math:`F_i` the PID output (module text below)
============  ===========================================================================

With a right model and no current, :math:`d_i = 0` and each DOF's error obeys the 1-DOF
design's error dynamics exactly (the tests compare with the 1-DOF double-integrator
loop). Otherwise :math:`d` is the lumped disturbance of
:func:`rovctl.blocks.vehicles.inverse_dynamics.lumped_disturbance`.

**The adaptive weight.** ANTSMC1/2 adapt a gain on :math:`|p|`, the known shape of the
disturbance bound (:math:`|d| \le h^*|p|`). The thesis's :math:`|p| = |\cos x_1|` belongs
to its pitch case; on a vehicle DOF (a position in m, say) it has no meaning, so the
default weight is :math:`|p| = 1` (``adaptive_weight='unit'``: ANTSMC1's gain bounds
:math:`|d_i|`, ANTSMC2's bounds :math:`|\dot d_i|`). ``'thesis'`` applies the thesis's
functions to each DOF's coordinate.

**The PID** is what a hobbyist autopilot runs: a PID per DOF on the NED error, no model,
the output mapped to body axes, :math:`\tau = J^{-1}(\eta)F` (Fossen's
PythonVehicleSimulator, ``control.py``, ``DPpolePlacement6``, for Fossen 2021). Default
gains by his pole-placement rule per DOF from the controller's model
(:func:`pid_pole_placement`): :math:`k_p = M_{ii}\omega_n^2`, :math:`k_d = 2\zeta\omega_n
M_{ii} - d_{l,i}`, :math:`k_i = (\omega_n/10)k_p`.

The signals (``c`` runs over the coordinates ``x, y, z, phi, theta, psi``):

- inputs: the pose ``x ... psi``; the rates, body ``u, v, w, p, q, r`` (``velocity='body'``)
  or NED ``xdot ... psidot`` (``velocity='ned'``, from an observer; then
  :math:`\nu = J^{-1}\dot\eta`); the reference ``c_d``, ``cdot_d``, ``cddot_d``; and for the
  derivative surfaces (NTSMC2, ANTSMC2) the acceleration ``cddot``;
- outputs: the wrench ``tau_X ... tau_N``, the virtual accelerations ``a_c`` (the PID:
  its NED forces ``F_c``), then per DOF the design's ``s_c``, ``u_r_c``, ``e1_c``,
  ``e2_c`` (and ``h_hat_c``; LQR and PID: ``e1_c``, ``e2_c``);
- parameters: each DOF's gains ``<gain>_c`` (``k_x``, ``eta1_psi``, ...) and the
  controller's model ``<key>_hat`` (``m_hat``, ``Ma_u_hat``, ...).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from ...core import validation as V
from ...core.backend import SCALAR, load_jax
from ..block import Block
from ..controllers.baselines import lqr_controller, lqr_gain, lqr_law, pid_controller, pid_law
from ..controllers.fixed_time import ftsmc, ftsmc_law
from ..controllers.ntsmc import CONTROLLERS, ControllerDesign, controller, design_step
from .bluerov2 import BLUEROV2_PARAMETERS, MODEL_KEYS, check_vehicle_parameters
from .fossen import DOF_NAMES, euler_entries, mass_entries, remembered, traced
from .inverse_dynamics import body_velocity, computed_torque, ned_velocity

__all__ = [
    "COORDINATES",
    "VEHICLE_DESIGNS",
    "VehicleDesign",
    "pid_pole_placement",
    "vehicle_controller",
]

COORDINATES = ("x", "y", "z", "phi", "theta", "psi")
"""The pose coordinates in the order of :math:`\\eta`, as the signal names use them."""

VEHICLE_DESIGNS = ("ntsmc1", "ntsmc2", "antsmc1", "antsmc2", "ftsmc", "lqr", "pid")
"""The designs :func:`vehicle_controller` builds, by name."""

_BODY = ("u", "v", "w", "p", "q", "r")
_WRENCH = tuple(f"tau_{w}" for w in "XYZKMN")
_MODEL_FREE = {"a1_hat": 0.0, "a2_hat": 0.0, "b_hat": 1.0}  # the double integrator


@dataclass(frozen=True)
class VehicleDesign:
    """What a vehicle controller is (the ``design`` attribute of its block).

    Attributes
    ----------
    key : str
        One of :data:`VEHICLE_DESIGNS`.
    base : ControllerDesign or None
        The 1-DOF design's record (None for LQR and PID).
    gains : tuple of str
        The per-DOF gain names (the block's parameters are ``<gain>_<coordinate>``).
    outputs : tuple of str
        The per-DOF output roles after the law's output (``'s'``, ``'u_r'``, ``'e1'``, ...).
    velocity : {'body', 'ned'}
        Which rates the block reads.
    adaptive_weight : {'unit', 'thesis'}
        The weight :math:`|p|` of the adaptive designs.
    """

    key: str
    base: ControllerDesign | None
    gains: tuple
    outputs: tuple
    velocity: str
    adaptive_weight: str

    @property
    def law_output(self) -> str:
        """The per-DOF law's output: ``'a'`` (virtual acceleration), ``'F'`` (PID force)."""
        return "F" if self.key == "pid" else "a"

    @property
    def derivative(self) -> bool:
        """True when the design reads the acceleration (a derivative surface)."""
        return self.base is not None and self.base.surface == "derivative"

    def dof_gains(self, params: Mapping, coordinate: str) -> dict:
        """Return one DOF's gains, by the 1-DOF design's names, from a block's parameters.

        Parameters
        ----------
        params : mapping
            The block's parameters (``k_x``, ...).
        coordinate : str
            One of :data:`COORDINATES`.

        Returns
        -------
        dict
            ``{gain: value}``.
        """
        return {g: params[f"{g}_{coordinate}"] for g in self.gains}


def _one_dof_defaults(key: str) -> dict:
    """Return the 1-DOF design's default gains (the thesis's eq. 5.1 values for its four)."""
    if key in CONTROLLERS:
        p = dict(controller(key, warn=False).params)
    elif key == "ftsmc":
        p = dict(ftsmc().params)
    else:
        k = lqr_gain()
        return {"k_lqr1": float(k[0]), "k_lqr2": float(k[1])}
    return {g: v for g, v in p.items() if g not in _MODEL_FREE}


def pid_pole_placement(model: Mapping, omega: float = 1.0, zeta: float = 1.0) -> dict:
    r"""Return per-DOF PID gains by Fossen's pole-placement rule, from a vehicle model.

    :math:`k_{p,i} = M_{ii}\omega_n^2`, :math:`k_{d,i} = 2\zeta\omega_nM_{ii} - d_{l,i}`,
    :math:`k_{i,i} = (\omega_n/10)k_{p,i}` (Fossen's PythonVehicleSimulator, ``control.py``,
    ``DPpolePlacement6``, for Fossen 2021; :math:`M_{ii}` the diagonal of
    :math:`M = M_{RB} + M_A`, :math:`d_{l,i}` the linear damping). Where the vehicle's own
    damping exceeds :math:`2\zeta\omega_nM_{ii}` (the BlueROV2's pitch at
    :math:`\omega_n = 1`), :math:`k_{d,i} = 0`: the DOF is then more damped than asked.

    Parameters
    ----------
    model : mapping
        Vehicle parameters (:func:`rovctl.bluerov2_heavy`'s keys).
    omega : float, default 1
        Natural frequency :math:`\omega_n`, rad/s; > 0.
    zeta : float, default 1
        Relative damping :math:`\zeta`; > 0.

    Returns
    -------
    dict
        ``{'kp': [6 floats], 'ki': [...], 'kd': [...]}`` in the order of
        :data:`COORDINATES` (N/m, N/(m s), N s/m; N m per rad for the angles).

    Raises
    ------
    ValueError
        If ``omega`` or ``zeta`` is not > 0.

    Examples
    --------
    >>> import rovctl
    >>> g = pid_pole_placement(rovctl.bluerov2_heavy().params, omega=1.0)
    >>> round(g["kp"][0], 2), round(g["kd"][0], 2), round(g["ki"][0], 3)  # M_11 = 19.86
    (19.86, 26.02, 1.986)
    """
    w = V.positive("omega", omega)
    z = V.positive("zeta", zeta)
    mass = mass_entries({k: float(model[k]) for k in MODEL_KEYS})
    kp = [mass[i][i] * w * w for i in range(6)]
    kd = [
        max(2.0 * z * w * mass[i][i] - float(model[f"Dl_{d}"]), 0.0)
        for i, d in enumerate("uvwpqr")
    ]
    return {"kp": kp, "ki": [w / 10.0 * k for k in kp], "kd": kd}


def _check_one_dof(key: str, gains: Mapping, coordinate: str, warn: bool) -> None:
    """Validate one DOF's gains by building the 1-DOF design's block (its own checks)."""
    try:
        if key in CONTROLLERS:
            controller(key, **gains, **_MODEL_FREE, warn=warn)
        elif key == "ftsmc":
            ftsmc(**gains, **_MODEL_FREE)
        elif key == "lqr":
            lqr_controller([gains["k_lqr1"], gains["k_lqr2"]], **_MODEL_FREE)
        else:
            u_max = gains["u_max"]
            rest = {g: gains[g] for g in ("tau_d", "t_aw")}
            pid_controller(
                gains["kp"],
                gains["ki"],
                gains["kd"],
                u_max=None if u_max == np.inf else u_max,
                **rest,
            )
    except ValueError as exc:
        dof = DOF_NAMES[COORDINATES.index(coordinate)]
        raise ValueError(f"gains of {coordinate} ({dof}): {exc}") from None


def _per_dof(name: str, value, n: int = 6) -> list:
    """Return one value per DOF: a scalar repeated, or the 6 values given."""
    if isinstance(value, str) or not isinstance(value, Sequence | np.ndarray):
        return [value] * n
    vals = list(value)
    if len(vals) != n:
        raise ValueError(
            f"{name} must be a number or {n} values (one per DOF: {', '.join(COORDINATES)}), "
            f"got {len(vals)}"
        )
    return vals


def _model_params(model, model_params) -> dict:
    if isinstance(model, str):
        V.one_of("model", model, list(BLUEROV2_PARAMETERS))
        base = dict(BLUEROV2_PARAMETERS[model])
    elif isinstance(model, Mapping):
        missing = [k for k in MODEL_KEYS if k not in model]
        if missing:
            raise ValueError(f"model lacks the vehicle parameters {missing}")
        base = {k: model[k] for k in MODEL_KEYS}
    else:
        raise ValueError(
            f"model must be a parameter-set name {sorted(BLUEROV2_PARAMETERS)} or a mapping "
            f"of vehicle parameters, got {model!r}"
        )
    if model_params:
        V.known_keys("model_params", model_params, MODEL_KEYS)
        base.update(model_params)
    return {f"{k}_hat": v for k, v in base.items()}


def _signals(d: VehicleDesign) -> tuple[list, list, list]:
    """Input, output and per-DOF state names of a design's block."""
    rates = list(_BODY) if d.velocity == "body" else [f"{c}dot" for c in COORDINATES]
    ref = [f"{c}{s}_d" for s in ("", "dot", "ddot") for c in COORDINATES]
    inputs = list(COORDINATES) + rates + ref
    if d.derivative:
        inputs += [f"{c}ddot" for c in COORDINATES]
    outputs = list(_WRENCH) + [f"{d.law_output}_{c}" for c in COORDINATES]
    outputs += [f"{r}_{c}" for r in d.outputs for c in COORDINATES]
    if d.base is not None:
        states = ["z1", "z2"] if d.base.surface == "integral" else ["u_r"]
        states += ["h_hat"] if d.base.adaptive else []
    else:
        states = ["z_i", "z_f"] if d.key == "pid" else []
    return inputs, outputs, states


def _law(d: VehicleDesign) -> Callable:
    """Return the per-DOF kernel ``law(x, u, p, m) -> (dx, y)``: the 1-DOF design's."""
    if d.base is not None:
        weight = (lambda theta, q, qdot, m: 1.0) if d.adaptive_weight == "unit" else None
        return lambda x, u, p, m: design_step(d.base, x, u, p, m, weight)
    if d.key == "ftsmc":
        return lambda x, u, p, m: ([], ftsmc_law(u, p, m))
    if d.key == "lqr":
        return lambda x, u, p, m: ([], lqr_law(u, p, m))
    return pid_law


def vehicle_controller(
    design: str,
    *,
    model: str | Mapping[str, float] = "von_benzon_2022",
    model_params: Mapping[str, float] | None = None,
    gains: Mapping[str, float | Sequence[float]] | None = None,
    velocity: str = "body",
    adaptive_weight: str = "unit",
    h_hat0: float | Sequence[float] | None = None,
    pid_omega: float = 1.0,
    warn: bool = True,
    name: str = "controller",
) -> Block:
    r"""Create a 6-DOF controller: computed torque, then a 1-DOF design on each DOF's error.

    See :mod:`rovctl.blocks.vehicles.control` for the law, the signals and the designs;
    :mod:`rovctl.blocks.vehicles.inverse_dynamics` for the computed torque, the lumped
    disturbance and the pitch singularity (:math:`J^{-1}` does not exist at
    :math:`\theta = \pm 90^\circ`).

    Parameters
    ----------
    design : {'ntsmc1', 'ntsmc2', 'antsmc1', 'antsmc2', 'ftsmc', 'lqr', 'pid'}
        The per-DOF law (case-insensitive): the thesis's four (Theorems 1-4, eqs.
        3.6-3.7, 3.16-3.17, 3.28-3.30, 3.46-3.48), FTSMC, feedback linearisation with
        LQR gains, or a model-free PID per DOF.
    model : str or mapping, default 'von_benzon_2022'
        The controller's model of the vehicle: a parameter-set name
        (:data:`rovctl.blocks.vehicles.BLUEROV2_PARAMETERS`) or a mapping holding every
        key of :data:`rovctl.blocks.vehicles.bluerov2.MODEL_KEYS` (e.g. a plant's
        ``params``; other keys are ignored). It may differ from the vehicle's.
    model_params : mapping, optional
        Overrides of `model`'s values (``{'m': 15.0}``): the model error to study.
    gains : mapping, optional
        Per-DOF gains by the 1-DOF design's names, each a number (every DOF) or 6 values
        (``x, y, z, phi, theta, psi``): ``k``, ``beta``, ``alpha1`` ... ``alpha4``,
        ``eta1`` / ``eta2`` or ``r`` (thesis designs, :func:`rovctl.controller`); ``l1``,
        ``l2``, ``p1``, ``q1``, ``k1``, ``k2``, ``p2``, ``q2``, ``eta`` (:func:`rovctl.ftsmc`);
        ``k_lqr1``, ``k_lqr2`` (:func:`rovctl.blocks.lqr_controller`; default
        :func:`rovctl.blocks.controllers.baselines.lqr_gain` ``()`` by :func:`control.lqr`);
        ``kp``, ``ki``, ``kd``, ``tau_d``, ``u_max``, ``t_aw``
        (:func:`rovctl.blocks.pid_controller`; default :func:`pid_pole_placement`). Units
        are the DOF's (m or rad, s). Defaults: the 1-DOF design's (the thesis's eq. 5.1).
    velocity : {'body', 'ned'}, default 'body'
        The rate inputs: the body velocities (a velocity sensor) or NED rates
        :math:`\dot\eta` (an observer's estimate).
    adaptive_weight : {'unit', 'thesis'}, default 'unit'
        ANTSMC1/2's weight :math:`|p|` (module text).
    h_hat0 : float or sequence of 6 floats, optional
        ANTSMC1/2's initial adaptive gain per DOF (default the 1-DOF design's: 1, 10).
    pid_omega : float, default 1
        The PID's pole-placement frequency, rad/s, for its default gains (PID only).
    warn : bool, default True
        Warn (:class:`rovctl.TheoremConditionWarning`) for gains outside a theorem's
        hypotheses, as the 1-DOF designs do.
    name : str, default 'controller'
        System name.

    Returns
    -------
    Block
        A :class:`control.NonlinearIOSystem`; every gain and model value is a parameter.

    Raises
    ------
    ValueError
        For an unknown design, option or gain; a gain outside its 1-DOF range (the
        message names the DOF and the gain); gains or ``h_hat0`` not of 1 or 6 values; a
        model with a mass, inertia, weight or buoyancy not > 0, or a negative added mass
        or damping.

    Examples
    --------
    At rest on the reference the law commands no acceleration; the wrench holds the
    vehicle's net weight:

    >>> import rovctl
    >>> from rovctl.blocks.vehicles import vehicle_controller
    >>> c = vehicle_controller("lqr")
    >>> y = c.output(0.0, [], [0.0] * 30)
    >>> [round(float(v), 4) + 0.0 for v in y[:6]]
    [0.0, 0.0, -0.982, 0.0, 0.0, 0.0]
    """
    key = V.one_of("design", str(design).lower(), list(VEHICLE_DESIGNS))
    V.one_of("velocity", velocity, ["body", "ned"])
    V.one_of("adaptive_weight", adaptive_weight, ["unit", "thesis"])
    model_p = _model_params(model, model_params)
    check_vehicle_parameters(model_p, 0, "_hat")
    base = CONTROLLERS.get(key)
    if key == "pid":
        pid = pid_pole_placement({k[:-4]: v for k, v in model_p.items()}, pid_omega)
        defaults = {"kp": pid["kp"], "ki": pid["ki"], "kd": pid["kd"]}
        defaults |= {"tau_d": 0.01, "u_max": np.inf, "t_aw": 0.5}
    else:
        defaults = _one_dof_defaults(key)
    given = dict(gains or {})
    unknown = sorted(set(given) - set(defaults))
    if unknown:
        raise ValueError(
            f"gains {unknown} are not gains of {key}; its gains are {sorted(defaults)}"
        )
    per = {g: _per_dof(f"gains[{g!r}]", given.get(g, v)) for g, v in defaults.items()}
    if key in ("lqr", "pid"):
        outs = ("e1", "e2")
    else:
        outs = ("s", "u_r", "e1", "e2") + (
            ("h_hat",) if base is not None and base.adaptive else ()
        )
    d = VehicleDesign(key, base, tuple(defaults), outs, velocity, adaptive_weight)
    params = dict(model_p)
    for g, vals in per.items():
        params |= {f"{g}_{c}": vals[i] for i, c in enumerate(COORDINATES)}

    def validate(p, warn=warn):
        check_vehicle_parameters(p, 0, "_hat")
        for c in COORDINATES:
            _check_one_dof(key, d.dof_gains(p, c), c, warn)

    validate(params)
    params = {k: float(v) for k, v in params.items()}
    inputs, outputs, dof_states = _signals(d)
    states = [f"{s}_{c}" for c in COORDINATES for s in dof_states]
    x0 = [0.0] * len(states)
    if base is not None and base.adaptive:
        default_h = 1.0 if base.surface == "integral" else 10.0
        h0 = _per_dof("h_hat0", default_h if h_hat0 is None else h_hat0)
        for i, c in enumerate(COORDINATES):
            x0[states.index(f"h_hat_{c}")] = V.nonnegative(f"h_hat0[{i}]", h0[i])
    elif h_hat0 is not None:
        raise ValueError(f"h_hat0 is a parameter of the adaptive designs only, not of {key}")
    step = _kernel(d, len(dof_states))
    depends = _depends(d, inputs, outputs)
    return Block(
        None,
        None,
        params=params,
        inputs=inputs,
        outputs=outputs,
        states=states,
        name=name,
        initial_state=x0,
        validator=validate,
        depends=depends,
        step=step,
        design=d,
    )


class _Derived:
    """What a kernel computes from its parameters alone, once per parameter set.

    ``build(values) -> object`` from the values of ``keys``; the last result is kept and
    returned while the values stay the same (a per-run array by identity, as
    :class:`rovctl.blocks.vehicles.fossen.MassInverse` does).
    """

    def __init__(self, keys: Sequence[str], build: Callable) -> None:
        self.keys = tuple(keys)
        self.build = build
        self._entry: tuple | None = None

    def __call__(self, p: Mapping, m):
        """Return ``build`` of the values of ``p`` (remembered, but not while traced)."""
        values = tuple([p[k] for k in self.keys])
        if remembered(self._entry, values):
            return self._entry[1]
        out = self.build(values)
        if not traced(m):
            self._entry = (values, out)
        return out


def _stacking(m: SimpleNamespace) -> tuple:
    """Return ``(stack, rows)``: how the six DOFs of a batch run as one evaluation of the law.

    The six per-DOF signals are stacked into one array (shape ``(6, n_runs)``; a JAX
    array when compiled) and the 1-DOF law, whose equations are elementwise, is evaluated
    once on it: the same numbers as six calls, with a sixth of the array operations.
    ``rows`` splits a result back into six signals.
    """
    xp = load_jax()[1] if traced(m) else np

    def stack(vals):
        out = xp.stack(xp.broadcast_arrays(*vals))
        return out if out.ndim > 1 else out[:, None]

    return stack, list


def _kernel(d: VehicleDesign, ns: int) -> Callable:
    """Return the block's ``step(t, x, u, p, m) -> (dx, y)``."""
    law = _law(d)
    fixed = {} if d.key == "pid" else dict(_MODEL_FREE)
    body = d.velocity == "body"
    accel = d.derivative
    gain_keys = [f"{g}_{c}" for c in COORDINATES for g in d.gains]
    ng = len(d.gains)

    def stacked_gains(stack):
        def one(vals):  # a gain equal on every DOF stays a number (NumPy's fast paths)
            same = all(isinstance(v, int | float) and v == vals[0] for v in vals)
            return float(vals[0]) if same else stack(vals)

        def build(values):
            return {
                g: one([values[ng * i + j] for i in range(6)]) for j, g in enumerate(d.gains)
            } | fixed

        return build

    def model(values):
        hat = dict(zip(MODEL_KEYS, values, strict=True))
        return hat, mass_entries(hat)

    def gains(values):
        return [
            {**dict(zip(d.gains, values[ng * i : ng * (i + 1)], strict=True)), **fixed}
            for i in range(6)
        ]

    scalar_gains = _Derived(gain_keys, gains)
    batch_gains = {}  # per backend: NumPy's and the compiled engine's stacks differ
    vehicle = _Derived([f"{k}_hat" for k in MODEL_KEYS], model)

    def stacked_step(x, u, eta, eta_dot, p, m):
        stack, rows = _stacking(m)
        mode = "jax" if traced(m) else "numpy"
        if mode not in batch_gains:
            batch_gains[mode] = _Derived(gain_keys, stacked_gains(stack))
        ui = [stack(eta), stack(eta_dot), stack(u[12:18]), stack(u[18:24]), stack(u[24:30])]
        if accel:
            ui.append(stack(u[30:36]))
        shape = ui[0].shape  # the pose is a state: as wide as the batch
        xp = load_jax()[1] if traced(m) else np
        ui = [v if v.shape == shape else xp.broadcast_to(v, shape) for v in ui]
        xi = [stack([x[ns * i + k] for i in range(6)]) for k in range(ns)]
        dxs, ys = law(xi, ui, batch_gains[mode](p, m), m)
        dxr = [rows(v) for v in dxs]
        dx = [dxr[k][i] for i in range(6) for k in range(ns)]
        return dx, rows(ys[0]), [rows(v) for v in ys[1:]]

    def step(t, x, u, p, m):
        eta = u[0:6]
        rot, rates = euler_entries(eta[3], eta[4], eta[5], m)
        if body:
            nu = u[6:12]
            eta_dot = ned_velocity(rot, rates, nu)
        else:
            eta_dot = u[6:12]
            nu = body_velocity(rot, eta[3], eta[4], eta_dot, m)
        if m is SCALAR:  # one run: six calls on floats (faster than arrays of 6)
            per_dof = scalar_gains(p, m)
            dx, law_out, rest = [], [], []
            for i in range(6):
                ui = [eta[i], eta_dot[i], u[12 + i], u[18 + i], u[24 + i]]
                if accel:
                    ui.append(u[30 + i])
                dxi, yi = law(x[ns * i : ns * (i + 1)], ui, per_dof[i], m)
                dx += dxi
                law_out.append(yi[0])
                rest.append(yi[1:])
            rest = [[rest[i][j] for i in range(6)] for j in range(len(d.outputs))]
        else:
            dx, law_out, rest = stacked_step(x, u, eta, eta_dot, p, m)
        if d.key == "pid":
            tau = body_velocity(rot, eta[3], eta[4], law_out, m)  # tau = J^-1 F
        else:
            hat, mass = vehicle(p, m)
            tau = computed_torque(hat, eta, nu, law_out, m, mass, (rot, rates))
        y = tau + law_out
        for r in rest:
            y += r
        return dx, y

    return step


def _depends(d: VehicleDesign, inputs: list, outputs: list) -> dict:
    """Which inputs each output reads (the acceleration only reaches ``s`` and ``u_r``)."""
    base = tuple(inputs[:30])
    dep = {y: base for y in outputs}
    for c in COORDINATES:
        if f"s_{c}" in dep:
            dep[f"s_{c}"] = tuple(inputs)
        if d.base is not None and d.base.surface == "derivative":
            dep[f"u_r_{c}"] = ()
        if f"h_hat_{c}" in dep:
            dep[f"h_hat_{c}"] = ()
    return dep
