"""The command line: JSON/CSV schemas, one-line errors with exit code 2."""

import csv
import io
import json
import subprocess
import sys

import pytest

import rovctl
from rovctl.cli import main
from rovctl.studies import table_5_1


def test_reproduce_table_json(capsys, tmp_path, monkeypatch, table_run):
    # The CLI formats what rovctl.studies.reproduce_table_5_1 returns; reuse the session's
    # run of it (tests/test_loops.py checks the same numbers) instead of a second run.
    import rovctl.studies.thesis as th

    monkeypatch.setattr(th, "reproduce_table_5_1", lambda *a, **k: table_run)
    assert main(["reproduce", "table-5.1", "--format", "json", "--plots", str(tmp_path)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert list(data) == ["NTSMC1", "NTSMC2", "ANTSMC1", "ANTSMC2"]
    thesis = table_5_1()
    for design, row in data.items():
        assert set(row) == {"IAE_e1", "IAE_e2", "ITAE_e1", "ITAE_e2", "ISV"}
        for k, v in row.items():
            assert abs(v - thesis[design][k]) <= 1e-2 * abs(thesis[design][k])
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == [f"figure_5_{i}.png" for i in range(1, 6)]
    assert all((tmp_path / n).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for n in names)


def test_simulate_csv(capsys):
    assert main(["simulate", "ntsmc1", "--t-final", "0.01"]) == 0
    rows = list(csv.reader(io.StringIO(capsys.readouterr().out)))
    assert rows[0] == ["t", "theta", "q", "e1", "e2", "u", "s"]
    assert len(rows) == 12  # header + 11 samples on 0, 0.001, ..., 0.01
    first = [float(v) for v in rows[1]]
    # t = 0: theta = 5, q = -2, e1 = 5 - 1 = 4, e2 = -2 - 2 = -4, s = 0 (on the surface)
    assert first[:5] == [0.0, 5.0, -2.0, 4.0, -4.0] and first[6] == 0.0


def test_simulate_json_and_params(capsys):
    assert (
        main(
            [
                "simulate",
                "ANTSMC2",
                "--format",
                "json",
                "--t-final",
                "0.002",
                "--param",
                "b=2.5",
                "--x0",
                "1,0",
            ]
        )
        == 0
    )
    data = json.loads(capsys.readouterr().out)
    assert list(data) == ["t", "theta", "q", "e1", "e2", "u", "s"]
    assert data["theta"][0] == 1.0 and len(data["t"]) == 3


@pytest.mark.parametrize(
    "argv,needle",
    [
        (["simulate", "pid"], "invalid choice"),
        (["simulate", "ntsmc1", "--dt", "0"], "dt must be > 0"),
        (["simulate", "ntsmc1", "--dt", "5", "--t-final", "1"], "dt must lie in"),
        (["simulate", "ntsmc1", "--param", "beta=1.5"], "beta must lie in"),
        (["simulate", "ntsmc1", "--param", "nope=1"], "unknown parameter"),
        (["simulate", "ntsmc1", "--param", "k"], "NAME=VALUE"),
        (["simulate", "ntsmc1", "--solver", "rk45"], "solver must be one of"),
        (["simulate", "ntsmc1", "--x0", "1"], "--x0 must give 2 values"),
        (["simulate", "ntsmc1", "--t-final", "nan"], "t_final"),
        (["reproduce", "table-9"], "invalid choice"),
        (["tune", "ntsmc1", "--vary", "controller.k=a:b"], "--vary controller.k: LOW and HIGH"),
        (["tune", "ntsmc1", "--vary", "controller.k=1:5", "--mismatch", "1.5"], "--mismatch"),
        (["audit", "ntsmc1", "--runs", "2", "--seed", "0", "--range", "plant_q=x:1"], "--range"),
        (["sweep", "ntsmc1", "--vary", "controller.k=1:b"], "LOW and HIGH must be numbers"),
    ],
)
def test_bad_input_one_line_exit_2(capsys, argv, needle):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0] and err[0].startswith("rovctl: error:")


def test_console_entry_point_exit_code():
    proc = subprocess.run(
        [sys.executable, "-m", "rovctl.cli", "simulate", "ntsmc1", "--dt", "-1"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and len(proc.stderr.strip().splitlines()) == 1


def _broken_reproduce(*args, **kwargs):
    # an internal failure: a bug inside the library, not the input's fault
    return {}["missing"]


def test_internal_error_exit_1_with_a_hint(capsys, monkeypatch):
    import rovctl.studies.thesis as th

    monkeypatch.setattr(th, "reproduce_table_5_1", _broken_reproduce)
    monkeypatch.delenv("ROVCTL_DEBUG", raising=False)
    assert main(["reproduce", "table-5.1"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err[0] == "rovctl: internal error: KeyError: 'missing'"
    assert "--debug" in err[1] and "report" in err[1] and len(err) == 2
    assert "Traceback" not in "\n".join(err)


@pytest.mark.parametrize("how", ["flag", "env"])
def test_debug_shows_the_traceback(capsys, monkeypatch, how):
    import rovctl.studies.thesis as th

    monkeypatch.setattr(th, "reproduce_table_5_1", _broken_reproduce)
    if how == "env":
        monkeypatch.setenv("ROVCTL_DEBUG", "1")
        argv = ["reproduce", "table-5.1"]
    else:
        monkeypatch.delenv("ROVCTL_DEBUG", raising=False)
        argv = ["--debug", "reproduce", "table-5.1"]
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert "Traceback (most recent call last)" in err and "_broken_reproduce" in err
    assert err.strip().splitlines()[-1] == "rovctl: internal error: KeyError: 'missing'"


def test_a_value_error_from_inside_numpy_is_internal():
    import numpy as np

    from rovctl.cli import is_user_error

    try:
        np.zeros(2).reshape(3)
    except ValueError as exc:
        assert not is_user_error(exc)
    try:
        rovctl.simulate(rovctl.thesis_observer(*rovctl.blocks.rov_pitch_model(), 1), -1.0)
    except ValueError as exc:
        assert is_user_error(exc)
    else:  # pragma: no cover
        raise AssertionError("a negative horizon must be refused")


def test_param_takes_a_fraction(capsys):
    # --param alpha2=1/3 is the exponent 1/3 exactly as float division gives it
    argv = ["bounds", "ntsmc1", "--format", "json", "--t-final", "0.5", "--dt", "0.01"]
    assert main([*argv, "--param", "alpha2=1/3"]) == 0
    got = json.loads(capsys.readouterr().out)
    assert got["params"]["alpha2"] == 1 / 3
    assert main([*argv, "--param", "alpha2=1/0"]) == 2
    assert "fraction P/Q" in capsys.readouterr().err


def test_a_call_of_main_leaves_the_environment_alone(capsys, monkeypatch):
    # the compile cache is the rovctl process's own (rovctl.cli.run, the console script):
    # main(argv) from a user's program (or this test process) must not set JAX's cache
    # variables for everything run after it; run() sets them
    import os

    import rovctl.cli as cli
    from rovctl.core.backend import compile_cache_environment

    # as before JAX is imported (the command below imports nothing of it, so no second
    # copy of JAX is made while it is out of sys.modules), and as if JAX were installed
    monkeypatch.delitem(sys.modules, "jax", raising=False)
    monkeypatch.setattr(cli, "jax_available", lambda: True)
    keys = set(compile_cache_environment({"XDG_CACHE_HOME": "/x"}))  # what it would set
    assert keys
    for key in keys | {"ROVCTL_COMPILE_CACHE"}:
        monkeypatch.delenv(key, raising=False)
    # the unpinned default, as a user has it (the suite pins 'numpy', conftest.py)
    monkeypatch.setenv(rovctl.config.BACKEND_ENV, "auto")
    monkeypatch.setitem(rovctl.config.defaults, "backend", "auto")
    assert main(["designs"]) == 0  # its default backend is 'auto'
    assert "jax" not in sys.modules
    assert not keys & set(os.environ)
    # the console script's entry sets them (monkeypatch restores the environment)
    monkeypatch.setattr(sys, "argv", ["rovctl", "designs"])
    with pytest.raises(SystemExit) as done:
        cli.run()
    assert done.value.code == 0
    assert keys <= set(os.environ)
    assert "jax" not in sys.modules
