"""Baselines on cases with closed-form answers: gains against hand formulas and the Riccati
solution, linear loops against control's LTI responses, the boundary layer's s(t)."""

import math

import control as ct
import numpy as np
import pytest

import rovctl
from rovctl.analysis import super_twisting_bound
from rovctl.blocks import reference
from rovctl.blocks.controllers.baselines import (
    boundary_layer_smc,
    lqr_controller,
    lqr_gain,
    pid_controller,
    pid_gains,
    super_twisting_controller,
)


def _out(r, name):
    return np.asarray(r.outputs[list(r.output_labels).index(name)])


def _linear_plant(a1=0.6, b=2.0):
    # eq. 3.3 with a2 = 0: linear, so LTI closed forms apply
    return rovctl.rov_pitch_plant(a1, 0.0, b)


def _step_reference():
    return reference(lambda t: 1.0, lambda t: 0.0, lambda t: 0.0)


def test_pid_gains_place_a_triple_pole():
    kp, ki, kd = pid_gains(3.0, a1_hat=0.6, a2_hat=3.0, b_hat=2.0)
    # s^3 + (b kd - a1) s^2 + (b kp - a2) s + b ki = (s + 3)^3 = s^3 + 9 s^2 + 27 s + 27
    assert (2 * kd - 0.6, 2 * kp - 3.0, 2 * ki) == pytest.approx((9.0, 27.0, 27.0))


def test_pid_step_response_equals_the_lti_closed_loop():
    a1, b, tau = 0.6, 2.0, 0.01
    kp, ki, kd = pid_gains(5.0, a1_hat=a1, a2_hat=0.0, b_hat=b)
    loop = rovctl.tracking_loop(
        pid_controller(kp, ki, kd, tau_d=tau),
        plant=_linear_plant(a1, b),
        reference=_step_reference(),
    )
    r = rovctl.simulate(loop, 4.0, x0={"plant_theta": 0.0, "plant_q": 0.0})
    # theta (s^2 - a1 s) = b u, u = -(kp + ki/s)(theta - r) - kd s theta / (tau s + 1)
    s = ct.tf("s")
    C = kp + ki / s
    G = b / (s * s - a1 * s)
    D = kd * s / (tau * s + 1)
    T = ct.minreal(G * C / (1 + G * C + G * D), verbose=False)
    lti = ct.step_response(T, r.time)
    np.testing.assert_allclose(_out(r, "theta"), np.ravel(lti.outputs), atol=1e-6)


@pytest.mark.parametrize("q1,q2,rr", [(100.0, 1.0, 1.0), (4.0, 0.5, 2.0), (1.0, 9.0, 0.1)])
def test_lqr_gain_is_the_riccati_solution(q1, q2, rr):
    # the 2x2 Riccati equation solved by hand for the double integrator
    k1 = math.sqrt(q1 / rr)
    k2 = math.sqrt(q2 / rr + 2.0 * k1)
    np.testing.assert_allclose(lqr_gain(q1, q2, rr), [k1, k2], rtol=1e-10)


def test_lqr_loop_errors_follow_the_closed_loop_error_dynamics():
    # matched model, no disturbance: e1'' = -k1 e1 - k2 e1', from e(0) = (4, -4)
    K = lqr_gain(100.0, 1.0, 1.0)
    loop = rovctl.tracking_loop(lqr_controller(K), plant=rovctl.rov_pitch_plant(0.6, 3.0, 2.0))
    r = rovctl.simulate(loop, 3.0, x0={"plant_theta": 5.0, "plant_q": -2.0})
    A = np.array([[0.0, 1.0], [-K[0], -K[1]]])
    lti = ct.initial_response(ct.ss(A, np.zeros((2, 1)), np.eye(2), 0), r.time, [4.0, -4.0])
    np.testing.assert_allclose(_out(r, "e1"), lti.outputs[0], atol=1e-8)
    np.testing.assert_allclose(_out(r, "e2"), lti.outputs[1], atol=1e-7)


def test_boundary_layer_sliding_variable_closed_form():
    # d = 0, matched model: s' = -k sat(s / phi): a ramp down at k to phi, then
    # phi e^(-k (t - t1) / phi); s0 = e2 + c e1 = -4 + 2 * 0.5 = -3
    c, k, phi = 2.0, 2.0, 0.5
    loop = rovctl.tracking_loop(
        boundary_layer_smc(c, k, phi), plant=rovctl.rov_pitch_plant(0.6, 3.0, 2.0)
    )
    r = rovctl.simulate(loop, 3.0, x0={"plant_theta": 1.5, "plant_q": -2.0})
    t, s = r.time, _out(r, "s")
    assert s[0] == pytest.approx(-3.0)
    t1 = (3.0 - phi) / k
    expect = np.where(t <= t1, -3.0 + k * t, -phi * np.exp(-k * (t - t1) / phi))
    np.testing.assert_allclose(s, expect, atol=1e-9)


def test_super_twisting_controller_reaches_the_surface_within_its_bound():
    # d = 0 (f+ taken tiny): s' = -k1 sig^(1/2)(s) + w, w' = -k2 sgn(s), the
    # super-twisting error system; Moreno-Osorio's bound covers its reaching time
    k1, k2 = 1.5, 1.1
    loop = rovctl.tracking_loop(
        super_twisting_controller(2.0, k1, k2), plant=rovctl.rov_pitch_plant(0.6, 3.0, 2.0)
    )
    # at a 1 ms step the super-twisting motion chatters at O(dt^2) ~ 1e-6 in s, far
    # inside the 1e-4 band
    r = rovctl.simulate(loop, 15.0, x0={"plant_theta": 2.0, "plant_q": -2.0})
    s = _out(r, "s")
    bound = super_twisting_bound(float(s[0]), 0.0, k1=k1, k2=k2, f_plus=1e-6, warn=False)
    assert bound.applicable
    reach = rovctl.analysis.settling_time(r.time, s, 1e-4)
    assert 0.0 < reach <= bound.value


@pytest.mark.parametrize(
    "call,needle",
    [
        (lambda: pid_gains(0.0), "omega"),
        (lambda: pid_controller(kp=-1.0), "kp"),
        (lambda: pid_controller(tau_d=0.0), "tau_d"),
        (lambda: pid_controller(u_max=0.0), "u_max"),
        (lambda: lqr_gain(q1=0.0), "q1"),
        (lambda: lqr_controller([1.0]), "K"),
        (lambda: boundary_layer_smc(phi=0.0), "phi"),
        (lambda: super_twisting_controller(k2=-1.0), "st_k2"),
        (lambda: lqr_controller(b_hat=0.0), "b_hat"),
    ],
)
def test_bad_input(call, needle):
    with pytest.raises(ValueError, match=needle):
        call()


@pytest.mark.parametrize(
    "make", [pid_controller, lqr_controller, boundary_layer_smc, super_twisting_controller]
)
def test_every_engine_agrees(make, quiet):
    from rovctl.blocks import case_loop

    loop = case_loop(make())
    one = rovctl.simulate(loop, 1.0)
    batch = rovctl.simulate_batch(loop, 1.0, x0={"plant_theta": [5.0]})
    got = batch.outputs[0][list(batch.output_labels).index("e1")]
    np.testing.assert_allclose(got, _out(one, "e1"), rtol=1e-9, atol=1e-12)
