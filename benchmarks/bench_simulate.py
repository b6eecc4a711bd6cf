"""Speed of rovctl.simulate against python-control's own interconnect cost.

Measured side by side in one run (the machine is shared and noisy): each case is run
``REPEAT`` times, interleaved, and the minimum is kept. Prints ratios.

Targets (issue 2):
- NTSMC1 closed loop, 20 s at 1e-3 s with ODE4: at most 1.3x the cost of
  ``control.input_output_response`` on an interconnect of two trivial first-order blocks
  on the same grid and solver;
- ``rovctl reproduce table-5.1`` within 60 s.

Run: ``python benchmarks/bench_simulate.py``.
"""

import subprocess
import sys
import time
import warnings

import control as ct

import rovctl
from rovctl.blocks import thesis_loop

REPEAT = 3
T_FINAL, DT = 20.0, 1e-3


def trivial_pair():
    a = ct.nlsys(
        lambda t, x, u, p: -x + u,
        lambda t, x, u, p: x,
        inputs=["v"],
        outputs=["y"],
        states=1,
        name="a",
    )
    b = ct.nlsys(
        lambda t, x, u, p: -x + u,
        lambda t, x, u, p: x,
        inputs=["y"],
        outputs=["v"],
        states=1,
        name="b",
    )
    return ct.interconnect([a, b], inputs=[], outputs=["y"])


def main():
    warnings.simplefilter("ignore", rovctl.TheoremConditionWarning)
    T = rovctl.engine.fixed_grid(0.0, T_FINAL, DT)
    base = trivial_pair()
    loop = thesis_loop("ntsmc1")
    cases = {
        "python-control, 2 trivial blocks": lambda: ct.input_output_response(
            base, T, 0.0, [1.0, 0.0], solve_ivp_method=rovctl.ODE4, solve_ivp_kwargs={"dt": DT}
        ),
        "rovctl.simulate NTSMC1 loop": lambda: rovctl.simulate(loop, T_FINAL, dt=DT),
        "rovctl.simulate NTSMC1 loop, fused=False": lambda: rovctl.simulate(
            loop, T_FINAL, dt=DT, fused=False
        ),
    }
    best = {k: float("inf") for k in cases}
    for _ in range(REPEAT):
        for name, fun in cases.items():
            t0 = time.perf_counter()
            fun()
            best[name] = min(best[name], time.perf_counter() - t0)
    ref = best["python-control, 2 trivial blocks"]
    print(f"{'case':<45}{'best [s]':>10}{'ratio':>8}")
    for name, t in best.items():
        print(f"{name:<45}{t:>10.3f}{t / ref:>8.2f}")
    ratio = best["rovctl.simulate NTSMC1 loop"] / ref
    print(
        f"\nNTSMC1 simulate / trivial interconnect = {ratio:.2f} (target <= 1.3): "
        f"{'met' if ratio <= 1.3 else 'NOT met'}"
    )

    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "rovctl.cli", "reproduce", "table-5.1"],
        check=True,
        capture_output=True,
    )
    wall = time.perf_counter() - t0
    print(
        f"rovctl reproduce table-5.1: {wall:.1f} s (target <= 60 s): "
        f"{'met' if wall <= 60 else 'NOT met'}"
    )


if __name__ == "__main__":
    main()
