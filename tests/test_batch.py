"""simulate_batch: agreement with input_output_response, streaming metrics, bad input."""

import math
import warnings

import control as ct
import numpy as np
import pytest

import rovctl
import rovctl.analysis.metrics as rm
from rovctl.blocks import thesis_loop

DESIGNS = ["ntsmc1", "ntsmc2", "antsmc1", "antsmc2"]


def _rel_err(a, b):
    """max |a - b| over a signal, relative to the signal's largest magnitude."""
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


def _mismatch_case(design, n):
    """Varied initial states and plant/controller parameters (model mismatch)."""
    rng = np.random.default_rng(7)
    x0 = {"plant_theta": rng.uniform(-3.0, 6.0, n), "plant_q": rng.uniform(-3.0, 3.0, n)}
    params = {
        "b": rng.uniform(1.6, 2.4, n),  # plant only
        "a2": rng.uniform(2.5, 3.5, n),  # plant only
        "controller.b_hat": rng.uniform(1.8, 2.2, n),
        "a1_hat": rng.uniform(0.4, 0.8, n),
    }
    if design.startswith("a"):
        params["r"] = rng.uniform(0.2, 0.8, n)
        x0["controller_h_hat"] = rng.uniform(0.5, 3.0, n)
    else:
        params["k"] = rng.uniform(0.5, 2.0, n)
    return x0, params


@pytest.mark.parametrize("design", DESIGNS)
def test_batch_equals_input_output_response(design, quiet):
    loop = thesis_loop(design)
    n = 5
    x0, params = _mismatch_case(design, n)
    res = rovctl.simulate_batch(loop, 1.0, x0=x0, params=params, dt=1e-3)
    assert res.outputs.shape == (n, loop.noutputs, 1001)
    assert res.output_labels == list(loop.output_labels)
    assert res.finite.all()
    # two runs through the fused path, the last also through python-control's own
    # interconnect evaluation
    for i, paths in ((1, (True,)), (4, (False, True))):
        xi = {k: float(v[i]) for k, v in x0.items()}
        pi = {k.split(".")[-1]: float(v[i]) for k, v in params.items()}
        for fused in paths:
            ref = rovctl.simulate(loop, 1.0, x0=xi, params=pi, dt=1e-3, fused=fused)
            np.testing.assert_array_equal(res.time, ref.time)
            for j, label in enumerate(loop.output_labels):
                err = _rel_err(res.outputs[i, j], ref.outputs[j])
                assert err <= 1e-9, (design, i, fused, label, err)


def test_metrics_only_equals_metrics_of_full_series(quiet):
    loop = thesis_loop("antsmc1")
    x0, params = _mismatch_case("antsmc1", 4)
    kw = dict(x0=x0, params=params, dt=2e-3, settling={"e1": 0.05, "s": 0.01})
    full = rovctl.simulate_batch(loop, 2.0, **kw)
    lean = rovctl.simulate_batch(loop, 2.0, metrics_only=True, **kw)
    assert lean.outputs is None
    t = full.time
    e1, e2, u, s = (full.signal(x) for x in ("e1", "e2", "u", "s"))
    expect = {
        "IAE_e1": rm.iae(t, e1),
        "IAE_e2": rm.iae(t, e2),
        "ITAE_e1": rm.itae(t, e1),
        "ITAE_e2": rm.itae(t, e2),
        "ISE_e1": rm.ise(t, e1),
        "ISE_e2": rm.ise(t, e2),
        "ISV": rm.isv(t, u),
        "final_e1": e1[:, -1],
        "final_e2": e2[:, -1],
        "settle_e1": rm.settling_time(t, e1, 0.05),
        "settle_s": rm.settling_time(t, s, 0.01),
    }
    chat = [rm.chattering_index(t, u[i]) for i in range(4)]
    expect["total_variation_rate"] = np.array([c.total_variation_rate for c in chat])
    expect["reversals_per_second"] = np.array([c.reversals_per_second for c in chat])
    expect["peak_u"] = np.abs(u).max(axis=1)
    assert set(lean.metrics) == set(expect)
    for name, want in expect.items():
        np.testing.assert_allclose(lean.metrics[name], want, rtol=1e-12, atol=0, err_msg=name)
        np.testing.assert_array_equal(lean.metrics[name], full.metrics[name], err_msg=name)
    # The spectral part of the index needs the full series: present only then.
    np.testing.assert_allclose(
        full.metrics["hf_power_fraction"], [c.hf_power_fraction for c in chat], rtol=1e-12
    )
    assert "hf_power_fraction" not in lean.metrics
    # From the definition alone: a run outside the band at t = 0 cannot settle before
    # t[1], and one outside it at t_final has not settled (inf, a real outcome).
    out0, out_end = np.abs(s[:, 0]) > 0.01, np.abs(s[:, -1]) > 0.01
    assert out0.any() and np.all(lean.metrics["settle_s"][out0] >= t[1])
    np.testing.assert_array_equal(np.isinf(lean.metrics["settle_s"]), out_end)


def test_single_block_closed_form():
    # A lone filtered derivative with its input held at 0: w' = -w / tau, y = -w / tau,
    # so y(t) = -(w0 / tau) exp(-t / tau). The trapezoidal rule of c exp(-lam t) on the
    # uniform grid t_k = k h, k = 0..N, is the geometric sum
    #   c h / 2 (1 + r) / (1 - r) (1 - r^N),  r = exp(-lam h),
    # and |y| <= tol from t* = tau ln(|w0| / (tau tol)) on.
    blk = rovctl.blocks.filtered_derivative(1.0)
    w0 = np.array([1.0, 2.0, -3.0])
    tau = np.array([0.5, 1.0, 2.0])
    T, dt, tol = 2.0, 1e-3, 0.1
    res = rovctl.simulate_batch(
        blk,
        T,
        x0=w0[:, None],
        params={"fd_tau": tau},
        dt=dt,
        errors=("qdot_hat",),
        control=None,
        settling={"qdot_hat": tol},
    )
    y = res.signal("qdot_hat")
    np.testing.assert_allclose(y, -(w0 / tau)[:, None] * np.exp(-res.time / tau[:, None]), 1e-10)

    def trapz_exp(c, lam):
        r = np.exp(-lam * dt)
        return c * dt / 2 * (1 + r) / (1 - r) * (1 - r ** round(T / dt))

    np.testing.assert_allclose(
        res.metrics["IAE_qdot_hat"], trapz_exp(np.abs(w0) / tau, 1 / tau), 1e-9
    )
    np.testing.assert_allclose(
        res.metrics["ISE_qdot_hat"], trapz_exp(w0**2 / tau**2, 2 / tau), 1e-9
    )
    tstar = tau * np.log(np.abs(w0) / (tau * tol))
    settle = res.metrics["settle_qdot_hat"]
    assert tstar[0] < T < tstar[1]  # run 0 settles within T, runs 1 and 2 do not
    assert tstar[0] <= settle[0] < tstar[0] + dt
    assert np.isinf(settle[1:]).all()
    assert "ISV" not in res.metrics


def test_nonfinite_run_is_flagged_frozen_and_excluded():
    # Plant alone with a2 = 0: q' = a1 q grows like R(a1 h)^k per ODE4 step; a1 = 800
    # overflows within the horizon, the other runs are ordinary.
    plant = rovctl.rov_pitch_plant(a2=0.0, x0=(0.0, 1.0))
    a1 = np.array([0.6, 800.0, -1.0])
    kw = dict(errors=(), control=None, dt=1e-3)
    warned = r"1 of 3 runs went non-finite \(runs 1\); first non-finite value at t = 0\.8"
    with pytest.warns(RuntimeWarning, match=warned):
        res = rovctl.simulate_batch(plant, 1.5, params={"a1": a1}, **kw)
    assert res.finite.tolist() == [True, False, True]
    assert res.nonfinite_runs.tolist() == [1]
    # Closed form: with a2 = u = d = 0, q' = a1 q and RK4 multiplies q by
    # R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24, z = a1 h, per step: q_k = R^k. Step k is
    # non-finite once the derivative a1 q_k evaluated at its end overflows, i.e. from
    # k* = floor(ln(fmax / a1) / ln R) + 1 = 881 on (q_k itself would overflow at ~889).
    # Stage overflow: the k4 stage a1 q_{k-1} (1 + z + z^2/2 + z^3/4) exceeds a1 q_k by
    # the factor (1 + z + z^2/2 + z^3/4) / R = 1.0115, so it can flag one step earlier;
    # allow +-1 step.
    z = 800.0 * 1e-3
    big_r = 1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24
    k_star = math.floor(math.log(np.finfo(float).max / 800.0) / math.log(big_r)) + 1
    k = round(float(res.nonfinite_time[1]) / 1e-3)
    assert abs(k - k_star) <= 1, (k, k_star)
    assert math.isclose(res.nonfinite_time[1], k * 1e-3, rel_tol=1e-12)
    assert np.isnan(res.nonfinite_time[[0, 2]]).all()
    assert np.isfinite(res.outputs[1, :, :k]).all() and np.isnan(res.outputs[1, :, k:]).all()
    # The others are untouched: equal to a batch without the bad run.
    ok = rovctl.simulate_batch(plant, 1.5, params={"a1": a1[[0, 2]]}, **kw)
    np.testing.assert_array_equal(res.outputs[[0, 2]], ok.outputs)
    # With metrics: NaN for the bad run, never averaged in.
    with pytest.warns(RuntimeWarning, match=r"1 of 3 runs went non-finite \(runs 1\)"):
        res = rovctl.simulate_batch(
            plant, 1.5, params={"a1": a1}, errors=("q",), control=None, metrics_only=True
        )
    assert np.isnan(res.metrics["IAE_q"][1]) and np.isfinite(res.metrics["IAE_q"][[0, 2]]).all()
    rows = res.table("records")
    assert rows[1]["IAE_q"] is None and rows[1]["finite"] is False


def test_decimation_outputs_subset_and_table(quiet):
    loop = thesis_loop("ntsmc2")
    kw = dict(x0={"plant_theta": [5.0, 3.0]}, dt=1e-2)
    full = rovctl.simulate_batch(loop, 1.0, **kw)
    dec = rovctl.simulate_batch(loop, 1.0, outputs=["u", "e1"], decimate=10, **kw)
    np.testing.assert_array_equal(dec.time, full.time[::10])
    assert dec.outputs.shape == (2, 2, 11)
    np.testing.assert_array_equal(dec.signal("u"), full.signal("u")[:, ::10])
    for k in dec.metrics:  # metrics always use the full grid
        np.testing.assert_array_equal(dec.metrics[k], full.metrics[k])
    cols = dec.table()
    assert next(iter(cols)) == "run" and list(cols)[-2:] == ["finite", "nonfinite_time"]
    assert len(dec.table("records")) == 2
    csv_text = dec.to_csv().splitlines()
    assert csv_text[0].split(",")[:2] == ["run", "IAE_e1"] and len(csv_text) == 3


def test_scalar_params_and_defaults_broadcast(quiet):
    # Without any array, one run with the blocks' defaults: the thesis case at t = 0
    # (s = 0 on the surface, e = (4, -4)).
    res = rovctl.simulate_batch(thesis_loop("ntsmc1"), 0.01, dt=1e-3, outputs=["e1", "e2", "s"])
    assert res.n_runs == 1
    assert res.outputs[0, :, 0].tolist() == [4.0, -4.0, 0.0]
    res = rovctl.simulate_batch(thesis_loop("ntsmc1"), 0.01, n_runs=3, dt=1e-3)
    assert res.outputs.shape[0] == 3
    assert np.all(res.outputs == res.outputs[:1])


def test_validation_warns_once_per_condition():
    loop = thesis_loop("ntsmc1")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        rovctl.simulate_batch(loop, 0.01, params={"k": [0.0, 0.0, 1.0]}, metrics_only=True)
    msgs = [str(w.message) for w in caught if w.category is rovctl.TheoremConditionWarning]
    assert len(msgs) == len(set(msgs)) and any("k > 0" in m for m in msgs)


def test_bad_inputs(quiet):
    loop = thesis_loop("ntsmc1")

    def bad(match, **kw):
        args = dict(t_final=0.01, dt=1e-3)
        args.update(kw)
        with pytest.raises(ValueError, match=match):
            rovctl.simulate_batch(loop, **args)

    bad("batch axes of different lengths", x0={"plant_theta": [1.0, 2.0]}, params={"b": [1, 2, 3]})
    bad("n_runs = 4", n_runs=4, params={"b": [1.0, 2.0]})
    bad("n_runs must be an integer >= 1", n_runs=0)
    bad(r"params\['b'\] must be a number or an array of shape \(n_runs,\)", params={"b": [[2.0]]})
    bad(r"x0 must have shape \(n_runs, 4\)", x0=np.zeros((3, 5)))
    bad("x0: unknown state 'theta'", x0={"theta": 1.0})
    bad("unknown parameter 'nope'", params={"nope": 1.0})
    bad("names no block", params={"nope.k": 1.0})
    bad("block 'controller' has no parameter 'a1'", params={"controller.a1": 1.0})
    bad("b must be nonzero", params={"b": [2.0, 0.0, 1.0]})
    bad("beta must lie in the open interval", params={"beta": [0.5, 1.5]})
    bad(r"params\['b'\] must be finite", params={"b": [2.0, np.nan]})
    bad("solver must be one of", solver="rk45")
    bad("outputs: 'nope'", outputs=["nope"])
    bad("errors: 'x'", errors=("x",))
    bad(r"settling\['e1'\] must be a finite tolerance > 0", settling={"e1": 0.0})
    bad("decimate must be an integer >= 1", decimate=0)
    bad("dt must lie in", dt=1.0)

    with pytest.raises(TypeError, match=r"system must be a control"):
        rovctl.simulate_batch(object(), 0.01)


def _ramp_and_lobes():
    # y1 = c - t crosses a band linearly between two samples; y2 = a (1 - t/2) sin 2 pi t
    # leaves and re-enters it lobe after lobe; clock = t
    def out(t, x, u, params):
        zero = 0.0 * x[0]
        y2 = params["a"] * (1.0 - t / 2.0) * np.sin(2.0 * np.pi * t)
        return [params["c"] - t + zero, y2 + zero, t + zero]

    return ct.nlsys(
        lambda t, x, u, params: params["g"] * x,
        out,
        states=1,
        inputs=0,
        outputs=["y1", "y2", "clock"],
        params={"a": 1.0, "c": 0.5, "g": -1.0},
        name="sig",
    )


def test_values_at_settling_are_the_settling_sample():
    # y1 = c - t enters |y1| <= tol at t* = c - tol, between two samples: the settling
    # sample is the first grid point after t*, ceil(t* / h) h, where y1 = c - ceil(t*/h) h
    # (never a value interpolated to t*). c = 0.05 starts inside and leaves at
    # t = c + tol (inf, NaN: the value taken at t = 0 is void); c = 2 never enters
    # (inf, NaN). y2 = 0 (a = 0) is inside from t = 0: settled at 0. Run 0's state
    # overflows (x' = 800 x from 1e300) after a few steps, after run 3's values at t = 0
    # were taken: it is dropped and the others' values are compacted past it.
    h, tol, T = 1e-3, 0.1234, 0.5
    c = np.array([0.5, 0.5, 0.45, 0.05, 2.0])
    a = np.array([1.0, 1.0, 0.2, 0.0, 1.0])
    g = np.array([800.0, -1.0, -1.0, -1.0, -1.0])
    x0 = np.array([[1e300], [1.0], [1.0], [1.0], [1.0]])
    with pytest.warns(RuntimeWarning, match=r"1 of 5 runs went non-finite \(runs 0\)"):
        res = rovctl.simulate_batch(
            _ramp_and_lobes(),
            T,
            x0=x0,
            params={"a": a, "c": c, "g": g},
            dt=h,
            errors=(),
            control=None,
            settling={"y1": tol, "y2": 0.3},
            at_settle={"y1": ["clock", "y1"], "y2": ["clock"]},
        )
    m = res.metrics
    k = np.ceil((c[1:3] - tol) / h)  # 377, 327
    np.testing.assert_allclose(m["settle_y1"][1:3], k * h, rtol=1e-12)
    np.testing.assert_allclose(m["clock_at_settle_y1"][1:3], k * h, rtol=1e-12)
    np.testing.assert_allclose(m["y1_at_settle_y1"][1:3], c[1:3] - k * h, rtol=1e-9)
    assert np.isinf(m["settle_y1"][3:]).all() and np.isnan(m["y1_at_settle_y1"][3:]).all()
    assert m["settle_y2"][3] == 0.0 and m["clock_at_settle_y2"][3] == 0.0
    assert np.isnan(m["clock_at_settle_y1"][0]) and np.isnan(m["clock_at_settle_y2"][0])
    # y2 re-enters the band lobe after lobe: the value is the one at its last entry, the
    # settling time of the record (rovctl.analysis.settling_time on the kept series)
    want = rm.settling_time(res.time, res.signal("y2")[1:], 0.3)
    assert want[0] > 0.25  # the first lobe leaves the band: a re-entry is measured
    np.testing.assert_array_equal(m["clock_at_settle_y2"][1:], want)
    np.testing.assert_array_equal(m["settle_y2"][1:], want)


def test_values_at_settling_refuse_bad_names(quiet):
    loop = thesis_loop("ntsmc1")
    kw = dict(t_final=0.01, dt=1e-3, settling={"s": 1e-3})
    with pytest.raises(ValueError, match="at_settle: 'e1' has no settling band"):
        rovctl.simulate_batch(loop, at_settle={"e1": ["e2"]}, **kw)
    with pytest.raises(ValueError, match=r"at_settle\['s'\]: 'nope'"):
        rovctl.simulate_batch(loop, at_settle={"s": ["nope"]}, **kw)
    with pytest.raises(TypeError, match="at_settle must be a dict"):
        rovctl.simulate_batch(loop, at_settle=["s"], **kw)
