"""FTSMC: the fixed-time lemma against closed forms and quadrature, the closed loop against
the motions solved by hand, its bounds (also from 100x farther), its audit and a user's plant."""

import itertools
import math

import numpy as np
import pytest
from _user_systems import user_pitch_plant
from scipy.integrate import quad

import rovctl
from rovctl.analysis.bounds import fixed_time_lemma_bound, ftsmc_bounds
from rovctl.analysis.bounds.lemmas import fixed_time_value


@pytest.mark.parametrize(
    "a,b,p,q",
    [(1.0, 1.0, 0.5, 1.5), (2.0, 2.0, 2.0 / 3.0, 1.5), (0.5, 3.0, 0.2, 2.5), (4.0, 0.1, 0.9, 1.1)],
)
@pytest.mark.parametrize("v0", [1e-3, 0.5, 3.0, 40.0, 1e4])
def test_comparison_time_against_quadrature(a, b, p, q, v0):
    # an independent method: the integral of dV / (a V^p + b V^q), numerically, over
    # geometric pieces (one adaptive quadrature over [0, 1e4] loses its accuracy)
    edges = [0.0, *(e for e in np.geomspace(1e-6, 1e4, 11) if e < v0), v0]
    f = lambda v: 1.0 / (a * v**p + b * v**q)  # noqa: E731
    exact = sum(quad(f, lo, hi, limit=200)[0] for lo, hi in itertools.pairwise(edges))
    assert fixed_time_value(v0, a, b, p, q) == pytest.approx(exact, rel=1e-7)


@pytest.mark.parametrize("a,b,p,q", [(1.0, 1.0, 0.5, 1.5), (2.0, 0.3, 0.25, 3.0)])
def test_supremum_is_the_integral_to_infinity_and_below_polyakov(a, b, p, q):
    exact = quad(lambda v: 1.0 / (a * v**p + b * v**q), 0.0, 1.0)[0]
    exact += quad(lambda v: 1.0 / (a * v**p + b * v**q), 1.0, math.inf)[0]
    rec = fixed_time_lemma_bound(math.inf, a, b, p, q)
    assert rec.value == pytest.approx(exact, rel=1e-7)
    assert rec.value < rec.inputs["polyakov_estimate"]
    assert fixed_time_value(1e3, a, b, p, q) < rec.value  # approached from below


def test_hand_case_closed_form():
    # V = u^2: dV / (sqrt V + V^1.5) = 2 du / (1 + u^2): T(V0) = 2 arctan sqrt(V0), sup pi
    for v0 in (0.0, 0.25, 1.0, 3.0, 100.0):
        assert fixed_time_value(v0, 1.0, 1.0, 0.5, 1.5) == pytest.approx(
            2.0 * math.atan(math.sqrt(v0)), rel=1e-12, abs=1e-15
        )
    assert fixed_time_lemma_bound(math.inf, 1.0, 1.0, 0.5, 1.5).value == pytest.approx(math.pi)


@pytest.mark.parametrize(
    "kw,bad", [({"p": 1.0}, "p"), ({"q": 0.9}, "q"), ({"a": 0.0}, "a"), ({"b": -1.0}, "b")]
)
def test_lemma_hypotheses_fail_named(kw, bad):
    args = {"a": 1.0, "b": 1.0, "p": 0.5, "q": 1.5} | kw
    with pytest.warns(rovctl.TheoremConditionWarning, match=bad):
        rec = fixed_time_lemma_bound(2.0, **args)
    assert not rec.applicable and rec.value is None


def test_lemma_bad_input():
    with pytest.raises(ValueError, match="v0"):
        fixed_time_lemma_bound(-1.0, 1.0, 1.0, 0.5, 1.5)
    with pytest.raises(ValueError, match="p"):
        fixed_time_lemma_bound(1.0, 1.0, 1.0, math.nan, 1.5)


@pytest.mark.parametrize(
    "kw,name",
    [
        ({"p1": 1.0}, "p1"),
        ({"p2": 0.0}, "p2"),
        ({"q1": 1.0}, "q1"),
        ({"q2": 0.5}, "q2"),
        ({"l1": 0.0}, "l1"),
        ({"k2": -1.0}, "k2"),
        ({"eta": -0.1}, "eta"),
        ({"b_hat": 0.0}, "b_hat"),
    ],
)
def test_block_rejects_gains_outside_their_ranges(kw, name):
    with pytest.raises(ValueError, match=name):
        rovctl.ftsmc(**kw)


def test_block_output_by_hand():
    # e = (4, -4): s = -4 + 2 * 4^0.8 + 2 * 4^1.5; u_r = -2 sqrt(s) - 2 s^1.5 - 0.3;
    # phi'(e1) e2 = (2 (0.8) 4^(-0.2) + 2 (1.5) 4^0.5) (-4);
    # u = (-0.6 q - 3 sin(theta) + qdot_d - phi' e2 + u_r) / 2 with q = -2, theta = 5
    s = -4.0 + 2.0 * 4.0**0.8 + 16.0
    u_r = -2.0 * math.sqrt(s) - 2.0 * s**1.5 - 0.3
    slope = (2.0 * 0.8 * 4.0**-0.2 + 2.0 * 1.5 * 2.0) * -4.0
    u = (-0.6 * -2.0 - 3.0 * math.sin(5.0) - 9.0 - slope + u_r) / 2.0
    y = rovctl.ftsmc().output(0.0, [], [5.0, -2.0, 1.0, 2.0, -9.0])
    np.testing.assert_allclose(y, [u, s, u_r, 4.0, -4.0], rtol=1e-13)


def _loop_outputs(params, x0, t_final, dt=1e-3):
    # matched model, no disturbance, constant reference (x_d = 0): s' = u_r exactly
    loop = rovctl.tracking_loop(
        rovctl.ftsmc(**params),
        reference=rovctl.blocks.reference(lambda t: 0.0, lambda t: 0.0, lambda t: 0.0),
        outputs=["e1", "e2", "s"],
    )
    resp = rovctl.simulate(loop, t_final, x0=x0, dt=dt)
    return resp.time, {n: resp.outputs[i] for i, n in enumerate(resp.output_labels)}


def test_sliding_motion_matches_the_hand_solution():
    # on s = 0 with l1 = l2 = 1, p1 = 1/2, q1 = 3/2: u = sqrt(e1) obeys u' = -(1 + u^2)/2,
    # so e1(t) = tan^2(arctan sqrt(e1_0) - t/2), zero at 2 arctan sqrt(e1_0)
    e10 = 3.0
    phi0 = math.sqrt(e10) + e10**1.5
    p = {"l1": 1.0, "l2": 1.0, "p1": 0.5, "q1": 1.5, "eta": 0.0}
    t, y = _loop_outputs(p, {"plant_theta": e10, "plant_q": -phi0}, 2.2)
    t_zero = 2.0 * math.atan(math.sqrt(e10))
    before = t < t_zero - 0.05
    expect = np.tan(np.arctan(math.sqrt(e10)) - t[before] / 2.0) ** 2
    # RK4 at 1 ms: ~1e-8 absolute where sqrt(e1) steepens near the end
    np.testing.assert_allclose(y["e1"][before], expect, rtol=1e-6, atol=5e-8)
    assert np.max(np.abs(y["e1"][t > t_zero + 1e-3])) < 1e-6


def test_reaching_motion_matches_the_hand_solution():
    # s' = -k (sqrt s + s^1.5) with k1 = k2 = k: s(t) = tan^2(arctan sqrt(s0) - k t / 2),
    # whatever e1 does meanwhile. From e = (1, 1), s0 = 1 + phi(1) = 5; e1 stays positive
    # while s > 0 (e1' = s - phi(e1)), away from the singular crossing of e1 = 0
    k = 2.0
    t, y = _loop_outputs({"k1": k, "k2": k, "eta": 0.0}, {"plant_theta": 1.0, "plant_q": 1.0}, 1.2)
    s0 = 5.0
    t_zero = 2.0 * math.atan(math.sqrt(s0)) / k
    before = t < t_zero - 0.05
    expect = np.tan(np.arctan(math.sqrt(s0)) - k * t[before] / 2.0) ** 2
    np.testing.assert_allclose(y["s"][before], expect, rtol=1e-6, atol=1e-9)
    assert y["s"][0] == pytest.approx(s0, rel=1e-15)
    b = ftsmc_bounds({"k1": k, "k2": k}, (1.0, 1.0), s0, d_sup=0.0, warn=False)
    assert b["T_s"].value == pytest.approx(t_zero, rel=1e-12)


def test_bounds_not_applicable_when_the_disturbance_exceeds_eta():
    with pytest.warns(rovctl.TheoremConditionWarning, match="sup \\|d_eff\\|"):
        b = ftsmc_bounds({}, (4.0, -4.0), 17.0, e_ts=(0.1, -0.5), d_sup=0.5)
    assert not any(b[k].applicable for k in ("T_s", "T_r", "T", "T_max"))
    b = ftsmc_bounds({}, (4.0, -4.0), 17.0, warn=False)  # surface never reached
    assert b["T_s"].applicable is True and b["T_r"].applicable is False
    # T_s,max = pi / 2 (k1 = k2 = 2, p2 = 1/2, q2 = 3/2: substitute V = u^2); T_r,max by
    # quadrature of dV / (2 V^0.8 + 2 V^1.5) over (0, inf), independent of the closed form
    f = lambda v: 1.0 / (2.0 * v**0.8 + 2.0 * v**1.5)  # noqa: E731
    t_r_max = quad(f, 0.0, 1.0)[0] + quad(f, 1.0, math.inf)[0]
    assert b["T_max"].value == pytest.approx(math.pi / 2.0 + t_r_max)


def test_audit_every_bound_holds():
    res = rovctl.audit("ftsmc", 10, 3, t_final=5.0)
    b = res.summary["bounds"]
    for key in ("T_s", "T_r", "T", "T_max"):
        assert b[key]["applicable_runs"] == 10 and b[key]["holds_share"] == 1.0, key
    assert res.summary["convergence_counts"]["finite-time"] >= 9


def test_fixed_time_bound_holds_from_100x_farther():
    # the default draws are +-6 rad, +-6 rad/s: here +-600 (batch engine, 1 ms step as in
    # the audit); T_max is the same number for every start
    n = 6
    rng = np.random.default_rng(11)
    x0 = {"plant_theta": rng.uniform(-600, 600, n), "plant_q": rng.uniform(-600, 600, n)}
    loop = rovctl.tracking_loop(
        rovctl.ftsmc(), disturbance=rovctl.state_disturbance(), outputs=["e1", "e2"]
    )
    res = rovctl.simulate_batch(loop, 5.0, dt=1e-3, x0=x0)
    t = res.time
    labels = list(res.output_labels)
    e1 = res.outputs[:, labels.index("e1")]
    e2 = res.outputs[:, labels.index("e2")]
    t_max = ftsmc_bounds({}, (0.0, 0.0), 0.0, warn=False)["T_max"].value
    for i in range(n):
        out = (np.abs(e1[i]) > 1e-3) | (np.abs(e2[i]) > 1e-3)
        t_settle = t[np.nonzero(out)[0][-1] + 1]
        assert 0.3 * t_max < t_settle <= t_max


def test_bounds_report_on_a_users_plant(quiet):
    from rovctl import bounds_report

    loop = rovctl.tracking_loop(
        rovctl.ftsmc(), plant=user_pitch_plant(), disturbance=rovctl.state_disturbance()
    )
    resp = rovctl.simulate(loop, 5.0, x0={"plant_theta": 5.0, "plant_q": -2.0})
    rep = bounds_report(loop, response=resp)
    b = rep["bounds"]
    assert all(b[k]["applicable"] for k in ("T_s", "T_r", "T", "T_max"))
    assert rep["hypotheses"]["d_sup"] <= 0.2 + 1e-9
    assert rep["measured"]["T"] <= b["T"]["value"] <= b["T_max"]["value"]


# --- the super-twisting bound with P optimised (same Lyapunov argument) --------------------


def test_general_q_matches_the_hand_derived_q_for_moreno_osorios_p():
    from rovctl.analysis.bounds.observers import _sta_matrices, _sta_q

    for k1, k2, f in [(2.0, 2.0, 0.5), (59.03, 320.0, 160.0), (1.5, 3.0, 0.0)]:
        p, qp, qm = _sta_matrices(k1, k2, f)
        hand = min(np.linalg.eigvalsh(qp)[0], np.linalg.eigvalsh(qm)[0])
        assert _sta_q(p, k1, k2, f) == pytest.approx(hand, rel=1e-12)


@pytest.mark.parametrize("e0", [(1.0, 0.0), (-0.3, 2.0), (20.0, -60.0)])
def test_optimised_p_is_admissible_and_no_looser(e0):
    from rovctl.analysis.bounds.observers import (
        _sta_q,
        super_twisting_bound,
        super_twisting_optimized_bound,
    )

    kw = (
        {"k1": 59.03, "k2": 320.0, "f_plus": 160.0}
        if e0[0] == 20.0
        else {
            "k1": 2.0,
            "k2": 2.0,
            "f_plus": 0.5,
        }
    )
    opt = super_twisting_optimized_bound(*e0, **kw)
    mo = super_twisting_bound(*e0, **kw)
    P = np.array(opt.inputs["P"])
    # the found P satisfies the argument's hypotheses, checked independently here
    assert np.linalg.eigvalsh(P)[0] > 0 and _sta_q(P, kw["k1"], kw["k2"], kw["f_plus"]) > 0
    assert opt.applicable and opt.value <= mo.inputs["tight_value"] <= mo.value


def test_optimised_bound_holds_on_the_error_system():
    res = rovctl.audit("super_twisting_errors", 4, 5, t_final=6.0)
    b = res.summary["bounds"]["super_twisting_opt"]
    assert b["applicable_runs"] == 4 and b["holds_share"] == 1.0
    assert b["median_ratio"] > res.summary["bounds"]["super_twisting"]["median_ratio"]
