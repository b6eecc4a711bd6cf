"""Property-based checks of the elementary functions and criteria (hypothesis)."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

import rovctl

reals = st.floats(-1e6, 1e6, allow_nan=False)
exps = st.floats(0.0, 3.0)


@given(reals, exps)
def test_sig_is_odd_and_has_magnitude_power(x, a):
    # Definition 3.1: sig^a(x) = |x|^a sgn(x)
    assert rovctl.core.sig(-x, a) == -rovctl.core.sig(x, a)
    # |sig^a(x)| = |x|^a |sgn x| (so sig^a(0) = 0 even for a = 0, where sig^0 = sgn)
    np.testing.assert_allclose(
        abs(rovctl.core.sig(x, a)), abs(x) ** a * abs(np.sign(x)), rtol=1e-12
    )


@given(st.lists(reals, min_size=2, max_size=50), st.floats(-10, 10))
def test_iae_scales_with_absolute_gain(values, c):
    t = np.arange(len(values), dtype=float)
    e = np.asarray(values)
    assert rovctl.analysis.iae(t, e) >= 0
    np.testing.assert_allclose(
        rovctl.analysis.iae(t, c * e), abs(c) * rovctl.analysis.iae(t, e), rtol=1e-9, atol=1e-300
    )


@given(st.floats(1e-3, 50.0), st.floats(1e-4, 1.0))
def test_fixed_grid_lands_on_the_horizon(tf, dt):
    if dt > tf:
        dt = tf
    grid = rovctl.engine.fixed_grid(0.0, tf, dt)
    assert grid[0] == 0.0 and grid[-1] == tf
    assert np.all(np.diff(grid) > 0) and np.all(np.diff(grid) <= dt * (1 + 1e-9))
