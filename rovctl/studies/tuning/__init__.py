"""Robust tuning: the gains with the best worst-case criterion over many scenarios.

tune, evaluate_gains (:mod:`rovctl.studies.tuning.search`, differential evolution over
the batch engine); TuneResult (:mod:`rovctl.studies.tuning.result`); the criteria over
scenarios, constraints and penalties (:mod:`rovctl.studies.tuning.evaluator`).
"""

from .evaluator import mismatch_ranges, parse_constraint
from .result import TuneResult
from .search import evaluate_gains, tune

__all__ = ["TuneResult", "evaluate_gains", "mismatch_ranges", "parse_constraint", "tune"]
