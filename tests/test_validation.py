"""Bad input: clear ValueErrors naming the parameter; theorem conditions warn."""

import math
import warnings

import numpy as np
import pytest

import rovctl
from rovctl.blocks import thesis_loop


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("name", ["a1", "a2", "b"])
def test_plant_nonfinite(name, value):
    with pytest.raises(ValueError, match=name):
        rovctl.rov_pitch_plant(**{name: value})


@pytest.mark.parametrize("value", ["1", None, True, 1j, [1.0]])
@pytest.mark.parametrize("name", ["a1", "a2", "b"])
def test_plant_value_that_is_not_a_number_is_a_type_error(name, value):
    with pytest.raises(TypeError, match=f"{name} must be a real number"):
        rovctl.rov_pitch_plant(**{name: value})


def test_plant_b_zero():
    with pytest.raises(ValueError, match="b must be nonzero"):
        rovctl.rov_pitch_plant(b=0.0)


@pytest.mark.parametrize("design", sorted(rovctl.blocks.CONTROLLERS))
@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"b_hat": 0.0}, "b_hat must be nonzero"),
        ({"a1_hat": math.nan}, "a1_hat"),
        ({"k": -1.0}, "k must be >= 0"),
        ({"beta": 0.0}, r"beta must lie in the open interval \(0, 1\)"),
        ({"beta": 1.0}, r"beta must lie in the open interval \(0, 1\)"),
        ({"beta": 1.5}, r"beta .* \(0, 1\)"),
        ({"alpha1": -0.5}, "alpha1 must be >= 0"),
        ({"alpha4": math.inf}, "alpha4"),
    ],
)
def test_controller_impossible_values(design, kwargs, match, quiet):
    with pytest.raises(ValueError, match=match):
        rovctl.controller(design, **kwargs)


def test_negative_switching_and_adaptation_gains():
    with pytest.raises(ValueError, match="eta1 must be >= 0"):
        rovctl.ntsmc1(eta1=-0.3, alpha1=2, alpha3=2)
    with pytest.raises(ValueError, match="r must be >= 0"):
        rovctl.antsmc1(r=-0.1, alpha1=2, alpha3=2)
    with pytest.raises(ValueError, match="h_hat0 must be >= 0"):
        rovctl.antsmc2(h_hat0=-1)


def test_unknown_controller_name():
    with pytest.raises(ValueError, match="design must be one of"):
        rovctl.controller("pid")


def test_thesis_alpha_warns_and_runs():
    # alpha_(2i-1) = 0.6 < 1 is what the thesis simulates; Theorem 1 excludes it.
    with pytest.warns(rovctl.TheoremConditionWarning, match=r"Theorem 1 .*alpha_\(2i-1\) > 1"):
        c = rovctl.ntsmc1()
    assert c.params["alpha1"] == 0.6
    with pytest.warns(rovctl.TheoremConditionWarning, match=r"Theorem 3 .*0 < r < 1"):
        rovctl.antsmc1(alpha1=2, alpha3=2, r=1.5)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rovctl.ntsmc2()  # alpha = 10 > 1, 9/7 in (1, 2): no warning


def test_simulate_bad_horizon_and_step(quiet):
    loop = thesis_loop("ntsmc1")
    for tf in (0.0, -1.0, math.nan, math.inf):
        with pytest.raises(ValueError, match="t_final"):
            rovctl.simulate(loop, tf)
    for dt in (0.0, -1e-3, math.nan):
        with pytest.raises(ValueError, match="dt"):
            rovctl.simulate(loop, 1.0, dt=dt)
    with pytest.raises(ValueError, match=r"dt must lie in \(0, t_final\]"):
        rovctl.simulate(loop, 1.0, dt=2.0)


def test_simulate_bad_solver_state_params(quiet):
    loop = thesis_loop("ntsmc1")
    with pytest.raises(ValueError, match="solver must be one of"):
        rovctl.simulate(loop, 1.0, solver="ode45")
    with pytest.raises(ValueError, match="x0 must have 4 entries"):
        rovctl.simulate(loop, 1.0, x0=[5.0, -2.0])
    with pytest.raises(ValueError, match="x0: unknown state"):
        rovctl.simulate(loop, 1.0, x0={"theta": 5.0})
    with pytest.raises(ValueError, match="x0 must be finite"):
        rovctl.simulate(loop, 1.0, x0=[np.nan, 0, 0, 0])
    with pytest.raises(ValueError, match="unknown parameter"):
        rovctl.simulate(loop, 1.0, params={"gain": 1.0})
    with pytest.raises(ValueError, match="beta"):
        rovctl.simulate(loop, 1.0, params={"beta": 2.0})
    with pytest.raises(ValueError, match="b must be nonzero"):
        rovctl.simulate(loop, 1.0, params={"b": 0.0})


def test_simulate_warns_for_theorem_condition_in_params():
    import warnings as w

    with w.catch_warnings():
        w.simplefilter("ignore")
        loop = rovctl.tracking_loop(rovctl.ntsmc2())
    with pytest.warns(rovctl.TheoremConditionWarning, match="alpha_\\(2i\\)"):
        rovctl.simulate(loop, 0.01, params={"alpha2": 2.5})


def test_tracking_loop_bad_derivative(quiet):
    with pytest.raises(ValueError, match="derivative must be 'plant'"):
        rovctl.tracking_loop(rovctl.ntsmc2(), derivative="euler")


@pytest.mark.parametrize(
    ("spec", "match"),
    [
        ((2.0, 1.0), r"r\['a'\]: low = 2 > high = 1"),
        ("ab", r"r\['a'\] must be a pair"),
        ((1.0,), r"r\['a'\] must be a pair"),
        ((0.0, float("inf")), r"r\['a'\] high must be a finite"),
    ],
)
def test_range_pair_refuses_by_name(spec, match):
    from rovctl.core.validation import range_pair

    with pytest.raises(ValueError, match=match):
        range_pair("r['a']", spec)


def test_range_pair_strict_and_equal_bounds():
    from rovctl.core.validation import range_pair

    assert range_pair("r", (1, 1)) == (1.0, 1.0)
    with pytest.raises(ValueError, match="low = 1 >= high = 1"):
        range_pair("r", (1, 1), strict=True)
