r"""The foundation: what every layer uses and nothing of rovctl's own above it.

Imports nothing from :mod:`rovctl.blocks`, :mod:`rovctl.engine`, :mod:`rovctl.analysis` or
:mod:`rovctl.studies`.

Elementary functions (:mod:`rovctl.core.backend`)
    sgn, sig -- the sign and the signed power :math:`|x|^a \operatorname{sgn} x` of the
    thesis, on floats and arrays.
Errors and warnings (:mod:`rovctl.core.validation`)
    SimulationError, FeedthroughError, TheoremConditionWarning, PerRunFallbackWarning,
    BackendFallbackWarning.
Tables (:mod:`rovctl.core.records`)
    RunTable, MetricTable, jsonable -- per-run tables and their CSV/JSON exports.
Measurement rules (:mod:`rovctl.core.measures`)
    The trapezoidal weights, the settling band and the chattering measures that the
    offline criteria and the batch engine's recorder share.
Progress (:mod:`rovctl.core.progress`)
    progress_bar.
Bounded least squares (:mod:`rovctl.core.box_qp`)
    BoxLeastSquares -- the thrust allocation's bounded step, one kernel for every engine.
Configuration (:mod:`rovctl.core.config`)
    defaults, set_defaults, reset_defaults -- the default backend (``ROVCTL_BACKEND``).
"""

from . import config
from .backend import sgn, sig
from .config import reset_defaults, set_defaults
from .progress import progress_bar
from .records import MetricTable, RunTable, jsonable
from .validation import (
    BackendFallbackWarning,
    FeedthroughError,
    PerRunFallbackWarning,
    SimulationError,
    TheoremConditionWarning,
)

__all__ = [
    "BackendFallbackWarning",
    "FeedthroughError",
    "MetricTable",
    "PerRunFallbackWarning",
    "RunTable",
    "SimulationError",
    "TheoremConditionWarning",
    "config",
    "jsonable",
    "progress_bar",
    "reset_defaults",
    "set_defaults",
    "sgn",
    "sig",
]
