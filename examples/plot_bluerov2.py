"""
The BlueROV2 Heavy on a helix, flown by a 50 Hz computer
========================================================

The 6-DOF vehicle (:func:`rovctl.bluerov2_heavy`, eight T200 thrusters) follows the
study's helix (radius 2 m, one turn in 60 s, 1 m of depth) in a current of 0.14 m/s
that the controller's model does not know. The controller runs at 50 Hz (zero-order
hold, one sample of computation delay), its wrench allocated to the thrusters within
their limits; the vehicle and the thruster lag are integrated between samples
(:func:`rovctl.studies.sampled_vehicle_loop`).

To keep the gallery quick this runs two designs, LQR feedback linearisation and the
model-free PID per DOF, over the first 5 s only; ``rovctl reproduce bluerov2`` runs every
design over the whole turn and the other scenarios, healthy and with a failed thruster
(:doc:`/vehicles` has the table).
"""

import matplotlib.pyplot as plt

from rovctl.studies.bluerov2 import format_bluerov2, reproduce_bluerov2
from rovctl.studies.plotting import plot_bluerov2

result = reproduce_bluerov2(["lqr", "pid"], ["helix"], variants=["healthy"], horizon=5.0)
print(format_bluerov2(result))
figs = plot_bluerov2(result)

# %%
# The path in 3-D (NED, depth down) with the reference dashed, then the error of each
# degree of freedom and the eight thrusters' forces. The figures are plain
# :class:`matplotlib.figure.Figure` objects; ``plt.figure(fig)`` hands each to pyplot.
for name in ("path", "errors", "thrusters"):
    plt.figure(figs[f"bluerov2_healthy_helix_{name}"])
plt.show()
