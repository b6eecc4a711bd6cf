"""No lost work: long jobs journal their chunks as they finish and resume from the journal.

The kill tests SIGKILL a real ``rovctl`` process once its journal holds a chunk, resume
with ``--resume`` and compare with an uninterrupted run: equal JSON, which prints every
float with its shortest round-trip repr, so equal text means equal bits.
"""

import json
import os
import pathlib
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import rovctl
from rovctl.cli import main
from rovctl.core.journal import decode, encode, open_journal, read_journal

ROOT = str(pathlib.Path(rovctl.__file__).parent.parent)
SMALL = ["--t-final", "0.5", "--dt", "0.01", "--quiet"]
SWEEP = ["sweep", "ntsmc1", "--vary", "plant_theta=4:6", "--runs", "24", "--seed", "3"]
SWEEP += [*SMALL, "--executor", "serial"]
AUDIT = ["audit", "ntsmc1", "--runs", "16", "--seed", "1", *SMALL, "--format", "json"]
TUNE = ["tune", "ntsmc1", "--vary", "controller.k=0.5:3", "--vary", "controller.eta1=0.05:1"]
TUNE += ["--objective", "iae", "--scenarios", "2", "--generations", "6", "--popsize", "5"]
TUNE += [*SMALL, "--executor", "serial", "--format", "json"]
ACCOUNTING = {"resumed_chunks", "resumed_members", "elapsed_s"}  # how, not what, was run


def _run_cli(argv, capsys) -> dict:
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def _without(data, keys=ACCOUNTING):
    if isinstance(data, dict):
        return {k: _without(v, keys) for k, v in data.items() if k not in keys}
    if isinstance(data, list):
        return [_without(v, keys) for v in data]
    return data


def _kill_after_first_record(argv, path, timeout=120.0) -> int:
    """Run ``rovctl argv`` in a subprocess, SIGKILL it once `path` holds a record."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([ROOT, os.environ.get("PYTHONPATH", "")]))
    proc = subprocess.Popen(
        [sys.executable, "-m", "rovctl.cli", *argv],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    deadline = time.monotonic() + timeout
    try:
        # a header and one record: two newlines
        while not path.exists() or path.read_bytes().count(b"\n") < 2:
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() < deadline, "no record written in time"
            time.sleep(0.002)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == -signal.SIGKILL  # killed, not finished
    return len(read_journal(path)[1])


def test_a_killed_sweep_resumes_bit_identical(tmp_path, capsys, quiet):
    path = tmp_path / "sweep.jsonl"
    argv = [*SWEEP, "--chunk-size", "2", "--out", str(path)]  # 12 chunks
    kept = _kill_after_first_record(argv, path)
    assert 1 <= kept < 12  # some chunks were written, not all
    resumed = _run_cli([*argv, "--resume"], capsys)
    assert resumed["resumed_chunks"] == kept  # every chunk in the file was used
    # the reference: uninterrupted, in one batch (the numbers do not depend on chunking)
    whole = _run_cli([*SWEEP, "--chunk-size", "24"], capsys)
    assert whole["resumed_chunks"] == 0
    assert _without(resumed) == _without(whole)
    assert len(read_journal(path)[1]) == 12  # the journal is complete now
    again = _run_cli([*argv, "--resume"], capsys)
    assert again["resumed_chunks"] == 12 and _without(again) == _without(whole)


def test_a_killed_audit_resumes_bit_identical(tmp_path, capsys, quiet):
    path = tmp_path / "audit.jsonl"
    argv = [*AUDIT, "--chunk-size", "2", "--out", str(path)]  # 8 chunks
    kept = _kill_after_first_record(argv, path)
    assert 1 <= kept < 8
    resumed = _run_cli([*argv, "--resume"], capsys)
    assert resumed["summary"]["resumed_chunks"] == kept
    whole = _run_cli([*AUDIT, "--chunk-size", "16"], capsys)
    assert _without(resumed) == _without(whole)
    assert [r["run"] for r in resumed["runs"]] == list(range(16))


def test_a_killed_tuning_resumes_bit_identical(tmp_path, capsys):
    path = tmp_path / "tune.jsonl"
    kept = _kill_after_first_record([*TUNE, "--out", str(path)], path)
    header, records = read_journal(path)
    assert header["kind"] == "tune" and len(records) == kept >= 1
    members = sum(len(r["members"]) for r in records)
    resumed = _run_cli([*TUNE, "--out", str(path), "--resume"], capsys)
    assert resumed["meta"]["resumed_members"] == members
    whole = _run_cli(TUNE, capsys)
    assert len(whole["history"]) > kept  # the kill came before the end of the search
    assert _without(resumed) == _without(whole)  # gains, criteria, history, n_runs
    assert resumed["n_runs"] == whole["n_runs"]  # replayed members count as run once


# --- the journal's rules, on the library --------------------------------------------------


KW = dict(t_final=0.5, dt=1e-2, progress=False)
SWEEP_KW = dict(vary={"plant_theta": (4.0, 6.0)}, n_samples=6, seed=3, chunk_size=2, **KW)
SWEEP_KW["executor"] = "serial"
TUNE_KW = dict(objective="iae", scenarios=2, generations=2, popsize=5, seed=0, **KW)


def _columns_equal(a, b) -> bool:
    ca, cb = a.table(), b.table()
    return list(ca) == list(cb) and all(
        np.asarray(ca[k]).tobytes() == np.asarray(cb[k]).tobytes() for k in ca
    )


def test_values_come_back_bit_for_bit():
    x = np.array([0.1, -0.0, np.inf, -np.inf, np.nan, 5e-324, 1.7976931348623157e308])
    value = {
        "f": x,
        "i": np.arange(3, dtype=np.int32).reshape(3, 1),
        "b": np.array([True, False]),
        "s": np.float32(0.1),
        "t": (1, 2.5, None),
        "l": [float("inf"), -0.0, "text", {"n": np.bool_(True)}],
    }
    back = decode(json.loads(json.dumps(encode(value))))
    assert back["f"].tobytes() == x.tobytes() and back["f"].dtype == x.dtype
    assert back["i"].dtype == np.int32 and back["i"].shape == (3, 1)
    assert back["b"].tolist() == [True, False]
    assert type(back["s"]) is np.float32 and back["s"] == np.float32(0.1)
    assert back["t"] == (1, 2.5, None)
    assert back["l"][0] == np.inf and str(back["l"][1]) == "-0.0" and back["l"][2] == "text"
    with pytest.raises(TypeError, match="cannot be recorded"):
        encode({"x": object()})


def test_a_torn_last_record_is_dropped_and_run_again(tmp_path, quiet, monkeypatch):
    path = tmp_path / "s.jsonl"
    whole = rovctl.sweep("ntsmc1", out=path, **SWEEP_KW)
    data = path.read_bytes()
    assert data.count(b"\n") == 4  # header and 3 chunks
    path.write_bytes(data[:-25])  # killed while writing the last record
    assert len(read_journal(path)[1]) == 2
    again = rovctl.sweep("ntsmc1", out=path, resume=True, **SWEEP_KW)
    assert again.meta["resumed_chunks"] == 2 and _columns_equal(again, whole)
    assert path.read_bytes() == data  # the torn bytes cut off, the chunk written again
    # a complete last line whose checksum fails is torn too; an earlier one is damage
    lines = data.split(b"\n")
    lines[3] = lines[3][:-3] + b"AAA"
    path.write_bytes(b"\n".join(lines))
    assert len(read_journal(path)[1]) == 2
    lines[2] = lines[2][:-3] + b"AAA"
    path.write_bytes(b"\n".join(lines))
    with pytest.raises(ValueError, match=r"out .*line 3 is damaged .* not the last"):
        rovctl.sweep("ntsmc1", out=path, resume=True, **SWEEP_KW)
    # a journal a running job holds is refused
    path.write_bytes(data)
    header, _ = read_journal(path)
    with open_journal(path, resume=True, kind="sweep", fingerprint=header["fingerprint"]):
        with pytest.raises(ValueError, match="being written by another running job"):
            rovctl.sweep("ntsmc1", out=path, resume=True, **SWEEP_KW)
    assert rovctl.sweep("ntsmc1", out=path, resume=True, **SWEEP_KW).meta["resumed_chunks"] == 3


def test_a_complete_journal_is_read_back_without_running(tmp_path, quiet, monkeypatch):
    import rovctl.engine.sweeps as sweeps
    import rovctl.studies.audits.compare as compare
    import rovctl.studies.tuning.evaluator as evaluator

    s_path, a_path, t_path = tmp_path / "s", tmp_path / "a", tmp_path / "t"
    sw = rovctl.sweep("ntsmc1", out=s_path, **SWEEP_KW)
    au = rovctl.audit("ntsmc1", 4, 2, chunk_size=3, out=a_path, **KW)
    tu = rovctl.tune("ntsmc1", {"controller.k": (0.5, 3.0)}, out=t_path, **TUNE_KW)

    def no_runs(*args, **kwargs):
        raise AssertionError("simulated again")

    for module, name in [
        (sweeps, "_run_chunk"),
        (compare, "simulate_chunk"),
        (evaluator, "_run_part"),
        (evaluator, "_initial_part"),
    ]:
        monkeypatch.setattr(module, name, no_runs)
    sw2 = rovctl.sweep("ntsmc1", out=s_path, resume=True, **SWEEP_KW)
    assert sw2.meta["resumed_chunks"] == 3 and _columns_equal(sw2, sw)
    au2 = rovctl.audit("ntsmc1", 4, 2, chunk_size=3, out=a_path, resume=True, **KW)
    assert au2.summary["resumed_chunks"] == 2
    assert _without(au2.as_dict()) == _without(au.as_dict())
    assert au2.envelopes.tobytes() == au.envelopes.tobytes()
    tu2 = rovctl.tune("ntsmc1", {"controller.k": (0.5, 3.0)}, out=t_path, resume=True, **TUNE_KW)
    assert tu2.meta["resumed_members"] == tu.n_runs // 2  # members x 2 scenarios
    assert _without(tu2.as_dict()) == _without(tu.as_dict())


def test_another_jobs_journal_is_refused_naming_what_differs(tmp_path, quiet):
    path = tmp_path / "s.jsonl"
    rovctl.sweep("ntsmc1", out=path, **SWEEP_KW)
    before = path.read_bytes()
    for change, needle in [
        ({"t_final": 0.4}, "t_final is 0.5 in the file, 0.4 now"),
        ({"seed": 4}, "seed is 3 in the file, 4 now"),
        ({"chunk_size": 3}, "chunk_size is 2 in the file, 3 now"),
    ]:
        with pytest.raises(ValueError, match=r"^resume=True: out .*" + needle):
            rovctl.sweep("ntsmc1", out=path, resume=True, **(SWEEP_KW | change))
    k2 = rovctl.blocks.thesis_loop("ntsmc1", k=2.0)
    with pytest.raises(ValueError, match=r"loop\.params\.controller\.k is 1\.0 in the file, 2\.0"):
        rovctl.sweep(k2, out=path, resume=True, **SWEEP_KW)
    with pytest.raises(ValueError, match="journals the job 'sweep', not 'audit'"):
        rovctl.audit("ntsmc1", 4, 2, out=path, resume=True, **KW)
    t_path = tmp_path / "t.jsonl"
    rovctl.tune("ntsmc1", {"controller.k": (0.5, 3.0)}, out=t_path, **TUNE_KW)
    with pytest.raises(ValueError, match=r"search\.popsize is 5 in the file, 6 now"):
        rovctl.tune(
            "ntsmc1",
            {"controller.k": (0.5, 3.0)},
            out=t_path,
            resume=True,
            **TUNE_KW | {"popsize": 6},
        )
    assert path.read_bytes() == before  # a refused journal is left as it was


def test_an_existing_file_is_never_overwritten(tmp_path, quiet, capsys):
    path = tmp_path / "results.jsonl"
    path.write_bytes(b"a user's own file\n")
    with pytest.raises(ValueError, match=r"^out .* exists; pass resume=True .* remove it"):
        rovctl.sweep("ntsmc1", out=path, **SWEEP_KW)
    with pytest.raises(ValueError, match=r"out .* exists; pass resume=True"):
        rovctl.audit("ntsmc1", 4, 2, out=path, **KW)
    with pytest.raises(ValueError, match=r"out .* exists; pass resume=True"):
        rovctl.tune("ntsmc1", {"controller.k": (0.5, 3.0)}, out=path, **TUNE_KW)
    with pytest.raises(ValueError, match="is not a rovctl journal"):
        rovctl.sweep("ntsmc1", out=path, resume=True, **SWEEP_KW)
    assert path.read_bytes() == b"a user's own file\n"
    argv = [*SWEEP, "--out", str(path)]
    for extra, needle in [
        ([], "--out '" + str(path) + "' exists; pass --resume to continue"),
        (["--resume"], "is not a rovctl journal; rovctl does not overwrite it"),
    ]:
        assert main([*argv, *extra]) == 2
        err = capsys.readouterr().err
        assert err.startswith("rovctl: error: ") and needle in err and err.count("\n") == 1
    assert main([*SWEEP, "--resume"]) == 2
    assert "--resume needs --out" in capsys.readouterr().err
    assert main([*AUDIT, "--chunk-size", "0"]) == 2
    assert "--chunk-size must be an integer >= 1" in capsys.readouterr().err
    with pytest.raises(ValueError, match="resume=True needs out"):
        rovctl.sweep("ntsmc1", resume=True, **SWEEP_KW)
    with pytest.raises(TypeError, match="resume must be True or False"):
        rovctl.sweep("ntsmc1", out=tmp_path / "new", resume="yes", **SWEEP_KW)
    assert not (tmp_path / "new").exists()


def test_resume_without_a_file_starts_one_and_a_failed_start_leaves_none(tmp_path, quiet):
    path = tmp_path / "new.jsonl"
    res = rovctl.sweep("ntsmc1", out=path, resume=True, **SWEEP_KW)
    assert res.meta["resumed_chunks"] == 0 and len(read_journal(path)[1]) == 3
    bad = tmp_path / "bad.jsonl"
    with pytest.raises(TypeError, match="cannot be sent to a process pool"):
        rovctl.sweep(
            lambda: rovctl.blocks.thesis_loop("ntsmc1"),
            out=bad,
            **(SWEEP_KW | {"executor": "process"}),
        )
    assert not bad.exists()


def test_a_killed_pool_worker_of_a_tuning_is_replaced(tmp_path, monkeypatch):
    # the sweep's retry rule, in tune: a real SIGKILL of a worker, the same result
    from _user_systems import loop_whose_first_worker_run_kills_it

    monkeypatch.setenv("ROVCTL_TEST_KILL_MARKER", str(tmp_path / "killed"))
    monkeypatch.setenv("ROVCTL_TEST_MAIN_PID", str(os.getpid()))
    args = (loop_whose_first_worker_run_kills_it, {"controller.k": (0.5, 3.0)})
    path = tmp_path / "t.jsonl"
    pooled = rovctl.tune(*args, executor="process", parts=2, out=path, **TUNE_KW)
    assert (tmp_path / "killed").exists()
    assert pooled.meta["pool_restarts"] == 1 and pooled.meta["retried_parts"] >= 1
    serial = rovctl.tune(*args, executor="serial", **TUNE_KW)
    assert serial.meta["pool_restarts"] == 0
    keys = ACCOUNTING | {"parts", "pool_restarts", "retried_parts"}
    assert _without(pooled.as_dict(), keys) == _without(serial.as_dict(), keys)
    # the retried batch was journaled once; resumed in-process, nothing is simulated
    members = [m.tobytes() for r in read_journal(path)[1] for m in r["members"]]
    assert len(members) == pooled.n_runs // 2
    again = rovctl.tune(*args, executor="serial", out=path, resume=True, **TUNE_KW)
    assert again.meta["resumed_members"] == len(members)
    assert _without(again.as_dict(), keys) == _without(serial.as_dict(), keys)
