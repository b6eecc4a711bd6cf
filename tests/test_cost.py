"""The cost of a job before it runs: estimate, limit, refusal (rovctl.engine.cost).

The refusal logic is checked with a clock that makes every timed step last exactly 1 s,
so each estimate is known by hand: 1 s x (n_points - 1) steps x rounds. The real clock
is used only where the estimate is days against a limit of an hour.
"""

import concurrent.futures
import itertools
import json
import math
import os
import warnings

import numpy as np
import pytest

import rovctl
from rovctl.blocks import thesis_loop
from rovctl.cli import build_parser, main
from rovctl.engine import cost
from rovctl.engine.pools import worker_count

with warnings.catch_warnings():
    warnings.simplefilter("ignore", rovctl.TheoremConditionWarning)
    LOOP = thesis_loop("ntsmc1")

SHORT = {"t_final": 0.5, "dt": 1e-2}  # 51 grid points: 50 steps
LIMIT = f"{cost.MAX_ESTIMATED_SECONDS:g}"
TUNE = {"scenarios": 2, "generations": 1, "popsize": 5, **SHORT}  # 5 x 2 runs a batch


@pytest.fixture
def one_second_steps(monkeypatch):
    """Each guard reads the clock twice (its first lap outlasts PILOT_SECONDS): 1 s a step."""
    ticks = itertools.count()
    monkeypatch.setattr(cost, "perf_counter", lambda: float(next(ticks) * cost.PILOT_STEPS))


@pytest.fixture
def no_clock(monkeypatch):
    """Fail on any timing: no pilot may run."""

    def clock():
        raise AssertionError("a pilot ran")

    monkeypatch.setattr(cost, "perf_counter", clock)


@pytest.fixture
def never_short(monkeypatch):
    monkeypatch.setattr(cost, "obviously_short", lambda *args: False)


def test_a_batch_of_days_is_refused_before_it_runs():
    # 1e10 steps: the call returns only because it stops after its first steps.
    with pytest.raises(ValueError) as exc:
        rovctl.simulate_batch(LOOP, 1e7, metrics_only=True)
    msg = str(exc.value)
    for needle in ("t_final = 1e+07 s", "dt = 0.001 s", "n_runs = 1", "days", LIMIT):
        assert needle in msg
    assert "max_seconds=math.inf" in msg and "--max-seconds inf" in msg


def test_the_estimate_and_the_limit_of_a_batch(one_second_steps):
    x0 = {"plant_theta": [4.0, 5.0, 6.0]}
    with pytest.raises(ValueError, match=r"n_runs = 3 runs .* about 50 s .* max_seconds = 49"):
        rovctl.simulate_batch(LOOP, x0=x0, metrics_only=True, max_seconds=49.0, **SHORT)
    limited = rovctl.simulate_batch(LOOP, x0=x0, metrics_only=True, max_seconds=50.0, **SHORT)
    free = rovctl.simulate_batch(LOOP, x0=x0, metrics_only=True, max_seconds=math.inf, **SHORT)
    for k in free.metrics:  # the guard changes nothing
        np.testing.assert_array_equal(limited.metrics[k], free.metrics[k])


def test_the_estimate_is_shown_on_the_progress_bar(one_second_steps, capsys):
    rovctl.simulate_batch(LOOP, metrics_only=True, progress=True, **SHORT)
    assert "estimate 50 s" in capsys.readouterr().err


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan])
def test_a_bad_limit_is_refused_by_every_entry_point(bad):
    calls = [
        lambda: rovctl.simulate_batch(LOOP, max_seconds=bad, **SHORT),
        lambda: rovctl.simulate(LOOP, max_seconds=bad, **SHORT),
        lambda: rovctl.sweep("ntsmc1", vary={"b": [2.0]}, max_seconds=bad, **SHORT),
        lambda: rovctl.audit("sig_half", 2, 0, max_seconds=bad, **SHORT),
        lambda: rovctl.tune("ntsmc1", {"controller.k": (0.5, 3.0)}, max_seconds=bad, **SHORT),
    ]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", rovctl.TheoremConditionWarning)
        for call in calls:
            with pytest.raises(ValueError, match=r"max_seconds \(--max-seconds .*\) must be > 0"):
                call()
    with pytest.raises(TypeError, match="max_seconds"):
        cost.check_max_seconds("1")
    assert cost.check_max_seconds(None) == cost.MAX_ESTIMATED_SECONDS


def test_simulate_estimates_from_its_steps_alone():
    # 100 steps; the one-pass path is cheaper per step than python-control's own.
    one_pass = 100 * cost.SIMULATE_STEP_SECONDS["one-pass"]
    own = 100 * cost.SIMULATE_STEP_SECONDS["python-control"]
    assert one_pass < own
    limit = 0.5 * (one_pass + own)
    with pytest.raises(ValueError, match=r"simulate: a run with t_final = 0.1 s"):
        rovctl.simulate(LOOP, 0.1, dt=1e-3, fused=False, max_seconds=limit)
    with pytest.raises(ValueError, match="max_seconds"):
        rovctl.simulate(LOOP, 0.1, dt=1e-3, max_seconds=0.99 * one_pass)
    resp = rovctl.simulate(LOOP, 0.1, dt=1e-3, max_seconds=limit)
    assert resp.time.size == 101


def test_a_sweep_counts_its_chunks_in_turn(one_second_steps, never_short, quiet):
    # 4 runs in chunks of 1, in-process: 4 batches one after the other, 50 steps each.
    kw = {"vary": {"plant_theta": [3.0, 4.0, 5.0, 6.0]}, "chunk_size": 1, **SHORT}
    with pytest.raises(
        ValueError, match=r"n_runs = 4 runs .*about 3.33 min = 200 s .*4 such batches"
    ):
        rovctl.sweep("ntsmc1", executor="serial", max_seconds=199.0, **kw)
    ran = rovctl.sweep("ntsmc1", executor="serial", max_seconds=200.0, **kw)
    assert ran.n_runs == 4 and ran.finite.all()


def test_the_pilot_changes_no_result(never_short, quiet):
    kw = {"vary": {"plant_theta": (3.0, 6.0), "b": [1.8, 2.2]}, "n_samples": 3, "seed": 4}
    kw |= {"chunk_size": 2, "executor": "serial", **SHORT}
    reads = []  # a clock that counts its reads, 1 s apart: a guard reads it twice
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(cost, "perf_counter", lambda: reads.append(1) or float(len(reads)))
        piloted = rovctl.sweep("ntsmc1", **kw)
    assert len(reads) == 2  # the pilot ran (and only it: the chunks carry no guard)
    plain = rovctl.sweep("ntsmc1", max_seconds=math.inf, **kw)
    for k in plain.inputs:
        np.testing.assert_array_equal(piloted.inputs[k], plain.inputs[k])
    for k in plain.metrics:
        np.testing.assert_array_equal(piloted.metrics[k], plain.metrics[k])


def test_the_pilot_of_a_tuning_changes_no_result(never_short, quiet, monkeypatch):
    reads = []  # a clock that counts its reads, 1 s apart: a guard reads it twice
    monkeypatch.setattr(cost, "perf_counter", lambda: reads.append(1) or float(len(reads)))
    kw = {"objective": "iae", "seed": 3, **TUNE}
    piloted = rovctl.tune("ntsmc1", {"controller.k": (0.5, 3.0)}, **kw)
    assert len(reads) == 2  # the pilot ran
    plain = rovctl.tune("ntsmc1", {"controller.k": (0.5, 3.0)}, max_seconds=math.inf, **kw)
    assert len(reads) == 2  # no limit, no bar: no pilot
    assert piloted.gains == plain.gains
    assert piloted.tuning == plain.tuning and piloted.validation == plain.validation


def test_short_jobs_run_no_pilot(no_clock, quiet):
    rovctl.sweep("ntsmc1", vary={"b": [1.8, 2.2]}, executor="serial", **SHORT)
    rovctl.tune("ntsmc1", {"controller.k": (0.5, 3.0)}, **TUNE)


def test_an_audit_counts_its_chunks(one_second_steps):
    # sig_half: 4 runs in chunks of 2 -> 2 batches of 50 steps.
    with pytest.raises(ValueError, match=r"audit: n_runs = 4 runs .*about 100 s"):
        rovctl.audit("sig_half", 4, 0, chunk_size=2, max_seconds=99.0, **SHORT)
    assert rovctl.audit("sig_half", 4, 0, chunk_size=2, max_seconds=100.0, **SHORT).n_runs == 4


def test_a_tuning_counts_every_generation_and_the_validation(one_second_steps, never_short, quiet):
    # generations + 2 batches (initial population, 1 generation, validation) of 50 steps;
    # n_runs = popsize x scenarios x 3.
    with pytest.raises(ValueError, match=r"tune: n_runs = 30 runs .*about 2.5 min = 150 s"):
        rovctl.tune("ntsmc1", {"controller.k": (0.5, 3.0)}, max_seconds=149.0, **TUNE)


def test_the_guard_laps_until_it_has_timed_long_enough(monkeypatch):
    reads = []  # 10 ms between reads: laps of 20 steps until 25 ms have passed
    monkeypatch.setattr(cost, "perf_counter", lambda: reads.append(1) or 0.01 * len(reads))
    guard = cost.CostGuard(1e9, "test")
    assert guard.watch(101, 3, 1.0, 0.01, None)
    assert [guard.lap(1), guard.lap(21), guard.lap(41), guard.lap(61)] == [21, 41, 61, -1]
    assert guard.step_seconds == pytest.approx(0.03 / 60, rel=1e-12)  # 3 laps, 60 steps
    assert guard.seconds == pytest.approx(0.03 / 60 * 100, rel=1e-12)
    short = cost.CostGuard(1e9, "test")  # a run of 30 points: timed on its one lap
    assert short.watch(30, 3, 0.29, 0.01, None)
    assert [short.lap(1), short.lap(21)] == [21, -1]
    assert short.step_seconds == pytest.approx(0.01 / 20, rel=1e-12)
    assert not cost.CostGuard(math.inf, "test").watch(101, 3, 1.0, 0.01, None)  # no use
    assert not cost.CostGuard(1e9, "test").watch(21, 3, 0.2, 0.01, None)  # too short


def test_worker_count(monkeypatch):
    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    assert worker_count("process", 4) == 2
    assert worker_count(None, 1) == 1
    assert worker_count(None, 4, default="serial") == 1
    assert worker_count("dask-local", 1) == 2
    with concurrent.futures.ThreadPoolExecutor(3) as pool:
        assert worker_count(pool, 8) == 3


def test_obviously_short_and_format():
    # 1001 points x (2 rounds x 5 ms + 10 runs x 10 us) = 10.1101 s
    assert cost.obviously_short(10.111, 1001, 10, 2)
    assert not cost.obviously_short(10.110, 1001, 10, 2)
    assert cost.format_seconds(42.0) == "42 s"
    assert cost.format_seconds(300.0) == "5 min"
    assert cost.format_seconds(3 * 86400.0) == "3 days"


def test_cli_refuses_a_long_sweep_in_one_line(capsys, quiet):
    argv = ["sweep", "ntsmc1", "--vary", "plant_theta=4,5", "--executor", "serial"]
    assert main([*argv, "--t-final", "1e7"]) == 2
    out, err = capsys.readouterr()
    assert out == "" and len(err.splitlines()) == 1
    assert err.startswith("rovctl: error: sweep:") and "--max-seconds inf" in err
    assert main([*argv, "--t-final", "0.5", "--dt", "0.01", "--max-seconds", "inf"]) == 0
    assert json.loads(capsys.readouterr().out)["n_runs"] == 2
    assert main([*argv, "--max-seconds", "0"]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "--max-seconds" in err


@pytest.mark.parametrize(
    "argv",
    [
        ["simulate", "ntsmc1"],
        ["sweep", "ntsmc1", "--vary", "b=2"],
        ["bounds", "ntsmc1"],
        ["audit", "ntsmc1", "--runs", "2"],
        ["tune", "ntsmc1", "--vary", "k=1:2"],
    ],
)
def test_every_simulating_command_takes_the_flag(argv):
    parser = build_parser()
    assert parser.parse_args(argv).max_seconds is None
    assert parser.parse_args([*argv, "--max-seconds", "5"]).max_seconds == 5.0
