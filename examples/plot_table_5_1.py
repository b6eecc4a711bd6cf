r"""
Reproducing Table 5.1 and Figures 5.1-5.5
=========================================

The thesis's controller case (section 5.2, eqs. 5.1-5.2): the pitch plant with
:math:`a_1 = 0.6, a_2 = 3, b = 2`, reference :math:`x_{1d} = \sin 2t + \cos 3t`,
disturbance :math:`d = 0.1\cos x_1 + 0.1\sin x_2`, :math:`x(0) = (5, -2)`, and the
four controllers NTSMC1, NTSMC2, ANTSMC1, ANTSMC2 with eq. 5.1's gains. Each loop runs
for 20 s with the fixed-step RK4 solver (Simulink's ``ode4``) and a 1 ms step; the
performance criteria (eqs. 5.3-5.5) are trapezoid integrals on that grid.

:func:`rovctl.studies.reproduce_table_5_1` does all of this (it is also what
``rovctl reproduce table-5.1`` runs); the choices it makes where the thesis is silent
are listed on the :doc:`/interpretations` page.
"""

import matplotlib.pyplot as plt

import rovctl.studies.plotting
import rovctl.studies.thesis

# Note: the thesis's alpha_1 = alpha_3 = 0.6 for the integral designs violates the
# hypothesis alpha_(2i-1) > 1 of Theorems 1 and 3, so building those controllers raises
# rovctl.TheoremConditionWarning. rovctl.blocks.thesis_loop suppresses it itself, since
# reproducing the thesis's own values is the point; when you build the loops yourself,
# use warnings.filterwarnings("ignore", category=rovctl.TheoremConditionWarning).

# %%
# Run the four designs
# --------------------
# About 3-4 s per design.

results = rovctl.studies.reproduce_table_5_1()

# %%
# Table 5.1: thesis vs measured
# -----------------------------
# NTSMC1 agrees to the four printed decimals. NTSMC2 reads the true tracking-error
# acceleration (the plant's ``qdot`` output). ANTSMC1/ANTSMC2 depend on the initial
# adaptive gain, which the thesis does not give; rovctl's defaults (1 and 10) are
# chosen to reproduce the table.

criteria = ("IAE_e1", "IAE_e2", "ITAE_e1", "ITAE_e2", "ISV")
print(f"{'':9s}" + "".join(f"{d:>22s}" for d in results))
print(f"{'':9s}" + "".join(f"{'thesis':>11s}{'rovctl':>11s}" for _ in results))
for c in criteria:
    row = "".join(f"{r['thesis'][c]:11.4f}{r['measured'][c]:11.4f}" for r in results.values())
    print(f"{c:9s}{row}")
print()
for design, r in results.items():
    print(
        f"{design:8s} max relative difference {100 * r['max_rel_diff']:.3f} %, "
        f"total variation of u {r['chattering']['total_variation_rate']:5.1f} 1/s"
    )

# %%
# Figures 5.1-5.5
# ---------------
# States :math:`x_1, x_2`, control input :math:`u` and tracking errors
# :math:`e_1, e_2` of the four designs. The thesis's figures are missing from the text
# we have, so these are what the equations give, not a visual match.
# :func:`rovctl.studies.plotting.plot_figures_5_1_to_5_5` builds plain matplotlib figures
# without pyplot; ``plt.figure(fig)`` hands them to pyplot for display.

figures = rovctl.studies.plotting.plot_figures_5_1_to_5_5(
    {design: r["response"] for design, r in results.items()}
)
for fig in figures.values():
    plt.figure(fig)
plt.show()
