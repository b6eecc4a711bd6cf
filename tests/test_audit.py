"""Audits (small N), the one-run bounds report, and the CLI's bounds/audit commands."""

import json
import math

import pytest

from rovctl import audit, bounds_report
from rovctl.cli import main
from rovctl.studies.audits import format_bounds_table
from rovctl.studies.audits.compare import AUDIT_DESIGNS


def test_audit_of_a_bound_known_to_hold_reports_100_percent():
    # x' = -sig^0.5(x): Lemma 3.1 gives T = 2 sqrt|x0|, the exact settling time; the
    # band 1e-3 is entered 2 sqrt(1e-3) = 0.063 s before it.
    res = audit("sig_half", 30, 7)
    b = res.summary["bounds"]["lemma_3_1"]
    assert b["applicable_runs"] == 30 and b["decided_runs"] == 30
    assert b["holds_share"] == 1.0
    assert 0.9 < b["worst_ratio"] < 1.0
    assert res.summary["convergence_counts"]["finite-time"] == 30
    for r in res.runs:
        x0 = r["drawn"]["x"]
        assert r["bounds"]["lemma_3_1"]["value"] == pytest.approx(2 * math.sqrt(abs(x0)))
        assert r["measured"]["lemma_3_1"] == pytest.approx(
            2 * math.sqrt(abs(x0)) - 2 * math.sqrt(1e-3), abs=2e-3
        )


def test_audit_super_twisting_errors_holds():
    res = audit("super-twisting-errors", 6, 3, t_final=6.0, dt=2e-4)
    b = res.summary["bounds"]["super_twisting"]
    assert b["applicable_runs"] == 6 and b["holds_share"] == 1.0 and b["worst_ratio"] < 1.0


def test_audit_classifies_each_error_on_its_own():
    # the super-twisting error system is finite-time in e1 and e2; each is classified on
    # its own, the headline count is e1's, and nothing is called exponential or polynomial
    res = audit("super-twisting-errors", 12, 5, t_final=8.0, dt=1e-4)
    by = res.summary["convergence_counts_by_error"]
    assert set(by) == {"e1", "e2"}
    assert res.summary["convergence_counts"] == by["e1"]
    for r in res.runs:
        conv = r["convergence"]
        assert conv["kind"] == conv["by_error"]["e1"]["kind"]
        for c in conv["by_error"].values():
            assert c["kind"] in ("finite-time", "undetermined"), c
    assert by["e1"]["finite-time"] >= 6


def test_audit_range_override_keeps_the_other_default_draws():
    # a gain override must not pin the initial state (the claims page's alpha = 2 audit
    # once ran the thesis state N times)
    res = audit("ntsmc1", 4, 2024, ranges={"controller.alpha1": (2.0, 2.0)}, t_final=0.5)
    assert set(res.summary["ranges"]) == {"plant_theta", "plant_q", "controller.alpha1"}
    thetas = {r["drawn"]["plant_theta"] for r in res.runs}
    assert len(thetas) == 4 and all(-6.0 <= v <= 6.0 for v in thetas)
    assert all(r["drawn"]["controller.alpha1"] == 2.0 for r in res.runs)
    # naming a default's state replaces that draw only
    res = audit("ntsmc1", 3, 1, ranges={"plant_theta": (1.0, 1.0)}, t_final=0.5)
    assert {r["drawn"]["plant_theta"] for r in res.runs} == {1.0}
    assert len({r["drawn"]["plant_q"] for r in res.runs}) == 3


def test_audit_same_seed_same_draws_any_chunk():
    a = audit("sig_half", 9, 11, chunk_size=4)
    b = audit("sig_half", 9, 11)
    assert [r["drawn"] for r in a.runs] == [r["drawn"] for r in b.runs]
    assert [r["measured"] for r in a.runs] == [r["measured"] for r in b.runs]


def test_audit_controller_structure_and_json():
    # short, coarse: only the structure is checked here (1000-run numbers: docs)
    res = audit(
        "ntsmc1", 3, 0, t_final=2.0, dt=1e-2, ranges={"plant_theta": (4, 6), "c1": (0, 0.2)}
    )
    data = json.loads(json.dumps(res.as_dict()))
    assert data["design"] == "ntsmc1" and len(data["runs"]) == 3
    assert set(data["summary"]["bounds"]) == {"T_s", "T_r", "T"}
    run = data["runs"][0]
    assert set(run["drawn"]) == {"plant_theta", "plant_q", "c1"}  # plant_q: the default draw
    assert set(run["bounds"]["T_s"]) == {"value", "evaluates_to", "applicable"}
    # alpha_(2i-1) = 0.6: T_r never applicable; its failed condition is reported
    assert all(not r["bounds"]["T_r"]["applicable"] for r in data["runs"])
    failed = run["failed_conditions"]["T_r"]
    cond = next(c for c in failed if "alpha_(2i-1) > 1" in c["text"])
    # a failed condition is data: the quantity, its value, the relation and the limit
    assert cond["status"] == "fail" and cond["value"] == 0.6
    assert cond["relation"] == ">" and cond["limit"] == 1.0
    assert "Audit of ntsmc1" in res.format_text()


@pytest.mark.parametrize(
    "kwargs,needle",
    [
        (dict(runs=0), "n_runs"),
        (dict(seed=-1), "seed"),
        (dict(ranges={"x": (2.0, 1.0)}), "low = 2 > high = 1"),
        (dict(ranges={"nope": (0.0, 1.0)}), "unknown key"),
        (dict(tol=0.0), "tol"),
        (dict(tol={"zz": 1.0}), "tol"),
        (dict(design="pid"), "design"),
    ],
)
def test_audit_bad_input(kwargs, needle):
    args = dict(design="sig_half", runs=2, seed=0) | kwargs
    with pytest.raises(ValueError, match=needle):
        audit(args.pop("design"), args.pop("runs"), args.pop("seed"), **args)


def test_bounds_report_thesis_ntsmc1():
    # the thesis case: s(0) = 0, e1 = 4 e^-t on the surface: settles into 1e-3 at
    # ln(4000) = 8.29 s (first sample after: 8.3x); T_r formula 2.7 (|e1|^(2/7) +
    # |e2|^(2/7)), n/a, at e1 = 4 and the band's layer e2 in -4 -/+ 1e-3 (s = 0 at t = 0)
    rep = bounds_report("ntsmc1", t_final=10.0, warn=False)
    assert rep["bounds"]["T_s"]["applicable"] and rep["bounds"]["T_s"]["value"] == 0.0
    assert not rep["bounds"]["T_r"]["applicable"]
    assert rep["bounds"]["T_r"]["inputs"]["e2_layer"] == [-4.001, -3.999]
    want = 2.7 * (4 ** (2 / 7) + 4.001 ** (2 / 7))
    assert rep["bounds"]["T_r"]["evaluates_to"] == pytest.approx(want, rel=1e-12)
    assert rep["measured"]["settle_e1"] == pytest.approx(math.log(4000.0), abs=0.05)
    assert rep["convergence"]["e1"]["kind"] == "exponential"
    assert rep["convergence"]["e1"]["rate"] == pytest.approx(1.0, abs=0.01)
    assert rep["hypotheses"]["d_sup"] <= 0.2  # |0.1 cos + 0.1 sin| <= 0.2 < eta1
    assert "NTSMC1" in format_bounds_table({"NTSMC1": rep})


def test_cli_bounds_json_schema(capsys):
    argv = ["bounds", "antsmc2", "--format", "json", "--t-final", "1", "--dt", "1e-2"]
    assert main([*argv, "--x0", "1,0", "--param", "r=0.4"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data) >= {"design", "x0", "bounds", "measured", "hypotheses", "convergence"}
    assert set(data["bounds"]) == {"T_s", "T_r", "T"}
    for rec in data["bounds"].values():
        assert set(rec) >= {"value", "applicable", "conditions", "inputs", "evaluates_to"}
        assert all(c["status"] in {"pass", "fail", "assumed", "note"} for c in rec["conditions"])
    assert data["x0"] == [1.0, 0.0] and data["params"] == {"r": 0.4}
    assert not data["bounds"]["T_s"]["applicable"]  # Delta_m is not a constant


def test_cli_audit_json_and_plots(capsys, tmp_path):
    argv = ["audit", "sig-half", "--runs", "4", "--seed", "2", "--format", "json"]
    assert main([*argv, "--plots", str(tmp_path)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["summary"]["bounds"]["lemma_3_1"]["holds_share"] == 1.0
    assert data["summary"]["n_runs"] == 4 and len(data["runs"]) == 4
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["audit_sig_half_envelopes.png", "audit_sig_half_scatter.png"]


@pytest.mark.parametrize(
    "argv,needle",
    [
        (["audit", "sig-half", "--runs", "0", "--seed", "1"], "n_runs must be"),
        (["audit", "sig-half", "--runs", "2", "--seed", "-1"], "seed must be"),
        (["audit", "sig-half", "--runs", "2", "--seed", "1", "--range", "x=3:1"], "low = 3"),
        (["audit", "sig-half", "--runs", "2", "--seed", "1", "--range", "x3"], "NAME=LOW"),
        (["audit", "sig-half", "--runs", "2", "--seed", "1", "--tol", "0"], "tol"),
        (["audit", "pid", "--runs", "2", "--seed", "1"], "invalid choice"),
        (["audit", "toism", "--runs", "2", "--seed", "1", "--param", "k"], "NAME=VALUE"),
        (["audit", "toism", "--runs", "2", "--seed", "1", "--param", "U_c=9"], "U_c"),
        (
            ["audit", "toism", "--runs", "2", "--seed", "1", "--param", "k=1", "--range=k=1:2"],
            "also given as --range",
        ),
        (["bounds", "ntsmc1", "--tol", "-1"], "tol"),
        (["bounds", "ntsmc1", "--x0", "1"], "--x0 must give 2 values"),
    ],
)
def test_cli_bad_input_one_line_exit_2(capsys, argv, needle):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0] and err[0].startswith("rovctl: error:")


def test_every_audit_design_is_accepted():
    assert len(AUDIT_DESIGNS) == 13 and {"ntsmc1_ft", "toism", "ftsmc"} <= set(AUDIT_DESIGNS)
    for d in AUDIT_DESIGNS:
        with pytest.raises(ValueError, match="n_runs"):
            audit(d, 0, 0)


def test_comparison_of_4_28_against_closed_forms():
    # eta2 = eta3 = 0: W' = -eta0 W, W = V0 e^(-eta0 t). eta0 = eta3 = 0:
    # W' = -eta2 W^alpha, W^(1-alpha) = V0^(1-alpha) - (1-alpha) eta2 t (finite time).
    import numpy as np

    from rovctl.studies.audits.runs import comparison_4_28

    t = np.linspace(0.0, 10.0, 1001)
    v0 = np.array([0.0, 0.5, 4.0, 80.0])
    base = {"obs_eta3": 0.0, "obs_beta": 1.3, "obs_n": 1.0}
    w = comparison_4_28(t, v0, base | {"obs_eta0": 0.3, "obs_eta2": 0.0, "obs_alpha": 0.9})
    np.testing.assert_allclose(w, v0[:, None] * np.exp(-0.3 * t), rtol=1e-9, atol=1e-12)
    a = 0.5
    w = comparison_4_28(t, v0, base | {"obs_eta0": 0.0, "obs_eta2": 1.0, "obs_alpha": a})
    exact = np.maximum(v0[:, None] ** (1 - a) - (1 - a) * t, 0.0) ** (1 / (1 - a))
    assert np.max(np.abs(w - exact)) < 1e-4


def test_tightness_median_and_loose_flag():
    from types import SimpleNamespace

    from rovctl.studies.audits.compare import _summarize

    def run(ratio):
        return {
            "bounds": {"B": {"applicable": True, "evaluates_to": 1.0}},
            "holds": {"B": True},
            "ratio": {"B": ratio},
            "formula_holds": {},
        }

    spec = SimpleNamespace(bound_keys=("B",))
    tight = _summarize(spec, [run(0.5), run(0.9), run(0.7)])["B"]
    assert tight["median_ratio"] == 0.7 and tight["worst_ratio"] == 0.9 and not tight["loose"]
    loose = _summarize(spec, [run(1e-4), run(2e-4), run(5e-3)])["B"]
    assert loose["median_ratio"] == 2e-4 and loose["loose"]
    # on a bound known to be exact (Lemma 3.1 on x' = -sig^0.5(x)) the median is near 1
    res = audit("sig_half", 10, 3)
    b = res.summary["bounds"]["lemma_3_1"]
    assert 0.9 < b["median_ratio"] <= b["worst_ratio"] < 1.0 and not b["loose"]


def test_cli_audit_param_is_a_fixed_override_beside_the_default_draws(capsys):
    argv = ["audit", "toism", "--runs", "3", "--seed", "2", "--t-final", "1"]
    assert main([*argv, "--param", "controller.k=5", "--format", "json", "--quiet"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["summary"]["ranges"]["controller.k"] == [5.0, 5.0]
    assert {"plant_theta", "plant_q"} <= set(data["summary"]["ranges"])
    assert all(r["drawn"]["controller.k"] == 5.0 for r in data["runs"])
