r"""
Your own plant in a rovctl loop
===============================

:func:`rovctl.tracking_loop` connects blocks by signal name, so any
:class:`control.NonlinearIOSystem` with the right names can replace the thesis's plant.
Here the pitch model of eq. 3.3 gets an extra quadratic drag term that the controller
does not know about:

.. math::

    \dot\theta = q, \qquad
    \dot q = a_1 q + a_2 \sin\theta - c\, q|q| + b\,u + d .

The plant is written as a plain ``control.nlsys`` with inputs ``['u', 'd']`` and
outputs ``['theta', 'q', 'qdot']``, and driven by NTSMC2 (Theorem 2), which reads the
pitch acceleration ``qdot`` for its derivative sliding surface.

:func:`rovctl.simulate` evaluates the loop's signals in one ordered pass (its loop
plan, :mod:`rovctl.engine.plan`), the user's system included: rovctl probes which of its
inputs each output reads, and calls its own functions. At scale, :func:`rovctl.sweep`
runs the same loop over a grid of drag coefficients and random model mismatch on an
executor (the batch engine, :func:`rovctl.simulate_batch`, calls the user's NumPy
functions with arrays over the runs), and :func:`rovctl.audit` sets the
settling-time bound of a controller with a proven bound (TOISM) beside the measured
settling of each of 30 random runs on the user's plant.
"""

import warnings

import control as ct
import matplotlib.pyplot as plt
import numpy as np

import rovctl

# Integral designs with the thesis's alpha = 0.6 violate Theorem 1's hypothesis
# alpha_(2i-1) > 1 and warn (rovctl.TheoremConditionWarning); NTSMC2 below uses
# alpha = 10 and does not, but the filter keeps the example quiet if you swap designs.
warnings.filterwarnings("ignore", category=rovctl.TheoremConditionWarning)

# %%
# The user's plant
# ----------------
# ``c`` is the drag coefficient; ``c = 0`` is the thesis's model.


def pitch_acceleration(x, u, params):
    theta, q = x
    return (
        params["a1"] * q
        + params["a2"] * np.sin(theta)
        - params["c"] * q * abs(q)
        + params["b"] * u[0]
        + u[1]
    )


def drag_plant(c):
    return ct.nlsys(
        lambda t, x, u, params: [x[1], pitch_acceleration(x, u, params)],
        lambda t, x, u, params: [x[0], x[1], pitch_acceleration(x, u, params)],
        inputs=["u", "d"],
        outputs=["theta", "q", "qdot"],
        states=["theta", "q"],
        name="plant",
        params={"a1": 0.6, "a2": 3.0, "b": 2.0, "c": c},
    )


x0 = {"plant_theta": 5.0, "plant_q": -2.0}

# %%
# Same numbers as the built-in plant
# ----------------------------------
# With ``c = 0`` the user's plant is eq. 3.3. Over a short run, the loop with the
# user's plant and the loop with rovctl's plant agree to rounding.

ref_loop = rovctl.tracking_loop(rovctl.ntsmc2(), disturbance=rovctl.state_disturbance())
user_loop0 = rovctl.tracking_loop(
    rovctl.ntsmc2(), plant=drag_plant(0.0), disturbance=rovctl.state_disturbance()
)
a = rovctl.simulate(ref_loop, 1.0, x0=x0, dt=2e-3)
b = rovctl.simulate(user_loop0, 1.0, x0=x0, dt=2e-3)
print(f"max |difference| of the outputs over 1 s: {np.abs(a.outputs - b.outputs).max():.1e}")

# %%
# Unmodelled drag
# ---------------
# The controller's model (``a1_hat``, ``a2_hat``, ``b_hat``) has no drag term, so the
# drag acts as an extra disturbance on top of eq. 5.2's
# :math:`d = 0.1\cos x_1 + 0.1\sin x_2`.

c = 0.05
user_loop = rovctl.tracking_loop(
    rovctl.ntsmc2(), plant=drag_plant(c), disturbance=rovctl.state_disturbance()
)
runs = {
    "thesis plant (eq. 3.3)": rovctl.simulate(ref_loop, 10.0, x0=x0, dt=2e-3),
    f"user plant, drag c = {c}": rovctl.simulate(user_loop, 10.0, x0=x0, dt=2e-3),
}
for label, resp in runs.items():
    y = dict(zip(resp.output_labels, resp.outputs, strict=True))
    late = resp.time >= 8.0
    print(f"{label:26s} max |e1| on [8, 10] s = {np.abs(y['e1'][late]).max():.4f} rad")

# %%
# At scale: drag and model mismatch, swept on an executor
# -------------------------------------------------------
# :func:`rovctl.sweep` builds the runs from grids (nine drag coefficients; the thesis's
# initial state as one-value grids) crossed with random draws (the plant's true ``b``
# uniform in [1.6, 2.4] while the controller keeps its model ``b_hat = 2``: up to 20 %
# model mismatch), splits them into chunks and runs each chunk as one batch
# (:func:`rovctl.simulate_batch`: the user's NumPy functions see arrays over the runs)
# on an executor. Here the executor is a thread pool, which takes the loop object as it
# is; a process pool needs a module-level function that builds the loop (a loop object
# cannot be pickled, and :func:`rovctl.sweep` says so before any run), and a
# ``dask.distributed`` client's ``client.get_executor()`` runs the chunks on a cluster.
# The keys follow the library's parameter rule: ``"c"`` and ``"b"`` are parameters of
# the user's plant only; ``"plant.b"`` would name the same one explicitly.

from concurrent.futures import ThreadPoolExecutor

with ThreadPoolExecutor(max_workers=2) as pool:
    sweep = rovctl.sweep(
        user_loop,
        vary={
            "c": np.linspace(0.0, 0.2, 9),
            "plant_theta": [5.0],
            "plant_q": [-2.0],
            "b": (1.6, 2.4),
        },
        n_samples=10,
        seed=7,
        t_final=5.0,
        dt=5e-3,
        chunk_size=45,
        executor=pool,
    )
iae_e1 = sweep.metrics["IAE_e1"]
drag, b_true = sweep.inputs["c"], sweep.inputs["b"]
print(f"{sweep.n_runs} runs, all finite: {bool(sweep.finite.all())}")
print(
    f"IAE of e1 over 5 s: median {np.median(iae_e1):.4f}, range [{iae_e1.min():.4f}, "
    f"{iae_e1.max():.4f}] (4 is the ideal 4 e^-t)"
)

# %%
# An audit of the user's loop: bounds against measured settling
# -------------------------------------------------------------
# :func:`rovctl.audit` takes a user's loop that holds one of rovctl's controllers,
# with ``ranges`` for its draws (rovctl cannot guess the user's state names). NTSMC2's
# bounds need :math:`\sup|\dot d_{eff}| \le \eta_2`, which the drag breaks; TOISM
# (:func:`rovctl.toism`, integral sliding mode around a bang-bang law) has a proven
# end-to-end bound under :math:`\sup|d_{eff}| \le \eta_1`. Its switching gain is
# raised to :math:`\eta_1 = 2` to cover the drag, and the audit checks that hypothesis on
# every run, over the simulated horizon (4 s here; a longer one can only raise the
# measured supremum): runs where it holds get a bound (filled markers), the others only
# the printed formula's value (open markers).

from rovctl import audit
from rovctl.studies.plotting import plot_audit

toism_loop = rovctl.tracking_loop(
    rovctl.toism(eta1=2.0), plant=drag_plant(0.05), disturbance=rovctl.state_disturbance()
)
aud = audit(
    toism_loop,
    30,
    seed=3,
    ranges={"plant_theta": (-1.0, 3.0), "plant_q": (-2.0, 2.0), "c": (0.0, 0.1)},
    t_final=4.0,
    dt=2e-3,
    tol=1e-2,
)
total = aud.summary["bounds"]["T"]
print(
    f"TOISM end-to-end bound: applies in {total['applicable_runs']} of {aud.n_runs} runs, "
    f"holds in {total['holds_share']:.0%} of them (median measured/bound "
    f"{total['median_ratio']:.3f})"
)
print("convergence of e1:", aud.summary["convergence_counts"])

# %%
# Tracking errors
# ---------------
# On a log scale: both start on the ideal decay :math:`4e^{-t}`; the unmodelled drag
# then holds the error roughly ten times higher.

fig, axes = plt.subplots(2, 1, sharex=True, figsize=(7, 5), layout="constrained")
for label, resp in runs.items():
    y = dict(zip(resp.output_labels, resp.outputs, strict=True))
    axes[0].semilogy(resp.time, np.abs(y["e1"]), label=label)
    axes[1].semilogy(resp.time, np.abs(y["e2"]), label=label)
axes[0].set_ylabel(r"$|e_1|$ (rad)")
axes[1].set_ylabel(r"$|e_2|$ (rad/s)")
axes[1].set_xlabel("time (s)")
axes[0].legend()
fig.suptitle("NTSMC2 on a user-defined plant")

fig2, (ax_h, ax_b) = plt.subplots(1, 2, figsize=(9, 3.6), layout="constrained")
ax_h.hist(iae_e1, bins=30, color="C0")
ax_h.set_xlabel(r"IAE of $e_1$ over 5 s")
ax_h.set_ylabel("runs")
ax_h.set_title(f"IAE distribution, {sweep.n_runs} runs")
points = ax_b.scatter(b_true / 2.0, iae_e1, c=drag, s=12, cmap="viridis")
ax_b.set_xlabel(r"model mismatch $b / \hat b$")
ax_b.set_ylabel(r"IAE of $e_1$")
fig2.colorbar(points, ax=ax_b, label="drag coefficient c")
fig2.suptitle("NTSMC2 on the user's plant: drag and model mismatch")

# plot_audit builds plain matplotlib figures (no pyplot); plt.figure(fig) shows them.
for audit_fig in plot_audit(aud).values():  # measured-vs-bound scatter, error envelopes
    plt.figure(audit_fig)
plt.show()
