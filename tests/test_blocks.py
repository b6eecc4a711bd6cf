"""Each block's equations at fixed points, against values worked out by hand."""

import math

import control as ct
import numpy as np
import pytest

import rovctl

# Fixed point used for the controllers (see the derivations in each test):
# theta = 1, q = 0.5, reference (0, 0, 0) -> e1 = 1, e2 = 0.5.
# Gains alpha1 = alpha3 = 1, alpha2 = alpha4 = 1.5, so the terminal terms are
#   1 * 1^1.5 + 1 * 0.5^1.5 = 1 + 0.35355339059327373 = 1.3535533905932737
# and u_eq = -e2 - terms - a1 q - a2 sin(theta) + qdot_d
#          = -0.5 - 1.35355339 - 0.3 - 3 * 0.84147098 = -4.677966345016963.
GAINS = dict(alpha1=1.0, alpha2=1.5, alpha3=1.0, alpha4=1.5)
U_EQ = -4.677966345016963
U_BASE = [1.0, 0.5, 0.0, 0.0, 0.0]


def test_plant_dynamics_and_outputs():
    plant = rovctl.rov_pitch_plant()
    # theta = pi/6: sin = 1/2. qdot = 0.6*(-1.2) + 3*0.5 + 2*0.7 + 0.05 = 2.23.
    x, u = [math.pi / 6, -1.2], [0.7, 0.05]
    np.testing.assert_allclose(plant.dynamics(0.0, x, u), [-1.2, 2.23], rtol=1e-14)
    np.testing.assert_allclose(plant.output(0.0, x, u), [math.pi / 6, -1.2, 2.23], rtol=1e-14)
    assert plant.input_labels == ["u", "d"]
    assert plant.output_labels == ["theta", "q", "qdot"]
    # params override without rebuilding: b = 1 -> qdot = 2.23 - 0.7 = 1.53
    np.testing.assert_allclose(plant.dynamics(0.0, x, u, params={"b": 1.0})[1], 1.53)


def test_plant_params_override_in_input_output_response():
    plant = rovctl.rov_pitch_plant(a1=0.0, a2=0.0, b=2.0)
    T = np.linspace(0.0, 1.0, 11)
    # Constant u = 1: q(t) = b t, theta(t) = b t^2 / 2, for b given through params.
    resp = ct.input_output_response(plant, T, [np.ones_like(T), 0 * T], [0, 0], params={"b": 3})
    np.testing.assert_allclose(resp.outputs[1], 3 * T, atol=1e-9)
    np.testing.assert_allclose(resp.outputs[0], 1.5 * T**2, atol=1e-6)


def test_thesis_reference_and_derivatives():
    ref = rovctl.thesis_reference()
    t = 0.7
    y = ref.output(t, [], [])
    expected = [
        math.sin(1.4) + math.cos(2.1),
        2 * math.cos(1.4) - 3 * math.sin(2.1),
        -4 * math.sin(1.4) - 9 * math.cos(2.1),
    ]
    np.testing.assert_allclose(y, expected, rtol=1e-14)


def test_reference_finite_difference_derivatives():
    # theta_d = t^3: q_d = 3 t^2, qdot_d = 6 t; the 5-point rule is exact for cubics
    ref = rovctl.blocks.reference(lambda t: t**3, fd_dt=1e-2)
    np.testing.assert_allclose(ref.output(2.0, [], []), [8.0, 12.0, 12.0], rtol=1e-9)


def test_disturbances():
    d = rovctl.state_disturbance()
    # 0.1 cos(0) + 0.1 sin(pi/2) = 0.2
    np.testing.assert_allclose(d.output(0.0, [], [0.0, math.pi / 2]), [0.2], rtol=1e-15)
    np.testing.assert_allclose(
        d.output(0.0, [], [math.pi, 0.0], params={"c1": 0.5}), [-0.5], rtol=1e-15
    )
    obs = rovctl.blocks.observer_test_disturbance()
    t = 0.3  # -0.15 sin 1.2 + 0.1 cos 2.9 + 0.15 sin(-3.5)
    val = -0.15 * math.sin(1.2) + 0.1 * math.cos(2.9) + 0.15 * math.sin(-3.5)
    np.testing.assert_allclose(obs.output(t, [], []), [val], rtol=1e-14)


def test_ntsmc1_fixed_point(quiet):
    c = rovctl.ntsmc1(**GAINS)
    # z = (0.2, -0.1): s = 1 + 0.5 + 0.2 - 0.1 = 1.6
    # u_r = -1 * 1.6^0.5 - 0.3 = -1.5649110640673518; u = (u_r + u_eq)/2
    y = c.output(0.0, [0.2, -0.1], U_BASE)
    np.testing.assert_allclose(
        y, [-3.1214387045421574, 1.6, -1.5649110640673518, 1.0, 0.5], rtol=1e-13
    )
    # z' = (alpha1 sig^1.5(1), alpha3 sig^1.5(0.5)) = (1, 0.35355339059327373)
    np.testing.assert_allclose(
        c.dynamics(0.0, [0.2, -0.1], U_BASE), [1.0, 0.35355339059327373], rtol=1e-14
    )
    assert c.output_labels == ["u", "s", "u_r", "e1", "e2"]
    assert c.state_labels == ["z1", "z2"]


def test_ntsmc1_sgn_zero_on_surface(quiet):
    # s = 0 exactly: sgn(0) = 0 (Definition 3.1) so u_r = 0 and u = u_eq / b
    c = rovctl.ntsmc1(**GAINS)
    y = c.output(0.0, [-1.5, 0.0], U_BASE)
    assert y[1] == 0.0 and y[2] == 0.0
    np.testing.assert_allclose(y[0], U_EQ / 2, rtol=1e-14)


def test_ntsmc2_fixed_point(quiet):
    c = rovctl.ntsmc2(**GAINS)
    # qdot = 2 -> e2dot = 2; s = e2 + e2dot + terms = 3.853553390593274
    # u_r state 0.4 -> u = (0.4 + u_eq)/2; u_r' = -sqrt(s) - 0.3
    u = [*U_BASE, 2.0]
    y = c.output(0.0, [0.4], u)
    np.testing.assert_allclose(
        y, [-2.1389831725084814, 3.853553390593274, 0.4, 1.0, 0.5], rtol=1e-13
    )
    np.testing.assert_allclose(c.dynamics(0.0, [0.4], u), [-2.2630469659672623], rtol=1e-13)
    assert c.input_labels[-1] == "qdot"


def test_antsmc1_fixed_point(quiet):
    c = rovctl.antsmc1(**GAINS)
    # h_hat = 2, s = 1.6: u_r = -sgn(s) h_hat |cos 1| = -1.0806046117362795
    # h_hat' = r |s| |cos 1| = 0.5 * 1.6 * 0.5403023058681398 = 0.43224184469451177
    x = [0.2, -0.1, 2.0]
    y = c.output(0.0, x, U_BASE)
    np.testing.assert_allclose(
        y, [-2.8792854783766213, 1.6, -1.0806046117362795, 1.0, 0.5, 2.0], rtol=1e-13
    )
    np.testing.assert_allclose(
        c.dynamics(0.0, x, U_BASE), [1.0, 0.35355339059327373, 0.43224184469451177], rtol=1e-13
    )
    assert c.state_labels == ["z1", "z2", "h_hat"]
    np.testing.assert_array_equal(c.initial_state, [0.0, 0.0, 1.0])


def test_antsmc2_fixed_point(quiet):
    c = rovctl.antsmc2(**GAINS)
    # |p(xdot)| = |sin(1) * 0.5| = 0.42073549240394825; h_hat = 2
    # u_r' = -sgn(s) h_hat |p| = -0.8414709848078965; h_hat' = 0.5 * s * |p|
    x, u = [0.4, 2.0], [*U_BASE, 2.0]
    np.testing.assert_allclose(
        c.dynamics(0.0, x, u), [-0.8414709848078965, 0.8106633416480827], rtol=1e-13
    )
    np.testing.assert_allclose(c.output(0.0, x, u)[0], -2.1389831725084814, rtol=1e-13)
    np.testing.assert_array_equal(c.initial_state, [0.0, 10.0])


def test_controller_params_separate_from_plant(quiet):
    loop = rovctl.tracking_loop(rovctl.ntsmc1())
    assert {"a1", "a2", "b"} <= set(loop.syslist[0].params)
    assert {"a1_hat", "a2_hat", "b_hat"} <= set(loop.syslist[1].params)
    assert not {"a1", "a2", "b"} & set(loop.syslist[1].params)


def test_signal_names_overridable(quiet):
    c = rovctl.ntsmc1(outputs=["tau", "sigma", "ur", "err1", "err2"], name="ctl")
    assert c.output_labels == ["tau", "sigma", "ur", "err1", "err2"] and c.name == "ctl"
    with pytest.raises(ValueError, match="outputs must name 5"):
        rovctl.ntsmc1(outputs=["u"])


def test_filtered_derivative_sine_steady_state():
    # y = s/(tau s + 1) applied to sin(w t): steady state |G| sin(w t + arg G),
    # G = j w / (1 + j w tau).
    tau, w = 0.05, 2.0
    src = rovctl.blocks.time_disturbance(lambda t: math.sin(w * t), outputs=["q"], name="src")
    der = rovctl.blocks.filtered_derivative(tau)
    sys = ct.interconnect([src, der], inplist=[], outlist=["differentiator.qdot_hat"])
    resp = rovctl.simulate(sys, 6.0, dt=1e-3)
    G = 1j * w / (1 + 1j * w * tau)
    t = resp.time
    mask = t > 3.0  # transient e^{-t/tau} long gone
    expected = abs(G) * np.sin(w * t + np.angle(G))
    y = np.asarray(resp.outputs).reshape(-1)
    np.testing.assert_allclose(y[mask], expected[mask], atol=1e-9)
