"""
Step and solver sensitivity
===========================

A fixed-step result is only as good as its step. The solvers page recommends checking
that a criterion does not move when the step is halved; this example does it for the
thesis's NTSMC1 loop (eqs. 3.3, 3.6-3.7, 5.1-5.2) with the fixed-step solvers
:class:`rovctl.engine.ODE1`, :class:`rovctl.engine.ODE2` and :class:`rovctl.ODE4` (Simulink's
``ode1``, ``ode2``, ``ode4``) at steps of 4, 2 and 1 ms, and prints and plots how far
the IAE of :math:`e_1` and the ISV of :math:`u` lie from a run of ``ode4`` at 0.5 ms.

The runs cover 4 s (the thesis's Table 5.1 uses 20 s at 1 ms with ``ode4``) and go
through the batch engine (:func:`rovctl.simulate_batch`, ``metrics_only=True``), one run
per solver and step.
"""

import warnings

import matplotlib.pyplot as plt

import rovctl
from rovctl.blocks import thesis_loop

# The thesis's alpha = 0.6 violates Theorem 1's alpha > 1; rovctl warns and runs.
warnings.filterwarnings("ignore", category=rovctl.TheoremConditionWarning)

# %%
# One run per solver and step
# ---------------------------

loop = thesis_loop("ntsmc1")
steps = (4e-3, 2e-3, 1e-3)
solvers = ("ode1", "ode2", "ode4")


def run(solver, dt):
    res = rovctl.simulate_batch(loop, 4.0, dt=dt, solver=solver, metrics_only=True)
    return float(res.metrics["IAE_e1"][0]), float(res.metrics["ISV"][0])


ref_iae, ref_isv = run("ode4", 5e-4)
criteria = {(solver, dt): run(solver, dt) for solver in solvers for dt in steps}
print(f"reference (ode4, 0.5 ms): IAE_e1 = {ref_iae:.6f}, ISV = {ref_isv:.4f}")
print("solver  step     IAE_e1 - ref   ISV - ref")
for (solver, dt), (a, v) in criteria.items():
    print(f"{solver}    {dt * 1e3:4g} ms  {a - ref_iae:+.3e}     {v - ref_isv:+.3e}")

# %%
# What moves with the step
# ------------------------
# ``ode1``'s IAE halves its distance to the reference with each halving of the step
# (first order). ``ode2`` and ``ode4`` lie 50 to 150 times closer and shrink faster, but
# ``ode4`` is no closer than ``ode2``: the sign term of the reaching law switches between
# the solver's stages, which limits what a higher order buys on a sliding-mode loop; a
# smaller step is what helps. The ISV moves by a few tenths out of about 42.

fig, axes = plt.subplots(1, 2, figsize=(9, 3.5), constrained_layout=True)
for solver in solvers:
    dts = [dt * 1e3 for dt in steps]
    axes[0].plot(dts, [abs(criteria[solver, dt][0] - ref_iae) + 1e-16 for dt in steps], "o-")
    axes[1].plot(dts, [criteria[solver, dt][1] for dt in steps], "o-", label=solver)
axes[0].set(xscale="log", yscale="log", xlabel="step (ms)", ylabel="|IAE_e1 - reference|")
axes[1].set(xscale="log", xlabel="step (ms)", ylabel="ISV")
axes[1].legend()
plt.show()
