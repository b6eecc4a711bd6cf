r"""
A derivative-surface design in output feedback
==============================================

NTSMC2 (Theorem 2) slides on a derivative surface: its reaching law needs
:math:`\dot e_2`, the pitch acceleration. The thesis's reproduction reads the plant's
true acceleration ``qdot`` (see the interpretations page). In output feedback only the
pitch angle is measured: the super-twisting observer estimates the rate, and
:func:`rovctl.output_feedback_loop` feeds the controller's ``qdot`` input from a
differentiator of that estimate, by default Levant's robust exact differentiator
(:func:`rovctl.blocks.levant_differentiator`); the filtered derivative
:math:`s/(\tau s + 1)` (:func:`rovctl.blocks.filtered_derivative`) can take its place through
``derivative=``.

Three loops, all on the thesis's controller case (:math:`x(0) = (5, -2)`, reference
and disturbance of section 5.2): state feedback with the true acceleration, and output
feedback with each differentiator.
"""

import warnings

import matplotlib.pyplot as plt
import numpy as np

import rovctl

# The super-twisting observer's Levant gains violate the sufficient condition of its
# own theorem on this case and warn (rovctl.TheoremConditionWarning); hidden on purpose.
warnings.filterwarnings("ignore", category=rovctl.TheoremConditionWarning)

T_FINAL, DT = 4.0, 1e-3
plant = rovctl.rov_pitch_plant(x0=(5.0, -2.0))


def observer():
    """The super-twisting observer of the pitch model (n = 1), from theta_hat(0) = 5."""
    return rovctl.super_twisting_observer(
        *rovctl.blocks.rov_pitch_model(), 1, f_plus=10.0, xhat0=5.0
    )


loops = {
    "state feedback, true qdot": rovctl.tracking_loop(
        rovctl.ntsmc2(), plant=plant, disturbance=rovctl.state_disturbance()
    ),
    "output feedback, Levant differentiator": rovctl.output_feedback_loop(
        rovctl.ntsmc2(), observer(), plant=plant, disturbance=rovctl.state_disturbance()
    ),
    "output feedback, filter tau = 20 ms": rovctl.output_feedback_loop(
        rovctl.ntsmc2(),
        observer(),
        plant=plant,
        disturbance=rovctl.state_disturbance(),
        derivative=rovctl.blocks.filtered_derivative(0.02, x0=-2.0),
    ),
}
print("states of the Levant loop:", loops["output feedback, Levant differentiator"].state_labels)

# %%
# Criteria and chattering
# -----------------------
# IAE of :math:`e_1` and ISV (eqs. 5.3, 5.5) over 4 s, and the total variation of
# :math:`u` per second (:func:`rovctl.chattering_index`). Through the estimated
# acceleration, the observer's start-up transient (its rate estimate starts at 0, the
# plant's rate at -2 rad/s) and its chattering reach the control input: the total
# variation of :math:`u` is several times that of state feedback, with either
# differentiator, while the tracking errors stay close.

responses = {name: rovctl.simulate(loop, T_FINAL, dt=DT) for name, loop in loops.items()}


def signal(resp, name):
    return resp.outputs[list(resp.output_labels).index(name)]


for name, resp in responses.items():
    perf = rovctl.performance(resp)
    tv = rovctl.chattering_index(resp.time, signal(resp, "u")).total_variation_rate
    print(f"{name:40s} IAE_e1 {perf['IAE_e1']:.4f}  ISV {perf['ISV']:6.2f}  TV(u) {tv:5.1f}/s")

# %%
# Acceleration and its estimates, control input, tracking error
# -------------------------------------------------------------

fig, axes = plt.subplots(3, 1, sharex=True, figsize=(7, 7), layout="constrained")
sf = responses["state feedback, true qdot"]
axes[0].plot(sf.time, signal(sf, "qdot"), "k", lw=1.2, label="qdot (plant, state feedback)")
for name, resp in list(responses.items())[1:]:
    axes[0].plot(resp.time, signal(resp, "qdot_hat"), lw=0.8, label=f"qdot_hat, {name[17:]}")
axes[0].set_ylabel(r"$\dot q$ [rad/s$^2$]")
axes[0].set_ylim(np.percentile(signal(sf, "qdot"), [0.5, 99.5]) * 1.5)
axes[0].legend(fontsize=7)
for name, resp in responses.items():
    axes[1].plot(resp.time, signal(resp, "u"), lw=0.8, label=name)
    axes[2].semilogy(resp.time, abs(signal(resp, "e1")) + 1e-12, lw=0.8, label=name)
axes[1].set_ylabel("u")
axes[2].set(xlabel="t [s]", ylabel="|e1| [rad]")
axes[2].legend(fontsize=7)
fig.suptitle("NTSMC2 with an estimated acceleration")
plt.show()
