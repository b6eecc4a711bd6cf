"""rovctl: finite-time sliding-mode control and observers as python-control blocks.

The names a user starts from, by section; every other public name is in its subpackage
(:mod:`rovctl.blocks`, :mod:`rovctl.engine`, :mod:`rovctl.analysis`,
:mod:`rovctl.studies`, :mod:`rovctl.core`), which re-exports its own.

Plants and signals
==================
rov_pitch_plant, double_integrator_chain, thesis_reference, state_disturbance

Controllers
===========
ntsmc1, ntsmc2, antsmc1, antsmc2 (chapter 3), controller (by name), toism, ftsmc

Observers
=========
thesis_observer (eq. 4.6), super_twisting_observer

Vehicles
========
bluerov2_heavy (the 6-DOF BlueROV2 Heavy; its thrusters in :mod:`rovctl.blocks.vehicles`)

Loops and blocks
================
tracking_loop, output_feedback_loop, Block

Simulation
==========
simulate, simulate_batch, sweep, sampled_loop, discretize, default_initial_state, ODE4,
BatchResult, SweepResult

Criteria, convergence and bounds
================================
performance, chattering_index, classify_convergence, controller_bounds,
observer_theorem_bounds

Studies
=======
bounds_report, audit, AuditResult, tune, TuneResult (the vehicle's audit:
:func:`rovctl.studies.vehicle_audit`)

Configuration
=============
set_defaults; ``rovctl.config`` (:mod:`rovctl.core.config`: ``defaults``,
``reset_defaults``): the default backend

Errors and warnings
===================
SimulationError, TheoremConditionWarning, PerRunFallbackWarning
"""

from . import deprecations
from .analysis import (
    chattering_index,
    classify_convergence,
    controller_bounds,
    observer_theorem_bounds,
    performance,
)
from .blocks import (
    Block,
    antsmc1,
    antsmc2,
    bluerov2_heavy,
    controller,
    double_integrator_chain,
    ftsmc,
    ntsmc1,
    ntsmc2,
    output_feedback_loop,
    rov_pitch_plant,
    state_disturbance,
    super_twisting_observer,
    thesis_observer,
    thesis_reference,
    toism,
    tracking_loop,
)
from .core import PerRunFallbackWarning, SimulationError, TheoremConditionWarning
from .core import config as config
from .core.config import set_defaults
from .engine import (
    ODE4,
    BatchResult,
    SweepResult,
    default_initial_state,
    discretize,
    sampled_loop,
    simulate,
    simulate_batch,
    sweep,
)
from .studies import AuditResult, TuneResult, audit, bounds_report, tune

__version__ = "0.2.0"

__all__ = [
    "ODE4",
    "AuditResult",
    "BatchResult",
    "Block",
    "PerRunFallbackWarning",
    "SimulationError",
    "SweepResult",
    "TheoremConditionWarning",
    "TuneResult",
    "__version__",
    "antsmc1",
    "antsmc2",
    "audit",
    "bluerov2_heavy",
    "bounds_report",
    "chattering_index",
    "classify_convergence",
    "controller",
    "controller_bounds",
    "default_initial_state",
    "discretize",
    "double_integrator_chain",
    "ftsmc",
    "ntsmc1",
    "ntsmc2",
    "observer_theorem_bounds",
    "output_feedback_loop",
    "performance",
    "rov_pitch_plant",
    "sampled_loop",
    "set_defaults",
    "simulate",
    "simulate_batch",
    "state_disturbance",
    "super_twisting_observer",
    "sweep",
    "thesis_observer",
    "thesis_reference",
    "toism",
    "tracking_loop",
    "tune",
]

deprecations.install()
__getattr__ = deprecations.top_level_getattr
