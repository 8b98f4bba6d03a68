"""Held tunables in the record: a step's held result file belongs to its definition by content, so a resume
after the file changed re-solves the step with no evaluation of the old held values taken from the record,
and a resume with the file unchanged re-evaluates nothing."""

from __future__ import annotations

import hashlib
import io
import json

import pytest
import toy_setup

from mops.commands.runner import run
from mops.record.reader import RunFolder

HOLDING = """\
run: holding
modules: [toy_setup]
tunables:
  c: {start: 0.5, lower: 0.1, upper: 10.0, scale: log, unit: s}
cases:
  nominal: {params: {k: 1.0}}
  heavy: {grid: {k: [2.0, 3.0]}}
analyses:
  pt: {function: "toy_setup:point"}
  other: {function: "toy_setup:other"}
setups:
  second:
    tunables: [c]
    hold: [{from: held.result.json, step: two}]
    criteria:
      near: {analysis: pt, function: "toy_setup:sq_dist", args: {c0: 2.0}, unit: "-", cases: [nominal]}
      bpos: {analysis: pt, function: "toy_setup:coord", args: {name: b}, unit: "-",
             good_low: 0.2, bad_low: 0.1, role: inequality}
      sum:  {analysis: other, function: "toy_setup:coord", args: {name: s}, unit: "-", role: passive}
steps:
  - {name: only, setups: [second], solver: {method: sqp}}
"""


def _run(path, out, **kw):
    return run(path, out, report=False, progress=None, **kw)


@pytest.fixture
def holding(toy_run, tmp_path):
    """The toy run's result without c as the held file of a run that tunes c only, and that run done once."""
    base = tmp_path / "base"
    data = _run(toy_run(), base)
    for step in data["steps"]:
        del step["tunables"]["c"]
    held = tmp_path / "held.result.json"
    held.write_text(json.dumps(data, indent=1))
    path = toy_run(HOLDING, "holding.yaml")
    out = tmp_path / "out"
    return path, out, held, _run(path, out)


def _bpos(step: dict) -> list[float]:
    return [c["value"] for c in step["criteria"] if c["name"] == "bpos"]


def test_the_held_values_and_their_file_are_recorded(holding):
    _, out, held, result = holding
    step = result["steps"][0]
    values = json.loads(held.read_text())["steps"][1]["tunables"]
    assert step["held"]["values"] == {"a": values["a"], "b": values["b"]}
    [source] = step["held"]["sources"]
    assert source["sha256"] == hashlib.sha256(held.read_bytes()).hexdigest() and source["step"] == "two"
    assert _bpos(step) == [values["b"]] * 3  # the analyses saw the held b on every case
    assert RunFolder(out).step("only").held.values == step["held"]["values"]


def test_unchanged_held_file_resumes_with_nothing_re_evaluated(holding):
    path, out, _, result = holding
    n = len(RunFolder(out).evaluations)
    toy_setup.CALLS.clear()
    again = _run(path, out, resume=True)
    assert again["steps"] == result["steps"] and len(RunFolder(out).evaluations) == n
    assert toy_setup.CALLS["point"] == toy_setup.CALLS["other"] == 0


def test_changed_held_file_re_solves_without_the_old_evaluations(holding):
    path, out, held, result = holding
    first = RunFolder(out).evaluations
    data = json.loads(held.read_text())
    data["steps"][1]["tunables"]["b"] = new_b = 0.75
    held.write_text(json.dumps(data))
    assert RunFolder(out).load().held_for(0).values == result["steps"][0]["held"]["values"]
    replay = RunFolder(out).evaluate()  # a recorded step re-evaluates with the values it held
    assert [c.value for c in replay.criteria if c.name == "bpos"] == _bpos(result["steps"][0])
    toy_setup.CALLS.clear()
    again = _run(path, out, resume=True)  # the run file is unchanged: no --force needed
    step = again["steps"][0]
    assert step["held"]["values"]["b"] == new_b
    assert step["held"]["sources"][0]["sha256"] == hashlib.sha256(held.read_bytes()).hexdigest()
    assert _bpos(step) == [new_b] * 3 and _bpos(result["steps"][0]) != _bpos(step)
    later = RunFolder(out).evaluations[len(first):]
    assert later and toy_setup.CALLS["point"] > 0  # the step was solved again, its analyses run again
    # its start point was evaluated before: computed anew with the new held b, not taken from the record
    start = first[0].tunables
    redone = [e for e in later if e.tunables == start]
    assert redone and all(c.value == new_b for c in redone[0].criteria if c.name == "bpos")
    assert step["timings"]["resumed"] == 0  # no recorded evaluation of the old held values was taken


def test_held_file_changed_elsewhere_re_solves_from_the_record(holding):
    """Another byte of the held file (not a value the step holds): the step is solved again, each
    evaluation taken from the record, none computed."""
    path, out, held, result = holding
    data = json.loads(held.read_text())
    data["machine"] = {"cores": 99}
    held.write_text(json.dumps(data))
    toy_setup.CALLS.clear()
    again = _run(path, out, resume=True)
    step = again["steps"][0]
    assert step["held"]["sources"][0]["sha256"] != result["steps"][0]["held"]["sources"][0]["sha256"]
    assert step["timings"]["resumed"] > 0 and step["timings"]["nfev"] == 0 and toy_setup.CALLS["point"] == 0
    assert step["tunables"] == result["steps"][0]["tunables"]


def test_the_run_shows_what_it_holds(holding, tmp_path):
    path, _, held, _ = holding
    shown = io.StringIO()
    run(path, tmp_path / "shown", report=False, progress=shown)
    digest = hashlib.sha256(held.read_bytes()).hexdigest()[:12]
    assert f"[only] holds a, b at step 'two' of {held} (sha256 {digest})" in shown.getvalue()
