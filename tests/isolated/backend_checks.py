"""The default backend 'auto', simulate(backend=...) and the cost guard, compiled (JAX loaded).

Run in an interpreter of its own, without the suite's pin of the default backend
(tests/test_compiled.py). Expected values come from the python-control path
(``control.input_output_response``, rovctl.simulate's default) and the NumPy batch
engine, independent implementations of the same fixed-step solver on the same grid.

Tolerance. The python-control path and the compiled engine take the same Runge-Kutta
steps (ode4) on the same grid with the same equations; they differ only in the order of
floating-point operations (Python floats one by one, XLA's fused float64 kernels), so
the error is rounding amplified over the run, far below 1e-9 of each signal's range
(the batch engine's tests hold the same 1e-9 against input_output_response). 1e-9 of
each signal's largest magnitude is required of both comparisons.
"""

import warnings

import control as ct
import numpy as np
import pytest

import rovctl
from rovctl.blocks import Block, cases
from rovctl.core import BackendFallbackWarning, config
from rovctl.engine import compiled

RTOL = 1e-9


def _close(got, want, what):
    """Each row (a signal) agrees to RTOL of its largest magnitude."""
    got, want = np.atleast_2d(got), np.atleast_2d(want)
    assert got.shape == want.shape, what
    scale = np.maximum(np.abs(want).max(axis=-1, keepdims=True), 1e-300)
    err = float((np.abs(got - want) / scale).max())
    assert err <= RTOL, (what, err)


def _same_response(got, want):
    assert got.output_labels == want.output_labels
    assert got.state_labels == want.state_labels
    assert got.input_labels == want.input_labels
    np.testing.assert_array_equal(got.time, want.time)
    _close(got.outputs, want.outputs, "outputs")
    _close(got.states, want.states, "states")
    np.testing.assert_array_equal(got.inputs, want.inputs)


def test_auto_is_the_default_and_compiles():
    assert config.defaults["backend"] == "auto"  # not pinned in this interpreter
    blk = rovctl.blocks.sig_half_system()
    before = compiled.trace_count()
    with warnings.catch_warnings():
        warnings.simplefilter("error", BackendFallbackWarning)
        res = rovctl.simulate_batch(blk, 0.5, x0={"x": [1.0, 0.25]})
    assert compiled.trace_count() == before + 1  # it compiled
    # x' = -sig^(1/2)(x): sqrt(x) = sqrt(x0) - t/2 until 0 (x0 = 0.25 reaches it at 1 s)
    want = np.array([(1.0 - 0.25) ** 2, (0.5 - 0.25) ** 2])
    np.testing.assert_allclose(res.outputs[:, 0, -1], want, rtol=1e-9)
    ref = rovctl.simulate_batch(blk, 0.5, x0={"x": [1.0, 0.25]}, backend="numpy")
    _close(res.outputs[:, 0, :], ref.outputs[:, 0, :], "auto vs numpy")


def test_simulate_compiled_equals_python_control_and_the_batch_engine(quiet):
    loop = cases.design_loop("ntsmc1")
    x0 = {"plant_theta": 5.0, "plant_q": -2.0}
    want = rovctl.simulate(loop, 1.0, x0=x0)  # the default: python-control's path
    got = rovctl.simulate(loop, 1.0, x0=x0, backend="jax")
    _same_response(got, want)
    assert got.states.shape == (len(loop.state_labels), 1001)
    batch = rovctl.simulate_batch(loop, 1.0, x0=x0, backend="numpy")
    _close(got.outputs, batch.outputs[0], "compiled simulate vs NumPy batch engine")
    # 'auto' takes the same compiled program
    before = compiled.trace_count()
    auto = rovctl.simulate(loop, 1.0, x0=x0, backend="auto")
    assert compiled.trace_count() == before
    np.testing.assert_array_equal(auto.outputs, got.outputs)


def _spring():
    def step(t, x, u, p, m):
        pos, vel = x
        return [vel, -p["k"] * pos - p["c"] * vel + u[0]], [pos, vel]

    return Block(
        None,
        None,
        step=step,
        params={"k": 4.0, "c": 0.4},
        inputs=["f"],
        outputs=["pos", "vel"],
        states=["pos", "vel"],
        name="spring",
        initial_state=[1.0, 0.0],
        depends={"pos": (), "vel": ()},
    )


def test_simulate_compiled_inputs_and_fallback():
    blk = _spring()
    t = rovctl.engine.fixed_grid(0.0, 0.5, 1e-3)
    f = np.sin(3.0 * t) + (t > 0.25)
    want = rovctl.simulate(blk, 0.5, inputs=f, params={"k": 2.0})
    got = rovctl.simulate(blk, 0.5, inputs=f, params={"k": 2.0}, backend="jax")
    _same_response(got, want)
    np.testing.assert_array_equal(got.inputs, f[None, :])
    # a callable input compiles too (tabulated on the host at the stage times): no warning
    with warnings.catch_warnings():
        warnings.simplefilter("error", BackendFallbackWarning)
        auto = rovctl.simulate(blk, 0.5, inputs=np.cos, backend="auto")
    _same_response(auto, rovctl.simulate(blk, 0.5, inputs=np.cos))
    # a plain control.nlsys does not compile: 'auto' is the python-control path, one warning
    plain = ct.nlsys(
        lambda t, x, u, p: -x + u,
        lambda t, x, u, p: x,
        states=1,
        inputs=1,
        outputs=1,
        name="plain",
    )
    with pytest.warns(BackendFallbackWarning, match="'plain'") as rec:
        auto = rovctl.simulate(plain, 0.5, inputs=f, backend="auto")
    assert len(rec) == 1
    np.testing.assert_array_equal(auto.outputs, rovctl.simulate(plain, 0.5, inputs=f).outputs)
    with pytest.raises(compiled.CompileError, match="'plain'"):
        rovctl.simulate(plain, 0.5, inputs=f, backend="jax")


def test_simulate_compiled_non_finite_is_a_simulation_error():
    blow = Block(
        lambda t, x, u, p, m: [x[0] * x[0]],
        None,
        params={},
        inputs=[],
        outputs=["x"],
        states=["x"],
        name="blow",
        initial_state=[2.0],
    )
    # x' = x^2 from 2: x = 2 / (1 - 2 t) leaves every finite range at t = 0.5 s
    with pytest.raises(rovctl.SimulationError) as err:
        rovctl.simulate(blow, 1.0, dt=1e-3, backend="jax")
    assert 0.45 < err.value.time <= 0.6, err.value.time


def test_the_cost_guard_refuses_a_long_compiled_job():
    blk = _spring()
    before = compiled.trace_count()
    with pytest.raises(ValueError) as err:
        rovctl.simulate_batch(blk, 200.0, backend="jax", max_seconds=0.01)
    msg = str(err.value)
    # the NumPy path's message, with what the estimate rests on
    assert msg.startswith("simulate_batch: n_runs = 1 run with t_final = 200 s at dt = 0.001 s")
    assert "(compiled in " in msg and "ms per step of a batch of 1 run, measured on 2000" in msg
    assert "more than the limit max_seconds = 0.01 s" in msg and "max_seconds=math.inf" in msg
    assert compiled.trace_count() == before + 1  # the pilot only: the job never compiled
    # the same for simulate and for a sweep's pilot: at most the pilot compiles
    before = compiled.trace_count()
    with pytest.raises(ValueError, match=r"^simulate: n_runs = 1 run with t_final = 200 s"):
        rovctl.simulate(blk, 200.0, backend="jax", max_seconds=0.01)
    assert compiled.trace_count() <= before + 1
    before = compiled.trace_count()
    with pytest.raises(ValueError, match=r"^sweep: n_runs = 1 run with t_final = 200 s"):
        rovctl.sweep(blk, vary={"k": [1.0]}, t_final=200.0, max_seconds=0.01)
    assert compiled.trace_count() <= before + 1


def test_a_sweep_compiles_by_default_in_this_process():
    blk = _spring()
    vary = {"k": [1.0, 2.0, 3.0], "pos": [0.5, 1.0]}
    kw = dict(t_final=0.5, dt=1e-3, errors=("pos",), control=None, chunk_size=3)
    got = rovctl.sweep(blk, vary=vary, **kw)  # a loop object: no process pool for it
    want = rovctl.sweep(blk, vary=vary, executor="serial", backend="numpy", **kw)
    assert got.meta["backend"] == "jax" and want.meta["backend"] == "numpy"
    for name, w in want.metrics.items():
        np.testing.assert_allclose(got.metrics[name], w, rtol=RTOL, atol=0, err_msg=name)
