"""The 6-DOF BlueROV2 Heavy and its thrusters, checked by physics and closed forms.

Every expected value comes from a hand derivation, a closed-form solution of a reduced
motion the full model must reproduce, a printed source or an independent construction in
the test itself, never from a run of the code under test. Tolerances are stated where they
are set: rounding (a few ulps of the quantities compared) or the fixed-step RK4 error
(local error about (lambda h)^5 / 120 per step for the fastest rate lambda of the motion).
"""

import math

import control as ct
import numpy as np
import pytest
from scipy.special import ellipj, ellipk

import rovctl
from rovctl.blocks.loops import assemble_by_name
from rovctl.blocks.vehicles import (
    ALLOCATION_REGULARISATION,
    HEAVY_THRUSTER_DIRECTIONS,
    T200_REVERSE_N,
    VON_BENZON_2022,
    WU_2018,
    ThrusterAllocation,
    allocate,
    allocation_matrix,
    bluerov2_heavy,
    coriolis_matrices,
    damping_matrix,
    kinematics_matrix,
    kinetic_energy,
    mass_matrix,
    restoring_forces,
    thrust_allocator,
    thruster_lag,
)
from rovctl.blocks.vehicles.fossen import euler_to_quaternion, quaternion_rotation_entries
from rovctl.engine.solvers import ODE4

EULER = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"]
NO_DAMPING = {f"{t}_{d}": 0.0 for t in ("Dl", "Dq") for d in "uvwpqr"}


def _neutral(source=VON_BENZON_2022, **extra):
    """Parameters with B = W and the CB at the CG: no restoring force or moment at all."""
    p = {"B": source["W"], "xb": source["xg"], "yb": source["yg"], "zb": source["zg"]}
    return {**p, **extra}


def _iorsp(sys, t_final, dt, x0, u=None, params=None):
    t = np.linspace(0.0, t_final, round(t_final / dt) + 1)
    u = np.zeros((sys.ninputs, t.size)) if u is None else u
    return ct.input_output_response(
        sys, t, u, x0, params=params or {}, solve_ivp_method=ODE4, solve_ivp_kwargs={"dt": dt}
    )


def rotation_matrix(phi, theta, psi):
    return kinematics_matrix(phi, theta, psi)[:3, :3]


def euler_rate_matrix(phi, theta):
    return kinematics_matrix(phi, theta, 0.0)[3:, 3:]


def _skew(a):
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


# --- parameters and the sign convention ----------------------------------------------


def test_default_set_is_table_a1_with_the_sign_convention_pinned():
    p = VON_BENZON_2022
    # Table A1 magnitudes; W = m g, B = rho g V with g = 9.82, rho = 1000 (by hand)
    assert (p["m"], p["Ix"], p["Iy"], p["Iz"]) == (13.5, 0.26, 0.23, 0.37)
    assert p["W"] == pytest.approx(132.57, rel=1e-15)
    assert p["B"] == pytest.approx(131.588, rel=1e-15)
    m6 = mass_matrix(p)
    # M_A has the positive diagonal of the table (r_g = 0: M_RB = diag(m, m, m, I))
    added = np.diag(m6) - np.array([13.5, 13.5, 13.5, 0.26, 0.23, 0.37])
    np.testing.assert_allclose(added, [6.36, 7.12, 18.68, 0.189, 0.135, 0.222], rtol=1e-14)
    # D(nu) = diag(linear + quadratic |nu|): positive semidefinite, the table's values
    d = damping_matrix(p, [1.0, -1.0, 1.0, -1.0, 1.0, -1.0])
    np.testing.assert_allclose(np.diag(d), [154.7, 217.0, 223.0, 1.19, 1.27, 1.5], rtol=1e-14)
    assert np.all(np.linalg.eigvalsh(d) >= 0.0)


@pytest.mark.parametrize("source", [VON_BENZON_2022, WU_2018], ids=["von_benzon", "wu"])
def test_both_sets_are_statically_stable(source):
    # NED z points down: the CB above the CG means z_b < z_g
    assert source["zb"] < source["zg"]
    # and the restoring roll moment opposes a small heel (g is on the left-hand side)
    assert restoring_forces(source, 0.01, 0.0)[3] > 0.0
    assert restoring_forces(source, 0.0, 0.01)[4] > 0.0


# --- C, M, D: structure ---------------------------------------------------------------


def _offset_params():
    """Von Benzon's set with the CG moved off the origin (exercises every block of M_RB)."""
    return {**VON_BENZON_2022, "xg": 0.012, "yg": -0.008, "zg": 0.02}


def test_coriolis_matrices_are_skew_and_do_no_work():
    rng = np.random.default_rng(3)
    p = _offset_params()
    for _ in range(20):
        nu = rng.normal(size=6)
        for c in coriolis_matrices(p, nu):
            scale = np.abs(c).max()
            np.testing.assert_allclose(c + c.T, 0.0, atol=1e-15 * scale)
            assert abs(nu @ c @ nu) <= 1e-14 * scale * (nu @ nu)


def test_mass_matrix_is_the_screw_transform_of_the_cg_body_and_spd():
    p = _offset_params()
    r = np.array([p["xg"], p["yg"], p["zg"]])
    h = np.eye(6)
    h[:3, 3:] = _skew(r).T  # H(r) = [[I, S(r)^T], [0, I]] (Fossen 2021, MSS Hmtrx.m)
    m_cg = np.diag([p["m"]] * 3 + [p["Ix"], p["Iy"], p["Iz"]])
    m_a = np.diag([p[f"Ma_{d}"] for d in "uvwpqr"])
    expected = h.T @ m_cg @ h + m_a
    m6 = mass_matrix(p)
    np.testing.assert_allclose(m6, expected, rtol=1e-14, atol=1e-15)
    np.testing.assert_array_equal(m6, m6.T)
    assert np.linalg.eigvalsh(m6).min() > 0.0


def test_rigid_body_coriolis_force_equals_theorem_3_2():
    # C(nu) is not unique, C(nu) nu is: Fossen 2021, Theorem 3.2 builds C from M_RB with
    # the linear velocity; the model uses the rate-only form. Same force and moment.
    p = _offset_params()
    m_rb = mass_matrix(p) - np.diag([p[f"Ma_{d}"] for d in "uvwpqr"])
    rng = np.random.default_rng(5)
    for _ in range(10):
        nu = rng.normal(size=6)
        d1 = m_rb[:3] @ nu
        d2 = m_rb[3:] @ nu
        c32 = np.block([[np.zeros((3, 3)), -_skew(d1)], [-_skew(d1), -_skew(d2)]])
        np.testing.assert_allclose(coriolis_matrices(p, nu)[0] @ nu, c32 @ nu, atol=1e-13)


def test_added_mass_coriolis_is_theorem_3_2_of_the_added_mass():
    # C_A(nu) = [[0, -S(A11 nu1 + A12 nu2)], [-S(.), -S(A21 nu1 + A22 nu2)]] (Theorem 3.2)
    p = VON_BENZON_2022
    m_a = np.diag([p[f"Ma_{d}"] for d in "uvwpqr"])
    rng = np.random.default_rng(6)
    for _ in range(10):
        nu = rng.normal(size=6)
        a1, a2 = m_a[:3] @ nu, m_a[3:] @ nu
        c32 = np.block([[np.zeros((3, 3)), -_skew(a1)], [-_skew(a1), -_skew(a2)]])
        np.testing.assert_allclose(coriolis_matrices(p, nu)[1], c32, atol=1e-15)
    # the Munk moment by hand: surge u and heave w give the pitch moment (Ma_w - Ma_u) u w
    nu = [0.5, 0, 0.2, 0, 0, 0]
    moment = -(coriolis_matrices(p, nu)[1] @ nu)[4]
    assert moment == pytest.approx((p["Ma_w"] - p["Ma_u"]) * 0.5 * 0.2, rel=1e-14)


# --- kinematics -----------------------------------------------------------------------


def test_rotation_is_orthogonal_and_the_zyx_product():
    rng = np.random.default_rng(11)

    def rx(a):
        return np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])

    def ry(a):
        return np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])

    def rz(a):
        return np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])

    for phi, theta, psi in rng.uniform(-3.0, 3.0, size=(20, 3)):
        r = rotation_matrix(phi, theta, psi)
        np.testing.assert_allclose(r, rz(psi) @ ry(theta) @ rx(phi), atol=1e-15)
        j = kinematics_matrix(phi, theta, psi)
        np.testing.assert_allclose(j[:3, :3].T @ j[:3, :3], np.eye(3), atol=1e-15)
        assert np.linalg.det(j[:3, :3]) == pytest.approx(1.0, abs=1e-14)
    # by hand: heading 90 deg turns body x to East; pitch 90 deg (nose up) to up (-z)
    np.testing.assert_allclose(
        rotation_matrix(0, 0, math.pi / 2) @ [1, 0, 0], [0, 1, 0], atol=1e-16
    )
    np.testing.assert_allclose(
        rotation_matrix(0, math.pi / 2, 0) @ [1, 0, 0], [0, 0, -1], atol=1e-16
    )


def test_euler_rates_satisfy_rdot_equals_r_s_omega():
    # the definition of the body rates: d/dt R = R S(omega). Central differences of R
    # along given Euler rates (error ~ h^2 |R'''| ~ 1e-12) give omega; T maps it back.
    rng = np.random.default_rng(2)
    for ang, rates in zip(rng.uniform(-1.2, 1.2, (10, 3)), rng.normal(size=(10, 3)), strict=True):
        h = 1e-6
        ahead, behind = rotation_matrix(*(ang + h * rates)), rotation_matrix(*(ang - h * rates))
        rdot = (ahead - behind) / (2 * h)
        s = rotation_matrix(*ang).T @ rdot
        omega = np.array([s[2, 1], s[0, 2], s[1, 0]])
        np.testing.assert_allclose(euler_rate_matrix(ang[0], ang[1]) @ omega, rates, atol=1e-8)


def test_quaternion_rotation_equals_the_euler_rotation():
    rng = np.random.default_rng(4)
    for ang in rng.uniform(-3.0, 3.0, size=(20, 3)):
        r_q = np.array(quaternion_rotation_entries(euler_to_quaternion(*ang)))
        np.testing.assert_allclose(r_q, rotation_matrix(*ang), atol=1e-15)


# --- motions with closed forms --------------------------------------------------------


def test_pure_surge_decays_as_the_closed_form():
    # (m + Ma_u) u' = -(Dl_u + Dq_u |u|) u, u > 0:
    # u(t) = a u0 e^{-a t/M} / (a + b u0 (1 - e^{-a t/M})),
    # x(t) = (M/b) ln(1 + (b u0/a)(1 - e^{-a t/M})).
    p = VON_BENZON_2022
    rov = bluerov2_heavy(params=_neutral())
    big_m, a, b, u0 = p["m"] + p["Ma_u"], p["Dl_u"], p["Dq_u"], 0.5
    res = _iorsp(rov, 1.0, 2e-3, [0, 0, 0, 0, 0, 0, u0, 0, 0, 0, 0, 0])
    t = res.time
    e = np.exp(-a * t / big_m)
    u_exact = a * u0 * e / (a + b * u0 * (1.0 - e))
    x_exact = big_m / b * np.log1p(b * u0 / a * (1.0 - e))
    # fastest rate (a + 2 b u0)/M = 7.8/s, h = 2e-3: RK4 error ~ 1e-8 of the values
    np.testing.assert_allclose(res.outputs[6], u_exact, rtol=5e-8)
    np.testing.assert_allclose(res.outputs[0], x_exact, rtol=5e-8, atol=1e-12)
    # nothing else moves
    np.testing.assert_array_equal(res.outputs[[1, 2, 3, 4, 5, 7, 8, 9, 10, 11]], 0.0)


def test_a_vehicle_at_rest_drifts_with_the_current():
    # heading East (psi = 90 deg), current 0.3 m/s North: in body axes the water moves
    # at -0.3 m/s in sway, the relative sway velocity starts at 0.3 and decays as
    # (m + Ma_v) v_r' = -Dq_v |v_r| v_r (Dl_v = 0): v_r = v_r0 / (1 + Dq_v v_r0 t / M).
    # Then v = v_r - 0.3 and the North position x = 0.3 t - (M/Dq_v) ln(1 + Dq_v v_r0 t/M).
    p = VON_BENZON_2022
    vc, big_m, dq = 0.3, p["m"] + p["Ma_v"], p["Dq_v"]
    rov = bluerov2_heavy(params=_neutral(Vc_N=vc))
    res = _iorsp(rov, 1.0, 2e-3, [0, 0, 0, 0, 0, math.pi / 2, 0, 0, 0, 0, 0, 0])
    t = res.time
    vr = vc / (1.0 + dq * vc * t / big_m)
    # fastest rate 2 Dq_v v_r0 / M = 6.3/s: RK4 error ~ 1e-9
    np.testing.assert_allclose(res.outputs[7], vr - vc, rtol=1e-7, atol=1e-12)
    np.testing.assert_allclose(
        res.outputs[0], vc * t - big_m / dq * np.log1p(dq * vc * t / big_m), rtol=1e-7, atol=1e-12
    )
    np.testing.assert_allclose(res.outputs[1], 0.0, atol=1e-15)  # no East motion
    np.testing.assert_allclose(res.outputs[5], math.pi / 2, rtol=0, atol=0)


def test_a_vehicle_spinning_with_the_water_drifts_with_it():
    # nu_r = (0, 0, 0, 0, 0, r) is invariant (C nu_r = 0 for a spin about a principal axis,
    # no restoring): the yaw rate decays as (Iz + Ma_r) r' = -Dq_r |r| r (Dl_r = 0), so
    # psi = (I/Dq) ln(1 + Dq r0 t / I); the vehicle moves with the current, x_N = Vc t, and
    # its body velocity is the current seen from the turning body: u = Vc cos psi,
    # v = -Vc sin psi (the term d nu_c/dt = -omega x v_c^b makes it so).
    p = VON_BENZON_2022
    vc, r0, inertia, dq = 0.25, 0.8, p["Iz"] + p["Ma_r"], p["Dq_r"]
    rov = bluerov2_heavy(params=_neutral(Vc_N=vc))
    res = _iorsp(rov, 1.0, 2e-3, [0, 0, 0, 0, 0, 0, vc, 0, 0, 0, 0, r0])
    t = res.time
    psi = inertia / dq * np.log1p(dq * r0 * t / inertia)
    # rates below 2 rad/s, h = 2e-3: RK4 error ~ 1e-12
    np.testing.assert_allclose(res.outputs[5], psi, atol=1e-10)
    np.testing.assert_allclose(res.outputs[0], vc * t, atol=1e-10)
    np.testing.assert_allclose(res.outputs[1], 0.0, atol=1e-10)
    np.testing.assert_allclose(res.outputs[6], vc * np.cos(psi), atol=1e-10)
    np.testing.assert_allclose(res.outputs[7], -vc * np.sin(psi), atol=1e-10)


def test_thruster_forces_act_through_the_allocation_matrix():
    # the thruster-force vehicle equals the wrench vehicle fed B f; a thruster with
    # efficiency 0 (failed) contributes nothing
    rng = np.random.default_rng(15)
    b = allocation_matrix()
    f = rng.uniform(-30.0, 30.0, 8)
    x = rng.uniform(-0.3, 0.3, 12)
    rest = list(rng.uniform(-0.1, 0.1, 9))  # current and external wrench
    wrench = bluerov2_heavy()
    thr = bluerov2_heavy(actuation="thrusters", params={"eff_3": 0.0})
    f_seen = f.copy()
    f_seen[2] = 0.0
    np.testing.assert_allclose(
        thr.dynamics(0.0, x, list(f) + rest),
        wrench.dynamics(0.0, x, list(b @ f_seen) + rest),
        rtol=1e-13,
        atol=1e-13,
    )


@pytest.mark.parametrize("axis", ["roll", "pitch"])
def test_roll_and_pitch_swing_as_the_hand_derived_pendulum(axis):
    # W = B, CB 1 cm above CG, no damping: (I + Ma) a'' = -0.01 B sin a, exactly a pendulum
    # with omega0^2 = BG B / (I + Ma): released from rest at a0, sin(a/2) = k sn(K - omega0 t)
    # with k = sin(a0/2) (Jacobi elliptic functions, parameter k^2).
    p = VON_BENZON_2022
    inertia = p["Ix"] + p["Ma_p"] if axis == "roll" else p["Iy"] + p["Ma_q"]
    bg = p["zg"] - p["zb"]
    omega0 = math.sqrt(bg * p["W"] / inertia)  # B = W below
    rov = bluerov2_heavy(params={"B": p["W"], **NO_DAMPING})
    a0 = 0.05
    x0 = [0.0] * 12
    x0[3 if axis == "roll" else 4] = a0
    res = _iorsp(rov, 2.0, 4e-3, x0)  # beyond half a period
    k = math.sin(a0 / 2)
    sn = ellipj(ellipk(k**2) - omega0 * res.time, k**2)[0]
    exact = 2.0 * np.arcsin(k * sn)
    got = res.outputs[3 if axis == "roll" else 4]
    # omega0 h = 8e-3: RK4 phase error ~ t omega0 (omega0 h)^4 / 120 ~ 2e-10, times a0
    np.testing.assert_allclose(got, exact, atol=1e-9)
    other = res.outputs[4 if axis == "roll" else 3]
    np.testing.assert_array_equal(other, 0.0)


def test_linearised_oscillation_frequencies_match_the_hand_derivation():
    # control.linearize at rest (W = B): roll and pitch roots of (I + Ma) s^2 + Dl s + BG B.
    # Quadratic damping has zero slope at rest; it is left out because python-control's
    # forward difference would see Dq eps instead (|p| p is not differentiable twice).
    p = VON_BENZON_2022
    rov = bluerov2_heavy(params={"B": p["W"], **{f"Dq_{d}": 0.0 for d in "uvwpqr"}})
    eig = np.linalg.eigvals(ct.linearize(rov, np.zeros(12), np.zeros(15)).A)
    for inertia, dl in ((p["Ix"] + p["Ma_p"], p["Dl_p"]), (p["Iy"] + p["Ma_q"], p["Dl_q"])):
        for root in np.roots([inertia, dl, (p["zg"] - p["zb"]) * p["W"]]):
            # forward differences of step 1e-6 on sin (second derivative 0 at 0):
            # rounding error ~ 1e-16 / 1e-6 relative on the entries
            assert np.min(np.abs(eig - root)) < 1e-7 * abs(root)


def test_roll_with_the_cg_below_the_origin_couples_sway_as_derived():
    # Wu 2018: r_g = (0, 0, 0.02), r_b = 0. With W = B and no damping, linearised roll and
    # sway: (m + Ma_v) v' - m zg p' = 0 and -m zg v' + (Ix + m zg^2 + Ma_p) p' = -W zg phi,
    # so omega^2 = W zg / (Ix + m zg^2 + Ma_p - (m zg)^2 / (m + Ma_v)).
    p = WU_2018
    m, zg = p["m"], p["zg"]
    i_eff = p["Ix"] + m * zg**2 + p["Ma_p"] - (m * zg) ** 2 / (m + p["Ma_v"])
    omega2 = p["W"] * zg / i_eff
    rov = bluerov2_heavy("wu_2018", params={"B": p["W"], **NO_DAMPING})
    eig = np.linalg.eigvals(ct.linearize(rov, np.zeros(12), np.zeros(15)).A)
    assert np.min(np.abs(eig - 1j * math.sqrt(omega2))) < 1e-7 * math.sqrt(omega2)


def test_kinetic_energy_never_increases_without_thrust_current_or_restoring():
    # dT/dt = nu^T M nu' = -nu^T (C + D) nu = -nu^T D nu <= 0 (C skew); without damping T
    # is constant. Four runs damped, the same four undamped, one batch. RK4 with h = 4e-3
    # on rates of a few rad/s: energy error ~ 1e-10 T0.
    rng = np.random.default_rng(8)
    n = 4
    nu0 = np.tile(rng.uniform(-0.4, 0.4, size=(n, 6)), (2, 1))
    x0 = {name: nu0[:, i] for i, name in enumerate(EULER[6:])}
    x0["theta"] = np.tile(rng.uniform(-0.5, 0.5, n), 2)
    rov = bluerov2_heavy(params=_neutral())
    on = np.r_[np.ones(n), np.zeros(n)]
    params = {k: rov.params[k] * on for k in NO_DAMPING}
    res = rovctl.simulate_batch(rov, 1.0, dt=4e-3, x0=x0, params=params)
    energy = np.array(
        [kinetic_energy(rov.params, res.outputs[i, 6:12, :]) for i in range(2 * n)]
    )  # M does not depend on the damping
    e0 = energy[:, :1]
    assert np.all(np.diff(energy[:n], axis=1) <= 1e-13 * e0[:n])
    assert np.all(energy[:n, -1] < 0.5 * e0[:n, 0])  # and damping does remove energy
    np.testing.assert_allclose(
        energy[n:], np.broadcast_to(e0[n:], (n, energy.shape[1])), rtol=1e-9
    )


def test_quaternions_pass_through_pitch_90_degrees():
    # a pure pitch spin q0 (no restoring, no damping) stays a pure spin (omega along a
    # principal axis: omega x I omega = 0); its quaternion is (cos(q0 t/2), 0, sin(q0 t/2), 0)
    q0 = 1.0
    rov = bluerov2_heavy(params=_neutral(**NO_DAMPING), attitude="quaternion")
    res = _iorsp(rov, 2.5, 5e-3, [0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, q0, 0])
    t = res.time
    # a rotation at q0/2 = 0.5 rad/s, h = 5e-3: RK4 error ~ t (q0 h / 2)^4 / 120 ~ 1e-12
    np.testing.assert_allclose(res.outputs[3], np.cos(q0 * t / 2), atol=1e-11)
    np.testing.assert_allclose(res.outputs[5], np.sin(q0 * t / 2), atol=1e-11)
    np.testing.assert_array_equal(res.outputs[[4, 6]], 0.0)
    # the Euler-angle output: theta rises to 90 deg at t = pi/2 and comes back down
    theta = res.outputs[rov.output_labels.index("theta")]
    assert theta.max() == pytest.approx(math.pi / 2, abs=2e-3)
    np.testing.assert_allclose(theta[t <= 1.5], t[t <= 1.5], atol=1e-10)


# --- thrusters --------------------------------------------------------------------------

# Wu 2018's thruster configuration matrix as printed (OsloMet-OceanLab/BlueROV2), rows
# X, Y, Z, K, M, N; its T6 and T7 count positive force downward.
WU_TCM = np.array(
    [
        [0.707, 0.707, -0.707, -0.707, 0, 0, 0, 0],
        [-0.707, 0.707, -0.707, 0.707, 0, 0, 0, 0],
        [0, 0, 0, 0, -1, 1, 1, -1],
        [0.06, -0.06, 0.06, -0.06, -0.218, -0.218, 0.218, 0.218],
        [0.06, 0.06, -0.06, -0.06, 0.120, -0.120, 0.120, -0.120],
        [-0.1888, 0.1888, 0.1888, -0.1888, 0, 0, 0, 0],
    ]
)
WU_DECIMALS = np.array([[3] * 8, [3] * 8, [0] * 8, [2] * 4 + [3] * 4, [2] * 4 + [3] * 4, [4] * 8])


def test_allocation_matrix_by_hand_and_against_wu_2018():
    b = allocation_matrix()
    s = 1 / math.sqrt(2)
    # T1 at (0.156, 0.111, 0.085) pushing along (s, -s, 0): moment r x e by hand
    np.testing.assert_allclose(
        b[:, 0], [s, -s, 0, 0.085 * s, 0.085 * s, -0.156 * s - 0.111 * s], atol=1e-16
    )
    # T5 at (0.12, 0.218, 0) pushing up (0, 0, -1): K = y e_z, M = -x e_z
    np.testing.assert_allclose(b[:, 4], [0, 0, -1, -0.218, 0.12, 0], atol=1e-16)
    wu = WU_TCM.copy()
    wu[:, [5, 6]] *= -1.0  # the direction convention (module docstring)
    np.testing.assert_array_less(np.abs(b - wu), 0.5 * 10.0**-WU_DECIMALS + 1e-15)


def test_pseudo_inverse_and_feasible_wrenches():
    alloc = ThrusterAllocation()
    np.testing.assert_allclose(alloc.matrix @ alloc.pinv, np.eye(6), atol=1e-14)
    assert alloc.rank == 6 and alloc.lost_dofs == ()
    rng = np.random.default_rng(9)
    f_star = rng.uniform(-0.5, 0.5, size=(8, 20)) * T200_REVERSE_N  # well inside the box
    tau = alloc.matrix @ f_star
    np.testing.assert_allclose(alloc.matrix @ alloc(tau), tau, atol=1e-12)


def test_saturation_finds_a_box_solution_the_pseudo_inverse_misses():
    # the horizontal null vector is (1, 1, 1, 1): f* = (40, 40, 40, -40) is in the box, its
    # minimum-norm equivalent f* - 20 (1, 1, 1, 1) puts -60 N on T4 (outside)
    alloc = ThrusterAllocation()
    f_star = np.array([40.0, 40.0, 40.0, -40.0, 0, 0, 0, 0])
    tau = alloc.matrix @ f_star
    expected = f_star - 20.0 * np.r_[1, 1, 1, 1, 0, 0, 0, 0]
    np.testing.assert_allclose(alloc.pinv @ tau, expected, atol=1e-12)
    f = allocate(tau)
    assert np.all(f >= -T200_REVERSE_N) and np.all(f <= T200_REVERSE_N)
    # ||B f - tau|| <= mu ||f*|| (the optimum's objective is at most f*'s)
    resid = np.linalg.norm(alloc.matrix @ f - tau)
    assert resid <= ALLOCATION_REGULARISATION * np.linalg.norm(f_star) * (1 + 1e-9)


def test_saturation_keeps_every_force_in_the_box_and_fits_best():
    alloc = ThrusterAllocation(f_min=-30.0, f_max=[40.0] * 8)
    rng = np.random.default_rng(12)
    tau = rng.normal(size=(6, 30)) * 400.0  # far beyond what eight thrusters can give
    f = alloc(tau)
    assert np.all(f >= -30.0) and np.all(f <= 40.0)
    # better than clipping the pseudo-inverse (a box point), up to the mu^2 |f|^2 term
    naive = np.clip(alloc.pinv @ tau, -30.0, 40.0)
    mu2 = ALLOCATION_REGULARISATION**2
    obj = np.sum((alloc.matrix @ f - tau) ** 2, axis=0) + mu2 * np.sum(f**2, axis=0)
    obj_naive = np.sum((alloc.matrix @ naive - tau) ** 2, axis=0) + mu2 * np.sum(naive**2, axis=0)
    assert np.all(obj <= obj_naive * (1 + 1e-9))


def test_a_failed_thruster_gets_no_force_and_the_others_make_up():
    failed = [True] + [False] * 7
    alloc = ThrusterAllocation(failed=failed)
    assert alloc.rank == 6 and alloc.lost_dofs == ()
    rng = np.random.default_rng(13)
    f_star = rng.uniform(-0.3, 0.3, size=(8, 10)) * T200_REVERSE_N
    f_star[0] = 0.0
    tau = alloc.matrix @ f_star
    f = allocate(tau, failed=failed)
    np.testing.assert_array_equal(f[0], 0.0)
    resid = np.linalg.norm(alloc.matrix @ f - tau, axis=0)
    assert np.all(resid <= ALLOCATION_REGULARISATION * np.linalg.norm(f_star, axis=0) + 1e-12)


def test_three_failed_vertical_thrusters_lose_dofs_and_say_so():
    # by hand: the horizontal thrusters sit at one depth z = 0.085, so their moments are
    # K = -z Y, M = z X: they span three directions (rank 3); one vertical adds one
    failed = [False] * 4 + [True, True, True, False]
    alloc = ThrusterAllocation(failed=failed)
    b_h = allocation_matrix()[:, ~np.array(failed)]
    assert alloc.rank == np.linalg.matrix_rank(b_h) == 4
    # only yaw stays pure: (-1, 1, 1, -1) on T1-T4 gives N with X = Y = 0, hence K = M = 0;
    # a pure X or Y needs a vertical pair to cancel M = zX or K = -zY, Z, K, M need them too
    assert alloc.lost_dofs == ("surge", "sway", "heave", "roll", "pitch")
    for i, dof in enumerate(("surge", "sway", "heave", "roll", "pitch", "yaw")):
        e = np.eye(6)[i]
        best = b_h @ np.linalg.lstsq(b_h, e, rcond=None)[0]  # independent least squares
        assert (np.linalg.norm(best - e) > 1e-9) == (dof in alloc.lost_dofs)


def test_thruster_lag_is_first_order_and_saturates():
    lag = thruster_lag(0.05, n=2, f_min=-10.0, f_max=20.0)
    u = np.zeros((2, 501))
    u[0], u[1] = 5.0, -50.0  # the second command is clipped to -10
    res = _iorsp(lag, 0.5, 1e-3, [0.0, 0.0], u=u)
    e = 1.0 - np.exp(-res.time / 0.05)
    # z = h / tau = 0.02: RK4's local error z^5/120 of the step |f_c - f| decays by e^-z per
    # step, so the error stays below |f_c| z^5/120 / z = |f_c| z^4/120 (7e-9 N for 5 N)
    np.testing.assert_allclose(res.outputs[0], 5.0 * e, rtol=0, atol=5.0 * 0.02**4 / 120)
    np.testing.assert_allclose(res.outputs[1], -10.0 * e, rtol=0, atol=10.0 * 0.02**4 / 120)


# --- the blocks in both engines ---------------------------------------------------------


def test_vehicle_block_equals_in_both_engines():
    rov = bluerov2_heavy()
    rng = np.random.default_rng(14)
    n = 3
    x0 = {"u": rng.uniform(-0.3, 0.3, n), "r": rng.uniform(-0.5, 0.5, n), "phi": [0.1, -0.2, 0.3]}
    params = {"Ma_u": rng.uniform(5.0, 8.0, n), "Vc_E": rng.uniform(-0.2, 0.2, n)}
    inputs = {"tau_X": 15.0, "tau_Z": -5.0, "tau_N": 0.8, "tau_ext_K": 0.1}
    res = rovctl.simulate_batch(rov, 0.2, dt=1e-3, x0=x0, params=params, inputs=inputs)
    u = np.zeros((rov.ninputs, res.time.size))
    for key, v in inputs.items():
        u[rov.input_labels.index(key)] = v
    for i in (0, n - 1):
        xi = np.zeros(12)
        for key, v in x0.items():
            xi[EULER.index(key)] = v[i]
        ref = _iorsp(rov, 0.2, 1e-3, xi, u=u, params={k: float(v[i]) for k, v in params.items()})
        scale = np.maximum(np.abs(ref.outputs).max(axis=1, keepdims=True), 1e-300)
        assert np.max(np.abs(res.outputs[i] - ref.outputs) / scale) <= 1e-9


def test_thruster_loop_equals_in_both_engines():
    # allocation -> thruster lag -> vehicle (thruster forces, quaternions), one failed thruster
    failed = [False, True] + [False] * 6
    blocks = [
        thrust_allocator(ThrusterAllocation(failed=failed)),
        thruster_lag(),
        bluerov2_heavy(actuation="thrusters", attitude="quaternion", params={"eff_2": 0.0}),
    ]
    loop = assemble_by_name(blocks, None, None, blocks[::-1], "loop")
    inputs = {"tau_X": 30.0, "tau_Y": -10.0, "tau_Z": -8.0, "tau_N": 2.0}
    x0 = {"vehicle_u": [0.0, 0.2]}
    res = rovctl.simulate_batch(loop, 0.1, dt=1e-3, x0=x0, inputs=inputs)
    u = np.zeros((loop.ninputs, res.time.size))
    for key, v in inputs.items():
        u[loop.input_labels.index(key)] = v
    for i in (1,):  # the run that starts moving
        xi = np.array(rovctl.default_initial_state(loop), dtype=float)
        xi[loop.state_labels.index("vehicle_u")] = x0["vehicle_u"][i]
        ref = _iorsp(loop, 0.1, 1e-3, xi, u=u)
        scale = np.maximum(np.abs(ref.outputs).max(axis=1, keepdims=True), 1e-300)
        assert np.max(np.abs(res.outputs[i] - ref.outputs) / scale) <= 1e-9
    # the failed thruster's command is zero throughout
    np.testing.assert_array_equal(res.signal("f2_c"), 0.0)


# --- bad input -------------------------------------------------------------------------


@pytest.mark.parametrize(
    "params,match",
    [
        ({"m": 0.0}, r"m must be > 0"),
        ({"Iy": -0.1}, r"Iy must be > 0"),
        ({"Ma_u": -6.36}, r"Ma_u must be >= 0: it is the added mass"),
        ({"Dq_w": -190.0}, r"Dq_w must be >= 0"),
        ({"Vc_N": math.inf}, r"Vc_N must be a finite"),
        ({"mass": 13.5}, r"unknown parameter"),
    ],
)
def test_bad_vehicle_parameters_are_refused(params, match):
    with pytest.raises(ValueError, match=match):
        bluerov2_heavy(params=params)


def test_bad_parameters_on_python_controls_own_path():
    rov = bluerov2_heavy(actuation="thrusters")
    with pytest.raises(ValueError, match=r"eff_3 must lie in \[0, 1\]"):
        _iorsp(rov, 0.01, 1e-3, np.zeros(12), params={"eff_3": 1.5})


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"f_max": 0.0}, r"f_min\[0\] < 0 < f_max\[0\].*f_max\[0\] = 0.0"),
        ({"f_min": 1.0}, r"f_min\[0\] < 0 < f_max\[0\].*f_min\[0\] = 1.0"),
        ({"failed": [True] * 3}, r"failed must be a sequence of 8 bools"),
        ({"matrix": np.ones((5, 8))}, r"matrix must have 6 rows"),
    ],
)
def test_bad_allocation_input_is_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ThrusterAllocation(**kwargs)


def test_bad_thruster_geometry_and_lag_are_refused():
    dirs = np.array(HEAVY_THRUSTER_DIRECTIONS)
    dirs[2] *= 1.1
    with pytest.raises(ValueError, match="directions must be unit vectors; row 2"):
        allocation_matrix(directions=dirs)
    with pytest.raises(ValueError, match="tau_thr must be > 0"):
        thruster_lag(0.0)
    with pytest.raises(ValueError, match=r"f_min\[0\] < 0 < f_max\[0\]"):
        thruster_lag(f_min=0.0)


def test_pitch_near_the_euler_singularity_warns():
    with pytest.warns(RuntimeWarning, match="Euler-angle singularity"):
        bluerov2_heavy(x0=[0, 0, 0, 0, math.radians(88.0), 0, 0, 0, 0, 0, 0, 0])
    # the quaternion attitude has no singularity and does not warn
    bluerov2_heavy(attitude="quaternion", x0=[0, 0, 0, 0, math.radians(88.0), 0] + [0] * 6)


def test_mass_inverse_closed_form_matches_linalg_for_floats_and_per_run_arrays():
    # the block inverse (Schur complement, adjugate) against numpy.linalg.inv of M, with
    # the CG off the origin (M not block-diagonal) and per-run arrays of mass and CG
    from rovctl.blocks.vehicles.fossen import MassInverse

    rng = np.random.default_rng(7)
    p = dict(rovctl.bluerov2_heavy().params)
    n = 5
    q = dict(p, m=rng.uniform(10.0, 16.0, n), xg=rng.uniform(-0.1, 0.1, n), zg=0.03, yg=-0.02)
    inv = MassInverse()(q)
    for k in range(n):
        qk = {key: (v[k] if isinstance(v, np.ndarray) else v) for key, v in q.items()}
        got = np.array([[np.broadcast_to(e, (n,))[k] for e in row] for row in inv])
        np.testing.assert_allclose(got, np.linalg.inv(mass_matrix(qk)), rtol=1e-12, atol=1e-15)
    # CG at the origin: the off-diagonal blocks stay exact float zeros (no array work)
    rows = MassInverse()(dict(p, m=rng.uniform(10.0, 16.0, n)))
    assert all(
        rows[i][j] == 0.0 and type(rows[i][j]) is float for i in range(3) for j in range(3, 6)
    )
