"""Studies: the thesis's reproductions and the toolkit's own studies, over the layers below.

The design registry (:mod:`rovctl.studies.registry`)
    CATALOG, AUDIT_DESIGNS, audit_design, loop_design -- every design by name: its loop,
    draws, bands, bounds and claims.
Reproductions (:mod:`rovctl.studies.thesis`, :mod:`rovctl.studies.observer`)
    table_5_1, reproduce_table_5_1, reproduce_observer, reproduce_output_feedback.
The audit (:mod:`rovctl.studies.audits`)
    bounds_report, audit, AuditResult.
The vehicle audit (:mod:`rovctl.studies.vehicle_audit`)
    vehicle_audit, VehicleAuditResult: the 6-DOF BlueROV2's per-DOF bounds over many runs;
    its margin gains in :mod:`rovctl.studies.vehicle_gains` (``gains='margin'``).
Tuning (:mod:`rovctl.studies.tuning`)
    tune, TuneResult.
Comparisons (:mod:`rovctl.studies.comparison`, :mod:`rovctl.studies.digital`)
    compare_designs, digital_study.
The 6-DOF vehicle (:mod:`rovctl.studies.bluerov2`, :mod:`rovctl.studies.vehicle_paths`)
    reproduce_bluerov2, format_bluerov2, sampled_vehicle_loop; helix, lawnmower.
Figures (:mod:`rovctl.studies.plotting`)
    The only module that imports matplotlib; not imported here.
"""

from .audits import AuditResult, audit, bounds_report
from .bluerov2 import format_bluerov2, reproduce_bluerov2, sampled_vehicle_loop
from .comparison import compare_designs
from .digital import digital_study
from .observer import reproduce_observer, reproduce_output_feedback
from .registry import AUDIT_DESIGNS, CATALOG, audit_design, loop_design
from .thesis import reproduce_table_5_1, table_5_1
from .tuning import TuneResult, tune
from .vehicle_audit import VehicleAuditResult, vehicle_audit
from .vehicle_paths import helix, lawnmower

__all__ = [
    "AUDIT_DESIGNS",
    "CATALOG",
    "AuditResult",
    "TuneResult",
    "VehicleAuditResult",
    "audit",
    "audit_design",
    "bounds_report",
    "compare_designs",
    "digital_study",
    "format_bluerov2",
    "helix",
    "lawnmower",
    "loop_design",
    "reproduce_bluerov2",
    "reproduce_observer",
    "reproduce_output_feedback",
    "reproduce_table_5_1",
    "sampled_vehicle_loop",
    "table_5_1",
    "tune",
    "vehicle_audit",
]
