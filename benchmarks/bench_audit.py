"""Audits against the batch runs they are made of, and their wall time.

For each design, ``rovctl.audit(design, 1000, seed)`` and, side by side in the same
run, ``rovctl.simulate_batch`` of the same 1000 runs (same draws, horizon, step; metrics
only): the audit adds the per-run analysis (bounds, hypotheses measured on the run,
convergence type) and keeps the series it needs.

Targets: audit at most 1.3x the batch of the same runs (issue 8); each 1000-run audit
within 2 minutes (issue 5).

Run: ``python benchmarks/bench_audit.py [design ...]`` (several minutes for all designs).
"""

import sys
import time
import warnings

import numpy as np

import rovctl
from rovctl import audit
from rovctl.engine import loop_plan
from rovctl.studies import audit_design
from rovctl.studies.audits.compare import AUDIT_DESIGNS

TARGET_S = 120.0
TARGET_RATIO = 1.3
N, SEED = 1000, 2024


def batch_of_the_same_runs(design):
    spec = audit_design(design)
    loop = spec.build()
    plan = loop_plan(loop)
    rng = np.random.default_rng(SEED)
    drawn = {k: rng.uniform(lo, hi, N) for k, (lo, hi) in spec.ranges.items()}
    x0 = {k: v for k, v in drawn.items() if k in plan.state_labels}
    params = {k: v for k, v in drawn.items() if k not in plan.state_labels}
    t0 = time.perf_counter()
    rovctl.simulate_batch(
        loop, spec.t_final, dt=spec.dt, x0=x0, params=params or None, metrics_only=True
    )
    return time.perf_counter() - t0


def main(designs):
    warnings.simplefilter("ignore", rovctl.TheoremConditionWarning)
    print(f"{'design':<30}{'batch [s]':>10}{'audit [s]':>10}{'ratio':>8}  verdict")
    for d in designs:
        tb = batch_of_the_same_runs(d)
        t0 = time.perf_counter()
        res = audit(d, N, SEED)
        ta = time.perf_counter() - t0
        ok = ta / tb <= TARGET_RATIO and ta <= TARGET_S
        print(
            f"{d:<30}{tb:>10.1f}{ta:>10.1f}{ta / tb:>8.2f}  {'met' if ok else 'NOT met'} "
            f"(ratio <= {TARGET_RATIO:g}, audit <= {TARGET_S:g} s)"
        )
        print(res.format_text(max_runs=0))


if __name__ == "__main__":
    main(sys.argv[1:] or list(AUDIT_DESIGNS))
