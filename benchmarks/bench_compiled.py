"""The compiled engine against the NumPy engine and rovctl.simulate, side by side (issue 20).

On the NTSMC1 thesis loop (``thesis_loop("ntsmc1")``: 20 s at dt = 1e-3, ode4), in one run:

(a) compilation: the first ``simulate_batch(..., backend='jax')`` call of a program
    less a second, compiled call of it (target <= 3 s);
(b) one run with every output kept: compiled vs ``rovctl.simulate`` (python-control's
    path) vs the NumPy batch engine with n_runs=1 (target <= 50 ms), and
    ``rovctl.simulate(..., backend='jax')`` (the same run returned as a
    ``TimeResponseData``);
(c) 20 runs, metrics only: compiled vs NumPy (target <= 0.3 s);
(d) 1000 runs, metrics only: time per run, compiled vs NumPy (target <= 0.8x).

Both cores: the compiled engine runs a batch of 16 runs or more in one chunk per core,
each from its own thread (XLA runs concurrent calls in parallel). ``--devices N`` asks JAX
for N CPU devices (``XLA_FLAGS=--xla_force_host_platform_device_count``) before it is
imported, to compare; the default leaves JAX's devices alone, which is also how to run
it on a GPU (with JAX's GPU build installed, each GPU takes a chunk). Each figure is the
best of ``--repeat`` calls, wall clock and CPU time of this process (on a shared machine
the CPU time is the steadier figure); the load average is printed with them. The
engines' IAE_e1 must agree to 1e-9.

``--studies`` runs instead (e): the jobs whose default is ``backend='auto'``, each
with ``'numpy'`` and ``'auto'`` side by side, wall clock end to end (compilation
included): ``rovctl reproduce``'s parts (``--reproduce table-5.1,observer,...``; default
table-5.1, the thesis's four 20 s runs), an audit of ``--audit-runs`` runs of NTSMC1 (20 s
each; compiled now that the engine keeps the values at a settling sample and the rates
the audit reads), and a tuning of ``--tune-generations`` generations x
population 15 x ``--tune-scenarios`` scenarios on the thesis case (20 s horizon),
serially. Targets of issue 20 beside them: reproduce (all) <= 20 s, a 10,000-run audit
<= 60 s, the full tuning serially <= 4 min.

On a GPU: install JAX's GPU build (``pip install -U "jax[cuda12]"``) and run with
``--gpu``: the script then refuses to run unless JAX sees a GPU, and every compiled
figure is the GPU's (a batch goes in one chunk per GPU).

Run: ``python benchmarks/bench_compiled.py [--runs 1000] [--repeat 2] [--devices N]
[--gpu]``;
``python benchmarks/bench_compiled.py --studies [--reproduce all] [--audit-runs 200]
[--tune-generations 1]`` (0 runs or generations: skip that job).
"""

import argparse
import os
import sys
import warnings


def _args():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=1000, help="size of the large batch")
    ap.add_argument("--devices", type=int, default=0, help="CPU devices to ask JAX for")
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--gpu", action="store_true", help="require a GPU (JAX's GPU build)")
    ap.add_argument("--studies", action="store_true", help="(e): reproduce, audit, tune")
    ap.add_argument("--reproduce", default="table-5.1", help="parts, comma-separated, or all")
    ap.add_argument("--audit-runs", type=int, default=200)
    ap.add_argument("--tune-generations", type=int, default=1)
    ap.add_argument("--tune-scenarios", type=int, default=20)
    return ap.parse_args()


ARGS = _args()
if ARGS.devices > 0 and "jax" not in sys.modules:
    flag = f"--xla_force_host_platform_device_count={ARGS.devices}"
    os.environ["XLA_FLAGS"] = f"{os.environ.get('XLA_FLAGS', '')} {flag}".strip()

import jax  # noqa: E402  (after XLA_FLAGS)
import numpy as np  # noqa: E402
from _timing import timed  # noqa: E402  (benchmarks/, the script's own folder)

import rovctl  # noqa: E402
from rovctl.blocks import thesis_loop  # noqa: E402

T_FINAL, DT = 20.0, 1e-3


def batch(loop, n, backend, metrics_only):
    rng = np.random.default_rng(0)
    theta = np.concatenate([[5.0], rng.uniform(4.0, 6.0, n - 1)])
    return lambda: rovctl.simulate_batch(
        loop,
        T_FINAL,
        dt=DT,
        x0={"plant_theta": theta},
        metrics_only=metrics_only,
        backend=backend,
    )


def row(label, wall, cpu, unit=1.0, suffix="s"):
    print(f"  {label:44s} wall {wall / unit:9.4f} {suffix}   cpu {cpu / unit:9.4f} {suffix}")


def verdict(value, target):
    return "met" if value <= target else "NOT met"


def main():
    warnings.simplefilter("ignore", rovctl.TheoremConditionWarning)
    loop = thesis_loop("ntsmc1")
    r = ARGS.repeat
    if ARGS.gpu and jax.devices()[0].platform != "gpu":
        raise SystemExit(f"--gpu: JAX sees no GPU ({jax.devices()}); install jax[cuda12]")
    print(f"NTSMC1 thesis loop, {T_FINAL:g} s at dt = {DT:g}, ode4; jax {jax.__version__},")
    print(f"devices {jax.devices()}, load average {os.getloadavg()}")

    print("(a) compilation (first call less a compiled call)")
    compile_s = {}
    for name, n, mo in (("one run, every output", 1, False), ("20 runs, metrics", 20, True)):
        fn = batch(loop, n, "jax", mo)
        w0, c0, _ = timed(fn, 1)
        w1, c1, _ = timed(fn, 1)
        compile_s[name] = (w0 - w1, c0 - c1)
        row(name, w0 - w1, c0 - c1)

    print("(b) one run, every output kept")
    wj, cj, rj = timed(batch(loop, 1, "jax", False), r)
    wn, cn, rn = timed(batch(loop, 1, "numpy", False), r)
    ws, cs, resp = timed(lambda: rovctl.simulate(loop, T_FINAL, dt=DT), 1)
    timed(lambda: rovctl.simulate(loop, T_FINAL, dt=DT, backend="jax"), 1)  # compiles
    wsj, csj, respj = timed(lambda: rovctl.simulate(loop, T_FINAL, dt=DT, backend="jax"), r)
    row("compiled (backend='jax')", wj, cj)
    row("rovctl.simulate(backend='jax'), a TimeResponseData", wsj, csj)
    row("NumPy batch engine, n_runs=1", wn, cn)
    row("rovctl.simulate (python-control)", ws, cs)
    print(f"  simulate / compiled: {ws / wj:.0f}x wall; NumPy / compiled: {wn / wj:.0f}x wall")
    agree = [
        float(np.max(np.abs(rj.metrics["IAE_e1"] - rn.metrics["IAE_e1"]) / rn.metrics["IAE_e1"]))
    ]
    scale = np.maximum(np.abs(resp.outputs).max(axis=1, keepdims=True), 1e-300)
    diff = float((np.abs(respj.outputs - resp.outputs) / scale).max())
    print(f"  simulate compiled vs python-control: largest difference {diff:.1e} of each range")

    print("(c) 20 runs, metrics only")
    w20, c20, r20 = timed(batch(loop, 20, "jax", True), r)
    w20n, c20n, r20n = timed(batch(loop, 20, "numpy", True), r)
    row("compiled", w20, c20)
    row("NumPy", w20n, c20n)
    agree.append(
        float(
            np.max(np.abs(r20.metrics["IAE_e1"] - r20n.metrics["IAE_e1"]) / r20n.metrics["IAE_e1"])
        )
    )

    n = ARGS.runs
    print(f"(d) {n} runs, metrics only, time per run")
    wl, cl, rl = timed(batch(loop, n, "jax", True), 1)  # includes compiling this shape
    wl, cl, rl = timed(batch(loop, n, "jax", True), r)
    wln, cln, rln = timed(batch(loop, n, "numpy", True), 1)
    row("compiled", wl, cl, 1e-3 * n, "ms")
    row("NumPy", wln, cln, 1e-3 * n, "ms")
    agree.append(
        float(np.max(np.abs(rl.metrics["IAE_e1"] - rln.metrics["IAE_e1"]) / rln.metrics["IAE_e1"]))
    )

    print("targets (wall clock; the CPU-time figures above show what a loaded machine hides)")
    worst = max(w for w, _ in compile_s.values())
    print(f"  compilation {worst:.2f} s <= 3 s: {verdict(worst, 3.0)}")
    print(f"  one run {1e3 * wj:.1f} ms <= 50 ms: {verdict(wj, 0.05)}")
    print(f"  20 runs {w20:.3f} s <= 0.3 s: {verdict(w20, 0.3)}")
    ratio = wl / wln
    print(f"  {n} runs: compiled / NumPy per run = {ratio:.2f} <= 0.8: {verdict(ratio, 0.8)}")
    print(f"  (CPU time: {cl / cln:.2f}; load average now {os.getloadavg()})")
    print(f"IAE_e1, compiled vs NumPy: largest relative difference {max(agree):.1e}")


def studies():
    """(e) The jobs whose default is 'auto': 'numpy' and 'auto' side by side, end to end."""
    from rovctl.studies import observer, thesis
    from rovctl.studies.registry import CONTROLLER_RANGES
    from rovctl.studies.tuning import mismatch_ranges

    warnings.simplefilter("ignore", rovctl.TheoremConditionWarning)
    warnings.simplefilter("ignore", rovctl.core.BackendFallbackWarning)
    print(f"(e) jobs whose default is backend='auto'; jax {jax.__version__}, {jax.devices()},")
    print(f"    load average {os.getloadavg()}; wall / CPU s, compilation included")
    parts = ["table-5.1", "observer", "output-feedback"]
    parts = parts if ARGS.reproduce == "all" else ARGS.reproduce.split(",")
    reproduce = {
        "table-5.1": lambda b: thesis.reproduce_table_5_1(backend=b),
        "observer": lambda b: observer.reproduce_observer(backend=b),
        "output-feedback": lambda b: observer.reproduce_output_feedback(backend=b),
    }
    jobs = {f"reproduce {name}": reproduce[name] for name in parts}
    n_a, gens, scen = ARGS.audit_runs, ARGS.tune_generations, ARGS.tune_scenarios
    ranges = {**CONTROLLER_RANGES, **mismatch_ranges(0.2)}
    if n_a:
        jobs[f"audit ntsmc1, {n_a} runs"] = lambda b: rovctl.audit("ntsmc1", n_a, 0, backend=b)
    tune = lambda b: rovctl.tune(  # noqa: E731
        "ntsmc1",
        {"controller.k": (0.5, 3.0), "controller.eta1": (0.5, 3.0)},
        objective="itae",
        scenarios=scen,
        validation=scen,
        ranges=ranges,
        generations=gens,
        popsize=15,
        seed=0,
        executor="serial",
        backend=b,
    )
    if gens:
        jobs[f"tune ntsmc1, {gens} gen x 15 x {scen} scen"] = tune
    for name, job in jobs.items():
        wn, cn, _ = timed(lambda job=job: job("numpy"))
        wa, ca, _ = timed(lambda job=job: job("auto"))
        print(
            f"  {name:36s} numpy {wn:7.1f} / {cn:7.1f}   auto {wa:7.1f} / {ca:7.1f}   "
            f"auto/numpy {wa / wn:.2f}"
        )
    print(f"  load average now {os.getloadavg()}")


if __name__ == "__main__":
    studies() if ARGS.studies else main()
