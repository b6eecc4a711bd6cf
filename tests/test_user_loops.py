"""A user's own plant, written as a plain control.nlsys, through every entry point.

simulate, input_output_response, simulate_batch, sweep (serial and a process pool),
audit and bounds_report all take the same loop and give the same numbers.
"""

import warnings
from concurrent.futures import ProcessPoolExecutor

import control as ct
import numpy as np
import pytest
from _user_systems import (
    forced_pendulum_loop,
    pendulum_loop,
    scalar_pendulum_loop,
    user_plant_ntsmc1_loop,
)

import rovctl
from rovctl.blocks import thesis_loop

DT = 1e-3


def _iorp(loop, t_final, x0, params=None, U=0.0):
    T = rovctl.engine.fixed_grid(0.0, t_final, DT)
    return ct.input_output_response(
        loop, T, U, x0, params=params, solve_ivp_method=rovctl.ODE4, solve_ivp_kwargs={"dt": DT}
    )


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


def test_simulate_equals_input_output_response_on_a_user_loop():
    loop = pendulum_loop()
    ref = _iorp(loop, 2.0, [0.3, 0.0])
    for fused in (True, False):
        resp = rovctl.simulate(loop, 2.0, x0=[0.3, 0.0], dt=DT, fused=fused)
        assert resp.output_labels == ref.output_labels
        assert _rel(resp.outputs, ref.outputs) <= 1e-12
        assert _rel(resp.states, ref.states) <= 1e-12
    # the plan found the feedthrough of the user's systems by probing them
    plan = rovctl.engine.loop_plan(loop)
    deps = {p.name: p.depends for p in plan.parts}
    assert deps == {"pendulum": {"angle": (), "rate": ()}, "pd": {"torque": ("angle", "rate")}}
    assert {p.feedthrough for p in plan.parts} == {"probed"}


def test_batch_of_1000_user_pendulums_equals_input_output_response():
    loop = pendulum_loop()
    n = 1000
    rng = np.random.default_rng(3)
    th0 = rng.uniform(-1.0, 1.0, n)
    c = rng.uniform(0.1, 1.0, n)
    kp = rng.uniform(10.0, 30.0, n)
    res = rovctl.simulate_batch(
        loop, 2.0, x0={"pendulum_angle": th0}, params={"c": c, "pd.kp": kp}, dt=DT
    )
    assert res.outputs.shape == (n, 3, 2001) and res.finite.all()
    for i in (0, 417, 999):
        ref = _iorp(loop, 2.0, [th0[i], 0.0], params={"c": c[i], "kp": kp[i]})
        for j in range(3):
            assert _rel(res.outputs[i, j], ref.outputs[j]) <= 1e-9, (i, j)


def test_user_plant_batch_equals_the_same_loop_of_rovctl_blocks(quiet):
    # The user's eq. 3.3 and rovctl's plant: the same equations, two code paths.
    x0 = {"plant_theta": np.array([5.0, -2.0, 3.5]), "plant_q": np.array([-2.0, 1.0, 0.0])}
    mine = rovctl.simulate_batch(user_plant_ntsmc1_loop(), 2.0, x0=x0, dt=DT)
    ours = rovctl.simulate_batch(thesis_loop("ntsmc1"), 2.0, x0=x0, dt=DT)
    assert mine.output_labels == ours.output_labels
    assert _rel(mine.outputs, ours.outputs) <= 1e-12
    for k in ours.metrics:
        np.testing.assert_allclose(mine.metrics[k], ours.metrics[k], rtol=1e-12, err_msg=k)


def test_a_system_that_does_not_broadcast_runs_run_by_run_with_a_warning():
    loop = scalar_pendulum_loop()
    x0 = {"pendulum_angle": np.array([0.2, -0.4, 0.9])}
    with pytest.warns(rovctl.PerRunFallbackWarning, match=r"system 'pendulum'.*run by run"):
        res = rovctl.simulate_batch(loop, 1.0, x0=x0, dt=DT)
    for i, a in enumerate(x0["pendulum_angle"]):
        ref = _iorp(loop, 1.0, [a, 0.0])
        assert _rel(res.outputs[i], ref.outputs) <= 1e-9


@pytest.mark.parametrize(
    "inputs",
    [
        0.7,
        lambda t: 0.5 * np.sin(3.0 * t),
        {"w": lambda t: np.cos(t)},
        "grid",
    ],
    ids=["scalar", "callable", "dict", "array"],
)
def test_external_inputs_of_a_batch_are_those_of_simulate(inputs):
    loop = forced_pendulum_loop()
    if inputs == "grid":
        T = rovctl.engine.fixed_grid(0.0, 1.0, DT)
        inputs = np.sign(np.sin(7.0 * T))  # a square wave on the grid
    x0 = {"pendulum_angle": np.array([0.1, 0.6])}
    res = rovctl.simulate_batch(loop, 1.0, x0=x0, dt=DT, inputs=inputs)
    for i, a in enumerate(x0["pendulum_angle"]):
        one = rovctl.simulate(loop, 1.0, x0=[a, 0.0], dt=DT, inputs=inputs)
        assert _rel(res.outputs[i], one.outputs) <= 1e-12
    # python-control's own interconnect evaluation, for the last run
    slow = rovctl.simulate(loop, 1.0, x0=[a, 0.0], dt=DT, inputs=inputs, fused=False)
    assert _rel(slow.outputs, one.outputs) <= 1e-12
    # the inputs matter (this test can fail): without them the motion differs
    free = rovctl.simulate(loop, 1.0, x0=[0.1, 0.0], dt=DT)
    assert _rel(free.outputs, res.outputs[0]) > 1e-3
    # a callable's value at the grid points is what the response reports as its input
    if callable(inputs):
        np.testing.assert_allclose(np.ravel(one.inputs), [inputs(t) for t in one.time])


def test_a_callable_input_is_python_controls_source_block():
    # Independent reference: the callable as a stateless source block inside the loop,
    # which python-control evaluates at every RK4 stage time itself.
    def w(t):
        return 0.5 * np.sin(3.0 * t)

    src = ct.nlsys(None, lambda t, x, u, p: [w(t)], inputs=0, outputs=["w"], name="src")
    closed = ct.interconnect(
        [src, *forced_pendulum_loop().syslist],
        inputs=[],
        outputs=["angle", "rate", "torque"],
        name="sourced",
    )
    ref = _iorp(closed, 1.0, [0.1, 0.0], U=np.zeros((0, 1001)))
    res = rovctl.simulate_batch(forced_pendulum_loop(), 1.0, x0=[0.1, 0.0], dt=DT, inputs=w)
    assert _rel(res.outputs[0], ref.outputs) <= 1e-12


def test_an_array_input_follows_python_control_interpolation():
    # U on the grid, interpolated linearly at the stages exactly as input_output_response
    loop = forced_pendulum_loop()
    T = rovctl.engine.fixed_grid(0.0, 1.0, DT)
    U = np.sign(np.sin(7.0 * T))
    ref = _iorp(loop, 1.0, [0.1, 0.0], U=U)
    res = rovctl.simulate_batch(loop, 1.0, x0=[0.1, 0.0], dt=DT, inputs=U)
    assert _rel(res.outputs[0], ref.outputs) <= 1e-12


def _factory():
    return pendulum_loop()


def test_sweep_of_a_user_loop_serial_and_process_pool_agree():
    kw = dict(
        vary={"pendulum_angle": (-1.0, 1.0), "pd.kd": [2.0, 8.0]},
        n_samples=4,
        seed=5,
        t_final=1.0,
        dt=2e-3,
        errors=["angle"],
        control="torque",
        settling={"angle": 0.5},
    )
    serial = rovctl.sweep(pendulum_loop(), executor="serial", **kw)
    with ProcessPoolExecutor(max_workers=2) as pool:
        pooled = rovctl.sweep(_factory, executor=pool, chunk_size=3, **kw)
    assert serial.n_runs == 8
    assert {"IAE_angle", "ISV", "settle_angle", "total_variation_rate"} <= set(serial.metrics)
    for k in serial.metrics:
        np.testing.assert_array_equal(serial.metrics[k], pooled.metrics[k], err_msg=k)
    # the metrics are those of one batch of the same runs
    one = rovctl.simulate_batch(
        pendulum_loop(),
        1.0,
        dt=2e-3,
        x0={"pendulum_angle": serial.inputs["pendulum_angle"]},
        params={"pd.kd": serial.inputs["pd.kd"]},
        errors=["angle"],
        control="torque",
        metrics_only=True,
    )
    np.testing.assert_array_equal(one.metrics["IAE_angle"], serial.metrics["IAE_angle"])


def test_audit_of_a_user_plant_loop_equals_the_registered_design(quiet):
    ranges = {"plant_theta": (-3.0, 3.0), "plant_q": (-2.0, 2.0)}
    kw = dict(ranges=ranges, t_final=3.0, dt=2e-3)
    mine = rovctl.audit(user_plant_ntsmc1_loop(), 12, 8, **kw)
    ours = rovctl.audit("ntsmc1", 12, 8, **kw)
    assert mine.summary["bounds"].keys() == ours.summary["bounds"].keys() == {"T_s", "T_r", "T"}
    for a, b in zip(mine.runs, ours.runs, strict=True):
        assert a["drawn"] == b["drawn"]
        for key in ("T_s", "T_r", "T"):
            for field in ("value", "evaluates_to", "applicable"):
                x, y = a["bounds"][key][field], b["bounds"][key][field]
                assert (x is None and y is None) or x == pytest.approx(y, rel=1e-9), (key, field)
            assert a["measured"][key] == pytest.approx(b["measured"][key], rel=1e-9, nan_ok=True)
    assert mine.summary["convergence_counts"] == ours.summary["convergence_counts"]


def test_bounds_report_of_a_user_plant_loop(quiet):
    x0 = {"plant_theta": 5.0, "plant_q": -2.0}
    mine = rovctl.bounds_report(user_plant_ntsmc1_loop(), x0=x0, t_final=4.0, warn=False)
    ours = rovctl.bounds_report("ntsmc1", t_final=4.0, warn=False)
    assert mine["bounds"]["T_s"]["value"] == ours["bounds"]["T_s"]["value"]
    assert mine["measured"] == pytest.approx(ours["measured"])


def test_audit_of_a_loop_without_a_rovctl_controller_says_so():
    with pytest.raises(ValueError, match="holds no rovctl controller"):
        rovctl.audit(pendulum_loop(), 2, 0, ranges={"pendulum_angle": (0, 1)})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", rovctl.TheoremConditionWarning)
        loop = user_plant_ntsmc1_loop()
    with pytest.raises(ValueError, match="ranges: give the draws"):
        rovctl.audit(loop, 2, 0)


def test_user_signal_functions_returning_numpy_scalars(quiet):
    # rovctl.blocks.reference(np.sin) and a disturbance written with np.sin return NumPy scalars;
    # the scalar path of simulate once crashed on them in sgn (numpy.bool_ does not
    # subtract). Both engines must run them and agree.
    loop = rovctl.tracking_loop(
        rovctl.ntsmc2(),
        reference=rovctl.blocks.reference(np.sin),
        disturbance=rovctl.blocks.time_disturbance(lambda t: 0.1 * np.sin(3.0 * t)),
    )
    x0 = {"plant_theta": 1.0, "plant_q": 0.0}
    one = rovctl.simulate(loop, 1.0, x0=x0, dt=1e-2)
    batch = rovctl.simulate_batch(loop, 1.0, x0=x0, dt=1e-2, outputs=["e1", "u"])
    for k, name in enumerate(["e1", "u"]):
        row = one.outputs[one.output_labels.index(name)]
        np.testing.assert_allclose(batch.outputs[0, k], row, rtol=1e-12, atol=1e-12)
    # the reference is sin t exactly: e1 = theta - sin t
    theta = one.outputs[one.output_labels.index("theta")]
    np.testing.assert_allclose(
        one.outputs[one.output_labels.index("e1")], theta - np.sin(one.time)
    )
