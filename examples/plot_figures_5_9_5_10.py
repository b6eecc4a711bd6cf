r"""
Figures 5.9-5.10: the thesis's observer loses the velocity
==========================================================

Section 5.3 of the thesis tests its finite-time observer (eqs. 4.6-4.9, gains of
eq. 5.7) on the pitch model 5.6 driven by a test input, from :math:`x(0) = (20, -60)`,
and states that both estimation errors reach zero in about 7 s. Simulated, the observer
roughly tracks the pitch angle but not the rate: its velocity error stays at several
rad/s.
The super-twisting observer of Davila, Fridman and Levant (2005), with the same model,
settles both errors in about a second.

The loop of each observer is :func:`rovctl.blocks.observer_case_loop` (plant,
test input :func:`rovctl.blocks.cases.observer_test_input`, disturbance
:func:`rovctl.blocks.observer_test_disturbance`, observer), and the figures are
:func:`rovctl.studies.plotting.plot_figures_5_9_5_10`. This example runs 8 s at a 2 ms step to
stay quick; ``rovctl reproduce observer --plots DIR`` runs the thesis's 20 s at 1 ms,
with the settling times, the checked assumptions and the bounds of eq. 4.10 (see the
observers page of the documentation).
"""

import matplotlib.pyplot as plt
import numpy as np

import rovctl
from rovctl.blocks import observer_case_loop
from rovctl.studies.observer import case_observer
from rovctl.studies.plotting import plot_figures_5_9_5_10

T_FINAL, DT = 8.0, 2e-3

# %%
# Both observers on the section 5.3 case
# --------------------------------------
# ``case_observer`` builds each observer as the reproduction does: the thesis's with
# eq. 5.7's gains as printed (n = 2), the super-twisting one with Levant's gains for the
# perturbation bound :data:`rovctl.blocks.cases.ST_F_PLUS`; both start from zero
# estimates. (Their gains violate their own theorems' conditions on this case; the
# factories' warnings are suppressed there, and the reproduction reports the conditions.)

responses = {}
for kind in ("thesis_observer", "super_twisting"):
    loop = observer_case_loop(case_observer(kind))
    responses[kind] = rovctl.simulate(loop, T_FINAL, dt=DT)

tail = responses["thesis_observer"].time >= T_FINAL / 2
for kind, resp in responses.items():
    y = dict(zip(resp.output_labels, resp.outputs, strict=True))
    ex = np.abs(y["theta_hat"] - y["theta"])[tail].max()
    ev = np.abs(y["q_hat"] - y["q"])[tail].max()
    print(
        f"{kind:16s} max error over the last {T_FINAL / 2:g} s: "
        f"angle {ex:.2e} rad, rate {ev:.2e} rad/s"
    )

# %%
# Figures 5.9 and 5.10
# --------------------
# Top panels: the true signal and the estimates; bottom panels: the estimation errors
# on a logarithmic scale. The thesis observer's angle error keeps oscillating at tenths
# of a radian and its rate error at ten rad/s and more (about 8 rad/s still after 20 s in
# the reproduction), while the super-twisting observer's errors fall within a second to
# the chattering floor of the integration step.

figures = plot_figures_5_9_5_10(responses)
for fig in figures.values():
    plt.figure(fig)
plt.show()
