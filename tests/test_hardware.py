"""Blocks of a real loop on signals with known outputs; the sampled loop with them."""

import math

import control as ct
import numpy as np
import pytest

import rovctl
from rovctl import discretize, sampled_loop
from rovctl.blocks.cases import THESIS_X0
from rovctl.blocks.hardware import (
    actuator_lag,
    quantizer,
    rate_limiter,
    sample_delay,
    saturation,
    sensor_noise,
)

TS = 0.01
T = np.arange(0.0, 1.0 + TS / 2, TS)


def _run(sys, u, t=T, params=None):
    return ct.input_output_response(sys, t, u, params=params or {}).outputs


def test_saturation_and_quantizer_known_outputs():
    u = np.linspace(-3.0, 3.0, T.size)
    np.testing.assert_array_equal(_run(discretize(saturation(1.5), TS), u), np.clip(u, -1.5, 1.5))
    # params override the limit
    got = _run(discretize(saturation(1.5), TS), u, params={"u_max": 0.5})
    np.testing.assert_array_equal(got, np.clip(u, -0.5, 0.5))
    q = quantizer(0.25)
    assert [float(q.output(0.0, [], [v])[0]) for v in (0.1, 0.13, -0.38, 1.0)] == [
        0.0,
        0.25,
        -0.5,
        1.0,
    ]


@pytest.mark.parametrize("n", [1, 3])
def test_delay_shifts_by_whole_samples(n):
    u = np.sin(7.0 * T) + T
    got = _run(sample_delay(n, TS), u)
    np.testing.assert_array_equal(got[n:], u[:-n])
    assert np.all(got[:n] == 0.0)


def test_rate_limiter_on_a_step():
    # a unit step through |dy/dt| <= 20: a ramp of 0.2 per sample, reaching 1 after 5
    got = _run(rate_limiter(20.0, TS), np.ones(T.size))
    np.testing.assert_allclose(got[:6], [0.2, 0.4, 0.6, 0.8, 1.0, 1.0], atol=1e-12)
    # below the limit it passes the input through
    slow = 0.05 * np.sin(T)
    np.testing.assert_allclose(_run(rate_limiter(20.0, TS), slow), slow, atol=1e-15)


def test_actuator_lag_step_response_is_the_first_order_closed_form():
    t = np.arange(0.0, 2.0 + 1e-9, 1e-3)
    r = rovctl.simulate(
        ct.interconnect([actuator_lag(0.2)], inputs=["u_c"], outputs=["u"]), 2.0, inputs=1.0
    )
    # RK4 at h = 1e-3 on a 0.2 s time constant: local error (h/tau)^5/120 ~ 3e-14
    np.testing.assert_allclose(np.ravel(r.outputs), 1.0 - np.exp(-t / 0.2), atol=1e-10)


def test_noise_statistics_seed_and_bandwidth():
    n = 40000
    t = np.arange(n) * TS
    w = _run(sensor_noise(0.02, TS, seed=3), np.zeros(n), t=t)
    assert np.std(w) == pytest.approx(0.02, rel=0.03)
    assert abs(np.corrcoef(w[:-1], w[1:])[0, 1]) < 0.02  # white
    again = _run(sensor_noise(0.02, TS, seed=3), np.zeros(n), t=t)
    np.testing.assert_array_equal(w, again)
    other = _run(sensor_noise(0.02, TS, seed=4), np.zeros(n), t=t)
    assert not np.array_equal(w, other)
    # band-limited: lag-1 correlation a = exp(-2 pi fc Ts), same standard deviation
    fc = 5.0
    wb = _run(sensor_noise(0.02, TS, bandwidth=fc, seed=3), np.zeros(n), t=t)
    a = math.exp(-2.0 * math.pi * fc * TS)
    assert np.corrcoef(wb[:-1], wb[1:])[0, 1] == pytest.approx(a, abs=0.02)
    assert np.std(wb) == pytest.approx(0.02, rel=0.1)


@pytest.mark.parametrize(
    "call,needle",
    [
        (lambda: saturation(0.0), "u_max"),
        (lambda: saturation(-1.0), "u_max"),
        (lambda: quantizer(0.0), "step"),
        (lambda: actuator_lag(0.0), "tau"),
        (lambda: rate_limiter(-1.0, TS), "rate"),
        (lambda: sample_delay(0, TS), "n"),
        (lambda: sample_delay(1, 0.0), "Ts"),
        (lambda: sensor_noise(-0.1, TS), "std"),
        (lambda: sensor_noise(0.1, TS, bandwidth=0.0), "bandwidth"),
        (lambda: sensor_noise(0.1, TS, seed=-1), "seed"),
        (lambda: saturation(1.0, input="u", output="u"), "differ"),
    ],
)
def test_bad_input(call, needle):
    with pytest.raises(ValueError, match=needle):
        call()


def test_sampled_loop_with_saturation_delay_and_noise(quiet):
    plant = rovctl.rov_pitch_plant(0.6, 3.0, 2.0, x0=THESIS_X0)
    d = rovctl.state_disturbance(0.1, 0.1)
    loop = sampled_loop(
        rovctl.ntsmc1(), plant, TS, disturbance=d, u_max=5.0, delay=1, noise_std=1e-3
    )
    r = rovctl.simulate(loop, 3.0)
    out = {name: r.outputs[i] for i, name in enumerate(r.output_labels)}
    assert np.max(np.abs(out["u"])) <= 5.0
    # the plant's input is the controller's command one sample late, clipped
    np.testing.assert_allclose(out["u"][1:], np.clip(out["u_c"][:-1], -5.0, 5.0))
    assert out["u"][0] == 0.0
    # the controller sees the noisy angle
    noise = out["theta_m"] - out["theta"]
    assert 0.5e-3 < np.std(noise) < 1.5e-3
    # still tracking: the error falls from 4 rad
    assert abs(out["e1"][-1]) < 0.5


@pytest.mark.parametrize(
    "block,key,bad",
    [
        (lambda: saturation(2.0), "u_max", -1.0),
        (lambda: quantizer(0.01), "q_step", 0.0),
        (lambda: actuator_lag(0.05), "tau_a", -0.05),
        (lambda: rate_limiter(5.0, TS), "rate", 0.0),
        (lambda: sensor_noise(0.01, TS), "noise_std", -0.01),
    ],
)
def test_bad_parameter_refused_on_python_controls_path(block, key, bad):
    # the blocks validate where python-control sets the parameters (once per simulation)
    with pytest.raises(ValueError, match=key):
        _run(block(), np.zeros_like(T), params={key: bad})


def test_bad_per_run_parameters_refused_before_a_batch_runs(quiet):
    # per-run values of a hardware block inside a sampled loop: the loop plan's
    # validators refuse the bad one, naming it, before any step
    plant = rovctl.rov_pitch_plant(0.6, 3.0, 2.0, x0=THESIS_X0)
    loop = sampled_loop(rovctl.ntsmc1(), plant, TS, u_max=5.0, actuator_tau=0.03)
    for key, values in (("u_max", [5.0, -1.0]), ("tau_a", [0.03, 0.0])):
        with pytest.raises(ValueError, match=key):
            rovctl.simulate_batch(loop, 0.1, params={key: values}, metrics_only=True)
    ok = rovctl.simulate_batch(loop, 0.1, params={"u_max": [5.0, 1.0]}, metrics_only=True)
    assert ok.finite.all()
