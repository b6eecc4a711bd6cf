"""Closed loops: the surface identity, the one-pass evaluation, Table 5.1."""

import control as ct
import numpy as np
import pytest

import rovctl
from rovctl.blocks import thesis_loop
from rovctl.blocks.cases import THESIS_X0
from rovctl.studies import table_5_1

X0 = {"plant_theta": THESIS_X0[0], "plant_q": THESIS_X0[1]}


def _sig(resp, name):
    return resp.outputs[list(resp.output_labels).index(name)]


def _cumtrapz(t, y):
    return np.concatenate([[0.0], np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t))])


@pytest.mark.parametrize("design", ["ntsmc1", "antsmc1"])
def test_integral_surface_obeys_sdot_equals_ur_plus_d(design, quiet):
    # With a matched model, eq. 3.6 with control 3.7 gives s' = u_r + d (the thesis's
    # 3.32 prints d - u_r). Integrated form: s(t) - s(0) = int_0^t (u_r + d).
    # eta1 = 0 / k > 0 keeps u_r continuous so the trapezoid of the samples is accurate.
    over = {"eta1": 0.0} if design == "ntsmc1" else {"k": 1.0, "r": 0.0}
    loop = thesis_loop(design)
    x0 = dict(X0, plant_theta=4.0)  # start off the surface: s(0) = -1
    if design == "antsmc1":
        x0["controller_h_hat"] = 0.0
    resp = rovctl.simulate(loop, 4.0, x0=x0, dt=1e-3, params=over)
    s, u_r, d = _sig(resp, "s"), _sig(resp, "u_r"), _sig(resp, "d")
    assert abs(s[0] + 1.0) < 1e-12
    lhs = s - s[0]
    rhs = _cumtrapz(resp.time, u_r + d)
    np.testing.assert_allclose(lhs, rhs, atol=2e-6)
    # The identity needs the controller's model to match the plant: it must fail with
    # a mismatched b_hat (so this test can fail).
    bad = rovctl.simulate(loop, 4.0, x0=x0, dt=1e-3, params={**over, "b_hat": 2.5})
    gap = (_sig(bad, "s") - _sig(bad, "s")[0]) - _cumtrapz(
        bad.time, _sig(bad, "u_r") + _sig(bad, "d")
    )
    assert np.max(np.abs(gap)) > 1e-2


@pytest.mark.parametrize("design", ["ntsmc2", "antsmc2"])
def test_derivative_surface_equals_ur_plus_d(design, quiet):
    # eq. 3.19: with the derivative surface, s = u_r + d at every instant
    resp = rovctl.simulate(thesis_loop(design), 2.0, dt=1e-3)
    np.testing.assert_allclose(_sig(resp, "s"), _sig(resp, "u_r") + _sig(resp, "d"), atol=1e-11)


@pytest.mark.parametrize("design", ["ntsmc1", "ntsmc2", "antsmc1", "antsmc2"])
def test_fused_evaluation_equals_python_control(design, quiet):
    loop = thesis_loop(design)
    fast = rovctl.simulate(loop, 1.0, dt=1e-3)
    T = rovctl.engine.fixed_grid(0.0, 1.0, 1e-3)
    ref = ct.input_output_response(
        loop,
        T,
        0.0,
        rovctl.default_initial_state(loop),
        solve_ivp_method=rovctl.ODE4,
        solve_ivp_kwargs={"dt": 1e-3},
    )
    assert fast.output_labels == ref.output_labels
    np.testing.assert_array_equal(fast.time, ref.time)
    np.testing.assert_allclose(fast.outputs, ref.outputs, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(fast.states, ref.states, rtol=1e-12, atol=1e-12)


def test_fused_respects_param_overrides(quiet):
    loop = thesis_loop("ntsmc1")
    p = {"b": 2.4, "k": 2.0, "c1": 0.0}
    fast = rovctl.simulate(loop, 0.5, dt=1e-3, params=p)
    slow = rovctl.simulate(loop, 0.5, dt=1e-3, params=p, fused=False)
    np.testing.assert_allclose(fast.outputs, slow.outputs, rtol=1e-12, atol=1e-12)
    base = rovctl.simulate(loop, 0.5, dt=1e-3)
    assert np.max(np.abs(base.outputs - fast.outputs)) > 1e-3


@pytest.mark.parametrize(
    "design,tol", [("NTSMC1", 1e-4), ("NTSMC2", 1e-2), ("ANTSMC1", 1e-2), ("ANTSMC2", 1e-2)]
)
def test_table_5_1_agreement(table_run, design, tol):
    thesis = table_5_1()[design]  # the thesis's printed values
    measured = table_run[design]["measured"]
    for criterion, value in thesis.items():
        assert abs(measured[criterion] - value) <= tol * abs(value), (criterion, measured)


def test_table_5_1_sliding_motion_is_exponential(table_run):
    # On the integral surface with e2 = -e1, e1 = 4 e^{-t} solves the sliding dynamics,
    # so IAE_e1 -> 4 (1 - e^{-20}) and the fitted decay rate of log|e1| is -1.
    resp = table_run["NTSMC1"]["response"]
    t, e1 = resp.time, _sig(resp, "e1")
    mask = (t > 1.0) & (t < 8.0)
    slope = np.polyfit(t[mask], np.log(np.abs(e1[mask])), 1)[0]
    assert abs(slope + 1.0) < 5e-3
    np.testing.assert_allclose(e1[t <= 6.0], 4 * np.exp(-t[t <= 6.0]), rtol=1e-3, atol=1e-6)


def test_chattering_index_orders_designs(table_run):
    # Table 5.2: NTSMC1 chatters, NTSMC2 does not. Measured: total variation rate of u.
    tv = {d: r["chattering"]["total_variation_rate"] for d, r in table_run.items()}
    assert tv["NTSMC1"] > 3 * tv["NTSMC2"]
    assert tv["ANTSMC2"] < 1.1 * tv["NTSMC2"]


def test_ntsmc2_with_realisable_derivative(quiet):
    # The filtered derivative (tau = 1e-3, w(0) = q(0)) instead of the plant's
    # acceleration. Expected ITAE_e2 from an independent plain-Python RK4 of the same loop
    # (tests/_independent.py, 5.0095; the thesis's 4.6148 is reproduced only with the true
    # acceleration).
    from _independent import ntsmc2_filtered_itae_e2

    expected = ntsmc2_filtered_itae_e2(1e-3)
    assert abs(expected - 5.0095) < 5e-4
    loop = rovctl.tracking_loop(
        rovctl.ntsmc2(),
        plant=rovctl.rov_pitch_plant(x0=THESIS_X0),
        disturbance=rovctl.state_disturbance(),
        derivative=rovctl.blocks.filtered_derivative(1e-3, x0=THESIS_X0[1]),
    )
    assert "differentiator_w" in loop.state_labels
    resp = rovctl.simulate(loop, 20.0, dt=1e-3)
    perf = rovctl.performance(resp)
    assert abs(perf["ITAE_e2"] - expected) < 1e-9 * expected
    assert np.max(np.abs(_sig(resp, "e1")[resp.time > 18])) < 1e-2


def test_user_plant_in_loop(quiet):
    # A user's own NonlinearIOSystem (not a rovctl block): simulate falls back to
    # python-control's interconnect evaluation, and the loop still tracks.
    def upd(t, x, u, p):
        return [x[1], 0.6 * x[1] + 3 * np.sin(x[0]) + 2 * u[0] + u[1]]

    def out(t, x, u, p):
        return [x[0], x[1], upd(t, x, u, p)[1]]

    mine = ct.nlsys(
        upd, out, inputs=["u", "d"], outputs=["theta", "q", "qdot"], states=2, name="plant"
    )
    loop = rovctl.tracking_loop(
        rovctl.ntsmc1(), plant=mine, disturbance=rovctl.state_disturbance()
    )
    resp = rovctl.simulate(loop, 1.0, x0=[5.0, -2.0, 0.0, 0.0], dt=1e-3)
    ref = rovctl.simulate(thesis_loop("ntsmc1"), 1.0, dt=1e-3)
    np.testing.assert_allclose(resp.outputs, ref.outputs, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("fused", [True, False])
def test_nonfinite_state_stops_with_time(fused, quiet):
    # b = -2 reverses the actuator: positive feedback blows the loop up. The run must
    # stop with an error naming the time, never return NaNs.
    with pytest.raises(rovctl.SimulationError, match=r"t = \d"):
        rovctl.simulate(thesis_loop("ntsmc1"), 5.0, dt=1e-3, params={"b": -2.0}, fused=fused)


def test_nonfinite_plant_state_names_time_and_state():
    # q' = 500 q from q(0) = 1 overflows at t = ln(1.8e308) / 500 = 1.42 s
    with pytest.raises(rovctl.SimulationError, match=r"t = 1\.4\d* s.*states \['theta', 'q'\]"):
        rovctl.simulate(rovctl.rov_pitch_plant(a1=500.0), 5.0, x0=[0.0, 1.0])
