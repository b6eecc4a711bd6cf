"""``rovctl reproduce digital`` on the compiled engine against the NumPy engine (issue 20).

:func:`rovctl.studies.digital.digital_study` (every compared design, six sample times, five
hardware variants: 20 s, plant at 1 ms between samples) run twice in one process,
``backend='numpy'`` and ``backend='jax'``, one after the other; printed side by side:
wall clock and CPU time of each, their ratio, and how far the two results are apart
(the largest relative difference of every per-run metric, and the metrics that differ
by more than 1e-9, with their design, variant and sample time). The issue's target: the
study in <= 90 s. The compiled figure includes every compilation (one program per design
and delay, the sample time an input of it; they are compiled on every core at once,
:data:`rovctl.studies.digital.COMPILED_WORKERS`) and JAX's import.

Run: ``python benchmarks/bench_digital.py [--designs ntsmc1,pid] [--t-final 20]
[--one-at-a-time]``.
"""

import argparse
import math
import os
import warnings

from _timing import timed  # benchmarks/, the script's own folder

from rovctl.studies import digital
from rovctl.studies.comparison import COMPARED_DESIGNS
from rovctl.studies.digital import METRICS, digital_study

RTOL = 1e-9


def _args():
    ap = argparse.ArgumentParser()
    ap.add_argument("--designs", default=",".join(COMPARED_DESIGNS))
    ap.add_argument("--t-final", type=float, default=20.0)
    ap.add_argument("--no-numpy", action="store_true", help="compiled runs only")
    ap.add_argument(
        "--one-at-a-time",
        action="store_true",
        help="also time the compiled study with one batch at a time (COMPILED_WORKERS = 1)",
    )
    return ap.parse_args()


def differences(a: dict, b: dict) -> tuple[float, list]:
    """Return the largest relative metric difference and the entries beyond RTOL."""
    worst, beyond = 0.0, []
    ts = a["settings"]["Ts"]
    for d, by_variant in a["runs"].items():
        for v, rows in by_variant.items():
            for j, row in enumerate(rows):
                for name in METRICS:
                    x, y = row[name], b["runs"][d][v][j][name]
                    if (math.isnan(x) and math.isnan(y)) or x == y:
                        continue
                    rel = abs(x - y) / max(abs(x), 1e-300)
                    if not math.isfinite(rel):
                        rel = math.inf
                    worst = max(worst, rel)
                    if rel > RTOL:
                        where = f"{d} {v} Ts={ts[j] * 1e3:g} ms {name}"
                        beyond.append(f"{where}: {x:.12g} vs {y:.12g}")
    return worst, beyond


def main() -> None:
    args = _args()
    designs = args.designs.split(",")
    kw = dict(designs=designs, t_final=args.t_final, progress=False)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if args.no_numpy:  # the compiled runs only (their results compared with each other)
            digital.COMPILED_WORKERS = 1
            wn, cn, res_n = timed(lambda: digital_study(backend="jax", **kw))
            digital.COMPILED_WORKERS = None
            print("(no NumPy run: 'numpy' below is the compiled study, one batch at a time)")
        else:
            wn, cn, res_n = timed(lambda: digital_study(backend="numpy", **kw))
        print(f"first done: {wn:.1f} s wall, {cn:.1f} s CPU", flush=True)
        if args.one_at_a_time:
            digital.COMPILED_WORKERS = 1
            w1, c1, _ = timed(lambda: digital_study(backend="jax", **kw))
            digital.COMPILED_WORKERS = None
            print(f"jax, one batch at a time: {w1:.1f} s wall, {c1:.1f} s CPU", flush=True)
        wj, cj, res_j = timed(lambda: digital_study(backend="jax", **kw))
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"digital study: {len(designs)} designs, t_final {args.t_final:g} s, load {load:.1f}")
    print(f"{'engine':<10}{'wall s':>10}{'CPU s':>10}")
    print(f"{'numpy':<10}{wn:>10.1f}{cn:>10.1f}")
    print(f"{'jax':<10}{wj:>10.1f}{cj:>10.1f}")
    print(f"ratio jax/numpy: wall {wj / wn:.3f}, CPU {cj / cn:.3f} (target: jax <= 90 s)")
    worst, beyond = differences(res_n, res_j)
    print(f"largest relative metric difference: {worst:.3g}; beyond {RTOL:g}: {len(beyond)}")
    for line in beyond:
        print("  " + line)
    verdicts = [
        (d, v, j)
        for d in res_n["runs"]
        for v in res_n["runs"][d]
        for j, (r, s) in enumerate(zip(res_n["runs"][d][v], res_j["runs"][d][v], strict=True))
        if _holds(r) != _holds(s)
    ]
    print(f"bound verdicts (holds) that differ: {len(verdicts)} {verdicts}")


def _holds(row: dict) -> dict:
    return {k: b["holds"] for k, b in (row.get("bounds") or {}).items()}


if __name__ == "__main__":
    main()
