"""The 6-DOF study (rovctl reproduce bluerov2): references, sampling, delay, failures, metrics.

Expected values come from the paths' definitions (a circle of radius 2 m about (0, 2) m,
one turn in 60 s), central differences, the recorded signals read independently of the
study's metric code, and the vehicle's net weight W - B = m g - rho g V (von Benzon et
al. 2022's set) for the thrust that holds it.
"""

import json
import math

import numpy as np
import pytest

from rovctl.blocks.vehicles import T200_REVERSE_N, ThrusterAllocation, vehicle_controller
from rovctl.cli import main
from rovctl.core.records import jsonable
from rovctl.engine.batch import simulate_batch
from rovctl.studies.bluerov2 import (
    format_bluerov2,
    reproduce_bluerov2,
    run_metrics,
    sampled_vehicle_loop,
)
from rovctl.studies.vehicle_paths import helix, lawnmower


def _central(f, t, h=1e-4):
    return (f(t + h) - f(t - h)) / (2 * h)


def test_helix_radius_turn_and_depth():
    p = helix()
    t = np.linspace(0.0, 60.0, 601)
    eta = p.pose(t)
    # every point 2 m from the axis through (0, 2); one turn in 60 s; 1 m down over it
    assert np.allclose(np.hypot(eta[0], eta[1] - 2.0), 2.0, atol=1e-12)
    assert np.allclose(p.pose(60.0)[:2], p.pose(0.0)[:2], atol=1e-12)
    angle = np.unwrap(np.arctan2(eta[0], 2.0 - eta[1]))  # polar angle about the axis
    assert math.isclose(angle[-1] - angle[0], 2 * math.pi, rel_tol=1e-12)
    assert np.all(np.diff(angle) > 0)  # once round, one way (not back and forth)
    assert math.isclose(p.pose(60.0)[2] - p.pose(0.0)[2], 1.0, rel_tol=1e-12)
    assert math.isclose(p.pose(60.0)[5], 2 * math.pi, rel_tol=1e-12)  # heading on the tangent
    for tq in (0.3, 17.0, 44.4):
        assert np.allclose(p.rate(tq), _central(p.pose, tq), atol=1e-7)
        assert np.allclose(p.acceleration(tq), _central(p.rate, tq), atol=1e-7)
    # started on it at its velocity: surge R omega, heave 1/60 m/s, yaw rate 2 pi / 60
    x0 = p.initial_state()
    assert np.allclose(x0[6:], [2 * 2 * math.pi / 60, 0, 1 / 60, 0, 0, 2 * math.pi / 60])


def test_lawnmower_speed_smoothness_and_corners():
    p = lawnmower()
    # legs of 5 m, 2 m apart, at 0.3 m/s: 15 m of legs, the ramp costs 2 s, turns 2 W / V
    assert math.isclose(p.duration, 15 / 0.3 + 2.0 + 2 * (2 * 2 / 0.3), rel_tol=1e-12)
    assert np.allclose(p.pose(p.duration), [5.0, 4.0, 0, 0, 0, 0], atol=1e-12)
    assert np.allclose(p.pose(0.0), 0.0) and np.allclose(p.rate(0.0), 0.0)  # from rest
    t_turn = 4.0 + (5.0 - 0.6) / 0.3  # the first turn: after the ramp and the rest of leg 1
    mid_leg2 = t_turn + 40 / 3 + 5.0 / 0.6
    assert np.allclose(p.rate(mid_leg2), [-0.3, 0, 0, 0, 0, 0], atol=1e-12)
    assert math.isclose(p.pose(mid_leg2)[5], math.pi)  # heading south on leg 2
    # position, velocity and acceleration continuous at every joint
    for tj in (4.0, t_turn, t_turn + 40 / 3, t_turn + 40 / 3 + 5 / 0.3):
        for f in (p.pose, p.rate, p.acceleration):
            assert np.allclose(f(tj - 1e-9), f(tj + 1e-9), atol=1e-7)
    for tq in (1.0, t_turn + 3.0, t_turn + 20.0, 60.0):
        assert np.allclose(p.rate(tq), _central(p.pose, tq), atol=1e-7)
        assert np.allclose(p.acceleration(tq), _central(p.rate, tq), atol=1e-6)


@pytest.fixture(scope="module")
def failed_run():
    return reproduce_bluerov2(["lqr"], ["station"], variants=["failed"], horizon=1.0)


def test_failed_thruster_gives_no_force(failed_run):
    rec = failed_run["series"]["failed"]["station"]["lqr"]
    assert failed_run["allocation"]["failed"] == {"failed": [1], "rank": 6, "lost_dofs": []}
    assert np.all(rec["f"][0] == 0.0) and np.all(rec["f_c"][0] == 0.0)
    assert np.max(np.abs(rec["f"][1:])) > 1.0  # the others do work


def test_sampling_delay_and_saturated_share(failed_run):
    rec = failed_run["series"]["failed"]["station"]["lqr"]
    assert np.allclose(np.diff(rec["time"]), 0.02)  # 50 Hz
    # one sample of delay: the wrench allocated at k is the controller's of k - 1
    assert np.all(rec["tau"][:, 0] == 0.0)
    assert np.array_equal(rec["tau"][:, 1:], rec["tau_c"][:, :-1])
    assert np.max(np.abs(rec["tau_c"])) > 1.0
    # the commands held over a sample: the allocation of the delayed wrench, in the box
    fc = rec["f_c"]
    assert np.max(np.abs(fc)) <= T200_REVERSE_N * (1 + 1e-12)
    at_limit = [
        any(math.isclose(abs(v), T200_REVERSE_N, rel_tol=1e-6) for v in col) for col in fc.T
    ]
    share = sum(at_limit) / len(at_limit)
    r = failed_run["runs"]["failed"]["station"]["lqr"]
    assert 0.0 < share < 1.0 and r["saturated"] == share
    assert r["peak"] == np.max(np.abs(rec["f"]))


def test_reallocation_inside_the_box_gives_the_same_motion():
    # a wrench the seven remaining thrusters can give within their limits is reproduced
    # exactly (B_h B_h^+ = I on rank 6), so an unsaturated run moves as the healthy one
    r = reproduce_bluerov2(["lqr"], ["heading_step"], horizon=0.4)
    healthy, failed = (r["series"][v]["heading_step"]["lqr"] for v in ("healthy", "failed"))
    assert r["runs"]["healthy"]["heading_step"]["lqr"]["saturated"] == 0.0
    assert r["runs"]["failed"]["heading_step"]["lqr"]["saturated"] == 0.0
    assert np.max(np.abs(failed["eta"] - healthy["eta"])) < 1e-9
    assert np.all(failed["f"][0] == 0.0) and np.max(np.abs(healthy["f"][0])) > 1.0
    assert np.max(np.abs(failed["f"] - healthy["f"])) > 1.0  # the others take T1's share


def test_json_round_trip(failed_run):
    data = jsonable({k: v for k, v in failed_run.items() if k != "series"})
    back = json.loads(json.dumps(data))
    assert back == data
    assert format_bluerov2(back) == format_bluerov2(failed_run)  # null: not settled
    r = back["runs"]["failed"]["station"]["lqr"]
    assert r["settle_all"] is None  # 1 s is too short to settle from the offset


def test_hover_thrust_is_the_net_weight():
    # at rest at the station, no current, the thrusters already holding W - B (shared
    # equally by the four vertical ones: a pure heave force through the pseudo-inverse)
    # and the delayed wrench holding it: an equilibrium, kept to rounding
    net = 13.5 * 9.82 - 1000.0 * 9.82 * 0.0134  # W - B, N
    loop = sampled_vehicle_loop(vehicle_controller("lqr"), current=(0.0, 0.0, 0.0))
    x0 = {f"world_thrusters_f{i}": net / 4 for i in range(5, 9)} | {"delay_Z_z1": -net}
    res = simulate_batch(loop, 0.3, x0=x0, outputs=[f"f{i}" for i in range(1, 9)], progress=False)
    f = res.outputs[0]
    assert np.allclose(f[4:], net / 4, rtol=1e-9) and np.allclose(f[:4], 0.0, atol=1e-9)
    zeros = np.zeros((6, f.shape[1]))
    m = run_metrics(res.time, zeros, zeros, f, f, ThrusterAllocation())
    assert m["energy"] == pytest.approx(net * 0.3, rel=1e-9)  # E = int sum |f| dt
    assert m["saturated"] == 0.0 and m["peak"] == pytest.approx(net / 4, rel=1e-9)


def test_bad_input():
    with pytest.raises(ValueError, match="design"):
        reproduce_bluerov2(["nope"])
    with pytest.raises(ValueError, match="horizon"):
        reproduce_bluerov2(horizon=0.0)
    with pytest.raises(ValueError, match="current"):
        sampled_vehicle_loop(vehicle_controller("lqr"), current=(0.1, 0.0))


def test_cli_wiring_json(failed_run, monkeypatch, capsys):
    import rovctl.studies.bluerov2 as B

    seen = {}

    def stub(progress=None, backend=None):
        seen["backend"] = backend
        return failed_run

    monkeypatch.setattr(B, "reproduce_bluerov2", stub)
    # the figures are drawn by the gallery example (tests/test_examples.py), not here
    args = ["reproduce", "bluerov2", "--format", "json", "--quiet", "--backend", "numpy"]
    assert main(args) == 0
    assert seen["backend"] == "numpy"  # the CLI passes its flag through
    data = json.loads(capsys.readouterr().out)
    assert set(data) == {"settings", "allocation", "runs", "seconds"}  # no time series
    assert data["runs"]["failed"]["station"]["lqr"]["peak"] > 0


def test_cli_bad_format_one_line_exit_2(capsys):
    assert main(["reproduce", "bluerov2", "--format", "xml"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "invalid choice" in err[0]


def test_cli_refuses_a_plots_file(tmp_path, capsys):
    path = tmp_path / "file"
    path.write_text("")
    assert main(["reproduce", "bluerov2", "--plots", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "--plots" in err
