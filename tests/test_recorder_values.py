"""The run record read back value by value: what was written is what a resume and read_history get.

In-process (the resume tests drive ``mops run`` in subprocesses): evaluations with failures and NaN,
exact float tunables, criteria layouts matched by definition, step results matched by step definition,
the run-file content check of the run folder.
"""

import sqlite3

import numpy as np
import pytest

from conftest import TOY_RUN
from mops.runfile import load_run
from mops.engine.evaluation import Evaluation
from mops.engine.problem import build_step
from mops.record.recorder import SCHEMA_VERSION, Recorder, RecordMismatch, read_history
from mops.record.runfolder import LockedRunFolder


@pytest.fixture
def problem(toy_run):
    run = load_run(toy_run())
    return build_step(run, 0, {"a": 1.5, "b": 0.5, "c": 0.5})


def _evaluations(problem):
    n = len(problem.criteria)
    assert n == 2  # step one of the toy: left and right on the nominal case
    return [
        Evaluation({"a": 0.1 + 0.2, "b": 1 / 3}, np.array([1.25, 0.75]), np.array([1.25, 0.75]), [None, None],
                   minmax=1.25, maxcv=0.0, seconds=0.004),
        Evaluation({"a": 2.0, "b": -1e-300}, np.array([np.nan, 4.5]), np.array([7.0, 4.5]),
                   ["RuntimeError: toy analysis fails", None], minmax=7.0, maxcv=0.5, seconds=0.5),
        Evaluation({"a": -2.0, "b": 0.0}, np.array([np.nan, np.nan]), np.array([10.0, 10.0]),
                   ["ValueError: a", "criterion value is nan"], minmax=np.inf, maxcv=np.nan),
    ]


def test_recorded_evaluations_come_back_exactly(problem, tmp_path):
    path = tmp_path / "history.sqlite"
    rec = Recorder(path, run="toy", sha256="abc")
    evs = _evaluations(problem)
    for ev in evs:
        rec.record(problem, ev)
    back = list(rec.recorded(problem))
    rec.close()
    assert len(back) == 3
    for ev, (tunables, raw, scaled, errors) in zip(evs, back):
        assert tunables == ev.tunables  # exact floats (0.30000000000000004, 1/3, -1e-300)
        np.testing.assert_array_equal(raw, ev.values)
        np.testing.assert_array_equal(scaled, ev.scaled)
        assert errors == ev.errors
    # read_history: the same rows with the criteria named, None for a failed value
    hist = read_history(path)
    assert [h["id"] for h in hist] == [1, 2, 3] and {h["step"] for h in hist} == {"one"}
    assert [h["step_index"] for h in hist] == [0, 0, 0]
    assert [h["minmax"] for h in hist] == [1.25, 7.0, None]  # inf is not a number of the record
    assert hist[1]["maxcv"] == 0.5
    crit = hist[1]["criteria"]
    assert [(c["setup"], c["name"], c["case"], c["role"], c["unit"]) for c in crit] == [
        ("first", "left", "nominal", "objective", "-"), ("first", "right", "nominal", "objective", "-")]
    assert [c["value"] for c in crit] == [None, 4.5] and [c["scaled"] for c in crit] == [7.0, 4.5]
    assert [c["error"] for c in crit] == ["RuntimeError: toy analysis fails", None]
    # the counters of the row
    db = sqlite3.connect(path)
    assert db.execute("SELECT n_failed, seconds FROM evaluations ORDER BY id").fetchall() == [
        (0, 0.004), (1, 0.5), (2, 0.0)]
    db.close()


def test_a_resumed_record_finds_its_layout_and_step_results(problem, toy_run, tmp_path):
    path = tmp_path / "history.sqlite"
    rec = Recorder(path, run="toy", sha256="abc")
    for ev in _evaluations(problem)[:2]:
        rec.record(problem, ev)
    assert rec.step_result(0, "def-one") is None
    rec.save_step(0, "one", {"name": "one", "minmax": 1.25, "tunables": {"a": 0.3}}, "def-one")
    rec.close()

    again = Recorder(path, run="toy", sha256="abc")
    fresh = build_step(load_run(toy_run()), 0, {"a": 1.5, "b": 0.5, "c": 0.5})  # same criteria, new objects
    assert [t for t, *_ in again.recorded(fresh)] == [{"a": 0.1 + 0.2, "b": 1 / 3}, {"a": 2.0, "b": -1e-300}]
    assert again.step_result(0, "def-one") == {"name": "one", "minmax": 1.25, "tunables": {"a": 0.3}}
    assert again.step_result(0, "def-changed") is None  # a step whose definition changed is re-run
    assert again.step_result(1, "def-one") is None
    # a criterion defined differently (another reference point) is another layout: nothing to reuse
    changed = build_step(load_run(toy_run(TOY_RUN.replace("args: {a0: 1.0}", "args: {a0: 0.5}"))), 0,
                         {"a": 1.5, "b": 0.5, "c": 0.5})
    assert list(again.recorded(changed)) == []
    again.record(changed, _evaluations(changed)[0])
    assert len(list(again.recorded(changed))) == 1 and len(list(again.recorded(fresh))) == 2
    again.close()
    db = sqlite3.connect(path)
    assert db.execute("SELECT COUNT(DISTINCT layout_id) FROM layouts").fetchone() == (2,)
    assert dict(db.execute("SELECT key, value FROM meta")) == {"run": "toy", "sha256": "abc", "content_sha256": "",
                                                                 "schema": SCHEMA_VERSION}
    db.close()


def test_a_record_of_another_run_file_is_refused_unless_forced(tmp_path):
    Recorder(tmp_path / "history.sqlite", run="toy", sha256="s", content="a" * 64).close()
    folder = LockedRunFolder(tmp_path)
    with pytest.raises(RecordMismatch, match=r"content hash aaaaaaaaaaaa, now bbbbbbbbbbbb.*--force"):
        folder.prepare("toy", "b" * 64, SCHEMA_VERSION, resume=True, force=False)
    assert folder.prepare("toy", "a" * 64, SCHEMA_VERSION, resume=True, force=False) == "same"
    assert folder.prepare("toy", "b" * 64, SCHEMA_VERSION, resume=True, force=True) == "changed"
    assert [g.name for g in folder.generations()] == ["1"]  # the old state kept before the forced resume


def test_a_record_without_a_hash_is_refused_on_resume(tmp_path):
    """A record whose meta lost its hash (another tool, a partial copy) is not taken for this run file."""
    path = tmp_path / "history.sqlite"
    Recorder(path, run="toy", sha256="s", content="a" * 64).close()
    db = sqlite3.connect(path)
    with db:
        db.execute("DELETE FROM meta WHERE key = 'content_sha256'")
    db.close()
    with pytest.raises(RecordMismatch, match=r"content hash \?, now aaaaaaaaaaaa"):
        LockedRunFolder(tmp_path).prepare("toy", "a" * 64, SCHEMA_VERSION, resume=True, force=False)
