"""Levant's robust exact differentiator: equations, accuracy scaling with the step, loops.

Expected values are hand-derived from the differentiator's equations or come from the
accuracy theory (Levant 1998, 2003): with exact input values and a fixed step tau the
first-order differentiator keeps |z0 - f| ~ tau^2 and |z1 - f'| ~ tau.
"""

import math

import control as ct
import numpy as np
import pytest

import rovctl
from rovctl import Block

# Test signal: f = sin t + 0.5 cos(t/2); |f''| <= 1.125 and |f'''| <= 1.0625 for all t.
SIGNAL = (
    lambda t: math.sin(t) + 0.5 * math.cos(0.5 * t),
    lambda t: math.cos(t) - 0.25 * math.sin(0.5 * t),
    lambda t: -math.sin(t) - 0.125 * math.cos(0.5 * t),
)


def _source(fun, name="q"):
    def output(t, x, u, p, m):
        return [fun(t)]

    return Block(None, output, params={}, inputs=[], outputs=[name], states=[], name="src")


def _errors(red, order, dt, t_final):
    loop = ct.interconnect(
        [_source(SIGNAL[0]), red],
        connections=[["differentiator.q", "src.q"]],
        inplist=[],
        outlist=[f"differentiator.{y}" for y in red.output_labels],
        check_unused=False,
    )
    resp = rovctl.simulate(loop, t_final, dt=dt)
    t = resp.time
    tail = t >= t_final / 2
    out = []
    for i in range(order + 1):
        exact = np.array([SIGNAL[i](tt) for tt in t[tail]])
        out.append(np.max(np.abs(resp.outputs[i][tail] - exact)))
    return out


def test_first_order_equations_by_hand():
    red = rovctl.blocks.levant_differentiator(1, 9.0)
    # z = (0.5, -1), f = 2.5: z0 - f = -2, so z0' = -1.5 * 3 * sig^(1/2)(-2) + (-1)
    # = 4.5 sqrt(2) - 1 and z1' = -1.1 * 9 * sgn(z1 - z0') = -9.9 * sgn(-1 - 5.36) = 9.9.
    dz = red.dynamics(0.0, [0.5, -1.0], [2.5])
    assert dz[0] == pytest.approx(4.5 * math.sqrt(2.0) - 1.0, rel=1e-14)
    assert dz[1] == pytest.approx(9.9, rel=1e-14)
    assert red.output(0.0, [0.5, -1.0], [2.5]).tolist() == [0.5, -1.0]


def test_second_order_equations_by_hand():
    red = rovctl.blocks.levant_differentiator(2, 8.0)
    assert [red.params[f"red_lambda{j}"] for j in range(3)] == [1.1, 1.5, 2.0]
    z, f = [1.0, 0.5, -2.0], 0.0
    # v0 = -2 * 8^(1/3) * |1|^(2/3) + 0.5 = -3.5
    v0 = -2.0 * 2.0 * 1.0 + 0.5
    # v1 = -1.5 * 8^(1/2) * sig^(1/2)(0.5 - v0 = 4) + z2 = -1.5 * 2 sqrt 2 * 2 - 2
    v1 = -1.5 * math.sqrt(8.0) * 2.0 - 2.0
    # z2' = -1.1 * 8 * sgn(z2 - v1) = -8.8 * sgn(-2 + 10.49) = -8.8
    dz = red.dynamics(0.0, z, [f])
    np.testing.assert_allclose(dz, [v0, v1, -8.8], rtol=1e-14)


def test_exact_after_transient_on_a_known_signal():
    # L = 2 bounds |f''| = 1.125: z1 must track f' to the O(tau) floor after the transient.
    red = rovctl.blocks.levant_differentiator(1, 2.0, x0=[SIGNAL[0](0.0), 0.0])
    e0, e1 = _errors(red, 1, 1e-3, 6.0)
    assert e0 < 1e-5 and e1 < 1e-2


def test_first_order_accuracy_scales_with_the_step_as_theory_says():
    # Levant (1998): with a step tau the errors are |z0 - f| <= mu0 L tau^2 and
    # |z1 - f'| <= mu1 L tau. Fit the exponents over three steps.
    steps = np.array([4e-3, 2e-3, 1e-3])
    errs = np.array(
        [
            _errors(
                rovctl.blocks.levant_differentiator(1, 2.0, x0=[SIGNAL[0](0.0), 0.0]), 1, h, 6.0
            )
            for h in steps
        ]
    )
    p0 = np.polyfit(np.log(steps), np.log(errs[:, 0]), 1)[0]
    p1 = np.polyfit(np.log(steps), np.log(errs[:, 1]), 1)[0]
    assert abs(p0 - 2.0) < 0.15, p0
    assert abs(p1 - 1.0) < 0.15, p1


def test_second_order_highest_derivative_scales_like_tau():
    # Second order, L = 30 (margin over |f'''| <= 1.06): z2 - f'' ~ tau (Levant 2003).
    # (z0 and z1 of the fixed-step-integrated differentiator converge slower than the
    # tau^3 and tau^2 of the sampled continuous differentiator; see docs/observers.rst.)
    steps = np.array([2e-3, 1e-3, 5e-4])
    errs = np.array(
        [
            _errors(
                rovctl.blocks.levant_differentiator(2, 30.0, x0=[SIGNAL[0](0.0), 0.0, 0.0]),
                2,
                h,
                6.0,
            )
            for h in steps
        ]
    )
    p2 = np.polyfit(np.log(steps), np.log(errs[:, 2]), 1)[0]
    assert abs(p2 - 1.0) < 0.2, p2
    assert np.all(np.diff(errs[:, 0]) < 0) and np.all(np.diff(errs[:, 1]) < 0)


def test_output_names_say_what_they_estimate():
    # every rovctl differentiator calls the rate's derivative qdot_hat
    assert rovctl.blocks.levant_differentiator(1).output_labels == ["q_hat", "qdot_hat"]
    assert rovctl.blocks.levant_differentiator(2, inputs=["y"]).output_labels == [
        "y_hat",
        "ydot_hat",
        "yddot_hat",
    ]
    assert rovctl.blocks.filtered_derivative().output_labels == ["qdot_hat"]
    assert rovctl.blocks.levant_differentiator(1).state_labels == ["z0", "z1"]


def test_bad_input():
    with pytest.raises(ValueError, match="order"):
        rovctl.blocks.levant_differentiator(0)
    with pytest.raises(TypeError, match="order must be an integer"):
        rovctl.blocks.levant_differentiator(1.5)
    with pytest.raises(ValueError, match="L must be > 0"):
        rovctl.blocks.levant_differentiator(1, 0.0)
    with pytest.raises(ValueError, match="lambdas must have"):
        rovctl.blocks.levant_differentiator(2, 1.0, lambdas=(1.1, 1.5))
    with pytest.raises(ValueError, match="red_lambda1"):
        rovctl.blocks.levant_differentiator(1, 1.0, lambdas=(1.1, -1.0))
    with pytest.raises(ValueError, match="x0"):
        rovctl.blocks.levant_differentiator(1, 1.0, x0=[0.0])
    with pytest.raises(ValueError, match="lambdas must be given"):
        rovctl.blocks.levant_differentiator(6, 1.0)


def test_as_the_realisable_derivative_of_ntsmc2(quiet):
    # (block, output) feeds z1 to the controller's qdot; the plant's true acceleration is
    # still an output of the loop, so the estimate can be compared with it.
    red = rovctl.blocks.levant_differentiator(1, 100.0, x0=[-2.0, 0.0])
    loop = rovctl.tracking_loop(
        rovctl.ntsmc2(),
        disturbance=rovctl.state_disturbance(),
        derivative=red,  # its output qdot_hat feeds the controller's qdot
        outputs=["qdot", "qdot_hat"],
    )
    assert "differentiator_z1" in loop.state_labels
    resp = rovctl.simulate(loop, 4.0, x0={"plant_theta": 5.0, "plant_q": -2.0})
    lab = list(resp.output_labels)
    z1, qdot = resp.outputs[lab.index("qdot_hat")], resp.outputs[lab.index("qdot")]
    late = resp.time >= 2.0
    # Levant (1998): after the transient |z1 - f'| <= mu1 L tau for sampling step tau;
    # L = 100 rad/s^3, tau = 1e-3 s: L tau = 0.1 rad/s^2, so 0.2 allows mu1 = 2.
    assert np.max(np.abs(z1[late] - qdot[late])) < 2 * 100.0 * 1e-3
    with pytest.raises(ValueError, match="not an output"):
        rovctl.tracking_loop(rovctl.ntsmc2(), derivative=(red, "z7"))
    two = rovctl.blocks.levant_differentiator(1, 100.0, outputs=["a", "b"])
    with pytest.raises(ValueError, match="one output or an output named 'qdot_hat'"):
        rovctl.tracking_loop(rovctl.ntsmc2(), derivative=two)
