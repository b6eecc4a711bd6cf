"""Batch cost per run against a compiled (C, -O2) RK4 of the same loop, side by side.

The NTSMC1 thesis loop (eqs. 3.3, 3.6-3.7, 5.1-5.2: plant, controller, reference and
disturbance, 4 states) is written out in C with classic RK4 on the same grid and the same
streaming criteria (trapezoidal IAE, ITAE, ISE of e1, e2 and ISV of u), compiled with the
machine's gcc and called through ctypes, one run after the other. rovctl's batch engine
runs the same runs with ``simulate_batch(..., metrics_only=True)``. The C code is an
independent implementation: its IAE of each run must agree with the batch to 1e-9.

Target (issue 8): batch cost per run within 1.2x the compiled RK4's.

Run: ``python benchmarks/bench_compiled_rk4.py [n_runs]`` (default 1000; needs gcc).
"""

import ctypes
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

import rovctl
from rovctl.blocks import thesis_loop

T_FINAL, DT = 20.0, 1e-3

C_SOURCE = r"""
#include <math.h>
static double sgn(double v) { return (v > 0.0) - (v < 0.0); }
static double sig(double v, double a) { return pow(fabs(v), a) * sgn(v); }

/* NTSMC1 loop of the thesis: states theta, q (plant), z1, z2 (controller). */
static void rhs(double t, const double *x, double *dx, double *e1o, double *e2o, double *uo) {
    const double a1 = 0.6, a2 = 3.0, b = 2.0;              /* plant, eq. 5.1 */
    const double al1 = 0.6, al2 = 9.0 / 7.0, al3 = 0.6, al4 = 9.0 / 7.0;
    const double k = 1.0, beta = 0.5, eta = 0.3;
    double th = x[0], q = x[1];
    double thd = sin(2 * t) + cos(3 * t), qd = 2 * cos(2 * t) - 3 * sin(3 * t);
    double qdd = -4 * sin(2 * t) - 9 * cos(3 * t);
    double d = 0.1 * cos(th) + 0.1 * sin(q);
    double e1 = th - thd, e2 = q - qd;
    double t1 = al1 * sig(e1, al2), t2 = al3 * sig(e2, al4);
    double ueq = -e2 - (t1 + t2) - a1 * q - a2 * sin(th) + qdd;
    double s = e1 + e2 + x[2] + x[3];
    double ur = -k * sig(s, beta) - eta * sgn(s);
    double u = (ur + ueq) / b;
    dx[0] = q;
    dx[1] = a1 * q + a2 * sin(th) + b * u + d;
    dx[2] = t1;
    dx[3] = t2;
    *e1o = e1; *e2o = e2; *uo = u;
}

/* One run; out = IAE_e1, IAE_e2, ITAE_e1, ITAE_e2, ISE_e1, ISE_e2, ISV. */
static void run(const double *x0, long n, double h, double *out) {
    double x[4], k1[4], k2[4], k3[4], k4[4], y[4], e1, e2, u;
    for (int i = 0; i < 4; i++) x[i] = x0[i];
    for (int i = 0; i < 7; i++) out[i] = 0.0;
    rhs(0.0, x, k1, &e1, &e2, &u);
    for (long j = 0; j <= n; j++) {
        double t = j * h;
        double w = (j == 0 || j == n) ? h / 2 : h;
        out[0] += w * fabs(e1); out[1] += w * fabs(e2);
        out[2] += w * t * fabs(e1); out[3] += w * t * fabs(e2);
        out[4] += w * e1 * e1; out[5] += w * e2 * e2; out[6] += w * u * u;
        if (j == n) break;
        double tn = (j + 1) * h, tm = t + 0.5 * h, d1, d2, d3;
        for (int i = 0; i < 4; i++) y[i] = x[i] + 0.5 * h * k1[i];
        rhs(tm, y, k2, &d1, &d2, &d3);
        for (int i = 0; i < 4; i++) y[i] = x[i] + 0.5 * h * k2[i];
        rhs(tm, y, k3, &d1, &d2, &d3);
        for (int i = 0; i < 4; i++) y[i] = x[i] + h * k3[i];
        rhs(tn, y, k4, &d1, &d2, &d3);
        for (int i = 0; i < 4; i++)
            x[i] += h * (k1[i] / 6 + k2[i] / 3 + k3[i] / 3 + k4[i] / 6);
        rhs(tn, x, k1, &e1, &e2, &u);
    }
}

void run_many(const double *x0s, long n_runs, long n_steps, double h, double *out) {
    for (long r = 0; r < n_runs; r++) run(x0s + 4 * r, n_steps, h, out + 7 * r);
}
"""


def compiled():
    tmp = Path(tempfile.mkdtemp())
    (tmp / "loop.c").write_text(C_SOURCE)
    subprocess.run(
        ["gcc", "-O2", "-shared", "-fPIC", "-o", str(tmp / "loop.so"), str(tmp / "loop.c"), "-lm"],
        check=True,
    )
    lib = ctypes.CDLL(str(tmp / "loop.so"))
    lib.run_many.argtypes = [
        ctypes.c_void_p,
        ctypes.c_long,
        ctypes.c_long,
        ctypes.c_double,
        ctypes.c_void_p,
    ]
    return lib


def main(n):
    warnings.simplefilter("ignore", rovctl.TheoremConditionWarning)
    lib = compiled()
    rng = np.random.default_rng(0)
    theta = rng.uniform(-6.0, 6.0, n)
    q = rng.uniform(-6.0, 6.0, n)
    X0 = np.ascontiguousarray(np.column_stack([theta, q, np.zeros(n), np.zeros(n)]))
    steps = round(T_FINAL / DT)
    best_c, best_b = float("inf"), float("inf")
    for _ in range(2):
        out = np.empty((n, 7))
        t0 = time.perf_counter()
        lib.run_many(X0.ctypes.data, n, steps, DT, out.ctypes.data)
        best_c = min(best_c, time.perf_counter() - t0)
        t0 = time.perf_counter()
        res = rovctl.simulate_batch(
            thesis_loop("ntsmc1"),
            T_FINAL,
            x0={"plant_theta": theta, "plant_q": q},
            dt=DT,
            metrics_only=True,
        )
        best_b = min(best_b, time.perf_counter() - t0)
    agree = float(np.max(np.abs(out[:, 0] - res.metrics["IAE_e1"]) / np.abs(out[:, 0])))
    ratio = (best_b / n) / (best_c / n)
    print(f"NTSMC1 thesis loop, {n} runs, {T_FINAL:g} s at dt = {DT:g}, RK4")
    print(f"compiled C RK4 (gcc -O2), run after run: {1e3 * best_c / n:8.2f} ms/run")
    print(f"rovctl.simulate_batch, metrics only:     {1e3 * best_b / n:8.2f} ms/run")
    verdict = "met" if ratio <= 1.2 else "NOT met"
    print(f"ratio batch / compiled = {ratio:.2f} (target <= 1.2): {verdict}")
    print(f"IAE_e1 of C vs batch: largest relative difference {agree:.1e}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1000)
