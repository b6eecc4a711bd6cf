"""The vehicle audit's margin gains (rovctl.studies.vehicle_gains): the rule, its numbers.

The rule is checked against hand arithmetic; the disturbance terms its derivation quotes
against closed forms of one DOF (the model error times the commanded acceleration, the
damping error times v|v|), evaluated with the one definition of the residual
(``lumped_disturbance``); the published gains against the rule applied to their pilot.
"""

from types import SimpleNamespace

import pytest

from rovctl.blocks.vehicles import VON_BENZON_2022
from rovctl.blocks.vehicles.inverse_dynamics import lumped_disturbance
from rovctl.core.backend import SCALAR
from rovctl.studies import vehicle_audit
from rovctl.studies.vehicle_gains import (
    MARGIN,
    VEHICLE_AUDIT_GAINS,
    VEHICLE_AUDIT_PILOT,
    audit_gains,
    margin_gains,
    pilot_sups,
)

DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")
SUPS = dict(zip(DOFS, (1.2, 2.01, 0.3, 0.5, 0.4, 0.123), strict=True))


def test_rule_is_twice_the_sup_rounded_up_to_two_digits():
    # 2 x (1.2, 2.01, 0.3, 0.5, 0.4, 0.123) = (2.4, 4.02, 0.6, 1.0, 0.8, 0.246)
    assert margin_gains("ntsmc1", SUPS) == {"eta1": [2.4, 4.1, 0.6, 1.0, 0.8, 0.25]}
    g = margin_gains("NTSMC2", SUPS, margin=10.0)  # 12, 20.1, 3, 5, 4, 1.23
    assert g == {"eta2": [12.0, 21.0, 3.0, 5.0, 4.0, 1.3]}
    g = margin_gains("ftsmc", SUPS, margin=1.0, gains={"l1": 0.5, "eta": 9.0})
    assert g == {"l1": 0.5, "eta": [1.2, 2.1, 0.3, 0.5, 0.4, 0.13]}


def test_one_dof_mass_error_term_is_the_error_share_of_the_acceleration():
    # level, at rest, no current: d_x = (m_hat - m)/(m + Ma_u) a_x, exactly
    vehicle = dict(VON_BENZON_2022)
    model = dict(vehicle, m=vehicle["m"] * 1.05)
    a = [2.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    d = lumped_disturbance(vehicle, model, [0.0] * 6, [0.0] * 6, a, SCALAR)
    share = 0.05 * 13.5 / (13.5 + 6.36)  # 0.0340, the module text's surge factor
    assert d[0] == pytest.approx(share * 2.0, rel=1e-12)
    assert d[0] / 2.0 == pytest.approx(0.034, abs=5e-4)
    assert max(abs(v) for v in d[1:]) < 1e-12


def test_one_dof_damping_error_term_is_twenty_percent_of_dq_v_over_the_sway_mass():
    # pure sway at v, level, a = 0: only the quadratic damping differs, d_y = dDq v|v| / M22
    vehicle = dict(VON_BENZON_2022)
    model = dict(vehicle, Dq_v=vehicle["Dq_v"] * 1.2)
    v = 0.7
    nu = [0.0, v, 0.0, 0.0, 0.0, 0.0]
    d = lumped_disturbance(vehicle, model, [0.0] * 6, nu, [0.0] * 6, SCALAR)
    assert d[1] == pytest.approx(0.2 * 217.0 * v * v / (13.5 + 7.12), rel=1e-12)
    assert d[1] / (v * v) == pytest.approx(2.1, abs=0.01)  # the module text's 2.1 v|v|


@pytest.mark.parametrize("design", sorted(VEHICLE_AUDIT_GAINS))
def test_published_gains_cover_their_own_pilot_with_the_margin(design):
    pilot = VEHICLE_AUDIT_PILOT[design]
    assert pilot["seed"] != 2024  # independent of the audit of record
    published = VEHICLE_AUDIT_GAINS[design]  # the gains the pilot ran (defined from it)
    rule = margin_gains(design, pilot["sup"], margin=MARGIN)
    ((eta, need),) = rule.items()
    assert all(g >= n for g, n in zip(published[eta], need, strict=True)), (eta, need)


def test_tiny_audit_with_margin_gains_meets_the_disturbance_hypothesis_on_every_dof():
    # the audit's own ranges (model error, current): sup|d| exceeds the thesis's
    # eta1 = 0.3 on some DOF of these runs, the margin gains stay above it on every DOF
    res = vehicle_audit("ntsmc1", 3, 3, gains="margin", t_final=1.0, dt=1e-2)
    eta = VEHICLE_AUDIT_GAINS["ntsmc1"]["eta1"]
    for i, dof in enumerate(DOFS):
        assert res.summary["bounds"][dof]["T_s"]["applicable_runs"] == 3, dof
        assert res.summary["d_sup_max"][dof] <= eta[i]
    assert max(res.summary["d_sup_max"].values()) > 0.3
    assert pilot_sups(res)["sway"] == res.summary["d_sup_max"]["sway"]


def test_wider_reaching_band_is_entered_no_later_and_leaves_the_settling_band_alone():
    # |s| <= 0.05 for good holds no later than |s| <= 0.01 for good (a superset)
    kw = {"gains": "margin", "t_final": 1.0, "dt": 1e-2}
    narrow = vehicle_audit("ntsmc1", 2, 4, **kw)
    wide = vehicle_audit("ntsmc1", 2, 4, s_tol=0.05, **kw)
    assert (narrow.summary["s_tol"], wide.summary["s_tol"]) == (1e-2, 0.05)

    def reach(rec):  # not reached: None in the JSON form
        return float("inf") if rec["reaching"] is None else rec["reaching"]

    for a, b in zip(narrow.runs, wide.runs, strict=True):
        for dof in DOFS:
            ra, rb = a["dofs"][dof], b["dofs"][dof]
            assert reach(rb) <= reach(ra), dof
            assert rb["settling"] == ra["settling"], dof


@pytest.mark.parametrize(
    "call, word",
    [
        (lambda: margin_gains("antsmc1", SUPS), "design"),
        (lambda: margin_gains("ntsmc1", SUPS, margin=0.5), "margin"),
        (lambda: margin_gains("ntsmc1", {**SUPS, "heave": 0.0}), "sup['heave']"),
        (lambda: margin_gains("ntsmc1", {**SUPS, "heave": float("nan")}), "sup['heave']"),
        (lambda: margin_gains("ntsmc1", {k: SUPS[k] for k in DOFS[:5]}), "yaw"),
        (lambda: margin_gains("ntsmc1", {**SUPS, "heading": 1.0}), "heading"),
        (lambda: audit_gains("ntsmc1", "thesis"), "gains"),
        (lambda: audit_gains("antsmc2", "margin"), "antsmc2"),
        (lambda: vehicle_audit("ntsmc1", 1, s_tol=0.0), "s_tol"),
    ],
)
def test_bad_input_is_refused_by_name(call, word):
    with pytest.raises(ValueError, match=word.replace("[", r"\[").replace("]", r"\]")):
        call()


def test_pilot_with_a_nonfinite_run_is_refused():
    pilot = SimpleNamespace(
        design="ntsmc1", runs=[{"run": 0, "finite": True}, {"run": 7, "finite": False}]
    )
    with pytest.raises(ValueError, match=r"\[7\] went non-finite"):
        pilot_sups(pilot)
