"""rovctl.sweep: seeded reproducibility across chunks and executors (incl. Dask), CLI."""

import csv
import io
import json
import os
import warnings
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

import rovctl
from rovctl.blocks import thesis_loop
from rovctl.cli import main

VARY = {"plant_theta": (3.0, 6.0), "plant.b": (1.6, 2.4), "k": [0.5, 1.5]}
KW = dict(vary=VARY, n_samples=6, seed=11, t_final=1.0, dt=2e-3)


def mismatch_loop():
    """A module-level loop factory: picklable by reference for process pools."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", rovctl.TheoremConditionWarning)
        return thesis_loop("ntsmc1")


def _same(a, b):
    assert list(a.inputs) == list(b.inputs) and list(a.metrics) == list(b.metrics)
    for k in a.inputs:
        np.testing.assert_array_equal(a.inputs[k], b.inputs[k], err_msg=k)
    for k in a.metrics:
        np.testing.assert_array_equal(a.metrics[k], b.metrics[k], err_msg=k)
    np.testing.assert_array_equal(a.finite, b.finite)


@pytest.fixture(scope="module")
def reference():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", rovctl.TheoremConditionWarning)
        return rovctl.sweep("ntsmc1", chunk_size=12, executor="serial", **KW)


def test_draws_are_made_up_front_and_crossed_with_the_grid(reference):
    # Rows: grid 'k' (2 values) x 6 samples; the samples are rng.uniform in vary order.
    rng = np.random.default_rng(11)
    theta = rng.uniform(3.0, 6.0, 6)
    b = rng.uniform(1.6, 2.4, 6)
    assert reference.n_runs == 12
    np.testing.assert_array_equal(reference.inputs["k"], [0.5] * 6 + [1.5] * 6)
    np.testing.assert_array_equal(reference.inputs["plant_theta"], np.tile(theta, 2))
    np.testing.assert_array_equal(reference.inputs["plant.b"], np.tile(b, 2))
    assert reference.finite.all()


def test_sweep_equals_one_batch(reference, quiet):
    res = rovctl.simulate_batch(
        thesis_loop("ntsmc1"),
        1.0,
        dt=2e-3,
        metrics_only=True,
        x0={"plant_theta": reference.inputs["plant_theta"]},
        params={"plant.b": reference.inputs["plant.b"], "k": reference.inputs["k"]},
    )
    for k, v in res.metrics.items():
        np.testing.assert_array_equal(reference.metrics[k], v, err_msg=k)


def test_same_seed_same_results_across_chunks_and_executors(reference, quiet):
    _same(reference, rovctl.sweep("ntsmc1", chunk_size=5, executor="serial", **KW))
    with ProcessPoolExecutor(max_workers=2) as pool:
        _same(reference, rovctl.sweep("ntsmc1", chunk_size=4, executor=pool, **KW))
        _same(reference, rovctl.sweep(mismatch_loop, chunk_size=7, executor=pool, **KW))
    _same(reference, rovctl.sweep("ntsmc1", chunk_size=3, **KW))  # default: process pool
    other = rovctl.sweep("ntsmc1", **{**KW, "seed": 12}, executor="serial")
    assert not np.array_equal(other.inputs["plant_theta"], reference.inputs["plant_theta"])


def test_dask_local_cluster_equals_local_result(reference, quiet):
    from distributed import Client, LocalCluster

    with (
        LocalCluster(
            n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None
        ) as cluster,
        Client(cluster) as client,
    ):
        res = rovctl.sweep("ntsmc1", chunk_size=5, executor=client.get_executor(), **KW)
    _same(reference, res)


def test_grid_only_and_tables(quiet):
    res = rovctl.sweep(
        "antsmc2",
        vary={"plant_theta": [4.0, 5.0], "r": [0.3, 0.6, 0.9]},
        t_final=0.2,
        dt=1e-2,
        executor="serial",
        settling={"e1": 0.5},
    )
    assert res.inputs["plant_theta"].tolist() == [4.0] * 3 + [5.0] * 3
    assert res.inputs["r"].tolist() == [0.3, 0.6, 0.9] * 2
    assert np.isinf(res.metrics["settle_e1"]).all()  # 0.2 s is too short to settle
    data = json.loads(res.to_json())
    assert data["n_runs"] == 6 and data["vary"]["r"] == {"grid": [0.3, 0.6, 0.9]}
    assert data["runs"][0]["settle_e1"] is None and data["runs"][0]["finite"] is True
    rows = list(csv.DictReader(io.StringIO(res.to_csv())))
    assert len(rows) == 6 and rows[0]["settle_e1"] == "inf"


def test_progress_bar(capsys, quiet):
    rovctl.sweep("ntsmc1", vary={"b": [2.0]}, t_final=0.1, dt=1e-2, executor="serial")
    assert capsys.readouterr().err == ""  # not a terminal: quiet
    rovctl.sweep(
        "ntsmc1", vary={"b": [2.0, 2.1]}, t_final=0.1, dt=1e-2, executor="serial", progress=True
    )
    assert "2/2" in capsys.readouterr().err


def test_bad_inputs(quiet):
    def bad(exc, match, spec="ntsmc1", **kw):
        args = dict(vary={"b": (1.0, 2.0)}, n_samples=2, seed=0, t_final=0.1, dt=1e-2)
        args.update(kw)
        with pytest.raises(exc, match=match):
            rovctl.sweep(spec, **args)

    bad(ValueError, "n_samples must be an integer >= 1", n_samples=0)
    bad(ValueError, r"low = 3 > high = 1", vary={"b": (3.0, 1.0)})
    bad(ValueError, "seed is required", seed=None)
    bad(ValueError, "n_samples is required", n_samples=None)
    bad(ValueError, "n_samples applies to random", vary={"b": [1.0, 2.0]})
    bad(ValueError, r"vary\['b'\]: the grid is empty", vary={"b": []}, n_samples=None)
    bad(ValueError, "'zz' is neither a state", vary={"zz": (0.0, 1.0)})
    bad(ValueError, "b must be nonzero", vary={"b": [0.0, 1.0]}, n_samples=None)
    bad(ValueError, "chunk_size must be an integer >= 1", chunk_size=0)
    bad(ValueError, "loop_spec must be a design name", spec="pid")
    bad(TypeError, "loop_spec must be", spec=42)
    bad(TypeError, "executor must be", executor=object())
    bad(TypeError, "executor must be", executor="threads")


def test_cli_sweep_json_csv_and_errors(capsys, quiet):
    args = ["sweep", "ntsmc1", "--vary", "plant_theta=4:6", "--vary", "b=1.8,2.2"]
    args += ["--runs", "2", "--seed", "3", "--t-final", "0.2", "--dt", "0.01"]
    assert main([*args, "--executor", "serial", "--chunk-size", "3"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data) == {"loop", "t_final", "dt", "solver", "seed", "vary", "n_runs", "runs"} | {
        "backend",
        "pool_restarts",
        "retried_chunks",
        "resumed_chunks",
    }
    assert data["backend"] == "numpy"  # the suite pins the default backend (conftest.py)
    assert data["pool_restarts"] == 0 and data["retried_chunks"] == 0
    assert data["resumed_chunks"] == 0
    assert data["n_runs"] == 4 and data["vary"]["plant_theta"] == {"uniform": [4.0, 6.0]}
    run = data["runs"][0]
    assert list(run)[:3] == ["run", "plant_theta", "b"]
    assert {"IAE_e1", "ITAE_e2", "ISV", "total_variation_rate", "finite"} <= set(run)
    assert all(4.0 <= r["plant_theta"] <= 6.0 for r in data["runs"])
    assert main([*args, "--executor", "serial", "--format", "csv"]) == 0
    rows = list(csv.reader(io.StringIO(capsys.readouterr().out)))
    assert rows[0][:3] == ["run", "plant_theta", "b"] and len(rows) == 5
    for argv, msg in [
        (["sweep", "ntsmc1", "--vary", "b=3:1", "--runs", "2", "--seed", "1"], "low = 3"),
        (["sweep", "ntsmc1", "--vary", "b", "--runs", "2"], "--vary must look like"),
        (["sweep", "ntsmc1", "--vary", "b=1:2", "--runs", "0", "--seed", "1"], "--runs must"),
        (["sweep", "ntsmc1", "--vary", "b=1:x", "--runs", "2", "--seed", "1"], "numbers"),
        (["sweep", "ntsmc1", "--vary", "b=1,2", "--executor", "threads"], "invalid choice"),
    ]:
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.startswith("rovctl: error:") and msg in err and err.count("\n") == 1


def test_a_killed_worker_loses_no_rows(tmp_path, monkeypatch, quiet):
    # a real SIGKILL of a pool worker: its chunks run again on a fresh pool, and the rows
    # equal a serial sweep's, bit for bit
    from _user_systems import loop_that_kills_its_first_worker

    monkeypatch.setenv("ROVCTL_TEST_KILL_MARKER", str(tmp_path / "killed"))
    monkeypatch.setenv("ROVCTL_TEST_MAIN_PID", str(os.getpid()))
    kw = dict(vary={"plant.b": [1.8, 2.0, 2.2, 2.4]}, t_final=0.2, dt=1e-2, chunk_size=1)
    pooled = rovctl.sweep(loop_that_kills_its_first_worker, executor="process", **kw)
    assert (tmp_path / "killed").exists()
    assert pooled.meta["pool_restarts"] == 1 and pooled.meta["retried_chunks"] >= 1
    serial = rovctl.sweep(rovctl.blocks.thesis_loop("ntsmc1"), executor="serial", **kw)
    assert serial.meta["pool_restarts"] == 0
    for key, col in serial.metrics.items():
        np.testing.assert_array_equal(pooled.metrics[key], col)


def test_a_pool_that_keeps_losing_workers_is_an_infrastructure_error(tmp_path, monkeypatch):
    from _user_systems import loop_that_kills_its_first_worker

    from rovctl.cli import is_user_error
    from rovctl.engine.pools import MAX_POOL_RESTARTS, WorkerLostError

    monkeypatch.setenv("ROVCTL_TEST_KILL_MARKER", str(tmp_path / "killed"))
    monkeypatch.setenv("ROVCTL_TEST_KILL_ALWAYS", "1")
    monkeypatch.setenv("ROVCTL_TEST_MAIN_PID", str(os.getpid()))
    kw = dict(vary={"plant.b": [1.8, 2.0]}, t_final=0.1, dt=1e-2, chunk_size=1)
    with pytest.raises(WorkerLostError, match="lost a worker") as info:
        rovctl.sweep(loop_that_kills_its_first_worker, executor="process", **kw)
    assert info.value.restarts == MAX_POOL_RESTARTS
    assert not is_user_error(info.value)  # the CLI: exit 1, not the usage exit 2
