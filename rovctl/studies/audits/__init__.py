"""The audit: theorems' bounds against measured settling, for one run and for many.

bounds_report, audit, AuditResult (:mod:`rovctl.studies.audits.compare`); the per-run
analysis (:mod:`rovctl.studies.audits.runs`); the text reports
(:mod:`rovctl.studies.audits.reports`).
"""

from .compare import AuditResult, audit, bound_holds, bounds_report
from .reports import format_audit, format_bounds_report, format_bounds_table

__all__ = [
    "AuditResult",
    "audit",
    "bound_holds",
    "bounds_report",
    "format_audit",
    "format_bounds_report",
    "format_bounds_table",
]
