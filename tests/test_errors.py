"""Errors that never hide: a user's bug propagates, only real overflow is a SimulationError,
values that are not numbers are TypeErrors, memory is checked before it is spent, empty
and impossible inputs name the argument, and the command line answers in one line."""

import math
import os
import subprocess
import sys
import time
import traceback
import tracemalloc
import warnings
from concurrent.futures import ProcessPoolExecutor

import control as ct
import numpy as np
import pytest

import rovctl
from rovctl.blocks import sig_half_system, thesis_loop
from rovctl.cli import main


@pytest.fixture
def loop(quiet):
    return thesis_loop("ntsmc1")


# --- a user's bug is the user's error ------------------------------------------------------


def _buggy(t, x, u, p):
    if t > 0.05:
        return [p["missing"]]  # KeyError: the user's bug
    return [-x[0]]


def _domain(t, x, u, p):
    return [math.sqrt(x[0] - 2.0)]  # ValueError (math domain error) at a finite state


@pytest.mark.parametrize("fused", [True, False])
def test_an_exception_in_a_user_function_propagates_as_itself(fused):
    sys_ = ct.nlsys(_buggy, None, inputs=0, outputs=1, states=1, name="buggy")
    with pytest.raises(KeyError, match="missing") as info:
        rovctl.simulate(sys_, 1.0, x0=[1.0], fused=fused)
    frames = traceback.extract_tb(info.value.__traceback__)
    assert any(f.name == "_buggy" for f in frames)  # its own traceback
    domain = ct.nlsys(_domain, None, inputs=0, outputs=1, states=1, name="domain")
    with pytest.raises(ValueError, match="math domain error"):
        rovctl.simulate(domain, 1.0, x0=[1.0], fused=fused)


def test_an_exception_in_a_user_function_propagates_from_a_batch():
    sys_ = ct.nlsys(_buggy, None, inputs=0, outputs=1, states=1, name="buggy")
    with pytest.raises(KeyError, match="missing"):
        rovctl.simulate_batch(sys_, 1.0, n_runs=3)


@pytest.mark.parametrize("fused", [True, False])
def test_real_overflow_is_a_simulation_error_with_its_time(fused, quiet):
    # b = -2 reverses the actuator: the loop blows up (near t = 3.3 s); the error carries
    # the time. A coarse step: the point is the error, not the accuracy of the run
    with pytest.raises(rovctl.SimulationError, match=r"t = \d") as info:
        rovctl.simulate(thesis_loop("ntsmc1"), 5.0, dt=1e-2, params={"b": -2.0}, fused=fused)
    assert 0.0 < info.value.time < 5.0


# --- numbers are numbers ---------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs,name",
    [
        (dict(t_final="20"), "t_final"),
        (dict(dt="1e-3"), "dt"),
        (dict(params={"k": "1"}), r"params\['k'\]"),
        (dict(params={"plant.b": "2"}), r"params\['plant.b'\]"),
        (dict(x0={"plant_theta": "5"}), r"x0\['plant_theta'\]"),
        (dict(x0=["5", 0, 0, 0]), "x0"),
    ],
)
def test_a_string_where_a_number_belongs_is_a_type_error(loop, kwargs, name):
    args = dict(t_final=0.1) | kwargs
    with pytest.raises(TypeError, match=name):
        rovctl.simulate(loop, **args)
    if "t_final" not in kwargs and "dt" not in kwargs:
        with pytest.raises(TypeError, match=name):
            rovctl.simulate_batch(loop, **args)


@pytest.mark.parametrize("factory", [rovctl.ntsmc1, rovctl.ntsmc2, rovctl.antsmc1])
@pytest.mark.parametrize("gain", ["k", "beta", "alpha1", "b_hat"])
def test_factories_reject_strings_instead_of_storing_them(factory, gain, quiet):
    with pytest.raises(TypeError, match=f"{gain} must be a real number"):
        factory(**{gain: "1"})
    # and store numbers as floats
    assert all(isinstance(v, float) for v in factory().params.values())


def test_validation_holds_on_python_controls_own_path(loop):
    # python-control calls each block's _update_params once per simulation
    T = rovctl.engine.fixed_grid(0.0, 0.01, 1e-3)
    X0 = rovctl.default_initial_state(loop)
    kw = dict(solve_ivp_method=rovctl.ODE4, solve_ivp_kwargs={"dt": 1e-3})
    with pytest.raises(ValueError) as via_pc:
        ct.input_output_response(loop, T, 0.0, X0, params={"k": -1}, **kw)
    with pytest.raises(ValueError) as via_rovctl:
        rovctl.simulate(loop, 0.01, params={"k": -1})
    assert str(via_pc.value) == str(via_rovctl.value) == "k must be >= 0, got -1"
    with pytest.warns(rovctl.TheoremConditionWarning, match=r"1 < alpha_\(2i\) < 2"):
        ct.input_output_response(loop, T, 0.0, X0, params={"alpha2": 2.5}, **kw)
    # the defaults, validated when the block was made, are not re-checked each run
    with warnings.catch_warnings():
        warnings.simplefilter("error", rovctl.TheoremConditionWarning)
        loop2 = thesis_loop("ntsmc2")
        ct.input_output_response(loop2, T, 0.0, rovctl.default_initial_state(loop2), **kw)


# --- memory is checked before it is spent --------------------------------------------------


def test_a_horizon_whose_series_cannot_fit_is_refused_before_allocation(loop):
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match=r"t_final = 1e\+09 s with dt = 0.001 s.*GiB"):
        rovctl.simulate(loop, 1e9)
    with pytest.raises(ValueError, match=r"t_final = 1e\+07 s.*12 signals x 100 runs"):
        rovctl.simulate_batch(loop, 1e7, n_runs=100)
    assert time.perf_counter() - t0 < 5.0  # refused, not attempted


def test_metrics_only_memory_does_not_grow_with_the_horizon():
    # A lone sig-half block at dt = 1e-4: grids of 5,001 and 20,001 points differ by
    # 120 kB; the metrics-only batch must not build them (nor any other array of the
    # horizon's size). Forward Euler: the memory does not depend on the method, and one
    # stage per step keeps the 25,000 steps cheap.
    blk = sig_half_system()

    def peak(t_final):
        tracemalloc.start()
        rovctl.simulate_batch(
            blk, t_final, dt=1e-4, solver="ode1", n_runs=2, errors=["x"], metrics_only=True
        )
        size = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        return size

    short, long = peak(0.5), peak(2.0)
    assert long - short < 100_000, (short, long)


# --- empty and impossible inputs -------------------------------------------------------


def test_empty_inputs_name_the_argument(loop):
    with pytest.raises(ValueError, match=r"x0\['plant_theta'\] is empty"):
        rovctl.simulate_batch(loop, 0.01, x0={"plant_theta": []})
    with pytest.raises(ValueError, match=r"params\['k'\] is empty"):
        rovctl.simulate_batch(loop, 0.01, params={"k": []})
    with pytest.raises(ValueError, match="vary is empty"):
        rovctl.sweep("ntsmc1", vary={})
    with pytest.raises(ValueError, match="seed must be an integer >= 0"):
        rovctl.sweep("ntsmc1", vary={"b": (1.0, 2.0)}, n_samples=2, seed=-1)
    with pytest.raises(ValueError, match="seed must be an integer >= 0"):
        rovctl.audit("sig_half", 2, -1)


def test_a_lambda_for_a_process_pool_is_refused_before_any_run(quiet):
    with (
        ProcessPoolExecutor(max_workers=1) as pool,
        pytest.raises(TypeError, match="loop_spec: the loop factory cannot be sent to a process"),
    ):
        rovctl.sweep(lambda: thesis_loop("ntsmc1"), vary={"b": [1.0, 2.0]}, executor=pool)


def test_batch_takes_any_fixed_step_solver_and_refuses_adaptive_ones(loop):
    class Midpoint(rovctl.engine.solvers.FixedStepSolver):
        """Explicit midpoint rule (order 2)."""

        order = 2
        n_stages = 2
        C = np.array([0.0, 0.5])
        A = np.array([[0.0, 0.0], [0.5, 0.0]])
        B = np.array([0.0, 1.0])

    one = rovctl.simulate(loop, 0.2, solver=Midpoint)
    res = rovctl.simulate_batch(loop, 0.2, solver=Midpoint)
    np.testing.assert_allclose(res.outputs[0], one.outputs, rtol=1e-12, atol=1e-12)
    from scipy.integrate import RK45

    with pytest.raises(ValueError, match="adaptive solver"):
        rovctl.simulate_batch(loop, 0.2, solver=RK45)


# --- the command line: one line, exit code 2 ------------------------------------------------


def test_cli_negative_numbers_are_values(capsys):
    assert main(["simulate", "ntsmc1", "--x0", "-1,2", "--t-final", "0.002"]) == 0
    first = capsys.readouterr().out.splitlines()[1].split(",")
    assert float(first[1]) == -1.0 and float(first[2]) == 2.0
    assert main(["simulate", "ntsmc1", "--param", "a1=-0.5", "--t-final", "0.002"]) == 0
    assert main(["simulate", "ntsmc1", "--param", "plant.b=2.5", "--t-final", "0.002"]) == 0


@pytest.mark.parametrize(
    "argv,needle",
    [
        (["simulate", "ntsmc1", "--t-final", "1e12"], "t_final = 1e+12 s"),
        (["reproduce", "--plots", "FILE"], "is a file, not a directory"),
        (["audit", "sig-half", "--runs", "2", "--seed", "1", "--plots", "FILE"], "is a file"),
        (["reproduce", "--plots", "FILE/sub"], "cannot be created"),
        (["simulate", "ntsmc1", "--param", "k=-1"], "k must be >= 0"),
        (["sweep", "ntsmc1", "--vary", "b=1:2", "--runs", "2", "--seed", "-3"], "seed"),
    ],
)
def test_cli_failures_are_one_line(capsys, tmp_path, argv, needle):
    path = tmp_path / "a_file"
    path.write_text("not a directory")
    argv = [a.replace("FILE", str(path)) for a in argv]
    t0 = time.perf_counter()
    assert main(argv) == 2
    assert time.perf_counter() - t0 < 10.0  # rejected before any long computation
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0] and err[0].startswith("rovctl: error:")


def test_cli_failure_through_the_entry_point_has_no_traceback(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "rovctl.cli", "simulate", "ntsmc1", "--t-final", "1e12"],
        capture_output=True,
        text=True,
        timeout=60,
        env=dict(os.environ),
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and len(proc.stderr.strip().splitlines()) == 1


# --- errors name what the user wrote (issue 19) ------------------------------------------


def test_a_renamed_keyword_is_named_as_written(quiet):
    import math

    from rovctl.blocks import reference, rov_pitch_model

    with pytest.warns(DeprecationWarning), pytest.raises(ValueError, match=r"^fd_step must"):
        reference(math.sin, fd_step=0)
    with pytest.raises(ValueError, match=r"^fd_dt must"):
        reference(math.sin, fd_dt=0)
    f, g = rov_pitch_model()
    with (
        pytest.warns(DeprecationWarning),
        pytest.raises(ValueError, match=r"^alpha2 must exceed the perturbation bound f_plus = 5"),
    ):
        rovctl.super_twisting_observer(f, g, 1, f_plus=5, alpha2=4)
    with pytest.raises(ValueError, match=r"^k2 must exceed the perturbation bound f_plus = 5"):
        rovctl.super_twisting_observer(f, g, 1, f_plus=5, k2=4)
    with pytest.warns(DeprecationWarning), pytest.raises(ValueError, match=r"^n_runs must be"):
        rovctl.sweep("ntsmc1", vary={"b_hat": (1.0, 2.0)}, n_runs=0, seed=0)
    with pytest.raises(ValueError, match=r"^n_samples must be"):
        rovctl.sweep("ntsmc1", vary={"b_hat": (1.0, 2.0)}, n_samples=0, seed=0)


@pytest.mark.parametrize(
    "argv,needle",
    [
        (["sweep", "ntsmc1", "--vary", "k=0.5:2", "--runs", "0"], "--runs must be an integer"),
        (["sweep", "ntsmc1", "--vary", "k=0.5:2"], "--runs is required with LOW:HIGH entries"),
    ],
)
def test_cli_names_its_own_options(capsys, argv, needle):
    from rovctl.cli import main

    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0]


def test_controller_bounds_refuses_an_unknown_parameter():
    with pytest.raises(ValueError, match=r"'kk' is not a parameter of ntsmc1.*'k'"):
        rovctl.controller_bounds("ntsmc1", {"kk": 1.0}, (1.0, 0.0), 0.5, warn=False)


def test_a_reference_that_is_nan_from_the_start_is_a_simulation_error(quiet):
    from rovctl.blocks import reference

    loop = rovctl.tracking_loop(rovctl.ntsmc1(), reference=reference(lambda t: float("nan")))
    with pytest.raises(rovctl.SimulationError, match=r"non-finite output \[.*'theta_d'.*t = 0 s"):
        rovctl.simulate(loop, 0.1)


@pytest.mark.parametrize("external", [False, True])
def test_a_nan_signal_on_python_controls_own_path_is_a_simulation_error(quiet, external):
    # python-control's iteration of the loop's signals reports NaN as an "algebraic loop"
    # (NaN never equals itself): rovctl names the signal, the block and the time instead.
    from rovctl.blocks import reference

    ref = reference(lambda t: float("nan") if t > 0.25 else math.sin(t))
    loop = rovctl.tracking_loop(rovctl.ntsmc1(), reference=ref)
    inputs = (lambda t: 0.0) if external else 0.0
    with pytest.raises(rovctl.SimulationError, match=r"of 'reference' at t = 0\.2[5-9]") as err:
        rovctl.simulate(loop, 0.5, dt=1e-2, fused=False, inputs=inputs)
    assert 0.25 <= err.value.time <= 0.27
