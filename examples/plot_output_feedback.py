"""
Output feedback: a controller fed by an observer
================================================

The thesis's future work (section 6.2): measure only the pitch angle and let an observer
supply the rate. Here NTSMC1 gets its ``q`` input from the super-twisting observer of
Davila, Fridman and Levant (2005) instead of the plant; :func:`rovctl.output_feedback_loop`
wires it with :func:`control.interconnect`. The state-feedback loop runs beside it for
comparison.
"""

import warnings

import matplotlib.pyplot as plt

import rovctl

# The thesis's alpha_1 = alpha_3 = 0.6 violates Theorem 1's alpha_(2i-1) > 1 and the
# observer's default gains are the paper's example gains, which violate its own
# sufficient condition; both raise rovctl.TheoremConditionWarning. Hidden on purpose.
warnings.filterwarnings("ignore", category=rovctl.TheoremConditionWarning)

plant = rovctl.rov_pitch_plant(x0=(5.0, -2.0))
observer = rovctl.super_twisting_observer(
    *rovctl.blocks.rov_pitch_model(), 1, f_plus=10.0, xhat0=5.0
)
loop = rovctl.output_feedback_loop(
    rovctl.ntsmc1(), observer, plant=plant, disturbance=rovctl.state_disturbance()
)
print("states:", loop.state_labels)

T_FINAL, DT = 6.0, 1e-3
of = rovctl.simulate(loop, T_FINAL, dt=DT)
sf = rovctl.simulate(
    rovctl.tracking_loop(rovctl.ntsmc1(), plant=plant, disturbance=rovctl.state_disturbance()),
    T_FINAL,
    dt=DT,
)
for name, resp in (("state feedback", sf), ("output feedback", of)):
    perf = rovctl.performance(resp)
    ci = rovctl.chattering_index(resp.time, resp.outputs[list(resp.output_labels).index("u")])
    print(
        f"{name:16s} IAE_e1 {perf['IAE_e1']:.4f}  ISV {perf['ISV']:.2f}  "
        f"TV(u) {ci.total_variation_rate:.1f}/s"
    )


# %%
# Rate and estimate, tracking error
# ---------------------------------
def signal(resp, name):
    return resp.outputs[list(resp.output_labels).index(name)]


fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(7, 5), layout="constrained")
ax1.plot(of.time, signal(of, "q"), label="q (plant)")
ax1.plot(of.time, signal(of, "q_hat"), "--", label="q_hat (observer)")
ax1.set_ylabel("rate [rad/s]")
ax1.legend()
ax2.semilogy(sf.time, abs(signal(sf, "e1")) + 1e-12, label="state feedback")
ax2.semilogy(of.time, abs(signal(of, "e1")) + 1e-12, label="output feedback")
ax2.set(xlabel="t [s]", ylabel="|e1| [rad]")
ax2.legend()
plt.show()
