"""The compiled engine's kernels: the vehicle's blocks and the vectorised sin, cos and log.

The 6-DOF vehicle loop, the clipped thruster lag and the thrust allocation against the
NumPy engine (1e-9); :mod:`rovctl.core.vector_math` against NumPy's C library (1 ulp), its
special values, its fall-backs, and a batch large enough to run it, against the NumPy
engine; the same program on a GPU where there is one.
"""

import jax
import numpy as np
import pytest
from _engines import KEPT, assert_same, both_engines  # tests/isolated/, this file's folder

import rovctl
from rovctl.blocks import Block, cases
from rovctl.core import vector_math
from rovctl.engine import compiled


def test_vehicle_loop_compiles_and_equals_numpy():
    # the 6-DOF vehicle loop (computed torque + FTSMC per DOF) with per-run model error,
    # current and poses: the compiled program gives the NumPy engine's runs
    from rovctl.blocks.vehicles import vehicle_controller, vehicle_loop

    loop = vehicle_loop(vehicle_controller("ftsmc", warn=False))
    rng = np.random.default_rng(3)
    n = 3
    opts = dict(
        x0={"vehicle_x": rng.uniform(-1, 1, n), "vehicle_psi": rng.uniform(-0.5, 0.5, n)},
        params={
            "Vc_N": rng.uniform(-0.2, 0.2, n),
            "controller.m_hat": rng.uniform(12, 15, n),
            "controller.zg_hat": 0.01,
        },
        dt=5e-3,
        outputs=["x", "psi", "tau_X", "a_psi"],
        progress=False,
        solver="ode1",  # one stage traced: the compilation of this large loop stays short
    )
    want = rovctl.simulate_batch(loop, 0.2, **opts)
    got = rovctl.simulate_batch(loop, 0.2, backend="jax", **opts)
    assert_same(got, want)


def test_the_thruster_lag_compiles_and_saturates_as_in_numpy():
    # commands beyond the box (-10, 20) N: the clipped first-order lag of both engines
    from rovctl.blocks.vehicles import thruster_lag

    lag = thruster_lag(0.05, n=2, f_min=-10.0, f_max=20.0)
    got, _ = both_engines(
        lag, 0.2, x0={"f1": [0.0, 5.0]}, inputs=lambda t: [30 * np.sin(20 * t), -15]
    )
    assert got.signal("f2").min() < -9.0  # driven to the lower limit (-10 N), not -15 N
    assert got.signal("f2").min() > -10.0


def test_the_thrust_allocator_compiles_and_equals_numpy(quiet):
    # the allocation (pseudo-inverse, and the bounded active-set step once a force leaves
    # its box) into the per-thruster lag, one thruster failed, asymmetric boxes: a wrench
    # that grows from well inside the box to beyond it, on both engines
    from rovctl.blocks.loops import assemble_by_name
    from rovctl.blocks.vehicles import ThrusterAllocation, thrust_allocator, thruster_lag

    failed = [False] * 4 + [True] + [False] * 3
    alloc = ThrusterAllocation(f_min=-40.2, f_max=[51.5] * 7 + [30.0], failed=failed)
    blocks = [thrust_allocator(alloc), thruster_lag(0.03, f_min=alloc.f_min, f_max=alloc.f_max)]
    loop = assemble_by_name(blocks, None, None, blocks, "alloc_loop")
    amp = [120.0, 90.0, 200.0, 12.0, 10.0, 25.0]
    inputs = {
        f"tau_{w}": (lambda t, a=a, i=i: a * (0.1 + 3.0 * t) * np.sin(9.0 * t + i))
        for i, (w, a) in enumerate(zip("XYZKMN", amp, strict=True))
    }
    got, want = both_engines(
        loop, 0.5, dt=1e-2, inputs=inputs, x0={"thrusters_f1": [0.0, 3.0]}, progress=False
    )
    commands = np.stack([want.signal(f"f{i}_c") for i in range(1, 9)])
    assert np.all(commands[4] == 0.0) and np.all(got.signal("f5_c") == 0.0)
    at_limit = np.isclose(commands, 51.5, atol=1e-9) | np.isclose(commands, -40.2, atol=1e-9)
    at_limit[7] |= np.isclose(commands[7], 30.0, atol=1e-9)
    share = at_limit.any(axis=0).mean(axis=-1)  # 0.76 of the samples
    assert not at_limit[:, :, 0].any() and np.all((share > 0.3) & (share < 0.9))  # both cases
    assert commands[7].max() <= 30.0  # thruster 8's own box


def _gpus() -> list:
    try:
        return jax.devices("gpu")
    except RuntimeError:  # JAX's CPU build, or no GPU
        return []


def _ulps(got, want):
    """|got - want| in units in the last place of ``want`` (0 where both are equal)."""
    got, want = np.asarray(got), np.asarray(want)
    same = (got == want) | (np.isnan(got) & np.isnan(want))
    return np.where(same, 0.0, np.abs(got - want) / np.spacing(np.abs(want)))


@pytest.fixture(scope="module")
def vf():
    return vector_math.vector_functions(jax.numpy, jax.lax)  # each call runs in x64_scope


def test_vector_sin_cos_log_within_one_ulp_of_the_c_library(vf):
    # NumPy calls the C library (glibc: correctly rounded to within 1 ulp)
    rng = np.random.default_rng(7)
    lim = vector_math.REDUCTION_LIMIT
    x = np.concatenate(
        [
            rng.uniform(-10.0, 10.0, 100_000),
            rng.uniform(-lim, lim, 100_000),
            np.arange(-3000, 3000) * (np.pi / 2),  # near the zeros: the reduction's test
            np.arange(-3000, 3000) * (np.pi / 2) + np.pi / 4,  # the kernels' edge
            10.0 ** rng.uniform(-300.0, 0.0, 20_000),
        ]
    )
    with compiled.x64_scope():
        for got, want in ((vf.sin, np.sin), (vf.cos, np.cos)):
            assert _ulps(jax.jit(got)(x), want(x)).max() <= 1.0
        # normal positive numbers (XLA's CPU code flushes subnormals to zero)
        y = np.concatenate(
            [
                10.0 ** rng.uniform(-307.5, 308.2, 200_000),
                rng.uniform(0.5, 2.0, 100_000),
                1.0 + rng.uniform(-1e-7, 1e-7, 10_000),
                [np.finfo(float).tiny, np.finfo(float).max, 1.0, 2.0, 0.5],
            ]
        )
        assert _ulps(jax.jit(vf.log)(y), np.log(y)).max() <= 1.0


def test_vector_functions_special_values_are_the_c_librarys(vf):
    x = np.array([0.0, -0.0, np.inf, -np.inf, np.nan, -1.0, 1e-300, -1e-300] * 8)
    assert x.size >= vector_math.MIN_SIZE  # the polynomials, not jax.numpy
    with compiled.x64_scope(), np.errstate(invalid="ignore", divide="ignore"):
        for got, want in ((vf.sin, np.sin), (vf.cos, np.cos), (vf.log, np.log)):
            g, w = np.asarray(jax.jit(got)(x)), want(x)
            np.testing.assert_array_equal(g, w)
            np.testing.assert_array_equal(np.signbit(g), np.signbit(w))  # sin(-0) = -0


def test_far_arguments_and_small_arrays_go_to_jax_numpy(vf):
    far = np.linspace(-4.0, 4.0, 64)
    far[5] = 3.0 * vector_math.REDUCTION_LIMIT  # one far element: the whole array
    small = np.linspace(-4.0, 4.0, vector_math.MIN_SIZE - 1)
    with compiled.x64_scope():
        for x in (far, small):
            for got, want in ((vf.sin, jax.numpy.sin), (vf.cos, jax.numpy.cos)):
                np.testing.assert_array_equal(jax.jit(got)(x), jax.jit(want)(x))
        pos = np.abs(small) + 0.1
        np.testing.assert_array_equal(jax.jit(vf.log)(pos), jax.jit(jax.numpy.log)(pos))


def test_a_large_batch_runs_the_vector_functions_and_equals_numpy(quiet, monkeypatch):
    traced = []
    kernel = vector_math._kernel_sin
    monkeypatch.setattr(vector_math, "_kernel_sin", lambda *a: traced.append(1) or kernel(*a))
    n = 4 * vector_math.MIN_SIZE  # two chunks of 2 MIN_SIZE on two cores, one on one
    rng = np.random.default_rng(3)
    x0 = {"plant_theta": rng.uniform(3.0, 6.0, n), "plant_q": rng.uniform(-3.0, 0.0, n)}
    loop = cases.design_loop("ntsmc1")  # sin, cos (the disturbance) and powers of errors
    both_engines(loop, 0.3, x0=x0, params={"plant.b": rng.uniform(1.8, 2.2, n)}, **KEPT)
    assert traced  # the polynomials were compiled into the program


def _far_angle():
    """x' = 1, y = sin x + cos x from x0 beyond the three-part reduction's range."""
    return Block(
        lambda t, x, u, p, m: [1.0 + 0.0 * x[0]],
        lambda t, x, u, p, m: [m.sin(x[0]) + m.cos(x[0])],
        params={},
        inputs=[],
        outputs=["y"],
        states=["x"],
        name="far",
    )


def test_far_angles_in_a_large_batch_equal_numpy():
    n = 4 * vector_math.MIN_SIZE
    x0 = np.linspace(0.0, 2.0, n)
    # where the polynomials' reduction is wrong: from about 1e17 rad, even with the fused
    # multiply-adds XLA emits (they keep it exact far past REDUCTION_LIMIT); without the
    # fall-back to jax.numpy this run's y is off by up to 0.09
    x0[-1] = 1e17
    kw = dict(x0={"x": x0}, outputs=["y"], errors=("y",), control=None, settling={"y": 0.1})
    both_engines(_far_angle(), 0.1, **kw)


@pytest.mark.skipif(not _gpus(), reason="needs a GPU and JAX's GPU build (jax[cuda12])")
def test_a_batch_on_the_gpu_equals_numpy(quiet):
    # the same program on the GPU: a batch goes one chunk per GPU, equal to NumPy to 1e-9
    assert compiled._devices(jax)[0].platform == "gpu"
    loop = rovctl.blocks.thesis_loop("ntsmc1")
    x0 = {"plant_theta": np.linspace(4.0, 6.0, 32)}
    got = rovctl.simulate_batch(loop, 1.0, x0=x0, backend="jax", metrics_only=True)
    want = rovctl.simulate_batch(loop, 1.0, x0=x0, backend="numpy", metrics_only=True)
    for name in ("IAE_e1", "ISV"):
        np.testing.assert_allclose(got.metrics[name], want.metrics[name], rtol=1e-9)
