import os
import warnings

import pytest

import rovctl

# tests/isolated/ loads JAX: it runs in an interpreter of its own (tests/test_compiled.py),
# never in the suite's workers, which fork process pools (and collect every module for
# doctests).
collect_ignore = [] if os.environ.get("ROVCTL_ISOLATED") == "1" else ["isolated"]

if os.environ.get("ROVCTL_ISOLATED") != "1":
    # The suite's workers run the NumPy engine: JAX must not load in them (they fork
    # process pools) and compiling every loop would overrun the suite's time budget. The
    # default backend is pinned through the same mechanism users have (the environment
    # variable reaches the CLI's and the examples' subprocesses too); tests/isolated/
    # checks 'auto', the unpinned default, in an interpreter of its own.
    os.environ[rovctl.config.BACKEND_ENV] = "numpy"
    rovctl.set_defaults(backend="numpy")


def pytest_collection_modifyitems(config, items):
    """Group the tests for pytest-xdist's ``--dist loadgroup`` (pyproject.toml).

    Each file stays on one worker, so its module-scoped fixtures are computed once, and
    every test that takes the session-scoped :func:`table_run` joins one group, so that
    the Table 5.1 reproduction (four 20 s runs) is computed once, not once per worker.
    """
    for item in items:
        uses_table = "table_run" in getattr(item, "fixturenames", ())
        group = "table_run" if uses_table else item.nodeid.split("::", 1)[0]
        if group in SPLIT_FILES:  # no shared fixtures: each test is a group of its own
            group = item.nodeid
        item.add_marker(pytest.mark.xdist_group(group))
    # The longest groups start first, longest first (xdist hands them out in this order):
    # a long one started last would leave the other worker idle at the end.
    rank = {f: i for i, f in enumerate(LONG_FIRST)}
    items.sort(key=lambda it: rank.get(it.nodeid.split("::", 1)[0], len(LONG_FIRST)))


SPLIT_FILES = ("tests/test_compiled.py",)
"""Files whose tests share no module fixtures: spread over both workers."""

LONG_FIRST = (
    "tests/test_compiled.py",
    "tests/test_cli.py",
    "tests/test_loops.py",
    "tests/test_audit.py",
    "tests/test_observers.py",
    "tests/test_fixed_time.py",
    "tests/test_user_loops.py",
    "tests/test_errors.py",
    "tests/test_convergence_noise.py",
)
"""Files of 15 s and more (``--durations``, 2026-12-22), scheduled first, longest first."""


@pytest.fixture(scope="session")
def table_run():
    """One run of the Table 5.1 reproduction (four 20 s simulations), shared by tests."""
    from rovctl.studies import reproduce_table_5_1

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", rovctl.TheoremConditionWarning)
        return reproduce_table_5_1()


@pytest.fixture
def quiet():
    """Silence the theorem-condition warnings the thesis's own values raise."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", rovctl.TheoremConditionWarning)
        yield
