"""Performance criteria and chattering index against closed forms."""

import numpy as np
import pytest

import rovctl


def test_iae_itae_ise_of_exponential():
    # e = 4 e^{-t} on [0, 20]: IAE = 4(1 - e^{-20}), ITAE = 4(1 - 21 e^{-20}),
    # ISE = 8(1 - e^{-40}); trapezoid error ~ h^2/12 * [f'] ~ 1e-7 at h = 1e-3.
    t = rovctl.engine.fixed_grid(0.0, 20.0, 1e-3)
    e = 4 * np.exp(-t)
    assert abs(rovctl.analysis.iae(t, e) - 4 * (1 - np.exp(-20))) < 1e-6
    assert abs(rovctl.analysis.itae(t, -e) - 4 * (1 - 21 * np.exp(-20))) < 1e-6
    assert abs(rovctl.analysis.ise(t, e) - 8 * (1 - np.exp(-40))) < 1e-5


def test_isv_of_sine():
    # int_0^{2 pi} (3 sin t)^2 dt = 9 pi
    t = np.linspace(0.0, 2 * np.pi, 20001)
    assert abs(rovctl.analysis.isv(t, 3 * np.sin(t)) - 9 * np.pi) < 1e-9


def test_metrics_batch_axis():
    t = np.linspace(0.0, 1.0, 101)
    e = np.vstack([np.ones_like(t), 2 * np.ones_like(t)])
    np.testing.assert_allclose(rovctl.analysis.iae(t, e), [1.0, 2.0])


def test_metrics_bad_input():
    with pytest.raises(ValueError, match="samples"):
        rovctl.analysis.iae([0.0, 1.0, 2.0], [1.0, 2.0])
    with pytest.raises(ValueError, match="finite"):
        rovctl.analysis.isv([0.0, 1.0], [np.nan, 1.0])
    with pytest.raises(ValueError, match="increasing"):
        rovctl.analysis.itae([0.0, 0.0], [1.0, 1.0])


def test_chattering_index_of_known_signals():
    t = np.arange(2000) * 1e-3  # two whole periods of 1 Hz, no spectral leakage
    # A sum of sines at 1 Hz (amplitude 1) and 100 Hz (amplitude 0.1): power split
    # 1 : 0.01, so the fraction above 10 Hz is 0.01 / 1.01.
    u = np.sin(2 * np.pi * t) + 0.1 * np.sin(2 * np.pi * 100 * t)
    ci = rovctl.chattering_index(t, u)
    assert abs(ci.hf_power_fraction - 0.01 / 1.01) < 1e-6
    # Smooth 1 Hz sine of amplitude 1: total variation 4 per period = 4 per second.
    t = rovctl.engine.fixed_grid(0.0, 2.0, 1e-3)
    smooth = rovctl.chattering_index(t, np.sin(2 * np.pi * t))
    assert abs(smooth.total_variation_rate - 4.0) < 1e-4
    assert smooth.reversals_per_second == pytest.approx(2.0, abs=0.6)
    # Alternating +-0.5 every sample: |du| = 1 per step -> 1000 per second.
    sq = rovctl.chattering_index(t, 0.5 * (-1.0) ** np.arange(t.size))
    assert sq.total_variation_rate == pytest.approx(1000.0)
    # 2000 increments alternate in sign: 1999 reversals in 2 s
    assert sq.reversals_per_second == pytest.approx(1999 / 2)


def test_chattering_index_bad_cutoff():
    t = np.linspace(0.0, 1.0, 101)
    with pytest.raises(ValueError, match="cutoff_hz"):
        rovctl.chattering_index(t, np.sin(t), cutoff_hz=60.0)


def test_settling_time_of_known_signals():
    t = np.linspace(0.0, 10.0, 10001)
    # e^{-t} enters the band 1e-2 at t = ln(100) = 4.60517; first sample at or after it
    st = rovctl.analysis.settling_time(t, np.exp(-t), 1e-2)
    assert abs(st - np.log(100.0)) <= 1e-3
    # batch axis, and a signal still outside at the end: inf ("not settled")
    both = rovctl.analysis.settling_time(t, np.vstack([np.exp(-t), np.cos(t)]), 1e-2)
    assert abs(both[0] - np.log(100.0)) <= 1e-3 and both[1] == np.inf
    assert rovctl.analysis.settling_time(t, 0 * t, 1e-2) == 0.0
    with pytest.raises(ValueError, match="tol"):
        rovctl.analysis.settling_time(t, t, 0.0)
