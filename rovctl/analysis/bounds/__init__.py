"""Settling-time bounds: the lemmas, the controller and observer theorems, the bound record.

Lemmas (:mod:`rovctl.analysis.bounds.lemmas`)
    lemma_3_1_bound, lemma_4_1_bound, lemma_4_2_bound, lemma_4_3_bound,
    fixed_time_lemma_bound.
Controller theorems (:mod:`rovctl.analysis.bounds.controllers`)
    controller_bounds, toism_bounds, ftsmc_bounds, design_params.
Observer theorems (:mod:`rovctl.analysis.bounds.observers`)
    observer_theorem_bounds, super_twisting_bound, super_twisting_optimized_bound.
The record (:mod:`rovctl.analysis.bounds.record`)
    BoundRecord, Checks, Condition.
"""

from .controllers import controller_bounds, design_params, ftsmc_bounds, toism_bounds
from .lemmas import (
    fixed_time_lemma_bound,
    lemma_3_1_bound,
    lemma_4_1_bound,
    lemma_4_2_bound,
    lemma_4_3_bound,
)
from .observers import (
    observer_theorem_bounds,
    super_twisting_bound,
    super_twisting_optimized_bound,
)
from .record import BoundRecord, Checks, Condition

__all__ = [
    "BoundRecord",
    "Checks",
    "Condition",
    "controller_bounds",
    "design_params",
    "fixed_time_lemma_bound",
    "ftsmc_bounds",
    "lemma_3_1_bound",
    "lemma_4_1_bound",
    "lemma_4_2_bound",
    "lemma_4_3_bound",
    "observer_theorem_bounds",
    "super_twisting_bound",
    "super_twisting_optimized_bound",
    "toism_bounds",
]
