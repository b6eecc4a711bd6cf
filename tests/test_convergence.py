"""The convergence classifier on textbook systems with known answers; measured settling."""

import math

import control as ct
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rovctl import ODE4
from rovctl.analysis.convergence import KINDS, classify_convergence
from rovctl.analysis.responses import classify_response, measured_settling, reaching_time
from rovctl.engine import fixed_grid


def _rk4(f, x0, t_final, dt):
    g = fixed_grid(0.0, t_final, dt)
    sol = solve_ivp(f, (0.0, t_final), np.atleast_1d(x0), method=ODE4, t_eval=g, dt=dt)
    return sol.t, sol.y


def _sig_half(t, x):
    return -np.sqrt(np.abs(x)) * np.sign(x)


@pytest.mark.parametrize("x0,dt", [(4.0, 1e-3), (4.0, 1e-2), (-1.0, 1e-3)])
def test_finite_time_sig_half(x0, dt):
    # x' = -sig^0.5(x): sqrt|x| = sqrt|x0| - t/2, zero at T = 2 sqrt|x0|, |x| ~ (T-t)^2
    t, y = _rk4(_sig_half, x0, 3.0 * math.sqrt(abs(x0)), dt)
    r = classify_convergence(t, y[0])
    T = 2.0 * math.sqrt(abs(x0))
    assert r.kind == "finite-time", r.evidence
    assert abs(r.settle_time - T) <= 0.02 * T
    assert r.exponent == pytest.approx(2.0, rel=0.03)
    assert r.floor is not None and r.floor < 1e-4 * abs(x0)


def test_exponential_rate():
    t, y = _rk4(lambda t, x: -x, 1.0, 20.0, 1e-2)
    r = classify_convergence(t, y[0])
    assert r.kind == "exponential" and r.rate == pytest.approx(1.0, abs=1e-3)
    t, y = _rk4(lambda t, x: -0.3 * x, -2.0, 40.0, 1e-2)
    assert classify_convergence(t, y[0]).rate == pytest.approx(0.3, abs=1e-3)


def test_exponential_onto_a_floor_is_not_finite_time():
    # e^-t plus a bounded residual of 1e-6 (a chattering floor): still exponential
    t = np.linspace(0.0, 25.0, 2501)
    x = np.exp(-t) + 1e-6 * np.cos(40.0 * t)
    r = classify_convergence(t, x)
    assert r.kind == "exponential" and r.rate == pytest.approx(1.0, abs=0.02)


def test_polynomial_cubic():
    # x' = -x^3, x(0) = 1: x = (1 + 2t)^(-1/2), exponent 1/2
    t, y = _rk4(lambda t, x: -(x**3), 1.0, 20000.0, 0.5)
    r = classify_convergence(t, y[0])
    assert r.kind == "polynomial", r.evidence
    assert r.exponent == pytest.approx(0.5, rel=1e-3)


def test_polynomial_terminal_term():
    # x' = -0.6 sig^(9/7)(x): |x| ~ t^(-7/2), the slow motion of eq. 3.14 near zero.
    # Its closed form from x0 = 4 (separation of variables): x^(-2/7) = 4^(-2/7) + 0.6 (2/7) t
    t = fixed_grid(0.0, 2000.0, 0.05)
    y = (4.0 ** (-2 / 7) + 0.6 * (2 / 7) * t) ** (-7 / 2)
    r = classify_convergence(t, y)
    assert r.kind == "polynomial" and r.exponent == pytest.approx(3.5, rel=1e-3)


def test_oscillator_not_converging():
    t, y = _rk4(lambda t, x: [x[1], -x[0]], [1.0, 0.0], 20.0, 1e-2)
    assert classify_convergence(t, y[0]).kind == "not converging"
    # growing
    assert classify_convergence(t, np.exp(0.1 * t)).kind == "not converging"


def test_damped_oscillation_is_exponential():
    # x'' + 0.5 x' + x = 0: envelope ~ e^(-0.25 t); the suffix-max envelope is a
    # staircase through the peaks, so the rate is within a few per cent
    t, y = _rk4(lambda t, x: [x[1], -x[0] - 0.5 * x[1]], [1.0, 0.0], 60.0, 1e-2)
    r = classify_convergence(t, y[0])
    assert r.kind == "exponential" and r.rate == pytest.approx(0.25, rel=0.06)


@pytest.mark.parametrize(
    "t_final,n",
    [
        (2.0, 201),  # e^-t over 2 s: 0.9 decades
        (20.0, 8),  # 8 samples
    ],
)
def test_undetermined_rather_than_guess(t_final, n):
    t = np.linspace(0.0, t_final, n)
    assert classify_convergence(t, np.exp(-t)).kind == "undetermined"


def test_finite_time_cut_short_is_undetermined():
    # stopped at 0.9 T: accelerating decay but no floor yet
    t, y = _rk4(_sig_half, 4.0, 3.9, 1e-3)
    r = classify_convergence(t, y[0], min_decades=1.0)
    assert r.kind == "undetermined"


def test_given_floor():
    t, y = _rk4(_sig_half, 1.0, 4.0, 1e-3)
    r = classify_convergence(t, y[0], floor=1e-6)
    assert r.kind == "finite-time" and r.floor == 1e-6
    assert r.settle_time == pytest.approx(2.0 - 2e-3, abs=2e-3)  # sqrt(1e-6) = 1e-3 early
    assert r.as_dict()["kind"] in KINDS


@pytest.mark.parametrize(
    "kwargs,needle",
    [
        (dict(floor=0.0), "floor"),
        (dict(floor=-1.0), "floor"),
        (dict(min_decades=0.0), "min_decades"),
    ],
)
def test_classifier_bad_arguments(kwargs, needle):
    t = np.linspace(0.0, 1.0, 50)
    with pytest.raises(ValueError, match=needle):
        classify_convergence(t, np.exp(-t), **kwargs)


def test_classifier_bad_arrays():
    t = np.linspace(0.0, 1.0, 50)
    with pytest.raises(ValueError, match="samples"):
        classify_convergence(t, np.ones(49))
    with pytest.raises(ValueError, match="finite"):
        classify_convergence(t, np.full(50, np.nan))
    with pytest.raises(ValueError, match="increasing"):
        classify_convergence(t[::-1], np.ones(50))


def _response():
    t = np.linspace(0.0, 10.0, 1001)
    y = np.vstack([np.exp(-t), 0.5 * np.exp(-2.0 * t)])
    return ct.TimeResponseData(t, y, output_labels=["e1", "s"], issiso=False)


def test_measured_settling_and_reaching_time():
    r = _response()
    # e^-t <= 1e-2 from t = ln 100 = 4.605 (first sample on the 0.01 grid: 4.61)
    assert measured_settling(r, "e1", 1e-2) == pytest.approx(4.61)
    # 0.5 e^-2t <= 1e-3 from ln(500)/2 = 3.107 -> 3.11
    assert reaching_time(r, "s", 1e-3) == pytest.approx(3.11)
    with pytest.warns(DeprecationWarning, match=r"reaching_time\(response, tol\) is deprecated"):
        assert reaching_time(r, 1e-3) == pytest.approx(3.11)
    assert classify_response(r, "e1").kind == "exponential"


def test_measured_settling_batch_shape():
    class Batch:  # a batch result: outputs (n_runs, n_outputs, n_times)
        time = np.linspace(0.0, 10.0, 1001)
        output_labels = ("e1",)
        outputs = np.stack([np.exp(-time)[None], np.exp(-2 * time)[None]])

    ts = measured_settling(Batch(), "e1", 1e-2)
    assert ts.shape == (2,) and ts[1] == pytest.approx(2.31)
    assert [c.kind for c in classify_response(Batch(), "e1")] == ["exponential"] * 2


@pytest.mark.parametrize(
    "signal,tol,needle",
    [("e1", 0.0, "tol"), ("e1", -1.0, "tol"), ("e1", math.nan, "tol"), ("zz", 0.1, "zz")],
)
def test_measured_settling_bad_input(signal, tol, needle):
    with pytest.raises(ValueError, match=needle):
        measured_settling(_response(), signal, tol)


def test_residual_band_is_not_converging():
    # decays from 1 to a persistent band of 0.1 (10 %): not convergence to zero
    t = np.linspace(0.0, 30.0, 3001)
    x = np.exp(-t) + 0.1 * np.sin(7.0 * t)
    r = classify_convergence(t, x)
    assert r.kind == "not converging" and "band" in r.evidence


def test_measured_settling_on_simulate_batch(quiet):
    import rovctl
    from rovctl.blocks import thesis_loop

    loop = thesis_loop("ntsmc1")
    res = rovctl.simulate_batch(loop, 0.2, dt=1e-2, x0={"plant_theta": [5.0, 1.0]}, outputs=["s"])
    # x(0) = (5, -2) starts on the surface; (1, -2) has s0 = e1 + e2 = 0 - 4: not settled
    ts = reaching_time(res, "s", 1e-2)  # above the 1e-2 step's chattering, ~eta1 dt = 3e-3
    assert ts[0] == 0.0 and ts[1] == math.inf
    empty = rovctl.simulate_batch(loop, 0.2, dt=1e-2, metrics_only=True)
    with pytest.raises(ValueError, match="metrics-only"):
        measured_settling(empty, "s", 1e-3)
