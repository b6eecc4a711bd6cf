"""Cost of rovctl.simulate_batch against one control.input_output_response run (issue 4).

Measured in one run, on the NTSMC1 thesis loop (``thesis_loop("ntsmc1")``, 20 s, 1e-3 s,
ODE4):

(a) one plain python-control run: ``ct.input_output_response(loop, T, 0, X0,
    solve_ivp_method=ODE4, solve_ivp_kwargs={"dt": 1e-3})``;
(b) ``simulate_batch`` of 1000 runs, metrics only: cost per run and the ratio to (a)
    (target: per-run cost <= (a) / 600; a compiled RK4 of this system takes about
    9 ms per run on the reference machine, so <= 18 ms per run is the second target);
(c) cost against batch size 1, 10, 100, 1000, 10000;
(d) peak memory (``ru_maxrss`` of a fresh subprocess) of 10,000 metrics-only runs
    (target < 2 GB). The 10,000-run case of (c) is that same subprocess.

(a) and (b) are repeated ``REPEAT`` times, interleaved, and the minimum is kept (the
machine is shared and noisy). Run: ``python benchmarks/bench_batch.py`` (about 5 min);
``--quick`` runs the 10,000-run case on a 5 s horizon and scales its time by 4 (its
memory does not depend on the horizon: metrics-only runs keep no time series).
"""

import argparse
import json
import resource
import subprocess
import sys
import time
import warnings

import control as ct
import numpy as np

import rovctl
from rovctl.blocks import thesis_loop

REPEAT = 2
T_FINAL, DT = 20.0, 1e-3


def _loop():
    warnings.simplefilter("ignore", rovctl.TheoremConditionWarning)
    return thesis_loop("ntsmc1")


def io_response_run():
    loop = _loop()
    T = rovctl.engine.fixed_grid(0.0, T_FINAL, DT)
    X0 = rovctl.default_initial_state(loop)
    t0 = time.perf_counter()
    resp = ct.input_output_response(
        loop, T, 0.0, X0, solve_ivp_method=rovctl.ODE4, solve_ivp_kwargs={"dt": DT}
    )
    return time.perf_counter() - t0, resp


def batch_run(n, t_final=T_FINAL):
    loop = _loop()
    rng = np.random.default_rng(0)
    # Run 0 is the thesis case x(0) = (5, -2); the others start nearby.
    theta = np.concatenate([[5.0], rng.uniform(4.0, 6.0, n - 1)])
    q = np.concatenate([[-2.0], rng.uniform(-3.0, -1.0, n - 1)])
    t0 = time.perf_counter()
    res = rovctl.simulate_batch(
        loop, t_final, x0={"plant_theta": theta, "plant_q": q}, dt=DT, metrics_only=True
    )
    return time.perf_counter() - t0, res


def child(n, t_final):
    elapsed, res = batch_run(n, t_final)
    rss_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux
    print(
        json.dumps(
            {"elapsed": elapsed, "maxrss_mb": rss_kb / 1024, "finite": int(res.finite.sum())}
        )
    )


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="10,000 runs on a 5 s horizon")
    ap.add_argument("--child", nargs=2, type=float, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(int(args.child[0]), args.child[1])
        return

    best_a, best_b = float("inf"), float("inf")
    for _ in range(REPEAT):
        ta, resp = io_response_run()
        tb, res = batch_run(1000)
        best_a, best_b = min(best_a, ta), min(best_b, tb)
    per_run = best_b / 1000
    perf = rovctl.performance(resp)
    agree = max(abs(res.metrics[k][0] - v) / abs(v) for k, v in perf.items())
    print("NTSMC1 thesis loop, 20 s, dt = 1e-3, ODE4")
    print(f"(a) input_output_response, 1 run:        {best_a:8.3f} s")
    print(f"(b) simulate_batch, 1000 runs (metrics): {best_b:8.3f} s = {1e3 * per_run:.2f} ms/run")
    print(
        f"    ratio (a) / per-run (b) = {best_a / per_run:.0f} (target >= 600): "
        f"{'met' if best_a / per_run >= 600 else 'NOT met'}"
    )
    print(
        f"    per-run cost {1e3 * per_run:.2f} ms (target <= 18 ms): "
        f"{'met' if per_run <= 18e-3 else 'NOT met'}"
    )
    print(f"    run 0 (thesis x0) vs (a): max relative difference of criteria {agree:.1e}")

    print("\n(c) cost vs batch size (metrics only)")
    print(f"{'n_runs':>8}{'horizon [s]':>13}{'time [s]':>11}{'ms/run (20 s)':>15}{'ratio':>8}")
    rows = {}
    for n in (1, 10, 100):
        t, _ = batch_run(n)
        rows[n] = (T_FINAL, t, t)
    rows[1000] = (T_FINAL, best_b, best_b)
    horizon = 5.0 if args.quick else T_FINAL
    out = subprocess.run(
        [sys.executable, __file__, "--child", "10000", str(horizon)],
        capture_output=True,
        text=True,
        check=True,
    )
    big = json.loads(out.stdout.strip().splitlines()[-1])
    rows[10000] = (horizon, big["elapsed"], big["elapsed"] * T_FINAL / horizon)
    for n, (hor, t, t20) in rows.items():
        ms = 1e3 * t20 / n
        print(f"{n:>8}{hor:>13.0f}{t:>11.2f}{ms:>15.2f}{best_a / (t20 / n):>8.0f}")
    if horizon != T_FINAL:
        print(f"    (10000 runs on a {horizon:g} s horizon; time scaled by {T_FINAL / horizon:g})")

    print(
        f"\n(d) peak memory, 10000 metrics-only runs ({horizon:g} s): "
        f"{big['maxrss_mb']:.0f} MB (ru_maxrss of the whole process, target < 2048 MB): "
        f"{'met' if big['maxrss_mb'] < 2048 else 'NOT met'}; finite runs: {big['finite']}"
    )


if __name__ == "__main__":
    main()
