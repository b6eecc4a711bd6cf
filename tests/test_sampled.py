"""Sampled-data blocks and loops: discretize against hand-written RK4 steps, the sampled
loop against the continuous one as Ts shrinks, bad input."""

import math

import control as ct
import numpy as np
import pytest

import rovctl
from rovctl import discretize, sampled_loop
from rovctl.analysis import iae
from rovctl.blocks import thesis_loop
from rovctl.blocks.cases import THESIS_X0
from rovctl.engine import loop_plan
from rovctl.engine.batch import run_batch


def _pendulum():
    def f(t, x, u, p):
        return [x[1], -p["g"] * np.sin(x[0]) - p["c"] * x[1] + u[0]]

    return ct.nlsys(
        f,
        lambda t, x, u, p: [x[0], x[1]],
        inputs=["tau"],
        outputs=["angle", "rate"],
        states=["angle", "rate"],
        params={"g": 9.81, "c": 0.4},
        name="pend",
    )


def _rk4_by_hand(x, u, h, m, g=9.81, c=0.4):
    # m classic RK4 steps of the pendulum with the torque held, written out
    def f(y):
        return np.array([y[1], -g * math.sin(y[0]) - c * y[1] + u])

    y = np.array(x, dtype=float)
    for _ in range(m):
        k1 = f(y)
        k2 = f(y + 0.5 * h * k1)
        k3 = f(y + 0.5 * h * k2)
        k4 = f(y + h * k3)
        y = y + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return y


@pytest.mark.parametrize("method", ["rk4", "ode4", "RK4"])
@pytest.mark.parametrize("m", [1, 3, 10])
def test_one_update_is_m_rk4_steps_with_the_input_held(method, m):
    d = discretize(_pendulum(), 0.05, method=method, substeps=m)
    assert d.dt == 0.05 and list(d.state_labels) == ["angle", "rate"]
    x, u = [0.7, -0.3], 1.5
    got = d.dynamics(0.0, x, [u])
    np.testing.assert_allclose(got, _rk4_by_hand(x, u, 0.05 / m, m), rtol=1e-14, atol=1e-15)
    # params reach the update, as python-control's params do
    got = d.dynamics(0.0, x, [u], {"g": 1.0, "c": 0.4})
    np.testing.assert_allclose(got, _rk4_by_hand(x, u, 0.05 / m, m, g=1.0), rtol=1e-14)


def test_euler_update_and_static_systems():
    lag = ct.nlsys(
        lambda t, x, u, p: -2.0 * x + u, lambda t, x, u, p: x, inputs=1, outputs=1, states=1
    )
    d = discretize(lag, 0.1, method="euler", substeps=2)
    # two Euler steps of h = 0.05: x -> x + h(-2x + u), twice
    x1 = 1.0 + 0.05 * (-2.0 + 3.0)
    assert float(d.dynamics(0.0, [1.0], [3.0])[0]) == pytest.approx(x1 + 0.05 * (-2 * x1 + 3))
    gain = ct.nlsys(None, lambda t, x, u, p: 2.0 * u, inputs=1, outputs=1, name="gain")
    g = discretize(gain, 0.1)
    assert g.nstates == 0 and float(g.output(0.0, [], [1.5])[0]) == 3.0


def test_sampled_loop_approaches_the_continuous_loop_as_ts_shrinks(quiet):
    # thesis case, NTSMC1, 4 s: the IAE of the sampled loop tends to the continuous one
    cont = rovctl.simulate(thesis_loop("ntsmc1"), 4.0)
    ref = iae(cont.time, cont.outputs[list(cont.output_labels).index("e1")])
    gaps = []
    for Ts in (2e-2, 5e-3, 1e-3):
        loop = sampled_loop(
            rovctl.ntsmc1(),
            rovctl.rov_pitch_plant(0.6, 3.0, 2.0, x0=THESIS_X0),
            Ts,
            disturbance=rovctl.state_disturbance(0.1, 0.1),
        )
        # the batch engine (equal to simulate on sampled loops, tests/test_digital.py)
        r = rovctl.simulate_batch(loop, 4.0, outputs=["e1"])
        assert r.time[1] == pytest.approx(Ts)
        gaps.append(abs(iae(r.time, r.outputs[0, 0]) - ref))
    assert gaps[0] > gaps[1] > gaps[2] and gaps[2] < 1e-3 * ref


def test_sampled_loop_state_names_defaults_and_params(quiet):
    loop = sampled_loop(
        rovctl.antsmc1(),
        rovctl.rov_pitch_plant(0.6, 3.0, 2.0, x0=THESIS_X0),
        1e-2,
        disturbance=rovctl.state_disturbance(0.1, 0.1),
    )
    assert loop.dt == 1e-2
    assert loop.state_labels == [
        "plant_theta",
        "plant_q",
        "controller_z1",
        "controller_z2",
        "controller_h_hat",
    ]
    assert list(rovctl.default_initial_state(loop)) == [5.0, -2.0, 0.0, 0.0, 1.0]
    r = rovctl.simulate(loop, 0.5, x0={"plant_theta": 1.0}, params={"r": 0.0})
    h = r.outputs[list(r.output_labels).index("h_hat")]
    assert np.all(h == 1.0)  # r = 0 freezes the adaptive gain
    assert r.states[0, 0] == 1.0 and r.states[1, 0] == -2.0


@pytest.mark.parametrize(
    "call,needle",
    [
        (lambda: discretize(_pendulum(), 0.0), "Ts"),
        (lambda: discretize(_pendulum(), -1.0), "Ts"),
        (lambda: discretize(_pendulum(), math.nan), "Ts"),
        (lambda: discretize(_pendulum(), 0.1, substeps=0), "substeps"),
        (lambda: discretize(_pendulum(), 0.1, method="rk9"), "solver"),
        (lambda: discretize(discretize(_pendulum(), 0.1), 0.1), "discrete-time"),
        (lambda: sampled_loop(rovctl.ntsmc1(warn=False), Ts=2.5e-3), "whole multiple"),
        (lambda: sampled_loop(rovctl.ntsmc2(warn=False), Ts=1e-2), "qdot"),
    ],
)
def test_bad_input(call, needle):
    with pytest.raises(ValueError, match=needle):
        call()


def test_simulate_a_sampled_loop_rejects_another_step(quiet):
    loop = sampled_loop(rovctl.ntsmc1(), Ts=1e-2)
    with pytest.raises(ValueError, match="sample time"):
        rovctl.simulate(loop, 1.0, dt=1e-3)
    with pytest.raises(ValueError, match="unknown state"):
        rovctl.simulate(loop, 1.0, x0={"plant_x": 1.0})


def test_simulate_dt_none_is_the_default_step(quiet):
    loop = thesis_loop("ntsmc1")
    a = rovctl.simulate(loop, 0.1)
    b = rovctl.simulate(loop, 0.1, dt=None)
    c = rovctl.simulate(loop, 0.1, dt=1e-3)
    assert a.time.size == 101
    np.testing.assert_array_equal(a.outputs, b.outputs)
    np.testing.assert_array_equal(a.outputs, c.outputs)


def test_simulate_a_sampled_loop_with_rovctl_parameter_keys(quiet):
    loop = sampled_loop(rovctl.ntsmc1(), rovctl.rov_pitch_plant(x0=THESIS_X0), 1e-2)
    base = rovctl.simulate(loop, 1.0)
    theta = list(base.output_labels).index("theta")
    scoped = rovctl.simulate(loop, 1.0, params={"plant.b": 0.5})
    bare = rovctl.simulate(loop, 1.0, params={"b": 0.5})
    assert np.max(np.abs(scoped.outputs[theta] - base.outputs[theta])) > 0.1
    np.testing.assert_array_equal(scoped.outputs, bare.outputs)
    gain = rovctl.simulate(loop, 1.0, params={"controller.k": 0.0})
    assert np.max(np.abs(gain.outputs - base.outputs)) > 1e-3
    # the loop itself is untouched
    np.testing.assert_array_equal(rovctl.simulate(loop, 1.0).outputs, base.outputs)
    with pytest.raises(ValueError, match="bogus"):
        rovctl.simulate(loop, 1.0, params={"bogus": 1.0})
    # the same rule and message as for a continuous loop (one resolver, the loop plan's)
    with pytest.raises(ValueError, match=r"block 'plant' has no parameter 'zz'"):
        rovctl.simulate(loop, 1.0, params={"plant.zz": 1.0})
    with pytest.raises(ValueError, match=r"block 'plant' has no parameter 'zz'"):
        rovctl.simulate(thesis_loop("ntsmc1"), 0.01, params={"plant.zz": 1.0})


def test_sampled_loop_parameters_validated_once_and_not_with_validate_false(quiet):
    # The outer plan runs the discretized system's validators where it resolves the
    # parameters; the batch kernels do not run them again, and run_batch(validate=False)
    # runs none.
    ctrl = rovctl.ntsmc1()
    calls = []
    own = ctrl.validator

    def counting(p, **kw):
        calls.append(1)
        return own(p, **kw)

    ctrl.validator = counting
    plant = rovctl.rov_pitch_plant(0.6, 3.0, 2.0, x0=(5.0, -2.0))
    loop = rovctl.sampled_loop(ctrl, plant, 0.01)
    params = {"controller.k": np.array([1.0, 2.0])}
    run_batch(loop, 0.05, params=params, metrics_only=True, validate=False)
    assert calls == []
    run_batch(loop, 0.05, params=params, metrics_only=True)
    once = len(calls)
    assert once > 0
    calls.clear()
    loop_plan(loop).resolve_params(params, batch=True)  # what resolving alone costs
    assert len(calls) == once
