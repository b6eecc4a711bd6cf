"""The compiled engine's checks, run in an interpreter of their own.

JAX starts threads when it loads, and a process with threads must not fork (JAX warns
that the child can deadlock). The suite's workers fork process pools (sweeps, tunings,
the worker-kill tests), so the checks that load JAX, ``tests/isolated/compiled_checks.py``
(the compiled engine against the NumPy engine to 1e-9 on every design's loop, the
observers, a user's block, every solver, non-finite runs, the digital study's sampled
loops and one with every hardware block, callable inputs, blocks of time alone tabulated
on the host, rates, the refusals), ``tests/isolated/compiled_kernel_checks.py`` (the
vehicle's blocks, the vectorised sin, cos and log, a GPU) and
``tests/isolated/backend_checks.py`` (the default backend 'auto', ``simulate`` compiled,
the cost guard on the compiled path), run here in fresh ``python -m pytest`` processes
instead, one per file (each its own xdist group, so they spread over both workers), each
exiting when its checks are done.
"""

import os
import pathlib
import subprocess
import sys

import pytest

HERE = pathlib.Path(__file__).parent
CHECKS = ("compiled_checks.py", "compiled_kernel_checks.py", "backend_checks.py")
"""The files of tests/isolated/ (the default backend is not pinned there: 'auto')."""


@pytest.mark.parametrize("checks", CHECKS)
def test_compiled_engine_checks_pass_in_their_own_interpreter(checks):
    env = {
        **{k: v for k, v in os.environ.items() if k != "ROVCTL_BACKEND"},  # 'auto' there
        "ROVCTL_ISOLATED": "1",
        "PYTHONPATH": os.pathsep.join([str(HERE), *sys.path]),
    }
    cmd = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-n", "0"]
    run = subprocess.run(
        [*cmd, "-o", "addopts=", str(HERE / "isolated" / checks)],
        cwd=HERE.parent,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert run.returncode == 0, run.stdout[-6000:] + run.stderr[-3000:]
    assert " passed" in run.stdout and " failed" not in run.stdout, run.stdout[-2000:]
