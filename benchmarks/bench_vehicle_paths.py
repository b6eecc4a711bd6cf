"""The 6-DOF vehicle flying the study's helix: the NumPy engine against the compiled one.

The helix of ``rovctl reproduce bluerov2`` (:func:`rovctl.studies.helix`: radius 2 m,
one turn in 60 s, 1 m of depth) is a Python function of t; the compiled engine tabulates
its reference block on the host (:mod:`rovctl.engine.compiled_tables`). Side by side in
one run (the machine is shared and noisy; CPU time of this process, the compiled
engine's threads counted), for the continuous loop of
:func:`rovctl.blocks.vehicles.vehicle_loop` (computed torque and a design per DOF, RK4 at
10 ms, the study's integration step) over the helix's 60 s, LQR per DOF by default (a
smooth law: the engines agree to rounding; a switching law started on the path, s = 0,
amplifies the engines' rounding differences from the first step, with or without the
table):

1. one run on the NumPy batch engine;
2. the same run compiled (``backend='jax'``): the first call (tracing, compilation, the
   table, the run), then a second call of the same loop (the run and the table);
and the traces counted (one: the second call reuses the program).

Run: ``python benchmarks/bench_vehicle_paths.py [--horizon S] [--design NAME]``.
"""

import sys

import numpy as np
from _timing import timed  # benchmarks/, the script's own folder

import rovctl
from rovctl.blocks.vehicles import vehicle_controller, vehicle_loop, vehicle_reference
from rovctl.engine import compiled
from rovctl.studies import helix

DT = 1e-2


def main(argv):
    horizon = float(argv[argv.index("--horizon") + 1]) if "--horizon" in argv else 60.0
    design = argv[argv.index("--design") + 1] if "--design" in argv else "lqr"
    path = helix()
    ref = vehicle_reference(trajectory=path.pose, rate=path.rate, acceleration=path.acceleration)
    loop = vehicle_loop(vehicle_controller(design, warn=False), reference=ref)
    x0 = dict(
        zip(
            [f"vehicle_{s}" for s in "x y z phi theta psi u v w p q r".split()],
            path.initial_state(),
            strict=True,
        )
    )
    opts = dict(x0=x0, dt=DT, solver="ode4", outputs=["x", "y", "z", "psi"], progress=False)

    def run(backend):
        return lambda: rovctl.simulate_batch(loop, horizon, backend=backend, **opts)

    w_np, c_np, want = timed(run("numpy"))
    before = compiled.trace_count()
    w_first, c_first, got = timed(run("jax"))
    w_again, c_again, _ = timed(run("jax"))
    traces = compiled.trace_count() - before
    err = np.abs(got.outputs - want.outputs).max() / np.abs(want.outputs).max()
    print(f"helix, {horizon:g} s at {DT * 1e3:g} ms (RK4), {design}, one run:")
    print(f"  NumPy engine            wall {w_np:7.2f} s   CPU {c_np:7.2f} s")
    print(
        f"  compiled, first call    wall {w_first:7.2f} s   CPU {c_first:7.2f} s"
        f"   ({c_first / c_np:.2f}x NumPy's CPU)"
    )
    print(
        f"  compiled, second call   wall {w_again:7.2f} s   CPU {c_again:7.2f} s"
        f"   ({c_again / c_np:.3f}x NumPy's CPU)"
    )
    print(f"  traces {traces}; largest difference of the kept outputs {err:.2e} (relative)")


if __name__ == "__main__":
    main(sys.argv[1:])
