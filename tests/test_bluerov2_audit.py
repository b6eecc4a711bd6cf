"""The vehicle audit (vehicle_audit): cheap runs, short horizons, coarse steps.

What is asserted comes from the theorems and the model, not from the audit's own runs:
with the controller's model right and no current the lumped disturbance vanishes
(computed torque is exact), so every FTSMC bound applies and, by its theorem, holds; a
model error far beyond the margin voids the disturbance hypothesis; three failed
vertical thrusters leave every DOF but yaw uncontrollable (checked against the
allocation matrix's rank by least squares in tests/test_bluerov2.py).
"""

import json

import pytest

import rovctl
from rovctl.blocks import ThrusterAllocation
from rovctl.blocks.vehicles import VON_BENZON_2022
from rovctl.cli import main
from rovctl.studies import vehicle_audit

FAST = {"t_final": 2.0, "dt": 1e-2, "decimate": 2}
EXACT_MODEL = {
    "controller.m_hat": (13.5, 13.5),
    "controller.Ix_hat": (0.26, 0.26),
    "controller.Iy_hat": (0.23, 0.23),
    "controller.Iz_hat": (0.37, 0.37),
    "controller.Dq_u_hat": (141.0, 141.0),
    "controller.Dq_v_hat": (217.0, 217.0),
    "controller.Dq_w_hat": (190.0, 190.0),
    "vehicle.Vc_N": (0.0, 0.0),
    "vehicle.Vc_E": (0.0, 0.0),
}


def test_right_model_no_current_every_ftsmc_bound_applies_and_holds():
    res = vehicle_audit("ftsmc", 3, 5, ranges=EXACT_MODEL, **FAST)
    assert res.summary["n_finite"] == 3
    for dof, per in res.summary["bounds"].items():
        assert set(per) == {"T_s", "T_r", "T", "T_max"}, dof
        for key, s in per.items():
            assert s["applicable_runs"] == 3 and s["not_applicable_runs"] == 0, (dof, key)
            assert s["holds_share"] in (1.0, None), (dof, key)
        assert per["T_s"]["decided_runs"] == 3  # every surface reached within 2 s
        assert res.summary["d_sup_max"][dof] < 1e-6  # computed torque exact: d = 0


def test_model_error_beyond_the_margin_is_reported_not_applicable_with_sup_d():
    # a controller believing the vehicle 60 % heavier scales every commanded
    # acceleration by M^-1 M_hat - I: sup|d| far above NTSMC1's eta1
    ranges = dict(EXACT_MODEL, **{"controller.m_hat": (21.6, 21.6), "vehicle_x": (1.0, 1.0)})
    res = vehicle_audit("ntsmc1", 2, 1, ranges=ranges, **FAST)
    eta1 = res.runs[0]["dofs"]["surge"]["bounds_raw"]["T_s"]
    s = res.summary["bounds"]["surge"]["T_s"]
    assert s["applicable_runs"] == 0 and s["not_applicable_runs"] == 2
    (name,) = [k for k in s["not_applicable"] if "d" in k]
    d_max = max(r["dofs"]["surge"]["d_sup"] for r in res.runs)
    assert s["not_applicable"][name]["max_value"] == pytest.approx(d_max)
    assert d_max > rovctl.blocks.vehicles.vehicle_controller("ntsmc1", warn=False).params["eta1_x"]
    assert not eta1["applicable"]
    assert "sup |d_eff|" in res.format_text()


def test_failed_verticals_leave_dofs_lost_and_their_bounds_not_applicable():
    alloc = ThrusterAllocation(failed=[False] * 4 + [True, True, True, False])
    res = vehicle_audit(
        "ftsmc", 1, 2, ranges=EXACT_MODEL, allocation=alloc, t_final=0.1, dt=1e-2, decimate=1
    )
    lost = res.summary["lost_dofs"]
    assert lost == ["surge", "sway", "heave", "roll", "pitch"]
    for dof in lost:
        for s in res.summary["bounds"][dof].values():
            assert s["applicable_runs"] == 0
            assert "lost DOF" in s["not_applicable"] or "saturated share" in s["not_applicable"]
        raw = res.runs[0]["dofs"][dof]["bounds_raw"]["T_s"]["failed"]
        assert "lost DOF" in [f["name"] for f in raw]
    assert "lost DOFs" in res.format_text()


def test_draws_are_seeded_and_pid_has_no_bounds():
    a = vehicle_audit("pid", 2, 9, t_final=0.2, dt=1e-2, decimate=1)
    b = vehicle_audit("pid", 2, 9, t_final=0.2, dt=1e-2, decimate=1)
    assert [r["drawn"] for r in a.runs] == [r["drawn"] for r in b.runs]
    lo, hi = 0.95 * VON_BENZON_2022["m"], 1.05 * VON_BENZON_2022["m"]
    assert all(lo <= r["drawn"]["controller.m_hat"] <= hi for r in a.runs)
    assert all(per == {} for per in a.summary["bounds"].values())
    assert all(r["dofs"]["surge"]["d_sup"] is None for r in a.runs)


def test_journal_resume_reads_chunks_back(tmp_path):
    out = tmp_path / "va.journal"
    opts = dict(t_final=0.2, dt=1e-2, decimate=1, chunk_size=1, out=out)
    first = vehicle_audit("ftsmc", 2, 3, **opts)
    again = vehicle_audit("ftsmc", 2, 3, resume=True, **opts)
    assert again.summary["resumed_chunks"] == 2 and first.summary["resumed_chunks"] == 0
    assert again.as_dict()["runs"] == first.as_dict()["runs"]
    with pytest.raises(ValueError):
        vehicle_audit("ftsmc", 2, 3, **opts)  # an existing journal is not overwritten


@pytest.mark.parametrize(
    ("kwargs", "word"),
    [
        ({"design": "foo"}, "design"),
        ({"n_runs": 0}, "n_runs"),
        ({"tol": 0.0}, "tol"),
        ({"ranges": {"vehicle_x": (1.0, -1.0)}}, "low"),
        ({"ranges": {"nope": (0.0, 1.0)}}, "nope"),
    ],
)
def test_bad_input_is_refused_by_name(kwargs, word):
    args = {"design": "ftsmc", "n_runs": 1, "seed": 0, "t_final": 0.1, "dt": 1e-2, **kwargs}
    with pytest.raises(ValueError, match=word):
        vehicle_audit(**args)


def test_saturated_thrusters_void_every_bound_with_the_share():
    # From 1 m off in sway FTSMC commands far more than the eight T200s give (about
    # 100 N in sway against several hundred asked, docs/vehicles.rst): a thruster sits at
    # its limit, and no bound of that run applies.
    ranges = dict(EXACT_MODEL, vehicle_y=(1.0, 1.0))
    res = vehicle_audit(
        "ftsmc",
        1,
        4,
        ranges=ranges,
        allocation=ThrusterAllocation(),
        t_final=0.1,
        dt=1e-2,
        decimate=1,
    )
    for dof, per in res.summary["bounds"].items():
        for key, s in per.items():
            assert s["applicable_runs"] == 0, (dof, key)
            share = s["not_applicable"]["saturated share"]["max_value"]
            assert 0.0 < share <= 1.0


# --- rovctl vehicle-audit: the command over vehicle_audit ------------------------------------

TINY = ["--runs", "2", "--dt", "1e-2", "--quiet"]


def test_cli_vehicle_audit_json_and_text(capsys):
    # a fixed current through --param beside the default draws; no thrusters by default
    argv = ["vehicle-audit", "FTSMC", *TINY, "--t-final", "0.5", "--param", "vehicle.Vc_N=-0.01"]
    assert main([*argv, "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    s = data["summary"]
    assert data["design"] == "ftsmc" and s["n_runs"] == 2 and len(data["runs"]) == 2
    assert (s["t_final"], s["dt"]) == (0.5, 0.01) and s["lost_dofs"] == []
    assert s["ranges"]["vehicle.Vc_N"] == [-0.01, -0.01] and "vehicle_x" in s["ranges"]
    assert all(r["drawn"]["vehicle.Vc_N"] == -0.01 for r in data["runs"])
    assert all(r["dofs"]["yaw"]["saturated"] is None for r in data["runs"])  # no thrusters
    # three failed verticals (--failed implies --thrusters): the DOFs lost by the
    # allocation matrix's rank (test above), in the text table's last line
    argv = ["vehicle-audit", "ftsmc", *TINY, "--t-final", "0.2", "--failed", "t5,T6,7"]
    assert main(argv) == 0
    text = capsys.readouterr().out.splitlines()
    assert text[0] == "vehicle audit of ftsmc: 2 runs"
    rows = [line.split()[:2] for line in text[2:-1]]
    assert len(rows) == 24 and ["yaw", "T_max"] in rows  # 6 DOFs x 4 bounds
    assert text[-1].endswith("['surge', 'sway', 'heave', 'roll', 'pitch']")


def test_cli_vehicle_audit_margin_gains_and_reaching_band(capsys):
    argv = ["vehicle-audit", "ntsmc1", *TINY, "--t-final", "0.2", "--margin-gains"]
    assert main([*argv, "--s-tol", "0.05", "--format", "json"]) == 0
    s = json.loads(capsys.readouterr().out)["summary"]
    assert (s["tol"], s["s_tol"]) == (0.01, 0.05)


def test_cli_vehicle_audit_journal_and_resume(capsys, tmp_path):
    out = str(tmp_path / "va.journal")
    argv = ["vehicle-audit", "lqr", *TINY, "--t-final", "0.2", "--chunk-size", "1", "--out", out]
    argv += ["--format", "json"]
    assert main(argv) == 0
    first = json.loads(capsys.readouterr().out)
    assert main([*argv, "--resume"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert first["summary"]["resumed_chunks"] == 0 and again["summary"]["resumed_chunks"] == 2
    assert again["runs"] == first["runs"]
    assert main(argv) == 2  # an existing journal is not overwritten
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--resume" in err[0]


@pytest.mark.parametrize(
    ("extra", "needle"),
    [
        (["nope", "--runs", "2"], "invalid choice: 'nope'"),
        (["ftsmc", "--runs", "0"], "n_runs must be"),
        (["ftsmc", "--runs", "2", "--range", "vehicle_x=3:1"], "low = 3"),
        (["ftsmc", "--runs", "2", "--margin-gains", "--gain", "eta=1"], "exclude each other"),
        (["lqr", "--runs", "2", "--margin-gains"], "gains='margin' exists for"),
        (["ftsmc", "--runs", "2", "--s-tol", "0"], "s_tol must be > 0"),
        (["ftsmc", "--runs", "2", "--range", "vehicle_x"], "NAME=LOW:HIGH"),
        (["ftsmc", "--runs", "2", "--failed", "T9"], "--failed: thrusters are named T1 ... T8"),
        (["ftsmc", "--runs", "2", "--failed", "front"], "got 'front'"),
        (["ftsmc", "--runs", "2", "--gain", "eta=1,2"], "gains['eta'] must be a number or 6"),
        (["ftsmc", "--runs", "2", "--gain", "k=1"], "are not gains of ftsmc"),
        (["ftsmc", "--runs", "2", "--gain", "eta"], "--gain must look like NAME=VALUE"),
    ],
)
def test_cli_vehicle_audit_bad_input_one_line_exit_2(capsys, extra, needle):
    assert main(["vehicle-audit", *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("rovctl: error:") and needle in err[0]
