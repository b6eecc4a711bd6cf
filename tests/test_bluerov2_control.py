"""The thesis's designs and observer on the 6-DOF BlueROV2 Heavy (issue 21, part 2).

Expected values come from independent constructions in the tests (NumPy matrices, finite
differences, the 1-DOF double-integrator loops of rovctl's own 1-DOF blocks, the
closed form of the lumped disturbance derived in the module text), from hand derivation,
or from the bounds' formulas; never from a run of the code under test.

Tolerances: rounding (1e-12 relative), or for two integrations of one ODE in different
coordinates the fixed-step RK4 error (stated where used).
"""

import doctest
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

import rovctl
from rovctl.analysis import vehicle_bounds
from rovctl.blocks import (
    Block,
    controller,
    double_integrator_chain,
    ftsmc,
    lqr_controller,
    super_twisting_observer,
    thesis_observer,
    tracking_loop,
)
from rovctl.blocks.loops import assemble_by_name
from rovctl.blocks.vehicles import (
    COORDINATES,
    VON_BENZON_2022,
    ThrusterAllocation,
    bluerov2_heavy,
    computed_torque,
    coriolis_matrices,
    damping_matrix,
    kinematics_matrix,
    lumped_disturbance,
    mass_matrix,
    pid_pole_placement,
    restoring_forces,
    vehicle_controller,
    vehicle_loop,
    vehicle_observer,
    vehicle_reference,
)
from rovctl.blocks.vehicles.fossen import euler_entries
from rovctl.blocks.vehicles.inverse_dynamics import body_velocity, kinematics_rate_term
from rovctl.core.backend import SCALAR
from rovctl.engine.plan import probe_feedthrough

MODEL_BASED = ("ntsmc1", "ntsmc2", "antsmc1", "antsmc2", "ftsmc", "lqr")


def _random_state(rng, pitch_max=1.2):
    eta = rng.uniform(-1.0, 1.0, 6)
    eta[4] = rng.uniform(-pitch_max, pitch_max)
    return eta, rng.normal(scale=0.5, size=6)


def _j_dot_nu_by_differences(eta, nu, h=1e-6):
    """(d/dt J(eta(t))) nu along eta' = J nu, by a central difference of kinematics_matrix."""
    eta_dot = kinematics_matrix(*eta[3:]) @ nu
    jp = kinematics_matrix(*(eta + h * eta_dot)[3:])
    jm = kinematics_matrix(*(eta - h * eta_dot)[3:])
    return (jp - jm) @ nu / (2.0 * h)


def _n(params, eta, nu):
    """C(nu) nu + D(nu) nu + g(eta) from the matrix functions (products on unit vectors)."""
    crb, ca = coriolis_matrices(params, nu)
    return (crb + ca + damping_matrix(params, nu)) @ nu + restoring_forces(params, *eta[3:5])


# --- kinematics and the computed torque ---------------------------------------------------


def test_inverse_kinematics_and_j_dot_against_independent_constructions():
    rng = np.random.default_rng(1)
    for _ in range(20):
        eta, nu = _random_state(rng)
        rot, rates = euler_entries(*eta[3:], SCALAR)
        w = rng.normal(size=6)
        # J^-1 w: J from kinematics_matrix times the result gives w back
        back = kinematics_matrix(*eta[3:]) @ body_velocity(rot, eta[3], eta[4], list(w), SCALAR)
        np.testing.assert_allclose(back, w, rtol=1e-12, atol=1e-12)
        # J-dot nu: the hand-derived entries against a central difference (error h^2 ~ 1e-12)
        got = kinematics_rate_term(rot, rates, eta[4], list(nu), SCALAR)
        np.testing.assert_allclose(got, _j_dot_nu_by_differences(eta, nu), atol=1e-7)


def test_computed_torque_makes_the_vehicle_a_double_integrator():
    # With the vehicle's own model and no current, eta'' = a: the wrench fed to the NumPy
    # model M nu' = tau - C nu - D nu - g, mapped by J and J-dot, returns a.
    p = {**VON_BENZON_2022, "xg": 0.01, "zg": 0.02}
    m6 = mass_matrix(p)
    rng = np.random.default_rng(2)
    for _ in range(20):
        eta, nu = _random_state(rng)
        a = rng.normal(size=6)
        tau = np.array(computed_torque(p, list(eta), list(nu), list(a), SCALAR))
        nu_dot = np.linalg.solve(m6, tau - _n(p, eta, nu))
        eta_dd = kinematics_matrix(*eta[3:]) @ nu_dot + _j_dot_nu_by_differences(eta, nu)
        np.testing.assert_allclose(eta_dd, a, atol=1e-7)


def test_lumped_disturbance_is_the_derived_closed_form():
    # d = J (M^-1 M_hat - I) J^-1 (a - J-dot nu) + J M^-1 (n_hat(nu) - n(nu_r)) + J nu_c'
    # (module text of rovctl.blocks.vehicles.inverse_dynamics), evaluated with matrices.
    p = dict(VON_BENZON_2022)
    model = {**p, "m": 11.0, "Ma_u": 4.0, "Dq_v": 150.0, "Dl_w": 20.0, "B": p["W"] + 2.0}
    rng = np.random.default_rng(3)
    for _ in range(10):
        eta, nu = _random_state(rng)
        a = rng.normal(size=6)
        vc = rng.normal(scale=0.3, size=3)
        j = kinematics_matrix(*eta[3:])
        jinv = np.linalg.inv(j)
        m, m_hat = mass_matrix(p), mass_matrix(model)
        nu_c = np.concatenate([j[:3, :3].T @ vc, np.zeros(3)])
        nu_c_dot = np.concatenate([-np.cross(nu[3:], nu_c[:3]), np.zeros(3)])
        jdn = _j_dot_nu_by_differences(eta, nu)
        expected = (
            j @ (np.linalg.solve(m, m_hat) - np.eye(6)) @ jinv @ (a - jdn)
            + j @ np.linalg.solve(m, _n(model, eta, nu) - _n(p, eta, nu - nu_c))
            + j @ nu_c_dot
        )
        got = lumped_disturbance(p, model, list(eta), list(nu), list(a), SCALAR, list(vc))
        np.testing.assert_allclose(got, expected, atol=1e-6)
    # a right model and no current: zero to rounding
    eta, nu = _random_state(rng)
    d = lumped_disturbance(p, p, list(eta), list(nu), [0.3] * 6, SCALAR)
    np.testing.assert_allclose(d, 0.0, atol=1e-12)


# --- each DOF follows the 1-DOF error dynamics -----------------------------------------------

_C = np.array([0.2, -0.1, 0.3, 0.05, -0.1, 0.4])  # reference: C + A sin(W t) per DOF
_A = np.array([0.5, 0.3, 0.2, 0.1, 0.15, 0.3])
_W = np.array([0.5, 0.7, 0.9, 1.1, 1.3, 0.6])
_E0 = np.array([0.8, -0.7, 0.6, 0.5, -0.6, 0.7])  # initial errors; s0 = e1 + e2 >= 1.2
_V0 = np.array([0.6, -0.6, 0.7, 0.8, -0.7, 0.6])


def _sine_reference_1dof():
    names = ["theta_d", "q_d", "qdot_d"]

    def output(t, x, u, p, m):
        c, a, w = p["rc"], p["ra"], p["rw"]
        return [c + a * m.sin(w * t), a * w * m.cos(w * t), -a * w * w * m.sin(w * t)]

    params = {"rc": 0.0, "ra": 0.0, "rw": 1.0}
    return Block(
        None,
        output,
        params=params,
        inputs=[],
        outputs=names,
        states=[],
        name="reference",
        depends={y: () for y in names},
    )


def _one_dof_block(design):
    model = {"a1_hat": 0.0, "a2_hat": 0.0, "b_hat": 1.0}  # the double integrator
    if design == "ftsmc":
        return ftsmc(**model, k1=0.3, k2=0.3, eta=0.1)
    if design == "lqr":
        return lqr_controller(**model)
    h0 = {"h_hat0": 1.0} if design.startswith("antsmc") else {}
    return controller(design, **model, **h0, warn=False)


@pytest.mark.parametrize("design", MODEL_BASED)
def test_each_dof_follows_the_one_dof_error_dynamics(design, quiet):
    # A right model, no current: computed torque leaves eta'' = a, so each DOF's e1(t)
    # is the 1-DOF design's on the double integrator x'' = u (the independent path: the
    # 1-DOF blocks on double_integrator_chain, a batch of six runs, one per DOF). The two
    # integrate one ODE in different coordinates ((eta, nu) against (x, x')): RK4 at
    # 4 ms differs by O(h^4), below 1e-8 over 0.5 s. Both stay in the reaching phase
    # (s0 >= 1.2, gains such that s does not reach 0 within 0.5 s): on the surface a
    # discontinuous law amplifies rounding (sig^beta with beta < 1 is not Lipschitz at 0)
    # and two integrations chatter differently at the level of h^2 (measured up to 2e-5
    # at 2 ms for ANTSMC2), so e1(t) is compared where it is a well-posed quantity. The
    # thesis's own gains (alpha = 0.6) are outside Theorem 1's range: `quiet`.
    kw = {"adaptive_weight": "thesis", "h_hat0": 1.0} if design.startswith("antsmc") else {}
    gains = {"k1": 0.3, "k2": 0.3, "eta": 0.1} if design == "ftsmc" else {}
    ctrl = vehicle_controller(design, gains=gains, warn=False, **kw)
    ref = vehicle_reference(
        trajectory=lambda t: _C + _A * np.sin(_W * t),
        rate=lambda t: _A * _W * np.cos(_W * t),
        acceleration=lambda t: -_A * _W * _W * np.sin(_W * t),
    )
    loop = vehicle_loop(ctrl, reference=ref)
    eta0, eta_dot0 = _C + _E0, _A * _W + _V0
    rot, _ = euler_entries(*eta0[3:], SCALAR)
    nu0 = body_velocity(rot, eta0[3], eta0[4], list(eta_dot0), SCALAR)
    x0 = {f"vehicle_{c}": eta0[i] for i, c in enumerate(COORDINATES)}
    x0 |= {f"vehicle_{b}": nu0[i] for i, b in enumerate("uvwpqr")}
    x1 = {"plant_x[0]": eta0, "plant_v[0]": eta_dot0}
    if ctrl.design.derivative:  # s = u_r + d: start off the surface
        ur0 = 1.3 * np.sign(_E0)
        x0 |= {f"controller_u_r_{c}": ur0[i] for i, c in enumerate(COORDINATES)}
        x1["controller_u_r"] = ur0
    res = rovctl.simulate(loop, 0.5, dt=4e-3, x0=x0)
    labels = list(res.output_labels)
    e_vehicle = np.array([res.outputs[labels.index(f"e1_{c}")] for c in COORDINATES])
    s_vehicle = [res.outputs[labels.index(f"s_{c}")] for c in COORDINATES if f"s_{c}" in labels]
    assert all(np.all(np.abs(s) > 0.05) for s in s_vehicle)  # the reaching phase throughout

    chain = double_integrator_chain(
        lambda x, v, m: [0.0],
        lambda x, m: [1.0],
        1,
        inputs=["u", "d"],
        outputs=["theta", "q", "qdot"],
    )
    loop1 = tracking_loop(_one_dof_block(design), chain, _sine_reference_1dof())
    params = {"rc": _C, "ra": _A, "rw": _W}
    for g in ctrl.design.gains:
        params[f"controller.{g}"] = np.array([ctrl.params[f"{g}_{c}"] for c in COORDINATES])
    one = rovctl.simulate_batch(loop1, 0.5, dt=4e-3, x0=x1, params=params, outputs=["e1"])
    e_one = np.asarray(one.outputs)[:, 0, :]
    np.testing.assert_allclose(e_vehicle, e_one, rtol=0.0, atol=1e-8)
    assert np.abs(e_vehicle[:, 0] - _E0).max() < 1e-12


def test_the_unit_adaptive_weight_by_hand():
    # ANTSMC1, weight |p| = 1: u_r = -sgn(s) h_hat, h_hat' = r |s| (eqs. 3.29-3.30)
    ctrl = vehicle_controller("antsmc1", h_hat0=2.0, warn=False)
    u = [0.0] * 30
    u[0] = 0.5  # x = 0.5 on a reference at 0: e1 = 0.5, e2 = 0, s = 0.5 (z = 0)
    dx, y = ctrl.kernel_step(0.0, list(ctrl.initial_state), u, dict(ctrl.params), SCALAR)
    names = list(ctrl.output_labels)
    assert y[names.index("u_r_x")] == -2.0
    assert dx[ctrl.state_labels.index("h_hat_x")] == pytest.approx(0.5 * 0.5, rel=1e-15)
    # the other DOFs sit on their reference: s = 0, no switching, no adaptation
    assert y[names.index("u_r_y")] == 0.0


# --- FTSMC: fixed time from several poses --------------------------------------------------


@pytest.mark.parametrize(
    "pose",
    [
        [1.0, -1.0, 0.5, 0.3, -0.4, math.radians(30.0)],  # the station-keeping offset
        [-2.0, 1.5, -1.0, -0.5, 0.6, -1.5],
        [0.05, 0.1, 2.5, 0.6, 0.2, 3.0],
    ],
)
def test_ftsmc_settles_each_dof_within_its_fixed_time_bound(pose):
    # Right model, no current: d = 0 <= eta, the hypotheses of both fixed-time stages hold
    # and T_max = pi/2 + 2.870 = 4.44 s (rovctl.ftsmc's Notes) bounds the settling of every
    # DOF from every pose; measured with a 1e-2 band.
    ctrl = vehicle_controller("ftsmc")
    x0 = {f"vehicle_{c}": v for c, v in zip(COORDINATES, pose, strict=True)}
    res = rovctl.simulate(vehicle_loop(ctrl), 2.5, dt=1e-2, x0=x0)
    report = vehicle_bounds(res, ctrl.design, ctrl.params, tol=1e-2)
    for r in report:
        t_max = r.bounds["T_max"]
        assert t_max.applicable and t_max.value == pytest.approx(math.pi / 2 + 2.870, abs=1e-3)
        assert r.d_sup < 1e-9
        assert r.settling < 2.5 and r.holds() == {
            "T_s": True,
            "T_r": True,
            "T": True,
            "T_max": True,
        }


# --- the observer with n = 6 -------------------------------------------------------------------


def _feedback(n, xs, vs, us, k):
    """u_i = -k^2 x_i - 2k v_i: each chain a critically damped oscillator (true velocity)."""

    def output(t, x, u, p, m):
        return [-k * k * u[i] - 2.0 * k * u[n + i] for i in range(n)]

    return Block(
        None,
        output,
        params={},
        inputs=xs + vs,
        outputs=us,
        states=[],
        name="input",
        depends={y: tuple(xs + vs) for y in us},
    )


@pytest.mark.parametrize("kind", ["thesis", "super_twisting"])
def test_six_dof_observer_matches_the_one_dof_observer_per_chain(kind):
    # Six decoupled chains x'' = u (f = 0, g = 1), u = -x - 2 x' (critically damped). The
    # super-twisting observer is per DOF; the thesis observer's h couples the chains through
    # ||v_hat|| and n, so there one chain moves per run (the others stay at 0 with exact
    # estimates, sgn(0) = 0): it then equals the 1-DOF observer with n = 6 in eq. 4.9.
    cs = list(COORDINATES)
    xs, vs, us = cs, [f"{c}dot" for c in cs], [f"a_{c}" for c in cs]
    chain6 = double_integrator_chain(
        lambda x, v, m: [0.0] * 6,
        lambda x, m: [1.0] * 6,
        6,
        inputs=us + [f"d_{c}" for c in cs],
        outputs=xs + vs + [f"{c}ddot" for c in cs],
        states=xs + vs,
    )
    # super-twisting: gains that satisfy Davila et al.'s condition (k1 > 2 (k2 + f+) = 5)
    gains = {"f_plus": 1.0, "k1": 6.0, "k2": 1.5} if kind == "super_twisting" else {}
    obs6 = vehicle_observer(kind, **gains)
    loop6 = assemble_by_name(
        [chain6, _feedback(6, xs, vs, us, 1.0), obs6], None, None, [chain6, obs6], "loop6"
    )
    x_start, v_start = 1.0 + 0.2 * np.arange(6), -0.8 + 0.08 * np.arange(6)
    only = np.eye(6) if kind == "thesis" else np.ones((6, 6))  # run i: chains moving
    x0 = {f"plant_{c}": only[:, i] * x_start[i] for i, c in enumerate(cs)}
    x0 |= {f"plant_{c}dot": only[:, i] * v_start[i] for i, c in enumerate(cs)}
    keep = [f"{c}dot_hat" for c in cs] + vs + [f"{c}_hat" for c in cs] + xs
    dt = 5e-3
    six = np.asarray(rovctl.simulate_batch(loop6, 3.0, dt=dt, x0=x0, outputs=keep).outputs)

    chain1 = double_integrator_chain(
        lambda x, v, m: [0.0],
        lambda x, m: [1.0],
        1,
        inputs=["u", "d"],
        outputs=["theta", "q", "qdot"],
        states=["theta", "q"],
    )
    f0, g1 = (lambda x, v, m: [0.0]), (lambda x, m: [1.0])
    if kind == "thesis":
        with pytest.warns(rovctl.TheoremConditionWarning, match="obs_n = 6"):
            obs1 = thesis_observer(f0, g1, 1, n_formula=6, theta2=0.0)
    else:
        obs1 = super_twisting_observer(f0, g1, 1, **gains)
    loop1 = assemble_by_name(
        [chain1, _feedback(1, ["theta"], ["q"], ["u"], 1.0), obs1],
        None,
        None,
        [chain1, obs1],
        "loop1",
    )
    x1 = {"plant_theta": x_start, "plant_q": v_start}
    one = np.asarray(rovctl.simulate_batch(loop1, 3.0, dt=dt, x0=x1, outputs=["q_hat"]).outputs)
    last = slice(-200, None)  # the last second
    for i in range(6):
        np.testing.assert_allclose(six[i, i], one[i, 0], rtol=1e-12, atol=1e-12)
        v_err = np.abs(six[i, i] - six[i, 6 + i])
        x_err = np.abs(six[i, 12 + i] - six[i, 18 + i])
        assert v_err[0] == pytest.approx(abs(v_start[i]), rel=1e-12)  # v_hat(0) = 0
        if kind == "super_twisting":
            # finite-time convergence to the discrete floor of order k2 dt (Levant 2003)
            assert v_err[last].max() < 4.0 * gains["k2"] * dt
        else:
            # x_hat slides onto x within the band of its switching gain h dt, with eq. 4.9's
            # h = gamma + eta4 kappa + eta2 w^alpha + eta3 w^beta / n^beta, w = ||v_hat|| +
            # kappa <= 12 (theta = 0): 0.15 + 12.1 + 12^0.9 + 2^1.3
            h_max = 0.15 + 1.1 * 11.0 + 12.0**0.9 + (12.0 / 6.0) ** 1.3
            assert x_err[last].max() < h_max * dt


def test_output_feedback_station_keeping_without_a_velocity_sensor():
    # The controller reads the super-twisting observer's eta-dot estimate (velocity='ned')
    # and converts it to nu_hat = J^-1 eta-dot_hat; the vehicle starts moving, the observer
    # at rest. The estimation error enters a 1e-2 band within 0.25 s and the pose settles.
    pose = [1.0, -1.0, 0.5, 0.3, -0.4, math.radians(30.0)]
    ctrl = vehicle_controller("lqr", velocity="ned")
    # Levant's gains (1.5 sqrt(f+), 1.1 f+) violate Davila et al.'s sufficient condition
    with pytest.warns(rovctl.TheoremConditionWarning, match="sufficient condition"):
        obs = vehicle_observer("super_twisting", xhat0=pose, f_plus=5.0)
    loop = vehicle_loop(ctrl, observer=obs)
    nu0 = [0.3, -0.2, 0.2, 0.3, -0.2, 0.25]
    x0 = {f"vehicle_{c}": v for c, v in zip(COORDINATES, pose, strict=True)}
    x0 |= {f"vehicle_{b}": v for b, v in zip("uvwpqr", nu0, strict=True)}
    res = rovctl.simulate(loop, 2.5, dt=2e-3, x0=x0)
    labels = list(res.output_labels)
    y = {n: res.outputs[i] for i, n in enumerate(labels)}
    err = []
    for k in range(res.time.size):
        eta = [y[c][k] for c in COORDINATES]
        eta_dot = kinematics_matrix(*eta[3:]) @ [y[b][k] for b in "uvwpqr"]
        err.append(np.abs(eta_dot - [y[f"{c}dot_hat"][k] for c in COORDINATES]))
    err = np.array(err)
    assert err[0].max() > 0.2
    assert err[res.time >= 0.25].max() < 1e-2
    assert max(abs(y[f"e1_{c}"][-1]) for c in COORDINATES) < 1e-2


@pytest.mark.parametrize("design", ["ntsmc2", "antsmc2"])
def test_derivative_designs_in_output_feedback_read_levant_differentiators(design):
    # Output feedback: no velocity and no acceleration sensor. The plant has no
    # acceleration outputs at all, so the loop can only be built when eta'' comes from
    # the six Levant differentiators of the observer's eta-dot estimate.
    plant = bluerov2_heavy(x0=[0.2, 0.0, 0.0, 0.0, 0.0, 0.1] + [0.0] * 6)
    ctrl = vehicle_controller(design, velocity="ned", warn=False)
    with pytest.warns(rovctl.TheoremConditionWarning):
        obs = vehicle_observer("super_twisting", f_plus=5.0, xhat0=[0.2, 0, 0, 0, 0, 0.1])
    with pytest.raises(ValueError, match="xddot"):
        vehicle_loop(ctrl, plant=plant, observer=obs, acceleration="plant")
    with pytest.raises(ValueError, match="observer"):
        vehicle_loop(vehicle_controller(design, warn=False), acceleration="levant")
    loop = vehicle_loop(ctrl, plant=plant, observer=obs, levant_L=50.0)
    names = [s.name for s in loop.syslist]
    assert [n for n in names if n.startswith("differentiator_")] == [
        f"differentiator_{c}" for c in COORDINATES
    ]
    red = loop.syslist[names.index("differentiator_psi")]
    assert red.input_labels == ["psidot_hat"] and red.params["red_L"] == 50.0
    res = rovctl.simulate_batch(loop, 0.1, dt=5e-3, outputs=["x", "xddot_hat"], progress=False)
    assert res.finite.all()


# --- the baselines ------------------------------------------------------------------------------


def test_pid_pole_placement_by_hand():
    g = pid_pole_placement(VON_BENZON_2022, omega=2.0, zeta=1.0)
    m_surge = 13.5 + 6.36
    assert g["kp"][0] == pytest.approx(4.0 * m_surge, rel=1e-14)
    assert g["kd"][0] == pytest.approx(4.0 * m_surge - 13.7, rel=1e-14)
    assert g["ki"][0] == pytest.approx(0.2 * 4.0 * m_surge, rel=1e-14)
    # pitch: 2 zeta omega M_55 = 4 (0.23 + 0.135) = 1.46 > 0.8; at omega = 1, 0.73 < 0.8: 0
    assert g["kd"][4] == pytest.approx(1.46 - 0.8, rel=1e-13)
    assert pid_pole_placement(VON_BENZON_2022, omega=1.0)["kd"][4] == 0.0


@pytest.mark.parametrize("design", ["pid", "lqr"])
def test_pid_and_lqr_hold_station_with_thrusters(design):
    # Station keeping through the allocation, the T200 limits and lag: both baselines
    # stabilise every DOF -- the error over the last second is a fraction of the initial
    # one and still shrinking (the PID's integral pole, -omega/10 by Fossen's rule, is slow).
    pose = np.array([0.3, -0.3, 0.2, 0.1, -0.1, 0.3])
    kw = {"pid_omega": 3.0} if design == "pid" else {}
    ctrl = vehicle_controller(design, **kw)
    loop = vehicle_loop(ctrl, allocation=ThrusterAllocation())
    x0 = {f"vehicle_{c}": v for c, v in zip(COORDINATES, pose, strict=True)}
    t_final = 6.0 if design == "pid" else 3.0
    res = rovctl.simulate(loop, t_final, dt=1e-2, x0=x0)
    labels = list(res.output_labels)
    last = res.time > t_final - 1.0
    before = (res.time > t_final - 2.0) & ~last
    for i, c in enumerate(COORDINATES):
        e = np.abs(res.outputs[labels.index(f"e1_{c}")])
        assert e[last].max() < (0.2 if design == "pid" else 0.05) * abs(pose[i]), c
        assert e[last].max() < e[before].max(), c


# --- the lumped disturbance measured on a run, and bounds voided ---------------------------------


def test_measured_residual_is_the_lumped_disturbance_and_voids_the_bound():
    # A model 25 % light in mass and a 0.3 m/s current: the run's eta'' - a equals the
    # closed form on the recorded states, and exceeds NTSMC1's eta1 = 0.3 in surge:
    # T_s is then not applicable, with the measured sup |d| in its failed condition.
    p = VON_BENZON_2022
    vc = [0.3, -0.1, 0.0]
    plant = bluerov2_heavy(accelerations=True, params={"Vc_N": vc[0], "Vc_E": vc[1]})
    ctrl = vehicle_controller("ntsmc1", model_params={"m": 0.75 * p["m"]}, warn=False)
    res = rovctl.simulate(
        vehicle_loop(ctrl, plant), 0.5, dt=5e-3, x0={"vehicle_x": 0.5, "vehicle_psi": 0.4}
    )
    labels = list(res.output_labels)
    y = {n: res.outputs[i] for i, n in enumerate(labels)}
    model = {**p, "m": 0.75 * p["m"]}
    for k in range(0, res.time.size, 10):
        eta = [y[c][k] for c in COORDINATES]
        nu = [y[b][k] for b in "uvwpqr"]
        a = [y[f"a_{c}"][k] for c in COORDINATES]
        d = lumped_disturbance(plant.params, model, eta, nu, a, SCALAR, vc)
        measured = [y[f"{c}ddot"][k] - a[i] for i, c in enumerate(COORDINATES)]
        np.testing.assert_allclose(measured, d, rtol=1e-9, atol=1e-9)
    report = vehicle_bounds(res, ctrl.design, ctrl.params)
    surge = report[0]
    assert surge.d_sup > 0.3
    ts = surge.bounds["T_s"]
    assert not ts.applicable and ts.value is None
    failed = [c for c in ts.failed if c.name == "sup |d_eff|"]
    assert failed and failed[0].value == pytest.approx(surge.d_sup, rel=1e-12)


def test_saturated_thrusters_void_every_bound():
    ctrl = vehicle_controller("ftsmc")
    alloc = ThrusterAllocation()
    loop = vehicle_loop(ctrl, allocation=alloc, lag=None)
    res = rovctl.simulate(loop, 0.2, dt=5e-3, x0={"vehicle_x": 2.0})
    report = vehicle_bounds(res, ctrl.design, ctrl.params, f_max=float(alloc.f_max[0]))
    assert report[0].saturated > 0.0
    for r in report:
        assert not any(rec.applicable for rec in r.bounds.values())
        assert any(c.name == "saturated share" for c in r.bounds["T_max"].failed)


# --- the blocks in both engines, their declared feedthrough ----------------------------------


def test_a_vehicle_loop_equals_in_both_engines():
    ctrl = vehicle_controller("antsmc2", warn=False)
    loop = vehicle_loop(ctrl)
    x_starts = np.array([0.4, -0.6])
    one = [
        rovctl.simulate(loop, 0.2, dt=5e-3, x0={"vehicle_x": v, "vehicle_psi": 0.3})
        for v in x_starts
    ]
    both = rovctl.simulate_batch(
        loop, 0.2, dt=5e-3, x0={"vehicle_x": x_starts, "vehicle_psi": 0.3}, outputs=["tau_X"]
    )
    for i in range(2):
        tau = one[i].outputs[list(one[i].output_labels).index("tau_X")]
        np.testing.assert_allclose(np.asarray(both.outputs)[i, 0], tau, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize(
    "block",
    [
        vehicle_controller("ntsmc1", warn=False),
        vehicle_controller("ntsmc2", velocity="ned", warn=False),
        vehicle_controller("pid"),
        bluerov2_heavy(accelerations=True),
    ],
    ids=["ntsmc1", "ntsmc2_ned", "pid", "vehicle_acc"],
)
def test_declared_feedthrough_covers_what_the_equations_read(block):
    probed = probe_feedthrough(block)
    for y, reads in probed.items():
        assert not set(reads) - set(block.depends[y]), y
    if "s_x" in block.depends and "xddot" in block.input_labels:
        assert "xddot" not in block.depends["tau_X"]  # no algebraic loop through the plant


# --- bad input -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"design": "smc"}, "design must be one of"),
        ({"design": "ntsmc1", "gains": {"eta2": 0.3}}, "not gains of ntsmc1"),
        ({"design": "ntsmc1", "gains": {"k": [1.0, 1.0]}}, r"gains\['k'\] must be a number or 6"),
        ({"design": "ntsmc1", "gains": {"beta": [0.5] * 5 + [1.5]}}, r"psi \(yaw\): beta"),
        ({"design": "ftsmc", "gains": {"q1": 0.9}}, r"x \(surge\): q1 must be > 1"),
        ({"design": "lqr", "model_params": {"m": 0.0}}, "m_hat must be > 0"),
        ({"design": "lqr", "model_params": {"Dq_u": -1.0}}, "Dq_u_hat must be >= 0"),
        ({"design": "lqr", "model_params": {"rho": 1.0}}, "unknown parameter"),
        ({"design": "lqr", "model": "bluerov3"}, "model must be one of"),
        ({"design": "lqr", "velocity": "body_fixed"}, "velocity must be one of"),
        ({"design": "ntsmc1", "h_hat0": 1.0}, "adaptive designs only"),
        ({"design": "antsmc1", "h_hat0": -1.0}, r"h_hat0\[0\] must be >= 0"),
        ({"design": "pid", "pid_omega": 0.0}, "omega must be > 0"),
    ],
)
def test_bad_controller_input_is_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        vehicle_controller(**kwargs, warn=False)


def test_bad_loop_reference_and_observer_input_is_refused():
    with pytest.raises(ValueError, match="needs an observer"):
        vehicle_loop(vehicle_controller("lqr", velocity="ned"))
    with pytest.raises(ValueError, match="velocity='ned'"):
        vehicle_loop(vehicle_controller("lqr"), observer=vehicle_observer())
    with pytest.raises(ValueError, match="model-based design"):
        vehicle_loop(vehicle_controller("pid", velocity="ned"), observer=vehicle_observer())
    with pytest.raises(ValueError, match="has no output 'xddot'"):
        vehicle_loop(vehicle_controller("ntsmc2", warn=False), plant=bluerov2_heavy())
    with pytest.raises(ValueError, match="not signals of the loop"):
        vehicle_loop(vehicle_controller("lqr"), outputs=["x", "speed"])
    with pytest.raises(ValueError, match=r"pose\[2\] must be a finite"):
        vehicle_reference([0.0, 0.0, math.nan, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="pose must give 6 values"):
        vehicle_reference([0.0] * 5)
    with pytest.raises(ValueError, match="not both"):
        vehicle_reference([0.0] * 6, trajectory=lambda t: [0.0] * 6)
    with pytest.raises(ValueError, match=r"trajectory\(0\)\[0\] must be a finite"):
        vehicle_reference(trajectory=lambda t: [math.inf] + [0.0] * 5)
    with pytest.warns(RuntimeWarning, match="J\\^-1"):
        vehicle_reference([0.0, 0.0, 0.0, 0.0, math.radians(88.0), 0.0])
    with pytest.raises(ValueError, match="kind must be one of"):
        vehicle_observer("luenberger")
    with pytest.raises(ValueError, match="xhat0 must give 6 values"):
        vehicle_observer(xhat0=[0.0])
    res = rovctl.simulate(vehicle_loop(vehicle_controller("lqr")), 0.05, dt=5e-3)
    with pytest.raises(ValueError, match="tol must be > 0"):
        vehicle_bounds(res, vehicle_controller("lqr").design, {}, tol=0.0)
    with pytest.raises(ValueError, match="no thruster outputs"):
        vehicle_bounds(res, vehicle_controller("lqr").design, {}, f_max=40.0)


def test_bad_gains_on_python_controls_own_path():
    # a per-DOF override through the simulation's params is checked like the factory's
    loop = vehicle_loop(vehicle_controller("lqr"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match=r"theta \(pitch\): k_lqr1"):
            rovctl.simulate(loop, 0.01, dt=5e-3, params={"k_lqr1_theta": math.nan})


def test_the_vehicles_page_examples_run():
    page = Path(__file__).resolve().parent.parent / "docs" / "vehicles.rst"
    result = doctest.testfile(
        str(page), module_relative=False, optionflags=doctest.ELLIPSIS, verbose=False
    )
    assert result.attempted >= 6 and result.failed == 0
