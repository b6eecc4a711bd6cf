"""Cost of robust tuning (issue 12): one objective evaluation, and a thesis-case tuning.

Measured in one run, on the NTSMC1 thesis loop (``thesis_loop("ntsmc1")``, 20 s horizon,
1e-3 s step, ODE4), scenarios drawn from the initial states of
``rovctl.studies.registry.CONTROLLER_RANGES`` and a +-20 % mismatch of the plant's a1, a2, b:

(a) one batch of 200 runs: ``rovctl.simulate_batch(..., metrics_only=True)`` with the
    200 scenarios' initial states and plant parameters as arrays;
(b) one objective evaluation over the same 200 scenarios:
    ``rovctl.studies.tuning.evaluate_gains`` (the path :func:`rovctl.tune` takes for each member:
    checks, draws, one batch, worst case of ITAE, ISV and settling time); printed: the
    ratio (b) / (a) (target <= 1, "costs no more than one batch of 200 runs");
(c) the thesis-case tuning of 30 generations x population 15 x 200 scenarios
    (four gains): a tuning of ``--generations`` generations is timed, serially and with
    the scenarios split over a two-process pool, and the full tuning is extrapolated
    from the initial population and the mean generation (target: <= 10 min).

(a) and (b) are repeated ``REPEAT`` times, interleaved, and the minimum kept (the
machine is shared). Run: ``python benchmarks/bench_tune.py`` (about 6 min);
``--quick`` runs (c) on a 5 s horizon and scales its times by 4 (the cost per step of a
batch does not depend on the horizon). ``--full`` runs instead (d): the whole
30-generation tuning with the two-process pool, timed end to end (pool start, every
generation, validation and baseline; about 10 min); ``--full --executor serial`` the same
in one process on the default backend (the compiled engine over both cores: issue 20's
target of 4 min).
"""

import argparse
import time
import warnings

import numpy as np
from _timing import timed  # benchmarks/, the script's own folder

import rovctl
from rovctl.blocks import thesis_loop
from rovctl.studies.registry import CONTROLLER_RANGES
from rovctl.studies.tuning import evaluate_gains, mismatch_ranges

REPEAT = 2
T_FINAL, DT = 20.0, 1e-3
N_SCEN = 200
RANGES = {**CONTROLLER_RANGES, **mismatch_ranges(0.2)}
VARY = {
    "controller.k": (0.2, 10.0),
    "controller.eta1": (0.05, 3.0),
    "controller.alpha1": (0.1, 3.0),
    "controller.alpha3": (0.1, 3.0),
}
CONSTRAINTS = ["isv<=2000", "settle<=15"]
TOL = 1e-2  # settling band of e1, rad (the docs' retuning uses the same)


def one_batch():
    warnings.simplefilter("ignore", rovctl.TheoremConditionWarning)
    loop = thesis_loop("ntsmc1")
    rng = np.random.default_rng(0)
    draws = {k: rng.uniform(lo, hi, N_SCEN) for k, (lo, hi) in RANGES.items()}
    x0 = {k: v for k, v in draws.items() if k in loop.state_labels}
    params = {k: v for k, v in draws.items() if k not in loop.state_labels}
    t0 = time.perf_counter()
    rovctl.simulate_batch(
        loop,
        T_FINAL,
        dt=DT,
        x0=x0,
        params=params,
        metrics_only=True,
        settling={"e1": TOL},
    )
    return time.perf_counter() - t0


def one_evaluation():
    t0 = time.perf_counter()
    evaluate_gains(
        "ntsmc1",
        {"controller.k": 1.0, "controller.eta1": 0.3},
        objective="itae",
        constraints=CONSTRAINTS,
        scenarios=N_SCEN,
        ranges=RANGES,
        seed=0,
        t_final=T_FINAL,
        dt=DT,
        tol=TOL,
    )
    return time.perf_counter() - t0


def tuning(generations, horizon, executor):
    res = rovctl.tune(
        "ntsmc1",
        VARY,
        objective="itae",
        constraints=CONSTRAINTS,
        scenarios=N_SCEN,
        validation=N_SCEN,
        ranges=RANGES,
        generations=generations,
        popsize=15,
        rtol=0.0,
        t_final=horizon,
        dt=DT,
        tol=TOL,
        executor=executor,
        progress=False,
    )
    h = res.history
    t_init = h[0]["elapsed_s"]
    t_gen = (h[-1]["elapsed_s"] - h[0]["elapsed_s"]) / (len(h) - 1)
    t_rest = res.elapsed_s - h[-1]["elapsed_s"]  # validation and the baseline
    return t_init, t_gen, t_rest, res


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="(c) on a 5 s horizon, scaled by 4")
    ap.add_argument("--generations", type=int, default=2, help="generations timed in (c)")
    ap.add_argument(
        "--full",
        action="store_true",
        help="(d) only: the whole 30-generation tuning with the process pool, timed end to end",
    )
    ap.add_argument(
        "--executor",
        choices=("process", "serial"),
        default="process",
        help="(d)'s executor: a two-process pool (issue 12's target, 10 min) or serial, in "
        "one process on the default backend (compiled: both cores; issue 20's target, 4 min)",
    )
    args = ap.parse_args()
    warnings.simplefilter("ignore", rovctl.TheoremConditionWarning)
    if args.full:
        wall, cpu, (_, _, _, res) = timed(lambda: tuning(30, T_FINAL, args.executor))
        target = 600 if args.executor == "process" else 240
        where = "process pool (2)" if args.executor == "process" else "serial"
        print(
            f"(d) thesis-case tuning, 30 generations x population 15 x {N_SCEN} scenarios, "
            f"{T_FINAL:g} s at {DT:g} s, {where}: {wall / 60:.2f} min wall, "
            f"{cpu / 60:.2f} min CPU of this process "
            f"({res.n_runs} runs, {len(res.history) - 1} generations)   "
            f"target <= {target / 60:g} min: {'met' if wall <= target else 'NOT met'}"
        )
        print(res.format_text())
        return

    best_a, best_b = float("inf"), float("inf")
    for _ in range(REPEAT):
        best_a = min(best_a, one_batch())
        best_b = min(best_b, one_evaluation())
    print(f"NTSMC1 thesis loop, {T_FINAL:g} s, dt = {DT:g}, ODE4, {N_SCEN} scenarios")
    print(f"(a) simulate_batch, {N_SCEN} runs (metrics only):   {best_a:8.3f} s")
    print(f"(b) one objective evaluation, {N_SCEN} scenarios:   {best_b:8.3f} s")
    ratio = best_b / best_a
    print(
        f"    ratio (b) / (a) = {ratio:.3f} (target <= 1, within timing noise): "
        f"{'met' if ratio <= 1.05 else 'NOT met'}"
    )

    horizon = 5.0 if args.quick else T_FINAL
    scale = T_FINAL / horizon
    G = 30
    print(
        f"\n(c) tuning, population 15 x {N_SCEN} scenarios = {15 * N_SCEN} runs per batch, "
        f"4 gains; {args.generations} generations timed on a {horizon:g} s horizon"
    )
    print(f"{'executor':<22}{'init [s]':>10}{'per gen [s]':>13}{'30 gens [min]':>15}")
    for label, executor in (("serial (1 process)", "serial"), ("process pool (2)", "process")):
        t_init, t_gen, t_rest, _ = tuning(args.generations, horizon, executor)
        total = scale * (t_init + G * t_gen + t_rest)
        print(
            f"{label:<22}{scale * t_init:>10.1f}{scale * t_gen:>13.1f}{total / 60:>15.1f}"
            f"   target <= 10 min: {'met' if total <= 600 else 'NOT met'}"
        )
    if scale != 1:
        print(f"    (times measured on a {horizon:g} s horizon and scaled by {scale:g})")


if __name__ == "__main__":
    main()
