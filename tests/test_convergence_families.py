"""The convergence gauge on families of generated signals whose kind is known in closed form.

Each family is written down here, not produced by rovctl: finite-time decays
``A (1 - t/T)_+^q`` (their exponent q and the time they reach the floor are known), exponential
and polynomial decays, and mixed transients whose asymptotic kind is the slower term. Every
family may carry a chattering floor (an alternating +-F sequence, what a fixed-step sliding
mode leaves) or a constant offset. The gauge may say "undetermined"; it may never name a wrong
kind: a slow tail is never exponential, and nothing but a finite-time decay is finite-time.
"""

import itertools
import math

import numpy as np
import pytest

from rovctl import classify_convergence

DT = 1e-3


def _chatter(t, amplitude):
    return amplitude * (-1.0) ** np.arange(t.size)


@pytest.mark.parametrize(
    "q,T,F", list(itertools.product([0.5, 1, 2, 3, 5, 10, 20, 40], [2.0, 5.0], [0, 1e-10, 1e-7]))
)
def test_finite_time_family(q, T, F):
    # 3 (1 - t/T)^q reaches zero at T; the old 0.1-per-decade threshold called q >= 10
    # exponential
    t = np.arange(0.0, 1.5 * T + DT / 2, DT)
    x = 3.0 * np.maximum(1.0 - t / T, 0.0) ** q + _chatter(t, 3.0 * F)
    r = classify_convergence(t, x)
    if q > 3.0 * r.details["decades"]:
        # over D decades the time per decade shrinks by 10^(D/q) only: the gauge asks
        # for 10^0.25 (q <= 4 D, less where the floor bends the tail) before it names a
        # trend, and may not name this one
        assert r.kind in ("finite-time", "undetermined"), r.evidence
        if r.kind == "undetermined":
            return
    assert r.kind == "finite-time", r.evidence
    if r.reason == "finite_time":  # resolved: the exponent is measured
        assert r.exponent == pytest.approx(q, rel=0.1)
    # settles when the clean decay falls to the floor the gauge reports, before T
    t_floor = T * (1.0 - (r.floor / 3.0) ** (1.0 / q))
    assert t_floor - 0.05 * T <= r.settle_time <= T + 2 * DT
    if F:
        assert r.details["floor_source"] == "chattering"
        assert 3.0 * F <= r.floor <= 6.0 * F + 1e-12


@pytest.mark.parametrize("lam,F", list(itertools.product([0.3, 1.0, 3.0], [0, 1e-10, 1e-7])))
def test_exponential_family(lam, F):
    t = np.arange(0.0, 20.0 + DT, 10 * DT)
    r = classify_convergence(t, 2.0 * np.exp(-lam * t) + _chatter(t, F))
    assert r.kind == "exponential", r.evidence
    assert r.rate == pytest.approx(lam, rel=0.01)


@pytest.mark.parametrize("p,c", list(itertools.product([0.5, 1, 2, 3.5, 5, 8], [1.0, 10.0])))
def test_polynomial_family(p, c):
    t = np.arange(0.0, 20.0 + DT, 10 * DT)
    r = classify_convergence(t, (1.0 + c * t) ** -p + _chatter(t, 1e-10))
    assert r.kind in ("polynomial", "undetermined"), r.evidence
    if p * math.log10(1.0 + c * 0.95 * 20.0) >= 2.5:  # decades the record shows
        assert r.kind == "polynomial", r.evidence
    if r.kind == "polynomial":
        assert r.exponent == pytest.approx(p, rel=0.05)


MIXED = list(itertools.product([1e-1, 1e-2, 1e-3, 1e-4], [0.3, 1.0, 3.0], [0.0, 1e-9, 1e-6]))


@pytest.mark.parametrize("offset", [False, True])
def test_fast_transient_into_polynomial_tail_is_never_exponential(offset):
    # 4 e^-t + A (1 + c t)^-3.5 + floor: asymptotically polynomial. Where the tail is
    # visible above the floor by the end of the record the gauge must not call it
    # exponential; nowhere may it call it finite-time.
    t = np.arange(0.0, 20.0 + DT / 2, DT)
    t_end = 0.95 * t[-1]
    visible, named_exp = 0, []
    for A, c, F in MIXED:
        tail = A * (1.0 + c * t) ** -3.5
        floor = np.full(t.size, F) if offset else _chatter(t, F)
        r = classify_convergence(t, 4.0 * np.exp(-t) + tail + floor)
        assert r.kind != "finite-time", (A, c, F, r.evidence)
        tail_end = A * (1.0 + c * t_end) ** -3.5
        if tail_end >= 4.0 * math.exp(-t_end) and tail_end >= 10.0 * F:
            visible += 1
            if r.kind == "exponential":
                named_exp.append((A, c, F))
            if r.kind == "polynomial":
                assert r.exponent == pytest.approx(3.5, rel=0.1)
    assert visible >= 12
    assert named_exp == []


@pytest.mark.parametrize("q,T", list(itertools.product([1, 2, 4], [3.0, 6.0])))
def test_exponential_transient_into_finite_time(q, T):
    t = np.arange(0.0, 1.5 * T + DT / 2, DT)
    x = (3.0 * np.exp(-4.0 * t) + 1.0) * np.maximum(1.0 - t / T, 0.0) ** q + _chatter(t, 1e-12)
    r = classify_convergence(t, x)
    assert r.kind == "finite-time", r.evidence
    assert r.exponent == pytest.approx(q, rel=0.06)


@pytest.mark.parametrize(
    "x_of_t,rate",
    [
        (lambda t: np.exp(-t) * (1.0 + 10.0 / (1.0 + 5.0 * t) ** 2), 1.0),
        (lambda t: np.exp(-t) * (1.0 + 50.0 / (1.0 + 5.0 * t) ** 2), 1.0),
        (lambda t: 4.0 * np.exp(-5.0 * t) + 1e-1 * np.exp(-0.5 * t), 0.5),
        (lambda t: 4.0 * np.exp(-5.0 * t) + 1e-3 * np.exp(-0.5 * t), 0.5),
    ],
)
def test_transients_into_exponential_tails(x_of_t, rate):
    t = np.arange(0.0, 30.0 + DT / 2, DT)
    r = classify_convergence(t, x_of_t(t))
    assert r.kind in ("exponential", "undetermined"), r.evidence
    if r.kind == "exponential":
        assert r.rate == pytest.approx(rate, rel=0.02)


@pytest.mark.parametrize(
    "T,b,rates",
    list(
        itertools.product(
            [30.0, 60.0, 100.0, 200.0, 400.0],
            [1e-2, 1e-4, 1e-6, 1e-8],
            [(1.0, 0.1), (1.0, 0.3), (2.0, 0.5), (5.0, 1.0)],
        )
    ),
)
def test_two_exponentials_are_never_another_kind(T, b, rates):
    # e^-l1 t + b e^-l2 t (l1 > l2): exponential whichever term the record ends on. A slow
    # term that takes over late bends the gaps upwards, and the gauge once called five of
    # these 80 "polynomial"; it may say "undetermined", or "exponential" at one of the two
    # rates.
    l1, l2 = rates
    t = np.arange(0.0, T, 1e-2)
    r = classify_convergence(t, np.exp(-l1 * t) + b * np.exp(-l2 * t))
    assert r.kind in ("exponential", "undetermined"), r.evidence
    if r.kind == "exponential":
        assert min(abs(r.rate / l1 - 1.0), abs(r.rate / l2 - 1.0)) < 0.02, r.rate


def test_plateau_then_drop_is_not_finite_time():
    # a logistic step down, 1 / (1 + e^(5 (t - 5))): a plateau, then e^-5t
    t = np.arange(0.0, 20.0 + DT / 2, DT)
    r = classify_convergence(t, 1.0 / (1.0 + np.exp(5.0 * (t - 5.0))))
    assert r.kind == "exponential", r.evidence
    assert r.rate == pytest.approx(5.0, rel=0.01)


def test_residual_offset_is_not_a_floor():
    # e^-t + 1e-6: the envelope stops at 1e-6 without oscillating; not a numerical floor
    t = np.arange(0.0, 30.0 + DT / 2, 10 * DT)
    x = np.exp(-t) + 1e-6
    r = classify_convergence(t, x)
    assert r.kind == "undetermined" and r.reason == "residual"
    # stated as the floor, the decay above it is read
    r = classify_convergence(t, x, floor=1e-5)
    assert r.kind == "exponential" and r.rate == pytest.approx(1.0, rel=0.01)


def test_slow_tail_is_never_swallowed_by_the_floor():
    # a fast transient into (1 + t)^-3.5, 4 decades of each: the old gauge took the last
    # 10 % of the record as the floor and called the transient exponential
    t = np.arange(0.0, 100.0 + DT / 2, 10 * DT)
    r = classify_convergence(t, 4.0 * np.exp(-3.0 * t) + 1e-1 * (1.0 + t) ** -3.5)
    assert r.kind == "polynomial", r.evidence
    assert r.exponent == pytest.approx(3.5, rel=0.05)
    assert r.details["floor_source"] == "precision"


# --- cases an outside review found wrongly named (kept as regressions) ---------------------


def _rk4_oscillator(zeta, t_final=60.0, h=1e-2):
    from scipy.integrate import solve_ivp

    from rovctl import ODE4
    from rovctl.engine import fixed_grid

    g = fixed_grid(0.0, t_final, h)
    sol = solve_ivp(
        lambda t, x: [x[1], -x[0] - 2 * zeta * x[1]],
        (0.0, t_final),
        [1.0, 0.0],
        method=ODE4,
        t_eval=g,
        dt=h,
    )
    return g, sol.y


@pytest.mark.parametrize("zeta", [0.95, 0.99])
def test_heavily_damped_oscillation_is_not_finite_time(zeta):
    # one or two zero crossings before the floor: the last flank dives to a crossing
    t, y = _rk4_oscillator(zeta)
    for row in y:
        assert classify_convergence(t, row).kind != "finite-time"
    t = np.linspace(0.0, 40.0, 4001)
    assert classify_convergence(t, np.exp(-t) * np.cos(0.3 * t)).kind != "finite-time"


def test_random_damped_oscillations_are_never_finite_time():
    rng = np.random.default_rng(0)
    for _ in range(300):
        lam, w, ph = rng.uniform(0.2, 3.0), rng.uniform(0.05, 5.0), rng.uniform(0.0, 6.28)
        t = np.linspace(0.0, 6.0 / lam * rng.uniform(1.0, 5.0), 3001)
        r = classify_convergence(t, np.exp(-lam * t) * np.cos(w * t + ph))
        assert r.kind != "finite-time", (lam, w, ph, r.evidence)


@pytest.mark.parametrize("lam", [18.5, 19.0, 28.0, 50.0])
def test_coarsely_sampled_exponential_is_not_finite_time(lam):
    # 0.8-2 decades per sample: faster than the sampling resolves, which is no evidence
    t = np.arange(0.0, 10.0 + 1e-9, 0.1)
    assert classify_convergence(t, np.exp(-lam * t)).kind in ("exponential", "undetermined")
    t = np.arange(0.0, 100.0 + 1e-9, 1.0)
    x = np.exp(-t) + 1e-6 * (-1.0) ** np.arange(t.size)
    assert classify_convergence(t, x).kind != "finite-time"


def test_difference_of_exponentials_crossing_zero_is_not_finite_time():
    t = np.linspace(0.0, 5.4467729250459085, 5777)
    x = np.exp(-13.146245481821214 * t) - 5.544858557690708e-05 * np.exp(-7.018736582878409 * t)
    assert classify_convergence(t, x).kind != "finite-time"


def test_a_ripple_on_a_decay_is_not_a_band():
    t = np.linspace(0.0, 8.0, 801)
    for x in (
        np.exp(-0.5 * t) + 2e-4 * (-1.0) ** np.arange(801),
        np.exp(-0.5 * t) * np.cos(20 * t),
    ):
        assert classify_convergence(t, x).kind != "not converging"
