"""Controllers as python-control blocks: the thesis's four, the finite-time designs, baselines.

Thesis designs (:mod:`rovctl.blocks.controllers.ntsmc`, chapter 3)
    ntsmc1, ntsmc2, antsmc1, antsmc2, controller, CONTROLLERS, ControllerDesign.
Finite- and fixed-time designs
    toism, nominal_time, time_optimal_time (:mod:`~rovctl.blocks.controllers.ism`);
    ftsmc (:mod:`~rovctl.blocks.controllers.fixed_time`).
Baselines (:mod:`rovctl.blocks.controllers.baselines`)
    pid_controller, lqr_controller, boundary_layer_smc, super_twisting_controller.
By name (:mod:`rovctl.blocks.controllers.catalog`)
    DESIGN_NAMES, controller_factories -- the one list of controller designs that every
    entry point taking a design by name reads.
"""

from .baselines import (
    boundary_layer_smc,
    lqr_controller,
    pid_controller,
    super_twisting_controller,
)
from .catalog import DESIGN_NAMES, FINITE_TIME_EXPONENTS, controller_factories
from .fixed_time import ftsmc
from .ism import nominal_time, time_optimal_time, toism
from .ntsmc import CONTROLLERS, ControllerDesign, antsmc1, antsmc2, controller, ntsmc1, ntsmc2

__all__ = [
    "CONTROLLERS",
    "DESIGN_NAMES",
    "FINITE_TIME_EXPONENTS",
    "ControllerDesign",
    "antsmc1",
    "antsmc2",
    "boundary_layer_smc",
    "controller",
    "controller_factories",
    "ftsmc",
    "lqr_controller",
    "nominal_time",
    "ntsmc1",
    "ntsmc2",
    "pid_controller",
    "super_twisting_controller",
    "time_optimal_time",
    "toism",
]
