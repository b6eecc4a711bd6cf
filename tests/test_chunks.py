"""The audits' chunk loop (rovctl.studies.audits.chunks): order, resume, guard, overlap."""

import threading
import warnings

import pytest

from rovctl.studies.audits.chunks import journaled_chunks


class FakeJournal:
    def __init__(self, records=()):
        self.records = list(records)
        self.appended = []

    def append(self, rec):
        self.appended.append(rec)


def _loop(journal, n=10, size=3, overlap=False, log=None, **kw):
    log = [] if log is None else log

    def simulate(sl, guard):
        log.append(("sim", sl.start, guard))
        return list(range(sl.start, sl.stop))

    def analyse(sl, raw):
        log.append(("ana", sl.start))
        return {"runs": raw}

    recs = list(
        journaled_chunks(
            journal, n, size, simulate=simulate, analyse=analyse, overlap=overlap, **kw
        )
    )
    return recs, log


@pytest.mark.parametrize("overlap", [False, True])
def test_every_run_once_in_order(overlap):
    j = FakeJournal()
    recs, _ = _loop(j, overlap=overlap)
    assert [r["chunk"] for r in recs] == [0, 1, 2, 3]
    assert [x for r in recs for x in r["runs"]] == list(range(10))
    assert [r["chunk"] for r in j.appended] == [0, 1, 2, 3]  # journaled in order


def test_resume_reads_back_and_guards_the_first_simulated_chunk_only():
    j = FakeJournal([{"chunk": 0, "runs": ["a"] * 3}, {"chunk": 2, "runs": ["b"] * 3}])
    rounds = []

    def guard(r):
        rounds.append(r)
        return "G"

    recs, log = _loop(j, guard=guard)
    assert rounds == [2]  # chunks 1 and 3 are simulated
    sims = [e for e in log if e[0] == "sim"]
    assert [(s, g) for _, s, g in sims] == [(3, "G"), (9, None)]
    assert recs[0]["runs"] == ["a"] * 3 and recs[2]["runs"] == ["b"] * 3
    assert [r["chunk"] for r in j.appended] == [1, 3]


def test_nothing_to_simulate_calls_no_guard():
    j = FakeJournal([{"chunk": 0, "runs": [0, 1]}])
    recs, log = _loop(j, n=2, size=2, guard=lambda r: pytest.fail("guard built"))
    assert log == [] and recs[0]["runs"] == [0, 1]


def test_overlap_simulates_the_next_chunk_during_the_analysis():
    started = threading.Event()

    def simulate(sl, guard):
        if sl.start == 3:
            started.set()
        return sl.start

    def analyse(sl, raw):
        if sl.start == 0:  # chunk 1's simulation runs on the second thread meanwhile
            assert started.wait(10.0), "chunk 1 was not simulated during chunk 0's analysis"
        return {"runs": [raw]}

    recs = list(
        journaled_chunks(FakeJournal(), 6, 3, simulate=simulate, analyse=analyse, overlap=True)
    )
    assert [r["runs"] for r in recs] == [[0], [3]]


@pytest.mark.parametrize("overlap", [False, True])
def test_a_failing_chunk_stops_the_loop_after_the_journaled_ones(overlap):
    j = FakeJournal()

    def simulate(sl, guard):
        return sl.start

    def analyse(sl, raw):
        if raw == 3:
            raise RuntimeError("analysis failed")
        return {"runs": [raw]}

    with pytest.raises(RuntimeError, match="analysis failed"):
        list(journaled_chunks(j, 9, 3, simulate=simulate, analyse=analyse, overlap=overlap))
    assert [r["chunk"] for r in j.appended] == [0]


def test_warnings_are_kept_in_their_chunk_record():
    def simulate(sl, guard):
        return sl.start

    def analyse(sl, raw):
        if raw == 2:
            warnings.warn("chunk one warns", UserWarning, stacklevel=1)
        return {"runs": [raw]}

    recs = list(
        journaled_chunks(
            FakeJournal(), 4, 2, simulate=simulate, analyse=analyse, record_warnings=True
        )
    )
    assert recs[0]["warnings"] == []
    assert recs[1]["warnings"] == [["UserWarning", False, "chunk one warns"]]


def test_the_simulation_ahead_keeps_its_warnings_with_its_own_chunk():
    # chunk 1 is simulated on the second thread during chunk 0's analysis; its warning
    # belongs to chunk 1, and a warning outside any chunk's work goes where it went before
    released = threading.Event()

    def simulate(sl, guard):
        if sl.start == 2:
            warnings.warn("from chunk one's simulation", UserWarning, stacklevel=1)
            released.set()
        return sl.start

    def analyse(sl, raw):
        if raw == 0:
            assert released.wait(10.0)
        return {"runs": [raw]}

    with warnings.catch_warnings(record=True) as outside:
        warnings.simplefilter("always")
        gen = journaled_chunks(
            FakeJournal(),
            4,
            2,
            simulate=simulate,
            analyse=analyse,
            overlap=True,
            record_warnings=True,
        )
        recs = []
        for rec in gen:
            recs.append(rec)
            if rec["chunk"] == 0:
                warnings.warn("between chunks", UserWarning, stacklevel=1)
    assert recs[0]["warnings"] == []
    assert recs[1]["warnings"] == [["UserWarning", False, "from chunk one's simulation"]]
    assert [str(w.message) for w in outside] == ["between chunks"]
