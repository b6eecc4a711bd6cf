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
plan, :mod:`rovctl.plan`), the user's system included: rovctl probes which of its
inputs each output reads, and calls its own functions. The batch engine
(:func:`rovctl.simulate_batch`) runs the same loop for many drag coefficients at once,
calling the user's NumPy functions with arrays over the runs.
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
# Many drag coefficients in one batch
# -----------------------------------
# ``params={"c": ...}`` gives each run its own drag: one value per run. The user's
# functions see arrays of shape ``(n_runs,)`` per signal.

drags = np.linspace(0.0, 0.2, 41)
batch = rovctl.simulate_batch(user_loop, 10.0, x0=x0, params={"c": drags}, dt=2e-3)
late = batch.time >= 8.0
tail = np.abs(batch.signal("e1")[:, late]).max(axis=1)
print(f"max |e1| on [8, 10] s: {tail[0]:.4f} rad at c = 0, {tail[-1]:.4f} rad at c = 0.2")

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

fig2, ax = plt.subplots(figsize=(6, 3.5), layout="constrained")
ax.semilogy(drags, tail, "o-")
ax.set_xlabel("drag coefficient c")
ax.set_ylabel(r"max $|e_1|$ on [8, 10] s (rad)")
ax.set_title("Unmodelled drag, 41 runs in one batch")
plt.show()
