"""Sampled loops in the batch engine, the sampled loop's hardware options, the digital
study on a reduced set and its command line."""

import json
import math
import warnings

import control as ct
import numpy as np
import pytest

import rovctl
import rovctl.studies.digital as D
from rovctl import sampled_loop
from rovctl.blocks import controller_factories
from rovctl.blocks.cases import THESIS_X0
from rovctl.cli import main

TS = 1e-2
MAKE = controller_factories()


def _loop(design="ntsmc1", **kw):
    ctrl = MAKE[design]()
    return sampled_loop(
        ctrl,
        rovctl.rov_pitch_plant(0.6, 3.0, 2.0, x0=THESIS_X0),
        kw.pop("Ts", TS),
        disturbance=rovctl.state_disturbance(0.1, 0.1),
        **kw,
    )


def _out(resp):
    return {name: resp.outputs[i] for i, name in enumerate(resp.output_labels)}


@pytest.mark.parametrize(
    "design,kw,params",
    [
        # saturation, delay, angle noise: per-run plant b, limit and noise level
        (
            "antsmc1",
            dict(u_max=5.0, delay=1, noise_std=1e-3),
            {"plant.b": [2.0, 2.5], "u_max": [5.0, 3.0], "noise_std": [1e-3, 0.0]},
        ),
        # rate limit, lag, rate noise and the differenced rate of a qdot-reading design
        (
            "ntsmc2",
            dict(rate_limit=400.0, actuator_tau=0.03, q_noise_std=2e-3, qdot="difference"),
            {"controller.k": [1.0, 2.0], "noise_q.noise_std": [2e-3, 0.0]},
        ),
    ],
)
def test_batch_of_a_sampled_loop_equals_simulate_run_by_run(quiet, design, kw, params):
    loop = _loop(design, **kw)
    x0 = {"plant_theta": [5.0, 3.0]}
    with warnings.catch_warnings():
        warnings.simplefilter("error", rovctl.PerRunFallbackWarning)
        res = rovctl.simulate_batch(loop, 0.3, x0=x0, params=params)
    assert res.meta["dt"] == TS and res.meta["solver"] == "discrete"
    assert res.time[1] == pytest.approx(TS) and res.finite.all()
    for i in range(2):
        one = {k: v[i] for k, v in params.items()}
        r = rovctl.simulate(loop, 0.3, x0={"plant_theta": x0["plant_theta"][i]}, params=one)
        assert res.output_labels == list(r.output_labels)
        np.testing.assert_allclose(res.outputs[i], r.outputs, rtol=1e-12, atol=1e-12)
        u = _out(r)["u"]
        e1 = _out(r)["e1"]
        assert res.metrics["ISV"][i] == pytest.approx(rovctl.analysis.isv(r.time, u), rel=1e-12)
        assert res.metrics["IAE_e1"][i] == pytest.approx(
            rovctl.analysis.iae(r.time, e1), rel=1e-12
        )


@pytest.mark.parametrize(
    "kwargs,exc,needle",
    [
        (dict(x0={"plant_x": 1.0}), ValueError, "plant_x"),
        (dict(params={"bogus": 1.0}), ValueError, "bogus"),
        (dict(params={"plant.zz": 1.0}), ValueError, "zz"),
        (dict(params={"plant.b": 0.0}), ValueError, "b must be nonzero"),
        (dict(dt=1e-3), ValueError, "sample time"),
        (dict(t_final=0.0), ValueError, "t_final"),
        (dict(t_final="1"), TypeError, "t_final"),
    ],
)
def test_batch_bad_input_errors_as_simulate(quiet, kwargs, exc, needle):
    loop = _loop()
    kwargs = {"t_final": 0.1, **kwargs}
    t_final = kwargs.pop("t_final")
    for run in (rovctl.simulate, rovctl.simulate_batch):
        with pytest.raises(exc, match=needle):
            run(loop, t_final, **kwargs)


def test_batch_of_a_discrete_user_system_flags_a_run_that_overflows():
    # x[k+1] = a x[k] from 1: a = 1e200 makes ISE's y**2 overflow at the second sample
    sys = ct.nlsys(
        lambda t, x, u, p: p["a"] * x,
        lambda t, x, u, p: x,
        inputs=0,
        outputs=["y"],
        states=["x"],
        params={"a": 0.5},
        dt=0.1,
        name="geo",
    )
    with pytest.warns(RuntimeWarning, match="1 of 2 runs"):
        res = rovctl.simulate_batch(
            sys, 1.0, x0=[1.0], params={"a": [0.5, 1e200]}, errors=["y"], control=None
        )
    assert list(res.finite) == [True, False] and res.nonfinite_time[1] == pytest.approx(0.1)
    np.testing.assert_allclose(res.signal("y")[0], 0.5 ** np.arange(11), rtol=1e-14)
    assert math.isnan(res.metrics["IAE_y"][1])


def test_sampled_loop_actuator_and_sensor_options(quiet):
    loop = _loop(
        "ntsmc2", rate_limit=300.0, actuator_tau=0.05, q_noise_std=1e-2, qdot="difference"
    )
    assert "plant_actuator_y" in loop.state_labels
    out = _out(rovctl.simulate(loop, 0.3))
    # the held command moves at most rate * Ts per sample
    assert np.max(np.abs(np.diff(out["u_a"]))) <= 300.0 * TS * (1 + 1e-12)
    # the lag: over a sample u -> u_a + (u - u_a) exp(-Ts/tau) (RK4 at 1 ms)
    pred = out["u_a"][:-1] + (out["u"][:-1] - out["u_a"][:-1]) * math.exp(-TS / 0.05)
    np.testing.assert_allclose(out["u"][1:], pred, atol=1e-8 * np.max(np.abs(out["u"])))
    # rate noise of the given deviation; the controller reads the differenced noisy rate
    assert 0.5e-2 < np.std(out["q_m"] - out["q"]) < 1.5e-2
    np.testing.assert_allclose(out["qdot_m"][1:], np.diff(out["q_m"]) / TS, rtol=1e-12)
    assert out["qdot_m"][0] == 0.0
    # bare noise_std sets both noise blocks; scoped keys one each
    both = _out(
        rovctl.simulate(_loop(noise_std=1e-3, q_noise_std=1e-3), 0.2, params={"noise_std": 0.0})
    )
    assert np.array_equal(both["theta_m"], both["theta"]) and np.array_equal(
        both["q_m"], both["q"]
    )


@pytest.mark.parametrize(
    "kw,needle",
    [
        (dict(u_max=0.0), "u_max"),
        (dict(rate_limit=-1.0), "rate_limit"),
        (dict(actuator_tau=0.0), "actuator_tau"),
        (dict(noise_std=-1e-3), "noise_std"),
        (dict(q_noise_std=-1e-3), "q_noise_std"),
        (dict(noise_std=1e-3, noise_bandwidth=0.0), "noise_bandwidth"),
        (dict(quantization=0.0), "quantization"),
        (dict(delay=-1), "delay"),
        (dict(noise_seed=-1), "noise_seed"),
        (dict(qdot="euler"), "qdot"),
        (dict(Ts=0.0), "Ts"),
        (dict(Ts=2.5e-3), "whole multiple"),
    ],
)
def test_sampled_loop_bad_options(kw, needle):
    with pytest.raises(ValueError, match=needle):
        _loop(**kw)


def test_digital_study_reduced(quiet):
    # plant step 10 ms between samples (the study's own is 1 ms): a short, coarse run
    res = D.digital_study(("ntsmc1",), (2e-2, 5e-2), t_final=5.5, dt=1e-2, progress=False)
    assert res["settings"]["Ts"] == [2e-2, 5e-2] and list(res["runs"]) == ["ntsmc1"]
    rows = res["runs"]["ntsmc1"]
    assert set(rows) == set(D.VARIANTS) and all(len(r) == 2 for r in rows.values())
    for r in rows.values():
        assert set(r[0]) == {*D.METRICS, "bounds"} and set(r[0]["bounds"]) == {"T_s", "T"}
    # the ideal runs of the shared batch are those of the plain loop
    plain = rovctl.simulate_batch(_loop(Ts=2e-2, dt=1e-2), 5.5, settling={"e1": 1e-2})
    assert rows["ideal"][0]["IAE_e1"] == plain.metrics["IAE_e1"][0]
    assert rows["ideal"][0]["TV_per_s"] == plain.metrics["total_variation_rate"][0]
    # saturation bounds u, noise and delay change the run
    assert rows["saturation"][0]["peak_u"] <= D.U_MAX
    # ... where the limit binds: TOISM's first command is 18.7 > U_MAX unsaturated
    sat = D.digital_study(
        ("toism",),
        (2e-2,),
        variants=("ideal", "saturation"),
        t_final=5.5,
        dt=1e-2,
        progress=False,
    )["runs"]["toism"]
    assert sat["ideal"][0]["peak_u"] > D.U_MAX
    assert sat["saturation"][0]["peak_u"] == pytest.approx(D.U_MAX, rel=1e-12)
    assert rows["noise"][0]["IAE_e1"] != rows["ideal"][0]["IAE_e1"]
    assert rows["delay"][0]["IAE_e1"] != rows["ideal"][0]["IAE_e1"]
    slope = res["slopes"]["ntsmc1"]["ideal"]
    assert math.isfinite(slope["all"]) and slope["small"] is None  # one Ts <= 10 ms: none
    assert set(res["series"]["ntsmc1"]) == {2e-2, 5e-2}
    text = D.format_digital(res)
    assert "ntsmc1" in text and "20 ms" in text and "slope" in text


@pytest.mark.parametrize(
    "kwargs,needle",
    [
        (dict(designs=("pidd",)), "design"),
        (dict(variants=("wind",)), "variant"),
        (dict(Ts=()), "Ts must not be empty"),
        (dict(Ts=(2.5e-3,)), "whole multiple"),
        (dict(t_final=4.0), "t_final"),
    ],
)
def test_digital_study_bad_input(kwargs, needle):
    with pytest.raises(ValueError, match=needle):
        D.digital_study(**kwargs)


def test_cli_reproduce_digital_wiring(monkeypatch, capsys, tmp_path, quiet):
    real = D.digital_study
    seen = []

    def small(progress=None, backend=None):
        seen.append(backend)
        kw = dict(variants=("ideal", "delay"), t_final=5.5, dt=1e-2, progress=False)
        return real(("pid",), (5e-2,), backend=backend, **kw)

    monkeypatch.setattr(D, "digital_study", small)
    argv = ["reproduce", "digital", "--format", "json", "--quiet", "--plots", str(tmp_path)]
    assert main(argv) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data) == {"settings", "runs", "slopes", "seconds"}
    assert data["runs"]["pid"]["ideal"][0]["bounds"] is None  # a baseline has none
    names = sorted(p.name for p in tmp_path.iterdir())
    assert "digital_responses.png" in names and "digital_IAE_e1.png" in names
    assert main(["reproduce", "digital", "--quiet", "--backend", "numpy"]) == 0
    assert "pid" in capsys.readouterr().out
    assert seen == [None, "numpy"]  # the configured default, then the flag's


@pytest.mark.parametrize(
    "argv,needle",
    [
        (["reproduce", "digital", "--format", "xml"], "invalid choice"),
        (["reproduce", "digitall"], "invalid choice"),
    ],
)
def test_cli_digital_bad_input_one_line_exit_2(capsys, argv, needle):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0] and err[0].startswith("rovctl: error:")


def test_cli_digital_plots_into_a_file_one_line_exit_2(capsys, tmp_path):
    f = tmp_path / "f.txt"
    f.write_text("x")
    assert main(["reproduce", "digital", "--plots", str(f)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is a file" in err[0]


class _CountingBar:
    def __init__(self, total):
        self.total, self.n, self.closed = total, 0, False

    def update(self, k=1):
        self.n += k

    def close(self):
        self.closed = True


def test_progress_counts_up_to_its_total(monkeypatch, quiet):
    # two designs x two sample times, three variants in two groups (with and without delay)
    bars = []

    def bar(progress, total, desc, unit, **kw):
        bars.append(_CountingBar(total))
        return bars[-1]

    monkeypatch.setattr(D, "progress_bar", bar)
    D.digital_study(
        ("pid", "lqr"), (5e-2, 1e-1), variants=("ideal", "delay", "noise"), t_final=5.5, dt=1e-2
    )
    (b,) = bars
    assert b.total == 4 and b.n == 4 and b.closed
