"""Robust tuning: the gains with the best worst-case criterion over many scenarios.

tune, TuneResult, evaluate_gains (:mod:`rovctl.studies.tuning.search`, differential
evolution over the batch engine); the criteria over scenarios, constraints and penalties
(:mod:`rovctl.studies.tuning.evaluator`).
"""

from .evaluator import mismatch_ranges, parse_constraint
from .search import TuneResult, evaluate_gains, tune

__all__ = ["TuneResult", "evaluate_gains", "mismatch_ranges", "parse_constraint", "tune"]
