"""What the isolated checks share: the compiled engine's results against the NumPy engine's."""

import numpy as np

import rovctl

RTOL = 1e-9
"""Largest relative difference of the two engines' numbers."""
KEPT = dict(outputs=["theta", "q", "u"], settling={"e1": 0.5, "s": 0.05})
"""The outputs and settling bands the checks of the thesis's loops keep."""


def assert_same(got, want):
    """Every metric, flag and kept sample of two BatchResults agree to RTOL."""
    np.testing.assert_array_equal(got.finite, want.finite)
    np.testing.assert_array_equal(got.nonfinite_time, want.nonfinite_time)
    assert set(got.metrics) == set(want.metrics)
    for name, w in want.metrics.items():
        g = got.metrics[name]
        fin = np.isfinite(w)
        np.testing.assert_array_equal(g[~fin], w[~fin], err_msg=name)  # NaN, inf alike
        np.testing.assert_allclose(g[fin], w[fin], rtol=RTOL, atol=0, err_msg=name)
    assert got.output_labels == want.output_labels
    if want.outputs is None:
        assert got.outputs is None
        return
    np.testing.assert_array_equal(got.time, want.time)
    assert got.outputs.shape == want.outputs.shape
    np.testing.assert_array_equal(np.isnan(got.outputs), np.isnan(want.outputs))
    # each signal of each run, relative to its largest magnitude (as tests/test_batch.py)
    scale = np.nanmax(np.abs(want.outputs), axis=2, keepdims=True)
    err = np.nan_to_num(np.abs(got.outputs - want.outputs)) / np.maximum(scale, 1e-300)
    assert err.max() <= RTOL, float(err.max())


def both_engines(loop, t_final, **kw):
    """Run a loop on both engines; check they agree (:func:`assert_same`); return both."""
    want = rovctl.simulate_batch(loop, t_final, backend="numpy", **kw)
    got = rovctl.simulate_batch(loop, t_final, backend="jax", **kw)
    assert_same(got, want)
    return got, want
