"""Observers and the n-DOF chain: equations by hand, vector vs 1-DOF, the section 5.3 case.

Expected values are hand-derived from eqs. 4.4-4.9 and from Davila, Fridman & Levant
(2005), or computed by an independent method (matrix exponential, a numpy RK4 written
here from the equations, closed-form filter responses).
"""

import math
import warnings

import control as ct
import numpy as np
import pytest
import scipy.linalg

import rovctl
from rovctl import Block
from rovctl.studies import reproduce_observer
from rovctl.studies.observer import OBSERVER_TOL

ROV_F, ROV_G = rovctl.blocks.rov_pitch_model()


def _out(resp, name):
    return resp.outputs[list(resp.output_labels).index(name)]


def _source(funs, names, name="src"):
    def output(t, x, u, p, m):
        return [f(t) for f in funs]

    return Block(None, output, params={}, inputs=[], outputs=names, states=[], name=name)


def _loop(blocks, outputs):
    conns = []
    srcs = {y: f"{b.name}.{y}" for b in blocks for y in b.output_labels}
    for b in blocks:
        for u in b.input_labels:
            conns.append([f"{b.name}.{u}", srcs[u]])
    return ct.interconnect(
        blocks,
        connections=conns,
        inplist=[],
        outlist=outputs,
        outputs=outputs,
        check_unused=False,
    )


# --- the thesis observer's equations at fixed points ------------------------------------


def _f2(x, v, m):
    return [-x[0] + 0.5 * v[1], x[0] * v[0]]


def _g2(x, m):
    return [1.0, 2.0]


def test_thesis_observer_equations_by_hand_n2():
    obs = rovctl.thesis_observer(
        _f2, _g2, 2, eta0=0.1, eta2=1.0, eta3=1.0, eta5=1.0, alpha=0.5, beta=2.0,
        kappa=1.0, gamma=0.3, theta1=0.1, theta2=0.2,
    )  # fmt: skip
    assert obs.input_labels == ["x[0]", "x[1]", "u[0]", "u[1]"]
    assert obs.output_labels == ["xhat[0]", "xhat[1]", "vhat[0]", "vhat[1]"]
    xhat, vhat, x, u = [1.0, -0.5], [3.0, 4.0], [0.0, 0.0], [0.2, -0.1]
    # ||vhat|| = 5, w = ||vhat|| + kappa = 6, eta1 = eta5 + eta0 = 1.1, eta4 = 1 + eta0 = 1.1
    h = 0.1 + 0.3 + 1.1 * 1.0 + 6 * 0.2 + 6**0.5 + 6**2 / 2**2
    # e = xhat - x = (1, -0.5)
    dx0 = 3.0 - h * 1 - 1.1 * 1.0 - 1.0 * 1.0 - 1.0 * 1.0
    dx1 = 4.0 + h + 1.1 * 0.5 + 0.5**0.5 + 0.25
    # f(x, vhat) = (-0 + 0.5 * 4, 0 * 3) = (2, 0), g = (1, 2); |e| = (1, 0.5)
    dv0 = -1.1 * 3.0 - 1.0 * 1.0 + 2.0 + 1.0 * 0.2
    dv1 = -1.1 * 4.0 - 1.0 * 0.5 + 0.0 + 2.0 * (-0.1)
    got = obs.dynamics(0.0, xhat + vhat, x + u)
    np.testing.assert_allclose(got, [dx0, dx1, dv0, dv1], rtol=1e-13)
    assert obs.output(0.0, xhat + vhat, x + u).tolist() == xhat + vhat


def test_thesis_observer_callables_and_relations():
    gamma = lambda t: 0.2 + 0.1 * t  # noqa: E731
    theta2 = lambda x, v, m: 0.6 + 0.0 * m.sin(x[0])  # noqa: E731
    obs = rovctl.thesis_observer(
        ROV_F, ROV_G, 1, gamma=gamma, theta2=theta2, eta1=1.1, eta4=1.1, kappa=2.0
    )
    # t = 1: gamma = 0.3; e = 0 so only xhat' = vhat and vhat' = -1.1 vhat + f + g u
    d = obs.dynamics(1.0, [0.0, 1.0], [0.0, 0.0])
    assert d[0] == pytest.approx(1.0) and d[1] == pytest.approx(-1.1 + 0.6)
    # e = 0.5 > 0 brings in h: ||vhat|| = 1, w = 3
    h = 0.0 + 0.3 + 1.1 * 2 + 3 * 0.6 + 3**0.9 + 3**1.3  # n = 1
    d = obs.dynamics(1.0, [0.5, 1.0], [0.0, 0.0])
    assert d[0] == pytest.approx(1.0 - h - 1.1 * 0.5 - 0.5**0.9 - 0.5**1.3, rel=1e-13)
    assert d[1] == pytest.approx(-1.1 - 0.5 + 0.6, rel=1e-13)
    # eta1 and eta4 follow eta0 and eta5 (no free parameters)
    assert "obs_eta1" not in obs.params and "obs_eta4" not in obs.params
    d2 = obs.dynamics(1.0, [0.0, 1.0], [0.0, 0.0], params={"obs_eta0": 0.4})
    assert d2[1] == pytest.approx(-1.4 + 0.6)


# --- the super-twisting observer --------------------------------------------------------


def test_super_twisting_equations_by_hand():
    obs = rovctl.super_twisting_observer(ROV_F, ROV_G, 1, f_plus=1.0, k1=7.0, k2=2.0)
    # x = 1, xhat = 0.75: e = x - xhat = 0.25, |e|^(1/2) = 0.5; vhat = 2, u = 0.5
    d = obs.dynamics(0.0, [0.75, 2.0], [1.0, 0.5])
    assert d[0] == pytest.approx(2.0 + 7.0 * 0.5, rel=1e-14)
    assert d[1] == pytest.approx(0.6 * 2.0 + 3.0 * math.sin(1.0) + 2.0 * 0.5 + 2.0, rel=1e-14)
    d = obs.dynamics(0.0, [1.25, 2.0], [1.0, 0.5])  # e = -0.25
    assert d[0] == pytest.approx(2.0 - 3.5) and d[1] == pytest.approx(
        1.2 + 3.0 * math.sin(1.0) + 1.0 - 2.0
    )


def test_super_twisting_conditions_by_hand():
    # k1_min = sqrt(2 / (k2 - f+)) (k2 + f+) = sqrt(2 / 1) * 3 for (2, 1)
    c = rovctl.blocks.super_twisting_conditions(5.0, 2.0, 1.0)
    assert c["k1_min"] == pytest.approx(3.0 * math.sqrt(2.0))
    r = 5.0 / (3.0 * math.sqrt(2.0))
    assert c["holds"] and c["p_max"] == pytest.approx((r - 1) / (r + 1))
    assert not rovctl.blocks.super_twisting_conditions(4.0, 2.0, 1.0)["holds"]
    assert rovctl.blocks.super_twisting_conditions(4.0, 1.0, 1.0)["k2_above_f_plus"] is False
    # the former key names still answer, with a deprecation warning
    with pytest.warns(DeprecationWarning, match="'alpha1_min' is deprecated"):
        assert c["alpha1_min"] == c["k1_min"]


def test_super_twisting_gain_checks():
    with warnings.catch_warnings():
        warnings.simplefilter("error", rovctl.TheoremConditionWarning)
        rovctl.super_twisting_observer(ROV_F, ROV_G, 1, f_plus=1.0, k1=4.5, k2=2.0)
    # Levant's gains 1.5 sqrt(f+), 1.1 f+ (the defaults) violate the sufficient condition
    with pytest.warns(rovctl.TheoremConditionWarning, match="Davila"):
        obs = rovctl.super_twisting_observer(ROV_F, ROV_G, 1, f_plus=4.0)
    assert obs.params["st_k1"] == 3.0 and obs.params["st_k2"] == pytest.approx(4.4)
    # the factory's message names its own keywords; a params override names the keys
    with pytest.raises(ValueError, match=r"^k2 must exceed the perturbation bound f_plus"):
        rovctl.super_twisting_observer(ROV_F, ROV_G, 1, f_plus=2.0, k1=9.0, k2=2.0)
    with pytest.raises(ValueError, match=r"^st_k2 must exceed the perturbation bound st_f_plus"):
        obs.validate({"st_k2": 3.0})
    with pytest.raises(ValueError, match="f_plus"):
        rovctl.super_twisting_observer(ROV_F, ROV_G, 1, f_plus=-1.0)


# --- bad input --------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"kappa": 0.0}, "kappa"),
        ({"kappa": -1.0}, "kappa"),
        ({"gamma": 0.0}, "gamma"),
        ({"gamma": lambda t: -1.0}, "gamma"),
        ({"alpha": 1.0}, "alpha"),
        ({"alpha": 0.0}, "alpha"),
        ({"beta": 0.9}, "beta"),
        ({"eta0": 0.0}, "eta0"),
        ({"eta2": -1.0}, "eta2"),
        ({"eta3": 0.0}, "eta3"),
        ({"eta5": 0.0}, "eta5"),
        ({"theta1": -0.1}, "theta1"),
        ({"eta1": 1.0}, "eta1 must equal eta5 \\+ eta0"),
        ({"eta4": 1.0}, "eta4 must equal 1 \\+ eta0"),
        ({"xhat0": [0.0, 0.0]}, "xhat0"),
        ({"vhat0": [0.0, 1.0]}, "vhat0"),
        ({"inputs": ["theta"]}, "inputs"),
        ({"outputs": ["a", "b", "c"]}, "outputs"),
    ],
)
def test_thesis_observer_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        rovctl.thesis_observer(ROV_F, ROV_G, 1, **kwargs)


def test_dimension_mismatches_name_the_callable():
    with pytest.raises(ValueError, match="f must return n = 1"):
        rovctl.thesis_observer(lambda x, v, m: [0.0, 0.0], ROV_G, 1)
    with pytest.raises(ValueError, match="f must be callable as f"):
        rovctl.thesis_observer(_f2, ROV_G, 1)  # reads v[1] of a 1-DOF chain
    with pytest.raises(ValueError, match="g must return n = 2"):
        rovctl.thesis_observer(_f2, ROV_G, 2)
    with pytest.raises(ValueError, match="g must return n = 2"):
        rovctl.super_twisting_observer(_f2, ROV_G, 2, f_plus=1.0)
    with pytest.raises(ValueError, match="g must return n = 3"):
        rovctl.double_integrator_chain(_f3, _g2, 3)
    with pytest.raises(ValueError, match="f must be a callable"):
        rovctl.double_integrator_chain(1.0, _g2, 2)
    with pytest.raises(ValueError, match="x0 must have 2n = 4"):
        rovctl.double_integrator_chain(_f2, _g2, 2, x0=[0.0, 1.0])


def test_simulate_params_are_validated_and_eta1_is_not_free(quiet):
    obs = rovctl.thesis_observer(ROV_F, ROV_G, 1)
    loop = _loop([_source([math.sin, math.cos], ["theta", "u"]), obs], ["theta_hat"])
    with pytest.raises(ValueError, match="obs_alpha"):
        rovctl.simulate(loop, 0.01, params={"obs_alpha": 1.5})
    with pytest.raises(ValueError, match="unknown parameter"):
        rovctl.simulate(loop, 0.01, params={"obs_eta1": 2.0})


def test_printed_n_of_eq_5_7_warns_for_one_dof():
    with pytest.warns(rovctl.TheoremConditionWarning, match="obs_n = 2"):
        obs = rovctl.thesis_observer(ROV_F, ROV_G, 1, n_formula=2)
    assert obs.params["obs_n"] == 2


# --- the n-DOF chain --------------------------------------------------------------------


def _f3(x, v, m):
    # three pendulum-like DOFs coupled by springs and a velocity product
    return [
        -m.sin(x[0]) - 2.0 * (x[0] - x[1]),
        -2.0 * (x[1] - x[0]) - 2.0 * (x[1] - x[2]) + 0.1 * v[0] * v[2],
        -2.0 * (x[2] - x[1]) - 0.5 * v[2],
    ]


def _g3(x, m):
    return [1.0, 1.0 + 0.5 * m.cos(x[1]), 2.0]


def test_chain_n3_coupled_equations_by_hand():
    chain = rovctl.double_integrator_chain(_f3, _g3, 3)
    assert chain.state_labels == ["x[0]", "x[1]", "x[2]", "v[0]", "v[1]", "v[2]"]
    assert chain.input_labels == ["u[0]", "u[1]", "u[2]", "d[0]", "d[1]", "d[2]"]
    x, v, u, d = [0.5, 0.0, -1.0], [1.0, -2.0, 3.0], [0.1, 0.2, 0.3], [0.01, 0.02, 0.03]
    acc = [
        -math.sin(0.5) - 2 * 0.5 + 0.1 + 0.01,
        -2 * (0 - 0.5) - 2 * (0 + 1) + 0.1 * 1 * 3 + (1 + 0.5 * math.cos(0.0)) * 0.2 + 0.02,
        -2 * (-1 - 0) - 0.5 * 3 + 2 * 0.3 + 0.03,
    ]
    np.testing.assert_allclose(chain.dynamics(0.0, x + v, u + d), v + acc, rtol=1e-14)
    np.testing.assert_allclose(chain.output(0.0, x + v, u + d), x + v + acc, rtol=1e-14)


def test_chain_n3_linear_against_matrix_exponential():
    # f = -K x - C v (coupled), g = 1, u = d = 0: xdot = A x exactly, so x(t) = e^{At} x0.
    K = np.array([[2.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 1.0]])
    C = 0.2 * np.eye(3)

    def f(x, v, m):
        return [-sum(K[i, j] * x[j] + C[i, j] * v[j] for j in range(3)) for i in range(3)]

    x0 = [1.0, 0.0, -0.5, 0.0, 0.3, 0.0]
    chain = rovctl.double_integrator_chain(f, lambda x, m: [1.0] * 3, 3, x0=x0)
    resp = rovctl.simulate(chain, 2.0, dt=1e-2)
    A = np.block([[np.zeros((3, 3)), np.eye(3)], [-K, -C]])
    exact = scipy.linalg.expm(A * 2.0) @ np.array(x0)
    np.testing.assert_allclose(resp.states[:, -1], exact, atol=1e-8)


def test_chain_n1_is_the_rov_pitch_plant():
    names = {"inputs": ["u", "d"], "outputs": ["theta", "q", "qdot"], "states": ["theta", "q"]}
    chain = rovctl.double_integrator_chain(ROV_F, ROV_G, 1, **names)
    plant = rovctl.rov_pitch_plant()
    rng = np.random.default_rng(3)
    for _ in range(5):
        x, u = rng.normal(size=2), rng.normal(size=2)
        np.testing.assert_allclose(chain.dynamics(0, x, u), plant.dynamics(0, x, u), rtol=1e-15)
        np.testing.assert_allclose(chain.output(0, x, u), plant.output(0, x, u), rtol=1e-15)


# --- vector observer vs n one-DOF observers on a decoupled chain --------------------------
# The thesis observer couples the DOFs only through h(x, vhat), which uses ||vhat|| and
# n. What is exactly true on a decoupled chain: if only DOF 0 moves (x_i = u_i = 0 and
# zero estimates for i > 0), then e_i = 0 and sgn(0) = 0 keep xhat_i = vhat_i = 0, so
# ||vhat|| = |vhat_0| and DOF 0 follows the 1-DOF observer with the same n in 4.9,
# exactly. When all DOFs move, ||vhat|| mixes them and the 1-DOF observers differ; the
# vector form is then checked against a hand-written integration of 4.6-4.9.


def _decoupled(n):
    def f(x, v, m):
        return [0.6 * v[i] + 3.0 * m.sin(x[i]) for i in range(n)]

    return f, (lambda x, m: [2.0] * n)


INPUTS = [lambda t: 5 * math.sin(3 * t), lambda t: 4 * math.cos(2 * t), lambda t: -3.0]


def _observer_run(kind, n, x0, u_funs, t_final, dt, **kw):
    f, g = _decoupled(n)
    plant = rovctl.double_integrator_chain(
        f,
        g,
        n,
        x0=x0,
        inputs=[f"u[{i}]" for i in range(n)] + [f"d[{i}]" for i in range(n)],
    )
    src = _source(
        u_funs + [lambda t: 0.0] * n, [f"u[{i}]" for i in range(n)] + [f"d[{i}]" for i in range(n)]
    )
    names = {
        "inputs": [f"x[{i}]" for i in range(n)] + [f"u[{i}]" for i in range(n)],
        "outputs": [f"xhat[{i}]" for i in range(n)] + [f"vhat[{i}]" for i in range(n)],
    }
    if kind == "thesis":
        obs = rovctl.thesis_observer(f, g, n, name="obs", **names, **kw)
    else:
        obs = rovctl.super_twisting_observer(f, g, n, name="obs", **names, **kw)
    outs = [f"x[{i}]" for i in range(n)] + [f"v[{i}]" for i in range(n)] + obs.output_labels
    return rovctl.simulate(_loop([plant, src, obs], outs), t_final, dt=dt)


def test_vector_thesis_observer_equals_one_dof_when_only_dof0_moves(quiet):
    kw = {"kappa": 20.0, "gamma": 0.1}
    vec = _observer_run("thesis", 3, [1.0, 0, 0, -2.0, 0, 0], [INPUTS[0], *[lambda t: 0.0] * 2],
                        2.0, 1e-3, **kw)  # fmt: skip
    one = _observer_run("thesis", 1, [1.0, -2.0], [INPUTS[0]], 2.0, 1e-3, n_formula=3, **kw)
    np.testing.assert_allclose(_out(vec, "xhat[0]"), _out(one, "xhat[0]"), rtol=0, atol=1e-12)
    np.testing.assert_allclose(_out(vec, "vhat[0]"), _out(one, "vhat[0]"), rtol=0, atol=1e-12)
    for i in (1, 2):
        assert np.all(_out(vec, f"xhat[{i}]") == 0.0) and np.all(_out(vec, f"vhat[{i}]") == 0.0)
    # ... and it differs from the 1-DOF observer with n = 1 in 4.9 (the n is not cosmetic)
    one_n1 = _observer_run("thesis", 1, [1.0, -2.0], [INPUTS[0]], 2.0, 1e-3, **kw)
    assert np.max(np.abs(_out(one_n1, "vhat[0]") - _out(one, "vhat[0]"))) > 1e-3


def _hand_thesis_rhs(t, s, x, u, n, kw):
    # eqs. 4.6-4.9 for the decoupled chain, written with numpy from the thesis
    xh, vh = s[:n], s[n:]
    e = xh - x
    eta0, eta2, eta3, eta5, al, be = 0.1, 1.0, 1.0, 1.0, 0.9, 1.3
    eta1, eta4 = eta5 + eta0, 1 + eta0
    w = np.sqrt(np.sum(vh**2)) + kw["kappa"]
    h = 0.0 + kw["gamma"] + eta4 * kw["kappa"] + w * 0.6 + eta2 * w**al + eta3 / n**be * w**be
    sg = np.sign(e)
    dxh = vh - h * sg - eta1 * e - eta2 * np.abs(e) ** al * sg - eta3 * np.abs(e) ** be * sg
    dvh = -eta4 * vh - eta5 * np.abs(e) + 0.6 * vh + 3 * np.sin(x) + 2.0 * u
    return np.concatenate([dxh, dvh])


def test_vector_thesis_observer_against_hand_written_integration(quiet):
    # All three DOFs move; compare with an RK4 of the plant + 4.6-4.9 written here.
    # 0.3 s covers the reaching phase (no sliding yet, where sign switches would make
    # two correct implementations differ by rounding).
    kw = {"kappa": 20.0, "gamma": 0.1}
    n, dt, tf = 3, 1e-3, 0.3
    x0 = np.array([1.0, -0.5, 0.8, -2.0, 1.0, 0.5])
    vec = _observer_run("thesis", n, list(x0), INPUTS, tf, dt, **kw)
    s = np.concatenate([x0, np.zeros(2 * n)])

    def rhs(t, s):
        x, v, ob = s[:n], s[n : 2 * n], s[2 * n :]
        u = np.array([f(t) for f in INPUTS])
        acc = 0.6 * v + 3 * np.sin(x) + 2.0 * u
        return np.concatenate([v, acc, _hand_thesis_rhs(t, ob, x, u, n, kw)])

    for k in range(round(tf / dt)):
        t = k * dt
        k1 = rhs(t, s)
        k2 = rhs(t + dt / 2, s + dt / 2 * k1)
        k3 = rhs(t + dt / 2, s + dt / 2 * k2)
        k4 = rhs(t + dt, s + dt * k3)
        s = s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    got = [_out(vec, f"xhat[{i}]")[-1] for i in range(n)] + [
        _out(vec, f"vhat[{i}]")[-1] for i in range(n)
    ]
    np.testing.assert_allclose(got, s[2 * n :], rtol=1e-9, atol=1e-9)
    # the 1-DOF observers, each with its own |vhat_i|, do not give the same estimates
    one = _observer_run("thesis", 1, [x0[0], x0[3]], [INPUTS[0]], tf, dt, n_formula=3, **kw)
    assert abs(_out(one, "vhat[0]")[-1] - got[n]) > 5e-5


def test_vector_super_twisting_equals_independent_one_dof_observers(quiet):
    # The super-twisting observer has no coupling term: on a decoupled chain each DOF of
    # the vector observer is exactly the 1-DOF observer of that DOF.
    x0 = [1.0, -0.5, 0.8, -2.0, 1.0, 0.5]
    vec = _observer_run("st", 3, x0, INPUTS, 1.0, 1e-3, f_plus=30.0)
    for i in range(3):
        one = _observer_run("st", 1, [x0[i], x0[3 + i]], [INPUTS[i]], 1.0, 1e-3, f_plus=30.0)
        np.testing.assert_allclose(_out(vec, f"xhat[{i}]"), _out(one, "xhat[0]"), atol=1e-12)
        np.testing.assert_allclose(_out(vec, f"vhat[{i}]"), _out(one, "vhat[0]"), atol=1e-12)


def test_super_twisting_reaches_the_band_and_stays(quiet):
    # xddot = u + d with u = sin t, d = 0.5 sin 2t: observer model f = 0, g = 1, so the
    # perturbation is F = d, |F| <= 0.5 < f+ = 1 (a known bound). Gains satisfying
    # Davila et al.'s condition: k2 = 2 f+, k1 = 1.1 sqrt(2 / f+) 3 f+.
    fp = 1.0
    a1, a2 = 1.1 * math.sqrt(2.0 / fp) * 3 * fp, 2 * fp
    assert rovctl.blocks.super_twisting_conditions(a1, a2, fp)["holds"]
    plant = rovctl.double_integrator_chain(
        lambda x, v, m: [0.0], lambda x, m: [1.0], 1, x0=[1.0, 0.5], inputs=["u", "d"]
    )
    src = _source([math.sin, lambda t: 0.5 * math.sin(2 * t)], ["u", "d"])
    obs = rovctl.super_twisting_observer(
        lambda x, v, m: [0.0], lambda x, m: [1.0], 1, f_plus=fp, k1=a1, k2=a2,
        inputs=["x[0]", "u"], name="obs",
    )  # fmt: skip
    loop = _loop([plant, src, obs], ["x[0]", "v[0]", "theta_hat", "q_hat"])
    resp = rovctl.simulate(loop, 10.0, dt=1e-3)
    t = resp.time
    ex = _out(resp, "theta_hat") - _out(resp, "x[0]")
    ev = _out(resp, "q_hat") - _out(resp, "v[0]")
    tx = rovctl.analysis.settling_time(t, ex, 1e-4)
    tv = rovctl.analysis.settling_time(t, ev, 1e-2)
    assert tx < 5.0 and tv < 5.0  # reaches the bands and stays to the end (10 s)
    from rovctl.analysis import super_twisting_bound

    bound = super_twisting_bound(-ex[0], -ev[0], k1=a1, k2=a2, f_plus=fp, warn=False)
    assert bound.applicable and max(tx, tv) <= bound.value


# --- the section 5.3 case ---------------------------------------------------------------


@pytest.fixture(scope="module")
def case():
    return reproduce_observer(t_final=8.0, dt=1e-3)


def test_observer_case_schema_and_initial_errors(case):
    assert list(case) == [
        "thesis_observer",
        "thesis_observer_n1",
        "super_twisting",
        "super_twisting_theorem_gains",
    ]
    for r in case.values():
        assert set(r["x"]) == set(r["v"]) == {"settled_at", "tail_max_abs_error"}
        assert r["tol"] == OBSERVER_TOL
        resp = r["response"]
        # zero initial estimates against x(0) = 20, v(0) = -60
        assert _out(resp, "theta_hat")[0] - _out(resp, "theta")[0] == -20.0
        assert _out(resp, "q_hat")[0] - _out(resp, "q")[0] == 60.0
    assert set(case["thesis_observer"]["bounds_s"]) == {"lemma_4_1", "lemma_4_2", "lemma_4_3"}
    assert set(case["super_twisting"]["bounds_s"]) == {
        "super_twisting_bound",
        "super_twisting_optimized_bound",
    }
    # 4.10, second and third bounds with V0 = 20 + 60 (hand-evaluated)
    # Assumptions 2-3 fail on this run (|v| = 60 > kappa = 11 at t = 0): no bound applies,
    # as in the audit; the formulas still evaluate
    b = case["thesis_observer"]["bounds_s"]
    assert b["lemma_4_1"]["evaluates_to"] == pytest.approx(80**0.1 / (1.0 * 0.1))
    assert b["lemma_4_2"]["evaluates_to"] == pytest.approx(
        math.log(0.1 * 80**0.1 + 1.0) / (0.1 * 0.1)
    )
    for rec in b.values():
        assert rec["applicable"] is False and rec["value"] is None
        assert any(c["text"].startswith("Assumption 2") for c in rec["conditions"])


def test_observer_case_assumptions_measured(case):
    checks = case["thesis_observer"]["checks"]
    # Assumption 2 is violated at t = 0 already: |v(0)| = 60 > kappa = 11.
    assert checks["assumption_2"]["holds"] is False
    assert checks["assumption_2"]["max_norm_v"] >= 60.0
    # Assumption 3: max |d| on the simulated grid, evaluated here from the formula.
    t = case["thesis_observer"]["response"].time
    d = -0.15 * np.sin(4 * t) + 0.1 * np.cos(3 * t + 2) + 0.15 * np.sin(5 * t - 5)
    assert checks["assumption_3"]["max_norm_d"] == pytest.approx(np.abs(d).max(), rel=1e-12)
    assert checks["assumption_3"]["holds"] is bool(np.abs(d).max() <= 0.15)
    assert checks["assumption_4"]["holds"] is True


def test_thesis_observer_velocity_error_is_the_filtered_motion(case):
    # From 4.4 and 4.6 with f = a1 v + a2 sin x: e_v' = -(eta4 - a1) e_v - eta4 v
    # - eta5 |e_x| - d, a stable first-order filter (pole -0.5) driven by -1.1 v. With
    # v ~ A sin(10 t + phi) its steady amplitude is 1.1 A / |10j + 0.5|: e_v does not
    # converge to zero while v keeps moving.
    r = case["thesis_observer"]
    resp = r["response"]
    t, v = resp.time, _out(resp, "q")
    ev = _out(resp, "q_hat") - v
    ex = _out(resp, "theta_hat") - _out(resp, "theta")
    late = t >= 6.0
    predicted = 1.1 * np.abs(v[late]).max() / abs(10j + 0.5)  # 8.0 rad/s
    # (over this 8 s run the initial error, decaying as e^{-0.5 t}, still adds to it)
    assert np.abs(ev[late]).max() > 0.9 * predicted
    assert r["v"]["settled_at"] is None
    # The identity itself, integrated exactly for the linear part (exponential
    # integrator, trapezoidal forcing), agrees with the simulated e_v. Tolerance: e_x
    # chatters at the step (first-order sliding), so the trapezoid of its samples misses
    # its within-step average; without the -eta5 |e_x| term the mismatch is ten times
    # larger.
    d = _out(resp, "d")
    step = t[1] - t[0]
    decay = math.exp(-0.5 * step)

    def integrate(forcing):
        pred = np.empty_like(ev)
        pred[0] = ev[0]
        for k in range(len(t) - 1):
            pred[k + 1] = decay * pred[k] + step / 2 * (decay * forcing[k] + forcing[k + 1])
        return pred

    assert np.max(np.abs(integrate(-1.1 * v - np.abs(ex) - d) - ev)) < 0.12
    assert np.max(np.abs(integrate(-1.1 * v - d) - ev)) > 0.5


def test_super_twisting_settles_on_the_thesis_case(case):
    r = case["super_twisting"]
    assert r["x"]["settled_at"] is not None and r["x"]["settled_at"] < 2.0
    assert r["v"]["settled_at"] is not None and r["v"]["settled_at"] < 2.0
    assert r["checks"]["perturbation_bound"]["holds"] is True
    assert r["checks"]["gain_condition"]["holds"] is False  # Levant's gains
    assert case["super_twisting_theorem_gains"]["checks"]["gain_condition"]["holds"] is True


def test_non_finite_estimates_stop_the_run_with_the_time(quiet):
    # beta = 50 is admissible (beta >= 1) but |e_x|^beta with e_x(0) = -20 overflows
    obs = rovctl.thesis_observer(ROV_F, ROV_G, 1, beta=50.0)
    from rovctl.blocks import observer_case_loop

    with pytest.raises(rovctl.SimulationError, match=r"non-finite state at t = 0\.0005 s"):
        rovctl.simulate(observer_case_loop(obs), 0.1, dt=1e-3)  # at the first step's stages
