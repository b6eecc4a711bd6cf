"""Former import paths of rovctl 0.1, kept working for one release with a warning.

rovctl 0.1 was one flat folder of modules (``rovctl.plan``, ``rovctl.thesis``, ...) and
exported about 80 names from ``rovctl`` itself. rovctl 0.2 arranges the modules in
subpackages by layer and exports the names a user starts from. Each former module path is
answered here by a stand-in module whose attributes are looked up in the new modules, with
a :class:`DeprecationWarning` naming the new path; each former top-level name is answered
the same way by ``rovctl.__getattr__``. This module is the only place that knows the old
layout; it is removed in the next release.
"""

from __future__ import annotations

import importlib
import sys
import types
import warnings

__all__ = ["MODULES", "NAMES", "install", "top_level_getattr"]

MODULES = {
    "analysis": ("studies.audits.runs",),
    "audit": ("studies.audits.compare",),
    "backend": ("core.backend",),
    "baselines": ("blocks.controllers.baselines",),
    "batch": ("engine.batch",),
    "block": ("blocks.block",),
    "bound_record": ("analysis.bounds.record",),
    "bounds": ("analysis.bounds.controllers", "analysis.bounds"),
    "comparison": ("studies.comparison",),
    "controllers": ("blocks.controllers.ntsmc",),
    "convergence": ("analysis.convergence", "analysis.responses"),
    "criteria": ("studies.tuning.evaluator",),
    "designs": ("studies.registry", "blocks.controllers.catalog"),
    "differentiators": ("blocks.differentiators",),
    "digital": ("studies.digital",),
    "evaluation": ("engine.evaluation",),
    "feedthrough": ("engine.feedthrough",),
    "fixed_time": ("blocks.controllers.fixed_time",),
    "hardware": ("blocks.hardware",),
    "inputs": ("engine.inputs",),
    "ism": ("blocks.controllers.ism",),
    "lemmas": ("analysis.bounds.lemmas",),
    "loops": ("blocks.loops",),
    "metrics": ("analysis.metrics", "core.measures"),
    "observer_bounds": ("analysis.bounds.observers",),
    "observer_cases": ("studies.observer", "blocks.cases"),
    "observers": ("blocks.observers",),
    "plan": ("engine.plan",),
    "plants": ("blocks.plants",),
    "plotting": ("studies.plotting",),
    "progress": ("core.progress",),
    "recorder": ("engine.recorder",),
    "records": ("core.records",),
    "reference_systems": ("blocks.reference_systems",),
    "reports": ("studies.audits.reports",),
    "sampled": ("engine.sampled",),
    "settings": ("engine.settings",),
    "signals": ("blocks.signals",),
    "simulation": ("engine.simulation",),
    "solvers": ("engine.solvers", "engine.grid"),
    "sweep": ("engine.sweeps",),
    "thesis": ("studies.thesis", "blocks.cases"),
    "tuning": ("studies.tuning.search", "studies.tuning.evaluator", "studies.tuning.result"),
    "validation": ("core.validation",),
}
"""Former module ``rovctl.<key>`` -> the modules (under ``rovctl``) that now hold its names."""

NAMES = {
    **dict.fromkeys(
        ("ODE1", "ODE2", "ODE3", "ODE5", "declare_feedthrough", "fixed_grid"), "engine"
    ),
    **dict.fromkeys(
        (
            "CONTROLLERS",
            "ControllerDesign",
            "boundary_layer_smc",
            "filtered_derivative",
            "levant_differentiator",
            "lqr_controller",
            "nominal_time",
            "observer_test_disturbance",
            "pid_controller",
            "reference",
            "rov_pitch_model",
            "super_twisting_conditions",
            "super_twisting_controller",
            "time_disturbance",
            "time_optimal_time",
        ),
        "blocks",
    ),
    **dict.fromkeys(
        ("ChatteringIndex", "ConvergenceResult", "iae", "ise", "isv", "itae"), "analysis"
    ),
    **dict.fromkeys(("measured_settling", "reaching_time", "settling_time"), "analysis"),
    **dict.fromkeys(("super_twisting_bound",), "analysis"),
    **dict.fromkeys(
        ("fixed_time_lemma_bound", "ftsmc_bounds", "lemma_3_1_bound", "lemma_4_1_bound"),
        "analysis.bounds",
    ),
    **dict.fromkeys(("lemma_4_2_bound", "lemma_4_3_bound"), "analysis.bounds"),
    **dict.fromkeys(("FeedthroughError", "sgn", "sig"), "core"),
}
"""Former top-level name ``rovctl.<key>`` -> the subpackage that exports it now."""


class MovedModule(types.ModuleType):
    """A former module path: each attribute read warns and comes from the new modules."""

    def __init__(self, old: str, targets: tuple[str, ...]) -> None:
        super().__init__(f"rovctl.{old}", f"Deprecated: moved to rovctl.{targets[0]}.")
        self._rovctl_targets = tuple(f"rovctl.{t}" for t in targets)

    def __getattr__(self, name: str):
        if name.startswith("__") and name.endswith("__"):
            raise AttributeError(name)
        for target in self._rovctl_targets:
            module = importlib.import_module(target)
            if hasattr(module, name):
                warnings.warn(
                    f"{self.__name__}.{name} has moved (the old path is removed in the next "
                    f"release); import {name} from {target}",
                    DeprecationWarning,
                    stacklevel=2,
                )
                return getattr(module, name)
        raise AttributeError(f"module {self.__name__!r} has no attribute {name!r}")

    def __dir__(self):
        names = set()
        for target in self._rovctl_targets:
            names.update(dir(importlib.import_module(target)))
        return sorted(names)


def install() -> None:
    """Register a :class:`MovedModule` for every former module path.

    A path that a new package has taken (``rovctl.analysis``, formerly the audit's per-run
    analysis) answers the former names it does not define itself, with the warning.
    """
    for old, targets in MODULES.items():
        key = f"rovctl.{old}"
        moved = MovedModule(old, targets)
        if key not in sys.modules:
            sys.modules[key] = moved
        elif not hasattr(sys.modules[key], "__getattr__"):
            sys.modules[key].__getattr__ = moved.__getattr__


def top_level_getattr(name: str):
    """Answer a former top-level name or module of ``rovctl`` (``rovctl.__getattr__``)."""
    if name in NAMES:
        target = f"rovctl.{NAMES[name]}"
        warnings.warn(
            f"rovctl.{name} is deprecated as a top-level name (removed in the next release); "
            f"use {target}.{name}",
            DeprecationWarning,
            stacklevel=2,
        )
        return getattr(importlib.import_module(target), name)
    if name in MODULES and f"rovctl.{name}" in sys.modules:
        return sys.modules[f"rovctl.{name}"]
    raise AttributeError(f"module 'rovctl' has no attribute {name!r}")
