"""The configurable default backend (rovctl.core.config), without loading JAX.

The suite pins the default to 'numpy' (conftest.py); tests/isolated/compiled_checks.py
checks the unpinned default, 'auto', and that it compiles. Nothing here imports JAX: the
cases without it make ``jax_available`` say no.
"""

import os
import sys
import warnings

import pytest

import rovctl
from rovctl.cli import main
from rovctl.core import BackendFallbackWarning, config
from rovctl.core.backend import JAX_EXTRA
from rovctl.engine import compiled


@pytest.fixture
def restore():
    """Put the suite's defaults back after a test that changes them."""
    with config.using_defaults():
        yield


def test_the_suite_runs_the_numpy_engine():
    assert config.defaults["backend"] == "numpy"
    assert config.resolve_backend(None) == "numpy"
    assert "jax" not in sys.modules  # nothing in the suite's workers loads it


def test_set_defaults_checks_and_reset_reads_the_environment(monkeypatch, restore):
    with pytest.raises(ValueError, match=r"backend must be one of \['numpy', 'jax', 'auto'\]"):
        rovctl.set_defaults(backend="gpu")
    rovctl.set_defaults(backend="auto")
    assert rovctl.config.defaults["backend"] == "auto"
    monkeypatch.delenv(config.BACKEND_ENV)
    config.reset_defaults()
    assert config.defaults["backend"] == "auto"  # the built-in default
    monkeypatch.setenv(config.BACKEND_ENV, "numpy")
    config.reset_defaults()
    assert config.default_backend() == "numpy"


def test_a_bad_environment_value_is_refused_when_used(monkeypatch, restore, capsys):
    monkeypatch.setenv(config.BACKEND_ENV, "cuda")
    config.reset_defaults()  # no error yet: `import rovctl` must not fail on it
    with pytest.raises(ValueError, match=r"the environment variable ROVCTL_BACKEND must be"):
        rovctl.simulate_batch(rovctl.blocks.sig_half_system(), 0.1)
    assert main(["sweep", "ntsmc1", "--vary", "b=2", "--t-final", "0.1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "ROVCTL_BACKEND must be one of" in err[0], err
    with config.using_defaults(backend="numpy"):  # set_defaults wins over the environment
        assert config.resolve_backend(None) == "numpy"


def test_using_defaults_restores(restore):
    with config.using_defaults(backend="auto"):
        assert config.resolve_backend(None) == "auto"
    assert config.resolve_backend(None) == "numpy"


def test_without_jax_auto_says_so_once_per_process(monkeypatch):
    monkeypatch.setattr(compiled, "jax_available", lambda: False)
    monkeypatch.setattr(compiled, "_NO_JAX_SAID", [False])
    blk = rovctl.blocks.sig_half_system()
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        first = rovctl.simulate_batch(blk, 0.1, x0={"x": [1.0]}, backend="auto")
        second = rovctl.simulate_batch(blk, 0.1, x0={"x": [1.0]}, backend="auto")
    said = [w for w in rec if issubclass(w.category, BackendFallbackWarning)]
    assert len(said) == 1 and JAX_EXTRA in str(said[0].message), [str(w.message) for w in rec]
    # x' = -sig^(1/2)(x) from 1: sqrt(x) = 1 - t/2, so x(0.1) = 0.95^2 (the NumPy engine)
    assert abs(first.outputs[0, 0, -1] - 0.95**2) < 1e-12
    assert (first.outputs == second.outputs).all()


def test_auto_falls_back_once_per_sweep(quiet):
    from _user_systems import pendulum_loop

    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        res = rovctl.sweep(
            pendulum_loop(),
            vary={"pendulum_angle": [0.1, 0.2, 0.3]},
            t_final=0.05,
            dt=0.01,
            chunk_size=1,
            executor="serial",
            backend="auto",
        )
    said = [str(w.message) for w in rec if issubclass(w.category, BackendFallbackWarning)]
    assert len(said) == 1 and "'pendulum'" in said[0], said
    assert res.meta["backend"] == "numpy" and res.n_runs == 3


@pytest.mark.parametrize("command", ["reproduce", "simulate", "sweep", "audit", "tune"])
def test_backend_jax_without_jax_is_one_line_exit_2(monkeypatch, capsys, command):
    import rovctl.cli as cli

    monkeypatch.setattr(cli, "jax_available", lambda: False)
    rest = {
        "reproduce": ["table-5.1"],
        "simulate": ["ntsmc1"],
        "sweep": ["ntsmc1", "--vary", "b=2"],
        "audit": ["ntsmc1", "--runs", "2"],
        "tune": ["ntsmc1", "--vary", "controller.k=0.5:3"],
    }[command]
    assert main([command, *rest, "--backend", "jax"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [
        f"rovctl: error: --backend jax needs JAX, an optional extra of rovctl: {JAX_EXTRA}"
    ]


def test_backend_flag_choices(capsys):
    assert main(["sweep", "ntsmc1", "--vary", "b=2", "--backend", "gpu"]) == 2
    err = capsys.readouterr().err
    assert "--backend" in err and "'numpy', 'jax', 'auto'" in err


def test_a_compiled_sweep_builds_its_loop_once_per_worker(quiet):
    # a worker keeps the loop of a spec (its plan holds the compiled program); the NumPy
    # path builds it for each chunk as before
    from rovctl.engine import sweeps

    assert sweeps._kept_loop("ntsmc1") is sweeps._kept_loop("ntsmc1")
    assert sweeps._build_loop("ntsmc1") is not sweeps._build_loop("ntsmc1")
    loop = rovctl.blocks.sig_half_system()
    assert sweeps._kept_loop(loop) is loop


def test_the_command_lines_compilation_cache_environment():
    from rovctl.core.backend import compile_cache_environment

    env = compile_cache_environment({"XDG_CACHE_HOME": "/x/cache"})
    assert env == {
        "JAX_COMPILATION_CACHE_DIR": os.path.join("/x/cache", "rovctl", "jax"),
        "JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS": "0",
    }
    # the user's own JAX setting wins; 'off' turns the cache off
    assert compile_cache_environment({"JAX_COMPILATION_CACHE_DIR": "/mine"}) == {}
    assert compile_cache_environment({"ROVCTL_COMPILE_CACHE": "OFF"}) == {}
    got = compile_cache_environment({"ROVCTL_COMPILE_CACHE": "/d", "XDG_CACHE_HOME": "/x"})
    assert got["JAX_COMPILATION_CACHE_DIR"] == "/d"
