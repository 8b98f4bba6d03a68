"""The typed result: result.json written from RunResult/StepResult and read back into them without loss;
the committed results of earlier versions read with every key kept."""

from __future__ import annotations

import ast
import json
from pathlib import Path

import pytest

from mops.commands.runner import run
from mops.core.held import Held, HeldSource
from mops.record.reader import RunFolder
from mops.record.results import Criterion, RunResult, StepResult

ROOT = Path(__file__).parent.parent
COMMITTED = sorted((ROOT / "setups" / "results").glob("*.result.json"))


@pytest.fixture
def toy_result(toy_run, tmp_path):
    out = tmp_path / "out"
    return out, run(toy_run(), out, report=False, progress=None)


def test_a_written_result_reads_back_to_the_same_file(toy_result):
    out, result = toy_result
    on_disk = json.loads((out / "result.json").read_text())
    assert on_disk == result
    typed = RunResult.from_dict(on_disk)
    assert typed.to_dict() == on_disk and list(typed.to_dict()) == list(on_disk)  # keys in the file's order
    for step, entry in zip(typed.steps, on_disk["steps"], strict=True):
        assert list(step.to_dict()) == list(entry)
        assert isinstance(step.criteria[0], Criterion) and step.held == Held() and entry["held"] == \
            {"values": {}, "sources": []}
    assert RunFolder(out).run_result == typed and RunFolder(out).step("two").result == typed.steps[1]


@pytest.mark.parametrize("path", COMMITTED, ids=lambda p: p.name)
def test_committed_results_of_earlier_versions_keep_every_key(path):
    old = json.loads(path.read_text())
    again = RunResult.from_dict(old).to_dict()
    assert {k: again[k] for k in old if k != "steps"} == {k: v for k, v in old.items() if k != "steps"}
    for before, after in zip(old["steps"], again["steps"], strict=True):
        assert set(after) - set(before) <= {"held", "must_meet"}  # a new version only adds keys (with defaults)
        assert {k: after[k] for k in before} == before  # every key and value of today's files stays


def test_older_entries_take_defaults_and_unknown_keys_survive():
    entry = {"name": "s", "solver": "sqp", "minmax": 0.5, "max_violation": 0.0, "feasible": True,
             "tunables": {"k": 1}, "criteria": [{"setup": "u", "name": "c", "case": "n", "role": "objective",
                                                 "scaled": 0.5, "failed": True}],
             "later_key": [1, 2]}
    step = StepResult.from_dict(entry)
    assert (step.status, step.starts, step.nfev, step.feas_tol, step.must_meet) == (None, None, 0, 1e-6, True)
    assert step.tunables == {"k": 1.0} and step.criteria[0].failed and step.criteria[0].unit == ""
    written = step.to_dict()
    assert "status" not in written and "starts" not in written and written["later_key"] == [1, 2]
    run_ = RunResult.from_dict({"run": "r", "sha256": None, "steps": [entry], "note": "kept"})
    assert run_.machine is None and "machine" not in run_.to_dict() and run_.to_dict()["note"] == "kept"


def test_held_sources_round_trip():
    held = Held({"k": 0.25}, (HeldSource("/x/a.result.json", "last", "ab" * 32, ("k",)),))
    entry = {"name": "s", "solver": "sqp", "minmax": None, "max_violation": None, "feasible": False,
             "tunables": {}, "criteria": []}
    step = StepResult.from_dict(entry)
    step.held = held
    written = step.to_dict()
    assert written["held"] == {"values": {"k": 0.25}, "sources": [{"path": "/x/a.result.json", "step": "last",
                                                                  "sha256": "ab" * 32, "tunables": ["k"]}]}
    assert StepResult.from_dict(json.loads(json.dumps(written))).held == held


def test_the_reader_modules_write_nothing():
    """mops.record's reading side (reader, replay, results) opens no file for writing and imports no writer."""
    for name in ("reader", "replay", "results"):
        tree = ast.parse((ROOT / "mops" / "record" / f"{name}.py").read_text())
        imported = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
        assert not imported & {"mops.record.writer", "mops.commands.runner"}, name
        calls = {n.func.attr for n in ast.walk(tree) if isinstance(n, ast.Call) and isinstance(n.func, ast.Attribute)}
        assert not calls & {"write_text", "write_bytes", "save_step", "record", "executemany"}, name
