"""Analysis: pure functions of recorded signals and of parameters; no simulation.

Imports :mod:`rovctl.core` and :mod:`rovctl.blocks` only.

Performance criteria (:mod:`rovctl.analysis.metrics`, section 5.2.1.1)
    iae, itae, ise, isv, performance, settling_time, chattering_index, ChatteringIndex.
Convergence (:mod:`rovctl.analysis.convergence`)
    classify_convergence, ConvergenceResult.
A response's named outputs (:mod:`rovctl.analysis.responses`)
    measured_settling, reaching_time, classify_response.
The vehicle's bounds per DOF (:mod:`rovctl.analysis.vehicle`)
    vehicle_bounds, DofBounds.
Settling-time bounds (:mod:`rovctl.analysis.bounds`)
    controller_bounds, observer_theorem_bounds, super_twisting_bound, BoundRecord here;
    the lemmas' bounds and the other theorems' in :mod:`rovctl.analysis.bounds`.
"""

from .bounds import BoundRecord, controller_bounds, observer_theorem_bounds, super_twisting_bound
from .convergence import ConvergenceResult, classify_convergence
from .metrics import (
    ChatteringIndex,
    chattering_index,
    iae,
    ise,
    isv,
    itae,
    performance,
    settling_time,
)
from .responses import classify_response, measured_settling, reaching_time
from .vehicle import DofBounds, vehicle_bounds

__all__ = [
    "BoundRecord",
    "ChatteringIndex",
    "ConvergenceResult",
    "DofBounds",
    "chattering_index",
    "classify_convergence",
    "classify_response",
    "controller_bounds",
    "iae",
    "ise",
    "isv",
    "itae",
    "measured_settling",
    "observer_theorem_bounds",
    "performance",
    "reaching_time",
    "settling_time",
    "super_twisting_bound",
    "vehicle_bounds",
]
