"""Independent jobs at once (rovctl.engine.parallel): order, errors, the workers' rule."""

import threading

import pytest

from rovctl.engine.parallel import cores, in_order, workers_for


@pytest.mark.parametrize("workers", [1, 2, 3])
def test_results_come_in_the_items_order(workers):
    assert list(in_order(lambda v: v * v, range(7), workers)) == [v * v for v in range(7)]


def test_two_workers_run_two_jobs_at_once():
    both = threading.Barrier(2, timeout=10.0)  # each job waits for the other to start

    def job(v):
        both.wait()
        return v

    assert list(in_order(job, [1, 2], workers=2)) == [1, 2]


def test_a_failing_job_raises_when_its_result_is_due():
    def job(v):
        if v == 2:
            raise ValueError("job 2 failed")
        return v

    got = []
    with pytest.raises(ValueError, match="job 2 failed"):
        for r in in_order(job, [1, 2, 3], workers=2):
            got.append(r)
    assert got == [1]


def test_numpy_runs_one_job_at_a_time():
    assert workers_for("numpy") == 1
    assert cores() >= 1


def test_compiled_jobs_one_per_core_at_most(monkeypatch):
    from rovctl.engine import parallel

    monkeypatch.setattr(parallel, "jax_available", lambda: True)
    monkeypatch.setattr(parallel, "cores", lambda: 3)
    assert workers_for("jax") == 3  # default: one per core
    assert workers_for("jax", limit=2) == 2
    assert workers_for("jax", limit=99) == 3  # never more than the cores
    assert workers_for("jax", limit=0) == 1
    assert workers_for("numpy", limit=2) == 1
    monkeypatch.setattr(parallel, "jax_available", lambda: False)
    assert workers_for("jax") == 1  # without JAX the jobs run NumPy, one at a time
