"""One 20 s run: rovctl's compiled engine against OpenSMC 2.0's own loop, side by side (issue 20).

The issue's target: a single 20 s run of the thesis loop at 1 ms, after compilation, at
least 10x faster than OpenSMC's own loop measured in the same script. OpenSMC is a peer
library, not a dependency of rovctl: install it for this script only
(``pip install opensmc==2.0.0``).

In one run of this script, each figure the best of ``--repeat`` calls (wall clock and CPU
time of this process; on a shared machine the CPU time is the steadier figure):

(a) OpenSMC: ``Simulator(dt=1e-3, T=20, method='rk4').run(NFTSMC(), DoubleIntegrator())``
    towards the set point 1: its NFTSMC on its double integrator, the loop the issue
    timed (0.62 s there), with its whole history kept;
(b) rovctl, compiled (``simulate_batch(..., backend='jax')``, one run, every output of
    the NTSMC1 thesis loop kept: eqs. 3.3, 3.6-3.7 on the pitch plant of eqs. 5.1-5.2,
    ode4, the same 20 001-point grid);
(c) rovctl, the NumPy engine (``backend='numpy'``), the same run;
(d) ``rovctl.simulate`` (python-control's ``input_output_response`` path), once.

The loops differ (OpenSMC's plant is a double integrator; rovctl's the thesis's pitch
model with its disturbance), so the ratio compares what a user waits for one run of each
library's own 20 s example, not the same arithmetic.

Run: ``python benchmarks/bench_opensmc.py [--repeat 3]``.
"""

import argparse
import os
import time
import warnings

import numpy as np
from _timing import timed  # benchmarks/, the script's own folder

import rovctl
from rovctl.blocks import thesis_loop

T_FINAL, DT = 20.0, 1e-3


def opensmc_run():
    """Return a closure running OpenSMC's NFTSMC on its double integrator, 20 s at 1 ms."""
    from opensmc.controllers import NFTSMC
    from opensmc.plants import DoubleIntegrator
    from opensmc.simulator import Simulator

    sim = Simulator(dt=DT, T=T_FINAL, method="rk4")
    plant = DoubleIntegrator()
    return lambda: sim.run(NFTSMC(dt=DT), plant, ref_fn=lambda t: np.array([1.0, 0.0]))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    warnings.simplefilter("ignore", rovctl.TheoremConditionWarning)
    print(f"load average {os.getloadavg()[0]:.2f}, {os.cpu_count()} CPUs")
    try:
        osmc = opensmc_run()
    except ImportError:
        raise SystemExit("OpenSMC is not installed: pip install opensmc==2.0.0") from None
    w_o, c_o, res = timed(osmc, args.repeat)
    err = abs(res["x"][-1, 0] - 1.0)
    print(f"(a) OpenSMC NFTSMC, 20 s at 1 ms        wall {w_o:8.4f} s  cpu {c_o:8.4f} s")
    print(f"    its final position error {err:.2e}")

    loop = thesis_loop("ntsmc1")

    def run(backend):
        return lambda: rovctl.simulate_batch(loop, T_FINAL, dt=DT, backend=backend)

    t0 = time.perf_counter()
    first = run("jax")()
    compile_s = time.perf_counter() - t0
    w_j, c_j, res_j = timed(run("jax"), args.repeat)
    print(f"(b) rovctl compiled, one run             wall {w_j:8.4f} s  cpu {c_j:8.4f} s")
    print(f"    (first call, with its compilation: {compile_s:.2f} s)")
    w_n, c_n, res_n = timed(run("numpy"), 1)
    print(f"(c) rovctl NumPy engine, one run         wall {w_n:8.4f} s  cpu {c_n:8.4f} s")
    w_s, c_s, _ = timed(lambda: rovctl.simulate(loop, T_FINAL, dt=DT), 1)
    print(f"(d) rovctl.simulate (python-control)     wall {w_s:8.4f} s  cpu {c_s:8.4f} s")
    a, b = res_j.metrics["IAE_e1"][0], res_n.metrics["IAE_e1"][0]
    assert first.metrics["IAE_e1"][0] == a
    print(f"    IAE_e1 compiled {a:.12f}, NumPy {b:.12f}, rel. diff {abs(a - b) / b:.1e}")
    print("ratios (OpenSMC / rovctl compiled; target >= 10):")
    print(f"    wall {w_o / w_j:6.1f}x   cpu {c_o / c_j:6.1f}x")
    print(f"    compiled vs NumPy engine: wall {w_n / w_j:6.1f}x, vs simulate {w_s / w_j:6.1f}x")


if __name__ == "__main__":
    main()
