"""The benchmarks' timer: best wall-clock and CPU time of repeated calls, side by side."""

import time


def timed(fn, repeat=1):
    """Return (best wall s, best CPU s, last result) of `repeat` calls of `fn`.

    On a shared machine the CPU time of the process is the steadier figure; both are
    printed so that a loaded machine shows.
    """
    wall, cpu, out = float("inf"), float("inf"), None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        wall = min(wall, time.perf_counter() - t0)
        cpu = min(cpu, time.process_time() - c0)
    return wall, cpu, out
