"""Output feedback (thesis section 6.2): wiring, all designs run, divergence is reported, CLI."""

import functools
import json

import numpy as np
import pytest

import rovctl
import rovctl.blocks.cases as cases
import rovctl.studies.observer as oc
import rovctl.studies.thesis as th
from rovctl.cli import main
from rovctl.studies import reproduce_output_feedback
from rovctl.studies.observer import thesis_output_feedback_loop


def _out(resp, name):
    return resp.outputs[list(resp.output_labels).index(name)]


def _sig(x, a):
    return np.abs(x) ** a * np.sign(x)


@pytest.mark.parametrize("observer", ["thesis_observer", "super_twisting"])
@pytest.mark.parametrize("design", ["NTSMC1", "NTSMC2", "ANTSMC1", "ANTSMC2"])
def test_every_controller_runs_on_the_estimated_rate(design, observer):
    loop = thesis_output_feedback_loop(design, observer)
    resp = rovctl.simulate(loop, 0.3, dt=1e-3)
    assert np.all(np.isfinite(resp.outputs))
    theta, q_hat = _out(resp, "theta"), _out(resp, "q_hat")
    e1, e2 = _out(resp, "e1"), _out(resp, "e2")
    # the controller sees the measured angle and the observer's rate, not the plant's q
    np.testing.assert_array_equal(e1, theta - _out(resp, "theta_d"))
    np.testing.assert_array_equal(e2, q_hat - _out(resp, "q_d"))
    assert np.max(np.abs(q_hat - _out(resp, "q"))) > 1e-3  # the two rates differ
    if design in ("NTSMC2", "ANTSMC2"):
        # derivative surface 3.16 with the differentiator's acceleration estimate
        s = e2 + (_out(resp, "qdot_hat") - _out(resp, "qdot_d"))
        s = s + 10 * _sig(e1, 9 / 7) + 10 * _sig(e2, 9 / 7)
        np.testing.assert_allclose(_out(resp, "s"), s, rtol=1e-12, atol=1e-12)


def test_reproduce_output_feedback_schema_and_state_feedback_numbers():
    res = reproduce_output_feedback(["ntsmc2"], t_final=1.0)
    assert list(res) == ["NTSMC2"]
    row = res["NTSMC2"]
    assert list(row) == ["state_feedback", "thesis_observer", "super_twisting"]
    keys = {"IAE_e1", "IAE_e2", "ITAE_e1", "ITAE_e2", "ISV", "chattering"}
    assert all(set(r) == keys for r in row.values())
    # state feedback: the controller's e1, e2 are the true errors, so performance() on
    # the thesis loop gives the same numbers
    ref = rovctl.performance(rovctl.simulate(cases.thesis_loop("NTSMC2"), 1.0))
    for c in ("IAE_e1", "IAE_e2", "ITAE_e1", "ITAE_e2", "ISV"):
        assert row["state_feedback"][c] == pytest.approx(ref[c], rel=1e-12)
    json.dumps(res)  # JSON-ready


def test_a_diverging_loop_names_the_time():
    # An unstable plant (a1 = 500) the controller's model (a1_hat = 0.6) cannot hold: the
    # state overflows; the error names the time, which the reproduction reports.
    obs = cases.output_feedback_observer("super_twisting")
    loop = rovctl.output_feedback_loop(
        rovctl.ntsmc2(), obs, plant=rovctl.rov_pitch_plant(a1=500.0, x0=(5.0, -2.0))
    )
    with pytest.raises(rovctl.SimulationError, match=r"t = ") as info:
        rovctl.simulate(loop, 3.0, dt=1e-3)
    # the error carries the time as data, equal to the time its message names
    t_div = info.value.time
    assert t_div is not None and 0.0 < t_div < 3.0
    assert f"t = {t_div:.6g} s" in str(info.value)


def test_output_feedback_loop_wiring_options(quiet):
    obs = cases.output_feedback_observer("super_twisting")
    with pytest.raises(ValueError, match="velocity 'nope'"):
        rovctl.output_feedback_loop(rovctl.ntsmc1(), obs, velocity="nope")
    # a single-output differentiator: its input is fed by q_hat whatever its name
    fd = rovctl.blocks.filtered_derivative(0.05, inputs=["rate"], outputs=["acc"])
    loop = rovctl.output_feedback_loop(rovctl.ntsmc2(), obs, derivative=fd)
    resp = rovctl.simulate(loop, 0.2, dt=1e-3, x0={"plant_theta": 5.0, "plant_q": -2.0})
    w = resp.states[list(resp.state_labels).index("differentiator_w")]
    np.testing.assert_allclose(_out(resp, "acc"), (_out(resp, "q_hat") - w) / 0.05, rtol=1e-12)
    with pytest.raises(ValueError, match="one output or an output named 'qdot_hat'"):
        rovctl.output_feedback_loop(
            rovctl.ntsmc2(),
            obs,
            derivative=rovctl.blocks.levant_differentiator(outputs=["a", "b"]),
        )


def _short(monkeypatch):
    # The CLI calls these by name at run time; shorten them for the schema tests.
    monkeypatch.setattr(
        oc, "reproduce_observer", functools.partial(oc.reproduce_observer, t_final=1.0, dt=2e-3)
    )
    monkeypatch.setattr(
        oc,
        "reproduce_output_feedback",
        functools.partial(oc.reproduce_output_feedback, ["NTSMC1"], t_final=0.5),
    )
    monkeypatch.setattr(
        th, "reproduce_table_5_1", functools.partial(th.reproduce_table_5_1, ["NTSMC1"])
    )


def test_cli_observer_json_and_figures(capsys, tmp_path, monkeypatch):
    _short(monkeypatch)
    assert main(["reproduce", "observer", "--format", "json", "--plots", str(tmp_path)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert list(data) == list(cases.CASE_OBSERVERS)
    for entry in data.values():
        assert set(entry) == {"x", "v", "bounds_s"}
        for sig in ("x", "v"):
            assert set(entry[sig]) == {"settled_at", "tail_max_abs_error"}
            assert entry[sig]["settled_at"] is None or entry[sig]["settled_at"] >= 0.0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figure_5_10.png", "figure_5_9.png"]


def test_cli_reproduce_all_runs_every_reproduction(capsys, monkeypatch):
    _short(monkeypatch)
    assert main(["reproduce", "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert list(data) == ["table-5.1", "bounds-vs-measured", "observer", "output-feedback"]
    assert set(data["output-feedback"]["NTSMC1"]) == {
        "state_feedback",
        "thesis_observer",
        "super_twisting",
    }
    assert main(["reproduce", "output-feedback"]) == 0
    text = capsys.readouterr().out
    assert "state_feedback" in text and "super_twisting" in text
