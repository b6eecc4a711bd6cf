"""Batch runs of a loop with a user's plant against the same loop of rovctl blocks.

The user's plant is eq. 3.3 written as a plain ``control.nlsys`` with NumPy operations
(``tests/_user_systems.py`` has the same functions); the loop is NTSMC1 with the thesis's
reference and disturbance. Both loops run the same 1000 runs (20 s, dt = 1e-3, ODE4,
metrics only), interleaved, best of ``REPEAT``; their metrics must agree.

Target (issue 8): the user-plant loop costs at most 2x the rovctl-block loop.

Run: ``python benchmarks/bench_user_plant.py [n_runs]``.
"""

import sys
import time
import warnings

import control as ct
import numpy as np

import rovctl
from rovctl.blocks import thesis_loop

REPEAT = 2
T_FINAL, DT = 20.0, 1e-3


def acceleration(x, u, p):
    return p["a1"] * x[1] + p["a2"] * np.sin(x[0]) + p["b"] * u[0] + u[1]


def update(t, x, u, p):
    return [x[1], acceleration(x, u, p)]


def output(t, x, u, p):
    return [x[0], x[1], acceleration(x, u, p)]


def user_loop():
    plant = ct.nlsys(
        update,
        output,
        inputs=["u", "d"],
        outputs=["theta", "q", "qdot"],
        states=["theta", "q"],
        name="plant",
        params={"a1": 0.6, "a2": 3.0, "b": 2.0},
    )
    return rovctl.tracking_loop(
        rovctl.ntsmc1(), plant=plant, disturbance=rovctl.state_disturbance()
    )


def main(n):
    warnings.simplefilter("ignore", rovctl.TheoremConditionWarning)
    rng = np.random.default_rng(1)
    x0 = {"plant_theta": rng.uniform(-6.0, 6.0, n), "plant_q": rng.uniform(-6.0, 6.0, n)}
    loops = {"rovctl blocks": thesis_loop("ntsmc1"), "user's nlsys plant": user_loop()}
    best = dict.fromkeys(loops, float("inf"))
    results = {}
    for _ in range(REPEAT):
        for name, loop in loops.items():
            t0 = time.perf_counter()
            results[name] = rovctl.simulate_batch(loop, T_FINAL, x0=x0, dt=DT, metrics_only=True)
            best[name] = min(best[name], time.perf_counter() - t0)
    a, b = results.values()
    agree = max(
        float(
            np.max(np.abs(a.metrics[k] - b.metrics[k]) / np.maximum(np.abs(a.metrics[k]), 1e-300))
        )
        for k in a.metrics
    )
    print(f"NTSMC1 loop, {n} runs, {T_FINAL:g} s at dt = {DT:g}, ODE4, metrics only")
    for name, t in best.items():
        print(f"{name:<22}{t:8.2f} s = {1e3 * t / n:.2f} ms/run")
    ratio = best["user's nlsys plant"] / best["rovctl blocks"]
    print(f"ratio user / rovctl = {ratio:.2f} (target <= 2): {'met' if ratio <= 2 else 'NOT met'}")
    print(f"metrics of the two loops: largest relative difference {agree:.1e}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1000)
