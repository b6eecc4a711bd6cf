"""The compiled engine (simulate_batch(..., backend='jax')): the NumPy engine's numbers.

Every expected value comes from the NumPy batch engine (an independent implementation of
the same plan: in-place NumPy ufuncs, Python control flow, compacted arrays for dead runs)
or from a closed form; the compiled engine must agree to 1e-9 relative. The runs are
short and the batches small: each distinct loop is one compilation.
"""

import dataclasses
import sys

import control as ct
import jax
import numpy as np
import pytest
from _engines import KEPT, RTOL, assert_same, both_engines  # tests/isolated/, this file's folder
from _user_systems import pendulum_loop  # tests/ is on sys.path (see test_compiled.py)

import rovctl
from rovctl.blocks import DESIGN_NAMES, Block, cases
from rovctl.core import BackendFallbackWarning
from rovctl.core.backend import JAX_EXTRA
from rovctl.engine import compiled
from rovctl.engine.solvers import FixedStepSolver
from rovctl.studies import digital
from rovctl.studies.comparison import design_factories


def _mismatch(n=3):
    rng = np.random.default_rng(20)
    x0 = {"plant_theta": rng.uniform(3.0, 6.0, n), "plant_q": rng.uniform(-3.0, 0.0, n)}
    return x0, {"plant.b": rng.uniform(1.8, 2.2, n), "a1_hat": 0.65}


# one loop object per design: its compiled program is built once for this file
LOOPS = {d: cases.design_loop(d) for d in DESIGN_NAMES}


@pytest.mark.parametrize("design", DESIGN_NAMES)
def test_every_design_equals_numpy(design, quiet):
    x0, params = _mismatch()
    both_engines(LOOPS[design], 0.5, x0=x0, params=params, **KEPT)


def test_new_values_do_not_recompile(quiet):
    loop = LOOPS["ntsmc1"]
    x0, params = _mismatch()
    rovctl.simulate_batch(loop, 0.5, x0=x0, params=params, backend="jax", **KEPT)
    before = compiled.trace_count()
    rng = np.random.default_rng(1)
    x0 = {"plant_theta": rng.uniform(-2.0, 2.0, 3), "plant_q": rng.uniform(0.0, 1.0, 3)}
    params = {"plant.b": rng.uniform(1.0, 3.0, 3), "a1_hat": 0.5}
    other = dict(KEPT, settling={"e1": 0.2, "s": 0.5}, x0=x0, params=params)
    got = rovctl.simulate_batch(loop, 0.5, backend="jax", **other)
    assert compiled.trace_count() == before  # new gains, states, tolerances: same program
    assert_same(got, rovctl.simulate_batch(loop, 0.5, backend="numpy", **other))
    # the counter does count: a new loop is one more program
    rovctl.simulate_batch(rovctl.blocks.sig_half_system(), 0.1, x0={"x": [1.0]}, backend="jax")
    assert compiled.trace_count() == before + 1


@pytest.mark.parametrize(
    "first,second", [("thesis_observer", "thesis_observer_n1"), ("super_twisting", None)]
)
def test_observer_loops_equal_numpy(first, second):
    loop = cases.observer_case_loop(cases.case_observer(first))
    kw = dict(
        outputs=["theta_hat", "q_hat", "q"],
        errors=("observer.theta_hat", "q_hat"),
        control=None,
        settling={"q_hat": 1.0},
    )
    both_engines(loop, 0.5, **kw)
    before = compiled.trace_count()
    # the case's other observer of the same equations differs in parameters only: they
    # are inputs of the program, so it runs without a new compilation
    other = cases.case_observer(second or "super_twisting_theorem_gains").params
    keys = ("obs_n",) if second else ("st_k1", "st_k2")
    both_engines(loop, 0.5, params={k: other[k] for k in keys}, **kw)
    assert compiled.trace_count() == before


def _user_block():
    """A user's own plant written against m: a spring with Coulomb friction."""

    def step(t, x, u, p, m):
        pos, vel = x
        acc = -p["k"] * pos - p["c"] * vel - p["mu"] * m.sign(vel) + u[0]
        outside = m.where(abs(pos) > 0.5, 1.0, 0.0)
        return [vel, acc], [pos, vel, outside, m.cos(m.time.sin(t)) * pos]

    return Block(
        None,
        None,
        step=step,
        params={"k": 4.0, "c": 0.4, "mu": 0.2},
        inputs=["f"],
        outputs=["pos", "vel", "outside", "mixed"],
        states=["pos", "vel"],
        name="user",
        initial_state=[1.0, 0.0],
        depends={"pos": (), "vel": (), "outside": (), "mixed": ()},
    )


def test_user_block_with_an_input_on_the_grid():
    blk = _user_block()
    t = rovctl.engine.fixed_grid(0.0, 1.0, 1e-3)
    both_engines(
        blk,
        1.0,
        x0={"pos": [1.0, -0.5, 2.0, 0.2]},
        params={"k": np.array([4.0, 1.0, 9.0, 2.5])},
        inputs=np.sin(3.0 * t) + (t > 0.5),
        errors=("pos", "vel"),
        control="user.f",
        settling={"pos": 0.1, "outside": 0.5},
    )


def _blow_up():
    """x' = x^2: from x0 > 0 it leaves every finite range at t = 1/x0."""
    return Block(
        lambda t, x, u, p, m: [x[0] * x[0]],
        None,
        params={},
        inputs=[],
        outputs=["x"],
        states=["x"],
        name="blow",
    )


def test_non_finite_runs_stop_as_in_numpy():
    x0 = {"x": [0.4, 2.0, -1.0, 4.0]}
    kw = dict(x0=x0, dt=1e-3, errors=("x",), control=None, settling={"x": 0.5})
    with pytest.warns(RuntimeWarning, match="2 of 4 runs went non-finite"):
        got, _ = both_engines(_blow_up(), 1.0, **kw)
    np.testing.assert_array_equal(got.finite, [True, False, True, False])
    # blown up within a few steps of the singularity t = 1/x0 (RK4 overshoots it)
    assert 0.5 - 1e-3 <= got.nonfinite_time[1] <= 0.55
    assert 0.25 - 1e-3 <= got.nonfinite_time[3] <= 0.3
    assert np.isnan(got.metrics["IAE_x"][[1, 3]]).all()
    # x(t) = x0 / (1 - x0 t) for the finite runs: IAE of x0 = 0.4 is ln(1/(1 - 0.4))
    assert abs(got.metrics["IAE_x"][0] - np.log(1.0 / 0.6)) < 1e-6
    assert np.isnan(got.outputs[1, 0, got.time >= got.nonfinite_time[1]]).all()


class Ralston(FixedStepSolver):
    """Ralston's second-order method: a user's tableau with a coefficient 2/3."""

    A = np.array([[0.0, 0.0], [2.0 / 3.0, 0.0]])
    B = np.array([0.25, 0.75])
    C = np.array([0.0, 2.0 / 3.0])
    order = 2
    n_stages = 2


@pytest.mark.parametrize("solver", ["ode1", "ode2", "ode3", "ode4", "ode5", Ralston])
def test_every_tableau_equals_numpy(solver):
    sta = rovctl.blocks.super_twisting_error_system()
    both_engines(sta, 0.5, x0={"e1": [1.0, -2.0], "e2": [0.0, 1.0]}, solver=solver, errors=("e1",))


def test_decimated_series_and_a_shortened_last_step():
    sta = rovctl.blocks.super_twisting_error_system()
    got, _ = both_engines(sta, 1.0005, x0={"e1": [1.0, -2.0]}, decimate=3, settling={"e1": 0.01})
    assert got.time[-1] == 0.999  # point 999 of 1002; the last, 1.0005, is not a multiple of 3


def test_a_batch_split_over_the_cores(monkeypatch):
    sta = rovctl.blocks.super_twisting_error_system()
    kw = dict(x0={"e1": np.linspace(-2.0, 2.0, 5)}, errors=("e1",), settling={"e1": 0.1})
    device = jax.local_devices()[0]
    monkeypatch.setattr(compiled, "_devices", lambda jax: [device, device])
    monkeypatch.setattr(compiled, "MIN_RUNS_PER_CHUNK", 2)
    before = compiled.trace_count()
    split = rovctl.simulate_batch(sta, 0.5, backend="jax", **kw)  # chunks of 3 and 2 (+1)
    assert compiled.trace_count() == before + 1  # one program for both chunks
    assert_same(split, rovctl.simulate_batch(sta, 0.5, backend="numpy", **kw))


def test_float64_is_scoped():
    assert not jax.config.jax_enable_x64
    rovctl.simulate_batch(rovctl.blocks.sig_half_system(), 0.1, x0={"x": [1.0]}, backend="jax")
    assert not jax.config.jax_enable_x64
    assert jax.numpy.zeros(1).dtype == np.float32


# --- what does not compile ----------------------------------------------------------------


def test_unknown_backend():
    with pytest.raises(ValueError, match=r"backend must be one of \['numpy', 'jax', 'auto'\]"):
        rovctl.simulate_batch(rovctl.blocks.sig_half_system(), 0.1, backend="gpu")


def test_without_jax(monkeypatch):
    monkeypatch.setitem(sys.modules, "jax", None)
    monkeypatch.setattr(rovctl.core.backend, "_JAX", None)
    monkeypatch.setattr(compiled, "_NO_JAX_SAID", [False])  # said once per process
    blk = rovctl.blocks.sig_half_system()
    with pytest.raises(ImportError, match=r"pip install 'rovctl\[jax\]'"):
        rovctl.simulate_batch(blk, 0.1, x0={"x": [1.0]}, backend="jax")
    with pytest.warns(BackendFallbackWarning, match=r"JAX is not installed") as rec:
        res = rovctl.simulate_batch(blk, 0.1, x0={"x": [1.0]}, backend="auto")
    assert len(rec) == 1 and JAX_EXTRA in str(rec[0].message)
    # x' = -sig^(1/2)(x) from 1: sqrt(x) = 1 - t/2, so x(0.1) = 0.95^2
    assert abs(res.outputs[0, 0, -1] - 0.95**2) < 1e-12


def _untraceable():
    # float() of a signal: fine on the NumPy paths, not in a traced program
    return Block(
        lambda t, x, u, p, m: [-float(np.asarray(x[0]).ravel()[0])],
        None,
        params={},
        inputs=[],
        outputs=["x"],
        states=["x"],
        name="floaty",
        initial_state=[1.0],
    )


@pytest.mark.parametrize(
    "make,name",
    [(pendulum_loop, "'pendulum'"), (_untraceable, "block 'floaty' does not compile")],
)
def test_a_loop_that_cannot_compile(make, name):
    loop = make()
    with pytest.raises(rovctl.engine.compiled.CompileError, match=name):
        rovctl.simulate_batch(loop, 0.2, backend="jax")
    with pytest.warns(BackendFallbackWarning, match=name) as rec:
        got = rovctl.simulate_batch(loop, 0.2, backend="auto")
    assert len(rec) == 1
    assert_same(got, rovctl.simulate_batch(loop, 0.2, backend="numpy"))


def test_what_the_compiled_engine_refuses():
    # a user's own NumPy functions in a discrete-time system, alone or sampled
    lag = ct.nlsys(lambda t, x, u, p: -x + u, lambda t, x, u, p: x, inputs=1, outputs=1, states=1)
    step = ct.nlsys(lambda t, x, u, p: 0.5 * x + u, None, inputs=1, outputs=1, states=1, dt=0.01)
    for system, name in (
        (rovctl.discretize(lag, 0.01, name="held"), r"'sys\[\d+\]' \(inside 'held'\)"),
        (step, r"system 'sys\[\d+\]' is a NonlinearIOSystem"),
    ):
        with pytest.raises(rovctl.engine.compiled.CompileError, match=name):
            rovctl.simulate_batch(system, 0.1, backend="jax")
        with pytest.warns(BackendFallbackWarning, match=name) as rec:
            got = rovctl.simulate_batch(system, 0.1, backend="auto")
        assert len(rec) == 1
        assert_same(got, rovctl.simulate_batch(system, 0.1, backend="numpy"))


# --- sampled loops, callable inputs, rates, values at settling --------------------------------


@pytest.mark.parametrize("design,Ts,delay", [("ntsmc2", 1e-3, 0), ("antsmc2", 2e-2, 1)])
def test_the_digital_study_loops_equal_numpy(design, Ts, delay, quiet):
    # the loops and batches of rovctl reproduce digital (short): one substep of the plant
    # per sample (1 ms) or twenty, the difference of q for the qdot designs, the variants'
    # per-run saturation limits and noise levels, the seeded noise of both sensors
    make = design_factories()[design]
    qdot = "difference" if "qdot" in make().input_labels else None
    (names, params), *_ = [
        (v, p) for d, _, v, p in digital._variant_runs(digital.VARIANTS) if d == delay
    ]
    loop = rovctl.sampled_loop(
        make(),
        rovctl.rov_pitch_plant(0.6, 3.0, 2.0, x0=cases.THESIS_X0),
        Ts,
        disturbance=rovctl.blocks.state_disturbance(0.1, 0.1),
        u_max=digital.U_MAX,
        delay=delay,
        noise_std=digital.THETA_NOISE,
        q_noise_std=digital.Q_NOISE,
        qdot=qdot,
    )
    kept = [y for y in digital._KEPT if y in loop.output_labels]
    both_engines(loop, 1.0, n_runs=len(names), params=params, outputs=kept, settling={"e1": 0.01})


def test_the_digital_study_on_the_compiled_engine(monkeypatch, quiet):
    # two batches (with and without the delay) compiled and run at once, from threads
    monkeypatch.setattr(digital, "COMPILED_WORKERS", 2)
    kw = dict(designs=["ntsmc1"], Ts=[0.05], variants=["ideal", "delay"], t_final=5.5)
    got = digital.digital_study(backend="jax", **kw)
    want = digital.digital_study(backend="numpy", **kw)
    for v in kw["variants"]:
        g, w = got["runs"]["ntsmc1"][v][0], want["runs"]["ntsmc1"][v][0]
        for name in digital.METRICS:
            np.testing.assert_allclose(g[name], w[name], rtol=RTOL, atol=0, err_msg=name)
        assert {k: b["holds"] for k, b in g["bounds"].items()} == {
            k: b["holds"] for k, b in w["bounds"].items()
        }


def _every_hardware_block():
    return rovctl.sampled_loop(
        rovctl.antsmc1(warn=False),
        Ts=5e-3,
        u_max=8.0,
        delay=2,
        rate_limit=400.0,
        actuator_tau=0.02,
        noise_std=1e-3,
        q_noise_std=5e-3,
        noise_bandwidth=20.0,
        noise_seed=7,
        quantization=2e-3,
    )


def test_a_sampled_loop_with_every_hardware_block_equals_numpy(quiet):
    loop = _every_hardware_block()  # d is a loop input: a callable of t here
    kw = dict(
        x0={"plant_theta": [1.0, 0.5, -0.3]},
        params={"noise.noise_std": np.array([0.0, 1e-3, 3e-3]), "rate_limit.rate": 400.0},
        inputs=lambda t: 0.2 * np.sin(3.0 * t),
        settling={"e1": 0.05},
    )
    got, _ = both_engines(loop, 0.5, **kw)
    assert np.ptp(got.signal("theta_m")[:, 10] - got.signal("theta")[:, 10]) > 0  # noisy
    before = compiled.trace_count()
    # other noise levels, limits and input values of the same shapes: the same program
    kw["params"] = {"noise.noise_std": np.array([2e-3, 0.0, 1e-3]), "rate_limit.rate": 50.0}
    kw["inputs"] = lambda t: 0.1 + 0.0 * t
    both_engines(loop, 0.5, **kw)
    assert compiled.trace_count() == before


def test_a_sampled_loop_at_other_sample_times_runs_the_same_program(quiet):
    # the same systems and options at 2, 5 and 1 ms: the sample time, the plant's
    # substeps per sample (2, 5, 1), the rate limit per sample, the difference of q and
    # the band-limited noise (its filter depends on Ts) are inputs of one program
    controller = rovctl.ntsmc2()
    plant = rovctl.rov_pitch_plant(0.6, 3.0, 2.0, x0=cases.THESIS_X0)
    wind = rovctl.blocks.state_disturbance(0.1, 0.1)

    def loop(Ts, ctrl=controller):
        return rovctl.sampled_loop(
            ctrl,
            plant,
            Ts,
            disturbance=wind,
            u_max=8.0,
            delay=1,
            rate_limit=300.0,
            noise_std=1e-3,
            q_noise_std=5e-3,
            noise_bandwidth=50.0,
            qdot="difference",
        )

    kw = dict(
        n_runs=2,
        params={"noise.noise_std": np.array([0.0, 2e-3]), "saturation.u_max": 6.0},
        outputs=["theta", "theta_m", "qdot_m", "u"],
        settling={"e1": 0.5},
    )
    both_engines(loop(2e-3), 0.25, **kw)
    before = compiled.trace_count()
    for Ts in (5e-3, 1e-3):
        got, _ = both_engines(loop(Ts), 0.25, **kw)
        assert got.time[1] == Ts
    assert compiled.trace_count() == before
    # the systems are compared by identity: another controller object (of equal gains)
    # makes another structure, and another program
    assert loop(5e-3).sampled_structure == loop(1e-3).sampled_structure
    assert loop(5e-3, ctrl=rovctl.ntsmc2()).sampled_structure != loop(5e-3).sampled_structure


def test_callable_inputs_at_every_stage_time(quiet):
    free = rovctl.tracking_loop(rovctl.ntsmc1(warn=False))  # d is a loop input
    # ode4: stages at c = 1/2 (twice) and c = 1, each reading the callable at its own time
    both_engines(free, 0.5, inputs=lambda t: 0.3 * np.sin(7.0 * t), **KEPT)


def test_rates_and_values_at_settling_equal_numpy(quiet):
    x0, params = _mismatch()
    kw = dict(
        x0=x0,
        params=params,
        outputs=["theta", "q", "u", "s"],
        rates=["q", "u", "s"],
        settling={"e1": 2.5, "s": 1.0},
        at_settle={"e1": ["u", "theta"], "s": ["q"]},
    )
    run = rovctl.engine.batch.run_batch
    want = run(LOOPS["ntsmc1"], 0.5, backend="numpy", **kw)
    got = run(LOOPS["ntsmc1"], 0.5, backend="jax", **kw)
    assert np.isfinite(want.metrics["u_at_settle_e1"]).all()  # every run settles
    kept = {y: want.output_labels.index(y) for y in kw["outputs"]}
    rated = [want.output_labels.index(f"d({y})/dt") for y in kw["rates"]]
    plain = want.outputs[:, list(kept.values())]
    both = (
        dataclasses.replace(
            got, outputs=got.outputs[:, list(kept.values())], output_labels=list(kept)
        ),
        dataclasses.replace(want, outputs=plain, output_labels=list(kept)),
    )
    assert_same(*both)  # every metric (the values at settling too) and signal to 1e-9
    # a rate is the difference quotient (y(x + eps f) - y(x)) / eps: the two engines' y,
    # equal to rounding (measured here), differ by at most that, twice, over eps
    for y, j in zip(kw["rates"], rated, strict=True):
        dy = np.abs(got.signal(y) - want.signal(y)).max()
        err = np.abs(got.outputs[:, j] - want.outputs[:, j]).max()
        scale = np.abs(want.outputs[:, j]).max()
        assert err <= 2.0 * dy / rovctl.engine.replay.RATE_STEP + RTOL * scale, (y, err, dy)


# --- blocks of time alone that call NumPy: tabulated on the host ------------------------------


def _lag(name="lag"):
    """x' = -2 x + r + d, a Block written against m (it compiles)."""
    return Block(
        lambda t, x, u, p, m: [-2.0 * x[0] + u[0] + u[1]],
        None,
        params={},
        inputs=["r", "d"],
        outputs=["x"],
        states=["x"],
        name=name,
        initial_state=[0.5],
    )


def _numpy_signals(dt=None):
    """A rovctl reference of np.sin (a Block that does not trace) and a user's nlsys d(t).

    d(t) = a wave(t), both parameters of the nlsys (a number and a function of t).
    """
    ref = rovctl.blocks.reference(
        lambda t: np.sin(3.0 * t) + 0.5 * np.cos(7.0 * t), outputs=["r", "rd", "rdd"]
    )
    dist = ct.nlsys(
        None,
        lambda t, x, u, p: [p["a"] * p["wave"](t)],
        inputs=0,
        outputs=["d"],
        params={"a": 0.2, "wave": lambda t: np.sin(11.0 * t)},
        name="dist",
        **({} if dt is None else {"dt": dt}),
    )
    return ref, dist


def _time_only_loop():
    ref, dist = _numpy_signals()
    return ct.interconnect([_lag(), ref, dist], inplist=[], outlist=["lag.x", "r", "d"])


@pytest.mark.parametrize("solver", ["ode2", "ode3", "ode4", "ode5", Ralston])
def test_blocks_of_time_alone_are_read_at_every_stage_time(solver):
    # the NumPy reference and disturbance, tabulated at the grid points and every stage
    loop = _time_only_loop()
    from rovctl.engine.compiled_sampled import flatten
    from rovctl.engine.compiled_tables import tabulated

    plan = rovctl.engine.plan.loop_plan(loop)
    flat = flatten(plan, [dict(p.params) for p in plan.parts], [])
    assert [p.name for p in tabulated(jax, plan, flat).values()] == ["reference", "dist"]
    kw = dict(x0={"lag_x": [0.5, -1.0]}, solver=solver, dt=0.01, settling={"lag.x": 0.05})
    both_engines(loop, 0.3, **kw)


def test_a_time_only_block_that_traces_is_not_tabulated():
    from rovctl.engine.compiled_sampled import flatten
    from rovctl.engine.compiled_tables import tabulated

    plan = rovctl.engine.plan.loop_plan(LOOPS["ntsmc1"])  # thesis_reference: against m
    flat = flatten(plan, [dict(p.params) for p in plan.parts], [])
    assert tabulated(jax, plan, flat) == {}


def test_a_time_only_block_with_a_per_run_parameter_is_probed_once_per_shape():
    # a Block of time alone written against m, its amplitude per run: it traces (no
    # table), and new arrays of the same shape reuse the probe's answer (not one entry,
    # holding its array, per call)
    from rovctl.engine.compiled_tables import _TRACEABLE

    wave = Block(
        None,
        lambda t, x, u, p, m: [p["a"] * m.sin(3.0 * t), 0.1 * m.cos(2.0 * t)],
        params={"a": 1.0},
        inputs=[],
        outputs=["r", "d"],
        states=[],
        name="wave",
        depends={"r": (), "d": ()},
    )
    loop = ct.interconnect([_lag(), wave], inplist=[], outlist=["lag.x", "r"])
    x0 = {"lag_x": [0.5, -1.0]}
    for i in range(3):
        both_engines(loop, 0.2, x0=x0, params={"wave.a": np.array([0.5, 2.0]) + i})
    assert len(_TRACEABLE[wave]) == 1


def test_a_sampled_loop_with_blocks_of_time_alone():
    # inside the discretized world (RK4, 2 substeps: every substep's stages) and one of
    # the sampled loop's own subsystems (read at the samples)
    ref, _ = _numpy_signals()
    _, dist = _numpy_signals(dt=0.02)
    world = ct.interconnect(
        [_lag(), ref],
        inplist=["lag.d"],
        inputs=["d"],
        outlist=["lag.x", "reference.r"],
        outputs=["x", "r"],
    )
    world = rovctl.discretize(world, 0.02, method="ode4", substeps=2, name="world")
    loop = ct.interconnect([world, dist], inplist=[], outlist=["x", "r", "d"], name="held")
    both_engines(loop, 0.4, x0={"world_lag_x": [0.5, -1.0]})


def test_time_only_parameters_one_per_batch():
    loop = _time_only_loop()
    x0 = {"lag_x": [0.5, -1.0]}
    both_engines(loop, 0.2, x0=x0)
    before = compiled.trace_count()
    # another amplitude, another function of t: another table, the same program
    both_engines(loop, 0.2, x0=x0, params={"dist.a": 0.7, "dist.wave": lambda t: np.cos(5.0 * t)})
    assert compiled.trace_count() == before
    per_run = {"dist.a": np.array([0.1, 0.3])}  # a table per run: refused, named
    why = r"system 'dist' has no inputs and no states .* parameter 'a' varies per run"
    with pytest.raises(rovctl.engine.compiled.CompileError, match=why):
        rovctl.simulate_batch(loop, 0.2, x0=x0, params=per_run, backend="jax")
    with pytest.warns(BackendFallbackWarning, match=why) as rec:
        got = rovctl.simulate_batch(loop, 0.2, x0=x0, params=per_run, backend="auto")
    assert len(rec) == 1
    assert_same(got, rovctl.simulate_batch(loop, 0.2, x0=x0, params=per_run, backend="numpy"))


def test_tables_that_would_not_fit_are_refused_before_they_are_made(monkeypatch):
    # 400 s at 1 ms by RK4: 4 outputs x 400001 points x 4 stages x 8 B = 51 MB > 0.8 x 50 MiB
    monkeypatch.setattr(rovctl.engine.settings, "available_memory", lambda: 50 * 2**20)
    loop, kw = _time_only_loop(), dict(dt=1e-3, metrics_only=True, errors=("lag.x",))
    why = r"t_final = 400 s with dt = 0.001 s .* the tables of 'reference', 'dist'"
    with pytest.raises(rovctl.engine.compiled.CompileError, match=why):
        rovctl.simulate_batch(loop, 400.0, backend="jax", **kw)


def test_a_block_with_an_input_that_calls_numpy_still_does_not_compile():
    ref, _ = _numpy_signals()
    shaper = ct.nlsys(
        None, lambda t, x, u, p: [np.tanh(u[0])], inputs=["r"], outputs=["d"], name="shaper"
    )
    loop = ct.interconnect([_lag(), ref, shaper], inplist=[], outlist=["lag.x"])
    name = r"system 'shaper' is a NonlinearIOSystem"
    with pytest.raises(rovctl.engine.compiled.CompileError, match=name):
        rovctl.simulate_batch(loop, 0.1, backend="jax")
    with pytest.warns(BackendFallbackWarning, match=name) as rec:
        rovctl.simulate_batch(loop, 0.1, backend="auto")
    assert len(rec) == 1


def _hidden_feedthrough():
    """A sampled block whose output z reads v only past 1.05e7, where no probe lands."""
    inner = Block(
        lambda t, x, u, p, m: [0.0 * x[0]],
        lambda t, x, u, p, m: [x[0], m.where(abs(u[0]) > 1.05e7, 1.0, 0.0 * x[0]), u[0]],
        params={},
        inputs=["v"],
        outputs=["y", "z", "w"],
        states=["y"],
        name="a",
        initial_state=[1.0],
    )
    gain = Block(
        None,
        lambda t, x, u, p, m: [1e8 * m.time.number(t) * u[0]],
        params={},
        inputs=["y"],
        outputs=["v"],
        states=[],
        name="b",
        dt=0.01,
    )
    a = rovctl.discretize(inner, 0.01, method="euler")
    return ct.interconnect([a, gain], inplist=[], outlist=["a.y", "a.z", "a.w"], name="hidden")


def test_a_probed_feedthrough_that_fails_is_reported_as_by_numpy():
    # a is evaluated for y and z (probed: z reads nothing), then b, then a for w; z
    # changes when v = 1e8 t exceeds 1.05e7: first at t = 0.11 s
    loop = _hidden_feedthrough()
    for backend in ("numpy", "jax"):
        with pytest.raises(rovctl.core.FeedthroughError, match=r"'z' of system 'a' .* 0\.11 s"):
            rovctl.simulate_batch(loop, 0.2, backend=backend)


def test_a_process_pool_does_not_fork_once_jax_is_loaded():
    # JAX runs threads; forking a process with threads can deadlock the child
    from rovctl.engine.pools import make_executor

    pool, close = make_executor("process", 2)
    try:
        assert pool._mp_context.get_start_method() == "spawn"
    finally:
        close()
