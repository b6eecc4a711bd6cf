"""The 6-DOF vehicle loop on the batch engines, and the 1000-run vehicle audit.

Side by side in one run (the machine is shared and noisy):

1. per-run cost of station keeping (FTSMC per DOF, computed torque with a per-run model
   error and current) for 1, 100 and 1000 runs on the NumPy batch engine, and, when JAX
   is installed, on the compiled engine (its compile time apart);
2. ``rovctl.vehicle_audit(design, 1000, seed)`` over 30 s for each design asked for
   (default the thesis's four and FTSMC), with its wall time and its table.

Target (issue 21): a 1000-run audit of station keeping over 30 s within 2 minutes.

Run: ``python benchmarks/bench_vehicle.py [--no-jax] [design ...]``.
"""

import os
import sys
import time

import numpy as np
from _timing import timed  # benchmarks/, the script's own folder

import rovctl
from rovctl.blocks.vehicles import vehicle_controller, vehicle_loop
from rovctl.core.backend import jax_available

TARGET_S = 120.0
N, SEED, T_AUDIT = 1000, 2024, 30.0
DT = 5e-3


def batch_cost(backend: str, n: int, tf: float = 1.0) -> float:
    """Return CPU seconds per run per simulated second (a second call when compiled).

    CPU time of this process, not wall time: the machine is shared, and the compiled
    engine's threads are counted too.
    """
    loop = vehicle_loop(vehicle_controller("ftsmc", warn=False))
    rng = np.random.default_rng(0)
    opts = dict(
        x0={"vehicle_x": rng.uniform(-1, 1, n), "vehicle_psi": rng.uniform(-0.5, 0.5, n)},
        params={"Vc_N": rng.uniform(-0.1, 0.1, n), "controller.m_hat": rng.uniform(13, 14, n)},
        dt=DT,
        outputs=["x"],
        progress=False,
        backend=backend,
    )
    rovctl.simulate_batch(loop, 2 * DT if backend == "numpy" else tf, **opts)  # warm / compile
    t0 = time.process_time()
    rovctl.simulate_batch(loop, tf, **opts)
    return (time.process_time() - t0) / n / tf


def main(argv):
    jax = "--no-jax" not in argv and jax_available()
    designs = [a for a in argv if not a.startswith("--")] or [
        "ntsmc1",
        "ntsmc2",
        "antsmc1",
        "antsmc2",
        "ftsmc",
    ]
    print(
        f"station keeping, FTSMC per DOF, ode4 at dt = {DT:g} s; "
        "CPU seconds per run per simulated s"
    )
    for n in (1, 100, 1000):
        line = f"  {n:5d} runs: numpy {batch_cost('numpy', n):.3e}"
        if jax:
            line += f"   jax {batch_cost('jax', n):.3e}"
        print(line, flush=True)
    print(f"\nvehicle_audit(design, {N}, {SEED}) over {T_AUDIT:g} s (target {TARGET_S:g} s each)")
    for d in designs:
        wall, cpu, res = timed(
            lambda d=d: rovctl.vehicle_audit(d, N, SEED, t_final=T_AUDIT, dt=DT)
        )
        ok = "ok" if wall <= TARGET_S else "OVER TARGET"
        print(
            f"\n{d}: wall {wall:.1f} s ({ok}), CPU {cpu:.1f} s (the machine is shared: "
            f"load average {os.getloadavg()[0]:.1f}); finite runs {res.summary['n_finite']}/{N}"
        )
        print(res.format_text())
        print(
            "  largest sup|d| per DOF:",
            {k: round(v, 3) for k, v in res.summary["d_sup_max"].items()},
        )
        sys.stdout.flush()


if __name__ == "__main__":
    main(sys.argv[1:])
